//! Momentum-based external wrench observer and object-mass estimation (DRAGON paper, Sec. 4.3,
//! eq. 103–105, Alg. 2, after De Luca and Mattone 2005), and the model update for a grasped
//! point-mass object (Sec. 4.3: m_Σ in eq. 19, I_Σ in eq. 20, p_Fi in eq. 49).
//!
//! For the approximated dynamics of eq. 19–20 (ΔL̇_Ap neglected) the generalized momentum is
//! `P = [m_Σ {W}v; I_Σ {CoG}ω]` and eq. 103 reads `Ṗ = J w + w_ex − N` with
//! `J = diag({W}R_{CoG}, E)`, `N = [m_Σ g; ω × I_Σ ω]`, `g = (0, 0, g)`. The residual of eq. 104,
//!
//! ```text
//! ŵ_ex(t) = K_w [ P(t) − P(t0) − ∫_{t0}^{t} (J w + ŵ_ex − N) dt ],
//! ```
//!
//! obeys `dŵ_ex/dt = K_w (w_ex − ŵ_ex)`: a first-order filter of the true external wrench with
//! time constant `1/K_w` per axis. The estimate has its **force in the world frame** `{W}` (what
//! the feed-forward of eq. 25 needs) and its **torque in the CoG frame** about the CoG (eq. 29).

use nalgebra::{ComplexField, Matrix3, Vector3, Vector6};

use crate::control::pose::RigidState;
use crate::error::check_finite;
use crate::multilink::Kinematics;
use crate::Error;

/// Observer settings (Table 2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObserverConfig {
    /// Diagonal of the observer gain K_w of eq. 104: `[force x, y, z, torque x, y, z]`
    /// \[1/s\]; each entry is the inverse time constant of its axis. Default
    /// `diag(5, 5, 5, 2.5, 2.5, 2.5)` (Table 2).
    pub gain: Vector6<f64>,
}

impl Default for ObserverConfig {
    fn default() -> Self {
        Self {
            gain: Vector6::new(5.0, 5.0, 5.0, 2.5, 2.5, 2.5),
        }
    }
}

impl ObserverConfig {
    /// Checks that every gain is finite and strictly positive (K_w positive definite, eq. 104).
    pub fn validate(&self) -> Result<(), Error> {
        for (index, k) in self.gain.iter().enumerate() {
            if !k.is_finite() || *k <= 0.0 {
                return Err(Error::InvalidParameter {
                    what: "observer gain K_w (must be finite and > 0)",
                    index,
                    value: *k,
                });
            }
        }
        Ok(())
    }
}

/// State of the last sample: velocities, attitude and the model weight (the momentum is
/// recomputed with the current model so that a model update, e.g. a grasped object, does not
/// create a jump in P).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Sample {
    velocity: Vector3<f64>,
    angular_velocity: Vector3<f64>,
    attitude: Matrix3<f64>,
    mass: f64,
    gravity: f64,
}

/// Momentum-based external wrench observer of eq. 103–104.
///
/// Discretisation: between two updates the applied wrench (CoG frame) is held constant (zero-order
/// hold, as the actuators hold a command); `∫ J w dt` is integrated exactly for a constant body
/// rate equal to the mean of the two ω samples (`{W}R_{CoG}(t_{k−1}) Γ(ω̄ dt) f dt`), `∫ N dt` by
/// the trapezoidal rule, and the filter `ṙ = K_w (w_ex − r)`
/// is integrated exactly (`r ← e^{−K_w dt} r + (1 − e^{−K_w dt}) ŵ_step`) with the step's
/// momentum-balance estimate `ŵ_step = (ΔP − ∫(J w − N) dt) / dt`. No acceleration is needed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExternalWrenchObserver {
    config: ObserverConfig,
    previous: Option<Sample>,
    estimate: Vector6<f64>,
}

impl ExternalWrenchObserver {
    /// New observer with estimate zero; errors if the gains are not positive and finite.
    pub fn new(config: ObserverConfig) -> Result<Self, Error> {
        config.validate()?;
        Ok(Self {
            config,
            previous: None,
            estimate: Vector6::zeros(),
        })
    }

    /// The settings.
    pub fn config(&self) -> &ObserverConfig {
        &self.config
    }

    /// Forgets the last sample and sets the estimate to zero (t0 of eq. 104 is the next update).
    pub fn reset(&mut self) {
        self.previous = None;
        self.estimate = Vector6::zeros();
    }

    /// Last estimate ŵ_ex of eq. 104: `[{W}f_ex (N); {CoG}τ_ex (N m)]`.
    pub fn estimate(&self) -> Vector6<f64> {
        self.estimate
    }

    /// Force part of the last estimate expressed in the CoG frame, `{W}R_{CoG}ᵀ {W}f_ex` \[N\].
    pub fn force_in_cog(&self, attitude: &Matrix3<f64>) -> Vector3<f64> {
        attitude.transpose() * self.estimate.fixed_rows::<3>(0)
    }

    /// One observer step with the model of `kin` (m_Σ, I_Σ); see [`Self::update`].
    pub fn update_with_kinematics<const N: usize>(
        &mut self,
        kin: &Kinematics<N>,
        state: &RigidState,
        applied_wrench: &Vector6<f64>,
        gravity: f64,
        dt: f64,
    ) -> Result<Vector6<f64>, Error> {
        self.update(
            kin.total_mass,
            &kin.inertia,
            state,
            applied_wrench,
            gravity,
            dt,
        )
    }

    /// One step of eq. 104.
    ///
    /// * `mass` m_Σ \[kg\] (> 0) and `inertia` I_Σ about the CoG in CoG axes \[kg m²\] (eq. 19–20);
    /// * `state`: CoG velocity in `{W}`, attitude `{W}R_{CoG}`, angular velocity in `{CoG}`;
    /// * `applied_wrench`: the rotor wrench w `[{CoG}f; {CoG}τ]` (eq. 3, CoG frame) that acted
    ///   since the previous update (measured/estimated thrust if available, else the command);
    /// * `gravity` g \[m/s²\] (≥ 0, gravity is `−m_Σ (0, 0, g)` in `{W}`); `dt` \[s\] (> 0): time
    ///   since the previous update.
    ///
    /// When m_Σ·g differs from the previous update (the model was updated, e.g. by Alg. 2 with a
    /// grasped object), the force estimate's z component is shifted by the change of the model
    /// weight, so that `ŵ_ex,z − m_Σ g` (external plus model gravity force) stays continuous.
    ///
    /// The first update after [`Self::new`] or [`Self::reset`] only records the sample (t0) and
    /// returns zero. Returns ŵ_ex `[{W}f_ex; {CoG}τ_ex]`. Non-finite input, m_Σ ≤ 0 or dt ≤ 0 is
    /// an error and leaves the observer unchanged.
    pub fn update(
        &mut self,
        mass: f64,
        inertia: &Matrix3<f64>,
        state: &RigidState,
        applied_wrench: &Vector6<f64>,
        gravity: f64,
        dt: f64,
    ) -> Result<Vector6<f64>, Error> {
        crate::error::check_positive("observer mass m_Σ", 0, mass)?;
        crate::error::check_positive("observer time step dt", 0, dt)?;
        if !gravity.is_finite() || gravity < 0.0 {
            return Err(Error::InvalidParameter {
                what: "observer gravity g (must be finite and >= 0)",
                index: 0,
                value: gravity,
            });
        }
        check_finite("observer inertia I_Σ", inertia.as_slice())?;
        check_finite("observer velocity", state.velocity.as_slice())?;
        check_finite(
            "observer angular velocity",
            state.angular_velocity.as_slice(),
        )?;
        check_finite("observer attitude", state.attitude.as_slice())?;
        check_finite("observer applied wrench", applied_wrench.as_slice())?;

        let current = Sample {
            velocity: state.velocity,
            angular_velocity: state.angular_velocity,
            attitude: state.attitude,
            mass,
            gravity,
        };
        let Some(prev) = self.previous else {
            self.previous = Some(current);
            self.estimate = Vector6::zeros();
            return Ok(self.estimate);
        };

        let force = applied_wrench.fixed_rows::<3>(0).into_owned();
        let torque = applied_wrench.fixed_rows::<3>(3).into_owned();
        let weight = Vector3::new(0.0, 0.0, mass * gravity);
        // ∫ (J w − N) dt with w held: the rotor force turns with the body, integrated for a
        // constant rate ω̄ (mean of the two samples) over the step; N by the trapezoidal rule.
        let mean_rate = (prev.angular_velocity + current.angular_velocity) * 0.5;
        let lin_int = (prev.attitude * rotation_integral(&(mean_rate * dt)) * force - weight) * dt;
        let coriolis = |w: &Vector3<f64>| w.cross(&(inertia * w));
        let ang_int = (torque
            - (coriolis(&prev.angular_velocity) + coriolis(&current.angular_velocity)) * 0.5)
            * dt;
        let dp_lin = (current.velocity - prev.velocity) * mass;
        let dp_ang = inertia * (current.angular_velocity - prev.angular_velocity);
        let mut step = Vector6::zeros();
        step.fixed_rows_mut::<3>(0)
            .copy_from(&((dp_lin - lin_int) / dt));
        step.fixed_rows_mut::<3>(3)
            .copy_from(&((dp_ang - ang_int) / dt));

        // A model update (e.g. Alg. 2 adding the grasped object) moves the weight of the added
        // mass from the external estimate into the model: shift the filter state with it so
        // that the estimate plus the model stays continuous.
        let mut next = self.estimate;
        if let Some(fz) = next.get_mut(2) {
            *fz += mass * gravity - prev.mass * prev.gravity;
        }
        for ((r, k), s) in next
            .iter_mut()
            .zip(self.config.gain.iter())
            .zip(step.iter())
        {
            let a = ComplexField::exp(-k * dt);
            *r = a * *r + (1.0 - a) * s;
        }
        if !next.iter().all(|v| v.is_finite()) {
            return Err(Error::NumericalFailure {
                what: "external wrench observer",
            });
        }
        self.estimate = next;
        self.previous = Some(current);
        Ok(next)
    }
}

/// `Γ(φ) = (1/dt) ∫_0^dt exp([φ×] s/dt) ds = E + (1 − cos|φ|)/|φ|² [φ×] + (|φ| − sin|φ|)/|φ|³ [φ×]²`,
/// the mean rotation over a step that turns by the rotation vector φ (series for small |φ|).
fn rotation_integral(phi: &Vector3<f64>) -> Matrix3<f64> {
    let t2 = phi.norm_squared();
    let (a, b) = if t2 < 1e-6 {
        (0.5 - t2 / 24.0, 1.0 / 6.0 - t2 / 120.0)
    } else {
        let t = crate::math::sqrt(t2);
        let (sin, cos) = crate::math::libm_sincos(t);
        ((1.0 - cos) / t2, (t - sin) / (t2 * t))
    };
    let k = crate::math::skew(phi);
    Matrix3::identity() + k * a + k * k * b
}

/// Settings of the object-mass estimation of Alg. 2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassEstimatorConfig {
    /// Estimation window t_max after contact \[s\]; default 1 s (Table 2).
    pub window: f64,
    /// Gravity g \[m/s²\]; default 9.80665 (standard gravity).
    pub gravity: f64,
}

impl Default for MassEstimatorConfig {
    fn default() -> Self {
        Self {
            window: 1.0,
            gravity: crate::multilink::quad::STANDARD_GRAVITY,
        }
    }
}

/// Object-mass estimation of eq. 105 and Alg. 2.
///
/// From contact (`start`) for t_max seconds, each observer estimate gives
/// `m̂_obj = −{W}f_ex,z / g + m_model` — the minus sign because the observer's force is in `{W}`
/// with z up, so a hanging object pulls with `f_ex,z = −m_obj g`; eq. 105 as printed,
/// `ŵ_ex(3)/g`, leaves this sign to the convention for g — where `m_model` is the object mass
/// already added to the observer's model (0 if the model has not been updated; the observer
/// shifts its estimate by the added weight, see [`ExternalWrenchObserver::update`], so the sum
/// stays continuous). As in Alg. 2 the estimator keeps the largest
/// value m_max (the first-order observer approaches the true value from below), which the caller
/// may push into the model whenever it grows ([`Self::running_max`]); after t_max the result is
/// final. In the noise-free case the result is low by `e^{−K_w,z t_max}` (0.67 % with Table 2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassEstimator {
    config: MassEstimatorConfig,
    start: Option<f64>,
    max: f64,
    done: Option<f64>,
}

impl MassEstimator {
    /// New idle estimator; errors if t_max or g is not finite and > 0.
    pub fn new(config: MassEstimatorConfig) -> Result<Self, Error> {
        crate::error::check_positive("mass estimation window t_max", 0, config.window)?;
        crate::error::check_positive("mass estimation gravity g", 0, config.gravity)?;
        Ok(Self {
            config,
            start: None,
            max: 0.0,
            done: None,
        })
    }

    /// Starts a window at contact time `time` \[s\] (Alg. 2: t ← 0, m_max ← 0).
    pub fn start(&mut self, time: f64) -> Result<(), Error> {
        check_finite("mass estimation start time", &[time])?;
        self.start = Some(time);
        self.max = 0.0;
        self.done = None;
        Ok(())
    }

    /// Largest estimate so far, m_max \[kg\] (Alg. 2).
    pub fn running_max(&self) -> f64 {
        self.max
    }

    /// Final estimate if the window is over.
    pub fn result(&self) -> Option<f64> {
        self.done
    }

    /// Feeds one estimate: `time` \[s\], `external_force_z` the z component of the observer's
    /// `{W}f_ex` \[N\], `mass_in_model` the object mass already in the observer's model \[kg\].
    /// Returns `Some(m_max)` once `time ≥ start + t_max` (and afterwards), `None` while
    /// estimating or before [`Self::start`]. Non-finite input is an error.
    pub fn update(
        &mut self,
        time: f64,
        external_force_z: f64,
        mass_in_model: f64,
    ) -> Result<Option<f64>, Error> {
        check_finite(
            "mass estimation input (time, f_z, model mass)",
            &[time, external_force_z, mass_in_model],
        )?;
        if self.done.is_some() {
            return Ok(self.done);
        }
        let Some(start) = self.start else {
            return Ok(None);
        };
        if time < start {
            return Ok(None);
        }
        let m = -external_force_z / self.config.gravity + mass_in_model;
        if !m.is_finite() {
            return Err(Error::NumericalFailure {
                what: "object mass estimate (f_z / g overflows)",
            });
        }
        if m > self.max {
            self.max = m;
        }
        if time - start >= self.config.window {
            self.done = Some(self.max);
        }
        Ok(self.done)
    }
}

/// Mass properties of the robot with (or without) a grasped point-mass object (Sec. 4.3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObjectModelUpdate {
    /// New total mass m_Σ \[kg\] (eq. 19).
    pub total_mass: f64,
    /// Position of the new CoG in the old CoG frame \[m\]; the axes do not change. New rotor
    /// positions are `p_Fi − cog_shift` ([`shift_positions`], eq. 49).
    pub cog_shift: Vector3<f64>,
    /// New I_Σ about the new CoG in CoG axes \[kg m²\] (eq. 20).
    pub inertia: Matrix3<f64>,
}

fn point_inertia(mass: f64, r: &Vector3<f64>) -> Matrix3<f64> {
    (Matrix3::identity() * r.norm_squared() - r * r.transpose()) * mass
}

fn check_mass_inputs(
    mass: f64,
    inertia: &Matrix3<f64>,
    object_mass: f64,
    object_position: &Vector3<f64>,
) -> Result<(), Error> {
    crate::error::check_positive("robot mass m_Σ", 0, mass)?;
    crate::error::check_positive("object mass", 0, object_mass)?;
    check_finite("robot inertia I_Σ", inertia.as_slice())?;
    check_finite("object position", object_position.as_slice())
}

/// Adds a point-mass object of `object_mass` \[kg\] at `object_position` (CoG frame \[m\]) to a
/// robot of mass `mass` and inertia `inertia` about its CoG (CoG axes): new m_Σ, the CoG shift
/// `c = m_o p / (m + m_o)` and, by the parallel-axis theorem,
/// `I' = I + m (|c|² E − c cᵀ) + m_o (|p − c|² E − (p − c)(p − c)ᵀ)`.
pub fn add_point_mass(
    mass: f64,
    inertia: &Matrix3<f64>,
    object_mass: f64,
    object_position: &Vector3<f64>,
) -> Result<ObjectModelUpdate, Error> {
    check_mass_inputs(mass, inertia, object_mass, object_position)?;
    let total = mass + object_mass;
    let shift = object_position * (object_mass / total);
    let inertia = inertia
        + point_inertia(mass, &shift)
        + point_inertia(object_mass, &(object_position - shift));
    finite_update(ObjectModelUpdate {
        total_mass: total,
        cog_shift: shift,
        inertia,
    })
}

/// The update if every number of it is finite (huge finite inputs can overflow), else
/// [`Error::NumericalFailure`].
fn finite_update(update: ObjectModelUpdate) -> Result<ObjectModelUpdate, Error> {
    let finite = update.total_mass.is_finite()
        && update.cog_shift.iter().all(|v| v.is_finite())
        && update.inertia.iter().all(|v| v.is_finite());
    if finite {
        Ok(update)
    } else {
        Err(Error::NumericalFailure {
            what: "object model update (an input too large: the mass properties overflow)",
        })
    }
}

/// Removes (releases) a point-mass object of `object_mass` \[kg\] at `object_position` given in
/// the CoG frame of the robot *with* the object (mass `mass`, inertia `inertia` about that CoG):
/// the inverse of [`add_point_mass`]. Errors if the object is not lighter than `mass`.
pub fn remove_point_mass(
    mass: f64,
    inertia: &Matrix3<f64>,
    object_mass: f64,
    object_position: &Vector3<f64>,
) -> Result<ObjectModelUpdate, Error> {
    check_mass_inputs(mass, inertia, object_mass, object_position)?;
    let rest = mass - object_mass;
    if rest <= 0.0 || !rest.is_finite() {
        return Err(Error::InvalidParameter {
            what: "object mass (must be below the total mass)",
            index: 0,
            value: object_mass,
        });
    }
    let shift = object_position * (-object_mass / rest);
    let inertia =
        inertia - point_inertia(object_mass, object_position) - point_inertia(rest, &shift);
    finite_update(ObjectModelUpdate {
        total_mass: rest,
        cog_shift: shift,
        inertia,
    })
}

/// Positions (e.g. the rotor positions p_Fi of eq. 49) re-expressed relative to a CoG moved by
/// `shift` (same axes): `p − shift`.
pub fn shift_positions<const N: usize>(
    positions: &[Vector3<f64>; N],
    shift: &Vector3<f64>,
) -> [Vector3<f64>; N] {
    let mut out = *positions;
    for p in out.iter_mut() {
        *p -= shift;
    }
    out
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
    use crate::math::skew;

    /// Robot of point masses, for an independent inertia computation.
    fn points() -> [(f64, Vector3<f64>); 4] {
        [
            (1.2, Vector3::new(0.3, 0.1, -0.05)),
            (2.0, Vector3::new(-0.2, 0.25, 0.02)),
            (0.7, Vector3::new(0.05, -0.4, 0.1)),
            (1.5, Vector3::new(-0.1, -0.1, -0.08)),
        ]
    }

    fn props(pts: &[(f64, Vector3<f64>)]) -> (f64, Vector3<f64>, Matrix3<f64>) {
        let m: f64 = pts.iter().map(|p| p.0).sum();
        let c = pts.iter().fold(Vector3::zeros(), |a, p| a + p.1 * p.0) / m;
        let i = pts.iter().fold(Matrix3::zeros(), |a, p| {
            let r = p.1 - c;
            a - skew(&r) * skew(&r) * p.0
        });
        (m, c, i)
    }

    #[test]
    fn point_mass_update_matches_direct_sum_and_removal_inverts_it() {
        let pts = points();
        let (m, c, i) = props(&pts);
        let obj = (0.32, Vector3::new(0.15, -0.05, -0.2));
        let mut all = std::vec::Vec::from(pts);
        all.push(obj);
        let (m2, c2, i2) = props(&all);
        let up = add_point_mass(m, &i, obj.0, &(obj.1 - c)).unwrap();
        assert!((up.total_mass - m2).abs() < 1e-14);
        assert!((up.cog_shift - (c2 - c)).norm() < 1e-14);
        assert!((up.inertia - i2).norm() < 1e-13);
        let back = remove_point_mass(m2, &i2, obj.0, &(obj.1 - c2)).unwrap();
        assert!((back.total_mass - m).abs() < 1e-14);
        assert!((back.cog_shift - (c - c2)).norm() < 1e-14);
        assert!((back.inertia - i).norm() < 1e-13);
        let shifted = shift_positions(&[obj.1 - c], &up.cog_shift);
        assert!((shifted[0] - (obj.1 - c2)).norm() < 1e-14);
        assert!(remove_point_mass(0.3, &i, 0.32, &obj.1).is_err());
        assert!(add_point_mass(m, &i, f64::NAN, &obj.1).is_err());
    }

    #[test]
    fn a_model_mass_update_moves_the_weight_between_model_and_estimate_at_once() {
        // Truly m = 2 kg at rest, hover force m g. The model is raised to m + δ: relative to the
        // new model an external force +δ g must hold the body, and the estimate shows it at once.
        let (m, d, g, dt) = (2.0, 0.3, 9.8, 0.025);
        let i = Matrix3::from_diagonal(&Vector3::new(0.1, 0.2, 0.3));
        let s = RigidState::default();
        let w = Vector6::new(0.0, 0.0, m * g, 0.0, 0.0, 0.0);
        let mut obs = ExternalWrenchObserver::new(ObserverConfig::default()).unwrap();
        obs.update(m, &i, &s, &w, g, dt).unwrap();
        assert!(obs.update(m, &i, &s, &w, g, dt).unwrap().norm() < 1e-12);
        for _ in 0..5 {
            let e = obs.update(m + d, &i, &s, &w, g, dt).unwrap();
            assert!((e - Vector6::new(0.0, 0.0, d * g, 0.0, 0.0, 0.0)).norm() < 1e-12);
        }
        // The force in the CoG frame of a body turned by π about x flips z.
        let r = crate::math::rot_x(core::f64::consts::PI);
        assert!((obs.force_in_cog(&r).z + d * g).abs() < 1e-12);
        obs.reset();
        assert_eq!(obs.estimate(), Vector6::zeros());
    }

    #[test]
    fn bad_input_is_refused_and_leaves_the_observer_unchanged() {
        let mut bad = ObserverConfig::default();
        bad.gain[4] = 0.0;
        assert!(ExternalWrenchObserver::new(bad).is_err());
        let mut obs = ExternalWrenchObserver::new(ObserverConfig::default()).unwrap();
        let s = RigidState::default();
        let w = Vector6::new(0.0, 0.0, 9.80665, 0.0, 0.0, 0.0);
        let i = Matrix3::identity();
        obs.update(1.0, &i, &s, &w, 9.80665, 0.01).unwrap();
        let mut nan_state = s;
        nan_state.angular_velocity.y = f64::NAN;
        assert!(obs.update(1.0, &i, &nan_state, &w, 9.80665, 0.01).is_err());
        let mut nan_w = w;
        nan_w[5] = f64::INFINITY;
        assert!(obs.update(1.0, &i, &s, &nan_w, 9.80665, 0.01).is_err());
        assert!(obs.update(1.0, &i, &s, &w, 9.80665, 0.0).is_err());
        assert!(obs.update(-1.0, &i, &s, &w, 9.80665, 0.01).is_err());
        assert!(obs.update(1.0, &i, &s, &w, f64::NAN, 0.01).is_err());
        // Still consistent: hovering at rest, the estimate stays zero.
        let e = obs.update(1.0, &i, &s, &w, 9.80665, 0.01).unwrap();
        assert!(e.norm() < 1e-12);
        let mut est = MassEstimator::new(MassEstimatorConfig::default()).unwrap();
        assert!(est.update(f64::NAN, 0.0, 0.0).is_err());
        assert_eq!(est.update(0.0, -1.0, 0.0).unwrap(), None);
        assert!(MassEstimator::new(MassEstimatorConfig {
            window: 0.0,
            ..Default::default()
        })
        .is_err());
    }
}
