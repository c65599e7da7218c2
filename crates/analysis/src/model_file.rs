//! Robot description files (TOML) for N-link DRAGON-type robots, read into the core's
//! [`RobotParams`]. The format (see `models/dragon_quad.toml`):
//!
//! ```toml
//! name = "dragon_quad"
//! base_link = 0            # CoG-frame axes (0 = root link)
//! gravity = 9.80665
//! [gimbal]                 # default gimbal of every link (a link may override it)
//! [joint]                  # default joint after every link but the last
//! [[link]]                 # one per link, root first
//! mass = 0.74
//! cog = [0.23, -0.007, -0.026]
//! inertia = [ixx, iyy, izz, ixy, ixz, iyz]
//! ```
//!
//! Every number is checked where it is written (finite; masses, inertia diagonals, thrust,
//! torque and speed limits, rotor mass and arm, gravity > 0; limits in order; unit axes;
//! realisable bodies), then by [`RobotModel::new`]; errors ([`RobotFileError`]) name the file,
//! the table (`[gimbal]`, `[joint]`, `[[link]] 2`, counted from 1) and the key, in a short
//! message (a malformed file: line, column and key, long words cut). [`load_robot`] reads a
//! `.urdf` file through the URDF importer ([`crate::urdf`]) instead, with the mapping file
//! beside it.

use std::path::Path;

use aerolink_core::multilink::{
    GimbalParams, JointParams, LinkParams, RigidBodyParams, RobotModel, RobotParams,
};
use serde::Deserialize;

pub use crate::robot::AnyRobot;

/// The built-in quad description, the same numbers as the core's `DRAGON_QUAD`.
pub const DRAGON_QUAD_TOML: &str = include_str!("../../../models/dragon_quad.toml");

/// A robot file (TOML or URDF) that was refused; every variant names the file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RobotFileError {
    /// The file cannot be read.
    #[error("{path}: cannot read robot file: {reason}")]
    Read {
        /// The file.
        path: String,
        /// The operating system's message.
        reason: String,
    },
    /// The TOML does not match the schema (names the key).
    #[error("{origin}: malformed robot file: {reason}")]
    Malformed {
        /// The file.
        origin: String,
        /// The TOML parser's message (line, key).
        reason: String,
    },
    /// A link without a gimbal and no default `[gimbal]`.
    #[error("{origin}: link {link}: no [link.gimbal] and no default [gimbal]")]
    MissingGimbal {
        /// The file.
        origin: String,
        /// 0-based link index.
        link: usize,
    },
    /// A link without a joint and no default `[joint]`.
    #[error("{origin}: link {link}: no [link.joint] and no default [joint]")]
    MissingJoint {
        /// The file.
        origin: String,
        /// 0-based link index.
        link: usize,
    },
    /// Fewer than 2 or more than 8 `[[link]]` entries.
    #[error("{origin}: {count} [[link]] entries; aerolink supports 2 to 8 links")]
    LinkCount {
        /// The file.
        origin: String,
        /// Entries found.
        count: usize,
    },
    /// A number outside its range: non-finite, a mass, inertia or limit that is not > 0,
    /// limits out of order, an axis that is not a unit vector.
    #[error("{origin}: {key} {rule}, got {value}")]
    BadValue {
        /// The file.
        origin: String,
        /// The table and the key, e.g. `[gimbal] roll_module.inertia[0]`, `[[link]] 2 mass`
        /// (`[[link]]` entries counted from 1).
        key: String,
        /// The rule it breaks (`must be a finite number > 0`, …).
        rule: &'static str,
        /// The value read (the norm of an axis, the upper of two limits).
        value: f64,
    },
    /// A body (mass, CoG, inertia) that is not physically realisable, as the core's
    /// validation says (inertia not positive definite, principal moments that violate the
    /// triangle inequality).
    #[error("{origin}: {body}: {source}")]
    BadBody {
        /// The file.
        origin: String,
        /// The table and the body, e.g. `[gimbal] roll_module`, `[[link]] 2 (mass, cog, inertia)`.
        body: String,
        /// The core's verdict.
        source: aerolink_core::Error,
    },
    /// A value refused by the core's validation.
    #[error("{origin}: {source}")]
    Invalid {
        /// The file.
        origin: String,
        /// The core's verdict (names the parameter and the link index).
        source: aerolink_core::Error,
    },
    /// A URDF refused by the importer (names the link or joint).
    #[error("{origin}: {source}")]
    Urdf {
        /// The file.
        origin: String,
        /// The importer's verdict.
        source: crate::urdf::UrdfError,
    },
}

/// A body in a file: mass \[kg\], CoG \[m\], inertia `[ixx, iyy, izz, ixy, ixz, iyz]` [kg m²].
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyFile {
    /// Mass \[kg\].
    pub mass: f64,
    /// CoG in the body's frame \[m\].
    pub cog: [f64; 3],
    /// `[ixx, iyy, izz, ixy, ixz, iyz]` about the CoG [kg m²].
    pub inertia: [f64; 6],
}

impl From<&BodyFile> for RigidBodyParams {
    fn from(b: &BodyFile) -> Self {
        let i = b.inertia;
        RigidBodyParams {
            mass: b.mass,
            cog: b.cog,
            inertia: [[i[0], i[3], i[4]], [i[3], i[1], i[5]], [i[4], i[5], i[2]]],
        }
    }
}

/// A gimbal in a file (fields as in [`GimbalParams`]).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GimbalFile {
    /// Roll axis origin in the link frame \[m\].
    pub roll_origin: [f64; 3],
    /// {G}→{F} offset along the roll frame's z \[m\].
    pub pitch_offset: f64,
    /// Roll module (roll frame).
    pub roll_module: BodyFile,
    /// Pitch module with rotors (thrust frame).
    pub pitch_module: BodyFile,
    /// Thrust limits \[N\].
    pub thrust_limits: [f64; 2],
    /// Roll limits \[rad\].
    pub roll_limits: [f64; 2],
    /// Pitch limits \[rad\].
    pub pitch_limits: [f64; 2],
    /// One rotor's mass \[kg\] (eq. 15).
    pub rotor_mass: f64,
    /// Rotor distance from the roll axis \[m\] (eq. 15).
    pub rotor_arm: f64,
}

/// A joint in a file (fields as in [`JointParams`]).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointFile {
    /// Pitch axis origin in the link frame \[m\].
    pub pitch_origin: [f64; 3],
    /// Pitch axis (unit).
    pub pitch_axis: [f64; 3],
    /// Yaw axis origin in the inter-joint frame \[m\].
    pub yaw_origin: [f64; 3],
    /// Yaw axis (unit).
    pub yaw_axis: [f64; 3],
    /// Inter-joint module (inter-joint frame).
    pub inter_joint: BodyFile,
    /// Pitch limits \[rad\].
    pub pitch_limits: [f64; 2],
    /// Yaw limits \[rad\].
    pub yaw_limits: [f64; 2],
    /// Torque limit [N m].
    pub max_torque: f64,
    /// Speed limit [rad/s].
    pub max_speed: f64,
}

/// A link in a file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkFile {
    /// Link mass \[kg\].
    pub mass: f64,
    /// Link CoG \[m\].
    pub cog: [f64; 3],
    /// Link inertia `[ixx, iyy, izz, ixy, ixz, iyz]`.
    pub inertia: [f64; 6],
    /// Gimbal of this link (default: the file's `[gimbal]`).
    pub gimbal: Option<GimbalFile>,
    /// Joint to the next link (default: the file's `[joint]`).
    pub joint: Option<JointFile>,
}

/// A whole robot file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotFile {
    /// Name of the robot.
    pub name: Option<String>,
    /// Base link of the CoG frame's axes (default 0).
    #[serde(default)]
    pub base_link: usize,
    /// Gravity [m/s²] (default 9.80665).
    pub gravity: Option<f64>,
    /// Default gimbal.
    pub gimbal: Option<GimbalFile>,
    /// Default joint.
    pub joint: Option<JointFile>,
    /// Links, root first.
    pub link: Vec<LinkFile>,
}

/// What a number of a robot file must be.
#[derive(Debug, Clone, Copy)]
enum Rule {
    Finite,
    Positive,
    NonNegative,
}

impl Rule {
    fn holds(self, v: f64) -> bool {
        v.is_finite()
            && match self {
                Rule::Finite => true,
                Rule::Positive => v > 0.0,
                Rule::NonNegative => v >= 0.0,
            }
    }

    fn text(self) -> &'static str {
        match self {
            Rule::Finite => "must be a finite number",
            Rule::Positive => "must be a finite number > 0",
            Rule::NonNegative => "must be a finite number >= 0",
        }
    }
}

/// Checks every number of a file where it is written, so that a refusal names the table and
/// the key (the core's validation, run afterwards, names only its own parameters).
struct FileCheck<'a> {
    origin: &'a str,
}

impl FileCheck<'_> {
    fn bad(&self, table: &str, key: &str, rule: &'static str, value: f64) -> RobotFileError {
        RobotFileError::BadValue {
            origin: self.origin.to_string(),
            key: if table.is_empty() {
                key.to_string()
            } else {
                format!("{table} {key}")
            },
            rule,
            value,
        }
    }

    fn number(&self, table: &str, key: &str, v: f64, rule: Rule) -> Result<(), RobotFileError> {
        if rule.holds(v) {
            Ok(())
        } else {
            Err(self.bad(table, key, rule.text(), v))
        }
    }

    /// Every element of an array, with the rule of element `i`.
    fn array(
        &self,
        table: &str,
        key: &str,
        values: &[f64],
        rule: impl Fn(usize) -> Rule,
    ) -> Result<(), RobotFileError> {
        for (i, v) in values.iter().enumerate() {
            if !rule(i).holds(*v) {
                return Err(self.bad(table, &format!("{key}[{i}]"), rule(i).text(), *v));
            }
        }
        Ok(())
    }

    /// `[lower, upper]` limits: finite, in order (thrust limits: lower >= 0, upper > lower).
    fn limits(
        &self,
        table: &str,
        key: &str,
        l: &[f64; 2],
        thrust: bool,
    ) -> Result<(), RobotFileError> {
        if thrust {
            self.array(table, key, l, |i| {
                if i == 0 {
                    Rule::NonNegative
                } else {
                    Rule::Positive
                }
            })?;
            if l[1] <= l[0] {
                return Err(self.bad(table, key, "must be [min, max] with max > min", l[1]));
            }
        } else {
            self.array(table, key, l, |_| Rule::Finite)?;
            if l[1] < l[0] {
                return Err(self.bad(
                    table,
                    key,
                    "must be [lower, upper] with lower <= upper",
                    l[1],
                ));
            }
        }
        Ok(())
    }

    fn axis(&self, table: &str, key: &str, a: &[f64; 3]) -> Result<(), RobotFileError> {
        self.array(table, key, a, |_| Rule::Finite)?;
        let norm = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
        if (norm - 1.0).abs() > 1e-9 {
            return Err(self.bad(table, key, "must be a unit vector (norm 1)", norm));
        }
        Ok(())
    }

    /// A body: mass > 0, finite CoG, inertia diagonal > 0 and products finite, then the core's
    /// check of the tensor. `prefix` is the body's key with a dot (`roll_module.`), or empty
    /// for a link's own mass, cog and inertia.
    fn body(&self, table: &str, prefix: &str, b: &BodyFile) -> Result<(), RobotFileError> {
        self.number(table, &format!("{prefix}mass"), b.mass, Rule::Positive)?;
        self.array(table, &format!("{prefix}cog"), &b.cog, |_| Rule::Finite)?;
        self.array(table, &format!("{prefix}inertia"), &b.inertia, |i| {
            if i < 3 {
                Rule::Positive
            } else {
                Rule::Finite
            }
        })?;
        RigidBodyParams::from(b)
            .validate("body", 0)
            .map_err(|source| RobotFileError::BadBody {
                origin: self.origin.to_string(),
                body: match prefix.strip_suffix('.') {
                    Some(name) => format!("{table} {name}"),
                    None => format!("{table} (mass, cog, inertia)"),
                },
                source,
            })
    }

    fn gimbal(&self, table: &str, prefix: &str, g: &GimbalFile) -> Result<(), RobotFileError> {
        let key = |k: &str| format!("{prefix}{k}");
        self.array(table, &key("roll_origin"), &g.roll_origin, |_| Rule::Finite)?;
        self.number(table, &key("pitch_offset"), g.pitch_offset, Rule::Finite)?;
        self.body(table, &key("roll_module."), &g.roll_module)?;
        self.body(table, &key("pitch_module."), &g.pitch_module)?;
        self.limits(table, &key("thrust_limits"), &g.thrust_limits, true)?;
        self.limits(table, &key("roll_limits"), &g.roll_limits, false)?;
        self.limits(table, &key("pitch_limits"), &g.pitch_limits, false)?;
        self.number(table, &key("rotor_mass"), g.rotor_mass, Rule::Positive)?;
        self.number(table, &key("rotor_arm"), g.rotor_arm, Rule::Positive)
    }

    fn joint(&self, table: &str, prefix: &str, j: &JointFile) -> Result<(), RobotFileError> {
        let key = |k: &str| format!("{prefix}{k}");
        self.array(table, &key("pitch_origin"), &j.pitch_origin, |_| {
            Rule::Finite
        })?;
        self.axis(table, &key("pitch_axis"), &j.pitch_axis)?;
        self.array(table, &key("yaw_origin"), &j.yaw_origin, |_| Rule::Finite)?;
        self.axis(table, &key("yaw_axis"), &j.yaw_axis)?;
        self.body(table, &key("inter_joint."), &j.inter_joint)?;
        self.limits(table, &key("pitch_limits"), &j.pitch_limits, false)?;
        self.limits(table, &key("yaw_limits"), &j.yaw_limits, false)?;
        self.number(table, &key("max_torque"), j.max_torque, Rule::Positive)?;
        self.number(table, &key("max_speed"), j.max_speed, Rule::Positive)
    }

    fn file(&self, file: &RobotFile) -> Result<(), RobotFileError> {
        if let Some(g) = file.gravity {
            self.number("", "gravity", g, Rule::Positive)?;
        }
        if let Some(g) = &file.gimbal {
            self.gimbal("[gimbal]", "", g)?;
        }
        if let Some(j) = &file.joint {
            self.joint("[joint]", "", j)?;
        }
        for (i, link) in file.link.iter().enumerate() {
            let table = format!("[[link]] {}", i + 1);
            self.body(
                &table,
                "",
                &BodyFile {
                    mass: link.mass,
                    cog: link.cog,
                    inertia: link.inertia,
                },
            )?;
            if let Some(g) = &link.gimbal {
                self.gimbal(&table, "gimbal.", g)?;
            }
            if let Some(j) = &link.joint {
                self.joint(&table, "joint.", j)?;
            }
        }
        Ok(())
    }
}

fn params_of<const N: usize>(
    file: &RobotFile,
    origin: &str,
) -> Result<RobotParams<N>, RobotFileError> {
    let mut links = [RobotParams::<N>::dragon_like().links[0]; N];
    for (i, (slot, link)) in links.iter_mut().zip(file.link.iter()).enumerate() {
        let gimbal = link
            .gimbal
            .as_ref()
            .or(file.gimbal.as_ref())
            .ok_or_else(|| RobotFileError::MissingGimbal {
                origin: origin.to_string(),
                link: i,
            })?;
        let joint = match link.joint.as_ref().or(file.joint.as_ref()) {
            Some(j) => JointParams {
                pitch_origin: j.pitch_origin,
                pitch_axis: j.pitch_axis,
                yaw_origin: j.yaw_origin,
                yaw_axis: j.yaw_axis,
                inter_joint: (&j.inter_joint).into(),
                pitch_limits: j.pitch_limits,
                yaw_limits: j.yaw_limits,
                max_torque: j.max_torque,
                max_speed: j.max_speed,
            },
            // The last link has no joint after it: any value is ignored.
            None if i + 1 == N => aerolink_core::multilink::quad::JOINT,
            None => {
                return Err(RobotFileError::MissingJoint {
                    origin: origin.to_string(),
                    link: i,
                })
            }
        };
        *slot = LinkParams {
            body: RigidBodyParams::from(&BodyFile {
                mass: link.mass,
                cog: link.cog,
                inertia: link.inertia,
            }),
            gimbal: GimbalParams {
                roll_origin: gimbal.roll_origin,
                pitch_offset: gimbal.pitch_offset,
                roll_module: (&gimbal.roll_module).into(),
                pitch_module: (&gimbal.pitch_module).into(),
                thrust_min: gimbal.thrust_limits[0],
                thrust_max: gimbal.thrust_limits[1],
                roll_limits: gimbal.roll_limits,
                pitch_limits: gimbal.pitch_limits,
                rotor_mass: gimbal.rotor_mass,
                rotor_arm: gimbal.rotor_arm,
            },
            joint,
        };
    }
    Ok(RobotParams {
        links,
        base_link: file.base_link,
        gravity: file
            .gravity
            .unwrap_or(aerolink_core::multilink::quad::STANDARD_GRAVITY),
    })
}

fn build<const N: usize>(file: &RobotFile, origin: &str) -> Result<RobotModel<N>, RobotFileError> {
    let params = params_of::<N>(file, origin)?;
    RobotModel::new(params).map_err(|source| RobotFileError::Invalid {
        origin: origin.to_string(),
        source,
    })
}

/// Parses a robot description from TOML text; `origin` names it in errors.
pub fn parse_robot(text: &str, origin: &str) -> Result<AnyRobot, RobotFileError> {
    let file: RobotFile = toml::from_str(text).map_err(|e| RobotFileError::Malformed {
        origin: origin.to_string(),
        reason: crate::reason::toml_reason(&e, text),
    })?;
    FileCheck { origin }.file(&file)?;
    Ok(match file.link.len() {
        2 => AnyRobot::L2(build(&file, origin)?),
        3 => AnyRobot::L3(build(&file, origin)?),
        4 => AnyRobot::L4(build(&file, origin)?),
        5 => AnyRobot::L5(build(&file, origin)?),
        6 => AnyRobot::L6(build(&file, origin)?),
        7 => AnyRobot::L7(build(&file, origin)?),
        8 => AnyRobot::L8(build(&file, origin)?),
        n => {
            return Err(RobotFileError::LinkCount {
                origin: origin.to_string(),
                count: n,
            })
        }
    })
}

/// Reads a robot description file: TOML, or URDF when the name ends in `.urdf` (with the
/// mapping file `ROBOT.mapping.toml` beside it, if any). The importer's warnings (data fixes,
/// defaults, links left out) are printed to standard error, each naming the element; use
/// [`load_robot_reporting`] to get them instead.
pub fn load_robot(path: &Path) -> Result<AnyRobot, RobotFileError> {
    let (robot, warnings) = load_robot_reporting(path)?;
    for w in warnings {
        eprintln!("warning: {}: {w}", path.display());
    }
    Ok(robot)
}

/// As [`load_robot`], returning the URDF importer's warnings (none for TOML files).
pub fn load_robot_reporting(
    path: &Path,
) -> Result<(AnyRobot, Vec<crate::urdf::UrdfWarning>), RobotFileError> {
    let origin = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| RobotFileError::Read {
        path: origin.clone(),
        reason: e.to_string(),
    })?;
    let is_urdf = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("urdf"));
    if !is_urdf {
        return Ok((parse_robot(&text, &origin)?, Vec::new()));
    }
    let urdf = |source| RobotFileError::Urdf {
        origin: origin.clone(),
        source,
    };
    let options = crate::urdf::options_for(path).map_err(urdf)?;
    let imported = crate::urdf::parse_urdf(&text, &options).map_err(urdf)?;
    let robot = imported.into_any().map_err(urdf)?;
    Ok((robot, imported.warnings))
}

/// The built-in quad DRAGON (from [`DRAGON_QUAD_TOML`]).
pub fn dragon_quad() -> Result<RobotModel<4>, RobotFileError> {
    match parse_robot(DRAGON_QUAD_TOML, "models/dragon_quad.toml")? {
        AnyRobot::L4(m) => Ok(m),
        other => Err(RobotFileError::LinkCount {
            origin: "models/dragon_quad.toml".into(),
            count: crate::with_robot!(&other, m => m.params().links.len()),
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use aerolink_core::multilink::DRAGON_QUAD;

    #[test]
    fn the_toml_quad_equals_the_cores_built_in_quad() {
        // Same numbers up to the rounding of the roll-inertia fix (0.0139 − 2e-4 in the core,
        // 0.0137 in the file): every field within 1e-15, limits and counts exactly.
        let model = dragon_quad().unwrap();
        let (a, b) = (model.params(), &DRAGON_QUAD);
        let close = |x: f64, y: f64| (x - y).abs() <= 1e-15;
        let body = |x: &RigidBodyParams, y: &RigidBodyParams| {
            close(x.mass, y.mass)
                && (0..3).all(|i| close(x.cog[i], y.cog[i]))
                && (0..3).all(|i| (0..3).all(|j| close(x.inertia[i][j], y.inertia[i][j])))
        };
        assert_eq!(a.base_link, b.base_link);
        assert!(close(a.gravity, b.gravity));
        for (x, y) in a.links.iter().zip(b.links.iter()) {
            assert!(body(&x.body, &y.body), "{:?} vs {:?}", x.body, y.body);
            assert!(body(&x.gimbal.roll_module, &y.gimbal.roll_module));
            assert!(body(&x.gimbal.pitch_module, &y.gimbal.pitch_module));
            assert!(body(&x.joint.inter_joint, &y.joint.inter_joint));
            let (mut gx, gy) = (x.gimbal, y.gimbal);
            (gx.roll_module, gx.pitch_module) = (gy.roll_module, gy.pitch_module);
            assert_eq!(gx, gy);
            let (mut jx, jy) = (x.joint, y.joint);
            jx.inter_joint = jy.inter_joint;
            assert_eq!(jx, jy);
        }
    }

    #[test]
    fn the_toml_quad_matches_the_source_data_file() {
        // Independent source: shared/data/dragon_quad.json (paper_era_2021).
        let path =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/dragon_quad.json");
        let Ok(text) = std::fs::read_to_string(&path) else {
            panic!("shared data file missing at {}", path.display());
        };
        let json: serde_json::Value = serde_json::from_str(&text).unwrap();
        let era = &json["paper_era_2021"];
        let model = dragon_quad().unwrap();
        let p = model.params();
        let links = ["link1_head", "link2_baselink", "link3_general", "link4_end"];
        for (i, name) in links.iter().enumerate() {
            let l = &era["links"][name];
            assert_eq!(p.links[i].body.mass, l["mass"].as_f64().unwrap());
            for k in 0..3 {
                assert_eq!(p.links[i].body.cog[k], l["cog"][k].as_f64().unwrap());
            }
            // The roll-inertia fix moved diag(0, 2e-4, 2e-4) from the link to the roll module.
            let iyy = l["inertia"]["iyy"].as_f64().unwrap();
            assert!((p.links[i].body.inertia[1][1] - (iyy - 2e-4)).abs() < 1e-15);
        }
        let roll = &era["gimbal_modules_per_link"]["gimbal_roll_module"];
        assert_eq!(
            p.links[0].gimbal.roll_module.mass,
            roll["mass"].as_f64().unwrap()
        );
        let ixx = roll["inertia"]["ixx"].as_f64().unwrap();
        assert_eq!(p.links[0].gimbal.roll_module.inertia[0][0], ixx);
        let offset = era["kinematics"]["offset_G_to_F_gimbal_pitch_origin_in_roll_frame"]["xyz"][2]
            .as_f64()
            .unwrap();
        assert_eq!(p.links[0].gimbal.pitch_offset, offset);
        assert_eq!(
            p.links[0].joint.pitch_origin[0],
            era["kinematics"]["link_length_L"]["value"]
                .as_f64()
                .unwrap()
        );
        assert!((model.total_mass() - 7.355).abs() < 1e-3);
    }

    #[test]
    fn malformed_files_give_errors_naming_the_problem() {
        let err = parse_robot("link = 3", "x.toml").unwrap_err().to_string();
        assert!(err.contains("x.toml") && err.contains("malformed"), "{err}");
        let one_link = DRAGON_QUAD_TOML.replacen("[[link]]", "[[ignored]]", 3);
        assert!(parse_robot(&one_link, "y.toml").is_err());
        let negative = DRAGON_QUAD_TOML.replacen("mass = 0.7408", "mass = -0.7408", 1);
        let err = parse_robot(&negative, "z.toml").unwrap_err().to_string();
        assert!(err.contains("mass"), "{err}");
    }
}
