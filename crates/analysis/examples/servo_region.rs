//! Issue 15, item 6 (analysis half): the gimbal servo of the source simulator as (ω_n, ζ), and
//! the servo-parameter region in which the App. C–D analysis (DRAGON (38)–(39), (137), (147),
//! (163)) predicts that the conventional method oscillates in the Fig. 6(c) pose and the
//! proposed one does not — continuous as in the paper, and with the paper-era controller's
//! 40 Hz command (sampled, zero-order hold, 0 or 1 period of latency; and a Padé-delayed
//! continuous version as a cross-check). Models: `examples/common/servo_model.rs`.
//!
//! `cargo run --release -p aerolink-analysis --example servo_region`

#[path = "common/servo_model.rs"]
mod servo_model;

use aerolink_core::control::oscillation::{analyse_pose, OscillationReport};
use aerolink_core::control::pose::PoseGains;
use aerolink_core::multilink::quad::{fig6c_attitude, NORMAL_FORM};
use aerolink_core::multilink::{JointAngles, RobotModel, DRAGON_QUAD};
use aerolink_core::stability::routh_hurwitz;
use servo_model::*;

type Res<T> = Result<T, Box<dyn std::error::Error>>;

const OMEGAS: [f64; 8] = [10.0, 15.0, 25.0, 40.0, 60.0, 94.0, 150.0, 250.0];
const ZETAS: [f64; 8] = [0.02, 0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 1.0];

fn k_prime_max(r: &OscillationReport<4>) -> f64 {
    r.axes
        .iter()
        .map(|a| a.report.k_prime)
        .fold(0.0f64, f64::max)
}

fn header(first: &str) {
    print!("| {first} |");
    for z in ZETAS {
        print!(" zeta {z} |");
    }
    println!();
    print!("|---|");
    for _ in ZETAS {
        print!("---|");
    }
    println!();
}

fn main() -> Res<()> {
    let model = RobotModel::new(DRAGON_QUAD)?;
    let q = JointAngles::from_slice(&NORMAL_FORM)?;
    let attitude = fig6c_attitude();
    let gains = PoseGains::default();
    let i_urdf = urdf_roll_inertia();
    let i_model = model.roll_inertia()[0];
    let analyse =
        |w: f64, z: f64, i: f64| analyse_pose(&model, &q, &attitude, &gains, w * w, 2.0 * z * w, i);

    println!("# Item 6: the source simulator's gimbal servo (Gazebo effort PID p = {SIM_P} N m/rad, d = {SIM_D}, URDF joint damping {URDF_DAMPING} N m s/rad)");
    println!();
    println!("| I_phi source | I_phi [kg m^2] | omega_n = sqrt(p/I) [rad/s] | zeta = (d + c)/(2 sqrt(p I)) |");
    println!("|---|---|---|---|");
    for (name, i) in [
        ("URDF: everything distal to the roll joint", i_urdf),
        ("our model: 2 m l^2 (eq. 15)", i_model),
    ] {
        let (w, z) = effort_pid_servo(SIM_P, SIM_D, URDF_DAMPING, i);
        println!("| {name} | {i:.5} | {w:.1} | {z:.3} |");
    }

    // Fig. 6(c): the conventional G(s) (eq. 38) is unstable iff 2 ζ ω_n < k' = ω_n² K,
    // K = k_τd c I_φ / I_Σ: ζ < ζ* = ω_n K / 2.
    let probe = analyse(25.0, 0.7, i_model)?;
    println!();
    println!("# Fig. 6(c) pose (normal form, R = Rx(pi/2) Rz(pi/4)): coupling c_a (eq. 157)");
    println!();
    println!("| axis | c_a [rad/(N m)] | I_Sigma,aa [kg m^2] | K_a = k_tau,d c_a I_phi / I_Sigma,aa [s], our I_phi / URDF I_phi |");
    println!("|---|---|---|---|");
    let kd = [gains.ktau_d.x, gains.ktau_d.y, gains.ktau_d.z];
    for (a, ax) in probe.axes.iter().enumerate() {
        println!(
            "| {} | {:.4} | {:.4} | {:.3e} / {:.3e} |",
            ["x", "y", "z"][a],
            ax.coupling,
            ax.inertia,
            kd[a] * ax.coupling * i_model / ax.inertia,
            kd[a] * ax.coupling * i_urdf / ax.inertia,
        );
    }

    // c I_φ per axis with a non-zero coupling (the axes whose torque φ carries, eq. 35).
    let couplings =
        aerolink_analysis::servo_region::PoseRegion::new(&model, &q, &attitude, gains, i_model)?
            .couplings;
    let loop_of = |w: f64, z: f64, axis: usize, c: f64, i_phi: f64| AttitudeLoop {
        k_p: w * w,
        k_d: 2.0 * z * w,
        k_tau_p: [gains.ktau_p.x, gains.ktau_p.y, gains.ktau_p.z][axis],
        k_tau_i: [gains.ktau_i.x, gains.ktau_i.y, gains.ktau_i.z][axis],
        k_tau_d: [gains.ktau_d.x, gains.ktau_d.y, gains.ktau_d.z][axis],
        c_i_phi: c * i_phi,
    };
    let classify = |conv_unstable: bool, prop_unstable: bool| match (conv_unstable, prop_unstable) {
        (true, false) => "C",
        (false, false) => ".",
        (_, true) => "P",
    };

    for (label, i_phi) in [("our I_phi", i_model), ("URDF I_phi", i_urdf)] {
        println!();
        println!("# continuous, {label} = {i_phi:.5} kg m^2: C = conventional attitude loop with servo unstable (D_conv, see servo_model.rs; contains eq. 38 with k' = k_phi,p k_tau,d c I_phi) and proposed stable (eq. 147, 163); . = both stable; P = proposed unstable. zeta*_G: eq. 38 alone, k' = k_phi,p k_tau,d c I_phi written out / from core's analyse_pose (equal since the k' fix of 2026-12-17)");
        println!();
        print!("| omega_n [rad/s] |");
        for z in ZETAS {
            print!(" zeta {z} |");
        }
        println!(" zeta*_G written out / core |");
        print!("|---|");
        for _ in ZETAS {
            print!("---|");
        }
        println!("---|");
        for w in OMEGAS {
            print!("| {w} |");
            for z in ZETAS {
                let r = analyse(w, z, i_phi)?;
                let conv = couplings.iter().any(|&(ax, c)| {
                    conventional_attitude_polynomial(&loop_of(w, z, ax, c, i_phi))
                        .map(|p| !routh_hurwitz(&p).stable)
                        .unwrap_or(true)
                });
                print!(" {} |", classify(conv, !r.proposed_stable));
            }
            let r = analyse(w, 0.7, i_phi)?;
            let c_max = couplings.iter().map(|c| c.1).fold(0.0f64, f64::max);
            let kd = gains.ktau_d.x;
            println!(
                " {:.3} / {:.3} |",
                w * w * kd * c_max * i_phi / (2.0 * w),
                k_prime_max(&r) / (2.0 * w)
            );
        }
    }

    // Sampled at 40 Hz, the whole one-axis attitude loop (servo continuous, controller sampled,
    // ZOH, 0 or 1 period of latency).
    let period = 1.0 / CONTROL_RATE;
    for latency in [0usize, 1] {
        println!();
        println!("# sampled at {CONTROL_RATE} Hz (ZOH), latency {latency} period(s), our I_phi: spectral radius conventional / proposed, and C / . / P as above (> 1 unstable)");
        println!();
        header("omega_n [rad/s]");
        for w in OMEGAS {
            print!("| {w} |");
            for z in ZETAS {
                let (mut rc, mut rp) = (0.0f64, 0.0f64);
                for &(ax, c) in &couplings {
                    let l = loop_of(w, z, ax, c, i_model);
                    rc = rc.max(sampled_attitude_radius(
                        &l,
                        Method::Conventional,
                        period,
                        latency,
                    ));
                    rp = rp.max(sampled_attitude_radius(
                        &l,
                        Method::Proposed,
                        period,
                        latency,
                    ));
                }
                print!(" {rc:.3}/{rp:.3} {} |", classify(rc >= 1.0, rp >= 1.0));
            }
            println!();
        }
    }

    // The isolated actuator loop of eq. 38 with a delayed command, Padé (2,2), k' consistent.
    let tau = period / 2.0;
    println!();
    println!("# eq. 38 alone (k' = k_phi,p k_tau,d c I_phi), command delayed by T/2 = {:.1} ms (Pade (2,2); '-' where omega_n tau > 3), our I_phi: C = unstable", 1e3 * tau);
    println!();
    header("omega_n [rad/s]");
    let c_max = couplings.iter().map(|c| c.1).fold(0.0f64, f64::max);
    for w in OMEGAS {
        print!("| {w} |");
        for z in ZETAS {
            if w * tau > 3.0 {
                print!(" - |");
                continue;
            }
            let kp = w * w * gains.ktau_d.x * c_max * i_model;
            print!(
                " {} |",
                if pade_stable(w * w, 2.0 * z * w, kp, tau) {
                    "."
                } else {
                    "C"
                }
            );
        }
        println!();
    }

    // Boundaries: the largest ζ (scan 0.005 … 1.5, step 0.005) at which each loop is unstable.
    println!();
    println!("# boundaries, our I_phi: largest unstable zeta on a 0.005 grid (0 = stable on the whole grid); conventional unstable below it, proposed stable unless its column says otherwise");
    println!();
    println!("| omega_n [rad/s] | eq. 38, core analyse_pose | eq. 38, k' written out | D_conv continuous | D_conv 40 Hz, latency 0 | D_conv 40 Hz, latency 1 | proposed (eq. 163) continuous | proposed 40 Hz, latency 1 |");
    println!("|---|---|---|---|---|---|---|---|");
    let grid: Vec<f64> = (1..=300).map(|k| 0.005 * k as f64).collect();
    for w in OMEGAS {
        let worst = |f: &dyn Fn(f64) -> bool| -> f64 {
            grid.iter().copied().filter(|&z| f(z)).fold(0.0, f64::max)
        };
        let coded = worst(&|z| {
            analyse(w, z, i_model)
                .map(|r| r.conventional_oscillates)
                .unwrap_or(true)
        });
        let any_axis = |z: f64, f: &dyn Fn(&AttitudeLoop) -> bool| {
            couplings
                .iter()
                .any(|&(ax, c)| f(&loop_of(w, z, ax, c, i_model)))
        };
        let consistent = worst(&|z| any_axis(z, &|l| l.k_d <= l.k_p * l.k_tau_d * l.c_i_phi));
        let d_conv = worst(&|z| {
            any_axis(z, &|l| {
                conventional_attitude_polynomial(l)
                    .map(|p| !routh_hurwitz(&p).stable)
                    .unwrap_or(true)
            })
        });
        let s0 = worst(&|z| {
            any_axis(z, &|l| {
                sampled_attitude_radius(l, Method::Conventional, period, 0) >= 1.0
            })
        });
        let s1 = worst(&|z| {
            any_axis(z, &|l| {
                sampled_attitude_radius(l, Method::Conventional, period, 1) >= 1.0
            })
        });
        let p_c = worst(&|z| {
            any_axis(z, &|l| {
                proposed_attitude_polynomial(l)
                    .map(|p| !routh_hurwitz(&p).stable)
                    .unwrap_or(true)
            })
        });
        let p_s = worst(&|z| {
            any_axis(z, &|l| {
                sampled_attitude_radius(l, Method::Proposed, period, 1) >= 1.0
            })
        });
        println!("| {w} | {coded:.3} | {consistent:.3} | {d_conv:.3} | {s0:.3} | {s1:.3} | {p_c:.3} | {p_s:.3} |");
    }

    let (w_sim, z_sim) = effort_pid_servo(SIM_P, SIM_D, URDF_DAMPING, i_urdf);
    println!();
    for (name, w, z, i) in [
        ("source simulator servo (URDF I_phi)", w_sim, z_sim, i_urdf),
        ("our default servo (25 rad/s, 0.7)", 25.0, 0.7, i_model),
        ("our servo at zeta 0.1 (25 rad/s)", 25.0, 0.1, i_model),
    ] {
        let r = analyse(w, z, i)?;
        let mut line = format!(
            "{name}: omega_n {w:.1}, zeta {z:.3}; core analyse_pose: conventional oscillates {}, proposed stable {}",
            r.conventional_oscillates, r.proposed_stable
        );
        for &(ax, c) in &couplings {
            let l = loop_of(w, z, ax, c, i);
            let conv = routh_hurwitz(&conventional_attitude_polynomial(&l)?).stable;
            let prop = routh_hurwitz(&proposed_attitude_polynomial(&l)?).stable;
            line += &format!(
                "; axis {}: k' consistent {:.2} vs k_phi,d {:.2}, D_conv stable {conv}, eq. 163 stable {prop}, 40 Hz radius conv {:.3} / prop {:.3}",
                ["x", "y", "z"][ax],
                l.k_p * l.k_tau_d * l.c_i_phi,
                l.k_d,
                sampled_attitude_radius(&l, Method::Conventional, period, 0),
                sampled_attitude_radius(&l, Method::Proposed, period, 0)
            );
        }
        println!("{line}");
    }
    Ok(())
}
