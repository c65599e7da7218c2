//! The naming convention that finds the chain in a URDF, and the import options (both readable
//! from the small TOML mapping file beside a URDF, `ROBOT.mapping.toml` for `ROBOT.urdf`).
//!
//! ```toml
//! # robot.mapping.toml: every key optional; `{i}` is the 1-based link index
//! leave_out_below = 0.001   # kg: lumped links lighter than this are left out
//! rotor_mass = 0.193        # kg, one rotor (DRAGON (15)); default: the built-in quad's, warned
//! rotor_arm = 0.1115        # m, rotor distance from the roll axis (DRAGON (15))
//! base_link = 0             # link whose axes the CoG frame takes
//! [names]
//! link = "arm{i}"
//! joint_pitch = "j{i}_p"
//! ```

use serde::Deserialize;

/// Name templates of the chain's elements; `{i}` stands for the 1-based link index. Defaults:
/// the DRAGON description's names (`link{i}`, `joint{i}_pitch`, `joint{i}_yaw`, `gimbal{i}_roll`,
/// `gimbal{i}_pitch`, `rotor{i}`).
#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NameMap {
    /// Link i (`{L_i}`), default `link{i}`.
    pub link: String,
    /// Pitch joint after link i (parent: link i, child: the inter-joint body), `joint{i}_pitch`.
    pub joint_pitch: String,
    /// Yaw joint after link i (parent: the inter-joint body, child: link i+1), `joint{i}_yaw`.
    pub joint_yaw: String,
    /// Gimbal roll joint of link i (child: the roll module, `{G_i}`), `gimbal{i}_roll`.
    pub gimbal_roll: String,
    /// Gimbal pitch joint of link i (child: the pitch module with rotors, `{F_i}`),
    /// `gimbal{i}_pitch`.
    pub gimbal_pitch: String,
    /// Rotor joint of link i (parent: the pitch module, child: the thrust frame; its
    /// `lower`/`upper` limits are the thrust limits \[N\]), `rotor{i}`.
    pub rotor: String,
}

impl Default for NameMap {
    fn default() -> Self {
        Self {
            link: "link{i}".into(),
            joint_pitch: "joint{i}_pitch".into(),
            joint_yaw: "joint{i}_yaw".into(),
            gimbal_roll: "gimbal{i}_roll".into(),
            gimbal_pitch: "gimbal{i}_pitch".into(),
            rotor: "rotor{i}".into(),
        }
    }
}

/// Fills `{i}` of a template with the 1-based index `i`.
pub(crate) fn fill(template: &str, i: usize) -> String {
    template.replace("{i}", &i.to_string())
}

/// How a URDF is read into a robot model.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ImportOptions {
    /// Naming convention of the chain.
    pub names: NameMap,
    /// Leave out the lumped links (fixed or thrust-frame children) lighter than this \[kg\];
    /// `None` (default) lumps every link in. Each one left out is reported as a warning.
    pub leave_out_below: Option<f64>,
    /// Apply the data fixes of the built-in model (default true): a gimbal-roll module whose
    /// inertia violates the triangle inequality gets `diag(0, d, d)` (roll axes) moved from its
    /// link, and joint limits at ±π/2 get a margin; each fix is warned with the element's name.
    pub apply_fixes: bool,
    /// One rotor's mass m_rotor \[kg\] for I_φ = 2 m_rotor l² (DRAGON (15)); a URDF has no such
    /// field. Default: the built-in quad's 0.193 kg, with a warning.
    pub rotor_mass: Option<f64>,
    /// Rotor distance l from the roll axis \[m\] (DRAGON (15)). Default: the built-in quad's
    /// 0.1115 m, with a warning.
    pub rotor_arm: Option<f64>,
    /// Link whose axes the CoG frame takes (0-based, default 0 = the root link).
    pub base_link: usize,
    /// Gravity [m/s²] (default 9.80665).
    pub gravity: f64,
}

impl Default for ImportOptions {
    fn default() -> Self {
        Self {
            names: NameMap::default(),
            leave_out_below: None,
            apply_fixes: true,
            rotor_mass: None,
            rotor_arm: None,
            base_link: 0,
            gravity: aerolink_core::multilink::quad::STANDARD_GRAVITY,
        }
    }
}
