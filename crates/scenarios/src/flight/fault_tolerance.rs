//! Flying through a rotor failure: the `rotor-failure` scenarios' faults, the three-rotor form
//! the joints move to once a rotor is found failed, and the metrics of the acceptance
//! (detection delay, altitude loss, tracking from 3 s after the failure).
//!
//! Why the joints move: with one rotor out the three others must carry m g in the proportions
//! of the CoG's barycentric coordinates in their triangle (force and roll/pitch balance with
//! near-vertical thrusts). In the normal form the CoG lies near or beyond the line between the
//! two rotors next to the lost one, and those would have to give 31–41 N, more than the
//! paper's rotors' 30 N (test `three_rotors_cannot_hold_the_normal_form_within_the_paper_rotors_30_n`
//! in `aerolink-core`). Moving the joints moves the CoG into the triangle:
//! [`three_rotor_form`] searches the joint angles (within `max_change` of where they are) whose
//! three-rotor hover needs the least thrust of its strongest rotor, and
//! [`reconfiguration_form`] takes the nearest such form that fits within the rotors' limits.

use aerolink_core::control::allocation::{
    AllocationRequest, AllocationStatus, Allocator, AllocatorConfig, Command,
};
use aerolink_core::multilink::{JointAngles, RobotModel};
use aerolink_sim::faults::{Fault, FaultKind};
use aerolink_sim::{SimError, SimObserver, Simulation};
use nalgebra::{Matrix3, Vector3};
use serde::Serialize;

use super::Scenario;

/// The rotor the `rotor-failure` scenarios stop (0-based: rotor 2 of the paper's numbering).
pub const FAILED_ROTOR: usize = 1;

/// Largest change of a joint angle [`three_rotor_form`] considers \[rad\] (about 3.2 s at the
/// quad's joint speed limit of 0.31 rad/s).
pub const MAX_FORM_CHANGE: f64 = 1.0;

/// How far inside the joint limits [`three_rotor_form`] keeps its targets \[rad\]: a joint
/// servo settling on a target at the limit overshoots it slightly (0.6 mrad seen), and the
/// controller refuses measured joint angles beyond the limits, which ended such a run. A joint
/// whose range is narrower than twice this keeps its own limits.
pub const FORM_JOINT_MARGIN: f64 = 0.01;

impl Scenario {
    /// The faults the scenario itself injects (none for the scenarios without a failure).
    pub fn faults(&self) -> Vec<Fault> {
        let at = match self {
            Scenario::RotorFailure | Scenario::RotorFailureRhombus => 5.0,
            // The transformation runs from 2 s to about 12 s (π rad at 0.31 rad/s).
            Scenario::RotorFailureTransform => 7.0,
            _ => return Vec::new(),
        };
        vec![Fault {
            time: at,
            kind: FaultKind::RotorOut {
                rotor: FAILED_ROTOR,
            },
        }]
    }

    /// Whether the scenario turns the rotor monitor and the reconfiguration on by default.
    pub fn expects_rotor_failure(&self) -> bool {
        matches!(
            self,
            Scenario::RotorFailure
                | Scenario::RotorFailureTransform
                | Scenario::RotorFailureRhombus
        )
    }
}

/// The hover allocation with rotor `out` allocated nothing, at joint angles `q` and CoG
/// attitude `attitude`, for rotors without an upper thrust limit (so that the numbers say how
/// much the strongest rotor would have to give): `(largest λ, shortfall)` \[N\], where the
/// shortfall `Σ max(0, λ_min − λ_i cos φ_i cos θ_i)` over the remaining rotors is zero only
/// when each of them pushes up with at least λ_min (a rotor turned over, φ ≈ ±π, is what the
/// allocation does when the CoG lies outside the three rotors' triangle). `None` when the
/// allocation does not converge.
pub fn three_rotor_hover<const N: usize>(
    model: &RobotModel<N>,
    q: &JointAngles<N>,
    attitude: &Matrix3<f64>,
    out: usize,
) -> Option<(f64, f64)> {
    hover_without(&without_thrust_limit(model)?, q, attitude, out)
}

/// `model` with rotors that give up to 10⁴ N (no upper thrust limit in practice).
fn without_thrust_limit<const N: usize>(model: &RobotModel<N>) -> Option<RobotModel<N>> {
    let mut params = *model.params();
    for link in params.links.iter_mut() {
        link.gimbal.thrust_max = 1e4;
    }
    RobotModel::new(params).ok()
}

/// [`three_rotor_hover`] for a model already without the upper thrust limit.
fn hover_without<const N: usize>(
    unlimited: &RobotModel<N>,
    q: &JointAngles<N>,
    attitude: &Matrix3<f64>,
    out: usize,
) -> Option<(f64, f64)> {
    let params = unlimited.params();
    let kin = unlimited.kinematics(q, &[0.0; N], &[0.0; N]).ok()?;
    let mut allocator = Allocator::new(AllocatorConfig {
        singularity_avoidance: false,
        ..AllocatorConfig::default()
    });
    let mut mask = [false; N];
    *mask.get_mut(out)? = true;
    allocator.set_rotors_out(mask);
    let mut command = Command::default();
    let request = AllocationRequest::wrench(unlimited.gravity_wrench(attitude));
    let report = allocator
        .allocate(unlimited, &kin, &request, &mut command)
        .ok()?;
    if report.status != AllocationStatus::Converged {
        return None;
    }
    let mut shortfall = 0.0;
    for (i, link) in params.links.iter().enumerate() {
        if i == out {
            continue;
        }
        let (l, p, t) = (
            command.lambda.get(i)?,
            command.phi.get(i)?,
            command.theta.get(i)?,
        );
        shortfall += (link.gimbal.thrust_min - l * p.cos() * t.cos()).max(0.0);
    }
    Some((
        command.lambda.iter().fold(0.0_f64, |m, l| m.max(*l)),
        shortfall,
    ))
}

/// The joint angles within `max_change` \[rad\] of `start` (and [`FORM_JOINT_MARGIN`] inside
/// the joint limits) at which the
/// three-rotor hover (rotor `out` lost) has every remaining rotor pushing up and needs the
/// least thrust of its strongest rotor ([`three_rotor_hover`]): a pattern search (steps 0.2,
/// 0.1, 0.05, 0.025 rad on each joint coordinate) on `largest λ + 10 · shortfall`. Returns the
/// form and the largest thrust its hover needs \[N\] (`None` when no form within reach has
/// every rotor up: the form returned then is the one closest to it).
pub fn three_rotor_form<const N: usize>(
    model: &RobotModel<N>,
    start: &JointAngles<N>,
    attitude: &Matrix3<f64>,
    out: usize,
    max_change: f64,
) -> (JointAngles<N>, Option<f64>) {
    // The model without the thrust limit is built once for the whole search.
    let Some(unlimited) = without_thrust_limit(model) else {
        return (*start, None);
    };
    let score = |q: &JointAngles<N>| {
        hover_without(&unlimited, q, attitude, out).map(|(l, short)| (l + 10.0 * short, l, short))
    };
    let mut best = *start;
    let mut best_value = score(start);
    let joints = N.saturating_sub(1);
    for step in [0.2, 0.1, 0.05, 0.025] {
        for _pass in 0..20 {
            let mut improved = false;
            for coordinate in 0..2 * joints {
                for sign in [1.0, -1.0] {
                    let mut trial = best;
                    let (k, yaw) = (coordinate / 2, coordinate % 2 == 1);
                    let Some(link) = model.params().links.get(k) else {
                        continue;
                    };
                    let (slot, from, limits) = if yaw {
                        (
                            trial.yaw.get_mut(k),
                            start.yaw.get(k),
                            link.joint.yaw_limits,
                        )
                    } else {
                        (
                            trial.pitch.get_mut(k),
                            start.pitch.get(k),
                            link.joint.pitch_limits,
                        )
                    };
                    let (Some(slot), Some(&from)) = (slot, from) else {
                        continue;
                    };
                    let reach = max_change.max(0.0);
                    // The limits less the margin, or the limits themselves for a joint
                    // whose range is narrower than twice the margin.
                    let (lo, hi) = if limits[0] + FORM_JOINT_MARGIN <= limits[1] - FORM_JOINT_MARGIN
                    {
                        (limits[0] + FORM_JOINT_MARGIN, limits[1] - FORM_JOINT_MARGIN)
                    } else {
                        (limits[0], limits[1])
                    };
                    let v = within(
                        within(*slot + sign * step, from - reach, from + reach),
                        lo,
                        hi,
                    );
                    if v == *slot {
                        continue;
                    }
                    *slot = v;
                    let value = score(&trial);
                    let better = match (value, best_value) {
                        (Some(v), Some(b)) => v.0 < b.0 - 1e-6,
                        (Some(_), None) => true,
                        _ => false,
                    };
                    if better {
                        best = trial;
                        best_value = value;
                        improved = true;
                    }
                }
            }
            if !improved {
                break;
            }
        }
    }
    let thrust = best_value.and_then(|(_, l, short)| (short <= 0.0).then_some(l));
    (best, thrust)
}

/// `x` clamped to `[lo, hi]` without `f64::clamp`'s panic on an empty or NaN interval (then
/// the midpoint).
fn within(x: f64, lo: f64, hi: f64) -> f64 {
    if lo <= hi {
        x.max(lo).min(hi)
    } else {
        0.5 * (lo + hi)
    }
}

/// Share of the remaining rotors' maximum thrust the three-rotor form's hover may need: the
/// rest is left for control.
pub const FORM_THRUST_MARGIN: f64 = 0.9;

/// The form the joints go to once rotor `out` is lost: the nearest one that fits, i.e. the
/// [`three_rotor_form`] of the smallest reach in 0.2, 0.4, …, [`MAX_FORM_CHANGE`] rad whose
/// hover needs at most [`FORM_THRUST_MARGIN`] of the weakest remaining rotor's maximum thrust
/// (the joints get there sooner, and the thrusts saturate for less time); the best form
/// within [`MAX_FORM_CHANGE`] when none fits.
pub fn reconfiguration_form<const N: usize>(
    model: &RobotModel<N>,
    start: &JointAngles<N>,
    attitude: &Matrix3<f64>,
    out: usize,
) -> (JointAngles<N>, Option<f64>) {
    let limit = model
        .params()
        .links
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != out)
        .map(|(_, l)| l.gimbal.thrust_max)
        .fold(f64::INFINITY, f64::min)
        * FORM_THRUST_MARGIN;
    let mut last = (*start, None);
    for k in 1..=5 {
        let reach = MAX_FORM_CHANGE * f64::from(k) / 5.0;
        last = three_rotor_form(model, start, attitude, out, reach);
        if last.1.is_some_and(|t| t <= limit) {
            break;
        }
    }
    last
}

/// What happened around the first rotor failure of a run (the JSON summary's
/// `rotor_failure`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RotorFailureSummary {
    /// The rotor that failed (1-based, as the paper numbers the links).
    pub rotor: usize,
    /// When it failed \[s\].
    pub failed_at: f64,
    /// When the controller marked it out \[s\]; `None` when it never did (monitor off or the
    /// failure not found).
    pub detected_at: Option<f64>,
    /// `detected_at − failed_at` \[s\].
    pub detection_delay: Option<f64>,
    /// Largest drop of the CoG below its height at the failure \[m\].
    pub altitude_loss: f64,
    /// RMS of ‖e_r‖ from 3 s after the failure to the end \[m\]; `None` when the run ended
    /// before.
    pub rms_e_r_after_3s: Option<f64>,
    /// Largest ‖e_r‖ after the failure \[m\].
    pub max_e_r_after: f64,
    /// The three-rotor form the joints were sent to (`[pitch_1, yaw_1, …]` \[rad\]) and the
    /// largest thrust its hover needs \[N\]; `None` without reconfiguration.
    pub three_rotor_form: Option<Vec<f64>>,
    /// The largest thrust the three-rotor form's hover needs \[N\].
    pub three_rotor_form_thrust: Option<f64>,
}

/// Samples the true CoG after the first `rotor-out` fault of the run (an observer).
#[derive(Debug, Clone, Default)]
pub struct RotorFailureMetrics {
    /// CoG setpoint \[m\] (world).
    setpoint: Vector3<f64>,
    start: Option<(usize, f64, f64)>,
    lowest: f64,
    sum_sq: f64,
    samples: usize,
    max_e_r: f64,
}

impl RotorFailureMetrics {
    /// Metrics of the errors from the CoG setpoint `setpoint` (world \[m\]).
    pub fn new(setpoint: Vector3<f64>) -> Self {
        Self {
            setpoint,
            ..Self::default()
        }
    }

    /// The summary, with the controller's detection time and reconfiguration.
    pub fn summary(
        &self,
        detected_at: Option<f64>,
        form: Option<(Vec<f64>, Option<f64>)>,
    ) -> Option<RotorFailureSummary> {
        let (rotor, at, height) = self.start?;
        let detected_at = detected_at.filter(|t| *t >= at - 1e-9);
        let (three_rotor_form, three_rotor_form_thrust) = match form {
            Some((q, t)) => (Some(q), t),
            None => (None, None),
        };
        Some(RotorFailureSummary {
            rotor: rotor + 1,
            failed_at: at,
            detected_at,
            detection_delay: detected_at.map(|t| t - at),
            altitude_loss: (height - self.lowest).max(0.0),
            rms_e_r_after_3s: (self.samples > 0)
                .then(|| (self.sum_sq / self.samples as f64).sqrt()),
            max_e_r_after: self.max_e_r,
            three_rotor_form,
            three_rotor_form_thrust,
        })
    }
}

impl<const N: usize> SimObserver<N> for RotorFailureMetrics {
    fn on_step(&mut self, sim: &Simulation<N>) -> Result<(), SimError> {
        let (cog, _) = sim.cog();
        if self.start.is_none() {
            let failed = sim.fault_events().iter().find_map(|f| match f.kind {
                FaultKind::RotorOut { rotor } => Some((rotor, f.time)),
                _ => None,
            });
            if let Some((rotor, at)) = failed {
                self.start = Some((rotor, at, cog.z));
                self.lowest = cog.z;
            }
        }
        if let Some((_, at, _)) = self.start {
            self.lowest = self.lowest.min(cog.z);
            let e = (cog - self.setpoint).norm();
            self.max_e_r = self.max_e_r.max(e);
            if sim.time() >= at + 3.0 {
                self.sum_sq += e * e;
                self.samples += 1;
            }
        }
        Ok(())
    }
}
