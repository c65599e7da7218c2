//! Why the plate scenarios use rapier's per-point Coulomb friction
//! ([`FrictionModel::Coulomb`]) for the plate on its rails, not rapier's default
//! ([`FrictionModel::Simplified`]): the plate of DRAGON Sec. 5.3 (0.8 × 0.8 × 0.05 m, 1 kg) on
//! the plate scenario's two rails (0.45 m wide, 0.3 m apart, μ = 3.5 N / (m g) = 0.357),
//! sliding along +y from 0.3 m/s under a push μ m g = 3.5 N at its centre, with a yaw torque τ.
//! rapier puts the contact points at the corners of each rail's overlap with the plate,
//! x = ±0.15, ±0.4 m and y = ±0.4 m.
//!
//! *Coulomb friction* of a sliding face has no threshold for turning: a point moving at
//! v ŷ + ω ẑ × r_i has a friction component ≈ μ N_i ω y_i / v across the slip, so the plate
//! turns against the "viscous" torque R ω / v with R = μ Σ N_i y_i² = μ m g (0.4 m)² =
//! 0.56 N m (whatever the load's split between the points): ω = τ v / R, in proportion to the
//! torque. rapier's `Coulomb` model has that law with R ≈ 0.32 N m (measured 2026-12-17; its
//! projected per-point impulses point ≈ 20–30° off the slip, which also lowers the sliding
//! friction to ≈ 0.93 μ m g; more solver iterations do not change either).
//!
//! *rapier's `Simplified` model* (its default: one cone at each manifold's centre plus a twist
//! limit μ Σ N_i d_i, bounded separately) makes the sliding plate's twist cost its full static
//! torque: d_i = √(0.125² + 0.4²) = 0.419 m from each overlap's centre, μ m g · 0.419 m =
//! 1.47 N m. Below that the sliding plate does not turn at all; the sponge on the side face
//! (μ = 1 on ≈ 3 N at a 0.43 m lever: ≤ 1.3 N m) cannot reach it, which is why eq. 170's ψ term
//! did not turn the plate in the scenarios before 2026-12-17.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use aerolink_sim::config::FrictionModel;
use rapier3d::dynamics::{CoefficientCombineRule, IntegrationParameters, RigidBodyBuilder};
use rapier3d::geometry::ColliderBuilder;
use rapier3d::math::Vector;
use rapier3d::pipeline::PhysicsWorld;

const G: f64 = 9.80665;
const MASS: f64 = 1.0;
const MU: f64 = 3.5 / (MASS * G);
const SPEED: f64 = 0.3;

/// The plate after `duration` s of sliding under the yaw torque `torque` \[N m\]: its yaw
/// \[rad\], yaw rate \[rad/s\] and speed along y \[m/s\].
fn slide(model: FrictionModel, torque: f64, duration: f64) -> (f64, f64, f64) {
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::new(0.0, 0.0, -G as f32);
    world.integration_parameters = IntegrationParameters {
        dt: 0.001,
        num_solver_iterations: 4,
        friction_model: match model {
            FrictionModel::Simplified => rapier3d::dynamics::FrictionModel::Simplified,
            FrictionModel::Coulomb => rapier3d::dynamics::FrictionModel::Coulomb,
        },
        ..IntegrationParameters::default()
    };
    for side in [-1.0f32, 1.0] {
        let rail = world.bodies.insert(
            RigidBodyBuilder::fixed()
                .translation(Vector::new(side * 0.375, 0.3, -0.05))
                .build(),
        );
        let collider = ColliderBuilder::cuboid(0.225, 1.5, 0.025)
            .friction(MU as f32)
            .friction_combine_rule(CoefficientCombineRule::Min)
            .build();
        world.insert_collider(collider, Some(rail));
    }
    let plate = world.bodies.insert(
        RigidBodyBuilder::dynamic()
            .linvel(Vector::new(0.0, SPEED as f32, 0.0))
            .build(),
    );
    let collider = ColliderBuilder::cuboid(0.4, 0.4, 0.025)
        .mass(MASS as f32)
        .friction(1.0)
        .build();
    world.insert_collider(collider, Some(plate));
    let steps = (duration / 0.001).round() as usize;
    for _ in 0..steps {
        let body = world.bodies.get_mut(plate).unwrap();
        body.reset_forces(false);
        body.reset_torques(false);
        body.add_force(Vector::new(0.0, (MU * MASS * G) as f32, 0.0), true);
        body.add_torque(Vector::new(0.0, 0.0, torque as f32), true);
        world.step();
    }
    let body = world.bodies.get(plate).unwrap();
    // Still on the rails.
    assert!(body.translation().z.abs() < 0.005);
    let x = *body.rotation() * Vector::X;
    (
        (x.y as f64).atan2(x.x as f64),
        body.angvel().z as f64,
        body.linvel().y as f64,
    )
}

#[test]
fn a_sliding_plate_turns_in_proportion_to_the_torque_with_coulomb_friction() {
    let ideal = MU * MASS * G * 0.4 * 0.4;
    let duration = 1.0;
    // R = τ v / ω at the end (the yaw rate settles within I_z v / R < 0.1 s).
    let resistance = |tau: f64| {
        let (psi, omega, v) = slide(FrictionModel::Coulomb, tau, duration);
        println!("Coulomb, τ {tau} N m: ψ {psi:.4} rad, ω {omega:.4} rad/s, v {v:.3} m/s");
        assert!(psi > 0.0 && omega > 0.0);
        (tau * v / omega, v)
    };
    let (r1, v1) = resistance(0.1);
    let (r2, _) = resistance(0.2);
    println!("R = {r1:.3} / {r2:.3} N m (converged Coulomb: {ideal:.3} N m)");
    // Turning without a threshold, at a rate in proportion to the torque.
    assert!((r1 - r2).abs() < 0.1 * r1, "R {r1} vs {r2}");
    // Of the order of the Coulomb value (module doc: rapier's is 0.57 of it).
    assert!(r1 > 0.4 * ideal && r1 < ideal, "R {r1} N m vs {ideal} N m");
    // The sliding friction μ m g less rapier's ≈ 7 %: the push μ m g speeds the plate up a little.
    let friction = MU * MASS * G - MASS * (v1 - SPEED) / duration;
    assert!(
        friction > 0.9 * MU * MASS * G && friction < MU * MASS * G,
        "{friction}"
    );
    // rapier's simplified model holds the same sliding plate still under 0.2 N m.
    let (psi, _, _) = slide(FrictionModel::Simplified, 0.2, duration);
    println!("Simplified, τ 0.2 N m: ψ {psi:.6} rad");
    assert!(psi.abs() < 1e-3, "{psi}");
}

#[test]
fn rapiers_simplified_friction_holds_a_sliding_plate_below_its_static_twist_limit() {
    // μ m g d with d = √(0.125² + 0.4²) (module doc): 1.47 N m.
    let limit = MU * MASS * G * (0.125f64.powi(2) + 0.4f64.powi(2)).sqrt();
    let (below, _, _) = slide(FrictionModel::Simplified, 0.85 * limit, 0.5);
    let (above, _, _) = slide(FrictionModel::Simplified, 1.15 * limit, 0.5);
    println!("twist limit {limit:.3} N m: ψ {below:.5} rad below, {above:.4} rad above");
    assert!(below.abs() < 0.005, "{below}");
    assert!(above > 0.05, "{above}");
}
