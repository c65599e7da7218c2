//! Integration tests of aerolink-sim, one test binary (one link step on a 2-core machine).

mod faults;
mod gimbal_step_response;
mod hover_open_loop;
mod mcap_log_roundtrip;
mod momentum_conservation;
mod plate_friction_twist;
mod push_impulse;
mod roll_inertia_step;
mod rvm_bar_modes;
mod sensors_seeded;
mod world_matches_core_kinematics;
