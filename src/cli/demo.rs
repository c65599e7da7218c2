//! `aerolink demo`: the README's main job.

use clap::Args;

use super::CliError;

/// Arguments of the demo.
#[derive(Debug, Args)]
pub struct DemoArgs {}

/// Runs the demo.
pub fn run(_args: DemoArgs) -> Result<(), CliError> {
    Err(CliError::failure("demo: not built yet"))
}
