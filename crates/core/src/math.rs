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

/// Square root, correctly rounded (IEEE 754) through the FPU's own instruction where the core
/// has one: `sqrtsd` on x86_64, `fsqrt` on aarch64, and `vsqrt.f64` on a Cortex-M7 with its
/// double-precision FPU when the feature `cortex-m7-fpu` is on (the firmware's build); elsewhere
/// [`software_sqrt`] (within 1 ulp, almost always equal). The hardware roots are one instruction
/// each (the software one about 40 on the Cortex-M7), and firmware and x86 host agree on them bit
/// for bit (NaN results aside: their payload differs between FPUs). 0 (either sign) and +∞ are
/// returned as they are, NaN stays NaN (quieted), negative numbers give NaN.
pub fn sqrt(x: f64) -> f64 {
    hardware_sqrt::sqrt(x)
}

/// Square root, within 1 ulp of the correctly rounded one and almost always equal to it (exact for
/// perfect squares and powers of two): [`sqrt`] where the core has no square-root instruction.
///
/// `libm`'s `sqrt` (what nalgebra's `norm()` calls in `no_std`) works on the integer bits and
/// costs about 84 instructions per call on the Cortex-M7. Here: the exponent halved on the bits
/// (relative error < 6.1 %), then four Newton steps `y ← (y + x/y)/2` (errors 1.9e-3, 1.7e-6,
/// 1.5e-12, then round-off) and one correction with the exact residual, about 40 instructions.
/// 0 (either sign), +∞ and NaN are returned as they are, negative numbers give NaN; subnormal
/// inputs are scaled by 2¹⁰⁸ first.
pub fn software_sqrt(x: f64) -> f64 {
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
    let mut factor = SymmetricFactor::empty();
    factor.factorise(a)?;
    factor.solve(b)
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
///
/// It keeps the `L D Lᵀ` factors when the matrix is well conditioned (every pivot
/// d_j > 1e-10 · scale; d_j is the square of the Cholesky pivot), otherwise the matrix itself for
/// the eigenvalue pseudo-inverse. [`Self::factorise`] refactorises in place, so a solver that
/// factorises a new matrix in every iteration copies no factors around.
#[derive(Debug, Clone)]
pub struct SymmetricFactor {
    ldl: Ldl,
    /// Whether `ldl` holds the factors of the last matrix; when not, `eigen` holds the
    /// matrix's eigendecomposition (computed once in [`Self::factorise`], used by every solve).
    factorised: bool,
    /// `None` until a matrix did not factorise (so that a new factor zeroes no 6×6 of
    /// eigenvectors: fewer Cortex-M7 instructions per solve).
    eigen: Option<Eigen>,
}

/// Eigenvalues and eigenvectors (columns) of a symmetric 6×6 matrix.
#[derive(Debug, Clone, Copy)]
struct Eigen {
    values: Vector6<f64>,
    vectors: Matrix6<f64>,
}

impl Eigen {
    fn of(matrix: Matrix6<f64>) -> Self {
        let eig = SymmetricEigen::new(matrix);
        Self {
            values: eig.eigenvalues,
            vectors: eig.eigenvectors,
        }
    }

    /// The minimum-norm least-squares solution (eigenvalues below
    /// [`PINV_RELATIVE_TOLERANCE`] times the largest dropped) and whether none was dropped.
    fn solve(&self, b: &Vector6<f64>) -> Result<(Vector6<f64>, bool), Error> {
        let max_ev = self.values.iter().fold(0.0_f64, |m, v| m.max(*v));
        let floor = max_ev * PINV_RELATIVE_TOLERANCE;
        let coords = self.vectors.transpose() * b;
        let mut scaled = Vector6::<f64>::zeros();
        let mut full_rank = true;
        for (i, (c, ev)) in coords.iter().zip(self.values.iter()).enumerate() {
            if *ev > floor {
                if let Some(s) = scaled.get_mut(i) {
                    *s = c / ev;
                }
            } else {
                full_rank = false;
            }
        }
        let x = self.vectors * scaled;
        if x.iter().all(|v| v.is_finite()) {
            Ok((x, full_rank))
        } else {
            Err(Error::NumericalFailure {
                what: "symmetric pseudo-inverse",
            })
        }
    }
}

/// `A = L D Lᵀ` of a symmetric positive definite 6×6 matrix: the square-root-free form of the
/// Cholesky factorisation (`L_chol = L √D`); rows of L, the diagonal of D.
#[derive(Debug, Clone, Copy)]
struct Ldl {
    l: [[f64; 6]; 6],
    d: [f64; 6],
}

/// The `L D Lᵀ` factors of the symmetric 6×6 `a` (lower triangle read), written out for 6×6:
/// `d_j = a_jj − Σ_k<j L_jk² d_k`, `L_ij = (a_ij − Σ_k<j L_ik L_jk d_k) / d_j`. `None` as soon as a
/// pivot d_j is not above `floor` (not positive definite, or nearly singular). The factors are
/// written into `out` (its strictly lower triangle and diagonal; the rest of `out.l` is never
/// read), so nothing is copied.
fn ldl_6x6_into(a: &Matrix6<f64>, floor: f64, out: &mut Ldl) -> bool {
    // One call per column with the column index a constant: every loop has a fixed trip count
    // and unrolls (the same operations in the same order as a loop over j would do).
    let columns = &a.data.0;
    ldl_column::<0>(columns, floor, out)
        && ldl_column::<1>(columns, floor, out)
        && ldl_column::<2>(columns, floor, out)
        && ldl_column::<3>(columns, floor, out)
        && ldl_column::<4>(columns, floor, out)
        && ldl_column::<5>(columns, floor, out)
}

/// Column `J` of [`ldl_6x6_into`] (columns `0..J` done): `d_J` and `L_iJ` for `i > J`, from
/// column `J` of the symmetric matrix (`columns[J][i] = a_iJ`). `false` when `d_J` is not above
/// `floor`.
#[inline(always)]
fn ldl_column<const J: usize>(columns: &[[f64; 6]; 6], floor: f64, out: &mut Ldl) -> bool {
    let Ldl { l, d } = out;
    let (Some(row_j), Some(column)) = (l.get(J).copied(), columns.get(J)) else {
        return false;
    };
    // w_k = L_Jk d_k for k < J.
    let mut w = [0.0; 6];
    let mut dj = column.get(J).copied().unwrap_or(0.0);
    for ((wk, ljk), dk) in w.iter_mut().zip(row_j.iter()).zip(d.iter()).take(J) {
        *wk = ljk * dk;
        dj -= ljk * *wk;
    }
    // Not above the floor, or NaN.
    if dj <= floor || dj.is_nan() {
        return false;
    }
    if let Some(slot) = d.get_mut(J) {
        *slot = dj;
    }
    // Rows below J (sub-slices, not `skip`, which does not always inline).
    let (Some(rows_below), Some(column_below)) = (l.get_mut(J + 1..), column.get(J + 1..)) else {
        return true;
    };
    for (row_i, &a_ij) in rows_below.iter_mut().zip(column_below.iter()) {
        let mut v = a_ij;
        for (lik, wk) in row_i.iter().zip(w.iter()).take(J) {
            v -= lik * wk;
        }
        if let Some(slot) = row_i.get_mut(J) {
            *slot = v / dj;
        }
    }
    true
}

impl Ldl {
    /// `L D Lᵀ` (the factorised matrix up to round-off).
    fn matrix(&self) -> Matrix6<f64> {
        let l = Matrix6::from_fn(|r, c| match r.cmp(&c) {
            core::cmp::Ordering::Greater => self
                .l
                .get(r)
                .and_then(|row| row.get(c))
                .copied()
                .unwrap_or(0.0),
            core::cmp::Ordering::Equal => 1.0,
            core::cmp::Ordering::Less => 0.0,
        });
        l * Matrix6::from_diagonal(&Vector6::from(self.d)) * l.transpose()
    }

    /// Solves `L D Lᵀ x = b`: forward substitution, the diagonal, back substitution (one
    /// call per row with the row index a constant, so that every loop unrolls).
    fn solve(&self, b: &Vector6<f64>) -> Vector6<f64> {
        let mut y = [b.x, b.y, b.z, b.w, b.a, b.b];
        self.forward_row::<1>(&mut y);
        self.forward_row::<2>(&mut y);
        self.forward_row::<3>(&mut y);
        self.forward_row::<4>(&mut y);
        self.forward_row::<5>(&mut y);
        for (yi, di) in y.iter_mut().zip(self.d.iter()) {
            *yi /= di;
        }
        self.backward_row::<4>(&mut y);
        self.backward_row::<3>(&mut y);
        self.backward_row::<2>(&mut y);
        self.backward_row::<1>(&mut y);
        self.backward_row::<0>(&mut y);
        Vector6::from(y)
    }

    /// Forward substitution, row `I`: `y_I −= Σ_k<I L_Ik y_k`.
    #[inline(always)]
    fn forward_row<const I: usize>(&self, y: &mut [f64; 6]) {
        let (done, rest) = y.split_at_mut(I);
        let row = self.l.get(I).copied().unwrap_or([0.0; 6]);
        let s: f64 = row.iter().zip(done.iter()).map(|(l, y)| l * y).sum();
        if let Some(slot) = rest.first_mut() {
            *slot -= s;
        }
    }

    /// Back substitution, row `I`: `y_I −= Σ_r>I L_rI y_r`.
    #[inline(always)]
    fn backward_row<const I: usize>(&self, y: &mut [f64; 6]) {
        let (head, solved) = y.split_at_mut(I + 1);
        let below = self.l.get(I + 1..).unwrap_or(&[]);
        let s: f64 = below
            .iter()
            .zip(solved.iter())
            .map(|(row, x)| row.get(I).copied().unwrap_or(0.0) * x)
            .sum();
        if let Some(slot) = head.last_mut() {
            *slot -= s;
        }
    }
}

/// `A = L D Lᵀ` of the leading `m × m` block (m ≤ 6) of a symmetric matrix stored in a 6×6
/// array: the normal matrix of a least-squares problem with fewer than six unknowns (the
/// minimum-norm allocation of a robot with fewer than six free coordinates, e.g. two rotors
/// with φ fixed, DRAGON (62)–(69)).
#[derive(Debug, Clone, Copy)]
pub(crate) struct SmallLdl {
    l: [[f64; 6]; 6],
    d: [f64; 6],
    m: usize,
}

impl SmallLdl {
    /// Empty factors (m = 0).
    pub(crate) fn empty() -> Self {
        Self {
            l: [[0.0; 6]; 6],
            d: [0.0; 6],
            m: 0,
        }
    }

    /// Factorises the leading `m × m` block of `a` (lower triangle read) in place; `false` when
    /// `m > 6` or a pivot is not above `floor` relative to the largest diagonal entry (the
    /// matrix is then treated as rank-deficient by the caller).
    pub(crate) fn factorise(&mut self, a: &[[f64; 6]; 6], m: usize, relative_floor: f64) -> bool {
        self.m = 0;
        if m > 6 {
            return false;
        }
        let scale = a.iter().enumerate().take(m).fold(0.0_f64, |s, (j, row)| {
            s.max(row.get(j).map_or(0.0, |v| v.abs()))
        });
        if !(scale > 0.0 && scale.is_finite()) {
            return false;
        }
        let floor = scale * relative_floor;
        let (l, d) = (&mut self.l, &mut self.d);
        for j in 0..m {
            let row_j = l.get(j).copied().unwrap_or([0.0; 6]);
            let mut w = [0.0; 6];
            let mut dj = a.get(j).and_then(|r| r.get(j)).copied().unwrap_or(0.0);
            for ((wk, ljk), dk) in w.iter_mut().zip(row_j.iter()).zip(d.iter()).take(j) {
                *wk = ljk * dk;
                dj -= ljk * *wk;
            }
            if dj <= floor || dj.is_nan() {
                return false;
            }
            if let Some(slot) = d.get_mut(j) {
                *slot = dj;
            }
            for (i, row_i) in l.iter_mut().enumerate().take(m).skip(j + 1) {
                let mut v = a.get(i).and_then(|r| r.get(j)).copied().unwrap_or(0.0);
                for (lik, wk) in row_i.iter().zip(w.iter()).take(j) {
                    v -= lik * wk;
                }
                if let Some(slot) = row_i.get_mut(j) {
                    *slot = v / dj;
                }
            }
        }
        self.m = m;
        true
    }

    /// Solves `L D Lᵀ x = b` for the first `m` entries of `b` in place (the rest untouched).
    pub(crate) fn solve_in_place(&self, b: &mut [f64; 6]) {
        let m = self.m;
        for i in 1..m {
            let (done, rest) = b.split_at_mut(i);
            let row = self.l.get(i).copied().unwrap_or([0.0; 6]);
            let s: f64 = row.iter().zip(done.iter()).map(|(l, y)| l * y).sum();
            if let Some(slot) = rest.first_mut() {
                *slot -= s;
            }
        }
        for (yi, di) in b.iter_mut().zip(self.d.iter()).take(m) {
            *yi /= di;
        }
        for i in (0..m.saturating_sub(1)).rev() {
            let (head, solved) = b.split_at_mut(i + 1);
            let s: f64 = self
                .l
                .iter()
                .take(m)
                .skip(i + 1)
                .zip(solved.iter())
                .map(|(row, x)| row.get(i).copied().unwrap_or(0.0) * x)
                .sum();
            if let Some(slot) = head.last_mut() {
                *slot -= s;
            }
        }
    }
}

impl SymmetricFactor {
    /// Factorises `a`; errors if it is not finite or all zero.
    pub fn new(a: &Matrix6<f64>) -> Result<Self, Error> {
        let mut factor = Self::empty();
        factor.factorise(a)?;
        Ok(factor)
    }

    /// A factor of the zero matrix (solves nothing until [`Self::factorise`] succeeds).
    pub fn empty() -> Self {
        Self {
            ldl: Ldl {
                l: [[0.0; 6]; 6],
                d: [0.0; 6],
            },
            factorised: false,
            eigen: None,
        }
    }

    /// A factor that solves through the eigendecomposition of `a` (the path of a matrix that
    /// does not factorise).
    #[cfg(test)]
    fn pseudo_inverse_of(a: Matrix6<f64>) -> Self {
        Self {
            factorised: false,
            eigen: Some(Eigen::of(a)),
            ..Self::empty()
        }
    }

    /// Factorises `a` in place of the previous factors; errors if it is not finite or all
    /// zero (the previous factors are then no longer valid).
    #[inline(always)] // Inlined into the allocation iterations: fewer Cortex-M7 instructions (docs/src/firmware.md).
    pub fn factorise(&mut self, a: &Matrix6<f64>) -> Result<(), Error> {
        self.factorised = false;
        // A finite sum has finite terms: one addition per entry instead of a test of each
        // (an overflowing sum of finite entries is told apart by the test of each).
        let entries = a.as_slice();
        let sum: f64 = entries.iter().sum();
        if !sum.is_finite() && !entries.iter().all(|v| v.is_finite()) {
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
        self.factorised = ldl_6x6_into(a, scale * 1e-10, &mut self.ldl);
        if !self.factorised {
            self.eigen = Some(Eigen::of(*a));
        }
        Ok(())
    }

    /// `x` with `A x = b` (Cholesky) or the minimum-norm least-squares `x` (eigenvalues below
    /// [`PINV_RELATIVE_TOLERANCE`] times the largest dropped), and whether `A` had full rank.
    #[inline(always)] // Inlined into the allocation iterations: fewer Cortex-M7 instructions (docs/src/firmware.md).
    pub fn solve(&self, b: &Vector6<f64>) -> Result<(Vector6<f64>, bool), Error> {
        check_solve_input(b)?;
        if !self.factorised {
            // Never factorised: the factor of the zero matrix, whose pseudo-inverse is zero.
            return match &self.eigen {
                Some(eigen) => eigen.solve(b),
                None => Ok((Vector6::zeros(), false)),
            };
        }
        let x = self.ldl.solve(b);
        if x.iter().all(|v| v.is_finite()) {
            return Ok((x, true));
        }
        // Overflow in the substitutions (never seen): the pseudo-inverse of L D Lᵀ.
        Eigen::of(self.ldl.matrix()).solve(b)
    }
}

mod hardware_sqrt;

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
    fn software_sqrt_is_within_one_ulp_of_libm_and_exact_on_perfect_squares() {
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
            let d = ulps(software_sqrt(x), ComplexField::sqrt(x));
            worst = worst.max(d);
            exact += usize::from(d == 0);
        }
        assert!(worst <= 1, "worst {worst} ulp");
        assert!(exact > n * 999 / 1000, "{exact} of {n} correctly rounded");
        for k in 0..=3000_u32 {
            let r = f64::from(k) * 0.25;
            assert_eq!(software_sqrt(r * r), r);
        }
        for e in -1074..1024 {
            let x = 2f64.powi(e);
            assert!(ulps(software_sqrt(x), ComplexField::sqrt(x)) == 0, "2^{e}");
        }
        assert_eq!(software_sqrt(0.0).to_bits(), 0.0f64.to_bits());
        assert_eq!(software_sqrt(-0.0).to_bits(), (-0.0f64).to_bits());
        assert_eq!(software_sqrt(f64::INFINITY), f64::INFINITY);
        assert!(
            software_sqrt(-1.0).is_nan()
                && software_sqrt(f64::NAN).is_nan()
                && software_sqrt(f64::NEG_INFINITY).is_nan()
        );
    }

    #[test]
    fn sqrt_is_the_correctly_rounded_root_bit_for_bit() {
        // std's `f64::sqrt` (IEEE 754, correctly rounded) is the reference for this host's
        // path (a wrong intrinsic or lane would fail here); the Cortex-M7's `vsqrt.f64` is
        // checked against it through the firmware's commands (scripts/m7-bench's host check,
        // bit for bit). The spread of the software test.
        let mut state = 0x2545_F491_4F6C_DD1D_u64;
        for _ in 0..200_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let x = f64::from_bits(state >> 1);
            assert_eq!(sqrt(x).to_bits(), x.sqrt().to_bits(), "x = {x:e}");
        }
        for x in [
            0.0,
            -0.0,
            f64::INFINITY,
            f64::MIN_POSITIVE,
            5e-324,
            f64::MAX,
        ] {
            assert_eq!(sqrt(x).to_bits(), x.sqrt().to_bits(), "x = {x:e}");
        }
        assert!(sqrt(-1.0).is_nan() && sqrt(f64::NAN).is_nan() && sqrt(f64::NEG_INFINITY).is_nan());
    }
    #[test]
    fn factorise_refuses_non_finite_entries_but_not_finite_ones_whose_sum_overflows() {
        // Six diagonal entries of 1e308: finite, but their sum is +∞ (the per-entry test decides).
        let big = Matrix6::identity() * 1e308;
        let f = SymmetricFactor::new(&big).unwrap();
        assert!(f.factorised);
        let (x, full) = f.solve(&Vector6::repeat(1e308)).unwrap();
        assert!(full && (x - Vector6::repeat(1.0)).norm() < 1e-15, "{x}");
        // One NaN or ±∞ anywhere.
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            for (r, c) in [(0, 0), (2, 5), (5, 2), (4, 1)] {
                let mut a = Matrix6::identity();
                a[(r, c)] = bad;
                assert!(
                    matches!(
                        SymmetricFactor::new(&a),
                        Err(Error::NumericalFailure { .. })
                    ),
                    "{bad} at ({r}, {c})"
                );
            }
        }
        // +∞ and −∞ together sum to NaN: refused as well.
        let mut a = Matrix6::identity();
        a[(1, 3)] = f64::INFINITY;
        a[(3, 1)] = f64::NEG_INFINITY;
        assert!(SymmetricFactor::new(&a).is_err());
    }

    #[test]
    fn a_factor_never_factorised_solves_like_the_zero_matrix_pseudo_inverse() {
        // The zero matrix has no eigenvalue above the floor: its pseudo-inverse solve is zero
        // and not of full rank, which `empty()` gives without storing an eigendecomposition.
        let b = Vector6::new(1.0, -2.0, 3.0, 0.5, 0.0, -4.0);
        let (x, full) = SymmetricFactor::empty().solve(&b).unwrap();
        let (y, full_eigen) = SymmetricFactor::pseudo_inverse_of(Matrix6::zeros())
            .solve(&b)
            .unwrap();
        assert_eq!((x, full), (y, full_eigen));
        assert_eq!((x, full), (Vector6::zeros(), false));
        // Non-finite right-hand sides are refused either way.
        let nan = Vector6::new(f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0);
        assert!(SymmetricFactor::empty().solve(&nan).is_err());
    }

    #[test]
    fn hand_written_ldl_factors_and_solves_like_the_eigen_pseudo_inverse() {
        // A well-conditioned SPD matrix: the L D Lᵀ path against the eigen path of the same
        // matrix, against A x = b, and L D Lᵀ against A.
        let m = nalgebra::Matrix6::from_fn(|r, c| ((r * 7 + c * 3) % 11) as f64 * 0.1 - 0.4);
        let a = m * m.transpose() + Matrix6::identity() * 0.5;
        let b = Vector6::new(1.0, -2.0, 0.5, 3.0, -1.0, 0.25);
        let f = SymmetricFactor::new(&a).unwrap();
        assert!(f.factorised, "not factorised");
        let ldl = f.ldl;
        let (x, full) = f.solve(&b).unwrap();
        assert!(full);
        let eig = SymmetricFactor::pseudo_inverse_of(a);
        let (y, _) = eig.solve(&b).unwrap();
        assert!((x - y).norm() < 1e-12 * y.norm());
        assert!((a * x - b).norm() < 1e-12);
        assert!((ldl.matrix() - a).norm() < 1e-13 * a.norm());
        let (z, _) = SymmetricFactor::pseudo_inverse_of(ldl.matrix())
            .solve(&b)
            .unwrap();
        assert!((z - x).norm() < 1e-11 * x.norm());
    }
}
