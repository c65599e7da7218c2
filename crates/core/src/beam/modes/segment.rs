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
