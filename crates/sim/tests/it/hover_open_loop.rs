//! At the hover allocation and with the controller off (a constant command), the quad in its
//! normal form stays within 1 cm over 0.5 s. The hover thrusts are computed here, independently
//! of any allocator: the minimum-norm λ with Q λ = [0, 0, m g, 0, 0, 0] (Q of eq. 4 from the
//! core's kinematics at φ = θ = 0, where the x, y and yaw rows of Q vanish).

use aerolink_core::multilink::wrench::{achieved_wrench, wrench_matrix};
use aerolink_core::multilink::{quad::NORMAL_FORM, JointAngles, RobotModel, DRAGON_QUAD};
use aerolink_sim::config::SensorConfig;
use aerolink_sim::simulation::ExcursionMetrics;
use aerolink_sim::{
    ActuatorCommand, HoldController, InitialState, SimConfig, SimObserver, Simulation,
};
use nalgebra::{Matrix3, Vector3, Vector6};

fn hover_thrusts(model: &RobotModel<4>, q: &JointAngles<4>) -> [f64; 4] {
    let kin = model.kinematics(q, &[0.0; 4], &[0.0; 4]).unwrap();
    let big_q = wrench_matrix(&kin);
    for row in [0, 1, 5] {
        for col in 0..4 {
            assert!(
                big_q[(row, col)].abs() < 1e-12,
                "row {row} of Q must vanish"
            );
        }
    }
    // Rows f_z, τ_x, τ_y: A λ = b, minimum norm λ = Aᵀ (A Aᵀ)⁻¹ b.
    let a = nalgebra::Matrix3x4::from_fn(|r, c| big_q[([2, 3, 4][r], c)]);
    let b = Vector3::new(model.total_mass() * model.gravity(), 0.0, 0.0);
    let aat: Matrix3<f64> = a * a.transpose();
    let lambda = a.transpose() * aat.try_inverse().unwrap() * b;
    let lambda = [lambda[0], lambda[1], lambda[2], lambda[3]];
    let w = achieved_wrench(&kin, &lambda);
    let target = Vector6::new(0.0, 0.0, b.x, 0.0, 0.0, 0.0);
    assert!(
        (w - target).norm() < 1e-9,
        "allocation residual {}",
        (w - target).norm()
    );
    lambda
}

#[test]
fn quad_hovers_open_loop_within_a_centimetre_for_half_a_second() {
    let model = RobotModel::new(DRAGON_QUAD).unwrap();
    let q = JointAngles::from_slice(&NORMAL_FORM).unwrap();
    let lambda = hover_thrusts(&model, &q);
    // dragon_quad.json derived_by_us.square_yaw1.57: [15.717, 20.784, 20.345, 15.278] N.
    let reference = [15.717, 20.784, 20.345, 15.278];
    for (l, r) in lambda.iter().zip(reference) {
        assert!(
            (l - r).abs() < 0.05,
            "hover thrust {l} vs the data file's {r}"
        );
    }
    let config = SimConfig {
        sensors: SensorConfig::ideal(),
        ..SimConfig::default()
    };
    let initial = InitialState {
        q,
        lambda,
        ..InitialState::default()
    };
    let mut sim = Simulation::with_initial_state(model, config, &initial).unwrap();
    let mut controller = HoldController {
        command: ActuatorCommand {
            joints: q,
            lambda,
            phi: [0.0; 4],
            theta: [0.0; 4],
        },
    };
    let mut metrics = ExcursionMetrics::default();
    let mut observers: [&mut dyn SimObserver<4>; 1] = [&mut metrics];
    let report = sim.run(0.5, &mut controller, &mut observers).unwrap();
    assert_eq!(report.outcome, aerolink_sim::RunOutcome::Completed);
    println!(
        "hover: CoG excursion {:.3e} m, root excursion {:.3e} m, root rotation {:.3e} rad",
        metrics.max_cog_excursion, metrics.max_root_excursion, metrics.max_root_rotation
    );
    assert!(
        metrics.max_cog_excursion < 0.01,
        "CoG moved {} m",
        metrics.max_cog_excursion
    );
    assert!(
        metrics.max_root_excursion < 0.01,
        "root moved {} m",
        metrics.max_root_excursion
    );
}
