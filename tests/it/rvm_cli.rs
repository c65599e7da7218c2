//! `aerolink rvm …` end to end: JSON shapes, relations between outputs that must hold
//! (energy-scaled vs state gramian determinants, Theorem 2 diagonals), Theorem 1 cases from the
//! command line, the feed-forward zeroing the tip, the design constraints, and exit code 2 with a
//! message naming the argument on bad input.

use serde_json::Value;

fn aerolink(args: &[&str]) -> (i32, Value, String) {
    let out = crate::common::aerolink(args);
    let stdout = String::from_utf8_lossy(&out.stdout).to_string();
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    let json = serde_json::from_str(&stdout).unwrap_or(Value::Null);
    (out.status.code().unwrap_or(-1), json, stderr)
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

/// Node of the bare cantilever's second mode, x/L, from the classical mode shape.
fn bare_mode2_node() -> f64 {
    let bisect = |f: &dyn Fn(f64) -> f64, mut a: f64, mut b: f64| {
        let fa = f(a);
        for _ in 0..200 {
            let m = 0.5 * (a + b);
            if f(m) * fa > 0.0 {
                a = m;
            } else {
                b = m;
            }
        }
        0.5 * (a + b)
    };
    let lambda = bisect(&|l: f64| 1.0 + l.cos() * l.cosh(), 4.0, 5.0);
    let sigma = (lambda.cosh() + lambda.cos()) / (lambda.sinh() + lambda.sin());
    bisect(
        &|u: f64| {
            let z = lambda * u;
            z.cosh() - z.cos() - sigma * (z.sinh() - z.sin())
        },
        0.7,
        0.85,
    )
}

#[test]
fn modes_json_is_complete_and_self_consistent() {
    let (code, v, err) = aerolink(&["rvm", "modes", "--modes", "4", "--json"]);
    assert_eq!(code, 0, "{err}");
    let f = numbers(&v["frequencies_hz"]);
    assert_eq!(f.len(), 4);
    assert!(f.windows(2).all(|w| w[0] < w[1] && w[0] > 0.0));
    assert_eq!(v["phi_at_modules"].as_array().unwrap().len(), 2);
    assert_eq!(numbers(&v["phi_at_modules"][0]).len(), 4);
    assert_eq!(numbers(&v["dphi_at_modules"][1]).len(), 4);
    assert!(numbers(&v["phi_tip"]).iter().all(|p| *p > 0.0));
    assert_eq!(v["controllable"], true);
    assert_eq!(v["rank"], 8);
    for c in ["placing", "tilting", "mode_independency"] {
        assert_eq!(v["conditions"][c], true);
    }
    // z = T x with T = diag(I, Ω): det W_z = det W_x · Π ω_i².
    let g = &v["gramian"];
    let omega2: f64 = f
        .iter()
        .map(|h| (2.0 * std::f64::consts::PI * h).powi(2))
        .product();
    let det = g["det"].as_f64().unwrap();
    let det_scaled = g["det_scaled"].as_f64().unwrap();
    assert!((det_scaled / (det * omega2) - 1.0).abs() < 1e-6);
    // The Lyapunov residual is reported and small.
    assert!(g["lyapunov_residual"].as_f64().unwrap() < 1e-10);
    assert!(g["lyapunov_residual_scaled"].as_f64().unwrap() < 1e-10);
    // Theorem 2 keeps the exact diagonal blocks, so its traces equal the exact ones.
    let t2 = &v["gramian_theorem2"];
    for key in ["trace", "trace_scaled"] {
        let a = g[key].as_f64().unwrap();
        let b = t2[key].as_f64().unwrap();
        assert!((a / b - 1.0).abs() < 1e-9, "{key}: {a} vs {b}");
    }
    assert!(t2["det"].as_f64().unwrap() > 0.0 && t2["det_scaled"].as_f64().unwrap() > 0.0);
}

#[test]
fn theorem1_cases_from_the_command_line() {
    let node = format!("{}:0.3:0", 2.0 * bare_mode2_node());
    let (code, v, err) = aerolink(&["rvm", "modes", "--modes", "4", "--modules", &node, "--json"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(v["conditions"]["placing"], false);
    assert_eq!(v["controllable"], false);
    assert_eq!(v["rank"], 6);
    let pair = format!("{node},1.3:0.3:0");
    let (_, v, _) = aerolink(&["rvm", "modes", "--modes", "4", "--modules", &pair, "--json"]);
    assert_eq!(v["conditions"]["placing"], true);
    assert_eq!(v["rank"], 8);
    let along = "1.9:0.3:0.001:1.5707963267948966";
    let (_, v, _) = aerolink(&["rvm", "modes", "--modules", along, "--json"]);
    assert_eq!(v["conditions"]["tilting"], false);
    assert_eq!(v["controllable"], false);
}

/// A bar file without modules (a bare cantilever, as a new user would try first): `rvm modes`
/// gives the Euler–Bernoulli cantilever's frequencies, ω_n = (β_n L)² √(EI / (ρA L⁴)) with the
/// roots of 1 + cos βL cosh βL = 0 bisected here, and controllability and gramians as null (JSON)
/// or n/a (text).
#[test]
fn modes_of_a_bare_bar_are_the_cantilevers_and_controllability_is_not_applicable() {
    let dir = std::env::temp_dir().join(format!("aerolink-rvm-bare-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("bare.toml");
    let (length, e, rho, width, thickness): (f64, f64, f64, f64, f64) =
        (1.5, 200e9, 7850.0, 0.03, 0.004);
    std::fs::write(
        &file,
        format!(
            "[bar]\nlength = {length:?}\nyoungs_modulus = {e:?}\ndensity = {rho:?}\n\
             width = {width:?}\nthickness = {thickness:?}\nmodes = 4\ndamping_ratio = 0.01\n"
        ),
    )
    .unwrap();
    let path = file.to_str().unwrap();
    let (code, v, err) = aerolink(&["rvm", "modes", "--bar", path, "--json"]);
    assert_eq!(code, 0, "{err}");
    let bisect = |mut a: f64, mut b: f64| {
        let f = |l: f64| 1.0 + l.cos() * l.cosh();
        let fa = f(a);
        for _ in 0..200 {
            let m = 0.5 * (a + b);
            if f(m) * fa > 0.0 {
                a = m;
            } else {
                b = m;
            }
        }
        0.5 * (a + b)
    };
    let roots = [
        bisect(1.0, 3.0),
        bisect(4.0, 5.0),
        bisect(7.0, 8.5),
        bisect(10.0, 12.0),
    ];
    assert!((roots[0] - 1.8751).abs() < 1e-4 && (roots[1] - 4.6941).abs() < 1e-4);
    let ei = e * width * thickness.powi(3) / 12.0;
    let rho_a = rho * width * thickness;
    let f = numbers(&v["frequencies_hz"]);
    let lambda = numbers(&v["lambda"]);
    assert_eq!(f.len(), 4);
    for ((hz, l), want) in f.iter().zip(&lambda).zip(roots) {
        let omega = want * want * (ei / (rho_a * length.powi(4))).sqrt();
        assert!(
            (hz * 2.0 * std::f64::consts::PI / omega - 1.0).abs() < 1e-9,
            "{hz} Hz"
        );
        assert!((l / want - 1.0).abs() < 1e-9);
    }
    assert!(numbers(&v["damping_ratios"])
        .iter()
        .all(|z| (z - 0.01).abs() < 1e-15));
    assert!(numbers(&v["phi_tip"]).iter().all(|p| *p > 0.0));
    for key in [
        "controllable",
        "rank",
        "conditions",
        "gramian",
        "gramian_theorem2",
    ] {
        assert!(v[key].is_null(), "{key}: {}", v[key]);
    }
    assert_eq!(v["phi_at_modules"].as_array().unwrap().len(), 0);
    let out = crate::common::aerolink(&["rvm", "modes", "--bar", path]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0));
    assert!(
        text.contains("controllable: n/a") && text.contains("gramians: n/a"),
        "{text}"
    );
    // Commands that need modules still refuse, naming what is missing.
    let (code, _, err) = aerolink(&["rvm", "lqr", "--bar", path]);
    assert_eq!(code, 2);
    assert!(err.contains("no modules"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn place_finds_positions_in_range_and_writes_the_map() {
    let dir = std::env::temp_dir().join(format!("aerolink-rvm-map-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let map = dir.join("map.csv");
    let (code, v, err) = aerolink(&[
        "rvm",
        "place",
        "--count",
        "2",
        "--metric",
        "det",
        "--step",
        "0.15",
        "--map",
        map.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let p = numbers(&v["positions"]);
    assert_eq!(p.len(), 2);
    assert!(p[0] < p[1] && p[0] > 0.0 && p[1] <= 1.95);
    assert!(v["metric"].as_f64().unwrap() >= v["grid_metric"].as_f64().unwrap());
    let text = std::fs::read_to_string(&map).unwrap();
    // 13 grid positions 0.15 … 1.95: C(13, 2) = 78 pairs plus the header.
    assert_eq!(text.lines().count(), 79);
    assert!(text.starts_with("l1,l2,det,trace"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn feedforward_zeroes_the_tip() {
    let (code, v, err) = aerolink(&["rvm", "feedforward", "--json"]);
    assert_eq!(code, 0, "{err}");
    assert!(v["tip_deflection_after"].as_f64().unwrap().abs() < 1e-9);
    assert!(v["tip_deflection_before"].as_f64().unwrap() < 0.0);
    assert_eq!(numbers(&v["thrusts"]).len(), 2);
    let (code, v, _) = aerolink(&["rvm", "feedforward", "--angle", "-0.5", "--json"]);
    assert_eq!(code, 0);
    assert!(v["tip_deflection_after"].as_f64().unwrap().abs() < 1e-9);
}

#[test]
fn lqr_and_design_report_their_residuals() {
    let (code, v, err) = aerolink(&["rvm", "lqr", "--json"]);
    assert_eq!(code, 0, "{err}");
    assert!(v["riccati_residual"].as_f64().unwrap() <= 1e-9);
    assert_eq!(v["stable"], true);
    let (code, v, err) = aerolink(&[
        "rvm",
        "design",
        "--starts",
        "6",
        "--check-samples",
        "6",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(v["constraint_residuals"]["max"].as_f64().unwrap() <= 1e-9);
    assert_eq!(v["sampling_check"]["optimiser_not_worse"], true);
    let u = &v["u"];
    for i in 0..2 {
        let n: f64 = numbers(&u[i]).iter().map(|x| x * x).sum();
        assert!((n - 1.0).abs() < 1e-12);
    }
}

#[test]
fn bad_input_exits_with_code_2_and_names_the_argument() {
    let dir = std::env::temp_dir().join(format!("aerolink-rvm-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let malformed = dir.join("bad.toml");
    std::fs::write(&malformed, "[bar\nlength = 2").unwrap();
    let negative = dir.join("neg.toml");
    std::fs::write(
        &negative,
        "[bar]\nlength = 2.0\nyoungs_modulus = 7e10\ndensity = 2700\nwidth = 0.04\nthickness = 0.003\n[[module]]\nposition = 1.0\nmass = -1\ninertia = 0\n",
    )
    .unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["rvm", "modes", "--modules", "2.5:0.3:0", "--json"],
            "--modules",
        ),
        (
            vec!["rvm", "modes", "--modules", "abc", "--json"],
            "--modules",
        ),
        (
            vec!["rvm", "modes", "--modules", "1.0:NaN:0", "--json"],
            "--modules",
        ),
        (
            vec!["rvm", "modes", "--modules", "1.0:-0.3:0", "--json"],
            "mass",
        ),
        (
            vec!["rvm", "place", "--step", "0.1", "--damping-ratio", "0"],
            "--damping-ratio",
        ),
        (vec!["rvm", "modes", "--modes", "12", "--json"], "--modes"),
        (
            vec!["rvm", "modes", "--bar", malformed.to_str().unwrap()],
            "malformed",
        ),
        (
            vec!["rvm", "modes", "--bar", negative.to_str().unwrap()],
            "mass",
        ),
        (
            vec!["rvm", "modes", "--bar", "/nonexistent/bar.toml"],
            "cannot read",
        ),
        (vec!["rvm", "place", "--count", "0", "--json"], "--count"),
        (vec!["rvm", "place", "--step", "-1", "--json"], "--step"),
        (
            vec!["rvm", "design", "--d-aero", "0.5", "--json"],
            "--d-aero",
        ),
    ];
    for (args, needle) in cases {
        let (code, _, err) = aerolink(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err:?} lacks {needle}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// Found by the CLI property test: `rvm modes --damping-ratio 0` (documented as accepted)
/// exited 2 with "the controllability gramian needs damping > 0", not naming the option, and
/// `rvm place` the same. Now `modes` of an undamped bar gives its modes and controllability
/// (modal damping changes neither) with the gramians not applicable (null), and `place`, which
/// needs the gramian, refuses naming `--damping-ratio`.
#[test]
fn an_undamped_bar_has_modes_but_no_gramian() {
    let (code, damped, err) = aerolink(&["rvm", "modes", "--damping-ratio", "0.01", "--json"]);
    assert_eq!(code, 0, "{err}");
    for zero in ["0", "-0"] {
        let (code, undamped, err) = aerolink(&["rvm", "modes", "--damping-ratio", zero, "--json"]);
        assert_eq!(code, 0, "{zero}: {err}");
        assert_eq!(
            numbers(&undamped["frequencies_hz"]),
            numbers(&damped["frequencies_hz"])
        );
        assert_eq!(undamped["controllable"], damped["controllable"]);
        assert!(undamped["gramian"].is_null() && undamped["gramian_theorem2"].is_null());
        assert!(!damped["gramian"].is_null());
        assert!(undamped["notes"]["gramian"]
            .as_str()
            .unwrap()
            .contains("undamped"));
    }
    let (code, _, err) = aerolink(&["rvm", "place", "--step", "0.1", "--damping-ratio", "0"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("--damping-ratio") && err.contains("damping > 0"),
        "{err}"
    );
}
