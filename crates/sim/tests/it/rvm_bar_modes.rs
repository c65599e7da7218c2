//! The rapier bar's first three natural frequencies, measured from a free-vibration run (tip
//! and mid-span deflection, Hann-windowed DFT peaks refined below one bin), agree with the
//! core's exact modal solution (RVM paper, eq. 5: the segmented Euler–Bernoulli bar with the
//! modules' masses and inertias in the jump conditions) within 2 % at the default segment count (20),
//! for the bare bar and with the paper's two modules; the error shrinks as segments are added.
//! Gravity is off and damping zero, so the bar vibrates about its straight configuration, the
//! configuration the linear modal model describes.

use aerolink_analysis::rvm::bar_file::BarSpec;
use aerolink_core::beam::{Damping, ModalBeam, RvmModule};
use aerolink_sim::rvm::spectral_peaks;
use aerolink_sim::rvm::{BarLoads, BarMount, BarWorld, BarWorldConfig};
use nalgebra::Vector2;

fn paper_spec() -> BarSpec {
    let mut spec = BarSpec::paper_default().expect("paper bar");
    spec.damping = Damping::Rayleigh {
        alpha: 0.0,
        beta: 0.0,
    };
    spec
}

fn paper_modules(spec: &BarSpec) -> Vec<RvmModule> {
    vec![spec.module_template(0, 1.15), spec.module_template(1, 1.95)]
}

/// First three natural frequencies \[Hz\] of the rapier bar with `segments` segments.
fn measured(spec: &BarSpec, modules: &[RvmModule], segments: usize, duration: f64) -> Vec<f64> {
    let config = BarWorldConfig {
        segments,
        dt: 0.002,
        gravity: 0.0,
        mount: BarMount::Fixed {
            position: [0.0, 0.0],
        },
    };
    let mut world = BarWorld::new(spec, modules, &config).expect("bar world");
    let length = spec.bar.length;
    let steps = (duration / config.dt) as usize;
    let every = 5;
    let mut signal = Vec::with_capacity(steps / every);
    let stations = world.segment_count();
    let started = std::time::Instant::now();
    for step in 0..steps {
        let mut loads = BarLoads::default();
        if step < 3 {
            // A short kick at the tip and at 0.37 l: excites every mode (no common node).
            loads.point_forces.push((length, Vector2::new(0.0, 4.0)));
            loads
                .point_forces
                .push((0.37 * length, Vector2::new(0.0, -3.0)));
        }
        world.step(&loads);
        if step == 499 {
            println!("1 s of {segments} segments: {:?}", started.elapsed());
        }
        if step.is_multiple_of(every) {
            let (w, _) = world.deflection_profile();
            let tip = w[stations];
            let mid = w[(stations * 11) / 20];
            signal.push(tip + 1.7 * mid);
        }
    }
    spectral_peaks(&signal, config.dt * every as f64, 0.1, 20.0, 3)
}

fn relative_errors(measured: &[f64], exact: &[f64]) -> Vec<f64> {
    measured
        .iter()
        .zip(exact.iter())
        .map(|(m, e)| (m / e - 1.0).abs())
        .collect()
}

#[test]
fn bare_bar_frequencies_match_the_modal_solution() {
    let spec = paper_spec();
    let beam = ModalBeam::<3, 0>::new(spec.bar, []).expect("modal beam");
    let exact: Vec<f64> = beam.frequencies_hz().iter().copied().collect();
    let f = measured(&spec, &[], BarWorldConfig::default().segments, 16.0);
    assert_eq!(f.len(), 3, "peaks {f:?}");
    let err = relative_errors(&f, &exact);
    println!("bare bar: rapier {f:?} Hz, modal {exact:?} Hz, errors {err:?}");
    for e in &err {
        assert!(*e < 0.02, "errors {err:?}");
    }
}

#[test]
fn bar_with_two_modules_frequencies_match_the_modal_solution() {
    let spec = paper_spec();
    let modules = paper_modules(&spec);
    let beam = ModalBeam::<3, 2>::new(spec.bar, [modules[0], modules[1]]).expect("modal beam");
    let exact: Vec<f64> = beam.frequencies_hz().iter().copied().collect();
    let f = measured(&spec, &modules, BarWorldConfig::default().segments, 30.0);
    assert_eq!(f.len(), 3, "peaks {f:?}");
    let err = relative_errors(&f, &exact);
    println!("two modules: rapier {f:?} Hz, modal {exact:?} Hz, errors {err:?}");
    for e in &err {
        assert!(*e < 0.02, "errors {err:?}");
    }
}

#[test]
fn frequency_error_shrinks_as_segments_are_added() {
    let spec = paper_spec();
    let beam = ModalBeam::<3, 0>::new(spec.bar, []).expect("modal beam");
    let exact: Vec<f64> = beam.frequencies_hz().iter().copied().collect();
    let mut previous = f64::INFINITY;
    for n in [5, 10, 20] {
        let f = measured(&spec, &[], n, 16.0);
        let err = relative_errors(&f, &exact);
        let worst = err.iter().cloned().fold(0.0, f64::max);
        println!("{n} segments: rapier {f:?} Hz, errors {err:?}");
        assert!(
            worst < previous,
            "{n} segments: worst error {worst} vs {previous} before"
        );
        previous = worst;
    }
}
