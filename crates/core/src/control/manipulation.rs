//! Graspless manipulation with one end-effector (DRAGON paper, App. E): the end-effector
//! position feedback on the object pose (eq. 169–172) and the reaction-force feed-forward
//! (eq. 177) with its wrench about the CoG for eq. 25 and 29.
//!
//! The object slides on a surface (SE(2) motion): `n_1` is the unit travelling direction, `n_2`
//! the unit direction orthogonal to it in the surface, along which the end-effector shifts to
//! turn the object. Per step
//!
//! ```text
//! r_ee(t+1) = r_ee(t) + Δr(t)                                         (169)
//! Δr(t)     = n_1 sat(e_r, ē_r) + n_2 k_ψ sat(e_ψ, ē_ψ)                (170)
//! e_r       = (r_obj^des − r_obj) · n_1                               (171)
//! e_ψ       = ψ_obj^des − ψ_obj   (wrapped to (−π, π])                (172)
//! f_ee      = −f_fric Δr / ‖Δr‖ + f_n                                 (177)
//! ```
//!
//! with `sat(x, x̄) = min(max(x, −x̄), x̄)`. All vectors are in the world frame `{W}`.

use nalgebra::{Matrix3, Vector3};

use crate::error::{check_finite, check_positive};
use crate::Error;

/// Gains and limits of eq. 170 (Table 2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EndEffectorFeedbackConfig {
    /// ē_r: saturation of the translational error per step \[m\]; default 0.32 (Table 2).
    pub max_position_error: f64,
    /// ē_ψ: saturation of the rotational error \[rad\]; default 0.5 (Table 2).
    pub max_angle_error: f64,
    /// k_ψ: gain from the rotational error to the shift along n_2 \[m/rad\]; default 1
    /// (Table 2).
    pub angle_gain: f64,
}

impl Default for EndEffectorFeedbackConfig {
    fn default() -> Self {
        Self {
            max_position_error: 0.32,
            max_angle_error: 0.5,
            angle_gain: 1.0,
        }
    }
}

impl EndEffectorFeedbackConfig {
    /// Checks that ē_r, ē_ψ are finite and > 0 and k_ψ is finite and ≥ 0.
    pub fn validate(&self) -> Result<(), Error> {
        check_positive("end-effector ē_r", 0, self.max_position_error)?;
        check_positive("end-effector ē_ψ", 0, self.max_angle_error)?;
        if !(self.angle_gain.is_finite() && self.angle_gain >= 0.0) {
            return Err(Error::InvalidParameter {
                what: "end-effector gain k_ψ (must be finite and >= 0)",
                index: 0,
                value: self.angle_gain,
            });
        }
        Ok(())
    }
}

/// Position and yaw of the manipulated object on its surface.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ObjectPose {
    /// Object position r_obj in `{W}` \[m\].
    pub position: Vector3<f64>,
    /// Object orientation ψ_obj about the surface normal \[rad\].
    pub yaw: f64,
}

/// The directions of Fig. 26, validated: unit n_1 and unit n_2 ⟂ n_1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ManipulationDirections {
    n1: Vector3<f64>,
    n2: Vector3<f64>,
}

impl ManipulationDirections {
    /// Normalises `n1` (travelling direction) and `n2` (turning direction); errors if either is
    /// non-finite or shorter than 1e-9, or if they are not orthogonal (|n̂_1·n̂_2| > 1e-6).
    pub fn new(n1: &Vector3<f64>, n2: &Vector3<f64>) -> Result<Self, Error> {
        check_finite("manipulation direction n_1", n1.as_slice())?;
        check_finite("manipulation direction n_2", n2.as_slice())?;
        let (l1, l2) = (n1.norm(), n2.norm());
        for (index, l) in [l1, l2].into_iter().enumerate() {
            if l.is_nan() || l < 1e-9 {
                return Err(Error::InvalidParameter {
                    what: "manipulation direction n_1 / n_2 (zero length)",
                    index,
                    value: l,
                });
            }
        }
        let (u1, u2) = (n1 / l1, n2 / l2);
        let c = u1.dot(&u2);
        if c.is_nan() || c.abs() > 1e-6 {
            return Err(Error::InvalidParameter {
                what: "manipulation directions n_1, n_2 (must be orthogonal)",
                index: 1,
                value: c,
            });
        }
        Ok(Self { n1: u1, n2: u2 })
    }

    /// Unit travelling direction n_1.
    pub fn n1(&self) -> &Vector3<f64> {
        &self.n1
    }

    /// Unit turning direction n_2.
    pub fn n2(&self) -> &Vector3<f64> {
        &self.n2
    }
}

/// One step of eq. 169–172.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EndEffectorStep {
    /// Δr(t) of eq. 170 \[m\].
    pub delta: Vector3<f64>,
    /// r_ee(t + 1) of eq. 169 \[m\].
    pub next_position: Vector3<f64>,
    /// e_r of eq. 171 \[m\] (before saturation).
    pub position_error: f64,
    /// e_ψ of eq. 172 \[rad\], wrapped to (−π, π] (before saturation).
    pub angle_error: f64,
}

/// `sat(x, x̄)` of eq. 170 for x̄ > 0.
pub fn saturate(x: f64, bound: f64) -> f64 {
    x.max(-bound).min(bound)
}

/// End-effector position feedback of eq. 169–172: from the current end-effector position
/// `r_ee`, the object pose `object` and its goal `goal` (all `{W}`), the step Δr and
/// r_ee(t+1). The goal's yaw error is wrapped to (−π, π] (the paper leaves it unwrapped).
/// Errors on non-finite input or an invalid `config`.
pub fn end_effector_step(
    config: &EndEffectorFeedbackConfig,
    directions: &ManipulationDirections,
    r_ee: &Vector3<f64>,
    object: &ObjectPose,
    goal: &ObjectPose,
) -> Result<EndEffectorStep, Error> {
    config.validate()?;
    check_finite("end-effector position r_ee", r_ee.as_slice())?;
    check_finite("object position r_obj", object.position.as_slice())?;
    check_finite("object goal position r_obj^des", goal.position.as_slice())?;
    check_finite("object yaw ψ_obj / ψ_obj^des", &[object.yaw, goal.yaw])?;
    let position_error = (goal.position - object.position).dot(&directions.n1);
    let angle_error = crate::math::wrap_angle(goal.yaw - object.yaw);
    let delta = directions.n1 * saturate(position_error, config.max_position_error)
        + directions.n2 * (config.angle_gain * saturate(angle_error, config.max_angle_error));
    let next_position = r_ee + delta;
    if !next_position.iter().all(|v| v.is_finite()) {
        return Err(Error::NumericalFailure {
            what: "end-effector position step (eq. 169)",
        });
    }
    Ok(EndEffectorStep {
        delta,
        next_position,
        position_error,
        angle_error,
    })
}

/// Reaction-force feed-forward of eq. 177: the force on the end-effector `{W}` \[N\] for a
/// step `delta` (Δr of eq. 170), friction magnitude `friction` f_fric ≥ 0 \[N\] and the
/// contact-keeping reaction `normal_force` f_n \[N\]. With ‖Δr‖ < 1e-9 m (object at its goal,
/// no motion) the friction term is dropped and f_n alone is returned.
pub fn reaction_force(
    delta: &Vector3<f64>,
    friction: f64,
    normal_force: &Vector3<f64>,
) -> Result<Vector3<f64>, Error> {
    check_finite("end-effector step Δr", delta.as_slice())?;
    check_finite("contact reaction f_n", normal_force.as_slice())?;
    if !(friction.is_finite() && friction >= 0.0) {
        return Err(Error::InvalidParameter {
            what: "friction force f_fric (must be finite and >= 0)",
            index: 0,
            value: friction,
        });
    }
    let length = delta.norm();
    if length < 1e-9 {
        return Ok(*normal_force);
    }
    Ok(normal_force - delta * (friction / length))
}

/// The end-effector force as the external wrench of eq. 25 and 29: returns
/// `({W}f_ex, {CoG}p_ee × {CoG}f_ex)` for the force `force_world` \[N\] acting at `p_ee`
/// (CoG frame \[m\]) with the attitude `{W}R_{CoG}`; feed them to the pose setpoint's external
/// force (world) and external torque (CoG).
pub fn external_wrench_feedforward(
    force_world: &Vector3<f64>,
    p_ee: &Vector3<f64>,
    attitude: &Matrix3<f64>,
) -> Result<(Vector3<f64>, Vector3<f64>), Error> {
    check_finite("end-effector force f_ee", force_world.as_slice())?;
    check_finite("end-effector position p_ee (CoG frame)", p_ee.as_slice())?;
    check_finite("attitude {W}R_{CoG}", attitude.as_slice())?;
    let torque = p_ee.cross(&(attitude.transpose() * force_world));
    Ok((*force_world, torque))
}
