//! The simulator alone: the quad in its normal form commanded to zero thrust (a
//! `HoldController`) falls; its rotors cannot go below their minimum thrust λ_min, so after
//! 0.5 s its CoG has dropped by (g − Σ λ_min / m) t² / 2 (a closed form to compare with).
//! Run: `cargo run -p aerolink-sim --example free_fall`.

use aerolink_core::multilink::quad::NORMAL_FORM;
use aerolink_core::multilink::{JointAngles, RobotModel, DRAGON_QUAD};
use aerolink_sim::{ActuatorCommand, HoldController, InitialState, SimConfig, Simulation};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let model = RobotModel::new(DRAGON_QUAD)?;
    let q = JointAngles::from_slice(&NORMAL_FORM)?;
    let initial = InitialState {
        q,
        ..InitialState::default()
    };
    let mut sim = Simulation::with_initial_state(model, SimConfig::default(), &initial)?;
    let (start, _) = sim.cog();
    let mut off = HoldController {
        command: ActuatorCommand::at_joints(q),
    };
    let duration = 0.5;
    let report = sim.run(duration, &mut off, &mut [])?;
    let (end, _) = sim.cog();
    let min_thrust: f64 = model.thrust_limits().iter().map(|l| l[0]).sum();
    let acceleration = model.gravity() - min_thrust / model.total_mass();
    let expected = 0.5 * acceleration * duration * duration;
    println!(
        "{}: {} physics steps, {} control updates; CoG fell {:.4} m ((g − Σλ_min/m) t²/2 = {:.4} m)",
        report.outcome,
        report.steps,
        report.control_updates,
        start.z - end.z,
        expected
    );
    Ok(())
}
