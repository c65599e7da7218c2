//! Integration tests of aerolink-core, one test binary (the zero-allocation test keeps its own
//! binary: it installs a counting global allocator).

mod common;

mod allocation;
mod feasibility_brute_force;
mod fidelity_fig7_singularity;
mod jacobians;
mod kinematics_cross_check;
mod manipulation;
mod observer_response;
mod payload;
mod properties;
mod properties_observer;
mod properties_rvm;
mod rotor_failure;
mod stability_routh;
