//! Control allocation (DRAGON paper, Sec. 3.1.2, 3.3, 3.5.2, 3.6): from the desired wrenches to
//! thrusts λ and gimbal angles φ, θ.
//!
//! * [`AllocationMethod::TwoStage`] (default): stage 1 allocates the truncated wrench
//!   `w_tr` (eq. 44) over λ, φ, θ and is solved to the constrained minimum of eq. 45 (see
//!   [`solver`]); φ is then fixed, optionally moved off a singular pose (eq. 82–89); stage 2
//!   allocates the full wrench `w` over λ, θ (eq. 62–69); if the thrusts jump by more than Δλ
//!   from stage 1, Alg. 1 (eq. 75–76) limits the jump. The internal wrench (eq. 73–74) enters as
//!   the reference of both stages.
//! * [`AllocationMethod::Paper`]: the same with the paper's literal iterations (eq. 50–53 then
//!   eq. 60–61; eq. 65–67 then eq. 62–63), which stop at the first feasible point.
//! * [`AllocationMethod::Conventional`]: the single-stage allocation of the full wrench (eq.
//!   31–32) of Zhao et al. (2021), solved to its minimum.
//!
//! Thrust and gimbal limits are respected; a command that had to be clamped is flagged
//! [`AllocationStatus::Saturated`]. Nothing non-finite is ever written to a [`Command`].

pub mod large_thrust;
pub mod literal;
pub mod singularity;
pub mod solver;

use nalgebra::{Vector3, Vector6};

use super::probe::StageMark;
use crate::multilink::kinematics::Kinematics;
use crate::multilink::model::RobotModel;
use crate::multilink::wrench::{achieved_wrench, stack};
use crate::Error;
use solver::{solve_min_norm_from, RotorFreedom, SolveInfo, SolveSettings};

/// Which allocation to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AllocationMethod {
    /// Two-stage allocation solved to the constrained minimum (default).
    TwoStage,
    /// Two-stage allocation with the paper's literal iterations.
    Paper,
    /// Conventional single-stage allocation of the full wrench (eq. 31–32).
    Conventional,
}

/// Allocator settings. Defaults from Table 2 and the original robot's configuration
/// (`shared/data/dragon_quad.json`, `control_paper_code.allocation`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AllocatorConfig {
    /// Method, default [`AllocationMethod::TwoStage`].
    pub method: AllocationMethod,
    /// Tolerances and iteration cap of each stage (default ‖ε‖ ≤ 1e-6, KKT ≤ 1e-6, 30 iterations).
    pub solve: SolveSettings,
    /// Enable the large-thrust avoidance of Alg. 1, default **false**: in the simulated
    /// aerial transformation (Fig. 12) Alg. 1 with Δλ = 1.5 N removes so much of the D terms
    /// that the proposed controller diverges, while without it the flight is stable (README).
    pub large_thrust_avoidance: bool,
    /// Δλ of Alg. 1 \[N\], default 1.5 (Table 2).
    pub thrust_gap_threshold: f64,
    /// Δw of Alg. 1 [m/s², rad/s²] (wrench error divided by m_Σ and I_Σ), default 0.05.
    pub wrench_error_threshold: f64,
    /// Initial ε_sr of Alg. 1, default 1 (Sec. 3.6.1).
    pub sr_initial: f64,
    /// Cap on the halvings/doublings of ε_sr, default 40.
    pub sr_max_steps: usize,
    /// Enable the singularity avoidance of eq. 82–89 (default true).
    pub singularity_avoidance: bool,
    /// Lower bound τ̲ on τ'_min(φ) of eq. 83 [m: N m per N], default 0.15 (the original
    /// robot's `fctmin_thresh`).
    pub tau_min_threshold: f64,
    /// Lower bound f̲ on f'_min(φ) of eq. 82 [N per N], default 0 (off).
    pub f_min_threshold: f64,
    /// Initial roll offset Δφ of eq. 86 \[rad\], default 0.5 (Table 2).
    pub roll_offset: f64,
    /// Number of Δφ enlargements tried (Δφ, 2Δφ, …) when the bounds still fail, default 3.
    pub roll_offset_attempts: usize,
    /// Largest change of the applied roll offset per allocation \[rad\], default 0.02 (the
    /// original robot's `gimbal_roll_change_thresh_rad_per_cycle`); `f64::INFINITY` applies
    /// the offset at once (single allocations, e.g. the CLI).
    pub roll_offset_rate: f64,
    /// Hysteresis: once engaged, avoidance stays on until τ'_min without it exceeds
    /// `tau_min_threshold · (1 + hysteresis)`, default 0.2.
    pub hysteresis: f64,
    /// Warm start of the Gauss–Newton iterations ([`AllocationMethod::TwoStage`] and
    /// [`AllocationMethod::Conventional`]; the paper's literal iterations always start from
    /// the closed form): each stage starts from the previous cycle's converged vectored forces
    /// instead of the closed form of eq. 50 / 65 when its wrench changed by at most
    /// `warm_start_max_change`. Default **false**: the result meets the same tolerances
    /// (`solve`), but is not the cold start's to the last digit: λ, φ, θ differ from it by at
    /// most 1e-4 N / rad (measured ≤ 7.3e-5 N, 2.3e-5 rad over the firmware cases and random
    /// poses), which moves the simulated scenarios' figures by up to about 1 % (grasp joint
    /// torques, 2026-12-17). A flight computer that wants the cheaper step turns it on
    /// (20–30 % fewer instructions on average; docs/src/firmware.md, "Warm start: the
    /// tolerance decision").
    pub warm_start: bool,
    /// Largest relative change of a stage's desired wrench, `‖w − w_prev‖ / max(‖w_prev‖, 1)`,
    /// for which that stage (and the singularity avoidance's re-solve with the same roll
    /// offset) is warm-started, default 2e-3: on the firmware's cases a change of 1.5e-3 still
    /// saves an iteration, at 3.6e-3 the warm start needed one more than the closed form.
    pub warm_start_max_change: f64,
    /// Compute f'_min(φ) and τ'_min(φ) of the commanded φ (DRAGON (77)–(78)) for the report
    /// ([`AllocationReport::f_min_fixed_phi`], [`AllocationReport::tau_min_fixed_phi`]),
    /// default **false**: a diagnostic the control does not use (the singularity avoidance
    /// computes its own at the stage-1 pose), and ≈ 6,300 Cortex-M7 instructions a step, 8–15 %
    /// of the step (docs/src/firmware.md). The simulator, the CLI and Python, which log or print
    /// it, turn it on.
    pub report_fixed_phi_feasibility: bool,
}

impl Default for AllocatorConfig {
    fn default() -> Self {
        Self {
            method: AllocationMethod::TwoStage,
            solve: SolveSettings::default(),
            large_thrust_avoidance: false,
            thrust_gap_threshold: 1.5,
            wrench_error_threshold: 0.05,
            sr_initial: 1.0,
            sr_max_steps: 40,
            singularity_avoidance: true,
            tau_min_threshold: 0.15,
            f_min_threshold: 0.0,
            roll_offset: 0.5,
            roll_offset_attempts: 3,
            roll_offset_rate: 0.02,
            hysteresis: 0.2,
            warm_start: false,
            warm_start_max_change: 2e-3,
            report_fixed_phi_feasibility: false,
        }
    }
}

/// What to allocate: the desired wrenches (CoG frame) and the internal wrench.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AllocationRequest<const N: usize> {
    /// Full desired wrench w^des (eq. 30 / 40, 42).
    pub full: Vector6<f64>,
    /// Truncated desired wrench w_tr^des (eq. 44); equal to `full` for the conventional method.
    pub truncated: Vector6<f64>,
    /// External force (CoG frame) whose moment is in the desired torque (Sec. 3.5.1).
    pub external_force: Vector3<f64>,
    /// Internal wrench: the extra vectored force of each rotor (CoG frame), eq. 70–74.
    pub internal_forces: [Vector3<f64>; N],
}

impl<const N: usize> AllocationRequest<N> {
    /// A request for one wrench (both stages the same), no external or internal wrench.
    pub fn wrench(w: Vector6<f64>) -> Self {
        Self {
            full: w,
            truncated: w,
            external_force: Vector3::zeros(),
            internal_forces: [Vector3::zeros(); N],
        }
    }

    fn check(&self) -> Result<(), Error> {
        crate::error::check_finite("full desired wrench", self.full.as_slice())?;
        crate::error::check_finite("truncated desired wrench", self.truncated.as_slice())?;
        crate::error::check_finite("external force", self.external_force.as_slice())?;
        for (i, f) in self.internal_forces.iter().enumerate() {
            if !f.iter().all(|v| v.is_finite()) {
                return Err(Error::NonFinite {
                    what: "internal forces",
                    index: i,
                });
            }
        }
        Ok(())
    }
}

/// Actuator command: thrusts \[N\] and gimbal angles \[rad\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command<const N: usize> {
    /// Thrust λ_i of each dual rotor \[N\].
    pub lambda: [f64; N],
    /// Gimbal roll angles φ_i \[rad\].
    pub phi: [f64; N],
    /// Gimbal pitch angles θ_i \[rad\].
    pub theta: [f64; N],
}

impl<const N: usize> Default for Command<N> {
    fn default() -> Self {
        Self {
            lambda: [0.0; N],
            phi: [0.0; N],
            theta: [0.0; N],
        }
    }
}

/// Overall outcome of an allocation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AllocationStatus {
    /// The wrench is met to tolerance within all limits.
    Converged,
    /// Alg. 1 limited the thrust jump; the full wrench is met only approximately.
    LargeThrustAvoidance,
    /// A thrust or gimbal limit was hit and the command clamped, or the wrench is unreachable.
    Saturated,
    /// An iteration reached its cap without meeting the tolerance.
    NotConverged,
}

impl AllocationStatus {
    /// Lower-case name used in JSON (`converged`, `large_thrust_avoidance`, `saturated`,
    /// `not_converged`).
    pub fn as_str(&self) -> &'static str {
        match self {
            AllocationStatus::Converged => "converged",
            AllocationStatus::LargeThrustAvoidance => "large_thrust_avoidance",
            AllocationStatus::Saturated => "saturated",
            AllocationStatus::NotConverged => "not_converged",
        }
    }
}

/// Diagnostics of one allocation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AllocationReport {
    /// Overall status.
    pub status: AllocationStatus,
    /// Stage 1 (or the single stage: the conventional method, or with a rotor out).
    pub stage1: SolveInfo,
    /// Stage 2 (equal to stage 1 for the conventional method and with a rotor out).
    pub stage2: SolveInfo,
    /// ‖w_tr − Q(θ_tr, φ_tr) λ_tr‖ after stage 1 (of the full wrench for a single stage).
    pub truncated_residual: f64,
    /// ‖w − Q(θ, φ) λ‖ of the final command (full wrench).
    pub residual: f64,
    /// Total iterations of all stages.
    pub iterations: usize,
    /// ε_sr chosen by Alg. 1 when it engaged.
    pub sr_damping: Option<f64>,
    /// ‖λ − λ_tr‖∞ \[N\]: how far the refined thrusts (after Alg. 1 when it engaged, before the
    /// thrust limits) lie from the rough ones of stage 1, the gap DRAGON Alg. 1 bounds by Δλ
    /// (Sec. 3.6.1); 0 for the conventional method and with a rotor out (one stage).
    pub thrust_gap: f64,
    /// Whether singularity avoidance moved φ this cycle.
    pub singularity_avoidance: bool,
    /// Roll offset applied to the pivot rotor \[rad\] (0 when off).
    pub roll_offset: f64,
    /// τ'_min(φ) of the commanded φ (DRAGON (78)) \[m\]; `None` unless
    /// [`AllocatorConfig::report_fixed_phi_feasibility`] is on.
    pub tau_min_fixed_phi: Option<f64>,
    /// f'_min(φ) of the commanded φ (DRAGON (77)); `None` unless
    /// [`AllocatorConfig::report_fixed_phi_feasibility`] is on.
    pub f_min_fixed_phi: Option<f64>,
    /// Whether a thrust was clamped to [λ_min, λ_max].
    pub thrust_clamped: bool,
    /// Whether a gimbal angle was clamped to its limits.
    pub gimbal_clamped: bool,
}

/// The allocator: configuration plus the state kept between cycles (warm start, hysteresis).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Allocator<const N: usize> {
    /// Settings.
    pub config: AllocatorConfig,
    warm_start: Option<([f64; N], [f64; N])>,
    warm_forces: Option<WarmForces<N>>,
    avoidance: singularity::AvoidanceState,
    /// Rotors that are out (failed or switched off): allocated no force
    /// ([`solver::RotorFreedom::Off`]).
    rotors_out: [bool; N],
}

/// The last converged cycle's stage wrenches and vectored forces (link frames), from which
/// the next cycle's stages start ([`AllocatorConfig::warm_start`]).
#[derive(Debug, Clone, Copy, PartialEq)]
struct WarmForces<const N: usize> {
    stage1_target: Vector6<f64>,
    stage1: [Vector3<f64>; N],
    full: Vector6<f64>,
    stage2: [Vector3<f64>; N],
    /// The singularity avoidance's converged re-solves (roll offset, forces).
    avoided: [Option<singularity::WarmResolve<N>>; AVOIDANCE_WARM_SLOTS],
}

/// Re-solves of the singularity avoidance kept for the warm start: the Δφ, 2Δφ, 3Δφ of the
/// default three attempts and the rate-limited offset.
const AVOIDANCE_WARM_SLOTS: usize = 4;

/// Whether a stage whose wrench moved from `previous` to `now` is warm-started.
fn small_change(now: &Vector6<f64>, previous: &Vector6<f64>, max_change: f64) -> bool {
    crate::math::norm(&(now - previous)) <= max_change * crate::math::norm(previous).max(1.0)
}

impl<const N: usize> Allocator<N> {
    /// A new allocator (no warm start).
    pub fn new(config: AllocatorConfig) -> Self {
        Self {
            config,
            warm_start: None,
            warm_forces: None,
            avoidance: singularity::AvoidanceState::default(),
            rotors_out: [false; N],
        }
    }

    /// Marks the rotors that are out (`true`: failed or switched off, e.g. by
    /// [`crate::control::rotor_health::RotorMonitor`]). From the next allocation on they get no
    /// thrust (λ_i = 0, their gimbals left where they are) and the others meet the wrench alone,
    /// in a single stage: the full wrench over λ, φ, θ of the remaining rotors (3 (N − 1)
    /// coordinates, eq. 45–53 with `w` for `w_tr`, as [`AllocationMethod::Conventional`]).
    /// Stage 2 with φ fixed would have 2 (N − 1) coordinates, for the quad's three rotors exactly
    /// the wrench's six: no redundancy left, and near the poses where τ'_min collapses (Fig. 6(c),
    /// the transformation) its thrusts ran to hundreds of newtons and the simulated quad
    /// diverged (docs/src/faults.md). While a rotor is out the singularity avoidance (eq. 82–89,
    /// whose f'_min / τ'_min count every rotor), Alg. 1 and the warm start are not run, and
    /// [`AllocationMethod::Paper`] runs the minimum-norm stage (its literal Newton steps of eq.
    /// 60–63 move every λ).
    pub fn set_rotors_out(&mut self, out: [bool; N]) {
        if out != self.rotors_out {
            self.warm_forces = None;
            self.avoidance = singularity::AvoidanceState::default();
        }
        self.rotors_out = out;
    }

    /// The rotors marked out ([`Self::set_rotors_out`]).
    pub fn rotors_out(&self) -> [bool; N] {
        self.rotors_out
    }

    /// Forgets the warm start and the hysteresis state (the rotors marked out stay marked).
    pub fn reset(&mut self) {
        self.warm_start = None;
        self.warm_forces = None;
        self.avoidance = singularity::AvoidanceState::default();
    }

    /// Allocates `request` for the pose `kin` (the measured q, φ, θ; its φ, θ are the starting
    /// geometry unless a warm start from the previous cycle exists) into `command`.
    pub fn allocate(
        &mut self,
        model: &RobotModel<N>,
        kin: &Kinematics<N>,
        request: &AllocationRequest<N>,
        command: &mut Command<N>,
    ) -> Result<AllocationReport, Error> {
        self.allocate_probed(model, kin, request, command, &mut |_| {})
    }

    /// [`Self::allocate`], calling `probe` after stage 1, the singularity avoidance, stage 2 and
    /// the output (see [`StageMark`]). The result is the same as `allocate`'s.
    pub fn allocate_probed<P: FnMut(StageMark)>(
        &mut self,
        model: &RobotModel<N>,
        kin: &Kinematics<N>,
        request: &AllocationRequest<N>,
        command: &mut Command<N>,
        probe: &mut P,
    ) -> Result<AllocationReport, Error> {
        let mut work = *kin;
        self.allocate_in_place(model, &mut work, request, command, probe)
    }

    /// [`Self::allocate_probed`] working on `work` itself (the measured pose on entry; on return
    /// the pose of the command, its I_Σ unchanged), which saves the copy of the kinematics
    /// when the caller no longer needs them ([`crate::control::FlightController::step`]).
    pub(crate) fn allocate_in_place<P: FnMut(StageMark)>(
        &mut self,
        model: &RobotModel<N>,
        work: &mut Kinematics<N>,
        request: &AllocationRequest<N>,
        command: &mut Command<N>,
        probe: &mut P,
    ) -> Result<AllocationReport, Error> {
        request.check()?;
        let params = model.params();
        let cog_reference = work.cog_in_root;
        // `{CoG}R_{L_i}` depends on q only, which no stage changes.
        let mut reference = [Vector3::zeros(); N];
        for ((r, f), rot) in reference
            .iter_mut()
            .zip(request.internal_forces.iter())
            .zip(work.link_rotations.iter())
        {
            *r = rot.transpose() * f;
        }
        // A rotor that is out has no force (its reference is where the solve leaves it).
        for (r, &out) in reference.iter_mut().zip(self.rotors_out.iter()) {
            if out {
                *r = Vector3::zeros();
            }
        }
        if let Some((phi, theta)) = self.warm_start {
            // The encoders usually read the last command back: then `work` is already at the
            // warm-start geometry and recomputing it would give the same numbers.
            if !same_bits(&phi, &work.phi) || !same_bits(&theta, &work.theta) {
                work.update_gimbal_geometry(params, &phi, &theta)?;
            }
        }
        let settings = self.config.solve;
        let method = self.config.method;
        let any_out = self.rotors_out.iter().any(|&o| o);
        // With a rotor out the literal Newton steps (which move every λ) are not run.
        let stage_method = if any_out && method == AllocationMethod::Paper {
            AllocationMethod::TwoStage
        } else {
            method
        };
        // With a rotor out, one stage on the full wrench (see `set_rotors_out`).
        let single_stage = method == AllocationMethod::Conventional || any_out;
        let stage1_target = if single_stage {
            request.full
        } else {
            request.truncated
        };
        // Warm start: only from a converged cycle, only for stages whose wrench moved little.
        let warm = if self.config.warm_start && method != AllocationMethod::Paper && !any_out {
            self.warm_forces.take()
        } else {
            self.warm_forces = None;
            None
        };
        let max_change = self.config.warm_start_max_change;
        let start1 = warm
            .as_ref()
            .filter(|w| small_change(&stage1_target, &w.stage1_target, max_change))
            .map(|w| w.stage1);
        let start2 = warm
            .as_ref()
            .filter(|w| small_change(&request.full, &w.full, max_change))
            .map(|w| w.stage2);
        // Stage 1 (or the single stage).
        let mut forces = [Vector3::zeros(); N];
        let mut free = [RotorFreedom::Free; N];
        if any_out {
            for (slot, &out) in free.iter_mut().zip(self.rotors_out.iter()) {
                if out {
                    *slot = RotorFreedom::Off;
                }
            }
        }
        let mut stage1 = run_stage(
            stage_method,
            params,
            work,
            &StageTarget {
                wrench: &stage1_target,
                external_force: &request.external_force,
                cog_reference: &cog_reference,
                reference: &reference,
            },
            &free,
            &settings,
            &mut forces,
            start1.as_ref(),
        )?;
        let stage1_free_forces = forces;
        probe(StageMark::Stage1);
        // The report's τ'_min is computed for the final command (when asked for), so none is
        // computed here when avoidance is off.
        let mut singularity = singularity::SingularityOutcome::inactive();
        let mut avoided = [None; AVOIDANCE_WARM_SLOTS];
        if method != AllocationMethod::Conventional && self.config.singularity_avoidance && !any_out
        {
            singularity = singularity::avoid(
                &self.config,
                params,
                work,
                &stage1_target,
                &request.external_force,
                &cog_reference,
                &reference,
                &mut forces,
                &mut stage1,
                &mut self.avoidance,
                match (&warm, start1.is_some()) {
                    (Some(w), true) => &w.avoided,
                    _ => &[None; AVOIDANCE_WARM_SLOTS],
                },
                &mut avoided,
            )?;
        }
        probe(StageMark::SingularityAvoidance);
        let stage1_lambda = thrusts_of(&forces);
        let stage1_forces = forces;
        // Only Alg. 1 goes back to the stage-1 pose: copy it only when Alg. 1 can run.
        let large_thrust = self.config.large_thrust_avoidance && !any_out;
        // (Not `then_some(*work)`: that copies the 2.6 KB kinematics every step, Alg. 1 or not.)
        let stage1_kin = if large_thrust { Some(*work) } else { None };
        let truncated_residual = stage1.residual;
        let mut stage2 = stage1;
        let mut stage2_forces = forces;
        let mut sr_damping = None;
        if !single_stage {
            // Stage 2: φ fixed at the stage-1 result (eq. 62–69).
            let mut fixed = [RotorFreedom::Free; N];
            for ((slot, p), &out) in fixed
                .iter_mut()
                .zip(work.phi.iter())
                .zip(self.rotors_out.iter())
            {
                *slot = if out {
                    RotorFreedom::Off
                } else {
                    RotorFreedom::FixedRoll(*p)
                };
            }
            stage2 = run_stage(
                stage_method,
                params,
                work,
                &StageTarget {
                    wrench: &request.full,
                    external_force: &request.external_force,
                    cog_reference: &cog_reference,
                    // The solve projects it into the roll planes (eq. 65–69).
                    reference: &reference,
                },
                &fixed,
                &settings,
                &mut forces,
                start2.as_ref(),
            )?;
            stage2_forces = forces;
            if large_thrust {
                let gap = max_gap(&thrusts_of(&forces), &stage1_lambda);
                if let (true, Some(k)) = (gap > self.config.thrust_gap_threshold, stage1_kin) {
                    *work = k;
                    let outcome = large_thrust::limit_thrust_jump(
                        &self.config,
                        params,
                        work,
                        &request.full,
                        &request.truncated,
                        &stage1_forces,
                        &mut forces,
                    )?;
                    sr_damping = Some(outcome.sr_damping);
                }
            }
        }
        probe(StageMark::Stage2);
        // Final command, limits, residual.
        let mut lambda = thrusts_of(&forces);
        let thrust_gap = max_gap(&lambda, &stage1_lambda);
        let mut phi = work.phi;
        let mut theta = work.theta;
        let mut thrust_clamped = false;
        let mut gimbal_clamped = false;
        for (i, link) in params.links.iter().enumerate() {
            let g = &link.gimbal;
            if let Some(l) = lambda.get_mut(i) {
                if self.rotors_out.get(i).copied().unwrap_or(false) {
                    // A rotor that is out is commanded no thrust (below λ_min on purpose).
                    *l = 0.0;
                } else {
                    let c = l.clamp(g.thrust_min, g.thrust_max);
                    thrust_clamped |= c != *l;
                    *l = c;
                }
            }
            if let Some(p) = phi.get_mut(i) {
                let c = p.clamp(g.roll_limits[0], g.roll_limits[1]);
                gimbal_clamped |= c != *p;
                *p = c;
            }
            if let Some(t) = theta.get_mut(i) {
                let c = t.clamp(g.pitch_limits[0], g.pitch_limits[1]);
                gimbal_clamped |= c != *t;
                *t = c;
            }
        }
        if gimbal_clamped {
            work.update_gimbal_geometry(params, &phi, &theta)?;
        }
        let shift = work.cog_rotation_in_root.transpose() * (work.cog_in_root - cog_reference);
        let target = request.full + stack(&Vector3::zeros(), &shift.cross(&request.external_force));
        let residual = crate::math::norm(&(target - achieved_wrench(work, &lambda)));
        let all_finite = lambda
            .iter()
            .chain(phi.iter())
            .chain(theta.iter())
            .all(|v| v.is_finite());
        if !all_finite || !residual.is_finite() {
            return Err(Error::NumericalFailure {
                what: "allocation output",
            });
        }
        let status =
            if thrust_clamped || gimbal_clamped || stage1.rank_deficient || stage2.rank_deficient {
                AllocationStatus::Saturated
            } else if sr_damping.is_some() {
                AllocationStatus::LargeThrustAvoidance
            } else if !stage1.converged || !stage2.converged {
                AllocationStatus::NotConverged
            } else {
                AllocationStatus::Converged
            };
        command.lambda = lambda;
        command.phi = phi;
        command.theta = theta;
        self.warm_start = Some((phi, theta));
        // Kept only when the warm start is on (the copy costs ≈ 900 M7 instructions a step);
        // turning it on starts from the closed form until one converged cycle has been kept.
        if status == AllocationStatus::Converged && self.config.warm_start && !any_out {
            self.warm_forces = Some(WarmForces {
                stage1_target,
                stage1: stage1_free_forces,
                full: request.full,
                stage2: stage2_forces,
                avoided,
            });
        }
        let feasibility_now = self.config.report_fixed_phi_feasibility.then(|| {
            singularity::fixed_phi_feasibility(work, &singularity::up_of(&request.truncated))
        });
        probe(StageMark::Output);
        Ok(AllocationReport {
            status,
            stage1,
            stage2,
            truncated_residual,
            residual,
            iterations: stage1.iterations + if single_stage { 0 } else { stage2.iterations },
            sr_damping,
            thrust_gap,
            singularity_avoidance: singularity.engaged,
            roll_offset: singularity.roll_offset,
            tau_min_fixed_phi: feasibility_now.map(|f| f.1),
            f_min_fixed_phi: feasibility_now.map(|f| f.0),
            thrust_clamped,
            gimbal_clamped,
        })
    }
}

/// What one stage allocates: the wrench, the external force whose moment it contains, the CoG
/// at which it was computed, and the reference forces (internal wrench).
struct StageTarget<'a, const N: usize> {
    wrench: &'a Vector6<f64>,
    external_force: &'a Vector3<f64>,
    cog_reference: &'a Vector3<f64>,
    reference: &'a [Vector3<f64>; N],
}

/// One stage: the constrained minimum ([`solve_min_norm`]), or for [`AllocationMethod::Paper`]
/// the closed form (eq. 50 / 65) followed by the literal Newton iteration (eq. 60–61 / 62–63;
/// φ varies only where `freedom` leaves it free).
#[allow(clippy::too_many_arguments)]
fn run_stage<const N: usize>(
    method: AllocationMethod,
    params: &crate::multilink::params::RobotParams<N>,
    work: &mut Kinematics<N>,
    target: &StageTarget<'_, N>,
    freedom: &[RotorFreedom; N],
    settings: &SolveSettings,
    forces: &mut [Vector3<f64>; N],
    start: Option<&[Vector3<f64>; N]>,
) -> Result<SolveInfo, Error> {
    let literal = method == AllocationMethod::Paper;
    let first = SolveSettings {
        max_iterations: if literal { 1 } else { settings.max_iterations },
        ..*settings
    };
    let info = solve_min_norm_from(
        params,
        work,
        target.wrench,
        target.external_force,
        target.cog_reference,
        target.reference,
        freedom,
        &first,
        forces,
        if literal { None } else { start },
    )?;
    if !literal {
        return Ok(info);
    }
    let mut lambda = thrusts_of(forces);
    let vary_roll = freedom.contains(&RotorFreedom::Free);
    let mut info = literal::literal_newton(
        params,
        work,
        target.wrench,
        target.external_force,
        target.cog_reference,
        &mut lambda,
        vary_roll,
        settings,
    )?;
    info.iterations += 1;
    *forces = literal::forces_of(work, &lambda);
    Ok(info)
}

/// Whether two angle arrays are bit for bit the same (so that ±0 count as different).
fn same_bits<const N: usize>(a: &[f64; N], b: &[f64; N]) -> bool {
    a.iter()
        .zip(b.iter())
        .all(|(x, y)| x.to_bits() == y.to_bits())
}

/// λ_i = ‖f_i‖ (eq. 51).
pub fn thrusts_of<const N: usize>(forces: &[Vector3<f64>; N]) -> [f64; N] {
    let mut out = [0.0; N];
    for (slot, f) in out.iter_mut().zip(forces.iter()) {
        *slot = crate::math::norm(f);
    }
    out
}

/// ‖a − b‖∞.
pub fn max_gap<const N: usize>(a: &[f64; N], b: &[f64; N]) -> f64 {
    a.iter()
        .zip(b.iter())
        .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()))
}
