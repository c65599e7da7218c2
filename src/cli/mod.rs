//! Command-line interface: argument parsing (clap), dispatch, errors and exit codes.
//!
//! Exit codes: 0 success, 2 bad input (a message names the argument), 1 a failure of the
//! computation itself or a write error on standard output, 130 / 143 a run stopped by SIGINT /
//! SIGTERM (its logs finished), 141 a closed output pipe (see [`output`]).

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// `println!` whose write errors are remembered instead of ignored or panicking: see
/// [`output`] (a closed pipe ends the program quietly, another write error exits 1).
macro_rules! outln {
    () => {
        $crate::cli::output::emit(format_args!(""))
    };
    ($($arg:tt)*) => {
        $crate::cli::output::emit(format_args!($($arg)*))
    };
}

/// `eprintln!` that ignores a failing standard error (`2>/dev/full`) instead of panicking: there
/// is nowhere left to report it, and the exit code still says what happened.
macro_rules! errln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}

/// `eprint!` that ignores a failing standard error (see `errln!`).
macro_rules! errprint {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = write!(std::io::stderr(), $($arg)*);
    }};
}

pub use output::stop_flag;

pub mod demo;
pub mod dragon;
mod dragon_output;
pub mod grasp_sim;
pub mod ipc;
pub mod output;
pub mod plate_sim;
pub mod rvm;
pub mod rvm_sim;
pub mod sim;
pub mod sim_args;
pub mod sweep;

/// aerolink: flight control and simulation for distributed-rotor robots.
#[derive(Debug, Parser)]
#[command(
    name = "aerolink",
    version,
    about,
    long_about = None,
    after_help = "Exit codes: 0 done; 1 a computation failed or standard output could not be \
written (\"write error\"); 2 bad input (the message names the option); 130 / 143 a run stopped \
by Ctrl-C / SIGTERM (it stops at the next step, its MCAP log is finished); 141 the output pipe \
closed (e.g. `| head`)."
)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// Top-level commands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// DRAGON-type multilink robot: allocation, feasibility, hover, oscillation, max contact force.
    #[command(subcommand)]
    Dragon(dragon::DragonCommand),
    /// Flexible bar with rotor vibration-suppression modules (RVMs).
    #[command(subcommand)]
    Rvm(rvm::RvmCommand),
    /// Scenarios in the simulator (rapier3d): flights, grasping, plate pushing, the RVM bar (see
    /// `sim --list`).
    Sim(sim_args::SimArgs),
    /// The main demonstration (see README).
    Demo(demo::DemoArgs),
    /// Simulated robot + controller behind iceoryx2 setpoint/state services.
    Serve(ipc::ServeArgs),
    /// Publish a setpoint to a served robot (iceoryx2).
    Send(ipc::SendArgs),
    /// Print a served robot's state as JSON lines (iceoryx2).
    Watch(ipc::WatchArgs),
    /// A study (grid or Monte Carlo sample) of the built-in scenarios on a local process pool
    /// or on Ray, with resumable Parquet results (runs the Python package's aerolink.sweep).
    Sweep(sweep::SweepArgs),
}

/// An error of a CLI command with its exit code.
#[derive(Debug)]
pub struct CliError {
    /// Message for standard error.
    pub message: String,
    /// Process exit code: 2 for bad input, 1 for a failed computation.
    pub code: u8,
}

impl CliError {
    /// Bad input (exit code 2); the message should name the argument.
    pub fn input(message: impl Into<String>) -> Self {
        Self {
            message: message.into(),
            code: 2,
        }
    }

    /// A computation that failed (exit code 1).
    pub fn failure(message: impl Into<String>) -> Self {
        Self {
            message: message.into(),
            code: 1,
        }
    }
}

/// The 4-link robot the scenarios fly: `--robot FILE` (TOML or URDF, see `dragon --help`) or,
/// with `None`, the built-in quad. A file with another number of links is refused.
pub fn quad_model(
    path: Option<&std::path::PathBuf>,
) -> Result<aerolink::core::multilink::RobotModel<4>, CliError> {
    use aerolink::analysis::model_file::AnyRobot;
    match dragon::load_file(path)? {
        AnyRobot::L4(model) => Ok(model),
        other => Err(CliError::input(format!(
            "--robot: the scenarios fly a 4-link robot (the quad of the paper); {} has {} links",
            path.map_or_else(|| "the model".into(), |p| p.display().to_string()),
            aerolink::analysis::with_robot!(&other, m => m.params().links.len())
        ))),
    }
}

/// A library error as the CLI sees it: its message and whether the user's input was at fault.
/// The one place where the crates' typed errors become exit codes (2 bad input, 1 failure).
pub trait LibraryError: std::fmt::Display {
    /// True when the input was at fault.
    fn bad_input(&self) -> bool;
}

impl LibraryError for aerolink::scenarios::ScenarioError {
    fn bad_input(&self) -> bool {
        aerolink::scenarios::ScenarioError::bad_input(self)
    }
}

impl LibraryError for aerolink::sim::SimError {
    fn bad_input(&self) -> bool {
        aerolink::sim::SimError::bad_input(self)
    }
}

impl LibraryError for aerolink::core::Error {
    fn bad_input(&self) -> bool {
        use aerolink::core::Error as E;
        matches!(
            self,
            E::NonFinite { .. }
                | E::InvalidParameter { .. }
                | E::WrongLength { .. }
                | E::OutOfLimits { .. }
        )
    }
}

impl LibraryError for aerolink::ipc::IpcError {
    fn bad_input(&self) -> bool {
        matches!(
            self,
            aerolink::ipc::IpcError::RobotName { .. } | aerolink::ipc::IpcError::RobotInUse { .. }
        )
    }
}

impl CliError {
    /// `context: error`, with exit code 2 when the error says the input was at fault, else 1.
    pub fn from_error(context: &str, e: impl LibraryError) -> Self {
        Self {
            message: format!("{context}: {e}"),
            code: if e.bad_input() { 2 } else { 1 },
        }
    }
}

/// Parses a comma-separated list of numbers given to `--{arg}`; names the argument on error.
pub fn parse_list(arg: &str, text: &str) -> Result<Vec<f64>, CliError> {
    text.split(',')
        .map(|s| s.trim())
        .enumerate()
        .map(|(i, s)| {
            let v: f64 = s.parse().map_err(|_| {
                CliError::input(format!(
                    "--{arg}: element {i} ({s:?}) is not a number (expected a comma-separated list)"
                ))
            })?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(CliError::input(format!(
                    "--{arg}: element {i} is not finite"
                )))
            }
        })
        .collect()
}

/// Prints a value as pretty JSON on stdout (an error, not a panic, if it cannot be serialized).
pub fn print_json<T: serde::Serialize + ?Sized>(value: &T) -> Result<(), CliError> {
    let text = serde_json::to_string_pretty(value)
        .map_err(|e| CliError::failure(format!("JSON output: {e}")))?;
    outln!("{text}");
    Ok(())
}

/// Parses the arguments, runs the command and maps errors to exit codes: 0 success, 1 a failed
/// computation or a write error, 2 bad input, 130 / 143 a run stopped by SIGINT / SIGTERM, 141
/// a closed output pipe. Every message is cut by [`output::shorten`].
pub fn run() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() => {
            // --help, --version.
            let _ = e.print();
            return ExitCode::from(u8::try_from(e.exit_code()).unwrap_or(0));
        }
        Err(e) => {
            errprint!("{}", output::shorten(&e.render().to_string()));
            return ExitCode::from(2);
        }
    };
    let result = output::check_stdout_open().and_then(|()| match cli.command {
        Command::Dragon(cmd) => dragon::run(cmd),
        Command::Rvm(cmd) => rvm::run(cmd),
        Command::Sim(args) => sim::run(args),
        Command::Demo(args) => demo::run(args),
        Command::Serve(args) => ipc::run_serve(args),
        Command::Send(args) => ipc::run_send(args),
        Command::Watch(args) => ipc::run_watch(args),
        Command::Sweep(args) => sweep::run(args),
    });
    let written = output::finish();
    if let Err(e) = result {
        errln!("error: {}", output::shorten(&e.message));
        return ExitCode::from(e.code);
    }
    if let Err((code, message)) = written {
        if let Some(m) = message {
            errln!("error: {m}");
        }
        return ExitCode::from(code);
    }
    if let Some((code, name)) = output::interrupted() {
        errln!("error: interrupted by {name}; the run was stopped early (logs are complete up to the stop)");
        return ExitCode::from(code);
    }
    ExitCode::SUCCESS
}
