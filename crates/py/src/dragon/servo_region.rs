//! `Robot.servo_region`: the gimbal-servo region of a pose by the linear analysis of DRAGON
//! Sec. 3.1.3 and App. C–D for a roll inertia I_φ (`aerolink_analysis::servo_region`), the
//! boundaries the oscillation study draws beside its simulations.

use aerolink_analysis::servo_region::{Form, Method, PoseRegion};
use aerolink_core::control::pose::PoseGains;
use aerolink_core::multilink::RobotModel;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::core_error;
use super::kinematics::joints_of;
use crate::arrays::mat3_or;

/// Largest roll inertia of `Robot.servo_region` \[kg m²\] (as `aerolink dragon oscillation
/// --roll-inertia`).
const MAX_ROLL_INERTIA: f64 = 1e3;
/// Largest servo natural frequency \[rad/s\] (√ of the simulator's `MAX_SERVO_KP`).
const MAX_OMEGA_N: f64 = 1e3;

fn checked(values: &[f64], name: &str, max: f64) -> PyResult<()> {
    match values
        .iter()
        .find(|v| !(v.is_finite() && **v > 0.0 && **v <= max))
    {
        Some(v) => Err(PyValueError::new_err(format!(
            "{name}: every value must be a number in (0, {max}], got {v}"
        ))),
        None => Ok(()),
    }
}

/// The body of `Robot.servo_region` for an N-link model.
#[allow(clippy::too_many_arguments)] // reason: Python keyword arguments
pub(super) fn servo_region_n<const N: usize>(
    py: Python<'_>,
    model: &RobotModel<N>,
    q: &Bound<'_, PyAny>,
    omega_n: Vec<f64>,
    roll_inertia: f64,
    attitude: Option<&Bound<'_, PyAny>>,
    zeta: Option<Vec<f64>>,
) -> PyResult<Py<PyDict>> {
    let q = joints_of(model, q, true)?;
    let attitude = mat3_or(attitude, "attitude", nalgebra::Matrix3::identity())?;
    if !(roll_inertia.is_finite() && (0.0..=MAX_ROLL_INERTIA).contains(&roll_inertia)) {
        return Err(PyValueError::new_err(format!(
            "roll_inertia: must be a number in [0, {MAX_ROLL_INERTIA}] kg m², got {roll_inertia}"
        )));
    }
    checked(&omega_n, "omega_n", MAX_OMEGA_N)?;
    if let Some(z) = &zeta {
        checked(z, "zeta", 1e3)?;
    }
    let region = PoseRegion::new(model, &q, &attitude, PoseGains::default(), roll_inertia)
        .map_err(|e| core_error("servo_region", e))?;
    const LOOPS: [(&str, Option<(Method, Form)>); 5] = [
        ("eq38", None),
        ("d_conv", Some((Method::Conventional, Form::Continuous))),
        (
            "d_conv_sampled",
            Some((Method::Conventional, Form::Sampled(1))),
        ),
        ("eq163", Some((Method::Proposed, Form::Continuous))),
        ("eq163_sampled", Some((Method::Proposed, Form::Sampled(1)))),
    ];
    // Seconds for a long omega_n list in a debug build: without the GIL, one thread per loop.
    let (boundaries, critical) = py.detach(|| {
        let boundaries: Vec<Vec<f64>> = std::thread::scope(|scope| {
            let handles: Vec<_> = LOOPS
                .iter()
                .map(|(_, which)| {
                    let (region, omega_n) = (&region, &omega_n);
                    scope.spawn(move || -> Vec<f64> {
                        omega_n
                            .iter()
                            .map(|&w| match which {
                                None => region.actuator_boundary(w),
                                Some((method, form)) => region.boundary(*method, w, *form),
                            })
                            .collect()
                    })
                })
                .collect();
            // A panicking thread (none is expected) yields NaN boundaries rather than a panic.
            handles
                .into_iter()
                .map(|h| h.join().unwrap_or_else(|_| vec![f64::NAN; omega_n.len()]))
                .collect()
        });
        let critical: Option<Vec<Vec<f64>>> = zeta.as_ref().map(|z| {
            omega_n
                .iter()
                .map(|&w| {
                    z.iter()
                        .map(|&z| region.critical_roll_inertia(w, z))
                        .collect()
                })
                .collect()
        });
        (boundaries, critical)
    });
    let d = PyDict::new(py);
    d.set_item("roll_inertia", roll_inertia)?;
    d.set_item("omega_n", omega_n)?;
    d.set_item("couplings", region.couplings.clone())?;
    for ((key, _), values) in LOOPS.iter().zip(boundaries) {
        d.set_item(*key, values)?;
    }
    if let (Some(z), Some(c)) = (zeta, critical) {
        d.set_item("zeta", z)?;
        d.set_item("critical_roll_inertia", c)?;
    }
    Ok(d.unbind())
}
