//! `aerolink rvm …`: modal analysis, placement, feed-forward and module design of a flexible
//! bar with RVMs (RVM paper).

use clap::Subcommand;

use super::CliError;

/// RVM subcommands.
#[derive(Debug, Subcommand)]
pub enum RvmCommand {
    /// Natural frequencies, mode shapes at the modules, controllability and gramians.
    Modes,
}

/// Runs an RVM subcommand.
pub fn run(cmd: RvmCommand) -> Result<(), CliError> {
    match cmd {
        RvmCommand::Modes => Err(CliError::failure("rvm modes: not built yet")),
    }
}
