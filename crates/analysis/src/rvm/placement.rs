//! Optimal placement of the modules (RVM paper, Sec. IV-C, Fig. 4): a grid search over module
//! positions for max det W_c and max tr W_c, run in parallel over the cores, followed by a
//! pattern-search refinement of each optimum; the whole map can be kept (the Fig. 4 heat maps).
//!
//! The modal model of each configuration is solved by continuation over the grid by default
//! ([`PlacementSolver::Continuation`]): the configurations that differ only in the last module
//! form a row; the rows' first configurations are solved in order from one another, and every
//! later configuration starts Newton from the extrapolated roots of its row neighbours
//! ([`ModalBeam::new_near`], checked by the Wittrick–Williams count). The exact search for every
//! configuration ([`PlacementSolver::Exact`]) stays as the reference.

use aerolink_core::beam::{ModalBeam, ModalStateSpace, RvmModule};

use super::bar_file::BarSpec;
use super::lyapunov::{gramian_modal, gramian_modal_metrics, Coordinates, GramianMetrics};
use super::model::{core_model, to_faer, with_sizes};
use super::RvmError;

mod grid;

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

/// How the modal model of each grid configuration is solved.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PlacementSolver {
    /// Continuation over the grid: Newton on det K(ω) from the neighbours' roots, checked by
    /// the Wittrick–Williams count, falling back to the exact search when a check fails
    /// ([`ModalBeam::new_near`]). Same optima as [`PlacementSolver::Exact`]; map values agree
    /// to 1e-9 relative or within the exact search's own rounding spread, which is larger next
    /// to very short segments.
    #[default]
    Continuation,
    /// The exact search from scratch for every configuration ([`ModalBeam::new`]): the
    /// reference.
    Exact,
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
    /// Root search of the modal model (default: continuation over the grid).
    pub solver: PlacementSolver,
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
            solver: PlacementSolver::Continuation,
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
    /// Configurations solved by the exact search: all of them with [`PlacementSolver::Exact`];
    /// with continuation the first one and those where a check failed (mostly a very short
    /// segment, whose det K is too noisy near its roots for the Newton test).
    pub exact_solves: usize,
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
    metrics_of(&ss, gramian, coordinates)
}

/// (det W_c, tr W_c) of a modal beam (Theorem 2's eq. (15) or the exact gramian of Sec. IV-C),
/// without allocating: the per-configuration work of the continuation path.
fn beam_metrics<const M: usize, const K: usize, const S: usize>(
    spec: &BarSpec,
    beam: &ModalBeam<M, K>,
    gramian: GramianKind,
    coordinates: Coordinates,
) -> Result<(f64, f64), RvmError> {
    let ss = ModalStateSpace::<M, K, S>::new(beam, spec.damping)?;
    match gramian {
        GramianKind::Theorem2 => metrics_of(&ss, gramian, coordinates),
        GramianKind::Exact => {
            gramian_modal_metrics::<M, S>(ss.omega(), ss.zeta(), &ss.beta(), coordinates)
        }
    }
}

fn metrics_of<const M: usize, const K: usize, const S: usize>(
    ss: &ModalStateSpace<M, K, S>,
    gramian: GramianKind,
    coordinates: Coordinates,
) -> Result<(f64, f64), RvmError> {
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
    // Continuation: every candidate starts Newton from the current best point's roots.
    let mut guess: Option<Vec<f64>> = None;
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
                let evaluated = match options.solver {
                    PlacementSolver::Exact => {
                        placement_metrics(spec, &cand, options.gramian, options.coordinates)
                            .map(|m| (m, None))
                    }
                    PlacementSolver::Continuation => {
                        grid::metrics_near(spec, &cand, options, guess.as_deref())
                            .map(|(m, lambda)| (m, Some(lambda)))
                    }
                };
                if let Ok((m, lambda)) = evaluated {
                    let v = pick(m);
                    if v.is_finite() && v > best_value {
                        best = cand;
                        best_value = v;
                        improved = true;
                        guess = lambda;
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
        // Short numbers: a max position of 1e-34 m is not printed with 34 zeros.
        let compact = |x: f64| {
            if (1e-4..1e6).contains(&x.abs()) {
                format!("{x}")
            } else {
                format!("{x:e}")
            }
        };
        return Err(RvmError::input(format!(
            "--step / --max-position: a step of {} m leaves only {n} grid positions in (0, {}] m for {} modules",
            compact(options.step),
            compact(spec.max_position),
            options.count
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
    let (values, exact_solves) = grid::evaluate(spec, options, &combos, threads, &position)?;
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
        exact_solves,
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
mod tests;
