//! Helpers shared by the test modules.

use std::path::PathBuf;

use aerolink_core::multilink::{RobotModel, DRAGON_QUAD};

/// The core's built-in quad, validated.
pub fn quad_model() -> RobotModel<4> {
    RobotModel::new(DRAGON_QUAD).unwrap()
}

/// A file of the project's shared data folder (`../shared/data/` beside the repository).
pub fn shared_data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/data")
        .join(name)
}

/// The text of the 2021 quad's URDF.
pub fn quad_urdf_text() -> String {
    let path = shared_data("dragon_quad_2021.urdf");
    std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("shared data file {}: {e}", path.display()))
}

/// Replaces the first `from` after the first `anchor` in `text` (an edit inside one element).
pub fn edit_after(text: &str, anchor: &str, from: &str, to: &str) -> String {
    let start = text
        .find(anchor)
        .unwrap_or_else(|| panic!("anchor {anchor:?} not in the text"));
    let offset = text[start..]
        .find(from)
        .unwrap_or_else(|| panic!("{from:?} not after {anchor:?}"));
    let at = start + offset;
    format!("{}{}{}", &text[..at], to, &text[at + from.len()..])
}
