//! Full-pose control of the composite CoG: the conventional PID / SO(3) controller of the DRAGON
//! paper (Sec. 3.1.1, eq. 23–30) and the splitted controller (Sec. 3.2, eq. 40–44).
//!
//! # What is computed
//!
//! Translation (eq. 23–25), with `R = {W}R_{CoG}`, `e_r = r^des − r`, `ė_r = v^des − v` (world):
//!
//! ```text
//! f^des = m_Σ Rᵀ sat(K_f,p e_r + K_f,i ∫e_r + K_f,d ė_r) + Rᵀ f_ff,   f_ff = m_Σ g e_z − Σ f_ex
//! ```
//!
//! Rotation (eq. 26–29) with the geometric SO(3) errors of Lee, Leok and McClamroch (2010):
//!
//! ```text
//! e_R = ½ (R_desᵀ R − Rᵀ R_des)^∨,   e_ω = ω − Rᵀ R_des ω_des                       (Lee's signs)
//! τ^des = I_Σ sat(−K_τ,p e_R − K_τ,i ∫e_R − K_τ,d e_ω) + ω × I_Σ ω + τ_ff,   τ_ff = −Σ(τ_ex + p_ex × f_ex)
//! ```
//!
//! The paper's eq. 27–28 define the same errors with the opposite sign (`e_R^paper = −e_R`,
//! `e_ω^paper = −e_ω`) so that eq. 26 carries `+K` gains; both write the same torque. The public
//! helpers [`attitude_error`] and [`angular_velocity_error`] return Lee's signs; internally the PID
//! acts on the paper's signs (`−e_R`, `−e_ω`), so that every PID axis, translational or rotational,
//! is "gain × (desired − actual)" and the integrator [`PoseController::attitude_integral`] holds
//! `∫(−e_R) dt`.
//!
//! Splitted control (eq. 40–44): the *truncated* wrench drops the D terms and `ω × I_Σ ω`:
//!
//! ```text
//! f_tr = m_Σ Rᵀ sat(K_f,p e_r + K_f,i ∫e_r) + Rᵀ f_ff        (eq. 41)
//! τ_tr = I_Σ sat(−K_τ,p e_R − K_τ,i ∫e_R) + τ_ff             (eq. 43)
//! ```
//!
//! and the full wrench (eq. 40, 42) is the same as the conventional one (eq. 30). When no limit is
//! active, `full − truncated` is exactly `[m_Σ Rᵀ K_f,d ė_r ; −I_Σ K_τ,d e_ω + ω × I_Σ ω]`.
//!
//! # Limits
//!
//! `sat(·)` is the per-axis PID of the source controller (`control_paper_code.pid` in
//! `data/dragon_quad.json`): the P error is clamped to `limit_err_p`, each of the P, I and D terms
//! to its own limit and their sum to `limit_sum`. The limits are in acceleration units (m/s²,
//! rad/s²), i.e. they bound the PID output *before* it is multiplied by m_Σ or I_Σ. Translation
//! axes are the world x, y, z axes; rotation axes are the CoG-frame roll, pitch, yaw axes.
//!
//! Anti-windup: the integral of each axis is clamped so that `|K_i ∫e| ≤ limit_i`, and it is not
//! integrated at all while the axis' total (full) output is at `limit_sum` in the direction of its
//! error (conditional integration). In the splitted mode the truncated output is
//! `sat_sum(P + I)` and the full output `sat_sum(P + I + D)`, each within `limit_sum`.

use nalgebra::{Matrix3, SymmetricEigen, Vector3, Vector6};

use crate::error::check_finite;
use crate::math::vee;
use crate::Error;

/// Tolerance on `‖RᵀR − I‖_F` and on `|det R − 1|` for an attitude matrix to be accepted as a
/// rotation \[-\]. Loose enough for an estimator's slightly drifting matrix or one converted from
/// `f32` (≈ 1e-7), tight enough to catch a wrong input (a scaled or non-orthogonal matrix).
pub const ROTATION_TOLERANCE: f64 = 1e-4;

/// Relative tolerance on the asymmetry `‖I − Iᵀ‖_F / ‖I‖_F` of an inertia tensor \[-\].
pub const INERTIA_SYMMETRY_TOLERANCE: f64 = 1e-9;

/// Position error e_r = r^des − r (eq. 24), world frame \[m\].
pub fn position_error(position: &Vector3<f64>, position_des: &Vector3<f64>) -> Vector3<f64> {
    position_des - position
}

/// Attitude error on SO(3), `e_R = ½ (R_desᵀ R − Rᵀ R_des)^∨` in the CoG frame \[-\] (Lee et al.
/// 2010; eq. 27 of the DRAGON paper with the opposite sign).
///
/// `attitude` is `R = {W}R_{CoG}`, `attitude_des` is `R_des`. For `R = R_des Exp(α a)` (a unit
/// axis, α an angle) this is `sin(α) a`: equal to the rotation vector `α a` to first order, and
/// zero only at `R = R_des` or at a half-turn.
pub fn attitude_error(attitude: &Matrix3<f64>, attitude_des: &Matrix3<f64>) -> Vector3<f64> {
    let m = attitude_des.transpose() * attitude - attitude.transpose() * attitude_des;
    // `vee` returns the vee of the skew part, ½(M − Mᵀ)^∨, which is M^∨ for a skew M.
    vee(&m) * 0.5
}

/// Angular-velocity error `e_ω = ω − Rᵀ R_des ω_des` in the CoG frame \[rad/s\] (Lee et al. 2010;
/// eq. 28 of the DRAGON paper with the opposite sign). `angular_velocity` is `{CoG}ω`,
/// `angular_velocity_des` is the desired angular velocity in the desired frame.
pub fn angular_velocity_error(
    attitude: &Matrix3<f64>,
    angular_velocity: &Vector3<f64>,
    attitude_des: &Matrix3<f64>,
    angular_velocity_des: &Vector3<f64>,
) -> Vector3<f64> {
    angular_velocity - attitude.transpose() * (attitude_des * angular_velocity_des)
}

/// Limits of one group of three PID axes (translation x, y, z in the world frame, or rotation
/// roll, pitch, yaw in the CoG frame). A limit of `f64::INFINITY` means "no limit". All limits
/// must be > 0 (and not NaN). `Default` is "no limit" on every axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PidLimits {
    /// Clamp `limit_err_p` on the error entering the P and I terms \[m or rad\], default ∞.
    pub error_p: Vector3<f64>,
    /// Clamp `limit_p` on the P term \[m/s² or rad/s²\], default ∞.
    pub p: Vector3<f64>,
    /// Clamp `limit_i` on the I term (the integral is clamped so that `|K_i ∫e| ≤ limit_i`)
    /// \[m/s² or rad/s²\], default ∞.
    pub i: Vector3<f64>,
    /// Clamp `limit_d` on the D term \[m/s² or rad/s²\], default ∞.
    pub d: Vector3<f64>,
    /// Clamp `limit_sum` on the sum P + I + D (and P + I for the truncated output)
    /// \[m/s² or rad/s²\], default ∞.
    pub sum: Vector3<f64>,
}

impl Default for PidLimits {
    fn default() -> Self {
        let inf = Vector3::repeat(f64::INFINITY);
        Self {
            error_p: inf,
            p: inf,
            i: inf,
            d: inf,
            sum: inf,
        }
    }
}

impl PidLimits {
    /// Translation limits of the source controller (`control_paper_code.pid` xy and z):
    /// xy: `limit_p = limit_i = limit_d = limit_sum = 10` m/s², no error clamp;
    /// z: `limit_err_p = 1.0` m, `limit_p = limit_i = limit_d = 20` m/s², `limit_sum = 28` m/s².
    pub fn dragon_position() -> Self {
        Self {
            error_p: Vector3::new(f64::INFINITY, f64::INFINITY, 1.0),
            p: Vector3::new(10.0, 10.0, 20.0),
            i: Vector3::new(10.0, 10.0, 20.0),
            d: Vector3::new(10.0, 10.0, 20.0),
            sum: Vector3::new(10.0, 10.0, 28.0),
        }
    }

    /// Rotation limits of the source controller (`control_paper_code.pid` roll_pitch and yaw):
    /// roll, pitch: `limit_p = limit_i = limit_d = limit_sum = 10` rad/s², no error clamp;
    /// yaw: `limit_err_p = 0.4` rad, `limit_sum = 10` rad/s². The source sets no yaw P/I/D term
    /// limits (its code default is 1e6, i.e. none): they are ∞ here.
    pub fn dragon_attitude() -> Self {
        Self {
            error_p: Vector3::new(f64::INFINITY, f64::INFINITY, 0.4),
            p: Vector3::new(10.0, 10.0, f64::INFINITY),
            i: Vector3::new(10.0, 10.0, f64::INFINITY),
            d: Vector3::new(10.0, 10.0, f64::INFINITY),
            sum: Vector3::new(10.0, 10.0, 10.0),
        }
    }

    /// Checks every limit is > 0 and not NaN (∞ allowed).
    pub fn validate(&self, what: &'static str) -> Result<(), Error> {
        for v in [&self.error_p, &self.p, &self.i, &self.d, &self.sum] {
            for (index, &l) in v.iter().enumerate() {
                if l.is_nan() || l <= 0.0 {
                    return Err(Error::InvalidParameter {
                        what,
                        index,
                        value: l,
                    });
                }
            }
        }
        Ok(())
    }
}

/// Gains and limits of the pose controller (eq. 23, 26; DRAGON paper Table 2). Gains are the
/// diagonals of the diagonal gain matrices, all finite and ≥ 0. Translational gains act on world
/// axes x, y, z; rotational gains on CoG-frame roll, pitch, yaw.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseGains {
    /// K_f,p: position P gain \[1/s²\], default diag(3.6, 3.6, 2.8) (Table 2).
    pub kf_p: Vector3<f64>,
    /// K_f,i: position I gain \[1/s³\], default diag(0.03, 0.03, 1.2) (Table 2).
    pub kf_i: Vector3<f64>,
    /// K_f,d: position D gain \[1/s\], default diag(4, 4, 2.8) (Table 2).
    pub kf_d: Vector3<f64>,
    /// K_τ,p: attitude P gain \[1/s²\], default diag(15, 15, 10) (Table 2).
    pub ktau_p: Vector3<f64>,
    /// K_τ,i: attitude I gain \[1/s³\], default diag(0.3, 0.3, 0.1) (Table 2; the source
    /// controller's branch used 0.3 for yaw).
    pub ktau_i: Vector3<f64>,
    /// K_τ,d: attitude D gain \[1/s\], default 5·I (Table 2).
    pub ktau_d: Vector3<f64>,
    /// Limits of the translational PID in m and m/s², default [`PidLimits::dragon_position`].
    pub position_limits: PidLimits,
    /// Limits of the rotational PID in rad and rad/s², default [`PidLimits::dragon_attitude`].
    pub attitude_limits: PidLimits,
}

impl Default for PoseGains {
    fn default() -> Self {
        Self {
            kf_p: Vector3::new(3.6, 3.6, 2.8),
            kf_i: Vector3::new(0.03, 0.03, 1.2),
            kf_d: Vector3::new(4.0, 4.0, 2.8),
            ktau_p: Vector3::new(15.0, 15.0, 10.0),
            ktau_i: Vector3::new(0.3, 0.3, 0.1),
            ktau_d: Vector3::new(5.0, 5.0, 5.0),
            position_limits: PidLimits::dragon_position(),
            attitude_limits: PidLimits::dragon_attitude(),
        }
    }
}

impl PoseGains {
    /// Table 2 gains without any limit (every [`PidLimits`] field ∞): the linear controller of
    /// eq. 23, 26 and 40–43 exactly.
    pub fn unlimited() -> Self {
        Self {
            position_limits: PidLimits::default(),
            attitude_limits: PidLimits::default(),
            ..Self::default()
        }
    }

    /// Checks every gain is finite and ≥ 0 and every limit > 0.
    pub fn validate(&self) -> Result<(), Error> {
        let groups: [(&'static str, &Vector3<f64>); 6] = [
            ("pose gain K_f,p: must be finite and >= 0", &self.kf_p),
            ("pose gain K_f,i: must be finite and >= 0", &self.kf_i),
            ("pose gain K_f,d: must be finite and >= 0", &self.kf_d),
            ("pose gain K_tau,p: must be finite and >= 0", &self.ktau_p),
            ("pose gain K_tau,i: must be finite and >= 0", &self.ktau_i),
            ("pose gain K_tau,d: must be finite and >= 0", &self.ktau_d),
        ];
        for (what, v) in groups {
            for (index, &k) in v.iter().enumerate() {
                if !(k.is_finite() && k >= 0.0) {
                    return Err(Error::InvalidParameter {
                        what,
                        index,
                        value: k,
                    });
                }
            }
        }
        self.position_limits
            .validate("position PID limit: must be > 0")?;
        self.attitude_limits
            .validate("attitude PID limit: must be > 0")?;
        Ok(())
    }
}

/// Measured rigid-body state of the composite CoG frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidState {
    /// CoG position `{W}r_{CoG}` in the world frame \[m\].
    pub position: Vector3<f64>,
    /// CoG velocity `{W}ṙ_{CoG}` in the world frame \[m/s\].
    pub velocity: Vector3<f64>,
    /// Attitude `R = {W}R_{CoG}` (maps CoG-frame vectors to the world frame) \[-\].
    pub attitude: Matrix3<f64>,
    /// Angular velocity `{CoG}ω` in the CoG frame \[rad/s\].
    pub angular_velocity: Vector3<f64>,
}

impl Default for RigidState {
    /// At the origin, level, at rest.
    fn default() -> Self {
        Self {
            position: Vector3::zeros(),
            velocity: Vector3::zeros(),
            attitude: Matrix3::identity(),
            angular_velocity: Vector3::zeros(),
        }
    }
}

/// Desired CoG pose and twist with the feed-forward external wrench of eq. 25 and 29.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseSetpoint {
    /// Desired CoG position `r^des` in the world frame \[m\], default 0.
    pub position: Vector3<f64>,
    /// Desired CoG velocity `v^des` in the world frame \[m/s\], default 0.
    pub velocity: Vector3<f64>,
    /// Desired attitude `R_des = {W}R_{CoG}^des` \[-\], default identity.
    pub attitude: Matrix3<f64>,
    /// Desired angular velocity `ω_des` in the desired frame \[rad/s\], default 0.
    pub angular_velocity: Vector3<f64>,
    /// Sum of the external forces `Σ {W}f_ex` acting on the robot, world frame \[N\], default 0
    /// (eq. 25).
    pub external_force_world: Vector3<f64>,
    /// Sum of the external moments about the CoG, `Σ ({CoG}τ_ex + {CoG}p_ex × {CoG}f_ex)`, in the
    /// CoG frame \[N m\], default 0 (eq. 29).
    pub external_torque_cog: Vector3<f64>,
}

impl Default for PoseSetpoint {
    fn default() -> Self {
        Self {
            position: Vector3::zeros(),
            velocity: Vector3::zeros(),
            attitude: Matrix3::identity(),
            angular_velocity: Vector3::zeros(),
            external_force_world: Vector3::zeros(),
            external_torque_cog: Vector3::zeros(),
        }
    }
}

/// Which pose control law fills [`DesiredWrench::truncated`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ControlMode {
    /// Conventional control (eq. 23–30, Zhao et al. 2021): a single wrench, `truncated == full`.
    Conventional,
    /// Splitted control (eq. 40–44): the truncated wrench has no D terms and no `ω × I_Σ ω`.
    #[default]
    Splitted,
}

/// Output of [`PoseController::update`]. Wrenches are `[force ; torque]` in the CoG frame, the
/// torque about the CoG, in \[N\] and \[N m\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DesiredWrench {
    /// Full desired wrench `w^des` (eq. 30 = eq. 40 + 42).
    pub full: Vector6<f64>,
    /// Truncated desired wrench `w_tr^des` (eq. 41 + 43, eq. 44); equals `full` in
    /// [`ControlMode::Conventional`].
    pub truncated: Vector6<f64>,
    /// The external force `Rᵀ Σ {W}f_ex` in the CoG frame \[N\], whose moment is in τ_ff; needed by
    /// the allocator's ∂w/∂φ term (Sec. 3.5.1).
    pub external_force_cog: Vector3<f64>,
    /// Position error e_r (eq. 24), world frame \[m\].
    pub position_error: Vector3<f64>,
    /// Attitude error e_R in Lee's sign ([`attitude_error`]), CoG frame \[-\].
    pub attitude_error: Vector3<f64>,
    /// Any error clamp, term limit, sum limit or integrator limit was active this step.
    pub saturated: bool,
    /// Per-axis saturation `[x, y, z, roll, pitch, yaw]`.
    pub saturated_axes: [bool; 6],
}

/// The pose controller: gains, mode and the integrator state. All storage is in `self`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseController {
    gains: PoseGains,
    mode: ControlMode,
    /// ∫ e_r dt of the clamped position error, world frame \[m s\].
    position_integral: Vector3<f64>,
    /// ∫ (−e_R) dt of the clamped attitude error (paper's sign), CoG frame \[s\].
    attitude_integral: Vector3<f64>,
    /// The integrators may shrink but not grow ([`Self::hold_integral_growth`]).
    hold_growth: bool,
}

impl Default for PoseController {
    /// Table 2 gains, source limits, splitted mode, zero integrators.
    fn default() -> Self {
        Self {
            gains: PoseGains::default(),
            mode: ControlMode::default(),
            position_integral: Vector3::zeros(),
            attitude_integral: Vector3::zeros(),
            hold_growth: false,
        }
    }
}

/// Checks `m` is a rotation matrix within [`ROTATION_TOLERANCE`].
fn check_rotation(what: &'static str, m: &Matrix3<f64>) -> Result<(), Error> {
    let orthogonality = crate::math::norm(&(m.transpose() * m - Matrix3::identity()));
    if orthogonality.is_nan() || orthogonality > ROTATION_TOLERANCE {
        return Err(Error::InvalidParameter {
            what,
            index: 0,
            value: orthogonality,
        });
    }
    let det = m.determinant();
    if det.is_nan() || (det - 1.0).abs() > ROTATION_TOLERANCE {
        return Err(Error::InvalidParameter {
            what,
            index: 1,
            value: det,
        });
    }
    Ok(())
}

/// Checks the inertia tensor is finite, symmetric and positive definite.
fn check_inertia(inertia: &Matrix3<f64>) -> Result<(), Error> {
    check_finite("inertia I_Σ", inertia.as_slice())?;
    let scale = crate::math::norm(inertia);
    let asymmetry = crate::math::norm(&(inertia - inertia.transpose()));
    if asymmetry.is_nan() || asymmetry > INERTIA_SYMMETRY_TOLERANCE * scale {
        return Err(Error::InvalidParameter {
            what: "inertia I_Σ: not symmetric (value = ‖I − Iᵀ‖_F)",
            index: 0,
            value: asymmetry,
        });
    }
    // Positive definite ⇔ a Cholesky factor exists: the cheap test first, the eigenvalues
    // (for the error's value, and for matrices at the edge) only when it fails.
    if nalgebra::Cholesky::new(*inertia).is_some() {
        return Ok(());
    }
    let eig = SymmetricEigen::new(*inertia);
    let min_ev = eig.eigenvalues.iter().fold(f64::INFINITY, |m, v| m.min(*v));
    if min_ev.is_nan() || min_ev <= 0.0 {
        return Err(Error::InvalidParameter {
            what: "inertia I_Σ: not positive definite (value = smallest eigenvalue)",
            index: 1,
            value: min_ev,
        });
    }
    Ok(())
}

fn check_state(state: &RigidState) -> Result<(), Error> {
    check_finite("state position", state.position.as_slice())?;
    check_finite("state velocity", state.velocity.as_slice())?;
    check_finite("state attitude", state.attitude.as_slice())?;
    check_finite("state angular velocity", state.angular_velocity.as_slice())?;
    check_rotation(
        "state attitude: not a rotation (index 0: ‖RᵀR − I‖, 1: det R)",
        &state.attitude,
    )
}

fn check_setpoint(sp: &PoseSetpoint) -> Result<(), Error> {
    check_finite("setpoint position", sp.position.as_slice())?;
    check_finite("setpoint velocity", sp.velocity.as_slice())?;
    check_finite("setpoint attitude", sp.attitude.as_slice())?;
    check_finite("setpoint angular velocity", sp.angular_velocity.as_slice())?;
    check_finite(
        "setpoint external force (world)",
        sp.external_force_world.as_slice(),
    )?;
    check_finite(
        "setpoint external torque (CoG)",
        sp.external_torque_cog.as_slice(),
    )?;
    check_rotation(
        "setpoint attitude: not a rotation (index 0: ‖RᵀR − I‖, 1: det R)",
        &sp.attitude,
    )
}

impl PoseController {
    /// A controller with validated `gains`, the given `mode` and zero integrators.
    pub fn new(gains: PoseGains, mode: ControlMode) -> Result<Self, Error> {
        gains.validate()?;
        Ok(Self {
            gains,
            mode,
            position_integral: Vector3::zeros(),
            attitude_integral: Vector3::zeros(),
            hold_growth: false,
        })
    }

    /// The gains and limits.
    pub fn gains(&self) -> &PoseGains {
        &self.gains
    }

    /// Replaces the gains after validating them; the integrators are kept but re-clamped to the
    /// new integral limits on the next [`update`](Self::update).
    pub fn set_gains(&mut self, gains: PoseGains) -> Result<(), Error> {
        gains.validate()?;
        self.gains = gains;
        Ok(())
    }

    /// The control mode.
    pub fn mode(&self) -> ControlMode {
        self.mode
    }

    /// Switches between the conventional and the splitted law (integrators kept).
    pub fn set_mode(&mut self, mode: ControlMode) {
        self.mode = mode;
    }

    /// Zeroes both integrators.
    pub fn reset(&mut self) {
        self.position_integral = Vector3::zeros();
        self.attitude_integral = Vector3::zeros();
    }

    /// The position integrator `∫ e_r dt` (clamped error), world frame \[m s\].
    pub fn position_integral(&self) -> Vector3<f64> {
        self.position_integral
    }

    /// The attitude integrator `∫ (−e_R) dt` (paper's sign, clamped error), CoG frame \[s\].
    pub fn attitude_integral(&self) -> Vector3<f64> {
        self.attitude_integral
    }

    /// Anti-windup for saturated actuators: while `hold` is set, every [`Self::update`] lets
    /// each integrator of eq. 23–28 / 40–44 shrink but not grow in magnitude: a step that would
    /// carry it past zero stops it at zero, and an axis whose integral is zero does not
    /// integrate. The hold does not set [`DesiredWrench::saturated`] (nothing of this controller
    /// clips). For a caller whose last command was clamped at the
    /// thrust or gimbal limits: the wrench the integrators ask for was not produced, so
    /// integrating its error further only winds them up (the controller's own output limits
    /// are handled by the conditional integration of [`PidLimits`]). Off by default; stays as
    /// set until changed.
    pub fn hold_integral_growth(&mut self, hold: bool) {
        self.hold_growth = hold;
    }

    /// One control step: eq. 23–30 (conventional) or eq. 40–44 (splitted).
    ///
    /// `mass` is m_Σ \[kg\] (> 0), `inertia` is `{CoG}I_Σ` about the CoG in CoG axes \[kg m²\]
    /// (symmetric positive definite), `gravity` is g \[m/s²\] (≥ 0, acting along −z of the world
    /// frame), `dt` is the time since the last step \[s\] (> 0), used by the integrators.
    ///
    /// Errors (integrators untouched): [`Error::NonFinite`] naming the input for NaN/∞ in any
    /// input; [`Error::InvalidParameter`] for `dt ≤ 0`, `mass ≤ 0`, `gravity < 0`, an inertia
    /// that is not symmetric positive definite, or an attitude that is not a rotation;
    /// [`Error::NumericalFailure`] if the output is not finite.
    pub fn update(
        &mut self,
        mass: f64,
        inertia: &Matrix3<f64>,
        gravity: f64,
        state: &RigidState,
        setpoint: &PoseSetpoint,
        dt: f64,
    ) -> Result<DesiredWrench, Error> {
        check_finite("dt", &[dt])?;
        if dt <= 0.0 {
            return Err(Error::InvalidParameter {
                what: "dt: must be > 0",
                index: 0,
                value: dt,
            });
        }
        check_finite("mass m_Σ", &[mass])?;
        if mass <= 0.0 {
            return Err(Error::InvalidParameter {
                what: "mass m_Σ: must be > 0",
                index: 0,
                value: mass,
            });
        }
        check_finite("gravity g", &[gravity])?;
        if gravity < 0.0 {
            return Err(Error::InvalidParameter {
                what: "gravity g: must be >= 0 (it acts along −z)",
                index: 0,
                value: gravity,
            });
        }
        check_inertia(inertia)?;
        check_state(state)?;
        check_setpoint(setpoint)?;

        let g = &self.gains;
        let splitted = self.mode == ControlMode::Splitted;
        let r = &state.attitude;
        let rt = r.transpose();

        // Errors (eq. 24; Lee's e_R, e_ω).
        let e_r = position_error(&state.position, &setpoint.position);
        let e_r_dot = setpoint.velocity - state.velocity;
        let e_att = attitude_error(r, &setpoint.attitude);
        let e_omega = angular_velocity_error(
            r,
            &state.angular_velocity,
            &setpoint.attitude,
            &setpoint.angular_velocity,
        );

        // Translational PID in the world frame [m/s²].
        let pos = GroupInputs {
            kp: &g.kf_p,
            ki: &g.kf_i,
            kd: &g.kf_d,
            limits: &g.position_limits,
            err_p: &e_r,
            err_d: &e_r_dot,
            integral: &self.position_integral,
            dt,
            splitted,
            hold_growth: self.hold_growth,
        }
        .run();
        // Rotational PID in the CoG frame on the paper's signs (−e_R, −e_ω) [rad/s²].
        let att = GroupInputs {
            kp: &g.ktau_p,
            ki: &g.ktau_i,
            kd: &g.ktau_d,
            limits: &g.attitude_limits,
            err_p: &(-e_att),
            err_d: &(-e_omega),
            integral: &self.attitude_integral,
            dt,
            splitted,
            hold_growth: self.hold_growth,
        }
        .run();

        // Feed-forward (eq. 25, 29).
        let f_ff = Vector3::new(0.0, 0.0, mass * gravity) - setpoint.external_force_world;
        let tau_ff = -setpoint.external_torque_cog;
        let omega = &state.angular_velocity;
        let gyro = omega.cross(&(inertia * omega));

        // Full wrench (eq. 23, 26, 30 = eq. 40, 42).
        let f_full = rt * (pos.full * mass + f_ff);
        let tau_full = inertia * att.full + gyro + tau_ff;
        // Truncated wrench (eq. 41, 43, 44).
        let (f_tr, tau_tr) = match self.mode {
            ControlMode::Conventional => (f_full, tau_full),
            ControlMode::Splitted => (
                rt * (pos.truncated * mass + f_ff),
                inertia * att.truncated + tau_ff,
            ),
        };

        let full = Vector6::new(
            f_full.x, f_full.y, f_full.z, tau_full.x, tau_full.y, tau_full.z,
        );
        let truncated = Vector6::new(f_tr.x, f_tr.y, f_tr.z, tau_tr.x, tau_tr.y, tau_tr.z);
        let external_force_cog = rt * setpoint.external_force_world;
        if !(full.iter().all(|v| v.is_finite())
            && truncated.iter().all(|v| v.is_finite())
            && external_force_cog.iter().all(|v| v.is_finite())
            && pos.integral.iter().all(|v| v.is_finite())
            && att.integral.iter().all(|v| v.is_finite()))
        {
            return Err(Error::NumericalFailure {
                what: "pose controller output",
            });
        }

        self.position_integral = pos.integral;
        self.attitude_integral = att.integral;
        let [sx, sy, sz] = pos.saturated;
        let [sr, sp, syaw] = att.saturated;
        let saturated_axes = [sx, sy, sz, sr, sp, syaw];
        Ok(DesiredWrench {
            full,
            truncated,
            external_force_cog,
            position_error: e_r,
            attitude_error: e_att,
            saturated: saturated_axes.iter().any(|s| *s),
            saturated_axes,
        })
    }
}

mod pid;

use pid::GroupInputs;

#[cfg(test)]
mod tests;
