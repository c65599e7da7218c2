//! Issue 15, item 1: the closed form of DRAGON (93)–(97) against two independent solutions of
//! DRAGON (92) — a Clarabel QP with the equality constraints A2 F = 0 (DRAGON (70)–(71), (97))
//! and a brute-force check over the null space of A2 (no admissible direction lowers the
//! cost) — for both readings of Table 2's weights, at the paper's contact angles and at ours;
//! and the finding: as printed (W1 = 4 on F_in, W2 = 1 on τ_q) the thrust takes < 10 % of the
//! yaw joint load at the paper's pose, the exchanged reading 25–60 % (paper: 30 / 44 / 44 %);
//! with the paper's own b (its joint-only torques) the exchanged reading gives its
//! [2.95, 3.26, 0.78] N m within 0.1 N m.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic,
    clippy::needless_range_loop
)]

use aerolink_analysis::contact::planned_relief;
use aerolink_core::control::grasp::{GraspWeightReading, GraspWeights};
use aerolink_core::multilink::{JointAngles, RobotModel, DRAGON_QUAD};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::{DMatrix, DVector};

const FORCE: f64 = 10.0;
const TIP: f64 = 0.03;
const POSES: [[f64; 3]; 3] = [
    [1.51, 1.47, 1.44],    // paper, Fig. 22(a)
    [1.215, 1.567, 1.216], // ours, box
    [1.308, 1.568, 1.309], // ours, cylinder
];

fn pose(y: [f64; 3]) -> JointAngles<4> {
    JointAngles {
        pitch: [0.0; 4],
        yaw: [y[0], y[1], y[2], 0.0],
    }
}

fn csc(m: &DMatrix<f64>) -> CscMatrix<f64> {
    let (mut r, mut c, mut v) = (vec![], vec![], vec![]);
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            if m[(i, j)] != 0.0 {
                r.push(i);
                c.push(j);
                v.push(m[(i, j)]);
            }
        }
    }
    CscMatrix::new_from_triplets(m.nrows(), m.ncols(), r, c, v)
}

/// A1 (J × 3N, eq. 96), A2 (6 × 3N, eq. 97) and b (eq. 95) rebuilt from the statics.
fn matrices(
    rotor_positions: &[nalgebra::Vector3<f64>],
    rotor_jacobians: &[DMatrix<f64>],
    g: &DVector<f64>,
) -> (DMatrix<f64>, DMatrix<f64>, DVector<f64>) {
    let n = rotor_positions.len();
    let j = g.len();
    let mut a1 = DMatrix::zeros(j, 3 * n);
    let mut a2 = DMatrix::zeros(6, 3 * n);
    for i in 0..n {
        a1.view_mut((0, 3 * i), (j, 3))
            .copy_from(&rotor_jacobians[i].transpose());
        let p = rotor_positions[i];
        for k in 0..3 {
            a2[(k, 3 * i + k)] = 1.0;
        }
        // rows 3..6: p × f, written out.
        a2[(3, 3 * i + 1)] = -p.z;
        a2[(3, 3 * i + 2)] = p.y;
        a2[(4, 3 * i)] = p.z;
        a2[(4, 3 * i + 2)] = -p.x;
        a2[(5, 3 * i)] = -p.y;
        a2[(5, 3 * i + 1)] = p.x;
    }
    (a1, a2, g * FORCE)
}

fn cost(f: &DVector<f64>, a1: &DMatrix<f64>, b: &DVector<f64>, w1: f64, w2: f64) -> f64 {
    let tau = -(b + a1 * f);
    w1 * f.norm_squared() + w2 * tau.norm_squared()
}

#[test]
fn closed_form_equals_a_qp_and_a_null_space_brute_force_for_both_readings() {
    let model = RobotModel::new(DRAGON_QUAD).unwrap();
    for y in POSES {
        for reading in GraspWeightReading::ALL {
            let (w1, w2) = reading.values();
            let r = planned_relief::<4, 12, 6>(
                &model,
                &pose(y),
                TIP,
                FORCE,
                &GraspWeights::reading(reading),
            )
            .unwrap();
            let st = &r.statics;
            let (a1, a2, b) =
                matrices(&st.rotor_positions, &st.rotor_jacobians, &st.contact_torque);
            // b of the closed form is −τ_q,joint only.
            for k in 0..6 {
                assert!((b[k] + r.joint_only[k]).abs() < 1e-12);
            }
            let f_closed = DVector::from_iterator(
                12,
                r.with_thrust
                    .internal_forces
                    .iter()
                    .flat_map(|v| [v.x, v.y, v.z]),
            );
            // 1. Clarabel: min ½ Fᵀ P F + qᵀ F, P = 2 (W1 E + A1ᵀ W2 A1), q = 2 A1ᵀ W2 b, A2 F = 0.
            let p = (DMatrix::identity(12, 12) * w1 + a1.transpose() * &a1 * w2) * 2.0;
            let q = a1.transpose() * &b * (2.0 * w2);
            let p_upper = DMatrix::from_fn(12, 12, |i, j| if i <= j { p[(i, j)] } else { 0.0 });
            let settings = DefaultSettings {
                verbose: false,
                tol_gap_abs: 1e-12,
                tol_gap_rel: 1e-12,
                tol_feas: 1e-12,
                ..DefaultSettings::default()
            };
            let mut solver = DefaultSolver::new(
                &csc(&p_upper),
                q.as_slice(),
                &csc(&a2),
                &[0.0; 6],
                &[SupportedConeT::ZeroConeT(6)],
                settings,
            )
            .unwrap();
            solver.solve();
            assert!(matches!(
                solver.solution.status,
                SolverStatus::Solved | SolverStatus::AlmostSolved
            ));
            let f_qp = DVector::from_column_slice(&solver.solution.x);
            let tau_qp = -(&b + &a1 * &f_qp);
            for k in 0..6 {
                assert!(
                    (tau_qp[k] - r.with_thrust.joint_torque[k]).abs() < 1e-6,
                    "{y:?} {reading:?}: τ QP {tau_qp} vs closed form {}",
                    r.with_thrust.joint_torque
                );
            }
            assert!((&f_qp - &f_closed).norm() < 1e-6);
            // 2. Brute force over the null space of A2: the 6 eigenvectors of A2ᵀA2 with zero
            // eigenvalue span it; no step along any of them (or random combinations) lowers
            // the cost, and the closed form satisfies A2 F = 0.
            assert!((&a2 * &f_closed).norm() < 1e-9);
            let eig = (a2.transpose() * &a2).symmetric_eigen();
            let null: Vec<DVector<f64>> = (0..12)
                .filter(|&k| eig.eigenvalues[k].abs() < 1e-9)
                .map(|k| eig.eigenvectors.column(k).into_owned())
                .collect();
            assert_eq!(null.len(), 6, "null space of A2 is 6-dimensional");
            let c0 = cost(&f_closed, &a1, &b, w1, w2);
            let mut seed = 12345u64;
            let mut rnd = || {
                seed = seed
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
            };
            for step in [1e-3, 1e-2, 1e-1, 1.0] {
                for _ in 0..200 {
                    let mut d = DVector::zeros(12);
                    for v in &null {
                        d += v * rnd();
                    }
                    let c = cost(&(&f_closed + &d * step), &a1, &b, w1, w2);
                    assert!(
                        c >= c0 * (1.0 - 1e-12),
                        "{y:?} {reading:?}: cost {c} < {c0}"
                    );
                }
            }
        }
    }
}

#[test]
fn only_the_exchanged_reading_gives_the_papers_relief_at_the_papers_pose() {
    let model = RobotModel::new(DRAGON_QUAD).unwrap();
    let relief = |reading| {
        let r = planned_relief::<4, 12, 6>(
            &model,
            &pose(POSES[0]),
            TIP,
            FORCE,
            &GraspWeights::reading(reading),
        )
        .unwrap();
        [r.relief(1), r.relief(3), r.relief(5)]
    };
    let table2 = relief(GraspWeightReading::Table2);
    let exchanged = relief(GraspWeightReading::Exchanged);
    eprintln!("relief at the paper's pose: Table 2 {table2:?}, exchanged {exchanged:?}");
    // Paper: 1 − [2.95/4.22, 3.26/5.83, 0.78/1.4] = [0.30, 0.44, 0.44].
    for k in 0..3 {
        assert!(
            table2[k] > 0.0 && table2[k] < 0.10,
            "Table 2 reading {table2:?}"
        );
        assert!(
            exchanged[k] > 0.25 && exchanged[k] < 0.60,
            "exchanged reading {exchanged:?}"
        );
    }
    // Default stays the printed reading.
    assert_eq!(
        GraspWeights::<12, 6>::default(),
        GraspWeights::reading(GraspWeightReading::Table2)
    );
}

#[test]
fn with_the_papers_own_b_the_exchanged_reading_reproduces_its_torques() {
    // The paper's joint-only torques are τ = −b (eq. 90 with F_in = 0): b_yaw = −[4.22, 5.83,
    // 1.4] N m (signs as ours), b_pitch = 0. With our rotor Jacobians at the paper's pose the
    // end-effector geometry drops out; only the weights decide.
    use aerolink_analysis::contact::internal_wrench_for_statics;
    let model = RobotModel::new(DRAGON_QUAD).unwrap();
    let base = planned_relief::<4, 12, 6>(
        &model,
        &pose(POSES[0]),
        TIP,
        FORCE,
        &GraspWeights::default(),
    )
    .unwrap();
    let paper_joint_only = [4.22, 5.83, 1.4];
    let paper_thrust = [2.95, 3.26, 0.78];
    let mut b = nalgebra::SVector::<f64, 6>::zeros();
    for (k, idx) in [1usize, 3, 5].into_iter().enumerate() {
        b[idx] = -paper_joint_only[k] * base.joint_only[idx].signum();
    }
    let yaw = |reading| {
        let s = internal_wrench_for_statics::<4, 12, 6>(
            &base.statics,
            &b,
            &GraspWeights::reading(reading),
        )
        .unwrap();
        [
            s.joint_torque[1].abs(),
            s.joint_torque[3].abs(),
            s.joint_torque[5].abs(),
        ]
    };
    let exchanged = yaw(GraspWeightReading::Exchanged);
    let table2 = yaw(GraspWeightReading::Table2);
    eprintln!("paper's b: exchanged {exchanged:.3?}, Table 2 {table2:.3?}, paper {paper_thrust:?}");
    for k in 0..3 {
        assert!(
            (exchanged[k] - paper_thrust[k]).abs() < 0.1,
            "exchanged {exchanged:?} vs paper {paper_thrust:?}"
        );
    }
    assert!((table2[0] - paper_thrust[0]).abs() > 1.0 && (table2[1] - paper_thrust[1]).abs() > 2.0);
}
