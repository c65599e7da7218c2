//! The simulator alone: the quad in its normal form with the rotors off (a `HoldController`
//! with zero thrust) falls; after 0.5 s its CoG has dropped by g t² / 2 (a closed form to
//! compare with). Run: `cargo run -p aerolink-sim --example free_fall`.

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
    let expected = 0.5 * model.gravity() * duration * duration;
    println!(
        "{}: {} physics steps, {} control updates; CoG fell {:.4} m (g t²/2 = {:.4} m)",
        report.outcome,
        report.steps,
        report.control_updates,
        start.z - end.z,
        expected
    );
    Ok(())
}
