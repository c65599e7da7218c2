//! `aerolink rvm …`: modal analysis, placement, feed-forward, LQR and module design of a flexible
//! bar with RVMs (RVM paper).
//!
//! The bar comes from `--bar FILE` (TOML, see `models/rvm_paper_bar.toml`) or the built-in
//! default (the paper's 2 m aluminium bar with two modules of assumed mass and inertia).
//! `--modules x:m:I[:θ],…` replaces the file's modules (position \[m\], mass \[kg\], inertia
//! [kg m²], optional thrust angle \[rad\]).

use std::path::PathBuf;

use aerolink::analysis::rvm::bar_file::BarSpec;
use aerolink::analysis::rvm::design::DesignResiduals;
use aerolink::analysis::rvm::design::{optimise_design, DesignOptions};
use aerolink::analysis::rvm::faer::Mat;
use aerolink::analysis::rvm::lyapunov::Coordinates;
use aerolink::analysis::rvm::model::{feedforward, modal_summary};
use aerolink::analysis::rvm::placement::{map_csv, place, GramianKind, Metric, PlacementOptions};
use aerolink::analysis::rvm::riccati::lqr;
use aerolink::analysis::rvm::RvmError;
use aerolink::core::beam::{Damping, RvmModule};
use clap::{Args, Subcommand, ValueEnum};
use serde::Serialize;

use super::{print_json, CliError};

mod modes;

/// RVM subcommands.
#[derive(Debug, Subcommand)]
pub enum RvmCommand {
    /// Natural frequencies, mode shapes at the modules, controllability (Theorem 1) and gramians
    /// (exact and Theorem 2). A bar without modules gives the bare cantilever's modes, with
    /// controllability and gramians not applicable (null in JSON, n/a in text).
    Modes(ModesArgs),
    /// Optimal module placement: grid search for max det W_c / max tr W_c (Fig. 4).
    Place(PlaceArgs),
    /// Gravity feed-forward thrusts and equilibrium deflection (Sec. IV-A).
    Feedforward(FeedforwardArgs),
    /// LQR gain for the modal vibration dynamics (Sec. IV-D), with the Riccati residual.
    Lqr(LqrArgs),
    /// Module design optimisation, eq. (1)–(4): rotor positions r_i and directions u_i.
    Design(DesignArgs),
}

/// Options shared by the commands that read a bar.
#[derive(Debug, Args)]
pub struct BarArgs {
    /// Bar description file (TOML); default: the built-in paper bar.
    #[arg(long, value_name = "FILE")]
    bar: Option<PathBuf>,
    /// Modules as x:m:I[:θ] entries, comma-separated (replaces the file's modules).
    #[arg(long, value_name = "X:M:I,…", allow_hyphen_values = true)]
    modules: Option<String>,
    /// Number of modes m (1..=8), replaces the file's `modes`.
    #[arg(long, allow_hyphen_values = true)]
    modes: Option<usize>,
    /// Damping ratio ζ for every mode, 0 or in [1e-6, 100]; replaces the file's damping.
    #[arg(long, allow_hyphen_values = true)]
    damping_ratio: Option<f64>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

/// `rvm modes`.
#[derive(Debug, Args)]
pub struct ModesArgs {
    #[command(flatten)]
    bar: BarArgs,
}

/// `rvm place`.
#[derive(Debug, Args)]
pub struct PlaceArgs {
    #[command(flatten)]
    bar: BarArgs,
    /// Number of modules K (1..=4).
    #[arg(long, default_value_t = 2, allow_hyphen_values = true)]
    count: usize,
    /// Metric to report.
    #[arg(long, value_enum, default_value_t = MetricArg::Det)]
    metric: MetricArg,
    /// Grid step \[m\].
    #[arg(long, default_value_t = 0.005, allow_hyphen_values = true)]
    step: f64,
    /// Gramian used by the metric.
    #[arg(long, value_enum, default_value_t = GramianArg::Exact)]
    gramian: GramianArg,
    /// State coordinates of the gramian.
    #[arg(long, value_enum, default_value_t = CoordinatesArg::State)]
    coordinates: CoordinatesArg,
    /// Upper end of the admissible range \[m\] (replaces the file's max_position).
    #[arg(long, allow_hyphen_values = true)]
    max_position: Option<f64>,
    /// Write the whole map (l1,…,lK,det,trace) as CSV to FILE (.json for JSON).
    #[arg(long, value_name = "FILE")]
    map: Option<PathBuf>,
    /// Worker threads (default 0: one per core; at most 256, and never more than the grid
    /// configurations: a larger count is capped and the JSON's `threads` says how many ran).
    #[arg(long, default_value_t = 0, allow_hyphen_values = true)]
    threads: usize,
}

/// `rvm feedforward`.
#[derive(Debug, Args)]
pub struct FeedforwardArgs {
    #[command(flatten)]
    bar: BarArgs,
    /// Bar angle above the horizontal \[rad\], in [-π, π].
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    angle: f64,
    /// Gravity [m/s²], |g| ≤ 98.1.
    #[arg(long, default_value_t = aerolink::core::beam::feedforward::STANDARD_GRAVITY, allow_hyphen_values = true)]
    gravity: f64,
}

/// `rvm lqr`.
#[derive(Debug, Args)]
pub struct LqrArgs {
    #[command(flatten)]
    bar: BarArgs,
    /// State weight Q = q I (state [δ̇; δ]), in [1e-12, 1e12].
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    q_weight: f64,
    /// Input weight R = r I, in [1e-12, 1e12].
    #[arg(long, default_value_t = 0.1, allow_hyphen_values = true)]
    r_weight: f64,
}

/// `rvm design`.
#[derive(Debug, Args)]
pub struct DesignArgs {
    /// Maximum rotor distance r_max \[m\] (paper: 0.15), at most 10.
    #[arg(long, default_value_t = DesignOptions::default().r_max, allow_hyphen_values = true)]
    r_max: f64,
    /// Rotor moment-to-thrust ratio γ \[m\] (assumed; the paper gives no value), |γ| ≤ 1.
    #[arg(long, default_value_t = DesignOptions::default().gamma, allow_hyphen_values = true)]
    gamma: f64,
    /// Minimum airflow-axis distance d_aero \[m\] (assumed).
    #[arg(long, default_value_t = DesignOptions::default().d_aero, allow_hyphen_values = true)]
    d_aero: f64,
    /// Multi-start count (1..=1000).
    #[arg(long, default_value_t = DesignOptions::default().starts, allow_hyphen_values = true)]
    starts: usize,
    /// Angle samples per direction angle for the dense feasibility check (at most 30).
    #[arg(long, default_value_t = DesignOptions::default().check_samples, allow_hyphen_values = true)]
    check_samples: usize,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

/// Metrics on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MetricArg {
    /// det W_c.
    Det,
    /// tr W_c.
    Trace,
}

/// Gramians on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum GramianArg {
    /// Exact (Lyapunov).
    Exact,
    /// Theorem 2's diagonal approximation.
    Theorem2,
}

/// Coordinates on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum CoordinatesArg {
    /// x = [δ̇; δ].
    State,
    /// z = [δ̇; Ω δ] (Theorem 2's scaling).
    Energy,
}

fn rvm_error(e: RvmError) -> CliError {
    if e.bad_input() {
        CliError::input(e.to_string())
    } else {
        CliError::failure(e.to_string())
    }
}

/// Parses `x:m:I[:θ],…`.
fn parse_modules(text: &str) -> Result<Vec<RvmModule>, CliError> {
    text.split(',')
        .enumerate()
        .map(|(j, entry)| {
            let fields: Vec<&str> = entry.trim().split(':').collect();
            if !(3..=4).contains(&fields.len()) {
                return Err(CliError::input(format!(
                    "--modules: entry {j} ({entry:?}) must be x:m:I or x:m:I:theta"
                )));
            }
            let mut v = [0.0; 4];
            for (k, f) in fields.iter().enumerate() {
                let x: f64 = f.trim().parse().map_err(|_| {
                    CliError::input(format!(
                        "--modules: entry {j} field {k} ({f:?}) is not a number"
                    ))
                })?;
                if !x.is_finite() {
                    return Err(CliError::input(format!(
                        "--modules: entry {j} field {k} is not finite"
                    )));
                }
                v[k] = x;
            }
            Ok(RvmModule {
                position: v[0],
                mass: v[1],
                inertia: v[2],
                thrust_angle: v[3],
            })
        })
        .collect()
}

/// Largest |`--gravity`| of `rvm feedforward` [m/s²] (10 g).
pub const MAX_GRAVITY: f64 = 98.1;
/// Smallest non-zero `--damping-ratio`.
pub const MIN_DAMPING_RATIO: f64 = 1e-6;
/// Largest `--damping-ratio`.
pub const MAX_DAMPING_RATIO: f64 = 100.0;
/// Bounds of the LQR weights `--q-weight`, `--r-weight` (checked: the Riccati solve converges
/// over the whole square).
pub const LQR_WEIGHT_RANGE: (f64, f64) = (1e-12, 1e12);

/// Loads the bar and applies the overrides; validates the modules against the bar.
fn load_spec(args: &BarArgs) -> Result<BarSpec, CliError> {
    let mut spec = match &args.bar {
        Some(path) => BarSpec::from_file(path),
        None => BarSpec::paper_default(),
    }
    .map_err(rvm_error)?;
    if let Some(text) = &args.modules {
        spec.modules = parse_modules(text)?;
        if spec.modules.len() > 4 {
            return Err(CliError::input("--modules: at most 4 modules"));
        }
        for (j, m) in spec.modules.iter().enumerate() {
            aerolink::core::beam::check_module_on_bar(m, j, &spec.bar)
                .map_err(|e| CliError::input(format!("--modules: entry {j}: {e}")))?;
        }
    }
    if let Some(m) = args.modes {
        if !(1..=8).contains(&m) {
            return Err(CliError::input(format!("--modes: must be 1..=8, got {m}")));
        }
        spec.modes = m;
    }
    if let Some(z) = args.damping_ratio {
        // Below 1e-6 the modal Lyapunov blocks are singular in f64, above 100 the overdamped
        // eigenvalues spread beyond what the solvers resolve.
        if !(z == 0.0 || (MIN_DAMPING_RATIO..=MAX_DAMPING_RATIO).contains(&z)) {
            return Err(CliError::input(format!(
                "--damping-ratio: must be 0 or in [{MIN_DAMPING_RATIO:e}, {MAX_DAMPING_RATIO}], got {}",
                super::output::num(z)
            )));
        }
        spec.damping = Damping::Ratio(z);
    }
    Ok(spec)
}

/// Whether every mode of the bar is undamped (ζ = 0): its controllability gramian (RVM (13))
/// is then unbounded.
fn undamped(spec: &BarSpec) -> bool {
    match spec.damping {
        Damping::Ratio(zeta) => zeta <= 0.0,
        Damping::Rayleigh { alpha, beta } => alpha <= 0.0 && beta <= 0.0,
    }
}

/// Refuses an undamped bar for `command`, which needs the gramian, naming `--damping-ratio` or
/// the bar file's damping keys (whichever set it).
fn require_damping(spec: &BarSpec, args: &BarArgs, command: &str) -> Result<(), CliError> {
    if !undamped(spec) {
        return Ok(());
    }
    let source = if args.damping_ratio.is_some() {
        "--damping-ratio"
    } else {
        "the bar file's damping (damping_ratio, or rayleigh_alpha and rayleigh_beta)"
    };
    Err(CliError::input(format!(
        "{source}: `{command}` needs damping > 0 (the controllability gramian of an undamped bar is unbounded)"
    )))
}

fn require_modules(spec: &BarSpec) -> Result<(), CliError> {
    if spec.modules.is_empty() {
        Err(CliError::input(
            "the bar has no modules: add [[module]] entries or --modules x:m:I",
        ))
    } else {
        Ok(())
    }
}

/// `rvm place --json` (RVM Sec. IV-B).
#[derive(Serialize)]
struct PlacementOutput<'a> {
    positions: &'a [f64],
    metric: f64,
    metric_name: String,
    grid_positions: &'a [f64],
    grid_metric: f64,
    other_metric: OtherOptimumOutput<'a>,
    gramian: String,
    coordinates: String,
    step: f64,
    max_position: f64,
    modes: usize,
    evaluated: usize,
    failed: usize,
    threads: usize,
    map: Option<String>,
}

/// The optimum of the other metric, in the same run.
#[derive(Serialize)]
struct OtherOptimumOutput<'a> {
    name: String,
    positions: &'a [f64],
    metric: f64,
    grid_positions: &'a [f64],
    grid_metric: f64,
}

/// `rvm feedforward --json`: gravity compensation (RVM Sec. IV-C).
#[derive(Serialize)]
struct FeedforwardOutput<'a> {
    thrusts: &'a [f64],
    delta_e: &'a [f64],
    tip_deflection_before: f64,
    tip_deflection_after: f64,
    module_positions: Vec<f64>,
    angle: f64,
    modes: usize,
}

/// `rvm lqr --json` (RVM Sec. IV-D).
#[derive(Serialize)]
struct LqrOutput {
    gain: Vec<Vec<f64>>,
    riccati_residual: f64,
    closed_loop_eigenvalues: Vec<[f64; 2]>,
    stable: bool,
    state: &'static str,
}

/// `rvm design --json`: the module design optimisation (RVM Sec. II).
#[derive(Serialize)]
struct DesignOutput<'a> {
    r: [[f64; 3]; 2],
    u: [[f64; 3]; 2],
    objective: f64,
    airflow_distance: f64,
    constraint_residuals: ResidualsOutput<'a>,
    sampling_check: SamplingCheck,
    parameters: DesignParameters,
    starts_converged: usize,
}

/// The design's constraint residuals and their maximum.
#[derive(Serialize)]
struct ResidualsOutput<'a> {
    #[serde(flatten)]
    residuals: &'a DesignResiduals,
    max: f64,
}

/// The optimiser against random sampling.
#[derive(Serialize)]
struct SamplingCheck {
    best_sampled_objective: f64,
    feasible_samples: usize,
    optimiser_not_worse: bool,
}

/// The design's parameters.
#[derive(Serialize)]
struct DesignParameters {
    r_max: f64,
    gamma: f64,
    d_aero: f64,
}

fn mat_rows(m: &Mat<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

/// Runs an RVM subcommand.
pub fn run(cmd: RvmCommand) -> Result<(), CliError> {
    match cmd {
        RvmCommand::Modes(args) => modes::modes(&args.bar),
        RvmCommand::Place(args) => place_cmd(args),
        RvmCommand::Feedforward(args) => feedforward_cmd(args),
        RvmCommand::Lqr(args) => lqr_cmd(args),
        RvmCommand::Design(args) => design_cmd(args),
    }
}

fn place_cmd(args: PlaceArgs) -> Result<(), CliError> {
    let mut spec = load_spec(&args.bar)?;
    require_damping(&spec, &args.bar, "rvm place")?;
    if let Some(max) = args.max_position {
        if !(max.is_finite() && max > 0.0 && max <= spec.bar.length) {
            return Err(CliError::input(format!(
                "--max-position: must be in (0, {}], got {max}",
                spec.bar.length
            )));
        }
        spec.max_position = max;
    }
    let options = PlacementOptions {
        count: args.count,
        step: args.step,
        gramian: match args.gramian {
            GramianArg::Exact => GramianKind::Exact,
            GramianArg::Theorem2 => GramianKind::Theorem2,
        },
        coordinates: match args.coordinates {
            CoordinatesArg::State => Coordinates::State,
            CoordinatesArg::Energy => Coordinates::Energy,
        },
        threads: args.threads,
        keep_map: args.map.is_some(),
        ..PlacementOptions::default()
    };
    let result = place(&spec, &options).map_err(rvm_error)?;
    if args.threads > result.threads {
        errln!(
            "note: --threads {} capped at {}, the number of grid configurations",
            args.threads,
            result.threads
        );
    }
    let metric = match args.metric {
        MetricArg::Det => Metric::Det,
        MetricArg::Trace => Metric::Trace,
    };
    let best = result.optimum(metric);
    let other = result.optimum(match metric {
        Metric::Det => Metric::Trace,
        Metric::Trace => Metric::Det,
    });
    if let Some(path) = &args.map {
        let text = if path.extension().is_some_and(|e| e == "json") {
            serde_json::to_string(&result.map)
                .map_err(|e| CliError::failure(format!("--map: {e}")))?
        } else {
            map_csv(&result.map)
        };
        std::fs::write(path, text)
            .map_err(|e| CliError::input(format!("--map: cannot write {}: {e}", path.display())))?;
    }
    let metric_name = |m: MetricArg| format!("{m:?}").to_lowercase();
    let other_name = match args.metric {
        MetricArg::Det => MetricArg::Trace,
        MetricArg::Trace => MetricArg::Det,
    };
    let out = PlacementOutput {
        positions: &best.positions,
        metric: best.value,
        metric_name: metric_name(args.metric),
        grid_positions: &best.grid_positions,
        grid_metric: best.grid_value,
        other_metric: OtherOptimumOutput {
            name: metric_name(other_name),
            positions: &other.positions,
            metric: other.value,
            grid_positions: &other.grid_positions,
            grid_metric: other.grid_value,
        },
        gramian: format!("{:?}", args.gramian).to_lowercase(),
        coordinates: format!("{:?}", args.coordinates).to_lowercase(),
        step: args.step,
        max_position: spec.max_position,
        modes: spec.modes,
        evaluated: result.evaluated,
        failed: result.failed,
        threads: result.threads,
        map: args.map.as_ref().map(|p| p.display().to_string()),
    };
    if args.bar.json {
        print_json(&out)?;
    } else {
        outln!(
            "{:?}-optimal positions {:?} (metric {:e}); grid optimum {:?}",
            args.metric,
            best.positions,
            best.value,
            best.grid_positions
        );
    }
    Ok(())
}

fn feedforward_cmd(args: FeedforwardArgs) -> Result<(), CliError> {
    let spec = load_spec(&args.bar)?;
    require_modules(&spec)?;
    if !(args.angle.is_finite() && args.angle.abs() <= std::f64::consts::PI) {
        return Err(CliError::input(format!(
            "--angle: must be a number in [-π, π] rad, got {}",
            super::output::num(args.angle)
        )));
    }
    if !(args.gravity.is_finite() && args.gravity.abs() <= MAX_GRAVITY) {
        return Err(CliError::input(format!(
            "--gravity: must be a number in [-{MAX_GRAVITY}, {MAX_GRAVITY}] m/s², got {}",
            super::output::num(args.gravity)
        )));
    }
    let ff = feedforward(&spec, &spec.modules, args.angle, args.gravity).map_err(rvm_error)?;
    let out = FeedforwardOutput {
        thrusts: &ff.thrusts,
        delta_e: &ff.delta_e,
        tip_deflection_before: ff.tip_before,
        tip_deflection_after: ff.tip_after,
        module_positions: spec.modules.iter().map(|m| m.position).collect(),
        angle: args.angle,
        modes: spec.modes,
    };
    if args.bar.json {
        print_json(&out)?;
    } else {
        outln!(
            "thrusts [N] {:?}; tip deflection {:.4} m -> {:e} m",
            ff.thrusts,
            ff.tip_before,
            ff.tip_after
        );
    }
    Ok(())
}

fn lqr_cmd(args: LqrArgs) -> Result<(), CliError> {
    let spec = load_spec(&args.bar)?;
    require_modules(&spec)?;
    let (lo, hi) = LQR_WEIGHT_RANGE;
    for (flag, v) in [("q-weight", args.q_weight), ("r-weight", args.r_weight)] {
        if !(lo..=hi).contains(&v) {
            return Err(CliError::input(format!(
                "--{flag}: must be a number in [{lo:e}, {hi:e}], got {}",
                super::output::num(v)
            )));
        }
    }
    let model = modal_summary(&spec, &spec.modules).map_err(rvm_error)?;
    let n = model.a_state.nrows();
    let k = model.b.ncols();
    let q = Mat::<f64>::identity(n, n) * args.q_weight;
    let r = Mat::<f64>::identity(k, k) * args.r_weight;
    let sol = lqr(
        model.a_state.as_ref(),
        model.b.as_ref(),
        q.as_ref(),
        r.as_ref(),
    )
    .map_err(rvm_error)?;
    if !sol.residual.is_finite() {
        return Err(CliError::failure(format!(
            "LQR: the Riccati residual is not finite ({}); the solution is not usable",
            sol.residual
        )));
    }
    let out = LqrOutput {
        gain: mat_rows(&sol.gain),
        riccati_residual: sol.residual,
        closed_loop_eigenvalues: sol
            .closed_loop_eigenvalues
            .iter()
            .map(|(re, im)| [*re, *im])
            .collect(),
        stable: sol.closed_loop_eigenvalues.iter().all(|(re, _)| *re < 0.0),
        state: "[delta_dot; delta], u = -K x",
    };
    if args.bar.json {
        print_json(&out)?;
    } else {
        outln!(
            "LQR gain {:?}; Riccati residual {:e}",
            mat_rows(&sol.gain),
            sol.residual
        );
    }
    Ok(())
}

fn design_cmd(args: DesignArgs) -> Result<(), CliError> {
    let options = DesignOptions {
        r_max: args.r_max,
        gamma: args.gamma,
        d_aero: args.d_aero,
        starts: args.starts,
        check_samples: args.check_samples,
        ..DesignOptions::default()
    };
    let d = optimise_design(&options).map_err(rvm_error)?;
    let out = DesignOutput {
        r: d.r,
        u: d.u,
        objective: d.objective,
        airflow_distance: d.airflow_distance,
        constraint_residuals: ResidualsOutput {
            residuals: &d.residuals,
            max: d.residuals.max(),
        },
        sampling_check: SamplingCheck {
            best_sampled_objective: d.sampled_best,
            feasible_samples: d.sampled_feasible,
            optimiser_not_worse: d.objective >= d.sampled_best - 1e-9,
        },
        parameters: DesignParameters {
            r_max: options.r_max,
            gamma: options.gamma,
            d_aero: options.d_aero,
        },
        starts_converged: d.starts_converged,
    };
    if args.json {
        print_json(&out)?;
    } else {
        outln!(
            "objective {:.6}; r = {:?}; u = {:?}; max residual {:e}",
            d.objective,
            d.r,
            d.u,
            d.residuals.max()
        );
    }
    Ok(())
}
