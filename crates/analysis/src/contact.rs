//! Maximum contact force of a two-ended grasp with the vectored thrust as internal wrench
//! (DRAGON paper, Sec. 4.2.2, eq. 98–102 with eq. 70–71), solved as a second-order cone program
//! with Clarabel, and the same problem with the joint torques alone.
//!
//! The object is squeezed between the tip of link 1 (contact 1) and the tip of link N
//! (contact 2). The force the object exerts on the robot is `f_c1 = −f_c2 = f_c n_c` (eq. 91) with
//! `n_c` the unit vector from contact 2 to contact 1, so `f_c > 0` squeezes. The statics of
//! eq. 90 with `J_c = J_c1 − J_c2` (eq. 99) give eq. 98, `f_c J_cᵀ n_c = −τ_q − Σ J_riᵀ f_in,i`,
//! and the problem of eq. 100–102 is, with `g = J_cᵀ n_c`,
//!
//! ```text
//! max  f_c                     (eq. 100; f_c ≥ 0, so max f_c² = (max f_c)²)
//! s.t. Σ f_in,i = 0            (eq. 70)
//!      Σ p_Fi × f_in,i = 0     (eq. 71)
//!      f_c g + τ_q + Σ J_riᵀ f_in,i = 0   (eq. 98)
//!      ‖(f_in,i,x, f_in,i,y)‖ ≤ f̄        (eq. 101, one 3-dimensional second-order cone per rotor)
//!      τ_min ≤ τ_q ≤ τ_max               (eq. 102; the paper's τ_min = 0)
//! ```
//!
//! in Clarabel's standard form `min cᵀx, A x + s = b, s ∈ K` with `x = [f_c, F_in, τ_q]`,
//! `K = {0}^{6+J} × R₊^{1+2J} × (SOC₃)^N`. Everything is in the CoG frame (axes of the base link);
//! the Jacobians are those of the points' positions with the root link held fixed, expressed in
//! the CoG axes ([`point_jacobian`]); since the internal forces and the contact pair are
//! self-balanced, the motion of the CoG with q does not enter (Sec. 4.1). Gravity is not part of
//! this statics (as in the paper: eq. 90 is the grasp part only).

use aerolink_core::multilink::{JointAngles, Kinematics, RobotModel, RobotParams};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::{DMatrix, DVector, Vector3};

/// The error of the manipulation analyses (the crate's [`crate::AnalysisError`]).
pub use crate::error::AnalysisError as ManipulationError;

pub use aerolink_core::multilink::jacobian::{JointAxes, JointAxis};

/// [`JointAxes::point_jacobian`] as a 3 × 2(N − 1) dynamic matrix \[m/rad\], for the std
/// analyses whose problem sizes are set at run time (J_ri, J_ci of DRAGON (90)).
pub fn point_jacobian<const N: usize>(
    axes: &JointAxes<N>,
    link: usize,
    point: &Vector3<f64>,
) -> DMatrix<f64> {
    let mut j = DMatrix::zeros(3, axes.len());
    for (col, ax) in axes.iter().enumerate() {
        if ax.link < link {
            j.fixed_view_mut::<3, 1>(0, col)
                .copy_from(&ax.point_velocity(point));
        }
    }
    j
}

/// Where the two contacts are.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactGeometry {
    /// Contact 1 on link 1 and contact 2 on link N, CoG frame \[m\].
    pub points: [Vector3<f64>; 2],
    /// n_c: unit vector from contact 2 to contact 1 (direction of f_c1, eq. 91).
    pub normal: Vector3<f64>,
    /// Distance of each contact beyond its link's tip along the link axis \[m\].
    pub tip_offset: f64,
    /// Distance between the contacts, the object width \[m\].
    pub width: f64,
}

/// Contacts `offset` \[m\] beyond the tip of link 1 (its origin, along −x) and the tip of link N
/// (its x at the pitch origin of its — unused — joint, the link length), along the link axes.
pub fn contacts_at_tips<const N: usize>(
    params: &RobotParams<N>,
    kin: &Kinematics<N>,
    offset: f64,
) -> Result<ContactGeometry, ManipulationError> {
    if !offset.is_finite() {
        return Err(ManipulationError::input(format!(
            "contact tip offset must be finite, got {offset}"
        )));
    }
    let Tips {
        first: c1,
        first_axis: x1,
        last: c2,
        last_axis: xn,
    } = tips(params, kin)?;
    let p1 = c1 - x1 * offset;
    let p2 = c2 + xn * offset;
    geometry(p1, p2, offset)
}

/// Contacts on the link axes beyond both tips by the same offset e ≥ 0, chosen so that their
/// distance equals `width` \[m\] (the smallest such e): the object of that width squeezed by
/// end-effectors of length e at the given joint angles.
pub fn contacts_for_width<const N: usize>(
    params: &RobotParams<N>,
    kin: &Kinematics<N>,
    width: f64,
) -> Result<ContactGeometry, ManipulationError> {
    if !(width.is_finite() && width > 0.0) {
        return Err(ManipulationError::input(format!(
            "object width must be a positive number, got {width}"
        )));
    }
    let Tips {
        first: c1,
        first_axis: x1,
        last: c2,
        last_axis: xn,
    } = tips(params, kin)?;
    // |d0 + e u|² = w², d0 = c2 − c1, u = x_N + x_1.
    let d0 = c2 - c1;
    let u = xn + x1;
    let a = u.norm_squared();
    let b = 2.0 * d0.dot(&u);
    let c = d0.norm_squared() - width * width;
    let mut roots = Vec::new();
    if a < 1e-12 {
        if c.abs() < 1e-12 {
            roots.push(0.0);
        }
    } else {
        let disc = b * b - 4.0 * a * c;
        if disc >= 0.0 {
            let s = disc.sqrt();
            roots.push((-b - s) / (2.0 * a));
            roots.push((-b + s) / (2.0 * a));
        }
    }
    let e = roots
        .into_iter()
        .filter(|e| *e >= 0.0)
        .fold(f64::INFINITY, f64::min);
    if !e.is_finite() {
        return Err(ManipulationError::input(format!(
            "object width {width} m: no end-effector length e >= 0 puts the two tips {width} m \
             apart at these joint angles (tips {:.4} m apart)",
            d0.norm()
        )));
    }
    geometry(c1 - x1 * e, c2 + xn * e, e)
}

/// Tip of link 1, its x axis, tip of link N, its x axis (CoG frame).
struct Tips {
    first: Vector3<f64>,
    first_axis: Vector3<f64>,
    last: Vector3<f64>,
    last_axis: Vector3<f64>,
}

fn tips<const N: usize>(
    params: &RobotParams<N>,
    kin: &Kinematics<N>,
) -> Result<Tips, ManipulationError> {
    let missing = || ManipulationError::failure("robot has no links");
    let r1 = kin.link_rotations.first().ok_or_else(missing)?;
    let o1 = kin.link_origins.first().ok_or_else(missing)?;
    let rn = kin.link_rotations.last().ok_or_else(missing)?;
    let on = kin.link_origins.last().ok_or_else(missing)?;
    let last = params.links.last().ok_or_else(missing)?;
    let x1 = r1.column(0).into_owned();
    let xn = rn.column(0).into_owned();
    let tip_n = on + rn * Vector3::from(last.joint.pitch_origin);
    Ok(Tips {
        first: *o1,
        first_axis: x1,
        last: tip_n,
        last_axis: xn,
    })
}

fn geometry(
    p1: Vector3<f64>,
    p2: Vector3<f64>,
    offset: f64,
) -> Result<ContactGeometry, ManipulationError> {
    let d = p1 - p2;
    let width = d.norm();
    if width < 1e-9 {
        return Err(ManipulationError::input(
            "the two contacts coincide: no contact normal",
        ));
    }
    Ok(ContactGeometry {
        points: [p1, p2],
        normal: d / width,
        tip_offset: offset,
        width,
    })
}

/// Limits of eq. 101–102.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactLimits {
    /// f̄: bound of the lateral (CoG-frame x, y) internal force of each rotor \[N\] (eq. 101);
    /// default 10 (Sec. 5.4.1; Table 2 lists 30).
    pub thrust_lateral_max: f64,
    /// Lower joint-torque bound \[N m\] (eq. 102: 0, torque only in the closing direction).
    pub torque_min: f64,
    /// τ_max \[N m\] (eq. 102, Table 1–2: 7).
    pub torque_max: f64,
}

impl Default for ContactLimits {
    fn default() -> Self {
        Self {
            thrust_lateral_max: 10.0,
            torque_min: 0.0,
            torque_max: 7.0,
        }
    }
}

impl ContactLimits {
    /// Checks f̄ ≥ 0 and finite bounds τ_min ≤ 0 ≤ τ_max (zero torque, f_c = 0, must be
    /// feasible).
    pub fn validate(&self) -> Result<(), ManipulationError> {
        if !(self.thrust_lateral_max.is_finite() && self.thrust_lateral_max >= 0.0) {
            return Err(ManipulationError::input(format!(
                "lateral thrust bound f̄ must be a non-negative number, got {}",
                self.thrust_lateral_max
            )));
        }
        if !(self.torque_max.is_finite() && self.torque_min.is_finite())
            || self.torque_min > 0.0
            || self.torque_max < 0.0
        {
            return Err(ManipulationError::input(format!(
                "joint torque bounds must be finite with τ_min <= 0 <= τ_max, got [{}, {}]",
                self.torque_min, self.torque_max
            )));
        }
        Ok(())
    }
}

/// Solver outcome of one cone program.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SolveReport {
    /// Clarabel's status (`Solved`, `AlmostSolved`, …).
    pub status: String,
    /// Primal residual reported by Clarabel (scaled ‖A x + s − b‖).
    pub primal_residual: f64,
    /// Dual residual reported by Clarabel (scaled ‖Aᵀ z + c‖).
    pub dual_residual: f64,
    /// Relative duality gap |cᵀx + bᵀz| / max(1, |cᵀx|, |bᵀz|).
    pub gap: f64,
    /// Interior-point iterations.
    pub iterations: u32,
}

/// The grasp statics of eq. 90/98 at one pose.
#[derive(Debug, Clone, PartialEq)]
pub struct GraspStatics {
    /// p_Fi, CoG frame \[m\].
    pub rotor_positions: Vec<Vector3<f64>>,
    /// J_ri (3 × J) per rotor \[m/rad\].
    pub rotor_jacobians: Vec<DMatrix<f64>>,
    /// g = J_cᵀ n_c = (J_c1 − J_c2)ᵀ n_c (eq. 98–99) \[m\].
    pub contact_torque: DVector<f64>,
    /// The contacts.
    pub contacts: ContactGeometry,
}

impl GraspStatics {
    /// Statics at the pose of `kin` (gimbals as in `kin`) with the contacts `contacts`.
    pub fn new<const N: usize>(
        params: &RobotParams<N>,
        kin: &Kinematics<N>,
        contacts: ContactGeometry,
    ) -> Self {
        let axes = JointAxes::new(params, kin);
        let rotor_jacobians = kin
            .rotor_positions
            .iter()
            .enumerate()
            .map(|(i, p)| point_jacobian(&axes, i, p))
            .collect();
        let j1 = point_jacobian(&axes, 0, &contacts.points[0]);
        let j2 = point_jacobian(&axes, N.saturating_sub(1), &contacts.points[1]);
        let contact_torque = (j1 - j2).transpose() * contacts.normal;
        Self {
            rotor_positions: kin.rotor_positions.to_vec(),
            rotor_jacobians,
            contact_torque,
            contacts,
        }
    }

    /// Number of joints J.
    pub fn joint_count(&self) -> usize {
        self.contact_torque.len()
    }
}

/// Result of the maximum contact force problem.
#[derive(Debug, Clone, PartialEq)]
pub struct MaxContactForce {
    /// Maximum contact force with thrust and joint torque, f_c \[N\] (eq. 100).
    pub f_c: f64,
    /// Joint torques at that optimum \[N m\] (paper order).
    pub tau_q: Vec<f64>,
    /// Internal forces f_in,i per rotor, CoG frame \[N\].
    pub f_in: Vec<Vector3<f64>>,
    /// Solver report of the thrust problem.
    pub report: SolveReport,
    /// Lagrange multipliers `y = [μ_f (3); μ_τ (3); ν (J)]` of eq. 70, 71, 98, for the
    /// Lagrangian `f_c + μ_f·Σf_in + μ_τ·Σ p×f_in + ν·(f_c g + τ_q + Σ J_riᵀ f_in)`
    /// (from Clarabel's dual of the zero cone, sign-flipped); a certificate of optimality.
    pub multipliers: Vec<f64>,
    /// Maximum contact force with the joint torques alone (F_in = 0) \[N\].
    pub f_c_joint_only: f64,
    /// Joint torques at the joint-only optimum \[N m\].
    pub tau_q_joint_only: Vec<f64>,
    /// Solver report of the joint-only problem.
    pub report_joint_only: SolveReport,
    /// The statics the problem was built from.
    pub statics: GraspStatics,
    /// The limits used.
    pub limits: ContactLimits,
}

/// Maximum contact force for `model` at joint angles `q` (gimbals at zero) and an object of
/// `width` \[m\] ([`contacts_for_width`]), with and without the thrust.
pub fn max_contact_force<const N: usize>(
    model: &RobotModel<N>,
    q: &JointAngles<N>,
    width: f64,
    limits: &ContactLimits,
) -> Result<MaxContactForce, ManipulationError> {
    limits.validate()?;
    let kin = model
        .kinematics(q, &[0.0; N], &[0.0; N])
        .map_err(|e| ManipulationError::input(format!("joint angles: {e}")))?;
    let contacts = contacts_for_width(model.params(), &kin, width)?;
    let statics = GraspStatics::new(model.params(), &kin, contacts);
    solve_max_contact_force(statics, limits)
}

/// Solves eq. 98–102 for given statics, with the thrust and with the joint torques alone.
pub fn solve_max_contact_force(
    statics: GraspStatics,
    limits: &ContactLimits,
) -> Result<MaxContactForce, ManipulationError> {
    limits.validate()?;
    let all_finite = statics
        .rotor_positions
        .iter()
        .all(|p| p.iter().all(|v| v.is_finite()))
        && statics
            .rotor_jacobians
            .iter()
            .all(|j| j.iter().all(|v| v.is_finite()))
        && statics.contact_torque.iter().all(|v| v.is_finite());
    if !all_finite {
        return Err(ManipulationError::input(
            "grasp statics contain NaN or infinity",
        ));
    }
    if statics.rotor_jacobians.len() != statics.rotor_positions.len()
        || statics
            .rotor_jacobians
            .iter()
            .any(|j| j.nrows() != 3 || j.ncols() != statics.joint_count())
    {
        return Err(ManipulationError::input(
            "rotor Jacobians must be 3 × J, one per rotor",
        ));
    }
    let with = solve_cone_program(&statics, limits, true)?;
    let without = solve_cone_program(&statics, limits, false)?;
    Ok(MaxContactForce {
        f_c: with.f_c,
        tau_q: with.tau_q,
        f_in: with.f_in,
        report: with.report,
        multipliers: with.multipliers,
        f_c_joint_only: without.f_c,
        tau_q_joint_only: without.tau_q,
        report_joint_only: without.report,
        statics,
        limits: *limits,
    })
}

struct ConeSolution {
    f_c: f64,
    tau_q: Vec<f64>,
    f_in: Vec<Vector3<f64>>,
    report: SolveReport,
    multipliers: Vec<f64>,
}

/// Dense matrix to Clarabel's CSC (exact zeros dropped).
pub(crate) fn to_csc(m: &DMatrix<f64>) -> CscMatrix<f64> {
    let (mut rows, mut cols, mut vals) = (Vec::new(), Vec::new(), Vec::new());
    for c in 0..m.ncols() {
        for r in 0..m.nrows() {
            let v = m[(r, c)];
            if v != 0.0 {
                rows.push(r);
                cols.push(c);
                vals.push(v);
            }
        }
    }
    CscMatrix::new_from_triplets(m.nrows(), m.ncols(), rows, cols, vals)
}

/// Builds and solves the cone program; `with_thrust = false` drops F_in (joint torques alone).
fn solve_cone_program(
    st: &GraspStatics,
    limits: &ContactLimits,
    with_thrust: bool,
) -> Result<ConeSolution, ManipulationError> {
    let nr = if with_thrust {
        st.rotor_positions.len()
    } else {
        0
    };
    let nj = st.joint_count();
    let n = 1 + 3 * nr + nj;
    let tau0 = 1 + 3 * nr;
    let n_eq = if with_thrust { 6 + nj } else { nj };
    let m = n_eq + 1 + 2 * nj + 3 * nr;
    let mut a = DMatrix::<f64>::zeros(m, n);
    let mut b = DVector::<f64>::zeros(m);
    let eq_off = if with_thrust { 6 } else { 0 };
    // Zero cone: eq. 70, 71 (with thrust), eq. 98.
    for (i, p) in st.rotor_positions.iter().take(nr).enumerate() {
        let col = 1 + 3 * i;
        for r in 0..3 {
            a[(r, col + r)] = 1.0;
        }
        let s = aerolink_core::math::skew(p);
        a.view_mut((3, col), (3, 3)).copy_from(&s);
        if let Some(jr) = st.rotor_jacobians.get(i) {
            a.view_mut((eq_off, col), (nj, 3))
                .copy_from(&jr.transpose());
        }
    }
    for j in 0..nj {
        a[(eq_off + j, 0)] = st.contact_torque[j];
        a[(eq_off + j, tau0 + j)] = 1.0;
    }
    // Nonnegative cone: f_c ≥ 0, τ ≥ τ_min, τ ≤ τ_max.
    let nn = n_eq;
    a[(nn, 0)] = -1.0;
    for j in 0..nj {
        a[(nn + 1 + j, tau0 + j)] = -1.0;
        b[nn + 1 + j] = -limits.torque_min;
        a[(nn + 1 + nj + j, tau0 + j)] = 1.0;
        b[nn + 1 + nj + j] = limits.torque_max;
    }
    // Second-order cones: (f̄, f_x, f_y).
    let soc = nn + 1 + 2 * nj;
    for i in 0..nr {
        let row = soc + 3 * i;
        b[row] = limits.thrust_lateral_max;
        a[(row + 1, 1 + 3 * i)] = -1.0;
        a[(row + 2, 1 + 3 * i + 1)] = -1.0;
    }
    let mut cones = vec![
        SupportedConeT::ZeroConeT(n_eq),
        SupportedConeT::NonnegativeConeT(1 + 2 * nj),
    ];
    cones.extend((0..nr).map(|_| SupportedConeT::SecondOrderConeT(3)));
    let mut c = vec![0.0; n];
    c[0] = -1.0;
    let p = CscMatrix::<f64>::zeros((n, n));
    let settings = DefaultSettings {
        verbose: false,
        ..DefaultSettings::default()
    };
    let mut solver = DefaultSolver::new(&p, &c, &to_csc(&a), b.as_slice(), &cones, settings)
        .map_err(|e| ManipulationError::Solver {
            problem: "Clarabel setup",
            reason: format!("{e:?}"),
        })?;
    solver.solve();
    let sol = &solver.solution;
    let status = sol.status;
    if !matches!(status, SolverStatus::Solved | SolverStatus::AlmostSolved) {
        let hint = if matches!(
            status,
            SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible
        ) {
            " (unbounded: the contacts do not load the joints, J_cᵀ n_c = 0?)"
        } else {
            ""
        };
        return Err(ManipulationError::Solver {
            problem: "maximum contact force SOCP",
            reason: format!("Clarabel status {status:?}{hint}"),
        });
    }
    let x = &sol.x;
    if !x.iter().all(|v| v.is_finite()) {
        return Err(ManipulationError::failure(
            "maximum contact force SOCP: non-finite solution",
        ));
    }
    let primal = -sol.obj_val;
    let dual = -sol.obj_val_dual;
    let gap = (primal - dual).abs() / 1f64.max(primal.abs()).max(dual.abs());
    let f_in = (0..nr)
        .map(|i| Vector3::new(x[1 + 3 * i], x[2 + 3 * i], x[3 + 3 * i]))
        .collect();
    let multipliers = sol.z.iter().take(n_eq).map(|z| -z).collect();
    Ok(ConeSolution {
        // f_c ≥ 0 holds to the solver's tolerance; report it clamped.
        f_c: x[0].max(0.0),
        tau_q: x[tau0..].to_vec(),
        f_in,
        report: SolveReport {
            status: format!("{status:?}"),
            primal_residual: sol.r_prim,
            dual_residual: sol.r_dual,
            gap,
            iterations: sol.iterations,
        },
        multipliers,
    })
}

/// The planned joint-torque relief of Sec. 5.4.2 at one pose: DRAGON (90)–(97) with and without
/// the thrust, contacts at the link tips.
#[derive(Debug, Clone, PartialEq)]
pub struct GraspRelief<const N: usize, const J: usize> {
    /// The statics the relief was computed from (contacts at the tips, gimbals at zero).
    pub statics: GraspStatics,
    /// Joint torques of the joint-only grasp, `τ_q = −b = −f_c (J_c1 − J_c2)ᵀ n_c` (DRAGON (90),
    /// 95 with F_in = 0) \[N m\], paper order `[pitch_1, yaw_1, …]`.
    pub joint_only: nalgebra::SVector<f64, J>,
    /// The closed form of DRAGON (93) (internal forces \[N\], remaining joint torques \[N m\]).
    pub with_thrust: aerolink_core::control::grasp::GraspSolution<N, J>,
}

impl<const N: usize, const J: usize> GraspRelief<N, J> {
    /// `1 − |τ_q,thrust| / |τ_q,joint only|` of joint `index` (0 when the joint-only torque is
    /// zero or the index is out of range): the share of the joint's load the thrust takes over.
    pub fn relief(&self, index: usize) -> f64 {
        match (
            self.joint_only.get(index),
            self.with_thrust.joint_torque.get(index),
        ) {
            (Some(a), Some(b)) if a.abs() > 1e-12 => 1.0 - b.abs() / a.abs(),
            _ => 0.0,
        }
    }
}

/// Eq. 93 on given statics (rotor positions and Jacobians of [`GraspStatics`]) and a given
/// contact joint torque `b` (DRAGON (95)) \[N m\]: for example the paper's printed joint-only
/// torques, `b = −τ_q,joint only`. `M = 3N`, `J` the joint count of the statics.
pub fn internal_wrench_for_statics<const N: usize, const M: usize, const J: usize>(
    statics: &GraspStatics,
    b: &nalgebra::SVector<f64, J>,
    weights: &aerolink_core::control::grasp::GraspWeights<M, J>,
) -> Result<aerolink_core::control::grasp::GraspSolution<N, J>, ManipulationError> {
    use nalgebra::SMatrix;
    if statics.rotor_positions.len() != N
        || statics.rotor_jacobians.len() != N
        || statics
            .rotor_jacobians
            .iter()
            .any(|j| j.nrows() != 3 || j.ncols() != J)
    {
        return Err(ManipulationError::input(format!(
            "statics: need {N} rotors with 3 × {J} Jacobians"
        )));
    }
    let p: [Vector3<f64>; N] = core::array::from_fn(|i| statics.rotor_positions[i]);
    let jr: [SMatrix<f64, 3, J>; N] = core::array::from_fn(|i| {
        SMatrix::<f64, 3, J>::from_fn(|r, c| statics.rotor_jacobians[i][(r, c)])
    });
    aerolink_core::control::grasp::internal_wrench::<N, M, J>(&p, &jr, b, weights)
        .map_err(|e| ManipulationError::failure(format!("eq. 93: {e}")))
}

/// Planned relief (DRAGON (90)–(97)) for `model` at joint angles `q` (gimbals at zero), contacts
/// `tip_offset` \[m\] beyond the link tips ([`contacts_at_tips`]; 0.03 m, the sponge-ball
/// centres of the grasp scenarios), desired contact force `force` \[N\] (‖f_c^ref‖, DRAGON (91)) and
/// the weights of DRAGON (92). `M = 3N`, `J = 2(N − 1)`.
pub fn planned_relief<const N: usize, const M: usize, const J: usize>(
    model: &RobotModel<N>,
    q: &JointAngles<N>,
    tip_offset: f64,
    force: f64,
    weights: &aerolink_core::control::grasp::GraspWeights<M, J>,
) -> Result<GraspRelief<N, J>, ManipulationError> {
    if M != 3 * N || J != 2 * N.saturating_sub(1) {
        return Err(ManipulationError::input(format!(
            "planned_relief: M = {M}, J = {J} for N = {N} (need 3N, 2(N-1))"
        )));
    }
    let kin = model
        .kinematics(q, &[0.0; N], &[0.0; N])
        .map_err(|e| ManipulationError::input(format!("joint angles: {e}")))?;
    let contacts = contacts_at_tips(model.params(), &kin, tip_offset)?;
    let statics = GraspStatics::new(model.params(), &kin, contacts);
    // b = f_c (J_c1 − J_c2)ᵀ n_c (eq. 91, 95).
    let b = nalgebra::SVector::<f64, J>::from_fn(|k, _| {
        statics.contact_torque.get(k).copied().unwrap_or(0.0) * force
    });
    if !(force.is_finite() && force >= 0.0) {
        return Err(ManipulationError::input(format!(
            "contact force must be a non-negative number, got {force}"
        )));
    }
    let with_thrust = internal_wrench_for_statics::<N, M, J>(&statics, &b, weights)?;
    Ok(GraspRelief {
        statics,
        joint_only: -b,
        with_thrust,
    })
}
