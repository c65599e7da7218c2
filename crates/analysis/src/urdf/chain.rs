//! Discovery of the chain by the naming convention: the links `link{i}`, the chain joints
//! with their roles, the chain bodies of each link and the joints that do not belong.

use std::collections::HashMap;

use urdf_rs::{Joint, JointType, Robot};

use super::checks::type_name;
use super::error::UrdfError;
use super::naming::{fill, NameMap};
use super::tree::Tree;

/// The role of a chain joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Role {
    JointPitch,
    JointYaw,
    GimbalRoll,
    GimbalPitch,
    Rotor,
}

impl Role {
    fn describe(self) -> &'static str {
        match self {
            Role::JointPitch => "joint pitch axis",
            Role::JointYaw => "joint yaw axis",
            Role::GimbalRoll => "gimbal roll joint",
            Role::GimbalPitch => "gimbal pitch joint",
            Role::Rotor => "rotor joint (thrust frame)",
        }
    }
}

/// The chain joints of link i: gimbal roll, gimbal pitch, rotor and (but for the last link)
/// the joint pitch and yaw axes to the next link.
pub(super) struct LinkJoints<'a> {
    pub(super) roll: &'a Joint,
    pub(super) pitch: &'a Joint,
    pub(super) rotor: &'a Joint,
    pub(super) joint: Option<(&'a Joint, &'a Joint)>,
}

/// The chain found in the tree.
pub(super) struct Chain<'a> {
    /// Number of links N.
    pub(super) n: usize,
    /// The chain joints of each link, root first.
    pub(super) links: Vec<LinkJoints<'a>>,
    /// Role and link number (1-based) of each chain joint, by name.
    pub(super) role_of: HashMap<&'a str, (Role, usize)>,
    /// Chain bodies (cluster representatives): `[link, inter, roll, pitch]` per link.
    pub(super) bodies: Vec<[String; 4]>,
    /// Each chain body's name with its place `"{body}:{link}"`.
    pub(super) reps: HashMap<String, String>,
}

impl<'a> Chain<'a> {
    /// Finds the chain of `robot` named by `names`; errors name the missing or wrong element.
    pub(super) fn find(
        robot: &'a Robot,
        tree: &Tree<'a>,
        names: &NameMap,
    ) -> Result<Self, UrdfError> {
        // Links of the chain by name.
        let mut n = 0;
        while n < 9 && tree.links.contains_key(fill(&names.link, n + 1).as_str()) {
            n += 1;
        }
        if n < 2 {
            return Err(UrdfError::MissingChainLink {
                link: fill(&names.link, n + 1),
                index: n + 1,
            });
        }
        if n > aerolink_core::multilink::params::MAX_LINKS {
            return Err(UrdfError::LinkCount {
                count: n,
                template: names.link.clone(),
            });
        }

        // Chain joints by name, with their roles.
        let mut role_of: HashMap<&'a str, (Role, usize)> = HashMap::new();
        let mut find = |template: &str, role: Role, i: usize| -> Result<&'a Joint, UrdfError> {
            let name = fill(template, i);
            let j = tree
                .joints
                .get(name.as_str())
                .copied()
                .ok_or(UrdfError::MissingJoint {
                    joint: name,
                    role: role.describe(),
                    index: i,
                })?;
            let ok = match role {
                Role::Rotor => matches!(j.joint_type, JointType::Continuous | JointType::Revolute),
                _ => j.joint_type == JointType::Revolute,
            };
            if !ok {
                return Err(UrdfError::WrongJointType {
                    joint: j.name.clone(),
                    found: type_name(&j.joint_type),
                    expected: if role == Role::Rotor {
                        "continuous or revolute"
                    } else {
                        "revolute"
                    },
                });
            }
            role_of.insert(j.name.as_str(), (role, i));
            Ok(j)
        };
        let mut chain = Vec::with_capacity(n);
        for i in 1..=n {
            let roll = find(&names.gimbal_roll, Role::GimbalRoll, i)?;
            let pitch = find(&names.gimbal_pitch, Role::GimbalPitch, i)?;
            let rotor = find(&names.rotor, Role::Rotor, i)?;
            let joint = if i < n {
                Some((
                    find(&names.joint_pitch, Role::JointPitch, i)?,
                    find(&names.joint_yaw, Role::JointYaw, i)?,
                ))
            } else {
                None
            };
            chain.push(LinkJoints {
                roll,
                pitch,
                rotor,
                joint,
            });
        }

        // Every other moving joint is an error: two children on a chain body, or unexpected.
        for j in &robot.joints {
            if j.joint_type == JointType::Fixed || role_of.contains_key(j.name.as_str()) {
                continue;
            }
            let sibling = tree.children.get(j.parent.link.as_str()).and_then(|c| {
                c.iter().find(|s| {
                    role_of
                        .get(s.name.as_str())
                        .is_some_and(|(r, _)| *r != Role::Rotor)
                })
            });
            return Err(match sibling {
                Some(s) => UrdfError::TwoChildren {
                    link: j.parent.link.clone(),
                    first: s.name.clone(),
                    second: j.name.clone(),
                },
                None => UrdfError::UnexpectedJoint {
                    joint: j.name.clone(),
                    parent: j.parent.link.clone(),
                },
            });
        }

        // Chain bodies (cluster representatives): [link, inter, roll, pitch] per link.
        let mut bodies: Vec<[String; 4]> = Vec::with_capacity(n);
        for (k, lj) in chain.iter().enumerate() {
            let inter = lj
                .joint
                .map(|(p, _)| p.child.link.clone())
                .unwrap_or_default();
            bodies.push([
                fill(&names.link, k + 1),
                inter,
                lj.roll.child.link.clone(),
                lj.pitch.child.link.clone(),
            ]);
        }
        let mut reps: HashMap<String, String> = HashMap::new();
        let role_joint = |k: usize, b: usize| -> &'a Joint {
            let lj = &chain[k];
            match b {
                1 => lj.joint.map(|(p, _)| p).unwrap_or(lj.roll),
                2 => lj.roll,
                3 => lj.pitch,
                _ => lj.roll,
            }
        };
        for (k, names4) in bodies.iter().enumerate() {
            for (b, name) in names4.iter().enumerate() {
                if name.is_empty() {
                    continue;
                }
                if reps.insert(name.clone(), format!("{b}:{k}")).is_some() {
                    return Err(UrdfError::WrongConnection {
                        joint: role_joint(k, b).name.clone(),
                        field: "child",
                        found: name.clone(),
                        expected: "a body of its own (it is already another chain body)".into(),
                    });
                }
            }
        }
        Ok(Self {
            n,
            links: chain,
            role_of,
            bodies,
            reps,
        })
    }
}
