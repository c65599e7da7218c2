//! The RVM paper's vibration experiments in rapier (Yang, Kim, Lee, Sec. IV–V): a flexible
//! aluminium bar clamped to a planar ground arm, carrying two-rotor vibration-suppression
//! modules, with gravity feed-forward + LQR on the modal state estimated from motion capture.
//!
//! * [`bar`]: the bar as a multibody chain of rigid segments with joint springs (EI) and
//!   structural damping, the modules as rigid bodies, its nonlinear static equilibrium;
//! * [`arm`]: the planar ground arm, inverse dynamics and computed-torque control;
//! * [`module`]: the RVM's two rotors (eq. 1–4 design), rotor lag and limits;
//! * [`modal`]: the controller's modal model, feed-forward and LQR (core + analysis crates);
//! * [`estimator`]: least squares on the mode shapes + Kalman filter;
//! * [`spectrum`]: natural frequencies from a free-vibration record (DFT peaks);
//! * [`scenario`]: `rvm-disturbance`, `rvm-arm-motion`, `rvm-sag`, metrics and MCAP logs.

pub mod arm;
pub mod bar;
pub mod estimator;
pub mod modal;
pub mod module;
pub mod scenario;
pub mod spectrum;

pub use scenario::{run_rvm_scenario, RvmOptions, RvmScenario, RvmSummary};
