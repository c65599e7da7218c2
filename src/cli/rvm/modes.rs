//! `aerolink rvm modes`: natural frequencies, mode shapes at the modules, controllability
//! (Theorem 1) and the gramians (exact and Theorem 2) of a bar with RVMs (RVM Sec. III–IV); for
//! a bar without modules the bare cantilever's modes, controllability and gramians not
//! applicable.

use aerolink::analysis::rvm::bar_file::BarSpec;
use aerolink::analysis::rvm::lyapunov::{
    gramian_exact, lyapunov_residual, Coordinates, GramianMetrics,
};
use aerolink::analysis::rvm::model::{bare_modes, modal_summary};
use serde::Serialize;

use super::super::{print_json, CliError};
use super::{load_spec, rvm_error, undamped, BarArgs};

/// `rvm modal --json`: modes (RVM (3)–(5)), the state-space model (RVM (8)–(10)), Theorem 1's
/// conditions and the controllability gramian, exact (RVM (13)) and Theorem 2's (RVM (15)).
/// Without modules (a bare cantilever) the controllability entries and gramians are `null`;
/// for an undamped bar (ζ = 0) the gramians are.
#[derive(Serialize)]
struct ModalOutput<'a> {
    frequencies_hz: Vec<f64>,
    lambda: &'a [f64],
    damping_ratios: &'a [f64],
    module_positions: Vec<f64>,
    phi_at_modules: &'a [Vec<f64>],
    dphi_at_modules: &'a [Vec<f64>],
    phi_tip: &'a [f64],
    controllable: Option<bool>,
    rank: Option<usize>,
    states: usize,
    conditions: Option<ConditionsOutput>,
    gramian: Option<GramianOutput<'a>>,
    gramian_theorem2: Option<Theorem2Output>,
    notes: ModalNotes,
}

/// Theorem 1's three conditions (RVM Sec. III).
#[derive(Serialize)]
struct ConditionsOutput {
    placing: bool,
    tilting: bool,
    mode_independency: bool,
}

/// The exact gramian (RVM (13)) in both coordinates.
#[derive(Serialize)]
struct GramianOutput<'a> {
    det: f64,
    trace: f64,
    diag: &'a [f64],
    lyapunov_residual: f64,
    det_scaled: f64,
    trace_scaled: f64,
    diag_scaled: &'a [f64],
    lyapunov_residual_scaled: f64,
}

/// Theorem 2's diagonal gramian (RVM (15)) in both coordinates.
#[derive(Serialize)]
struct Theorem2Output {
    det: f64,
    trace: f64,
    det_scaled: f64,
    trace_scaled: f64,
}

/// The gramians' metrics of a damped bar (RVM (13) exact, both coordinates; RVM (15)).
struct Gramians {
    exact: GramianMetrics,
    scaled: GramianMetrics,
    residual: f64,
    residual_scaled: f64,
    theorem2: GramianMetrics,
    theorem2_scaled: GramianMetrics,
}

/// What the entries of [`ModalOutput`] mean.
#[derive(Serialize)]
struct ModalNotes {
    controllability: &'static str,
    gramian: &'static str,
    gramian_theorem2: &'static str,
    phi_at_modules: &'static str,
}

/// `rvm modes` of a bar without modules: the bare cantilever's modes (RVM Sec. III-A); no
/// inputs, so controllability (RVM (11)) and the gramians (RVM (13), (15)) are not applicable.
fn bare_modes_cmd(spec: &BarSpec, json: bool) -> Result<(), CliError> {
    let bare = bare_modes(spec).map_err(rvm_error)?;
    let out = ModalOutput {
        frequencies_hz: bare.frequencies_hz(),
        lambda: &bare.lambda,
        damping_ratios: &bare.zeta,
        module_positions: Vec::new(),
        phi_at_modules: &[],
        dphi_at_modules: &[],
        phi_tip: &bare.phi_tip,
        controllable: None,
        rank: None,
        states: 2 * bare.omega.len(),
        conditions: None,
        gramian: None,
        gramian_theorem2: None,
        notes: ModalNotes {
            controllability: "not applicable: the bar has no modules (no inputs); null entries",
            gramian: "not applicable without modules",
            gramian_theorem2: "not applicable without modules",
            phi_at_modules: "empty: the bar has no modules",
        },
    };
    if json {
        print_json(&out)?;
    } else {
        outln!("frequencies [Hz]: {:?}", bare.frequencies_hz());
        outln!("beta_i l_f: {:?}", bare.lambda);
        outln!("controllable: n/a (the bar has no modules)");
        outln!("gramians: n/a (the bar has no modules)");
    }
    Ok(())
}

/// `rvm modes`: the modal model, Theorem 1 and the gramians of the bar in `args`.
pub fn modes(args: &BarArgs) -> Result<(), CliError> {
    let spec = load_spec(args)?;
    if spec.modules.is_empty() {
        return bare_modes_cmd(&spec, args.json);
    }
    let model = modal_summary(&spec, &spec.modules).map_err(rvm_error)?;
    // Undamped (ζ = 0): the gramians of RVM (13) and (15) are unbounded, not applicable.
    let gramians = if undamped(&spec) {
        None
    } else {
        let q = &model.b * model.b.transpose();
        let exact = gramian_exact(&model, Coordinates::State).map_err(rvm_error)?;
        let scaled = gramian_exact(&model, Coordinates::Energy).map_err(rvm_error)?;
        let res = lyapunov_residual(model.a_state.as_ref(), exact.as_ref(), q.as_ref());
        let res_scaled = lyapunov_residual(model.a_energy.as_ref(), scaled.as_ref(), q.as_ref());
        let t2 = model
            .theorem2
            .as_ref()
            .ok_or_else(|| CliError::input("the gramian needs damping > 0 in every mode"))?;
        Some(Gramians {
            exact: GramianMetrics::of(exact.as_ref()),
            scaled: GramianMetrics::of(scaled.as_ref()),
            residual: res,
            residual_scaled: res_scaled,
            theorem2: GramianMetrics::of_diagonal(&t2.state),
            theorem2_scaled: GramianMetrics::of_diagonal(&t2.energy),
        })
    };
    let c = model.conditions;
    let out = ModalOutput {
        frequencies_hz: model.frequencies_hz(),
        lambda: &model.lambda,
        damping_ratios: &model.zeta,
        module_positions: spec.modules.iter().map(|m| m.position).collect(),
        phi_at_modules: &model.phi_at_modules,
        dphi_at_modules: &model.dphi_at_modules,
        phi_tip: &model.phi_tip,
        controllable: Some(model.controllable()),
        rank: Some(model.rank),
        states: 2 * model.modes(),
        conditions: Some(ConditionsOutput {
            placing: c.placing,
            tilting: c.tilting,
            mode_independency: c.mode_independency,
        }),
        gramian: gramians.as_ref().map(|g| GramianOutput {
            det: g.exact.det,
            trace: g.exact.trace,
            diag: &g.exact.diag,
            lyapunov_residual: g.residual,
            det_scaled: g.scaled.det,
            trace_scaled: g.scaled.trace,
            diag_scaled: &g.scaled.diag,
            lyapunov_residual_scaled: g.residual_scaled,
        }),
        gramian_theorem2: gramians.as_ref().map(|g| Theorem2Output {
            det: g.theorem2.det,
            trace: g.theorem2.trace,
            det_scaled: g.theorem2_scaled.det,
            trace_scaled: g.theorem2_scaled.trace,
        }),
        notes: ModalNotes {
            controllability: "Theorem 1 and the rank of the controllability matrix (eq. 11)",
            gramian: if gramians.is_some() {
                "exact (Lyapunov); plain entries in the state [delta_dot; delta], _scaled entries in the energy-scaled state [delta_dot; Omega delta]"
            } else {
                "not applicable: the bar is undamped (damping ratio 0), its gramian is unbounded; null"
            },
            gramian_theorem2: if gramians.is_some() {
                "eq. (15) diagonal approximation, same two coordinates"
            } else {
                "not applicable: undamped; null"
            },
            phi_at_modules: "[module][mode], mass-normalised under eq. (5), phi_i(l_f) > 0",
        },
    };
    if args.json {
        print_json(&out)?;
    } else {
        outln!("frequencies [Hz]: {:?}", model.frequencies_hz());
        outln!(
            "controllable: {} (rank {} of {}); placing {}, tilting {}, mode independency {}",
            model.controllable(),
            model.rank,
            2 * model.modes(),
            c.placing,
            c.tilting,
            c.mode_independency
        );
        match &gramians {
            Some(g) => {
                outln!(
                    "exact gramian det {:e} tr {:e} (state); det {:e} tr {:e} (energy-scaled)",
                    g.exact.det,
                    g.exact.trace,
                    g.scaled.det,
                    g.scaled.trace
                );
                outln!(
                    "Theorem 2 det {:e} tr {:e} (state); det {:e} tr {:e} (energy-scaled)",
                    g.theorem2.det,
                    g.theorem2.trace,
                    g.theorem2_scaled.det,
                    g.theorem2_scaled.trace
                );
            }
            None => outln!("gramians: n/a (the bar is undamped: damping ratio 0)"),
        }
    }
    Ok(())
}
