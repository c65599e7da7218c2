//! One uniform Euler–Bernoulli segment: its basis functions, end displacements and dynamic stiffness (RVM (2)–(4)), and the Wittrick–Williams counts that check no root is skipped.

use super::*;

/// Derivatives 0..=3 (rows) of the four basis functions (columns) at ξ on a segment of length
/// `len` and wavenumber `beta`.
pub(super) fn basis(beta: f64, len: f64, xi: f64) -> Matrix4<f64> {
    if beta * len < SERIES_LIMIT {
        // g_{r+1}(ξ) = Σ_k β^{4k} ξ^{4k+r} / (4k+r)!, with g1' = β⁴ g4, g2' = g1, g3' = g2,
        // g4' = g3.
        let b4 = beta * beta * beta * beta;
        let mut g = [0.0_f64; 4];
        let mut term = 1.0_f64;
        for n in 0..SERIES_TERMS {
            if let Some(slot) = g.get_mut(n % 4) {
                *slot += term;
            }
            let next = n + 1;
            term *= xi / next as f64;
            if next % 4 == 0 {
                term *= b4;
            }
        }
        let [g1, g2, g3, g4] = g;
        Matrix4::new(
            g1,
            g2,
            g3,
            g4,
            b4 * g4,
            g1,
            g2,
            g3,
            b4 * g3,
            b4 * g4,
            g1,
            g2,
            b4 * g2,
            b4 * g3,
            b4 * g4,
            g1,
        )
    } else {
        let (s, c) = libm_sincos(beta * xi);
        let e3 = ComplexField::exp(-beta * xi);
        let e4 = ComplexField::exp(-beta * (len - xi));
        let b2 = beta * beta;
        let b3 = b2 * beta;
        Matrix4::new(
            c,
            s,
            e3,
            e4,
            -beta * s,
            beta * c,
            -beta * e3,
            beta * e4,
            -b2 * c,
            -b2 * s,
            b2 * e3,
            b2 * e4,
            b3 * s,
            -b3 * c,
            -b3 * e3,
            b3 * e4,
        )
    }
}

/// The matrix mapping basis coefficients to the end displacements [w(0), w'(0), w(L), w'(L)].
pub(super) fn end_displacements(beta: f64, len: f64) -> Matrix4<f64> {
    let b0 = basis(beta, len, 0.0);
    let bl = basis(beta, len, len);
    let mut d = Matrix4::zeros();
    d.set_row(0, &b0.row(0));
    d.set_row(1, &b0.row(1));
    d.set_row(2, &bl.row(0));
    d.set_row(3, &bl.row(1));
    d
}

/// Exact dynamic stiffness of a uniform segment: end forces [F₁, M₁, F₂, M₂] =
/// [EI w'''(0), −EI w''(0), −EI w'''(L), EI w''(L)] as a function of the end displacements.
pub(super) fn segment_stiffness(ei: f64, beta: f64, len: f64) -> Result<Matrix4<f64>, Error> {
    let b0 = basis(beta, len, 0.0);
    let bl = basis(beta, len, len);
    let d_inv = end_displacements(beta, len)
        .try_inverse()
        .ok_or(Error::Singular {
            what: "segment end-displacement matrix (clamped-clamped segment frequency)",
        })?;
    let mut t = Matrix4::zeros();
    t.set_row(0, &(b0.row(3) * ei));
    t.set_row(1, &(b0.row(2) * (-ei)));
    t.set_row(2, &(bl.row(3) * (-ei)));
    t.set_row(3, &(bl.row(2) * ei));
    let k = t * d_inv;
    let k = (k + k.transpose()) * 0.5;
    if k.iter().all(|v| v.is_finite()) {
        Ok(k)
    } else {
        Err(Error::NumericalFailure {
            what: "segment dynamic stiffness",
        })
    }
}

/// Number of clamped–clamped natural frequencies of a segment with βL = `lambda` below it
/// (Wittrick–Williams J₀; roots of 1 − cos λ cosh λ, one in each (iπ, (i+1)π), i ≥ 1).
pub(super) fn clamped_clamped_count(lambda: f64) -> usize {
    let i = ComplexField::floor(lambda / core::f64::consts::PI);
    let i = if i.is_finite() && i > 0.0 {
        i as usize
    } else {
        0
    };
    let sech = 1.0 / ComplexField::cosh(lambda);
    let (_, c) = libm_sincos(lambda);
    let f = sech - c; // sign of (1 − cos λ cosh λ)
    let even = i % 2 == 0;
    if (even && f > 0.0) || (!even && f < 0.0) {
        i
    } else {
        i.saturating_sub(1)
    }
}

/// Negative eigenvalues of a symmetric 2×2 matrix, or `None` if it is singular.
pub(super) fn negative_count(a: &Matrix2<f64>) -> Option<usize> {
    let det = a.m11 * a.m22 - a.m12 * a.m21;
    if det < 0.0 {
        Some(1)
    } else if det > 0.0 {
        Some(if a.m11 < 0.0 { 2 } else { 0 })
    } else {
        None
    }
}

/// Inverse of a symmetric 2×2 matrix with its determinant floored at a tiny multiple of its
/// scale (inverse iteration at an eigenvalue needs a finite, huge inverse).
pub(super) fn regularised_inverse(a: &Matrix2<f64>) -> Matrix2<f64> {
    let scale = a.m11.abs() + a.m22.abs() + a.m12.abs() + a.m21.abs();
    let floor = f64::EPSILON * 1e-3 * scale * scale + f64::MIN_POSITIVE;
    let mut det = a.m11 * a.m22 - a.m12 * a.m21;
    if det.abs() < floor {
        det = if det < 0.0 { -floor } else { floor };
    }
    Matrix2::new(a.m22, -a.m12, -a.m21, a.m11) / det
}

/// β-derivative of [`basis`] at ξ, given the basis `b` there (continuation path, Newton on
/// det K(β) and the modal mass −uᵀ ∂K/∂(ω²) u).
///
/// For the bounded basis every column is a function of β ξ (of β (ξ − L) for e^{−β(L−ξ)}), so
/// ∂/∂β of row r is (r/β) row r + (ξ_c/β) row r+1, with row 4 = β⁴ row 0. The series basis is
/// differentiated term by term (∂/∂β β^{4k} = 4k β^{4k−1}), which has no cancellation at small β.
pub(super) fn basis_dbeta(beta: f64, len: f64, xi: f64, b: &Matrix4<f64>) -> Matrix4<f64> {
    if beta * len < SERIES_LIMIT {
        let b3 = beta * beta * beta;
        let b4 = b3 * beta;
        let mut g = [0.0_f64; 4];
        let mut dg = [0.0_f64; 4];
        let mut term = 1.0_f64;
        for n in 0..SERIES_TERMS {
            let k = (n / 4) as f64;
            if let Some(slot) = g.get_mut(n % 4) {
                *slot += term;
            }
            if k > 0.0 && beta > 0.0 {
                if let Some(slot) = dg.get_mut(n % 4) {
                    *slot += 4.0 * k * term / beta;
                }
            }
            let next = n + 1;
            term *= xi / next as f64;
            if next % 4 == 0 {
                term *= b4;
            }
        }
        let [_, g2, g3, g4] = g;
        let [d1, d2, d3, d4] = dg;
        // ∂/∂β (β⁴ g) = 4β³ g + β⁴ ∂g/∂β.
        let p = |gv: f64, dv: f64| 4.0 * b3 * gv + b4 * dv;
        Matrix4::new(
            d1,
            d2,
            d3,
            d4,
            p(g4, d4),
            d1,
            d2,
            d3,
            p(g3, d3),
            p(g4, d4),
            d1,
            d2,
            p(g2, d2),
            p(g3, d3),
            p(g4, d4),
            d1,
        )
    } else {
        let b4 = beta * beta * beta * beta;
        let mut d = Matrix4::zeros();
        for c in 0..4 {
            let shift = if c == 3 { xi - len } else { xi };
            let column = b.column(c);
            let top = b4 * column.x;
            for r in 0..4 {
                let here = column.get(r).copied().unwrap_or(0.0);
                let below = column.get(r + 1).copied().unwrap_or(top);
                if let Some(slot) = d.get_mut((r, c)) {
                    *slot = (r as f64 * here + shift * below) / beta;
                }
            }
        }
        d
    }
}

/// One segment at one wavenumber, as the continuation path needs it: the dynamic stiffness K
/// (the same matrix as [`segment_stiffness`]), its β-derivative, the inverse end-displacement
/// matrix D⁻¹ (coefficients from end displacements), the end-force rows T (K = T D⁻¹) and the
/// Wittrick–Williams J₀ of the clamped segment.
#[derive(Debug, Clone, Copy)]
pub(super) struct SegmentAt {
    pub(super) k: Matrix4<f64>,
    pub(super) dk: Matrix4<f64>,
    pub(super) d_inv: Matrix4<f64>,
    pub(super) t: Matrix4<f64>,
    pub(super) j0: usize,
}

impl SegmentAt {
    /// All zeros (storage before the first evaluation).
    pub(super) fn zero() -> Self {
        Self {
            k: Matrix4::zeros(),
            dk: Matrix4::zeros(),
            d_inv: Matrix4::zeros(),
            t: Matrix4::zeros(),
            j0: 0,
        }
    }

    /// Evaluates the segment of length `len` at wavenumber `beta`: one sincos and one exp (bounded
    /// basis) or one series with early exit (λ < 2), the same matrices as [`basis`] gives.
    /// Without `derivative`, ∂K/∂β is left zero (a count-only evaluation).
    pub(super) fn new(ei: f64, beta: f64, len: f64, derivative: bool) -> Result<Self, Error> {
        let lambda = beta * len;
        let (b0, bl, db0, dbl, j0) = if lambda < SERIES_LIMIT {
            // At ξ = 0 the series basis is the identity and does not depend on β.
            let (bl, dbl) = series_at(beta, len);
            (Matrix4::identity(), bl, Matrix4::zeros(), dbl, 0)
        } else {
            let e = ComplexField::exp(-lambda);
            let (sn, cs) = libm_sincos(lambda);
            let (b2, b3) = (beta * beta, beta * beta * beta);
            #[rustfmt::skip]
            let b0 = Matrix4::new(
                1.0, 0.0, 1.0, e,
                0.0, beta, -beta, beta * e,
                -b2, 0.0, b2, b2 * e,
                0.0, -b3, -b3, b3 * e,
            );
            #[rustfmt::skip]
            let bl = Matrix4::new(
                cs, sn, e, 1.0,
                -beta * sn, beta * cs, -beta * e, beta,
                -b2 * cs, -b2 * sn, b2 * e, b2,
                b3 * sn, -b3 * cs, -b3 * e, b3,
            );
            let (db0, dbl) = if derivative {
                (
                    basis_dbeta(beta, len, 0.0, &b0),
                    basis_dbeta(beta, len, len, &bl),
                )
            } else {
                (Matrix4::zeros(), Matrix4::zeros())
            };
            (b0, bl, db0, dbl, clamped_clamped_count_from(lambda, e, cs))
        };
        let ends = |a: &Matrix4<f64>, b: &Matrix4<f64>| {
            let mut d = Matrix4::zeros();
            d.set_row(0, &a.row(0));
            d.set_row(1, &a.row(1));
            d.set_row(2, &b.row(0));
            d.set_row(3, &b.row(1));
            d
        };
        let forces = |a: &Matrix4<f64>, b: &Matrix4<f64>| {
            let mut t = Matrix4::zeros();
            t.set_row(0, &(a.row(3) * ei));
            t.set_row(1, &(a.row(2) * (-ei)));
            t.set_row(2, &(b.row(3) * (-ei)));
            t.set_row(3, &(b.row(2) * ei));
            t
        };
        let singular = Error::Singular {
            what: "segment end-displacement matrix (clamped-clamped segment frequency)",
        };
        let d_inv = if lambda < SERIES_LIMIT {
            // D = [[I, 0], [P, Q]]: D⁻¹ = [[I, 0], [−Q⁻¹ P, Q⁻¹]].
            let p: Matrix2<f64> = bl.fixed_view::<2, 2>(0, 0).into_owned();
            let q: Matrix2<f64> = bl.fixed_view::<2, 2>(0, 2).into_owned();
            let q_inv = q.try_inverse().ok_or(singular)?;
            let mut d_inv = Matrix4::identity();
            d_inv
                .fixed_view_mut::<2, 2>(2, 0)
                .copy_from(&(-(q_inv * p)));
            d_inv.fixed_view_mut::<2, 2>(2, 2).copy_from(&q_inv);
            d_inv
        } else {
            ends(&b0, &bl).try_inverse().ok_or(singular)?
        };
        let t = forces(&b0, &bl);
        let k_raw = t * d_inv;
        let k = (k_raw + k_raw.transpose()) * 0.5;
        let dk = if derivative {
            // ∂(T D⁻¹) = (∂T − K ∂D) D⁻¹.
            let dk_raw = (forces(&db0, &dbl) - k_raw * ends(&db0, &dbl)) * d_inv;
            (dk_raw + dk_raw.transpose()) * 0.5
        } else {
            Matrix4::zeros()
        };
        if k.iter().chain(dk.iter()).all(|v| v.is_finite()) {
            Ok(Self {
                k,
                dk,
                d_inv,
                t,
                j0,
            })
        } else {
            Err(Error::NumericalFailure {
                what: "segment dynamic stiffness",
            })
        }
    }
}

/// 1/n for n = 0 … SERIES_TERMS (entry 0 unused): the series without divisions.
#[allow(clippy::indexing_slicing)] // reason: evaluated at compile time, n ≤ SERIES_TERMS
const RECIPROCALS: [f64; SERIES_TERMS + 1] = {
    let mut table = [0.0; SERIES_TERMS + 1];
    let mut n = 1;
    while n <= SERIES_TERMS {
        table[n] = 1.0 / n as f64;
        n += 1;
    }
    table
};

/// The series basis and its β-derivative at ξ, summed until a whole round of four terms is below
/// 1e-17 of its partial sums (the same values as [`basis`] and [`basis_dbeta`] to rounding).
fn series_at(beta: f64, xi: f64) -> (Matrix4<f64>, Matrix4<f64>) {
    let b3 = beta * beta * beta;
    let b4 = b3 * beta;
    let (mut g1, mut g2, mut g3, mut g4) = (0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64);
    let (mut d1, mut d2, mut d3, mut d4) = (0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64);
    // One round k adds the terms n = 4k … 4k + 3, β^{4k} ξ^n / n!, to g1 … g4.
    let inv = |n: usize| RECIPROCALS.get(n).copied().unwrap_or(0.0);
    let mut t0 = 1.0_f64;
    for k in 0..SERIES_TERMS / 4 {
        let n0 = 4 * k;
        let t1 = t0 * xi * inv(n0 + 1);
        let t2 = t1 * xi * inv(n0 + 2);
        let t3 = t2 * xi * inv(n0 + 3);
        g1 += t0;
        g2 += t1;
        g3 += t2;
        g4 += t3;
        if k > 0 && beta > 0.0 {
            let w = 4.0 * k as f64 / beta;
            d1 += w * t0;
            d2 += w * t1;
            d3 += w * t2;
            d4 += w * t3;
        }
        let small = |t: f64, g: f64| t.abs() <= 1e-17 * g.abs();
        if k > 0 && small(t0, g1) && small(t1, g2) && small(t2, g3) && small(t3, g4) {
            break;
        }
        t0 = t3 * xi * inv(n0 + 4) * b4;
    }
    let p = |gv: f64, dv: f64| 4.0 * b3 * gv + b4 * dv;
    #[rustfmt::skip]
    let b = Matrix4::new(
        g1, g2, g3, g4,
        b4 * g4, g1, g2, g3,
        b4 * g3, b4 * g4, g1, g2,
        b4 * g2, b4 * g3, b4 * g4, g1,
    );
    #[rustfmt::skip]
    let db = Matrix4::new(
        d1, d2, d3, d4,
        p(g4, d4), d1, d2, d3,
        p(g3, d3), p(g4, d4), d1, d2,
        p(g2, d2), p(g3, d3), p(g4, d4), d1,
    );
    (b, db)
}

/// [`clamped_clamped_count`] from e^{−λ} and cos λ already at hand.
fn clamped_clamped_count_from(lambda: f64, e: f64, cos: f64) -> usize {
    let i = ComplexField::floor(lambda / core::f64::consts::PI);
    let i = if i.is_finite() && i > 0.0 {
        i as usize
    } else {
        0
    };
    let sech = 2.0 * e / (1.0 + e * e);
    let f = sech - cos; // sign of (1 − cos λ cosh λ)
    let even = i % 2 == 0;
    if (even && f > 0.0) || (!even && f < 0.0) {
        i
    } else {
        i.saturating_sub(1)
    }
}
