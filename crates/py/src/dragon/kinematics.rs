//! Forward kinematics of one pose (Sec. 2.1, App. B, eq. 1–4, 127): the `Kinematics` class
//! and the joint-angle conversions shared by the robot's methods.

use aerolink_core::multilink::wrench::wrench_matrix;
use aerolink_core::multilink::{JointAngles, Kinematics as CoreKinematics, RobotModel};
use numpy::{PyArray1, PyArray2, PyArray3};
use pyo3::prelude::*;

use super::core_error;
use crate::arrays::{array1, array2_data, fixed_or, mat3_array, vec3_rows, vector};

/// Forward kinematics of one pose (q, φ, θ), all in the CoG frame `{CoG}` (origin at the
/// composite CoG, axes of the base link): Sec. 2.1, App. B, eq. 1–4, 127.
#[pyclass(module = "aerolink.dragon", frozen, get_all)]
pub struct Kinematics {
    /// Total mass m_Σ \[kg\].
    pub total_mass: f64,
    /// Composite CoG in the root link frame {L_1} \[m\], shape (3,).
    pub cog: Py<PyArray1<f64>>,
    /// {L_1}R_{CoG}, shape (3, 3).
    pub cog_rotation: Py<PyArray2<f64>>,
    /// Composite inertia I_Σ about the CoG in CoG axes [kg m²] (eq. 127), shape (3, 3).
    pub inertia: Py<PyArray2<f64>>,
    /// Thrust points p_Fi relative to the CoG \[m\], shape (N, 3).
    pub rotor_positions: Py<PyArray2<f64>>,
    /// Unit thrust directions u_i (eq. 1), shape (N, 3).
    pub thrust_directions: Py<PyArray2<f64>>,
    /// Torques per unit thrust v_i = p_Fi × u_i (eq. 2) \[m\], shape (N, 3).
    pub thrust_torques: Py<PyArray2<f64>>,
    /// Link rotations {CoG}R_{L_i}, shape (N, 3, 3).
    pub link_rotations: Py<PyArray3<f64>>,
    /// Wrench matrix Q(θ, φ) of eq. 4 (column i = [u_i; v_i]), shape (6, N): w = Q λ (eq. 3).
    pub wrench_matrix: Py<PyArray2<f64>>,
    /// Joint angles used \[rad\], shape (2(N−1),).
    pub q: Py<PyArray1<f64>>,
    /// Gimbal roll angles φ used \[rad\], shape (N,).
    pub phi: Py<PyArray1<f64>>,
    /// Gimbal pitch angles θ used \[rad\], shape (N,).
    pub theta: Py<PyArray1<f64>>,
}

pub(super) fn joints_of<const N: usize>(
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

pub(super) fn kinematics_n<const N: usize>(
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
