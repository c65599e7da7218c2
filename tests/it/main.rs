//! Integration tests of the root crate (the CLI, IPC between processes, the demo, the paper
//! map of the docs), one test binary; `common` holds the helper that runs the binary.

mod cli_bad_input;
mod cli_dragon;
mod cli_grasp;
mod cli_plate;
mod cli_properties;
mod cli_robustness;
mod cli_sim_robot;
mod common;
mod demo_flights;
mod ipc_processes;
mod paper_map;
mod rvm_cli;
