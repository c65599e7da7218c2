//! Bad values and mutations of the example files, and what a refusal must name.

use super::*;

// ---------------------------------------------------------------------------------------------
// Bad values and mutations.
// ---------------------------------------------------------------------------------------------

/// A replacement for one number.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Bad {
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
    pub(crate) fn toml(&self) -> String {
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

    pub(crate) fn urdf(&self) -> String {
        match self {
            Bad::Text => "abc".into(),
            Bad::Empty => String::new(),
            Bad::Long(n) => "x".repeat(*n),
            // The numbers are written the same in both formats.
            _ => self.toml(),
        }
    }

    /// Whether a file with this value where `rule` holds must be refused.
    pub(crate) fn must_refuse(&self, rule: Rule) -> bool {
        match self {
            Bad::MinusOne => rule != Rule::Finite,
            Bad::Zero => rule == Rule::Positive,
            _ => true,
        }
    }
}

pub(crate) fn bad() -> BoxedStrategy<Bad> {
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

pub(crate) fn splice(text: &str, span: Range<usize>, with: &str) -> String {
    format!("{}{}{}", &text[..span.start], with, &text[span.end..])
}

/// Mutations (b)–(e), as random choices resolved against the text.
#[derive(Debug, Clone)]
pub(crate) enum Mutation {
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

pub(crate) fn mutation() -> BoxedStrategy<Mutation> {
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

pub(crate) fn pick<T: Clone>(items: &[T], at: f64) -> T {
    let i = ((at * items.len() as f64) as usize).min(items.len() - 1);
    items[i].clone()
}

/// Byte range of every line (without its newline).
pub(crate) fn lines(text: &str) -> Vec<Range<usize>> {
    let mut out = Vec::new();
    let mut start = 0;
    for line in text.split('\n') {
        out.push(start..start + line.len());
        start += line.len() + 1;
    }
    out
}

/// `text` mutated; `values` and `elements` are the spans deletions (b) choose from.
pub(crate) fn mutate(
    text: &str,
    m: &Mutation,
    values: &[Range<usize>],
    elements: &[Range<usize>],
) -> String {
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
pub(crate) fn names_toml_slot(message: &str, slot: &TomlSlot) -> bool {
    slot.path.iter().all(|k| message.contains(k.as_str()))
        && (slot.table.is_empty()
            || message.contains(&slot.table)
            || message.contains(&format!("line {}", slot.line)))
}

/// A refusal of a changed URDF number names the link or joint, the element (with `visual` or
/// `collision` when it sits in one) and the attribute (`mass value`: the element).
pub(crate) fn names_urdf_slot(message: &str, slot: &UrdfSlot) -> bool {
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
pub(crate) fn names_urdf_something(message: &str) -> bool {
    ["line ", "link ", "joint ", "robot", "links ", "element"]
        .iter()
        .any(|n| message.contains(n))
}

pub(crate) fn names_toml_something(message: &str, names: &[String]) -> bool {
    names.iter().any(|n| message.contains(n.as_str()))
}
