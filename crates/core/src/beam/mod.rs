//! Euler–Bernoulli modal model of a flexible bar carrying rotor modules (RVM paper, Sec. III).
//!
//! * [`params`]: the bar (E, I, ρ, A, l_f), the modules (position, mass, rotary inertia, thrust
//!   angle) and the modal damping model.
//! * [`modes`]: natural frequencies and mass-normalised mode shapes of the clamped–free bar with
//!   the modules in the jump conditions (Sec. III-A, eq. 5), by an exact dynamic-stiffness
//!   formulation and a Wittrick–Williams bracketing root search that cannot skip a root.
//! * [`state_space`]: the modal state space (eq. 9–10), controllability (eq. 11, Theorem 1) and
//!   the approximate gramian of Theorem 2.
//! * [`feedforward`]: the gravity feed-forward thrusts and equilibrium deflection (Sec. IV-A).
//! * [`control`]: the vibration-suppression control law `u = λ_ff − K (x − x_e)` (Sec. IV-D).

pub mod control;
pub mod feedforward;
pub mod modes;
pub mod params;
pub mod state_space;

pub use control::VibrationController;
pub use feedforward::{gravity_feedforward, GravityFeedforward};
pub use modes::{check_module_on_bar, ModalBeam, ModeValues, RootSearch};
pub use params::{BarParams, Damping, RvmModule};
pub use state_space::{ModalStateSpace, Theorem1Conditions, Theorem2Gramian};
