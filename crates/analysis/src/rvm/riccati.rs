//! LQR for the modal vibration dynamics (RVM paper, Sec. IV-D): the continuous algebraic
//! Riccati equation AᵀP + PA − P B R⁻¹ Bᵀ P + Q = 0, solved by the matrix sign function of the
//! Hamiltonian (no stabilising initial gain needed, so ζ = 0 works) and polished by
//! Newton–Kleinman steps; the gain K = R⁻¹ Bᵀ P gives u = −K x.

use faer::linalg::solvers::{DenseSolveCore, Solve, SolveLstsq};
use faer::{Mat, MatRef};

use super::lyapunov::lyapunov_kronecker;
use super::RvmError;

/// The LQR solution.
#[derive(Debug, Clone)]
pub struct LqrSolution {
    /// Gain K (inputs × states) for u = −K x.
    pub gain: Mat<f64>,
    /// Stabilising solution P of the CARE.
    pub p: Mat<f64>,
    /// Relative residual ‖AᵀP + PA − PGP + Q‖_F / (2‖A‖‖P‖ + ‖PGP‖ + ‖Q‖).
    pub residual: f64,
    /// Eigenvalues of A − B K (re, im).
    pub closed_loop_eigenvalues: Vec<(f64, f64)>,
}

/// Relative residual of the CARE for P.
pub fn care_residual(
    a: MatRef<'_, f64>,
    g: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    p: MatRef<'_, f64>,
) -> f64 {
    let pgp = p * g * p;
    let r = a.transpose() * p + p * a - &pgp + q;
    r.norm_l2() / (2.0 * a.norm_l2() * p.norm_l2() + pgp.norm_l2() + q.norm_l2())
}

fn finite(m: &Mat<f64>) -> bool {
    m.col_iter().all(|c| c.iter().all(|v| v.is_finite()))
}

/// Solves the LQR problem for ẋ = A x + B u with cost ∫ xᵀQx + uᵀRu (R positive definite).
pub fn lqr(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
) -> Result<LqrSolution, RvmError> {
    let n = a.nrows();
    let k = b.ncols();
    if a.ncols() != n || b.nrows() != n || q.nrows() != n || q.ncols() != n {
        return Err(RvmError::input(
            "LQR: A (n×n), B (n×k), Q (n×n) sizes disagree",
        ));
    }
    if r.nrows() != k || r.ncols() != k {
        return Err(RvmError::input("LQR: R must be k×k"));
    }
    let r_chol = r
        .llt(faer::Side::Lower)
        .map_err(|_| RvmError::input("LQR: R must be symmetric positive definite"))?;
    let r_inv_bt = r_chol.solve(b.transpose());
    let g = b * &r_inv_bt; // B R⁻¹ Bᵀ
                           // Hamiltonian and its sign function (Newton iteration with determinant scaling).
    let mut z = Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
        (true, true) => a[(i, j)],
        (true, false) => -g[(i, j - n)],
        (false, true) => -q[(i - n, j)],
        (false, false) => -a[(j - n, i - n)],
    });
    let mut converged = false;
    for _ in 0..100 {
        let lu = z.partial_piv_lu();
        let inv = lu.inverse();
        let det = z.determinant().abs();
        let c = if det.is_finite() && det > 0.0 {
            det.powf(-1.0 / (2 * n) as f64)
        } else {
            1.0
        };
        let next = (&z * c + &inv * (1.0 / c)) * 0.5;
        if !finite(&next) {
            return Err(RvmError::failure(
                "LQR: the Hamiltonian has eigenvalues on the imaginary axis (uncontrollable?)",
            ));
        }
        let change = (&next - &z).norm_l2() / next.norm_l2();
        z = next;
        if change < 1e-13 {
            converged = true;
            break;
        }
    }
    if !converged {
        return Err(RvmError::failure(
            "LQR: sign-function iteration did not converge",
        ));
    }
    // [W12; W22 + I] P = −[W11 + I; W21].
    let lhs = Mat::from_fn(2 * n, n, |i, j| {
        z[(i, j + n)] + if i == j + n { 1.0 } else { 0.0 }
    });
    let rhs = Mat::from_fn(2 * n, n, |i, j| {
        -(z[(i, j)] + if i == j { 1.0 } else { 0.0 })
    });
    let p = lhs.qr().solve_lstsq(&rhs);
    let mut p = Mat::from_fn(n, n, |i, j| 0.5 * (p[(i, j)] + p[(j, i)]));
    let mut residual = care_residual(a, g.as_ref(), q, p.as_ref());
    // Newton–Kleinman polish: (A − GP)ᵀ P⁺ + P⁺ (A − GP) + Q + P G P = 0.
    for _ in 0..6 {
        if residual < 1e-14 {
            break;
        }
        let closed = a - &g * &p;
        let rhs = q + &p * &g * &p;
        let candidate = match lyapunov_kronecker(closed.transpose(), rhs.as_ref()) {
            Ok(c) => c,
            Err(_) => break,
        };
        let res = care_residual(a, g.as_ref(), q, candidate.as_ref());
        if res < residual {
            p = candidate;
            residual = res;
        } else {
            break;
        }
    }
    let gain = r_chol.solve(b.transpose() * &p);
    let closed = a - b * &gain;
    let eig = closed
        .eigenvalues()
        .map_err(|_| RvmError::failure("LQR: closed-loop eigenvalues did not converge"))?;
    let closed_loop_eigenvalues: Vec<(f64, f64)> = eig.iter().map(|c| (c.re, c.im)).collect();
    if !finite(&gain) {
        return Err(RvmError::failure("LQR: non-finite gain"));
    }
    Ok(LqrSolution {
        gain,
        p,
        residual,
        closed_loop_eigenvalues,
    })
}

#[cfg(test)]
mod tests {
    //! The CARE residual is recomputed, the closed loop is stable, P is symmetric positive
    //! definite, a scalar case matches its closed form, and the undamped bar works.
    use super::*;
    use crate::rvm::bar_file::BarSpec;
    use crate::rvm::model::modal_summary;
    use aerolink_core::beam::{Damping, RvmModule};

    #[test]
    fn scalar_care_matches_closed_form() {
        // ẋ = a x + b u: p = (a + √(a² + b² q / r)) r / b².
        let (a, b, q, r) = (0.7, 2.0, 3.0, 0.5);
        let sol = lqr(
            Mat::from_fn(1, 1, |_, _| a).as_ref(),
            Mat::from_fn(1, 1, |_, _| b).as_ref(),
            Mat::from_fn(1, 1, |_, _| q).as_ref(),
            Mat::from_fn(1, 1, |_, _| r).as_ref(),
        )
        .unwrap();
        let want = (a + (a * a + b * b * q / r).sqrt()) * r / (b * b);
        assert!((sol.p[(0, 0)] / want - 1.0).abs() < 1e-12);
    }

    #[test]
    fn lqr_on_the_bar_has_small_residual_and_a_stable_closed_loop() {
        for zeta in [0.01, 0.0] {
            let mut spec = BarSpec::paper_default().unwrap();
            spec.damping = Damping::Ratio(zeta);
            spec.modes = 4;
            let modules = [
                RvmModule::new(1.15, 0.25, 2e-3),
                RvmModule::new(1.95, 0.25, 2e-3),
            ];
            let model = modal_summary(&spec, &modules).unwrap();
            let n = model.a_state.nrows();
            let q = Mat::<f64>::identity(n, n);
            let r = Mat::<f64>::identity(2, 2) * 0.1;
            let sol = lqr(
                model.a_state.as_ref(),
                model.b.as_ref(),
                q.as_ref(),
                r.as_ref(),
            )
            .unwrap();
            let g = &model.b * (&model.b.transpose() * 10.0);
            let res = care_residual(
                model.a_state.as_ref(),
                g.as_ref(),
                q.as_ref(),
                sol.p.as_ref(),
            );
            assert!(res <= 1e-9, "ζ = {zeta}: residual {res:e}");
            assert!((res - sol.residual).abs() <= 1e-12);
            assert!(sol.closed_loop_eigenvalues.iter().all(|(re, _)| *re < 0.0));
            let asym = (&sol.p - sol.p.transpose()).norm_l2() / sol.p.norm_l2();
            assert!(asym < 1e-12);
            assert!(
                sol.p.llt(faer::Side::Lower).is_ok(),
                "P not positive definite"
            );
            // u = −K x with K = R⁻¹ Bᵀ P.
            let k = model.b.transpose() * &sol.p * 10.0;
            assert!((&k - &sol.gain).norm_l2() < 1e-9 * k.norm_l2());
        }
    }

    #[test]
    fn core_controller_with_the_lqr_gain_damps_the_bar_faster() {
        use aerolink_core::beam::VibrationController;
        use nalgebra::{SMatrix, SVector};
        let mut spec = BarSpec::paper_default().unwrap();
        spec.modes = 4;
        spec.damping = Damping::Ratio(0.005);
        let modules = spec.modules.clone();
        let model = modal_summary(&spec, &modules).unwrap();
        let q = Mat::<f64>::identity(8, 8);
        let r = Mat::<f64>::identity(2, 2) * 0.01;
        let sol = lqr(
            model.a_state.as_ref(),
            model.b.as_ref(),
            q.as_ref(),
            r.as_ref(),
        )
        .unwrap();
        let gain = SMatrix::<f64, 2, 8>::from_fn(|i, j| sol.gain[(i, j)]);
        let ctrl =
            VibrationController::<4, 2, 8>::new(gain, SVector::zeros(), SVector::zeros()).unwrap();
        let a = SMatrix::<f64, 8, 8>::from_fn(|i, j| model.a_state[(i, j)]);
        let b = SMatrix::<f64, 8, 2>::from_fn(|i, j| model.b[(i, j)]);
        // RK4 of ẋ = A x + B u(x), from a tip-like initial deflection of the first mode.
        let simulate = |closed: bool| {
            let f = |x: &SVector<f64, 8>| {
                let u = if closed {
                    ctrl.thrusts(
                        &x.fixed_rows::<4>(0).into_owned(),
                        &x.fixed_rows::<4>(4).into_owned(),
                    )
                    .unwrap()
                } else {
                    SVector::zeros()
                };
                a * x + b * u
            };
            let mut x = SVector::<f64, 8>::zeros();
            x[4] = 0.05;
            let dt = 1e-3;
            for _ in 0..5000 {
                let k1 = f(&x);
                let k2 = f(&(x + k1 * (dt / 2.0)));
                let k3 = f(&(x + k2 * (dt / 2.0)));
                let k4 = f(&(x + k3 * dt));
                x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0);
            }
            x.norm()
        };
        let open = simulate(false);
        let closed = simulate(true);
        assert!(closed < 0.1 * open, "closed {closed:e} vs open {open:e}");
    }
}
