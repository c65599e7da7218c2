//! Compiled only under #[cfg(test)] (declared `#[cfg(test)] mod tests;` in the parent module).
//! Unit tests of the solver's internals: the reduced least-squares path against the eigenvalue
//! pseudo-inverse.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]

use super::*;
use nalgebra::{Matrix3, Matrix6x3};
use std::format;
use std::vec::Vec;

/// Deterministic pseudo-random numbers in [−1, 1).
fn numbers(seed: u64) -> impl FnMut() -> f64 {
    let mut state = seed;
    move || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

/// A workspace with blocks `M_i (I − a_i a_iᵀ)` (as the geometric and exact blocks of a
/// rotor with φ fixed are), factorised; `six_by_six` forces the 6×6 path (the eigenvalue
/// pseudo-inverse of the singular A Aᵀ).
fn workspace(freedom: &[Dof; 2], seed: u64, six_by_six: bool) -> Workspace<2> {
    let mut next = numbers(seed);
    let mut work = Workspace::new(freedom);
    for (b, dof) in work.blocks.iter_mut().zip(freedom.iter()) {
        *b = Matrix6x3::from_fn(|_, _| next());
        if let Dof::FixedRoll { sin, cos, .. } = *dof {
            let a = Vector3::new(0.0, cos, sin);
            *b *= Matrix3::identity() - a * a.transpose();
        }
    }
    if six_by_six {
        work.reduced_system = None;
    }
    work.factorise(freedom).unwrap();
    work
}

#[test]
fn fewer_than_six_coordinates_solve_the_reduced_system_like_the_eigen_pseudo_inverse() {
    // Two rotors with φ fixed (4 coordinates: stage 2 of N = 2) and one free, one fixed
    // (5: the singularity avoidance's re-solve of N = 2): A Aᵀ is singular by construction.
    let cases = [
        [
            Dof::of(RotorFreedom::FixedRoll(0.3)),
            Dof::of(RotorFreedom::FixedRoll(-0.7)),
        ],
        [Dof::Free, Dof::of(RotorFreedom::FixedRoll(1.1))],
    ];
    for (c, freedom) in cases.iter().enumerate() {
        for seed in 0..20 {
            let reduced = workspace(freedom, seed, false);
            let eigen = workspace(freedom, seed, true);
            assert!(reduced.reduced && !eigen.reduced, "case {c} seed {seed}");
            let mut next = numbers(1000 + seed);
            let forces = [
                Vector3::new(next(), next(), next()),
                Vector3::new(next(), next(), next()),
            ];
            let reference = [Vector3::new(next(), next(), next()) * 0.1, Vector3::zeros()];
            let residual = Vector6::from_fn(|_, _| next());
            let (mut by_reduced, mut by_eigen) = (forces, forces);
            let (full_reduced, _) =
                min_norm_step(&reduced, freedom, &mut by_reduced, &reference, &residual).unwrap();
            let (full_eigen, _) =
                min_norm_step(&eigen, freedom, &mut by_eigen, &reference, &residual).unwrap();
            assert!(!full_reduced && !full_eigen, "rank-deficient either way");
            for (x, y) in by_reduced.iter().zip(by_eigen.iter()) {
                assert!((x - y).norm() < 1e-10 * (1.0 + y.norm()), "{x} vs {y}");
            }
            let k1 = kkt_residual(&reduced, freedom, &forces, &reference).unwrap();
            let k2 = kkt_residual(&eigen, freedom, &forces, &reference).unwrap();
            assert!((k1 - k2).abs() < 1e-10 * (1.0 + k2), "{k1} vs {k2}");
            // Least-squares optimality of the step, independently of either solver: the
            // linearised residual r − A δ is orthogonal to every column of A E.
            let mut rhs = residual;
            for ((b, f), r) in reduced
                .blocks
                .iter()
                .zip(forces.iter())
                .zip(reference.iter())
            {
                rhs += b * (f - r);
            }
            let mut achieved = Vector6::zeros();
            for ((b, f), r) in reduced
                .blocks
                .iter()
                .zip(by_reduced.iter())
                .zip(reference.iter())
            {
                achieved += b * (f - r);
            }
            let columns = &reduced.reduced_system.as_ref().unwrap().columns;
            for column in columns.iter().take(reduced.coordinates) {
                assert!(column.dot(&(rhs - achieved)).abs() < 1e-10 * (1.0 + rhs.norm()));
            }
            // The step F⁺ − F_ref stays in the free directions (the roll plane of a rotor
            // with φ fixed).
            for ((f, r), dof) in by_reduced.iter().zip(reference.iter()).zip(freedom.iter()) {
                if let Dof::FixedRoll { sin, cos, .. } = *dof {
                    let d = f - r;
                    assert!(Vector3::new(0.0, cos, sin).dot(&d).abs() < 1e-12 * (1.0 + d.norm()));
                }
            }
        }
    }
}

#[test]
fn stationarity_without_factorising_never_accepts_what_the_least_squares_test_refuses() {
    // Three free rotors (9 coordinates, the 6×6 path). A_prev is factorised; the blocks then
    // move to A = A_prev + ΔA of several sizes, and F − F_ref = A_prevᵀ μ (the point a step
    // reached) plus a perturbation. Whenever the shortcut accepts, the least-squares
    // stationarity of `kkt_residual` (its own factorisation of A Aᵀ) is within it; it accepts
    // near the solution, and refuses where the least-squares test refuses.
    let freedom = [Dof::Free; 3];
    let mut accepted = 0;
    let mut refused_by_both = 0;
    for seed in 0..300 {
        let mut next = numbers(7_000 + seed);
        let mut work = Workspace::new(&freedom);
        for b in work.blocks.iter_mut() {
            *b = Matrix6x3::from_fn(|_, _| next());
        }
        work.factorise(&freedom).unwrap();
        let mu = Vector6::from_fn(|_, _| next());
        let reference = [
            Vector3::new(next(), next(), next()) * 0.1,
            Vector3::zeros(),
            Vector3::new(next(), next(), next()) * 0.1,
        ];
        let mut forces = reference;
        for ((f, b), r) in forces
            .iter_mut()
            .zip(work.blocks.iter())
            .zip(reference.iter())
        {
            *f = r + b.transpose() * mu;
        }
        // ΔA from 1e-10 to 1e-4 relative, and a perturbation of F off A_prevᵀ μ.
        let size = 10f64.powf(-10.0 + 6.0 * (seed % 7) as f64 / 6.0);
        for b in work.blocks.iter_mut() {
            *b += Matrix6x3::from_fn(|_, _| next()) * size;
        }
        if seed % 3 == 0 {
            for f in forces.iter_mut() {
                *f += Vector3::new(next(), next(), next()) * size;
            }
        }
        let tolerance = 1e-6;
        let shortcut =
            stationary_without_factorising(&work, &forces, &reference, &mu, tolerance).unwrap();
        let mut fresh = Workspace::new(&freedom);
        fresh.blocks = work.blocks;
        fresh.factorise(&freedom).unwrap();
        let least_squares = kkt_residual(&fresh, &freedom, &forces, &reference).unwrap();
        match shortcut {
            Some(bound) => {
                accepted += 1;
                assert!(bound <= tolerance, "seed {seed}: {bound}");
                assert!(
                    least_squares <= bound * (1.0 + 1e-9) + 1e-15,
                    "seed {seed}: least squares {least_squares} > bound {bound}"
                );
            }
            None if least_squares > tolerance => refused_by_both += 1,
            None => {}
        }
    }
    assert!(
        accepted > 50 && refused_by_both > 50,
        "{accepted} / {refused_by_both}"
    );
}

#[test]
fn the_angles_a_step_back_rebuilds_from_the_forces_are_those_the_pose_held() {
    // The line search re-forms the previous iterate's angles from its forces
    // (`Angles::applied`) instead of copying them before every step; they must be the values
    // `apply` left in the pose, bit for bit, for free rotors and rotors with φ fixed.
    use crate::multilink::{JointAngles, RobotParams};
    let params = RobotParams::<4>::dragon_like();
    let mut next = numbers(7);
    let freedoms = [
        [Dof::Free; 4],
        [
            Dof::of(RotorFreedom::FixedRoll(0.2)),
            Dof::Free,
            Dof::of(RotorFreedom::FixedRoll(-0.4)),
            Dof::of(RotorFreedom::FixedRoll(1.0)),
        ],
    ];
    let mut checked = 0;
    for freedom in freedoms.iter() {
        for _ in 0..50 {
            let mut kin =
                Kinematics::compute(&params, &JointAngles::default(), &[0.0; 4], &[0.0; 4])
                    .unwrap();
            // Forces with any direction (some along the roll axis: ρ = 0 for one rotor in
            // five), projected into the roll plane where φ is fixed.
            let mut forces = [Vector3::zeros(); 4];
            for (k, (f, dof)) in forces.iter_mut().zip(freedom.iter()).enumerate() {
                *f = Vector3::new(next(), next(), next()) * 20.0;
                if k == checked % 5 {
                    *f = Vector3::new(f.x, 0.0, 0.0);
                }
                if let Dof::FixedRoll { sin, cos, .. } = *dof {
                    let n = Vector3::new(0.0, cos, sin);
                    *f -= n * n.dot(f);
                }
            }
            let mut pending = Pending([None; 4]);
            let thrusts = apply(&params, &mut kin, &forces, freedom, &mut pending).unwrap();
            assert!(thrusts.lambda.iter().all(|&l| l > 1e-9));
            let held = Angles::of(&kin, &pending);
            let rebuilt = Angles::applied(&forces, freedom);
            for i in 0..4 {
                let (Some((hp, ht)), Some((rp, rt))) = (held.pending.0[i], rebuilt.pending.0[i])
                else {
                    panic!("rotor {i}: no pending angles");
                };
                assert_eq!(hp.value().to_bits(), rp.value().to_bits(), "rotor {i} φ");
                assert_eq!(ht.value().to_bits(), rt.value().to_bits(), "rotor {i} θ");
                let bits = |t: &GimbalTrig| {
                    [t.sin_phi, t.cos_phi, t.sin_theta, t.cos_theta].map(f64::to_bits)
                };
                assert_eq!(
                    bits(&held.trig[i]),
                    bits(&rebuilt.trig[i]),
                    "rotor {i} sin/cos"
                );
            }
            checked += 1;
        }
    }
    assert_eq!(checked, 100);
}

#[test]
fn a_fixed_roll_rotors_reference_normal_to_its_roll_plane_does_not_move_the_solution() {
    // ‖F − F_ref‖² over forces in the roll plane differs by a constant when F_ref gains a
    // component along the plane's normal n = (0, cos φ, sin φ): the same minimiser. The
    // solve projects F_ref itself, so adding c n to a rotor's reference changes nothing but
    // round-off (the projection of r + c n is r up to it).
    use crate::multilink::{JointAngles, RobotParams};
    let params = RobotParams::<4>::dragon_like();
    // The bench's planar spiral (yaw joints 1.5 rad), hovering with a small torque.
    let mut q = JointAngles::<4>::default();
    for y in q.yaw.iter_mut().take(3) {
        *y = 1.5;
    }
    let kin0 = Kinematics::compute(&params, &q, &[0.0; 4], &[0.0; 4]).unwrap();
    let target = Vector6::new(0.3, -0.2, kin0.total_mass * 9.81, 0.4, -0.3, 0.1);
    let phis = [0.2, -0.1, 0.15, -0.25];
    let freedom = [
        RotorFreedom::FixedRoll(phis[0]),
        RotorFreedom::Free,
        RotorFreedom::FixedRoll(phis[2]),
        RotorFreedom::FixedRoll(phis[3]),
    ];
    let mut next = numbers(11);
    let in_plane = {
        let mut r = [Vector3::zeros(); 4];
        for (i, ri) in r.iter_mut().enumerate() {
            let n = rot_x(phis[i]).column(1).into_owned();
            let v = Vector3::new(next(), next(), next()) * 2.0;
            *ri = v - n * n.dot(&v);
        }
        r
    };
    let solve = |reference: &[Vector3<f64>; 4]| {
        let mut kin = kin0;
        let mut forces = [Vector3::zeros(); 4];
        let info = solve_min_norm(
            &params,
            &mut kin,
            &target,
            &Vector3::zeros(),
            &kin0.cog_in_root,
            reference,
            &freedom,
            &SolveSettings::default(),
            &mut forces,
        )
        .unwrap();
        assert!(info.converged, "{info:?}");
        forces
    };
    let base = solve(&in_plane);
    let mut shifted = in_plane;
    for (i, r) in shifted.iter_mut().enumerate() {
        if i != 1 {
            *r += rot_x(phis[i]).column(1) * (3.0 + i as f64);
        }
    }
    let moved = solve(&shifted);
    for i in 0..4 {
        assert!(
            (base[i] - moved[i]).norm() < 1e-9,
            "rotor {i}: {} vs {}",
            base[i],
            moved[i]
        );
        if i != 1 {
            // And the forces lie in the roll planes.
            let n = rot_x(phis[i]).column(1).into_owned();
            assert!(n.dot(&moved[i]).abs() < 1e-9, "rotor {i}");
        }
    }
}

#[test]
fn the_roll_projector_product_without_its_zeros_is_the_full_product() {
    // `times_roll_projector` skips the products with the zeros of I − a aᵀ; for blocks without
    // zero entries every entry must be the full product's, bit for bit.
    let mut next = numbers(3);
    for k in 0..500 {
        let phi = 3.2 * next();
        let (sin, cos) = crate::math::libm_sincos(phi);
        let x = Matrix6x3::from_fn(|_, _| 10.0 * next() + if k % 2 == 0 { 0.0 } else { 1e-3 });
        let a = Vector3::new(0.0, cos, sin);
        let full = x * (Matrix3::identity() - a * a.transpose());
        let skipped = times_roll_projector(&x, sin, cos);
        for (f, s) in full.iter().zip(skipped.iter()) {
            assert_eq!(f.to_bits(), s.to_bits(), "φ = {phi}: {f} vs {s}");
        }
    }
}

/// One solve of `target` from the pose `kin0` with the iteration cap `cap`.
fn capped_solve<const N: usize>(
    params: &RobotParams<N>,
    kin0: &Kinematics<N>,
    target: &Vector6<f64>,
    freedom: &[RotorFreedom; N],
    cap: usize,
) -> (SolveInfo, [Vector3<f64>; N]) {
    let mut kin = *kin0;
    let mut forces = [Vector3::zeros(); N];
    let settings = SolveSettings {
        max_iterations: cap,
        ..SolveSettings::default()
    };
    let info = solve_min_norm(
        params,
        &mut kin,
        target,
        &Vector3::zeros(),
        &kin0.cog_in_root,
        &[Vector3::zeros(); N],
        freedom,
        &settings,
        &mut forces,
    )
    .unwrap();
    (info, forces)
}

/// The stopping rule with every iterate's stationarity formed (as before it was formed only
/// where a test reads it), applied to the iterates of the capped solves: with the cap at m
/// the solve stops at iterate m and reports its residual and least-squares stationarity.
fn check_stops_where_the_eager_rule_stops<const N: usize>(
    params: &RobotParams<N>,
    kin0: &Kinematics<N>,
    target: &Vector6<f64>,
    freedom: &[RotorFreedom; N],
    label: &str,
) -> (bool, bool) {
    let settings = SolveSettings::default();
    let (last, last_forces) = capped_solve(params, kin0, target, freedom, settings.max_iterations);
    let mut iterates = Vec::new();
    for m in 1..=last.iterations {
        iterates.push(capped_solve(params, kin0, target, freedom, m));
    }
    let (at_last, forces_at_last) = iterates.last().copied().unwrap();
    assert_eq!(
        at_last, last,
        "{label}: the capped solve at its end differs"
    );
    for (a, b) in forces_at_last.iter().zip(last_forces.iter()) {
        for (x, y) in a.iter().zip(b.iter()) {
            assert_eq!(x.to_bits(), y.to_bits(), "{label}: forces differ");
        }
    }
    let stalls = |k: usize| {
        k >= 1 && {
            let (p, n) = (iterates[k - 1].0, iterates[k].0);
            (p.residual - n.residual).abs() <= 1e-12 * (1.0 + n.residual)
                && (p.kkt_residual - n.kkt_residual).abs() <= 1e-12 * (1.0 + n.kkt_residual)
        }
    };
    let met = |info: &SolveInfo| {
        info.residual <= settings.residual_tolerance && info.kkt_residual <= settings.kkt_tolerance
    };
    for (k, (info, _)) in iterates.iter().enumerate().take(iterates.len() - 1) {
        assert!(
            !info.converged && !met(info) && !stalls(k),
            "{label}: the eager rule stops at iterate {} of {}",
            k + 1,
            last.iterations
        );
    }
    let end = iterates.len() - 1;
    let stalled = stalls(end);
    assert!(
        last.converged || stalled || last.iterations == settings.max_iterations,
        "{label}: stopped at {} without a reason: {last:?}",
        last.iterations
    );
    (last.converged, stalled)
}

#[test]
fn the_solve_stops_where_the_rule_with_every_stationarity_formed_stops() {
    // The stationarity of an iterate is formed only where a test reads it. Over converging
    // solves (the quad, φ free or partly fixed, wrenches near and far from hover) and
    // least-squares solves that end by stalling (two links with φ fixed: fewer than six
    // coordinates), the solve ends at the iterate, and with the result, that the rule with
    // every stationarity formed gives.
    use crate::multilink::{JointAngles, RobotParams};
    let mut next = numbers(20_261_218);
    let params4 = RobotParams::<4>::dragon_like();
    let mut q4 = JointAngles::<4>::default();
    for y in q4.yaw.iter_mut().take(3) {
        *y = 1.5;
    }
    let kin4 = Kinematics::compute(&params4, &q4, &[0.1, -0.05, 0.0, 0.2], &[0.0; 4]).unwrap();
    let (mut converged, mut stalled) = (0, 0);
    for trial in 0..12 {
        let scale = if trial % 3 == 0 { 8.0 } else { 1.0 };
        let target = Vector6::new(
            scale * next(),
            scale * next(),
            kin4.total_mass * 9.81 * (1.0 + 0.2 * next()),
            scale * 0.5 * next(),
            scale * 0.5 * next(),
            scale * 0.3 * next(),
        );
        let freedom = if trial % 2 == 0 {
            [RotorFreedom::Free; 4]
        } else {
            [
                RotorFreedom::FixedRoll(0.2),
                RotorFreedom::Free,
                RotorFreedom::FixedRoll(-0.1),
                RotorFreedom::Free,
            ]
        };
        let (c, s) = check_stops_where_the_eager_rule_stops(
            &params4,
            &kin4,
            &target,
            &freedom,
            &format!("quad, trial {trial}"),
        );
        converged += usize::from(c);
        stalled += usize::from(s);
    }
    let params2 = RobotParams::<2>::dragon_like();
    let mut q2 = JointAngles::<2>::default();
    q2.yaw[0] = 1.2;
    let kin2 = Kinematics::compute(&params2, &q2, &[0.0; 2], &[0.0; 2]).unwrap();
    for trial in 0..8 {
        let target = Vector6::new(
            next(),
            next(),
            kin2.total_mass * 9.81,
            0.3 * next(),
            0.3 * next(),
            0.2 * next(),
        );
        let freedom = if trial % 2 == 0 {
            [RotorFreedom::FixedRoll(0.1 * next()); 2]
        } else {
            [RotorFreedom::FixedRoll(0.3), RotorFreedom::Free]
        };
        let (c, s) = check_stops_where_the_eager_rule_stops(
            &params2,
            &kin2,
            &target,
            &freedom,
            &format!("two links, trial {trial}"),
        );
        converged += usize::from(c);
        stalled += usize::from(s);
    }
    // Both ways of ending were exercised.
    assert!(converged >= 10, "converged {converged}");
    assert!(stalled >= 4, "stalled {stalled}");
}

#[test]
fn the_exact_blocks_are_the_products_of_j_w_and_the_spherical_maps_gradients() {
    // A_i = −J_w,i ∂(λ, φ, θ)/∂f_i (eq. 51–59 by the chain rule), formed in `exact_blocks_into`
    // from the negated columns and without the φ term of column 0 (∂φ/∂f_x = 0): every entry
    // must equal the full product of J_w's columns, written out here as eq. 57–59 give them
    // (with p × u formed again), and the spherical map's gradients (== allows only the sign of
    // a zero to differ). J_w itself is checked against finite differences in tests/it.
    use crate::multilink::wrench::{moment_force, thrust_gradients_from};
    let j_w_columns = |kin: &Kinematics<4>, i: usize, l: f64, total: &Vector3<f64>| {
        let (u, p) = (kin.thrust_directions[i], kin.rotor_positions[i]);
        let (a, b) = (kin.roll_axes[i], kin.pitch_axes[i]);
        let (du_phi, du_theta) = (a.cross(&u), b.cross(&u));
        let torque_phi = (kin.d_rotor_d_phi[i].cross(&u) + p.cross(&du_phi)) * l;
        let torque_theta = p.cross(&du_theta) * l;
        (
            -stack(&u, &p.cross(&u)),
            stack(
                &(-(du_phi * l)),
                &(kin.d_cog_d_phi[i].cross(total) - torque_phi),
            ),
            stack(
                &(-(du_theta * l)),
                &(kin.d_cog_d_theta[i].cross(total) - torque_theta),
            ),
        )
    };
    use crate::multilink::{JointAngles, RobotParams};
    let params = RobotParams::<4>::dragon_like();
    let mut next = numbers(5);
    for trial in 0..200 {
        let mut q = JointAngles::<4>::default();
        for (k, y) in q.yaw.iter_mut().enumerate() {
            *y = 1.5 * next() + if k == 0 { 0.1 } else { 0.0 };
        }
        for p in q.pitch.iter_mut() {
            *p = 0.5 * next();
        }
        let phi = [next(), next(), next(), next()];
        let theta = [0.8 * next(), 0.8 * next(), 0.8 * next(), 0.8 * next()];
        let kin = Kinematics::compute(&params, &q, &phi, &theta).unwrap();
        let freedom: [Dof; 4] = core::array::from_fn(|i| {
            if (trial + i) % 3 == 0 {
                Dof::of(RotorFreedom::FixedRoll(phi[i]))
            } else {
                Dof::Free
            }
        });
        let forces: [Vector3<f64>; 4] =
            core::array::from_fn(|_| Vector3::new(3.0 * next(), 3.0 * next(), 8.0 + 4.0 * next()));
        let thrusts = Thrusts {
            lambda: forces.map(|f| crate::math::norm(&f)),
            rho: forces.map(|f| crate::math::sqrt(f.y * f.y + f.z * f.z)),
        };
        let f_ex = Vector3::new(next(), next(), next());
        let mut blocks = [Matrix6x3::zeros(); 4];
        assert!(exact_blocks_into(
            &kin,
            &forces,
            &thrusts,
            &freedom,
            &f_ex,
            &mut blocks
        ));
        let moment = moment_force(&kin, &thrusts.lambda, &f_ex);
        for i in 0..4 {
            let (jl, jp, jt) = j_w_columns(&kin, i, thrusts.lambda[i], &moment);
            // The public columns, now the negation of the blocks' own, are these too.
            let mut public = [Vector6::zeros(); 3];
            let [pl, pp, pt] = &mut public;
            crate::multilink::wrench::wrench_jacobian_columns(
                &kin,
                i,
                thrusts.lambda[i],
                &moment,
                pl,
                pp,
                pt,
            );
            assert!(
                public == [jl, jp, jt],
                "trial {trial}, rotor {i}: public J_w"
            );
            let f = forces[i];
            let full = match freedom[i] {
                Dof::Free => {
                    let (gl, gp, gt) =
                        thrust_gradients_from(&f, thrusts.lambda[i], thrusts.rho[i]).unwrap();
                    -(jl * gl.transpose() + jp * gp.transpose() + jt * gt.transpose())
                }
                Dof::FixedRoll { sin, cos, .. } => {
                    let (x, z) = (f.x, -sin * f.y + cos * f.z);
                    let n2 = x * x + z * z;
                    let gt = Vector3::new(z, sin * x, -(cos * x)) / n2;
                    let gl = f / thrusts.lambda[i];
                    times_roll_projector(&-(jl * gl.transpose() + jt * gt.transpose()), sin, cos)
                }
                Dof::Off => unreachable!(),
            };
            for (a, b) in full.iter().zip(blocks[i].iter()) {
                assert!(a == b, "trial {trial}, rotor {i}: {a:e} vs {b:e}");
            }
        }
    }
}
