//! The RVM paper's flexible load in rapier (Yang, Kim, Lee, Sec. IV–V): a flexible aluminium bar
//! clamped to a planar ground arm, carrying two-rotor vibration-suppression modules. The
//! experiments on it (gravity feed-forward + LQR on an estimated modal state) are in
//! `aerolink-scenarios`.
//!
//! * [`BarWorld`]: the bar as a multibody chain of rigid segments with joint springs (EI) and
//!   structural damping, the modules as rigid bodies, its nonlinear static equilibrium;
//! * [`PlanarArmParams`], [`ComputedTorque`]: the planar ground arm, inverse dynamics and
//!   computed-torque control;
//! * [`RvmActuator`]: the RVM's two rotors (RVM (1)–(4) design), rotor lag and limits;
//! * [`PlanarPose`], [`cross2`]: planar geometry of the bar's plane;
//! * [`spectral_peaks`]: natural frequencies from a free-vibration record (DFT peaks).

mod arm;
mod bar;
mod equilibrium;
mod module;
mod planar;
mod spectrum;

pub use arm::{ArmLink, ComputedTorque, ComputedTorqueGains, Payload, PlanarArmParams};
pub use bar::{BarLoads, BarMount, BarWorld, BarWorldConfig};
pub use equilibrium::static_equilibrium;
pub use module::{RotorSettings, RvmActuator};
pub use planar::{cross2, planar_rotation, PlanarPose};
pub use spectrum::{dft_magnitude, spectral_peaks};
