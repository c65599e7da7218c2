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
fn config() -> Config {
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
const MAX_MESSAGE: usize = 1000;

const QUAD_TOML: &str = include_str!("../../../../models/dragon_quad.toml");
const QUAD_36N_TOML: &str = include_str!("../../../../models/dragon_quad_36n.toml");
const BAR_TOML: &str = include_str!("../../../../models/rvm_paper_bar.toml");

fn urdf_text() -> &'static str {
    static TEXT: OnceLock<String> = OnceLock::new();
    TEXT.get_or_init(quad_urdf_text)
}

// ---------------------------------------------------------------------------------------------
// The three readers, each returning the error message or checking what it accepted.
// ---------------------------------------------------------------------------------------------

#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Robot,
    Bar,
    Urdf,
}

/// A robot as accepted must be valid: the core's validation passes again, masses > 0, finite.
fn check_robot(robot: &AnyRobot) -> Result<(), TestCaseError> {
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
fn read(kind: Kind, text: &str) -> Result<Option<String>, TestCaseError> {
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

// ---------------------------------------------------------------------------------------------
// Where the numbers are: TOML keys and array elements, URDF attributes.
// ---------------------------------------------------------------------------------------------

/// What a value must be for the file to be valid.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Rule {
    /// > 0 (masses, inertia diagonals, lengths, limits of thrust, torque and speed, E, ρ).
    Positive,
    /// ≥ 0 (a minimum thrust, damping, a module's mass, a count that may be 0).
    NonNegative,
    /// Any finite value (coordinates, angles, products of inertia); −1 or 0 may still be refused
    /// by a rule on several values (unit axes, ordered limits, positive definite inertias).
    Finite,
}

/// One number of a TOML file.
#[derive(Debug, Clone)]
struct TomlSlot {
    /// Bytes of the number in the text.
    span: Range<usize>,
    /// 1-based line.
    line: usize,
    /// `""` (top level), `[gimbal]`, `[[link]] 2`, …
    table: String,
    /// Keys from the table down, e.g. `["roll_module", "inertia"]`.
    path: Vec<String>,
    /// Element of an array.
    index: Option<usize>,
    rule: Rule,
}

fn robot_rule(path: &[String], index: Option<usize>) -> Rule {
    let leaf = path.last().map_or("", String::as_str);
    match (leaf, index) {
        ("gravity" | "mass" | "rotor_mass" | "rotor_arm" | "max_torque" | "max_speed", _) => {
            Rule::Positive
        }
        ("inertia", Some(0..=2)) | ("thrust_limits", Some(1)) => Rule::Positive,
        ("thrust_limits", Some(0)) | ("base_link", _) => Rule::NonNegative,
        _ => Rule::Finite,
    }
}

fn bar_rule(path: &[String], _index: Option<usize>) -> Rule {
    match path.last().map_or("", String::as_str) {
        "length" | "youngs_modulus" | "density" | "width" | "thickness" | "second_moment"
        | "area" | "max_position" | "position" => Rule::Positive,
        "modes" | "damping_ratio" | "rayleigh_alpha" | "rayleigh_beta" | "mass" | "inertia" => {
            Rule::NonNegative
        }
        _ => Rule::Finite,
    }
}

/// A scanner of one TOML line (the subset the example files use: keys, numbers, strings,
/// arrays, inline tables), recording the numbers.
struct LineScanner<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl LineScanner<'_> {
    fn skip_ws(&mut self) {
        while self.pos < self.bytes.len() && self.bytes[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
    }

    fn key(&mut self) -> String {
        self.skip_ws();
        let start = self.pos;
        while self.pos < self.bytes.len()
            && (self.bytes[self.pos].is_ascii_alphanumeric()
                || b"_-".contains(&self.bytes[self.pos]))
        {
            self.pos += 1;
        }
        String::from_utf8_lossy(&self.bytes[start..self.pos]).into_owned()
    }

    fn expect(&mut self, c: u8) {
        self.skip_ws();
        assert!(
            self.bytes.get(self.pos) == Some(&c),
            "scanner: expected {}",
            c as char
        );
        self.pos += 1;
    }

    /// A value at `path`; pushes `(span in the line, path, index)` of every number.
    fn value(
        &mut self,
        path: &mut Vec<String>,
        index: Option<usize>,
        out: &mut Vec<(Range<usize>, Vec<String>, Option<usize>)>,
    ) {
        self.skip_ws();
        match self.bytes[self.pos] {
            b'{' => {
                self.pos += 1;
                loop {
                    self.skip_ws();
                    if self.bytes[self.pos] == b'}' {
                        self.pos += 1;
                        break;
                    }
                    let k = self.key();
                    self.expect(b'=');
                    path.push(k);
                    self.value(path, None, out);
                    path.pop();
                    self.skip_ws();
                    if self.bytes[self.pos] == b',' {
                        self.pos += 1;
                    }
                }
            }
            b'[' => {
                self.pos += 1;
                let mut i = 0;
                loop {
                    self.skip_ws();
                    if self.bytes[self.pos] == b']' {
                        self.pos += 1;
                        break;
                    }
                    self.value(path, Some(i), out);
                    i += 1;
                    self.skip_ws();
                    if self.bytes[self.pos] == b',' {
                        self.pos += 1;
                    }
                }
            }
            b'"' => {
                self.pos += 1;
                while self.bytes[self.pos] != b'"' {
                    self.pos += 1;
                }
                self.pos += 1;
            }
            _ => {
                let start = self.pos;
                while self.pos < self.bytes.len()
                    && (self.bytes[self.pos].is_ascii_alphanumeric()
                        || b"+-._".contains(&self.bytes[self.pos]))
                {
                    self.pos += 1;
                }
                assert!(self.pos > start, "scanner: no value at {start}");
                out.push((start..self.pos, path.clone(), index));
            }
        }
    }
}

/// Every number of a (valid, example) TOML file, with the rule its key has.
fn toml_slots(text: &str, rule: fn(&[String], Option<usize>) -> Rule) -> Vec<TomlSlot> {
    let mut slots = Vec::new();
    let mut table = String::new();
    let mut counts: Vec<(String, usize)> = Vec::new();
    let mut offset = 0;
    for (n, line) in text.split('\n').enumerate() {
        let start = offset;
        offset += line.len() + 1;
        // Strip the comment (no '#' inside the examples' strings).
        let code = line.split('#').next().unwrap_or("");
        let trimmed = code.trim();
        if trimmed.is_empty() {
            continue;
        }
        if let Some(name) = trimmed.strip_prefix("[[") {
            let name = name.trim_end_matches(']').trim().to_string();
            let count = match counts.iter_mut().find(|(k, _)| *k == name) {
                Some((_, c)) => {
                    *c += 1;
                    *c
                }
                None => {
                    counts.push((name.clone(), 1));
                    1
                }
            };
            table = format!("[[{name}]] {count}");
            continue;
        }
        if trimmed.starts_with('[') {
            table = trimmed.to_string();
            continue;
        }
        let mut scanner = LineScanner {
            bytes: code.as_bytes(),
            pos: 0,
        };
        let key = scanner.key();
        scanner.expect(b'=');
        let mut path = vec![key];
        let mut found = Vec::new();
        scanner.value(&mut path, None, &mut found);
        for (span, path, index) in found {
            slots.push(TomlSlot {
                span: start + span.start..start + span.end,
                line: n + 1,
                table: table.clone(),
                rule: rule(&path, index),
                path,
                index,
            });
        }
    }
    slots
}

/// Every key name of a TOML file and its table names (what a message may name).
fn toml_names(slots: &[TomlSlot]) -> Vec<String> {
    let mut names: Vec<String> = slots
        .iter()
        .flat_map(|s| {
            s.path
                .iter()
                .cloned()
                .chain(std::iter::once(s.table.clone()))
        })
        .filter(|n| !n.is_empty())
        .collect();
    names.extend(
        [
            "name", "link", "module", "bar", "gimbal", "joint", "[[", "line ",
        ]
        .map(String::from),
    );
    names.sort();
    names.dedup();
    names
}

struct TomlFile {
    kind: Kind,
    text: &'static str,
    slots: Vec<TomlSlot>,
    names: Vec<String>,
}

fn toml_files() -> &'static [TomlFile] {
    static FILES: OnceLock<Vec<TomlFile>> = OnceLock::new();
    FILES.get_or_init(|| {
        [
            (
                Kind::Robot,
                QUAD_TOML,
                robot_rule as fn(&[String], Option<usize>) -> Rule,
            ),
            (Kind::Robot, QUAD_36N_TOML, robot_rule),
            (Kind::Bar, BAR_TOML, bar_rule),
        ]
        .into_iter()
        .map(|(kind, text, rule)| {
            let slots = toml_slots(text, rule);
            let names = toml_names(&slots);
            TomlFile {
                kind,
                text,
                slots,
                names,
            }
        })
        .collect()
    })
}

/// One number of the URDF: a whitespace-separated token of a numeric attribute.
#[derive(Debug, Clone)]
struct UrdfSlot {
    /// Bytes of the token in the text.
    span: Range<usize>,
    /// Bytes of the whole attribute value.
    value: Range<usize>,
    /// `link NAME` or `joint NAME`.
    owner: String,
    /// Ancestors between the owner and the element (`inertial`, `visual`, `geometry`, …).
    ancestors: Vec<String>,
    element: String,
    attr: String,
    rule: Rule,
}

/// The numeric attributes of the URDF elements the importer reads through `urdf-rs`.
const NUMERIC: [(&str, &[&str]); 9] = [
    ("origin", &["xyz", "rpy"]),
    ("mass", &["value"]),
    ("inertia", &["ixx", "ixy", "ixz", "iyy", "iyz", "izz"]),
    ("axis", &["xyz"]),
    ("limit", &["effort", "lower", "upper", "velocity"]),
    ("dynamics", &["damping", "friction"]),
    ("box", &["size"]),
    ("cylinder", &["length", "radius"]),
    ("sphere", &["radius"]),
];

fn urdf_rule(owner: &str, element: &str, attr: &str) -> Rule {
    let joint = |prefix: &str| {
        owner
            .strip_prefix("joint ")
            .and_then(|n| n.strip_prefix(prefix))
            .is_some_and(|rest| rest.chars().next().is_some_and(|c| c.is_ascii_digit()))
    };
    let chain_joint = joint("joint") && (owner.ends_with("_pitch") || owner.ends_with("_yaw"));
    match (element, attr) {
        ("mass", _) => Rule::NonNegative,
        ("inertia", "ixx" | "iyy" | "izz") => Rule::Positive,
        ("limit", "effort" | "velocity") if chain_joint => Rule::Positive,
        ("limit", "lower") if joint("rotor") => Rule::NonNegative,
        ("limit", "upper") if joint("rotor") => Rule::Positive,
        _ => Rule::Finite,
    }
}

/// An element or attribute of the URDF text, for deletions.
#[derive(Debug, Clone)]
struct UrdfText {
    slots: Vec<UrdfSlot>,
    /// Every attribute (` name="value"`).
    attributes: Vec<Range<usize>>,
    /// Every self-closing element (`<…/>`).
    empty_elements: Vec<Range<usize>>,
}

/// Scans the URDF text (elements, attributes, comments; no DTD or CDATA in the example).
fn scan_urdf(text: &str) -> UrdfText {
    let b = text.as_bytes();
    let mut out = UrdfText {
        slots: Vec::new(),
        attributes: Vec::new(),
        empty_elements: Vec::new(),
    };
    // Open elements: (name, owner label if a <link>/<joint> child of <robot>).
    let mut stack: Vec<(String, Option<String>)> = Vec::new();
    let mut i = 0;
    while let Some(lt) = text[i..].find('<') {
        let start = i + lt;
        if text[start..].starts_with("<!--") {
            i = start + text[start..].find("-->").unwrap() + 3;
            continue;
        }
        if text[start..].starts_with("<?") {
            i = start + text[start..].find("?>").unwrap() + 2;
            continue;
        }
        if text[start..].starts_with("</") {
            stack.pop();
            i = start + text[start..].find('>').unwrap() + 1;
            continue;
        }
        let mut p = start + 1;
        while b[p].is_ascii_alphanumeric() || b[p] == b'_' {
            p += 1;
        }
        let name = text[start + 1..p].to_string();
        let mut attrs: Vec<(String, Range<usize>, Range<usize>)> = Vec::new();
        loop {
            while b[p].is_ascii_whitespace() {
                p += 1;
            }
            if b[p] == b'/' || b[p] == b'>' {
                break;
            }
            let a_start = p;
            while b[p] != b'=' {
                p += 1;
            }
            let a_name = text[a_start..p].trim().to_string();
            p += 1;
            assert_eq!(b[p], b'"');
            let v_start = p + 1;
            let v_end = v_start + text[v_start..].find('"').unwrap();
            p = v_end + 1;
            // Include the whitespace before the attribute in its span.
            let mut ws = a_start;
            while b[ws - 1].is_ascii_whitespace() {
                ws -= 1;
            }
            out.attributes.push(ws..p);
            attrs.push((a_name, v_start..v_end, ws..p));
        }
        let self_closing = b[p] == b'/';
        let end = start + text[start..].find('>').unwrap() + 1;
        let owner = stack.iter().rev().find_map(|(_, o)| o.clone());
        let numeric = NUMERIC.iter().find(|(e, _)| *e == name);
        if let (Some(owner), Some((_, names))) = (&owner, numeric) {
            let ancestors: Vec<String> = stack
                .iter()
                .skip_while(|(_, o)| o.is_none())
                .skip(1)
                .map(|(n, _)| n.clone())
                .collect();
            for (a_name, value, _) in &attrs {
                if !names.contains(&a_name.as_str()) {
                    continue;
                }
                let v = &text[value.clone()];
                let mut k = 0;
                for token in v.split_whitespace() {
                    let at = value.start + k + v[k..].find(token).unwrap();
                    k = at + token.len() - value.start;
                    out.slots.push(UrdfSlot {
                        span: at..at + token.len(),
                        value: value.clone(),
                        owner: owner.clone(),
                        ancestors: ancestors.clone(),
                        element: name.clone(),
                        attr: a_name.clone(),
                        rule: urdf_rule(owner, &name, a_name),
                    });
                }
            }
        }
        if self_closing {
            out.empty_elements.push(start..end);
        } else {
            let label = (stack.len() == 1 && (name == "link" || name == "joint"))
                .then(|| attrs.iter().find(|(a, _, _)| a == "name"))
                .flatten()
                .map(|(_, v, _)| format!("{name} {}", &text[v.clone()]));
            stack.push((name, label));
        }
        i = end;
    }
    out
}

fn urdf_scan() -> &'static UrdfText {
    static SCAN: OnceLock<UrdfText> = OnceLock::new();
    SCAN.get_or_init(|| scan_urdf(urdf_text()))
}

// ---------------------------------------------------------------------------------------------
// Bad values and mutations.
// ---------------------------------------------------------------------------------------------

/// A replacement for one number.
#[derive(Debug, Clone, PartialEq)]
enum Bad {
    Nan,
    Inf,
    NegInf,
    MinusOne,
    Zero,
    /// 1e309 (beyond f64).
    Overflow,
    /// A 400-digit integer.
    HugeInteger,
    /// A 400-digit number with a fraction.
    HugeFloat,
    /// A short string.
    Text,
    /// An empty array (TOML) / an empty attribute value (URDF).
    Empty,
    /// A string of this many characters.
    Long(usize),
}

impl Bad {
    fn toml(&self) -> String {
        match self {
            Bad::Nan => "nan".into(),
            Bad::Inf => "inf".into(),
            Bad::NegInf => "-inf".into(),
            Bad::MinusOne => "-1".into(),
            Bad::Zero => "0".into(),
            Bad::Overflow => "1e309".into(),
            Bad::HugeInteger => format!("9{}", "8".repeat(399)),
            Bad::HugeFloat => format!("9{}.5", "8".repeat(399)),
            Bad::Text => "\"abc\"".into(),
            Bad::Empty => "[]".into(),
            Bad::Long(n) => format!("\"{}\"", "x".repeat(*n)),
        }
    }

    fn urdf(&self) -> String {
        match self {
            Bad::Nan => "nan".into(),
            Bad::Inf => "inf".into(),
            Bad::NegInf => "-inf".into(),
            Bad::MinusOne => "-1".into(),
            Bad::Zero => "0".into(),
            Bad::Overflow => "1e309".into(),
            Bad::HugeInteger => format!("9{}", "8".repeat(399)),
            Bad::HugeFloat => format!("9{}.5", "8".repeat(399)),
            Bad::Text => "abc".into(),
            Bad::Empty => String::new(),
            Bad::Long(n) => "x".repeat(*n),
        }
    }

    /// Whether a file with this value where `rule` holds must be refused.
    fn must_refuse(&self, rule: Rule) -> bool {
        match self {
            Bad::MinusOne => rule != Rule::Finite,
            Bad::Zero => rule == Rule::Positive,
            _ => true,
        }
    }
}

fn bad() -> BoxedStrategy<Bad> {
    prop_oneof![
        Just(Bad::Nan),
        Just(Bad::Inf),
        Just(Bad::NegInf),
        Just(Bad::MinusOne),
        Just(Bad::Zero),
        Just(Bad::Overflow),
        Just(Bad::HugeInteger),
        Just(Bad::HugeFloat),
        Just(Bad::Text),
        Just(Bad::Empty),
        (1000..5000usize).prop_map(Bad::Long),
    ]
    .boxed()
}

fn splice(text: &str, span: Range<usize>, with: &str) -> String {
    format!("{}{}{}", &text[..span.start], with, &text[span.end..])
}

/// Mutations (b)–(e), as random choices resolved against the text.
#[derive(Debug, Clone)]
enum Mutation {
    /// (b) Delete the line at this fraction of the lines.
    DeleteLine(f64),
    /// (b) Delete one number (TOML, with its comma) / one attribute (URDF).
    DeleteValue(f64),
    /// (b) Delete one self-closing element (URDF; TOML: a line).
    DeleteElement(f64),
    /// (c) Truncate at this fraction of the bytes.
    Truncate(f64),
    /// (d) Duplicate a line.
    DuplicateLine(f64),
    /// (e) Flip one bit of a byte.
    FlipBit(f64, u8),
    /// (e) Insert a byte.
    InsertByte(f64, u8),
}

fn mutation() -> BoxedStrategy<Mutation> {
    let f = || 0.0..1.0f64;
    prop_oneof![
        f().prop_map(Mutation::DeleteLine),
        f().prop_map(Mutation::DeleteValue),
        f().prop_map(Mutation::DeleteElement),
        f().prop_map(Mutation::Truncate),
        f().prop_map(Mutation::DuplicateLine),
        (f(), 0..8u8).prop_map(|(at, bit)| Mutation::FlipBit(at, bit)),
        (f(), any::<u8>()).prop_map(|(at, byte)| Mutation::InsertByte(at, byte)),
    ]
    .boxed()
}

fn pick<T: Clone>(items: &[T], at: f64) -> T {
    let i = ((at * items.len() as f64) as usize).min(items.len() - 1);
    items[i].clone()
}

/// Byte range of every line (without its newline).
fn lines(text: &str) -> Vec<Range<usize>> {
    let mut out = Vec::new();
    let mut start = 0;
    for line in text.split('\n') {
        out.push(start..start + line.len());
        start += line.len() + 1;
    }
    out
}

/// `text` mutated; `values` and `elements` are the spans deletions (b) choose from.
fn mutate(text: &str, m: &Mutation, values: &[Range<usize>], elements: &[Range<usize>]) -> String {
    let lines = lines(text);
    let bytes = text.as_bytes();
    let at = |f: f64| ((f * bytes.len() as f64) as usize).min(bytes.len() - 1);
    match m {
        Mutation::DeleteLine(f) => {
            let l = pick(&lines, *f);
            splice(text, l.start..(l.end + 1).min(text.len()), "")
        }
        Mutation::DeleteValue(f) => {
            let mut span = pick(values, *f);
            // A TOML array element goes with its comma.
            if text[span.end..].starts_with(',') {
                span.end += 1;
            }
            splice(text, span, "")
        }
        Mutation::DeleteElement(f) => {
            let span = if elements.is_empty() {
                pick(&lines, *f)
            } else {
                pick(elements, *f)
            };
            splice(text, span, "")
        }
        Mutation::Truncate(f) => String::from_utf8_lossy(&bytes[..at(*f)]).into_owned(),
        Mutation::DuplicateLine(f) => {
            let l = pick(&lines, *f);
            let copy = format!("{}\n", &text[l.clone()]);
            splice(text, l.start..l.start, &copy)
        }
        Mutation::FlipBit(f, bit) => {
            let mut b = bytes.to_vec();
            b[at(*f)] ^= 1 << bit;
            String::from_utf8_lossy(&b).into_owned()
        }
        Mutation::InsertByte(f, byte) => {
            let mut b = bytes.to_vec();
            b.insert(at(*f), *byte);
            String::from_utf8_lossy(&b).into_owned()
        }
    }
}

// ---------------------------------------------------------------------------------------------
// What a message must name.
// ---------------------------------------------------------------------------------------------

/// A refusal of a changed TOML number names every key of its path, and its table or its line.
fn names_toml_slot(message: &str, slot: &TomlSlot) -> bool {
    slot.path.iter().all(|k| message.contains(k.as_str()))
        && (slot.table.is_empty()
            || message.contains(&slot.table)
            || message.contains(&format!("line {}", slot.line)))
}

/// A refusal of a changed URDF number names the link or joint, the element (with `visual` or
/// `collision` when it sits in one) and the attribute (`mass value`: the element).
fn names_urdf_slot(message: &str, slot: &UrdfSlot) -> bool {
    message.contains(&slot.owner)
        && message.contains(&slot.element)
        && (slot.attr == "value" || message.contains(&slot.attr))
        && slot
            .ancestors
            .iter()
            .filter(|a| *a == "visual" || *a == "collision")
            .all(|a| message.contains(a.as_str()))
}

/// A refusal of a URDF names a line, a link, a joint or the robot.
fn names_urdf_something(message: &str) -> bool {
    ["line ", "link ", "joint ", "robot", "links ", "element"]
        .iter()
        .any(|n| message.contains(n))
}

fn names_toml_something(message: &str, names: &[String]) -> bool {
    names.iter().any(|n| message.contains(n.as_str()))
}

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

// ---------------------------------------------------------------------------------------------
// Regressions: the failures the properties found, each with its exact minimal input.
// ---------------------------------------------------------------------------------------------

/// The message of a refused file (panics when accepted or when the message is empty or long).
fn refusal(kind: Kind, text: &str) -> String {
    match read(kind, text) {
        Ok(Some(message)) => message,
        Ok(None) => panic!("accepted"),
        Err(e) => panic!("{e}"),
    }
}

/// The TOML example `file` with the number at `at` (as the property picks it) replaced.
fn toml_with(file: usize, at: f64, bad: &Bad) -> (Kind, String, TomlSlot) {
    let f = &toml_files()[file];
    let slot = pick(&f.slots, at);
    (f.kind, splice(f.text, slot.span.clone(), &bad.toml()), slot)
}

/// The URDF with the number at `at` (as the property picks it) replaced.
fn urdf_with(at: f64, bad: &Bad, whole: bool) -> (String, UrdfSlot) {
    let slot = pick(&urdf_scan().slots, at);
    let span = if whole {
        slot.value.clone()
    } else {
        slot.span.clone()
    };
    (splice(urdf_text(), span, &bad.urdf()), slot)
}

fn urdf_mutated(m: &Mutation) -> String {
    let scan = urdf_scan();
    mutate(urdf_text(), m, &scan.attributes, &scan.empty_elements)
}

/// `toml` quoted the whole line of a parse error: a 400-digit number came back whole
/// (1004 characters).
#[test]
fn regression_a_400_digit_number_in_a_robot_file_is_not_echoed() {
    let (kind, text, slot) = toml_with(0, 0.034700214630527325, &Bad::HugeFloat);
    assert_eq!(slot.path, ["roll_origin"]);
    let m = refusal(kind, &text);
    assert!(m.contains("line 15") && m.contains("roll_origin"), "{m}");
}

/// A long first line (a 1000-character key) was quoted whole (2202 characters).
#[test]
fn regression_a_long_line_in_a_robot_file_is_not_echoed() {
    let text = format!("{}{QUAD_TOML}", "y".repeat(1000));
    let m = refusal(Kind::Robot, &text);
    assert!(m.contains("line 1"), "{m}");
}

/// A 1 MB string where a number belongs, in each kind of file: the message stays short and
/// names the key (TOML) or the link and the element (URDF).
#[test]
fn regression_a_1_mb_string_is_not_echoed() {
    let huge = "x".repeat(1 << 20);
    let robot = QUAD_TOML.replacen("mass = 0.7408", &format!("mass = \"{huge}\""), 1);
    let m = refusal(Kind::Robot, &robot);
    assert!(m.contains("mass") && m.contains("line 38"), "{m}");
    let bar = BAR_TOML.replacen("length = 2.0", &format!("length = \"{huge}\""), 1);
    let m = refusal(Kind::Bar, &bar);
    assert!(m.contains("length"), "{m}");
    let urdf = urdf_text().replacen(
        "<mass value=\"0.7408\"",
        &format!("<mass value=\"{huge}\""),
        1,
    );
    let m = refusal(Kind::Urdf, &urdf);
    assert!(
        m.contains("link link1") && m.contains("inertial mass value"),
        "{m}"
    );
}

/// A NaN in `[gimbal] pitch_module.inertia` was refused as "gimbal pitch module (index 0)":
/// neither the table nor the key.
#[test]
fn regression_a_nan_in_a_gimbal_module_names_the_table_and_key() {
    let (kind, text, slot) = toml_with(0, 0.3020940722955224, &Bad::Nan);
    assert_eq!((slot.table.as_str(), slot.index), ("[gimbal]", Some(2)));
    let m = refusal(kind, &text);
    assert!(m.contains("[gimbal] pitch_module.inertia[2]"), "{m}");
}

/// A NaN `rayleigh_alpha` was refused as "damping coefficient (index 0)".
#[test]
fn regression_a_nan_damping_key_is_named() {
    let (kind, text, slot) = toml_with(2, 0.4062992567906934, &Bad::Nan);
    assert_eq!(slot.path, ["rayleigh_alpha"]);
    let m = refusal(kind, &text);
    assert!(m.contains("[bar] rayleigh_alpha"), "{m}");
}

/// `rpy="nan"` was refused by urdf-rs as "Wrong vector element count, expected 3 found 1 for
/// [nan]": no link, no element.
#[test]
fn regression_a_one_number_vector_names_the_link_and_attribute() {
    let (text, slot) = urdf_with(0.0, &Bad::Nan, true);
    assert_eq!(
        (slot.owner.as_str(), slot.attr.as_str()),
        ("link link1", "rpy")
    );
    let m = refusal(Kind::Urdf, &text);
    assert!(m.contains("link link1: inertial origin rpy"), "{m}");
}

/// `ixx`/`iyy`/`izz` = −1 was refused as "inertia is not positive definite": no attribute.
#[test]
fn regression_a_negative_moment_of_inertia_names_the_attribute() {
    let (text, slot) = urdf_with(0.9474595622209959, &Bad::MinusOne, false);
    assert_eq!(
        (slot.owner.as_str(), slot.attr.as_str()),
        ("link thrust4", "iyy")
    );
    let m = refusal(Kind::Urdf, &text);
    assert!(m.contains("link thrust4: inertia iyy must be > 0"), "{m}");
}

/// A rotor's `upper` = −1 was refused as "limits [2, -1] are not an interval": no attribute.
#[test]
fn regression_limits_out_of_order_name_lower_and_upper() {
    let (text, slot) = urdf_with(0.9233863745923734, &Bad::MinusOne, false);
    assert_eq!(
        (slot.owner.as_str(), slot.attr.as_str()),
        ("joint rotor4", "upper")
    );
    let m = refusal(Kind::Urdf, &text);
    assert!(
        m.contains("joint rotor4: limit lower 2 and upper -1"),
        "{m}"
    );
}

/// A deleted line (an end tag) was refused as "Elements not properly nested": no line.
#[test]
fn regression_malformed_xml_names_the_line() {
    let text = urdf_mutated(&Mutation::DeleteLine(0.4727258489319812));
    let m = refusal(Kind::Urdf, &text);
    assert!(m.starts_with("line ") && m.contains("malformed XML"), "{m}");
}

/// A 1000-character link name was echoed whole (1071 characters).
#[test]
fn regression_a_long_link_name_is_not_echoed() {
    let text = urdf_text();
    let at = (0.11246987624438705 * text.len() as f64) as usize;
    let m = refusal(Kind::Urdf, &splice(text, at..at, &"y".repeat(1000)));
    assert!(m.contains("joint gimbal1_pitch") && m.contains('…'), "{m}");
}

/// Text inside `<geometry>` was read by urdf-rs as a shape: "unknown variant `!`", no link.
#[test]
fn regression_text_inside_an_element_names_the_link() {
    let text = urdf_mutated(&Mutation::InsertByte(0.10452112308652851, b'!'));
    let m = refusal(Kind::Urdf, &text);
    assert!(
        m.contains("link gimbal1_roll_module: collision geometry holds text"),
        "{m}"
    );
}

/// A deleted `velocity` of a `<limit>` was refused as "missing field `velocity`": no joint.
#[test]
fn regression_a_missing_attribute_names_the_joint() {
    let text = urdf_mutated(&Mutation::DeleteValue(0.8402751413599819));
    let m = refusal(Kind::Urdf, &text);
    assert!(
        m.contains("joint ") && m.contains("limit has no velocity attribute"),
        "{m}"
    );
}
