//! Small linear-algebra helpers shared by the core: skew maps, axis rotations, and a symmetric
//! solve that falls back from Cholesky to an eigenvalue pseudo-inverse when the matrix is
//! rank-deficient (STYLE: fallible maths copes with rank deficiency).

use nalgebra::{Matrix3, Matrix6, SymmetricEigen, Vector3, Vector6};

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

/// Square root, within 1 ulp of the correctly rounded one and almost always equal to it (exact for
/// perfect squares and powers of two).
///
/// `libm`'s `sqrt` (what nalgebra's `norm()` calls in `no_std`) works on the integer bits and
/// costs about 84 instructions per call on the Cortex-M7, whose `vsqrt.f64` the core cannot reach
/// without `unsafe`. Here: the exponent halved on the bits (relative error < 6.1 %), then four
/// Newton steps `y ← (y + x/y)/2` (errors 1.9e-3, 1.7e-6, 1.5e-12, then round-off) and one
/// correction with the exact residual, about 40 instructions. 0 (either sign), +∞ and NaN are returned as they are, negative numbers give NaN;
/// subnormal inputs are scaled by 2¹⁰⁸ first.
pub fn sqrt(x: f64) -> f64 {
    if !(x > 0.0 && x < f64::INFINITY) {
        // ±0, +∞, NaN as they are; x < 0 (including −∞) → NaN.
        return if x == 0.0 || x == f64::INFINITY || x.is_nan() {
            x
        } else {
            f64::NAN
        };
    }
    // 2¹⁰⁸ and 2⁻⁵⁴: a subnormal x becomes normal, and √(x 2¹⁰⁸) = √x 2⁵⁴.
    let (x, scale) = if x < f64::MIN_POSITIVE {
        (
            x * f64::from_bits(0x46B0_0000_0000_0000),
            f64::from_bits(0x3C90_0000_0000_0000),
        )
    } else {
        (x, 1.0)
    };
    let mut y = f64::from_bits((x.to_bits() >> 1) + 0x1FF8_0000_0000_0000);
    for _ in 0..4 {
        y = 0.5 * (y + x / y);
    }
    // One correction with the residual x − y² formed exactly (Dekker's product through
    // Veltkamp's split of y into 26-bit halves): y + (x − y²)/(2y) is the correctly rounded
    // root except in rare near-midpoint cases, where it is 1 ulp off.
    let split = y * 134_217_729.0;
    let hi = split - (split - y);
    let lo = y - hi;
    let p = y * y;
    let p_err = ((hi * hi - p) + 2.0 * hi * lo) + lo * lo;
    let residual = (x - p) - p_err;
    (y + residual / (2.0 * y)) * scale
}

/// The Euclidean (Frobenius) norm of a vector or matrix through [`sqrt`]; nalgebra's `norm()`
/// is the same `√(Σ mᵢ²)` through libm's square root.
pub fn norm<R, C, S>(m: &nalgebra::Matrix<f64, R, C, S>) -> f64
where
    R: nalgebra::Dim,
    C: nalgebra::Dim,
    S: nalgebra::Storage<f64, R, C>,
{
    sqrt(m.norm_squared())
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
    /// The Cholesky factor L (row-major lower triangle, `A = L Lᵀ`) when `matrix` is well
    /// conditioned (smallest pivot² > 1e-10 · scale).
    cholesky: Option<[f64; 36]>,
}

/// Entry (r, c) of a row-major 6×6 array (0 outside, which the constant loop bounds exclude).
#[inline(always)]
fn at(m: &[f64; 36], r: usize, c: usize) -> f64 {
    m.get(r * 6 + c).copied().unwrap_or(0.0)
}

/// The Cholesky factor of the symmetric 6×6 `a` (lower triangle read), written out for 6×6:
/// `l_jj = √(a_jj − Σ_k<j l_jk²)`, `l_ij = (a_ij − Σ_k<j l_ik l_jk) / l_jj`. `None` as soon as a
/// pivot² `a_jj − Σ l_jk²` is not above `floor` (not positive definite, or nearly singular).
fn cholesky_6x6(a: &Matrix6<f64>, floor: f64) -> Option<[f64; 36]> {
    let mut l = [0.0; 36];
    for j in 0..6 {
        let mut d = a.get((j, j)).copied().unwrap_or(0.0);
        for k in 0..j {
            let v = at(&l, j, k);
            d -= v * v;
        }
        if !(d > floor) {
            return None;
        }
        let ljj = sqrt(d);
        if let Some(slot) = l.get_mut(j * 6 + j) {
            *slot = ljj;
        }
        for i in (j + 1)..6 {
            let mut v = a.get((i, j)).copied().unwrap_or(0.0);
            for k in 0..j {
                v -= at(&l, i, k) * at(&l, j, k);
            }
            if let Some(slot) = l.get_mut(i * 6 + j) {
                *slot = v / ljj;
            }
        }
    }
    Some(l)
}

/// Solves `L Lᵀ x = b` by forward and back substitution.
fn cholesky_solve(l: &[f64; 36], b: &Vector6<f64>) -> Vector6<f64> {
    let mut y = [0.0; 6];
    for i in 0..6 {
        let mut v = b.get(i).copied().unwrap_or(0.0);
        for k in 0..i {
            v -= at(l, i, k) * y.get(k).copied().unwrap_or(0.0);
        }
        if let Some(slot) = y.get_mut(i) {
            *slot = v / at(l, i, i);
        }
    }
    let mut x = Vector6::zeros();
    for i in (0..6).rev() {
        let mut v = y.get(i).copied().unwrap_or(0.0);
        for k in (i + 1)..6 {
            v -= at(l, k, i) * x.get(k).copied().unwrap_or(0.0);
        }
        if let Some(slot) = x.get_mut(i) {
            *slot = v / at(l, i, i);
        }
    }
    x
}

impl SymmetricFactor {
    /// Factorises `a`; errors if it is not finite or all zero.
    pub fn new(a: &Matrix6<f64>) -> Result<Self, Error> {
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
        // Reject Cholesky on nearly singular matrices: every pivot² must exceed 1e-10 · scale.
        let cholesky = cholesky_6x6(a, scale * 1e-10);
        Ok(Self {
            matrix: *a,
            cholesky,
        })
    }

    /// `x` with `A x = b` (Cholesky) or the minimum-norm least-squares `x` (eigenvalues below
    /// [`PINV_RELATIVE_TOLERANCE`] times the largest dropped), and whether `A` had full rank.
    pub fn solve(&self, b: &Vector6<f64>) -> Result<(Vector6<f64>, bool), Error> {
        check_solve_input(b)?;
        if let Some(l) = &self.cholesky {
            let x = cholesky_solve(l, b);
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
    #[test]
    fn sqrt_is_within_one_ulp_of_libm_and_exact_on_perfect_squares() {
        use nalgebra::ComplexField;
        let ulps = |a: f64, b: f64| (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs();
        // A deterministic spread over the whole positive range, subnormals included.
        let mut state = 0x9E37_79B9_7F4A_7C15_u64;
        let mut worst = 0;
        let mut exact = 0usize;
        let n = 200_000;
        for _ in 0..n {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let x = f64::from_bits(state >> 1);
            if !x.is_finite() {
                continue;
            }
            let d = ulps(sqrt(x), ComplexField::sqrt(x));
            worst = worst.max(d);
            exact += usize::from(d == 0);
        }
        assert!(worst <= 1, "worst {worst} ulp");
        assert!(exact > n * 999 / 1000, "{exact} of {n} correctly rounded");
        for k in 0..=3000_u32 {
            let r = f64::from(k) * 0.25;
            assert_eq!(sqrt(r * r), r);
        }
        for e in -1074..1024 {
            let x = 2f64.powi(e);
            assert!(ulps(sqrt(x), ComplexField::sqrt(x)) == 0, "2^{e}");
        }
        assert_eq!(sqrt(0.0).to_bits(), 0.0f64.to_bits());
        assert_eq!(sqrt(-0.0).to_bits(), (-0.0f64).to_bits());
        assert_eq!(sqrt(f64::INFINITY), f64::INFINITY);
        assert!(sqrt(-1.0).is_nan() && sqrt(f64::NAN).is_nan() && sqrt(f64::NEG_INFINITY).is_nan());
    }

    #[test]
    fn hand_written_cholesky_solves_like_the_eigen_pseudo_inverse() {
        // A well-conditioned SPD matrix: the Cholesky path against the eigen path of the same
        // factor (forced by an all-but-singular copy) and against A x = b.
        let m = nalgebra::Matrix6::from_fn(|r, c| ((r * 7 + c * 3) % 11) as f64 * 0.1 - 0.4);
        let a = m * m.transpose() + Matrix6::identity() * 0.5;
        let b = Vector6::new(1.0, -2.0, 0.5, 3.0, -1.0, 0.25);
        let f = SymmetricFactor::new(&a).unwrap();
        assert!(f.cholesky.is_some());
        let (x, full) = f.solve(&b).unwrap();
        assert!(full);
        let eig = SymmetricFactor {
            matrix: a,
            cholesky: None,
        };
        let (y, _) = eig.solve(&b).unwrap();
        assert!((x - y).norm() < 1e-12 * y.norm());
        assert!((a * x - b).norm() < 1e-12);
        let l = f.cholesky.unwrap();
        let l = nalgebra::Matrix6::from_fn(|r, c| if c <= r { l[r * 6 + c] } else { 0.0 });
        assert!((l * l.transpose() - a).norm() < 1e-13 * a.norm());
    }
}
