//! The summary of a flight scenario run and its JSON form (the `aerolink sim … --json`
//! output and Python's `sim.run` metrics).

use serde::Serialize;
use serde_json::Value;

use super::{RotorFailureSummary, GYRO_BANDS};

/// The summary of a scenario run (the `aerolink sim … --json` output).
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioSummary {
    /// Scenario name.
    pub scenario: &'static str,
    /// Controller name.
    pub controller: &'static str,
    /// RMS of e_r per axis after the settle time \[m\].
    pub rms_e_r: [f64; 3],
    /// RMS of e_R per axis after the settle time \[rad\].
    pub rms_e_rot: [f64; 3],
    /// RMS of the gimbal roll rates [rad/s].
    pub gimbal_rate_rms: f64,
    /// Gyro power per band of [`GYRO_BANDS`] [(rad/s)²].
    pub gyro_band_power: Vec<f64>,
    /// Largest thrust \[N\].
    pub max_thrust: f64,
    /// Largest ‖λ − λ_tr‖∞ of one control cycle \[N\]: the refined thrusts against the rough
    /// ones of stage 1, the gap DRAGON Alg. 1 bounds by Δλ (Sec. 3.6.1).
    pub max_thrust_gap: f64,
    /// Largest change of a commanded thrust between consecutive control cycles \[N\].
    pub max_thrust_step: f64,
    /// Control cycles in which Alg. 1 engaged, and all control cycles.
    pub large_thrust_cycles: (u64, u64),
    /// Time with a thrust at a limit \[s\].
    pub saturation_time: f64,
    /// Largest ‖e_r‖ after the settle time \[m\].
    pub max_position_error: f64,
    /// ‖e_r‖ \[m\] and ‖e_R‖ \[rad\] at the end of the run.
    pub final_error: (f64, f64),
    /// Whether the run diverged, and when \[s\].
    pub diverged: Option<f64>,
    /// How the run ended.
    pub outcome: String,
    /// Simulated time \[s\].
    pub sim_time: f64,
    /// Wall time \[s\].
    pub wall_time: f64,
    /// Metric samples after the settle time (every 5 ms). 0 when the run ended within the
    /// settle time: the window metrics (RMS errors, gimbal rate, gyro bands, maximum thrust,
    /// saturation time, maximum and final errors) are then undefined, `null` in the JSON.
    pub metric_samples: usize,
    /// The faults scheduled (the scenario's own and the options').
    pub faults: Vec<aerolink_sim::faults::Fault>,
    /// Rotors the controller had marked out at the end (1-based).
    pub rotors_out: Vec<usize>,
    /// What happened around the first rotor failure, if a rotor failed.
    pub rotor_failure: Option<RotorFailureSummary>,
    /// I_φ of each gimbal of the simulated robot about its roll axis at θ = 0 \[kg m²\]
    /// (DRAGON (13), (15); `aerolink_sim::world::roll_inertias`): the robot's own or
    /// `ScenarioOptions::roll_inertia`. Empty when the engine did not report it.
    pub roll_inertia: Vec<f64>,
    /// Whether the controller held its integrators after clamped commands
    /// (`ScenarioOptions::integrator_hold`, anti-windup at the rotors' limits).
    pub integrator_hold: bool,
    /// Whether the gimbal commands carried the integral correction of the servos'
    /// steady-state error (`ScenarioOptions::gimbal_integral`).
    pub gimbal_integral: bool,
}

impl ScenarioSummary {
    /// Simulated seconds per wall second.
    pub fn real_time_factor(&self) -> f64 {
        self.sim_time / self.wall_time.max(1e-9)
    }

    /// The summary as JSON (its [`Serialize`] form).
    pub fn to_json(&self) -> Value {
        serde_json::to_value(self).unwrap_or_default()
    }
}

/// The JSON form of a [`ScenarioSummary`] (the `--json` output and Python's `sim.run`).
#[derive(Serialize)]
struct ScenarioSummaryJson<'a> {
    scenario: &'a str,
    controller: &'a str,
    rms_e_r: Option<[f64; 3]>,
    #[serde(rename = "rms_e_R")]
    rms_e_rot: Option<[f64; 3]>,
    gimbal_rate_rms: Option<f64>,
    gyro_band_power: Option<&'a [f64]>,
    gyro_bands_hz: [[f64; 2]; GYRO_BANDS.len()],
    max_thrust: Option<f64>,
    max_thrust_gap: f64,
    max_thrust_step: f64,
    large_thrust_cycles: u64,
    control_cycles: u64,
    saturation_time: Option<f64>,
    max_position_error: Option<f64>,
    final_position_error: Option<f64>,
    final_attitude_error: Option<f64>,
    metric_samples: usize,
    diverged: bool,
    diverged_at: Option<f64>,
    outcome: &'a str,
    sim_time: f64,
    wall_time: f64,
    real_time_factor: f64,
    faults: &'a [aerolink_sim::faults::Fault],
    rotors_out: &'a [usize],
    rotor_failure: Option<&'a RotorFailureSummary>,
    roll_inertia: &'a [f64],
    integrator_hold: bool,
    gimbal_integral: bool,
}

impl Serialize for ScenarioSummary {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        // The window metrics are undefined (null) without a sample after the settle time.
        fn window<T>(samples: usize, v: T) -> Option<T> {
            (samples > 0).then_some(v)
        }
        let n = self.metric_samples;
        ScenarioSummaryJson {
            scenario: self.scenario,
            controller: self.controller,
            rms_e_r: window(n, self.rms_e_r),
            rms_e_rot: window(n, self.rms_e_rot),
            gimbal_rate_rms: window(n, self.gimbal_rate_rms),
            gyro_band_power: window(n, &self.gyro_band_power[..]),
            gyro_bands_hz: GYRO_BANDS.map(|(a, b)| [a, b]),
            max_thrust: window(n, self.max_thrust),
            max_thrust_gap: self.max_thrust_gap,
            max_thrust_step: self.max_thrust_step,
            large_thrust_cycles: self.large_thrust_cycles.0,
            control_cycles: self.large_thrust_cycles.1,
            saturation_time: window(n, self.saturation_time),
            max_position_error: window(n, self.max_position_error),
            final_position_error: window(n, self.final_error.0),
            final_attitude_error: window(n, self.final_error.1),
            metric_samples: self.metric_samples,
            diverged: self.diverged.is_some(),
            diverged_at: self.diverged,
            outcome: &self.outcome,
            sim_time: self.sim_time,
            wall_time: self.wall_time,
            real_time_factor: self.real_time_factor(),
            faults: &self.faults,
            rotors_out: &self.rotors_out,
            rotor_failure: self.rotor_failure.as_ref(),
            roll_inertia: &self.roll_inertia,
            integrator_hold: self.integrator_hold,
            gimbal_integral: self.gimbal_integral,
        }
        .serialize(serializer)
    }
}
