//! The momentum-based external wrench observer (DRAGON paper, eq. 103–104) in the simulation
//! loop, fed by what the robot measures.
//!
//! [`WrenchObserverProbe`] is a [`SimObserver`]: at every control update it runs the core's
//! [`ExternalWrenchObserver`] on the sensor readings the controller saw (motion capture, gyro,
//! encoders) and on the **applied** rotor wrench: the thrust the rotors produced over the control
//! period (the simulated rotor output of eq. 11–12, averaged over the physics steps, as an ESC's
//! speed feedback would give it) mapped through Q at the measured gimbal angles (eq. 3). The
//! commanded thrust is used only when no physics step has run yet.

use aerolink_core::control::observer::{ExternalWrenchObserver, ObserverConfig};
use aerolink_core::multilink::wrench::achieved_wrench;
use aerolink_core::multilink::RobotModel;
use nalgebra::{Matrix3, Vector3, Vector6};

use crate::controller::ControllerOutput;
use crate::sensors::SensorReadings;
use crate::simulation::{SimObserver, Simulation};
use crate::SimError;

/// One observer sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WrenchEstimateSample {
    /// Simulated time of the control update \[s\].
    pub time: f64,
    /// ŵ_ex of eq. 104: force in `{W}` \[N\] and torque about the CoG in `{CoG}` \[N m\].
    pub estimate: Vector6<f64>,
    /// `{W}R_{CoG}` of the estimate (to express the torque in the world frame).
    pub cog_attitude: Matrix3<f64>,
    /// Mean applied rotor wrench over the period, `[{CoG}f; {CoG}τ]` (eq. 3).
    pub applied_wrench: Vector6<f64>,
}

/// Runs eq. 103–104 at the control rate on the sensor readings and the applied thrust, and
/// keeps the estimates.
#[derive(Debug, Clone)]
pub struct WrenchObserverProbe<const N: usize> {
    model: RobotModel<N>,
    observer: ExternalWrenchObserver,
    thrust_sum: [f64; N],
    thrust_samples: u32,
    last_time: Option<f64>,
    /// Every estimate, one per control update after the first (which only records t0).
    pub history: Vec<WrenchEstimateSample>,
}

impl<const N: usize> WrenchObserverProbe<N> {
    /// A probe for `model` with the observer gains of `config` (Table 2 by default).
    pub fn new(model: RobotModel<N>, config: ObserverConfig) -> Result<Self, SimError> {
        Ok(Self {
            model,
            observer: ExternalWrenchObserver::new(config)?,
            thrust_sum: [0.0; N],
            thrust_samples: 0,
            last_time: None,
            history: Vec::new(),
        })
    }

    /// The last estimate ŵ_ex (zero before the second control update).
    pub fn estimate(&self) -> Vector6<f64> {
        self.observer.estimate()
    }

    /// Mean thrust since the last control update, or the command if no step has run.
    fn applied_thrust(&self, sim: &Simulation<N>) -> [f64; N] {
        if self.thrust_samples == 0 {
            return sim.command().lambda;
        }
        let n = f64::from(self.thrust_samples);
        self.thrust_sum.map(|s| s / n)
    }
}

impl<const N: usize> SimObserver<N> for WrenchObserverProbe<N> {
    fn on_step(&mut self, sim: &Simulation<N>) -> Result<(), SimError> {
        for (sum, t) in self.thrust_sum.iter_mut().zip(sim.thrust()) {
            *sum += t;
        }
        self.thrust_samples = self.thrust_samples.saturating_add(1);
        Ok(())
    }

    fn on_control(
        &mut self,
        sim: &Simulation<N>,
        sensors: &SensorReadings<N>,
        _output: &ControllerOutput<N>,
    ) -> Result<(), SimError> {
        let lambda = self.applied_thrust(sim);
        self.thrust_sum = [0.0; N];
        self.thrust_samples = 0;
        let kin = self
            .model
            .kinematics(&sensors.joints, &sensors.phi, &sensors.theta)?;
        let state = sensors.robot_estimate().cog_state(&kin);
        let applied = achieved_wrench(&kin, &lambda);
        let time = sensors.time;
        let dt = match self.last_time {
            Some(t) if time > t => time - t,
            // The first update (or a repeated time stamp) only records the sample.
            _ => {
                self.last_time = Some(time);
                self.observer.reset();
                self.observer.update_with_kinematics(
                    &kin,
                    &state,
                    &applied,
                    self.model.gravity(),
                    1.0,
                )?;
                return Ok(());
            }
        };
        self.last_time = Some(time);
        let estimate = self.observer.update_with_kinematics(
            &kin,
            &state,
            &applied,
            self.model.gravity(),
            dt,
        )?;
        self.history.push(WrenchEstimateSample {
            time,
            estimate,
            cog_attitude: state.attitude,
            applied_wrench: applied,
        });
        Ok(())
    }
}

/// The world-frame force part of an estimate \[N\].
pub fn estimated_force(sample: &WrenchEstimateSample) -> Vector3<f64> {
    sample.estimate.fixed_rows::<3>(0).into_owned()
}
