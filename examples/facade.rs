//! The facade crate `aerolink`: every part under one name. Builds the quad's model and its
//! flight controller (core) and lists the paper's scenarios with their families (scenarios).
//! Run: `cargo run --example facade`.

use aerolink::core::control::{ControlMethod, FlightController};
use aerolink::core::multilink::{RobotModel, DRAGON_QUAD};
use aerolink::scenarios::SCENARIOS;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let model = RobotModel::new(DRAGON_QUAD)?;
    let controller = FlightController::with_defaults(model, ControlMethod::Proposed)?;
    println!(
        "quad: {:.5} kg, weight {:.3} N, method {:?}",
        model.total_mass(),
        model.total_mass() * model.gravity(),
        controller.method()
    );
    println!("{} scenarios:", SCENARIOS.len());
    for s in &SCENARIOS {
        println!("  {:<18} {:?}", s.name, s.id.family());
    }
    Ok(())
}
