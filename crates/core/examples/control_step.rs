//! The control step of the quad DRAGON (DRAGON (23)–(69)): model → `FlightController::step`
//! → thrusts λ and gimbal angles φ, θ. Run: `cargo run -p aerolink-core --example control_step`.

use aerolink_core::control::pose::PoseSetpoint;
use aerolink_core::control::{ControlMethod, FlightController, RobotEstimate};
use aerolink_core::multilink::quad::NORMAL_FORM;
use aerolink_core::multilink::{JointAngles, RobotModel, DRAGON_QUAD};
use nalgebra::{Matrix3, Vector3};

fn main() -> Result<(), aerolink_core::Error> {
    let model = RobotModel::new(DRAGON_QUAD)?; // the quad DRAGON of the paper
    let mut controller = FlightController::with_defaults(model, ControlMethod::Proposed)?;
    let estimate = RobotEstimate {
        root_position: Vector3::zeros(), // motion capture of link 1 [m]
        root_velocity: Vector3::zeros(), // [m/s], world frame
        root_attitude: Matrix3::identity(),
        root_angular_velocity: Vector3::zeros(), // gyro [rad/s], link-1 frame
        q: JointAngles::from_slice(&NORMAL_FORM)?, // [0, π/2, 0, π/2, 0, π/2]
        phi: [0.0; 4],                           // gimbal roll encoders [rad]
        theta: [0.0; 4],                         // gimbal pitch encoders [rad]
    };
    let setpoint = PoseSetpoint {
        position: Vector3::new(0.0, 0.0, 0.1),
        ..Default::default()
    };
    let out = controller.step(&estimate, &setpoint, &[Vector3::zeros(); 4], 0.025)?; // 40 Hz
    let c = out.command;
    println!(
        "λ {:?} N, φ {:?}, θ {:?} rad: {}",
        c.lambda,
        c.phi,
        c.theta,
        out.report.status.as_str()
    );
    Ok(())
}
