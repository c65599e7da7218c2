//! URDF import (with `urdf-rs`) and URDF/MJCF export of DRAGON-type robots.
//!
//! **Import rules.** The chain is found by a naming convention ([`NameMap`], default the DRAGON
//! description's `link{i}`, `joint{i}_pitch`, `joint{i}_yaw`, `gimbal{i}_roll`,
//! `gimbal{i}_pitch`, `rotor{i}`), overridable in `ROBOT.mapping.toml` beside `ROBOT.urdf`
//! ([`ImportOptions`]). The bodies of link i are the link itself, the child of its joint pitch
//! axis (the inter-joint body), the child of its gimbal roll joint (the roll module, `{G_i}`)
//! and the child of its gimbal pitch joint (the pitch module with the rotors, `{F_i}`). Every
//! other link hangs on a fixed joint (or on the rotor joint: the thrust frame) and is lumped
//! exactly into the chain body it is attached to: masses add, CoGs average by mass, inertias
//! add by the parallel-axis theorem with each child's origin rotation applied to its tensor
//! (DRAGON (127)). Joint limits, axes and origins (rpy) are taken as given; an origin rotation
//! is carried into the child's data (the core's frames have none). The rotor joint's
//! `lower`/`upper` limits are the thrust limits \[N\]. The data caveats of dragon_quad.json are
//! fixed as in the built-in model, each with a [`UrdfWarning`] naming the element.
//!
//! **Errors.** Every problem is a [`UrdfError`] naming the link or joint (and the field).
//!
//! **Export.** [`to_urdf`] writes a clean URDF of a model (importing it gives the model back),
//! [`to_mjcf`] a MuJoCo model (free root body, hinge chain, gimbal position servos, one thrust
//! actuator per rotor at `{F_i}` along its z axis, the model's inertials, no contacts).

mod chain;
mod checks;
mod clusters;
mod convert;
mod error;
mod export;
mod fixes;
mod import;
mod lump;
mod naming;
mod scan;
mod tree;

pub use error::{UrdfError, UrdfWarning};
pub use export::{to_mjcf, to_urdf, MjcfOptions};
pub use import::{import_urdf, parse_urdf, ImportedRobot};
pub use lump::MassProperties;
pub use naming::{ImportOptions, NameMap};

use std::path::{Path, PathBuf};

/// The mapping file read beside `path` (`ROBOT.urdf` → `ROBOT.mapping.toml`).
pub fn mapping_path(path: &Path) -> PathBuf {
    path.with_extension("mapping.toml")
}

/// Reads the import options from the mapping file beside `path`, or the defaults when there is
/// none.
pub fn options_for(path: &Path) -> Result<ImportOptions, UrdfError> {
    let mapping = mapping_path(path);
    match std::fs::read_to_string(&mapping) {
        Ok(text) => toml::from_str(&text).map_err(|e| UrdfError::Mapping {
            path: mapping.display().to_string(),
            reason: crate::reason::toml_reason(&e, &text),
        }),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(ImportOptions::default()),
        Err(e) => Err(UrdfError::Mapping {
            path: mapping.display().to_string(),
            reason: e.to_string(),
        }),
    }
}
