//! Small linear-algebra helpers shared by the core: skew maps, axis rotations, and a symmetric
//! solve that falls back from Cholesky to an eigenvalue pseudo-inverse when the matrix is
//! rank-deficient (STYLE: fallible maths copes with rank deficiency).

use nalgebra::{Cholesky, Matrix3, Matrix6, SymmetricEigen, Vector3, Vector6};

use crate::Error;

/// Skew-symmetric matrix `[v×]` with `[v×] w = v × w`.
pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Inverse of the skew map, `[A]^∨`, of the skew-symmetric part of `a`.
pub fn vee(a: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(
        0.5 * (a.m32 - a.m23),
        0.5 * (a.m13 - a.m31),
        0.5 * (a.m21 - a.m12),
    )
}

/// Rotation by `angle` about the unit `axis` (Rodrigues' formula).
pub fn axis_rotation(axis: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    let k = skew(axis);
    let (s, c) = libm_sincos(angle);
    Matrix3::identity() + k * s + k * k * (1.0 - c)
}

/// Derivative of [`axis_rotation`] with respect to `angle`: `[k×] R`.
pub fn axis_rotation_derivative(axis: &Vector3<f64>, rotation: &Matrix3<f64>) -> Matrix3<f64> {
    skew(axis) * rotation
}

/// Rotation about x.
pub fn rot_x(angle: f64) -> Matrix3<f64> {
    let (s, c) = libm_sincos(angle);
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}

/// Rotation about y.
pub fn rot_y(angle: f64) -> Matrix3<f64> {
    let (s, c) = libm_sincos(angle);
    Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}

/// Rotation about z.
pub fn rot_z(angle: f64) -> Matrix3<f64> {
    let (s, c) = libm_sincos(angle);
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// Rotation from roll, pitch, yaw (Z-Y-X convention: `R = Rz(yaw) Ry(pitch) Rx(roll)`).
pub fn rpy_rotation(roll: f64, pitch: f64, yaw: f64) -> Matrix3<f64> {
    rot_z(yaw) * rot_y(pitch) * rot_x(roll)
}

/// `angle` wrapped to (−π, π] \[rad\] (NaN stays NaN).
pub fn wrap_angle(angle: f64) -> f64 {
    let two_pi = 2.0 * core::f64::consts::PI;
    let mut x = angle % two_pi;
    if x > core::f64::consts::PI {
        x -= two_pi;
    } else if x <= -core::f64::consts::PI {
        x += two_pi;
    }
    x
}

/// `(sin, cos)` through nalgebra's `RealField`, which uses `libm` in `no_std`.
pub fn libm_sincos(angle: f64) -> (f64, f64) {
    use nalgebra::ComplexField;
    (ComplexField::sin(angle), ComplexField::cos(angle))
}

/// `atan2(y, x)` through `libm` in `no_std`.
pub fn atan2(y: f64, x: f64) -> f64 {
    use nalgebra::RealField;
    RealField::atan2(y, x)
}

/// Square root through `libm` in `no_std`.
pub fn sqrt(x: f64) -> f64 {
    use nalgebra::ComplexField;
    ComplexField::sqrt(x)
}

/// Relative eigenvalue floor below which [`solve_symmetric`] treats a direction as singular.
pub const PINV_RELATIVE_TOLERANCE: f64 = 1e-12;

/// Solves `A x = b` for a symmetric positive semi-definite `A` (e.g. a Gram matrix `J Jᵀ`).
///
/// Uses a Cholesky factorisation when `A` is positive definite; otherwise the minimum-norm
/// least-squares solution from a symmetric eigendecomposition, dropping eigenvalues below
/// [`PINV_RELATIVE_TOLERANCE`] times the largest. Returns `(x, full_rank)`. Several right-hand
/// sides with the same `A`: [`SymmetricFactor`].
pub fn solve_symmetric(a: &Matrix6<f64>, b: &Vector6<f64>) -> Result<(Vector6<f64>, bool), Error> {
    check_solve_input(b)?;
    SymmetricFactor::new(a)?.solve(b)
}

fn check_solve_input(v: &Vector6<f64>) -> Result<(), Error> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(Error::NumericalFailure {
            what: "symmetric solve input",
        })
    }
}

/// A symmetric positive semi-definite 6×6 matrix factorised once for several solves, e.g. the
/// 6×6 normal matrix `Q̃ Q̃ᵀ` of the minimum-norm allocation (DRAGON (50)). [`Self::solve`] gives
/// exactly what [`solve_symmetric`] gives for the same matrix and right-hand side.
#[derive(Debug, Clone)]
pub struct SymmetricFactor {
    matrix: Matrix6<f64>,
    /// The Cholesky factor when `matrix` is well conditioned (smallest pivot² > 1e-10 · scale).
    cholesky: Option<Cholesky<f64, nalgebra::U6>>,
}

impl SymmetricFactor {
    /// Factorises `a`; errors if it is not finite or all zero.
    pub fn new(a: &Matrix6<f64>) -> Result<Self, Error> {
        const D: usize = 6;
        if !a.iter().all(|v| v.is_finite()) {
            return Err(Error::NumericalFailure {
                what: "symmetric solve input",
            });
        }
        let scale = a.diagonal().iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        if scale <= 0.0 {
            return Err(Error::Singular {
                what: "Gram matrix (all zero)",
            });
        }
        // Reject Cholesky on nearly singular matrices: check the smallest pivot.
        let cholesky = Cholesky::new(*a).filter(|chol| {
            let l = chol.l_dirty();
            let min_pivot = (0..D).fold(f64::INFINITY, |m, i| {
                let p = l.get((i, i)).copied().unwrap_or(0.0);
                m.min(p * p)
            });
            min_pivot > scale * 1e-10
        });
        Ok(Self {
            matrix: *a,
            cholesky,
        })
    }

    /// `x` with `A x = b` (Cholesky) or the minimum-norm least-squares `x` (eigenvalues below
    /// [`PINV_RELATIVE_TOLERANCE`] times the largest dropped), and whether `A` had full rank.
    pub fn solve(&self, b: &Vector6<f64>) -> Result<(Vector6<f64>, bool), Error> {
        check_solve_input(b)?;
        if let Some(chol) = &self.cholesky {
            let x = chol.solve(b);
            if x.iter().all(|v| v.is_finite()) {
                return Ok((x, true));
            }
        }
        let eig = SymmetricEigen::new(self.matrix);
        let max_ev = eig.eigenvalues.iter().fold(0.0_f64, |m, v| m.max(*v));
        let floor = max_ev * PINV_RELATIVE_TOLERANCE;
        let coords = eig.eigenvectors.transpose() * b;
        let mut scaled = Vector6::<f64>::zeros();
        let mut full_rank = true;
        for (i, (c, ev)) in coords.iter().zip(eig.eigenvalues.iter()).enumerate() {
            if *ev > floor {
                if let Some(s) = scaled.get_mut(i) {
                    *s = c / ev;
                }
            } else {
                full_rank = false;
            }
        }
        let x = eig.eigenvectors * scaled;
        if x.iter().all(|v| v.is_finite()) {
            Ok((x, full_rank))
        } else {
            Err(Error::NumericalFailure {
                what: "symmetric pseudo-inverse",
            })
        }
    }
}

#[cfg(test)]
#[allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]
mod tests {
    use super::*;

    #[test]
    fn skew_and_vee_are_inverse_and_match_the_cross_product() {
        let v = Vector3::new(0.3, -1.2, 2.5);
        let w = Vector3::new(-0.7, 0.4, 1.1);
        assert!((skew(&v) * w - v.cross(&w)).norm() < 1e-15);
        assert!((vee(&skew(&v)) - v).norm() < 1e-15);
    }

    #[test]
    fn wrap_angle_matches_atan2_of_sin_and_cos() {
        for k in -400..=400 {
            let a = k as f64 * 0.0613;
            let w = wrap_angle(a);
            let reference = atan2(libm_sincos(a).0, libm_sincos(a).1);
            assert!(w > -core::f64::consts::PI && w <= core::f64::consts::PI);
            assert!((w - reference).abs() < 1e-12, "{a}: {w} vs {reference}");
        }
        assert!(wrap_angle(f64::NAN).is_nan());
    }

    #[test]
    fn axis_rotation_matches_elementary_rotations() {
        let a = 0.77;
        assert!((axis_rotation(&Vector3::x(), a) - rot_x(a)).norm() < 1e-14);
        assert!((axis_rotation(&Vector3::y(), a) - rot_y(a)).norm() < 1e-14);
        assert!((axis_rotation(&Vector3::z(), a) - rot_z(a)).norm() < 1e-14);
    }

    #[test]
    fn symmetric_solve_gives_minimum_norm_solution_when_singular() {
        // A = diag(2, 1, 1, 1, 1, 0): the last direction is dropped (minimum-norm solution).
        let a = Matrix6::from_diagonal(&Vector6::new(2.0, 1.0, 1.0, 1.0, 1.0, 0.0));
        let b = Vector6::new(4.0, 1.0, 1.0, 1.0, 1.0, 3.0);
        let (x, full) = solve_symmetric(&a, &b).unwrap();
        assert!(!full);
        assert!((x - Vector6::new(2.0, 1.0, 1.0, 1.0, 1.0, 0.0)).norm() < 1e-12);
        // A full-rank matrix goes through Cholesky and solves exactly.
        let a = Matrix6::identity() * 3.0 + Matrix6::from_element(0.1);
        let (x, full) = solve_symmetric(&a, &b).unwrap();
        assert!(full);
        assert!((a * x - b).norm() < 1e-12);
    }
}
