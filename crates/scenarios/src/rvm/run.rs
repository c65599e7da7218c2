//! The RVM experiments on the one loop: [`BarPlant`] (the bar world with its modules' rotors)
//! and [`RvmRun`], the hooks — the modal estimator and LQR at the control rate (RVM (10),
//! Sec. IV-D), the arm's computed torque and the impulses before each physics step, metrics
//! after it.

use aerolink_core::messages::{RvmState, MAX_MODES, MAX_MODULES};
use aerolink_sim::rvm::{
    BarLoads, BarWorld, ComputedTorque, Payload, PlanarArmParams, RvmActuator,
};
use aerolink_sim::{Control, McapLogger, Plant, RunHooks, RunReport, SimError};
use nalgebra::{DVector, Vector2};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde::Serialize;

use super::estimator::ModalEstimator;
use super::link::RvmSetpointSource;
use super::modal::ModalDesign;
use super::SAG_TRIM_GAIN;
use super::{arm_reference, min_jerk, write_scene, RvmOptions, RvmScenario, RVM_TOPIC};
use crate::error::ScenarioError;

/// The bar world with its modules' rotors as a [`Plant`]: the rotors follow their commands
/// (lag and limits), then the bar steps under the loads the hooks set.
pub(crate) struct BarPlant {
    pub(crate) world: BarWorld,
    pub(crate) actuators: Vec<RvmActuator>,
    /// Arm torques and point forces of the next step (set by the hooks).
    pub(crate) loads: BarLoads,
    pub(crate) dt: f64,
    pub(crate) steps: u64,
    pub(crate) control_every: u64,
}

impl Plant for BarPlant {
    fn time(&self) -> f64 {
        self.steps as f64 * self.dt
    }

    fn steps(&self) -> u64 {
        self.steps
    }

    fn control_period_steps(&self) -> u64 {
        self.control_every
    }

    fn step(&mut self) -> Result<(), SimError> {
        let t = self.time();
        for a in self.actuators.iter_mut() {
            a.advance(self.dt);
        }
        self.loads.module_forces = self.actuators.iter().map(|a| a.forces()).collect();
        self.world.step(&self.loads);
        self.steps += 1;
        if self.world.is_finite() {
            Ok(())
        } else {
            Err(SimError::Diverged {
                time: t,
                what: "RVM bar state became non-finite".into(),
            })
        }
    }
}

/// Where the modules and the segment centres sit on the bar's stations: field values there
/// from the station values (exact on rigid segments: a point's normal offset and velocity are
/// affine along its segment).
pub(crate) struct Stations {
    /// (segment, fraction along it) of each module.
    pub(crate) modules: Vec<(usize, f64)>,
    /// Segments of the bar.
    pub(crate) segments: usize,
}

impl Stations {
    /// Values at the modules then the segment centres, from station values `w` and segment
    /// slopes `s`.
    pub(crate) fn centre(&self, w: &[f64], s: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let at = |v: &[f64], j: usize| v.get(j).copied().unwrap_or(0.0);
        let mut wv = Vec::with_capacity(self.modules.len() + self.segments);
        let mut sv = Vec::with_capacity(self.modules.len() + self.segments);
        for (j, frac) in &self.modules {
            wv.push(at(w, *j) * (1.0 - frac) + at(w, j + 1) * frac);
            sv.push(at(s, *j));
        }
        for j in 0..self.segments {
            wv.push(0.5 * (at(w, j) + at(w, j + 1)));
            sv.push(at(s, j));
        }
        (wv, sv)
    }
}

/// The projection of a displacement field on the modes (mass- and inertia-weighted, RVM (5)).
pub(crate) struct Projector {
    pub(crate) rows_phi: Vec<Vec<f64>>,
    pub(crate) rows_dphi: Vec<Vec<f64>>,
    pub(crate) weights: Vec<(f64, f64)>,
}

impl Projector {
    /// Modal coordinates of the field `w` with slopes `slope` at the projector's points.
    pub(crate) fn project(&self, w: &[f64], slope: &[f64]) -> Vec<f64> {
        let m = self.rows_phi.first().map(|r| r.len()).unwrap_or(0);
        let mut d = vec![0.0; m];
        for (((p, dp), (mass, inertia)), (wi, si)) in self
            .rows_phi
            .iter()
            .zip(self.rows_dphi.iter())
            .zip(self.weights.iter())
            .zip(w.iter().zip(slope.iter()))
        {
            for (i, di) in d.iter_mut().enumerate() {
                *di +=
                    mass * p.get(i).unwrap_or(&0.0) * wi + inertia * dp.get(i).unwrap_or(&0.0) * si;
            }
        }
        d
    }
}

/// The state error x̂ − x_target = [v̂; δ̂ − δ_e − target] of the LQR (target: modal
/// deviations from the equilibrium, zero rates).
fn modal_error(vh: &DVector<f64>, dh: &DVector<f64>, target: &[f64]) -> DVector<f64> {
    let m = vh.len();
    let mut x = DVector::zeros(2 * m);
    x.rows_mut(0, m).copy_from(vh);
    for i in 0..m {
        x[m + i] = dh[i] - target.get(i).copied().unwrap_or(0.0);
    }
    x
}

/// Sums for the summary's metrics, taken after physics steps.
#[derive(Debug, Default)]
pub(crate) struct RvmMetrics {
    pub(crate) times: Vec<f64>,
    pub(crate) tips: Vec<f64>,
    pub(crate) energies: Vec<f64>,
    pub(crate) sum_thrust2: f64,
    pub(crate) n_thrust: usize,
    pub(crate) sum_fb2: f64,
    pub(crate) n_fb: usize,
    pub(crate) max_rotor: f64,
    pub(crate) energy: Vec<f64>,
    pub(crate) n_energy: usize,
    pub(crate) est_err2: f64,
    pub(crate) n_est: usize,
    pub(crate) arm_max_error: f64,
    pub(crate) tip_before_samples: Vec<f64>,
}

/// The arm of the experiment: its parameters, base, start pose and computed-torque control
/// with the bar's static load (sagged and compensated, for the rvm-sag ramp).
pub(crate) struct ArmSetup {
    pub(crate) params: PlanarArmParams,
    pub(crate) base: Vector2<f64>,
    pub(crate) ee0: Vector2<f64>,
    pub(crate) q0: Vec<f64>,
    pub(crate) control: ComputedTorque,
    pub(crate) payload_sagged: Payload,
    pub(crate) payload_straight: Payload,
}

/// The hooks of an RVM run.
pub(crate) struct RvmRun<'a> {
    pub(crate) scenario: RvmScenario,
    pub(crate) options: &'a RvmOptions,
    pub(crate) modal: ModalDesign,
    pub(crate) estimator: ModalEstimator,
    pub(crate) projector: Projector,
    pub(crate) stations: Stations,
    pub(crate) phi_tip: DVector<f64>,
    pub(crate) noise_rng: ChaCha8Rng,
    pub(crate) arm: ArmSetup,
    pub(crate) gravity: f64,
    /// (time \[s\], position along the bar \[m\], force normal to it \[N\]).
    pub(crate) impulses: Vec<(f64, f64, f64)>,
    pub(crate) sag_on_time: f64,
    pub(crate) ramp: f64,
    pub(crate) sag_trim: f64,
    pub(crate) control_period: f64,
    pub(crate) log_every: u64,
    pub(crate) sample_every: u64,
    pub(crate) lambda_cmd: Vec<f64>,
    pub(crate) delta_hat: Vec<f64>,
    pub(crate) delta_eq: Vec<f64>,
    pub(crate) energy_eq: f64,
    pub(crate) metrics: RvmMetrics,
    pub(crate) logger: Option<McapLogger>,
    pub(crate) duration: f64,
    /// Setpoints from outside (`serve rvm-…`), consulted at every control update.
    pub(crate) source: Option<&'a mut dyn RvmSetpointSource>,
}

/// A `/rvm` log message.
#[derive(Serialize)]
struct RvmLog<'s> {
    time: f64,
    tip: f64,
    tip_estimate: f64,
    thrust: Vec<f64>,
    lambda_command: &'s [f64],
    delta_hat: &'s [f64],
    q_arm: Vec<f64>,
}

impl RvmRun<'_> {
    /// Whether the RVMs act at `t`, and the rvm-sag feed-forward ramp (1 elsewhere).
    fn phase(&self, t: f64) -> (bool, f64) {
        let active =
            self.options.rvm && (self.scenario != RvmScenario::Sag || t >= self.sag_on_time);
        let ramp_factor = if self.scenario == RvmScenario::Sag {
            min_jerk((t - self.sag_on_time) / self.ramp)
        } else {
            1.0
        };
        (active, ramp_factor)
    }

    fn modes(&self) -> usize {
        self.modal.modes()
    }
}

impl RunHooks<BarPlant> for RvmRun<'_> {
    type Error = ScenarioError;

    fn control(&mut self, plant: &mut BarPlant) -> Result<Control, ScenarioError> {
        let step = plant.steps;
        let t = plant.time();
        let (active, ramp_factor) = self.phase(t);
        let m = self.modes();
        let k_count = plant.actuators.len();
        let world = &plant.world;
        let options = self.options;
        let noise_rng = &mut self.noise_rng;
        let mut noise = |s: f64| s * noise_rng.sample::<f64, _>(StandardNormal);
        let clamp = world.clamp_pose();
        let mut y = DVector::zeros(2 * k_count + 1);
        for k in 0..k_count {
            if let Some(p) = world.module_pose(k) {
                y[k] = clamp.to_local(&p.position).y + noise(options.estimator.position_noise);
                y[k_count + k] = p.angle - clamp.angle + noise(options.estimator.angle_noise);
            }
        }
        y[2 * k_count] = world.tip_deflection() + noise(options.estimator.position_noise);
        let setpoint = match self.source.as_mut() {
            Some(source) if active => source.before_control(t)?,
            Some(source) => {
                // Consulted (pacing, gate) but not applied while the RVM control is off.
                source.before_control(t)?;
                None
            }
            None => None,
        };
        let modal = &self.modal;
        // δ_e and λ_ff of the (ramped) feed-forward, or of the setpoint's (module `link`).
        let (ff, gain_scale, target) = match &setpoint {
            Some(sp) => (
                DVector::from_iterator(
                    k_count,
                    (0..k_count).map(|k| sp.thrust_feedforward.get(k).copied().unwrap_or(0.0)),
                ),
                sp.gain_scale,
                (0..m)
                    .map(|i| {
                        if i < sp.mode_count as usize {
                            sp.modal_target.get(i).copied().unwrap_or(0.0)
                        } else {
                            0.0
                        }
                    })
                    .collect::<Vec<f64>>(),
            ),
            None => (
                &modal.feedforward * (ramp_factor * (1.0 + self.sag_trim)),
                1.0,
                vec![0.0; m],
            ),
        };
        let mut delta_e = modal.delta_e.clone();
        for i in 0..m {
            let w2 = modal.omega[i] * modal.omega[i];
            match &setpoint {
                Some(_) => {
                    let shift: f64 = (0..k_count)
                        .map(|k| modal.b[(i, k)] * (ff[k] - modal.feedforward[k]))
                        .sum();
                    delta_e[i] += shift / w2;
                }
                None => {
                    let bl: f64 = (0..k_count)
                        .map(|k| modal.b[(i, k)] * modal.feedforward[k])
                        .sum();
                    delta_e[i] -= (1.0 - ramp_factor - self.sag_trim) * bl / w2;
                }
            }
        }
        let du = DVector::from_iterator(
            k_count,
            self.lambda_cmd.iter().zip(ff.iter()).map(|(a, b)| a - b),
        );
        self.estimator.update(&du, &y, &delta_e);
        let (mut vh, mut dh) = self.estimator.state();
        if options.true_state_feedback {
            let (w, s) = world.deflection_profile();
            let (wd, sd) = world.deflection_rates();
            let (wc, sc) = self.stations.centre(&w, &s);
            let (wdc, sdc) = self.stations.centre(&wd, &sd);
            let d = self.projector.project(&wc, &sc);
            let v = self.projector.project(&wdc, &sdc);
            dh = DVector::from_iterator(m, d.iter().zip(delta_e.iter()).map(|(a, b)| a - b));
            vh = DVector::from_vec(v);
        }
        for i in 0..m {
            self.delta_hat[i] = dh[i] + delta_e[i];
        }
        let finite_or_zero = |u: &DVector<f64>| -> Vec<f64> {
            u.iter()
                .map(|v| if v.is_finite() { *v } else { 0.0 })
                .collect()
        };
        if active && self.scenario == RvmScenario::Sag {
            let engaged = t >= self.sag_on_time + self.ramp;
            if engaged && setpoint.is_none() && t >= self.sag_on_time + self.ramp + 2.0 {
                self.sag_trim = (self.sag_trim
                    - SAG_TRIM_GAIN * y[2 * k_count] * self.control_period)
                    .clamp(-0.2, 0.2);
            }
            let mut u = ff.clone();
            if engaged {
                u -= &modal.gain * modal_error(&vh, &dh, &target) * gain_scale;
            }
            self.lambda_cmd = finite_or_zero(&u);
            // Thrust vertical in the world: θ_t = ψ_k (measured module angle).
            for (k, a) in plant.actuators.iter_mut().enumerate() {
                if let Some(p) = world.module_pose(k) {
                    a.thrust_angle = p.angle + noise(options.estimator.angle_noise);
                }
            }
        } else if active {
            let u = &ff - &modal.gain * modal_error(&vh, &dh, &target) * gain_scale;
            self.lambda_cmd = finite_or_zero(&u);
            let tip_hat: f64 = (0..m).map(|i| self.phi_tip[i] * self.delta_hat[i]).sum();
            self.metrics.est_err2 += (tip_hat - world.tip_deflection()).powi(2);
            self.metrics.n_est += 1;
            for (l, f) in self.lambda_cmd.iter().zip(ff.iter()) {
                self.metrics.sum_fb2 += (l - f).powi(2);
                self.metrics.n_fb += 1;
            }
        } else {
            self.lambda_cmd = vec![0.0; k_count];
        }
        for (a, l) in plant.actuators.iter_mut().zip(self.lambda_cmd.iter()) {
            a.command(*l);
        }
        if let Some(source) = self.source.as_mut() {
            let mut state = RvmState {
                module_count: k_count.min(MAX_MODULES) as u32,
                mode_count: m.min(MAX_MODES) as u32,
                time: t,
                tip_deflection: plant.world.tip_deflection(),
                ..RvmState::default()
            };
            for (dst, src) in state.modal_position.iter_mut().zip(self.delta_hat.iter()) {
                *dst = *src;
            }
            for (dst, src) in state.modal_velocity.iter_mut().zip(vh.iter()) {
                *dst = *src;
            }
            for (dst, a) in state.thrust.iter_mut().zip(plant.actuators.iter()) {
                *dst = a.produced_thrust();
            }
            source.after_control(&state)?;
        }
        if let Some(l) = self.logger.as_mut() {
            if step.is_multiple_of(self.log_every.max(plant.control_every)) || step == 0 {
                let thrust: Vec<f64> = plant
                    .actuators
                    .iter()
                    .map(|a| a.produced_thrust())
                    .collect();
                let tip_hat: f64 = (0..m).map(|i| self.phi_tip[i] * self.delta_hat[i]).sum();
                let (q, _) = plant.world.arm_state();
                l.write_json(
                    RVM_TOPIC,
                    t,
                    &RvmLog {
                        time: t,
                        tip: plant.world.tip_deflection(),
                        tip_estimate: tip_hat,
                        thrust,
                        lambda_command: &self.lambda_cmd,
                        delta_hat: &self.delta_hat,
                        q_arm: q,
                    },
                )?;
                write_scene(l, t, &plant.world, &plant.actuators)?;
            }
        }
        Ok(Control::Applied)
    }

    /// The arm's computed torque at the physics rate (in rvm-sag the bar's static load follows
    /// the ramp from the sagged load to that of the compensated straight bar), and the
    /// impulses acting during the step.
    fn before_step(&mut self, plant: &mut BarPlant) -> Result<(), ScenarioError> {
        let t = plant.time();
        let (active, ramp_factor) = self.phase(t);
        let arm = &mut self.arm;
        if self.scenario == RvmScenario::Sag {
            let r = if active { ramp_factor } else { 0.0 };
            arm.control.payload.mass =
                (1.0 - r) * arm.payload_sagged.mass + r * arm.payload_straight.mass;
            arm.control.payload.moment =
                (1.0 - r) * arm.payload_sagged.moment + r * arm.payload_straight.moment;
        }
        let (q_ref, qd_ref, qdd_ref) =
            arm_reference(&arm.params, &arm.base, &arm.ee0, self.scenario, t, &arm.q0);
        let (q, qd) = plant.world.arm_state();
        let tau = arm.control.torques(
            &arm.params,
            &q_ref,
            &qd_ref,
            &qdd_ref,
            &q,
            &qd,
            self.gravity,
            plant.dt,
        );
        let (ee, _) = arm.params.forward(&arm.base, &q);
        let (ee_ref, _) = arm.params.forward(&arm.base, &q_ref);
        self.metrics.arm_max_error = self.metrics.arm_max_error.max((ee - ee_ref).norm());
        plant.loads.arm_torques = tau;
        plant.loads.point_forces.clear();
        for (ti, x, f) in &self.impulses {
            if t >= *ti && t < ti + self.options.impulse_duration {
                plant.loads.point_forces.push((*x, Vector2::new(0.0, *f)));
            }
        }
        Ok(())
    }

    fn after_step(&mut self, plant: &mut BarPlant) -> Result<(), ScenarioError> {
        let step = plant.steps.saturating_sub(1);
        if !step.is_multiple_of(self.sample_every) {
            return Ok(());
        }
        let t = step as f64 * plant.dt;
        let (active, ramp_factor) = self.phase(t);
        let world = &plant.world;
        let metrics = &mut self.metrics;
        let tip = world.tip_deflection();
        metrics.times.push(t + plant.dt);
        metrics.tips.push(tip);
        metrics
            .energies
            .push(world.mechanical_energy() - self.energy_eq);
        if self.scenario == RvmScenario::Sag && t > self.sag_on_time - 1.0 && t < self.sag_on_time {
            metrics.tip_before_samples.push(tip);
        }
        for a in &plant.actuators {
            for f in a.rotor_thrusts() {
                metrics.sum_thrust2 += f * f;
                metrics.n_thrust += 1;
                metrics.max_rotor = metrics.max_rotor.max(f.abs());
            }
        }
        let (w, s) = world.deflection_profile();
        let (wd, sd) = world.deflection_rates();
        let (wc, sc) = self.stations.centre(&w, &s);
        let (wdc, sdc) = self.stations.centre(&wd, &sd);
        let d = self.projector.project(&wc, &sc);
        let v = self.projector.project(&wdc, &sdc);
        let modal = &self.modal;
        for (i, e) in metrics.energy.iter_mut().enumerate() {
            let ref_i = if active {
                modal.delta_e[i] * ramp_factor + self.delta_eq[i] * (1.0 - ramp_factor)
            } else {
                self.delta_eq[i]
            };
            *e += 0.5 * (v[i] * v[i] + modal.omega[i].powi(2) * (d[i] - ref_i).powi(2));
        }
        metrics.n_energy += 1;
        Ok(())
    }

    fn finish(&mut self, plant: &BarPlant, _report: &RunReport) -> Result<(), ScenarioError> {
        if let Some(mut l) = self.logger.take() {
            write_scene(&mut l, self.duration, &plant.world, &plant.actuators)?;
            l.finish()?;
        }
        Ok(())
    }
}
