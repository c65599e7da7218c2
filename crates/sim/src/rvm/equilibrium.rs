//! The static equilibrium of the discretised bar (the rvm-sag start and every run's initial
//! state): the joint springs against gravity and the module thrusts.

use aerolink_analysis::rvm::bar_file::BarSpec;
use aerolink_core::beam::RvmModule;
use nalgebra::Vector2;

use super::planar::cross2;

use crate::SimError;

/// Static equilibrium of the discretised bar (nonlinear, large rotations) under gravity and
/// follower thrusts normal to the bar at the modules, for a clamp at angle `clamp_angle` \[rad\]:
/// joint angles θ_j with k_j θ_j = M_j(θ) (the moment about joint j of every load outboard of
/// it). Solved by damped Newton with a finite-difference Jacobian. Returns the joint angles and
/// the tip deflection in the clamp frame \[m\].
pub fn static_equilibrium(
    spec: &BarSpec,
    modules: &[RvmModule],
    segments: usize,
    gravity: f64,
    clamp_angle: f64,
    thrusts: &[f64],
) -> Result<(Vec<f64>, f64), SimError> {
    let n = segments.max(2);
    let l = spec.bar.length;
    let dl = l / n as f64;
    let ei = spec.bar.flexural_rigidity();
    let seg_w = spec.bar.mass_per_length() * dl * gravity;
    let k: Vec<f64> = (0..n)
        .map(|j| if j == 0 { 2.0 * ei / dl } else { ei / dl })
        .collect();
    let attach: Vec<(usize, f64)> = modules
        .iter()
        .map(|m| {
            let s = ((m.position / dl).floor() as usize).min(n - 1);
            (s, m.position - s as f64 * dl)
        })
        .collect();
    // Residual r_j = k_j θ_j − M_j(θ).
    let residual = |theta: &[f64]| -> (Vec<f64>, f64) {
        let mut psi = Vec::with_capacity(n);
        let mut pos = Vec::with_capacity(n + 1);
        let mut a = clamp_angle;
        let mut p = Vector2::zeros();
        for t in theta {
            a += t;
            psi.push(a);
            pos.push(p);
            p += dl * Vector2::new(a.cos(), a.sin());
        }
        pos.push(p);
        // Loads: (segment index, point, force).
        let mut loads: Vec<(usize, Vector2<f64>, Vector2<f64>)> = Vec::new();
        for (j, a) in psi.iter().enumerate() {
            let dir = Vector2::new(a.cos(), a.sin());
            let base = pos.get(j).copied().unwrap_or_default();
            loads.push((j, base + dir * (dl / 2.0), Vector2::new(0.0, -seg_w)));
        }
        for (i, m) in modules.iter().enumerate() {
            let (s, off) = attach.get(i).copied().unwrap_or((0, 0.0));
            let a = psi.get(s).copied().unwrap_or(0.0);
            let dir = Vector2::new(a.cos(), a.sin());
            let normal = Vector2::new(-a.sin(), a.cos());
            let point = pos.get(s).copied().unwrap_or_default() + dir * off;
            let lambda = thrusts.get(i).copied().unwrap_or(0.0);
            loads.push((
                s,
                point,
                Vector2::new(0.0, -m.mass * gravity) + normal * lambda,
            ));
        }
        let mut r = Vec::with_capacity(n);
        for j in 0..n {
            let pj = pos.get(j).copied().unwrap_or_default();
            let moment: f64 = loads
                .iter()
                .filter(|(s, _, _)| *s >= j)
                .map(|(_, p, f)| cross2(&(p - pj), f))
                .sum();
            r.push(
                k.get(j).copied().unwrap_or(1.0) * theta.get(j).copied().unwrap_or(0.0) - moment,
            );
        }
        let rel = pos.last().copied().unwrap_or_default();
        let (s, c) = clamp_angle.sin_cos();
        (r, -s * rel.x + c * rel.y)
    };
    let mut theta = vec![0.0; n];
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let scale = k.iter().cloned().fold(0.0, f64::max);
    for _ in 0..200 {
        let (r, _) = residual(&theta);
        let rn = norm(&r);
        if rn < 1e-10 * scale {
            break;
        }
        let h = 1e-7;
        let mut jac = nalgebra::DMatrix::<f64>::zeros(n, n);
        for c in 0..n {
            let mut tp = theta.clone();
            if let Some(v) = tp.get_mut(c) {
                *v += h;
            }
            let (rp, _) = residual(&tp);
            for (row, (a, b)) in rp.iter().zip(r.iter()).enumerate() {
                jac[(row, c)] = (a - b) / h;
            }
        }
        let rhs = nalgebra::DVector::from_vec(r.iter().map(|v| -v).collect());
        let Some(step) = jac.lu().solve(&rhs) else {
            return Err(SimError::NotConverged {
                what: "static equilibrium (singular Jacobian)",
                residual: f64::NAN,
            });
        };
        // Backtracking line search on the residual norm.
        let mut t = 1.0;
        loop {
            let trial: Vec<f64> = theta
                .iter()
                .zip(step.iter())
                .map(|(a, d)| a + t * d)
                .collect();
            let (rt, _) = residual(&trial);
            if norm(&rt) < rn || t < 1e-4 {
                theta = trial;
                break;
            }
            t *= 0.5;
        }
    }
    let (r, tip) = residual(&theta);
    let converged = norm(&r) < 1e-6 * scale.max(1.0);
    if !converged || !tip.is_finite() {
        return Err(SimError::NotConverged {
            what: "static equilibrium",
            residual: norm(&r),
        });
    }
    Ok((theta, tip))
}
