//! The analytic derivatives of the kinematics and of the allocation residual (DRAGON paper,
//! eq. 56–59; CoG and p_Fi moving with φ, θ; ∂I_Σ of eq. 127) match central differences to a
//! relative error of 1e-6 over 200 random poses for N = 2, 4, 6.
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

use aerolink_core::multilink::kinematics::Kinematics;
use aerolink_core::multilink::wrench::{achieved_wrench, stack, wrench_jacobian};
use aerolink_core::multilink::RobotParams;
use common::{random_angles, random_joints, Rng};
use nalgebra::{Matrix3, Vector3, Vector6};

const STEP: f64 = 1e-6;
const TOLERANCE: f64 = 1e-6;

fn rel_err(a: f64, b: f64, scale: f64) -> f64 {
    (a - b).abs() / scale.max(1e-300)
}

/// ε(φ, θ) = w(φ, θ) − Q(θ, φ) λ with w's torque carrying the moment of f_ex about the moving CoG.
fn residual<const N: usize>(
    params: &RobotParams<N>,
    base: &Kinematics<N>,
    phi: &[f64; N],
    theta: &[f64; N],
    lambda: &[f64; N],
    w0: &Vector6<f64>,
    f_ex: &Vector3<f64>,
) -> Vector6<f64> {
    let mut k = *base;
    k.update_gimbals(params, phi, theta).unwrap();
    let shift = k.cog_rotation_in_root.transpose() * (k.cog_in_root - base.cog_in_root);
    w0 + stack(&Vector3::zeros(), &shift.cross(f_ex)) - achieved_wrench(&k, lambda)
}

fn check_pose<const N: usize>(rng: &mut Rng, params: &RobotParams<N>) -> f64 {
    let q = random_joints(rng, params, 0.0);
    let phi: [f64; N] = random_angles(rng, 1.5);
    let theta: [f64; N] = random_angles(rng, 1.2);
    let mut lambda = [0.0; N];
    for l in lambda.iter_mut() {
        *l = rng.uniform(2.0, 30.0);
    }
    let f_ex = Vector3::new(rng.normal(), rng.normal(), rng.normal()) * 5.0;
    let w0 = Vector6::new(1.0, -2.0, 60.0, 0.3, -0.1, 0.2);
    let kin = Kinematics::compute(params, &q, &phi, &theta).unwrap();
    let jac = wrench_jacobian(&kin, &lambda, &f_ex);
    let (d_inertia_phi, d_inertia_theta) = kin.inertia_derivatives(params);
    let mut worst = 0.0_f64;
    let scale_j = (0..N)
        .map(|i| jac.d_phi[i].norm().max(jac.d_theta[i].norm()))
        .fold(0.0, f64::max);
    for i in 0..N {
        for (which, analytic) in [(0, &jac.d_phi[i]), (1, &jac.d_theta[i])] {
            let (mut pp, mut pm) = (phi, phi);
            let (mut tp, mut tm) = (theta, theta);
            if which == 0 {
                pp[i] += STEP;
                pm[i] -= STEP;
            } else {
                tp[i] += STEP;
                tm[i] -= STEP;
            }
            let fd = (residual(params, &kin, &pp, &tp, &lambda, &w0, &f_ex)
                - residual(params, &kin, &pm, &tm, &lambda, &w0, &f_ex))
                / (2.0 * STEP);
            let err = (fd - analytic).norm() / scale_j;
            worst = worst.max(err);
            // CoG and rotor positions.
            let mut kp = kin;
            kp.update_gimbals(params, &pp, &tp).unwrap();
            let mut km = kin;
            km.update_gimbals(params, &pm, &tm).unwrap();
            let rbt = kin.cog_rotation_in_root.transpose();
            let fd_cog = rbt * (kp.cog_in_root - km.cog_in_root) / (2.0 * STEP);
            let analytic_cog = if which == 0 {
                kin.d_cog_d_phi[i]
            } else {
                kin.d_cog_d_theta[i]
            };
            let cog_scale = kin
                .d_cog_d_phi
                .iter()
                .map(|v| v.norm())
                .fold(1e-3, f64::max);
            worst = worst.max((fd_cog - analytic_cog).norm() / cog_scale);
            for j in 0..N {
                let fd_p = (kp.rotor_positions[j] - km.rotor_positions[j]) / (2.0 * STEP);
                let own = if which == 0 && i == j {
                    kin.d_rotor_d_phi[i]
                } else {
                    Vector3::zeros()
                };
                worst = worst.max((fd_p - (own - analytic_cog)).norm() / 0.037);
            }
            let fd_inertia: Matrix3<f64> = (kp.inertia - km.inertia) / (2.0 * STEP);
            let analytic_inertia = if which == 0 {
                d_inertia_phi[i]
            } else {
                d_inertia_theta[i]
            };
            let inertia_scale = d_inertia_phi
                .iter()
                .chain(d_inertia_theta.iter())
                .map(|m| m.norm())
                .fold(1e-6, f64::max);
            worst = worst.max((fd_inertia - analytic_inertia).norm() / inertia_scale);
        }
        // J_w/λ = −Q.
        let mut lp = lambda;
        lp[i] += 1.0;
        let d_lambda = residual(params, &kin, &phi, &theta, &lp, &w0, &f_ex)
            - residual(params, &kin, &phi, &theta, &lambda, &w0, &f_ex);
        worst = worst.max(rel_err((d_lambda - jac.d_lambda[i]).norm(), 0.0, 1.0));
    }
    worst
}

fn check_many<const N: usize>(seed: u64) {
    let params = RobotParams::<N>::dragon_like();
    let mut rng = Rng(seed);
    let mut worst = 0.0_f64;
    for _ in 0..200 {
        worst = worst.max(check_pose(&mut rng, &params));
    }
    assert!(
        worst <= TOLERANCE,
        "N = {N}: worst relative error {worst:e}"
    );
}

#[test]
fn jacobians_match_central_differences_for_two_links() {
    check_many::<2>(1);
}

#[test]
fn jacobians_match_central_differences_for_four_links() {
    check_many::<4>(2);
}

#[test]
fn jacobians_match_central_differences_for_six_links() {
    check_many::<6>(3);
}

/// The gradients of (λ, φ, θ) with respect to the vectored force (the inverse of eq. 51–53,
/// `wrench::thrust_gradients`, which the allocation's blocks use through the chain rule) match
/// central differences of `vectored_force_to_thrust` over 500 random forces away from the
/// singular roll axis; forces on it are refused.
#[test]
fn thrust_gradients_match_central_differences() {
    use aerolink_core::multilink::wrench::{thrust_gradients, vectored_force_to_thrust};
    let mut rng = Rng(17);
    let mut worst: f64 = 0.0;
    for _ in 0..500 {
        let f = Vector3::new(
            rng.uniform(-20.0, 20.0),
            rng.uniform(-20.0, 20.0),
            rng.uniform(1.0, 30.0),
        );
        let (gl, gp, gt) = thrust_gradients(&f).expect("regular force");
        for k in 0..3 {
            let mut e = Vector3::zeros();
            e[k] = STEP;
            let (l1, p1, t1) = vectored_force_to_thrust(&(f + e));
            let (l0, p0, t0) = vectored_force_to_thrust(&(f - e));
            for (analytic, numeric) in [
                (gl[k], (l1 - l0) / (2.0 * STEP)),
                (gp[k], (p1 - p0) / (2.0 * STEP)),
                (gt[k], (t1 - t0) / (2.0 * STEP)),
            ] {
                worst = worst.max((analytic - numeric).abs());
            }
        }
    }
    assert!(worst < 1e-7, "{worst}");
    assert!(thrust_gradients(&Vector3::new(5.0, 0.0, 0.0)).is_none());
    assert!(thrust_gradients(&Vector3::zeros()).is_none());
}
