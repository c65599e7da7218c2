//! The built-in DRAGON model: numbers from `shared/data/dragon_quad.json`, block `paper_era_2021`
//! (the public robot description in force during the IJRR 2022 experiments), with two documented
//! changes:
//!
//! * the gimbal-roll module's inertia in the source violates the triangle inequality; we add
//!   `diag(0, 2e-4, 2e-4)` (roll-frame axes) to it and subtract the same from its link. The added
//!   tensor is symmetric about the roll axis (= the link's x axis), so the kinetic energy of the
//!   pair, the composite inertia I_Σ and every dynamic quantity stay exactly the same;
//! * the joint limits of the source (±1.5708 rad) put the normal form `q = [0, π/2, …]` on the
//!   limit; we give them a margin of [`JOINT_LIMIT_MARGIN`] rad.

use super::params::{GimbalParams, JointParams, LinkParams, RigidBodyParams, RobotParams};

/// Link length L \[m\] (source: 0.424; paper Table 1 rounds to 0.42).
pub const LINK_LENGTH: f64 = 0.424;
/// Margin added to the source's ±1.5708 rad joint limits \[rad\].
pub const JOINT_LIMIT_MARGIN: f64 = 0.05;
/// Joint limit of the built-in model \[rad\].
pub const JOINT_LIMIT: f64 = SOURCE_JOINT_LIMIT + JOINT_LIMIT_MARGIN;
/// Joint limit of the source description \[rad\] (3.7e-6 rad beyond π/2).
#[allow(clippy::approx_constant)]
pub const SOURCE_JOINT_LIMIT: f64 = 1.5708;
/// Standard gravity [m/s²].
pub const STANDARD_GRAVITY: f64 = 9.80665;
/// Inertia moved from each link to its gimbal-roll module to make the latter valid [kg m²].
pub const ROLL_INERTIA_FIX: f64 = 2e-4;

const fn body(mass: f64, cog: [f64; 3], i: [f64; 6]) -> RigidBodyParams {
    // i = [ixx, iyy, izz, ixy, ixz, iyz]
    RigidBodyParams {
        mass,
        cog,
        inertia: [[i[0], i[3], i[4]], [i[3], i[1], i[5]], [i[4], i[5], i[2]]],
    }
}

/// Link bodies of the source (head, baselink, general, end), before the roll-inertia fix.
const HEAD: RigidBodyParams = body(
    0.7408,
    [0.23025, -0.00717, -0.02573],
    [0.00095, 0.0143, 0.0139, -0.00099, 0.0003, 0.0001],
);
const BASELINK: RigidBodyParams = body(
    1.07879,
    [0.22392, -0.00498, -0.01407],
    [0.0018, 0.0219, 0.0211, -0.001, -0.0007, 0.0001],
);
const GENERAL: RigidBodyParams = body(
    0.8729,
    [0.20025, -0.00617, -0.01504],
    [0.0015, 0.0189, 0.0181, -0.0008, -0.0002, 0.0001],
);
const END: RigidBodyParams = body(
    0.7383,
    [0.16656, -0.00012, -0.01874],
    [0.0012, 0.0137, 0.0126, 0.0, 0.0002, 0.0],
);

const fn with_roll_fix(mut b: RigidBodyParams) -> RigidBodyParams {
    b.inertia[1][1] -= ROLL_INERTIA_FIX;
    b.inertia[2][2] -= ROLL_INERTIA_FIX;
    b
}

/// Gimbal roll module with the inertia fix applied.
const ROLL_MODULE: RigidBodyParams = body(
    0.4578,
    [-0.02767, 0.00042, 0.01523],
    [
        0.0004,
        0.0005 + ROLL_INERTIA_FIX,
        0.0003 + ROLL_INERTIA_FIX,
        0.0,
        -0.0003,
        0.0,
    ],
);
/// Gimbal pitch module including both ducted fans.
const PITCH_MODULE: RigidBodyParams = body(
    0.4235,
    [0.0, 0.00046, -0.0073],
    [0.0048, 0.0002, 0.0048, 0.0, 0.0, 0.0],
);
const INTER_JOINT: RigidBodyParams = body(
    0.1329,
    [0.02918, -0.00427, -0.00155],
    [0.0001, 0.0001, 0.0001, 0.0, 0.0, 0.0],
);

/// The gimbal of every link (source `dragon_link.urdf.xacro`; its ±3.14 rad limits).
#[allow(clippy::approx_constant)]
pub const GIMBAL: GimbalParams = GimbalParams {
    roll_origin: [LINK_LENGTH / 2.0, 0.0, 0.0],
    pitch_offset: 0.037,
    roll_module: ROLL_MODULE,
    pitch_module: PITCH_MODULE,
    thrust_min: 2.0,
    thrust_max: 30.0,
    roll_limits: [-3.14, 3.14],
    pitch_limits: [-3.14, 3.14],
    // INFERRED in the data file: the pitch module's ixx = 0.0048 ≈ 2 m l² with l = 0.1115 m.
    rotor_mass: 0.193,
    rotor_arm: 0.1115,
};

/// The joint between two links (source `dragon_common.xacro`; torque and speed from Table 1).
pub const JOINT: JointParams = JointParams {
    pitch_origin: [LINK_LENGTH, 0.0, 0.0],
    pitch_axis: [0.0, 1.0, 0.0],
    yaw_origin: [2.0 * 0.02575, 0.0, 0.0],
    yaw_axis: [0.0, 0.0, 1.0],
    inter_joint: INTER_JOINT,
    pitch_limits: [-JOINT_LIMIT, JOINT_LIMIT],
    yaw_limits: [-JOINT_LIMIT, JOINT_LIMIT],
    max_torque: 7.0,
    max_speed: 0.31,
};

const fn link(body: RigidBodyParams) -> LinkParams {
    LinkParams {
        body: with_roll_fix(body),
        gimbal: GIMBAL,
        joint: JOINT,
    }
}

/// The quad DRAGON of the IJRR 2022 paper (4 links, 7.355 kg).
pub const DRAGON_QUAD: RobotParams<4> = RobotParams {
    links: [link(HEAD), link(BASELINK), link(GENERAL), link(END)],
    base_link: 0,
    gravity: STANDARD_GRAVITY,
};

impl<const N: usize> RobotParams<N> {
    /// A DRAGON-like robot with N links built from the quad's modules: head, baselink,
    /// N − 3 general links, end (N = 2: head and end). For N = 4 it equals [`DRAGON_QUAD`].
    pub fn dragon_like() -> Self {
        let mut links = [link(GENERAL); N];
        for (i, l) in links.iter_mut().enumerate() {
            if i == 0 {
                *l = link(HEAD);
            } else if i + 1 == N {
                *l = link(END);
            } else if i == 1 {
                *l = link(BASELINK);
            }
        }
        Self {
            links,
            base_link: 0,
            gravity: STANDARD_GRAVITY,
        }
    }
}

/// The quad's normal form `q = [0, π/2, 0, π/2, 0, π/2]` (a square seen from above).
pub const NORMAL_FORM: [f64; 6] = [
    0.0,
    core::f64::consts::FRAC_PI_2,
    0.0,
    core::f64::consts::FRAC_PI_2,
    0.0,
    core::f64::consts::FRAC_PI_2,
];

/// Attitude `{W}R_{CoG}` of the Fig. 6(c)/Fig. 15 pose for the normal form: the square turned
/// into a vertical plane (roll π/2) after a 45° rotation inside its plane, so that every link is
/// tilted 45° from the horizontal: `R = Rx(π/2) Rz(π/4)`.
pub fn fig6c_attitude() -> nalgebra::Matrix3<f64> {
    crate::math::rot_x(core::f64::consts::FRAC_PI_2)
        * crate::math::rot_z(core::f64::consts::FRAC_PI_4)
}

#[cfg(test)]
#[allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]
mod tests {
    use super::*;

    #[test]
    fn quad_mass_matches_the_source_description() {
        // dragon_quad.json: "URDF total = 7.355 kg".
        assert!((DRAGON_QUAD.total_mass() - 7.35469).abs() < 1e-5);
        DRAGON_QUAD.validate().unwrap();
        assert_eq!(RobotParams::<4>::dragon_like(), DRAGON_QUAD);
    }

    #[test]
    fn the_source_roll_inertia_is_refused_and_the_fixed_one_accepted() {
        let raw = body(
            0.4578,
            [-0.02767, 0.00042, 0.01523],
            [0.0004, 0.0005, 0.0003, 0.0, -0.0003, 0.0],
        );
        assert!(raw.validate("roll", 0).is_err());
        ROLL_MODULE.validate("roll", 0).unwrap();
    }
}
