//! Issue 15, item 1: the planned joint-torque relief of DRAGON Sec. 5.4.2 (eq. 90–97) for both
//! readings of Table 2's grasp weights, at the paper's contact angles and at ours, and the
//! weight ratio W2/W1 the paper's printed torques imply.
//!
//! `cargo run --release -p aerolink-analysis --example grasp_relief`

use aerolink_analysis::contact::{internal_wrench_for_statics, planned_relief, GraspRelief};
use aerolink_core::control::grasp::{GraspWeightReading, GraspWeights};
use aerolink_core::multilink::{JointAngles, RobotModel, DRAGON_QUAD};

const N: usize = 4;
const M: usize = 12;
const J: usize = 6;
/// ‖f_c^ref‖ of Sec. 5.4.2 \[N\].
const FORCE: f64 = 10.0;
/// Sponge-ball centres beyond the link tips (grasp scenarios) \[m\].
const TIP: f64 = 0.03;
/// Paper, Sec. 5.4.2: yaw torques joint-only and with the thrust [N m].
const PAPER_JOINT_ONLY: [f64; 3] = [4.22, 5.83, 1.4];
const PAPER_THRUST: [f64; 3] = [2.95, 3.26, 0.78];

fn yaw(v: &nalgebra::SVector<f64, J>) -> [f64; 3] {
    [v[1], v[3], v[5]]
}

fn pose(y: [f64; 3]) -> JointAngles<N> {
    JointAngles {
        pitch: [0.0; N],
        yaw: [y[0], y[1], y[2], 0.0],
    }
}

fn relief(
    model: &RobotModel<N>,
    y: [f64; 3],
    w: &GraspWeights<M, J>,
) -> Result<GraspRelief<N, J>, Box<dyn std::error::Error>> {
    Ok(planned_relief::<N, M, J>(model, &pose(y), TIP, FORCE, w)?)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let model = RobotModel::new(DRAGON_QUAD)?;
    let poses: [(&str, [f64; 3]); 3] = [
        ("paper box (Fig. 22a)", [1.51, 1.47, 1.44]),
        ("ours box (seed 0)", [1.215, 1.567, 1.216]),
        ("ours cylinder (seed 0)", [1.308, 1.568, 1.309]),
    ];
    let paper_relief: Vec<f64> = (0..3)
        .map(|k| 1.0 - PAPER_THRUST[k] / PAPER_JOINT_ONLY[k])
        .collect();
    println!("# Item 1: planned yaw joint torques (eq. 90-97), |f_c^ref| = {FORCE} N, contacts {TIP} m beyond the tips");
    println!();
    println!("| pose q_yaw [rad] | reading (W1 on F_in, W2 on tau_q) | joint only [N m] | with thrust [N m] | relief [%] |");
    println!("|---|---|---|---|---|");
    println!(
        "| [1.51, 1.47, 1.44] paper | Table 2 (4, 1) as printed in Sec. 5.4.2 | {:.2?} | {:.2?} | {:.0?} |",
        PAPER_JOINT_ONLY,
        PAPER_THRUST,
        paper_relief.iter().map(|r| 100.0 * r).collect::<Vec<_>>()
    );
    for (name, y) in poses {
        for reading in GraspWeightReading::ALL {
            let (w1, w2) = reading.values();
            let r = relief(&model, y, &GraspWeights::reading(reading))?;
            let jo = yaw(&r.joint_only);
            let wt = yaw(&r.with_thrust.joint_torque);
            println!(
                "| {y:.3?} {name} | {} (W1 = {w1}, W2 = {w2}) | [{:.2}, {:.2}, {:.2}] | [{:.2}, {:.2}, {:.2}] | [{:.1}, {:.1}, {:.1}] |",
                reading.name(),
                jo[0], jo[1], jo[2], wt[0], wt[1], wt[2],
                100.0 * r.relief(1), 100.0 * r.relief(3), 100.0 * r.relief(5),
            );
        }
    }

    // The ratio rho = W2/W1 the paper's relief implies (only the ratio matters, eq. 93), at the
    // paper's pose: least squares over the three yaw reliefs, log-spaced scan.
    println!();
    println!("# relief vs rho = W2/W1 at the paper's pose (joint-only and thrust yaw torques [N m], relief [%])");
    println!();
    println!("| rho = W2/W1 | with thrust | relief | squared error vs paper relief |");
    println!("|---|---|---|---|");
    let (mut best, mut best_err) = (0.0, f64::INFINITY);
    for i in 0..=120 {
        let rho = 10f64.powf(-2.0 + 4.0 * i as f64 / 120.0);
        let r = relief(&model, poses[0].1, &GraspWeights::uniform(1.0, rho))?;
        let rel = [r.relief(1), r.relief(3), r.relief(5)];
        let err: f64 = (0..3).map(|k| (rel[k] - paper_relief[k]).powi(2)).sum();
        if err < best_err {
            best_err = err;
            best = rho;
        }
        if i % 10 == 0 {
            let wt = yaw(&r.with_thrust.joint_torque);
            println!(
                "| {rho:.3} | [{:.2}, {:.2}, {:.2}] | [{:.1}, {:.1}, {:.1}] | {err:.4} |",
                wt[0],
                wt[1],
                wt[2],
                100.0 * rel[0],
                100.0 * rel[1],
                100.0 * rel[2]
            );
        }
    }
    let r = relief(&model, poses[0].1, &GraspWeights::uniform(1.0, best))?;
    println!();
    println!(
        "best fit rho = W2/W1 = {best:.2} (relief [{:.1}, {:.1}, {:.1}] % vs paper [{:.1}, {:.1}, {:.1}] %, rms error {:.1} points)",
        100.0 * r.relief(1),
        100.0 * r.relief(3),
        100.0 * r.relief(5),
        100.0 * paper_relief[0],
        100.0 * paper_relief[1],
        100.0 * paper_relief[2],
        100.0 * (best_err / 3.0).sqrt()
    );

    // Units: b's unit does not change the relief (eq. 93 is linear in b); A1 in other length
    // units (A1 -> s A1) acts as rho -> s^2 rho. Table 2's W1 = 4, W2 = 1:
    println!();
    println!(
        "# Table 2 (W1 = 4, W2 = 1) with A1 (eq. 96) in other length units: rho_eff = s^2 / 4"
    );
    println!();
    println!("| A1 unit | s | rho_eff | relief at paper pose [%] |");
    println!("|---|---|---|---|");
    for (unit, s) in [
        ("m", 1.0),
        ("(x2)", 2.0),
        ("(x4)", 4.0),
        ("dm", 10.0),
        ("cm", 100.0),
    ] {
        let r = relief(&model, poses[0].1, &GraspWeights::uniform(4.0, s * s))?;
        println!(
            "| {unit} | {s} | {:.2} | [{:.1}, {:.1}, {:.1}] |",
            s * s / 4.0,
            100.0 * r.relief(1),
            100.0 * r.relief(3),
            100.0 * r.relief(5)
        );
    }

    // The paper's own b: its joint-only torques are τ = −b (eq. 90 with F_in = 0), so b_yaw =
    // −[4.22, 5.83, 1.4] (signs as ours), b_pitch = 0 (a horizontal contact line loads no pitch
    // joint). With our rotor Jacobians at the paper's pose this removes the end-effector
    // geometry from the comparison: only the weights are left.
    let base = relief(&model, poses[0].1, &GraspWeights::default())?;
    let mut b_paper = nalgebra::SVector::<f64, J>::zeros();
    for (k, idx) in [1usize, 3, 5].iter().enumerate() {
        b_paper[*idx] = -PAPER_JOINT_ONLY[k] * base.joint_only[*idx].signum();
    }
    println!();
    println!("# the paper's b (b_yaw = -[4.22, 5.83, 1.4] N m) with our rotor Jacobians at the paper's pose");
    println!();
    println!("| weights | with thrust [N m] | relief [%] | paper with thrust [N m] |");
    println!("|---|---|---|---|");
    let mut rows: Vec<(String, GraspWeights<M, J>)> = GraspWeightReading::ALL
        .iter()
        .map(|r| {
            let (w1, w2) = r.values();
            (
                format!("{} (W1 = {w1}, W2 = {w2})", r.name()),
                GraspWeights::reading(*r),
            )
        })
        .collect();
    let (mut best_p, mut best_pe) = (0.0, f64::INFINITY);
    for i in 0..=400 {
        let rho = 10f64.powf(-1.0 + 2.0 * i as f64 / 400.0);
        let s = internal_wrench_for_statics::<N, M, J>(
            &base.statics,
            &b_paper,
            &GraspWeights::uniform(1.0, rho),
        )?;
        let t = yaw(&s.joint_torque);
        let e: f64 = (0..3).map(|k| (t[k].abs() - PAPER_THRUST[k]).powi(2)).sum();
        if e < best_pe {
            best_pe = e;
            best_p = rho;
        }
    }
    rows.push((
        format!("best fit rho = W2/W1 = {best_p:.2}"),
        GraspWeights::uniform(1.0, best_p),
    ));
    for (name, w) in rows {
        let s = internal_wrench_for_statics::<N, M, J>(&base.statics, &b_paper, &w)?;
        let t = yaw(&s.joint_torque);
        println!(
            "| {name} | [{:.2}, {:.2}, {:.2}] | [{:.1}, {:.1}, {:.1}] | [2.95, 3.26, 0.78] |",
            t[0].abs(),
            t[1].abs(),
            t[2].abs(),
            100.0 * (1.0 - t[0].abs() / PAPER_JOINT_ONLY[0]),
            100.0 * (1.0 - t[1].abs() / PAPER_JOINT_ONLY[1]),
            100.0 * (1.0 - t[2].abs() / PAPER_JOINT_ONLY[2]),
        );
    }
    println!();
    println!(
        "best fit on the paper's b: rho = {best_p:.2}, rms error {:.3} N m",
        (best_pe / 3.0).sqrt()
    );
    println!(
        "our joint-only yaw torques at the paper's pose (signed): {:.3?}",
        yaw(&base.joint_only)
    );

    // The paper's joint-only torques as moment arms of the contact line about the yaw joints.
    let r = relief(&model, poses[0].1, &GraspWeights::default())?;
    let jo = yaw(&r.joint_only);
    println!();
    println!(
        "moment arms of the contact line about the yaw joints, tau / f_c [m]: paper [{:.3}, {:.3}, {:.3}], ours at the paper's pose [{:.3}, {:.3}, {:.3}] (contact width {:.3} m)",
        PAPER_JOINT_ONLY[0] / FORCE,
        PAPER_JOINT_ONLY[1] / FORCE,
        PAPER_JOINT_ONLY[2] / FORCE,
        jo[0].abs() / FORCE,
        jo[1].abs() / FORCE,
        jo[2].abs() / FORCE,
        r.statics.contacts.width
    );
    Ok(())
}
