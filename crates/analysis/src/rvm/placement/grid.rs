//! Evaluation of the placement grid (RVM Sec. IV-C, Fig. 4) on worker threads, by the exact
//! search per configuration or by continuation over the grid.
//!
//! Continuation: the grid configurations are enumerated in lexicographic order, so those that
//! share all but the last module index form a *row* along which only the last module moves, one
//! step at a time. The rows' first configurations are solved first, in order, each from the
//! previous rows' first ones (the first of all by the exact search, [`ModalBeam::new`]); every
//! later configuration of a row starts Newton from the roots λ_i = β_i l_f extrapolated from the
//! row's last four (cubically; fewer at the row's start) and keeps the
//! Wittrick–Williams check that no root is skipped ([`ModalBeam::new_near`], which falls back
//! to the exact search itself). The bar, the module templates and the damping are set up once per
//! row; worker threads claim whole rows from a shared counter, so rows of unequal length balance.

use std::sync::atomic::{AtomicUsize, Ordering};

use aerolink_core::beam::{ModalBeam, RootSearch, RvmModule};
use nalgebra::SVector;

use super::{beam_metrics, placement_metrics, PlacementOptions, PlacementSolver};
use crate::rvm::bar_file::BarSpec;
use crate::rvm::model::with_sizes;
use crate::rvm::RvmError;

/// Metrics of every configuration of `combos` (NaN where the model failed) and the number of
/// configurations solved by the exact search, on `threads` workers.
pub(super) fn evaluate(
    spec: &BarSpec,
    options: &PlacementOptions,
    combos: &[Vec<usize>],
    threads: usize,
    position: &(dyn Fn(usize) -> f64 + Sync),
) -> Result<(Vec<(f64, f64)>, usize), RvmError> {
    match options.solver {
        PlacementSolver::Exact => Ok((
            evaluate_exact(spec, options, combos, threads, position)?,
            combos.len(),
        )),
        PlacementSolver::Continuation => with_sizes!(
            spec.modes,
            options.count,
            evaluate_continued(spec, options, combos, threads, position)
        ),
    }
}

/// Runs `work(t)` on `threads` scoped workers and merges their `(index, value)` results.
fn run_workers<F>(threads: usize, len: usize, work: F) -> Result<(Vec<(f64, f64)>, usize), RvmError>
where
    F: Fn(usize) -> (Vec<(usize, (f64, f64))>, usize) + Sync,
{
    let mut values = vec![(f64::NAN, f64::NAN); len];
    let mut exact = 0;
    let work = &work;
    let spawned = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|t| std::thread::Builder::new().spawn_scoped(scope, move || work(t)))
            .collect();
        let mut spawn_error = None;
        for h in handles {
            match h {
                Ok(h) => {
                    if let Ok((part, solved)) = h.join() {
                        exact += solved;
                        for (idx, v) in part {
                            if let Some(slot) = values.get_mut(idx) {
                                *slot = v;
                            }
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
    Ok((values, exact))
}

/// The reference: the exact search for every configuration, configurations dealt round-robin.
fn evaluate_exact(
    spec: &BarSpec,
    options: &PlacementOptions,
    combos: &[Vec<usize>],
    threads: usize,
    position: &(dyn Fn(usize) -> f64 + Sync),
) -> Result<Vec<(f64, f64)>, RvmError> {
    let (values, _) = run_workers(threads, combos.len(), |t| {
        let mut out = Vec::with_capacity(combos.len() / threads + 1);
        for (idx, combo) in combos.iter().enumerate().skip(t).step_by(threads) {
            let xs: Vec<f64> = combo.iter().map(|g| position(*g)).collect();
            let v = placement_metrics(spec, &xs, options.gramian, options.coordinates)
                .unwrap_or((f64::NAN, f64::NAN));
            out.push((idx, v));
        }
        (out, 0)
    })?;
    Ok(values)
}

/// Index ranges `[start, end)` of the rows: runs of configurations equal but in the last index.
fn rows(combos: &[Vec<usize>]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut start = 0;
    for i in 1..=combos.len() {
        let same = match (combos.get(i), combos.get(start)) {
            (Some(a), Some(b)) => a.split_last().map(|x| x.1) == b.split_last().map(|x| x.1),
            _ => false,
        };
        if !same {
            out.push((start, i));
            start = i;
        }
    }
    out
}

/// The guess for the next configuration of a row from the row's last solutions (oldest first):
/// cubic extrapolation from four, quadratic from three, linear from two, the last one alone;
/// `None` to start.
fn extrapolate<const M: usize>(history: &[SVector<f64, M>]) -> Option<SVector<f64, M>> {
    let guess = match history {
        [.., z, a, b, c] => c * 4.0 - b * 6.0 + a * 4.0 - z,
        [.., a, b, c] => c * 3.0 - b * 3.0 + a,
        [.., b, c] => c * 2.0 - b,
        [c] => *c,
        [] => return None,
    };
    // A guess must be positive and ascending; otherwise take the last solution itself.
    let ordered = guess.iter().zip(guess.iter().skip(1)).all(|(a, b)| a < b);
    if ordered && guess.iter().all(|g| g.is_finite() && *g > 0.0) {
        Some(guess)
    } else {
        history.last().copied()
    }
}

fn evaluate_continued<const M: usize, const K: usize, const S: usize>(
    spec: &BarSpec,
    options: &PlacementOptions,
    combos: &[Vec<usize>],
    threads: usize,
    position: &(dyn Fn(usize) -> f64 + Sync),
) -> Result<(Vec<(f64, f64)>, usize), RvmError> {
    let rows = rows(combos);
    let templates: [RvmModule; K] = core::array::from_fn(|j| spec.module_template(j, 0.0));
    let modules_of = |combo: &[usize]| {
        let mut modules = templates;
        for (m, g) in modules.iter_mut().zip(combo.iter()) {
            m.position = position(*g);
        }
        modules
    };
    // Solves one configuration from the history of its neighbours (oldest first); the metrics,
    // and whether the exact search ran.
    let solve = |combo: &[usize], history: &mut Vec<SVector<f64, M>>| -> ((f64, f64), bool) {
        let modules = modules_of(combo);
        let beam = match extrapolate(history) {
            Some(guess) => ModalBeam::<M, K>::new_near(spec.bar, modules, &guess),
            None => ModalBeam::<M, K>::new(spec.bar, modules),
        };
        match beam {
            Ok(beam) => {
                if history.len() == 4 {
                    history.remove(0);
                }
                history.push(beam.lambda());
                let v = beam_metrics::<M, K, S>(spec, &beam, options.gramian, options.coordinates)
                    .unwrap_or((f64::NAN, f64::NAN));
                (v, beam.root_search() != RootSearch::Continued)
            }
            Err(_) => {
                history.clear();
                ((f64::NAN, f64::NAN), true)
            }
        }
    };
    // The rows' first configurations, in order, by continuation from one row to the next
    // (for two modules both move one step along the diagonal).
    let mut exact = 0;
    let mut diagonal: Vec<SVector<f64, M>> = Vec::with_capacity(4);
    let mut starts = Vec::with_capacity(rows.len());
    for &(start, _) in &rows {
        let combo = combos.get(start).map_or(&[][..], |c| c.as_slice());
        let (v, solved_exactly) = solve(combo, &mut diagonal);
        exact += usize::from(solved_exactly);
        starts.push((v, diagonal.last().copied()));
    }
    let next_row = AtomicUsize::new(0);
    let (values, along_rows) = run_workers(threads, combos.len(), |_| {
        let mut out = Vec::new();
        let mut exact = 0;
        let mut history: Vec<SVector<f64, M>> = Vec::with_capacity(4);
        let claim = || next_row.fetch_add(1, Ordering::Relaxed);
        while let (Some(&(start, end)), Some(&(v, first))) = {
            let r = claim();
            (rows.get(r), starts.get(r))
        } {
            history.clear();
            history.extend(first);
            out.push((start, v));
            for (idx, combo) in combos.iter().enumerate().take(end).skip(start + 1) {
                let (v, solved_exactly) = solve(combo, &mut history);
                exact += usize::from(solved_exactly);
                out.push((idx, v));
            }
        }
        (out, exact)
    })?;
    Ok((values, exact + along_rows))
}

/// (det W_c, tr W_c) and the roots λ_i = β_i l_f for modules at `positions`, by continuation
/// from `guess` (λ of a nearby configuration) or the exact search without one.
pub(super) fn metrics_near(
    spec: &BarSpec,
    positions: &[f64],
    options: &PlacementOptions,
    guess: Option<&[f64]>,
) -> Result<((f64, f64), Vec<f64>), RvmError> {
    with_sizes!(
        spec.modes,
        positions.len(),
        metrics_near_sized(spec, positions, options, guess)
    )
}

fn metrics_near_sized<const M: usize, const K: usize, const S: usize>(
    spec: &BarSpec,
    positions: &[f64],
    options: &PlacementOptions,
    guess: Option<&[f64]>,
) -> Result<((f64, f64), Vec<f64>), RvmError> {
    let modules: [RvmModule; K] = core::array::from_fn(|j| {
        spec.module_template(j, positions.get(j).copied().unwrap_or(f64::NAN))
    });
    let beam = match guess.filter(|g| g.len() == M) {
        Some(g) => ModalBeam::<M, K>::new_near(spec.bar, modules, &SVector::from_column_slice(g))?,
        None => ModalBeam::<M, K>::new(spec.bar, modules)?,
    };
    let metrics = beam_metrics::<M, K, S>(spec, &beam, options.gramian, options.coordinates)?;
    Ok((metrics, beam.lambda().iter().copied().collect()))
}
