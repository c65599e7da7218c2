//! Bad input to `aerolink sim`, `send` and `watch` exits with code 2 and a message naming the
//! argument, before anything runs: a flag the chosen scenario family does not use (it would
//! otherwise be ignored silently), and durations too large for the clock (which used to panic
//! with exit code 101).
//!
//! Issue 18 item 5: extreme but parseable numbers (which used to run, diverge at once, or exit 1
//! with an internal message), out-of-range angles, options a mode ignores, and negative values
//! given as `--opt -1` and `--opt=-1` alike, across the subcommands.

#[test]
fn bad_input_exits_with_code_2_and_names_the_argument() {
    // (arguments, the argument the message must name)
    let cases: [(&[&str], &str); 22] = [
        (&["sim", "hover", "--modules", "1"], "--modules"),
        // The gimbal roll inertia (issue 16): the flight scenarios' only; [9.8e-4, 1] for the quad.
        (
            &["sim", "grasp-box", "--roll-inertia", "0.01"],
            "--roll-inertia",
        ),
        (
            &["sim", "rvm-sag", "--roll-inertia", "0.01"],
            "--roll-inertia",
        ),
        (
            &["sim", "vertical-rhombus", "--roll-inertia", "5e-4"],
            "--roll-inertia",
        ),
        (
            &["sim", "vertical-rhombus", "--roll-inertia=-1"],
            "--roll-inertia",
        ),
        (&["sim", "hover", "--roll-inertia", "nan"], "--roll-inertia"),
        (&["sim", "hover", "--segments", "3"], "--segments"),
        (&["sim", "hover", "--rvm", "off"], "--rvm"),
        (&["sim", "rvm-sag", "--servo-kp", "1"], "--servo-kp"),
        (
            &["sim", "rvm-sag", "--controller", "conventional"],
            "--controller",
        ),
        (&["sim", "grasp-box", "--rate", "0"], "--rate"),
        (&["sim", "grasp-box", "--dt", "0.002"], "--dt"),
        (
            &["sim", "grasp-box", "--controller", "conventional"],
            "--controller",
        ),
        (&["sim", "grasp-box", "--modules", "1"], "--modules"),
        (
            &["send", "--position", "0,0,1", "--wait", "1e300"],
            "--wait",
        ),
        (
            &["send", "--position", "0,0,1", "--interval", "1e300"],
            "--interval",
        ),
        (&["watch", "--timeout", "1e300"], "--timeout"),
        (
            &["sim", "hover", "--gimbal-servo", "stepper"],
            "--gimbal-servo",
        ),
        (
            &[
                "sim",
                "hover",
                "--gimbal-servo",
                "source-pid",
                "--servo-kp",
                "9",
            ],
            "--servo-kp",
        ),
        (
            &[
                "sim",
                "hover",
                "--gimbal-servo",
                "position",
                "--servo-delay",
                "-1",
            ],
            "--servo-delay",
        ),
        (&["sim", "hover", "--servo-delay", "0.02"], "--servo-delay"),
        (
            &["sim", "grasp-box", "--gimbal-servo", "position"],
            "--gimbal-servo",
        ),
    ];
    for (args, needle) in cases {
        let out = crate::common::aerolink(args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
    }
}

/// Runs `args`; asserts exit code 2, the option named, a short message (no long echo).
fn assert_refused(args: &[&str], needle: &str) {
    let out = crate::common::aerolink(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    assert!(stderr.contains(needle), "{args:?}: {stderr}");
    assert!(stderr.len() < 600, "{args:?}: a long message: {stderr}");
    assert!(out.stdout.is_empty(), "{args:?}: printed a result");
}

const Q: &str = "0,1.5708,0,1.5708,0,1.5708";

#[test]
fn extreme_numbers_and_out_of_range_angles_exit_2_naming_the_option() {
    let cases: &[(&[&str], &str)] = &[
        (&["sim", "hover", "--dt", "1e-9"], "--dt"),
        (&["sim", "hover", "--dt", "0.5"], "--dt"),
        (&["sim", "rvm-sag", "--dt", "1e-9"], "--dt"),
        (&["sim", "hover", "--rate", "5000"], "--rate"),
        (&["sim", "hover", "--servo-kp", "1e308"], "--servo-kp"),
        (&["sim", "hover", "--servo-kd", "1e308"], "--servo-kd"),
        (&["sim", "hover", "--duration", "inf"], "--duration"),
        (&["sim", "hover", "--duration", "1e300"], "--duration"),
        (&["sim", "grasp-box", "--duration", "1e300"], "--duration"),
        (&["serve", "hover", "--duration", "1e300"], "--duration"),
        (&["serve", "hover", "--rate", "1e-300"], "--rate"),
        (
            &[
                "dragon",
                "allocate",
                "--joints",
                Q,
                "--wrench",
                "0,0,1e160,0,0,0",
            ],
            "--wrench",
        ),
        (
            &[
                "dragon",
                "oscillation",
                "--joints",
                Q,
                "--servo-kp",
                "1e308",
            ],
            "--servo-kp",
        ),
        (
            &[
                "dragon",
                "oscillation",
                "--joints",
                Q,
                "--servo-kd",
                "1e308",
            ],
            "--servo-kd",
        ),
        (
            &[
                "dragon",
                "oscillation",
                "--joints",
                Q,
                "--roll-inertia",
                "1e308",
            ],
            "--roll-inertia",
        ),
        (
            &[
                "dragon",
                "oscillation",
                "--joints",
                Q,
                "--map",
                "--servo-kp",
                "100",
            ],
            "--servo-kp",
        ),
        (
            &["dragon", "hover", "--joints", Q, "--attitude", "100,0,0"],
            "--attitude",
        ),
        (
            &[
                "dragon",
                "feasibility",
                "--joints",
                Q,
                "--attitude",
                "0,2,0",
            ],
            "--attitude",
        ),
        (
            &["dragon", "feasibility", "--joints", Q, "--phi", "10,0,0,0"],
            "--phi",
        ),
        (
            &["dragon", "max-contact-force", "--thrust-max", "1e308"],
            "--thrust-max",
        ),
        (
            &["dragon", "max-contact-force", "--torque-max", "1e308"],
            "--torque-max",
        ),
        (
            &["rvm", "modes", "--damping-ratio", "1e308"],
            "--damping-ratio",
        ),
        (
            &["rvm", "modes", "--damping-ratio", "1e-300"],
            "--damping-ratio",
        ),
        (&["rvm", "lqr", "--q-weight", "1e-300"], "--q-weight"),
        (&["rvm", "lqr", "--r-weight", "1e-300"], "--r-weight"),
        (&["rvm", "lqr", "--q-weight", "1e300"], "--q-weight"),
        (&["rvm", "feedforward", "--gravity", "1e308"], "--gravity"),
        (&["rvm", "feedforward", "--angle", "1e308"], "--angle"),
        (&["rvm", "design", "--starts", "1000000000"], "--starts"),
        (
            &["rvm", "design", "--check-samples", "1000000000"],
            "--check-samples",
        ),
        (&["rvm", "design", "--r-max", "1e308"], "--r-max"),
        (&["rvm", "design", "--gamma", "1e308"], "--gamma"),
        (
            &[
                "send",
                "--position",
                "0,0,1",
                "--joints",
                "0,3,0,3,0,3",
                "--wait",
                "0",
            ],
            "--joints",
        ),
    ];
    for (args, needle) in cases {
        assert_refused(args, needle);
    }
}

#[test]
fn negative_values_are_parsed_alike_by_every_subcommand() {
    // `--opt -1` and `--opt=-1` give the same refusal, naming the option, for floats and
    // unsigned counts alike (before, `--opt -1` was "unexpected argument '-1'" for some).
    let cases: &[(&[&str], &str)] = &[
        (&["rvm", "lqr"], "--q-weight"),
        (&["rvm", "lqr"], "--r-weight"),
        (&["sim", "hover"], "--seed"),
        (&["serve", "hover"], "--seed"),
        (&["rvm", "place", "--step", "0.5"], "--threads"),
        (&["rvm", "design"], "--starts"),
        (&["demo"], "--duration"),
        (&["watch"], "--count"),
    ];
    for (base, option) in cases {
        let mut spaced: Vec<&str> = base.to_vec();
        spaced.extend([*option, "-1"]);
        let joined = format!("{option}=-1");
        let mut equals: Vec<&str> = base.to_vec();
        equals.push(&joined);
        let a = crate::common::aerolink(&spaced);
        let b = crate::common::aerolink(&equals);
        assert_eq!(a.status.code(), Some(2), "{spaced:?}");
        assert_eq!(b.status.code(), Some(2), "{equals:?}");
        let (ea, eb) = (
            String::from_utf8_lossy(&a.stderr),
            String::from_utf8_lossy(&b.stderr),
        );
        assert!(ea.contains(option), "{spaced:?}: {ea}");
        assert_eq!(ea, eb, "{spaced:?} and {equals:?} differ");
    }
}

#[test]
fn messages_cut_long_echoes() {
    // A 301-digit number, a 100 kB argument and a 5 MB line of a robot file: the refusal names
    // the option and stays short.
    let digits = "9".repeat(301);
    let long = "x".repeat(100_000);
    for args in [
        vec!["sim", "hover", "--duration", digits.as_str()],
        vec!["sim", "hover", "--seed", digits.as_str()],
        vec!["dragon", "hover", "--joints", long.as_str()],
        vec!["sim", long.as_str()],
    ] {
        let out = crate::common::aerolink(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{stderr}");
        assert!(stderr.len() < 800, "{} bytes: {stderr}", stderr.len());
    }
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"));
    let file = dir.join("five-megabyte-robot.toml");
    std::fs::write(&file, format!("name = {}\n", "x".repeat(5_000_000))).unwrap();
    let out = crate::common::aerolink(&[
        "dragon",
        "hover",
        "--joints",
        Q,
        "--robot",
        file.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}",
        &stderr[..stderr.len().min(300)]
    );
    assert!(
        stderr.contains("--robot"),
        "{}",
        &stderr[..stderr.len().min(300)]
    );
    assert!(stderr.len() < 3000, "{} bytes", stderr.len());
}

#[test]
fn bad_fault_arguments_exit_2_naming_the_argument() {
    let cases: &[(&[&str], &str)] = &[
        (&["sim", "hover", "--fault", "rotor-out@5:9"], "rotor = 9"),
        (&["sim", "hover", "--fault", "rotor-out@5:0"], "rotor"),
        (&["sim", "hover", "--fault", "rotor-out@-1:2"], "time T"),
        (&["sim", "hover", "--fault", "rotor-out@nan:2"], "time T"),
        (
            &["sim", "hover", "--fault", "rotor-out@5"],
            "rotor-out: expects",
        ),
        (&["sim", "hover", "--fault", "rotor-out"], "KIND@T"),
        (
            &["sim", "hover", "--fault", "spin@5:1"],
            "unknown fault kind",
        ),
        (
            &["sim", "hover", "--fault", "rotor-weak@5:2:1.5"],
            "factor k",
        ),
        (
            &["sim", "hover", "--fault", "rotor-weak@5:2"],
            "rotor-weak: expects",
        ),
        (
            &["sim", "hover", "--fault", "gimbal-stuck@5:5"],
            "rotor = 5",
        ),
        (&["sim", "hover", "--fault", "mocap-loss@5:0"], "duration D"),
        (
            &["sim", "hover", "--fault", "mocap-loss@5:inf"],
            "duration D",
        ),
        (&["sim", "hover", "--fault", "servo-delay@5:2"], "delay D"),
        (&["sim", "grasp-box", "--fault", "rotor-out@5:2"], "--fault"),
        (&["sim", "rvm-sag", "--fault", "rotor-out@5:2"], "--fault"),
        (
            &["sim", "rvm-sag", "--rotor-monitor", "on"],
            "--rotor-monitor",
        ),
        (
            &["sim", "hover", "--rotor-monitor", "maybe"],
            "--rotor-monitor",
        ),
        (
            &["sim", "rotor-failure", "--integrator-hold", "maybe"],
            "--integrator-hold",
        ),
        (
            &["sim", "grasp-box", "--integrator-hold", "on"],
            "--integrator-hold",
        ),
        (
            &["sim", "rvm-sag", "--integrator-hold", "off"],
            "--integrator-hold",
        ),
        (
            &["sim", "rotor-failure", "--gimbal-integral", "maybe"],
            "--gimbal-integral",
        ),
        (
            &["sim", "grasp-box", "--gimbal-integral", "on"],
            "--gimbal-integral",
        ),
        (
            &["sim", "rvm-sag", "--gimbal-integral", "off"],
            "--gimbal-integral",
        ),
    ];
    for (args, needle) in cases {
        assert_refused(args, needle);
    }
}

/// Found by the CLI property test (`cli_properties`): a value starting with `-` for a `sim`
/// option that took no hyphen values was refused by clap as "unexpected argument '-4' found",
/// naming no option; and `rvm place --max-position 1e-34` blamed `--step` alone and printed
/// the position with 34 zeros.
#[test]
fn values_with_a_leading_minus_and_tiny_grids_name_their_option() {
    let cases: &[(&[&str], &str)] = &[
        (&["sim", "hover", "--fault", "-43.9"], "--fault"),
        (&["sim", "hover", "--controller", "-x"], "--controller"),
        (&["sim", "hover", "--gimbal-servo", "-pd"], "--gimbal-servo"),
        (
            &["sim", "hover", "--rotor-monitor", "-on"],
            "--rotor-monitor",
        ),
        (&["sim", "rvm-sag", "--modules", "-1,1.9"], "--modules"),
        (&["sim", "rvm-sag", "--rvm", "-on"], "--rvm"),
        (
            &["rvm", "place", "--step", "0.1", "--max-position", "1e-34"],
            "--max-position",
        ),
        // The long fuzz run: a module inertia over the bar's limit was refused by the modal
        // model without naming the option.
        (&["rvm", "modes", "--modules", "1:0:1e160"], "--modules"),
        (&["rvm", "modes", "--modules", "0.0001:0.1:0"], "--modules"),
    ];
    for (args, needle) in cases {
        assert_refused(args, needle);
    }
    let out =
        crate::common::aerolink(&["rvm", "place", "--step", "0.1", "--max-position", "1e-34"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("1e-34") && !stderr.contains("0000000"),
        "{stderr}"
    );
}
