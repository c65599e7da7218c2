//! On an exactly simulated two-mode oscillator (closed-form free response), the filter's
//! deflection error is no worse than the least-squares error alone (well below it with a
//! small process noise), and its velocity error is small against the signal.
use aerolink_scenarios::rvm::estimator::{EstimatorSettings, ModalEstimator};
use nalgebra::{DMatrix, DVector};
use rand::{Rng, SeedableRng};
use rand_distr::StandardNormal;

/// Squared errors (KF deflection, LS deflection, KF velocity, finite differences of the LS
/// deflection as velocity) and the velocity signal.
fn run(process_noise: f64) -> (f64, f64, f64, f64, f64) {
    let w = [1.7_f64, 9.0];
    let zeta = [0.01, 0.003];
    let mut a = DMatrix::zeros(4, 4);
    for i in 0..2 {
        a[(i, i)] = -2.0 * zeta[i] * w[i];
        a[(i, 2 + i)] = -w[i] * w[i];
        a[(2 + i, i)] = 1.0;
    }
    let b = DMatrix::from_row_slice(4, 2, &[0.8, 1.2, -0.9, 1.1, 0.0, 0.0, 0.0, 0.0]);
    let phi_m = DMatrix::from_row_slice(2, 2, &[0.5, -0.9, 1.1, 1.0]);
    let dphi_m = DMatrix::from_row_slice(2, 2, &[0.6, 0.4, 0.7, -1.5]);
    let phi_tip = DVector::from_vec(vec![1.2, 1.3]);
    let settings = EstimatorSettings {
        process_noise,
        ..EstimatorSettings::default()
    };
    let period = 0.005;
    let mut est =
        ModalEstimator::new(&a, &b, &phi_m, &dphi_m, &phi_tip, period, &settings).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    // Free response of each mode: δ_i(t) = A_i e^{−ζωt} cos(ω_d t), closed form.
    let amp = [0.05, 0.004];
    let truth = |t: f64| {
        let mut d = [0.0; 2];
        let mut v = [0.0; 2];
        for i in 0..2 {
            let s = zeta[i] * w[i];
            let wd = w[i] * (1.0 - zeta[i] * zeta[i]).sqrt();
            let e = (-s * t).exp();
            d[i] = amp[i] * e * (wd * t).cos();
            v[i] = amp[i] * e * (-s * (wd * t).cos() - wd * (wd * t).sin());
        }
        (d, v)
    };
    let (mut e_kf, mut e_ls, mut e_v, mut v_sig, mut e_fd) = (0.0, 0.0, 0.0, 0.0, 0.0);
    let mut ls_prev = DVector::<f64>::zeros(2);
    let steps = 2000;
    let zero = DVector::zeros(2);
    for n in 1..=steps {
        let t = n as f64 * period;
        let (d, v) = truth(t);
        let mut y = DVector::zeros(5);
        let noise =
            |rng: &mut rand_chacha::ChaCha8Rng, s: f64| s * rng.sample::<f64, _>(StandardNormal);
        for r in 0..2 {
            y[r] = phi_m[(r, 0)] * d[0]
                + phi_m[(r, 1)] * d[1]
                + noise(&mut rng, settings.position_noise);
            y[2 + r] = dphi_m[(r, 0)] * d[0]
                + dphi_m[(r, 1)] * d[1]
                + noise(&mut rng, settings.angle_noise);
        }
        y[4] = phi_tip[0] * d[0] + phi_tip[1] * d[1] + noise(&mut rng, settings.position_noise);
        est.update(&zero, &y, &zero);
        if n == steps / 4 {
            ls_prev = est.least_squares(&y);
        }
        if n > steps / 4 {
            let ls = est.least_squares(&y);
            let (vh, dh) = est.state();
            for i in 0..2 {
                e_fd += ((ls[i] - ls_prev[i]) / period - v[i]).powi(2);
                e_kf += (dh[i] - d[i]).powi(2);
                e_ls += (ls[i] - d[i]).powi(2);
                e_v += (vh[i] - v[i]).powi(2);
                ls_prev[i] = ls[i];
                v_sig += v[i] * v[i];
            }
        }
    }
    (e_kf, e_ls, e_v, e_fd, v_sig)
}

#[test]
fn kalman_filter_beats_least_squares_on_a_free_vibration() {
    // Default (fast, for unmodelled impulses): deflection no worse than LS, velocity better
    // than differentiating the LS deflections (mean square below half).
    let (e_kf, e_ls, e_v, e_fd, _) = run(EstimatorSettings::default().process_noise);
    assert!(e_kf <= e_ls, "KF {e_kf} vs LS {e_ls}");
    assert!(
        e_v < 0.5 * e_fd,
        "velocity error {e_v} vs finite differences {e_fd}"
    );
    // Trusting the model more filters the noise much better than LS alone.
    let (e_kf, e_ls, e_v, _, v_sig) = run(0.1);
    assert!(e_kf < 0.5 * e_ls, "KF {e_kf} vs LS {e_ls}");
    assert!(e_v < 0.05 * v_sig, "velocity error {e_v} vs signal {v_sig}");
}
