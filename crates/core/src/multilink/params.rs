//! Plain parameter structs of an N-link DRAGON-type robot (DRAGON paper, Sec. 2.1, Fig. 3).
//!
//! Frames: `{L_i}` sits at the start of link i with x along the link; joint i (between link i and
//! i+1) is a pitch axis followed by a yaw axis; the gimbal of link i is a roll axis (`{G_i}`,
//! along the link's x) followed, after an offset along the roll frame's z, by a pitch axis
//! (`{F_i}`); the combined thrust λ_i of the dual rotor acts at `{F_i}` along its z axis.

use nalgebra::{Matrix3, SymmetricEigen, Vector3};

use crate::error::check_positive;
use crate::Error;

/// Mass properties of one rigid segment, in the frame it is attached to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidBodyParams {
    /// Mass \[kg\], > 0.
    pub mass: f64,
    /// Centre of gravity in the segment's frame \[m\].
    pub cog: [f64; 3],
    /// Inertia tensor about the CoG, in the segment frame's axes [kg m²], row-major.
    pub inertia: [[f64; 3]; 3],
}

impl RigidBodyParams {
    /// CoG as a vector.
    pub fn cog_vector(&self) -> Vector3<f64> {
        Vector3::new(self.cog[0], self.cog[1], self.cog[2])
    }

    /// Inertia as a matrix.
    pub fn inertia_matrix(&self) -> Matrix3<f64> {
        let i = &self.inertia;
        Matrix3::new(
            i[0][0], i[0][1], i[0][2], i[1][0], i[1][1], i[1][2], i[2][0], i[2][1], i[2][2],
        )
    }

    /// Checks finiteness, positive mass, symmetry, positive definiteness and the triangle
    /// inequality of the principal moments (a physically realisable body).
    pub fn validate(&self, what: &'static str, index: usize) -> Result<(), Error> {
        let values = [
            self.mass,
            self.cog[0],
            self.cog[1],
            self.cog[2],
            self.inertia[0][0],
            self.inertia[0][1],
            self.inertia[0][2],
            self.inertia[1][0],
            self.inertia[1][1],
            self.inertia[1][2],
            self.inertia[2][0],
            self.inertia[2][1],
            self.inertia[2][2],
        ];
        for v in values {
            if !v.is_finite() {
                return Err(Error::InvalidParameter {
                    what,
                    index,
                    value: v,
                });
            }
        }
        if self.mass <= 0.0 {
            return Err(Error::InvalidParameter {
                what: "mass must be > 0",
                index,
                value: self.mass,
            });
        }
        let m = self.inertia_matrix();
        let asym = (m - m.transpose()).norm();
        if asym > 1e-12 * (1.0 + m.norm()) {
            return Err(Error::InvalidParameter {
                what: "inertia tensor must be symmetric",
                index,
                value: asym,
            });
        }
        let eig = SymmetricEigen::new(m).eigenvalues;
        let (a, b, c) = (eig.x, eig.y, eig.z);
        let min = a.min(b).min(c);
        if min <= 0.0 {
            return Err(Error::InvalidParameter {
                what: "inertia tensor must be positive definite",
                index,
                value: min,
            });
        }
        let tol = 1e-12 * (a + b + c);
        let slack = (a + b - c).min(a + c - b).min(b + c - a);
        if slack < -tol {
            return Err(Error::InvalidParameter {
                what: "inertia principal moments violate the triangle inequality",
                index,
                value: slack,
            });
        }
        Ok(())
    }
}

/// The 2-DoF joint that connects link i to link i+1: a pitch axis, then a yaw axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointParams {
    /// Origin of the pitch axis in `{L_i}` \[m\] (DRAGON: `[L, 0, 0]`).
    pub pitch_origin: [f64; 3],
    /// Unit pitch axis in `{L_i}` (DRAGON: y).
    pub pitch_axis: [f64; 3],
    /// Origin of the yaw axis in the inter-joint frame (after the pitch rotation) \[m\].
    pub yaw_origin: [f64; 3],
    /// Unit yaw axis in the inter-joint frame (DRAGON: z).
    pub yaw_axis: [f64; 3],
    /// The inter-joint module between the two axes, in the inter-joint frame.
    pub inter_joint: RigidBodyParams,
    /// Pitch angle limits `[lower, upper]` \[rad\].
    pub pitch_limits: [f64; 2],
    /// Yaw angle limits `[lower, upper]` \[rad\].
    pub yaw_limits: [f64; 2],
    /// Maximum joint torque [N m] (paper Table 1: 7.0).
    pub max_torque: f64,
    /// Maximum joint speed [rad/s] (paper Table 1: 0.31).
    pub max_speed: f64,
}

/// The 2-DoF vectoring apparatus of one link and its dual rotor (Fig. 3(C)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GimbalParams {
    /// Origin of the roll axis `{G_i}` in `{L_i}` \[m\] (DRAGON: `[L/2, 0, 0]`).
    pub roll_origin: [f64; 3],
    /// Offset from `{G_i}` to `{F_i}` along the roll frame's z \[m\] (DRAGON: 0.037).
    pub pitch_offset: f64,
    /// Roll module (between the roll and the pitch axes), in `{G_i}`.
    pub roll_module: RigidBodyParams,
    /// Pitch module including both rotors, in `{F_i}`.
    pub pitch_module: RigidBodyParams,
    /// Minimum thrust of the dual rotor \[N\] (DRAGON: 2).
    pub thrust_min: f64,
    /// Maximum thrust of the dual rotor \[N\] (DRAGON: 30).
    pub thrust_max: f64,
    /// Roll angle limits φ `[lower, upper]` \[rad\].
    pub roll_limits: [f64; 2],
    /// Pitch angle limits θ `[lower, upper]` \[rad\].
    pub pitch_limits: [f64; 2],
    /// Mass of one rotor (ducted fan) m_rotor \[kg\], for I_φ = 2 m_rotor l² (eq. 15).
    pub rotor_mass: f64,
    /// Distance l of each rotor from the roll axis \[m\] (eq. 15).
    pub rotor_arm: f64,
}

/// One link: its body, its gimbal and the joint to the next link.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkParams {
    /// Link body (rod, battery, electronics), in `{L_i}`.
    pub body: RigidBodyParams,
    /// The vectoring apparatus carried by the link.
    pub gimbal: GimbalParams,
    /// Joint from this link to the next; ignored for the last link.
    pub joint: JointParams,
}

/// All parameters of an N-link robot (N = 2..=8), a plain struct.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotParams<const N: usize> {
    /// Links from the root (link 1 = index 0) to the end.
    pub links: [LinkParams; N],
    /// Index of the link whose axes the CoG frame takes (default 0, the root link).
    pub base_link: usize,
    /// Gravity acceleration [m/s²] (9.80665).
    pub gravity: f64,
}

/// Smallest supported number of links.
pub const MIN_LINKS: usize = 2;
/// Largest supported number of links.
pub const MAX_LINKS: usize = 8;

fn check_vec(what: &'static str, index: usize, v: &[f64; 3]) -> Result<(), Error> {
    for x in v {
        if !x.is_finite() {
            return Err(Error::InvalidParameter {
                what,
                index,
                value: *x,
            });
        }
    }
    Ok(())
}

fn check_axis(what: &'static str, index: usize, v: &[f64; 3]) -> Result<(), Error> {
    check_vec(what, index, v)?;
    let n = crate::math::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (n - 1.0).abs() > 1e-9 {
        return Err(Error::InvalidParameter {
            what,
            index,
            value: n,
        });
    }
    Ok(())
}

fn check_limits(what: &'static str, index: usize, l: &[f64; 2]) -> Result<(), Error> {
    if !(l[0].is_finite() && l[1].is_finite()) || l[0] > l[1] {
        return Err(Error::InvalidParameter {
            what,
            index,
            value: l[0],
        });
    }
    Ok(())
}

impl<const N: usize> RobotParams<N> {
    /// Inertias of gimbal `i`'s moving parts about its own axes at pitch angle `theta` \[rad\]
    /// [kg m²]: `(about the roll axis: roll + pitch modules, about the pitch axis: pitch
    /// module)`, `(0, 0)` for an `i` out of range. This is the I_φ that actually acts on the
    /// body (DRAGON (13), (15), (22)); eq. 15's `2 m l²` only approximates the first.
    pub fn gimbal_axis_inertias(&self, i: usize, theta: f64) -> (f64, f64) {
        let Some(link) = self.links.get(i) else {
            return (0.0, 0.0);
        };
        let g = &link.gimbal;
        let about_axis =
            |b: &RigidBodyParams, r: &Matrix3<f64>, c: &Vector3<f64>, axis: &Vector3<f64>| {
                let i_rot = r * b.inertia_matrix() * r.transpose();
                let perp = c - axis * axis.dot(c);
                axis.dot(&(i_rot * axis)) + b.mass * perp.norm_squared()
            };
        let x = Vector3::x();
        let roll_part = about_axis(
            &g.roll_module,
            &Matrix3::identity(),
            &g.roll_module.cog_vector(),
            &x,
        );
        let ry = crate::math::axis_rotation(&Vector3::y(), theta);
        let pitch_cog_in_roll =
            Vector3::new(0.0, 0.0, g.pitch_offset) + ry * g.pitch_module.cog_vector();
        let pitch_about_roll = about_axis(&g.pitch_module, &ry, &pitch_cog_in_roll, &x);
        let pitch_about_pitch = about_axis(
            &g.pitch_module,
            &Matrix3::identity(),
            &g.pitch_module.cog_vector(),
            &Vector3::y(),
        );
        (roll_part + pitch_about_roll, pitch_about_pitch)
    }
}

impl<const N: usize> RobotParams<N> {
    /// Checks every parameter: link count, masses, inertias, axes, limits.
    pub fn validate(&self) -> Result<(), Error> {
        if !(MIN_LINKS..=MAX_LINKS).contains(&N) {
            return Err(Error::InvalidParameter {
                what: "number of links must be 2..=8",
                index: N,
                value: N as f64,
            });
        }
        if self.base_link >= N {
            return Err(Error::InvalidParameter {
                what: "base_link must name an existing link",
                index: self.base_link,
                value: self.base_link as f64,
            });
        }
        check_positive("gravity", 0, self.gravity)?;
        for (i, link) in self.links.iter().enumerate() {
            link.body.validate("link body", i)?;
            let g = &link.gimbal;
            check_vec("gimbal roll origin", i, &g.roll_origin)?;
            if !g.pitch_offset.is_finite() {
                return Err(Error::InvalidParameter {
                    what: "gimbal pitch offset",
                    index: i,
                    value: g.pitch_offset,
                });
            }
            g.roll_module.validate("gimbal roll module", i)?;
            g.pitch_module.validate("gimbal pitch module", i)?;
            if !(g.thrust_min.is_finite() && g.thrust_min >= 0.0) {
                return Err(Error::InvalidParameter {
                    what: "thrust_min must be >= 0",
                    index: i,
                    value: g.thrust_min,
                });
            }
            if !(g.thrust_max.is_finite() && g.thrust_max > g.thrust_min) {
                return Err(Error::InvalidParameter {
                    what: "thrust_max must exceed thrust_min",
                    index: i,
                    value: g.thrust_max,
                });
            }
            check_limits("gimbal roll limits", i, &g.roll_limits)?;
            check_limits("gimbal pitch limits", i, &g.pitch_limits)?;
            check_positive("rotor mass", i, g.rotor_mass)?;
            check_positive("rotor arm", i, g.rotor_arm)?;
            if i + 1 < N {
                let j = &link.joint;
                check_vec("joint pitch origin", i, &j.pitch_origin)?;
                check_axis("joint pitch axis (unit vector)", i, &j.pitch_axis)?;
                check_vec("joint yaw origin", i, &j.yaw_origin)?;
                check_axis("joint yaw axis (unit vector)", i, &j.yaw_axis)?;
                j.inter_joint.validate("inter-joint module", i)?;
                check_limits("joint pitch limits", i, &j.pitch_limits)?;
                check_limits("joint yaw limits", i, &j.yaw_limits)?;
                check_positive("joint max torque", i, j.max_torque)?;
                check_positive("joint max speed", i, j.max_speed)?;
            }
        }
        Ok(())
    }

    /// Total mass \[kg\] (independent of q, φ, θ).
    pub fn total_mass(&self) -> f64 {
        let mut m = 0.0;
        for (i, link) in self.links.iter().enumerate() {
            m += link.body.mass + link.gimbal.roll_module.mass + link.gimbal.pitch_module.mass;
            if i + 1 < N {
                m += link.joint.inter_joint.mass;
            }
        }
        m
    }

    /// Number of joint angles, 2 (N − 1).
    pub const JOINT_COUNT: usize = 2 * (N - 1);
}
