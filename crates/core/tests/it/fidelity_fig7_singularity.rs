//! Issue 15, item 5: f'_min and τ'_min (DRAGON (77)–(81)) of the allocator's φ in the Fig. 7
//! pose, before and after the singularity avoidance (DRAGON (86)–(89)), against a brute-force
//! minimum of the support function `h(n) = Σ |n · g_k|` over unit directions, with the
//! generators rebuilt here from φ (`{CoG}R_{L_i} R_x(φ_i)` columns, eq. 79–81); and the
//! relations the report states: τ'_min rises; f'_min (eq. 79 general) rises with our one-pivot
//! avoidance, while the paper-era code's f'_min (eq. 79 literally, thrust projection) with its
//! two opposite pivots falls as in the paper and τ'_min reaches ≈ 0.25 (paper 0.26); a uniform
//! mass scaling (7.355 → 7.6 kg) changes neither measure.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic,
    clippy::needless_range_loop
)]

use aerolink_core::control::allocation::{AllocationRequest, Allocator, AllocatorConfig, Command};
use aerolink_core::math::rot_x;
use aerolink_core::multilink::feasibility::{
    f_min_fixed_phi_thrust_projection, f_min_fixed_phi_with_up, tau_min_fixed_phi,
};
use aerolink_core::multilink::quad::{fig6c_attitude, DRAGON_QUAD, NORMAL_FORM};
use aerolink_core::multilink::{JointAngles, Kinematics, RobotModel, RobotParams};
use nalgebra::{Vector3, Vector6};

fn hover(model: &RobotModel<4>) -> Vector6<f64> {
    let f =
        fig6c_attitude().transpose() * Vector3::new(0.0, 0.0, model.total_mass() * model.gravity());
    Vector6::new(f.x, f.y, f.z, 0.0, 0.0, 0.0)
}

fn commanded(model: &RobotModel<4>, avoid: bool) -> (Kinematics<4>, f64) {
    let q = JointAngles::from_slice(&NORMAL_FORM).unwrap();
    let kin = model.kinematics(&q, &[0.0; 4], &[0.0; 4]).unwrap();
    let mut allocator = Allocator::new(AllocatorConfig {
        singularity_avoidance: avoid,
        roll_offset_rate: f64::INFINITY,
        ..AllocatorConfig::default()
    });
    let mut command = Command::default();
    let report = allocator
        .allocate(
            model,
            &kin,
            &AllocationRequest::wrench(hover(model)),
            &mut command,
        )
        .unwrap();
    (
        model.kinematics(&q, &command.phi, &command.theta).unwrap(),
        report.roll_offset,
    )
}

/// Roll-frame axes `{CoG}R_{L_i} R_x(φ_i)`, checked against the kinematics' gimbal rotations.
fn roll_frames(kin: &Kinematics<4>) -> [nalgebra::Matrix3<f64>; 4] {
    core::array::from_fn(|i| {
        let r = kin.link_rotations[i] * rot_x(kin.phi[i]);
        assert!((r - kin.gimbal_rotations[i]).norm() < 1e-9);
        r
    })
}

fn brute_tau(kin: &Kinematics<4>) -> f64 {
    let frames = roll_frames(kin);
    let mut g = Vec::new();
    for i in 0..4 {
        let p = kin.rotor_positions[i];
        g.push(p.cross(&frames[i].column(0).into_owned()));
        g.push(p.cross(&frames[i].column(2).into_owned()));
    }
    let h = |n: &Vector3<f64>| g.iter().map(|v| n.dot(v).abs()).sum::<f64>();
    // Fibonacci sphere, then a shrinking pattern search around the best 30 samples.
    let count = 40_000;
    let golden = core::f64::consts::PI * (3.0 - 5f64.sqrt());
    let mut samples: Vec<(f64, Vector3<f64>)> = (0..count)
        .map(|k| {
            let z = 1.0 - 2.0 * (k as f64 + 0.5) / count as f64;
            let r = (1.0 - z * z).sqrt();
            let a = golden * k as f64;
            let n = Vector3::new(r * a.cos(), r * a.sin(), z);
            (h(&n), n)
        })
        .collect();
    samples.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap());
    let mut best = f64::INFINITY;
    for &(v0, n0) in samples.iter().take(30) {
        let (mut v, mut n) = (v0, n0);
        let mut step = 0.02;
        while step > 1e-10 {
            let t1 = n
                .cross(&if n.x.abs() < 0.9 {
                    Vector3::x()
                } else {
                    Vector3::y()
                })
                .normalize();
            let t2 = n.cross(&t1);
            let mut improved = false;
            for k in 0..16 {
                let a = k as f64 * core::f64::consts::PI / 8.0;
                let m = (n + (t1 * a.cos() + t2 * a.sin()) * step).normalize();
                let hv = h(&m);
                if hv < v {
                    v = hv;
                    n = m;
                    improved = true;
                }
            }
            if !improved {
                step *= 0.5;
            }
        }
        best = best.min(v);
    }
    best
}

/// Generators of f'_min in the plane ⟂ up: `projection = false`, u_θi, the horizontal line of
/// the roll frame's x–z plane (normal = its y axis, eq. 79 general); `true`, the normalised
/// projection of the roll frame's z axis (eq. 79 literally, the paper-era code).
fn brute_f_generators(kin: &Kinematics<4>, up: &Vector3<f64>, projection: bool) -> f64 {
    let frames = roll_frames(kin);
    let up = up.normalize();
    let t1 = up.cross(&Vector3::x()).normalize();
    let t2 = up.cross(&t1);
    let g: Vec<(f64, f64)> = (0..4)
        .map(|i| {
            let w = if projection {
                let z = frames[i].column(2).into_owned();
                z - up * up.dot(&z)
            } else {
                frames[i].column(1).cross(&up)
            };
            let w = if w.norm() > 1e-12 {
                w.normalize()
            } else {
                Vector3::zeros()
            };
            (w.dot(&t1), w.dot(&t2))
        })
        .collect();
    let h = |a: f64| {
        let (s, c) = a.sin_cos();
        g.iter().map(|(x, y)| (c * x + s * y).abs()).sum::<f64>()
    };
    let count = 200_000;
    let (mut best, mut at) = (f64::INFINITY, 0.0);
    for k in 0..count {
        let a = core::f64::consts::PI * k as f64 / count as f64;
        let v = h(a);
        if v < best {
            best = v;
            at = a;
        }
    }
    let mut span = core::f64::consts::PI / count as f64;
    for _ in 0..30 {
        for k in -50..=50 {
            let a = at + span * k as f64 / 50.0;
            let v = h(a);
            if v < best {
                best = v;
                at = a;
            }
        }
        span *= 0.1;
    }
    best
}

#[test]
fn fig7_f_min_and_tau_min_before_and_after_equal_brute_force() {
    let model = RobotModel::new(DRAGON_QUAD).unwrap();
    let up = hover(&model).fixed_rows::<3>(0).into_owned();
    let (before, off0) = commanded(&model, false);
    let (after, off1) = commanded(&model, true);
    assert_eq!(off0, 0.0);
    assert!(off1.abs() > 0.0);
    let mut values = Vec::new();
    for (label, kin) in [("before", &before), ("after", &after)] {
        let t = tau_min_fixed_phi(kin);
        let f = f_min_fixed_phi_with_up(kin, &up).unwrap();
        let (tb, fb) = (brute_tau(kin), brute_f_generators(kin, &up, false));
        let fp = f_min_fixed_phi_thrust_projection(kin, &up).unwrap();
        let fpb = brute_f_generators(kin, &up, true);
        assert!(
            (fp - fpb).abs() < 1e-6,
            "{label}: projection f'_min {fp} vs {fpb}"
        );
        eprintln!("{label}: f'_min {f:.5} (brute {fb:.5}), τ'_min {t:.5} (brute {tb:.5})");
        assert!(
            (t - tb).abs() < 1e-6,
            "{label}: τ'_min {t} vs brute force {tb}"
        );
        assert!(
            (f - fb).abs() < 1e-6,
            "{label}: f'_min {f} vs brute force {fb}"
        );
        values.push((f, t));
    }
    // Paper: τ'_min 0.02 → 0.26 (up), f'_min 0.41 → 0.31 (down). Ours: τ'_min up, but f'_min
    // (eq. 77 with the general u_θ of eq. 79) up too — one pivot moved by 0.5 rad tilts its
    // roll plane, which widens the polygon (docs/src/fidelity.md, item 5).
    assert!(values[1].1 > 3.0 * values[0].1);
    assert!(values[1].0 > values[0].0);
}

#[test]
fn a_uniform_mass_scaling_changes_neither_measure() {
    // f'_min and τ'_min have unit generators: the mass enters only through φ_des, which a
    // uniform scaling of every mass and inertia (7.355 → 7.6 kg) leaves unchanged.
    let scaled = {
        let k = 7.6 / DRAGON_QUAD.total_mass();
        let mut p: RobotParams<4> = DRAGON_QUAD;
        for l in p.links.iter_mut() {
            l.body.mass *= k;
            l.gimbal.roll_module.mass *= k;
            l.gimbal.pitch_module.mass *= k;
            l.gimbal.rotor_mass *= k;
            l.joint.inter_joint.mass *= k;
            for row in l.body.inertia.iter_mut() {
                for v in row.iter_mut() {
                    *v *= k;
                }
            }
        }
        p
    };
    let ours = RobotModel::new(DRAGON_QUAD).unwrap();
    let heavy = RobotModel::new(scaled).unwrap();
    assert!((heavy.total_mass() - 7.6).abs() < 1e-9);
    for avoid in [false, true] {
        let (a, _) = commanded(&ours, avoid);
        let (b, _) = commanded(&heavy, avoid);
        assert!((tau_min_fixed_phi(&a) - tau_min_fixed_phi(&b)).abs() < 1e-6);
        for i in 0..4 {
            assert!(
                (a.phi[i] - b.phi[i]).abs() < 1e-6,
                "{:?} vs {:?}",
                a.phi,
                b.phi
            );
        }
    }
}

#[test]
fn two_opposite_pivots_as_the_paper_era_code_reach_the_papers_tau_min() {
    // The paper-era controller fixes the rolls of rotors 2 and 3 (`pivot_gimbals_for_fctmin`)
    // with offsets of opposite sign (Δφ = 0.5) and re-allocates the others; the allocator here
    // moves rotor 2 only (eq. 86). Re-implemented on the public stage-1 solver, checked by
    // brute force: τ'_min of the two-pivot φ exceeds the one-pivot result and reaches ≥ 0.22
    // (paper 0.26), for either direction.
    use aerolink_core::control::allocation::solver::{solve_min_norm, RotorFreedom};
    let model = RobotModel::new(DRAGON_QUAD).unwrap();
    let w = hover(&model);
    let q = JointAngles::from_slice(&NORMAL_FORM).unwrap();
    let kin0 = model.kinematics(&q, &[0.0; 4], &[0.0; 4]).unwrap();
    let settings = AllocatorConfig::default().solve;
    let mut stage1 = kin0;
    let mut forces = [Vector3::zeros(); 4];
    solve_min_norm(
        model.params(),
        &mut stage1,
        &w,
        &Vector3::zeros(),
        &kin0.cog_in_root,
        &[Vector3::zeros(); 4],
        &[RotorFreedom::Free; 4],
        &settings,
        &mut forces,
    )
    .unwrap();
    let (single, _) = commanded(&model, true);
    let t_single = brute_tau(&single);
    for d in [1.0, -1.0] {
        let mut kin = stage1;
        let mut phi = kin.phi;
        phi[1] -= d * 0.5;
        phi[2] += d * 0.5;
        let theta = kin.theta;
        kin.update_gimbals(model.params(), &phi, &theta).unwrap();
        let mut freedom = [RotorFreedom::Free; 4];
        freedom[1] = RotorFreedom::FixedRoll(phi[1]);
        freedom[2] = RotorFreedom::FixedRoll(phi[2]);
        let info = solve_min_norm(
            model.params(),
            &mut kin,
            &w,
            &Vector3::zeros(),
            &kin0.cog_in_root,
            &[Vector3::zeros(); 4],
            &freedom,
            &settings,
            &mut forces,
        )
        .unwrap();
        assert!(info.residual < 1e-6);
        assert!((kin.phi[1] - phi[1]).abs() < 1e-12 && (kin.phi[2] - phi[2]).abs() < 1e-12);
        let t = brute_tau(&kin);
        assert!((t - tau_min_fixed_phi(&kin)).abs() < 1e-6);
        eprintln!("two pivots, direction {d:+}: τ'_min {t:.4} (one pivot {t_single:.4})");
        assert!(
            t > t_single + 0.03 && t > 0.22,
            "τ'_min {t} vs one pivot {t_single}"
        );
        // f'_min as the paper-era code computes it falls, as in the paper (0.41 → 0.31).
        let up = w.fixed_rows::<3>(0).into_owned();
        let before = brute_f_generators(&stage1, &up, true);
        let after = brute_f_generators(&kin, &up, true);
        assert!((after - f_min_fixed_phi_thrust_projection(&kin, &up).unwrap()).abs() < 1e-6);
        eprintln!("  projection f'_min {before:.4} -> {after:.4}");
        assert!(after < before, "{before} -> {after}");
    }
}
