//! Checks of the URDF's numbers and of the chain's geometry: finite values, masses and
//! inertias, joint axes, limits and the origins the DRAGON model needs.

use nalgebra::{SymmetricEigen, Vector3};
use urdf_rs::{Joint, JointType, Robot};

use super::error::UrdfError;
use super::lump::MassProperties;

/// Tolerance of the geometric checks (axes, offsets).
pub(super) const GEOMETRY_TOL: f64 = 1e-9;

pub(super) fn type_name(t: &JointType) -> String {
    format!("{t:?}").to_lowercase()
}

pub(super) fn check_finite(element: &str, field: &'static str, v: &[f64]) -> Result<(), UrdfError> {
    match v.iter().find(|x| !x.is_finite()) {
        Some(&value) => Err(UrdfError::NonFinite {
            element: element.to_string(),
            field,
            value,
        }),
        None => Ok(()),
    }
}

pub(super) fn check_numbers(robot: &Robot) -> Result<(), UrdfError> {
    for l in &robot.links {
        let e = format!("link {}", l.name);
        let i = &l.inertial;
        check_finite(&e, "inertial mass", &[i.mass.value])?;
        check_finite(&e, "inertial origin xyz", &i.origin.xyz[..])?;
        check_finite(&e, "inertial origin rpy", &i.origin.rpy[..])?;
        let t = &i.inertia;
        for (field, v) in [
            ("inertia ixx", t.ixx),
            ("inertia ixy", t.ixy),
            ("inertia ixz", t.ixz),
            ("inertia iyy", t.iyy),
            ("inertia iyz", t.iyz),
            ("inertia izz", t.izz),
        ] {
            check_finite(&e, field, &[v])?;
        }
        if i.mass.value < 0.0 {
            return Err(UrdfError::NegativeMass {
                link: l.name.clone(),
                mass: i.mass.value,
            });
        }
        let m = MassProperties::from_urdf(i);
        let massless = i.mass.value == 0.0 && m.inertia.iter().all(|v| *v == 0.0);
        if !massless {
            for (field, v) in [("ixx", t.ixx), ("iyy", t.iyy), ("izz", t.izz)] {
                if v <= 0.0 {
                    return Err(UrdfError::NonPositiveInertia {
                        link: l.name.clone(),
                        field,
                        value: v,
                    });
                }
            }
            let min = SymmetricEigen::new(m.inertia).eigenvalues.min();
            if min.is_nan() || min <= 0.0 {
                return Err(UrdfError::NotPositiveDefinite {
                    link: l.name.clone(),
                    min_eigenvalue: min,
                });
            }
        }
    }
    for j in &robot.joints {
        let e = format!("joint {}", j.name);
        check_finite(&e, "origin xyz", &j.origin.xyz[..])?;
        check_finite(&e, "origin rpy", &j.origin.rpy[..])?;
        check_finite(&e, "axis xyz", &j.axis.xyz[..])?;
    }
    Ok(())
}

pub(super) fn unit_axis(j: &Joint) -> Result<Vector3<f64>, UrdfError> {
    let a = Vector3::new(j.axis.xyz[0], j.axis.xyz[1], j.axis.xyz[2]);
    let n = a.norm();
    if n == 0.0 {
        return Err(UrdfError::ZeroAxis {
            joint: j.name.clone(),
        });
    }
    Ok(a / n)
}

pub(super) fn limits(j: &Joint) -> Result<[f64; 2], UrdfError> {
    let e = format!("joint {}", j.name);
    check_finite(&e, "limit lower", &[j.limit.lower])?;
    check_finite(&e, "limit upper", &[j.limit.upper])?;
    if j.limit.lower > j.limit.upper {
        return Err(UrdfError::BadLimits {
            joint: j.name.clone(),
            lower: j.limit.lower,
            upper: j.limit.upper,
            hint: "",
        });
    }
    Ok([j.limit.lower, j.limit.upper])
}

pub(super) fn positive_limit(j: &Joint, field: &'static str, value: f64) -> Result<f64, UrdfError> {
    check_finite(&format!("joint {}", j.name), field, &[value])?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(UrdfError::NonPositiveLimit {
            joint: j.name.clone(),
            field,
            value,
        })
    }
}

pub(super) fn v3(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

pub(super) fn expect_axis(
    j: &Joint,
    got: &Vector3<f64>,
    want: Vector3<f64>,
    what: &str,
) -> Result<(), UrdfError> {
    if (got - want).norm() > GEOMETRY_TOL {
        return Err(UrdfError::UnsupportedGeometry {
            joint: j.name.clone(),
            what: format!(
                "axis is [{:.6}, {:.6}, {:.6}] in the model frame; the DRAGON model needs {what}",
                got.x, got.y, got.z
            ),
        });
    }
    Ok(())
}
