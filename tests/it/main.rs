//! Integration tests of the root crate (the CLI, IPC between processes, the demo), one test
//! binary; `common` holds the helper that runs the binary.

mod cli_bad_input;
mod cli_dragon;
mod cli_grasp;
mod cli_plate;
mod common;
mod demo_flights;
mod ipc_processes;
mod rvm_cli;
