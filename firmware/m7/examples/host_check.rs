//! Host check of the firmware (run by `scripts/m7-bench` on x86):
//!
//! 1. recomputes every case of [`aerolink_m7::CASES`] with the same inputs on the host and
//!    compares each step's λ, φ, θ with the firmware's `cmd` lines (f64 bit patterns) from the
//!    QEMU log: every value must agree to 1e-9 (absolute), and every step must be present;
//! 2. checks each case's `instructions_max` (JSON line of the firmware) against the budget file;
//! 3. checks each case's `iterations_mean` (stage 1 and 2, two decimals) against the host's;
//! 4. prints each case's mean and max as multiples of the unit of cost that the `unit` image
//!    measured (its log's `{"unit":…}` line; one 6×12 minimum-norm solve by Cholesky).
//!
//! Usage: `host_check <qemu log> <budget.toml> <unit log>`; exits 1 on any mismatch, budget
//! overrun or missing unit.
use std::collections::HashMap;
use std::process::ExitCode;

use aerolink_m7::{command_bits, Runner, CASES, TIMED_STEPS, VALUES_PER_STEP, WARMUP_STEPS};

/// Largest allowed |firmware − host| of any λ [N], φ or θ [rad].
const TOLERANCE: f64 = 1e-9;

fn json_field<'a>(line: &'a str, key: &str) -> Option<&'a str> {
    let pattern = format!("\"{key}\":");
    let start = line.find(&pattern)? + pattern.len();
    let rest = &line[start..];
    let rest = rest.strip_prefix('"').unwrap_or(rest);
    let end = rest.find(['"', ',', '}'])?;
    Some(&rest[..end])
}

/// `[instructions_max]` table of the budget file: `"method/pose" = count`.
fn budgets(text: &str) -> Result<HashMap<String, u64>, String> {
    let mut out = HashMap::new();
    let mut in_table = false;
    for (n, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        if line.starts_with('[') {
            in_table = line == "[instructions_max]";
            continue;
        }
        if !in_table {
            continue;
        }
        let (key, value) = line
            .split_once('=')
            .ok_or_else(|| format!("budget line {}: expected key = value", n + 1))?;
        let key = key.trim().trim_matches('"').to_string();
        let value: u64 = value
            .trim()
            .replace('_', "")
            .parse()
            .map_err(|e| format!("budget line {}: {e}", n + 1))?;
        out.insert(key, value);
    }
    Ok(out)
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().collect();
    let (Some(log_path), Some(budget_path), Some(unit_path)) =
        (args.get(1), args.get(2), args.get(3))
    else {
        eprintln!("usage: host_check <qemu log> <budget.toml> <unit log>");
        return ExitCode::from(2);
    };
    let (log, budget_text, unit_log) = match (
        std::fs::read_to_string(log_path),
        std::fs::read_to_string(budget_path),
        std::fs::read_to_string(unit_path),
    ) {
        (Ok(a), Ok(b), Ok(c)) => (a, b, c),
        (Err(e), _, _) | (_, Err(e), _) | (_, _, Err(e)) => {
            eprintln!("host_check: {e}");
            return ExitCode::from(2);
        }
    };
    let unit = unit_log
        .lines()
        .find_map(|l| l.strip_prefix("{\"unit\":"))
        .and_then(|rest| json_field(rest, "instructions"))
        .and_then(|v| v.parse::<u64>().ok())
        .filter(|&u| u > 0);
    let Some(unit) = unit else {
        eprintln!("host_check: no unit instruction count in {unit_path}");
        return ExitCode::FAILURE;
    };
    let budget = match budgets(&budget_text) {
        Ok(b) => b,
        Err(e) => {
            eprintln!("host_check: {e}");
            return ExitCode::from(2);
        }
    };
    let mut firmware: HashMap<(String, usize), Vec<u64>> = HashMap::new();
    // "method/pose" → (instructions_mean, instructions_max).
    let mut counts: HashMap<String, (u64, u64)> = HashMap::new();
    // "method/pose" → the firmware's `iterations_mean` ("stage1", "stage2") as printed.
    let mut iterations: HashMap<String, (String, String)> = HashMap::new();
    for line in log.lines() {
        if let Some(rest) = line.strip_prefix("cmd ") {
            let mut parts = rest.split_whitespace();
            let (Some(name), Some(k)) = (parts.next(), parts.next()) else {
                continue;
            };
            let Ok(k) = k.parse::<usize>() else { continue };
            let bits: Vec<u64> = parts
                .filter_map(|h| u64::from_str_radix(h, 16).ok())
                .collect();
            firmware.insert((name.to_string(), k), bits);
        } else if line.starts_with("{\"case\"") {
            if let (Some(name), Some(mean), Some(max)) = (
                json_field(line, "case"),
                json_field(line, "instructions_mean"),
                json_field(line, "instructions_max"),
            ) {
                if let (Ok(mean), Ok(max)) = (mean.parse::<u64>(), max.parse::<u64>()) {
                    counts.insert(name.to_string(), (mean, max));
                }
            }
            let nested = line
                .split_once("\"iterations_mean\":")
                .map(|(_, rest)| rest);
            if let (Some(name), Some(rest)) = (json_field(line, "case"), nested) {
                if let (Some(a), Some(b)) = (json_field(rest, "stage1"), json_field(rest, "stage2"))
                {
                    iterations.insert(name.to_string(), (a.to_string(), b.to_string()));
                }
            }
        }
    }
    let mut failures = 0usize;
    let mut compared = 0usize;
    let mut bit_equal = 0usize;
    let mut worst = 0.0_f64;
    for case in CASES.iter() {
        let name = format!("{}/{}", case.method_name, case.pose_name);
        let mut runner = match Runner::new(case) {
            Ok(r) => r,
            Err(e) => {
                eprintln!("{name}: host controller: {e:?}");
                failures += 1;
                continue;
            }
        };
        let mut host_iterations = [0usize; 2];
        for k in 1..=WARMUP_STEPS + TIMED_STEPS {
            let host = match runner.step(&mut |_| {}) {
                Ok(c) => command_bits(&c),
                Err(e) => {
                    eprintln!("{name} step {k}: host step failed: {e:?}");
                    failures += 1;
                    break;
                }
            };
            if k > WARMUP_STEPS {
                let it = runner.last_iterations();
                host_iterations[0] += it.stage1;
                host_iterations[1] += it.stage2;
            }
            let Some(fw) = firmware.get(&(name.clone(), k)) else {
                eprintln!("{name} step {k}: no firmware command in the log");
                failures += 1;
                break;
            };
            if fw.len() != VALUES_PER_STEP {
                eprintln!(
                    "{name} step {k}: {} values, expected {VALUES_PER_STEP}",
                    fw.len()
                );
                failures += 1;
                continue;
            }
            for (i, (h, f)) in host.iter().zip(fw.iter()).enumerate() {
                let (h, f) = (f64::from_bits(*h), f64::from_bits(*f));
                let d = (h - f).abs();
                compared += 1;
                if h.to_bits() == f.to_bits() {
                    bit_equal += 1;
                } else {
                    worst = worst.max(if d.is_nan() { f64::INFINITY } else { d });
                }
                // A NaN difference fails too.
                if d.is_nan() || d > TOLERANCE {
                    eprintln!("{name} step {k} value {i}: host {h:e} firmware {f:e} (|d| = {d:e})");
                    failures += 1;
                }
            }
        }
        let means = host_iterations.map(|sum| {
            let hundredths = (sum * 100 + TIMED_STEPS / 2) / TIMED_STEPS;
            format!("{}.{:02}", hundredths / 100, hundredths % 100)
        });
        match iterations.get(&name) {
            Some((a, b)) if *a == means[0] && *b == means[1] => {}
            Some((a, b)) => {
                eprintln!(
                    "{name}: firmware iterations {a} / {b}, host {} / {}",
                    means[0], means[1]
                );
                failures += 1;
            }
            None => {
                eprintln!("{name}: no iterations_mean in the log");
                failures += 1;
            }
        }
        if let Some((mean, max)) = counts.get(&name) {
            println!(
                "{{\"case_in_units\":\"{name}\",\"unit_instructions\":{unit},\"mean\":{:.2},\"max\":{:.2}}}",
                *mean as f64 / unit as f64,
                *max as f64 / unit as f64
            );
        }
        match (counts.get(&name).map(|c| &c.1), budget.get(&name)) {
            (Some(count), Some(limit)) if count <= limit => {}
            (Some(count), Some(limit)) => {
                eprintln!("{name}: {count} instructions per step > budget {limit}");
                failures += 1;
            }
            (None, _) => {
                eprintln!("{name}: no instruction count in the log");
                failures += 1;
            }
            (_, None) => {
                eprintln!("{name}: no budget in {budget_path}");
                failures += 1;
            }
        }
    }
    println!(
        "{{\"host_check\":{{\"values_compared\":{compared},\"bit_identical\":{bit_equal},\"max_abs_difference\":{worst:e},\"tolerance\":{TOLERANCE:e},\"failures\":{failures}}}}}"
    );
    if failures == 0 && compared > 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
