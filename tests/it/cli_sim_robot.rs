//! `aerolink sim … --robot FILE.urdf`: the original project's 2021 URDF of the quad flies the
//! hover like the built-in model (same seed, same sensors; the URDF's 0.5 g of dummy links are
//! the only difference); a malformed file, or `--robot` for the RVM bar, is refused naming it.

use serde_json::Value;

use crate::common::aerolink;

const URDF: &str = "../shared/data/dragon_quad_2021.urdf";

/// The JSON summary of a `sim … --json` run that must succeed.
fn summary(args: &[&str]) -> Value {
    let out = aerolink(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON summary")
}

fn hover(robot: Option<&str>) -> Value {
    let mut args = vec!["sim", "hover", "--json", "--duration", "6", "--seed", "3"];
    if let Some(r) = robot {
        args.extend(["--robot", r]);
    }
    summary(&args)
}

fn triple(v: &Value, key: &str) -> Vec<f64> {
    v[key]
        .as_array()
        .unwrap_or_else(|| panic!("{key} missing"))
        .iter()
        .map(|x| x.as_f64().unwrap_or(f64::NAN))
        .collect()
}

#[test]
fn the_2021_urdf_hovers_like_the_built_in_quad() {
    let built_in = hover(None);
    let urdf = hover(Some(URDF));
    assert_eq!(built_in["outcome"], "completed");
    assert_eq!(urdf["outcome"], "completed");
    for key in ["rms_e_r", "rms_e_R"] {
        for (a, b) in triple(&built_in, key).iter().zip(triple(&urdf, key)) {
            // Same seed and sensor noise; the models differ by 0.5 g of lumped dummies, so the
            // errors agree to a fraction of themselves (0.3 mm / 0.3 mrad floor).
            assert!((a - b).abs() <= 0.25 * a.max(b) + 3e-4, "{key}: {a} vs {b}");
        }
    }
    let (ta, tb) = (
        built_in["max_thrust"].as_f64().unwrap_or(f64::NAN),
        urdf["max_thrust"].as_f64().unwrap_or(f64::NAN),
    );
    assert!((ta - tb).abs() < 0.1, "max thrust {ta} vs {tb} N");
}

#[test]
fn a_malformed_robot_file_and_robot_for_an_rvm_scenario_are_refused_naming_the_option() {
    let dir = std::env::temp_dir().join(format!("aerolink-sim-robot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let file = dir.join("bad.toml");
    std::fs::write(&file, "not a robot = [").expect("write");
    let out = aerolink(&["sim", "hover", "--robot", file.to_str().unwrap_or_default()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("--robot"), "{stderr}");
    let out = aerolink(&["sim", "rvm-sag", "--robot", URDF]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--robot"));
}

/// `--roll-inertia` (issue 16) is the I_φ simulated: the summary reports it for every gimbal,
/// for the built-in quad and for the 2021 URDF (which the option changes the same way); the
/// default is the robot's own (the quad's 5.68e-3 kg m², written out from its bodies).
#[test]
fn the_roll_inertia_option_is_the_one_the_summary_reports() {
    let own = 0.0004
        + 0.4578 * (0.00042f64.powi(2) + 0.01523f64.powi(2))
        + 0.0048
        + 0.4235 * (0.00046f64.powi(2) + (0.037f64 - 0.0073).powi(2));
    for (robot, value, expected) in [
        (None, None, own),
        (None, Some("0.02"), 0.02),
        (Some(URDF), Some("0.03"), 0.03),
    ] {
        let mut args = vec!["sim", "vertical-rhombus", "--json", "--duration", "0.3"];
        if let Some(r) = robot {
            args.extend(["--robot", r]);
        }
        if let Some(v) = value {
            args.extend(["--roll-inertia", v]);
        }
        let v = summary(&args);
        let got = triple(&v, "roll_inertia");
        assert_eq!(got.len(), 4, "{args:?}");
        for g in got {
            assert!(
                (g - expected).abs() <= 1e-12 * expected,
                "{args:?}: {g} vs {expected}"
            );
        }
    }
}

/// `--integrator-hold on|off` and `--gimbal-integral on|off` reach the controller, and the
/// summary says which: on by default in the rotor-failure scenarios, off elsewhere, and the
/// option overrides both.
#[test]
fn the_integrator_hold_option_is_the_one_the_summary_reports() {
    for option in ["integrator-hold", "gimbal-integral"] {
        for (scenario, value, expected) in [
            ("rotor-failure", None, true),
            ("rotor-failure", Some("off"), false),
            ("hover", None, false),
            ("hover", Some("on"), true),
        ] {
            let flag = format!("--{option}");
            let mut args = vec!["sim", scenario, "--json", "--duration", "0.3"];
            if let Some(v) = value {
                args.extend([flag.as_str(), v]);
            }
            let v = summary(&args);
            assert_eq!(v[option.replace('-', "_")], expected, "{args:?}");
        }
    }
}
