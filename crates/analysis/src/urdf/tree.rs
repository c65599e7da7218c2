//! The URDF's kinematic tree: links and joints by name, each link's parent and child joints,
//! checked for duplicates, dangling names, two parents, cycles, two roots and joint types.

use std::collections::HashMap;

use urdf_rs::{Joint, JointType, Robot};

use super::checks::type_name;
use super::error::UrdfError;

/// The tree of the URDF: links by name, each link's parent joint and child joints.
pub(super) struct Tree<'a> {
    pub(super) links: HashMap<&'a str, &'a urdf_rs::Link>,
    pub(super) joints: HashMap<&'a str, &'a Joint>,
    pub(super) parent: HashMap<&'a str, &'a Joint>,
    pub(super) children: HashMap<&'a str, Vec<&'a Joint>>,
}

impl<'a> Tree<'a> {
    pub(super) fn new(robot: &'a Robot) -> Result<Self, UrdfError> {
        let mut links = HashMap::new();
        for l in &robot.links {
            if links.insert(l.name.as_str(), l).is_some() {
                return Err(UrdfError::DuplicateLink {
                    link: l.name.clone(),
                });
            }
        }
        let mut joints = HashMap::new();
        let mut parent: HashMap<&str, &Joint> = HashMap::new();
        let mut children: HashMap<&str, Vec<&Joint>> = HashMap::new();
        for j in &robot.joints {
            if joints.insert(j.name.as_str(), j).is_some() {
                return Err(UrdfError::DuplicateJoint {
                    joint: j.name.clone(),
                });
            }
            for (role, link) in [("parent", &j.parent.link), ("child", &j.child.link)] {
                if !links.contains_key(link.as_str()) {
                    return Err(UrdfError::MissingLink {
                        joint: j.name.clone(),
                        role,
                        link: link.clone(),
                    });
                }
            }
            if let Some(first) = parent.insert(j.child.link.as_str(), j) {
                return Err(UrdfError::TwoParents {
                    link: j.child.link.clone(),
                    first: first.name.clone(),
                    second: j.name.clone(),
                });
            }
            children.entry(j.parent.link.as_str()).or_default().push(j);
            match j.joint_type {
                JointType::Fixed | JointType::Revolute | JointType::Continuous => {}
                ref t => {
                    return Err(UrdfError::UnsupportedJointType {
                        joint: j.name.clone(),
                        found: type_name(t),
                    })
                }
            }
        }
        // Cycles: walking up from any link must end at a root within |links| steps.
        for l in &robot.links {
            let mut at = l.name.as_str();
            let mut steps = 0;
            while let Some(j) = parent.get(at) {
                at = j.parent.link.as_str();
                steps += 1;
                if steps > robot.links.len() {
                    return Err(UrdfError::Cycle {
                        link: l.name.clone(),
                    });
                }
            }
        }
        let mut roots = robot
            .links
            .iter()
            .filter(|l| !parent.contains_key(l.name.as_str()));
        if let (Some(a), Some(b)) = (roots.next(), roots.next()) {
            return Err(UrdfError::TwoRoots {
                first: a.name.clone(),
                second: b.name.clone(),
            });
        }
        Ok(Self {
            links,
            joints,
            parent,
            children,
        })
    }
}
