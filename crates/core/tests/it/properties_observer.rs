//! Property-based tests of the estimation inputs (issue 18 item 1): the external wrench observer
//! of DRAGON (103)–(104), the object-mass estimation of DRAGON (105) / Alg. 2 and the grasped
//! object's model update (DRAGON (19)–(20)), over random inputs with NaN, ±∞, subnormals, ±0 and
//! 1e±300 mixed in. Each property: no panic; a result is finite; an `Err` leaves the state as
//! it was; inputs that are finite and of moderate size are never refused; and, where a second
//! computation exists, the result agrees with it (the running maximum of Alg. 2 recomputed
//! here, the object removed again by the inverse update).
//!
//! Case count: `PROPTEST_CASES` (256 by default; `scripts/fuzz` runs 10⁶).

#![allow(clippy::indexing_slicing, clippy::unwrap_used, clippy::panic)]

use aerolink_core::control::observer::{
    add_point_mass, remove_point_mass, ExternalWrenchObserver, MassEstimator, MassEstimatorConfig,
    ObserverConfig,
};
use aerolink_core::control::pose::RigidState;
use nalgebra::{Matrix3, Vector3, Vector6};
use proptest::prelude::*;

use crate::properties::{all_finite, attitude, config, dt, matrix_finite, number, vector3};

/// Mostly a plausible positive value in `[low, high)`, sometimes anything [`number`] gives.
fn positive(low: f64, high: f64) -> BoxedStrategy<f64> {
    prop_oneof![8 => low..high, 2 => number(high)].boxed()
}

fn vector6(range: f64) -> BoxedStrategy<Vector6<f64>> {
    (vector3(range), vector3(range))
        .prop_map(|(a, b)| Vector6::new(a.x, a.y, a.z, b.x, b.y, b.z))
        .boxed()
}

/// An inertia: mostly symmetric positive definite (`A Aᵀ + εE`), sometimes any matrix.
fn inertia() -> BoxedStrategy<Matrix3<f64>> {
    prop_oneof![
        8 => [-0.5..0.5f64, -0.5..0.5, -0.5..0.5, -0.5..0.5, -0.5..0.5, -0.5..0.5, -0.5..0.5,
              -0.5..0.5, -0.5..0.5]
            .prop_map(|a| {
                let a = Matrix3::from_row_slice(&a);
                a * a.transpose() + Matrix3::identity() * 1e-3
            }),
        2 => [vector3(1.0), vector3(1.0), vector3(1.0)]
            .prop_map(|[a, b, c]| Matrix3::from_columns(&[a, b, c])),
    ]
    .boxed()
}

/// Largest magnitude of a value called moderate below.
const MODERATE: f64 = 1e6;

fn moderate(values: &[f64]) -> bool {
    values.iter().all(|v| v.is_finite() && v.abs() <= MODERATE)
}

/// One observer update's inputs.
#[derive(Debug, Clone)]
struct ObserverInput {
    mass: f64,
    inertia: Matrix3<f64>,
    state: RigidState,
    wrench: Vector6<f64>,
    gravity: f64,
    dt: f64,
}

fn observer_input() -> BoxedStrategy<ObserverInput> {
    (
        positive(0.1, 20.0),
        inertia(),
        (vector3(5.0), vector3(5.0), attitude(), vector3(5.0)),
        vector6(100.0),
        prop_oneof![8 => 0.0..20.0f64, 2 => number(20.0)],
        dt(),
    )
        .prop_map(
            |(mass, inertia, (p, v, r, w), wrench, gravity, dt)| ObserverInput {
                mass,
                inertia,
                state: RigidState {
                    position: p,
                    velocity: v,
                    attitude: r,
                    angular_velocity: w,
                },
                wrench,
                gravity,
                dt,
            },
        )
        .boxed()
}

/// What `ExternalWrenchObserver::update` documents it accepts: m_Σ > 0, dt > 0, g ≥ 0, every
/// number finite (the position is not used).
fn observer_input_valid(i: &ObserverInput) -> bool {
    i.mass.is_finite()
        && i.mass > 0.0
        && i.dt.is_finite()
        && i.dt > 0.0
        && i.gravity.is_finite()
        && i.gravity >= 0.0
        && matrix_finite(&i.inertia)
        && matrix_finite(&i.state.attitude)
        && all_finite(i.state.velocity.as_slice())
        && all_finite(i.state.angular_velocity.as_slice())
        && all_finite(i.wrench.as_slice())
}

/// Valid and of a size no sane robot exceeds (the observer must then never fail).
fn observer_input_moderate(i: &ObserverInput) -> bool {
    observer_input_valid(i)
        && i.mass >= 1e-3
        && i.mass <= MODERATE
        && i.dt >= 1e-6
        && i.dt <= 1.0
        && moderate(i.inertia.as_slice())
        && moderate(i.state.attitude.as_slice())
        && moderate(i.state.velocity.as_slice())
        && moderate(i.state.angular_velocity.as_slice())
        && moderate(i.wrench.as_slice())
        && i.gravity <= 100.0
}

/// One input of the mass estimation: time, {W}f_ex,z, object mass already in the model.
type MassInput = (f64, f64, f64);

proptest! {
    #![proptest_config(config())]

    /// Observer gains: accepted exactly when all six are finite and > 0; then a sequence of
    /// updates returns finite estimates or errors that leave the observer unchanged, and
    /// moderate valid inputs are never refused.
    #[test]
    fn the_observer_returns_finite_estimates_or_errors_that_change_nothing(
        gain in [positive(0.1, 50.0), positive(0.1, 50.0), positive(0.1, 50.0),
                 positive(0.1, 50.0), positive(0.1, 50.0), positive(0.1, 50.0)],
        inputs in prop::collection::vec(observer_input(), 1..6),
    ) {
        let gain = Vector6::from_column_slice(&gain);
        let config = ObserverConfig { gain };
        let gains_valid = gain.iter().all(|k| k.is_finite() && *k > 0.0);
        let observer = ExternalWrenchObserver::new(config);
        prop_assert_eq!(observer.is_ok(), gains_valid, "gains {:?}: {:?}", gain, observer);
        let Ok(mut observer) = observer else { return Ok(()); };
        // Moderate inputs are never refused while every accepted input so far was moderate too
        // (a recorded sample of 1e300 m/s makes the next momentum difference overflow).
        let mut history_moderate = gain.iter().all(|k| *k <= MODERATE);
        let mut recorded = false;
        for input in &inputs {
            let before = observer;
            match observer.update(
                input.mass, &input.inertia, &input.state, &input.wrench, input.gravity, input.dt,
            ) {
                Ok(estimate) => {
                    prop_assert!(observer_input_valid(input), "invalid input accepted: {input:?}");
                    history_moderate &= observer_input_moderate(input);
                    prop_assert!(all_finite(estimate.as_slice()), "{estimate:?} from {input:?}");
                    prop_assert_eq!(estimate, observer.estimate());
                    if !recorded {
                        // The first update only records t0 of DRAGON (104).
                        prop_assert_eq!(estimate, Vector6::zeros());
                    }
                    recorded = true;
                }
                Err(e) => {
                    prop_assert!(!e.to_string().is_empty());
                    prop_assert_eq!(observer, before, "an error changed the observer");
                    prop_assert!(
                        !(history_moderate && observer_input_moderate(input)),
                        "moderate input refused ({e}): {input:?}"
                    );
                }
            }
        }
    }

    /// Alg. 2: the estimator's result is the running maximum of −f_z / g + m_model over the
    /// accepted inputs from the start time until the window closes (recomputed here), finite,
    /// and errors only for non-finite input or a non-finite estimate.
    #[test]
    fn the_mass_estimate_is_the_running_maximum_of_the_window(
        window in positive(0.01, 3.0),
        gravity in positive(1.0, 20.0),
        start in prop_oneof![8 => 0.0..2.0f64, 1 => number(2.0)],
        inputs in prop::collection::vec(
            (prop_oneof![8 => 0.0..5.0f64, 1 => number(5.0)], number(200.0), number(2.0)),
            1..12,
        ),
    ) {
        let config = MassEstimatorConfig { window, gravity };
        let config_valid = [window, gravity].iter().all(|v| v.is_finite() && *v > 0.0);
        let estimator = MassEstimator::new(config);
        prop_assert_eq!(estimator.is_ok(), config_valid, "{:?}", estimator);
        let Ok(mut estimator) = estimator else { return Ok(()); };
        let started = estimator.start(start);
        prop_assert_eq!(started.is_ok(), start.is_finite());
        let mut sorted: Vec<MassInput> = inputs.clone();
        sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
        // The oracle: Alg. 2 from its description.
        let mut expected_max = 0.0f64;
        let mut expected_done: Option<f64> = None;
        for (time, force_z, model_mass) in sorted {
            let before = estimator;
            let result = estimator.update(time, force_z, model_mass);
            let finite = [time, force_z, model_mass].iter().all(|v| v.is_finite());
            match result {
                Ok(value) => {
                    prop_assert!(finite, "non-finite input accepted: {time} {force_z} {model_mass}");
                    if expected_done.is_none() && start.is_finite() && time >= start {
                        let m = -force_z / gravity + model_mass;
                        expected_max = expected_max.max(m);
                        if time - start >= window {
                            expected_done = Some(expected_max);
                        }
                    }
                    prop_assert_eq!(value, expected_done);
                    prop_assert_eq!(estimator.running_max(), expected_max);
                    if let Some(m) = value {
                        prop_assert!(m.is_finite());
                    }
                }
                Err(e) => {
                    prop_assert!(!e.to_string().is_empty());
                    prop_assert_eq!(estimator, before, "an error changed the estimator");
                    prop_assert!(
                        !(moderate(&[time, force_z, model_mass]) && gravity >= 1e-3),
                        "moderate input refused ({e}): {time} {force_z} {model_mass} g {gravity}"
                    );
                }
            }
        }
    }

    /// DRAGON (19)–(20) with a point-mass object: finite results or an error; removing the
    /// object again (the inverse update) gives back the robot's mass, CoG and inertia; a
    /// positive semi-definite inertia stays so.
    #[test]
    fn adding_then_removing_an_object_gives_back_the_robot(
        mass in positive(0.5, 20.0),
        inertia in inertia(),
        object_mass in positive(0.01, 5.0),
        position in vector3(2.0),
    ) {
        let valid = [mass, object_mass].iter().all(|m| m.is_finite() && *m > 0.0)
            && matrix_finite(&inertia)
            && all_finite(position.as_slice());
        match add_point_mass(mass, &inertia, object_mass, &position) {
            Ok(update) => {
                prop_assert!(valid, "invalid input accepted");
                prop_assert!(update.total_mass.is_finite() && update.total_mass > 0.0);
                prop_assert!(all_finite(update.cog_shift.as_slice()));
                prop_assert!(matrix_finite(&update.inertia), "{:?}", update.inertia);
                let sane = moderate(&[mass, object_mass])
                    && moderate(inertia.as_slice())
                    && moderate(position.as_slice())
                    && mass >= 1e-3 && object_mass >= 1e-3
                    && (inertia - inertia.transpose()).norm() <= 1e-12 * inertia.norm();
                if sane {
                    // Removing the object subtracts nearly equal terms when it outweighs the
                    // robot: the round-off grows with m_o / m.
                    let conditioning = 1.0 + object_mass / mass;
                    let scale = (inertia.norm() + (mass + object_mass) * position.norm_squared())
                        * conditioning;
                    let back = remove_point_mass(
                        update.total_mass, &update.inertia, object_mass,
                        &(position - update.cog_shift),
                    ).unwrap();
                    prop_assert!((back.total_mass - mass).abs() <= 1e-12 * (mass + object_mass));
                    prop_assert!(
                        (back.cog_shift + update.cog_shift).norm()
                            <= 1e-12 * (1.0 + position.norm()) * conditioning
                    );
                    prop_assert!(
                        (back.inertia - inertia).norm() <= 1e-9 * scale,
                        "{} vs {}", back.inertia, inertia
                    );
                    let min_before = inertia.symmetric_eigenvalues().min();
                    let min_after = update.inertia.symmetric_eigenvalues().min();
                    if min_before >= 0.0 {
                        prop_assert!(min_after >= -1e-12 * scale, "{min_after} < 0");
                    }
                }
            }
            Err(e) => {
                prop_assert!(!e.to_string().is_empty());
                let moderate_input = moderate(&[mass, object_mass])
                    && moderate(inertia.as_slice())
                    && moderate(position.as_slice());
                prop_assert!(!(valid && moderate_input), "moderate input refused ({e})");
            }
        }
    }
}

/// Found by the object-update property: a finite but huge object position (1e300 m) gave an
/// inertia of ±∞ and NaN, returned as a success. Now an error naming the update.
#[test]
fn an_overflowing_object_update_is_an_error() {
    let inertia = Matrix3::identity() * 1e-3;
    let far = Vector3::new(1e300, 0.0, 0.0);
    let e = add_point_mass(0.5, &inertia, 0.5, &far).unwrap_err();
    assert!(e.to_string().contains("object model update"), "{e}");
    let e = remove_point_mass(1.0, &inertia, 0.5, &far).unwrap_err();
    assert!(e.to_string().contains("object model update"), "{e}");
}

/// Found by the mass-estimation property's design: f_z = −1e300 N with g = 1e-300 m/s² gave
/// m̂ = +∞ as the final estimate. Now an error that leaves the estimator as it was.
#[test]
fn an_overflowing_mass_estimate_is_an_error() {
    let mut estimator = MassEstimator::new(MassEstimatorConfig {
        window: 1.0,
        gravity: 1e-300,
    })
    .unwrap();
    estimator.start(0.0).unwrap();
    let before = estimator;
    assert!(estimator.update(2.0, -1e300, 0.0).is_err());
    assert_eq!(estimator, before);
    assert_eq!(estimator.update(2.0, -1e-300, 0.0).unwrap(), Some(1.0));
}
