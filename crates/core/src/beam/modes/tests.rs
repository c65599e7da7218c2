//! Compiled only under #[cfg(test)] (declared `#[cfg(test)] mod tests;` in the parent module).
//! Frequencies against closed-form and published cantilever values (REFERENCES.md), the
//! orthogonality of eq. (5) by an independent panel quadrature, and input validation.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]

use super::*;
use std::vec::Vec;

fn bar() -> BarParams {
    BarParams::rvm_paper()
}

/// Bisection for a sign change of `f` in [a, b].
fn bisect(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let fa = f(a);
    assert!(fa * f(b) < 0.0, "no sign change in [{a}, {b}]");
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if f(m) * fa > 0.0 {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

#[test]
fn gauss_legendre_rule_is_exact_to_degree_15() {
    let mut total = 0.0;
    let mut x14 = 0.0;
    for (x, w) in GAUSS_X.iter().zip(GAUSS_W.iter()) {
        total += 2.0 * w;
        x14 += 2.0 * w * x.powi(14);
    }
    assert!((total - 2.0).abs() < 1e-15);
    assert!((x14 - 2.0 / 15.0).abs() < 1e-15);
}

#[test]
fn bare_cantilever_matches_blevins_roots() {
    // Blevins, Formulas for Natural Frequency and Mode Shape, Table 8-1.
    let published = [1.87510407, 4.69409113, 7.85475744, 10.99554073, 14.13716839];
    let beam = ModalBeam::<5, 0>::new(bar(), []).unwrap();
    for (got, want) in beam.lambda().iter().zip(published) {
        assert!((got / want - 1.0).abs() < 1e-6, "{got} vs {want}");
    }
    // ω = λ² √(EI / (ρA L⁴)).
    let b = bar();
    let scale = (b.flexural_rigidity() / (b.mass_per_length() * b.length.powi(4))).sqrt();
    for (w, want) in beam.omega().iter().zip(published) {
        assert!((w / (want * want * scale) - 1.0).abs() < 2e-6);
    }
}

#[test]
fn tip_mass_matches_published_values() {
    // μ = 1, no rotary inertia: Math. Probl. Eng. 2017, art. 1568019, Table 1 (λ²).
    let b = bar();
    let tip = RvmModule::new(b.length, b.mass_per_length() * b.length, 0.0);
    let beam = ModalBeam::<4, 1>::new(b, [tip]).unwrap();
    let published = [1.557298, 16.25009, 50.89584, 105.1983];
    for (l, want) in beam.lambda().iter().zip(published) {
        assert!((l * l / want - 1.0).abs() < 2e-6, "{} vs {want}", l * l);
    }
}

#[test]
fn tip_mass_and_inertia_solve_the_frequency_equation() {
    // REFERENCES.md: 1 + cos λ cosh λ + μλ(cos λ sinh λ − sin λ cosh λ)
    // − jλ³(cosh λ sin λ + sinh λ cos λ) + μ j λ⁴ (1 − cos λ cosh λ) = 0.
    let (mu, j) = (0.7, 0.02);
    let b = bar();
    let rho_a = b.mass_per_length();
    let tip = RvmModule::new(
        b.length,
        mu * rho_a * b.length,
        j * rho_a * b.length.powi(3),
    );
    let beam = ModalBeam::<4, 1>::new(b, [tip]).unwrap();
    let f = |l: f64| {
        let (c, s, ch, sh) = (l.cos(), l.sin(), l.cosh(), l.sinh());
        (1.0 + c * ch + mu * l * (c * sh - s * ch) - j * l.powi(3) * (ch * s + sh * c)
            + mu * j * l.powi(4) * (1.0 - c * ch))
            / ch
    };
    // Independent roots: scan the equation on a fine grid and bisect each sign change.
    let mut roots = Vec::new();
    let mut x = 0.01;
    while roots.len() < 4 {
        if f(x) * f(x + 1e-3) < 0.0 {
            roots.push(bisect(f, x, x + 1e-3));
        }
        x += 1e-3;
    }
    for (got, want) in beam.lambda().iter().zip(roots) {
        assert!((got / want - 1.0).abs() < 1e-9, "{got} vs {want}");
    }
}

#[test]
fn huge_tip_mass_tends_to_clamped_pinned() {
    // REFERENCES.md: μ → ∞ gives clamped–pinned, λ = 3.92660231, 7.06858275 (modes 2, 3).
    let b = bar();
    let tip = RvmModule::new(b.length, 1e7 * b.mass_per_length() * b.length, 0.0);
    let beam = ModalBeam::<3, 1>::new(b, [tip]).unwrap();
    assert!((beam.lambda()[1] / 3.92660231 - 1.0).abs() < 1e-6);
    assert!((beam.lambda()[2] / 7.06858275 - 1.0).abs() < 1e-6);
}

/// Node of the bare cantilever's second mode, from the classical mode shape.
pub(crate) fn bare_mode2_node(length: f64) -> f64 {
    let lambda = bisect(|l| 1.0 + l.cos() * l.cosh(), 4.0, 5.0);
    let sigma = (lambda.cosh() + lambda.cos()) / (lambda.sinh() + lambda.sin());
    let shape = |u: f64| {
        let z = lambda * u;
        z.cosh() - z.cos() - sigma * (z.sinh() - z.sin())
    };
    bisect(shape, 0.7, 0.85) * length
}

#[test]
fn point_mass_at_a_node_leaves_that_frequency_unchanged() {
    let b = bar();
    let node = bare_mode2_node(b.length);
    assert!((node / b.length - 0.7834).abs() < 1e-4);
    let bare = ModalBeam::<4, 0>::new(b, []).unwrap();
    let loaded = ModalBeam::<4, 1>::new(b, [RvmModule::new(node, 0.3, 0.0)]).unwrap();
    assert!((loaded.omega()[1] / bare.omega()[1] - 1.0).abs() < 1e-10);
    // The other modes move (the mass is not at their nodes).
    assert!(loaded.omega()[0] < bare.omega()[0] * 0.99);
    assert!(loaded.values_at(node).unwrap().phi[1].abs() < 1e-9);
}

#[test]
fn modes_are_orthonormal_under_eq5_and_satisfy_the_energy_identity() {
    let b = bar();
    let modules = [
        RvmModule::new(0.8, 0.35, 4e-3),
        RvmModule::new(1.5, 0.25, 2e-3),
    ];
    let beam = ModalBeam::<4, 2>::new(b, modules).unwrap();
    // Independent quadrature: 3-point Gauss on 10 000 panels whose ends include the module
    // positions (φ'' jumps there when 𝓘 > 0), from point values only.
    let n = 10_000;
    let h = b.length / n as f64;
    let gauss = [
        (-0.774_596_669_241_483_4, 5.0 / 9.0),
        (0.0, 8.0 / 9.0),
        (0.774_596_669_241_483_4, 5.0 / 9.0),
    ];
    let samples: Vec<(f64, ModeValues<4>)> = (0..n)
        .flat_map(|k| gauss.iter().map(move |(g, w)| (k, *g, *w)))
        .map(|(k, g, w)| {
            let x = (k as f64 + 0.5 + 0.5 * g) * h;
            (0.5 * h * w, beam.values_at(x).unwrap())
        })
        .collect();
    let integral =
        |f: &dyn Fn(&ModeValues<4>) -> f64| samples.iter().map(|(w, v)| w * f(v)).sum::<f64>();
    let mut worst = 0.0_f64;
    for i in 0..4 {
        for j in 0..4 {
            let mut mass = b.mass_per_length() * integral(&|v| v.phi[i] * v.phi[j]);
            for m in modules.iter() {
                let v = beam.values_at(m.position).unwrap();
                mass += m.mass * v.phi[i] * v.phi[j] + m.inertia * v.dphi[i] * v.dphi[j];
            }
            let want = if i == j { 1.0 } else { 0.0 };
            worst = worst.max((mass - want).abs());
            assert!((mass - want).abs() < 1e-9, "mass({i},{j}) = {mass}");
            let stiffness = b.flexural_rigidity() * integral(&|v| v.ddphi[i] * v.ddphi[j]);
            let w2 = beam.omega()[i] * beam.omega()[j];
            assert!(
                (stiffness - if i == j { w2 } else { 0.0 }).abs() < 1e-9 * w2,
                "stiffness({i},{j}) = {stiffness} vs {w2}"
            );
        }
    }
    std::println!("largest |eq. (5) inner product − δ_ij| = {worst:e}");
    // Sign convention φ_i(l_f) > 0 and the clamp w(0) = w'(0) = 0.
    let tip = beam.values_at(b.length).unwrap();
    assert!(tip.phi.iter().all(|p| *p > 0.0));
    let root = beam.values_at(0.0).unwrap();
    assert!(root.phi.norm() < 1e-12 && root.dphi.norm() < 1e-10);
}

#[test]
fn short_segments_and_merged_modules_are_handled() {
    let b = bar();
    // Two modules at the same point equal one module with the summed mass and inertia.
    let split = ModalBeam::<3, 2>::new(
        b,
        [
            RvmModule::new(1.2, 0.1, 1e-3),
            RvmModule::new(1.2, 0.2, 2e-3),
        ],
    )
    .unwrap();
    let single = ModalBeam::<3, 1>::new(b, [RvmModule::new(1.2, 0.3, 3e-3)]).unwrap();
    assert!((split.omega() - single.omega()).norm() < 1e-9 * single.omega().norm());
    // A module 5 mm from the clamp (λ ≪ 1 on the first segment) barely moves anything.
    let near = ModalBeam::<3, 1>::new(b, [RvmModule::new(0.005, 0.3, 0.0)]).unwrap();
    let bare = ModalBeam::<3, 0>::new(b, []).unwrap();
    for (a, c) in near.omega().iter().zip(bare.omega().iter()) {
        assert!((a / c - 1.0).abs() < 1e-4 && a <= c);
    }
}

#[test]
fn bad_input_is_rejected_with_a_named_error() {
    let b = bar();
    let nan = RvmModule::new(f64::NAN, 0.1, 0.0);
    assert!(matches!(
        ModalBeam::<2, 1>::new(b, [nan]),
        Err(Error::NonFinite { .. })
    ));
    let negative = RvmModule::new(1.0, -0.1, 0.0);
    assert!(matches!(
        ModalBeam::<2, 1>::new(b, [negative]),
        Err(Error::InvalidParameter { index: 0, .. })
    ));
    let outside = RvmModule::new(2.5, 0.1, 0.0);
    assert!(matches!(
        ModalBeam::<2, 1>::new(b, [outside]),
        Err(Error::OutOfLimits { .. })
    ));
    let mut bad_bar = b;
    bad_bar.youngs_modulus = 0.0;
    assert!(ModalBeam::<2, 0>::new(bad_bar, []).is_err());
    let beam = ModalBeam::<2, 0>::new(b, []).unwrap();
    assert!(beam.values_at(-0.1).is_err());
    assert!(beam.values_at(f64::NAN).is_err());
}
