//! Whole-body differential-kinematics planner for end-effector manipulation (DRAGON paper,
//! App. E, eq. 173–176, after Zhao et al. 2020), as a quadratic program solved with Clarabel.
//!
//! The configuration is `ξ = ({W}R_{L1}, {W}r_{L1}, q)`; a step is `δξ = (δθ, δr, δq)` with
//! `δθ` a world-frame rotation vector (`R ← exp([δθ×]) R`), so `δξ ∈ R^{6+J}`. One planning
//! iteration solves
//!
//! ```text
//! min_δξ  δξᵀ W1 δξ + δx_eeᵀ W2 δx_ee,   δx_ee = J_ee(ξ) δξ − Δr          (173, 175)
//! s.t.    q_min − q ≤ δq ≤ q_max − q                         (joint limits)
//!         |δq_j| ≤ δq̄,  |δθ_k| ≤ δθ̄,  |δr_k| ≤ δr̄          (trust region of the linearisation)
//!         λ_min ≤ λ(ξ) + ∂λ/∂ξ δξ ≤ λ_max                     (thrust, quasi-static)
//!         −τ_max ≤ τ_q(ξ) + ∂τ_q/∂ξ δξ ≤ τ_max                (joint torque, quasi-static)  (174)
//! ```
//!
//! and returns `ξ(t+1) = ξ(t) + δξ` (eq. 176) with the CoG pose it implies.
//!
//! Quasi-static loads (the model of this module, a stand-in for Zhao et al. 2020): with the
//! gimbals at zero, the rotor forces are the minimum-norm vectored forces that hold gravity and
//! the end-effector force (`F = Q̂⁺ w`, `Q̂ = [… [E; [p_Fi×]] …]`, CoG frame, eq. 48–50 in the
//! CoG frame), the thrusts are `λ_i = ‖f_i‖`, and the joint torques follow from the joint statics
//! of eq. 21 at rest, `τ_q = ∂U/∂q − Σ J_riᵀ f_i − J_eeᵀ f_ee` with `U = m_Σ g z_CoG` the
//! potential energy. Their derivatives with respect to δξ are taken by central differences.

use aerolink_core::math::{axis_rotation, skew};
use aerolink_core::multilink::{JointAngles, Kinematics, RobotModel};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

use crate::contact::{point_jacobian, to_csc, JointAxes, ManipulationError, SolveReport};

/// Weights and limits of the planner.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannerConfig {
    /// Diagonal of W1 on δξ = (δθ, δr, δq) (eq. 173); default 0.001 for every entry (Table 2).
    pub step_weight: f64,
    /// Diagonal of W2 on δx_ee \[1/m²\] (eq. 173); default 1 (Table 2).
    pub task_weight: f64,
    /// Trust region on each joint step |δq_j| \[rad\]; default 0.1.
    pub joint_step_max: f64,
    /// Trust region on each root rotation component |δθ_k| \[rad\]; default 0.1.
    pub root_rotation_step_max: f64,
    /// Trust region on each root translation component |δr_k| \[m\]; default 0.1.
    pub root_position_step_max: f64,
    /// Joint-torque bound τ_max \[N m\]; default `None`: the model's joint max torque.
    pub torque_max: Option<f64>,
    /// Thrust bounds `[λ_min, λ_max]` \[N\]; default `None`: the model's.
    pub thrust_limits: Option<[f64; 2]>,
    /// Step of the central differences of the quasi-static loads; default 1e-6.
    pub difference_step: f64,
}

impl Default for PlannerConfig {
    fn default() -> Self {
        Self {
            step_weight: 0.001,
            task_weight: 1.0,
            joint_step_max: 0.1,
            root_rotation_step_max: 0.1,
            root_position_step_max: 0.1,
            torque_max: None,
            thrust_limits: None,
            difference_step: 1e-6,
        }
    }
}

impl PlannerConfig {
    /// Checks that weights, trust regions and limits are finite and positive.
    pub fn validate(&self) -> Result<(), ManipulationError> {
        for (name, v) in [
            ("step weight W1", self.step_weight),
            ("task weight W2", self.task_weight),
            ("joint step bound", self.joint_step_max),
            ("root rotation step bound", self.root_rotation_step_max),
            ("root position step bound", self.root_position_step_max),
            ("difference step", self.difference_step),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(ManipulationError::input(format!(
                    "planner {name} must be a positive number, got {v}"
                )));
            }
        }
        if let Some(t) = self.torque_max {
            if !(t.is_finite() && t > 0.0) {
                return Err(ManipulationError::input(format!(
                    "planner torque bound must be a positive number, got {t}"
                )));
            }
        }
        if let Some([lo, hi]) = self.thrust_limits {
            if !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && hi > lo) {
                return Err(ManipulationError::input(format!(
                    "planner thrust limits must satisfy 0 <= λ_min < λ_max, got [{lo}, {hi}]"
                )));
            }
        }
        Ok(())
    }
}

/// The configuration ξ of App. E.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotConfiguration<const N: usize> {
    /// `{W}R_{L1}`: root link attitude.
    pub root_rotation: Matrix3<f64>,
    /// `{W}r_{L1}`: root link origin \[m\].
    pub root_position: Vector3<f64>,
    /// Joint angles q \[rad\].
    pub q: JointAngles<N>,
}

/// A point fixed to a link: the end-effector.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EndEffector {
    /// Link index (0-based, 0 = root link 1).
    pub link: usize,
    /// Position in that link's frame `{L_i}` \[m\].
    pub point: Vector3<f64>,
}

impl EndEffector {
    /// The tip of the last link extended by `offset` \[m\] along its x axis (the link length is
    /// the pitch origin of its, unused, joint).
    pub fn last_link_tip<const N: usize>(model: &RobotModel<N>, offset: f64) -> Self {
        let length = model
            .params()
            .links
            .last()
            .map(|l| l.joint.pitch_origin[0])
            .unwrap_or(0.0);
        Self {
            link: N.saturating_sub(1),
            point: Vector3::new(length + offset, 0.0, 0.0),
        }
    }
}

/// Quasi-static thrusts and joint torques at one configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticLoads {
    /// λ_i = ‖f_i‖ \[N\].
    pub thrust: DVector<f64>,
    /// τ_q \[N m\], paper order.
    pub joint_torque: DVector<f64>,
}

/// Result of one planning iteration.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanStep<const N: usize> {
    /// ξ(t+1) = ξ(t) + δξ (eq. 176): the next root pose and joint targets.
    pub next: RobotConfiguration<N>,
    /// δξ = (δθ, δr, δq).
    pub delta: DVector<f64>,
    /// End-effector position before the step, `{W}` \[m\].
    pub end_effector_before: Vector3<f64>,
    /// Linear prediction r_ee + J_ee δξ \[m\].
    pub end_effector_predicted: Vector3<f64>,
    /// End-effector position at ξ(t+1) \[m\].
    pub end_effector_after: Vector3<f64>,
    /// Desired CoG position at ξ(t+1), `{W}` \[m\] (for the flight controller).
    pub cog_position: Vector3<f64>,
    /// Desired CoG attitude `{W}R_{CoG}` at ξ(t+1).
    pub cog_attitude: Matrix3<f64>,
    /// Quasi-static loads at ξ(t).
    pub loads_before: StaticLoads,
    /// Linearised loads `L(ξ) + ∂L/∂ξ δξ` (what the constraints bound).
    pub loads_predicted: StaticLoads,
    /// Solver report.
    pub report: SolveReport,
}

fn kinematics<const N: usize>(
    model: &RobotModel<N>,
    q: &JointAngles<N>,
) -> Result<Kinematics<N>, ManipulationError> {
    // No limit check here: differences and the solver's tolerance may touch a limit by a hair;
    // `plan_step` checks the limits of its input.
    Kinematics::compute(model.params(), q, &[0.0; N], &[0.0; N])
        .map_err(|e| ManipulationError::input(format!("joint angles: {e}")))
}

fn check_end_effector<const N: usize>(ee: &EndEffector) -> Result<(), ManipulationError> {
    if ee.link >= N || !ee.point.iter().all(|v| v.is_finite()) {
        return Err(ManipulationError::input(format!(
            "end-effector must be a finite point on link 0..{N}, got link {} at {:?}",
            ee.link,
            ee.point.as_slice()
        )));
    }
    Ok(())
}

/// End-effector position in `{W}` and its Jacobian J_ee (3 × (6+J)) with respect to
/// δξ = (δθ, δr, δq) (eq. 175).
pub fn end_effector_jacobian<const N: usize>(
    model: &RobotModel<N>,
    config: &RobotConfiguration<N>,
    ee: &EndEffector,
) -> Result<(Vector3<f64>, DMatrix<f64>), ManipulationError> {
    check_end_effector::<N>(ee)?;
    let kin = kinematics(model, &config.q)?;
    let (Some(r), Some(o)) = (
        kin.link_rotations.get(ee.link),
        kin.link_origins.get(ee.link),
    ) else {
        return Err(ManipulationError::input("end-effector link out of range"));
    };
    let p_cog = o + r * ee.point;
    let rc = config.root_rotation * kin.cog_rotation_in_root;
    let p_world_rel = config.root_rotation * kin.cog_in_root + rc * p_cog;
    let axes = JointAxes::new(model.params(), &kin);
    let jq = rc * point_jacobian(&axes, ee.link, &p_cog);
    let nj = axes.len();
    let mut j = DMatrix::zeros(3, 6 + nj);
    j.view_mut((0, 0), (3, 3)).copy_from(&(-skew(&p_world_rel)));
    j.view_mut((0, 3), (3, 3)).copy_from(&Matrix3::identity());
    j.view_mut((0, 6), (3, nj)).copy_from(&jq);
    Ok((config.root_position + p_world_rel, j))
}

/// ξ ⊕ δξ: `R ← exp([δθ×]) R`, `r ← r + δr`, `q ← q + δq` (no limit check).
pub fn apply_step<const N: usize>(
    config: &RobotConfiguration<N>,
    delta: &[f64],
) -> Result<RobotConfiguration<N>, ManipulationError> {
    let nj = 2 * N.saturating_sub(1);
    if delta.len() != 6 + nj || !delta.iter().all(|v| v.is_finite()) {
        return Err(ManipulationError::input(format!(
            "configuration step must be {} finite values",
            6 + nj
        )));
    }
    let rot = Vector3::new(delta[0], delta[1], delta[2]);
    let angle = rot.norm();
    let turn = if angle > 0.0 {
        axis_rotation(&(rot / angle), angle)
    } else {
        Matrix3::identity()
    };
    let mut q = [0.0; 16];
    let count = config.q.write_slice(&mut q);
    for (qi, d) in q.iter_mut().zip(delta[6..].iter()).take(count) {
        *qi += d;
    }
    let q = JointAngles::<N>::from_slice(&q[..count])
        .map_err(|e| ManipulationError::input(format!("joint angles: {e}")))?;
    Ok(RobotConfiguration {
        root_rotation: turn * config.root_rotation,
        root_position: config.root_position + Vector3::new(delta[3], delta[4], delta[5]),
        q,
    })
}

/// Quasi-static thrusts and joint torques (module doc) at `config` with the end-effector force
/// `f_ee` (`{W}`, \[N\], acting on the robot at `ee`).
pub fn static_loads<const N: usize>(
    model: &RobotModel<N>,
    config: &RobotConfiguration<N>,
    ee: &EndEffector,
    f_ee: &Vector3<f64>,
    difference_step: f64,
) -> Result<StaticLoads, ManipulationError> {
    check_end_effector::<N>(ee)?;
    let kin = kinematics(model, &config.q)?;
    let rc = config.root_rotation * kin.cog_rotation_in_root;
    let g = model.gravity();
    let m = kin.total_mass;
    let f_cog = rc.transpose() * f_ee;
    let (Some(r), Some(o)) = (
        kin.link_rotations.get(ee.link),
        kin.link_origins.get(ee.link),
    ) else {
        return Err(ManipulationError::input("end-effector link out of range"));
    };
    let p_ee = o + r * ee.point;
    // Rotor wrench that holds gravity and the end-effector force.
    let up = rc.transpose() * Vector3::z();
    let force = up * (m * g) - f_cog;
    let torque = -p_ee.cross(&f_cog);
    let mut a = DMatrix::<f64>::zeros(6, 3 * N);
    for (i, p) in kin.rotor_positions.iter().enumerate() {
        a.view_mut((0, 3 * i), (3, 3))
            .copy_from(&Matrix3::identity());
        a.view_mut((3, 3 * i), (3, 3)).copy_from(&skew(p));
    }
    let w = DVector::from_column_slice(&[force.x, force.y, force.z, torque.x, torque.y, torque.z]);
    let forces = a
        .clone()
        .pseudo_inverse(1e-12)
        .map_err(|e| ManipulationError::failure(format!("rotor force pseudo-inverse: {e}")))?
        * w;
    let thrust = DVector::from_iterator(N, (0..N).map(|i| forces.fixed_rows::<3>(3 * i).norm()));
    // Joint statics (eq. 21 at rest): τ = ∂U/∂q − Σ J_riᵀ f_i − J_eeᵀ f_ee.
    let axes = JointAxes::new(model.params(), &kin);
    let nj = axes.len();
    let mut tau = DVector::<f64>::zeros(nj);
    for (i, p) in kin.rotor_positions.iter().enumerate() {
        let f = forces.fixed_rows::<3>(3 * i).into_owned();
        tau -= point_jacobian(&axes, i, p).transpose() * f;
    }
    tau -= point_jacobian(&axes, ee.link, &p_ee).transpose() * f_cog;
    // ∂U/∂q_j = m g (R_rootᵀ e_z) · ∂(CoG in root)/∂q_j, by central differences.
    let up_root = config.root_rotation.transpose() * Vector3::z();
    let mut q = [0.0; 16];
    let count = config.q.write_slice(&mut q);
    for j in 0..count {
        let mut cog = [Vector3::zeros(); 2];
        for (slot, sign) in cog.iter_mut().zip([1.0, -1.0]) {
            let mut qs = q;
            qs[j] += sign * difference_step;
            let ja = JointAngles::<N>::from_slice(&qs[..count])
                .map_err(|e| ManipulationError::failure(format!("joint angles: {e}")))?;
            *slot = kinematics(model, &ja)?.cog_in_root;
        }
        tau[j] += m * g * up_root.dot(&((cog[0] - cog[1]) / (2.0 * difference_step)));
    }
    if !(thrust.iter().all(|v| v.is_finite()) && tau.iter().all(|v| v.is_finite())) {
        return Err(ManipulationError::failure(
            "quasi-static loads are not finite",
        ));
    }
    Ok(StaticLoads {
        thrust,
        joint_torque: tau,
    })
}

fn loads_vector(l: &StaticLoads) -> DVector<f64> {
    let mut v = DVector::zeros(l.thrust.len() + l.joint_torque.len());
    v.rows_mut(0, l.thrust.len()).copy_from(&l.thrust);
    v.rows_mut(l.thrust.len(), l.joint_torque.len())
        .copy_from(&l.joint_torque);
    v
}

/// One iteration of eq. 173–176 toward the end-effector step `delta_r` (Δr of eq. 170, `{W}`
/// \[m\]) with the end-effector force `f_ee` (`{W}` \[N\], e.g. eq. 177).
pub fn plan_step<const N: usize>(
    model: &RobotModel<N>,
    config: &PlannerConfig,
    state: &RobotConfiguration<N>,
    ee: &EndEffector,
    delta_r: &Vector3<f64>,
    f_ee: &Vector3<f64>,
) -> Result<PlanStep<N>, ManipulationError> {
    config.validate()?;
    if !(delta_r.iter().all(|v| v.is_finite()) && f_ee.iter().all(|v| v.is_finite())) {
        return Err(ManipulationError::input(
            "end-effector step Δr and force f_ee must be finite",
        ));
    }
    if !(state.root_rotation.iter().all(|v| v.is_finite())
        && state.root_position.iter().all(|v| v.is_finite()))
    {
        return Err(ManipulationError::input("root pose must be finite"));
    }
    state
        .q
        .check_limits(model.params())
        .map_err(|e| ManipulationError::input(format!("joint angles: {e}")))?;
    let (r_ee, jee) = end_effector_jacobian(model, state, ee)?;
    let nj = jee.ncols() - 6;
    let n = 6 + nj;
    let h = config.difference_step;
    let loads = static_loads(model, state, ee, f_ee, h)?;
    let l0 = loads_vector(&loads);
    let nl = l0.len();
    // ∂L/∂δξ by central differences.
    let mut jl = DMatrix::<f64>::zeros(nl, n);
    for k in 0..n {
        let mut d = vec![0.0; n];
        d[k] = h;
        let plus = static_loads(model, &apply_step(state, &d)?, ee, f_ee, h)?;
        d[k] = -h;
        let minus = static_loads(model, &apply_step(state, &d)?, ee, f_ee, h)?;
        jl.set_column(
            k,
            &((loads_vector(&plus) - loads_vector(&minus)) / (2.0 * h)),
        );
    }
    // Objective ½ xᵀ P x + cᵀ x with P = 2 (W1 + W2 JᵀJ), c = −2 W2 Jᵀ Δr.
    let p = (DMatrix::<f64>::identity(n, n) * config.step_weight
        + jee.transpose() * &jee * config.task_weight)
        * 2.0;
    let c = jee.transpose() * delta_r * (-2.0 * config.task_weight);
    // Inequalities G x ≤ h as A x + s = b, s ≥ 0.
    let mut rows: Vec<(DVector<f64>, f64)> = Vec::new();
    let mut q = [0.0; 16];
    let count = state.q.write_slice(&mut q);
    let mut limits = Vec::with_capacity(count);
    for link in model.params().links.iter().take(N.saturating_sub(1)) {
        limits.push(link.joint.pitch_limits);
        limits.push(link.joint.yaw_limits);
    }
    let unit = |k: usize, s: f64| {
        let mut v = DVector::zeros(n);
        v[k] = s;
        v
    };
    for k in 0..3 {
        rows.push((unit(k, 1.0), config.root_rotation_step_max));
        rows.push((unit(k, -1.0), config.root_rotation_step_max));
        rows.push((unit(3 + k, 1.0), config.root_position_step_max));
        rows.push((unit(3 + k, -1.0), config.root_position_step_max));
    }
    for (j, lim) in limits.iter().enumerate().take(count) {
        rows.push((unit(6 + j, 1.0), config.joint_step_max.min(lim[1] - q[j])));
        rows.push((unit(6 + j, -1.0), config.joint_step_max.min(q[j] - lim[0])));
    }
    let thrust_limits: Vec<[f64; 2]> = match config.thrust_limits {
        Some(l) => vec![l; N],
        None => model.thrust_limits().to_vec(),
    };
    for (i, lim) in thrust_limits.iter().enumerate() {
        let g = jl.row(i).transpose();
        rows.push((g.clone(), lim[1] - l0[i]));
        rows.push((-g, l0[i] - lim[0]));
    }
    let mut torque_max = Vec::with_capacity(nj);
    for link in model.params().links.iter().take(N.saturating_sub(1)) {
        let t = config.torque_max.unwrap_or(link.joint.max_torque);
        torque_max.push(t);
        torque_max.push(t);
    }
    for (j, t) in torque_max.iter().enumerate() {
        let g = jl.row(N + j).transpose();
        rows.push((g.clone(), t - l0[N + j]));
        rows.push((-g, t + l0[N + j]));
    }
    let m = rows.len();
    let mut a = DMatrix::<f64>::zeros(m, n);
    let mut b = vec![0.0; m];
    for (r, (g, hval)) in rows.iter().enumerate() {
        a.row_mut(r).copy_from(&g.transpose());
        b[r] = *hval;
    }
    let mut p_upper = p.clone();
    for r in 0..n {
        for col in 0..r {
            p_upper[(r, col)] = 0.0;
        }
    }
    // Tight tolerances: W1 is small, so the objective is flat along the redundant directions.
    let settings = DefaultSettings {
        verbose: false,
        tol_gap_abs: 1e-12,
        tol_gap_rel: 1e-12,
        tol_feas: 1e-11,
        ..DefaultSettings::default()
    };
    let cones = [SupportedConeT::NonnegativeConeT(m)];
    let p_csc: CscMatrix<f64> = to_csc(&p_upper);
    let mut solver = DefaultSolver::new(&p_csc, c.as_slice(), &to_csc(&a), &b, &cones, settings)
        .map_err(|e| ManipulationError::Solver {
            problem: "Clarabel setup",
            reason: format!("{e:?}"),
        })?;
    solver.solve();
    let sol = &solver.solution;
    if !matches!(
        sol.status,
        SolverStatus::Solved | SolverStatus::AlmostSolved
    ) {
        return Err(ManipulationError::Solver {
            problem: "planner QP",
            reason: format!(
                "Clarabel status {:?} (limits already violated at ξ(t)?)",
                sol.status
            ),
        });
    }
    let delta = DVector::from_column_slice(&sol.x);
    if !delta.iter().all(|v| v.is_finite()) {
        return Err(ManipulationError::failure("planner QP: non-finite step"));
    }
    let next = apply_step(state, delta.as_slice())?;
    let (r_after, _) = end_effector_jacobian(model, &next, ee)?;
    let kin = kinematics(model, &next.q)?;
    let predicted = &l0 + &jl * &delta;
    let gap = (sol.obj_val - sol.obj_val_dual).abs()
        / 1f64.max(sol.obj_val.abs()).max(sol.obj_val_dual.abs());
    Ok(PlanStep {
        cog_position: kin.cog_position_in_world(&next.root_position, &next.root_rotation),
        cog_attitude: kin.cog_attitude_in_world(&next.root_rotation),
        next,
        end_effector_before: r_ee,
        end_effector_predicted: r_ee + &jee * &delta,
        end_effector_after: r_after,
        loads_predicted: StaticLoads {
            thrust: predicted.rows(0, N).into_owned(),
            joint_torque: predicted.rows(N, nj).into_owned(),
        },
        loads_before: loads,
        delta,
        report: SolveReport {
            status: format!("{:?}", sol.status),
            primal_residual: sol.r_prim,
            dual_residual: sol.r_dual,
            gap,
            iterations: sol.iterations,
        },
    })
}
