//! The physics step of the quad (or of an N-link DRAGON-like robot) alone, for profiling: the
//! robot at its hover thrusts with rotors and servos on (a `HoldController`, as the `realtime`
//! bench), stepped `STEPS` times at 1 ms. Prints the steps and the wall time per step.
//!
//! Instruction counts do not depend on the machine's load: run it under valgrind with two step
//! counts and take the difference per step (docs/src/results/simulator.md, "rapier patch"):
//!
//! ```sh
//! valgrind --tool=callgrind --callgrind-out-file=/tmp/cg.1000 target/debug/examples/step_profile 4 1000
//! valgrind --tool=callgrind --callgrind-out-file=/tmp/cg.2000 target/debug/examples/step_profile 4 2000
//! callgrind_annotate --inclusive=yes /tmp/cg.2000 | head -40
//! ```
//!
//! Arguments: `[LINKS (2, 4, 6 or 8; default 4)] [STEPS (default 1000)]`; LINKS = 4 is the
//! built-in quad `DRAGON_QUAD`, the others `RobotParams::dragon_like`.

use std::time::Instant;

use aerolink_core::multilink::{JointAngles, RobotModel, RobotParams, DRAGON_QUAD};
use aerolink_sim::{ActuatorCommand, HoldController, InitialState, SimConfig, Simulation};

fn run<const N: usize>(
    params: RobotParams<N>,
    steps: u32,
) -> Result<(), Box<dyn std::error::Error>> {
    let model = RobotModel::new(params)?;
    let hover = model.total_mass() * model.gravity() / N as f64;
    let q = JointAngles::<N>::default();
    let initial = InitialState {
        q,
        lambda: [hover; N],
        ..InitialState::default()
    };
    let mut sim = Simulation::with_initial_state(model, SimConfig::default(), &initial)?;
    let mut command = ActuatorCommand::at_joints(q);
    command.lambda = [hover; N];
    let mut hold = HoldController { command };
    let start = Instant::now();
    let report = sim.run(f64::from(steps) * 1e-3, &mut hold, &mut [])?;
    let wall = start.elapsed().as_secs_f64();
    println!(
        "N = {N}: {} physics steps ({}), {:.1} µs per step",
        report.steps,
        report.outcome,
        wall * 1e6 / report.steps.max(1) as f64
    );
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let links: u32 = args.next().map_or(Ok(4), |a| a.parse())?;
    let steps: u32 = args.next().map_or(Ok(1000), |a| a.parse())?;
    match links {
        2 => run(RobotParams::<2>::dragon_like(), steps),
        4 => run(DRAGON_QUAD, steps),
        6 => run(RobotParams::<6>::dragon_like(), steps),
        8 => run(RobotParams::<8>::dragon_like(), steps),
        other => Err(format!("LINKS must be 2, 4, 6 or 8, not {other}").into()),
    }
}
