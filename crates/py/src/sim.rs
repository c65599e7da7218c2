//! `aerolink.sim`: the flight scenarios of the rapier3d simulator with the core's controller
//! (`aerolink_scenarios::flight::run_scenario`, the same run as `aerolink sim …`), with time series
//! recorded at every controller update; the grasp and plate scenarios (`run_manipulation`) with
//! their summaries.

use aerolink_analysis::model_file::dragon_quad;
use aerolink_core::control::ControlMethod;
use aerolink_scenarios::flight::{run_scenario, Scenario, ScenarioOptions};
use aerolink_scenarios::grasp::{run_grasp_scenario, GraspOptions, GraspScenario};
use aerolink_scenarios::plate::{run_plate_scenario, PlateOptions, PlateScenario};
use aerolink_scenarios::registry::ScenarioFamily;
use aerolink_scenarios::SCENARIOS;
use aerolink_sim::controller::ControllerOutput;
use aerolink_sim::sensors::SensorReadings;
use aerolink_sim::{McapLogger, McapLoggerConfig, SimError, SimObserver, Simulation};
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::{array1, array2_data, choice};

/// Time series sampled at every controller update.
#[derive(Debug, Default)]
struct Recorder {
    time: Vec<f64>,
    gyro: Vec<f64>,
    phi: Vec<f64>,
    theta: Vec<f64>,
    phi_command: Vec<f64>,
    theta_command: Vec<f64>,
    thrust: Vec<f64>,
    joints: Vec<f64>,
    cog_position: Vec<f64>,
    root_angular_velocity: Vec<f64>,
}

impl SimObserver<4> for Recorder {
    fn on_control(
        &mut self,
        sim: &Simulation<4>,
        sensors: &SensorReadings<4>,
        output: &ControllerOutput<4>,
    ) -> Result<(), SimError> {
        let state = sim.joint_state();
        let (cog, _) = sim.cog();
        let (_, omega) = sim.root_twist();
        self.time.push(sim.time());
        self.gyro.extend_from_slice(sensors.gyro.as_slice());
        self.phi.extend_from_slice(&state.phi);
        self.theta.extend_from_slice(&state.theta);
        self.phi_command.extend_from_slice(&output.command.phi);
        self.theta_command.extend_from_slice(&output.command.theta);
        self.thrust.extend_from_slice(&output.command.lambda);
        let mut q = [0.0; 6];
        state.q.write_slice(&mut q);
        self.joints.extend_from_slice(&q);
        self.cog_position.extend_from_slice(cog.as_slice());
        self.root_angular_velocity
            .extend_from_slice(omega.as_slice());
        Ok(())
    }
}

/// Result of a simulated flight: metrics (on the true state after the settle time) and time
/// series at the control rate.
#[pyclass(module = "aerolink.sim", frozen, get_all)]
pub struct SimResult {
    /// Scenario name.
    pub scenario: String,
    /// Controller name.
    pub controller: String,
    /// `completed`, `diverged: …`, `controller failed: …` or `interrupted`.
    pub outcome: String,
    /// Time of the divergence or controller failure \[s\], None when it completed.
    pub diverged: Option<f64>,
    /// RMS position error e_r per axis \[m\], shape (3,).
    pub rms_e_r: Py<PyArray1<f64>>,
    /// RMS attitude error e_R per axis \[rad\], shape (3,).
    pub rms_e_rot: Py<PyArray1<f64>>,
    /// RMS gimbal roll rate φ̇ [rad/s].
    pub gimbal_rate_rms: f64,
    /// Gyro power in the bands 0–1, 1–5, 5–10, 10–20, 20–50 Hz [(rad/s)²].
    pub gyro_band_power: Py<PyArray1<f64>>,
    /// Largest thrust \[N\].
    pub max_thrust: f64,
    /// Time with a thrust at a limit \[s\].
    pub saturation_time: f64,
    /// Largest ‖e_r‖ after the settle time \[m\].
    pub max_position_error: f64,
    /// Simulated time \[s\].
    pub sim_time: f64,
    /// Wall-clock time \[s\].
    pub wall_time: f64,
    /// Time of each controller update \[s\], shape (T,).
    pub time: Py<PyArray1<f64>>,
    /// Gyro reading (root link, own axes, with noise) [rad/s], shape (T, 3).
    pub gyro: Py<PyArray2<f64>>,
    /// True root-link angular velocity [rad/s], shape (T, 3).
    pub angular_velocity: Py<PyArray2<f64>>,
    /// True gimbal roll angles φ \[rad\], shape (T, 4).
    pub phi: Py<PyArray2<f64>>,
    /// True gimbal pitch angles θ \[rad\], shape (T, 4).
    pub theta: Py<PyArray2<f64>>,
    /// Commanded φ \[rad\], shape (T, 4).
    pub phi_command: Py<PyArray2<f64>>,
    /// Commanded θ \[rad\], shape (T, 4).
    pub theta_command: Py<PyArray2<f64>>,
    /// Commanded thrusts λ \[N\], shape (T, 4).
    pub thrust: Py<PyArray2<f64>>,
    /// True joint angles q \[rad\], shape (T, 6).
    pub joints: Py<PyArray2<f64>>,
    /// True CoG position (world) \[m\], shape (T, 3).
    pub cog_position: Py<PyArray2<f64>>,
    /// The metrics as a dict (the same keys as `aerolink sim --json`).
    pub metrics: Py<PyDict>,
}

fn series(py: Python<'_>, data: Vec<f64>, cols: usize) -> Py<PyArray2<f64>> {
    let rows = data.len() / cols;
    let mut data = data;
    data.truncate(rows * cols);
    array2_data(py, rows, cols, data)
}

/// The MCAP logger writing to `path`, if given.
fn mcap_logger(path: Option<&std::path::Path>) -> PyResult<Option<McapLogger>> {
    path.map(|path| {
        McapLogger::create(path, McapLoggerConfig::default()).map_err(|e| {
            PyValueError::new_err(format!("mcap: cannot create {}: {e}", path.display()))
        })
    })
    .transpose()
}

/// A JSON object's text (a run summary) as a Python dict.
pub(crate) fn json_dict(py: Python<'_>, json_text: String) -> PyResult<Py<PyDict>> {
    Ok(py
        .import("json")?
        .call_method1("loads", (json_text,))?
        .cast_into::<PyDict>()
        .map_err(|_| PyRuntimeError::new_err("summary: not a JSON object"))?
        .unbind())
}

/// The scenario and its options from `sim.run`'s arguments (shared with
/// [`crate::rig::ScenarioRig`], so that both engines fly the same settings): the scenario by
/// name, the control method, duration \[s\], noise seed, gimbal roll servo gains, control rate
/// \[Hz\], Alg. 1 on or off; singularity avoidance on. Bad values raise `ValueError`.
#[allow(clippy::too_many_arguments)] // reason: Python keyword arguments
pub(crate) fn scenario_options(
    scenario: &str,
    controller: &str,
    duration: Option<f64>,
    seed: u64,
    servo_kp: Option<f64>,
    servo_kd: Option<f64>,
    rate: Option<f64>,
    large_thrust_avoidance: bool,
) -> PyResult<(Scenario, ScenarioOptions)> {
    let scenario_value = Scenario::from_name(scenario).ok_or_else(|| {
        let names: Vec<String> = Scenario::ALL
            .iter()
            .map(|s| format!("{:?}", s.name()))
            .collect();
        PyValueError::new_err(format!(
            "scenario: expected one of {}, got {scenario:?}",
            names.join(", ")
        ))
    })?;
    let method = match choice(
        controller,
        "controller",
        &["proposed", "conventional", "paper"],
    )? {
        "conventional" => ControlMethod::Conventional,
        "paper" => ControlMethod::PaperLiteral,
        _ => ControlMethod::Proposed,
    };
    let positive = |name: &str, v: Option<f64>| -> PyResult<Option<f64>> {
        match v {
            Some(x) if !(x.is_finite() && x > 0.0) => Err(PyValueError::new_err(format!(
                "{name}: must be a positive number, got {x}"
            ))),
            other => Ok(other),
        }
    };
    let mut options = ScenarioOptions {
        method,
        duration: positive("duration", duration)?,
        ..ScenarioOptions::default()
    };
    options.config.seed = seed;
    if let Some(kp) = positive("servo_kp", servo_kp)? {
        options.config.gimbal_servo.roll_kp = kp;
    }
    if let Some(kd) = positive("servo_kd", servo_kd)? {
        options.config.gimbal_servo.roll_kd = kd;
    }
    if let Some(r) = positive("rate", rate)? {
        options.config.control_rate = r;
    }
    options.allocator.large_thrust_avoidance = large_thrust_avoidance;
    options.allocator.singularity_avoidance = true;
    options
        .config
        .validate()
        .map_err(|e| PyValueError::new_err(format!("simulator settings: {e}")))?;
    Ok((scenario_value, options))
}

/// Runs `scenario` (`"hover"`, `"transform"` (Fig. 12), `"vertical-rhombus"` (Fig. 6(c)/15)
/// or `"disturbance"`) with `controller` (`"proposed"`, `"conventional"`, `"paper"`) for
/// `duration` \[s\] (default the scenario's) with noise `seed`; optional MCAP log `mcap`
/// (Foxglove), gimbal roll servo gains `servo_kp` [1/s²], `servo_kd` [1/s] (eq. 13), control
/// `rate` \[Hz\]. `faults`: faults to inject, as on the command line (`"rotor-out@5:2"`,
/// `"mocap-loss@5:0.5"`, …; see `aerolink sim --help`); `rotor_monitor`: rotor-failure detection
/// on or off (default: on for the `rotor-failure` scenarios); the summary's `faults`,
/// `rotors_out` and `rotor_failure` are in `metrics`. `roll_inertia`: the gimbal roll inertia
/// I_φ \[kg m²\] of every gimbal (DRAGON (13), (15), (22), (33); the inertia distal to the
/// roll joint about its axis at θ = 0, set by moving the rotors along their arm, for the world
/// and the controller's model alike; default the quad's own 5.68e-3; `metrics["roll_inertia"]`
/// reports it), in `sim.roll_inertia_range()`; a bad value raises `ValueError` naming it.
/// `physics_dt`: the physics step \[s\] in [1e-5, 0.01] (default 0.001; at most the control
/// period). The GIL is released during the run.
#[pyfunction]
#[pyo3(signature = (scenario, controller="proposed", duration=None, seed=0, *, mcap=None, servo_kp=None, servo_kd=None, rate=None, large_thrust_avoidance=false, faults=Vec::new(), rotor_monitor=None, roll_inertia=None, physics_dt=None))]
#[allow(clippy::too_many_arguments)] // reason: Python keyword arguments
fn run(
    py: Python<'_>,
    scenario: &str,
    controller: &str,
    duration: Option<f64>,
    seed: u64,
    mcap: Option<std::path::PathBuf>,
    servo_kp: Option<f64>,
    servo_kd: Option<f64>,
    rate: Option<f64>,
    large_thrust_avoidance: bool,
    faults: Vec<String>,
    rotor_monitor: Option<bool>,
    roll_inertia: Option<f64>,
    physics_dt: Option<f64>,
) -> PyResult<SimResult> {
    let (scenario_value, mut options) = scenario_options(
        scenario,
        controller,
        duration,
        seed,
        servo_kp,
        servo_kd,
        rate,
        large_thrust_avoidance,
    )?;
    for text in &faults {
        let fault: aerolink_sim::faults::Fault = text
            .parse()
            .map_err(|e| PyValueError::new_err(format!("faults: {e}")))?;
        options.faults.push(fault);
    }
    aerolink_sim::faults::FaultSchedule::new(options.faults.clone(), 4)
        .map_err(|e| PyValueError::new_err(format!("faults: {e}")))?;
    options.rotor_monitor = rotor_monitor;
    options.roll_inertia = roll_inertia;
    if let Some(dt) = physics_dt {
        options.config.physics_dt = dt;
        options
            .config
            .validate()
            .and_then(|_| {
                options
                    .config
                    .check_duration(options.duration.unwrap_or(1.0))
            })
            .map_err(|e| PyValueError::new_err(format!("physics_dt: {e}")))?;
    }
    let model = dragon_quad().map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    // Checked here, before the run, so that a bad value is a ValueError naming it.
    options
        .robot_model(model)
        .map_err(|e| PyValueError::new_err(format!("roll_inertia: {e}")))?;
    let mut logger = mcap_logger(mcap.as_deref())?;
    let mut recorder = Recorder::default();
    let summary = py
        .detach(|| {
            let mut extra: Vec<&mut dyn SimObserver<4>> = vec![&mut recorder];
            if let Some(l) = logger.as_mut() {
                extra.push(l);
            }
            run_scenario(model, scenario_value, &options, &mut extra)
        })
        .map_err(|e| PyRuntimeError::new_err(format!("simulation failed: {e}")))?;
    let metrics = json_dict(py, summary.to_json().to_string())?;
    let r = recorder;
    Ok(SimResult {
        scenario: summary.scenario.to_string(),
        controller: summary.controller.to_string(),
        outcome: summary.outcome.clone(),
        diverged: summary.diverged,
        rms_e_r: array1(py, &summary.rms_e_r),
        rms_e_rot: array1(py, &summary.rms_e_rot),
        gimbal_rate_rms: summary.gimbal_rate_rms,
        gyro_band_power: array1(py, &summary.gyro_band_power),
        max_thrust: summary.max_thrust,
        saturation_time: summary.saturation_time,
        max_position_error: summary.max_position_error,
        sim_time: summary.sim_time,
        wall_time: summary.wall_time,
        time: array1(py, &r.time),
        gyro: series(py, r.gyro, 3),
        angular_velocity: series(py, r.root_angular_velocity, 3),
        phi: series(py, r.phi, 4),
        theta: series(py, r.theta, 4),
        phi_command: series(py, r.phi_command, 4),
        theta_command: series(py, r.theta_command, 4),
        thrust: series(py, r.thrust, 4),
        joints: series(py, r.joints, 6),
        cog_position: series(py, r.cog_position, 3),
        metrics,
    })
}

/// Runs a manipulation scenario of the DRAGON paper (Sec. 5.3–5.4): `"grasp-box"`,
/// `"grasp-cylinder"` (thrust grasp, Alg. 2, transport) or `"push-plate-side"`,
/// `"push-plate-bottom"` (eq. 169–177 with the planner of eq. 173–176) for `duration` \[s\]
/// (default the scenario's) with noise `seed`, optional MCAP log `mcap`. Returns the summary as
/// a dict, the same keys as `aerolink sim <scenario> --json` (`mass_estimate`,
/// `recovery_time`, `joint_torque_mean`, `object_slipped`, `final_orientation_error`,
/// `final_position_error`, …; None where a run ended before the quantity exists). For the
/// grasp scenarios `object_mass` \[kg\] in (0, 5] replaces the object's mass (same shape; None =
/// the scenario's, 0.32 / 1.0 kg); the plate scenarios refuse it. The GIL is released during the
/// run.
#[pyfunction]
#[pyo3(signature = (scenario, duration=None, seed=0, *, mcap=None, object_mass=None))]
fn run_manipulation(
    py: Python<'_>,
    scenario: &str,
    duration: Option<f64>,
    seed: u64,
    mcap: Option<std::path::PathBuf>,
    object_mass: Option<f64>,
) -> PyResult<Py<PyDict>> {
    if let Some(d) = duration {
        if !(d.is_finite() && d > 0.0) {
            return Err(PyValueError::new_err(format!(
                "duration: must be a positive number, got {d}"
            )));
        }
    }
    let grasp = GraspScenario::from_name(scenario);
    let plate = PlateScenario::from_name(scenario);
    if grasp.is_none() && plate.is_none() {
        return Err(PyValueError::new_err(format!(
            "scenario: expected one of {}, got {scenario:?}",
            manipulation_scenarios()
                .iter()
                .map(|(n, _)| format!("{n:?}"))
                .collect::<Vec<_>>()
                .join(", ")
        )));
    }
    if let Some(m) = object_mass {
        if plate.is_some() {
            return Err(PyValueError::new_err(format!(
                "object_mass: only the grasp scenarios take it, not {scenario:?}"
            )));
        }
        if !aerolink_scenarios::grasp::valid_object_mass(m) {
            return Err(PyValueError::new_err(format!(
                "object_mass: must be in (0, {}] kg, got {m}",
                aerolink_scenarios::grasp::MAX_OBJECT_MASS
            )));
        }
    }
    let model = dragon_quad().map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    let mut logger = mcap_logger(mcap.as_deref())?;
    let json = py
        .detach(|| match (grasp, plate) {
            (Some(g), _) => {
                let mut options = GraspOptions {
                    duration,
                    object_mass,
                    ..GraspOptions::default()
                };
                options.config.seed = seed;
                run_grasp_scenario(model, g, &options, logger.as_mut()).map(|s| s.to_json())
            }
            (None, Some(p)) => {
                let mut options = PlateOptions {
                    duration,
                    ..PlateOptions::default()
                };
                options.config.seed = seed;
                run_plate_scenario(model, p, &options, logger.as_mut()).map(|s| s.to_json())
            }
            // Both None was refused above.
            (None, None) => Ok(Default::default()),
        })
        .map_err(|e| PyRuntimeError::new_err(format!("simulation failed: {e}")))?;
    json_dict(py, json.to_string())
}

/// The manipulation scenario names with a one-line description each.
#[pyfunction]
fn manipulation_scenarios() -> Vec<(String, String)> {
    SCENARIOS
        .iter()
        .filter(|s| matches!(s.id.family(), ScenarioFamily::Grasp | ScenarioFamily::Plate))
        .map(|s| (s.name.to_string(), s.description.to_string()))
        .collect()
}

/// `(min, max, own)`: the interval of the gimbal roll inertia I_φ \[kg m²\] that `run(...,
/// roll_inertia=…)` accepts for the quad (`aerolink_sim::world::roll_inertia_range`; below
/// `min` a pitch module would be no physical body, its principal moments breaking the triangle
/// inequality; `max` is `MAX_ROLL_INERTIA`, 1) and the quad's own I_φ (DRAGON (13), (15)).
#[pyfunction]
fn roll_inertia_range() -> PyResult<(f64, f64, f64)> {
    let model = dragon_quad().map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    let (min, max) = aerolink_sim::world::roll_inertia_range(model.params());
    let own = aerolink_sim::world::roll_inertias(model.params())[0];
    Ok((min, max, own))
}

/// The scenario names with a one-line description each.
#[pyfunction]
fn scenarios() -> Vec<(String, String)> {
    SCENARIOS
        .iter()
        .filter(|s| s.id.family() == ScenarioFamily::Flight)
        .map(|s| (s.name.to_string(), s.description.to_string()))
        .collect()
}

/// Adds the sim classes and functions to the native module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<SimResult>()?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(scenarios, m)?)?;
    m.add_function(wrap_pyfunction!(roll_inertia_range, m)?)?;
    m.add_function(wrap_pyfunction!(run_manipulation, m)?)?;
    m.add_function(wrap_pyfunction!(manipulation_scenarios, m)?)?;
    // The largest `object_mass` [kg] of the grasp scenarios (`run_manipulation`).
    m.add(
        "MAX_OBJECT_MASS",
        aerolink_scenarios::grasp::MAX_OBJECT_MASS,
    )?;
    Ok(())
}
