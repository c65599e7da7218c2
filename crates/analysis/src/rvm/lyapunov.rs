//! The exact controllability gramian W_c = ∫₀^∞ e^{Aτ} B Bᵀ e^{Aᵀτ} dτ (RVM paper, Sec. IV-C),
//! from the Lyapunov equation A W + W Aᵀ + B Bᵀ = 0.
//!
//! Two solvers: the Kronecker form (I ⊗ A + A ⊗ I) vec W = −vec Q with faer's LU (any A, small
//! n), and a modal solver that uses the 2×2-block structure of the modal A: each block pair
//! (i, j) is a 4×4 Sylvester system (fast; used by the placement search).

use faer::linalg::solvers::Solve;
use faer::{Mat, MatRef};
use nalgebra::{Matrix2, Matrix4, SMatrix, SVector, Vector4};

use super::model::ModalSummary;
use super::RvmError;

/// Which state a gramian is expressed in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Coordinates {
    /// x = [δ̇; δ] of eq. (10).
    State,
    /// z = [δ̇; Ω δ], the energy scaling in which Theorem 2 is written.
    Energy,
}

/// Solves A X + X Aᵀ + Q = 0 by the Kronecker form and faer's partial-pivoting LU.
pub fn lyapunov_kronecker(a: MatRef<'_, f64>, q: MatRef<'_, f64>) -> Result<Mat<f64>, RvmError> {
    let n = a.nrows();
    if a.ncols() != n || q.nrows() != n || q.ncols() != n {
        return Err(RvmError::input(
            "Lyapunov equation: A and Q must be square, same size",
        ));
    }
    let nn = n * n;
    // Column-major vec: index i + n j.
    let kron = Mat::from_fn(nn, nn, |row, col| {
        let (i, j) = (row % n, row / n);
        let (p, qq) = (col % n, col / n);
        let mut v = 0.0;
        if j == qq {
            v += a[(i, p)];
        }
        if i == p {
            v += a[(j, qq)];
        }
        v
    });
    let rhs = Mat::from_fn(nn, 1, |row, _| -q[(row % n, row / n)]);
    let sol = kron.partial_piv_lu().solve(&rhs);
    let x = Mat::from_fn(n, n, |i, j| {
        0.5 * (sol[(i + n * j, 0)] + sol[(j + n * i, 0)])
    });
    if x.col_iter().all(|c| c.iter().all(|v| v.is_finite())) {
        Ok(x)
    } else {
        Err(RvmError::failure(
            "Lyapunov equation: singular (A has eigenvalues λ_i + λ_j = 0; is there damping?)",
        ))
    }
}

/// Relative residual ‖A X + X Aᵀ + Q‖_F / (2 ‖A‖_F ‖X‖_F + ‖Q‖_F).
pub fn lyapunov_residual(a: MatRef<'_, f64>, x: MatRef<'_, f64>, q: MatRef<'_, f64>) -> f64 {
    let r = a * x + x * a.transpose() + q;
    r.norm_l2() / (2.0 * a.norm_l2() * x.norm_l2() + q.norm_l2())
}

/// Exact gramian of the modal model in the given coordinates (Kronecker solver). Needs ζ_i > 0.
pub fn gramian_exact(model: &ModalSummary, coordinates: Coordinates) -> Result<Mat<f64>, RvmError> {
    require_damping(&model.zeta)?;
    let a = match coordinates {
        Coordinates::State => &model.a_state,
        Coordinates::Energy => &model.a_energy,
    };
    let q = &model.b * model.b.transpose();
    lyapunov_kronecker(a.as_ref(), q.as_ref())
}

/// Errors unless every damping ratio is > 0 (the gramian integral diverges otherwise).
pub fn require_damping(zeta: &[f64]) -> Result<(), RvmError> {
    match zeta.iter().position(|z| !(*z > 0.0 && z.is_finite())) {
        Some(i) => Err(RvmError::input(format!(
            "the controllability gramian needs damping > 0: mode {} has damping ratio {}",
            i + 1,
            zeta.get(i).copied().unwrap_or(f64::NAN)
        ))),
        None => Ok(()),
    }
}

/// The 2×2 diagonal block of mode i of A.
fn modal_block(omega: f64, zeta: f64, coordinates: Coordinates) -> Matrix2<f64> {
    match coordinates {
        Coordinates::State => Matrix2::new(-2.0 * zeta * omega, -omega * omega, 1.0, 0.0),
        Coordinates::Energy => Matrix2::new(-2.0 * zeta * omega, -omega, omega, 0.0),
    }
}

/// Exact gramian for a modal A (2×2 blocks per mode) from β = b_δm b_δmᵀ: each block pair
/// solves A_i X + X A_jᵀ + [β_ij 0; 0 0] = 0 (4×4). Independent of [`lyapunov_kronecker`].
pub fn gramian_modal(
    omega: &[f64],
    zeta: &[f64],
    beta: MatRef<'_, f64>,
    coordinates: Coordinates,
) -> Result<Mat<f64>, RvmError> {
    require_damping(zeta)?;
    let m = omega.len();
    let mut w = Mat::<f64>::zeros(2 * m, 2 * m);
    for i in 0..m {
        for j in i..m {
            let (x11, x21, x12, x22) = block_pair(omega, zeta, beta[(i, j)], i, j, coordinates)?;
            w[(i, j)] = x11;
            w[(i, j + m)] = x12;
            w[(i + m, j)] = x21;
            w[(i + m, j + m)] = x22;
            w[(j, i)] = x11;
            w[(j + m, i)] = x12;
            w[(j, i + m)] = x21;
            w[(j + m, i + m)] = x22;
        }
    }
    Ok(w)
}

/// Block (i, j) of the modal gramian: A_i X + X A_jᵀ + [β_ij 0; 0 0] = 0 as a 4×4 system,
/// returned as (x11, x21, x12, x22).
fn block_pair(
    omega: &[f64],
    zeta: &[f64],
    beta_ij: f64,
    i: usize,
    j: usize,
    coordinates: Coordinates,
) -> Result<(f64, f64, f64, f64), RvmError> {
    let ai = modal_block(omega[i], zeta[i], coordinates);
    let aj = modal_block(omega[j], zeta[j], coordinates);
    // vec(X) = [x11, x21, x12, x22]; (I ⊗ A_i + A_j ⊗ I) vec X = −vec Q.
    let mut k = Matrix4::zeros();
    for c in 0..2 {
        for r in 0..2 {
            for q in 0..2 {
                for p in 0..2 {
                    let mut v = 0.0;
                    if c == q {
                        v += ai[(r, p)];
                    }
                    if r == p {
                        v += aj[(c, q)];
                    }
                    k[(r + 2 * c, p + 2 * q)] = v;
                }
            }
        }
    }
    let rhs = Vector4::new(-beta_ij, 0.0, 0.0, 0.0);
    let x = k
        .lu()
        .solve(&rhs)
        .ok_or_else(|| RvmError::failure(format!("modal Lyapunov block ({i}, {j}) is singular")))?;
    Ok((x[0], x[1], x[2], x[3]))
}

/// (det W_c, tr W_c) of the exact modal gramian ([`gramian_modal`]) for fixed sizes (M modes,
/// S = 2M states), on the stack: what the placement search needs per configuration (Sec. IV-C).
pub fn gramian_modal_metrics<const M: usize, const S: usize>(
    omega: &SVector<f64, M>,
    zeta: &SVector<f64, M>,
    beta: &SMatrix<f64, M, M>,
    coordinates: Coordinates,
) -> Result<(f64, f64), RvmError> {
    require_damping(zeta.as_slice())?;
    let mut w = SMatrix::<f64, S, S>::zeros();
    for i in 0..M {
        for j in i..M {
            let (x11, x21, x12, x22) = block_pair(
                omega.as_slice(),
                zeta.as_slice(),
                beta[(i, j)],
                i,
                j,
                coordinates,
            )?;
            for (r, c, v) in [
                (i, j, x11),
                (i, j + M, x12),
                (i + M, j, x21),
                (i + M, j + M, x22),
                (j, i, x11),
                (j + M, i, x12),
                (j, i + M, x21),
                (j + M, i + M, x22),
            ] {
                w[(r, c)] = v;
            }
        }
    }
    Ok((determinant(w), w.trace()))
}

/// Determinant by Gaussian elimination with partial pivoting, in place on the stack.
fn determinant<const S: usize>(mut a: SMatrix<f64, S, S>) -> f64 {
    let mut det = 1.0;
    for c in 0..S {
        let pivot = (c..S)
            .max_by(|&x, &y| a[(x, c)].abs().total_cmp(&a[(y, c)].abs()))
            .unwrap_or(c);
        if pivot != c {
            a.swap_rows(pivot, c);
            det = -det;
        }
        let p = a[(c, c)];
        if p == 0.0 {
            return 0.0;
        }
        det *= p;
        for r in c + 1..S {
            let f = a[(r, c)] / p;
            for k in c + 1..S {
                a[(r, k)] -= f * a[(c, k)];
            }
        }
    }
    det
}

/// det, trace and diagonal of a gramian.
#[derive(Debug, Clone, PartialEq)]
pub struct GramianMetrics {
    /// det W_c.
    pub det: f64,
    /// tr W_c.
    pub trace: f64,
    /// diag W_c.
    pub diag: Vec<f64>,
}

impl GramianMetrics {
    /// Metrics of a square matrix.
    pub fn of(w: MatRef<'_, f64>) -> Self {
        let diag: Vec<f64> = (0..w.nrows()).map(|i| w[(i, i)]).collect();
        Self {
            det: w.determinant(),
            trace: diag.iter().sum(),
            diag,
        }
    }

    /// Metrics of a diagonal matrix.
    pub fn of_diagonal(diag: &[f64]) -> Self {
        Self {
            det: diag.iter().product(),
            trace: diag.iter().sum(),
            diag: diag.to_vec(),
        }
    }
}

#[cfg(test)]
mod tests {
    //! The Kronecker solver satisfies its Lyapunov equation, agrees with the independent modal
    //! block solver and with each mode's closed form, and Theorem 2 approaches it as ζ → 0.
    use super::*;
    use crate::rvm::bar_file::BarSpec;
    use crate::rvm::model::modal_summary;
    use aerolink_core::beam::{Damping, RvmModule};

    fn spec(damping: Damping) -> BarSpec {
        let mut s = BarSpec::paper_default().unwrap();
        s.damping = damping;
        s.modes = 4;
        s
    }

    fn modules() -> Vec<RvmModule> {
        vec![
            RvmModule::new(1.15, 0.25, 2e-3),
            RvmModule::new(1.95, 0.25, 2e-3),
        ]
    }

    #[test]
    fn stack_metrics_equal_the_faer_gramians_det_and_trace() {
        let model = modal_summary(&spec(Damping::Ratio(0.02)), &modules()).unwrap();
        let beta = &model.b_modal * model.b_modal.transpose();
        let omega = nalgebra::SVector::<f64, 4>::from_column_slice(&model.omega);
        let zeta = nalgebra::SVector::<f64, 4>::from_column_slice(&model.zeta);
        let b = nalgebra::SMatrix::<f64, 4, 4>::from_fn(|i, j| beta[(i, j)]);
        for coordinates in [Coordinates::State, Coordinates::Energy] {
            let w = gramian_modal(&model.omega, &model.zeta, beta.as_ref(), coordinates).unwrap();
            let m = GramianMetrics::of(w.as_ref());
            let (det, trace) =
                gramian_modal_metrics::<4, 8>(&omega, &zeta, &b, coordinates).unwrap();
            assert!((det / m.det - 1.0).abs() < 1e-12, "{det:e} vs {:e}", m.det);
            assert!((trace / m.trace - 1.0).abs() < 1e-14);
        }
    }

    #[test]
    fn exact_gramian_solves_its_lyapunov_equation_and_matches_the_modal_solver() {
        for damping in [
            Damping::Ratio(0.01),
            Damping::Rayleigh {
                alpha: 0.1,
                beta: 2e-4,
            },
        ] {
            let model = modal_summary(&spec(damping), &modules()).unwrap();
            let beta = &model.b_modal * model.b_modal.transpose();
            for (coords, a) in [
                (Coordinates::State, &model.a_state),
                (Coordinates::Energy, &model.a_energy),
            ] {
                let w = gramian_exact(&model, coords).unwrap();
                let q = &model.b * model.b.transpose();
                let res = lyapunov_residual(a.as_ref(), w.as_ref(), q.as_ref());
                assert!(res < 1e-10, "{coords:?}: residual {res:e}");
                let wm = gramian_modal(&model.omega, &model.zeta, beta.as_ref(), coords).unwrap();
                let diff = (&w - &wm).norm_l2() / w.norm_l2();
                assert!(diff < 1e-9, "{coords:?}: kronecker vs modal {diff:e}");
                // Each mode's diagonal block has the closed form of REFERENCES.md.
                let m = model.modes();
                for i in 0..m {
                    let (om, z) = (model.omega[i], model.zeta[i]);
                    let scale = if coords == Coordinates::State {
                        1.0 / (om * om)
                    } else {
                        1.0
                    };
                    let want = beta[(i, i)] / (4.0 * z * om);
                    assert!((w[(i, i)] / want - 1.0).abs() < 1e-9);
                    assert!((w[(i + m, i + m)] / (want * scale) - 1.0).abs() < 1e-9);
                    assert!(w[(i, i + m)].abs() < 1e-9 * want);
                }
                // The state and energy gramians are related by z = T x.
                if coords == Coordinates::Energy {
                    let ws = gramian_exact(&model, Coordinates::State).unwrap();
                    let t: Vec<f64> = (0..2 * m)
                        .map(|k| if k < m { 1.0 } else { model.omega[k - m] })
                        .collect();
                    let back = Mat::from_fn(2 * m, 2 * m, |r, c| w[(r, c)] / (t[r] * t[c]));
                    assert!((&back - &ws).norm_l2() < 1e-9 * ws.norm_l2());
                }
            }
        }
    }

    #[test]
    fn theorem2_approaches_the_exact_gramian_as_damping_vanishes() {
        let mut errors = Vec::new();
        for zeta in [0.2, 0.05, 0.01, 0.002] {
            let model = modal_summary(&spec(Damping::Ratio(zeta)), &modules()).unwrap();
            let exact = gramian_exact(&model, Coordinates::Energy).unwrap();
            let t2 = model.theorem2.as_ref().unwrap();
            let approx = Mat::from_fn(exact.nrows(), exact.ncols(), |i, j| {
                if i == j {
                    t2.energy[i]
                } else {
                    0.0
                }
            });
            errors.push((&exact - &approx).norm_l2() / exact.norm_l2());
            let det_ratio = GramianMetrics::of_diagonal(&t2.energy).det
                / GramianMetrics::of(exact.as_ref()).det;
            errors.push(det_ratio);
        }
        println!("ζ = 0.2, 0.05, 0.01, 0.002: [relative error, det ratio] = {errors:?}");
        // Relative matrix error falls (roughly ∝ ζ), the det ratio tends to 1.
        let rel: Vec<f64> = errors.iter().step_by(2).copied().collect();
        let det: Vec<f64> = errors.iter().skip(1).step_by(2).copied().collect();
        for w in rel.windows(2) {
            assert!(w[1] < w[0] * 0.6, "{rel:?}");
        }
        assert!(rel[3] < 0.01, "{rel:?}");
        assert!((det[3] - 1.0).abs() < (det[0] - 1.0).abs(), "{det:?}");
        assert!((det[3] - 1.0).abs() < 1e-3, "{det:?}");
    }

    #[test]
    fn undamped_gramian_is_refused_with_a_clear_error() {
        let model = modal_summary(&spec(Damping::Ratio(0.0)), &modules()).unwrap();
        let e = gramian_exact(&model, Coordinates::State).unwrap_err();
        assert!(e.to_string().contains("damping > 0"), "{e}");
        assert!(model.theorem2.is_none());
    }
}
