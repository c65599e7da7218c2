//! Compiled only under #[cfg(test)]. The continuation path ([`ModalBeam::new_near`]) against the
//! exact search ([`ModalBeam::new`]), an independent computation (bisection on the count from
//! zero, regula falsi, Gauss–Legendre mass normalisation): frequencies, shapes at the modules,
//! slopes and modal loads agree to 1e-10 relative when continuation runs; a bad guess falls
//! back to the exact search and never returns a wrong root.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]

use super::super::segment::segment_stiffness;
use super::*;
use std::vec::Vec;

fn bar() -> BarParams {
    BarParams::rvm_paper()
}

fn relative(a: f64, b: f64, scale: f64) -> f64 {
    (a - b).abs() / scale
}

/// Largest relative difference of every output of the two beams.
fn difference<const M: usize, const K: usize>(a: &ModalBeam<M, K>, b: &ModalBeam<M, K>) -> f64 {
    let mut worst = 0.0_f64;
    for i in 0..M {
        worst = worst.max(relative(a.omega()[i], b.omega()[i], b.omega()[i]));
        worst = worst.max(relative(
            a.modal_load()[i],
            b.modal_load()[i],
            b.modal_load().amax().max(1e-300),
        ));
    }
    let (pa, pb) = (a.phi_at_modules().unwrap(), b.phi_at_modules().unwrap());
    let (da, db) = (a.dphi_at_modules().unwrap(), b.dphi_at_modules().unwrap());
    for i in 0..M {
        // Scale of a mass-normalised shape: its tip value.
        let tip = b.values_at(b.bar().length).unwrap();
        let scale = tip.phi[i].abs();
        for j in 0..K {
            worst = worst.max(relative(pa[(i, j)], pb[(i, j)], scale));
            worst = worst.max(relative(
                da[(i, j)],
                db[(i, j)],
                tip.dphi[i].abs().max(scale),
            ));
        }
        let ta = a.values_at(a.bar().length).unwrap();
        worst = worst.max(relative(ta.phi[i], tip.phi[i], scale));
    }
    worst
}

#[test]
fn continuation_along_a_row_matches_the_exact_search() {
    // The first row of a 1 cm placement grid: module 1 fixed, module 2 moving away.
    let b = bar();
    let mut history: Vec<SVector<f64, 3>> = Vec::new();
    let mut continued = 0;
    let mut worst = 0.0_f64;
    let mut worst_omega = 0.0_f64;
    for g in 1..=180 {
        let modules = [
            RvmModule::new(0.1, 0.6, 4.9e-3),
            RvmModule::new(0.1 + 0.01 * g as f64, 0.6, 4.9e-3),
        ];
        let exact = ModalBeam::<3, 2>::new(b, modules).unwrap();
        // Quadratic extrapolation from the last three configurations, as the placement grid.
        let near = match history.as_slice() {
            [.., a, b2, c] => {
                let guess = c * 3.0 - b2 * 3.0 + a;
                ModalBeam::<3, 2>::new_near(b, modules, &guess).unwrap()
            }
            [.., c] => ModalBeam::<3, 2>::new_near(b, modules, c).unwrap(),
            [] => exact.clone(),
        };
        if near.root_search() == RootSearch::Continued {
            continued += 1;
        }
        assert_eq!(exact.root_search(), RootSearch::Exact);
        worst = worst.max(difference(&near, &exact));
        for (a, e) in near.omega().iter().zip(exact.omega().iter()) {
            worst_omega = worst_omega.max((a / e - 1.0).abs());
        }
        history.push(near.lambda());
    }
    std::println!(
        "continuation vs exact, worst relative difference {worst:e}, {continued} continued"
    );
    // The frequencies agree to the rounding floor of det K; the shapes to the conditioning of
    // the nodal null vector of K(ω), which both paths share (with the modules 4 cm apart the
    // third mode's tip value differs by 2e-9 between the two solvers even at the same β).
    assert!(worst_omega < 1e-10, "{worst_omega:e}");
    assert!(worst < 1e-8, "{worst:e}");
    assert!(
        continued >= 170,
        "continuation ran for {continued} of 179 configurations"
    );
}

#[test]
fn continuation_handles_tip_modules_bare_bars_and_four_modules() {
    let b = bar();
    // A bare bar from a rough guess (its third and fourth roots sit next to poles of K, the
    // clamped–clamped frequencies 7.853 and 10.996: the fallback may run), a module at the free
    // end, four modules.
    let bare = ModalBeam::<4, 0>::new(b, []).unwrap();
    let near = ModalBeam::<4, 0>::new_near(b, [], &(bare.lambda() * 1.001)).unwrap();
    assert!(difference(&near, &bare) < 1e-10);
    let tip = [RvmModule::new(b.length, 0.4, 2e-3)];
    let exact = ModalBeam::<3, 1>::new(b, tip).unwrap();
    let near = ModalBeam::<3, 1>::new_near(b, tip, &(exact.lambda() * 0.999)).unwrap();
    assert_eq!(near.root_search(), RootSearch::Continued);
    assert!(difference(&near, &exact) < 1e-10);
    let four = [
        RvmModule::new(0.3, 0.2, 1e-3),
        RvmModule::new(0.9, 0.6, 4.9e-3),
        RvmModule::new(1.4, 0.1, 0.0),
        RvmModule::new(1.9, 0.5, 3e-3),
    ];
    let exact = ModalBeam::<4, 4>::new(b, four).unwrap();
    let near = ModalBeam::<4, 4>::new_near(b, four, &(exact.lambda() * 1.0005)).unwrap();
    assert_eq!(near.root_search(), RootSearch::Continued);
    assert!(difference(&near, &exact) < 1e-10);
}

#[test]
fn a_guess_next_to_the_wrong_root_falls_back_and_still_finds_every_root() {
    let b = bar();
    let modules = [
        RvmModule::new(0.8, 0.6, 4.9e-3),
        RvmModule::new(1.6, 0.6, 4.9e-3),
    ];
    let exact = ModalBeam::<3, 2>::new(b, modules).unwrap();
    let l = exact.lambda();
    // Guesses that skip the first root, or sit on the second root twice over.
    let bad: Vec<SVector<f64, 3>> = std::vec![
        SVector::from([l[1], l[2], l[2] * 1.5]),
        SVector::from([l[1] * 0.999, l[1], l[1] * 1.001]),
        SVector::from([0.01, 0.02, 0.03]),
        SVector::from([l[0] * 50.0, l[1] * 50.0, l[2] * 50.0]),
    ];
    for guess in bad {
        let near = ModalBeam::<3, 2>::new_near(b, modules, &guess).unwrap();
        assert!(difference(&near, &exact) < 1e-10, "guess {guess:?}");
        if near.root_search() == RootSearch::Continued {
            std::println!("guess {guess:?} converged without the fallback");
        }
    }
    // Not a guess at all: typed errors.
    for guess in [
        SVector::from([f64::NAN, 1.0, 2.0]),
        SVector::from([2.0, 1.0, 3.0]),
        SVector::from([-1.0, 1.0, 3.0]),
    ] {
        assert!(matches!(
            ModalBeam::<3, 2>::new_near(b, modules, &guess),
            Err(Error::InvalidParameter { .. })
        ));
    }
}

#[test]
fn the_segment_stiffness_derivative_matches_central_differences() {
    let ei = bar().flexural_rigidity();
    for (beta, len) in [(0.3, 0.5), (0.9, 1.9), (1.6, 1.3), (2.5, 0.004)] {
        let s = SegmentAt::new(ei, beta, len, true).unwrap();
        // Fourth-order central differences; rounding of K costs ~ε |K| / h.
        let h = 1e-3 * beta;
        let k_at = |d: f64| SegmentAt::new(ei, beta + d, len, true).unwrap().k;
        let fd = ((k_at(h) - k_at(-h)) * 8.0 - (k_at(2.0 * h) - k_at(-2.0 * h))) / (12.0 * h);
        let tolerance = 1e-7 * s.dk.amax() + 1e-14 * s.k.amax() / h;
        assert!((fd - s.dk).amax() < tolerance, "β {beta}, L {len}");
        // And K is the exact path's matrix.
        let k = segment_stiffness(ei, beta, len).unwrap();
        assert!((k - s.k).amax() <= 1e-14 * k.amax());
    }
}
