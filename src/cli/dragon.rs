//! `aerolink dragon …`: allocation, feasibility, hover, oscillation and the maximum grasp
//! contact force of a DRAGON-type robot, and the export of its model (MJCF, URDF).
//!
//! Wrenches are `[fx, fy, fz, tx, ty, tz]` in the CoG frame (origin at the composite CoG, axes of
//! the base link, by default the root link 1), torques about the CoG. Angles in radians.

use std::path::PathBuf;

use aerolink::analysis::model_file::{dragon_quad, load_robot, AnyRobot};
use aerolink::analysis::with_robot;
use aerolink::core::control::allocation::{
    AllocationMethod, AllocationReport, AllocationRequest, Allocator, AllocatorConfig, Command,
};
use aerolink::core::math::rpy_rotation;
use aerolink::core::multilink::feasibility::{
    f_min, f_min_fixed_phi_with_up, tau_min, tau_min_fixed_phi,
};
use aerolink::core::multilink::{JointAngles, Kinematics, RobotModel};
use clap::{Args, Subcommand, ValueEnum};
use nalgebra::{Vector3, Vector6};
use serde::Serialize;
use serde_json::Value;

use super::dragon_output::{
    AllocationOutput, FeasibilityOutput, HoverOutput, MaxContactOutput, OscillationAxisOutput,
    OscillationCell, OscillationMap, OscillationOutput,
};
use super::{parse_list, print_json, CliError};

/// DRAGON subcommands.
#[derive(Debug, Subcommand)]
pub enum DragonCommand {
    /// Allocate a wrench (CoG frame) to thrusts λ and gimbal angles φ, θ (eq. 31–32, 45–76).
    Allocate(AllocateArgs),
    /// Guaranteed minimum control force and torque, free and with φ fixed (eq. 5–10, 77–81).
    Feasibility(FeasibilityArgs),
    /// Hover allocation (gravity only) with feasibility, total mass and CoG.
    Hover(HoverArgs),
    /// Does the conventional method oscillate in this pose? β, k' and the App. C–D checks
    /// (eq. 35–39, 137, 147, 155–168).
    Oscillation(OscillationArgs),
    /// Maximum contact force of a two-ended grasp with thrust and with joint torque alone, an
    /// SOCP (eq. 98–102 with eq. 70–71); default: the paper's case of Sec. 5.4.1.
    MaxContactForce(MaxContactArgs),
    /// Write the robot model as MuJoCo MJCF or as a clean URDF (with its mapping file).
    #[command(
        after_help = "MJCF: a free root body (link1), the chain as hinge joints, the gimbal \
roll/pitch bodies with position servos (eq. 13 with I_phi of eq. 15), one thrust actuator per rotor \
at {F_i} along its z axis (ctrlrange = thrust limits), the model's inertials exactly, no contacts. \
URDF: the default naming convention (link{i}, joint{i}_pitch/yaw, gimbal{i}_roll/pitch, rotor{i}), \
no origin rotations; the rotor mass/arm, base link and gravity, which a URDF cannot hold, go to \
FILE's mapping file (robot.urdf -> robot.mapping.toml), which --robot reads back."
    )]
    Export(ExportArgs),
}

/// Formats of `dragon export`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ExportFormat {
    /// MuJoCo MJCF XML.
    Mjcf,
    /// URDF (plus `FILE.mapping.toml` beside it).
    Urdf,
}

/// `dragon export`.
#[derive(Debug, Args)]
pub struct ExportArgs {
    /// Output format.
    #[arg(long, value_enum)]
    format: ExportFormat,
    /// Robot description file (TOML or URDF); default: the built-in quad.
    #[arg(long, value_name = "FILE")]
    robot: Option<PathBuf>,
    /// Output file.
    #[arg(short = 'o', long = "output", value_name = "FILE")]
    output: PathBuf,
}

fn export(a: &ExportArgs) -> Result<(), CliError> {
    use aerolink::analysis::urdf::{mapping_path, to_mjcf, to_urdf, MjcfOptions};
    let robot = load_file(a.robot.as_ref())?;
    let name = a
        .output
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("robot")
        .to_string();
    let write = |path: &std::path::Path, text: &str| {
        std::fs::write(path, text)
            .map_err(|e| CliError::input(format!("-o {}: cannot write: {e}", path.display())))
    };
    let failed = |e: aerolink::analysis::urdf::UrdfError| CliError::failure(e.to_string());
    match a.format {
        ExportFormat::Mjcf => {
            let xml = with_robot!(&robot, m => to_mjcf(m.params(), &name, &MjcfOptions::default()))
                .map_err(failed)?;
            write(&a.output, &xml)?;
        }
        ExportFormat::Urdf => {
            let (xml, mapping) =
                with_robot!(&robot, m => to_urdf(m.params(), &name)).map_err(failed)?;
            write(&a.output, &xml)?;
            write(&mapping_path(&a.output), &mapping)?;
        }
    }
    Ok(())
}

/// `dragon max-contact-force`.
#[derive(Debug, Args)]
pub struct MaxContactArgs {
    /// Joint angles q = [pitch_1, yaw_1, …] \[rad\]; default the paper's grasp
    /// `0,1.53,0,π/2,0,1.36` (quad only).
    #[arg(long, allow_hyphen_values = true, value_name = "Q1,Q2,…")]
    joints: Option<String>,
    /// Object width \[m\]: the contacts are placed on the axes of the end links, beyond their tips
    /// by the same length, this far apart.
    #[arg(long, allow_hyphen_values = true, default_value_t = 0.1)]
    width: f64,
    /// f̄: bound of each rotor's lateral internal force \[N\] (eq. 101); paper Sec. 5.4.1: 10.
    #[arg(long, allow_hyphen_values = true, default_value_t = 10.0)]
    thrust_max: f64,
    /// τ_max: joint torque bound [N m] (eq. 102).
    #[arg(long, allow_hyphen_values = true, default_value_t = 7.0)]
    torque_max: f64,
    /// Lower joint torque bound [N m] (eq. 102: 0; e.g. −7 for a symmetric bound).
    #[arg(long, allow_hyphen_values = true, default_value_t = 0.0)]
    torque_min: f64,
    /// Robot description file (TOML, or URDF by its `.urdf` name); default: the built-in quad.
    #[arg(long, value_name = "FILE")]
    robot: Option<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

/// `dragon oscillation`.
#[derive(Debug, Args)]
pub struct OscillationArgs {
    #[command(flatten)]
    robot: RobotArgs,
    /// Attitude {W}R_{CoG} as roll,pitch,yaw \[rad\] (Z-Y-X), or `fig6c` (Rx(π/2) Rz(π/4)); default level.
    #[arg(long, allow_hyphen_values = true, value_name = "R,P,Y")]
    attitude: Option<String>,
    /// Gimbal servo P gain k_φ,p [1/s²] (eq. 13), in (0, 1e6]; default 625 (assumed, see
    /// README). Not with --map, which sets its own.
    #[arg(long, allow_hyphen_values = true)]
    servo_kp: Option<f64>,
    /// Gimbal servo D gain k_φ,d [1/s] (eq. 13), in (0, 1e4]; default 35 (assumed). Not with
    /// --map.
    #[arg(long, allow_hyphen_values = true)]
    servo_kd: Option<f64>,
    /// Roll inertia I_φ [kg m²] (eq. 15), in [0, 1e3]; default 2 m_rotor l² of the robot model
    /// (with --map: the base that the map scales).
    #[arg(long, allow_hyphen_values = true)]
    roll_inertia: Option<f64>,
    /// Instead of one servo, map the region: servo natural frequency ω_n ∈ {10, 20, 30, 50, 80}
    /// rad/s × damping ratio ζ ∈ {0.05, 0.1, 0.2, 0.4, 0.7, 1.0} × I_φ ∈ {1, 3, 10, 30} × the
    /// model's, with k_φ,p = ω_n², k_φ,d = 2ζω_n.
    #[arg(long)]
    map: bool,
}

/// Options shared by the DRAGON commands.
#[derive(Debug, Args)]
pub struct RobotArgs {
    /// Joint angles q = [pitch_1, yaw_1, …] \[rad\], comma-separated (2(N−1) values).
    #[arg(long, allow_hyphen_values = true, value_name = "Q1,Q2,…")]
    pub joints: String,
    /// Robot description file (TOML, see models/dragon_quad.toml, or URDF by its `.urdf` name,
    /// with ROBOT.mapping.toml beside it if the names differ); default: the built-in quad.
    #[arg(long, value_name = "FILE")]
    pub robot: Option<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// Allocation methods on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MethodArg {
    /// Two-stage allocation, stage 1 solved to the constrained minimum of eq. 45 (default).
    TwoStage,
    /// Two-stage allocation with the paper's literal iterations (eq. 60–63).
    Paper,
    /// Single-stage allocation of the full wrench (eq. 31–32).
    Conventional,
}

impl From<MethodArg> for AllocationMethod {
    fn from(m: MethodArg) -> Self {
        match m {
            MethodArg::TwoStage => AllocationMethod::TwoStage,
            MethodArg::Paper => AllocationMethod::Paper,
            MethodArg::Conventional => AllocationMethod::Conventional,
        }
    }
}

/// `dragon allocate`.
#[derive(Debug, Args)]
pub struct AllocateArgs {
    #[command(flatten)]
    robot: RobotArgs,
    /// Desired wrench [fx, fy, fz, tx, ty, tz] in the CoG frame [N, N m], each |component|
    /// ≤ 1e6.
    #[arg(long, allow_hyphen_values = true, value_name = "FX,FY,FZ,TX,TY,TZ")]
    wrench: String,
    /// Truncated wrench for stage 1 (eq. 44); default: the same as --wrench.
    #[arg(long, allow_hyphen_values = true, value_name = "FX,FY,FZ,TX,TY,TZ")]
    truncated: Option<String>,
    /// Allocation method.
    #[arg(long, value_enum, default_value = "two-stage")]
    method: MethodArg,
    /// Disable singularity avoidance (eq. 82–89).
    #[arg(long)]
    no_singularity_avoidance: bool,
    /// Enable large-thrust avoidance (Alg. 1, eq. 75–76; off by default, see README).
    #[arg(long)]
    large_thrust_avoidance: bool,
}

/// `dragon feasibility`.
#[derive(Debug, Args)]
pub struct FeasibilityArgs {
    #[command(flatten)]
    robot: RobotArgs,
    /// Fixed roll angles φ \[rad\] for f'_min, τ'_min, within the model's roll limits; default:
    /// the hover allocation's φ.
    #[arg(long, allow_hyphen_values = true, value_name = "PHI1,…")]
    phi: Option<String>,
    /// Attitude {W}R_{CoG} as roll,pitch,yaw \[rad\] (Z-Y-X) or `fig6c`, for gravity and "up"; default level.
    #[arg(long, allow_hyphen_values = true, value_name = "R,P,Y")]
    attitude: Option<String>,
}

/// `dragon hover`.
#[derive(Debug, Args)]
pub struct HoverArgs {
    #[command(flatten)]
    robot: RobotArgs,
    /// Attitude {W}R_{CoG} as roll,pitch,yaw \[rad\] (Z-Y-X), or `fig6c` (Rx(π/2) Rz(π/4)); default level.
    #[arg(long, allow_hyphen_values = true, value_name = "R,P,Y")]
    attitude: Option<String>,
    /// Allocation method.
    #[arg(long, value_enum, default_value = "two-stage")]
    method: MethodArg,
}

/// Runs a DRAGON subcommand.
pub fn run(cmd: DragonCommand) -> Result<(), CliError> {
    let (robot_file, json_out) = match &cmd {
        DragonCommand::Export(a) => return export(a),
        DragonCommand::Allocate(a) => (&a.robot.robot, a.robot.json),
        DragonCommand::Feasibility(a) => (&a.robot.robot, a.robot.json),
        DragonCommand::Hover(a) => (&a.robot.robot, a.robot.json),
        DragonCommand::Oscillation(a) => (&a.robot.robot, a.robot.json),
        DragonCommand::MaxContactForce(a) => (&a.robot, a.json),
    };
    let robot = load_file(robot_file.as_ref())?;
    let out = with_robot!(&robot, model => match &cmd {
        DragonCommand::Allocate(a) => allocate(model, a)?,
        DragonCommand::Feasibility(a) => feasibility(model, a)?,
        DragonCommand::Hover(a) => hover(model, a)?,
        DragonCommand::Oscillation(a) => oscillation(model, a)?,
        DragonCommand::MaxContactForce(a) => max_contact(model, a)?,
        DragonCommand::Export(_) => Value::Null,
    });
    if json_out {
        print_json(&out)?;
    } else {
        print_human(&out);
    }
    Ok(())
}

fn print_human(v: &Value) {
    if let Value::Object(map) = v {
        for (k, val) in map {
            outln!("{k:>22}: {val}");
        }
    }
}

/// Loads `--robot FILE` or, with `None`, the built-in quad.
pub fn load_file(path: Option<&PathBuf>) -> Result<AnyRobot, CliError> {
    match path {
        Some(path) => load_robot(path).map_err(|e| CliError::input(format!("--robot: {e}"))),
        None => dragon_quad()
            .map(AnyRobot::L4)
            .map_err(|e| CliError::failure(e.to_string())),
    }
}

fn joints<const N: usize>(model: &RobotModel<N>, text: &str) -> Result<JointAngles<N>, CliError> {
    let q = parse_list("joints", text)?;
    let q =
        JointAngles::<N>::from_slice(&q).map_err(|e| CliError::input(format!("--joints: {e}")))?;
    q.check_limits(model.params())
        .map_err(|e| CliError::input(format!("--joints: {e}")))?;
    Ok(q)
}

/// Largest |component| of a wrench argument [N, N m]: far beyond any robot of this kind (the
/// quad's rotors give at most 120 N), small enough that squares and norms stay finite.
pub const MAX_WRENCH: f64 = 1e6;

fn wrench_arg(name: &str, text: &str) -> Result<Vector6<f64>, CliError> {
    let w = parse_list(name, text)?;
    if w.len() != 6 {
        return Err(CliError::input(format!(
            "--{name}: expected 6 values [fx,fy,fz,tx,ty,tz], got {}",
            w.len()
        )));
    }
    if let Some((i, v)) = w.iter().enumerate().find(|(_, v)| v.abs() > MAX_WRENCH) {
        return Err(CliError::input(format!(
            "--{name}: element {i} ({}) exceeds ±{MAX_WRENCH:e} N or N m",
            super::output::num(*v)
        )));
    }
    Ok(Vector6::from_column_slice(&w))
}

fn attitude_arg(text: Option<&String>) -> Result<nalgebra::Matrix3<f64>, CliError> {
    match text {
        None => Ok(nalgebra::Matrix3::identity()),
        Some(t) if t.trim() == "fig6c" => Ok(aerolink::core::multilink::quad::fig6c_attitude()),
        Some(t) => {
            let a = parse_list("attitude", t)?;
            if a.len() != 3 {
                return Err(CliError::input(format!(
                    "--attitude: expected roll,pitch,yaw (3 values) or fig6c, got {}",
                    a.len()
                )));
            }
            use std::f64::consts::{FRAC_PI_2, PI};
            // Z-Y-X angles: roll and yaw in [−π, π], pitch in [−π/2, π/2] (each rotation has
            // one such triple; larger angles are most likely degrees or a typo).
            let tol = 1e-9;
            for (i, (name, v, max)) in [
                ("roll", a[0], PI),
                ("pitch", a[1], FRAC_PI_2),
                ("yaw", a[2], PI),
            ]
            .into_iter()
            .enumerate()
            {
                if v.abs() > max + tol {
                    return Err(CliError::input(format!(
                        "--attitude: element {i} ({name} {} rad) must be in [−{max:.4}, {max:.4}] rad",
                        super::output::num(v)
                    )));
                }
            }
            Ok(rpy_rotation(a[0], a[1], a[2]))
        }
    }
}

fn gimbal_arg<const N: usize>(name: &str, text: &str) -> Result<[f64; N], CliError> {
    let v = parse_list(name, text)?;
    let mut out = [0.0; N];
    if v.len() != N {
        return Err(CliError::input(format!(
            "--{name}: expected {N} values (one per rotor), got {}",
            v.len()
        )));
    }
    out.copy_from_slice(&v);
    Ok(out)
}

/// Allocates `request` at q from zero gimbal angles; returns the command, report and the
/// kinematics at the command.
pub fn run_allocation<const N: usize>(
    model: &RobotModel<N>,
    q: &JointAngles<N>,
    request: &AllocationRequest<N>,
    config: AllocatorConfig,
) -> Result<(Command<N>, AllocationReport, Kinematics<N>), CliError> {
    let kin = model
        .kinematics(q, &[0.0; N], &[0.0; N])
        .map_err(|e| CliError::input(format!("--joints: {e}")))?;
    // A single allocation: the singularity-avoidance offset is applied at once, not ramped;
    // τ'_min of the command is printed, so it is computed.
    let mut allocator = Allocator::new(AllocatorConfig {
        roll_offset_rate: f64::INFINITY,
        report_fixed_phi_feasibility: true,
        ..config
    });
    let mut command = Command::default();
    let report = allocator
        .allocate(model, &kin, request, &mut command)
        .map_err(|e| CliError::failure(format!("allocation failed: {e}")))?;
    let at_command = model
        .kinematics(q, &command.phi, &command.theta)
        .map_err(|e| CliError::failure(format!("kinematics at the command: {e}")))?;
    Ok((command, report, at_command))
}

/// A JSON value of an output struct (serializing these plain structs cannot fail; an error
/// would still be reported, not swallowed).
fn to_value<T: Serialize>(output: &T) -> Result<Value, CliError> {
    serde_json::to_value(output).map_err(|e| CliError::failure(format!("JSON output: {e}")))
}

fn xyz(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

fn allocate<const N: usize>(model: &RobotModel<N>, a: &AllocateArgs) -> Result<Value, CliError> {
    let q = joints(model, &a.robot.joints)?;
    let full = wrench_arg("wrench", &a.wrench)?;
    let truncated = match &a.truncated {
        Some(t) => wrench_arg("truncated", t)?,
        None => full,
    };
    let mut request = AllocationRequest::wrench(full);
    request.truncated = truncated;
    let config = AllocatorConfig {
        method: a.method.into(),
        singularity_avoidance: !a.no_singularity_avoidance,
        large_thrust_avoidance: a.large_thrust_avoidance,
        ..AllocatorConfig::default()
    };
    let (command, report, _) = run_allocation(model, &q, &request, config)?;
    to_value(&AllocationOutput::new(&command, &report))
}

fn feasibility<const N: usize>(
    model: &RobotModel<N>,
    a: &FeasibilityArgs,
) -> Result<Value, CliError> {
    let q = joints(model, &a.robot.joints)?;
    let attitude = attitude_arg(a.attitude.as_ref())?;
    let request = AllocationRequest::wrench(model.gravity_wrench(&attitude));
    let (command, _, hover_kin) = run_allocation(model, &q, &request, AllocatorConfig::default())?;
    let (phi, theta) = match &a.phi {
        Some(t) => {
            let phi = gimbal_arg::<N>("phi", t)?;
            for (i, (p, link)) in phi.iter().zip(model.params().links.iter()).enumerate() {
                let [lo, hi] = link.gimbal.roll_limits;
                if !(lo..=hi).contains(p) {
                    return Err(CliError::input(format!(
                        "--phi: element {i} ({} rad) is outside gimbal {}'s roll limits [{lo}, {hi}] rad",
                        super::output::num(*p),
                        i + 1
                    )));
                }
            }
            (phi, command.theta)
        }
        None => (command.phi, command.theta),
    };
    let kin = model
        .kinematics(&q, &phi, &theta)
        .map_err(|e| CliError::input(format!("--phi: {e}")))?;
    let up = attitude.transpose() * Vector3::z();
    to_value(&FeasibilityOutput {
        f_min: f_min(&hover_kin),
        tau_min: tau_min(&hover_kin),
        f_min_fixed_phi: f_min_fixed_phi_with_up(&kin, &up)
            .map_err(|e| CliError::failure(e.to_string()))?,
        tau_min_fixed_phi: tau_min_fixed_phi(&kin),
        phi: phi.to_vec(),
    })
}

fn hover<const N: usize>(model: &RobotModel<N>, a: &HoverArgs) -> Result<Value, CliError> {
    let q = joints(model, &a.robot.joints)?;
    let attitude = attitude_arg(a.attitude.as_ref())?;
    let request = AllocationRequest::wrench(model.gravity_wrench(&attitude));
    let config = AllocatorConfig {
        method: a.method.into(),
        ..AllocatorConfig::default()
    };
    let (command, report, kin) = run_allocation(model, &q, &request, config)?;
    let up = attitude.transpose() * Vector3::z();
    to_value(&HoverOutput {
        allocation: AllocationOutput::new(&command, &report),
        f_min: f_min(&kin),
        tau_min: tau_min(&kin),
        f_min_fixed_phi: f_min_fixed_phi_with_up(&kin, &up)
            .map_err(|e| CliError::failure(e.to_string()))?,
        total_mass: kin.total_mass,
        cog_in_root: xyz(&kin.cog_in_root),
    })
}

/// Largest `--roll-inertia` of `dragon oscillation` \[kg m²\] (the quad's is about 1e-3).
pub const MAX_ROLL_INERTIA: f64 = 1e3;

fn oscillation<const N: usize>(
    model: &RobotModel<N>,
    a: &OscillationArgs,
) -> Result<Value, CliError> {
    use aerolink::core::control::oscillation::analyse_pose;
    use aerolink::core::control::pose::PoseGains;
    let q = joints(model, &a.robot.joints)?;
    let attitude = attitude_arg(a.attitude.as_ref())?;
    use aerolink::sim::config::{MAX_SERVO_KD, MAX_SERVO_KP};
    if a.map {
        for (flag, given) in [
            ("servo-kp", a.servo_kp.is_some()),
            ("servo-kd", a.servo_kd.is_some()),
        ] {
            if given {
                return Err(CliError::input(format!(
                    "--{flag}: not used with --map (the map sets k_φ,p = ω_n², k_φ,d = 2ζω_n)"
                )));
            }
        }
    }
    let defaults = aerolink::core::control::actuators::ServoParams::default();
    let servo_kp = super::sim_args::bounded("servo-kp", a.servo_kp, 0.0, MAX_SERVO_KP, "1/s²")?
        .unwrap_or(defaults.kp);
    let servo_kd = super::sim_args::bounded("servo-kd", a.servo_kd, 0.0, MAX_SERVO_KD, "1/s")?
        .unwrap_or(defaults.kd);
    let i_phi = match a.roll_inertia {
        Some(v) if v.is_finite() && (0.0..=MAX_ROLL_INERTIA).contains(&v) => v,
        Some(v) => {
            return Err(CliError::input(format!(
                "--roll-inertia: must be a number in [0, {MAX_ROLL_INERTIA:e}] kg m², got {}",
                super::output::num(v)
            )))
        }
        None => model.roll_inertia().first().copied().unwrap_or(0.0),
    };
    if a.map {
        let mut cells = Vec::new();
        for scale in [1.0, 3.0, 10.0, 30.0] {
            for omega in [10.0, 20.0, 30.0, 50.0, 80.0] {
                for zeta in [0.05, 0.1, 0.2, 0.4, 0.7, 1.0] {
                    let (kp, kd) = (omega * omega, 2.0 * zeta * omega);
                    let r = analyse_pose(
                        model,
                        &q,
                        &attitude,
                        &PoseGains::default(),
                        kp,
                        kd,
                        i_phi * scale,
                    )
                    .map_err(|e| CliError::failure(format!("oscillation analysis: {e}")))?;
                    let margin = r
                        .axes
                        .iter()
                        .map(|ax| ax.report.margin)
                        .fold(f64::INFINITY, f64::min);
                    cells.push(OscillationCell {
                        omega_n: omega,
                        zeta,
                        servo_kp: kp,
                        servo_kd: kd,
                        roll_inertia: i_phi * scale,
                        min_margin: margin,
                        conventional_oscillates: r.conventional_oscillates,
                        proposed_stable: r.proposed_stable,
                    });
                }
            }
        }
        return to_value(&OscillationMap { map: cells });
    }
    let report = analyse_pose(
        model,
        &q,
        &attitude,
        &PoseGains::default(),
        servo_kp,
        servo_kd,
        i_phi,
    )
    .map_err(|e| CliError::failure(format!("oscillation analysis: {e}")))?;
    let axes = report
        .axes
        .iter()
        .zip(["x", "y", "z"])
        .map(|(ax, name)| OscillationAxisOutput {
            axis: name,
            coupling_c: ax.coupling,
            inertia: ax.inertia,
            k_prime: ax.report.k_prime,
            margin: ax.report.margin,
            conventional_actuator_stable: ax.report.conventional_actuator_stable,
            proposed_attitude_stable: ax.report.proposed_attitude_stable,
            critical_roll_inertia: ax.critical_roll_inertia,
        })
        .collect();
    to_value(&OscillationOutput {
        beta: report.beta.to_vec(),
        roll_inertia: i_phi,
        servo_kp,
        servo_kd,
        axes,
        conventional_oscillates: report.conventional_oscillates,
        proposed_stable: report.proposed_stable,
    })
}

/// Largest |`--thrust-max`|, |`--torque-max`|, |`--torque-min`| of `dragon max-contact-force`
/// [N, N m]: beyond it the SOCP's scaling fails.
pub const MAX_CONTACT_LIMIT: f64 = 1e4;

/// The paper's grasp of Sec. 5.4.1: pitch joints 0, yaw joints [1.53, π/2, 1.36] rad.
const PAPER_GRASP_JOINTS: [f64; 6] = [0.0, 1.53, 0.0, std::f64::consts::FRAC_PI_2, 0.0, 1.36];

fn max_contact<const N: usize>(
    model: &RobotModel<N>,
    a: &MaxContactArgs,
) -> Result<Value, CliError> {
    use aerolink::analysis::contact::{max_contact_force, ContactLimits};
    let q = match &a.joints {
        Some(text) => joints(model, text)?,
        None if N == 4 => JointAngles::<N>::from_slice(&PAPER_GRASP_JOINTS)
            .map_err(|e| CliError::failure(e.to_string()))?,
        None => {
            return Err(CliError::input(format!(
                "--joints: required for a robot with {N} links (the default is the quad's grasp)"
            )))
        }
    };
    if !(a.width.is_finite() && a.width > 0.0) {
        return Err(CliError::input(format!(
            "--width: must be a positive number [m], got {}",
            a.width
        )));
    }
    for (flag, v) in [
        ("thrust-max", a.thrust_max),
        ("torque-max", a.torque_max),
        ("torque-min", a.torque_min),
    ] {
        if v.abs() > MAX_CONTACT_LIMIT {
            return Err(CliError::input(format!(
                "--{flag}: |value| at most {MAX_CONTACT_LIMIT:e} (N or N m), got {}",
                super::output::num(v)
            )));
        }
    }
    if !(a.thrust_max.is_finite() && a.thrust_max >= 0.0) {
        return Err(CliError::input(format!(
            "--thrust-max: must be a non-negative number [N], got {}",
            a.thrust_max
        )));
    }
    if !(a.torque_max.is_finite() && a.torque_max > 0.0) {
        return Err(CliError::input(format!(
            "--torque-max: must be a positive number [N m], got {}",
            a.torque_max
        )));
    }
    if !(a.torque_min.is_finite() && a.torque_min <= 0.0) {
        return Err(CliError::input(format!(
            "--torque-min: must be a number <= 0 [N m], got {}",
            a.torque_min
        )));
    }
    let limits = ContactLimits {
        thrust_lateral_max: a.thrust_max,
        torque_min: a.torque_min,
        torque_max: a.torque_max,
    };
    let r = max_contact_force(model, &q, a.width, &limits).map_err(|e| {
        if e.bad_input() {
            CliError::input(format!("--width: {e}"))
        } else {
            CliError::failure(e.to_string())
        }
    })?;
    to_value(&MaxContactOutput {
        f_c: r.f_c,
        f_c_joint_only: r.f_c_joint_only,
        tau_q: &r.tau_q,
        tau_q_joint_only: &r.tau_q_joint_only,
        f_in: r.f_in.iter().map(xyz).collect(),
        status: &r.report.status,
        primal_residual: r.report.primal_residual,
        dual_residual: r.report.dual_residual,
        gap: r.report.gap,
        solver: &r.report,
        solver_joint_only: &r.report_joint_only,
        contact_points: r.statics.contacts.points.iter().map(xyz).collect(),
        contact_normal: xyz(&r.statics.contacts.normal),
        contact_tip_offset: r.statics.contacts.tip_offset,
        width: r.statics.contacts.width,
        contact_joint_torque_per_newton: r.statics.contact_torque.as_slice(),
    })
}
