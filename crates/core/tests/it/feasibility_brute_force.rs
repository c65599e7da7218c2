//! The inscribed radius of a zonotope computed from its facet normals (DRAGON paper eq. 6–7,
//! 9–10, 77–81, `multilink::feasibility`) equals the minimum of its support function
//! `h(n) = Σ_k |n · g_k|` over all unit directions, found here by brute force: dense sampling
//! (a Fibonacci sphere of 20 000 directions in 3-D, 100 000 angles in 2-D) followed by a local
//! refinement (Nelder–Mead on the sphere in 3-D, zooming resampling in 2-D). Checked for random
//! generator sets and for the quad DRAGON in the normal form and in random poses; plus
//! f_min = N_r for free gimbals (Sec. 2.2.1) and the singular Fig. 6(c)/Fig. 7 pose (Sec. 3.6.2).
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]

use aerolink_core::multilink::feasibility::{
    f_min, f_min_fixed_phi, f_min_fixed_phi_with_up, tau_min, tau_min_fixed_phi,
    tau_min_fixed_phi_at_least, zonotope_inradius_2d, zonotope_inradius_3d,
};
use aerolink_core::multilink::quad::{fig6c_attitude, DRAGON_QUAD, NORMAL_FORM};
use aerolink_core::multilink::{JointAngles, Kinematics, RobotModel, RobotParams};
use nalgebra::{Vector2, Vector3};

use crate::common;
use common::Rng;

fn h2(g: &[Vector2<f64>], angle: f64) -> f64 {
    let (s, c) = angle.sin_cos();
    g.iter().map(|v| (c * v.x + s * v.y).abs()).sum()
}

fn h3(g: &[Vector3<f64>], n: &Vector3<f64>) -> f64 {
    let n = n.normalize();
    g.iter()
        .map(|v| (n.x * v.x + n.y * v.y + n.z * v.z).abs())
        .sum()
}

/// min over the unit circle of h, by sampling and zooming around the best samples.
fn brute_force_2d(g: &[Vector2<f64>]) -> f64 {
    let samples = 100_000;
    let step = core::f64::consts::PI / samples as f64;
    let mut values: Vec<(f64, f64)> = (0..samples)
        .map(|k| {
            let a = k as f64 * step;
            (h2(g, a), a)
        })
        .collect();
    values.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut best = f64::INFINITY;
    for &(_, a0) in values.iter().take(8) {
        let (mut centre, mut width) = (a0, step);
        for _ in 0..6 {
            let mut local = (h2(g, centre), centre);
            for k in 0..=400 {
                let a = centre - width + 2.0 * width * k as f64 / 400.0;
                let v = h2(g, a);
                if v < local.0 {
                    local = (v, a);
                }
            }
            centre = local.1;
            best = best.min(local.0);
            width /= 100.0;
        }
    }
    best
}

/// Fibonacci sphere of `count` directions.
fn fibonacci_sphere(count: usize) -> Vec<Vector3<f64>> {
    let golden = core::f64::consts::PI * (3.0 - 5.0_f64.sqrt());
    (0..count)
        .map(|k| {
            let z = 1.0 - 2.0 * (k as f64 + 0.5) / count as f64;
            let r = (1.0 - z * z).sqrt();
            let a = golden * k as f64;
            Vector3::new(r * a.cos(), r * a.sin(), z)
        })
        .collect()
}

/// Nelder–Mead in the tangent plane of `n0`: minimises h(normalise(n0 + u t1 + v t2)).
fn nelder_mead_on_sphere(g: &[Vector3<f64>], n0: &Vector3<f64>, size: f64) -> (f64, Vector3<f64>) {
    let n0 = n0.normalize();
    let seed = if n0.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let t1 = n0.cross(&seed).normalize();
    let t2 = n0.cross(&t1);
    let point = |x: &[f64; 2]| (n0 + t1 * x[0] + t2 * x[1]).normalize();
    let f = |x: &[f64; 2]| h3(g, &point(x));
    let mut simplex = [[0.0, 0.0], [size, 0.0], [0.0, size]];
    let mut values = simplex.map(|x| f(&x));
    for _ in 0..2000 {
        let mut order = [0usize, 1, 2];
        order.sort_by(|&a, &b| values[a].total_cmp(&values[b]));
        simplex = order.map(|k| simplex[k]);
        values = order.map(|k| values[k]);
        let spread = (simplex[1][0] - simplex[0][0])
            .abs()
            .max((simplex[1][1] - simplex[0][1]).abs())
            .max((simplex[2][0] - simplex[0][0]).abs())
            .max((simplex[2][1] - simplex[0][1]).abs());
        if spread < 1e-13 {
            break;
        }
        let c = [
            0.5 * (simplex[0][0] + simplex[1][0]),
            0.5 * (simplex[0][1] + simplex[1][1]),
        ];
        let along = |t: f64| {
            [
                c[0] + t * (simplex[2][0] - c[0]),
                c[1] + t * (simplex[2][1] - c[1]),
            ]
        };
        let xr = along(-1.0);
        let fr = f(&xr);
        if fr < values[0] {
            let xe = along(-2.0);
            let fe = f(&xe);
            if fe < fr {
                simplex[2] = xe;
                values[2] = fe;
            } else {
                simplex[2] = xr;
                values[2] = fr;
            }
        } else if fr < values[1] {
            simplex[2] = xr;
            values[2] = fr;
        } else {
            let xc = if fr < values[2] {
                along(-0.5)
            } else {
                along(0.5)
            };
            let fc = f(&xc);
            if fc < values[2].min(fr) {
                simplex[2] = xc;
                values[2] = fc;
            } else {
                for k in 1..3 {
                    simplex[k] = [
                        0.5 * (simplex[0][0] + simplex[k][0]),
                        0.5 * (simplex[0][1] + simplex[k][1]),
                    ];
                    values[k] = f(&simplex[k]);
                }
            }
        }
    }
    let best = (0..3)
        .min_by(|&a, &b| values[a].total_cmp(&values[b]))
        .unwrap();
    (values[best], point(&simplex[best]))
}

/// min over the unit sphere of h: Fibonacci sampling, then Nelder–Mead (with restarts) from the
/// best samples.
fn brute_force_3d(g: &[Vector3<f64>]) -> f64 {
    let directions = fibonacci_sphere(20_000);
    let mut values: Vec<(f64, usize)> = directions
        .iter()
        .enumerate()
        .map(|(k, n)| (h3(g, n), k))
        .collect();
    values.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut best = f64::INFINITY;
    for &(_, k) in values.iter().take(12) {
        let mut n = directions[k];
        for size in [0.03, 0.003, 3e-4, 3e-5] {
            let (v, m) = nelder_mead_on_sphere(g, &n, size);
            n = m;
            best = best.min(v);
        }
    }
    best
}

/// The facet-normal value must be the true minimum: never above the brute force (which can only
/// overestimate), and within 1e-3 relative of it.
fn assert_matches(label: &str, exact: f64, brute: f64) {
    let scale = exact.abs().max(brute.abs()).max(1e-300);
    assert!(
        exact <= brute * (1.0 + 1e-9) + 1e-12,
        "{label}: facet value {exact} above brute-force minimum {brute}"
    );
    assert!(
        (brute - exact) / scale <= 1e-3 || (brute - exact).abs() < 1e-9,
        "{label}: facet value {exact} vs brute force {brute}"
    );
}

fn random_unit_2d(rng: &mut Rng) -> Vector2<f64> {
    let a = rng.uniform(0.0, core::f64::consts::TAU);
    Vector2::new(a.cos(), a.sin())
}

fn random_3d(rng: &mut Rng) -> Vector3<f64> {
    Vector3::new(
        rng.uniform(-1.0, 1.0),
        rng.uniform(-1.0, 1.0),
        rng.uniform(-1.0, 1.0),
    )
}

#[test]
fn inradius_2d_equals_brute_force_minimum_of_the_support_function() {
    let mut rng = Rng(0x2d2d);
    for case in 0..60 {
        let m = 2 + rng.index(9);
        let mut g: Vec<Vector2<f64>> = (0..m)
            .map(|_| random_unit_2d(&mut rng) * rng.uniform(0.05, 3.0))
            .collect();
        if case % 5 == 0 {
            // A parallel copy and a zero generator.
            let copy = g[0] * -0.7;
            g.push(copy);
            g.push(Vector2::zeros());
        }
        if case % 7 == 0 {
            // Unit generators, as in eq. 6.
            for v in g.iter_mut().filter(|v| v.norm() > 0.0) {
                *v = v.normalize();
            }
        }
        let exact = zonotope_inradius_2d(&g);
        assert_matches(&format!("2-D case {case}"), exact, brute_force_2d(&g));
    }
}

#[test]
fn inradius_3d_equals_brute_force_minimum_of_the_support_function() {
    let mut rng = Rng(0x3d3d);
    for case in 0..30 {
        let m = 3 + rng.index(10);
        let mut g: Vec<Vector3<f64>> = (0..m)
            .map(|_| random_3d(&mut rng) * rng.uniform(0.1, 2.0))
            .collect();
        if case % 4 == 0 {
            let copy = g[1] * 2.5;
            g.push(copy);
            g.push(Vector3::zeros());
        }
        let exact = zonotope_inradius_3d(&g);
        assert!(exact > 0.0);
        assert_matches(&format!("3-D case {case}"), exact, brute_force_3d(&g));
    }
}

/// The generator sets of eq. 8, 78 and 77, built here from the kinematics.
fn torque_generators_free<const N: usize>(kin: &Kinematics<N>) -> Vec<Vector3<f64>> {
    kin.rotor_positions
        .iter()
        .flat_map(|p| {
            [
                p.cross(&Vector3::x()),
                p.cross(&Vector3::y()),
                p.cross(&Vector3::z()),
            ]
        })
        .collect()
}

fn torque_generators_fixed_phi<const N: usize>(kin: &Kinematics<N>) -> Vec<Vector3<f64>> {
    kin.rotor_positions
        .iter()
        .zip(kin.gimbal_rotations.iter())
        .flat_map(|(p, r)| [p.cross(&(r * Vector3::x())), p.cross(&(r * Vector3::z()))])
        .collect()
}

/// The horizontal (z = 0) unit direction of the plane spanned by the roll frame's x and z axes.
fn force_generators_fixed_phi<const N: usize>(kin: &Kinematics<N>) -> Vec<Vector2<f64>> {
    kin.gimbal_rotations
        .iter()
        .map(|r| {
            let (x, z) = (r * Vector3::x(), r * Vector3::z());
            let d = x * z.z - z * x.z;
            Vector2::new(d.x, d.y).normalize()
        })
        .collect()
}

fn random_pose<const N: usize>(rng: &mut Rng) -> (Vec<f64>, [f64; N], [f64; N]) {
    let q: Vec<f64> = (0..2 * (N - 1)).map(|_| rng.uniform(-1.5, 1.5)).collect();
    let phi = core::array::from_fn(|_| rng.uniform(-1.2, 1.2));
    let theta = core::array::from_fn(|_| rng.uniform(-1.2, 1.2));
    (q, phi, theta)
}

#[test]
fn quad_tau_min_and_fixed_phi_measures_equal_brute_force() {
    let model = RobotModel::new(DRAGON_QUAD).unwrap();
    let mut rng = Rng(0x0444);
    let mut poses = vec![(NORMAL_FORM.to_vec(), [0.0; 4], [0.0; 4])];
    for _ in 0..8 {
        poses.push(random_pose::<4>(&mut rng));
    }
    for (k, (q, phi, theta)) in poses.iter().enumerate() {
        let kin = model
            .kinematics(&JointAngles::from_slice(q).unwrap(), phi, theta)
            .unwrap();
        assert_matches(
            &format!("pose {k} tau_min"),
            tau_min(&kin),
            brute_force_3d(&torque_generators_free(&kin)),
        );
        assert_matches(
            &format!("pose {k} tau_min_fixed_phi"),
            tau_min_fixed_phi(&kin),
            brute_force_3d(&torque_generators_fixed_phi(&kin)),
        );
        assert_matches(
            &format!("pose {k} f_min_fixed_phi"),
            f_min_fixed_phi(&kin),
            brute_force_2d(&force_generators_fixed_phi(&kin)),
        );
    }
}

#[test]
fn tau_min_fixed_phi_lower_bound_is_sound_and_is_the_smallest_singular_value() {
    // `tau_min_fixed_phi_at_least(kin, b)` tests λ_min(Σ g gᵀ) ≥ b² for the generators of eq.
    // 78: true just below σ_min (nalgebra's eigenvalues of the matrix built here), false just
    // above, and whenever true the facet search's τ'_min is at least b. Random quad poses and
    // the normal form (where the avoidance's decision relies on it: σ_min ≈ 0.34 > τ̲ = 0.15).
    let model = RobotModel::new(DRAGON_QUAD).unwrap();
    let mut rng = Rng(0x51_6a);
    let mut poses = vec![(NORMAL_FORM.to_vec(), [0.0; 4], [0.0; 4])];
    for _ in 0..200 {
        poses.push(random_pose::<4>(&mut rng));
    }
    let mut shown = 0;
    for (k, (q, phi, theta)) in poses.iter().enumerate() {
        let kin = model
            .kinematics(&JointAngles::from_slice(q).unwrap(), phi, theta)
            .unwrap();
        let g = torque_generators_fixed_phi(&kin);
        let m = g
            .iter()
            .fold(nalgebra::Matrix3::zeros(), |m, v| m + v * v.transpose());
        let sigma_min = m.symmetric_eigenvalues().min().max(0.0).sqrt();
        let exact = tau_min_fixed_phi(&kin);
        assert!(
            exact >= sigma_min * (1.0 - 1e-12),
            "pose {k}: {exact} < {sigma_min}"
        );
        if sigma_min > 1e-6 {
            assert!(
                tau_min_fixed_phi_at_least(&kin, sigma_min * 0.999),
                "pose {k}"
            );
        }
        assert!(
            !tau_min_fixed_phi_at_least(&kin, sigma_min * 1.001 + 1e-12),
            "pose {k}"
        );
        for bound in [0.05, 0.1, 0.15, 0.18, 0.3] {
            if tau_min_fixed_phi_at_least(&kin, bound) {
                shown += 1;
                assert!(exact >= bound, "pose {k}: τ'_min {exact} < {bound}");
            }
        }
        if k == 0 {
            assert!(tau_min_fixed_phi_at_least(&kin, 0.15 * 1.2), "normal form");
        }
        for bad in [0.0, -0.1, f64::NAN, f64::INFINITY] {
            assert!(!tau_min_fixed_phi_at_least(&kin, bad));
        }
    }
    assert!(shown > 100, "{shown}");
}

fn check_f_min_is_rotor_count<const N: usize>(rng: &mut Rng) {
    let model = RobotModel::new(RobotParams::<N>::dragon_like()).unwrap();
    for _ in 0..5 {
        let (q, phi, theta) = random_pose::<N>(rng);
        let kin = model
            .kinematics(&JointAngles::from_slice(&q).unwrap(), &phi, &theta)
            .unwrap();
        let f = f_min(&kin);
        assert!((f - N as f64).abs() < 1e-12, "N = {N}: f_min = {f}");
        // Independently: the square of generators e_x, e_y (N copies each) by brute force.
        let g: Vec<Vector2<f64>> = (0..N).flat_map(|_| [Vector2::x(), Vector2::y()]).collect();
        assert_matches("square", f, brute_force_2d(&g));
    }
}

#[test]
fn f_min_with_free_gimbals_is_the_rotor_count_in_any_pose() {
    let mut rng = Rng(0xf00d);
    check_f_min_is_rotor_count::<2>(&mut rng);
    check_f_min_is_rotor_count::<4>(&mut rng);
    check_f_min_is_rotor_count::<6>(&mut rng);
}

/// Fig. 6(c)/Fig. 7: with the square turned into a vertical plane and φ chosen so that every
/// thrust is vertical, θ and λ can only produce torques about the plane's normal: τ'_min
/// collapses (paper: 0.02 N m). Tilting the roll of rotor N_r/2 away from vertical (eq. 86)
/// raises it (Fig. 8: 0.02 → 0.26 after the full re-allocation).
#[test]
fn fig6c_vertical_thrust_collapses_tau_min_fixed_phi_and_a_roll_offset_restores_it() {
    let model = RobotModel::new(DRAGON_QUAD).unwrap();
    let q = JointAngles::from_slice(&NORMAL_FORM).unwrap();
    let hover = model.kinematics(&q, &[0.0; 4], &[0.0; 4]).unwrap();
    let attitude = fig6c_attitude();
    let up = attitude.transpose() * Vector3::z();
    let mut phi = [0.0; 4];
    let mut theta = [0.0; 4];
    for i in 0..4 {
        let d = hover.link_rotations[i].transpose() * up;
        phi[i] = (-d.y).atan2(d.z);
        theta[i] = d.x.atan2(-d.y * phi[i].sin() + d.z * phi[i].cos());
    }
    let vertical = model.kinematics(&q, &phi, &theta).unwrap();
    for (i, u) in vertical.thrust_directions.iter().enumerate() {
        assert!(
            (u - up).norm() < 1e-12,
            "rotor {i} thrust {u} not vertical {up}"
        );
        // |ν_i| = π/2 in this pose (Sec. 3.6.2).
        assert!(
            (phi[i].abs() - core::f64::consts::FRAC_PI_2).abs() < 1e-9,
            "phi_{i} = {}",
            phi[i]
        );
    }
    let t_hover = tau_min_fixed_phi(&hover);
    let t_vertical = tau_min_fixed_phi(&vertical);
    let t_free = tau_min(&vertical);
    let f_vertical = f_min_fixed_phi_with_up(&vertical, &up).unwrap();

    let pivot = 4 / 2 - 1;
    let mut tilted_phi = phi;
    // φ = ν exactly here, so sgn(φ − ν) of eq. 86 is 0: either way is "away".
    tilted_phi[pivot] += 0.5;
    let tilted = model.kinematics(&q, &tilted_phi, &theta).unwrap();
    let t_tilted = tau_min_fixed_phi(&tilted);
    let f_tilted = f_min_fixed_phi_with_up(&tilted, &up).unwrap();
    println!(
        "fig6c: tau_min_fixed_phi hover(normal form, phi=theta=0) = {t_hover:.4} m, \
         vertical-thrust = {t_vertical:.3e} m, free-gimbal tau_min there = {t_free:.4} m, \
         after dphi = 0.5 rad on rotor {pivot} = {t_tilted:.4} m; \
         f_min_fixed_phi (plane ⟂ up) vertical = {f_vertical:.4}, tilted = {f_tilted:.4}"
    );
    // Independent values for the three radii.
    assert_matches(
        "vertical",
        t_vertical,
        brute_force_3d(&torque_generators_fixed_phi(&vertical)),
    );
    assert_matches(
        "tilted",
        t_tilted,
        brute_force_3d(&torque_generators_fixed_phi(&tilted)),
    );
    assert!(
        t_vertical * 5.0 < t_hover,
        "{t_vertical} vs hover {t_hover}"
    );
    assert!(t_vertical * 10.0 < t_free, "{t_vertical} vs free {t_free}");
    assert!(t_tilted > t_vertical * 1.05, "{t_tilted} vs {t_vertical}");
    // One rotor out of the plane adds in-plane torque about one axis only (⟂ its p_Fi); the
    // paper's 0.26 N m needs the other rotors to deviate too (eq. 87–89). Tilting every roll
    // by ±Δφ shows the size such a re-allocation can reach.
    let mut all_phi = phi;
    for (i, p) in all_phi.iter_mut().enumerate() {
        *p += if i % 2 == 0 { 0.5 } else { -0.5 };
    }
    let all = model.kinematics(&q, &all_phi, &theta).unwrap();
    let t_all = tau_min_fixed_phi(&all);
    println!("fig6c: all four rolls tilted by ±0.5 rad: tau_min_fixed_phi = {t_all:.4} m");
    assert_matches(
        "all tilted",
        t_all,
        brute_force_3d(&torque_generators_fixed_phi(&all)),
    );
    assert!(t_all > t_tilted);
}
