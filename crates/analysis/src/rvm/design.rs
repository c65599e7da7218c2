//! Module design optimisation (RVM paper, Sec. II-B, eq. 1–4): positions r_i and thrust
//! directions u_i of the two rotors in the module frame 𝓑,
//!
//! max (u₁ × u₂)ᵀ e_y  s.t.  u_iᵀu_i = 1, |r_i| ≤ r_max,                       (1)–(2)
//! (r_i × u_i + γ u_i)·e_x = 0,  (Σ r_i) × e_z = 0,                              (3)
//! |(r₁ − r₂)·(u₁ × u₂)| / |u₁ × u₂| ≥ d_aero.                                  (4)
//!
//! Solved by an augmented Lagrangian (Powell–Hestenes–Rockafellar) with a BFGS inner solver on
//! u_i = v_i/|v_i| (the unit-norm constraint is exact), from many deterministic random starts,
//! because the problem is non-convex. Eq. (4) is used in the smooth form
//! |c|² − ((r₁ − r₂)·c)²/d_aero² ≤ 0 with c = u₁ × u₂. The result is checked against a dense
//! sampling of the feasible set: for sampled directions, the equalities (3) fix r₁z, r₂z and
//! r₂x, r₂y from sampled (r₁x, r₁y), and a sample counts when it meets (2) and (4).

use super::RvmError;

/// Design problem data and solver settings.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignOptions {
    /// r_max \[m\], paper: 0.15.
    pub r_max: f64,
    /// γ \[m\]: rotor drag-moment to thrust ratio (assumed 0.016 m; the paper gives no value).
    pub gamma: f64,
    /// d_aero \[m\]: minimum distance between the airflow axes (assumed 0.13 m, about the
    /// diameter of a 5-inch propeller; the paper gives no value).
    pub d_aero: f64,
    /// Number of random starts.
    pub starts: usize,
    /// Samples per direction angle in the dense check (polar angle; azimuth gets twice as many).
    pub check_samples: usize,
    /// Samples per coordinate of (r₁x, r₁y) in the dense check.
    pub check_position_samples: usize,
    /// Seed of the start generator.
    pub seed: u64,
}

impl Default for DesignOptions {
    fn default() -> Self {
        Self {
            r_max: 0.15,
            gamma: 0.016,
            d_aero: 0.13,
            starts: 24,
            check_samples: 10,
            check_position_samples: 21,
            seed: 0x5eed_cafe,
        }
    }
}

/// Constraint residuals of a design (0 when met).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct DesignResiduals {
    /// | |u_i| − 1 |.
    pub unit_direction: [f64; 2],
    /// |(r_i × u_i + γ u_i)·e_x| \[m\].
    pub torsion_balance: [f64; 2],
    /// |((r₁ + r₂) × e_z)_x|, |((r₁ + r₂) × e_z)_y| \[m\].
    pub weight_balance: [f64; 2],
    /// max(0, |r_i| − r_max) \[m\].
    pub radius_excess: [f64; 2],
    /// max(0, d_aero − distance) \[m\].
    pub airflow_shortfall: f64,
}

impl DesignResiduals {
    /// The largest residual.
    pub fn max(&self) -> f64 {
        self.unit_direction
            .iter()
            .chain(self.torsion_balance.iter())
            .chain(self.weight_balance.iter())
            .chain(self.radius_excess.iter())
            .chain(std::iter::once(&self.airflow_shortfall))
            .fold(0.0_f64, |m, v| m.max(*v))
    }
}

/// The optimised design.
#[derive(Debug, Clone, PartialEq)]
pub struct Design {
    /// Rotor positions r_i \[m\] in 𝓑.
    pub r: [[f64; 3]; 2],
    /// Thrust directions u_i (unit) in 𝓑.
    pub u: [[f64; 3]; 2],
    /// Objective (u₁ × u₂)ᵀ e_y, eq. (1).
    pub objective: f64,
    /// Distance between the airflow axes \[m\], the left side of eq. (4).
    pub airflow_distance: f64,
    /// Constraint residuals.
    pub residuals: DesignResiduals,
    /// Best objective found by the dense sampling of the feasible set.
    pub sampled_best: f64,
    /// Number of feasible samples found.
    pub sampled_feasible: usize,
    /// Starts that ended feasible (max residual ≤ 1e-9).
    pub starts_converged: usize,
}

type V3 = [f64; 3];

fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn norm(a: V3) -> f64 {
    dot(a, a).sqrt()
}

fn unit(a: V3) -> V3 {
    let n = norm(a);
    [a[0] / n, a[1] / n, a[2] / n]
}

/// The decision vector x = [v₁, v₂, r₁, r₂] split into unit directions and positions.
fn split(x: &[f64; 12]) -> (V3, V3, V3, V3) {
    let v1 = [x[0], x[1], x[2]];
    let v2 = [x[3], x[4], x[5]];
    (unit(v1), unit(v2), [x[6], x[7], x[8]], [x[9], x[10], x[11]])
}

/// Objective (to minimise), equalities (= 0) and inequalities (≤ 0).
fn problem(o: &DesignOptions, x: &[f64; 12]) -> (f64, [f64; 4], [f64; 3]) {
    let (u1, u2, r1, r2) = split(x);
    let c = cross(u1, u2);
    let f = -c[1];
    let h = [
        cross(r1, u1)[0] + o.gamma * u1[0],
        cross(r2, u2)[0] + o.gamma * u2[0],
        r1[0] + r2[0],
        r1[1] + r2[1],
    ];
    let d = [r1[0] - r2[0], r1[1] - r2[1], r1[2] - r2[2]];
    let proj = dot(d, c);
    let g = [
        (dot(r1, r1) - o.r_max * o.r_max) / (o.r_max * o.r_max),
        (dot(r2, r2) - o.r_max * o.r_max) / (o.r_max * o.r_max),
        dot(c, c) - proj * proj / (o.d_aero * o.d_aero),
    ];
    (f, h, g)
}

/// Residuals of the design as defined by eq. (1)–(4) (not the smooth forms).
pub fn residuals(o: &DesignOptions, u: [V3; 2], r: [V3; 2]) -> (DesignResiduals, f64) {
    let c = cross(u[0], u[1]);
    let d = [r[0][0] - r[1][0], r[0][1] - r[1][1], r[0][2] - r[1][2]];
    let cn = norm(c);
    let distance = if cn > 0.0 { dot(d, c).abs() / cn } else { 0.0 };
    let res = DesignResiduals {
        unit_direction: [(norm(u[0]) - 1.0).abs(), (norm(u[1]) - 1.0).abs()],
        torsion_balance: [
            (cross(r[0], u[0])[0] + o.gamma * u[0][0]).abs(),
            (cross(r[1], u[1])[0] + o.gamma * u[1][0]).abs(),
        ],
        // (r₁ + r₂) × e_z = (s_y, −s_x, 0).
        weight_balance: [(r[0][1] + r[1][1]).abs(), (r[0][0] + r[1][0]).abs()],
        radius_excess: [
            (norm(r[0]) - o.r_max).max(0.0),
            (norm(r[1]) - o.r_max).max(0.0),
        ],
        airflow_shortfall: (o.d_aero - distance).max(0.0),
    };
    (res, distance)
}

struct Multipliers {
    lambda: [f64; 4],
    mu: [f64; 3],
    rho: f64,
}

fn augmented(o: &DesignOptions, m: &Multipliers, x: &[f64; 12]) -> f64 {
    let (f, h, g) = problem(o, x);
    let mut l = f;
    for (hk, lk) in h.iter().zip(m.lambda.iter()) {
        l += lk * hk + 0.5 * m.rho * hk * hk;
    }
    for (gk, mk) in g.iter().zip(m.mu.iter()) {
        let t = (mk + m.rho * gk).max(0.0);
        l += (t * t - mk * mk) / (2.0 * m.rho);
    }
    // Keep |v_i| near 1 (u_i does not depend on it; this only fixes the scale).
    for v in [&x[0..3], &x[3..6]] {
        let n2: f64 = v.iter().map(|a| a * a).sum();
        l += 0.5 * (n2 - 1.0) * (n2 - 1.0);
    }
    l
}

fn gradient(fun: &dyn Fn(&[f64; 12]) -> f64, x: &[f64; 12]) -> [f64; 12] {
    let mut g = [0.0; 12];
    for i in 0..12 {
        let h = 1e-7 * (1.0 + x[i].abs());
        let mut a = *x;
        let mut b = *x;
        a[i] += h;
        b[i] -= h;
        g[i] = (fun(&a) - fun(&b)) / (2.0 * h);
    }
    g
}

/// BFGS with Armijo backtracking on `fun` from `x`.
fn bfgs(fun: &dyn Fn(&[f64; 12]) -> f64, mut x: [f64; 12], iterations: usize) -> [f64; 12] {
    let mut h = [[0.0; 12]; 12];
    for (i, row) in h.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    let mut fx = fun(&x);
    let mut g = gradient(fun, &x);
    for _ in 0..iterations {
        let gn = g.iter().map(|v| v * v).sum::<f64>().sqrt();
        if gn.is_nan() || gn <= 1e-11 {
            break;
        }
        let mut p = [0.0; 12];
        for i in 0..12 {
            p[i] = -(0..12).map(|j| h[i][j] * g[j]).sum::<f64>();
        }
        let mut slope: f64 = p.iter().zip(g.iter()).map(|(a, b)| a * b).sum();
        if slope >= 0.0 {
            // Not a descent direction: reset to steepest descent.
            for (i, row) in h.iter_mut().enumerate() {
                *row = [0.0; 12];
                row[i] = 1.0;
            }
            p = g.map(|v| -v);
            slope = -gn * gn;
        }
        let mut t = 1.0;
        let mut accepted = None;
        for _ in 0..60 {
            let mut xn = x;
            for i in 0..12 {
                xn[i] += t * p[i];
            }
            let fnew = fun(&xn);
            if fnew.is_finite() && fnew <= fx + 1e-4 * t * slope {
                accepted = Some((xn, fnew));
                break;
            }
            t *= 0.5;
        }
        let Some((xn, fnew)) = accepted else {
            break;
        };
        let gnew = gradient(fun, &xn);
        let s: Vec<f64> = (0..12).map(|i| xn[i] - x[i]).collect();
        let y: Vec<f64> = (0..12).map(|i| gnew[i] - g[i]).collect();
        let sy: f64 = s.iter().zip(y.iter()).map(|(a, b)| a * b).sum();
        if sy > 1e-16 {
            let hy: Vec<f64> = (0..12)
                .map(|i| (0..12).map(|j| h[i][j] * y[j]).sum())
                .collect();
            let yhy: f64 = y.iter().zip(hy.iter()).map(|(a, b)| a * b).sum();
            for i in 0..12 {
                for j in 0..12 {
                    h[i][j] +=
                        (sy + yhy) * s[i] * s[j] / (sy * sy) - (hy[i] * s[j] + s[i] * hy[j]) / sy;
                }
            }
        }
        let converged = (fx - fnew).abs() <= 1e-15 * (1.0 + fx.abs());
        x = xn;
        fx = fnew;
        g = gnew;
        if converged {
            break;
        }
    }
    x
}

/// Deterministic xorshift generator for the starts.
struct Starts(u64);

impl Starts {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn symmetric(&mut self) -> f64 {
        2.0 * self.next() - 1.0
    }
}

/// Augmented-Lagrangian solve from one start; returns the final decision vector.
fn solve_from(o: &DesignOptions, x0: [f64; 12]) -> [f64; 12] {
    let mut m = Multipliers {
        lambda: [0.0; 4],
        mu: [0.0; 3],
        rho: 10.0,
    };
    let mut x = x0;
    let mut last_violation = f64::INFINITY;
    for _ in 0..40 {
        let fun = |y: &[f64; 12]| augmented(o, &m, y);
        x = bfgs(&fun, x, 300);
        let (_, h, g) = problem(o, &x);
        let violation = h
            .iter()
            .map(|v| v.abs())
            .chain(
                g.iter()
                    .zip(m.mu.iter())
                    .map(|(gk, mk)| gk.max(-mk / m.rho).abs()),
            )
            .fold(0.0_f64, f64::max);
        for (lk, hk) in m.lambda.iter_mut().zip(h.iter()) {
            *lk += m.rho * hk;
        }
        for (mk, gk) in m.mu.iter_mut().zip(g.iter()) {
            *mk = (*mk + m.rho * gk).max(0.0);
        }
        if violation < 1e-12 {
            break;
        }
        if violation > 0.25 * last_violation {
            m.rho = (m.rho * 4.0).min(1e9);
        }
        last_violation = violation;
    }
    x
}

/// Gauss–Newton feasibility restoration: minimum-norm steps onto the equalities and the active
/// inequalities (g > −1e-6), x ← x − J⁺ c(x). Moves the objective only at the level of the
/// residual it removes.
fn restore_feasibility(o: &DesignOptions, mut x: [f64; 12]) -> [f64; 12] {
    let constraints = |y: &[f64; 12], active: &[bool; 3]| -> Vec<f64> {
        let (_, h, g) = problem(o, y);
        let mut c: Vec<f64> = h.to_vec();
        for (gk, a) in g.iter().zip(active.iter()) {
            if *a {
                c.push(*gk);
            }
        }
        c
    };
    let (_, _, g0) = problem(o, &x);
    let active = [g0[0] > -1e-6, g0[1] > -1e-6, g0[2] > -1e-6];
    for _ in 0..8 {
        let c = constraints(&x, &active);
        let cmax = c.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        if cmax < 1e-15 {
            break;
        }
        let rows = c.len();
        let mut jac = nalgebra::DMatrix::<f64>::zeros(rows, 12);
        for i in 0..12 {
            let h = 1e-7 * (1.0 + x[i].abs());
            let mut a = x;
            let mut b = x;
            a[i] += h;
            b[i] -= h;
            let (ca, cb) = (constraints(&a, &active), constraints(&b, &active));
            for r in 0..rows {
                jac[(r, i)] = (ca[r] - cb[r]) / (2.0 * h);
            }
        }
        let rhs = nalgebra::DVector::from_vec(c);
        let Ok(step) = jac.svd(true, true).solve(&rhs, 1e-12) else {
            break;
        };
        let mut next = x;
        for i in 0..12 {
            next[i] -= step[i];
        }
        let cn = constraints(&next, &active);
        if cn.iter().fold(0.0_f64, |m, v| m.max(v.abs())) < cmax {
            x = next;
        } else {
            break;
        }
    }
    x
}

/// Dense sampling of the feasible set: returns (best objective, feasible samples).
pub fn sample_feasible_set(o: &DesignOptions) -> (f64, usize) {
    let na = o.check_samples.max(2);
    let nb = 2 * na;
    let np = o.check_position_samples.max(2);
    let mut dirs = Vec::with_capacity(na * nb);
    for ia in 0..na {
        // Polar angles offset from the poles and from multiples of π/2 by half a cell.
        let a = std::f64::consts::PI * (ia as f64 + 0.5) / na as f64;
        for ib in 0..nb {
            let b = 2.0 * std::f64::consts::PI * (ib as f64 + 0.5) / nb as f64;
            dirs.push([a.sin() * b.cos(), a.sin() * b.sin(), a.cos()]);
        }
    }
    let mut best = f64::NEG_INFINITY;
    let mut feasible = 0usize;
    let rmax2 = o.r_max * o.r_max;
    for u1 in &dirs {
        for u2 in &dirs {
            let c = cross(*u1, *u2);
            let cn = norm(c);
            if cn < 1e-12 || u1[1].abs() < 1e-12 || u2[1].abs() < 1e-12 {
                continue;
            }
            let mut any = false;
            for ix in 0..np {
                let r1x = o.r_max * (2.0 * ix as f64 / (np - 1) as f64 - 1.0);
                for iy in 0..np {
                    let r1y = o.r_max * (2.0 * iy as f64 / (np - 1) as f64 - 1.0);
                    // (3): r₁y u₁z − r₁z u₁y = −γ u₁x ;  r₂ = (−r₁x, −r₁y, r₂z):
                    // −r₁y u₂z − r₂z u₂y = −γ u₂x.
                    let r1z = (r1y * u1[2] + o.gamma * u1[0]) / u1[1];
                    let r2z = (o.gamma * u2[0] - r1y * u2[2]) / u2[1];
                    let r1 = [r1x, r1y, r1z];
                    let r2 = [-r1x, -r1y, r2z];
                    if dot(r1, r1) > rmax2 || dot(r2, r2) > rmax2 {
                        continue;
                    }
                    let d = [2.0 * r1x, 2.0 * r1y, r1z - r2z];
                    if dot(d, c).abs() / cn >= o.d_aero {
                        feasible += 1;
                        any = true;
                    }
                }
            }
            if any && c[1] > best {
                best = c[1];
            }
        }
    }
    (best, feasible)
}

/// Largest r_max [`optimise_design`] accepts \[m\].
pub const MAX_R_MAX: f64 = 10.0;
/// Largest |γ| [`optimise_design`] accepts \[m\] (real rotors: about 0.01–0.05 m).
pub const MAX_GAMMA: f64 = 1.0;
/// Most random starts [`optimise_design`] accepts.
pub const MAX_STARTS: usize = 1000;
/// Most samples per angle or coordinate of the dense check [`optimise_design`] accepts.
pub const MAX_CHECK_SAMPLES: usize = 30;

/// Solves eq. (1)–(4) by multi-start augmented Lagrangian and checks it by dense sampling.
pub fn optimise_design(o: &DesignOptions) -> Result<Design, RvmError> {
    for (name, v) in [("r_max", o.r_max), ("d_aero", o.d_aero)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(RvmError::input(format!(
                "--{}: must be a finite number > 0, got {v}",
                name.replace('_', "-")
            )));
        }
    }
    if o.r_max > MAX_R_MAX {
        return Err(RvmError::input(format!(
            "--r-max: at most {MAX_R_MAX} m (a module, not a vehicle), got {:e}",
            o.r_max
        )));
    }
    if !(o.gamma.is_finite() && o.gamma.abs() <= MAX_GAMMA) {
        return Err(RvmError::input(format!(
            "--gamma: must be a number in [-{MAX_GAMMA}, {MAX_GAMMA}] m, got {:e}",
            o.gamma
        )));
    }
    if !(1..=MAX_STARTS).contains(&o.starts) {
        return Err(RvmError::input(format!(
            "--starts: must be 1..={MAX_STARTS}, got {}",
            o.starts
        )));
    }
    if o.check_samples > MAX_CHECK_SAMPLES || o.check_position_samples > MAX_CHECK_SAMPLES {
        return Err(RvmError::input(format!(
            "--check-samples: at most {MAX_CHECK_SAMPLES}, got {}",
            o.check_samples.max(o.check_position_samples)
        )));
    }
    if o.d_aero > 2.0 * o.r_max {
        return Err(RvmError::input(format!(
            "--d-aero: {} m can never be met with r_max = {} m (axes are at most 2 r_max apart)",
            o.d_aero, o.r_max
        )));
    }
    let mut rng = Starts(o.seed | 1);
    let mut best: Option<([f64; 12], f64)> = None;
    let mut converged = 0;
    for _ in 0..o.starts {
        let mut x0 = [0.0; 12];
        for v in x0.iter_mut().take(6) {
            *v = rng.symmetric();
        }
        for v in x0.iter_mut().skip(6) {
            *v = 0.6 * o.r_max * rng.symmetric();
        }
        let x = restore_feasibility(o, solve_from(o, x0));
        let (u1, u2, r1, r2) = split(&x);
        let (res, _) = residuals(o, [u1, u2], [r1, r2]);
        if res.max() <= 1e-9 {
            converged += 1;
            let objective = cross(u1, u2)[1];
            if best.is_none_or(|(_, b)| objective > b) {
                best = Some((x, objective));
            }
        }
    }
    let (x, objective) = best.ok_or_else(|| {
        RvmError::failure("module design: no start reached a feasible point (is the set empty?)")
    })?;
    let (u1, u2, r1, r2) = split(&x);
    let (res, distance) = residuals(o, [u1, u2], [r1, r2]);
    let (sampled_best, sampled_feasible) = sample_feasible_set(o);
    Ok(Design {
        r: [r1, r2],
        u: [u1, u2],
        objective,
        airflow_distance: distance,
        residuals: res,
        sampled_best,
        sampled_feasible,
        starts_converged: converged,
    })
}

#[cfg(test)]
mod tests {
    //! The optimiser's design meets eq. (2)–(4), is at least as good as every feasible sample
    //! of a dense grid, and a planar closed-form family (u_i in the xz-plane) is beaten or met.
    use super::*;

    #[test]
    fn design_is_feasible_and_beats_dense_sampling() {
        let o = DesignOptions {
            starts: 12,
            check_samples: 8,
            check_position_samples: 15,
            ..DesignOptions::default()
        };
        let d = optimise_design(&o).unwrap();
        assert!(d.residuals.max() <= 1e-9, "{:?}", d.residuals);
        assert!(d.sampled_feasible > 0);
        assert!(
            d.objective >= d.sampled_best - 1e-9,
            "{} < sampled {}",
            d.objective,
            d.sampled_best
        );
        // Planar family: u = (cos a, 0, ±sin a), r_y = ∓γ cot a gives distance 2γ cot a, so
        // eq. (4) allows tan a ≤ 2γ/d and the objective sin 2a.
        let a = (2.0 * o.gamma / o.d_aero).atan();
        let planar = (2.0 * a).sin();
        assert!(
            d.objective >= planar - 1e-9,
            "{} < planar {planar}",
            d.objective
        );
        assert!(d.objective <= 1.0 + 1e-12);
        assert!(d.airflow_distance >= o.d_aero - 1e-9);
    }

    #[test]
    fn impossible_airflow_distance_is_refused() {
        let o = DesignOptions {
            d_aero: 0.5,
            ..DesignOptions::default()
        };
        assert!(optimise_design(&o).unwrap_err().bad_input());
    }
}
