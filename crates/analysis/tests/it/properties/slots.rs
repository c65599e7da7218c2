//! Where the numbers of the example files are: TOML keys and array elements, URDF attributes
//! (the property tests' scanners).

use super::*;

// ---------------------------------------------------------------------------------------------
// Where the numbers are: TOML keys and array elements, URDF attributes.
// ---------------------------------------------------------------------------------------------

/// What a value must be for the file to be valid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Rule {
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
pub(crate) struct TomlSlot {
    /// Bytes of the number in the text.
    pub(crate) span: Range<usize>,
    /// 1-based line.
    pub(crate) line: usize,
    /// `""` (top level), `[gimbal]`, `[[link]] 2`, …
    pub(crate) table: String,
    /// Keys from the table down, e.g. `["roll_module", "inertia"]`.
    pub(crate) path: Vec<String>,
    /// Element of an array.
    pub(crate) index: Option<usize>,
    pub(crate) rule: Rule,
}

pub(crate) fn robot_rule(path: &[String], index: Option<usize>) -> Rule {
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

pub(crate) fn bar_rule(path: &[String], _index: Option<usize>) -> Rule {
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
pub(crate) struct LineScanner<'a> {
    pub(crate) bytes: &'a [u8],
    pub(crate) pos: usize,
}

impl LineScanner<'_> {
    pub(crate) fn skip_ws(&mut self) {
        while self.pos < self.bytes.len() && self.bytes[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
    }

    pub(crate) fn key(&mut self) -> String {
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

    pub(crate) fn expect(&mut self, c: u8) {
        self.skip_ws();
        assert!(
            self.bytes.get(self.pos) == Some(&c),
            "scanner: expected {}",
            c as char
        );
        self.pos += 1;
    }

    /// A value at `path`; pushes `(span in the line, path, index)` of every number.
    pub(crate) fn value(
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
pub(crate) fn toml_slots(text: &str, rule: fn(&[String], Option<usize>) -> Rule) -> Vec<TomlSlot> {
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
pub(crate) fn toml_names(slots: &[TomlSlot]) -> Vec<String> {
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

pub(crate) struct TomlFile {
    pub(crate) kind: Kind,
    pub(crate) text: &'static str,
    pub(crate) slots: Vec<TomlSlot>,
    pub(crate) names: Vec<String>,
}

pub(crate) fn toml_files() -> &'static [TomlFile] {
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
pub(crate) struct UrdfSlot {
    /// Bytes of the token in the text.
    pub(crate) span: Range<usize>,
    /// Bytes of the whole attribute value.
    pub(crate) value: Range<usize>,
    /// `link NAME` or `joint NAME`.
    pub(crate) owner: String,
    /// Ancestors between the owner and the element (`inertial`, `visual`, `geometry`, …).
    pub(crate) ancestors: Vec<String>,
    pub(crate) element: String,
    pub(crate) attr: String,
    pub(crate) rule: Rule,
}

/// The numeric attributes of the URDF elements the importer reads through `urdf-rs`.
pub(crate) const NUMERIC: [(&str, &[&str]); 9] = [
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

pub(crate) fn urdf_rule(owner: &str, element: &str, attr: &str) -> Rule {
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
pub(crate) struct UrdfText {
    pub(crate) slots: Vec<UrdfSlot>,
    /// Every attribute (` name="value"`).
    pub(crate) attributes: Vec<Range<usize>>,
    /// Every self-closing element (`<…/>`).
    pub(crate) empty_elements: Vec<Range<usize>>,
}

/// Scans the URDF text (elements, attributes, comments; no DTD or CDATA in the example).
pub(crate) fn scan_urdf(text: &str) -> UrdfText {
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

pub(crate) fn urdf_scan() -> &'static UrdfText {
    static SCAN: OnceLock<UrdfText> = OnceLock::new();
    SCAN.get_or_init(|| scan_urdf(urdf_text()))
}
