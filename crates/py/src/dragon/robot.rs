//! The `Robot` class: a DRAGON-type model of 2..=8 links, its description files and exports,
//! and the entry points of kinematics, allocation, feasibility and contact force.

use aerolink_analysis::contact::ContactLimits;
use aerolink_analysis::model_file::{dragon_quad, load_robot, parse_robot, AnyRobot};
use aerolink_analysis::with_robot;
use aerolink_core::multilink::RobotModel;
use nalgebra::Matrix3;
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

use super::allocation::{allocate_n, feasibility_n, Allocation, Feasibility};
use super::contact::{max_contact_n, ContactForce};
use super::kinematics::{kinematics_n, Kinematics};
use super::servo_region::servo_region_n;
use crate::arrays::{array1, mat3_or, scalar};

/// A DRAGON-type robot model of 2..=8 links (`RobotModel<N>` of the core).
#[pyclass(module = "aerolink.dragon", frozen)]
#[derive(Debug, Clone)]
pub struct Robot {
    pub(super) robot: AnyRobot,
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

    /// Total mass m_Σ \[kg\].
    #[getter]
    fn total_mass(&self) -> f64 {
        with_robot!(&self.robot, model => model.total_mass())
    }

    /// Gravity g [m/s²].
    #[getter]
    fn gravity(&self) -> f64 {
        with_robot!(&self.robot, model => model.gravity())
    }

    /// Thrust limits [λ_min, λ_max] per rotor \[N\], shape (N, 2).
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
    /// `theta` (N,) \[rad\]: CoG, I_Σ (eq. 127), rotor positions, u_i, v_i and Q (eq. 1–4).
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

    /// Maximum contact force of a two-ended grasp of an object of `width` \[m\] between the
    /// end links (eq. 98–102), with the vectored thrust as internal wrench (|f_in,xy| ≤
    /// `thrust_max` \[N\], eq. 101) and joint torques in [`torque_min`, `torque_max`] [N m]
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

    /// The gimbal-servo region of the pose (`q` (2(N−1),), `attitude` {W}R_{CoG}, identity
    /// when None) by the linear analysis of DRAGON Sec. 3.1.3 / App. C–D with Table 2's gains
    /// and the roll inertia `roll_inertia` I_φ \[kg m²\] (`aerolink_analysis::servo_region`):
    /// per servo natural frequency of `omega_n` \[rad/s\] (k_φ,p = ω_n², k_φ,d = 2ζω_n), the
    /// largest unstable damping ratio ζ on the 0.005 grid up to 1.5 (0: stable on the whole
    /// grid) of `eq38` (the conventional actuator loop alone, eq. 38–39: the verdict of
    /// `aerolink dragon oscillation --map`), `d_conv` / `d_conv_sampled` (the conventional
    /// attitude loop with the servo, continuous / 40 Hz with one period of latency), `eq163` /
    /// `eq163_sampled` (the proposed method, eq. 163), and the `couplings` [(axis, c)] of
    /// eq. 157. With `zeta` (a list), also `critical_roll_inertia[i][j]`: the I_φ at which
    /// eq. 38 loses its damping for (`omega_n[i]`, `zeta[j]`) \[kg m²\].
    #[pyo3(signature = (q, omega_n, roll_inertia, attitude=None, zeta=None))]
    fn servo_region(
        &self,
        py: Python<'_>,
        q: &Bound<'_, PyAny>,
        omega_n: Vec<f64>,
        roll_inertia: f64,
        attitude: Option<&Bound<'_, PyAny>>,
        zeta: Option<Vec<f64>>,
    ) -> PyResult<Py<pyo3::types::PyDict>> {
        with_robot!(&self.robot, model => servo_region_n(
            py, model, q, omega_n, roll_inertia, attitude, zeta,
        ))
    }

    fn __repr__(&self) -> String {
        format!(
            "Robot(links={}, total_mass={:.4} kg)",
            self.links(),
            self.total_mass()
        )
    }
}

fn links_of<const N: usize>(_model: &RobotModel<N>) -> usize {
    N
}
