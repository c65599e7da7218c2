//! `aerolink.dragon`: the DRAGON-type multilink robot (DRAGON paper, Zhao, Okada, Inaba, IJRR
//! 2022): model and kinematics (Sec. 2.1, App. B), wrench matrix Q (eq. 3–4), allocation
//! (eq. 31–32, 45–76), feasibility (eq. 5–10, 77–81), pose control (eq. 23–30, 40–44) and the
//! full control step.

use aerolink_analysis::contact::{max_contact_force, ContactLimits};
use aerolink_analysis::model_file::{dragon_quad, load_robot, parse_robot, AnyRobot};
use aerolink_analysis::with_robot;
use aerolink_core::control::allocation::{
    AllocationMethod, AllocationReport, AllocationRequest, Allocator, AllocatorConfig, Command,
};
use aerolink_core::control::pose::{
    ControlMode, DesiredWrench, PidLimits, PoseController as CorePoseController, PoseGains,
    PoseSetpoint, RigidState,
};
use aerolink_core::control::{ControlMethod, FlightController as CoreFlightController};
use aerolink_core::control::{RobotEstimate, StepOutput};
use aerolink_core::multilink::feasibility::{
    f_min, f_min_fixed_phi_with_up, tau_min, tau_min_fixed_phi,
};
use aerolink_core::multilink::wrench::wrench_matrix;
use aerolink_core::multilink::{JointAngles, Kinematics as CoreKinematics, RobotModel};
use aerolink_core::Error as CoreError;
use nalgebra::{Matrix3, Vector3, Vector6};
use numpy::{PyArray1, PyArray2, PyArray3};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

use crate::arrays::{
    array1, array2_data, choice, fixed, fixed_or, mat3_array, mat3_or, scalar, vec3_or_zero,
    vec3_rows, vector,
};

/// Maps a core error to `ValueError` (bad input) or `RuntimeError` (numerical failure), with
/// the core's message prefixed by `context`.
pub fn core_error(context: &str, e: CoreError) -> PyErr {
    let message = format!("{context}: {e}");
    match e {
        CoreError::NonFinite { .. }
        | CoreError::InvalidParameter { .. }
        | CoreError::WrongLength { .. }
        | CoreError::OutOfLimits { .. } => PyValueError::new_err(message),
        _ => PyRuntimeError::new_err(message),
    }
}

/// A DRAGON-type robot model of 2..=8 links (`RobotModel<N>` of the core).
#[pyclass(module = "aerolink.dragon", frozen)]
#[derive(Debug, Clone)]
pub struct Robot {
    robot: AnyRobot,
}

/// Forward kinematics of one pose (q, φ, θ), all in the CoG frame `{CoG}` (origin at the
/// composite CoG, axes of the base link): Sec. 2.1, App. B, eq. 1–4, 127.
#[pyclass(module = "aerolink.dragon", frozen, get_all)]
pub struct Kinematics {
    /// Total mass m_Σ [kg].
    pub total_mass: f64,
    /// Composite CoG in the root link frame {L_1} [m], shape (3,).
    pub cog: Py<PyArray1<f64>>,
    /// {L_1}R_{CoG}, shape (3, 3).
    pub cog_rotation: Py<PyArray2<f64>>,
    /// Composite inertia I_Σ about the CoG in CoG axes [kg m²] (eq. 127), shape (3, 3).
    pub inertia: Py<PyArray2<f64>>,
    /// Thrust points p_Fi relative to the CoG [m], shape (N, 3).
    pub rotor_positions: Py<PyArray2<f64>>,
    /// Unit thrust directions u_i (eq. 1), shape (N, 3).
    pub thrust_directions: Py<PyArray2<f64>>,
    /// Torques per unit thrust v_i = p_Fi × u_i (eq. 2) [m], shape (N, 3).
    pub thrust_torques: Py<PyArray2<f64>>,
    /// Link rotations {CoG}R_{L_i}, shape (N, 3, 3).
    pub link_rotations: Py<PyArray3<f64>>,
    /// Wrench matrix Q(θ, φ) of eq. 4 (column i = [u_i; v_i]), shape (6, N): w = Q λ (eq. 3).
    pub wrench_matrix: Py<PyArray2<f64>>,
    /// Joint angles used [rad], shape (2(N−1),).
    pub q: Py<PyArray1<f64>>,
    /// Gimbal roll angles φ used [rad], shape (N,).
    pub phi: Py<PyArray1<f64>>,
    /// Gimbal pitch angles θ used [rad], shape (N,).
    pub theta: Py<PyArray1<f64>>,
}

/// Result of an allocation: thrusts λ and gimbal angles φ, θ (eq. 31–32 or 45–76) with the
/// allocator's diagnostics.
#[pyclass(module = "aerolink.dragon", frozen, get_all)]
pub struct Allocation {
    /// Thrusts λ [N], shape (N,) (`lambda` is a Python keyword).
    pub lambda_: Py<PyArray1<f64>>,
    /// Gimbal roll angles φ [rad], shape (N,).
    pub phi: Py<PyArray1<f64>>,
    /// Gimbal pitch angles θ [rad], shape (N,).
    pub theta: Py<PyArray1<f64>>,
    /// ‖w − Q(θ, φ) λ‖ on the full wrench [N, N m].
    pub residual: f64,
    /// Stage-1 residual on the truncated wrench.
    pub truncated_residual: f64,
    /// KKT residual of stage 1 (eq. 45).
    pub kkt_residual: f64,
    /// Iterations of all stages.
    pub iterations: usize,
    /// `converged`, `saturated`, `large_thrust_avoidance` or `not_converged`.
    pub status: String,
    /// Singularity avoidance (eq. 82–89) was active.
    pub singularity_avoidance: bool,
    /// Applied roll offset Δφ [rad] (eq. 86).
    pub roll_offset: f64,
    /// τ'_min(φ) with φ fixed (eq. 81) [m].
    pub tau_min_fixed_phi: f64,
    /// f'_min(φ) with φ fixed (eq. 80) [N per N].
    pub f_min_fixed_phi: f64,
    /// ε_sr of Alg. 1 when it ran.
    pub sr_damping: Option<f64>,
}

/// Guaranteed minimum control force and torque (eq. 5–10) and with φ fixed (eq. 77–81).
#[pyclass(module = "aerolink.dragon", frozen, get_all)]
pub struct Feasibility {
    /// f_min at the hover allocation [N per N] (eq. 7).
    pub f_min: f64,
    /// τ_min at the hover allocation [m] (eq. 9).
    pub tau_min: f64,
    /// f'_min(φ) with φ fixed, along "up" (eq. 80).
    pub f_min_fixed_phi: f64,
    /// τ'_min(φ) with φ fixed (eq. 81) [m].
    pub tau_min_fixed_phi: f64,
    /// The φ used [rad], shape (N,).
    pub phi: Py<PyArray1<f64>>,
}

/// Maximum contact force of a two-ended grasp (Sec. 4.2.2, eq. 98–102): with the vectored
/// thrust as internal wrench and with the joint torques alone (SOCP, Clarabel).
#[pyclass(module = "aerolink.dragon", frozen, get_all)]
pub struct ContactForce {
    /// Maximum contact force f_c with thrust and joint torque [N] (eq. 100).
    pub f_c: f64,
    /// Maximum contact force with the joint torques alone (F_in = 0) [N].
    pub f_c_joint_only: f64,
    /// Joint torques τ_q at the optimum [N m], shape (2(N−1),).
    pub tau_q: Py<PyArray1<f64>>,
    /// Joint torques at the joint-only optimum [N m], shape (2(N−1),).
    pub tau_q_joint_only: Py<PyArray1<f64>>,
    /// Internal forces f_in,i per rotor, CoG frame [N], shape (N, 3) (eq. 70–71).
    pub f_in: Py<PyArray2<f64>>,
    /// Rotor positions p_Fi used, CoG frame [m], shape (N, 3).
    pub rotor_positions: Py<PyArray2<f64>>,
    /// g = J_cᵀ n_c: joint torque per newton of contact force [m] (eq. 98–99), shape (2(N−1),).
    pub contact_joint_torque: Py<PyArray1<f64>>,
    /// The two contact points, CoG frame [m], shape (2, 3).
    pub contact_points: Py<PyArray2<f64>>,
    /// n_c, unit vector from contact 2 to contact 1, shape (3,).
    pub contact_normal: Py<PyArray1<f64>>,
    /// Object width [m].
    pub width: f64,
    /// Clarabel's status of the thrust problem.
    pub status: String,
    /// Relative duality gap of the thrust problem.
    pub gap: f64,
}

/// Output of the pose controller (eq. 30 and 44): wrenches [f; τ] in the CoG frame [N, N m].
#[pyclass(module = "aerolink.dragon", frozen, get_all)]
pub struct Wrenches {
    /// Full desired wrench w^des (eq. 30 = 40 + 42), shape (6,).
    pub full: Py<PyArray1<f64>>,
    /// Truncated desired wrench w_tr^des (eq. 41 + 43), shape (6,).
    pub truncated: Py<PyArray1<f64>>,
    /// Position error e_r (eq. 24), world frame [m], shape (3,).
    pub position_error: Py<PyArray1<f64>>,
    /// Attitude error e_R (Lee's sign, eq. 27 with opposite sign), shape (3,).
    pub attitude_error: Py<PyArray1<f64>>,
    /// A PID limit was active.
    pub saturated: bool,
}

/// One full control step: kinematics → pose control → allocation (DESIGN.md "hot path").
#[pyclass(module = "aerolink.dragon", frozen, get_all)]
pub struct Step {
    /// Thrusts λ [N], shape (N,).
    pub lambda_: Py<PyArray1<f64>>,
    /// Gimbal roll commands φ [rad], shape (N,).
    pub phi: Py<PyArray1<f64>>,
    /// Gimbal pitch commands θ [rad], shape (N,).
    pub theta: Py<PyArray1<f64>>,
    /// The pose controller's wrenches.
    pub wrenches: Py<Wrenches>,
    /// Allocation residual ‖w − Q λ‖.
    pub residual: f64,
    /// Allocation status.
    pub status: String,
    /// CoG position the controller used (world) [m], shape (3,).
    pub cog_position: Py<PyArray1<f64>>,
}

fn method_of(name: &str) -> PyResult<AllocationMethod> {
    Ok(
        match choice(name, "method", &["two-stage", "paper", "conventional"])? {
            "paper" => AllocationMethod::Paper,
            "conventional" => AllocationMethod::Conventional,
            _ => AllocationMethod::TwoStage,
        },
    )
}

fn joints_of<const N: usize>(
    model: &RobotModel<N>,
    obj: &Bound<'_, PyAny>,
    check_limits: bool,
) -> PyResult<JointAngles<N>> {
    let v = vector(obj, "q", 2 * (N - 1))?;
    let q = JointAngles::<N>::from_slice(&v).map_err(|e| core_error("q", e))?;
    if check_limits {
        q.check_limits(model.params())
            .map_err(|e| core_error("q", e))?;
    }
    Ok(q)
}

fn joints_vec<const N: usize>(q: &JointAngles<N>) -> Vec<f64> {
    let mut out = vec![0.0; 2 * (N - 1)];
    let n = q.write_slice(&mut out);
    out.truncate(n);
    out
}

fn kinematics_object<const N: usize>(py: Python<'_>, kin: &CoreKinematics<N>) -> Kinematics {
    let q = wrench_matrix(kin);
    let mut q_rows = Vec::with_capacity(6 * N);
    for i in 0..6 {
        for j in 0..N {
            q_rows.push(q[(i, j)]);
        }
    }
    let mut rot = Vec::with_capacity(9 * N);
    for r in &kin.link_rotations {
        for i in 0..3 {
            for j in 0..3 {
                rot.push(r[(i, j)]);
            }
        }
    }
    let link_rotations = numpy::ndarray::Array3::from_shape_vec((N, 3, 3), rot)
        .map(|a| numpy::IntoPyArray::into_pyarray(a, py).unbind())
        .unwrap_or_else(|_| {
            numpy::IntoPyArray::into_pyarray(numpy::ndarray::Array3::<f64>::zeros((0, 3, 3)), py)
                .unbind()
        });
    Kinematics {
        total_mass: kin.total_mass,
        cog: array1(py, kin.cog_in_root.as_slice()),
        cog_rotation: mat3_array(py, &kin.cog_rotation_in_root),
        inertia: mat3_array(py, &kin.inertia),
        rotor_positions: vec3_rows(py, &kin.rotor_positions),
        thrust_directions: vec3_rows(py, &kin.thrust_directions),
        thrust_torques: vec3_rows(py, &kin.thrust_torques),
        link_rotations,
        wrench_matrix: array2_data(py, 6, N, q_rows),
        q: array1(py, &joints_vec(&kin.q)),
        phi: array1(py, &kin.phi),
        theta: array1(py, &kin.theta),
    }
}

fn allocation_object<const N: usize>(
    py: Python<'_>,
    command: &Command<N>,
    report: &AllocationReport,
) -> Allocation {
    Allocation {
        lambda_: array1(py, &command.lambda),
        phi: array1(py, &command.phi),
        theta: array1(py, &command.theta),
        residual: report.residual,
        truncated_residual: report.truncated_residual,
        kkt_residual: report.stage1.kkt_residual,
        iterations: report.iterations,
        status: report.status.as_str().to_string(),
        singularity_avoidance: report.singularity_avoidance,
        roll_offset: report.roll_offset,
        tau_min_fixed_phi: report.tau_min_fixed_phi,
        f_min_fixed_phi: report.f_min_fixed_phi,
        sr_damping: report.sr_damping,
    }
}

fn wrench6(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vector6<f64>> {
    Ok(Vector6::from_column_slice(&fixed::<6>(obj, name)?))
}

/// One allocation from the gimbal angles `phi0`, `theta0` (the CLI's `dragon allocate`).
#[allow(clippy::too_many_arguments)] // reason: mirrors the Python keyword arguments one to one
fn allocate_n<const N: usize>(
    py: Python<'_>,
    model: &RobotModel<N>,
    q: &Bound<'_, PyAny>,
    wrench: &Bound<'_, PyAny>,
    method: &str,
    truncated: Option<&Bound<'_, PyAny>>,
    singularity_avoidance: bool,
    large_thrust_avoidance: bool,
    phi0: Option<&Bound<'_, PyAny>>,
    theta0: Option<&Bound<'_, PyAny>>,
) -> PyResult<Allocation> {
    let q = joints_of(model, q, true)?;
    let full = wrench6(wrench, "wrench")?;
    let truncated = match truncated {
        Some(t) if !t.is_none() => wrench6(t, "truncated")?,
        _ => full,
    };
    let phi0 = fixed_or::<N>(phi0, "phi0", [0.0; N])?;
    let theta0 = fixed_or::<N>(theta0, "theta0", [0.0; N])?;
    let config = AllocatorConfig {
        method: method_of(method)?,
        singularity_avoidance,
        large_thrust_avoidance,
        // A single allocation: the singularity-avoidance offset is applied at once.
        roll_offset_rate: f64::INFINITY,
        ..AllocatorConfig::default()
    };
    let mut request = AllocationRequest::wrench(full);
    request.truncated = truncated;
    let (command, report) = py
        .detach(|| -> Result<_, CoreError> {
            let kin = model.kinematics(&q, &phi0, &theta0)?;
            let mut allocator = Allocator::new(config);
            let mut command = Command::default();
            let report = allocator.allocate(model, &kin, &request, &mut command)?;
            Ok((command, report))
        })
        .map_err(|e| core_error("allocate", e))?;
    Ok(allocation_object(py, &command, &report))
}

fn feasibility_n<const N: usize>(
    py: Python<'_>,
    model: &RobotModel<N>,
    q: &Bound<'_, PyAny>,
    phi: Option<&Bound<'_, PyAny>>,
    attitude: Option<&Bound<'_, PyAny>>,
) -> PyResult<Feasibility> {
    let q = joints_of(model, q, true)?;
    let attitude = mat3_or(attitude, "attitude", Matrix3::identity())?;
    let phi_given = match phi {
        Some(p) if !p.is_none() => Some(fixed::<N>(p, "phi")?),
        _ => None,
    };
    let request = AllocationRequest::wrench(model.gravity_wrench(&attitude));
    let kin0 = model
        .kinematics(&q, &[0.0; N], &[0.0; N])
        .map_err(|e| core_error("feasibility: kinematics", e))?;
    let mut allocator = Allocator::new(AllocatorConfig {
        roll_offset_rate: f64::INFINITY,
        ..AllocatorConfig::default()
    });
    let mut command = Command::default();
    allocator
        .allocate(model, &kin0, &request, &mut command)
        .map_err(|e| core_error("feasibility: hover allocation", e))?;
    let hover_kin = model
        .kinematics(&q, &command.phi, &command.theta)
        .map_err(|e| core_error("feasibility: kinematics at the hover allocation", e))?;
    let phi = phi_given.unwrap_or(command.phi);
    let kin = model
        .kinematics(&q, &phi, &command.theta)
        .map_err(|e| core_error("phi", e))?;
    let up = attitude.transpose() * Vector3::z();
    Ok(Feasibility {
        f_min: f_min(&hover_kin),
        tau_min: tau_min(&hover_kin),
        f_min_fixed_phi: f_min_fixed_phi_with_up(&kin, &up)
            .map_err(|e| core_error("feasibility", e))?,
        tau_min_fixed_phi: tau_min_fixed_phi(&kin),
        phi: array1(py, &phi),
    })
}

#[pymethods]
impl Robot {
    /// The quad DRAGON of the paper (built in; `models/dragon_quad.toml`, from
    /// `shared/data/dragon_quad.json`).
    #[staticmethod]
    fn quad() -> PyResult<Self> {
        Ok(Self {
            robot: AnyRobot::L4(dragon_quad().map_err(|e| PyRuntimeError::new_err(e.to_string()))?),
        })
    }

    /// A robot from a description file: TOML (see `models/dragon_quad.toml`), or URDF when the
    /// name ends in `.urdf` (with `ROBOT.mapping.toml` beside it, if any; the importer's
    /// warnings go to standard error).
    #[staticmethod]
    fn from_file(path: std::path::PathBuf) -> PyResult<Self> {
        Ok(Self {
            robot: load_robot(&path).map_err(|e| PyValueError::new_err(e.to_string()))?,
        })
    }

    /// A robot from the text of a description file (TOML).
    #[staticmethod]
    fn from_toml(text: &str) -> PyResult<Self> {
        Ok(Self {
            robot: parse_robot(text, "<string>")
                .map_err(|e| PyValueError::new_err(e.to_string()))?,
        })
    }

    /// The model as MuJoCo MJCF text (`aerolink dragon export --format mjcf`): free root body,
    /// hinge chain, gimbal position servos (eq. 13), one thrust actuator per rotor at {F_i}, the
    /// model's inertials, no contacts, 1 ms time step.
    #[pyo3(signature = (name="robot"))]
    fn to_mjcf(&self, name: &str) -> PyResult<String> {
        use aerolink_analysis::urdf::{to_mjcf, MjcfOptions};
        with_robot!(&self.robot, model => to_mjcf(model.params(), name, &MjcfOptions::default()))
            .map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// The model as `(urdf_text, mapping_toml_text)` (`aerolink dragon export --format urdf`).
    #[pyo3(signature = (name="robot"))]
    fn to_urdf(&self, name: &str) -> PyResult<(String, String)> {
        use aerolink_analysis::urdf::to_urdf;
        with_robot!(&self.robot, model => to_urdf(model.params(), name))
            .map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// Number of links N.
    #[getter]
    fn links(&self) -> usize {
        with_robot!(&self.robot, model => links_of(model))
    }

    /// Number of joint angles 2(N−1).
    #[getter]
    fn joint_count(&self) -> usize {
        2 * (self.links() - 1)
    }

    /// Total mass m_Σ [kg].
    #[getter]
    fn total_mass(&self) -> f64 {
        with_robot!(&self.robot, model => model.total_mass())
    }

    /// Gravity g [m/s²].
    #[getter]
    fn gravity(&self) -> f64 {
        with_robot!(&self.robot, model => model.gravity())
    }

    /// Thrust limits [λ_min, λ_max] per rotor [N], shape (N, 2).
    #[getter]
    fn thrust_limits(&self, py: Python<'_>) -> Py<PyArray2<f64>> {
        with_robot!(&self.robot, model => {
            let l = model.thrust_limits();
            crate::arrays::array2_rows(py, &l, 2)
        })
    }

    /// The gravity-compensating wrench m_Σ g Rᵀ e_z in the CoG frame for the attitude
    /// `{W}R_{CoG}` (identity when None), shape (6,).
    #[pyo3(signature = (attitude=None))]
    fn gravity_wrench(
        &self,
        py: Python<'_>,
        attitude: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Py<PyArray1<f64>>> {
        let r = mat3_or(attitude, "attitude", Matrix3::identity())?;
        Ok(with_robot!(&self.robot, model => array1(py, model.gravity_wrench(&r).as_slice())))
    }

    /// Forward kinematics at joint angles `q` (2(N−1),), gimbal roll `phi` (N,) and pitch
    /// `theta` (N,) [rad]: CoG, I_Σ (eq. 127), rotor positions, u_i, v_i and Q (eq. 1–4).
    /// Joint limits are not checked here.
    #[pyo3(signature = (q, phi=None, theta=None))]
    fn kinematics(
        &self,
        py: Python<'_>,
        q: &Bound<'_, PyAny>,
        phi: Option<&Bound<'_, PyAny>>,
        theta: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Kinematics> {
        with_robot!(&self.robot, model => kinematics_n(py, model, q, phi, theta))
    }

    /// Allocates the desired `wrench` [fx, fy, fz, τx, τy, τz] (CoG frame, N and N m) at joint
    /// angles `q` to thrusts λ and gimbal angles φ, θ.
    ///
    /// `method`: `"two-stage"` (eq. 45–69, stage 1 to the constrained minimum of eq. 45),
    /// `"paper"` (the literal iterations eq. 60–63) or `"conventional"` (eq. 31–32).
    /// `truncated` is the stage-1 wrench w_tr (eq. 44), default `wrench`. Singularity
    /// avoidance (eq. 82–89) is on by default, Alg. 1 (eq. 75–76) off. `phi0`, `theta0`: the
    /// starting gimbal angles (default 0).
    #[pyo3(signature = (q, wrench, method="two-stage", truncated=None, singularity_avoidance=true, large_thrust_avoidance=false, phi0=None, theta0=None))]
    #[allow(clippy::too_many_arguments)] // reason: Python keyword arguments
    fn allocate(
        &self,
        py: Python<'_>,
        q: &Bound<'_, PyAny>,
        wrench: &Bound<'_, PyAny>,
        method: &str,
        truncated: Option<&Bound<'_, PyAny>>,
        singularity_avoidance: bool,
        large_thrust_avoidance: bool,
        phi0: Option<&Bound<'_, PyAny>>,
        theta0: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Allocation> {
        with_robot!(&self.robot, model => allocate_n(
            py, model, q, wrench, method, truncated, singularity_avoidance,
            large_thrust_avoidance, phi0, theta0,
        ))
    }

    /// The hover allocation (gravity wrench at `attitude`, identity when None).
    #[pyo3(signature = (q, attitude=None, method="two-stage"))]
    fn hover(
        &self,
        py: Python<'_>,
        q: &Bound<'_, PyAny>,
        attitude: Option<&Bound<'_, PyAny>>,
        method: &str,
    ) -> PyResult<Allocation> {
        let w = self.gravity_wrench(py, attitude)?;
        let w = w.bind(py).as_any().clone();
        self.allocate(py, q, &w, method, None, true, false, None, None)
    }

    /// Guaranteed minimum force f_min and torque τ_min (eq. 5–10) at the hover allocation, and
    /// f'_min, τ'_min with the roll angles fixed at `phi` (eq. 77–81; default the hover φ).
    /// `attitude` {W}R_{CoG} sets gravity and "up" (identity when None).
    #[pyo3(signature = (q, phi=None, attitude=None))]
    fn feasibility(
        &self,
        py: Python<'_>,
        q: &Bound<'_, PyAny>,
        phi: Option<&Bound<'_, PyAny>>,
        attitude: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Feasibility> {
        with_robot!(&self.robot, model => feasibility_n(py, model, q, phi, attitude))
    }

    /// Maximum contact force of a two-ended grasp of an object of `width` [m] between the
    /// end links (eq. 98–102), with the vectored thrust as internal wrench (|f_in,xy| ≤
    /// `thrust_max` [N], eq. 101) and joint torques in [`torque_min`, `torque_max`] [N m]
    /// (eq. 102), and with the joint torques alone. `q` defaults to the quad's grasp pose.
    #[pyo3(signature = (q=None, width=0.1, *, thrust_max=10.0, torque_max=7.0, torque_min=0.0))]
    fn max_contact_force(
        &self,
        py: Python<'_>,
        q: Option<&Bound<'_, PyAny>>,
        width: f64,
        thrust_max: f64,
        torque_max: f64,
        torque_min: f64,
    ) -> PyResult<ContactForce> {
        let limits = ContactLimits {
            thrust_lateral_max: scalar(thrust_max, "thrust_max")?,
            torque_min: scalar(torque_min, "torque_min")?,
            torque_max: scalar(torque_max, "torque_max")?,
        };
        limits
            .validate()
            .map_err(|e| PyValueError::new_err(format!("max_contact_force: {e}")))?;
        with_robot!(&self.robot, model => max_contact_n(py, model, q, width, &limits))
    }

    fn __repr__(&self) -> String {
        format!(
            "Robot(links={}, total_mass={:.4} kg)",
            self.links(),
            self.total_mass()
        )
    }
}

fn kinematics_n<const N: usize>(
    py: Python<'_>,
    model: &RobotModel<N>,
    q: &Bound<'_, PyAny>,
    phi: Option<&Bound<'_, PyAny>>,
    theta: Option<&Bound<'_, PyAny>>,
) -> PyResult<Kinematics> {
    let q = joints_of(model, q, false)?;
    let phi = fixed_or::<N>(phi, "phi", [0.0; N])?;
    let theta = fixed_or::<N>(theta, "theta", [0.0; N])?;
    let kin = model
        .kinematics(&q, &phi, &theta)
        .map_err(|e| core_error("kinematics", e))?;
    Ok(kinematics_object(py, &kin))
}

/// The quad's grasp pose of the paper (Sec. 5.4.1), the default of `max_contact_force`.
const PAPER_GRASP_JOINTS: [f64; 6] = [0.0, 1.53, 0.0, core::f64::consts::FRAC_PI_2, 0.0, 1.36];

fn max_contact_n<const N: usize>(
    py: Python<'_>,
    model: &RobotModel<N>,
    q: Option<&Bound<'_, PyAny>>,
    width: f64,
    limits: &ContactLimits,
) -> PyResult<ContactForce> {
    let q = match q {
        Some(o) if !o.is_none() => joints_of(model, o, true)?,
        _ if N == 4 => {
            JointAngles::<N>::from_slice(&PAPER_GRASP_JOINTS).map_err(|e| core_error("q", e))?
        }
        _ => {
            return Err(PyValueError::new_err(format!(
                "q: required for a robot with {N} links (the default is the quad's grasp)"
            )))
        }
    };
    if !(width.is_finite() && width > 0.0) {
        return Err(PyValueError::new_err(format!(
            "width: must be a positive number [m], got {width}"
        )));
    }
    let r = py
        .detach(|| max_contact_force(model, &q, width, limits))
        .map_err(|e| {
            if e.bad_input() {
                PyValueError::new_err(format!("max_contact_force: {e}"))
            } else {
                PyRuntimeError::new_err(format!("max_contact_force: {e}"))
            }
        })?;
    Ok(ContactForce {
        f_c: r.f_c,
        f_c_joint_only: r.f_c_joint_only,
        tau_q: array1(py, &r.tau_q),
        tau_q_joint_only: array1(py, &r.tau_q_joint_only),
        f_in: vec3_rows(py, &r.f_in),
        rotor_positions: vec3_rows(py, &r.statics.rotor_positions),
        contact_joint_torque: array1(py, r.statics.contact_torque.as_slice()),
        contact_points: vec3_rows(py, &r.statics.contacts.points),
        contact_normal: array1(py, r.statics.contacts.normal.as_slice()),
        width: r.statics.contacts.width,
        status: r.report.status.clone(),
        gap: r.report.gap,
    })
}

fn links_of<const N: usize>(_model: &RobotModel<N>) -> usize {
    N
}

/// Pose gains from keyword arguments (Table 2 defaults), `limits` = "dragon" or "none".
#[allow(clippy::too_many_arguments)] // reason: Python keyword arguments
fn gains_of(
    kf_p: Option<&Bound<'_, PyAny>>,
    kf_i: Option<&Bound<'_, PyAny>>,
    kf_d: Option<&Bound<'_, PyAny>>,
    ktau_p: Option<&Bound<'_, PyAny>>,
    ktau_i: Option<&Bound<'_, PyAny>>,
    ktau_d: Option<&Bound<'_, PyAny>>,
    limits: &str,
) -> PyResult<PoseGains> {
    let d = PoseGains::default();
    let v =
        |o: Option<&Bound<'_, PyAny>>, name: &str, dv: Vector3<f64>| -> PyResult<Vector3<f64>> {
            Ok(Vector3::from(fixed_or::<3>(o, name, dv.into())?))
        };
    let (position_limits, attitude_limits) = match choice(limits, "limits", &["dragon", "none"])? {
        "none" => (PidLimits::default(), PidLimits::default()),
        _ => (d.position_limits, d.attitude_limits),
    };
    let gains = PoseGains {
        kf_p: v(kf_p, "kf_p", d.kf_p)?,
        kf_i: v(kf_i, "kf_i", d.kf_i)?,
        kf_d: v(kf_d, "kf_d", d.kf_d)?,
        ktau_p: v(ktau_p, "ktau_p", d.ktau_p)?,
        ktau_i: v(ktau_i, "ktau_i", d.ktau_i)?,
        ktau_d: v(ktau_d, "ktau_d", d.ktau_d)?,
        position_limits,
        attitude_limits,
    };
    gains.validate().map_err(|e| core_error("gains", e))?;
    Ok(gains)
}

fn wrenches_object(py: Python<'_>, d: &DesiredWrench) -> Wrenches {
    Wrenches {
        full: array1(py, d.full.as_slice()),
        truncated: array1(py, d.truncated.as_slice()),
        position_error: array1(py, d.position_error.as_slice()),
        attitude_error: array1(py, d.attitude_error.as_slice()),
        saturated: d.saturated,
    }
}

/// Setpoint from keyword arguments (world position/velocity, desired attitude and rate).
#[allow(clippy::too_many_arguments)] // reason: Python keyword arguments
fn setpoint_of(
    position_des: Option<&Bound<'_, PyAny>>,
    velocity_des: Option<&Bound<'_, PyAny>>,
    attitude_des: Option<&Bound<'_, PyAny>>,
    angular_velocity_des: Option<&Bound<'_, PyAny>>,
    external_force_world: Option<&Bound<'_, PyAny>>,
    external_torque_cog: Option<&Bound<'_, PyAny>>,
) -> PyResult<PoseSetpoint> {
    Ok(PoseSetpoint {
        position: vec3_or_zero(position_des, "position_des")?,
        velocity: vec3_or_zero(velocity_des, "velocity_des")?,
        attitude: mat3_or(attitude_des, "attitude_des", Matrix3::identity())?,
        angular_velocity: vec3_or_zero(angular_velocity_des, "angular_velocity_des")?,
        external_force_world: vec3_or_zero(external_force_world, "external_force_world")?,
        external_torque_cog: vec3_or_zero(external_torque_cog, "external_torque_cog")?,
    })
}

/// The pose controller of the CoG (core `PoseController`): conventional PID/SO(3) control
/// (eq. 23–30) or splitted control (eq. 40–44), with its integrators.
#[pyclass(module = "aerolink.dragon")]
pub struct PoseController {
    inner: CorePoseController,
}

#[pymethods]
impl PoseController {
    /// `mode`: `"splitted"` (eq. 40–44, default) or `"conventional"` (eq. 23–30). Gains are
    /// the diagonals of K_f,p, K_f,i, K_f,d, K_τ,p, K_τ,i, K_τ,d (default Table 2); `limits`:
    /// `"dragon"` (the source controller's PID limits) or `"none"`.
    #[new]
    #[pyo3(signature = (mode="splitted", *, kf_p=None, kf_i=None, kf_d=None, ktau_p=None, ktau_i=None, ktau_d=None, limits="dragon"))]
    #[allow(clippy::too_many_arguments)] // reason: Python keyword arguments
    fn new(
        mode: &str,
        kf_p: Option<&Bound<'_, PyAny>>,
        kf_i: Option<&Bound<'_, PyAny>>,
        kf_d: Option<&Bound<'_, PyAny>>,
        ktau_p: Option<&Bound<'_, PyAny>>,
        ktau_i: Option<&Bound<'_, PyAny>>,
        ktau_d: Option<&Bound<'_, PyAny>>,
        limits: &str,
    ) -> PyResult<Self> {
        let mode = match choice(mode, "mode", &["splitted", "conventional"])? {
            "conventional" => ControlMode::Conventional,
            _ => ControlMode::Splitted,
        };
        let gains = gains_of(kf_p, kf_i, kf_d, ktau_p, ktau_i, ktau_d, limits)?;
        Ok(Self {
            inner: CorePoseController::new(gains, mode).map_err(|e| core_error("gains", e))?,
        })
    }

    /// One step of eq. 23–30 / 40–44. `mass` m_Σ [kg], `inertia` I_Σ (3, 3) [kg m²],
    /// `gravity` g [m/s²]; the measured CoG state: `position`, `velocity` (world, m, m/s),
    /// `attitude` {W}R_{CoG} (3, 3), `angular_velocity` (CoG frame, rad/s); the setpoint
    /// (`*_des`, default origin, level, at rest) and external wrench feed-forward (eq. 25, 29);
    /// `dt` [s] > 0. Returns the full and truncated wrenches.
    #[pyo3(signature = (mass, inertia, position, velocity, attitude, angular_velocity, dt, *, gravity=9.80665, position_des=None, velocity_des=None, attitude_des=None, angular_velocity_des=None, external_force_world=None, external_torque_cog=None))]
    #[allow(clippy::too_many_arguments)] // reason: Python keyword arguments
    fn update(
        &mut self,
        py: Python<'_>,
        mass: f64,
        inertia: &Bound<'_, PyAny>,
        position: &Bound<'_, PyAny>,
        velocity: &Bound<'_, PyAny>,
        attitude: &Bound<'_, PyAny>,
        angular_velocity: &Bound<'_, PyAny>,
        dt: f64,
        gravity: f64,
        position_des: Option<&Bound<'_, PyAny>>,
        velocity_des: Option<&Bound<'_, PyAny>>,
        attitude_des: Option<&Bound<'_, PyAny>>,
        angular_velocity_des: Option<&Bound<'_, PyAny>>,
        external_force_world: Option<&Bound<'_, PyAny>>,
        external_torque_cog: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Wrenches> {
        let inertia = Matrix3::from_row_slice(&crate::arrays::matrix(inertia, "inertia", 3, 3)?);
        let state = RigidState {
            position: Vector3::from(fixed::<3>(position, "position")?),
            velocity: Vector3::from(fixed::<3>(velocity, "velocity")?),
            attitude: Matrix3::from_row_slice(&crate::arrays::matrix(attitude, "attitude", 3, 3)?),
            angular_velocity: Vector3::from(fixed::<3>(angular_velocity, "angular_velocity")?),
        };
        let setpoint = setpoint_of(
            position_des,
            velocity_des,
            attitude_des,
            angular_velocity_des,
            external_force_world,
            external_torque_cog,
        )?;
        let d = self
            .inner
            .update(
                scalar(mass, "mass")?,
                &inertia,
                scalar(gravity, "gravity")?,
                &state,
                &setpoint,
                scalar(dt, "dt")?,
            )
            .map_err(|e| core_error("PoseController.update", e))?;
        Ok(wrenches_object(py, &d))
    }

    /// Clears the integrators.
    fn reset(&mut self) {
        self.inner.reset();
    }

    /// ∫ e_r dt (world frame) [m s], shape (3,).
    #[getter]
    fn position_integral(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        array1(py, self.inner.position_integral().as_slice())
    }

    /// ∫ (−e_R) dt (paper's sign, CoG frame) [s], shape (3,).
    #[getter]
    fn attitude_integral(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        array1(py, self.inner.attitude_integral().as_slice())
    }
}

/// A flight controller of any supported link count.
#[allow(clippy::large_enum_variant)] // reason: each variant holds its controller inline, as the core does
#[derive(Debug, Clone)]
enum AnyFlight {
    L2(CoreFlightController<2>),
    L3(CoreFlightController<3>),
    L4(CoreFlightController<4>),
    L5(CoreFlightController<5>),
    L6(CoreFlightController<6>),
    L7(CoreFlightController<7>),
    L8(CoreFlightController<8>),
}

macro_rules! with_flight {
    ($f:expr, $c:ident => $body:expr) => {
        match $f {
            AnyFlight::L2($c) => $body,
            AnyFlight::L3($c) => $body,
            AnyFlight::L4($c) => $body,
            AnyFlight::L5($c) => $body,
            AnyFlight::L6($c) => $body,
            AnyFlight::L7($c) => $body,
            AnyFlight::L8($c) => $body,
        }
    };
}

/// The full control step of the robot (core `FlightController`): kinematics → pose control →
/// allocation, with the integrators, warm start and hysteresis kept between calls.
#[pyclass(module = "aerolink.dragon")]
pub struct FlightController {
    inner: AnyFlight,
}

fn control_method(name: &str) -> PyResult<ControlMethod> {
    Ok(
        match choice(name, "method", &["proposed", "conventional", "paper"])? {
            "conventional" => ControlMethod::Conventional,
            "paper" => ControlMethod::PaperLiteral,
            _ => ControlMethod::Proposed,
        },
    )
}

#[allow(clippy::too_many_arguments)] // reason: Python keyword arguments
fn step_n<const N: usize>(
    py: Python<'_>,
    controller: &mut CoreFlightController<N>,
    root_position: &Bound<'_, PyAny>,
    root_velocity: &Bound<'_, PyAny>,
    root_attitude: &Bound<'_, PyAny>,
    root_angular_velocity: &Bound<'_, PyAny>,
    q: &Bound<'_, PyAny>,
    phi: &Bound<'_, PyAny>,
    theta: &Bound<'_, PyAny>,
    dt: f64,
    setpoint: &PoseSetpoint,
) -> PyResult<Step> {
    let qv = vector(q, "q", 2 * (N - 1))?;
    let estimate = RobotEstimate {
        root_position: Vector3::from(fixed::<3>(root_position, "root_position")?),
        root_velocity: Vector3::from(fixed::<3>(root_velocity, "root_velocity")?),
        root_attitude: Matrix3::from_row_slice(&crate::arrays::matrix(
            root_attitude,
            "root_attitude",
            3,
            3,
        )?),
        root_angular_velocity: Vector3::from(fixed::<3>(
            root_angular_velocity,
            "root_angular_velocity",
        )?),
        q: JointAngles::<N>::from_slice(&qv).map_err(|e| core_error("q", e))?,
        phi: fixed::<N>(phi, "phi")?,
        theta: fixed::<N>(theta, "theta")?,
    };
    let out: StepOutput<N> = controller
        .step(
            &estimate,
            setpoint,
            &[Vector3::zeros(); N],
            scalar(dt, "dt")?,
        )
        .map_err(|e| core_error("FlightController.step", e))?;
    Ok(Step {
        lambda_: array1(py, &out.command.lambda),
        phi: array1(py, &out.command.phi),
        theta: array1(py, &out.command.theta),
        wrenches: Py::new(py, wrenches_object(py, &out.desired))?,
        residual: out.report.residual,
        status: out.report.status.as_str().to_string(),
        cog_position: array1(py, out.state.position.as_slice()),
    })
}

#[pymethods]
impl FlightController {
    /// A controller for `robot`: `method` = `"proposed"` (splitted control + two-stage
    /// allocation, Sec. 3.2–3.3), `"conventional"` (Sec. 3.1) or `"paper"` (literal
    /// iterations). Table 2 gains, default allocator settings.
    #[new]
    #[pyo3(signature = (robot, method="proposed"))]
    fn new(robot: &Robot, method: &str) -> PyResult<Self> {
        let method = control_method(method)?;
        let err = |e| core_error("FlightController", e);
        let inner = match &robot.robot {
            AnyRobot::L2(m) => {
                AnyFlight::L2(CoreFlightController::with_defaults(*m, method).map_err(err)?)
            }
            AnyRobot::L3(m) => {
                AnyFlight::L3(CoreFlightController::with_defaults(*m, method).map_err(err)?)
            }
            AnyRobot::L4(m) => {
                AnyFlight::L4(CoreFlightController::with_defaults(*m, method).map_err(err)?)
            }
            AnyRobot::L5(m) => {
                AnyFlight::L5(CoreFlightController::with_defaults(*m, method).map_err(err)?)
            }
            AnyRobot::L6(m) => {
                AnyFlight::L6(CoreFlightController::with_defaults(*m, method).map_err(err)?)
            }
            AnyRobot::L7(m) => {
                AnyFlight::L7(CoreFlightController::with_defaults(*m, method).map_err(err)?)
            }
            AnyRobot::L8(m) => {
                AnyFlight::L8(CoreFlightController::with_defaults(*m, method).map_err(err)?)
            }
        };
        Ok(Self { inner })
    }

    /// One control step from the measured root link state (`root_position` [m],
    /// `root_velocity` [m/s] in the world frame, `root_attitude` {W}R_{L_1} (3, 3),
    /// `root_angular_velocity` gyro [rad/s] in {L_1}), encoders `q`, `phi`, `theta` [rad] and
    /// the CoG setpoint; `dt` [s]. Returns λ, φ, θ and the wrenches.
    #[pyo3(signature = (root_position, root_velocity, root_attitude, root_angular_velocity, q, phi, theta, dt, *, position_des=None, velocity_des=None, attitude_des=None, angular_velocity_des=None))]
    #[allow(clippy::too_many_arguments)] // reason: Python keyword arguments
    fn step(
        &mut self,
        py: Python<'_>,
        root_position: &Bound<'_, PyAny>,
        root_velocity: &Bound<'_, PyAny>,
        root_attitude: &Bound<'_, PyAny>,
        root_angular_velocity: &Bound<'_, PyAny>,
        q: &Bound<'_, PyAny>,
        phi: &Bound<'_, PyAny>,
        theta: &Bound<'_, PyAny>,
        dt: f64,
        position_des: Option<&Bound<'_, PyAny>>,
        velocity_des: Option<&Bound<'_, PyAny>>,
        attitude_des: Option<&Bound<'_, PyAny>>,
        angular_velocity_des: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Step> {
        let setpoint = setpoint_of(
            position_des,
            velocity_des,
            attitude_des,
            angular_velocity_des,
            None,
            None,
        )?;
        with_flight!(&mut self.inner, c => step_n(
            py, c, root_position, root_velocity, root_attitude, root_angular_velocity,
            q, phi, theta, dt, &setpoint,
        ))
    }

    /// Clears integrators, warm start and hysteresis.
    fn reset(&mut self) {
        with_flight!(&mut self.inner, c => c.reset())
    }
}

/// `{W}R_{CoG}` of Fig. 6(c): Rx(π/2) Rz(π/4), shape (3, 3).
#[pyfunction]
fn fig6c_attitude(py: Python<'_>) -> Py<PyArray2<f64>> {
    mat3_array(py, &aerolink_core::multilink::quad::fig6c_attitude())
}

/// The rotation Rz(yaw) Ry(pitch) Rx(roll) (Z-Y-X Euler angles [rad]), shape (3, 3).
#[pyfunction]
fn rpy_rotation(py: Python<'_>, roll: f64, pitch: f64, yaw: f64) -> PyResult<Py<PyArray2<f64>>> {
    let r = aerolink_core::math::rpy_rotation(
        scalar(roll, "roll")?,
        scalar(pitch, "pitch")?,
        scalar(yaw, "yaw")?,
    );
    Ok(mat3_array(py, &r))
}

/// The quad's normal form q = [0, π/2, 0, π/2, 0, π/2] [rad].
#[pyfunction]
fn normal_form(py: Python<'_>) -> Py<PyArray1<f64>> {
    let h = core::f64::consts::FRAC_PI_2;
    array1(py, &[0.0, h, 0.0, h, 0.0, h])
}

/// Adds the dragon classes and functions to the native module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Robot>()?;
    m.add_class::<Kinematics>()?;
    m.add_class::<Allocation>()?;
    m.add_class::<Feasibility>()?;
    m.add_class::<Wrenches>()?;
    m.add_class::<ContactForce>()?;
    m.add_class::<Step>()?;
    m.add_class::<PoseController>()?;
    m.add_class::<FlightController>()?;
    m.add_function(wrap_pyfunction!(fig6c_attitude, m)?)?;
    m.add_function(wrap_pyfunction!(rpy_rotation, m)?)?;
    m.add_function(wrap_pyfunction!(normal_form, m)?)?;
    Ok(())
}
