//! The `aerolink` command-line tool: `aerolink --help`.
use std::process::ExitCode;

mod cli;

fn main() -> ExitCode {
    cli::run()
}
