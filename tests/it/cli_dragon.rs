//! The `aerolink dragon …` and `aerolink demo` commands end to end: JSON keys, values checked
//! against the library computed independently from the printed command, negative numbers in
//! lists, and exit code 2 with a message naming the argument on bad input.

use std::process::Output;

use aerolink::core::multilink::wrench::achieved_wrench;
use aerolink::core::multilink::{JointAngles, RobotModel, DRAGON_QUAD};
use nalgebra::Vector6;
use serde_json::Value;

use crate::common::aerolink;

fn json_of(out: &Output) -> Value {
    assert!(
        out.status.success(),
        "exit {:?}: {}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON on stdout")
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

const TRANSFORMED: &str = "-0.6,-1.57,-0.6,0,0,1.57";

#[test]
fn allocate_parses_negative_numbers_and_its_residual_is_the_printed_commands() {
    let wrench = "1.0,-0.5,72.0,0.1,-0.2,0.05";
    for joints_arg in [
        vec!["--joints", TRANSFORMED],
        vec![&*Box::leak(
            format!("--joints={TRANSFORMED}").into_boxed_str(),
        )],
    ] {
        let mut args = vec!["dragon", "allocate"];
        args.extend(joints_arg.iter().copied());
        args.extend(["--wrench", wrench, "--json"]);
        let v = json_of(&aerolink(&args));
        for key in ["lambda", "phi", "theta", "residual", "iterations", "status"] {
            assert!(v.get(key).is_some(), "missing {key}: {v}");
        }
        // Recompute ‖w − Q(θ, φ) λ‖ from the printed command with the library.
        let model = RobotModel::new(DRAGON_QUAD).unwrap();
        let q = JointAngles::<4>::from_slice(&[-0.6, -1.57, -0.6, 0.0, 0.0, 1.57]).unwrap();
        let to4 = |v: &Value| -> [f64; 4] { floats(v).try_into().unwrap() };
        let kin = model
            .kinematics(&q, &to4(&v["phi"]), &to4(&v["theta"]))
            .unwrap();
        let w = Vector6::new(1.0, -0.5, 72.0, 0.1, -0.2, 0.05);
        let residual = (w - achieved_wrench(&kin, &to4(&v["lambda"]))).norm();
        let printed = v["residual"].as_f64().unwrap();
        assert!((residual - printed).abs() < 1e-9, "{residual} vs {printed}");
        assert_eq!(v["status"], "converged");
        assert!(printed <= 1e-6);
    }
}

#[test]
fn the_three_methods_are_selectable() {
    for method in ["two-stage", "paper", "conventional"] {
        let v = json_of(&aerolink(&[
            "dragon",
            "allocate",
            "--joints",
            "0,1.5708,0,1.5708,0,1.5708",
            "--wrench",
            "0,0,72.1,0,0,0",
            "--method",
            method,
            "--json",
        ]));
        assert!(v["residual"].as_f64().unwrap() <= 1e-6, "{method}: {v}");
    }
}

#[test]
fn feasibility_and_hover_report_the_paper_quantities() {
    let v = json_of(&aerolink(&[
        "dragon",
        "feasibility",
        "--joints",
        "0,1.5708,0,1.5708,0,1.5708",
        "--json",
    ]));
    // Sec. 2.2.1: f_min = N_r with free gimbals.
    assert!((v["f_min"].as_f64().unwrap() - 4.0).abs() < 1e-9, "{v}");
    for key in ["tau_min", "f_min_fixed_phi", "tau_min_fixed_phi"] {
        assert!(v[key].as_f64().unwrap() > 0.0, "{key}: {v}");
    }
    let upright = v["tau_min_fixed_phi"].as_f64().unwrap();
    let v = json_of(&aerolink(&[
        "dragon",
        "feasibility",
        "--joints",
        "0,1.5708,0,1.5708,0,1.5708",
        "--attitude",
        "fig6c",
        "--json",
    ]));
    assert!(v["tau_min_fixed_phi"].as_f64().unwrap() < upright, "{v}");
    let v = json_of(&aerolink(&[
        "dragon",
        "hover",
        "--joints",
        "0,1.5708,0,1.5708,0,1.5708",
        "--json",
    ]));
    assert!((v["total_mass"].as_f64().unwrap() - DRAGON_QUAD.total_mass()).abs() < 1e-12);
    let lambda = floats(&v["lambda"]);
    let weight = DRAGON_QUAD.total_mass() * DRAGON_QUAD.gravity;
    assert!(lambda.iter().sum::<f64>() >= weight - 1e-6, "{lambda:?}");
    assert_eq!(floats(&v["cog_in_root"]).len(), 3);
}

#[test]
fn a_robot_file_gives_the_same_result_as_the_built_in_quad() {
    let args = ["dragon", "hover", "--joints", TRANSFORMED, "--json"];
    let built_in = json_of(&aerolink(&args));
    let mut with_file = args.to_vec();
    with_file.extend(["--robot", "models/dragon_quad.toml"]);
    assert_eq!(json_of(&aerolink(&with_file))["lambda"], built_in["lambda"]);
}

fn assert_bad_input(args: &[&str], needle: &str) {
    let out = aerolink(args);
    assert_eq!(
        out.status.code(),
        Some(2),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(needle),
        "{args:?}: stderr {err:?} lacks {needle:?}"
    );
    assert!(out.stdout.is_empty() || !String::from_utf8_lossy(&out.stdout).contains("NaN"));
}

#[test]
fn bad_input_exits_with_code_2_and_names_the_argument() {
    let w = "0,0,72,0,0,0";
    let q0 = "0,0,0,0,0,0";
    // (arguments after `dragon`, the argument the message must name)
    let cases: [(&[&str], &str); 15] = [
        (
            &["allocate", "--joints", "0,1,2", "--wrench", w],
            "--joints",
        ),
        (
            &["allocate", "--joints", "0,NaN,0,0,0,0", "--wrench", w],
            "--joints",
        ),
        (
            &["allocate", "--joints", "0,2.5,0,0,0,0", "--wrench", w],
            "--joints",
        ),
        (
            &["allocate", "--joints", "0,x,0,0,0,0", "--wrench", w],
            "--joints",
        ),
        (&["allocate", "--joints", q0, "--wrench", "1,2"], "--wrench"),
        (
            &[
                "allocate", "--joints", q0, "--wrench", w, "--method", "magic",
            ],
            "--method",
        ),
        (
            &["hover", "--joints", q0, "--robot", "no/such.toml"],
            "--robot",
        ),
        (&["feasibility", "--joints", q0, "--phi", "0,0"], "--phi"),
        (
            &["hover", "--joints", q0, "--attitude", "1,2"],
            "--attitude",
        ),
        (
            &["oscillation", "--joints", q0, "--servo-kd", "-1"],
            "--servo-kd",
        ),
        (&["max-contact-force", "--width", "-1"], "--width"),
        (&["max-contact-force", "--width", "0.005"], "--width"),
        (&["max-contact-force", "--thrust-max", "-1"], "--thrust-max"),
        (
            &["max-contact-force", "--torque-max", "NaN"],
            "--torque-max",
        ),
        (&["max-contact-force", "--joints", "0,1"], "--joints"),
    ];
    for (args, needle) in cases {
        let mut full = vec!["dragon"];
        full.extend_from_slice(args);
        assert_bad_input(&full, needle);
    }
    let dir = std::env::temp_dir().join(format!("aerolink-cli-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "this is = not [a robot").unwrap();
    assert_bad_input(
        &[
            "dragon",
            "hover",
            "--joints",
            "0,0,0,0,0,0",
            "--robot",
            bad.to_str().unwrap(),
        ],
        "--robot",
    );
    let negative = dir.join("negative.toml");
    let text = std::fs::read_to_string("models/dragon_quad.toml").unwrap();
    std::fs::write(
        &negative,
        text.replacen("mass = 0.7408", "mass = -0.7408", 1),
    )
    .unwrap();
    assert_bad_input(
        &[
            "dragon",
            "hover",
            "--joints",
            "0,0,0,0,0,0",
            "--robot",
            negative.to_str().unwrap(),
        ],
        "mass",
    );
}

#[test]
fn oscillation_reports_beta_and_the_stability_checks() {
    let v = json_of(&aerolink(&[
        "dragon",
        "oscillation",
        "--joints",
        "0,1.5708,0,1.5708,0,1.5708",
        "--attitude",
        "fig6c",
        "--json",
    ]));
    assert_eq!(v["axes"].as_array().unwrap().len(), 3);
    assert_eq!(v["beta"].as_array().unwrap().len(), 4);
    // A roll inertia far above the critical one of the x axis makes the conventional loop
    // oscillate (eq. 38–39) while the proposed one stays stable.
    let critical = v["axes"][0]["critical_roll_inertia"].as_f64().unwrap();
    let heavy = format!("{}", critical * 1.5);
    let v = json_of(&aerolink(&[
        "dragon",
        "oscillation",
        "--joints",
        "0,1.5708,0,1.5708,0,1.5708",
        "--attitude",
        "fig6c",
        "--roll-inertia",
        &heavy,
        "--json",
    ]));
    assert_eq!(v["conventional_oscillates"], true, "{v}");
    assert_eq!(v["proposed_stable"], true, "{v}");
}

#[test]
fn the_demo_runs_and_shows_both_poses() {
    let out = aerolink(&["demo", "--json", "--no-sim"]);
    let v = json_of(&out);
    let poses = v["hover"].as_array().unwrap();
    assert_eq!(poses.len(), 2);
    for pose in poses {
        for row in pose["allocations"].as_array().unwrap() {
            assert!(row["residual"].as_f64().unwrap() <= 1e-6, "{row}");
        }
    }
}

/// `dragon max-contact-force`: the printed optimum satisfies eq. 70 and the bounds of eq. 101–102,
/// and the joint-only value is the closed form `τ_max / max_j(−g_j)` of the printed
/// `g = J_cᵀ n_c` (every g_j ≤ 0 in this grasp); with f̄ = 0 both cases agree.
#[test]
fn max_contact_force_reports_the_paper_case_and_its_checks() {
    let v = json_of(&aerolink(&["dragon", "max-contact-force", "--json"]));
    for key in [
        "f_c",
        "f_c_joint_only",
        "tau_q",
        "f_in",
        "primal_residual",
        "dual_residual",
        "status",
    ] {
        assert!(v.get(key).is_some(), "missing {key}: {v}");
    }
    assert_eq!(v["status"], "Solved");
    let f_c = v["f_c"].as_f64().unwrap();
    let joint_only = v["f_c_joint_only"].as_f64().unwrap();
    let g = floats(&v["contact_joint_torque_per_newton"]);
    assert!(g.iter().all(|x| *x <= 1e-12));
    let closed = 7.0 / g.iter().map(|x| -x).fold(0.0, f64::max);
    assert!(
        (joint_only - closed).abs() < 1e-6 * closed,
        "{joint_only} vs {closed}"
    );
    assert!(f_c > 1.8 * joint_only, "{f_c} vs {joint_only}");
    let f_in: Vec<Vec<f64>> = v["f_in"].as_array().unwrap().iter().map(floats).collect();
    assert_eq!(f_in.len(), 4);
    for k in 0..3 {
        let s: f64 = f_in.iter().map(|f| f[k]).sum();
        assert!(s.abs() < 1e-6, "Σ f_in[{k}] = {s}");
    }
    for f in &f_in {
        assert!(f[0].hypot(f[1]) <= 10.0 + 1e-6);
    }
    for t in floats(&v["tau_q"]) {
        assert!((-1e-6..=7.0 + 1e-6).contains(&t), "{t}");
    }
    assert!((v["width"].as_f64().unwrap() - 0.1).abs() < 1e-9);
    let v0 = json_of(&aerolink(&[
        "dragon",
        "max-contact-force",
        "--thrust-max",
        "0",
        "--json",
    ]));
    let (a, b) = (
        v0["f_c"].as_f64().unwrap(),
        v0["f_c_joint_only"].as_f64().unwrap(),
    );
    assert!((a - b).abs() < 1e-5 * b, "{a} vs {b}");
}

/// The shared data's URDF of the 2021 quad (beside the repository).
fn quad_urdf() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/dragon_quad_2021.urdf")
}

fn hover_lambda(robot: Option<&str>) -> Vec<f64> {
    let mut args = vec!["dragon", "hover", "--joints", TRANSFORMED, "--json"];
    if let Some(r) = robot {
        args.extend(["--robot", r]);
    }
    floats(&json_of(&aerolink(&args))["lambda"])
}

#[test]
fn a_urdf_robot_hovers_like_the_built_in_quad_and_exports_round_trip() {
    // The URDF with its 0.5 g of dummy links lumped in: thrusts within 0.01 N of the built-in.
    let built_in = hover_lambda(None);
    let urdf = quad_urdf();
    let from_urdf = hover_lambda(Some(urdf.to_str().unwrap()));
    for (a, b) in from_urdf.iter().zip(built_in.iter()) {
        assert!((a - b).abs() < 0.01, "{from_urdf:?} vs {built_in:?}");
    }
    // Export the built-in quad as URDF (+ mapping) and fly the export: the same thrusts.
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"));
    let out = dir.join("exported_quad.urdf");
    let status = aerolink(&[
        "dragon",
        "export",
        "--format",
        "urdf",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    assert!(dir.join("exported_quad.mapping.toml").exists());
    let exported = hover_lambda(Some(out.to_str().unwrap()));
    for (a, b) in exported.iter().zip(built_in.iter()) {
        assert!((a - b).abs() < 1e-9, "{exported:?} vs {built_in:?}");
    }
    let mjcf = dir.join("exported_quad.xml");
    let status = aerolink(&[
        "dragon",
        "export",
        "--format",
        "mjcf",
        "-o",
        mjcf.to_str().unwrap(),
    ]);
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    let xml = std::fs::read_to_string(&mjcf).unwrap();
    assert!(xml.contains("<freejoint") && xml.contains("site=\"thrust4\""));
}

#[test]
fn malformed_urdf_files_exit_with_code_2_and_name_the_element() {
    let text = std::fs::read_to_string(quad_urdf()).expect("shared URDF");
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"));
    // (edit, the element the message must name); the full table is in aerolink-analysis's tests.
    let cases = [
        (
            text.replace("<link name=\"link3\">", "<link name=\"link3x\">"),
            "link3",
        ),
        (text.replace("ixx=\"0.0015\"", "ixx=\"-0.0015\""), "link3"),
        (
            text.replace("name=\"gimbal4_roll\"", "name=\"gimbal4_r\""),
            "gimbal4_roll",
        ),
        (
            text.replace("<mass value=\"0.7383\"/>", "<mass value=\"NaN\"/>"),
            "link4",
        ),
        (
            text.replace("</robot>", "<link name=\"orphan\"/></robot>"),
            "orphan",
        ),
        (
            text.replacen("type=\"fixed\"", "type=\"planar\"", 1),
            "edf1_left_mount",
        ),
        (text.replace("</robot>", ""), "malformed XML"),
    ];
    for (k, (variant, needle)) in cases.iter().enumerate() {
        let path = dir.join(format!("malformed_{k}.urdf"));
        std::fs::write(&path, variant).unwrap();
        let p = path.to_str().unwrap();
        assert_bad_input(
            &[
                "dragon",
                "hover",
                "--joints",
                "0,1.57,0,1.57,0,1.57",
                "--robot",
                p,
            ],
            needle,
        );
        assert_bad_input(
            &[
                "dragon",
                "export",
                "--format",
                "mjcf",
                "--robot",
                p,
                "-o",
                "/dev/null",
            ],
            needle,
        );
    }
}
