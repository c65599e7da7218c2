//! The gimbal roll inertia I_φ of the simulated robot as a setting (DRAGON (13), (15), (22),
//! (33), (39); issue 16, the I_φ axis of the oscillation study).
//!
//! I_φ of gimbal i is the inertia of everything distal to its roll joint — the roll module and
//! the pitch module with both rotors, each with its CoG offset (parallel-axis theorem) — about
//! the roll axis at pitch angle θ = 0: `RobotParams::gimbal_axis_inertias(i, 0).0`, the inertia
//! that the servo of eq. 13 turns and whose reaction acts on the link (eq. 22, 33). Eq. 15's
//! `2 m_rotor l²` only approximates it (the quad: 4.80e-3 against 5.68e-3 kg m²).
//!
//! [`with_roll_inertia`] sets it to a requested value by adding `Δ_i diag(1, 0, 1)` (in the
//! `{F_i}` axes) to the pitch module's inertia about its CoG. That is the tensor of the two
//! rotors moved outward (Δ > 0) or inward (Δ < 0) along the rotor arm (the `{F_i}` y axis),
//! their mass unchanged: eq. 15's picture `I_φ = 2 m l²` with another l. The added tensor is
//! isotropic in the x–z plane of `{F_i}`, so it adds exactly Δ_i about the roll axis at every
//! pitch angle θ, nothing about the pitch axis, and Δ_i about the thrust axis (as rotors
//! further out do). Mass, CoG, geometry, thrust and the servo gains stay; the θ dependence of
//! I_φ (from the pitch module's CoG offset, for the quad +2.1e-4 kg m² at θ = ±π/2 and at most
//! +4.6e-4 kg m² at θ = ±π, the ends of its pitch range) stays the model's own. Only the
//! inertia tensor changes: the gimbal's `rotor_arm` (eq. 15's l, read by
//! `RobotModel::roll_inertia`, the MCAP rotor markers and the URDF export) keeps its value.
//!
//! A value is refused when it is not finite, ≤ 0, above [`MAX_ROLL_INERTIA`], or so small that
//! some pitch module would stop being a physical body (positive definite with principal moments
//! obeying the triangle inequality, [`RigidBodyParams::validate`]); [`roll_inertia_range`] gives
//! the accepted interval of a robot.

use aerolink_core::multilink::{RigidBodyParams, RobotParams};

use crate::SimError;

/// Largest gimbal roll inertia I_φ [`with_roll_inertia`] accepts \[kg m²\]: 1, 176 × the quad's
/// 5.68e-3 and twice the I_φ at which the conventional actuator loop of eq. 38 loses its
/// damping with the default servo in the Fig. 6(c) pose (≈ 0.47 kg m²), so that the analysis's
/// critical values can be simulated. Already at 0.07 the four gimbals' I_φ add up to the quad's
/// I_Σ,xx of 0.28 kg m² (the rotors would sit 0.42 m out on their arm); the simulated quad no
/// longer flies from about 30 × its own I_φ on (docs/src/sweep.md). Beyond 1 nothing of a
/// DRAGON-type robot is left, and the f32 bodies of rapier get inertia ratios above 10⁴.
pub const MAX_ROLL_INERTIA: f64 = 1.0;

/// Bisection steps of [`roll_inertia_range`]'s lower bound (2⁻⁶⁰ of the pitch module's trace).
const BISECTION_STEPS: usize = 60;

/// I_φ of every gimbal of `params` \[kg m²\]: the inertia distal to the roll joint about the
/// roll axis at θ = 0 (see the module documentation).
pub fn roll_inertias<const N: usize>(params: &RobotParams<N>) -> [f64; N] {
    core::array::from_fn(|i| params.gimbal_axis_inertias(i, 0.0).0)
}

/// `body` with `delta · diag(1, 0, 1)` added to its inertia (its own axes) \[kg m²\].
fn with_rotor_arm_inertia(body: &RigidBodyParams, delta: f64) -> RigidBodyParams {
    let mut b = *body;
    b.inertia[0][0] += delta;
    b.inertia[2][2] += delta;
    b
}

/// The smallest Δ (≤ 0) for which `body` + Δ diag(1, 0, 1) is still a physical body: the set of
/// valid Δ is an interval [Δ_min, ∞) (the tensor and its second-moment matrix
/// `tr(J)/2 · 1 − J` both grow with Δ), found by bisection with
/// [`RigidBodyParams::validate`] as the oracle; returns the valid end of the last bracket.
fn smallest_delta(body: &RigidBodyParams) -> f64 {
    let trace = body.inertia[0][0] + body.inertia[1][1] + body.inertia[2][2];
    let valid = |d: f64| with_rotor_arm_inertia(body, d).validate("", 0).is_ok();
    // −trace/2 makes the x–z part's trace ≤ 0: never positive definite.
    let (mut bad, mut good) = (-0.5 * trace, 0.0);
    if !valid(good) {
        return f64::INFINITY;
    }
    for _ in 0..BISECTION_STEPS {
        let mid = 0.5 * (bad + good);
        if valid(mid) {
            good = mid;
        } else {
            bad = mid;
        }
    }
    good
}

/// The interval `[min, max]` of I_φ \[kg m²\] that [`with_roll_inertia`] accepts for `params`:
/// `min` the smallest value at which every gimbal's pitch module is still a physical body (the
/// quad: 9.8e-4 kg m², where the pitch module's iyy = ixx + izz), `max` = [`MAX_ROLL_INERTIA`]
/// (`min` > `max` when the robot's bodies admit no value).
pub fn roll_inertia_range<const N: usize>(params: &RobotParams<N>) -> (f64, f64) {
    let own = roll_inertias(params);
    let min = params
        .links
        .iter()
        .zip(own)
        .map(|(link, i_phi)| i_phi + smallest_delta(&link.gimbal.pitch_module))
        .fold(f64::MIN_POSITIVE, f64::max);
    (min, MAX_ROLL_INERTIA)
}

/// `params` with the roll inertia I_φ of every gimbal (θ = 0, see the module documentation)
/// set to `i_phi` \[kg m²\] by moving the rotors along their arm (the pitch module's inertia +
/// Δ_i diag(1, 0, 1), Δ_i = `i_phi` − its I_φ). Errors with [`SimError::RollInertia`] unless
/// `i_phi` is finite and within [`roll_inertia_range`].
pub fn with_roll_inertia<const N: usize>(
    params: &RobotParams<N>,
    i_phi: f64,
) -> Result<RobotParams<N>, SimError> {
    let (min, max) = roll_inertia_range(params);
    let refuse = || SimError::RollInertia {
        value: i_phi,
        min,
        max,
    };
    if !(i_phi.is_finite() && i_phi > 0.0 && i_phi <= max && i_phi >= min) {
        return Err(refuse());
    }
    let own = roll_inertias(params);
    let mut out = *params;
    for (link, current) in out.links.iter_mut().zip(own) {
        let pitch = &mut link.gimbal.pitch_module;
        *pitch = with_rotor_arm_inertia(pitch, i_phi - current);
        pitch
            .validate("gimbal pitch module", 0)
            .map_err(|_| refuse())?;
    }
    out.validate().map_err(|_| refuse())?;
    Ok(out)
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing)]
mod tests {
    use super::*;
    use aerolink_core::multilink::DRAGON_QUAD;

    /// The quad's I_φ written out from its bodies (`quad.rs`): roll module ixx 0.0004, CoG
    /// (−0.02767, 0.00042, 0.01523); pitch module ixx 0.0048, CoG (0, 0.00046, −0.0073) in
    /// `{F_i}`, 0.037 m along the roll frame's z (the numbers of the URDF, parallel-axis).
    fn quad_roll_inertia(theta: f64) -> f64 {
        let roll = 0.0004 + 0.4578 * (0.00042f64.powi(2) + 0.01523f64.powi(2));
        let z = 0.037 - 0.0073 * theta.cos();
        let pitch = 0.0048 + 0.4235 * (0.00046f64.powi(2) + z * z);
        roll + pitch
    }

    #[test]
    fn the_requested_inertia_acts_about_every_roll_axis_at_every_pitch_angle() {
        for i_phi in [2e-3, 5.68e-3, 2e-2, 0.5] {
            let p = with_roll_inertia(&DRAGON_QUAD, i_phi).unwrap();
            for i in 0..4 {
                for theta in [0.0, 0.4, -1.2, core::f64::consts::FRAC_PI_2] {
                    let got = p.gimbal_axis_inertias(i, theta);
                    let own = DRAGON_QUAD.gimbal_axis_inertias(i, theta);
                    // Exactly Δ more about the roll axis at every θ, nothing about the pitch axis.
                    let want = i_phi + quad_roll_inertia(theta) - quad_roll_inertia(0.0);
                    assert!((got.0 - want).abs() < 1e-12, "{i_phi} {i} {theta}: {got:?}");
                    assert!((got.1 - own.1).abs() < 1e-15);
                }
                let (a, b) = (&p.links[i].gimbal, &DRAGON_QUAD.links[i].gimbal);
                assert_eq!(a.pitch_module.mass, b.pitch_module.mass);
                assert_eq!(a.pitch_module.cog, b.pitch_module.cog);
                assert_eq!(a.roll_module, b.roll_module);
            }
            assert!((p.total_mass() - DRAGON_QUAD.total_mass()).abs() < 1e-15);
        }
        assert!((roll_inertias(&DRAGON_QUAD)[0] - quad_roll_inertia(0.0)).abs() < 1e-15);
    }

    #[test]
    fn the_range_ends_where_the_pitch_module_stops_being_a_body() {
        let (min, max) = roll_inertia_range(&DRAGON_QUAD);
        // Pitch module diag(0.0048, 0.0002, 0.0048) − Δ diag(1, 0, 1): the triangle inequality
        // iyy ≤ ixx + izz fails at Δ = (2 · 0.0048 − 0.0002)/2 = 0.0047.
        let expected = quad_roll_inertia(0.0) - 0.0047;
        assert!((min - expected).abs() < 1e-12, "{min} vs {expected}");
        assert_eq!(max, MAX_ROLL_INERTIA);
        assert!(with_roll_inertia(&DRAGON_QUAD, min).is_ok());
        assert!(with_roll_inertia(&DRAGON_QUAD, max).is_ok());
        for bad in [
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            0.0,
            -1e-3,
            min * (1.0 - 1e-9),
            5e-4,
            max * 1.001,
            1e300,
        ] {
            match with_roll_inertia(&DRAGON_QUAD, bad) {
                Err(e @ SimError::RollInertia { .. }) => {
                    assert!(e.bad_input());
                    assert!(e.to_string().contains("roll_inertia"), "{e}");
                }
                other => panic!("{bad}: {other:?}"),
            }
        }
    }
}
