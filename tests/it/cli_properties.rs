//! Property-based test of the CLI's option parsers (issue 18 item 1): a valid, quick command
//! line of each subcommand family with one option's value replaced by a random one — plausible
//! numbers, NaN, ±∞, 1e±309, subnormals, a 400-digit number, empty and non-numeric text,
//! lists of the wrong length or with a bad element, given as `--opt V` or `--opt=V`. Every run
//! must exit 0 (the value was fine) or 2 (bad input) with a short message naming the option;
//! never 1 (an internal failure), 101 (a panic) or a signal; and a value of a one-number option
//! that is not a finite number (NaN, ±∞, 1e309, text, empty, …) must be refused.
//!
//! Case count: `PROPTEST_CASES` (64 by default: each case runs the binary; `scripts/fuzz` runs
//! 10⁴, about 10 minutes).

#![allow(clippy::indexing_slicing, clippy::unwrap_used, clippy::panic)]

use proptest::prelude::*;
use proptest::test_runner::Config;

/// What an option takes.
#[derive(Debug, Clone, Copy)]
enum Value {
    /// One number.
    Number,
    /// `n` comma-separated numbers.
    List(usize),
    /// RVM modules `x:m:I,…`.
    Modules,
    /// A fault `KIND@T[:ARGS]`.
    Fault,
}

/// (a valid command line, the option whose value is replaced, what it takes).
const CASES: &[(&[&str], &str, Value)] = &[
    (
        &["dragon", "allocate", "--joints", "0,1.57,0,1.57,0,1.57"],
        "--wrench",
        Value::List(6),
    ),
    (
        &["dragon", "allocate", "--wrench", "0,0,60,0,0,0"],
        "--joints",
        Value::List(6),
    ),
    (
        &["dragon", "feasibility", "--joints", "0,1.57,0,1.57,0,1.57"],
        "--phi",
        Value::List(4),
    ),
    (
        &["dragon", "hover", "--joints", "0,1.57,0,1.57,0,1.57"],
        "--attitude",
        Value::List(3),
    ),
    (
        &["dragon", "oscillation", "--joints", "0,1.57,0,1.57,0,1.57"],
        "--servo-kp",
        Value::Number,
    ),
    (
        &["dragon", "oscillation", "--joints", "0,1.57,0,1.57,0,1.57"],
        "--servo-kd",
        Value::Number,
    ),
    (
        &["dragon", "oscillation", "--joints", "0,1.57,0,1.57,0,1.57"],
        "--roll-inertia",
        Value::Number,
    ),
    (&["rvm", "modes"], "--modes", Value::Number),
    (&["rvm", "modes"], "--damping-ratio", Value::Number),
    (&["rvm", "modes"], "--modules", Value::Modules),
    (&["rvm", "feedforward"], "--angle", Value::Number),
    (&["rvm", "feedforward"], "--gravity", Value::Number),
    (
        &["rvm", "place", "--step", "0.1"],
        "--damping-ratio",
        Value::Number,
    ),
    (
        &["rvm", "place", "--step", "0.1"],
        "--threads",
        Value::Number,
    ),
    (
        &["rvm", "place", "--step", "0.1"],
        "--max-position",
        Value::Number,
    ),
    (
        &["rvm", "place", "--step", "0.1"],
        "--modules",
        Value::Modules,
    ),
    (&["rvm", "lqr"], "--q-weight", Value::Number),
    (&["rvm", "lqr"], "--r-weight", Value::Number),
    (
        &["sim", "hover", "--duration", "0.2", "--json"],
        "--servo-kp",
        Value::Number,
    ),
    (
        &["sim", "hover", "--duration", "0.2", "--json"],
        "--seed",
        Value::Number,
    ),
    (
        &["sim", "hover", "--duration", "0.2", "--json"],
        "--rate",
        Value::Number,
    ),
    (
        &["sim", "hover", "--duration", "0.2", "--json"],
        "--fault",
        Value::Fault,
    ),
    (
        &["sim", "vertical-rhombus", "--duration", "0.2", "--json"],
        "--roll-inertia",
        Value::Number,
    ),
];

fn config() -> Config {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(64);
    Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    }
}

/// A number as a user might type it, or something that is not one.
fn number_text() -> BoxedStrategy<String> {
    let weird: Vec<&'static str> = vec![
        "nan",
        "NaN",
        "inf",
        "-inf",
        "+inf",
        "infinity",
        "1e309",
        "-1e309",
        "1e-320",
        "-0",
        "0",
        "1e300",
        "-1e300",
        "1e160",
        "",
        " ",
        "abc",
        "1,2",
        "0x10",
        "1_000",
        "１",
        "--",
        "-",
        "1e",
        ".",
        "+",
        "2.5.1",
        "18446744073709551616",
        "-9223372036854775809",
    ];
    prop_oneof![
        4 => (-100.0..100.0f64).prop_map(|v| format!("{v}")),
        2 => (-5i64..1000).prop_map(|v| v.to_string()),
        1 => (-300.0..300.0f64).prop_map(|e| format!("{}", 10f64.powf(e))),
        3 => prop::sample::select(weird).prop_map(str::to_owned),
        1 => Just("9".repeat(400)),
        1 => Just("x".repeat(5000)),
    ]
    .boxed()
}

/// `n` numbers, or one too few / many, or one of them bad.
fn list_text(n: usize) -> BoxedStrategy<String> {
    prop_oneof![
        3 => prop::collection::vec(-3.0..3.0f64, n)
            .prop_map(|v| v.iter().map(|x| format!("{x}")).collect::<Vec<_>>().join(",")),
        1 => prop::collection::vec(-3.0..3.0f64, n.saturating_sub(1)..=n + 1)
            .prop_map(|v| v.iter().map(|x| format!("{x}")).collect::<Vec<_>>().join(",")),
        2 => (prop::collection::vec(-3.0..3.0f64, n), 0..n, number_text()).prop_map(
            |(v, at, bad)| {
                let mut items: Vec<String> = v.iter().map(|x| format!("{x}")).collect();
                items[at] = bad;
                items.join(",")
            }
        ),
        1 => number_text(),
    ]
    .boxed()
}

/// RVM modules `x:m:I[:θ]`, comma-separated, with bad fields mixed in.
fn modules_text() -> BoxedStrategy<String> {
    let module = prop_oneof![
        3 => (0.0..2.5f64, 0.0..1.0f64, 0.0..0.01f64).prop_map(|(x, m, i)| format!("{x}:{m}:{i}")),
        1 => (number_text(), number_text(), number_text())
            .prop_map(|(x, m, i)| format!("{x}:{m}:{i}")),
        1 => number_text(),
    ];
    prop::collection::vec(module, 0..10)
        .prop_map(|v| v.join(","))
        .boxed()
}

/// A fault `KIND@T[:ARGS]` or `KIND:ARGS@T`, with bad parts mixed in.
fn fault_text() -> BoxedStrategy<String> {
    let kind = prop::sample::select(vec![
        "rotor-out",
        "rotor-weak",
        "gimbal-stuck",
        "mocap-loss",
        "servo-delay",
        "rotor",
        "",
    ]);
    prop_oneof![
        3 => (kind.clone(), 0.0..0.3f64, prop::collection::vec(number_text(), 0..3))
            .prop_map(|(k, t, args)| {
                let mut s = format!("{k}@{t}");
                for a in args {
                    s.push(':');
                    s.push_str(&a);
                }
                s
            }),
        1 => (kind, number_text(), number_text()).prop_map(|(k, a, t)| format!("{k}:{a}@{t}")),
        1 => number_text(),
    ]
    .boxed()
}

fn value_text(kind: Value) -> BoxedStrategy<String> {
    match kind {
        Value::Number => number_text(),
        Value::List(n) => list_text(n),
        Value::Modules => modules_text(),
        Value::Fault => fault_text(),
    }
}

/// A case: which command line, the new value, and whether to write `--opt=V`.
fn case() -> BoxedStrategy<(usize, String, bool)> {
    (0..CASES.len())
        .prop_flat_map(|index| (Just(index), value_text(CASES[index].2), any::<bool>()))
        .boxed()
}

proptest! {
    #![proptest_config(config())]

    /// Exit 0, or exit 2 with a short message naming the option; nothing else.
    #[test]
    fn every_option_value_is_accepted_or_refused_naming_the_option((index, value, joined) in case()) {
        let (base, option, kind) = CASES[index];
        let mut args: Vec<String> = base.iter().map(|s| (*s).to_owned()).collect();
        if joined {
            args.push(format!("{option}={value}"));
        } else {
            args.push(option.to_owned());
            args.push(value.clone());
        }
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        let out = crate::common::aerolink(&refs);
        let stderr = String::from_utf8_lossy(&out.stderr);
        let code = out.status.code();
        prop_assert!(
            code == Some(0) || code == Some(2),
            "{refs:?}: exit {code:?}, stderr {stderr}"
        );
        // The oracle for one number: anything that is not a finite number must be refused.
        if matches!(kind, Value::Number) && !value.parse::<f64>().is_ok_and(f64::is_finite) {
            prop_assert_eq!(code, Some(2), "{:?}: not a finite number accepted", refs);
        }
        if code == Some(2) {
            prop_assert!(stderr.contains(option), "{refs:?}: the message does not name {option}: {stderr}");
            prop_assert!(stderr.len() < 1000, "{refs:?}: a {} byte message", stderr.len());
        } else {
            prop_assert!(!out.stdout.is_empty(), "{refs:?}: exit 0 and no output");
        }
    }
}
