//! Issue 15, item 6 (simulation half): the servo region of DRAGON Sec. 3.1.3 / App. C–D by
//! simulation. For ω_n ∈ {10, 15, 25, 40, 60, 94, 150, 250} rad/s × ζ ∈ {0.02, 0.05, 0.1, 0.2,
//! 0.4, 0.7}, the gimbal roll servos are eq. 13's PD with k_φ,p = ω_n², k_φ,d = 2 ζ ω_n (the
//! pitch servos keep the default 25 rad/s, 0.7), and the quad hovers in the Fig. 6(c) pose
//! (`vertical-rhombus`: normal form, CoG attitude Rx(π/2) Rz(π/4)) with the conventional and
//! the proposed methods, default sensors (noise, mocap latency, quantised encoders), 40 Hz
//! control. Each run is classified
//!
//! * `D`: diverged (the simulator's bound on `|ω_root| + Σ|q̇|` over the joint and gimbal
//!   rates, 100 rad/s, or `--bound`);
//! * `O`: oscillating: the gyro power above 1 Hz (bands 1–50 Hz of Fig. 14, after the settle
//!   time) above 1e-2 (rad/s)² (RMS 0.1 rad/s; the default servo's runs: 1–3e-5);
//! * `o`: weakly oscillating, above 1e-3 (rad/s)²;
//! * `.`: neither.
//!
//! The simulated largest unstable ζ per ω_n (largest ζ of the grid with D or O) is printed
//! beside the App. C–D boundaries, computed here by `aerolink_analysis::servo_region` (the
//! analysis of `crates/analysis/examples/servo_region.rs`). Last, the three gimbal servo models (eq. 13 PD, the source
//! simulator's effort PID, the hardware-like position servo) hover in the same pose.
//!
//! `cargo run --release --example servo_region_sim [-- --duration SECONDS] [--bound RAD_S]`
//! (default 6 s, the first 2 s not counted; bound 100 rad/s). Set-up changes to find where
//! simulation and analysis differ: `--pitch-same` (pitch servos with the roll servos' gains),
//! `--joint-stiffness K --joint-damping D` (link joint servos), `--ideal-sensors` or one part
//! of it (`--no-sensor-noise`, `--no-mocap-latency`, `--exact-encoders`), `--no-rotor-lag`
//! (thrust without DRAGON (12)'s lag);
//! `--grid-only` stops after the region table.

use std::sync::{Arc, Mutex};

use aerolink::analysis::servo_region::{Form, Method, PoseRegion};
use aerolink::core::control::ControlMethod;
use aerolink::core::multilink::{RobotModel, DRAGON_QUAD};
use aerolink::scenarios::flight::{run_scenario, Scenario, ScenarioOptions, ScenarioSummary};
use aerolink::sim::config::{GimbalServoModel, PositionServoConfig};

type Res<T> = Result<T, Box<dyn std::error::Error>>;

const OMEGAS: [f64; 8] = [10.0, 15.0, 25.0, 40.0, 60.0, 94.0, 150.0, 250.0];
const ZETAS: [f64; 6] = [0.02, 0.05, 0.1, 0.2, 0.4, 0.7];
const METHODS: [ControlMethod; 2] = [ControlMethod::Conventional, ControlMethod::Proposed];
/// Gyro power above 1 Hz of an oscillating run [(rad/s)²] (RMS 0.1 rad/s; the default servo's
/// runs: 1–3e-5).
const OSCILLATING: f64 = 1e-2;
/// Gyro power above 1 Hz of a weakly oscillating run [(rad/s)²] (RMS 0.03 rad/s).
const WEAK: f64 = 1e-3;

/// Which gimbal servo a run uses.
#[derive(Debug, Clone, Copy)]
enum Servo {
    /// eq. 13 PD on the roll servos with (ω_n, ζ).
    Pd(f64, f64),
    /// Any model of the simulator.
    Model(GimbalServoModel, &'static str),
}

fn run(method: ControlMethod, servo: Servo, duration: f64, bound: f64) -> Res<ScenarioSummary> {
    run_in(
        Scenario::VerticalRhombus,
        method,
        servo,
        Some(duration),
        Some(bound),
    )
}

/// Changes of the set-up for finding where simulation and analysis differ (command line).
#[derive(Debug, Default)]
struct Variant {
    /// `--pitch-same`: the pitch servos get the roll servos' (ω_n, ζ) too.
    pitch_same: bool,
    /// `--joint-stiffness K` [N m/rad] of the link joint servos (default 1000).
    joint_stiffness: Option<f64>,
    /// `--joint-damping D` [N m s/rad] (default 20).
    joint_damping: Option<f64>,
    /// `--ideal-sensors`: no noise, latency or quantisation.
    ideal_sensors: bool,
    /// `--no-sensor-noise`: every noise level 0.
    no_noise: bool,
    /// `--no-mocap-latency`: motion capture at every physics step without latency.
    no_latency: bool,
    /// `--exact-encoders`: joint and gimbal encoders not quantised.
    exact_encoders: bool,
    /// `--no-rotor-lag`: the thrusts follow their commands at once (T_Ω = 0 in DRAGON (12)).
    no_rotor_lag: bool,
}

static VARIANT: std::sync::OnceLock<Variant> = std::sync::OnceLock::new();

fn variant() -> &'static Variant {
    VARIANT.get_or_init(Variant::default)
}

/// `--name VALUE` of the command line, or `default`.
fn arg(args: &[String], name: &str, default: f64) -> Res<f64> {
    match args.iter().position(|a| a == name) {
        Some(i) => Ok(args
            .get(i + 1)
            .ok_or(format!("{name}: give a number"))?
            .parse::<f64>()
            .map_err(|e| format!("{name}: {e}"))?),
        None => Ok(default),
    }
}

/// One run of `scenario` (`duration` `None`: the scenario's own), with the divergence bound on
/// `|ω_root| + Σ|q̇|` (joint and gimbal rates) at `max_rate` [rad/s] (`None`: the default 100).
fn run_in(
    scenario: Scenario,
    method: ControlMethod,
    servo: Servo,
    duration: Option<f64>,
    max_rate: Option<f64>,
) -> Res<ScenarioSummary> {
    let mut options = ScenarioOptions {
        method,
        duration,
        ..ScenarioOptions::default()
    };
    if let Some(k) = variant().joint_stiffness {
        options.config.joint_servo.stiffness = k;
    }
    if let Some(d) = variant().joint_damping {
        options.config.joint_servo.damping = d;
    }
    let v = variant();
    let sensors = &mut options.config.sensors;
    if v.ideal_sensors {
        *sensors = aerolink::sim::config::SensorConfig::ideal();
    }
    if v.no_noise {
        let ideal = aerolink::sim::config::SensorConfig::ideal();
        sensors.mocap_position_noise = ideal.mocap_position_noise;
        sensors.mocap_rotation_noise = ideal.mocap_rotation_noise;
        sensors.mocap_velocity_noise = ideal.mocap_velocity_noise;
        sensors.mocap_angular_velocity_noise = ideal.mocap_angular_velocity_noise;
        sensors.gyro_noise = ideal.gyro_noise;
    }
    if v.no_latency {
        sensors.mocap_rate = 0.0;
        sensors.mocap_latency = 0.0;
    }
    if v.exact_encoders {
        sensors.joint_encoder_resolution = 0.0;
        sensors.gimbal_encoder_resolution = 0.0;
    }
    if v.no_rotor_lag {
        options.config.rotor.time_constant = 0.0;
    }
    if let Some(r) = max_rate {
        options.config.divergence.max_angular_rate = r;
    }
    match servo {
        Servo::Pd(w, z) => {
            options.config.gimbal_servo.roll_kp = w * w;
            options.config.gimbal_servo.roll_kd = 2.0 * z * w;
            if variant().pitch_same {
                options.config.gimbal_servo.pitch_kp = w * w;
                options.config.gimbal_servo.pitch_kd = 2.0 * z * w;
            }
        }
        Servo::Model(m, _) => options.config.gimbal_servo_model = m,
    }
    Ok(run_scenario(
        RobotModel::new(DRAGON_QUAD)?,
        scenario,
        &options,
        &mut [],
    )?)
}

/// Gyro power above 1 Hz [(rad/s)²]: the bands 1–50 Hz of the summary.
fn high_band_power(s: &ScenarioSummary) -> f64 {
    s.gyro_band_power.iter().skip(1).sum()
}

fn norm3(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// Runs every job on two threads; results in the jobs' order.
fn run_all(
    jobs: &[(ControlMethod, Servo)],
    duration: f64,
    bound: f64,
) -> Res<Vec<ScenarioSummary>> {
    run_jobs(jobs, &|(m, s)| run(m, s, duration, bound))
}

/// Runs `f` on every job on two threads; results in the jobs' order.
fn run_jobs<J: Copy + Send + Sync + std::fmt::Debug>(
    jobs: &[J],
    f: &(dyn Fn(J) -> Res<ScenarioSummary> + Sync),
) -> Res<Vec<ScenarioSummary>> {
    let next = Arc::new(Mutex::new(0usize));
    let results: Arc<Mutex<Vec<Option<ScenarioSummary>>>> =
        Arc::new(Mutex::new(vec![None; jobs.len()]));
    let errors: Arc<Mutex<Vec<String>>> = Arc::new(Mutex::new(Vec::new()));
    std::thread::scope(|scope| {
        for _ in 0..2 {
            let (next, results, errors) = (next.clone(), results.clone(), errors.clone());
            scope.spawn(move || loop {
                let k = {
                    let Ok(mut n) = next.lock() else { return };
                    let k = *n;
                    *n += 1;
                    k
                };
                let Some(&job) = jobs.get(k) else {
                    return;
                };
                match f(job) {
                    Ok(s) => {
                        if let Ok(mut r) = results.lock() {
                            r[k] = Some(s);
                        }
                    }
                    Err(e) => {
                        if let Ok(mut v) = errors.lock() {
                            v.push(format!("{job:?}: {e}"));
                        }
                    }
                }
            });
        }
    });
    let errors = errors.lock().map_err(|_| "lock")?.clone();
    if !errors.is_empty() {
        return Err(errors.join("; ").into());
    }
    let results = results.lock().map_err(|_| "lock")?.clone();
    results
        .into_iter()
        .map(|r| r.ok_or_else(|| "a run is missing".into()))
        .collect()
}

fn main() -> Res<()> {
    let args: Vec<String> = std::env::args().collect();
    let duration = arg(&args, "--duration", 6.0)?;
    let bound = arg(&args, "--bound", 100.0)?;
    let optional = |name: &str| -> Res<Option<f64>> {
        if args.iter().any(|a| a == name) {
            Ok(Some(arg(&args, name, 0.0)?))
        } else {
            Ok(None)
        }
    };
    let v = Variant {
        pitch_same: args.iter().any(|a| a == "--pitch-same"),
        joint_stiffness: optional("--joint-stiffness")?,
        joint_damping: optional("--joint-damping")?,
        ideal_sensors: args.iter().any(|a| a == "--ideal-sensors"),
        no_noise: args.iter().any(|a| a == "--no-sensor-noise"),
        no_latency: args.iter().any(|a| a == "--no-mocap-latency"),
        exact_encoders: args.iter().any(|a| a == "--exact-encoders"),
        no_rotor_lag: args.iter().any(|a| a == "--no-rotor-lag"),
    };
    println!("# set-up changes: {v:?}");
    VARIANT.set(v).map_err(|_| "variant set twice")?;
    let grid_only = args.iter().any(|a| a == "--grid-only");
    // The analysis at eq. 15's I_φ (4.80e-3), as the boundary tables of fidelity.md.
    let analysis = PoseRegion::quad_fig6c(RobotModel::new(DRAGON_QUAD)?.roll_inertia()[0])?;

    // Baselines: the default servo (eq. 13, 25 rad/s, 0.7).
    let baseline = run_all(&METHODS.map(|m| (m, Servo::Pd(25.0, 0.7))), duration, bound)?;
    let base_power: Vec<f64> = baseline.iter().map(high_band_power).collect();
    println!("# Fig. 6(c) hover (vertical-rhombus), {duration} s, metrics after 2 s; default servo (25 rad/s, 0.7)");
    println!();
    for (m, s) in METHODS.iter().zip(&baseline) {
        println!(
            "{m:?}: {}, gyro power > 1 Hz {:.3e} (rad/s)^2, RMS e_R {:.4?} rad",
            s.outcome,
            high_band_power(s),
            s.rms_e_rot
        );
    }

    let mut jobs = Vec::new();
    for w in OMEGAS {
        for z in ZETAS {
            for m in METHODS {
                jobs.push((m, Servo::Pd(w, z)));
            }
        }
    }
    let grid = run_all(&jobs, duration, bound)?;
    let verdict = |k: usize, s: &ScenarioSummary| -> (char, f64) {
        let ratio = high_band_power(s) / base_power[k].max(1e-300);
        let c = if s.diverged.is_some() {
            'D'
        } else if high_band_power(s) > OSCILLATING {
            'O'
        } else if high_band_power(s) > WEAK {
            'o'
        } else {
            '.'
        };
        (c, ratio)
    };

    println!();
    println!("# cells ({duration} s, divergence bound {bound} rad/s on |w_root| + sum |q_dot|): conventional / proposed, D diverged (at t), O oscillating (gyro power > 1 Hz above {OSCILLATING:e} (rad/s)^2), o weakly (above {WEAK:e}), . neither; gyro power > 1 Hz as a multiple of the default servo's; RMS ||e_R|| [rad]");
    println!();
    print!("| omega_n [rad/s] |");
    for z in ZETAS {
        print!(" zeta {z} |");
    }
    println!();
    print!("|---|");
    for _ in ZETAS {
        print!("---|");
    }
    println!();
    let mut sim_bound = vec![[0.0f64; 2]; OMEGAS.len()];
    let mut weak_bound = vec![[0.0f64; 2]; OMEGAS.len()];
    for (a, w) in OMEGAS.iter().enumerate() {
        print!("| {w} |");
        for (b, z) in ZETAS.iter().enumerate() {
            let mut cell = Vec::new();
            for (k, _) in METHODS.iter().enumerate() {
                let s = &grid[(a * ZETAS.len() + b) * METHODS.len() + k];
                let (c, ratio) = verdict(k, s);
                if c == 'D' || c == 'O' {
                    sim_bound[a][k] = sim_bound[a][k].max(*z);
                }
                if c != '.' {
                    weak_bound[a][k] = weak_bound[a][k].max(*z);
                }
                cell.push(match s.diverged {
                    Some(t) => format!("D {t:.1} s"),
                    None => format!("{c} {ratio:.1}x {:.3}", norm3(s.rms_e_rot)),
                });
            }
            print!(" {} |", cell.join(" / "));
        }
        println!();
    }

    println!();
    println!("# largest unstable zeta per omega_n: simulation (grid {ZETAS:?}; 0 = none) beside App. C-D (0.005 grid; 0 = stable on the grid)");
    println!();
    println!("| omega_n [rad/s] | sim conventional (incl. o) | sim proposed (incl. o) | D_conv continuous | D_conv 40 Hz ZOH | D_conv 40 Hz + 1 period | proposed eq. 163 | proposed 40 Hz + 1 period |");
    println!("|---|---|---|---|---|---|---|---|");
    for (a, &w) in OMEGAS.iter().enumerate() {
        let c = Method::Conventional;
        let p = Method::Proposed;
        println!(
            "| {w} | {:.2} ({:.2}) | {:.2} ({:.2}) | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} |",
            sim_bound[a][0],
            weak_bound[a][0],
            sim_bound[a][1],
            weak_bound[a][1],
            analysis.boundary(c, w, Form::Continuous),
            analysis.boundary(c, w, Form::Sampled(0)),
            analysis.boundary(c, w, Form::Sampled(1)),
            analysis.boundary(p, w, Form::Continuous),
            analysis.boundary(p, w, Form::Sampled(1)),
        );
    }

    if grid_only {
        return Ok(());
    }
    // The three servo models in the same pose.
    let position = |delay: f64| {
        GimbalServoModel::Position(PositionServoConfig {
            command_delay: delay,
            ..PositionServoConfig::default()
        })
    };
    let models = [
        Servo::Model(GimbalServoModel::Pd, "eq. 13 PD, 25 rad/s, 0.7 (default)"),
        Servo::Model(
            GimbalServoModel::source_pid(),
            "source simulator: effort PID 50 N m/rad + 0.1 N m s/rad",
        ),
        Servo::Model(position(0.01), "position servo, 10 ms delay (default)"),
        Servo::Model(position(0.0), "position servo, no delay"),
        Servo::Model(
            position(0.025),
            "position servo, 25 ms delay (one control period)",
        ),
    ];
    let mut jobs = Vec::new();
    for s in models {
        for m in METHODS {
            for bound in [None, Some(1000.0)] {
                jobs.push((m, s, bound));
            }
        }
    }
    let runs = run_jobs(&jobs, &|(m, s, b)| {
        run_in(Scenario::VerticalRhombus, m, s, Some(duration), b)
    })?;
    println!();
    println!("# servo models in the Fig. 6(c) pose, {duration} s; divergence bound on |w_root| + sum |q_dot| (joint and gimbal rates) 100 rad/s (default) or 1000 rad/s");
    println!();
    println!("| servo | method | bound [rad/s] | outcome | RMS e_r [m] | RMS e_R [rad] | gyro power > 1 Hz [(rad/s)^2] (x default) | gimbal rate RMS [rad/s] |");
    println!("|---|---|---|---|---|---|---|---|");
    for (s, (method, servo, bound)) in runs.iter().zip(&jobs) {
        let name = match servo {
            Servo::Model(_, n) => *n,
            Servo::Pd(..) => "",
        };
        let k = usize::from(*method == ControlMethod::Proposed);
        println!(
            "| {name} | {method:?} | {} | {} | {:.3?} | {:.3?} | {:.2e} ({:.1}x) | {:.3} |",
            bound.unwrap_or(100.0),
            s.outcome,
            s.rms_e_r,
            s.rms_e_rot,
            high_band_power(s),
            high_band_power(s) / base_power[k].max(1e-300),
            s.gimbal_rate_rms
        );
    }

    // The source simulator's servo in every flight scenario (full durations).
    let source = Servo::Model(GimbalServoModel::source_pid(), "source-pid");
    let mut jobs = Vec::new();
    for sc in Scenario::ALL {
        for m in METHODS {
            for bound in [None, Some(1000.0)] {
                jobs.push((sc, m, bound));
            }
        }
    }
    let runs = run_jobs(&jobs, &|(sc, m, b)| run_in(sc, m, source, None, b))?;
    println!();
    println!("# the source simulator's servo in the flight scenarios (their own durations), bound 100 / 1000 rad/s");
    println!();
    println!("| scenario | method | bound [rad/s] | outcome | RMS e_r [m] | RMS e_R [rad] | gyro power > 1 Hz [(rad/s)^2] | gimbal rate RMS [rad/s] |");
    println!("|---|---|---|---|---|---|---|---|");
    for (s, (sc, method, bound)) in runs.iter().zip(&jobs) {
        println!(
            "| {} | {method:?} | {} | {} | {:.3?} | {:.3?} | {:.2e} | {:.3} |",
            s.scenario,
            bound.unwrap_or(100.0),
            s.outcome,
            s.rms_e_r,
            s.rms_e_rot,
            high_band_power(s),
            s.gimbal_rate_rms
        );
        let _ = sc;
    }
    Ok(())
}
