//! The analysis crate's integration tests, one binary (one link step on a 2-core machine).
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]

mod common;
mod contact_socp;
mod fidelity_grasp_relief;
mod fidelity_servo_region;
mod planner_qp;
mod properties;
mod urdf;
