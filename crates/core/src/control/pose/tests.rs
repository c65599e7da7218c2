//! Compiled only under #[cfg(test)] (declared `#[cfg(test)] mod tests;` in the parent module).
//! Each test pins one property of eq. 23–30 / 40–44 against an independent computation: the
//! hover wrench written out by hand, Lee's e_R against a quaternion formula, the D terms
//! computed by hand, the anti-windup bound, and a closed-loop rigid-body simulation.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]

use super::*;
use crate::math::{axis_rotation, rpy_rotation};
use nalgebra::{Quaternion, UnitQuaternion};

const M: f64 = 8.0155;
const G: f64 = 9.80665;

fn inertia() -> Matrix3<f64> {
    // The quad in its square form (data/dragon_quad.json, derived_by_us).
    Matrix3::new(
        0.30161, -0.01489, -0.00126, -0.01489, 0.30044, -0.00142, -0.00126, -0.00142, 0.58353,
    )
}

fn split(w: &Vector6<f64>) -> (Vector3<f64>, Vector3<f64>) {
    (
        Vector3::new(w[0], w[1], w[2]),
        Vector3::new(w[3], w[4], w[5]),
    )
}

#[test]
fn hover_at_the_setpoint_gives_gravity_compensation_and_the_gyroscopic_torque() {
    let r = rpy_rotation(0.2, -0.3, 0.5);
    let omega = Vector3::new(0.1, -0.2, 0.3);
    let state = RigidState {
        position: Vector3::new(1.0, -2.0, 3.0),
        velocity: Vector3::new(0.4, 0.1, -0.2),
        attitude: r,
        angular_velocity: omega,
    };
    let sp = PoseSetpoint {
        position: state.position,
        velocity: state.velocity,
        attitude: r,
        angular_velocity: omega,
        ..PoseSetpoint::default()
    };
    let i = inertia();
    // Independent: Rᵀ e_z is the third row of R; ω × Iω written out component-wise.
    let f_expected = Vector3::new(r[(2, 0)], r[(2, 1)], r[(2, 2)]) * (M * G);
    let l = i * omega;
    let gyro = Vector3::new(
        omega.y * l.z - omega.z * l.y,
        omega.z * l.x - omega.x * l.z,
        omega.x * l.y - omega.y * l.x,
    );
    let mut conv = PoseController::new(PoseGains::default(), ControlMode::Conventional).unwrap();
    let w = conv.update(M, &i, G, &state, &sp, 0.025).unwrap();
    let (f, tau) = split(&w.full);
    assert!((f - f_expected).norm() < 1e-12);
    assert!((tau - gyro).norm() < 1e-12);
    assert_eq!(w.full, w.truncated);
    assert!(!w.saturated);

    // Splitted: same full wrench; the truncated torque drops ω × Iω.
    let mut spl = PoseController::new(PoseGains::default(), ControlMode::Splitted).unwrap();
    let w = spl.update(M, &i, G, &state, &sp, 0.025).unwrap();
    let (f, tau) = split(&w.full);
    assert!((f - f_expected).norm() < 1e-12);
    assert!((tau - gyro).norm() < 1e-12);
    let (f_tr, tau_tr) = split(&w.truncated);
    assert!((f_tr - f_expected).norm() < 1e-12);
    assert!(tau_tr.norm() < 1e-12);

    // Static hover (ω = 0): truncated = full (Sec. 3.2).
    let state0 = RigidState {
        angular_velocity: Vector3::zeros(),
        ..state
    };
    let sp0 = PoseSetpoint {
        angular_velocity: Vector3::zeros(),
        ..sp
    };
    let w = spl.update(M, &i, G, &state0, &sp0, 0.025).unwrap();
    assert!((w.full - w.truncated).norm() < 1e-12);
    assert_eq!(spl.position_integral(), Vector3::zeros());
    assert_eq!(spl.attitude_integral(), Vector3::zeros());
}

/// Lee's e_R from a quaternion: for R_des⁻¹R = Exp(α a), q = (cos α/2, sin α/2 a) and
/// sin α a = 2 q_w q_v.
fn e_r_from_quaternion(r: &Matrix3<f64>, r_des: &Matrix3<f64>) -> Vector3<f64> {
    let q = UnitQuaternion::from_matrix(&(r_des.transpose() * r));
    let q: &Quaternion<f64> = q.as_ref();
    q.imag() * (2.0 * q.w)
}

#[test]
fn attitude_error_is_sin_angle_times_axis_and_matches_the_quaternion_formula() {
    let axes = [
        Vector3::new(1.0, 0.0, 0.0),
        Vector3::new(0.0, 1.0, 0.0),
        Vector3::new(0.0, 0.0, 1.0),
        Vector3::new(1.0, 2.0, -3.0).normalize(),
        Vector3::new(-0.3, 0.4, 0.5).normalize(),
    ];
    let r_des_list = [Matrix3::identity(), rpy_rotation(0.7, -0.4, 2.0)];
    for a in axes {
        for &alpha in &[1e-4, 0.01, 0.1, 0.5, 1.0, 2.5, -0.8] {
            // R_des = I: e_R = sin α a.
            let r = axis_rotation(&a, alpha);
            let e = attitude_error(&r, &Matrix3::identity());
            assert!(
                (e - a * alpha.sin()).norm() < 1e-14,
                "axis {a:?} alpha {alpha}"
            );
            // General R_des, R = R_des Exp(α a): the quaternion formula.
            for r_des in &r_des_list {
                let r = r_des * axis_rotation(&a, alpha);
                let e = attitude_error(&r, r_des);
                assert!((e - e_r_from_quaternion(&r, r_des)).norm() < 1e-12);
                assert!((e - a * alpha.sin()).norm() < 1e-12);
            }
            // Small rotations: e_R equals the rotation vector (log map) to O(α³).
            if alpha.abs() <= 0.01 {
                let log = UnitQuaternion::from_matrix(&r).scaled_axis();
                assert!((e - log).norm() <= alpha.abs().powi(3) / 6.0 + 1e-15);
            }
        }
    }
    // e_ω = ω − Rᵀ R_des ω_des (Lee): zero when the body spins as desired.
    let r_des = rpy_rotation(0.1, 0.2, 0.3);
    let r = rpy_rotation(-0.2, 0.1, 0.5);
    let w_des = Vector3::new(0.3, -0.1, 0.2);
    let w = r.transpose() * r_des * w_des;
    assert!(angular_velocity_error(&r, &w, &r_des, &w_des).norm() < 1e-15);
    let e = angular_velocity_error(&r, &(w + Vector3::x()), &r_des, &w_des);
    assert!((e - Vector3::x()).norm() < 1e-15);
}

#[test]
fn splitted_full_equals_conventional_and_the_difference_is_the_d_terms() {
    let i = inertia();
    let r = rpy_rotation(0.05, -0.08, 0.3);
    let r_des = rpy_rotation(0.0, 0.02, 0.25);
    let state = RigidState {
        position: Vector3::new(0.1, -0.05, 0.95),
        velocity: Vector3::new(0.2, -0.1, 0.05),
        attitude: r,
        angular_velocity: Vector3::new(0.1, 0.2, -0.15),
    };
    let sp = PoseSetpoint {
        position: Vector3::new(0.0, 0.0, 1.0),
        velocity: Vector3::new(0.05, 0.0, 0.0),
        attitude: r_des,
        angular_velocity: Vector3::new(0.0, 0.0, 0.1),
        external_force_world: Vector3::new(1.0, -2.0, 0.5),
        external_torque_cog: Vector3::new(0.1, 0.2, -0.3),
    };
    let mut conv = PoseController::new(PoseGains::default(), ControlMode::Conventional).unwrap();
    let mut spl = PoseController::new(PoseGains::default(), ControlMode::Splitted).unwrap();
    for _ in 0..5 {
        let wc = conv.update(M, &i, G, &state, &sp, 0.025).unwrap();
        let ws = spl.update(M, &i, G, &state, &sp, 0.025).unwrap();
        assert!(!wc.saturated && !ws.saturated);
        assert!((wc.full - ws.full).norm() < 1e-12);
        assert_eq!(wc.full, wc.truncated);
        // By hand: D terms and ω × Iω.
        let kfd = Matrix3::from_diagonal(&Vector3::new(4.0, 4.0, 2.8));
        let f_d = r.transpose() * (kfd * (sp.velocity - state.velocity)) * M;
        let e_omega = state.angular_velocity - r.transpose() * r_des * sp.angular_velocity;
        let w = state.angular_velocity;
        let tau_d = i * (e_omega * -5.0) + w.cross(&(i * w));
        let (df, dtau) = split(&(ws.full - ws.truncated));
        assert!((df - f_d).norm() < 1e-10, "{df} vs {f_d}");
        assert!((dtau - tau_d).norm() < 1e-10, "{dtau} vs {tau_d}");
        assert!((ws.external_force_cog - r.transpose() * sp.external_force_world).norm() < 1e-12);
    }
}

#[test]
fn integral_stays_within_its_limit_and_recovers_when_the_error_reverses() {
    let i = inertia();
    let dt = 0.025;
    let mut c = PoseController::new(PoseGains::default(), ControlMode::Splitted).unwrap();
    // z: 0.1 m error; P = 0.28 m/s², so the sum (≤ 20.28) never reaches limit_sum = 28 and the
    // integral clamp |K_i ∫e| ≤ limit_i = 20 is what stops the windup.
    let state = RigidState::default();
    let mut sp = PoseSetpoint {
        position: Vector3::new(0.0, 0.0, 0.1),
        ..PoseSetpoint::default()
    };
    let bound = 20.0 / 1.2;
    let mut max_seen: f64 = 0.0;
    for _ in 0..8000 {
        c.update(M, &i, G, &state, &sp, dt).unwrap();
        max_seen = max_seen.max(c.position_integral().z);
    }
    assert!(max_seen <= bound * (1.0 + 1e-12));
    assert!((c.position_integral().z - bound).abs() < 1e-9);
    let w = c.update(M, &i, G, &state, &sp, dt).unwrap();
    assert!(w.saturated_axes[2] && !w.saturated_axes[0]);
    // The output at the clamp: thrust = m (g + 0.28 + 20).
    assert!((w.full[2] - M * (G + 0.28 + 20.0)).abs() < 1e-9);
    // Reverse the error: the integral decreases at once, 0.1 m × 10 s later it is bound − 1.
    sp.position.z = -0.1;
    for _ in 0..400 {
        c.update(M, &i, G, &state, &sp, dt).unwrap();
    }
    assert!((c.position_integral().z - (bound - 1.0)).abs() < 1e-9);

    // x: a 5 m error makes P = 18 → limit_p = 10 = limit_sum: the output is saturated in the
    // direction of the error, so the integral is not integrated at all.
    let mut c = PoseController::new(PoseGains::default(), ControlMode::Conventional).unwrap();
    sp.position = Vector3::new(5.0, 0.0, 0.0);
    for _ in 0..1000 {
        let w = c.update(M, &i, G, &state, &sp, dt).unwrap();
        assert!(w.saturated && w.saturated_axes[0]);
        assert!((w.full[0] - M * 10.0).abs() < 1e-9);
    }
    assert_eq!(c.position_integral().x, 0.0);
    // Reverse: integration resumes immediately.
    sp.position = Vector3::new(-0.05, 0.0, 0.0);
    c.update(M, &i, G, &state, &sp, dt).unwrap();
    assert!((c.position_integral().x - (-0.05 * dt)).abs() < 1e-15);

    // Yaw: the error entering P is clamped to limit_err_p = 0.4 rad.
    let mut c = PoseController::new(PoseGains::default(), ControlMode::Splitted).unwrap();
    let sp = PoseSetpoint {
        attitude: crate::math::rot_z(1.0),
        ..PoseSetpoint::default()
    };
    let w = c.update(M, &i, G, &state, &sp, dt).unwrap();
    // τ_tr = I (10·0.4 + 0.1·0.4·dt) e_z (e_R = −sin(1) e_z, paper sign +).
    let alpha = Vector3::new(0.0, 0.0, 10.0 * 0.4 + 0.1 * 0.4 * dt);
    let (_, tau_tr) = split(&w.truncated);
    assert!((tau_tr - i * alpha).norm() < 1e-12);
    assert!(w.saturated_axes[5]);
}

#[test]
fn held_integrators_shrink_but_do_not_grow() {
    let i = inertia();
    let dt = 0.025;
    let state = RigidState::default();
    let up = PoseSetpoint {
        position: Vector3::new(0.0, 0.0, 0.1),
        attitude: crate::math::rot_x(0.05),
        ..PoseSetpoint::default()
    };
    let down = PoseSetpoint {
        position: Vector3::new(0.0, 0.0, -0.1),
        attitude: crate::math::rot_x(-0.05),
        ..PoseSetpoint::default()
    };
    // Held from zero: nothing is integrated, in either direction.
    let mut c = PoseController::new(PoseGains::default(), ControlMode::Splitted).unwrap();
    c.hold_integral_growth(true);
    for sp in [&up, &down] {
        for _ in 0..40 {
            c.update(M, &i, G, &state, sp, dt).unwrap();
        }
        assert_eq!(c.position_integral(), Vector3::zeros());
        assert_eq!(c.attitude_integral(), Vector3::zeros());
    }
    // Built up without the hold: 40 steps of 0.1 m give ∫e = 40 · 0.1 · dt.
    c.hold_integral_growth(false);
    for _ in 0..40 {
        c.update(M, &i, G, &state, &up, dt).unwrap();
    }
    let built = 40.0 * 0.1 * dt;
    assert!((c.position_integral().z - built).abs() < 1e-12);
    let position_built = c.position_integral().z;
    let attitude_built = c.attitude_integral().x;
    assert!(attitude_built.abs() > 0.0);
    // Held, an error that would grow it leaves it where it is ...
    c.hold_integral_growth(true);
    for _ in 0..40 {
        c.update(M, &i, G, &state, &up, dt).unwrap();
    }
    assert_eq!(c.position_integral().z, position_built);
    assert_eq!(c.attitude_integral().x, attitude_built);
    // ... and an error that shrinks it is integrated as without the hold.
    for _ in 0..10 {
        c.update(M, &i, G, &state, &down, dt).unwrap();
    }
    assert!((c.position_integral().z - (built - 10.0 * 0.1 * dt)).abs() < 1e-12);
    assert!(c.attitude_integral().x.abs() < attitude_built.abs());
    // Held, it does not pass zero: 0.075 m s are left, and a 1 m error the other way takes off
    // 0.025 m s a step (0.05, 0.025, then about zero or past it): it stops at zero and stays.
    let far_down = PoseSetpoint {
        position: Vector3::new(0.0, 0.0, -1.0),
        attitude: crate::math::rot_x(-1.0),
        ..PoseSetpoint::default()
    };
    let (mut z, mut x) = (c.position_integral().z, c.attitude_integral().x);
    for k in 0..6 {
        let w = c.update(M, &i, G, &state, &far_down, dt).unwrap();
        let (z_now, x_now) = (c.position_integral().z, c.attitude_integral().x);
        assert!((0.0..=z).contains(&z_now), "step {k}: {z} → {z_now}");
        assert!(
            x_now * attitude_built >= 0.0 && x_now.abs() <= x.abs(),
            "{x} → {x_now}"
        );
        if k < 2 {
            assert!((z_now - (z - dt)).abs() < 1e-12, "step {k}: {z_now}");
        }
        (z, x) = (z_now, x_now);
        // The hold itself clips nothing: z is within all its limits here.
        assert!(!w.saturated_axes[2]);
    }
    assert_eq!(z, 0.0);
    assert_eq!(x, 0.0);
    // At the setpoint, held: nothing moves and nothing is reported saturated.
    let w = c
        .update(M, &i, G, &state, &PoseSetpoint::default(), dt)
        .unwrap();
    assert!(!w.saturated, "{:?}", w.saturated_axes);
}

/// Rigid body: m r̈ = R f − m g e_z, I ω̇ = τ − ω × Iω, q̇ = ½ q ⊗ (0, ω).
#[derive(Clone, Copy)]
struct Body {
    r: Vector3<f64>,
    v: Vector3<f64>,
    q: Quaternion<f64>,
    w: Vector3<f64>,
}

fn deriv(b: &Body, f: &Vector3<f64>, tau: &Vector3<f64>, i: &Matrix3<f64>) -> Body {
    let rot = UnitQuaternion::from_quaternion(b.q)
        .to_rotation_matrix()
        .into_inner();
    let acc = rot * f / M - Vector3::new(0.0, 0.0, G);
    let wdot = i.try_inverse().unwrap() * (tau - b.w.cross(&(i * b.w)));
    let qdot = b.q * Quaternion::from_imag(b.w) * 0.5;
    Body {
        r: b.v,
        v: acc,
        q: qdot,
        w: wdot,
    }
}

fn axpy(b: &Body, k: &Body, h: f64) -> Body {
    Body {
        r: b.r + k.r * h,
        v: b.v + k.v * h,
        q: b.q + k.q * h,
        w: b.w + k.w * h,
    }
}

fn rk4(b: &Body, f: &Vector3<f64>, tau: &Vector3<f64>, i: &Matrix3<f64>, h: f64) -> Body {
    let k1 = deriv(b, f, tau, i);
    let k2 = deriv(&axpy(b, &k1, h / 2.0), f, tau, i);
    let k3 = deriv(&axpy(b, &k2, h / 2.0), f, tau, i);
    let k4 = deriv(&axpy(b, &k3, h), f, tau, i);
    let mut out = Body {
        r: b.r + (k1.r + k2.r * 2.0 + k3.r * 2.0 + k4.r) * (h / 6.0),
        v: b.v + (k1.v + k2.v * 2.0 + k3.v * 2.0 + k4.v) * (h / 6.0),
        q: b.q + (k1.q + k2.q * 2.0 + k3.q * 2.0 + k4.q) * (h / 6.0),
        w: b.w + (k1.w + k2.w * 2.0 + k3.w * 2.0 + k4.w) * (h / 6.0),
    };
    out.q = out.q.normalize();
    out
}

/// Runs the closed loop (plant RK4 at 1 kHz, controller at 40 Hz, zero-order hold) from a
/// 0.3 m / 0.2 rad pose error and returns (‖e_r‖, ‖e_R‖) at each whole second.
fn closed_loop(gains: PoseGains, mode: ControlMode, seconds: usize) -> std::vec::Vec<(f64, f64)> {
    let i = inertia();
    let sp = PoseSetpoint {
        position: Vector3::new(0.0, 0.0, 1.0),
        attitude: crate::math::rot_z(0.3),
        ..PoseSetpoint::default()
    };
    let axis = Vector3::new(1.0, 2.0, 3.0).normalize();
    let r0 = sp.attitude * axis_rotation(&axis, 0.2);
    let mut b = Body {
        r: sp.position + Vector3::new(1.0, -1.0, 1.0).normalize() * 0.3,
        v: Vector3::zeros(),
        q: *UnitQuaternion::from_matrix(&r0).as_ref(),
        w: Vector3::zeros(),
    };
    let mut c = PoseController::new(gains, mode).unwrap();
    let mut out = std::vec::Vec::new();
    let (mut f, mut tau) = (Vector3::zeros(), Vector3::zeros());
    for k in 0..=seconds * 1000 {
        let rot = UnitQuaternion::from_quaternion(b.q)
            .to_rotation_matrix()
            .into_inner();
        if k % 1000 == 0 {
            out.push((
                (sp.position - b.r).norm(),
                attitude_error(&rot, &sp.attitude).norm(),
            ));
        }
        if k % 25 == 0 {
            let state = RigidState {
                position: b.r,
                velocity: b.v,
                attitude: rot,
                angular_velocity: b.w,
            };
            let w = c.update(M, &i, G, &state, &sp, 0.025).unwrap();
            (f, tau) = split(&w.full);
        }
        b = rk4(&b, &f, &tau, &i, 1e-3);
    }
    out
}

/// With Table 2 gains the I terms add one slow real closed-loop pole per axis near
/// −K_i/K_p (x, y: −0.0083 1/s; roll, pitch: −0.02 1/s; yaw: −0.01 1/s), so after 20 s a
/// millimetre-level error is left that decays over minutes. The test therefore checks:
/// the PD loop (K_i = 0) is below 1e-3 after 20 s; with Table 2 gains the fast transient is
/// gone after 20 s (only the slow mode, monotonically decaying, is left) and the errors are
/// below 1e-3 after 150 s. The plant is driven by the full wrench, which does not depend on
/// the mode: both modes must give the same trajectory (checked over 20 s; the 150 s run is
/// done once, in the splitted mode, to keep the debug-build test short).
#[test]
fn closed_loop_converges_from_a_pose_error_in_both_modes() {
    let pd = PoseGains {
        kf_i: Vector3::zeros(),
        ktau_i: Vector3::zeros(),
        ..PoseGains::default()
    };
    let conv = closed_loop(pd, ControlMode::Conventional, 20);
    let spl = closed_loop(pd, ControlMode::Splitted, 20);
    assert_eq!(conv, spl);
    let (er0, eatt0) = spl[0];
    assert!((er0 - 0.3).abs() < 1e-12 && (eatt0 - 0.2f64.sin()).abs() < 1e-12);
    let (er, eatt) = spl[20];
    std::println!("PD at 20 s: e_r {er}, e_R {eatt}");
    assert!(er < 1e-3 && eatt < 1e-3, "PD: e_r {er}, e_R {eatt}");

    let conv = closed_loop(PoseGains::default(), ControlMode::Conventional, 20);
    let spl = closed_loop(PoseGains::default(), ControlMode::Splitted, 150);
    assert_eq!(conv[..], spl[..=20]);
    let (er, eatt) = spl[20];
    assert!(er < 5e-3 && eatt < 2e-3, "20 s: e_r {er}, e_R {eatt}");
    for pair in spl[20..].windows(2) {
        assert!(
            pair[1].0 < pair[0].0 && pair[1].1 < pair[0].1,
            "not monotone: {pair:?}"
        );
    }
    let (er, eatt) = spl[150];
    assert!(er < 1e-3 && eatt < 1e-3, "150 s: e_r {er}, e_R {eatt}");
    std::println!("Table 2 gains: 20 s {:?}, 150 s {:?}", spl[20], spl[150]);
}

#[test]
fn bad_input_is_refused_without_touching_the_integrators() {
    let i = inertia();
    let mut c = PoseController::default();
    let ok_state = RigidState::default();
    let ok_sp = PoseSetpoint {
        position: Vector3::new(0.1, 0.0, 0.0),
        ..PoseSetpoint::default()
    };
    c.update(M, &i, G, &ok_state, &ok_sp, 0.025).unwrap();
    let before = (c.position_integral(), c.attitude_integral());

    let mut s = ok_state;
    s.velocity.y = f64::NAN;
    assert!(matches!(
        c.update(M, &i, G, &s, &ok_sp, 0.025),
        Err(Error::NonFinite {
            what: "state velocity",
            index: 1
        })
    ));
    let mut s = ok_state;
    s.attitude[(1, 2)] = f64::INFINITY;
    assert!(matches!(
        c.update(M, &i, G, &s, &ok_sp, 0.025),
        Err(Error::NonFinite {
            what: "state attitude",
            ..
        })
    ));
    let mut s = ok_state;
    s.attitude *= 2.0;
    assert!(matches!(
        c.update(M, &i, G, &s, &ok_sp, 0.025),
        Err(Error::InvalidParameter { index: 0, .. })
    ));
    let mut sp = ok_sp;
    sp.external_torque_cog.z = f64::NAN;
    assert!(matches!(
        c.update(M, &i, G, &ok_state, &sp, 0.025),
        Err(Error::NonFinite {
            what: "setpoint external torque (CoG)",
            index: 2
        })
    ));
    let mut sp = ok_sp;
    sp.position.x = f64::NAN;
    assert!(matches!(
        c.update(M, &i, G, &ok_state, &sp, 0.025),
        Err(Error::NonFinite {
            what: "setpoint position",
            index: 0
        })
    ));
    assert!(matches!(
        c.update(M, &i, G, &ok_state, &ok_sp, 0.0),
        Err(Error::InvalidParameter {
            what: "dt: must be > 0",
            ..
        })
    ));
    assert!(matches!(
        c.update(M, &i, G, &ok_state, &ok_sp, f64::NAN),
        Err(Error::NonFinite { what: "dt", .. })
    ));
    assert!(matches!(
        c.update(0.0, &i, G, &ok_state, &ok_sp, 0.025),
        Err(Error::InvalidParameter {
            what: "mass m_Σ: must be > 0",
            ..
        })
    ));
    assert!(matches!(
        c.update(M, &i, -1.0, &ok_state, &ok_sp, 0.025),
        Err(Error::InvalidParameter { .. })
    ));
    let singular = Matrix3::from_diagonal(&Vector3::new(0.3, 0.3, 0.0));
    assert!(matches!(
        c.update(M, &singular, G, &ok_state, &ok_sp, 0.025),
        Err(Error::InvalidParameter { index: 1, .. })
    ));
    let asym = inertia() + Matrix3::new(0.0, 0.1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    assert!(matches!(
        c.update(M, &asym, G, &ok_state, &ok_sp, 0.025),
        Err(Error::InvalidParameter { index: 0, .. })
    ));
    assert_eq!((c.position_integral(), c.attitude_integral()), before);

    let mut gains = PoseGains::default();
    gains.kf_p.y = -1.0;
    assert!(PoseController::new(gains, ControlMode::Splitted).is_err());
    let mut gains = PoseGains::default();
    gains.attitude_limits.sum.z = f64::NAN;
    assert!(c.set_gains(gains).is_err());
}
