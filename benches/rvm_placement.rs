//! Criterion benches of the RVM maths: one modal model (the exact segment-wise solution with
//! the Wittrick–Williams root search), the two exact-gramian solvers (Kronecker LU vs modal
//! 2×2 blocks), and the full 400 × 400 placement map of Fig. 4 (5 mm grid on the whole 2 m bar,
//! the 79 800 pairs l₁ < l₂ of the symmetric map, all cores), plus its refinement: by
//! continuation over the grid (the default) and by the exact search per pair (the reference),
//! in the same run, and one modal model by continuation from a neighbour's roots.

use std::hint::black_box;

use aerolink::analysis::rvm::bar_file::BarSpec;
use aerolink::analysis::rvm::lyapunov::{gramian_exact, gramian_modal, Coordinates};
use aerolink::analysis::rvm::model::modal_summary;
use aerolink::analysis::rvm::placement::{place, PlacementOptions, PlacementSolver};
use aerolink::core::beam::{BarParams, ModalBeam, RvmModule};
use criterion::{criterion_group, criterion_main, Criterion};

fn modules() -> [RvmModule; 2] {
    [
        RvmModule::new(1.15, 0.6, 4.9e-3),
        RvmModule::new(1.95, 0.6, 4.9e-3),
    ]
}

fn modal_model(c: &mut Criterion) {
    let bar = BarParams::rvm_paper();
    let mut group = c.benchmark_group("modal_beam");
    group.bench_function("new_m2_k2", |b| {
        b.iter(|| ModalBeam::<2, 2>::new(black_box(bar), black_box(modules())))
    });
    group.bench_function("new_m4_k2", |b| {
        b.iter(|| ModalBeam::<4, 2>::new(black_box(bar), black_box(modules())))
    });
    // Continuation from the roots of the configuration 5 mm away (one grid step).
    let mut neighbour = modules();
    neighbour[1].position -= 0.005;
    let guess = ModalBeam::<2, 2>::new(bar, neighbour)
        .expect("model")
        .lambda();
    group.bench_function("new_near_m2_k2", |b| {
        b.iter(|| ModalBeam::<2, 2>::new_near(black_box(bar), black_box(modules()), &guess))
    });
    group.finish();
}

fn gramians(c: &mut Criterion) {
    let mut spec = BarSpec::paper_default().expect("default bar");
    spec.modes = 4;
    let model = modal_summary(&spec, &modules()).expect("model");
    let beta = &model.b_modal * model.b_modal.transpose();
    let mut group = c.benchmark_group("gramian_m4");
    group.bench_function("kronecker_lu", |b| {
        b.iter(|| gramian_exact(black_box(&model), Coordinates::State))
    });
    group.bench_function("modal_blocks", |b| {
        b.iter(|| {
            gramian_modal(
                black_box(&model.omega),
                &model.zeta,
                beta.as_ref(),
                Coordinates::State,
            )
        })
    });
    group.finish();
}

fn placement_map(c: &mut Criterion) {
    let mut spec = BarSpec::paper_default().expect("default bar");
    spec.max_position = spec.bar.length; // 400 grid positions: 0.005 … 2.000 m
    let options = PlacementOptions {
        step: 0.005,
        keep_map: true,
        ..PlacementOptions::default()
    };
    let exact = PlacementOptions {
        solver: PlacementSolver::Exact,
        ..options.clone()
    };
    let mut group = c.benchmark_group("placement");
    group.sample_size(10);
    group.bench_function("map_400x400_m2", |b| {
        b.iter(|| place(black_box(&spec), black_box(&options)).expect("placement"))
    });
    group.bench_function("map_400x400_m2_exact_reference", |b| {
        b.iter(|| place(black_box(&spec), black_box(&exact)).expect("placement"))
    });
    group.finish();
}

criterion_group!(benches, modal_model, gramians, placement_map);
criterion_main!(benches);
