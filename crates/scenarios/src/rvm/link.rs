//! The RVM run's link to a controller outside the simulation (`aerolink serve rvm-…`): before
//! each control update a [`RvmSetpointSource`] may hand the control law an [`RvmSetpoint`]
//! (already through the receiver's gate); after it the run reports the bar's [`RvmState`].
//!
//! An applied setpoint replaces the scenario's feed-forward and shapes the feedback (RVM
//! Sec. IV-A, IV-D): λ = λ_sp − s K (x̂ − x_target), with λ_sp the setpoint's thrust
//! feed-forward, s its `gain_scale`, x_target its modal targets (deviations from the
//! equilibrium; missing modes zero), and the modal equilibrium moved with the feed-forward,
//! δ_e(λ_sp) = δ_e(λ_ff) + Ω⁻² B (λ_sp − λ_ff). Setpoints act while the scenario's RVM control
//! is on (always in rvm-disturbance and rvm-arm-motion with `rvm` on; in rvm-sag from the
//! switch-on at 2 s, in place of the ramped feed-forward and its trim).

use aerolink_core::messages::{RvmSetpoint, RvmState};

use crate::error::ScenarioError;

/// A controller outside the simulation, consulted at every control update of an RVM run.
pub trait RvmSetpointSource {
    /// Called once before the run with the bar's number of modules and control modes.
    fn begin(&mut self, modules: usize, modes: usize) -> Result<(), ScenarioError>;

    /// Called at the start of each control update at simulated time `time` \[s\]: the setpoint
    /// to apply, or `None` for the scenario's own control.
    fn before_control(&mut self, time: f64) -> Result<Option<RvmSetpoint>, ScenarioError>;

    /// Called after each control update with the bar's state: time, the estimated modal
    /// coordinates δ̂ and rates, the thrust each module produces \[N\] and the measured tip
    /// deflection \[m\] (header and status are the source's to fill).
    fn after_control(&mut self, state: &RvmState) -> Result<(), ScenarioError>;
}
