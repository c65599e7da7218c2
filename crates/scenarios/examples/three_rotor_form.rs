//! The three-rotor forms of the quad: for each rotor lost, the joint angles near the normal
//! form (within 0.6 and 1.0 rad) at which the three others can hover with every rotor pushing
//! up, and the largest thrust that hover needs (docs/src/results/scenarios.md, rotor failure).
//!
//! `cargo run -p aerolink-scenarios --example three_rotor_form`

use aerolink_core::multilink::quad::NORMAL_FORM;
use aerolink_core::multilink::{JointAngles, RobotModel, DRAGON_QUAD};
use aerolink_scenarios::flight::fault_tolerance::{three_rotor_form, three_rotor_hover};
use nalgebra::Matrix3;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let model = RobotModel::new(DRAGON_QUAD)?;
    let q0 = JointAngles::<4>::from_slice(&NORMAL_FORM)?;
    let level = Matrix3::identity();
    for out in 0..4 {
        let at_start = three_rotor_hover(&model, &q0, &level, out);
        println!(
            "rotor {} out: normal form largest λ {:?} N, shortfall {:?} N",
            out + 1,
            at_start.map(|v| v.0),
            at_start.map(|v| v.1)
        );
        for reach in [0.6, 1.0] {
            let (q, thrust) = three_rotor_form(&model, &q0, &level, out, reach);
            let flat: Vec<String> = (0..3)
                .flat_map(|k| [q.pitch[k], q.yaw[k]])
                .map(|v| format!("{v:.3}"))
                .collect();
            println!(
                "  within {reach} rad: q = [{}], largest λ {}",
                flat.join(", "),
                thrust.map_or("none with every rotor up".to_string(), |t| format!(
                    "{t:.2} N"
                ))
            );
        }
    }
    Ok(())
}
