//! `RobotModel<N>`: validated parameters of an N-link robot plus the constants derived from them.

use nalgebra::{Matrix3, Vector3, Vector6};

use super::joints::JointAngles;
use super::kinematics::Kinematics;
use super::params::RobotParams;
use crate::Error;

/// Gimbal roll inertia I_φ = 2 m_rotor l² (DRAGON (15)) \[kg m²\]: the two rotors of a module,
/// each of mass `rotor_mass` \[kg\], at distance `rotor_arm` \[m\] on opposite sides of the φ axis.
pub fn roll_inertia(rotor_mass: f64, rotor_arm: f64) -> f64 {
    2.0 * rotor_mass * rotor_arm * rotor_arm
}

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
        let mut roll_inertias = [0.0; N];
        for (slot, link) in roll_inertias.iter_mut().zip(params.links.iter()) {
            *slot = roll_inertia(link.gimbal.rotor_mass, link.gimbal.rotor_arm);
        }
        Ok(Self {
            total_mass: params.total_mass(),
            params,
            roll_inertia: roll_inertias,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &RobotParams<N> {
        &self.params
    }

    /// Total mass m_Σ \[kg\].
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

    /// [`Self::kinematics`] into `kin`, reusing its q-dependent part (link frames, the fixed
    /// bodies' mass moments, eq. 127's q-only sums) when `q` is bit for bit the q of `kin`; the
    /// gimbal part and I_Σ are always recomputed. The result equals `self.kinematics(q, φ, θ)`
    /// exactly, provided `kin` came from this model. Encoders are quantised, so a held joint
    /// reads the same q cycle after cycle.
    pub fn update_kinematics(
        &self,
        kin: &mut Kinematics<N>,
        q: &JointAngles<N>,
        phi: &[f64; N],
        theta: &[f64; N],
    ) -> Result<(), Error> {
        q.check_limits(&self.params)?;
        let same_q = q
            .pitch
            .iter()
            .chain(q.yaw.iter())
            .zip(kin.q.pitch.iter().chain(kin.q.yaw.iter()))
            .all(|(a, b)| a.to_bits() == b.to_bits());
        if same_q {
            kin.update_gimbals(&self.params, phi, theta)
        } else {
            *kin = Kinematics::compute(&self.params, q, phi, theta)?;
            Ok(())
        }
    }

    /// The wrench that holds the robot in hover at attitude `{W}R_{CoG}` (eq. 25 without external
    /// forces): `[m_Σ g Rᵀ e_z; 0]` in the CoG frame.
    pub fn gravity_wrench(&self, attitude: &Matrix3<f64>) -> Vector6<f64> {
        let f =
            attitude.transpose() * Vector3::new(0.0, 0.0, self.total_mass * self.params.gravity);
        Vector6::new(f.x, f.y, f.z, 0.0, 0.0, 0.0)
    }

    /// Thrust limits `[λ_min, λ_max]` of each rotor \[N\].
    pub fn thrust_limits(&self) -> [[f64; 2]; N] {
        let mut out = [[0.0; 2]; N];
        for (slot, link) in out.iter_mut().zip(self.params.links.iter()) {
            *slot = [link.gimbal.thrust_min, link.gimbal.thrust_max];
        }
        out
    }
}

#[cfg(test)]
#[allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]
mod tests {
    use super::*;
    use crate::multilink::quad::{fig6c_attitude, DRAGON_QUAD};

    #[test]
    fn gravity_wrench_points_up_in_the_world_and_has_the_weight() {
        let model = RobotModel::new(DRAGON_QUAD).unwrap();
        let r = fig6c_attitude();
        let w = model.gravity_wrench(&r);
        let in_world = r * Vector3::new(w[0], w[1], w[2]);
        let weight = DRAGON_QUAD.total_mass() * DRAGON_QUAD.gravity;
        assert!((in_world - Vector3::new(0.0, 0.0, weight)).norm() < 1e-12);
        assert_eq!(Vector3::new(w[3], w[4], w[5]), Vector3::zeros());
    }
}
