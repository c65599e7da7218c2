//! Integration tests of aerolink-scenarios: the paper's experiments, one test binary.

mod flight_scenarios;
mod grasp_scenarios;
mod observer_in_sim;
mod plate_scenarios;
mod rotor_failure;
mod rvm_estimator;
mod rvm_scenarios;
mod servo_region;
