//! The RVM paper's experiments (Sec. V) in the simulator: the bar on the ground arm with two
//! RVMs, with the modules' control on or off.
//!
//! * `rvm-disturbance`: stationary arm; force impulses (10–20 N for 20 ms, random sign, at a
//!   random point of the outer 80 % of the bar) every 3–5 s, seeded.
//! * `rvm-arm-motion`: the arm moves the bar root up and down (minimum-jerk moves of ±0.15 m),
//!   with no feed-forward of the arm motion to the RVMs.
//! * `rvm-sag`: the bar starts at its static sag with the RVMs off (no disturbances); at
//!   t = 2 s the gravity compensation is switched on: the feed-forward λ_ff of Sec. IV-A
//!   ramped in along a minimum-jerk profile over 14 s (slow against the 3.7 s period of the
//!   first mode, so the lift excites little vibration). The LQR joins at the end of the ramp
//!   (before, the linear modal estimate is meaningless at the 1.6 m sag the run starts from);
//!   from 2 s later a slow integral on the measured tip deflection trims the feed-forward,
//!   λ_ff (1 + s), ṡ = −k_i w(l_f) ([`SAG_TRIM_GAIN`]), with δ_e moved accordingly: it removes
//!   the feed-forward's static error on the simulated bar (≈ 3 cm: the linear model's
//!   cancellation of two ±4.4 m linear deflections against the discretised nonlinear bar).
//!   During the compensation the modules point their thrust straight up (θ_t = the measured
//!   module angle ψ_k, which the two-rotor module can do, Sec. II-B): thrust normal to a
//!   steeply hanging bar would push it sideways and keep it on a sagged branch of equilibria.
//!
//! The arm's computed torque carries the bar's static load at the clamp (force and moment of
//! the weights and thrusts at the initial equilibrium; in rvm-sag blended along the ramp from
//! the sagged load to that of the compensated straight bar).
//!
//! Every run starts at the static equilibrium of the discretised bar for the initial thrusts
//! ([`aerolink_sim::rvm::static_equilibrium`]), so the arm and the bar are at rest at t = 0. Control:
//! λ = λ_ff − K_lqr x̂ at [`RvmOptions::control_rate`], x̂ from [`estimator`] on noisy
//! motion capture of the module poses and the tip.
//!
//! Settling time after impulse k (2 %): the tip deviation e(t) = w(l_f, t) − w_final from its
//! final value (the mean over the last 20 % of the window to the next impulse); if |e| falls
//! below 2 % of its peak and stays there before the last 15 % of the window, the time of the
//! last excursion (measured from the impulse). When
//! the window ends first (the undamped bar needs minutes), the settling time is extrapolated
//! from the decay rate σ of a least-squares fit of ½ ln(e² + (ė/ω̂)²) over the window (ω̂ from
//! the zero crossings): t_peak + ln(50)/σ. The method used is reported per impulse.

pub mod estimator;
mod link;
mod metrics;
pub mod modal;
mod run;
mod trajectory;

pub use self::link::RvmSetpointSource;
pub use self::metrics::settle;
use self::metrics::write_scene;
pub use self::trajectory::ARM_MOTION_LAST_END;
use self::trajectory::{arm_reference, min_jerk};

use std::path::PathBuf;
use std::time::Instant;

use aerolink_analysis::rvm::bar_file::BarSpec;
use aerolink_analysis::rvm::design::{optimise_design, Design, DesignOptions};
use aerolink_analysis::AnalysisError;
use aerolink_core::beam::RvmModule;
use nalgebra::{DVector, Vector2};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use serde_json::{json, Value};

use self::estimator::{EstimatorSettings, ModalEstimator};
use self::modal::{LqrWeights, ModalDesign};
use crate::error::ScenarioError;
use aerolink_sim::mcap_log::{McapLogger, McapLoggerConfig};
use aerolink_sim::rvm::{cross2, static_equilibrium, BarLoads, BarMount, BarWorld, BarWorldConfig};
use aerolink_sim::rvm::{ComputedTorque, ComputedTorqueGains, Payload, PlanarArmParams};
use aerolink_sim::rvm::{RotorSettings, RvmActuator};
use aerolink_sim::{run_loop, RunOutcome, SimError};

pub use crate::registry::RvmScenario;

impl RvmScenario {
    /// All scenarios.
    pub const ALL: [RvmScenario; 3] = [Self::Disturbance, Self::ArmMotion, Self::Sag];

    /// Default simulated duration \[s\].
    pub fn default_duration(&self) -> f64 {
        match self {
            Self::Disturbance => 24.0,
            Self::ArmMotion => 20.0,
            Self::Sag => 28.0,
        }
    }
}

/// Options of an RVM run (meaning, unit, default).
#[derive(Debug, Clone)]
pub struct RvmOptions {
    /// RVM control on (feed-forward + LQR) or off (modules ride along as masses), default on.
    pub rvm: bool,
    /// Module positions l_k \[m\], default the paper's det-optimal pair 1.15, 1.95.
    pub modules: Vec<f64>,
    /// The bar (default: the paper's bar, models/rvm_paper_bar.toml; module mass and inertia
    /// from its first module).
    pub spec: BarSpec,
    /// Seed of the disturbances and the sensor noise, default 0.
    pub seed: u64,
    /// Simulated duration \[s\] (default: the scenario's).
    pub duration: Option<f64>,
    /// Bar segments N, default 20.
    pub segments: usize,
    /// Physics step \[s\], default 0.002.
    pub dt: f64,
    /// Control and motion-capture rate \[Hz\], default 100.
    pub control_rate: f64,
    /// Motion-capture noise and filter settings.
    pub estimator: EstimatorSettings,
    /// LQR weights.
    pub weights: LqrWeights,
    /// Rotor lag and limits.
    pub rotor: RotorSettings,
    /// Impulse force range \[N\], default [10, 20], applied for `impulse_duration`.
    pub impulse_force: [f64; 2],
    /// Impulse duration \[s\], default 0.02.
    pub impulse_duration: f64,
    /// Interval between impulses \[s\]; default (None) the paper's: 3–5 s with the RVMs on,
    /// 9–10 s with them off ("because the vibration persists for a long time").
    pub impulse_interval: Option<[f64; 2]>,
    /// Ground arm.
    pub arm: PlanarArmParams,
    /// Arm control gains.
    pub arm_gains: ComputedTorqueGains,
    /// Write an MCAP log here.
    pub mcap: Option<PathBuf>,
    /// Use the true modal state instead of the estimate (for comparisons), default false.
    pub true_state_feedback: bool,
    /// Raised (Ctrl-C, SIGTERM) to end the run early; the log is finished, default none.
    pub stop_flag: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
}

impl Default for RvmOptions {
    fn default() -> Self {
        let spec = BarSpec::paper_default().unwrap_or_else(|_| BarSpec {
            bar: aerolink_core::beam::BarParams::rvm_paper(),
            modes: 2,
            damping: aerolink_core::beam::Damping::Rayleigh {
                alpha: 0.05,
                beta: 0.0,
            },
            max_position: 1.95,
            modules: vec![],
        });
        Self {
            rvm: true,
            modules: vec![1.15, 1.95],
            spec,
            seed: 0,
            duration: None,
            segments: 20,
            dt: 0.002,
            control_rate: 100.0,
            estimator: EstimatorSettings::default(),
            weights: LqrWeights::default(),
            rotor: RotorSettings::default(),
            impulse_force: [10.0, 20.0],
            impulse_duration: 0.02,
            impulse_interval: None,
            arm: PlanarArmParams::default(),
            arm_gains: ComputedTorqueGains::default(),
            mcap: None,
            true_state_feedback: false,
            stop_flag: None,
        }
    }
}

/// Settling of one impulse.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settling {
    /// Impulse start \[s\].
    pub time: f64,
    /// 2 % settling time from the impulse start \[s\].
    pub settling_time: f64,
    /// Peak tip deviation after the impulse \[m\].
    pub peak: f64,
    /// True when measured directly, false when extrapolated from the decay rate.
    pub direct: bool,
    /// Fitted decay rate σ [1/s] (NaN when measured directly without a fit).
    pub decay_rate: f64,
}

/// The summary of an RVM run (the `aerolink sim rvm-… --json` output).
#[derive(Debug, Clone, PartialEq)]
pub struct RvmSummary {
    /// Scenario name.
    pub scenario: &'static str,
    /// RVM control on.
    pub rvm: bool,
    /// Module positions \[m\].
    pub modules: Vec<f64>,
    /// Seed.
    pub seed: u64,
    /// Per-impulse settling.
    pub settlings: Vec<Settling>,
    /// Mean 2 % settling time after the impulses \[s\] (NaN without impulses).
    pub settling_time: f64,
    /// RMS of the tip deflection in the clamp frame over the run \[m\].
    pub tip_rms: f64,
    /// RMS of the tip deviation from the initial equilibrium \[m\].
    pub tip_vibration_rms: f64,
    /// rvm-arm-motion: RMS of the tip deflection about its mean from 1 s after the last arm move
    /// to the end \[m\] (the residual vibration; NaN for the other scenarios or short runs).
    pub tip_residual_rms: f64,
    /// RMS of the rotor thrusts over rotors and time \[N\].
    pub thrust_rms: f64,
    /// RMS of the feedback part λ − λ_ff of the module thrusts \[N\].
    pub thrust_feedback_rms: f64,
    /// Largest |rotor thrust| \[N\].
    pub max_rotor_thrust: f64,
    /// Mean vibration energy per control mode ½(δ̇² + ω²(δ − δ_eq)²) \[J\].
    pub modal_energy: Vec<f64>,
    /// Tip deflection at steady state before the compensation (rvm-sag; else the initial
    /// equilibrium) \[m\].
    pub tip_deflection_before: f64,
    /// Tip deflection at the end of the run (mean of the last 4 s) \[m\].
    pub tip_deflection_after: f64,
    /// Linear-model tip sag without thrust −Φ(l_f)K⁻¹g_δ \[m\].
    pub tip_linear_sag: f64,
    /// Feed-forward thrusts λ_ff \[N\].
    pub feedforward: Vec<f64>,
    /// RMS of (estimated − true) tip deflection over the run \[m\] (RVM on).
    pub estimator_tip_error_rms: f64,
    /// The model's first three natural frequencies \[Hz\].
    pub model_frequencies_hz: Vec<f64>,
    /// Control updates in which an arm joint torque was clipped.
    pub arm_saturations: u64,
    /// Largest |end-effector position error| against the reference \[m\].
    pub arm_max_error: f64,
    /// Simulated time \[s\].
    pub sim_time: f64,
    /// Wall time \[s\].
    pub wall_time: f64,
    /// Tip deflection record (time \[s\], w(l_f) \[m\]) every 5 ms (not in the JSON).
    pub tip_trace: Vec<(f64, f64)>,
}

impl RvmSummary {
    /// The summary as JSON.
    pub fn to_json(&self) -> Value {
        serde_json::to_value(self).unwrap_or_default()
    }
}

impl serde::Serialize for RvmSummary {
    /// The JSON form (the `--json` output and Python's summary dict).
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct as _;
        let nan_null = |v: f64| v.is_finite().then_some(v);
        let mut out = serializer.serialize_struct("RvmSummary", 26)?;
        out.serialize_field("scenario", &(self.scenario))?;
        out.serialize_field("rvm", &(if self.rvm { "on" } else { "off" }))?;
        out.serialize_field("modules", &(self.modules))?;
        out.serialize_field("seed", &(self.seed))?;
        out.serialize_field("settling_time", &(nan_null(self.settling_time)))?;
        out.serialize_field(
            "settling_times",
            &(self
                .settlings
                .iter()
                .map(|s| nan_null(s.settling_time))
                .collect::<Vec<_>>()),
        )?;
        out.serialize_field(
            "settling_methods",
            &(self
                .settlings
                .iter()
                .map(|s| if s.direct { "direct" } else { "decay-fit" })
                .collect::<Vec<_>>()),
        )?;
        out.serialize_field(
            "impulse_times",
            &(self.settlings.iter().map(|s| s.time).collect::<Vec<_>>()),
        )?;
        out.serialize_field(
            "impulse_peaks",
            &(self.settlings.iter().map(|s| s.peak).collect::<Vec<_>>()),
        )?;
        out.serialize_field("tip_rms", &(self.tip_rms))?;
        out.serialize_field("tip_vibration_rms", &(self.tip_vibration_rms))?;
        out.serialize_field("tip_residual_rms", &(nan_null(self.tip_residual_rms)))?;
        out.serialize_field("thrust_rms", &(self.thrust_rms))?;
        out.serialize_field("thrust_feedback_rms", &(self.thrust_feedback_rms))?;
        out.serialize_field("max_rotor_thrust", &(self.max_rotor_thrust))?;
        out.serialize_field("modal_energy", &(self.modal_energy))?;
        out.serialize_field("tip_deflection_before", &(self.tip_deflection_before))?;
        out.serialize_field("tip_deflection_after", &(self.tip_deflection_after))?;
        out.serialize_field("tip_linear_sag", &(self.tip_linear_sag))?;
        out.serialize_field("feedforward_thrusts", &(self.feedforward))?;
        out.serialize_field(
            "estimator_tip_error_rms",
            &(nan_null(self.estimator_tip_error_rms)),
        )?;
        out.serialize_field("model_frequencies_hz", &(self.model_frequencies_hz))?;
        out.serialize_field("arm_saturations", &(self.arm_saturations))?;
        out.serialize_field("arm_max_error", &(self.arm_max_error))?;
        out.serialize_field("sim_time", &(self.sim_time))?;
        out.serialize_field("wall_time", &(self.wall_time))?;
        out.end()
    }
}

/// The module design of eq. (1)–(4) with the analysis crate's default options (computed once).
pub fn module_design() -> Result<Design, ScenarioError> {
    static DESIGN: std::sync::OnceLock<Result<Design, AnalysisError>> = std::sync::OnceLock::new();
    DESIGN
        .get_or_init(|| optimise_design(&DesignOptions::default()))
        .clone()
        .map_err(ScenarioError::from)
}

/// Runs one RVM scenario.
pub fn run_rvm_scenario(
    scenario: RvmScenario,
    options: &RvmOptions,
) -> Result<RvmSummary, ScenarioError> {
    run_rvm_scenario_with(scenario, options, None)
}

/// Runs one RVM scenario with setpoints from `source` (see [`RvmSetpointSource`]; `None`: the
/// scenario's own control, as [`run_rvm_scenario`]).
pub fn run_rvm_scenario_with(
    scenario: RvmScenario,
    options: &RvmOptions,
    mut source: Option<&mut dyn RvmSetpointSource>,
) -> Result<RvmSummary, ScenarioError> {
    let start = Instant::now();
    let duration = options.duration.unwrap_or(scenario.default_duration());
    crate::error::positive("duration", duration)?;
    crate::error::positive("control_rate", options.control_rate)?;
    if options.modules.is_empty() {
        return Err(ScenarioError::InvalidOption {
            option: "modules",
            value: 0.0,
            requirement: "at least one module",
        });
    }
    let [f_lo, f_hi] = options.impulse_force;
    crate::error::non_negative("impulse_force min", f_lo)?;
    crate::error::non_negative("impulse_force max", f_hi)?;
    if f_lo > f_hi {
        return Err(ScenarioError::InvalidOption {
            option: "impulse_force",
            value: f_lo,
            requirement: "min <= max",
        });
    }
    crate::error::positive("impulse_duration", options.impulse_duration)?;
    let length = options.spec.bar.length;
    let mut spec = options.spec.clone();
    let modules: Vec<RvmModule> = options
        .modules
        .iter()
        .enumerate()
        .map(|(i, x)| spec.module_template(i, *x))
        .collect();
    spec.modules = modules.clone();
    let k_count = modules.len();
    let n = options.segments;
    let gravity = aerolink_core::beam::feedforward::STANDARD_GRAVITY;
    let dl = length / n.max(1) as f64;
    // Points for the mode shapes: modules, tip, segment centres.
    let mut points: Vec<f64> = options.modules.clone();
    points.push(length);
    points.extend((0..n).map(|s| (s as f64 + 0.5) * dl));
    let modal = ModalDesign::new(&spec, &modules, &points, &options.weights, gravity, 0.0)?;
    let m = modal.modes();
    if let Some(source) = source.as_mut() {
        source.begin(k_count, m)?;
    }
    let row = |mat: &nalgebra::DMatrix<f64>, r: usize| -> Vec<f64> {
        (0..m).map(|i| mat[(r, i)]).collect()
    };
    let (seg_mass, seg_inertia) = (
        spec.bar.mass_per_length() * dl,
        spec.bar.mass_per_length() * dl * dl * dl / 12.0,
    );
    let projector = run::Projector {
        rows_phi: (0..k_count)
            .chain(k_count + 1..k_count + 1 + n)
            .map(|r| row(&modal.phi, r))
            .collect(),
        rows_dphi: (0..k_count)
            .chain(k_count + 1..k_count + 1 + n)
            .map(|r| row(&modal.dphi, r))
            .collect(),
        weights: modules
            .iter()
            .map(|md| (md.mass, md.inertia))
            .chain((0..n).map(|_| (seg_mass, seg_inertia)))
            .collect(),
    };
    let phi_modules = modal.phi.rows(0, k_count).into_owned();
    let dphi_modules = modal.dphi.rows(0, k_count).into_owned();
    let phi_tip: DVector<f64> = modal.phi.row(k_count).transpose();
    let control_period = 1.0 / options.control_rate;
    let estimator = ModalEstimator::new(
        &modal.a,
        &modal.b,
        &phi_modules,
        &dphi_modules,
        &phi_tip,
        control_period,
        &options.estimator,
    )?;
    let design = module_design()?;
    let mut actuators: Vec<RvmActuator> = modules
        .iter()
        .map(|md| RvmActuator::new(&design, options.rotor, md.thrust_angle))
        .collect::<Result<_, _>>()?;

    // Initial equilibrium: RVMs on from the start except in rvm-sag.
    let on_at_start = options.rvm && scenario != RvmScenario::Sag;
    let initial_thrusts: Vec<f64> = if on_at_start {
        modal.feedforward.iter().copied().collect()
    } else {
        vec![0.0; k_count]
    };
    for (a, l) in actuators.iter_mut().zip(initial_thrusts.iter()) {
        let f = a.allocate(*l);
        a.set_rotor_thrusts(f);
    }
    let produced: Vec<f64> = actuators.iter().map(|a| a.produced_thrust()).collect();
    let (bar_angles, _) = static_equilibrium(&spec, &modules, n, gravity, 0.0, &produced)?;

    // Arm: base at (0, 1.2) m, q0 = (60°, −120°, 60°): end-effector level at (0.526, 1.2).
    let arm = options.arm.clone();
    arm.validate()?;
    let base = Vector2::new(0.0, 1.2);
    let q0: Vec<f64> = if arm.links.len() == 3 {
        vec![60f64.to_radians(), -120f64.to_radians(), 60f64.to_radians()]
    } else {
        vec![60f64.to_radians(), -60f64.to_radians()]
    };
    let (ee0, _) = arm.forward(&base, &q0);
    let mut world = BarWorld::new(
        &spec,
        &modules,
        &BarWorldConfig {
            segments: n,
            dt: options.dt,
            gravity,
            mount: BarMount::Arm {
                params: arm.clone(),
                base: [base.x, base.y],
                q: q0.clone(),
            },
        },
    )?;
    world.set_configuration(&q0, &bar_angles)?;

    // Payload of the computed-torque model: equivalent point load reproducing the static
    // force and moment of the bar at the clamp, plus the straight bar's inertia.
    let payload_for = |world: &BarWorld, thrusts: &[(f64, f64)]| -> Payload {
        let clamp = world.clamp_pose();
        let line = world.centre_line();
        let mut f = Vector2::zeros();
        let mut moment = 0.0;
        for s in 0..n {
            let (Some(a), Some(b)) = (line.get(s), line.get(s + 1)) else {
                continue;
            };
            let p = clamp.to_local(&(0.5 * (a + b)));
            let g = clamp.to_local(&(clamp.position + Vector2::new(0.0, -seg_mass * gravity)));
            f += g;
            moment += cross2(&p, &g);
        }
        for (k, md) in modules.iter().enumerate() {
            if let Some(pose) = world.module_pose(k) {
                let p = clamp.to_local(&pose.position);
                let g = clamp.to_local(&(clamp.position + Vector2::new(0.0, -md.mass * gravity)));
                // Thrust λ at angle θ_t from the module normal, in the clamp frame.
                let (lambda, theta_t) = thrusts.get(k).copied().unwrap_or((0.0, 0.0));
                let a = pose.angle - clamp.angle - theta_t;
                let load = g + Vector2::new(-a.sin(), a.cos()) * lambda;
                f += load;
                moment += cross2(&p, &load);
            }
        }
        let total_mass =
            spec.bar.mass_per_length() * length + modules.iter().map(|m| m.mass).sum::<f64>();
        Payload {
            mass: -f.y / gravity,
            com: [0.0, 0.0],
            inertia: total_mass * length * length / 12.0,
            moment,
        }
    };
    let thrust_state = |actuators: &[RvmActuator]| -> Vec<(f64, f64)> {
        actuators
            .iter()
            .map(|a| (a.produced_thrust(), a.thrust_angle))
            .collect()
    };
    let _ = &produced;
    let payload_sagged = payload_for(&world, &thrust_state(&actuators));
    // The compensated bar, straight, with the feed-forward thrusts normal to it.
    let payload_straight = {
        let mut f_y = 0.0;
        let mut moment = 0.0;
        for s in 0..n {
            let x = (s as f64 + 0.5) * dl;
            f_y -= seg_mass * gravity;
            moment -= x * seg_mass * gravity;
        }
        for (k, md) in modules.iter().enumerate() {
            let l = -md.mass * gravity + modal.feedforward.get(k).copied().unwrap_or(0.0);
            f_y += l;
            moment += md.position * l;
        }
        Payload {
            mass: -f_y / gravity,
            moment,
            ..payload_sagged
        }
    };
    let arm_ctrl = ComputedTorque::new(
        options.arm_gains.clone(),
        payload_for(&world, &thrust_state(&actuators)),
        arm.links.len(),
    );

    let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
    let noise_rng = ChaCha8Rng::seed_from_u64(options.seed ^ 0x9e37_79b9_7f4a_7c15);
    // Impulse schedule.
    let mut impulses: Vec<(f64, f64, f64)> = Vec::new(); // (time, x, force z)
    let interval =
        options
            .impulse_interval
            .unwrap_or(if options.rvm { [3.0, 5.0] } else { [9.0, 10.0] });
    if !(interval[0] > 0.0 && interval[1] >= interval[0] && interval[1].is_finite()) {
        return Err(ScenarioError::InvalidOption {
            option: "impulse_interval",
            value: interval[0],
            requirement: "0 < min <= max, finite",
        });
    }
    if scenario == RvmScenario::Disturbance {
        let mut t = rng.random_range(interval[0]..=interval[1]);
        while t < duration - 1.0 {
            let x = rng.random_range(0.2 * length..=length);
            let f = rng.random_range(options.impulse_force[0]..=options.impulse_force[1]);
            let sign = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
            impulses.push((t, x, sign * f));
            t += rng.random_range(interval[0]..=interval[1]);
        }
    }
    let sag_on_time = 2.0;
    let ramp = 14.0;

    let logger = match &options.mcap {
        Some(path) => {
            let mut l = McapLogger::create(path, McapLoggerConfig::default())?;
            l.add_json_channel(
                RVM_TOPIC,
                "aerolink.RvmState",
                "RVM bar: tip deflection [m], estimate, module thrusts [N], arm joints [rad]",
                &[
                    "tip",
                    "tip_estimate",
                    "thrust",
                    "lambda_command",
                    "delta_hat",
                    "q_arm",
                ],
            )?;
            Some(l)
        }
        None => None,
    };

    let w_eq = world.tip_deflection();
    let (w0, s0) = world.deflection_profile();
    let stations = run::Stations {
        modules: options
            .modules
            .iter()
            .map(|x| {
                let j = ((x / dl).floor() as usize).min(n - 1);
                (j, x / dl - j as f64)
            })
            .collect(),
        segments: n,
    };
    let (wc0, sc0) = stations.centre(&w0, &s0);
    let delta_eq = projector.project(&wc0, &sc0);

    let steps = (duration / options.dt).round() as u64;
    let control_every = ((control_period / options.dt).round() as u64).max(1);
    let energy_eq = world.mechanical_energy();
    let mut plant = run::BarPlant {
        world,
        actuators,
        loads: BarLoads {
            module_forces: Vec::new(),
            point_forces: Vec::new(),
            arm_torques: Vec::new(),
        },
        dt: options.dt,
        steps: 0,
        control_every,
    };
    let mut hooks = run::RvmRun {
        scenario,
        options,
        modal,
        estimator,
        projector,
        stations,
        phi_tip,
        noise_rng,
        arm: run::ArmSetup {
            params: arm,
            base,
            ee0,
            q0,
            control: arm_ctrl,
            payload_sagged,
            payload_straight,
        },
        gravity,
        impulses,
        sag_on_time,
        ramp,
        sag_trim: 0.0,
        control_period,
        log_every: ((0.02 / options.dt).round() as u64).max(1),
        sample_every: ((0.005 / options.dt).round() as u64).max(1),
        lambda_cmd: initial_thrusts,
        delta_hat: vec![0.0; m],
        delta_eq,
        energy_eq,
        metrics: run::RvmMetrics {
            energy: vec![0.0; m],
            ..run::RvmMetrics::default()
        },
        logger,
        duration,
        source: source.map(|s| s as &mut dyn RvmSetpointSource),
    };
    let report = run_loop(&mut plant, steps, &mut hooks, options.stop_flag.as_deref())?;
    if let RunOutcome::Diverged { what } = report.outcome {
        return Err(ScenarioError::Sim(SimError::Diverged {
            time: report.end_time,
            what,
        }));
    }
    let run::RvmRun {
        metrics,
        modal,
        arm,
        impulses,
        ..
    } = hooks;
    let run::RvmMetrics {
        times,
        tips,
        energies,
        sum_thrust2,
        n_thrust,
        sum_fb2,
        n_fb,
        max_rotor,
        energy,
        n_energy,
        est_err2,
        n_est,
        arm_max_error,
        tip_before_samples,
    } = metrics;
    let arm_ctrl = arm.control;
    let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len().max(1) as f64).sqrt();
    let tip_rms = rms(&tips);
    let dev: Vec<f64> = tips.iter().map(|w| w - w_eq).collect();
    let tip_vibration_rms = rms(&dev);
    let last: Vec<f64> = times
        .iter()
        .zip(tips.iter())
        .filter(|(t, _)| **t >= duration - 4.0)
        .map(|(_, w)| *w)
        .collect();
    let tip_after = last.iter().sum::<f64>() / last.len().max(1) as f64;
    let residual: Vec<f64> = times
        .iter()
        .zip(tips.iter())
        .filter(|(t, _)| **t >= ARM_MOTION_LAST_END + 1.0)
        .map(|(_, w)| *w)
        .collect();
    let tip_residual_rms = if scenario == RvmScenario::ArmMotion && residual.len() > 100 {
        let mean = residual.iter().sum::<f64>() / residual.len() as f64;
        (residual.iter().map(|w| (w - mean).powi(2)).sum::<f64>() / residual.len() as f64).sqrt()
    } else {
        f64::NAN
    };
    let tip_before = if tip_before_samples.is_empty() {
        w_eq
    } else {
        tip_before_samples.iter().sum::<f64>() / tip_before_samples.len() as f64
    };
    // Settling per impulse.
    let mut settlings = Vec::new();
    for (i, (ti, _, _)) in impulses.iter().enumerate() {
        let end = impulses.get(i + 1).map(|x| x.0).unwrap_or(duration);
        settlings.push(settle(
            &times,
            &dev,
            &energies,
            *ti + options.impulse_duration,
            *ti,
            end,
        ));
    }
    let finite: Vec<f64> = settlings
        .iter()
        .map(|s| s.settling_time)
        .filter(|v| v.is_finite())
        .collect();
    let settling_time = if finite.is_empty() || finite.len() < settlings.len() {
        f64::NAN
    } else {
        finite.iter().sum::<f64>() / finite.len() as f64
    };
    Ok(RvmSummary {
        scenario: scenario.name(),
        rvm: options.rvm,
        modules: options.modules.clone(),
        seed: options.seed,
        settlings,
        settling_time,
        tip_rms,
        tip_vibration_rms,
        tip_residual_rms,
        thrust_rms: (sum_thrust2 / n_thrust.max(1) as f64).sqrt(),
        thrust_feedback_rms: (sum_fb2 / n_fb.max(1) as f64).sqrt(),
        max_rotor_thrust: max_rotor,
        modal_energy: energy.iter().map(|e| e / n_energy.max(1) as f64).collect(),
        tip_deflection_before: tip_before,
        tip_deflection_after: tip_after,
        tip_linear_sag: modal.tip_linear_before,
        feedforward: modal.feedforward.iter().copied().collect(),
        estimator_tip_error_rms: if n_est > 0 {
            (est_err2 / n_est as f64).sqrt()
        } else {
            f64::NAN
        },
        model_frequencies_hz: modal.frequencies_hz.clone(),
        arm_saturations: arm_ctrl.saturated_updates,
        arm_max_error,
        sim_time: duration,
        wall_time: start.elapsed().as_secs_f64(),
        tip_trace: times.iter().copied().zip(tips.iter().copied()).collect(),
    })
}

/// Gain k_i of the rvm-sag feed-forward trim ṡ = −k_i w(l_f) [1/(m s)].
pub const SAG_TRIM_GAIN: f64 = 0.05;

/// Topic of the RVM state channel in the MCAP log.
pub const RVM_TOPIC: &str = "/rvm";
