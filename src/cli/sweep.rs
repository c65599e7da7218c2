//! `aerolink sweep STUDY.toml`: a study of the built-in scenarios (a grid or a seeded Monte
//! Carlo sample of their parameters, issue 16) on a local process pool or on a Ray cluster.
//!
//! Ray is a Python engine, so the study runs in the Python package: this command checks its
//! arguments, then hands over to `python -m aerolink.sweep` (docs/src/sweep.md) with the same
//! options and returns its exit code (2 for a bad study file, naming the key).

use std::path::PathBuf;
use std::process::Command as Process;

use clap::{Args, ValueEnum};

use super::CliError;

/// Where the points of a study run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Backend {
    /// A local process pool (one worker process per CPU by default).
    Local,
    /// Ray: a local Ray instance, or the cluster at `--address`.
    Ray,
}

impl Backend {
    fn as_str(self) -> &'static str {
        match self {
            Backend::Local => "local",
            Backend::Ray => "ray",
        }
    }
}

/// Largest `--workers`.
const MAX_WORKERS: u32 = 1024;

/// `aerolink sweep`.
#[derive(Debug, Args)]
#[command(
    after_help = "The study file names a built-in function (flight, oscillation, \
manipulation, grasp, placement, allocate) and its parameter grid or sample; see \
docs/src/sweep.md. The study runs in the Python package (pip install './crates/py[ray]'); \
--python or $AEROLINK_PYTHON names its interpreter (default python3). Results stream to a \
Parquet file; a rerun resumes, skipping the points already in it. Exit codes: those of \
`python -m aerolink.sweep` (0 done, 1 points failed or no cluster answered, 2 a bad study file \
or option, naming the key)."
)]
pub struct SweepArgs {
    /// The study file (TOML).
    pub study: PathBuf,
    /// Where the points run.
    #[arg(long, value_enum, default_value = "local")]
    pub backend: Backend,
    /// Ray cluster address (default: a local Ray instance); only with `--backend ray`.
    #[arg(long)]
    pub address: Option<String>,
    /// Worker processes, or CPUs of the local Ray instance (1..=1024; default: the CPU count).
    #[arg(long)]
    pub workers: Option<u32>,
    /// Parquet results file (default: STUDY.parquet beside the study file).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Overwrite `--out` instead of resuming it.
    #[arg(long)]
    pub no_resume: bool,
    /// The Python interpreter that has the aerolink package (default: $AEROLINK_PYTHON, else
    /// python3).
    #[arg(long)]
    pub python: Option<PathBuf>,
}

/// Runs the study through `python -m aerolink.sweep`.
pub fn run(args: SweepArgs) -> Result<(), CliError> {
    if !args.study.is_file() {
        return Err(CliError::input(format!(
            "STUDY: no study file at {}",
            args.study.display()
        )));
    }
    if let Some(w) = args.workers {
        if !(1..=MAX_WORKERS).contains(&w) {
            return Err(CliError::input(format!(
                "--workers: {w} is not in 1..={MAX_WORKERS}"
            )));
        }
    }
    if args.address.is_some() && args.backend != Backend::Ray {
        return Err(CliError::input(
            "--address: only with --backend ray (the local pool has no address)",
        ));
    }
    let python = args
        .python
        .clone()
        .or_else(|| std::env::var_os("AEROLINK_PYTHON").map(PathBuf::from))
        .unwrap_or_else(|| PathBuf::from("python3"));
    // The package must be importable: say how to install it instead of a Python traceback.
    let probe = Process::new(&python)
        .args(["-c", "import aerolink.sweep"])
        .output()
        .map_err(|e| {
            CliError::input(format!(
                "--python: cannot run {} ({e}); name the interpreter of the aerolink package \
                 with --python or $AEROLINK_PYTHON",
                python.display()
            ))
        })?;
    if !probe.status.success() {
        return Err(CliError::input(format!(
            "--python: {} cannot import aerolink.sweep; install the Python package: \
             pip install './crates/py[ray]'",
            python.display()
        )));
    }
    let mut command = Process::new(&python);
    command
        .args(["-m", "aerolink.sweep"])
        .arg(&args.study)
        .args(["--backend", args.backend.as_str()]);
    if let Some(a) = &args.address {
        command.args(["--address", a]);
    }
    if let Some(w) = args.workers {
        command.args(["--workers", &w.to_string()]);
    }
    if let Some(out) = &args.out {
        command.arg("--out").arg(out);
    }
    if args.no_resume {
        command.arg("--no-resume");
    }
    // Ctrl-C reaches the study's process too (same process group); a SIGTERM sent to this
    // process alone is passed on. Either way the study stops and keeps its results file, and
    // this process waits for it instead of dying first.
    let stop = super::output::stop_flag();
    let mut child = command.spawn().map_err(|e| {
        CliError::failure(format!(
            "running {} -m aerolink.sweep: {e}",
            python.display()
        ))
    })?;
    let mut passed_on = false;
    let status = loop {
        match child.try_wait() {
            Ok(Some(status)) => break status,
            Ok(None) => {}
            Err(e) => return Err(CliError::failure(format!("waiting for the study: {e}"))),
        }
        if !passed_on && stop.load(std::sync::atomic::Ordering::Relaxed) {
            if let Some((143, _)) = super::output::interrupted() {
                let pid = nix::unistd::Pid::from_raw(i32::try_from(child.id()).unwrap_or(0));
                let _ = nix::sys::signal::kill(pid, nix::sys::signal::Signal::SIGTERM);
            }
            passed_on = true;
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    };
    match status.code() {
        Some(0) => Ok(()),
        Some(code) => Err(CliError {
            message: format!("the study stopped with exit code {code} (its message is above)"),
            code: u8::try_from(code).unwrap_or(1),
        }),
        None => Err(CliError::failure(
            "the study's Python process was killed by a signal",
        )),
    }
}
