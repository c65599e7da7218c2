//! Field checks shared by the messages' `validate()`: norms, counts, unit quaternions, and the conversions between quaternions and rotation matrices.

use super::*;

pub(super) fn norm(v: &[f64]) -> f64 {
    crate::math::sqrt(v.iter().map(|x| x * x).sum::<f64>())
}

pub(super) fn check_norm(what: &'static str, v: &[f64], limit: f64) -> Result<(), Error> {
    let n = norm(v);
    if n > limit {
        return Err(Error::OutOfLimits {
            what,
            index: 0,
            value: n,
            lower: 0.0,
            upper: limit,
        });
    }
    Ok(())
}

pub(super) fn check_count(
    what: &'static str,
    count: u32,
    lower: u32,
    upper: usize,
) -> Result<usize, Error> {
    let n = count as usize;
    if count < lower || n > upper {
        return Err(Error::OutOfLimits {
            what,
            index: 0,
            value: f64::from(count),
            lower: f64::from(lower),
            upper: upper as f64,
        });
    }
    Ok(n)
}

/// Checks a quaternion `[w, x, y, z]`: finite, norm within [`QUATERNION_NORM_TOLERANCE`] of 1.
pub(super) fn check_quaternion(what: &'static str, q: &[f64; 4]) -> Result<(), Error> {
    crate::error::check_finite(what, q)?;
    let n = norm(q);
    if (n - 1.0).abs() > QUATERNION_NORM_TOLERANCE {
        return Err(Error::OutOfLimits {
            what,
            index: 0,
            value: n,
            lower: 1.0 - QUATERNION_NORM_TOLERANCE,
            upper: 1.0 + QUATERNION_NORM_TOLERANCE,
        });
    }
    Ok(())
}

/// A unit quaternion `[w, x, y, z]` as a rotation matrix (normalised; caller has validated).
pub(super) fn quaternion_to_matrix(q: &[f64; 4]) -> Matrix3<f64> {
    let [w, x, y, z] = *q;
    UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z))
        .to_rotation_matrix()
        .into_inner()
}

/// A rotation matrix as a unit quaternion `[w, x, y, z]`.
pub(super) fn matrix_to_quaternion(r: &Matrix3<f64>) -> [f64; 4] {
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*r));
    [q.w, q.i, q.j, q.k]
}
