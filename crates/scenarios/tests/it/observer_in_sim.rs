//! The external wrench observer of eq. 103–104 running in the simulation loop on what the robot
//! measures (motion capture, gyro, encoders, the rotors' thrust) sees the push of the
//! `disturbance` scenario (20 N along world y for 0.1 s on the end of link 4, 5 s in) as the
//! first-order response the gain K_w sets, predicted here from the known push: during the push
//! `f (1 − e^{−K t})`, afterwards a decay with time constant 1/K_w = 0.2 s (Table 2).
//!
//! The simulated robot is not the rigid body eq. 103 assumes: the push bends the chain against
//! its joint servos, so for a few control periods part of the momentum is in the links' relative
//! motion, which the CoG velocity of eq. 19–20 (q̇ ≈ 0) does not see. The comparison therefore
//! allows the prediction's change over one control period, and the decay time constant is fitted
//! once that motion has died out. Measured 2026-12-13 (ideal sensors): peak 8.07 N (predicted
//! 7.87 N), 0.24 N from the prediction after the bending (1.1 N during it), decay time constant
//! 0.186 s (7 % below 1/K_w: the chain's residual swing); with the default sensors (mocap at
//! 100 Hz with 10 ms latency and noise) the response lags by up to two control periods, peaks
//! at 8.67 N and is 0.6 N from the lagged prediction; 0.64 N of noise before the push.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use aerolink_core::control::observer::ObserverConfig;
use aerolink_scenarios::flight::{run_scenario, Scenario, ScenarioOptions, DISTURBANCE_PUSH};
use aerolink_sim::config::SensorConfig;
use aerolink_sim::core::multilink::{RobotModel, DRAGON_QUAD};
use aerolink_sim::wrench_observer::{estimated_force, WrenchEstimateSample, WrenchObserverProbe};

const CONTROL_PERIOD: f64 = 0.025;

/// Flies the disturbance scenario for 7 s and returns the observer's samples after 2 s.
fn observed(sensors: SensorConfig) -> (Vec<WrenchEstimateSample>, f64) {
    let model = RobotModel::new(DRAGON_QUAD).unwrap();
    let config = ObserverConfig::default();
    let gain = config.gain[1];
    let mut probe = WrenchObserverProbe::new(model, config).unwrap();
    let mut options = ScenarioOptions {
        duration: Some(7.0),
        ..ScenarioOptions::default()
    };
    options.config.sensors = sensors;
    let summary = run_scenario(model, Scenario::Disturbance, &options, &mut [&mut probe]).unwrap();
    assert!(summary.diverged.is_none(), "the flight diverged");
    let samples: Vec<_> = probe
        .history
        .iter()
        .copied()
        .filter(|s| s.time > 2.0)
        .collect();
    assert!(samples.len() > 150, "{} samples", samples.len());
    (samples, gain)
}

/// The first-order response of ŵ_ex,y to the known push (the independent prediction).
fn predicted(gain: f64, t: f64) -> f64 {
    let push = DISTURBANCE_PUSH;
    let (t0, t1) = (push.start, push.start + push.duration);
    if t <= t0 {
        0.0
    } else if t <= t1 {
        push.force.y * (1.0 - (-gain * (t - t0)).exp())
    } else {
        push.force.y * (1.0 - (-gain * push.duration).exp()) * (-gain * (t - t1)).exp()
    }
}

/// Largest |estimate − prediction| beyond the prediction's range over `[t − lag, t + period]`,
/// from `from` to 1.5 s after the push.
fn worst_excess(samples: &[WrenchEstimateSample], gain: f64, lag: f64, from: f64) -> f64 {
    let t0 = DISTURBANCE_PUSH.start;
    let mut worst = 0.0f64;
    for s in samples
        .iter()
        .filter(|s| s.time > from && s.time < t0 + 1.5)
    {
        let window: Vec<f64> = (0..=20)
            .map(|k| {
                predicted(
                    gain,
                    s.time - lag + (lag + CONTROL_PERIOD) * k as f64 / 20.0,
                )
            })
            .collect();
        let lo = window.iter().copied().fold(f64::MAX, f64::min);
        let hi = window.iter().copied().fold(f64::MIN, f64::max);
        let y = estimated_force(s).y;
        worst = worst.max(lo - y).max(y - hi);
    }
    worst
}

fn peak(samples: &[WrenchEstimateSample]) -> f64 {
    samples
        .iter()
        .map(|s| estimated_force(s).y)
        .fold(f64::MIN, f64::max)
}

/// Largest force estimate before the push (noise and model error only) \[N\].
fn quiet(samples: &[WrenchEstimateSample]) -> f64 {
    samples
        .iter()
        .filter(|s| s.time < DISTURBANCE_PUSH.start)
        .map(|s| estimated_force(s).norm())
        .fold(0.0f64, f64::max)
}

/// Least-squares fit of ln ŵ_y over the decay, from 0.1 s after the push while the prediction
/// is above 1 N.
fn decay_time_constant(samples: &[WrenchEstimateSample], gain: f64) -> f64 {
    let t1 = DISTURBANCE_PUSH.start + DISTURBANCE_PUSH.duration;
    let decay: Vec<(f64, f64)> = samples
        .iter()
        .filter(|s| s.time > t1 + 0.1 && predicted(gain, s.time) > 1.0)
        .map(|s| (s.time, estimated_force(s).y))
        .collect();
    assert!(decay.len() >= 8, "{} decay samples", decay.len());
    assert!(decay.iter().all(|(_, y)| *y > 0.0), "decay not positive");
    let n = decay.len() as f64;
    let (mt, my) = decay
        .iter()
        .fold((0.0, 0.0), |(a, b), (t, y)| (a + t, b + y.ln()));
    let (mt, my) = (mt / n, my / n);
    let (sxy, sxx) = decay.iter().fold((0.0, 0.0), |(a, b), (t, y)| {
        (a + (t - mt) * (y.ln() - my), b + (t - mt) * (t - mt))
    });
    -sxx / sxy
}

#[test]
fn observer_in_the_loop_follows_the_push_with_the_time_constant_of_k_w() {
    let (samples, gain) = observed(SensorConfig::ideal());
    let t1 = DISTURBANCE_PUSH.start + DISTURBANCE_PUSH.duration;
    let (quiet, peak) = (quiet(&samples), peak(&samples));
    let worst_all = worst_excess(&samples, gain, 0.0, DISTURBANCE_PUSH.start - 0.5);
    // Once the chain's bending has died out (0.1 s after the push).
    let worst = worst_excess(&samples, gain, 0.0, t1 + 0.1);
    let tau = decay_time_constant(&samples, gain);
    let predicted_peak = predicted(gain, DISTURBANCE_PUSH.start + DISTURBANCE_PUSH.duration);
    println!(
        "ideal sensors: quiet {quiet:.3} N, peak {peak:.3} N (predicted {predicted_peak:.3}), \
         worst excess {worst_all:.3} N (after the bending: {worst:.3} N), decay time constant \
         {tau:.4} s (1/K_w = {:.4} s)",
        1.0 / gain
    );
    assert!(quiet < 0.05, "estimate before the push {quiet} N");
    assert!(
        worst < 0.3,
        "estimate off the first-order response by {worst} N"
    );
    assert!(
        worst_all < 0.2 * predicted_peak,
        "transient off by {worst_all} N"
    );
    assert!(
        (peak - predicted_peak).abs() < 0.05 * predicted_peak,
        "peak {peak} vs {predicted_peak}"
    );
    assert!(
        (tau * gain - 1.0).abs() < 0.1,
        "time constant {tau} s vs {} s",
        1.0 / gain
    );
}

#[test]
fn observer_with_mocap_noise_and_latency_sees_the_push_late_but_whole() {
    let (samples, gain) = observed(SensorConfig::default());
    let quiet = quiet(&samples);
    let peak = peak(&samples);
    // Motion capture: 10 ms latency, 100 Hz hold, velocity noise: allow two control periods.
    let t1 = DISTURBANCE_PUSH.start + DISTURBANCE_PUSH.duration;
    let worst = worst_excess(&samples, gain, 2.0 * CONTROL_PERIOD, t1 + 0.1);
    let predicted_peak = predicted(gain, DISTURBANCE_PUSH.start + DISTURBANCE_PUSH.duration);
    println!(
        "default sensors: quiet {quiet:.3} N, peak {peak:.3} N (predicted {predicted_peak:.3}), \
         worst excess after the bending (50 ms lag allowed) {worst:.3} N"
    );
    assert!(quiet < 0.8, "estimate before the push {quiet} N");
    assert!(worst < 1.0, "estimate off the lagged response by {worst} N");
    assert!(
        (peak - predicted_peak).abs() < 0.15 * predicted_peak,
        "peak {peak} vs {predicted_peak}"
    );
}
