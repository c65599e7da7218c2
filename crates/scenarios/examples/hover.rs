//! One scenario of the registry, run for 3 s: the quad hovering in its normal form with the
//! proposed controller (DRAGON Sec. 5.2), its summary printed as JSON. Lists the registry
//! first. Run: `cargo run --release -p aerolink-scenarios --example hover`.

use aerolink_core::multilink::{RobotModel, DRAGON_QUAD};
use aerolink_scenarios::flight::{run_scenario, Scenario, ScenarioOptions};
use aerolink_scenarios::SCENARIOS;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    for s in &SCENARIOS {
        println!("{:<18} {}", s.name, s.description);
    }
    let options = ScenarioOptions {
        duration: Some(3.0),
        ..ScenarioOptions::default()
    };
    let summary = run_scenario(
        RobotModel::new(DRAGON_QUAD)?,
        Scenario::Hover,
        &options,
        &mut [],
    )?;
    println!("{}", serde_json::to_string_pretty(&summary)?);
    Ok(())
}
