//! The Routh–Hurwitz test of `aerolink_core::stability` agrees with the roots: for several
//! hundred polynomials of degree 2–7 (random coefficients, products of chosen roots including
//! roots on the imaginary axis and at the origin, and families whose Routh table has a zero
//! pivot or a zero row), `stable` ⇔ every root has Re s < 0 and `sign_changes` = the number of
//! roots with Re s > 0. Roots come from the eigenvalues of the companion matrix (nalgebra's
//! Schur decomposition) or from the construction itself. Then the loops of the DRAGON paper:
//! eq. 137/147 with Table 2's position gains, and the I_φ boundary of eq. 38–39.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]

use aerolink_core::multilink::quad::{DRAGON_QUAD, LINK_LENGTH, NORMAL_FORM};
use aerolink_core::multilink::{JointAngles, RobotModel};
use aerolink_core::stability::{
    analyse, beta_estimate, c_i_phi_bound, conventional_position_polynomial, critical_roll_inertia,
    proposed_attitude_polynomial, proposed_position_polynomial, routh_hurwitz, GainSet, Polynomial,
};
use nalgebra::{Complex, SMatrix};

use crate::common;
use common::Rng;

/// Roots of `Σ c_k s^k` (ascending, `c_D ≠ 0`) as the eigenvalues of the D × D companion
/// matrix (a macro: nalgebra's Schur decomposition needs a concrete size).
macro_rules! companion_roots {
    ($d:literal, $c:expr) => {{
        let c: &[f64] = $c;
        let lead = c[$d];
        let mut m = SMatrix::<f64, $d, $d>::zeros();
        for i in 1..$d {
            m[(i, i - 1)] = 1.0;
        }
        for i in 0..$d {
            m[(i, $d - 1)] = -c[i] / lead;
        }
        m.complex_eigenvalues()
            .iter()
            .copied()
            .collect::<Vec<Complex<f64>>>()
    }};
}

fn roots(c: &[f64]) -> Vec<Complex<f64>> {
    match c.len() - 1 {
        1 => vec![Complex::new(-c[0] / c[1], 0.0)],
        2 => companion_roots!(2, c),
        3 => companion_roots!(3, c),
        4 => companion_roots!(4, c),
        5 => companion_roots!(5, c),
        6 => companion_roots!(6, c),
        7 => companion_roots!(7, c),
        d => panic!("degree {d}"),
    }
}

/// Ascending coefficients of Π (s − r_k) for roots closed under conjugation.
fn expand(roots: &[Complex<f64>]) -> Vec<f64> {
    let mut c = vec![Complex::new(1.0, 0.0)];
    for r in roots {
        let mut next = vec![Complex::new(0.0, 0.0); c.len() + 1];
        for (k, ck) in c.iter().enumerate() {
            next[k + 1] += *ck;
            next[k] -= *ck * r;
        }
        c = next;
    }
    c.iter().map(|z| z.re).collect()
}

/// Compares the Routh result with the roots; returns false (and checks nothing) when a root is
/// too close to the imaginary axis for the companion eigenvalues to decide.
fn check_against_eigenvalues(label: &str, c: &[f64]) -> bool {
    let r = roots(c);
    let scale = r.iter().map(|z| z.norm()).fold(1.0_f64, f64::max);
    if r.iter().any(|z| z.re.abs() < 1e-6 * scale) {
        return false;
    }
    let rhp = r.iter().filter(|z| z.re > 0.0).count();
    let result = routh_hurwitz(&Polynomial::from_ascending(c).unwrap());
    assert_eq!(
        result.stable,
        rhp == 0,
        "{label}: {c:?} roots {r:?} {result:?}"
    );
    assert_eq!(
        result.sign_changes, rhp,
        "{label}: {c:?} roots {r:?} {result:?}"
    );
    true
}

#[test]
fn routh_hurwitz_agrees_with_companion_eigenvalues_for_random_polynomials() {
    let mut rng = Rng(0x5eed);
    let mut decided = 0;
    let mut stable = 0;
    for case in 0..400 {
        let degree = 2 + rng.index(6);
        let scale = 10f64.powf(rng.uniform(-1.0, 1.0));
        let mut c: Vec<f64> = (0..=degree)
            .map(|k| rng.uniform(-0.3, 3.0) * scale.powi(k as i32))
            .collect();
        if case % 2 == 0 {
            // Mostly positive coefficients, so that both outcomes are common.
            for v in &mut c {
                *v = v.abs();
            }
        }
        if case % 3 == 0 {
            c[degree] = -c[degree].abs() - 0.1;
        }
        if check_against_eigenvalues(&format!("random {case}"), &c) {
            decided += 1;
            let r = routh_hurwitz(&Polynomial::from_ascending(&c).unwrap());
            stable += usize::from(r.stable);
        }
    }
    println!("random: {decided} decided, {stable} stable");
    assert!(decided >= 350, "only {decided} cases decided");
    assert!(
        stable >= 30 && decided - stable >= 30,
        "{stable} stable of {decided}"
    );
}

#[test]
fn routh_hurwitz_agrees_with_constructed_roots_including_the_imaginary_axis() {
    let mut rng = Rng(0xa715);
    let mut marginal = 0;
    for case in 0..200 {
        let degree = 2 + rng.index(6);
        let mut r: Vec<Complex<f64>> = Vec::new();
        let mut axis = false;
        while r.len() < degree {
            let kind = rng.index(if case % 3 == 0 { 4 } else { 3 });
            let re = rng.uniform(0.1, 3.0) * if rng.index(3) == 0 { 1.0 } else { -1.0 };
            let im = rng.uniform(0.2, 3.0);
            if kind == 0 || r.len() + 1 == degree {
                // A real root (at the origin for a few marginal cases).
                if kind == 3 && !r.iter().any(|z| z.norm() == 0.0) {
                    r.push(Complex::new(0.0, 0.0));
                    axis = true;
                } else {
                    r.push(Complex::new(re, 0.0));
                }
            } else if kind == 3 {
                // A conjugate pair on the imaginary axis.
                r.push(Complex::new(0.0, im));
                r.push(Complex::new(0.0, -im));
                axis = true;
            } else {
                r.push(Complex::new(re, im));
                r.push(Complex::new(re, -im));
            }
        }
        let c = expand(&r);
        let rhp = r.iter().filter(|z| z.re > 0.0).count();
        let result = routh_hurwitz(&Polynomial::from_ascending(&c).unwrap());
        assert_eq!(
            result.stable,
            rhp == 0 && !axis,
            "case {case}: roots {r:?} {result:?}"
        );
        assert_eq!(
            result.sign_changes, rhp,
            "case {case}: roots {r:?} {result:?}"
        );
        if axis {
            marginal += 1;
            assert!(result.zero_row, "case {case}: roots {r:?} {result:?}");
        }
    }
    println!("constructed: {marginal} of 200 with roots on the imaginary axis");
    assert!(marginal >= 30, "only {marginal} marginal cases");
}

#[test]
fn zero_pivot_families_follow_the_epsilon_method() {
    let mut rng = Rng(0x2e20);
    let mut decided = 0;
    for case in 0..120 {
        let (a, b) = (rng.uniform(0.2, 3.0), rng.uniform(0.2, 3.0));
        let c = match case % 3 {
            // s⁴ + a s³ + b s² + a b s + d: the s² pivot (a b − a b)/a is 0; two RHP roots.
            0 => vec![rng.uniform(0.2, 3.0), a * b, b, a, 1.0],
            // s⁵ + a s⁴ + b s³ + a b s² + c s + e: the s³ pivot is 0.
            1 => vec![
                rng.uniform(0.2, 3.0),
                rng.uniform(0.2, 3.0),
                a * b,
                b,
                a,
                1.0,
            ],
            // s² · (s² + …) style: missing s¹ coefficient, zero pivot in row 1 of a quartic
            // s⁴ + 0 s³ + b s² + c s + d.
            _ => vec![rng.uniform(0.2, 3.0), rng.uniform(0.2, 3.0), b, 0.0, 1.0],
        };
        let result = routh_hurwitz(&Polynomial::from_ascending(&c).unwrap());
        assert!(
            result.zero_pivot && !result.stable,
            "case {case}: {c:?} {result:?}"
        );
        if check_against_eigenvalues(&format!("zero pivot {case}"), &c) {
            decided += 1;
        }
    }
    println!("zero pivot: {decided} of 120 decided by the eigenvalues");
    assert!(decided >= 100, "only {decided} decided");
    // (s + a)(s² + b): the s¹ row vanishes (auxiliary polynomial a s² + a b).
    for &(a, b) in &[(1.0, 2.0), (0.5, 3.0), (2.5, 0.7)] {
        let c = [a * b, b, a, 1.0];
        let result = routh_hurwitz(&Polynomial::from_ascending(&c).unwrap());
        assert!(result.zero_row && !result.stable && result.sign_changes == 0);
    }
}

fn max_real_part(p: &Polynomial) -> f64 {
    let c = &p.coeffs()[..=p.degree()];
    roots(c)
        .iter()
        .map(|z| z.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

#[test]
fn table2_position_gains_with_a_625_35_servo_are_stable() {
    // K_f,p 3.6, K_f,i 0.03, K_f,d 4 (Table 2), k_φp = 625, k_φd = 35.
    let gains = GainSet {
        k_phi_p: 625.0,
        k_phi_d: 35.0,
        k_f_p: 3.6,
        k_f_i: 0.03,
        k_f_d: 4.0,
        ..GainSet::default()
    };
    let d = conventional_position_polynomial(&gains).unwrap();
    let dp = proposed_position_polynomial(&gains).unwrap();
    assert!(routh_hurwitz(&d).stable);
    assert!(routh_hurwitz(&dp).stable);
    assert!(max_real_part(&d) < 0.0);
    assert!(max_real_part(&dp) < 0.0);
    // A position D gain far beyond what the servo supports destabilises eq. 137 (checked by
    // the roots too), so the test above can fail.
    let bad = GainSet {
        k_f_d: 400.0,
        ..gains
    };
    let d_bad = conventional_position_polynomial(&bad).unwrap();
    assert!(!routh_hurwitz(&d_bad).stable);
    assert!(max_real_part(&d_bad) > 0.0);
}

#[test]
fn roll_inertia_past_the_critical_value_breaks_only_the_conventional_actuator_loop() {
    let model = RobotModel::new(DRAGON_QUAD).unwrap();
    let kin = model
        .kinematics(
            &JointAngles::from_slice(&NORMAL_FORM).unwrap(),
            &[0.0; 4],
            &[0.0; 4],
        )
        .unwrap();
    let i_sigma = kin.inertia[(0, 0)];
    let mass = model.total_mass();
    let g = model.gravity();
    let beta = beta_estimate(mass, g, LINK_LENGTH).unwrap();
    let gains = GainSet::default();
    let i_crit = critical_roll_inertia(&gains, beta, i_sigma).unwrap();
    let i_phi_actual = model.roll_inertia()[0];
    println!(
        "I_sigma,x = {i_sigma:.4} kg m², beta = {beta:.5} rad/(N m), I_phi* = {i_crit:.4} kg m² \
         (actual I_phi = {i_phi_actual:.5} kg m²)"
    );
    assert!(i_phi_actual < i_crit);
    for (factor, expect_conventional) in [(0.0, true), (0.9, true), (1.1, false), (3.0, false)] {
        let i_phi = factor * i_crit;
        let ci = c_i_phi_bound(i_phi, 4, mass, g, LINK_LENGTH).unwrap();
        let report = analyse(&gains, beta, i_phi, i_sigma, ci).unwrap();
        // Independent: roots of s² + (k_φd − k') s + k_φp from the quadratic formula.
        let k_prime = gains.k_phi_p * gains.k_tau_d * beta * i_phi / i_sigma;
        let b = gains.k_phi_d - k_prime;
        let disc = b * b - 4.0 * gains.k_phi_p;
        let max_re = if disc >= 0.0 {
            (-b + disc.sqrt()) / 2.0
        } else {
            -b / 2.0
        };
        assert_eq!(report.conventional_actuator_stable, max_re < 0.0);
        assert_eq!(
            report.conventional_actuator_stable, expect_conventional,
            "factor {factor}"
        );
        assert!((report.margin - b).abs() < 1e-9);
        // The proposed loops do not contain k'; eq. 163 with c I_φ at the eq. 168 bound.
        assert!(
            report.proposed_position_stable && report.proposed_attitude_stable,
            "factor {factor}"
        );
        assert!(report.conventional_position_stable);
        let attitude = proposed_attitude_polynomial(&gains, ci).unwrap();
        assert!(max_real_part(&attitude) < 0.0, "factor {factor}");
        println!(
            "I_phi = {factor:.1} I_phi*: k' = {:.2}, margin = {:.2}, c I_phi = {ci:.2e}, \
             attitude max Re = {:.3}",
            report.k_prime,
            report.margin,
            max_real_part(&attitude)
        );
    }
}
