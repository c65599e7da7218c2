//! The grid search finds the brute-force optimum of its own grid (recomputed serially), the
//! refinement never loses, the combinations are complete, and bad options are refused.
use super::*;
use aerolink_core::beam::Damping;

fn coarse_spec() -> BarSpec {
    BarSpec::paper_default().unwrap()
}

#[test]
fn combinations_are_all_increasing_tuples() {
    let c = combinations(6, 3);
    assert_eq!(c.len(), 20);
    assert!(c.iter().all(|t| t.windows(2).all(|w| w[0] < w[1])));
    let mut sorted = c.clone();
    sorted.dedup();
    assert_eq!(sorted.len(), 20);
    assert_eq!(combinations(5, 1).len(), 5);
}

#[test]
fn grid_optimum_matches_a_serial_brute_force_and_refinement_never_loses() {
    let spec = coarse_spec();
    let options = PlacementOptions {
        step: 0.1,
        keep_map: true,
        threads: 2,
        ..PlacementOptions::default()
    };
    let result = place(&spec, &options).unwrap();
    assert_eq!(result.evaluated, 171); // C(19, 2): 0.1 … 1.9 ≤ max_position 1.95
    assert_eq!(result.failed, 0);
    // Serial recomputation of every pair.
    let mut best_det = (f64::NEG_INFINITY, vec![]);
    let mut best_trace = (f64::NEG_INFINITY, vec![]);
    for i in 1..=19 {
        for j in i + 1..=19 {
            let xs = vec![i as f64 * 0.1, j as f64 * 0.1];
            let (d, t) =
                placement_metrics(&spec, &xs, GramianKind::Exact, Coordinates::State).unwrap();
            if d > best_det.0 {
                best_det = (d, xs.clone());
            }
            if t > best_trace.0 {
                best_trace = (t, xs);
            }
        }
    }
    for (opt, want) in [(&result.det, &best_det), (&result.trace, &best_trace)] {
        // Continuation (the default solver) against the exact search: 1e-9 relative.
        assert!((opt.grid_value / want.0 - 1.0).abs() < 1e-9);
        for (a, b) in opt.grid_positions.iter().zip(want.1.iter()) {
            assert!((a - b).abs() < 1e-12);
        }
        assert!(opt.value >= opt.grid_value);
        assert!(opt
            .positions
            .iter()
            .all(|x| *x > 0.0 && *x <= spec.max_position));
    }
    assert_eq!(result.map.len(), 171);
    let csv = map_csv(&result.map);
    assert!(csv.starts_with("l1,l2,det,trace\n"));
    assert_eq!(csv.lines().count(), 172);
}

#[test]
fn grid_rounding_never_leaves_the_admissible_range() {
    // 39 × 0.05 = 1.9500000000000002 > 1.95 in floating point: the grid clamps it.
    let spec = coarse_spec();
    let options = PlacementOptions {
        count: 1,
        step: 0.05,
        keep_map: true,
        threads: 1,
        ..PlacementOptions::default()
    };
    let result = place(&spec, &options).unwrap();
    assert_eq!(result.evaluated, 39);
    assert!(result
        .map
        .iter()
        .all(|p| p.positions[0] <= spec.max_position));
    for opt in [&result.det, &result.trace] {
        assert!(opt.positions[0] <= spec.max_position && opt.value >= opt.grid_value);
    }
}

#[test]
fn bad_placement_options_are_refused() {
    let spec = coarse_spec();
    let bad = [
        PlacementOptions {
            count: 0,
            ..PlacementOptions::default()
        },
        PlacementOptions {
            step: -0.1,
            ..PlacementOptions::default()
        },
        PlacementOptions {
            step: 1.5,
            count: 2,
            ..PlacementOptions::default()
        },
    ];
    for o in bad {
        assert!(place(&spec, &o).unwrap_err().bad_input());
    }
    let mut undamped = coarse_spec();
    undamped.damping = Damping::Ratio(0.0);
    let e = place(
        &undamped,
        &PlacementOptions {
            step: 0.5,
            ..PlacementOptions::default()
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("damping"), "{e}");
}

/// Reproduction study of Fig. 4 (run: `cargo test -p aerolink-analysis study -- --ignored
/// --nocapture`): for each assumption set, the det- and trace-optimal pairs on a grid.
#[test]
#[ignore]
fn reproduction_study_for_fig4() {
    let step: f64 = std::env::var("RVM_STUDY_STEP")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0.01);
    let names = ["exact/energy", "exact/state", "thm2/energy", "thm2/state"];
    let masses: Vec<f64> = std::env::var("RVM_STUDY_MASSES")
        .ok()
        .map(|s| s.split(',').filter_map(|x| x.parse().ok()).collect())
        .unwrap_or(vec![0.0, 0.1, 0.25, 0.5]);
    let modes_list: Vec<usize> = std::env::var("RVM_STUDY_MODES")
        .ok()
        .map(|s| s.split(',').filter_map(|x| x.parse().ok()).collect())
        .unwrap_or(vec![3, 4, 5]);
    let dampings = [
        ("zeta=0.01", Damping::Ratio(0.01)),
        (
            "mass-prop a=0.05",
            Damping::Rayleigh {
                alpha: 0.05,
                beta: 0.0,
            },
        ),
        (
            "stiff-prop b=1e-3",
            Damping::Rayleigh {
                alpha: 0.0,
                beta: 1e-3,
            },
        ),
    ];
    let n = (2.0 / step + 1e-9).floor() as usize;
    let radius: f64 = std::env::var("RVM_STUDY_RADIUS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0.09);
    println!("step {step} m, inertia = mass * {radius}^2");
    for &mass in &masses {
        for &modes in &modes_list {
            for (dname, damping) in dampings {
                let mut spec = BarSpec::paper_default().unwrap();
                spec.modes = modes;
                spec.damping = damping;
                for m in spec.modules.iter_mut() {
                    m.mass = mass;
                    m.inertia = mass * radius * radius;
                }
                let combos = combinations(n, 2);
                let results: Vec<(usize, [f64; 8])> = std::thread::scope(|scope| {
                    let hs: Vec<_> = (0..2)
                        .map(|t| {
                            let combos = &combos;
                            let spec = &spec;
                            scope.spawn(move || {
                                combos
                                    .iter()
                                    .enumerate()
                                    .skip(t)
                                    .step_by(2)
                                    .map(|(i, c)| {
                                        let xs =
                                            [(c[0] + 1) as f64 * step, (c[1] + 1) as f64 * step];
                                        (i, all_metrics(spec, &xs).unwrap_or([f64::NAN; 8]))
                                    })
                                    .collect::<Vec<_>>()
                            })
                        })
                        .collect();
                    hs.into_iter().flat_map(|h| h.join().unwrap()).collect()
                });
                for range in [2.0, 1.95] {
                    let mut line = format!("m={mass:<4} modes={modes} {dname:<18} max={range:<4}");
                    for (k, name) in names.iter().enumerate() {
                        for (metric, off) in [("det", 0), ("tr", 1)] {
                            let best = results
                                .iter()
                                .filter(|(i, _)| {
                                    let c = &combos[*i];
                                    ((c[1] + 1) as f64 * step) <= range + 1e-9
                                })
                                .filter(|(_, v)| v[2 * k + off].is_finite())
                                .max_by(|a, b| a.1[2 * k + off].total_cmp(&b.1[2 * k + off]))
                                .unwrap();
                            let c = &combos[best.0];
                            line.push_str(&format!(
                                " | {name} {metric} ({:.3},{:.3})",
                                (c[0] + 1) as f64 * step,
                                (c[1] + 1) as f64 * step
                            ));
                        }
                    }
                    println!("{line}");
                }
            }
        }
    }
}

/// Continuation over the grid (the default solver) against the exact search of every
/// configuration ([`placement_metrics`], `PlacementSolver::Exact`): the map values of a sample of
/// a 1 cm map over the whole 2 m bar agree to 1e-9 relative, and on a coarse grid the whole map
/// and both refined optima are the same.
#[test]
fn continuation_over_the_grid_matches_the_exact_search() {
    let mut spec = coarse_spec();
    spec.max_position = spec.bar.length;
    let options = PlacementOptions {
        step: 0.01,
        keep_map: true,
        threads: 2,
        ..PlacementOptions::default()
    };
    assert_eq!(options.solver, PlacementSolver::Continuation);
    let result = place(&spec, &options).unwrap();
    assert_eq!(result.evaluated, 19_900); // C(200, 2)
    assert_eq!(result.failed, 0);
    // One exact solve starts each of the 199 rows; continuation does nearly all the rest.
    assert!(result.exact_solves < 2_000, "{}", result.exact_solves);
    // The exact search is itself reproducible only to its rounding spread: 1e-8 with a module
    // 1–2 cm from the free end, 1e-5 with two modules 5 cm apart near the clamp (a short, stiff
    // segment makes det K noisy near its roots and the nodal null vector ill-conditioned). The
    // spread is measured here: the exact metrics with the positions moved by 1e-15 to 1e-14 of
    // themselves. Continuation agrees to 1e-9 relative or within three spreads.
    let (mut worst, mut beyond) = (0.0_f64, 0);
    for point in result.map.iter().step_by(97) {
        let exact = |scale: f64| {
            let xs: Vec<f64> = point
                .positions
                .iter()
                .map(|x| (x * scale).min(2.0))
                .collect();
            placement_metrics(&spec, &xs, GramianKind::Exact, Coordinates::State).unwrap()
        };
        let (d, t) = exact(1.0);
        let (mut spread_d, mut spread_t) = (0.0_f64, 0.0_f64);
        for scale in [1e-15, -1e-15, 3e-15, -3e-15, 1e-14, -1e-14].map(|d| 1.0 + d) {
            let (d2, t2) = exact(scale);
            spread_d = spread_d.max((d2 / d - 1.0).abs());
            spread_t = spread_t.max((t2 / t - 1.0).abs());
        }
        let (ed, et) = ((point.det / d - 1.0).abs(), (point.trace / t - 1.0).abs());
        assert!(
            ed <= 1e-9 + 3.0 * spread_d,
            "{:?}: det {ed:e}",
            point.positions
        );
        assert!(
            et <= 1e-9 + 3.0 * spread_t,
            "{:?}: trace {et:e}",
            point.positions
        );
        worst = worst.max(ed).max(et);
        beyond += usize::from(ed.max(et) > 1e-9);
    }
    println!(
        "continuation vs exact on 206 sampled pairs: worst relative {worst:e}, {beyond} beyond 1e-9 \
         (within the exact search's own spread)"
    );
    assert!(beyond <= 20, "{beyond} of 206 pairs beyond 1e-9");

    let coarse = PlacementOptions {
        step: 0.1,
        keep_map: true,
        threads: 2,
        ..PlacementOptions::default()
    };
    let exact = PlacementOptions {
        solver: PlacementSolver::Exact,
        ..coarse.clone()
    };
    let (a, b) = (
        place(&spec, &coarse).unwrap(),
        place(&spec, &exact).unwrap(),
    );
    assert_eq!(b.exact_solves, b.evaluated);
    for (p, q) in a.map.iter().zip(b.map.iter()) {
        assert_eq!(p.positions, q.positions);
        assert!((p.det / q.det - 1.0).abs() < 1e-9 && (p.trace / q.trace - 1.0).abs() < 1e-9);
    }
    for (x, y) in [(&a.det, &b.det), (&a.trace, &b.trace)] {
        assert_eq!(x.grid_positions, y.grid_positions);
        assert!((x.value / y.value - 1.0).abs() < 1e-9);
        for (u, v) in x.positions.iter().zip(y.positions.iter()) {
            assert!((u - v).abs() < 1e-9, "{u} vs {v}");
        }
    }
}
