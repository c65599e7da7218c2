//! `RobotModel<N>`: validated parameters of an N-link robot plus the constants derived from them.

use super::joints::JointAngles;
use super::kinematics::Kinematics;
use super::params::RobotParams;
use crate::Error;

/// A validated N-link robot model (N = 2..=8).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotModel<const N: usize> {
    params: RobotParams<N>,
    total_mass: f64,
    roll_inertia: [f64; N],
}

impl<const N: usize> RobotModel<N> {
    /// Validates `params` (masses, inertias, axes, limits) and builds the model.
    pub fn new(params: RobotParams<N>) -> Result<Self, Error> {
        params.validate()?;
        let mut roll_inertia = [0.0; N];
        for (slot, link) in roll_inertia.iter_mut().zip(params.links.iter()) {
            *slot = crate::control::actuators::roll_inertia(
                link.gimbal.rotor_mass,
                link.gimbal.rotor_arm,
            );
        }
        Ok(Self {
            total_mass: params.total_mass(),
            params,
            roll_inertia,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &RobotParams<N> {
        &self.params
    }

    /// Total mass m_Σ [kg].
    pub fn total_mass(&self) -> f64 {
        self.total_mass
    }

    /// Gravity [m/s²].
    pub fn gravity(&self) -> f64 {
        self.params.gravity
    }

    /// Inertia I_φ = 2 m_rotor l² of each gimbal roll axis (eq. 15) [kg m²].
    pub fn roll_inertia(&self) -> &[f64; N] {
        &self.roll_inertia
    }

    /// Forward kinematics at (q, φ, θ); errors on non-finite input or joint angles beyond the
    /// joint limits.
    pub fn kinematics(
        &self,
        q: &JointAngles<N>,
        phi: &[f64; N],
        theta: &[f64; N],
    ) -> Result<Kinematics<N>, Error> {
        q.check_limits(&self.params)?;
        Kinematics::compute(&self.params, q, phi, theta)
    }

    /// Thrust limits `[λ_min, λ_max]` of each rotor [N].
    pub fn thrust_limits(&self) -> [[f64; 2]; N] {
        let mut out = [[0.0; 2]; N];
        for (slot, link) in out.iter_mut().zip(self.params.links.iter()) {
            *slot = [link.gimbal.thrust_min, link.gimbal.thrust_max];
        }
        out
    }
}
