//! Property-based tests of the RVM side of the core (issue 18 item 1): the modal model of the bar
//! with modules (RVM (5)), the gravity feed-forward of RVM Sec. IV-A, the state space and the
//! Theorem 2 gramian, the vibration controller of RVM Sec. IV-D, and the RVM messages'
//! `validate` (any bit pattern in any field). Bars range over nine orders of magnitude of
//! stiffness and mass per length, with NaN, ±∞, subnormals, ±0 and 1e±300 mixed in.
//!
//! Each property: no panic; an accepted input gives finite results that meet a check computed
//! here by another route — the bare cantilever's closed-form frequencies (βₙL = 1.8751…,
//! 4.6941…), Rayleigh's monotonicity (adding module mass or inertia lowers no frequency), the
//! clamped end (φ(0) = φ'(0) = 0), a tip deflection of zero with the feed-forward, the control
//! law written out by hand, and an oracle of each message's documentation; an input of sane size
//! is never refused.
//!
//! Case count: `PROPTEST_CASES` (256 by default; `scripts/fuzz` runs 10⁶).

#![allow(clippy::indexing_slicing, clippy::unwrap_used, clippy::panic)]

use aerolink_core::beam::{
    gravity_feedforward, BarParams, Damping, ModalBeam, ModalStateSpace, RvmModule,
    VibrationController,
};
use aerolink_core::messages::{
    ControllerStatus, MessageHeader, MessageKind, RvmSetpoint, RvmState, MAX_MODES, MAX_MODULES,
    MESSAGE_VERSION,
};
use nalgebra::{SMatrix, Vector2};
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;

use crate::properties::{all_finite, config, number, special, wire_array, wire_f64};

/// βₙL of a clamped-free Euler–Bernoulli beam, the first two roots of cos βL cosh βL = −1.
const CANTILEVER_BETA_L: [f64; 2] = [1.875_104_068_711_961, 4.694_091_132_974_175];

/// A positive quantity: mostly `nominal` times a factor of 10^[-decades, decades], sometimes
/// [`special`] or negative.
fn scaled(nominal: f64, decades: f64) -> BoxedStrategy<f64> {
    prop_oneof![
        8 => (-decades..decades).prop_map(move |e| nominal * 10f64.powf(e)),
        1 => special(),
        1 => -1e3..0.0f64,
    ]
    .boxed()
}

/// The paper's aluminium bar (RVM Sec. V) scaled, or with absurd fields.
fn bar() -> BoxedStrategy<BarParams> {
    let paper = BarParams::rvm_paper();
    (
        scaled(paper.youngs_modulus, 3.0),
        scaled(paper.second_moment, 3.0),
        scaled(paper.density, 2.0),
        scaled(paper.area, 2.0),
        scaled(paper.length, 1.0),
    )
        .prop_map(|(e, i, rho, a, l)| BarParams {
            youngs_modulus: e,
            second_moment: i,
            density: rho,
            area: a,
            length: l,
        })
        .boxed()
}

/// Two modules: positions as a fraction of the length (mostly on the bar), masses, inertias,
/// thrust angles.
fn modules() -> BoxedStrategy<[(f64, f64, f64, f64); 2]> {
    let module = (
        prop_oneof![8 => 0.02..1.0f64, 1 => number(2.0)],
        prop_oneof![8 => 0.0..1.0f64, 1 => number(1.0), 1 => (0.0..15.0f64).prop_map(|e| 10f64.powf(e))],
        prop_oneof![8 => 0.0..0.01f64, 1 => number(0.01), 1 => (0.0..15.0f64).prop_map(|e| 10f64.powf(e))],
        prop_oneof![8 => -1.0..1.0f64, 1 => number(3.0)],
    );
    [module.clone(), module].boxed()
}

fn bar_valid(b: &BarParams) -> bool {
    [
        b.youngs_modulus,
        b.second_moment,
        b.density,
        b.area,
        b.length,
    ]
    .iter()
    .all(|v| v.is_finite() && *v > 0.0)
}

/// Within the scaled ranges above (the paper's bar times 10^±3 at most).
fn bar_sane(b: &BarParams) -> bool {
    let paper = BarParams::rvm_paper();
    let ratio = |v: f64, p: f64| v / p > 1e-3 - 1e-12 && v / p < 1e3 + 1e-9;
    bar_valid(b)
        && ratio(b.youngs_modulus, paper.youngs_modulus)
        && ratio(b.second_moment, paper.second_moment)
        && ratio(b.density, paper.density)
        && ratio(b.area, paper.area)
        && ratio(b.length, paper.length)
}

fn relative(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
}

/// The tip deflection Φ(l_f) δ_e with δ_e = K⁻¹ (b_δm λ − g_δ) recomputed here from the modal
/// model (ωᵢ², Φ at the modules and the tip, the modal load) for the feed-forward's thrusts λ,
/// and the same without thrust (RVM Sec. IV-A): (after, before).
fn tip_deflections(
    beam: &ModalBeam<2, 2>,
    ff: &aerolink_core::beam::GravityFeedforward<2, 2>,
    angle: f64,
    gravity: f64,
) -> (f64, f64) {
    let omega = beam.omega();
    let b = beam.phi_at_modules().unwrap();
    let phi_tip = beam.values_at(beam.bar().length).unwrap().phi;
    let g = beam.modal_load() * (gravity * angle.cos());
    let mut after = 0.0;
    let mut before = 0.0;
    for i in 0..2 {
        let mut force = -g[i];
        for (k, module) in beam.modules().iter().enumerate() {
            force += b[(i, k)] * module.thrust_angle.cos() * ff.thrusts[k];
        }
        after += phi_tip[i] * force / (omega[i] * omega[i]);
        before -= phi_tip[i] * g[i] / (omega[i] * omega[i]);
    }
    (after, before)
}

proptest! {
    #![proptest_config(config())]

    /// The bare cantilever has the closed-form frequencies ωₙ = (βₙL)² √(EI / ρA) / L²; the bar
    /// with two modules frequencies no higher (Rayleigh), and both are clamped at x = 0. Invalid
    /// bars and modules are refused, sane ones never.
    #[test]
    fn the_modal_model_meets_the_closed_form_and_rayleigh(bar in bar(), modules in modules()) {
        let bare = ModalBeam::<2, 0>::new(bar, []);
        match &bare {
            Ok(_) => prop_assert!(bar_valid(&bar), "invalid bar accepted: {bar:?}"),
            Err(e) => prop_assert!(!bar_sane(&bar), "sane bar refused ({e}): {bar:?}"),
        }
        let Ok(bare) = bare else { return Ok(()); };
        let omega = bare.omega();
        prop_assert!(omega[0] > 0.0 && omega[0] < omega[1] && omega[1].is_finite());
        // The closed-form and Rayleigh checks hold to 1e-9 for sane bars; a valid but absurd
        // bar (ρ = 1e300 kg/m³: ω ≈ 1e-146 rad/s, ω² near the underflow) only has to give
        // finite, ascending frequencies or an error.
        if !bar_sane(&bar) {
            return Ok(());
        }
        for (n, beta_l) in CANTILEVER_BETA_L.iter().enumerate() {
            let closed = beta_l * beta_l
                * (bar.flexural_rigidity() / bar.mass_per_length()).sqrt()
                / (bar.length * bar.length);
            prop_assert!(
                relative(omega[n], closed) <= 1e-9,
                "mode {}: {} rad/s, closed form {} ({:?})", n + 1, omega[n], closed, bar
            );
        }
        let built = modules.map(|(fraction, mass, inertia, angle)| RvmModule {
            position: fraction * bar.length,
            mass,
            inertia,
            thrust_angle: angle,
        });
        let clamp_gap = aerolink_core::beam::modes::MERGE_TOLERANCE * bar.length;
        let modules_valid = built.iter().all(|m| {
            m.position.is_finite() && m.position > clamp_gap && m.position <= bar.length
                && m.mass.is_finite() && m.mass >= 0.0
                && m.inertia.is_finite() && m.inertia >= 0.0
                && m.thrust_angle.is_finite()
        });
        let bar_mass = bar.mass_per_length() * bar.length;
        let modules_sane = modules_valid
            && built.iter().all(|m| {
                m.mass <= 1e12 * bar_mass && m.inertia <= 1e12 * bar_mass * bar.length * bar.length
            });
        let loaded = ModalBeam::<2, 2>::new(bar, built);
        match &loaded {
            Ok(beam) => {
                prop_assert!(modules_sane, "invalid modules accepted: {built:?}");
                let with = beam.omega();
                prop_assert!(with[0] > 0.0 && with[0] < with[1] && with[1].is_finite());
                // Segments shorter than 1e-2 l_f (and longer than the merge tolerance) are known
                // to 2e-5 only (`MERGE_TOLERANCE`; the probe below measured 1.5e-5 at worst).
                let (a, b) = (built[0].position.min(built[1].position), built[0].position.max(built[1].position));
                let merge = aerolink_core::beam::modes::MERGE_TOLERANCE * bar.length;
                let shortest = [a, b - a, bar.length - b]
                    .into_iter()
                    .filter(|gap| *gap > merge)
                    .fold(f64::INFINITY, f64::min);
                let tolerance = if shortest >= 1e-2 * bar.length { 1e-9 } else { 5e-5 };
                for n in 0..2 {
                    prop_assert!(
                        with[n] <= omega[n] * (1.0 + tolerance),
                        "mode {}: {} rad/s with modules above the bare {}", n + 1, with[n], omega[n]
                    );
                }
                let clamped = beam.values_at(0.0).unwrap();
                let tip = beam.values_at(bar.length).unwrap();
                let scale = tip.phi.amax().max(f64::MIN_POSITIVE);
                prop_assert!(clamped.phi.amax() <= 1e-9 * scale, "φ(0) = {}", clamped.phi);
                prop_assert!(
                    clamped.dphi.amax() * bar.length <= 1e-9 * scale,
                    "φ'(0) = {}", clamped.dphi
                );
                // The controller side built on it: the gravity feed-forward zeroes the tip.
                for angle in [0.0, 0.7] {
                    if let Ok(ff) = gravity_feedforward(beam, angle, 9.80665) {
                        prop_assert!(all_finite(ff.thrusts.as_slice()));
                        let (after, before) = tip_deflections(beam, &ff, angle, 9.80665);
                        prop_assert!(
                            after.abs() <= 1e-9 * before.abs().max(1e-300),
                            "tip {after} m after, {before} m before"
                        );
                    }
                }
                if let Ok(space) = ModalStateSpace::<2, 2, 4>::new(beam, Damping::Ratio(0.02)) {
                    if let Ok(gramian) = space.theorem2_gramian() {
                        prop_assert!(gramian.trace_state().is_finite());
                        prop_assert!(gramian.trace_energy().is_finite());
                    }
                }
            }
            Err(e) => {
                prop_assert!(!e.to_string().is_empty());
                prop_assert!(
                    !(modules_sane && bar_sane(&bar)),
                    "sane bar and modules refused ({e}): {bar:?} {built:?}"
                );
            }
        }
    }

    /// The feed-forward refuses a non-finite angle or gravity and otherwise meets the tip.
    #[test]
    fn the_gravity_feedforward_zeroes_the_tip_or_refuses(
        angle in number(3.2),
        gravity in prop_oneof![8 => 0.0..20.0f64, 2 => number(20.0)],
        fractions in [0.05..1.0f64, 0.05..1.0],
    ) {
        let bar = BarParams::rvm_paper();
        let modules = fractions.map(|f| RvmModule::new(f * bar.length, 0.3, 1e-3));
        let beam = ModalBeam::<2, 2>::new(bar, modules).unwrap();
        match gravity_feedforward(&beam, angle, gravity) {
            Ok(ff) => {
                prop_assert!(angle.is_finite() && gravity.is_finite());
                prop_assert!(all_finite(ff.thrusts.as_slice()) && all_finite(ff.delta_e.as_slice()));
                let (after, before) = tip_deflections(&beam, &ff, angle, gravity);
                prop_assert!(
                    after.abs() <= 1e-9 * before.abs() + 1e-300,
                    "tip {after} m after, {before} m before"
                );
            }
            Err(e) => {
                prop_assert!(!e.to_string().is_empty());
                prop_assert!(
                    !(angle.abs() <= 1e3 && gravity.abs() <= 1e3),
                    "sane angle {angle} / gravity {gravity} refused ({e})"
                );
            }
        }
    }

    /// RVM Sec. IV-D: λ = λ_ff − K [δ̇; δ − δ_e] written out here entry by entry; non-finite
    /// gains or states refused; a finite output or an error, never a NaN thrust.
    #[test]
    fn the_vibration_controller_is_its_control_law_or_an_error(
        gain in prop::collection::vec(number(100.0), 8),
        feedforward in [number(20.0), number(20.0)],
        delta_e in [number(0.1), number(0.1)],
        delta_dot in [number(1.0), number(1.0)],
        delta in [number(0.1), number(0.1)],
    ) {
        let k = SMatrix::<f64, 2, 4>::from_row_slice(&gain);
        let ff = Vector2::from(feedforward);
        let de = Vector2::from(delta_e);
        let controller = VibrationController::<2, 2, 4>::new(k, ff, de);
        let parameters_finite = all_finite(&gain) && all_finite(&feedforward) && all_finite(&delta_e);
        prop_assert_eq!(controller.is_ok(), parameters_finite);
        let Ok(controller) = controller else { return Ok(()); };
        let result = controller.thrusts(&Vector2::from(delta_dot), &Vector2::from(delta));
        let x = [delta_dot[0], delta_dot[1], delta[0] - delta_e[0], delta[1] - delta_e[1]];
        let expected: [f64; 2] = core::array::from_fn(|row| {
            feedforward[row] - (0..4).map(|c| gain[row * 4 + c] * x[c]).sum::<f64>()
        });
        match result {
            Ok(u) => {
                prop_assert!(all_finite(u.as_slice()));
                for row in 0..2 {
                    let scale = feedforward[row].abs()
                        + (0..4).map(|c| (gain[row * 4 + c] * x[c]).abs()).sum::<f64>();
                    prop_assert!((u[row] - expected[row]).abs() <= 1e-12 * scale.max(1e-300));
                }
            }
            Err(e) => {
                prop_assert!(!e.to_string().is_empty());
                prop_assert!(
                    !(all_finite(&delta_dot) && all_finite(&delta) && all_finite(&expected)),
                    "finite state and output refused ({e})"
                );
            }
        }
    }
}

/// A header as it may arrive: mostly right for `kind`, sometimes any value, sometimes another
/// kind.
fn header(kind: MessageKind, other: MessageKind) -> BoxedStrategy<MessageHeader> {
    prop_oneof![
        8 => (any::<u64>(), any::<u64>()).prop_map(move |(s, t)| MessageHeader::new(kind, s, t)),
        1 => (any::<u32>(), any::<u32>(), any::<u64>()).prop_map(|(v, k, s)| MessageHeader {
            version: v,
            kind: k,
            sequence: s,
            timestamp_ns: 0,
        }),
        1 => Just(MessageHeader::new(other, 1, 1)),
    ]
    .boxed()
}

fn count(max: usize) -> BoxedStrategy<u32> {
    prop_oneof![8 => 0..=max as u32 + 1, 1 => any::<u32>()].boxed()
}

fn rvm_setpoint() -> BoxedStrategy<RvmSetpoint> {
    (
        header(MessageKind::RvmSetpoint, MessageKind::RvmState),
        count(MAX_MODULES),
        count(MAX_MODES),
        wire_array::<MAX_MODULES>(60.0),
        wire_array::<MAX_MODES>(1.0),
        prop_oneof![8 => -0.2..1.2f64, 2 => wire_f64(1.0)],
        prop_oneof![8 => 1.0..80.0f64, 2 => wire_f64(80.0)],
    )
        .prop_map(
            |(header, modules, modes, ff, target, gain, max)| RvmSetpoint {
                header,
                module_count: modules,
                mode_count: modes,
                thrust_feedforward: ff,
                modal_target: target,
                gain_scale: gain,
                max_thrust: max,
            },
        )
        .boxed()
}

/// What `RvmSetpoint::validate` must accept, from its documentation.
fn rvm_setpoint_is_valid(m: &RvmSetpoint) -> bool {
    let modules = m.module_count as usize;
    let modes = m.mode_count as usize;
    m.header.version == MESSAGE_VERSION
        && m.header.kind == MessageKind::RvmSetpoint as u32
        && (1..=MAX_MODULES).contains(&modules)
        && modes <= MAX_MODES
        && m.max_thrust.is_finite()
        && m.max_thrust > 0.0
        && m.thrust_feedforward[..modules]
            .iter()
            .all(|f| f.is_finite() && f.abs() <= m.max_thrust)
        && all_finite(&m.modal_target[..modes])
        && m.gain_scale.is_finite()
        && (0.0..=1.0).contains(&m.gain_scale)
}

fn rvm_state() -> BoxedStrategy<RvmState> {
    (
        header(MessageKind::RvmState, MessageKind::RvmSetpoint),
        count(MAX_MODULES),
        count(MAX_MODES),
        (wire_f64(100.0), wire_f64(0.5)),
        (
            wire_array::<MAX_MODES>(1.0),
            wire_array::<MAX_MODES>(10.0),
            wire_array::<MAX_MODULES>(60.0),
        ),
        prop_oneof![8 => 0..5u32, 1 => any::<u32>()],
        prop_oneof![8 => Just(0u32), 1 => any::<u32>()],
    )
        .prop_map(
            |(
                header,
                modules,
                modes,
                (time, tip),
                (position, velocity, thrust),
                status,
                reserved,
            )| {
                RvmState {
                    header,
                    module_count: modules,
                    mode_count: modes,
                    time,
                    modal_position: position,
                    modal_velocity: velocity,
                    thrust,
                    tip_deflection: tip,
                    status,
                    reserved,
                }
            },
        )
        .boxed()
}

/// What `RvmState::validate` must accept, from its documentation: header, counts, a known
/// status and every number finite (the reserved word is not checked).
fn rvm_state_is_valid(m: &RvmState) -> bool {
    let known = [
        ControllerStatus::Waiting,
        ControllerStatus::Tracking,
        ControllerStatus::HoverTimeout,
        ControllerStatus::Failed,
    ]
    .iter()
    .any(|s| *s as u32 == m.status);
    m.header.version == MESSAGE_VERSION
        && m.header.kind == MessageKind::RvmState as u32
        && (1..=MAX_MODULES).contains(&(m.module_count as usize))
        && (m.mode_count as usize) <= MAX_MODES
        && known
        && all_finite(&[m.time, m.tip_deflection])
        && all_finite(&m.modal_position)
        && all_finite(&m.modal_velocity)
        && all_finite(&m.thrust)
}

/// `validate`'s verdict against the oracle's: equal, and a refusal has a message.
fn check_verdict<M: core::fmt::Debug>(
    verdict: Result<(), aerolink_core::Error>,
    valid: bool,
    message: &M,
) -> Result<(), TestCaseError> {
    prop_assert_eq!(verdict.is_ok(), valid, "{:?}: {:?}", verdict, message);
    if let Err(e) = verdict {
        prop_assert!(!e.to_string().is_empty());
    }
    Ok(())
}

proptest! {
    #![proptest_config(config())]

    /// RVM setpoints as they may arrive: accepted exactly when valid (the oracle above).
    #[test]
    fn rvm_setpoints_are_accepted_exactly_when_valid(message in rvm_setpoint()) {
        check_verdict(message.validate(), rvm_setpoint_is_valid(&message), &message)?;
    }

    /// RVM states as they may arrive: accepted exactly when valid (the oracle above).
    #[test]
    fn rvm_states_are_accepted_exactly_when_valid(message in rvm_state()) {
        check_verdict(message.validate(), rvm_state_is_valid(&message), &message)?;
    }
}

/// Found by the modal-model property: a module at x = 1e-323 m (valid then: 0 < x ≤ l_f) made
/// a segment of length ≈ 0 and the solver failed with an internal "singular" message. Modules
/// within `MERGE_TOLERANCE` l_f of the clamp are now refused, naming the position.
#[test]
fn a_module_at_the_clamp_is_refused_naming_its_position() {
    let bar = BarParams::rvm_paper();
    let massless = RvmModule::new(0.04, 0.0, 0.0);
    for x in [1e-323, 1e-4] {
        let e = ModalBeam::<2, 2>::new(bar, [massless, RvmModule::new(x, 5.0, 1.0)]).unwrap_err();
        assert!(e.to_string().contains("module position"), "{e}");
    }
    assert!(ModalBeam::<2, 2>::new(bar, [massless, RvmModule::new(1e-3, 5.0, 1.0)]).is_ok());
}

/// Found by a review of the merge: (a) modules joined the first node within the tolerance and
/// moved it, so nodes could end up closer than the tolerance and the result depended on the
/// modules' order; (b) a module merged into the free end was moved there (a first-order error,
/// ω₁ about 3.5e-4 low at the edge of the band). Now the frequencies are the same in every
/// order, and continuous (to the documented 2e-5) where a module enters the band of a
/// neighbour or of the free end.
#[test]
fn merged_modules_are_continuous_across_the_band_and_independent_of_the_order() {
    let bar = BarParams::rvm_paper();
    let band = aerolink_core::beam::modes::MERGE_TOLERANCE * bar.length;
    let m = |x: f64| RvmModule::new(x, 0.6, 4.9e-3);
    let omega3 = |modules: [RvmModule; 3]| ModalBeam::<2, 3>::new(bar, modules).unwrap().omega();
    let (a, b, c) = (m(1.0), m(1.0 + 1.2 * band), m(1.0 + 0.6 * band));
    let reference = omega3([a, b, c]);
    for order in [[a, c, b], [b, a, c], [b, c, a], [c, a, b], [c, b, a]] {
        assert_eq!(omega3(order), reference, "{order:?}");
    }
    let omega2 = |modules: [RvmModule; 2]| ModalBeam::<2, 2>::new(bar, modules).unwrap().omega();
    for (inside, outside) in [
        // The second module at 0.99 / 1.01 bands from the first, then from the free end.
        (
            [m(1.0), m(1.0 + 0.99 * band)],
            [m(1.0), m(1.0 + 1.01 * band)],
        ),
        (
            [m(1.0), m(bar.length - 0.99 * band)],
            [m(1.0), m(bar.length - 1.01 * band)],
        ),
    ] {
        let (w_in, w_out) = (omega2(inside), omega2(outside));
        for n in 0..2 {
            assert!(
                relative(w_in[n], w_out[n]) <= 2e-5,
                "mode {}: {} vs {}",
                n + 1,
                w_in[n],
                w_out[n]
            );
        }
    }
}

/// Found by the modal-model property: a 1e300 kg module (valid: finite, ≥ 0) gave a second
/// frequency above the bare bar's, against Rayleigh's theorem (the root count lost a root in
/// the round-off). Modules heavier than 1e12 times the bar are now refused, naming the mass.
#[test]
fn a_module_far_heavier_than_the_bar_is_refused() {
    let bar = BarParams::rvm_paper();
    let bar_mass = bar.mass_per_length() * bar.length;
    let light = RvmModule::new(1.4, 0.0, 0.0);
    let e = ModalBeam::<2, 2>::new(bar, [RvmModule::new(1.3, 1e300, 0.0), light]).unwrap_err();
    assert!(e.to_string().contains("module mass"), "{e}");
    let e = ModalBeam::<2, 2>::new(bar, [RvmModule::new(1.3, 0.0, 1e300), light]).unwrap_err();
    assert!(e.to_string().contains("module inertia"), "{e}");
    // At the limit the model is still built and obeys Rayleigh.
    let heavy = RvmModule::new(1.3, 1e12 * bar_mass, 0.0);
    let bare = ModalBeam::<2, 0>::new(bar, []).unwrap().omega();
    let loaded = ModalBeam::<2, 2>::new(bar, [heavy, light]).unwrap().omega();
    assert!(loaded[0] < bare[0] && loaded[1] <= bare[1] * (1.0 + 1e-9));
}

/// The bar of the long fuzz run's failure with two close modules (E 24×, ρ 52×, A 5.6× the
/// paper's bar).
const FUZZ_BAR: BarParams = BarParams {
    youngs_modulus: 1672713390865.7803,
    second_moment: 9e-11,
    density: 140885.92302849493,
    area: 0.00067526144199327,
    length: 2.0,
};

/// Probe (not an acceptance; `cargo test -p aerolink-core --test it probe_close -- --ignored
/// --nocapture`): relative error of ω₁, ω₂ with massless modules `h` from an end or from each
/// other against the bare cantilever, for the bar the long fuzz run found; the figures are in
/// the doc of `MERGE_TOLERANCE`.
#[test]
#[ignore]
fn probe_close_massless_modules() {
    let bar = FUZZ_BAR;
    let bare = ModalBeam::<2, 0>::new(bar, []).unwrap().omega();
    for e in [-3.52, -3.4, -3.0, -2.5, -2.0] {
        let h = 10f64.powf(e) * bar.length;
        for x in [h, bar.length - h] {
            let b = ModalBeam::<2, 2>::new(
                bar,
                [RvmModule::new(x, 0.0, 0.0), RvmModule::new(1.0, 0.0, 0.0)],
            )
            .unwrap();
            let w = b.omega();
            println!(
                "end x {x} h/L 1e{e}: rel err {:.1e} {:.1e}",
                relative(w[0], bare[0]),
                relative(w[1], bare[1])
            );
        }
    }
    for x in [0.035, 0.5, 1.5] {
        for e in [-9.0, -6.0, -4.0, -3.52, -3.4, -3.2, -3.0, -2.5, -2.0] {
            let h = 10f64.powf(e) * bar.length;
            let beam = ModalBeam::<2, 2>::new(
                bar,
                [RvmModule::new(x, 0.0, 0.0), RvmModule::new(x + h, 0.0, 0.0)],
            );
            match beam {
                Ok(b) => {
                    let w = b.omega();
                    println!(
                        "x {x} h/L 1e{e}: rel err {:.1e} {:.1e}",
                        relative(w[0], bare[0]),
                        relative(w[1], bare[1])
                    );
                }
                Err(err) => println!("x {x} h/L 1e{e}: {err}"),
            }
        }
    }
}

/// Found by the long fuzz run: two massless modules 3.9 µm apart (2e-6 l_f, beyond the merge
/// tolerance of then 1e-9 l_f) gave ω₁ 2.4e-5 above the bare bar's; 1e-5 … 1e-8 l_f apart the
/// roots were wrong by 50–500 %, without an error. Close modules are now one node.
#[test]
fn two_massless_modules_a_few_micrometres_apart_leave_the_bare_cantilever() {
    let bar = FUZZ_BAR;
    let bare = ModalBeam::<2, 0>::new(bar, []).unwrap().omega();
    for (x1, x2) in [
        (0.035_006_743_763_187_51, 0.035_010_602_986_408_64),
        (1.5, 1.5 + 2e-5),
    ] {
        let beam = ModalBeam::<2, 2>::new(
            bar,
            [RvmModule::new(x1, 0.0, 0.0), RvmModule::new(x2, 0.0, 0.0)],
        )
        .unwrap();
        for n in 0..2 {
            assert!(
                relative(beam.omega()[n], bare[n]) <= 1e-12,
                "mode {}",
                n + 1
            );
        }
    }
}

/// Found by the long fuzz run: E = 5e-324 Pa with I = 1e300 m⁴ and A = 1e300 m² (each field
/// valid) gave EI/ρA = 0 and a model whose frequencies were all 0. Now an error.
#[test]
fn a_bar_whose_products_underflow_is_refused() {
    let bar = BarParams {
        youngs_modulus: 5e-324,
        second_moment: 1e300,
        density: 2700.0,
        area: 1e300,
        length: 2.0,
    };
    let e = ModalBeam::<2, 0>::new(bar, []).unwrap_err();
    assert!(e.to_string().contains("EI"), "{e}");
}
