//! Settling of the tip after an impulse (the RVM paper's 2 % criterion), and the Foxglove scene of the bar.

use super::*;

/// 2 % settling of the deviation `e` after an impulse that ends at `t0` (started at
/// `t_impulse`), within [t0, t_end) (see the module documentation).
pub fn settle(
    times: &[f64],
    e: &[f64],
    energy: &[f64],
    t0: f64,
    t_impulse: f64,
    t_end: f64,
) -> Settling {
    let idx: Vec<usize> = (0..times.len())
        .filter(|&i| times[i] >= t0 && times[i] < t_end)
        .collect();
    // Final value: the mean over the last 20 % of the window.
    let tail: Vec<f64> = idx
        .iter()
        .filter(|&&i| times[i] >= t_end - 0.2 * (t_end - t0))
        .map(|&i| e[i])
        .collect();
    let final_value = tail.iter().sum::<f64>() / tail.len().max(1) as f64;
    let e: Vec<f64> = e.iter().map(|v| v - final_value).collect();
    let peak_i = idx
        .iter()
        .copied()
        .max_by(|a, b| e[*a].abs().total_cmp(&e[*b].abs()));
    let Some(peak_i) = peak_i else {
        return Settling {
            time: t_impulse,
            settling_time: f64::NAN,
            peak: 0.0,
            direct: false,
            decay_rate: f64::NAN,
        };
    };
    let peak = e[peak_i].abs();
    let threshold = 0.02 * peak;
    let last_out = idx
        .iter()
        .copied()
        .filter(|&i| e[i].abs() > threshold)
        .max()
        .unwrap_or(peak_i);
    let window = t_end - t0;
    if times[last_out] < t_end - 0.15 * window {
        return Settling {
            time: t_impulse,
            settling_time: times[last_out] - t_impulse,
            peak,
            direct: true,
            decay_rate: f64::NAN,
        };
    }
    // Decay fit from the peak on: vibration energy E − E_eq ∝ e^{−2σt}.
    let pts: Vec<(f64, f64)> = idx
        .iter()
        .filter(|&&i| i >= peak_i && energy[i] > 0.0)
        .map(|&i| (times[i], energy[i].ln()))
        .collect();
    let np = pts.len() as f64;
    let (sx, sy) = pts.iter().fold((0.0, 0.0), |(a, b), (x, y)| (a + x, b + y));
    let (mx, my) = (sx / np, sy / np);
    let (sxy, sxx) = pts.iter().fold((0.0, 0.0), |(a, b), (x, y)| {
        (a + (x - mx) * (y - my), b + (x - mx) * (x - mx))
    });
    let slope = if sxx > 0.0 && np >= 10.0 {
        sxy / sxx
    } else {
        f64::NAN
    };
    let sigma = -0.5 * slope;
    let settling_time = if sigma > 0.0 && sigma.is_finite() {
        times[peak_i] - t_impulse + 50f64.ln() / sigma
    } else {
        f64::NAN
    };
    Settling {
        time: t_impulse,
        settling_time,
        peak,
        direct: false,
        decay_rate: sigma,
    }
}

/// Writes the bar (line strip), the arm (line strip) and the modules (cubes with thrust arrows)
/// as one `foxglove.SceneUpdate` in the world frame.
pub(super) fn write_scene(
    logger: &mut McapLogger,
    t: f64,
    world: &BarWorld,
    actuators: &[RvmActuator],
) -> Result<(), ScenarioError> {
    let ns = (t.max(0.0) * 1e9).round() as u64;
    let stamp = json!({"sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000});
    let pt = |p: &Vector2<f64>| json!({"x": p.x, "y": 0.0, "z": p.y});
    let identity = json!({"position": {"x": 0.0, "y": 0.0, "z": 0.0}, "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}});
    let line = |points: Vec<Vector2<f64>>, thickness: f64, color: Value| {
        json!({"type": 0, "pose": identity, "thickness": thickness, "scale_invariant": false,
               "points": points.iter().map(pt).collect::<Vec<_>>(), "color": color, "colors": [], "indices": []})
    };
    let mut cubes = Vec::new();
    let mut arrows = Vec::new();
    for (k, a) in actuators.iter().enumerate() {
        if let Some(iso) = world.module_isometry(k) {
            let q = iso.rotation;
            let p = iso.translation.vector;
            cubes.push(json!({"pose": {"position": {"x": p.x, "y": p.y, "z": p.z},
                                        "orientation": {"x": q.i, "y": q.j, "z": q.k, "w": q.w}},
                              "size": {"x": 0.06, "y": 0.25, "z": 0.04},
                              "color": {"r": 0.3, "g": 0.3, "b": 0.3, "a": 0.9}}));
            // Arrow along the module's z axis: rotate the arrow's x axis onto it.
            let to_z = q * nalgebra::UnitQuaternion::from_axis_angle(
                &nalgebra::Vector3::y_axis(),
                -std::f64::consts::FRAC_PI_2,
            );
            arrows.push(json!({"pose": {"position": {"x": p.x, "y": p.y, "z": p.z},
                                         "orientation": {"x": to_z.i, "y": to_z.j, "z": to_z.k, "w": to_z.w}},
                               "shaft_length": (a.produced_thrust() * 0.03).max(1e-3), "shaft_diameter": 0.012,
                               "head_length": 0.04, "head_diameter": 0.03,
                               "color": {"r": 0.95, "g": 0.35, "b": 0.1, "a": 1.0}}));
        }
    }
    let entity = json!({
        "timestamp": stamp, "frame_id": "world", "id": "rvm_bar",
        "lifetime": {"sec": 0, "nsec": 0}, "frame_locked": false,
        "lines": [line(world.centre_line(), 0.01, json!({"r": 0.75, "g": 0.75, "b": 0.8, "a": 1.0})),
                  line(world.arm_points(), 0.05, json!({"r": 0.95, "g": 0.55, "b": 0.1, "a": 1.0}))],
        "cubes": cubes, "arrows": arrows,
    });
    logger.write_json(
        aerolink_sim::mcap_log::topics::SCENE,
        t,
        &json!({"deletions": [], "entities": [entity]}),
    )?;
    Ok(())
}
