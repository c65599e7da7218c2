//! The gimbal roll inertia I_φ set by `world::with_roll_inertia` (issue 16) is the inertia that
//! really turns about the roll axis of the simulated world. With the link held fixed (fixed
//! root, gravity and thrust off, ideal sensors):
//!
//! * under the source simulator's servo (a torque applied directly, `τ = p (φ_des − φ) − c φ̇`,
//!   p = 50 N m/rad, c = 0.1 N m s/rad) a 0.02 rad roll step follows the damped oscillator of
//!   the *requested* I_φ, `ω_n = √(p/I_φ)`, `ζ = c/(2 √(p I_φ))`, within 1 % of the step at a
//!   0.1 ms physics step — for I_φ = 2.5e-3 kg m² (141 rad/s, ζ 0.141) and 2e-2 kg m²
//!   (50 rad/s, ζ 0.050), on both sides of the quad's own 5.68e-3; the rapier body's inertia is
//!   read nowhere, the closed form uses only the number asked for;
//! * under eq. 13's PD servo (acceleration form, the torque scaled by the gimbal's inertia) a
//!   0.5 rad step still follows eq. 13 with the default k_p, k_d within 1 % at I_φ = 2e-2
//!   kg m²: the servo scales its torque by the same inertia that the world turns.

use aerolink_core::control::actuators::ServoParams;
use aerolink_core::multilink::DRAGON_QUAD;
use aerolink_sim::config::GimbalServoModel;
use aerolink_sim::world::with_roll_inertia;
use aerolink_sim::SimConfig;

/// Gimbal 1's roll angle after a roll step of `step` \[rad\], link fixed, robot with I_φ =
/// `i_phi`: `(time, φ)` per physics step of `dt` over `duration` \[s\]
/// (`gimbal_step_response::roll_step` on the changed robot).
fn roll_step(
    i_phi: f64,
    servo: GimbalServoModel,
    step: f64,
    duration: f64,
    dt: f64,
) -> Vec<(f64, f64)> {
    let params = with_roll_inertia(&DRAGON_QUAD, i_phi).unwrap();
    let (trace, _) = crate::gimbal_step_response::roll_step(&params, servo, step, duration, dt);
    trace.into_iter().map(|(t, phi, _)| (t, phi)).collect()
}

fn worst_error(trace: &[(f64, f64)], closed: &ServoParams, step: f64) -> f64 {
    trace
        .iter()
        .map(|&(t, phi)| (phi - closed.step_response(t, 0.0, step)).abs() / step)
        .fold(0.0f64, f64::max)
}

#[test]
fn a_roll_step_under_a_torque_servo_rings_at_the_frequency_of_the_requested_inertia() {
    let (p, c, step) = (50.0, 0.1, 0.02);
    for i_phi in [2.5e-3, 2e-2] {
        let trace = roll_step(i_phi, GimbalServoModel::source_pid(), step, 0.4, 1e-4);
        let omega_n = (p / i_phi).sqrt();
        let zeta = c / (2.0 * (p * i_phi).sqrt());
        let closed = ServoParams {
            kp: omega_n * omega_n,
            kd: 2.0 * zeta * omega_n,
            inertia: 0.0,
        };
        let worst = worst_error(&trace, &closed, step);
        println!(
            "I_phi {i_phi:.2e} kg m²: omega_n {omega_n:.1} rad/s, zeta {zeta:.3}, worst error {:.3} % of the step",
            100.0 * worst
        );
        assert!(worst < 0.01, "I_phi {i_phi}: {:.3} %", 100.0 * worst);
        // The other inertia's closed form is far off: the test can tell them apart.
        let other = if i_phi < 1e-2 { 2e-2 } else { 2.5e-3 };
        let wrong = ServoParams {
            kp: p / other,
            kd: c / other,
            inertia: 0.0,
        };
        assert!(worst_error(&trace, &wrong, step) > 0.5);
    }
}

#[test]
fn the_eq13_servo_scales_its_torque_by_the_inertia_the_world_turns() {
    let step = 0.5;
    let trace = roll_step(2e-2, GimbalServoModel::Pd, step, 0.6, 1e-3);
    let g = SimConfig::default().gimbal_servo;
    let closed = ServoParams {
        kp: g.roll_kp,
        kd: g.roll_kd,
        inertia: 0.0,
    };
    let worst = worst_error(&trace, &closed, step);
    println!("eq. 13 at I_phi 2e-2: worst error {:.3} %", 100.0 * worst);
    assert!(worst < 0.01, "{:.3} %", 100.0 * worst);
}
