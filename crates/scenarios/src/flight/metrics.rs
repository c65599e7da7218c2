//! The flight scenarios' tracking metrics (Fig. 12–15): RMS errors, gimbal rates, the gyro
//! spectrum in the bands of Fig. 14, thrust and saturation, sampled once per physics step.

use aerolink_core::control::pose::attitude_error;
use aerolink_sim::{SimError, SimObserver, Simulation};
use nalgebra::{Matrix3, Vector3};

/// Frequency bands of the gyro spectrum \[Hz\] (Fig. 14).
pub const GYRO_BANDS: [(f64, f64); 5] = [
    (0.0, 1.0),
    (1.0, 5.0),
    (5.0, 10.0),
    (10.0, 20.0),
    (20.0, 50.0),
];

/// Collects the scenario metrics from the true state.
#[derive(Debug, Clone, Default)]
pub struct FlightMetrics {
    settle_time: f64,
    position: Vector3<f64>,
    attitude: Matrix3<f64>,
    sum_e_r: Vector3<f64>,
    sum_e_rot: Vector3<f64>,
    samples: usize,
    sum_phi_rate: f64,
    phi_samples: usize,
    gyro: Vec<Vector3<f64>>,
    gyro_dt: f64,
    /// Largest thrust \[N\].
    pub max_thrust: f64,
    /// Time spent with a rotor's thrust at a limit \[s\]: at its minimum λ_min or at its maximum
    /// (a weak rotor's: its fault cap). A rotor that is out (cap 0) does not count.
    pub saturation_time: f64,
    /// Largest ‖e_r‖ after the settle time \[m\].
    pub max_position_error: f64,
    /// ‖e_r‖ and ‖e_R‖ at the last sample [m, rad].
    pub final_error: (f64, f64),
}

/// The true state the flight metrics sample after a physics step (from any engine).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MetricsSample<'a, const N: usize> {
    /// Simulated time after the step \[s\].
    pub time: f64,
    /// Physics steps taken, this one included.
    pub steps: u64,
    /// Physics step \[s\].
    pub physics_dt: f64,
    /// System CoG, world \[m\].
    pub cog: Vector3<f64>,
    /// Root-link attitude `{W}R_{L_1}`.
    pub root_attitude: Matrix3<f64>,
    /// Root-link angular velocity, world [rad/s].
    pub root_angular_velocity: Vector3<f64>,
    /// Gimbal roll rates φ̇ [rad/s].
    pub phi_rate: &'a [f64; N],
    /// Thrusts the rotors produce \[N\].
    pub thrust: &'a [f64; N],
    /// Thrust limits `[λ_min, λ_max]` per rotor \[N\].
    pub thrust_limits: &'a [[f64; 2]; N],
    /// The faults' cap on each rotor's thrust \[N\] (∞ when healthy, 0 when out).
    pub thrust_cap: &'a [f64; N],
}

impl FlightMetrics {
    /// Metrics after `settle_time` \[s\] of the errors from the CoG setpoint `position`
    /// (world \[m\]) and the attitude `attitude` ({W}R, compared with the root link's).
    pub fn new(settle_time: f64, position: Vector3<f64>, attitude: Matrix3<f64>) -> Self {
        Self {
            settle_time,
            position,
            attitude,
            ..Self::default()
        }
    }

    /// Samples taken after the settle time (0 for a run that ended before it: its window
    /// metrics are then undefined, not 0).
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// RMS of e_r per axis \[m\].
    pub fn rms_e_r(&self) -> [f64; 3] {
        let n = self.samples.max(1) as f64;
        [
            (self.sum_e_r.x / n).sqrt(),
            (self.sum_e_r.y / n).sqrt(),
            (self.sum_e_r.z / n).sqrt(),
        ]
    }

    /// RMS of e_R per axis \[rad\].
    pub fn rms_e_rot(&self) -> [f64; 3] {
        let n = self.samples.max(1) as f64;
        [
            (self.sum_e_rot.x / n).sqrt(),
            (self.sum_e_rot.y / n).sqrt(),
            (self.sum_e_rot.z / n).sqrt(),
        ]
    }

    /// RMS of the gimbal roll rates φ̇ over all rotors [rad/s].
    pub fn gimbal_rate_rms(&self) -> f64 {
        (self.sum_phi_rate / self.phi_samples.max(1) as f64).sqrt()
    }

    /// Power of the gyro signal (root angular velocity, all axes) in [`GYRO_BANDS`]
    /// [(rad/s)²], from a DFT of the samples after the settle time.
    pub fn gyro_band_power(&self) -> Vec<f64> {
        let n = self.gyro.len();
        let mut bands = vec![0.0; GYRO_BANDS.len()];
        if n < 8 || self.gyro_dt <= 0.0 {
            return bands;
        }
        let mean = self.gyro.iter().sum::<Vector3<f64>>() / n as f64;
        let df = 1.0 / (n as f64 * self.gyro_dt);
        for k in 1..n / 2 {
            let f = k as f64 * df;
            let Some(b) = GYRO_BANDS.iter().position(|(lo, hi)| f >= *lo && f < *hi) else {
                continue;
            };
            let mut power = 0.0;
            for axis in 0..3 {
                let (mut re, mut im) = (0.0, 0.0);
                for (j, g) in self.gyro.iter().enumerate() {
                    let a = -2.0 * std::f64::consts::PI * (k * j) as f64 / n as f64;
                    let v = g[axis] - mean[axis];
                    re += v * a.cos();
                    im += v * a.sin();
                }
                // One-sided power of the mean square (Parseval).
                power += 2.0 * (re * re + im * im) / (n as f64 * n as f64);
            }
            bands[b] += power;
        }
        bands
    }
}

impl FlightMetrics {
    /// Takes one sample of the true state (every 5 ms of simulated time after the settle time;
    /// other calls are ignored).
    pub fn sample<const N: usize>(&mut self, m: &MetricsSample<'_, N>) {
        if m.time < self.settle_time {
            return;
        }
        let every = ((0.005 / m.physics_dt).round() as u64).max(1);
        if !m.steps.is_multiple_of(every) {
            return;
        }
        self.gyro_dt = every as f64 * m.physics_dt;
        let r = m.root_attitude;
        self.gyro.push(r.transpose() * m.root_angular_velocity);
        let e = m.cog - self.position;
        self.sum_e_r += e.component_mul(&e);
        let e_rot = attitude_error(&r, &self.attitude);
        self.sum_e_rot += e_rot.component_mul(&e_rot);
        self.max_position_error = self.max_position_error.max(e.norm());
        self.final_error = (e.norm(), e_rot.norm());
        self.samples += 1;
        for p in m.phi_rate.iter() {
            self.sum_phi_rate += p * p;
            self.phi_samples += 1;
        }
        let mut saturated = false;
        for ((l, lim), cap) in m
            .thrust
            .iter()
            .zip(m.thrust_limits.iter())
            .zip(m.thrust_cap.iter())
        {
            self.max_thrust = self.max_thrust.max(*l);
            // A rotor that is out gives nothing: not a saturation.
            if *cap > 0.0 {
                saturated |= *l >= lim[1].min(*cap) - 1e-9 || *l <= lim[0] + 1e-9;
            }
        }
        if saturated {
            self.saturation_time += self.gyro_dt;
        }
    }
}

impl<const N: usize> SimObserver<N> for FlightMetrics {
    fn on_step(&mut self, sim: &Simulation<N>) -> Result<(), SimError> {
        let (cog, _) = sim.cog();
        let (_, w) = sim.root_twist();
        let js = sim.joint_state();
        let limits = sim.model().thrust_limits();
        self.sample(&MetricsSample {
            time: sim.time(),
            steps: sim.steps(),
            physics_dt: sim.config().physics_dt,
            cog,
            root_attitude: sim.root_pose().rotation.to_rotation_matrix().into_inner(),
            root_angular_velocity: w,
            phi_rate: &js.phi_rate,
            thrust: sim.thrust(),
            thrust_limits: &limits,
            thrust_cap: sim.thrust_cap(),
        });
        Ok(())
    }
}
