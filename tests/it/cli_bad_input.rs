//! Bad input to `aerolink sim`, `send` and `watch` exits with code 2 and a message naming the
//! argument, before anything runs: a flag the chosen scenario family does not use (it would
//! otherwise be ignored silently), and durations too large for the clock (which used to panic
//! with exit code 101).

#[test]
fn bad_input_exits_with_code_2_and_names_the_argument() {
    // (arguments, the argument the message must name)
    let cases: [(&[&str], &str); 17] = [
        (&["sim", "hover", "--modules", "1"], "--modules"),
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
