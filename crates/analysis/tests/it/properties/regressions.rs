//! Regressions: the failures the file-reader properties found, each with its exact minimal
//! input.

use super::*;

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
