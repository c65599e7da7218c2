//! URDF → [`RobotParams`]: the tree is checked, the chain is found by the naming convention,
//! every link joined by a fixed joint (or hanging under a rotor joint, the thrust frame) is
//! lumped exactly into its chain body, and the URDF frames are re-expressed in the core's
//! frames (a joint origin's `rpy` is carried into the child's data, so the core's link frames
//! are the URDF's up to that carried rotation).

use aerolink_core::multilink::{LinkParams, RobotModel, RobotParams};
use urdf_rs::Robot;

use super::chain::Chain;
use super::checks::check_numbers;
use super::clusters::{Clusters, Lumper};
use super::convert::chain_links;
use super::error::{UrdfError, UrdfWarning};
use super::fixes::{apply_fixes, chain_names};
use super::naming::ImportOptions;
use super::scan::scan;
use super::tree::Tree;
use crate::reason::shorten;
use crate::robot::AnyRobot;

/// Built-in quad's rotor mass \[kg\] (DRAGON (15); INFERRED in dragon_quad.json).
const DEFAULT_ROTOR_MASS: f64 = 0.193;
/// Built-in quad's rotor arm \[m\] (DRAGON (15)).
const DEFAULT_ROTOR_ARM: f64 = 0.1115;

/// A URDF read into the core's parameters, with what the importer did.
#[derive(Debug, Clone, PartialEq)]
pub struct ImportedRobot {
    /// The URDF's robot name.
    pub name: String,
    /// Links root first, in the core's frames (N = `links.len()`, 2..=8).
    pub links: Vec<LinkParams>,
    /// Link whose axes the CoG frame takes.
    pub base_link: usize,
    /// Gravity [m/s²].
    pub gravity: f64,
    /// URDF names of the chain bodies of each link: `[link, inter-joint body, roll module,
    /// pitch module]` (the inter-joint body is empty for the last link).
    pub bodies: Vec<[String; 4]>,
    /// `(lumped link, chain body it was lumped into)`, in file order.
    pub lumped: Vec<(String, String)>,
    /// Every change or assumption, naming the element.
    pub warnings: Vec<UrdfWarning>,
}

impl ImportedRobot {
    /// Number of links N.
    pub fn link_count(&self) -> usize {
        self.links.len()
    }

    /// Total mass \[kg\].
    pub fn total_mass(&self) -> f64 {
        let n = self.links.len();
        self.links
            .iter()
            .enumerate()
            .map(|(i, l)| {
                let ij = if i + 1 < n {
                    l.joint.inter_joint.mass
                } else {
                    0.0
                };
                l.body.mass + l.gimbal.roll_module.mass + l.gimbal.pitch_module.mass + ij
            })
            .sum()
    }

    /// The parameters as the core's fixed-size struct (no validation: with
    /// `apply_fixes = false` they may hold the source's invalid roll inertia, which
    /// [`aerolink_core::multilink::Kinematics::compute`] accepts and [`RobotModel::new`] refuses).
    pub fn params<const N: usize>(&self) -> Result<RobotParams<N>, UrdfError> {
        let links: [LinkParams; N] =
            self.links
                .clone()
                .try_into()
                .map_err(|v: Vec<LinkParams>| UrdfError::LinkCount {
                    count: v.len(),
                    template: format!("(a {N}-link model was asked for)"),
                })?;
        Ok(RobotParams {
            links,
            base_link: self.base_link,
            gravity: self.gravity,
        })
    }

    /// The validated model; a refusal names the chain body or joint.
    pub fn model<const N: usize>(&self) -> Result<RobotModel<N>, UrdfError> {
        let params = self.params::<N>()?;
        for (i, (l, names)) in params.links.iter().zip(self.bodies.iter()).enumerate() {
            let mut bodies = vec![
                (&l.body, &names[0]),
                (&l.gimbal.roll_module, &names[2]),
                (&l.gimbal.pitch_module, &names[3]),
            ];
            if i + 1 < N {
                bodies.push((&l.joint.inter_joint, &names[1]));
            }
            for (b, name) in bodies {
                b.validate("body", i)
                    .map_err(|source| UrdfError::InvalidBody {
                        link: name.clone(),
                        source,
                    })?;
            }
        }
        RobotModel::new(params).map_err(|source| UrdfError::Invalid {
            element: format!("robot {}", self.name),
            source,
        })
    }

    /// The validated model as an [`AnyRobot`].
    pub fn into_any(&self) -> Result<AnyRobot, UrdfError> {
        Ok(match self.links.len() {
            2 => AnyRobot::L2(self.model()?),
            3 => AnyRobot::L3(self.model()?),
            4 => AnyRobot::L4(self.model()?),
            5 => AnyRobot::L5(self.model()?),
            6 => AnyRobot::L6(self.model()?),
            7 => AnyRobot::L7(self.model()?),
            8 => AnyRobot::L8(self.model()?),
            n => {
                return Err(UrdfError::LinkCount {
                    count: n,
                    template: "the chain".into(),
                })
            }
        })
    }
}

/// Parses URDF text with `urdf-rs` and imports it (see [`import_urdf`]). The text is checked
/// first (XML syntax, numbers, required elements and attributes, joint types)
/// so that a refusal names the line, the element and the attribute.
pub fn parse_urdf(text: &str, options: &ImportOptions) -> Result<ImportedRobot, UrdfError> {
    scan(text)?;
    let robot = urdf_rs::read_from_string(text).map_err(|e| UrdfError::Parse {
        reason: shorten(&e.to_string()),
    })?;
    import_urdf(&robot, options)
}

/// Imports a parsed URDF (see the module docs for the rules); errors name the element.
pub fn import_urdf(robot: &Robot, options: &ImportOptions) -> Result<ImportedRobot, UrdfError> {
    if let Some(t) = options.leave_out_below {
        if !(t.is_finite() && t >= 0.0) {
            return Err(UrdfError::BadOption {
                option: "leave_out_below",
                reason: format!("must be a finite mass >= 0, got {t}"),
            });
        }
    }
    check_numbers(robot)?;
    let tree = Tree::new(robot)?;
    let names = &options.names;
    let chain = Chain::find(robot, &tree, names)?;
    let n = chain.n;
    let clusters = Clusters::build(robot, &tree, &chain)?;

    // Lumping (file order of the members for a reproducible sum).
    let mut lumper = Lumper::new(robot, &tree, &clusters, options.leave_out_below);

    let rotor_mass = options.rotor_mass.unwrap_or(DEFAULT_ROTOR_MASS);
    let rotor_arm = options.rotor_arm.unwrap_or(DEFAULT_ROTOR_ARM);

    let mut links = chain_links(&chain, names, &clusters, &mut lumper, rotor_mass, rotor_arm)?;
    let Lumper {
        mut warnings,
        lumped,
        ..
    } = lumper;
    let bodies = chain.bodies;

    if options.rotor_mass.is_none() || options.rotor_arm.is_none() {
        warnings.push(UrdfWarning::RotorDefaults {
            rotor_mass,
            rotor_arm,
        });
    }
    if options.apply_fixes {
        apply_fixes(&mut links, &bodies, &chain_names(names, n), &mut warnings);
    }
    if options.base_link >= n {
        return Err(UrdfError::BadOption {
            option: "base_link",
            reason: format!("{} is not a link index (0..{n})", options.base_link),
        });
    }
    Ok(ImportedRobot {
        name: robot.name.clone(),
        links,
        base_link: options.base_link,
        gravity: options.gravity,
        bodies,
        lumped,
        warnings,
    })
}
