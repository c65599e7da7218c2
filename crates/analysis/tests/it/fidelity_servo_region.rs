//! Issue 15, item 6: the stability verdicts behind the servo-region tables
//! (`examples/servo_region.rs`) checked by a second method at a few (ω_n, ζ) points:
//! Routh–Hurwitz (core `stability::routh_hurwitz`) against the eigenvalues of the companion
//! matrix for eq. 38, eq. 163 (core's and the written-out form), the conventional attitude
//! loop D_conv and the Padé-delayed eq. 38; the sampled (ZOH) loops at a short period against
//! the continuous roots (ρ ≈ e^{σ T}); the sampled eq. 38 loop against the Jury criterion; and
//! the units of k' (DRAGON (39)): core's analyse_pose reports `k_φp k_τd c I_φ`, D_conv's s⁴
//! coefficient (until 2026-12-17 it divided that by I_Σ once more).
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic,
    clippy::needless_range_loop
)]

#[path = "../../examples/common/servo_model.rs"]
mod servo_model;

use aerolink_core::control::oscillation::{analyse_pose, OscillationReport};
use aerolink_core::control::pose::PoseGains;
use aerolink_core::multilink::quad::{fig6c_attitude, NORMAL_FORM};
use aerolink_core::multilink::{JointAngles, RobotModel, DRAGON_QUAD};
use aerolink_core::stability::{self, routh_hurwitz, GainSet, Polynomial};
use nalgebra::DMatrix;
use servo_model::*;

const POINTS: [(f64, f64); 8] = [
    (25.0, 0.7),
    (25.0, 0.1),
    (25.0, 0.05),
    (10.0, 0.3),
    (40.0, 0.2),
    (94.0, 0.094),
    (94.0, 0.02),
    (250.0, 0.05),
];

/// Largest real part of the roots of `p`, from the companion matrix's eigenvalues.
fn max_real_root(p: &Polynomial) -> f64 {
    let n = p.degree();
    let lead = p.coefficient(n);
    let mut c = DMatrix::<f64>::zeros(n, n);
    for i in 1..n {
        c[(i, i - 1)] = 1.0;
    }
    for i in 0..n {
        c[(i, n - 1)] = -p.coefficient(i) / lead;
    }
    c.complex_eigenvalues()
        .iter()
        .map(|z| z.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

fn check(label: &str, p: &Polynomial) {
    let routh = routh_hurwitz(p).stable;
    let sigma = max_real_root(p);
    assert!(
        sigma.abs() > 1e-9,
        "{label}: a root on the imaginary axis, pick another point"
    );
    assert_eq!(
        routh,
        sigma < 0.0,
        "{label}: Routh {routh} vs max Re root {sigma}"
    );
}

struct Setup {
    model: RobotModel<4>,
    q: JointAngles<4>,
    gains: PoseGains,
    i_phi: f64,
}

fn setup() -> Setup {
    let model = RobotModel::new(DRAGON_QUAD).unwrap();
    let i_phi = model.roll_inertia()[0];
    Setup {
        model,
        q: JointAngles::from_slice(&NORMAL_FORM).unwrap(),
        gains: PoseGains::default(),
        i_phi,
    }
}

fn attitude_loop(s: &Setup, w: f64, z: f64, c: f64) -> AttitudeLoop {
    AttitudeLoop {
        k_p: w * w,
        k_d: 2.0 * z * w,
        k_tau_p: s.gains.ktau_p.x,
        k_tau_i: s.gains.ktau_i.x,
        k_tau_d: s.gains.ktau_d.x,
        c_i_phi: c * s.i_phi,
    }
}

/// Core's analysis of the Fig. 6(c) pose with a servo of natural frequency `w` [rad/s] and
/// damping ratio `z` (k_φ,p = w², k_φ,d = 2 z w) and the set-up's roll inertia.
fn analyse_fig6c(s: &Setup, w: f64, z: f64) -> OscillationReport<4> {
    analyse_pose(
        &s.model,
        &s.q,
        &fig6c_attitude(),
        &s.gains,
        w * w,
        2.0 * z * w,
        s.i_phi,
    )
    .unwrap()
}

#[test]
fn routh_agrees_with_companion_eigenvalues_at_the_table_points() {
    let s = setup();
    for (w, z) in POINTS {
        let r = analyse_fig6c(&s, w, z);
        let x = &r.axes[0];
        let label = format!("omega_n {w}, zeta {z}");
        // Core's eq. 38 with its reported k', and its verdict.
        let set = GainSet {
            k_phi_p: w * w,
            k_phi_d: 2.0 * z * w,
            k_tau_p: s.gains.ktau_p.x,
            k_tau_i: s.gains.ktau_i.x,
            k_tau_d: s.gains.ktau_d.x,
            ..GainSet::default()
        };
        let g = stability::conventional_actuator_polynomial(&set, x.report.k_prime).unwrap();
        check(&format!("{label}: eq. 38 as coded"), &g);
        assert_eq!(
            x.report.conventional_actuator_stable,
            max_real_root(&g) < 0.0
        );
        // eq. 163: core's polynomial equals the written-out one, both checked.
        let l = attitude_loop(&s, w, z, x.coupling);
        let core163 = stability::proposed_attitude_polynomial(&set, l.c_i_phi).unwrap();
        let mine163 = proposed_attitude_polynomial(&l).unwrap();
        for k in 0..=5 {
            assert!(
                (core163.coefficient(k) - mine163.coefficient(k)).abs()
                    < 1e-9 * core163.coefficient(k).abs().max(1.0),
                "{label}: eq. 163 coefficient {k}"
            );
        }
        check(&format!("{label}: eq. 163"), &mine163);
        assert_eq!(
            x.report.proposed_attitude_stable,
            max_real_root(&mine163) < 0.0
        );
        // D_conv and the Padé-delayed eq. 38 (consistent k').
        check(
            &format!("{label}: D_conv"),
            &conventional_attitude_polynomial(&l).unwrap(),
        );
        let k_consistent = l.k_p * l.k_tau_d * l.c_i_phi;
        let tau = 0.0125;
        if w * tau <= 3.0 {
            let p = pade_actuator_polynomial(l.k_p, l.k_d, k_consistent, tau).unwrap();
            check(&format!("{label}: Pade eq. 38"), &p);
            assert_eq!(
                pade_stable(l.k_p, l.k_d, k_consistent, tau),
                max_real_root(&p) < 0.0
            );
        }
    }
}

#[test]
fn k_prime_of_core_is_the_s4_coefficient_of_the_conventional_attitude_loop() {
    // D_conv's s⁴ coefficient is k_φd − k_φp k_τd c I_φ (the roll inertia's reaction,
    // eq. 33, per unit I_Σ cancels the I_Σ of the torque command, eq. 26): core's k' of
    // eq. 39 must be that, not that divided by I_Σ,aa once more (as it was until 2026-12-17).
    // At the source simulator's servo and roll inertia, where the two readings give opposite
    // verdicts.
    let mut s = setup();
    s.i_phi = urdf_roll_inertia();
    let (w, z) = effort_pid_servo(SIM_P, SIM_D, URDF_DAMPING, s.i_phi);
    let r = analyse_fig6c(&s, w, z);
    for ax in &r.axes[..2] {
        let l = attitude_loop(&s, w, z, ax.coupling);
        let d = conventional_attitude_polynomial(&l).unwrap();
        let from_d_conv = l.k_d - d.coefficient(4);
        assert!((from_d_conv - l.k_p * l.k_tau_d * l.c_i_phi).abs() < 1e-9);
        assert!(
            (ax.report.k_prime - from_d_conv).abs() < 1e-9 * from_d_conv.max(1.0),
            "core k' {} vs D_conv's {from_d_conv} (I_Sigma {})",
            ax.report.k_prime,
            ax.inertia
        );
        // Divided by I_Σ,aa (< 1 kg m²) eq. 38 would call this servo unstable; it is not.
        assert!(
            from_d_conv / ax.inertia > l.k_d && ax.report.k_prime < l.k_d,
            "{} {from_d_conv} {}",
            ax.report.k_prime,
            l.k_d
        );
        assert!(ax.report.conventional_actuator_stable);
    }
}

#[test]
fn sampled_loops_tend_to_the_continuous_roots_and_match_jury() {
    let s = setup();
    let period = 1e-3;
    for (w, z) in POINTS {
        let r = analyse_fig6c(&s, w, z);
        let l = attitude_loop(&s, w, z, r.axes[0].coupling);
        for (method, poly) in [
            (
                Method::Conventional,
                conventional_attitude_polynomial(&l).unwrap(),
            ),
            (Method::Proposed, proposed_attitude_polynomial(&l).unwrap()),
        ] {
            let sigma = max_real_root(&poly);
            let rho = sampled_attitude_radius(&l, method, period, 0);
            let sigma_d = rho.ln() / period;
            assert!(
                (sigma_d - sigma).abs() < 0.05 * sigma.abs() + 0.05,
                "omega_n {w}, zeta {z}, {method:?}: sampled {sigma_d} vs continuous {sigma}"
            );
        }
        // Sampled eq. 38 (2 × 2, no latency): Jury for z² + a1 z + a0 vs the eigenvalues.
        for period in [1e-3, 0.025] {
            let k_consistent = l.k_p * l.k_tau_d * l.c_i_phi;
            let a = sampled_closed_loop(l.k_p, l.k_d, k_consistent, period, 0);
            let (tr, det) = (
                a[(0, 0)] + a[(1, 1)],
                a[(0, 0)] * a[(1, 1)] - a[(0, 1)] * a[(1, 0)],
            );
            let (a1, a0) = (-tr, det);
            let jury = a0.abs() < 1.0 && 1.0 + a1 + a0 > 0.0 && 1.0 - a1 + a0 > 0.0;
            let rho = sampled_spectral_radius(l.k_p, l.k_d, k_consistent, period, 0);
            assert_eq!(
                jury,
                rho < 1.0,
                "omega_n {w}, zeta {z}, T {period}: rho {rho}"
            );
        }
    }
}

#[test]
fn the_source_simulators_servo_and_the_zeta_0_1_divergence() {
    let (w, z) = effort_pid_servo(SIM_P, SIM_D, URDF_DAMPING, urdf_roll_inertia());
    // Issue 15: "ω_n ≈ 94 rad/s, ζ ≈ 0.1".
    assert!(
        (w - 93.8).abs() < 0.1 && (z - 0.094).abs() < 0.001,
        "{w} {z}"
    );
    // ω_n 25, ζ 0.1 (where our simulation diverges): eq. 38 alone is stable, the conventional
    // attitude loop with the servo is not, the proposed one is (continuous and at 40 Hz).
    let s = setup();
    let r = analyse_fig6c(&s, 25.0, 0.1);
    assert!(!r.conventional_oscillates && r.proposed_stable);
    let l = attitude_loop(&s, 25.0, 0.1, r.axes[0].coupling);
    assert!(max_real_root(&conventional_attitude_polynomial(&l).unwrap()) > 0.0);
    assert!(max_real_root(&proposed_attitude_polynomial(&l).unwrap()) < 0.0);
    assert!(sampled_attitude_radius(&l, Method::Conventional, 0.025, 0) > 1.0);
    assert!(sampled_attitude_radius(&l, Method::Proposed, 0.025, 0) < 1.0);
}
