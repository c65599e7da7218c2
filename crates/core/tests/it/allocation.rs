//! The two-stage allocation (DRAGON paper, eq. 45–76): residuals, limits, optimality.
//!
//! * 1,000 random poses and near-hover wrenches: the stage-1 residual on the truncated wrench and
//!   the final residual on the full wrench are ≤ 1e-6 unless the result is flagged; thrusts stay
//!   within their limits.
//! * With the {G}→{F} offset and the gimbal modules' CoG offsets zeroed, stage 1 equals the
//!   closed form of eq. 50 computed here with an SVD pseudo-inverse.
//! * With the real offsets, ‖λ‖ of stage 1 equals an independent multi-start Lagrange–Newton
//!   solve of eq. 45 (finite-difference derivatives) to 1e-6 relative, and the KKT conditions hold.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic,
    clippy::std_instead_of_core,
    clippy::needless_range_loop,
    clippy::approx_constant
)]

use crate::common;

use aerolink_core::control::allocation::{
    AllocationMethod, AllocationRequest, AllocationStatus, Allocator, AllocatorConfig, Command,
};
use aerolink_core::math::rpy_rotation;
use aerolink_core::multilink::kinematics::Kinematics;
use aerolink_core::multilink::wrench::{achieved_wrench, force_to_wrench, vectored_force_block};
use aerolink_core::multilink::{JointAngles, RobotModel, RobotParams, DRAGON_QUAD};
use common::{random_joints, Rng};
use nalgebra::{DMatrix, DVector, Vector3, Vector6};

fn hover_wrench(model: &RobotModel<4>, rng: &mut Rng, tilt: f64) -> Vector6<f64> {
    let r = rpy_rotation(
        rng.uniform(-tilt, tilt),
        rng.uniform(-tilt, tilt),
        rng.uniform(-3.0, 3.0),
    );
    let f = r.transpose() * Vector3::new(0.0, 0.0, model.total_mass() * model.gravity());
    Vector6::new(f.x, f.y, f.z, 0.0, 0.0, 0.0)
}

#[test]
fn random_poses_meet_the_wrench_or_are_flagged() {
    let model = RobotModel::new(DRAGON_QUAD).unwrap();
    let mut rng = Rng(42);
    let mut flagged = 0;
    let mut statuses = std::collections::BTreeMap::new();
    let mut worst_stage1: f64 = 0.0;
    let mut worst_final: f64 = 0.0;
    for _ in 0..1000 {
        let q = random_joints(&mut rng, model.params(), 0.0);
        let kin = model.kinematics(&q, &[0.0; 4], &[0.0; 4]).unwrap();
        let hover = hover_wrench(&model, &mut rng, 0.3);
        let mut d_term = Vector6::zeros();
        for v in d_term.iter_mut() {
            *v = rng.normal() * 0.1;
        }
        let mut request = AllocationRequest::wrench(hover + d_term);
        request.truncated = hover;
        let mut allocator = Allocator::new(AllocatorConfig::default());
        let mut command = Command::default();
        let report = allocator
            .allocate(&model, &kin, &request, &mut command)
            .unwrap();
        for (i, l) in command.lambda.iter().enumerate() {
            let g = &model.params().links[i].gimbal;
            assert!(*l >= g.thrust_min && *l <= g.thrust_max, "thrust {i} = {l}");
        }
        // Recompute the residual independently from the returned command.
        let k = model.kinematics(&q, &command.phi, &command.theta).unwrap();
        let recomputed = (request.full - achieved_wrench(&k, &command.lambda)).norm();
        assert!((recomputed - report.residual).abs() < 1e-9);
        if report.status == AllocationStatus::Converged {
            worst_stage1 = worst_stage1.max(report.truncated_residual);
            worst_final = worst_final.max(recomputed);
            assert!(report.truncated_residual <= 1e-6, "{report:?}");
            assert!(recomputed <= 1e-6, "{report:?}");
        } else {
            flagged += 1;
            *statuses
                .entry(format!(
                    "{:?} lt={:?} sing={} s1={} s2={} clamp={}",
                    report.status,
                    report.sr_damping.is_some(),
                    report.singularity_avoidance,
                    report.stage1.converged,
                    report.stage2.converged,
                    report.thrust_clamped
                ))
                .or_insert(0) += 1;
        }
    }
    eprintln!("{statuses:#?}");
    eprintln!("flagged {flagged} of 1000; worst stage-1 {worst_stage1:e}, final {worst_final:e}");
    assert!(flagged < 500, "{flagged} of 1000 flagged");
}

#[test]
fn the_vectored_force_block_is_the_force_to_wrench_map_times_the_link_rotation_bit_for_bit() {
    // eq. 49: Q̃_i = [E₃; [p×]] {CoG}R_{L_i}; the block skips the products with the zeros of
    // [E₃; [p×]], which must leave every (nonzero) entry as the full product has it.
    let model = RobotModel::new(DRAGON_QUAD).unwrap();
    let mut rng = Rng(17);
    let mut compared = 0;
    for _ in 0..100 {
        let q = random_joints(&mut rng, model.params(), 0.1);
        let phi = [rng.uniform(-1.0, 1.0), 0.3, -0.2, rng.uniform(-1.0, 1.0)];
        let kin = model.kinematics(&q, &phi, &[0.1, -0.2, 0.3, -0.4]).unwrap();
        for i in 0..4 {
            let full = force_to_wrench(&kin.rotor_positions[i]) * kin.link_rotations[i];
            let block = vectored_force_block(&kin, i).unwrap();
            for (f, b) in full.iter().zip(block.iter()) {
                if *f != 0.0 {
                    assert_eq!(f.to_bits(), b.to_bits(), "rotor {i}: {f} vs {b}");
                    compared += 1;
                } else {
                    assert_eq!(*b, 0.0);
                }
            }
        }
    }
    assert!(compared > 100 * 4 * 15, "{compared} entries compared");
}

/// F = Q̃⁺ w by an SVD pseudo-inverse of the 6 × 3N matrix (eq. 50).
fn closed_form<const N: usize>(kin: &Kinematics<N>, w: &Vector6<f64>) -> Vec<f64> {
    let mut q = DMatrix::<f64>::zeros(6, 3 * N);
    for i in 0..N {
        let b = vectored_force_block(kin, i).unwrap();
        q.view_mut((0, 3 * i), (6, 3)).copy_from(&b);
    }
    let pinv = q.clone().pseudo_inverse(1e-12).unwrap();
    let f = pinv * DVector::from_column_slice(w.as_slice());
    (0..N).map(|i| f.rows(3 * i, 3).norm()).collect()
}

#[test]
fn stage_one_equals_the_closed_form_when_the_gimbal_offsets_are_zero() {
    let mut params = DRAGON_QUAD;
    for l in params.links.iter_mut() {
        l.gimbal.pitch_offset = 0.0;
        l.gimbal.roll_module.cog = [0.0; 3];
        l.gimbal.pitch_module.cog = [0.0; 3];
    }
    let model = RobotModel::new(params).unwrap();
    let mut rng = Rng(7);
    for _ in 0..100 {
        let q = random_joints(&mut rng, model.params(), 0.0);
        let kin = model.kinematics(&q, &[0.0; 4], &[0.0; 4]).unwrap();
        let w = hover_wrench(&model, &mut rng, 0.3);
        let expected = closed_form(&kin, &w);
        let mut allocator = Allocator::new(AllocatorConfig {
            method: AllocationMethod::Conventional,
            ..AllocatorConfig::default()
        });
        let mut command = Command::default();
        let report = allocator
            .allocate(&model, &kin, &AllocationRequest::wrench(w), &mut command)
            .unwrap();
        if report.thrust_clamped {
            continue;
        }
        for i in 0..4 {
            assert!(
                (command.lambda[i] - expected[i]).abs() <= 1e-9 * expected[i].max(1.0),
                "rotor {i}: {} vs {}",
                command.lambda[i],
                expected[i]
            );
        }
    }
}

/// Independent solve of eq. 45: Lagrange–Newton on x = (λ, φ, θ) with finite-difference
/// derivatives of c(x) = Q(θ, φ) λ − w, from several starts; returns the smallest ‖λ‖ found.
fn independent_minimum<const N: usize>(
    params: &RobotParams<N>,
    q: &JointAngles<N>,
    w: &Vector6<f64>,
    starts: &[Vec<f64>],
) -> Option<f64> {
    let n = 3 * N;
    let c = |x: &DVector<f64>| -> DVector<f64> {
        let mut lambda = [0.0; N];
        let mut phi = [0.0; N];
        let mut theta = [0.0; N];
        for i in 0..N {
            lambda[i] = x[i];
            phi[i] = x[N + i];
            theta[i] = x[2 * N + i];
        }
        let kin = Kinematics::compute(params, q, &phi, &theta).unwrap();
        DVector::from_column_slice((achieved_wrench(&kin, &lambda) - w).as_slice())
    };
    // Five-point differences: truncation O(h⁴) and round-off O(1e-16/h) both ≈ 1e-12 at h = 1e-3.
    let jac = |x: &DVector<f64>| -> DMatrix<f64> {
        let h = 1e-3;
        let mut j = DMatrix::zeros(6, n);
        for k in 0..n {
            let at = |d: f64| {
                let mut y = x.clone();
                y[k] += d;
                c(&y)
            };
            j.set_column(
                k,
                &((at(-2.0 * h) - at(2.0 * h) + (at(h) - at(-h)) * 8.0) / (12.0 * h)),
            );
        }
        j
    };
    let mut best: Option<f64> = None;
    for start in starts {
        let mut x = DVector::from_column_slice(start);
        // Multiplier estimate μ = (J Jᵀ)⁻¹ J ∇f, so that the Lagrangian's Hessian carries the
        // constraint curvature from the first step (with μ = 0 the KKT matrix is singular).
        let mut mu = {
            let j = jac(&x);
            let mut grad_f = DVector::zeros(n);
            for i in 0..N {
                grad_f[i] = x[i];
            }
            (&j * j.transpose())
                .lu()
                .solve(&(&j * grad_f))
                .unwrap_or(DVector::zeros(6))
        };
        let mut ok = false;
        for _ in 0..60 {
            let j = jac(&x);
            let mut grad_f = DVector::zeros(n);
            for i in 0..N {
                grad_f[i] = x[i];
            }
            let grad_l = &grad_f - j.transpose() * &mu;
            let cx = c(&x);
            if grad_l.norm() < 1e-7 && cx.norm() < 1e-9 {
                ok = true;
                break;
            }
            // Hessian of the Lagrangian by differences of its gradient.
            let h = 1e-4;
            let mut hess = DMatrix::zeros(n, n);
            for k in 0..n {
                let mut xp = x.clone();
                let mut xm = x.clone();
                xp[k] += h;
                xm[k] -= h;
                let gp = {
                    let mut g = DVector::zeros(n);
                    for i in 0..N {
                        g[i] = xp[i];
                    }
                    g - jac(&xp).transpose() * &mu
                };
                let gm = {
                    let mut g = DVector::zeros(n);
                    for i in 0..N {
                        g[i] = xm[i];
                    }
                    g - jac(&xm).transpose() * &mu
                };
                hess.set_column(k, &((gp - gm) / (2.0 * h)));
            }
            let hess = (&hess + hess.transpose()) * 0.5;
            let mut kkt = DMatrix::zeros(n + 6, n + 6);
            kkt.view_mut((0, 0), (n, n)).copy_from(&hess);
            kkt.view_mut((0, n), (n, 6)).copy_from(&(-j.transpose()));
            kkt.view_mut((n, 0), (6, n)).copy_from(&j);
            let mut rhs = DVector::zeros(n + 6);
            rhs.rows_mut(0, n).copy_from(&(-&grad_l));
            rhs.rows_mut(n, 6).copy_from(&(-&cx));
            let Ok(step) = kkt.svd(true, true).solve(&rhs, 1e-12) else {
                break;
            };
            x += step.rows(0, n);
            mu += step.rows(n, 6);
        }
        if ok {
            let norm = x.rows(0, N).norm();
            if best.is_none_or(|b| norm < b) {
                best = Some(norm);
            }
        }
    }
    best
}

#[test]
fn stage_one_reaches_the_constrained_minimum_of_eq_45() {
    let model = RobotModel::new(DRAGON_QUAD).unwrap();
    let mut rng = Rng(99);
    let mut compared = 0;
    for _ in 0..12 {
        let q = random_joints(&mut rng, model.params(), 0.1);
        let kin = model.kinematics(&q, &[0.0; 4], &[0.0; 4]).unwrap();
        let w = hover_wrench(&model, &mut rng, 0.2);
        let mut allocator = Allocator::new(AllocatorConfig {
            method: AllocationMethod::Conventional,
            ..AllocatorConfig::default()
        });
        let mut command = Command::default();
        let report = allocator
            .allocate(&model, &kin, &AllocationRequest::wrench(w), &mut command)
            .unwrap();
        if report.status != AllocationStatus::Converged {
            eprintln!("not converged: {report:?}");
            continue;
        }
        assert!(report.stage1.kkt_residual <= 1e-6, "{report:?}");
        let ours: f64 = command.lambda.iter().map(|l| l * l).sum::<f64>().sqrt();
        // Starts: ours perturbed, and the closed form at zero gimbal angles, perturbed.
        let mut starts = Vec::new();
        for s in 0..4 {
            let mut x = Vec::new();
            x.extend(
                command
                    .lambda
                    .iter()
                    .map(|l| l * (1.0 + 0.05 * rng.normal())),
            );
            x.extend(command.phi.iter().map(|p| p + 0.05 * rng.normal()));
            x.extend(command.theta.iter().map(|t| t + 0.05 * rng.normal()));
            if s == 0 {
                x.clear();
                x.extend([w.norm() / 4.0; 4]);
                x.extend([0.0; 8]);
            }
            starts.push(x);
        }
        let Some(reference) = independent_minimum(model.params(), &q, &w, &starts) else {
            eprintln!("independent solve failed");
            continue;
        };
        compared += 1;
        assert!(
            (ours - reference).abs() <= 1e-6 * reference,
            "‖λ‖ {ours} vs independent {reference}"
        );
    }
    assert!(compared >= 8, "only {compared} poses compared");
}

#[test]
fn literal_hover_in_the_normal_form_matches_the_data_files_independent_figures() {
    // shared/data/dragon_quad.json, paper_era_2021.derived_by_us."square_yaw1.57":
    // hover thrusts [15.717, 20.784, 20.345, 15.278] N at zero gimbal angles (pseudo-inverse).
    let model = RobotModel::new(DRAGON_QUAD).unwrap();
    let q = JointAngles::from_slice(&[0.0, 1.57, 0.0, 1.57, 0.0, 1.57]).unwrap();
    let kin = model.kinematics(&q, &[0.0; 4], &[0.0; 4]).unwrap();
    let w = Vector6::new(
        0.0,
        0.0,
        model.total_mass() * model.gravity(),
        0.0,
        0.0,
        0.0,
    );
    let mut allocator = Allocator::new(AllocatorConfig {
        method: AllocationMethod::Paper,
        ..AllocatorConfig::default()
    });
    let mut command = Command::default();
    allocator
        .allocate(&model, &kin, &AllocationRequest::wrench(w), &mut command)
        .unwrap();
    let expected = [15.717, 20.784, 20.345, 15.278];
    for i in 0..4 {
        assert!(
            (command.lambda[i] - expected[i]).abs() < 2e-3,
            "{:?}",
            command.lambda
        );
    }
}

#[test]
fn singularity_avoidance_raises_the_collapsed_tau_min_of_the_fig6c_pose() {
    // Sec. 3.6.2, Fig. 7–8: with φ fixed at the hover allocation the torque controllability
    // collapses (paper 0.02); moving the pivot rotor's roll and re-allocating raises it (0.26).
    use aerolink_core::multilink::quad::{fig6c_attitude, NORMAL_FORM};
    let model = RobotModel::new(DRAGON_QUAD).unwrap();
    let q = JointAngles::from_slice(&NORMAL_FORM).unwrap();
    let kin = model.kinematics(&q, &[0.0; 4], &[0.0; 4]).unwrap();
    let f =
        fig6c_attitude().transpose() * Vector3::new(0.0, 0.0, model.total_mass() * model.gravity());
    let w = Vector6::new(f.x, f.y, f.z, 0.0, 0.0, 0.0);
    let run = |avoid: bool| {
        let config = AllocatorConfig {
            singularity_avoidance: avoid,
            roll_offset_rate: f64::INFINITY,
            report_fixed_phi_feasibility: true,
            ..AllocatorConfig::default()
        };
        let mut allocator = Allocator::new(config);
        let mut command = Command::default();
        let report = allocator
            .allocate(&model, &kin, &AllocationRequest::wrench(w), &mut command)
            .unwrap();
        let k = model.kinematics(&q, &command.phi, &command.theta).unwrap();
        let tau = aerolink_core::multilink::feasibility::tau_min_fixed_phi(&k);
        let reported = report.tau_min_fixed_phi.expect("requested");
        assert!((tau - reported).abs() < 1e-12, "{tau} vs {reported}");
        // Off (the default): the same command without the diagnostic.
        let mut plain = Allocator::new(AllocatorConfig {
            report_fixed_phi_feasibility: false,
            ..config
        });
        let mut plain_command = Command::default();
        let plain_report = plain
            .allocate(
                &model,
                &kin,
                &AllocationRequest::wrench(w),
                &mut plain_command,
            )
            .unwrap();
        assert_eq!(plain_command, command);
        assert!(plain_report.tau_min_fixed_phi.is_none() && plain_report.f_min_fixed_phi.is_none());
        (report, tau)
    };
    let (off, tau_off) = run(false);
    let (on, tau_on) = run(true);
    eprintln!(
        "τ'_min without avoidance {tau_off:.4}, with {tau_on:.4} (offset {:.2} rad)",
        on.roll_offset
    );
    assert!(!off.singularity_avoidance && on.singularity_avoidance);
    assert!(tau_off < 0.05, "collapse expected, got {tau_off}");
    assert!(tau_on > 3.0 * tau_off && tau_on >= AllocatorConfig::default().tau_min_threshold);
    assert!(on.residual <= 1e-6 && off.residual <= 1e-6);
}

#[test]
fn the_paper_iteration_stops_above_the_minimum_of_eq_45() {
    // Measures how far the literal iteration (eq. 50–53, 60–61) ends above the constrained
    // minimum: never below it (the minimum is a minimum), and by how much (README figure).
    let model = RobotModel::new(DRAGON_QUAD).unwrap();
    let mut rng = Rng(2024);
    let mut gaps = Vec::new();
    for _ in 0..300 {
        let q = random_joints(&mut rng, model.params(), 0.0);
        let kin = model.kinematics(&q, &[0.0; 4], &[0.0; 4]).unwrap();
        let w = hover_wrench(&model, &mut rng, 0.3);
        let norm = |method| {
            let mut allocator = Allocator::new(AllocatorConfig {
                method,
                singularity_avoidance: false,
                ..AllocatorConfig::default()
            });
            let mut command = Command::default();
            let r = allocator
                .allocate(&model, &kin, &AllocationRequest::wrench(w), &mut command)
                .unwrap();
            (
                r.status,
                command.lambda.iter().map(|l| l * l).sum::<f64>().sqrt(),
            )
        };
        let (s_opt, optimal) = norm(AllocationMethod::TwoStage);
        let (s_lit, literal) = norm(AllocationMethod::Paper);
        if s_opt == AllocationStatus::Converged && s_lit == AllocationStatus::Converged {
            assert!(
                literal >= optimal * (1.0 - 1e-9),
                "literal {literal} below optimum {optimal}"
            );
            gaps.push((literal - optimal) / optimal);
        }
    }
    gaps.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let mean = gaps.iter().sum::<f64>() / gaps.len() as f64;
    eprintln!(
        "literal vs minimum over {} poses: mean {:.3e}, median {:.3e}, 95% {:.3e}, max {:.3e} (relative ‖λ‖ excess)",
        gaps.len(),
        mean,
        gaps[gaps.len() / 2],
        gaps[gaps.len() * 95 / 100],
        gaps[gaps.len() - 1]
    );
    assert!(gaps.len() > 200);
}

#[test]
fn large_thrust_avoidance_bounds_the_thrust_jump_from_stage_one() {
    // Alg. 1: with a large D-term wrench the refined thrusts jump from the rough ones; with the
    // avoidance on, ‖λ − λ_tr‖∞ ≤ Δλ (or ε_sr is at its cap), and the full wrench is met less
    // exactly than without it.
    let model = RobotModel::new(DRAGON_QUAD).unwrap();
    let q = JointAngles::from_slice(&[0.0, 1.5708, 0.0, 1.5708, 0.0, 1.5708]).unwrap();
    let kin = model.kinematics(&q, &[0.0; 4], &[0.0; 4]).unwrap();
    let hover = Vector6::new(
        0.0,
        0.0,
        model.total_mass() * model.gravity(),
        0.0,
        0.0,
        0.0,
    );
    let mut request =
        AllocationRequest::wrench(hover + Vector6::new(3.0, -2.0, 4.0, 1.5, -1.0, 0.8));
    request.truncated = hover;
    let run = |on: bool| {
        let config = AllocatorConfig {
            large_thrust_avoidance: on,
            ..AllocatorConfig::default()
        };
        let mut allocator = Allocator::new(config);
        let mut command = Command::default();
        let report = allocator
            .allocate(&model, &kin, &request, &mut command)
            .unwrap();
        let mut stage1 = Allocator::new(config);
        let mut rough = Command::default();
        let r = stage1
            .allocate(&model, &kin, &AllocationRequest::wrench(hover), &mut rough)
            .unwrap();
        assert_eq!(r.status, AllocationStatus::Converged);
        let gap = command
            .lambda
            .iter()
            .zip(rough.lambda.iter())
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        (report, gap)
    };
    let (off, gap_off) = run(false);
    let (on, gap_on) = run(true);
    let threshold = AllocatorConfig::default().thrust_gap_threshold;
    assert!(
        gap_off > threshold,
        "the test wrench must trigger Alg. 1 (gap {gap_off})"
    );
    assert_eq!(on.status, AllocationStatus::LargeThrustAvoidance);
    assert!(on.sr_damping.is_some());
    assert!(gap_on <= threshold + 1e-9, "gap {gap_on} > Δλ");
    assert!(on.residual > off.residual);
    assert!(off.residual <= 1e-6);
}

#[test]
fn the_avoidance_offset_ramps_in_at_its_rate_and_holds() {
    // With the default rate (0.02 rad per cycle) repeated allocations of the Fig. 6(c) hover
    // move the pivot roll offset by at most the rate each cycle until it reaches Δφ.
    use aerolink_core::multilink::quad::{fig6c_attitude, NORMAL_FORM};
    let model = RobotModel::new(DRAGON_QUAD).unwrap();
    let q = JointAngles::from_slice(&NORMAL_FORM).unwrap();
    let f =
        fig6c_attitude().transpose() * Vector3::new(0.0, 0.0, model.total_mass() * model.gravity());
    let w = Vector6::new(f.x, f.y, f.z, 0.0, 0.0, 0.0);
    let config = AllocatorConfig::default();
    let mut allocator = Allocator::new(config);
    let mut command = Command::default();
    let mut kin = model.kinematics(&q, &[0.0; 4], &[0.0; 4]).unwrap();
    let mut previous = 0.0_f64;
    for cycle in 0..40 {
        let report = allocator
            .allocate(&model, &kin, &AllocationRequest::wrench(w), &mut command)
            .unwrap();
        assert!((report.roll_offset.abs() - previous.abs()) <= config.roll_offset_rate + 1e-12);
        assert!(report.residual <= 1e-6, "cycle {cycle}: {report:?}");
        previous = report.roll_offset;
        kin = model.kinematics(&q, &command.phi, &command.theta).unwrap();
    }
    assert!(
        (previous.abs() - config.roll_offset).abs() < 1e-9,
        "offset {previous}"
    );
}

#[test]
fn avoidance_attempts_that_are_not_kept_leave_the_stage_one_pose() {
    // In the Fig. 6(c) hover the avoidance is needed and tries its offsets; with a rate of 0
    // (or a zero offset) no attempt is kept, so the command must be the one without the
    // avoidance, bit for bit (the attempts were solved in copies, not in the stage-1 pose).
    // With the default rate an attempt is kept (solved in place) and the command differs.
    use aerolink_core::multilink::quad::{fig6c_attitude, NORMAL_FORM};
    let model = RobotModel::new(DRAGON_QUAD).unwrap();
    let q = JointAngles::from_slice(&NORMAL_FORM).unwrap();
    let f =
        fig6c_attitude().transpose() * Vector3::new(0.0, 0.0, model.total_mass() * model.gravity());
    let request = AllocationRequest::wrench(Vector6::new(f.x, f.y, f.z, 0.0, 0.0, 0.0));
    let kin = model.kinematics(&q, &[0.0; 4], &[0.0; 4]).unwrap();
    let run = |config: AllocatorConfig| {
        let mut command = Command::default();
        let report = Allocator::new(config)
            .allocate(&model, &kin, &request, &mut command)
            .unwrap();
        (command, report)
    };
    let (plain, _) = run(AllocatorConfig {
        singularity_avoidance: false,
        ..AllocatorConfig::default()
    });
    for config in [
        AllocatorConfig {
            roll_offset_rate: 0.0,
            ..AllocatorConfig::default()
        },
        AllocatorConfig {
            roll_offset: 0.0,
            ..AllocatorConfig::default()
        },
    ] {
        let (command, report) = run(config);
        assert!(!report.singularity_avoidance, "{report:?}");
        assert_eq!(command, plain);
    }
    let (moved, report) = run(AllocatorConfig::default());
    assert!(
        report.singularity_avoidance && report.roll_offset != 0.0,
        "{report:?}"
    );
    assert!(report.residual <= 1e-6, "{report:?}");
    assert_ne!(moved, plain);
}

/// The warm start (`AllocatorConfig::warm_start`, opt-in): along slowly varying wrenches
/// (5e-4 relative per step, as between control cycles) on random poses, every warm-started
/// allocation meets the same tolerances as the cold start (final residual ≤ 1e-6 when
/// converged) and lies within 1e-4 N / rad of the cold start computed from the same state
/// (the documented tolerance: docs/src/firmware.md measures ≤ 7.3e-5), while taking fewer
/// iterations in total.
#[test]
fn warm_start_meets_the_tolerances_and_stays_near_the_cold_start() {
    let model = RobotModel::new(DRAGON_QUAD).unwrap();
    let mut rng = Rng(41);
    let (mut warm_iterations, mut cold_iterations, mut compared) = (0, 0, 0);
    for _ in 0..20 {
        let q = random_joints(&mut rng, model.params(), 0.1);
        let w0 = hover_wrench(&model, &mut rng, 0.3);
        let drift = Vector6::new(1.0, -0.5, 0.3, 0.02, -0.01, 0.015) * (5e-4 * w0.norm() / 1.2);
        let mut allocator = Allocator::new(AllocatorConfig {
            warm_start: true,
            ..AllocatorConfig::default()
        });
        let mut command = Command::default();
        for k in 0..30 {
            let kin = model.kinematics(&q, &command.phi, &command.theta).unwrap();
            let request = AllocationRequest::wrench(w0 + drift * k as f64);
            let mut cold = allocator;
            cold.config.warm_start = false;
            let mut cold_command = Command::default();
            let cold_report = cold
                .allocate(&model, &kin, &request, &mut cold_command)
                .unwrap();
            let report = allocator
                .allocate(&model, &kin, &request, &mut command)
                .unwrap();
            if report.status != AllocationStatus::Converged
                || cold_report.status != AllocationStatus::Converged
            {
                continue;
            }
            assert!(report.residual <= 1e-6, "residual {}", report.residual);
            for i in 0..4 {
                for (a, b) in [
                    (command.lambda[i], cold_command.lambda[i]),
                    (command.phi[i], cold_command.phi[i]),
                    (command.theta[i], cold_command.theta[i]),
                ] {
                    assert!((a - b).abs() <= 1e-4, "step {k} rotor {i}: {a} vs {b}");
                }
            }
            if k > 0 {
                warm_iterations += report.iterations;
                cold_iterations += cold_report.iterations;
            }
            compared += 1;
        }
    }
    assert!(compared > 300, "{compared}");
    assert!(
        warm_iterations < cold_iterations,
        "{warm_iterations} vs {cold_iterations}"
    );
}

#[test]
fn the_avoidance_decision_with_a_facet_hint_is_the_decision_without_it() {
    // `bounds_violated_with_hint` skips τ'_min's facet search when the support along the hint
    // (last cycle's facet normal) shows τ'_min < τ̲ m. Its decision must be the plain one for
    // hints from a nearby pose (where it fires), for random unit hints and for a non-unit one,
    // and the shortcut must fire only where the facet search's τ'_min is below the bound.
    use aerolink_core::control::allocation::singularity::{
        bounds_violated_with_hint, fixed_phi_feasibility,
    };
    use aerolink_core::multilink::feasibility::{
        tau_min_fixed_phi_below, tau_min_fixed_phi_with_normal,
    };
    let model = RobotModel::new(DRAGON_QUAD).unwrap();
    let mut rng = Rng(0x4147);
    let (mut fired, mut judged) = (0, 0);
    for k in 0..300 {
        let q = random_joints(&mut rng, model.params(), 0.1);
        let phi = common::random_angles::<4>(&mut rng, 1.2);
        let theta = common::random_angles::<4>(&mut rng, 1.2);
        let before = model.kinematics(&q, &phi, &theta).unwrap();
        let (_, near_hint) = tau_min_fixed_phi_with_normal(&before);
        let nudge = |a: [f64; 4], rng: &mut Rng| a.map(|v| v + rng.uniform(-0.02, 0.02));
        let (phi, theta) = (nudge(phi, &mut rng), nudge(theta, &mut rng));
        let kin = model.kinematics(&q, &phi, &theta).unwrap();
        let up = Vector3::new(rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), 1.0);
        let (f, t) = fixed_phi_feasibility(&kin, &up);
        let random_hint = Vector3::new(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), 0.3);
        let hints = [
            near_hint,
            Some(random_hint.normalize()),
            // Too short: its support understates every τ'_min, so it must be refused.
            Some(random_hint.normalize() * 0.5),
        ];
        for tau_threshold in [0.05, 0.15, 0.3] {
            let config = AllocatorConfig {
                tau_min_threshold: tau_threshold,
                ..AllocatorConfig::default()
            };
            for margin in [1.0, 1.2] {
                let plain = t < tau_threshold * margin || f < config.f_min_threshold * margin;
                for hint in hints {
                    let mut h = hint;
                    let decided = bounds_violated_with_hint(&kin, &up, &config, margin, &mut h);
                    assert_eq!(
                        decided, plain,
                        "pose {k}: τ' {t} vs {tau_threshold} × {margin}"
                    );
                    if let Some(n) = hint {
                        let shown = tau_min_fixed_phi_below(&kin, tau_threshold * margin, &n);
                        assert!(!shown || t < tau_threshold * margin, "pose {k}");
                        fired += usize::from(shown);
                        judged += 1;
                    }
                }
            }
        }
    }
    // The nearby hints show most violations; every kind of hint was judged.
    assert!(fired > 300, "shortcut fired {fired} times of {judged}");
}

#[test]
fn the_avoidance_decision_is_that_of_both_measures_computed() {
    // `singularity::bounds_violated` skips f'_min when f̲ · margin ≤ 0 and τ'_min's facet
    // search when a lower bound already shows it; its decision must be the plain one,
    // `τ'_min < τ̲ m || f'_min < f̲ m`, from `fixed_phi_feasibility` (both measures computed).
    use aerolink_core::control::allocation::singularity::{bounds_violated, fixed_phi_feasibility};
    let model = RobotModel::new(DRAGON_QUAD).unwrap();
    let mut rng = Rng(0xdec1);
    let mut violated = [0, 0];
    for k in 0..400 {
        let q = if k == 0 {
            JointAngles::from_slice(&aerolink_core::multilink::quad::NORMAL_FORM).unwrap()
        } else {
            random_joints(&mut rng, model.params(), 0.1)
        };
        let phi = common::random_angles::<4>(&mut rng, 1.2);
        let theta = common::random_angles::<4>(&mut rng, 1.2);
        let kin = model.kinematics(&q, &phi, &theta).unwrap();
        let up = Vector3::new(rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), 1.0);
        let (f, t) = fixed_phi_feasibility(&kin, &up);
        let thresholds = [
            (0.15, 0.0),
            (0.3, 0.0),
            (0.05, 0.5),
            (0.15, -1.0),
            (0.15, f64::NAN),
        ];
        for (tau_threshold, f_threshold) in thresholds {
            let config = AllocatorConfig {
                tau_min_threshold: tau_threshold,
                f_min_threshold: f_threshold,
                ..AllocatorConfig::default()
            };
            for margin in [1.0, 1.2] {
                let plain = t < tau_threshold * margin || f < f_threshold * margin;
                let fast = bounds_violated(&kin, &up, &config, margin);
                assert_eq!(
                    fast, plain,
                    "pose {k}: τ' {t}, f' {f}, ({tau_threshold}, {f_threshold}) × {margin}"
                );
                violated[usize::from(plain)] += 1;
            }
        }
    }
    assert!(violated[0] > 200 && violated[1] > 200, "{violated:?}");
}
