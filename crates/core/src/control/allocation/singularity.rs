//! Singularity avoidance (DRAGON paper, Sec. 3.6.2, eq. 82–89).
//!
//! After stage 1, φ is about to be fixed. If the truncated feasible sets with φ fixed are too
//! small (τ'_min(φ) < τ̲ or f'_min(φ) < f̲, eq. 82–83), the roll of the pivot rotor i = N_r/2 is
//! moved away from the angle ν_i that would make it vertical (eq. 86), fixed there, and stage 1
//! is solved again for the other rotors (eq. 87–89). Δφ grows (Δφ, 2Δφ, …) until the bounds
//! hold or the attempts run out (the best attempt is kept). A hysteresis keeps the avoidance
//! engaged until τ'_min without it clears the bound by a margin. The sign of eq. 86 uses
//! `sgn(φ_i − ν_i)` with sgn(0) = +1, so no difference is ever divided by.

use nalgebra::{Vector3, Vector6};

use super::solver::{solve_min_norm_from, RotorFreedom, SolveInfo};
use super::AllocatorConfig;
use crate::multilink::feasibility::{
    f_min_fixed_phi_with_up, tau_min_fixed_phi, tau_min_fixed_phi_at_least,
    tau_min_fixed_phi_below, tau_min_fixed_phi_with_normal,
};
use crate::multilink::kinematics::Kinematics;
use crate::multilink::params::RobotParams;
use crate::Error;

/// What the avoidance did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SingularityOutcome {
    /// Whether φ was moved.
    pub engaged: bool,
    /// Signed offset applied to the pivot rotor \[rad\].
    pub roll_offset: f64,
}

impl SingularityOutcome {
    /// The outcome when nothing is done.
    pub fn inactive() -> Self {
        Self {
            engaged: false,
            roll_offset: 0.0,
        }
    }
}

/// A converged re-solve of the avoidance kept for the next cycle's warm start: the pivot's
/// roll offset \[rad\] and the vectored forces (link frames \[N\]).
pub type WarmResolve<const N: usize> = (f64, [Vector3<f64>; N]);

/// One tried roll offset: (offset, τ'_min, forces, stage-1 info). Its kinematics stay in the
/// slot the attempt was solved in (see [`avoid`]), so no attempt copies them. τ'_min is
/// [`TauMin::MeetsBounds`] when the bounds of eq. 82–83 were shown to hold without it.
type Attempt<const N: usize> = (f64, TauMin, [Vector3<f64>; N], SolveInfo);

/// τ'_min(φ) of an attempt, as far as the avoidance needs it.
#[derive(Debug, Clone, Copy, PartialEq)]
enum TauMin {
    /// Computed \[m\]; the attempt meets the bounds when also f'_min ≥ f̲.
    Value { tau_min: f64, meets_bounds: bool },
    /// Not computed: f̲ ≤ 0 and [`tau_min_fixed_phi_at_least`] shows τ'_min ≥ τ̲, so the
    /// attempt meets the bounds (and beats every earlier attempt, which did not).
    MeetsBounds,
    /// Not asked for: the re-solve at the ramped offset, which is kept whatever it gives.
    NotJudged,
}

/// `(f'_min(φ), τ'_min(φ))` for the φ in `kin` (eq. 77–78). The force polygon lies in the plane
/// normal to `up`, the direction of the desired force (gravity compensation in hover); a zero
/// `up` falls back to the CoG frame's z.
pub fn fixed_phi_feasibility<const N: usize>(kin: &Kinematics<N>, up: &Vector3<f64>) -> (f64, f64) {
    (f_min_fixed_phi_or_zero(kin, up), tau_min_fixed_phi(kin))
}

/// f'_min(φ) of [`fixed_phi_feasibility`] (≥ 0: an inscribed radius, 0 when undefined).
fn f_min_fixed_phi_or_zero<const N: usize>(kin: &Kinematics<N>, up: &Vector3<f64>) -> f64 {
    f_min_fixed_phi_with_up(kin, up)
        .or_else(|_| f_min_fixed_phi_with_up(kin, &Vector3::z()))
        .unwrap_or(0.0)
}

/// Whether the bounds of eq. 82–83 are violated for the φ in `kin`:
/// `τ'_min(φ) < τ̲ · margin` or `f'_min(φ) < f̲ · margin` (`margin` the hysteresis factor). The
/// same decision as from [`fixed_phi_feasibility`], with less work: f'_min (≥ 0) is not
/// computed when `f̲ · margin ≤ 0`, and τ'_min's facet search is skipped when
/// [`tau_min_fixed_phi_at_least`] already shows the bound.
pub fn bounds_violated<const N: usize>(
    kin: &Kinematics<N>,
    up: &Vector3<f64>,
    config: &AllocatorConfig,
    margin: f64,
) -> bool {
    bounds_violated_with_hint(kin, up, config, margin, &mut None)
}

/// [`bounds_violated`], with the facet search also skipped when the support along `hint` (a
/// unit torque direction, e.g. the facet normal that attained τ'_min in the previous cycle)
/// already shows `τ'_min < τ̲ · margin` ([`tau_min_fixed_phi_below`]). When the search runs,
/// `hint` receives the normal of the facet it found. The decision is the same as without the
/// hint.
pub fn bounds_violated_with_hint<const N: usize>(
    kin: &Kinematics<N>,
    up: &Vector3<f64>,
    config: &AllocatorConfig,
    margin: f64,
    hint: &mut Option<Vector3<f64>>,
) -> bool {
    let tau_bound = config.tau_min_threshold * margin;
    let f_bound = config.f_min_threshold * margin;
    let tau_violated = !tau_min_fixed_phi_at_least(kin, tau_bound)
        && (hint.is_some_and(|n| tau_min_fixed_phi_below(kin, tau_bound, &n)) || {
            let (tau_min, normal) = tau_min_fixed_phi_with_normal(kin);
            *hint = normal;
            tau_min < tau_bound
        });
    tau_violated || (f_bound > 0.0 && f_min_fixed_phi_or_zero(kin, up) < f_bound)
}

/// The "up" direction of a wrench: its force part, or z when it is zero.
pub fn up_of(target: &Vector6<f64>) -> Vector3<f64> {
    let f = target.fixed_rows::<3>(0).into_owned();
    if crate::math::norm(&f) > 1e-9 {
        f
    } else {
        Vector3::z()
    }
}

/// What the avoidance keeps between cycles: the hysteresis state and the roll offset applied.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AvoidanceState {
    /// Whether the bounds of eq. 82–83 were violated last cycle (hysteresis).
    pub engaged: bool,
    /// Offset currently applied to the pivot rotor's roll \[rad\]; it moves toward the wanted
    /// offset by at most `AllocatorConfig::roll_offset_rate` per cycle.
    pub applied_offset: f64,
    /// The unit torque direction of the facet that attained τ'_min (eq. 78) in the last
    /// decision that searched the facets: the next decision's hint
    /// ([`bounds_violated_with_hint`]).
    pub tau_min_normal: Option<Vector3<f64>>,
}

/// Runs the avoidance after stage 1 (`kin`, `forces`, `stage1` hold the stage-1 result and are
/// replaced when φ is moved). `state` is kept by the allocator between cycles.
///
/// Warm start ([`super::AllocatorConfig::warm_start`]): a re-solve whose roll offset is bit for
/// bit that of an entry `(offset, forces)` of `warm` starts from those forces instead of the
/// closed form; every converged re-solve of this call is written to `record` (first free
/// slots, the rest `None`) for the next cycle.
#[allow(clippy::too_many_arguments)]
pub fn avoid<const N: usize>(
    config: &AllocatorConfig,
    params: &RobotParams<N>,
    kin: &mut Kinematics<N>,
    target: &Vector6<f64>,
    external_force: &Vector3<f64>,
    cog_reference: &Vector3<f64>,
    reference: &[Vector3<f64>; N],
    forces: &mut [Vector3<f64>; N],
    stage1: &mut SolveInfo,
    state: &mut AvoidanceState,
    warm: &[Option<WarmResolve<N>>],
    record: &mut [Option<WarmResolve<N>>],
) -> Result<SingularityOutcome, Error> {
    for slot in record.iter_mut() {
        *slot = None;
    }
    let mut recorded = 0;
    let mut keep = |attempt: &Attempt<N>| {
        if attempt.3.converged {
            if let Some(slot) = record.get_mut(recorded) {
                *slot = Some((attempt.0, attempt.2));
                recorded += 1;
            }
        }
    };
    let up = up_of(target);
    let margin = if state.engaged {
        1.0 + config.hysteresis
    } else {
        1.0
    };
    let needed = bounds_violated_with_hint(kin, &up, config, margin, &mut state.tau_min_normal);
    state.engaged = needed;
    let pivot = (N / 2).saturating_sub(1);
    let (Some(&phi_pivot), Some(&link_rotation)) =
        (kin.phi.get(pivot), kin.link_rotations.get(pivot))
    else {
        return Ok(SingularityOutcome::inactive());
    };
    // The attempts are solved in two kinematics slots: the best attempt so far keeps its
    // slot, the next one is solved in the other. A slot that held an earlier attempt is as
    // good as a fresh copy of `kin`: the geometry update rewrites every gimbal-dependent field
    // from the angles, and the rest (q part, I_Σ) is the same. Slot 0 is `kin` itself when an
    // attempt is sure to be kept (then `kin` is overwritten anyway): the avoidance is needed,
    // and the offsets (> 0, the same side as the one applied) and the rate (> 0) cannot bring
    // the applied offset to zero. Otherwise slot 0 is a copy, filled on first use, and `kin`
    // stays the stage-1 pose until an attempt is kept.
    let rate = config.roll_offset_rate.max(0.0);
    let kin_is_first_slot = needed
        && config.roll_offset > 1e-9
        && config.roll_offset.is_finite()
        && rate > 1e-9
        && rate.is_finite()
        && state.applied_offset.is_finite();
    let base_phi = kin.phi;
    let base_theta = kin.theta;
    let mut slots: [Option<Kinematics<N>>; 2] = [None, None];
    // `judge`: whether the attempt's τ'_min (and f'_min) is needed, i.e. it is one of the
    // search's attempts (not the re-solve at the ramped offset).
    let solve_with =
        |offset: f64, trial_kin: &mut Kinematics<N>, judge: bool| -> Result<Attempt<N>, Error> {
            let fixed_phi = phi_pivot + offset;
            let mut phi = base_phi;
            if let Some(p) = phi.get_mut(pivot) {
                *p = fixed_phi;
            }
            trial_kin.update_gimbal_geometry(params, &phi, &base_theta)?;
            let mut freedom = [RotorFreedom::Free; N];
            if let Some(f) = freedom.get_mut(pivot) {
                *f = RotorFreedom::FixedRoll(fixed_phi);
            }
            let mut trial_forces = *forces;
            let start = warm
                .iter()
                .flatten()
                .find(|(o, _)| o.to_bits() == offset.to_bits())
                .map(|(_, f)| f);
            let info = solve_min_norm_from(
                params,
                trial_kin,
                target,
                external_force,
                cog_reference,
                reference,
                &freedom,
                &config.solve,
                &mut trial_forces,
                start,
            )?;
            // f'_min ≥ 0 always, so a bound f̲ ≤ 0 holds without computing it.
            let f_free = config.f_min_threshold <= 0.0;
            let tau = if !judge {
                TauMin::NotJudged
            } else if f_free && tau_min_fixed_phi_at_least(trial_kin, config.tau_min_threshold) {
                TauMin::MeetsBounds
            } else {
                let tau_min = tau_min_fixed_phi(trial_kin);
                let meets_bounds = tau_min >= config.tau_min_threshold
                    && (f_free
                        || f_min_fixed_phi_or_zero(trial_kin, &up) >= config.f_min_threshold);
                TauMin::Value {
                    tau_min,
                    meets_bounds,
                }
            };
            Ok((offset, tau, trial_forces, info))
        };
    // The slot `index` (0 or 1): `kin` for 0 when `kin_is_first_slot`, else a copy of `kin`
    // made on first use.
    fn slot<'a, const N: usize>(
        slots: &'a mut [Option<Kinematics<N>>; 2],
        index: usize,
        kin: &'a mut Kinematics<N>,
        kin_is_first_slot: bool,
    ) -> &'a mut Kinematics<N> {
        if index == 0 && kin_is_first_slot {
            return kin;
        }
        let [first, second] = slots;
        let chosen = if index == 0 { first } else { second };
        chosen.get_or_insert_with(|| *kin)
    }
    // The offset wanted this cycle: none, or the first of Δφ, 2Δφ, … that meets the bounds
    // (the best one when none does), away from the vertical roll ν (eq. 84–86).
    let mut wanted: Option<(Attempt<N>, usize)> = None;
    if needed {
        let d = link_rotation.transpose() * up;
        let nu = crate::math::atan2(-d.y, d.z);
        let sign = if state.applied_offset != 0.0 {
            // Keep the side already taken: no flip through the singular pose.
            state.applied_offset.signum()
        } else if crate::math::wrap_angle(phi_pivot - nu) >= 0.0 {
            1.0
        } else {
            -1.0
        };
        for attempt in 1..=config.roll_offset_attempts.max(1) {
            let index = wanted.as_ref().map_or(0, |(_, i)| 1 - i);
            let trial = solve_with(
                sign * config.roll_offset * attempt as f64,
                slot(&mut slots, index, kin, kin_is_first_slot),
                true,
            )?;
            keep(&trial);
            // Every earlier attempt missed the bounds (else the loop had stopped), so one that
            // meets them without a computed τ'_min is better than each.
            let (better, done) = match (trial.1, wanted.as_ref().map(|(b, _)| b.1)) {
                (TauMin::MeetsBounds, _) => (true, true),
                (TauMin::Value { meets_bounds, .. }, None) => (true, meets_bounds),
                (
                    TauMin::Value {
                        tau_min,
                        meets_bounds,
                    },
                    Some(TauMin::Value { tau_min: best, .. }),
                ) => (tau_min > best, meets_bounds),
                // (Not reached: such a best attempt ended the loop, and every attempt here is
                // judged.)
                (TauMin::Value { meets_bounds, .. }, Some(_)) => (false, meets_bounds),
                (TauMin::NotJudged, _) => (false, false),
            };
            if better {
                wanted = Some((trial, index));
            }
            if done {
                break;
            }
        }
    }
    let wanted_offset = wanted.as_ref().map_or(0.0, |(w, _)| w.0);
    let step = (wanted_offset - state.applied_offset).clamp(-rate, rate);
    state.applied_offset += step;
    if state.applied_offset.abs() < 1e-12 {
        state.applied_offset = 0.0;
        return Ok(SingularityOutcome {
            engaged: false,
            roll_offset: 0.0,
        });
    }
    let (offset, _, f, info) = match wanted {
        Some((w, index)) if (w.0 - state.applied_offset).abs() < 1e-12 => {
            // The attempt kept: into `kin` unless it was solved there.
            if !(index == 0 && kin_is_first_slot) {
                *kin = *slot(&mut slots, index, kin, kin_is_first_slot);
            }
            w
        }
        _ => {
            // The re-solve at the applied offset is kept whatever it gives, so it is solved
            // in `kin` itself (whatever attempt `kin` held before is not kept).
            let trial = solve_with(state.applied_offset, kin, false)?;
            keep(&trial);
            trial
        }
    };
    *forces = f;
    *stage1 = info;
    Ok(SingularityOutcome {
        engaged: true,
        roll_offset: offset,
    })
}
