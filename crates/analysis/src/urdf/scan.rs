//! A check of the URDF text before `urdf-rs` reads it (one pass of xml-rs events), so that a
//! refusal names the line, the link or joint, the element and the attribute: `urdf-rs` reports
//! malformed XML without a line, a missing or doubled element, a number that is not a number
//! and a vector of the wrong length without the element, echoes the whole offending value,
//! and reads `xyz="1 abc 2 3"` as `[1, 2, 3]`.
//!
//! Checked, for the elements `urdf-rs` reads (`<link>`, `<joint>`, `<material>` under
//! `<robot>`, and their URDF children; other elements are skipped): XML syntax; every numeric
//! attribute is the right count of finite numbers; required attributes and child elements are
//! there, single ones at most once; `<geometry>` holds one shape; no text where only
//! elements are read; a joint's `type` is a URDF joint type.

use xml::common::Position;
use xml::reader::{EventReader, XmlEvent};

use super::error::UrdfError;
use crate::reason::shorten;

/// How often a child element may appear.
#[derive(Clone, Copy, PartialEq)]
enum Count {
    /// Exactly once.
    One,
    /// At most once.
    AtMostOne,
    /// Any number of times.
    Many,
}

/// An element `urdf-rs` reads, by its path below `<robot>` (`<collision>` as `<visual>`).
struct Spec {
    path: &'static str,
    /// Attributes that must be present.
    required: &'static [&'static str],
    /// Numeric attributes and how many numbers each holds.
    numbers: &'static [(&'static str, usize)],
    /// Child elements read, and how often each may appear.
    children: &'static [(&'static str, Count)],
}

const ORIGIN: &[(&str, usize)] = &[("xyz", 3), ("rpy", 3)];

const SPECS: &[Spec] = &[
    Spec {
        path: "link",
        required: &["name"],
        numbers: &[],
        children: &[
            ("inertial", Count::AtMostOne),
            ("visual", Count::Many),
            ("collision", Count::Many),
        ],
    },
    Spec {
        path: "link/inertial",
        required: &[],
        numbers: &[],
        children: &[
            ("origin", Count::AtMostOne),
            ("mass", Count::One),
            ("inertia", Count::One),
        ],
    },
    Spec {
        path: "link/inertial/origin",
        required: &[],
        numbers: ORIGIN,
        children: &[],
    },
    Spec {
        path: "link/inertial/mass",
        required: &["value"],
        numbers: &[("value", 1)],
        children: &[],
    },
    Spec {
        path: "link/inertial/inertia",
        required: &["ixx", "ixy", "ixz", "iyy", "iyz", "izz"],
        numbers: &[
            ("ixx", 1),
            ("ixy", 1),
            ("ixz", 1),
            ("iyy", 1),
            ("iyz", 1),
            ("izz", 1),
        ],
        children: &[],
    },
    Spec {
        path: "link/visual",
        required: &[],
        numbers: &[],
        children: &[
            ("origin", Count::AtMostOne),
            ("geometry", Count::One),
            ("material", Count::AtMostOne),
        ],
    },
    Spec {
        path: "link/visual/origin",
        required: &[],
        numbers: ORIGIN,
        children: &[],
    },
    Spec {
        path: "link/visual/geometry",
        required: &[],
        numbers: &[],
        children: &[],
    },
    Spec {
        path: "link/visual/geometry/box",
        required: &["size"],
        numbers: &[("size", 3)],
        children: &[],
    },
    Spec {
        path: "link/visual/geometry/cylinder",
        required: &["radius", "length"],
        numbers: &[("radius", 1), ("length", 1)],
        children: &[],
    },
    Spec {
        path: "link/visual/geometry/capsule",
        required: &["radius", "length"],
        numbers: &[("radius", 1), ("length", 1)],
        children: &[],
    },
    Spec {
        path: "link/visual/geometry/sphere",
        required: &["radius"],
        numbers: &[("radius", 1)],
        children: &[],
    },
    Spec {
        path: "link/visual/geometry/mesh",
        required: &["filename"],
        numbers: &[("scale", 3)],
        children: &[],
    },
    Spec {
        path: "link/visual/material",
        required: &["name"],
        numbers: &[],
        children: &[("color", Count::AtMostOne), ("texture", Count::AtMostOne)],
    },
    Spec {
        path: "link/visual/material/color",
        required: &["rgba"],
        numbers: &[("rgba", 4)],
        children: &[],
    },
    Spec {
        path: "link/visual/material/texture",
        required: &["filename"],
        numbers: &[],
        children: &[],
    },
    Spec {
        path: "material",
        required: &["name"],
        numbers: &[],
        children: &[("color", Count::AtMostOne), ("texture", Count::AtMostOne)],
    },
    Spec {
        path: "material/color",
        required: &["rgba"],
        numbers: &[("rgba", 4)],
        children: &[],
    },
    Spec {
        path: "material/texture",
        required: &["filename"],
        numbers: &[],
        children: &[],
    },
    Spec {
        path: "joint",
        required: &["name", "type"],
        numbers: &[],
        children: &[
            ("origin", Count::AtMostOne),
            ("parent", Count::One),
            ("child", Count::One),
            ("axis", Count::AtMostOne),
            ("limit", Count::AtMostOne),
            ("calibration", Count::AtMostOne),
            ("dynamics", Count::AtMostOne),
            ("mimic", Count::AtMostOne),
            ("safety_controller", Count::AtMostOne),
        ],
    },
    Spec {
        path: "joint/origin",
        required: &[],
        numbers: ORIGIN,
        children: &[],
    },
    Spec {
        path: "joint/parent",
        required: &["link"],
        numbers: &[],
        children: &[],
    },
    Spec {
        path: "joint/child",
        required: &["link"],
        numbers: &[],
        children: &[],
    },
    Spec {
        path: "joint/axis",
        required: &["xyz"],
        numbers: &[("xyz", 3)],
        children: &[],
    },
    Spec {
        path: "joint/limit",
        // Not required from URDF 1.2 on (urdf-rs then reads a missing one as no limit).
        required: &["velocity"],
        numbers: &[
            ("lower", 1),
            ("upper", 1),
            ("effort", 1),
            ("velocity", 1),
            ("acceleration", 1),
            ("deceleration", 1),
            ("jerk", 1),
        ],
        children: &[],
    },
    Spec {
        path: "joint/calibration",
        required: &[],
        numbers: &[("rising", 1), ("falling", 1)],
        children: &[],
    },
    Spec {
        path: "joint/dynamics",
        required: &[],
        numbers: &[("damping", 1), ("friction", 1)],
        children: &[],
    },
    Spec {
        path: "joint/mimic",
        required: &["joint"],
        numbers: &[("multiplier", 1), ("offset", 1)],
        children: &[],
    },
    Spec {
        path: "joint/safety_controller",
        required: &["k_velocity"],
        numbers: &[
            ("soft_lower_limit", 1),
            ("soft_upper_limit", 1),
            ("k_position", 1),
            ("k_velocity", 1),
        ],
        children: &[],
    },
];

/// The shapes of `<geometry>`.
const SHAPES: [&str; 5] = ["box", "cylinder", "capsule", "sphere", "mesh"];

/// The joint types URDF defines.
const JOINT_TYPES: [&str; 7] = [
    "revolute",
    "continuous",
    "prismatic",
    "fixed",
    "floating",
    "planar",
    "spherical",
];

/// An open element.
struct Open {
    /// Its spec, `None` for an element `urdf-rs` does not read (skipped with its children).
    spec: Option<&'static Spec>,
    /// Its path below `<robot>` as written (`link/collision/geometry`).
    path: String,
    /// The element names from the owner down (`inertial origin`), for messages.
    field: String,
    /// Child elements seen so far.
    children: Vec<String>,
    /// 1-based line of its start tag.
    line: u64,
}

fn lookup(path: &str) -> Option<&'static Spec> {
    // <collision> reads as <visual> (without <material>, which urdf-rs would ignore there).
    let normal = path.replacen("link/collision", "link/visual", 1);
    if path.starts_with("link/collision/material") {
        return None;
    }
    SPECS.iter().find(|s| s.path == normal)
}

/// Whether `value` is `n` finite numbers separated by whitespace.
fn is_numbers(value: &str, n: usize) -> bool {
    let mut count = 0;
    for token in value.split_whitespace() {
        match token.parse::<f64>() {
            Ok(v) if v.is_finite() => count += 1,
            _ => return false,
        }
    }
    count == n
}

fn expected(n: usize) -> &'static str {
    match n {
        1 => "a finite number",
        3 => "3 finite numbers",
        4 => "4 finite numbers",
        _ => "finite numbers",
    }
}

/// Checks `text` (see the module docs); the first problem found, naming its line and element.
pub(super) fn scan(text: &str) -> Result<(), UrdfError> {
    let mut reader = EventReader::from_str(text);
    let mut stack: Vec<Open> = Vec::new();
    // `link NAME` / `joint NAME` / `material NAME` of the robot's child being read.
    let mut owner = String::from("robot");
    let mut version_1_2 = false;
    loop {
        let event = reader.next();
        let line = reader.position().row + 1;
        let event = event.map_err(|e| {
            let p = e.position();
            UrdfError::Xml {
                line: p.row + 1,
                column: p.column + 1,
                reason: shorten(e.msg()),
            }
        })?;
        match event {
            XmlEvent::StartElement {
                name, attributes, ..
            } => {
                let attr = |key: &str| {
                    attributes
                        .iter()
                        .find(|a| a.name.prefix.is_none() && a.name.local_name == key)
                        .map(|a| a.value.as_str())
                };
                let local = name.local_name.as_str();
                if stack.is_empty() {
                    // The root: urdf-rs reads <robot> only.
                    if local != "robot" {
                        return Err(UrdfError::Structure {
                            element: format!("<{}>", shorten(local)),
                            what: "the root element must be <robot>".into(),
                            line,
                        });
                    }
                    version_1_2 = attr("version")
                        .and_then(|v| v.trim().split_once('.'))
                        .and_then(|(a, b)| Some((a.parse::<u32>().ok()?, b.parse::<u32>().ok()?)))
                        .is_some_and(|v| v >= (1, 2));
                    stack.push(Open {
                        spec: None,
                        path: String::new(),
                        field: String::new(),
                        children: Vec::new(),
                        line,
                    });
                    continue;
                }
                let top = stack.len() == 1;
                let (parent_spec, parent_path, parent_field) = match stack.last_mut() {
                    Some(p) => {
                        if p.spec.is_some() {
                            p.children.push(local.to_string());
                        }
                        (p.spec, p.path.clone(), p.field.clone())
                    }
                    None => (None, String::new(), String::new()),
                };
                let path = if top {
                    local.to_string()
                } else {
                    format!("{parent_path}/{local}")
                };
                let spec = match parent_spec {
                    _ if name.prefix.is_some() => None,
                    _ if top => lookup(&path),
                    Some(p)
                        if p.children.iter().any(|(c, _)| *c == local)
                            || (p.path.ends_with("geometry") && SHAPES.contains(&local)) =>
                    {
                        lookup(&path)
                    }
                    _ => None,
                };
                // The element names below the owner as written (`collision geometry box`).
                let field = match (top, parent_field.is_empty()) {
                    (true, _) => String::new(),
                    (false, true) => local.to_string(),
                    (false, false) => format!("{parent_field} {local}"),
                };
                if top {
                    owner = match attr("name") {
                        Some(n) => format!("{local} {}", shorten(n)),
                        None => format!("{local} (unnamed)"),
                    };
                }
                if let Some(s) = spec {
                    for key in s.required {
                        let optional = version_1_2 && s.path == "joint/limit";
                        if attr(key).is_none() && !optional {
                            let at = if field.is_empty() {
                                String::new()
                            } else {
                                format!("{field} ")
                            };
                            return Err(UrdfError::Structure {
                                element: owner.clone(),
                                what: format!("{at}has no {key} attribute"),
                                line,
                            });
                        }
                    }
                    for (key, n) in s.numbers {
                        if let Some(v) = attr(key) {
                            if !is_numbers(v, *n) {
                                return Err(UrdfError::BadNumber {
                                    element: owner.clone(),
                                    field: format!("{field} {key}"),
                                    expected: expected(*n),
                                    found: shorten(v),
                                    line,
                                });
                            }
                        }
                    }
                    if s.path == "joint" {
                        if let Some(t) = attr("type") {
                            if !JOINT_TYPES.contains(&t) {
                                let joint = attr("name").map(shorten).unwrap_or_default();
                                return Err(UrdfError::UnsupportedJointType {
                                    joint,
                                    found: shorten(t),
                                });
                            }
                        }
                    }
                }
                stack.push(Open {
                    spec,
                    path,
                    field,
                    children: Vec::new(),
                    line,
                });
            }
            XmlEvent::EndElement { .. } => {
                let Some(open) = stack.pop() else {
                    continue;
                };
                let Some(spec) = open.spec else {
                    continue;
                };
                let at = if open.field.is_empty() {
                    String::new()
                } else {
                    format!("{} ", open.field)
                };
                let problem = |what: String| UrdfError::Structure {
                    element: owner.clone(),
                    what: format!("{at}{what}"),
                    line: open.line,
                };
                for (child, count) in spec.children {
                    let n = open.children.iter().filter(|c| c == child).count();
                    match (count, n) {
                        (Count::One, 0) => return Err(problem(format!("has no <{child}>"))),
                        (Count::One | Count::AtMostOne, 2..) => {
                            return Err(problem(format!("has {n} <{child}> elements, at most 1")))
                        }
                        _ => {}
                    }
                }
                if spec.path.ends_with("geometry") {
                    let shapes = open.children.len();
                    if shapes != 1 {
                        return Err(problem(format!(
                            "holds {shapes} elements; it needs one of <box>, <cylinder>, <capsule>, <sphere>, <mesh>"
                        )));
                    }
                    if let Some(c) = open.children.first() {
                        if !SHAPES.contains(&c.as_str()) {
                            return Err(problem(format!(
                                "holds <{}>; it needs one of <box>, <cylinder>, <capsule>, <sphere>, <mesh>",
                                shorten(c)
                            )));
                        }
                    }
                }
            }
            XmlEvent::Characters(t) | XmlEvent::CData(t) if !t.trim().is_empty() => {
                // urdf-rs reads text inside its elements as an element (`<geometry>x</geometry>`
                // as a shape named x).
                if let Some(open) = stack.last().filter(|o| o.spec.is_some()) {
                    let at = if open.field.is_empty() {
                        "the element".to_string()
                    } else {
                        open.field.clone()
                    };
                    return Err(UrdfError::Structure {
                        element: owner.clone(),
                        what: format!(
                            "{at} holds text \"{}\"; only elements are read there",
                            shorten(t.trim())
                        ),
                        line,
                    });
                }
            }
            XmlEvent::EndDocument => return Ok(()),
            _ => {}
        }
    }
}
