//! Optimal placement of the modules (RVM paper, Sec. IV-C, Fig. 4): a grid search over module
//! positions for max det W_c and max tr W_c, run in parallel over the cores, followed by a
//! pattern-search refinement of each optimum; the whole map can be kept (the Fig. 4 heat maps).

use aerolink_core::beam::RvmModule;

use super::bar_file::BarSpec;
use super::lyapunov::{gramian_modal, Coordinates, GramianMetrics};
use super::model::{core_model, to_faer, with_sizes};
use super::RvmError;

/// Largest number of grid configurations a search accepts.
pub const MAX_CONFIGURATIONS: usize = 3_000_000;

/// Most worker threads a search accepts ([`PlacementOptions::threads`]).
pub const MAX_THREADS: usize = 256;

/// Which gramian the metrics use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GramianKind {
    /// The exact gramian (Lyapunov equation, modal block solver).
    Exact,
    /// Theorem 2's diagonal approximation, eq. (15).
    Theorem2,
}

/// The controllability metric to maximise.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Metric {
    /// det W_c: volume of the unit-energy reachable ellipsoid.
    Det,
    /// tr W_c: average control energy over random targets.
    Trace,
}

/// Placement search settings.
#[derive(Debug, Clone, PartialEq)]
pub struct PlacementOptions {
    /// Number of modules K (1..=4); their mass, inertia and thrust angle come from the bar
    /// file's modules (module j, or the first).
    pub count: usize,
    /// Grid step \[m\], default 0.005; positions are step, 2·step, … ≤ max_position.
    pub step: f64,
    /// Exact or Theorem 2 gramian.
    pub gramian: GramianKind,
    /// Coordinates of the gramian (default: the state [δ̇; δ], which reproduces Fig. 4's
    /// trace optimum; det is nearly coordinate-independent).
    pub coordinates: Coordinates,
    /// Worker threads; 0 = `available_parallelism`. At most [`MAX_THREADS`]; never more
    /// than there are grid configurations ([`PlacementResult::threads`] says how many ran).
    pub threads: usize,
    /// Keep every grid point's metrics.
    pub keep_map: bool,
}

impl Default for PlacementOptions {
    fn default() -> Self {
        Self {
            count: 2,
            step: 0.005,
            gramian: GramianKind::Exact,
            coordinates: Coordinates::State,
            threads: 0,
            keep_map: false,
        }
    }
}

/// One grid point of the map.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct MapPoint {
    /// Module positions \[m\], ascending.
    pub positions: Vec<f64>,
    /// det W_c (NaN where the model failed).
    pub det: f64,
    /// tr W_c (NaN where the model failed).
    pub trace: f64,
}

/// The optimum of one metric.
#[derive(Debug, Clone, PartialEq)]
pub struct PlacementOptimum {
    /// Refined positions \[m\].
    pub positions: Vec<f64>,
    /// Metric at the refined positions.
    pub value: f64,
    /// Best grid positions \[m\].
    pub grid_positions: Vec<f64>,
    /// Metric at the best grid point.
    pub grid_value: f64,
}

/// Result of a placement search.
#[derive(Debug, Clone, PartialEq)]
pub struct PlacementResult {
    /// The det-optimal placement.
    pub det: PlacementOptimum,
    /// The trace-optimal placement.
    pub trace: PlacementOptimum,
    /// Grid configurations evaluated.
    pub evaluated: usize,
    /// Configurations whose model failed (skipped).
    pub failed: usize,
    /// Every grid point (empty unless `keep_map`).
    pub map: Vec<MapPoint>,
    /// Worker threads that ran: the option (or the cores), capped at the configurations.
    pub threads: usize,
}

impl PlacementResult {
    /// The optimum of `metric`.
    pub fn optimum(&self, metric: Metric) -> &PlacementOptimum {
        match metric {
            Metric::Det => &self.det,
            Metric::Trace => &self.trace,
        }
    }
}

fn metrics_sized<const M: usize, const K: usize, const S: usize>(
    spec: &BarSpec,
    modules: &[RvmModule],
    gramian: GramianKind,
    coordinates: Coordinates,
) -> Result<(f64, f64), RvmError> {
    let (_, ss) = core_model::<M, K, S>(spec, modules, spec.damping)?;
    match gramian {
        GramianKind::Theorem2 => {
            let g = ss.theorem2_gramian()?;
            Ok(match coordinates {
                Coordinates::State => (g.det_state(), g.trace_state()),
                Coordinates::Energy => (g.det_energy(), g.trace_energy()),
            })
        }
        GramianKind::Exact => {
            let omega: Vec<f64> = ss.omega().iter().copied().collect();
            let zeta: Vec<f64> = ss.zeta().iter().copied().collect();
            let beta = to_faer(&ss.beta());
            let w = gramian_modal(&omega, &zeta, beta.as_ref(), coordinates)?;
            let m = GramianMetrics::of(w.as_ref());
            Ok((m.det, m.trace))
        }
    }
}

/// (det W_c, tr W_c) for modules at `positions` (masses etc. from the bar file's modules).
pub fn placement_metrics(
    spec: &BarSpec,
    positions: &[f64],
    gramian: GramianKind,
    coordinates: Coordinates,
) -> Result<(f64, f64), RvmError> {
    let modules: Vec<RvmModule> = positions
        .iter()
        .enumerate()
        .map(|(j, x)| spec.module_template(j, *x))
        .collect();
    with_sizes!(
        spec.modes,
        modules.len(),
        metrics_sized(spec, &modules, gramian, coordinates)
    )
}

/// Every metric at once, for modules at `positions`:
/// `[exact energy det, tr, exact state det, tr, Theorem 2 energy det, tr, Theorem 2 state det, tr]`.
pub fn all_metrics(spec: &BarSpec, positions: &[f64]) -> Result<[f64; 8], RvmError> {
    let modules: Vec<RvmModule> = positions
        .iter()
        .enumerate()
        .map(|(j, x)| spec.module_template(j, *x))
        .collect();
    with_sizes!(spec.modes, modules.len(), all_metrics_sized(spec, &modules))
}

fn all_metrics_sized<const M: usize, const K: usize, const S: usize>(
    spec: &BarSpec,
    modules: &[RvmModule],
) -> Result<[f64; 8], RvmError> {
    let (_, ss) = core_model::<M, K, S>(spec, modules, spec.damping)?;
    let omega: Vec<f64> = ss.omega().iter().copied().collect();
    let zeta: Vec<f64> = ss.zeta().iter().copied().collect();
    let beta = to_faer(&ss.beta());
    let we = GramianMetrics::of(
        gramian_modal(&omega, &zeta, beta.as_ref(), Coordinates::Energy)?.as_ref(),
    );
    let ws = GramianMetrics::of(
        gramian_modal(&omega, &zeta, beta.as_ref(), Coordinates::State)?.as_ref(),
    );
    let t2 = ss.theorem2_gramian()?;
    Ok([
        we.det,
        we.trace,
        ws.det,
        ws.trace,
        t2.det_energy(),
        t2.trace_energy(),
        t2.det_state(),
        t2.trace_state(),
    ])
}

/// All strictly increasing index tuples of length `k` from 0..n.
fn combinations(n: usize, k: usize) -> Vec<Vec<usize>> {
    let mut out = Vec::new();
    let mut current: Vec<usize> = (0..k).collect();
    if k == 0 || k > n {
        return out;
    }
    loop {
        out.push(current.clone());
        // Advance the rightmost index that can move.
        let mut i = k;
        loop {
            if i == 0 {
                return out;
            }
            i -= 1;
            if current[i] < n - k + i {
                break;
            }
            if i == 0 {
                return out;
            }
        }
        current[i] += 1;
        for j in i + 1..k {
            current[j] = current[j - 1] + 1;
        }
    }
}

fn binomial(n: usize, k: usize) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

/// Pattern search from `start` (positions kept ascending, at least 1 µm apart, in
/// (0, max_position]) with the step halving from `step / 2` to 50 µm.
fn refine(
    spec: &BarSpec,
    options: &PlacementOptions,
    metric: Metric,
    start: &[f64],
    start_value: f64,
) -> (Vec<f64>, f64) {
    let pick = |m: (f64, f64)| match metric {
        Metric::Det => m.0,
        Metric::Trace => m.1,
    };
    let mut best = start.to_vec();
    let mut best_value = start_value;
    let mut h = options.step / 2.0;
    let mut evaluations = 0;
    while h > 5e-5 && evaluations < 2000 {
        let mut improved = false;
        for c in 0..best.len() {
            for sign in [-1.0, 1.0] {
                let mut cand = best.clone();
                cand[c] = (cand[c] + sign * h).min(spec.max_position);
                if cand[c] == best[c] {
                    continue;
                }
                let ordered = cand.windows(2).all(|w| w[1] - w[0] > 1e-6);
                let inside = cand.iter().all(|x| *x > 0.0 && *x <= spec.max_position);
                if !(ordered && inside) {
                    continue;
                }
                evaluations += 1;
                if let Ok(m) = placement_metrics(spec, &cand, options.gramian, options.coordinates)
                {
                    let v = pick(m);
                    if v.is_finite() && v > best_value {
                        best = cand;
                        best_value = v;
                        improved = true;
                    }
                }
            }
        }
        if !improved {
            h /= 2.0;
        }
    }
    (best, best_value)
}

/// Grid search for the det- and trace-optimal module positions, then local refinement.
pub fn place(spec: &BarSpec, options: &PlacementOptions) -> Result<PlacementResult, RvmError> {
    if !(1..=4).contains(&options.count) {
        return Err(RvmError::input(format!(
            "--count: number of modules must be 1..=4, got {}",
            options.count
        )));
    }
    if !(options.step.is_finite() && options.step > 0.0) {
        return Err(RvmError::input(format!(
            "--step: grid step must be a finite number > 0, got {}",
            options.step
        )));
    }
    if options.threads > MAX_THREADS {
        return Err(RvmError::input(format!(
            "--threads: at most {MAX_THREADS} worker threads (0 = one per core), got {}",
            options.threads
        )));
    }
    let n = (spec.max_position / options.step + 1e-9).floor() as usize;
    if n < options.count {
        return Err(RvmError::input(format!(
            "--step: {} m leaves only {n} grid positions in (0, {}] for {} modules",
            options.step, spec.max_position, options.count
        )));
    }
    let total = binomial(n, options.count);
    if total > MAX_CONFIGURATIONS as f64 {
        return Err(RvmError::input(format!(
            "--step: {total:.0} configurations exceed {MAX_CONFIGURATIONS}; use a coarser step"
        )));
    }
    // Check the model once so that bad input fails before the parallel loop.
    let first: Vec<f64> = (1..=options.count)
        .map(|g| g as f64 * options.step)
        .collect();
    placement_metrics(spec, &first, options.gramian, options.coordinates)?;
    let combos = combinations(n, options.count);
    let threads = if options.threads > 0 {
        options.threads
    } else {
        std::thread::available_parallelism().map_or(1, |t| t.get())
    }
    .clamp(1, combos.len().max(1));
    // Grid positions step, 2·step, …, clamped so rounding never leaves (0, max_position].
    let position = |g: usize| ((g + 1) as f64 * options.step).min(spec.max_position);
    let mut values = vec![(f64::NAN, f64::NAN); combos.len()];
    let spawned = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|t| {
                let combos = &combos;
                std::thread::Builder::new().spawn_scoped(scope, move || {
                    let mut out = Vec::with_capacity(combos.len() / threads + 1);
                    for (idx, combo) in combos.iter().enumerate().skip(t).step_by(threads) {
                        let xs: Vec<f64> = combo.iter().map(|g| position(*g)).collect();
                        let v = placement_metrics(spec, &xs, options.gramian, options.coordinates)
                            .unwrap_or((f64::NAN, f64::NAN));
                        out.push((idx, v));
                    }
                    out
                })
            })
            .collect();
        let mut spawn_error = None;
        for h in handles {
            match h {
                Ok(h) => {
                    if let Ok(part) = h.join() {
                        for (idx, v) in part {
                            values[idx] = v;
                        }
                    }
                }
                Err(e) => spawn_error = Some(e),
            }
        }
        spawn_error.map_or(Ok(()), Err)
    });
    spawned.map_err(|e| {
        RvmError::failure(format!(
            "placement: cannot start {threads} worker threads ({e}); use fewer (--threads)"
        ))
    })?;
    let failed = values
        .iter()
        .filter(|(d, t)| !(d.is_finite() && t.is_finite()))
        .count();
    let best = |pick: &dyn Fn(&(f64, f64)) -> f64| -> Option<usize> {
        values
            .iter()
            .enumerate()
            .filter(|(_, v)| pick(v).is_finite())
            .max_by(|a, b| pick(a.1).total_cmp(&pick(b.1)))
            .map(|(i, _)| i)
    };
    let optimum = |metric: Metric| -> Result<PlacementOptimum, RvmError> {
        let pick = |v: &(f64, f64)| match metric {
            Metric::Det => v.0,
            Metric::Trace => v.1,
        };
        let i =
            best(&pick).ok_or_else(|| RvmError::failure("placement: every grid point failed"))?;
        let grid_positions: Vec<f64> = combos[i].iter().map(|g| position(*g)).collect();
        let grid_value = pick(&values[i]);
        let (positions, value) = refine(spec, options, metric, &grid_positions, grid_value);
        Ok(PlacementOptimum {
            positions,
            value,
            grid_positions,
            grid_value,
        })
    };
    let det = optimum(Metric::Det)?;
    let trace = optimum(Metric::Trace)?;
    let map = if options.keep_map {
        combos
            .iter()
            .zip(values.iter())
            .map(|(c, v)| MapPoint {
                positions: c.iter().map(|g| position(*g)).collect(),
                det: v.0,
                trace: v.1,
            })
            .collect()
    } else {
        Vec::new()
    };
    Ok(PlacementResult {
        det,
        trace,
        evaluated: combos.len(),
        failed,
        map,
        threads,
    })
}

/// The map as CSV: `l1,…,lK,det,trace`, one grid point per line.
pub fn map_csv(map: &[MapPoint]) -> String {
    let k = map.first().map_or(0, |p| p.positions.len());
    let mut s: String = (1..=k).map(|j| format!("l{j},")).collect();
    s.push_str("det,trace\n");
    for p in map {
        for x in &p.positions {
            s.push_str(&format!("{x},"));
        }
        s.push_str(&format!("{:e},{:e}\n", p.det, p.trace));
    }
    s
}

#[cfg(test)]
mod tests {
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
            assert!((opt.grid_value / want.0 - 1.0).abs() < 1e-12);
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
                                            let xs = [
                                                (c[0] + 1) as f64 * step,
                                                (c[1] + 1) as f64 * step,
                                            ];
                                            (i, all_metrics(spec, &xs).unwrap_or([f64::NAN; 8]))
                                        })
                                        .collect::<Vec<_>>()
                                })
                            })
                            .collect();
                        hs.into_iter().flat_map(|h| h.join().unwrap()).collect()
                    });
                    for range in [2.0, 1.95] {
                        let mut line =
                            format!("m={mass:<4} modes={modes} {dname:<18} max={range:<4}");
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
}
