//! Bar description files (TOML) for the RVM analysis, and the built-in default: the paper's
//! experimental bar (Sec. V) with two modules of assumed mass and inertia.
//!
//! ```toml
//! [bar]
//! length = 2.0            # l_f \[m\]
//! youngs_modulus = 70e9   # E \[Pa\]
//! density = 2700.0        # ρ [kg/m³]
//! width = 0.040           # \[m\] (or second_moment \[m⁴\] and area \[m²\])
//! thickness = 0.003       # \[m\]
//! modes = 4
//! damping_ratio = 0.01    # or rayleigh_alpha [1/s] and rayleigh_beta \[s\]
//! max_position = 2.0      # modules stay in (0, max_position], default length
//! [[module]]
//! position = 1.15         # \[m\]
//! mass = 0.25             # \[kg\]
//! inertia = 2e-3          # [kg m²]
//! thrust_angle = 0.0      # \[rad\], default 0 = normal to the bar
//! ```

use std::path::Path;

use aerolink_core::beam::{BarParams, Damping, RvmModule};
use serde::Deserialize;

use super::RvmError;

/// The built-in bar file (`models/rvm_paper_bar.toml`), embedded so the tools work without it.
pub const PAPER_BAR_TOML: &str = include_str!("../../../../models/rvm_paper_bar.toml");

/// Largest number of modes the analysis instantiates.
pub const MAX_MODES: usize = 8;
/// Largest number of modules the analysis instantiates.
pub const MAX_MODULES: usize = 4;

/// A validated bar description.
#[derive(Debug, Clone, PartialEq)]
pub struct BarSpec {
    /// The bar (E, I, ρ, A, l_f).
    pub bar: BarParams,
    /// Number of modes m, 1 ..= [`MAX_MODES`].
    pub modes: usize,
    /// Modal damping.
    pub damping: Damping,
    /// Modules stay in (0, max_position] \[m\]; default l_f.
    pub max_position: f64,
    /// The modules (0 ..= [`MAX_MODULES`]).
    pub modules: Vec<RvmModule>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileRoot {
    bar: FileBar,
    #[serde(default)]
    module: Vec<FileModule>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileBar {
    length: f64,
    youngs_modulus: f64,
    density: f64,
    width: Option<f64>,
    thickness: Option<f64>,
    second_moment: Option<f64>,
    area: Option<f64>,
    modes: Option<i64>,
    damping_ratio: Option<f64>,
    rayleigh_alpha: Option<f64>,
    rayleigh_beta: Option<f64>,
    max_position: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileModule {
    position: f64,
    mass: f64,
    inertia: f64,
    thrust_angle: Option<f64>,
}

/// A [`RvmError::BadFile`] for the bar file `source`.
fn bad_file(source: &str, reason: String) -> RvmError {
    RvmError::BadFile {
        path: source.to_string(),
        reason,
    }
}

fn positive(source: &str, key: &str, value: f64) -> Result<f64, RvmError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(bad_file(
            source,
            format!("[bar] {key} must be a finite number > 0, got {value}"),
        ))
    }
}

fn non_negative(source: &str, key: &str, value: f64) -> Result<f64, RvmError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(bad_file(
            source,
            format!("[bar] {key} must be a finite number >= 0, got {value}"),
        ))
    }
}

impl BarSpec {
    /// Parses and validates a bar description; `source` names it in error messages.
    pub fn from_toml_str(text: &str, source: &str) -> Result<Self, RvmError> {
        let root: FileRoot = toml::from_str(text).map_err(|e| {
            let reason = crate::reason::toml_reason(&e, text);
            bad_file(source, format!("malformed bar file: {reason}"))
        })?;
        let b = root.bar;
        let length = positive(source, "length", b.length)?;
        let youngs_modulus = positive(source, "youngs_modulus", b.youngs_modulus)?;
        let density = positive(source, "density", b.density)?;
        let (second_moment, area) = match (b.width, b.thickness, b.second_moment, b.area) {
            (Some(w), Some(t), None, None) => {
                let w = positive(source, "width", w)?;
                let t = positive(source, "thickness", t)?;
                (w * t * t * t / 12.0, w * t)
            }
            (None, None, Some(i), Some(a)) => (
                positive(source, "second_moment", i)?,
                positive(source, "area", a)?,
            ),
            _ => {
                return Err(bad_file(
                    source,
                    "[bar] needs either width and thickness, or second_moment and area".to_string(),
                ))
            }
        };
        let modes = b.modes.unwrap_or(4);
        if !(1..=MAX_MODES as i64).contains(&modes) {
            return Err(bad_file(
                source,
                format!("[bar] modes must be 1..={MAX_MODES}, got {modes}"),
            ));
        }
        // Each damping key on its own, so that a refusal names it.
        for (key, value) in [
            ("damping_ratio", b.damping_ratio),
            ("rayleigh_alpha", b.rayleigh_alpha),
            ("rayleigh_beta", b.rayleigh_beta),
        ] {
            if let Some(v) = value {
                non_negative(source, key, v)?;
            }
        }
        let damping = match (b.damping_ratio, b.rayleigh_alpha, b.rayleigh_beta) {
            (Some(z), None, None) => Damping::Ratio(z),
            (None, alpha, beta) if alpha.is_some() || beta.is_some() => Damping::Rayleigh {
                alpha: alpha.unwrap_or(0.0),
                beta: beta.unwrap_or(0.0),
            },
            (None, None, None) => Damping::Ratio(0.01),
            _ => {
                return Err(bad_file(
                    source,
                    "[bar] give damping_ratio or rayleigh_alpha/rayleigh_beta, not both"
                        .to_string(),
                ))
            }
        };
        damping
            .validate()
            .map_err(|e| bad_file(source, format!("[bar] damping: {e}")))?;
        let max_position = b.max_position.unwrap_or(length);
        if !(max_position.is_finite() && max_position > 0.0 && max_position <= length) {
            return Err(bad_file(
                source,
                format!("[bar] max_position must be in (0, length = {length}], got {max_position}"),
            ));
        }
        if root.module.len() > MAX_MODULES {
            return Err(bad_file(
                source,
                format!(
                    "at most {MAX_MODULES} [[module]] entries, got {}",
                    root.module.len()
                ),
            ));
        }
        let bar = BarParams {
            youngs_modulus,
            second_moment,
            density,
            area,
            length,
        };
        let mut modules = Vec::with_capacity(root.module.len());
        for (j, m) in root.module.iter().enumerate() {
            let module = RvmModule {
                position: m.position,
                mass: m.mass,
                inertia: m.inertia,
                thrust_angle: m.thrust_angle.unwrap_or(0.0),
            };
            module
                .validate(j, max_position)
                .and_then(|()| aerolink_core::beam::check_module_on_bar(&module, j, &bar))
                .map_err(|e| bad_file(source, format!("[[module]] {}: {e}", j + 1)))?;
            modules.push(module);
        }
        Ok(Self {
            bar,
            modes: modes as usize,
            damping,
            max_position,
            modules,
        })
    }

    /// Reads and validates a bar file.
    pub fn from_file(path: &Path) -> Result<Self, RvmError> {
        let text = std::fs::read_to_string(path).map_err(|e| RvmError::BadFile {
            path: path.display().to_string(),
            reason: format!("cannot read: {e}"),
        })?;
        Self::from_toml_str(&text, &path.display().to_string())
    }

    /// The built-in default: the paper's bar with two modules ([`PAPER_BAR_TOML`]).
    pub fn paper_default() -> Result<Self, RvmError> {
        Self::from_toml_str(PAPER_BAR_TOML, "built-in rvm_paper_bar.toml")
    }

    /// A module for position `x` taking mass, inertia and thrust angle from module `index` of
    /// this file (or the first module, or a massless module when the file has none).
    pub fn module_template(&self, index: usize, x: f64) -> RvmModule {
        let template = self
            .modules
            .get(index)
            .or_else(|| self.modules.first())
            .copied()
            .unwrap_or(RvmModule::new(x, 0.0, 0.0));
        RvmModule {
            position: x,
            ..template
        }
    }
}

#[cfg(test)]
mod tests {
    //! The embedded default parses to the paper's bar; bad files name the key at fault.
    use super::*;

    #[test]
    fn default_is_the_papers_bar() {
        let spec = BarSpec::paper_default().unwrap();
        assert_eq!(spec.bar.length, 2.0);
        assert!((spec.bar.area - 1.2e-4).abs() < 1e-18);
        assert!((spec.bar.second_moment - 0.04 * 0.003_f64.powi(3) / 12.0).abs() < 1e-24);
        assert_eq!(spec.modules.len(), 2);
        assert_eq!(spec.modes, 2);
        assert_eq!(spec.max_position, 1.95);
        assert_eq!(
            spec.damping,
            Damping::Rayleigh {
                alpha: 0.05,
                beta: 0.0
            }
        );
        assert_eq!(spec.modules[0].mass, 0.6);
    }

    #[test]
    fn bad_files_give_named_errors() {
        let cases = [
            ("[bar]\nlength = 2.0\n", "missing field"),
            (
                "[bar]\nlength = -2.0\nyoungs_modulus = 1e9\ndensity = 1.0\nwidth = 0.1\nthickness = 0.1\n",
                "length",
            ),
            (
                "[bar]\nlength = 2.0\nyoungs_modulus = 1e9\ndensity = 1.0\nwidth = 0.1\n",
                "width and thickness",
            ),
            (
                "[bar]\nlength = 2.0\nyoungs_modulus = 1e9\ndensity = 1.0\nwidth = 0.1\nthickness = 0.1\n[[module]]\nposition = 2.5\nmass = 0.1\ninertia = 0.0\n",
                "module position",
            ),
            (
                "[bar]\nlength = 2.0\nyoungs_modulus = 1e9\ndensity = 1.0\nwidth = 0.1\nthickness = 0.1\n[[module]]\nposition = 1.0\nmass = -0.1\ninertia = 0.0\n",
                "mass",
            ),
            ("[bar\nlength = 2.0", "malformed"),
            (
                "[bar]\nlength = 2.0\nyoungs_modulus = 1e9\ndensity = 1.0\nwidth = 0.1\nthickness = 0.1\nmodes = 0\n",
                "modes",
            ),
            (
                "[bar]\nlength = 2.0\nyoungs_modulus = 1e9\ndensity = 1.0\nwidth = 0.1\nthickness = 0.1\ncolour = 1\n",
                "colour",
            ),
        ];
        for (text, needle) in cases {
            let e = BarSpec::from_toml_str(text, "test.toml").unwrap_err();
            assert!(e.bad_input(), "{e}");
            assert!(e.to_string().contains(needle), "{e} lacks {needle}");
            assert!(e.to_string().contains("test.toml"));
        }
    }
}
