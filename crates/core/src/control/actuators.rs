//! (in progress)

/// I_φ = 2 m_rotor l² (eq. 15).
pub fn roll_inertia(rotor_mass: f64, rotor_arm: f64) -> f64 {
    2.0 * rotor_mass * rotor_arm * rotor_arm
}
