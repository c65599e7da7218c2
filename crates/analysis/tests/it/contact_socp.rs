//! The maximum contact force SOCP (eq. 98–102 with eq. 70–71) is checked without trusting the
//! solver: the returned forces and torques satisfy every constraint when rebuilt from Jacobians
//! taken by central finite differences of the forward kinematics; the optimum is certified by an
//! exact weak-duality upper bound built here from the reported multipliers (made exactly dual
//! feasible by a projection, the supremum of the Lagrangian over the cones in closed form); the
//! joint-only optimum equals the closed-form bound `τ_max / max_j |(J_cᵀ n_c)_j|` derived for it
//! (eq. 98 with F_in = 0 is one linear equation per joint); with f̄ = 0 the thrust case falls back
//! to the joint-only value.

use aerolink_analysis::contact::{
    contacts_at_tips, max_contact_force, point_jacobian, solve_max_contact_force, ContactLimits,
    GraspStatics, JointAxes, MaxContactForce,
};
use aerolink_core::multilink::{JointAngles, Kinematics, RobotModel, DRAGON_QUAD};
use nalgebra::{DMatrix, DVector, Vector3};

const PAPER_Q: [f64; 6] = [0.0, 1.53, 0.0, std::f64::consts::FRAC_PI_2, 0.0, 1.36];

fn kin(q: &[f64; 6]) -> Kinematics<4> {
    let ja = JointAngles::<4>::from_slice(q).unwrap();
    Kinematics::compute(&DRAGON_QUAD, &ja, &[0.0; 4], &[0.0; 4]).unwrap()
}

/// Root-frame positions of the rotors and of the two contact points (given by their
/// coordinates in their links' frames) at joint angles `q`.
fn points_in_root(q: &[f64; 6], local: &[Vector3<f64>; 2]) -> Vec<Vector3<f64>> {
    let k = kin(q);
    let to_root = |p: &Vector3<f64>| k.cog_in_root + k.cog_rotation_in_root * p;
    let mut out: Vec<_> = k.rotor_positions.iter().map(to_root).collect();
    out.push(to_root(
        &(k.link_origins[0] + k.link_rotations[0] * local[0]),
    ));
    out.push(to_root(
        &(k.link_origins[3] + k.link_rotations[3] * local[1]),
    ));
    out
}

/// Statics rebuilt independently: Jacobians by central differences of the kinematics.
struct FdStatics {
    rotor_positions: Vec<Vector3<f64>>,
    rotor_jacobians: Vec<DMatrix<f64>>,
    g: DVector<f64>,
}

fn fd_statics(q: &[f64; 6], st: &GraspStatics) -> FdStatics {
    let k = kin(q);
    let c = &st.contacts.points;
    let local = [
        k.link_rotations[0].transpose() * (c[0] - k.link_origins[0]),
        k.link_rotations[3].transpose() * (c[1] - k.link_origins[3]),
    ];
    let h = 1e-6;
    let mut jac = vec![DMatrix::<f64>::zeros(3, 6); 6];
    for j in 0..6 {
        let (mut qp, mut qm) = (*q, *q);
        qp[j] += h;
        qm[j] -= h;
        let (a, b) = (points_in_root(&qp, &local), points_in_root(&qm, &local));
        for (p, jm) in jac.iter_mut().enumerate() {
            // Root axes = CoG axes for the quad (base link 1).
            let col = k.cog_rotation_in_root.transpose() * (a[p] - b[p]) / (2.0 * h);
            jm.set_column(j, &col);
        }
    }
    let n = (c[0] - c[1]).normalize();
    let g = (&jac[4] - &jac[5]).transpose() * n;
    FdStatics {
        rotor_positions: k.rotor_positions.to_vec(),
        rotor_jacobians: jac[..4].to_vec(),
        g,
    }
}

fn paper_case(limits: &ContactLimits) -> MaxContactForce {
    let model = RobotModel::new(DRAGON_QUAD).unwrap();
    let q = JointAngles::<4>::from_slice(&PAPER_Q).unwrap();
    max_contact_force(&model, &q, 0.1, limits).unwrap()
}

#[test]
fn jacobians_equal_finite_differences_of_the_kinematics() {
    let r = paper_case(&ContactLimits::default());
    let fd = fd_statics(&PAPER_Q, &r.statics);
    for (a, b) in r
        .statics
        .rotor_jacobians
        .iter()
        .zip(fd.rotor_jacobians.iter())
    {
        assert!((a - b).amax() < 1e-8, "{a} vs {b}");
    }
    assert!((&r.statics.contact_torque - &fd.g).amax() < 1e-8);
    assert!((r.statics.contacts.width - 0.1).abs() < 1e-12);
    // A random pose with pitch joints too.
    let q = [0.3, 1.1, -0.4, 0.9, 0.2, 1.3];
    let k = kin(&q);
    let axes = JointAxes::new(&DRAGON_QUAD, &k);
    let geo = contacts_at_tips(&DRAGON_QUAD, &k, 0.03).unwrap();
    let st = GraspStatics::new(&DRAGON_QUAD, &k, geo);
    let fd = fd_statics(&q, &st);
    for (i, b) in fd.rotor_jacobians.iter().enumerate() {
        let a = point_jacobian(&axes, i, &k.rotor_positions[i]);
        assert!((a - b).amax() < 1e-8);
    }
    assert!((&st.contact_torque - &fd.g).amax() < 1e-8);
}

fn check_feasible(r: &MaxContactForce, fd: &FdStatics, tol: f64) {
    let l = &r.limits;
    let sum_f: Vector3<f64> = r.f_in.iter().sum();
    let sum_m: Vector3<f64> = fd
        .rotor_positions
        .iter()
        .zip(r.f_in.iter())
        .map(|(p, f)| p.cross(f))
        .sum();
    let tau = DVector::from_vec(r.tau_q.clone());
    let mut eq98 = &fd.g * r.f_c + &tau;
    for (j, f) in fd.rotor_jacobians.iter().zip(r.f_in.iter()) {
        eq98 += j.transpose() * f;
    }
    println!(
        "|Σf| {:.1e}, |Σp×f| {:.1e}, |eq. 98| {:.1e}",
        sum_f.norm(),
        sum_m.norm(),
        eq98.amax()
    );
    assert!(sum_f.norm() < tol);
    assert!(sum_m.norm() < tol);
    assert!(eq98.amax() < tol);
    for f in &r.f_in {
        assert!(f.xy().norm() <= l.thrust_lateral_max + tol, "{f}");
    }
    for t in &r.tau_q {
        assert!(*t >= l.torque_min - tol && *t <= l.torque_max + tol, "{t}");
    }
    assert!(r.f_c >= 0.0);
}

/// Weak duality: for multipliers y = (μ_f, μ_τ, ν) with 1 + ν·g = 0 and c_i,z = 0, every
/// feasible f_c ≤ U(y) = Σ_j max(ν_j τ_min, ν_j τ_max) + f̄ Σ_i ‖c_i,xy‖,
/// c_i = J_ri ν + μ_f + μ_τ × p_i (the supremum of the Lagrangian over the cones).
fn dual_bound(fd: &FdStatics, l: &ContactLimits, y: &[f64]) -> f64 {
    let nj = fd.g.len();
    let nr = fd.rotor_positions.len();
    // Linear map y → (1 + ν·g − 1, c_1z, …, c_Nz): rows of C, target d.
    let mut cm = DMatrix::<f64>::zeros(1 + nr, 6 + nj);
    let mut d = DVector::<f64>::zeros(1 + nr);
    for j in 0..nj {
        cm[(0, 6 + j)] = fd.g[j];
    }
    d[0] = -1.0;
    for (i, (p, jr)) in fd
        .rotor_positions
        .iter()
        .zip(fd.rotor_jacobians.iter())
        .enumerate()
    {
        // c_z = (J_r ν)_z + μ_f,z + (μ_τ × p)_z = … + μ_τ,x p_y − μ_τ,y p_x.
        cm[(1 + i, 2)] = 1.0;
        cm[(1 + i, 3)] = p.y;
        cm[(1 + i, 4)] = -p.x;
        for j in 0..nj {
            cm[(1 + i, 6 + j)] = jr[(2, j)];
        }
    }
    let y0 = DVector::from_column_slice(y);
    let defect = &cm * &y0 - &d;
    let cct = &cm * cm.transpose();
    let corr = cm.transpose() * cct.lu().solve(&defect).unwrap();
    let y1 = &y0 - corr;
    assert!((&cm * &y1 - &d).amax() < 1e-12);
    let mu_f = Vector3::new(y1[0], y1[1], y1[2]);
    let mu_t = Vector3::new(y1[3], y1[4], y1[5]);
    let nu = y1.rows(6, nj).into_owned();
    let torque: f64 = nu
        .iter()
        .map(|v| (v * l.torque_min).max(v * l.torque_max))
        .sum();
    let thrust: f64 = fd
        .rotor_positions
        .iter()
        .zip(fd.rotor_jacobians.iter())
        .map(|(p, jr)| {
            let c = jr * &nu + mu_f + mu_t.cross(p);
            l.thrust_lateral_max * c.xy().norm()
        })
        .sum();
    println!(
        "projection moved y by {:.1e}; bound: torque part {torque:.6}, thrust part {thrust:.6}",
        (&y1 - &y0).norm()
    );
    torque + thrust
}

#[test]
fn paper_case_is_feasible_and_certified_optimal() {
    let limits = ContactLimits::default();
    let r = paper_case(&limits);
    println!(
        "paper case: f_c {:.4} N with thrust, {:.4} N joint only (ratio {:.4}; paper 21.3 / 10.7 = \
         {:.4}); tip offset {:.4} m; residuals prim {:.1e} dual {:.1e} gap {:.1e} ({})",
        r.f_c,
        r.f_c_joint_only,
        r.f_c / r.f_c_joint_only,
        21.3 / 10.7,
        r.statics.contacts.tip_offset,
        r.report.primal_residual,
        r.report.dual_residual,
        r.report.gap,
        r.report.status
    );
    assert_eq!(r.report.status, "Solved");
    assert!(r.report.primal_residual < 1e-8 && r.report.dual_residual < 1e-8);
    let fd = fd_statics(&PAPER_Q, &r.statics);
    check_feasible(&r, &fd, 1e-6);
    let upper = dual_bound(&fd, &limits, &r.multipliers);
    println!("certified: {:.8} <= f_c* <= {:.8}", r.f_c, upper);
    assert!(upper >= r.f_c - 1e-9);
    assert!(upper - r.f_c < 1e-6 * r.f_c);
    // The thrust roughly doubles the force, as in the paper (21.3 / 10.7).
    assert!(r.f_c > 1.8 * r.f_c_joint_only);
}

/// Closed form of the joint-only problem: τ_j = −f_c g_j ∈ [τ_min, τ_max] for every j with
/// f_c ≥ 0 and τ_min ≤ 0 ≤ τ_max gives f_c* = min over j with g_j ≠ 0 of (τ_max / −g_j if
/// g_j < 0, −τ_min / g_j if g_j > 0).
fn joint_only_closed_form(g: &DVector<f64>, l: &ContactLimits) -> f64 {
    g.iter()
        .filter(|v| v.abs() > 1e-12)
        .map(|&v| {
            if v < 0.0 {
                l.torque_max / -v
            } else {
                -l.torque_min / v
            }
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn joint_only_optimum_equals_the_closed_form_bound() {
    for limits in [
        ContactLimits::default(),
        ContactLimits {
            torque_min: -7.0,
            ..ContactLimits::default()
        },
        ContactLimits {
            torque_max: 3.0,
            torque_min: -1.0,
            thrust_lateral_max: 30.0,
        },
    ] {
        let r = paper_case(&limits);
        let fd = fd_statics(&PAPER_Q, &r.statics);
        let exact = joint_only_closed_form(&fd.g, &limits);
        println!(
            "limits {limits:?}: joint only {:.8} N vs closed form {exact:.8} N; with thrust {:.4} N",
            r.f_c_joint_only, r.f_c
        );
        assert!((r.f_c_joint_only - exact).abs() < 1e-6 * exact);
        let tau = DVector::from_vec(r.tau_q_joint_only.clone());
        assert!((&fd.g * r.f_c_joint_only + tau).amax() < 1e-6);
        check_feasible(&r, &fd, 1e-6);
        let upper = dual_bound(&fd, &limits, &r.multipliers);
        assert!(upper - r.f_c < 1e-6 * r.f_c && upper >= r.f_c - 1e-9);
    }
}

#[test]
fn without_lateral_thrust_the_thrust_case_is_the_joint_only_case() {
    let r = paper_case(&ContactLimits {
        thrust_lateral_max: 0.0,
        ..ContactLimits::default()
    });
    println!("f̄ = 0: {} vs {}", r.f_c, r.f_c_joint_only);
    assert!((r.f_c - r.f_c_joint_only).abs() < 1e-5 * r.f_c_joint_only);
}

/// Eq. 98–102 are homogeneous: scaling every length by s (J_r, g, p_Fi) is the same problem as
/// dividing the torque bounds by s (divide eq. 98 by s), a different cone program with the same
/// optimum. The scale that turns our joint-only value into the paper's 10.7 N gives the figure
/// quoted in README for the thrust case.
#[test]
fn scaling_the_geometry_equals_scaling_the_torque_bounds() {
    let l = ContactLimits::default();
    let r = paper_case(&l);
    let s = r.f_c_joint_only / 10.7;
    let mut st = r.statics.clone();
    for p in st.rotor_positions.iter_mut() {
        *p *= s;
    }
    for j in st.rotor_jacobians.iter_mut() {
        *j *= s;
    }
    st.contact_torque *= s;
    let scaled = solve_max_contact_force(st, &l).unwrap();
    let l2 = ContactLimits {
        torque_min: l.torque_min / s,
        torque_max: l.torque_max / s,
        ..l
    };
    let by_limits = solve_max_contact_force(r.statics.clone(), &l2).unwrap();
    println!(
        "length scale {s:.4}: f_c {:.4} N (torque bounds / s: {:.4} N), joint only {:.4} N \
         (paper 21.3 / 10.7)",
        scaled.f_c, by_limits.f_c, scaled.f_c_joint_only
    );
    assert!((scaled.f_c - by_limits.f_c).abs() < 1e-6 * by_limits.f_c);
    assert!((scaled.f_c_joint_only - 10.7).abs() < 1e-6);
    assert!((by_limits.f_c_joint_only - 10.7).abs() < 1e-6);
}

#[test]
fn bad_input_is_refused_with_a_message() {
    let model = RobotModel::new(DRAGON_QUAD).unwrap();
    let q = JointAngles::<4>::from_slice(&PAPER_Q).unwrap();
    let l = ContactLimits::default();
    let e = max_contact_force(&model, &q, 0.005, &l).unwrap_err();
    assert!(e.bad_input() && e.to_string().contains("width"), "{e}");
    assert!(max_contact_force(&model, &q, f64::NAN, &l).is_err());
    let bad = ContactLimits {
        torque_max: -1.0,
        ..l
    };
    assert!(max_contact_force(&model, &q, 0.1, &bad)
        .unwrap_err()
        .bad_input());
    let bad = ContactLimits {
        thrust_lateral_max: f64::NAN,
        ..l
    };
    assert!(max_contact_force(&model, &q, 0.1, &bad).is_err());
    let far = JointAngles::<4>::from_slice(&[0.0, 3.0, 0.0, 0.0, 0.0, 0.0]).unwrap();
    assert!(max_contact_force(&model, &far, 0.1, &l)
        .unwrap_err()
        .bad_input());
    // Statics with a NaN.
    let mut st = paper_case(&l).statics;
    st.contact_torque[1] = f64::NAN;
    assert!(solve_max_contact_force(st, &l).is_err());
}
