//! Property-based tests of the analysis crate's file readers (issue 18 item 1): the robot model
//! TOML (`parse_robot`), the RVM bar TOML (`BarSpec::from_toml_str`) and the URDF importer
//! (`parse_urdf`, then `into_any`, as `load_robot` does), fed random bytes, random text and
//! random mutations of the valid examples (`models/dragon_quad.toml`,
//! `models/dragon_quad_36n.toml`, `models/rvm_paper_bar.toml`, `shared/data/dragon_quad_2021.urdf`).
//! A file is what a user hands the tools, so a reader must never panic (proptest reports a panic
//! as a failure), must refuse every bad file with a message that says where the problem is, and
//! must keep that message short (no echo of a huge input): every error message here is non-empty
//! and under 1000 characters, and whatever is accepted is a valid model (finite, masses > 0).
//!
//! The mutations: (a) one numeric value (a TOML key or array element, a URDF attribute or one
//! of its numbers) replaced by NaN, ±∞, −1, 0, 1e309, a 400-digit number, a string, an empty
//! array or a long string; a non-finite or non-numeric value must be refused naming the key
//! (TOML: every key of its path, and its table or its line; URDF: `link NAME` or `joint NAME`,
//! the element and the attribute), and so must −1 (or 0) where the field must be positive (or
//! ≥ 0); elsewhere −1 and 0 may be accepted; (b) a line, a number, an attribute or an element
//! deleted; (c) truncation at a random byte; (d) a line duplicated; (e) a byte flipped or inserted:
//! accepted, or refused with a message naming a line, a key or an element.
//!
//! The case count is proptest's `PROPTEST_CASES` (default here 256 per property, a few seconds
//! in the test profile); `scripts/fuzz` runs the same properties with 10⁶ cases each.

#![allow(clippy::indexing_slicing, clippy::unwrap_used, clippy::panic)]

use std::ops::Range;
use std::sync::OnceLock;

use aerolink_analysis::model_file::{parse_robot, AnyRobot};
use aerolink_analysis::rvm::bar_file::BarSpec;
use aerolink_analysis::urdf::{parse_urdf, ImportOptions};
use aerolink_analysis::with_robot;
use aerolink_core::multilink::RobotModel;
use proptest::prelude::*;
use proptest::test_runner::Config;

use crate::common::quad_urdf_text;

/// The case count: `PROPTEST_CASES` when set (`scripts/fuzz`), else 256.
pub(crate) fn config() -> Config {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(256);
    Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    }
}

/// Longest error message allowed (a message must not echo a huge input).
pub(crate) const MAX_MESSAGE: usize = 1000;

pub(crate) const QUAD_TOML: &str = include_str!("../../../../../models/dragon_quad.toml");
pub(crate) const QUAD_36N_TOML: &str = include_str!("../../../../../models/dragon_quad_36n.toml");
pub(crate) const BAR_TOML: &str = include_str!("../../../../../models/rvm_paper_bar.toml");

pub(crate) fn urdf_text() -> &'static str {
    static TEXT: OnceLock<String> = OnceLock::new();
    TEXT.get_or_init(quad_urdf_text)
}

// ---------------------------------------------------------------------------------------------
// The three readers, each returning the error message or checking what it accepted.
// ---------------------------------------------------------------------------------------------

#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Kind {
    Robot,
    Bar,
    Urdf,
}

/// A robot as accepted must be valid: the core's validation passes again, masses > 0, finite.
pub(crate) fn check_robot(robot: &AnyRobot) -> Result<(), TestCaseError> {
    with_robot!(robot, m => {
        let p = *m.params();
        prop_assert!(RobotModel::new(p).is_ok(), "an accepted model does not validate: {p:?}");
        prop_assert!(m.total_mass().is_finite() && m.total_mass() > 0.0);
        for link in &p.links {
            for b in [&link.body, &link.gimbal.roll_module, &link.gimbal.pitch_module] {
                prop_assert!(b.mass.is_finite() && b.mass > 0.0, "{b:?}");
            }
        }
    });
    Ok(())
}

/// Reads `text` as `kind`: `Ok(None)` when accepted (and valid), `Ok(Some(message))` when
/// refused (the message is checked to be non-empty and short).
pub(crate) fn read(kind: Kind, text: &str) -> Result<Option<String>, TestCaseError> {
    let message = match kind {
        Kind::Robot => match parse_robot(text, "prop.toml") {
            Ok(robot) => return check_robot(&robot).map(|()| None),
            Err(e) => e.to_string(),
        },
        Kind::Bar => match BarSpec::from_toml_str(text, "prop.toml") {
            Ok(spec) => {
                prop_assert!(spec.bar.validate().is_ok(), "{spec:?}");
                prop_assert!(spec.damping.validate().is_ok(), "{spec:?}");
                prop_assert!((1..=8).contains(&spec.modes), "{spec:?}");
                prop_assert!(spec.max_position > 0.0 && spec.max_position <= spec.bar.length);
                for (j, m) in spec.modules.iter().enumerate() {
                    prop_assert!(m.validate(j, spec.max_position).is_ok(), "{spec:?}");
                }
                return Ok(None);
            }
            Err(e) => {
                prop_assert!(e.bad_input(), "{e}");
                e.to_string()
            }
        },
        Kind::Urdf => {
            match parse_urdf(text, &ImportOptions::default()).and_then(|r| r.into_any()) {
                Ok(robot) => return check_robot(&robot).map(|()| None),
                Err(e) => e.to_string(),
            }
        }
    };
    prop_assert!(!message.trim().is_empty(), "empty error message");
    prop_assert!(
        message.len() < MAX_MESSAGE,
        "error message of {} characters: {}…",
        message.len(),
        message.chars().take(300).collect::<String>()
    );
    Ok(Some(message))
}

mod mutations;
mod regressions;
mod slots;
use self::mutations::*;
use self::slots::*;

// ---------------------------------------------------------------------------------------------
// The properties.
// ---------------------------------------------------------------------------------------------

fn kind() -> BoxedStrategy<Kind> {
    prop_oneof![Just(Kind::Robot), Just(Kind::Bar), Just(Kind::Urdf)].boxed()
}

/// Text that looks a little like the files: their words, digits, punctuation.
fn file_like_text() -> BoxedStrategy<String> {
    let word = prop_oneof![
        Just("[[link]]\n".to_string()),
        Just("[bar]\n".to_string()),
        Just("[gimbal]\n".to_string()),
        Just("[joint]\n".to_string()),
        Just("[[module]]\n".to_string()),
        Just("mass = ".to_string()),
        Just("inertia = [".to_string()),
        Just("length = ".to_string()),
        Just("<robot name=\"r\">".to_string()),
        Just("<link name=\"link1\">".to_string()),
        Just("<joint name=\"joint1_pitch\" type=\"revolute\">".to_string()),
        Just("<inertial><mass value=\"".to_string()),
        Just("\"/>".to_string()),
        Just("</link>".to_string()),
        Just("</robot>".to_string()),
        "[-+0-9.eE]{1,12}",
        "[a-z_]{1,10}",
        "[ =,\\[\\]{}<>/\"\n]{1,3}",
    ];
    prop::collection::vec(word, 0..40)
        .prop_map(|w| w.concat())
        .boxed()
}

proptest! {
    #![proptest_config(config())]

    /// (1) Random bytes as each file kind: no panic, refused with a short message.
    #[test]
    fn random_bytes_are_refused_with_a_short_message(
        kind in kind(),
        bytes in prop::collection::vec(any::<u8>(), 0..512),
    ) {
        let text = String::from_utf8_lossy(&bytes);
        prop_assert!(read(kind, &text)?.is_some(), "random bytes accepted as {kind:?}: {text:?}");
    }

    /// (1) Random text made of the files' own words: no panic; refused with a short message
    /// (it is never a whole valid file).
    #[test]
    fn random_file_like_text_is_refused_with_a_short_message(
        kind in kind(),
        text in file_like_text(),
    ) {
        prop_assert!(read(kind, &text)?.is_some(), "random text accepted as {kind:?}: {text:?}");
    }

    /// (2a) One number of a TOML example replaced by a bad value: refused naming the key when
    /// the value is non-finite, not a number, or breaks the key's sign rule; otherwise accepted
    /// (and valid) or refused naming the key.
    #[test]
    fn a_bad_toml_number_is_refused_naming_the_key(
        file in 0..3usize,
        at in 0.0..1.0f64,
        bad in bad(),
    ) {
        let file = &toml_files()[file];
        let slot = pick(&file.slots, at);
        let text = splice(file.text, slot.span.clone(), &bad.toml());
        let result = read(file.kind, &text)?;
        if bad.must_refuse(slot.rule) {
            prop_assert!(result.is_some(), "{bad:?} at {slot:?} accepted");
        }
        if let Some(message) = result {
            prop_assert!(
                names_toml_slot(&message, &slot),
                "{bad:?} at {slot:?}: the message does not name the key: {message}"
            );
        }
    }

    /// (2a) One number of the URDF replaced by a bad value: refused naming the link or joint,
    /// the element and the attribute when the value is non-finite, not a number or breaks the
    /// attribute's sign rule; otherwise accepted (and valid) or refused naming an element.
    #[test]
    fn a_bad_urdf_number_is_refused_naming_the_attribute(
        at in 0.0..1.0f64,
        bad in bad(),
        whole in any::<bool>(),
    ) {
        let slot = pick(&urdf_scan().slots, at);
        // The token alone, or (sometimes) the whole attribute value.
        let span = if whole { slot.value.clone() } else { slot.span.clone() };
        let text = splice(urdf_text(), span, &bad.urdf());
        let result = read(Kind::Urdf, &text)?;
        if bad.must_refuse(slot.rule) {
            let message = result.ok_or_else(|| {
                TestCaseError::fail(format!("{bad:?} at {slot:?} accepted"))
            })?;
            prop_assert!(
                names_urdf_slot(&message, &slot),
                "{bad:?} at {slot:?}: the message does not name the attribute: {message}"
            );
        } else if let Some(message) = result {
            prop_assert!(
                names_urdf_something(&message),
                "{bad:?} at {slot:?}: the message names no element: {message}"
            );
        }
    }

    /// (2b–e) A TOML example with a line, a number or an element deleted, truncated, with a line
    /// duplicated or a byte flipped or inserted: accepted (and valid), or refused with a short
    /// message naming a line or a key.
    #[test]
    fn a_mutated_toml_file_is_valid_or_refused_naming_a_line_or_key(
        file in 0..3usize,
        m in mutation(),
    ) {
        let file = &toml_files()[file];
        let values: Vec<Range<usize>> = file.slots.iter().map(|s| s.span.clone()).collect();
        let text = mutate(file.text, &m, &values, &[]);
        if let Some(message) = read(file.kind, &text)? {
            prop_assert!(
                names_toml_something(&message, &file.names),
                "{m:?}: the message names no line or key: {message}"
            );
        }
    }

    /// (2b–e) The URDF with a line, an attribute or an element deleted, truncated, with a line
    /// duplicated or a byte flipped or inserted: accepted (and valid), or refused with a short
    /// message naming a line or an element.
    #[test]
    fn a_mutated_urdf_is_valid_or_refused_naming_a_line_or_element(m in mutation()) {
        let scan = urdf_scan();
        let text = mutate(urdf_text(), &m, &scan.attributes, &scan.empty_elements);
        if let Some(message) = read(Kind::Urdf, &text)? {
            prop_assert!(
                names_urdf_something(&message),
                "{m:?}: the message names no line or element: {message}"
            );
        }
    }

    /// (3) A huge token (a long key, value, attribute or element name) anywhere in a file: the
    /// message stays short.
    #[test]
    fn a_huge_token_is_not_echoed(
        file in 0..4usize,
        at in 0.0..1.0f64,
        len in 1000..20000usize,
        digits in any::<bool>(),
    ) {
        let token = if digits { "7".repeat(len) } else { "y".repeat(len) };
        let (kind, text) = if file < 3 {
            (toml_files()[file].kind, toml_files()[file].text)
        } else {
            (Kind::Urdf, urdf_text())
        };
        // At a random byte boundary.
        let mut i = ((at * text.len() as f64) as usize).min(text.len());
        while !text.is_char_boundary(i) {
            i -= 1;
        }
        let mutated = splice(text, i..i, &token);
        read(kind, &mutated)?;
    }
}

// ---------------------------------------------------------------------------------------------
// The scanners find what they should (so that a property cannot pass on an empty list).
// ---------------------------------------------------------------------------------------------

#[test]
fn the_scanners_find_every_number_of_the_examples() {
    let quad = &toml_files()[0];
    // [gimbal]: roll_origin 3, pitch_offset, 3 limits of 2, rotor_mass, rotor_arm, 2 modules
    // of 1 + 3 + 6; each [[link]]: 1 + 3 + 6.
    let gimbal = quad.slots.iter().filter(|s| s.table == "[gimbal]").count();
    assert_eq!(gimbal, 3 + 1 + 2 + 2 + 2 + 1 + 1 + 20, "{:?}", quad.slots);
    assert_eq!(
        quad.slots
            .iter()
            .filter(|s| s.table == "[[link]] 4")
            .count(),
        10
    );
    assert!(quad
        .slots
        .iter()
        .any(|s| s.path == ["roll_module", "inertia"]
            && s.index == Some(4)
            && s.rule == Rule::Finite));
    assert_eq!(toml_files()[2].slots.len(), 9 + 2 * 4);
    let urdf = urdf_scan();
    // 29 links: mass, 6 inertias; 88 origins of 6 numbers; 28 axes; 18 limits; 14 dynamics.
    let count = |e: &str| urdf.slots.iter().filter(|s| s.element == e).count();
    assert_eq!(count("mass"), 29);
    assert_eq!(count("inertia"), 29 * 6);
    assert_eq!(count("limit"), 18 * 4);
    assert!(urdf
        .slots
        .iter()
        .any(|s| s.owner == "joint rotor3" && s.attr == "upper" && s.rule == Rule::Positive));
    assert!(
        urdf.slots
            .iter()
            .any(|s| s.owner == "link gimbal2_roll_module"
                && s.ancestors == ["collision", "geometry"])
    );
    for f in toml_files() {
        assert!(
            read(f.kind, f.text).unwrap().is_none(),
            "an example is refused"
        );
    }
    assert!(read(Kind::Urdf, urdf_text()).unwrap().is_none());
}
