//! The momentum observer of eq. 103–104 follows a step external wrench as the first-order
//! response `1 − exp(−K_w (t − t0))` per axis (time to 63.2 % within 5 % of 1/K_w, steady state
//! to 1e-6 relative) against a rigid-body RK4 integration of eq. 19–20 written here; the mass
//! estimate of eq. 105 / Alg. 2 of a 0.32 kg object hung at the CoG is within 1 %; the grasp
//! internal wrench of eq. 93 satisfies eq. 70–71 and equals an independent null-space
//! least-squares solve of eq. 92.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic,
    clippy::std_instead_of_core
)]

use aerolink_core::control::grasp::{contact_joint_torque, internal_wrench, GraspWeights};
use aerolink_core::control::observer::{
    ExternalWrenchObserver, MassEstimator, MassEstimatorConfig, ObserverConfig,
};
use aerolink_core::control::pose::RigidState;
use aerolink_core::multilink::quad::{LINK_LENGTH, NORMAL_FORM, STANDARD_GRAVITY};
use aerolink_core::multilink::{JointAngles, Kinematics, DRAGON_QUAD};
use nalgebra::{DMatrix, DVector, Matrix3, SMatrix, SVector, Vector3, Vector6};

const G: f64 = STANDARD_GRAVITY;

fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

fn quad_kinematics() -> Kinematics<4> {
    let q = JointAngles::<4>::from_slice(&NORMAL_FORM).unwrap();
    Kinematics::compute(&DRAGON_QUAD, &q, &[0.0; 4], &[0.0; 4]).unwrap()
}

#[derive(Clone, Copy)]
struct Body {
    r: Vector3<f64>,
    v: Vector3<f64>,
    rot: Matrix3<f64>,
    w: Vector3<f64>,
}

/// Time derivative of eq. 19–20 with the wrench (CoG-frame f, τ) and the external wrench
/// (world-frame force, CoG-frame torque).
#[allow(clippy::too_many_arguments)]
fn deriv(
    b: &Body,
    m: f64,
    inertia: &Matrix3<f64>,
    inv: &Matrix3<f64>,
    f: &Vector3<f64>,
    tau: &Vector3<f64>,
    f_ext: &Vector3<f64>,
    tau_ext: &Vector3<f64>,
) -> Body {
    Body {
        r: b.v,
        v: (b.rot * f + f_ext) / m - Vector3::new(0.0, 0.0, G),
        rot: b.rot * skew(&b.w),
        w: inv * (tau + tau_ext - b.w.cross(&(inertia * b.w))),
    }
}

fn axpy(b: &Body, d: &Body, h: f64) -> Body {
    Body {
        r: b.r + d.r * h,
        v: b.v + d.v * h,
        rot: b.rot + d.rot * h,
        w: b.w + d.w * h,
    }
}

#[allow(clippy::too_many_arguments)]
fn rk4(
    b: &Body,
    m: f64,
    inertia: &Matrix3<f64>,
    f: &Vector3<f64>,
    tau: &Vector3<f64>,
    f_ext: &Vector3<f64>,
    tau_ext: &Vector3<f64>,
    h: f64,
) -> Body {
    let inv = inertia.try_inverse().unwrap();
    let d = |x: &Body| deriv(x, m, inertia, &inv, f, tau, f_ext, tau_ext);
    let k1 = d(b);
    let k2 = d(&axpy(b, &k1, h / 2.0));
    let k3 = d(&axpy(b, &k2, h / 2.0));
    let k4 = d(&axpy(b, &k3, h));
    Body {
        r: b.r + (k1.r + k2.r * 2.0 + k3.r * 2.0 + k4.r) * (h / 6.0),
        v: b.v + (k1.v + k2.v * 2.0 + k3.v * 2.0 + k4.v) * (h / 6.0),
        rot: b.rot + (k1.rot + k2.rot * 2.0 + k3.rot * 2.0 + k4.rot) * (h / 6.0),
        w: b.w + (k1.w + k2.w * 2.0 + k3.w * 2.0 + k4.w) * (h / 6.0),
    }
}

fn state(b: &Body) -> RigidState {
    RigidState {
        position: b.r,
        velocity: b.v,
        attitude: b.rot,
        angular_velocity: b.w,
    }
}

/// Controller of the simulated flight: PD on position with weight feed-forward, damping on ω,
/// plus a constant offset, held over one control period (zero-order hold).
fn control(b: &Body, m: f64, inertia: &Matrix3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let f_world = Vector3::new(0.0, 0.0, m * G) - b.v * (3.0 * m) - b.r * (2.0 * m);
    let f = b.rot.transpose() * f_world + Vector3::new(0.4, -0.2, 0.3);
    let tau = -(inertia * b.w) * 0.8 + Vector3::new(0.02, 0.01, -0.03);
    (f, tau)
}

#[test]
fn observer_follows_a_step_external_wrench_with_time_constant_one_over_k() {
    // 1 kHz, and the robot's 40 Hz control rate with 1 ms RK4 substeps for the truth.
    // Tolerances on the whole-curve deviation and the pre-step estimate, relative to the step:
    // at 40 Hz the held wrench and the body's transient (ω̇, v̇ within a step) cost ~1e-3; and on
    // the steady state (the body keeps turning at ~1 rad/s).
    step_response(1e-3, 1, 1e-4, 1e-6);
    step_response(0.025, 25, 2e-3, 1e-5);
}

fn step_response(dt: f64, substeps: usize, curve_tol: f64, steady_tol: f64) {
    println!("observer period {dt} s");
    let kin = quad_kinematics();
    let m = kin.total_mass;
    let inertia = kin.inertia;
    let config = ObserverConfig::default();
    let mut obs = ExternalWrenchObserver::new(config).unwrap();
    let k0 = (1.0 / dt).round() as usize; // step at t0 = 1 s
    let steps = (10.0 / dt).round() as usize;
    let f_ext = Vector3::new(1.5, -2.0, -3.1);
    let tau_ext = Vector3::new(0.3, -0.2, 0.25);
    let w_ext = Vector6::new(f_ext.x, f_ext.y, f_ext.z, tau_ext.x, tau_ext.y, tau_ext.z);
    let mut body = Body {
        r: Vector3::new(0.1, -0.05, 0.0),
        v: Vector3::new(0.05, 0.0, -0.02),
        rot: Matrix3::identity(),
        w: Vector3::new(0.2, -0.1, 0.3),
    };
    let mut held = Vector6::zeros();
    let mut history = Vec::with_capacity(steps + 1);
    for k in 0..=steps {
        let est = obs
            .update(m, &inertia, &state(&body), &held, G, dt)
            .unwrap();
        history.push(est);
        let (f, tau) = control(&body, m, &inertia);
        held = Vector6::new(f.x, f.y, f.z, tau.x, tau.y, tau.z);
        let (fe, te) = if k >= k0 {
            (f_ext, tau_ext)
        } else {
            (Vector3::zeros(), Vector3::zeros())
        };
        for _ in 0..substeps {
            body = rk4(&body, m, &inertia, &f, &tau, &fe, &te, dt / substeps as f64);
        }
    }
    let threshold = 1.0 - (-1.0_f64).exp();
    for axis in 0..6 {
        let k_w = config.gain[axis];
        let target = w_ext[axis];
        // Before the step: no external wrench.
        let before = history[..=k0]
            .iter()
            .map(|e| e[axis].abs())
            .fold(0.0, f64::max);
        // Time of crossing 63.2 %, interpolated linearly between samples.
        let frac = |k: usize| history[k][axis] / target;
        let kc = (k0..steps).find(|&k| frac(k + 1) >= threshold).unwrap();
        let t63 = (kc - k0) as f64 * dt + dt * (threshold - frac(kc)) / (frac(kc + 1) - frac(kc));
        let tc_err = (t63 * k_w - 1.0).abs();
        // Whole curve against 1 − exp(−K (t − t0)).
        let curve = (k0..=steps)
            .map(|k| {
                let t = (k - k0) as f64 * dt;
                (history[k][axis] - target * (1.0 - (-k_w * t).exp())).abs() / target.abs()
            })
            .fold(0.0, f64::max);
        let steady = (history[steps][axis] - target).abs() / target.abs();
        println!(
            "axis {axis}: K_w {k_w}, t63 {t63:.6} s (1/K {:.6} s, rel err {tc_err:.2e}), \
             max curve dev {curve:.2e}, steady-state rel err {steady:.2e}, pre-step max {before:.2e}",
            1.0 / k_w
        );
        assert!(tc_err < 0.05, "axis {axis}: time constant off by {tc_err}");
        assert!(
            steady < steady_tol,
            "axis {axis}: steady state off by {steady}"
        );
        assert!(
            curve < curve_tol,
            "axis {axis}: response deviates by {curve}"
        );
        assert!(
            before < curve_tol * target.abs(),
            "axis {axis}: pre-step {before}"
        );
    }
}

#[test]
fn mass_of_a_hung_object_is_estimated_within_one_percent() {
    let kin = quad_kinematics();
    let m = kin.total_mass;
    let inertia = kin.inertia;
    let m_obj = 0.32;
    let mut obs = ExternalWrenchObserver::new(ObserverConfig::default()).unwrap();
    let mut est = MassEstimator::new(MassEstimatorConfig {
        window: 1.0,
        gravity: G,
    })
    .unwrap();
    let period = 0.025; // 40 Hz control and observer
    let substeps = 25;
    let contact = 20; // t = 0.5 s
    let mut body = Body {
        r: Vector3::zeros(),
        v: Vector3::zeros(),
        rot: Matrix3::identity(),
        w: Vector3::new(0.01, -0.02, 0.015),
    };
    let mut held = Vector6::zeros();
    let mut result = None;
    for k in 0..200 {
        let t = k as f64 * period;
        let e = obs
            .update(m, &inertia, &state(&body), &held, G, period)
            .unwrap();
        if k == contact {
            est.start(t).unwrap();
        }
        if let Some(r) = est.update(t, e[2], 0.0).unwrap() {
            result = Some((r, t));
            break;
        }
        let (f, tau) = control(&body, m, &inertia);
        held = Vector6::new(f.x, f.y, f.z, tau.x, tau.y, tau.z);
        // The object hangs from the CoG: a world-frame force −m_obj g from contact on.
        let fe = if k >= contact {
            Vector3::new(0.0, 0.0, -m_obj * G)
        } else {
            Vector3::zeros()
        };
        for _ in 0..substeps {
            body = rk4(
                &body,
                m,
                &inertia,
                &f,
                &tau,
                &fe,
                &Vector3::zeros(),
                period / substeps as f64,
            );
        }
    }
    let (m_hat, t_done) = result.unwrap();
    let rel = (m_hat - m_obj) / m_obj;
    let expected = m_obj * (1.0 - (-5.0_f64).exp());
    println!(
        "m_hat {m_hat:.6} kg at t {t_done:.3} s (true {m_obj}), rel err {rel:.3e}, \
         first-order prediction {expected:.6} kg"
    );
    assert!(rel.abs() < 0.01);
    assert!((m_hat - expected).abs() < 1e-4 * m_obj);
}

/// Alg. 2 in closed loop: the object (0.32 kg, grasped at the CoG, so I_Σ and the CoG do not
/// change) becomes part of the body at contact; whenever the running maximum grows, the
/// observer's and the controller's model mass are raised to it (`mass_in_model`).
#[test]
fn mass_estimate_with_the_model_updated_during_the_window_alg2() {
    let kin = quad_kinematics();
    let m = kin.total_mass;
    let inertia = kin.inertia;
    let m_obj = 0.32;
    let mut obs = ExternalWrenchObserver::new(ObserverConfig::default()).unwrap();
    let mut est = MassEstimator::new(MassEstimatorConfig::default()).unwrap();
    let period = 0.025;
    let substeps = 25;
    let contact = 20;
    let mut body = Body {
        r: Vector3::zeros(),
        v: Vector3::zeros(),
        rot: Matrix3::identity(),
        w: Vector3::new(0.01, -0.02, 0.015),
    };
    let mut held = Vector6::zeros();
    let mut in_model = 0.0;
    let mut result = None;
    for k in 0..200 {
        let t = k as f64 * period;
        let e = obs
            .update(m + in_model, &inertia, &state(&body), &held, G, period)
            .unwrap();
        if k == contact {
            est.start(t).unwrap();
        }
        if let Some(r) = est.update(t, e[2], in_model).unwrap() {
            result = Some(r);
            break;
        }
        in_model = est.running_max();
        let (f, tau) = control(&body, m + in_model, &inertia);
        held = Vector6::new(f.x, f.y, f.z, tau.x, tau.y, tau.z);
        let m_true = if k >= contact { m + m_obj } else { m };
        for _ in 0..substeps {
            body = rk4(
                &body,
                m_true,
                &inertia,
                &f,
                &tau,
                &Vector3::zeros(),
                &Vector3::zeros(),
                period / substeps as f64,
            );
        }
    }
    let m_hat = result.unwrap();
    let rel = (m_hat - m_obj) / m_obj;
    println!("Alg. 2 with model update: m_hat {m_hat:.6} kg (true {m_obj}), rel err {rel:.3e}");
    assert!(rel.abs() < 0.01);
}

/// Root-frame position of the rotors and of the two contact points at joint angles `q`.
fn grasp_points(q: &[f64; 6]) -> ([Vector3<f64>; 4], [Vector3<f64>; 2]) {
    let ja = JointAngles::<4>::from_slice(q).unwrap();
    let kin = Kinematics::compute(&DRAGON_QUAD, &ja, &[0.0; 4], &[0.0; 4]).unwrap();
    let to_root = |p: &Vector3<f64>| kin.cog_in_root + kin.cog_rotation_in_root * p;
    let rotors = kin.rotor_positions.map(|p| to_root(&p));
    let c1 = kin.link_origins[0] + kin.link_rotations[0] * Vector3::new(-0.03, 0.0, 0.0);
    let c2 =
        kin.link_origins[3] + kin.link_rotations[3] * Vector3::new(LINK_LENGTH + 0.03, 0.0, 0.0);
    (rotors, [to_root(&c1), to_root(&c2)])
}

#[test]
fn grasp_internal_wrench_is_self_balanced_and_equals_a_least_squares_solve() {
    // A grasping form: the two ends facing each other.
    let q = [0.0, 1.2, 0.0, 1.0, 0.0, 1.2];
    let ja = JointAngles::<4>::from_slice(&q).unwrap();
    let kin = Kinematics::compute(&DRAGON_QUAD, &ja, &[0.0; 4], &[0.0; 4]).unwrap();
    let p = kin.rotor_positions;
    // Jacobians ∂(root-frame position)/∂q by central differences.
    let h = 1e-6;
    let mut jr = [SMatrix::<f64, 3, 6>::zeros(); 4];
    let mut jc = [SMatrix::<f64, 3, 6>::zeros(); 2];
    for j in 0..6 {
        let (mut qp, mut qm) = (q, q);
        qp[j] += h;
        qm[j] -= h;
        let (rp, cp) = grasp_points(&qp);
        let (rm, cm) = grasp_points(&qm);
        for i in 0..4 {
            jr[i].set_column(j, &((rp[i] - rm[i]) / (2.0 * h)));
        }
        for i in 0..2 {
            jc[i].set_column(j, &((cp[i] - cm[i]) / (2.0 * h)));
        }
    }
    let (_, c) = grasp_points(&q);
    let normal = (c[1] - c[0]).normalize();
    let b = contact_joint_torque(&jc, &normal, 5.0).unwrap();
    let weights = GraspWeights::<12, 6>::default();
    let sol = internal_wrench(&p, &jr, &b, &weights).unwrap();
    let f = sol.internal_forces;

    // Eq. 70–71.
    let sum_f: Vector3<f64> = f.iter().sum();
    let sum_tau: Vector3<f64> = p.iter().zip(f.iter()).map(|(p, f)| p.cross(f)).sum();
    let scale = f.iter().map(|v| v.norm()).fold(0.0, f64::max);
    println!(
        "max |f_in| {scale:.4} N, |Σ f| {:.2e}, |Σ p×f| {:.2e}, τ_q {:?}",
        sum_f.norm(),
        sum_tau.norm(),
        sol.joint_torque.as_slice()
    );
    assert!(scale > 0.1);
    assert!(sum_f.norm() < 1e-12 * scale.max(1.0));
    assert!(sum_tau.norm() < 1e-12 * scale.max(1.0));

    // Independent solve of eq. 92: F = Z z over the null space Z of A2, weighted least squares.
    let mut a1 = DMatrix::<f64>::zeros(6, 12);
    let mut a2 = DMatrix::<f64>::zeros(6, 12);
    for i in 0..4 {
        for r in 0..3 {
            for col in 0..6 {
                a1[(col, 3 * i + r)] = jr[i][(r, col)];
            }
            a2[(r, 3 * i + r)] = 1.0;
        }
        let s = skew(&p[i]);
        for r in 0..3 {
            for col in 0..3 {
                a2[(3 + r, 3 * i + col)] = s[(r, col)];
            }
        }
    }
    let eig = (a2.transpose() * &a2).symmetric_eigen();
    let null: Vec<usize> = (0..12)
        .filter(|&k| eig.eigenvalues[k].abs() < 1e-9)
        .collect();
    assert_eq!(null.len(), 6);
    let z = DMatrix::from_fn(12, 6, |r, col| eig.eigenvectors[(r, null[col])]);
    let sqrt_w1 = 2.0; // √4
    let mut lhs = DMatrix::<f64>::zeros(18, 6);
    lhs.rows_mut(0, 12).copy_from(&(&z * sqrt_w1));
    lhs.rows_mut(12, 6).copy_from(&(&a1 * &z));
    let bd = DVector::from_column_slice(b.as_slice());
    let mut rhs = DVector::<f64>::zeros(18);
    rhs.rows_mut(12, 6).copy_from(&(-&bd));
    let zsol = lhs.svd(true, true).solve(&rhs, 1e-14).unwrap();
    let f_ref = &z * zsol;
    let mut max_dev: f64 = 0.0;
    for i in 0..4 {
        for r in 0..3 {
            max_dev = max_dev.max((f[i][r] - f_ref[3 * i + r]).abs());
        }
    }
    let tau_ref = -(&bd + &a1 * &f_ref);
    let tau_dev = (0..6)
        .map(|k| (sol.joint_torque[k] - tau_ref[k]).abs())
        .fold(0.0, f64::max);
    println!(
        "closed form vs least squares: max |ΔF| {max_dev:.2e} N, max |Δτ_q| {tau_dev:.2e} N m"
    );
    assert!(max_dev < 1e-9 * scale);
    assert!(tau_dev < 1e-9 * scale);
    // Eq. 72: the internal wrench does act on the joints.
    let joint_effect: SVector<f64, 6> = (0..4).map(|i| jr[i].transpose() * f[i]).sum();
    assert!(joint_effect.norm() > 0.1);
}

#[test]
fn grasp_rejects_bad_input() {
    let kin = quad_kinematics();
    let jr = [SMatrix::<f64, 3, 6>::identity(); 4];
    let b = SVector::<f64, 6>::from_element(1.0);
    let mut w = GraspWeights::<12, 6>::default();
    w.thrust[3] = 0.0;
    assert!(internal_wrench(&kin.rotor_positions, &jr, &b, &w).is_err());
    let mut p = kin.rotor_positions;
    p[2].x = f64::NAN;
    assert!(internal_wrench(&p, &jr, &b, &GraspWeights::<12, 6>::default()).is_err());
    let jc = [SMatrix::<f64, 3, 6>::identity(); 2];
    assert!(contact_joint_torque(&jc, &Vector3::zeros(), 5.0).is_err());
    assert!(contact_joint_torque(&jc, &Vector3::x(), f64::NAN).is_err());
}
