//! `aerolink dragon …`: allocation, feasibility and hover of a DRAGON-type robot.

use clap::Subcommand;

use super::CliError;

/// DRAGON subcommands.
#[derive(Debug, Subcommand)]
pub enum DragonCommand {
    /// Hover allocation (gravity only).
    Hover,
}

/// Runs a DRAGON subcommand.
pub fn run(cmd: DragonCommand) -> Result<(), CliError> {
    match cmd {
        DragonCommand::Hover => Err(CliError::failure("dragon hover: not built yet")),
    }
}
