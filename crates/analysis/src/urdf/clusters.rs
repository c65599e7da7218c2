//! The clusters of the chain bodies (each with the links rigidly attached to it by fixed
//! joints or as thrust frames) and their exact lumping into one body each.

use std::collections::{HashMap, HashSet, VecDeque};

use urdf_rs::{Joint, JointType, Robot};

use super::chain::{Chain, Role};
use super::error::{UrdfError, UrdfWarning};
use super::lump::{MassProperties, Pose};
use super::tree::Tree;

/// A chain body: its URDF link (the cluster's frame) and the members lumped into it.
pub(super) struct Cluster {
    rep: String,
    members: Vec<(String, Pose)>,
}

/// The clusters of all chain bodies.
pub(super) struct Clusters {
    /// Each link's chain body and its pose in that body's frame.
    pub(super) cluster_of: HashMap<String, (String, Pose)>,
    /// The cluster of each chain body, by the body's name.
    pub(super) clusters: HashMap<String, Cluster>,
}

impl Clusters {
    /// Clusters: each chain body with what is rigidly attached (fixed joints, thrust frames);
    /// every link must belong to one.
    pub(super) fn build(
        robot: &Robot,
        tree: &Tree<'_>,
        chain: &Chain<'_>,
    ) -> Result<Self, UrdfError> {
        let rigid = |j: &Joint| {
            j.joint_type == JointType::Fixed
                || chain
                    .role_of
                    .get(j.name.as_str())
                    .is_some_and(|(r, _)| *r == Role::Rotor)
        };
        let mut cluster_of: HashMap<String, (String, Pose)> = HashMap::new();
        let mut clusters: HashMap<String, Cluster> = HashMap::new();
        for rep in chain.reps.keys() {
            let mut members = vec![(rep.clone(), Pose::identity())];
            let mut seen: HashSet<String> = HashSet::from([rep.clone()]);
            let mut queue = VecDeque::from([(rep.clone(), Pose::identity())]);
            while let Some((at, pose)) = queue.pop_front() {
                let mut next: Vec<(&Joint, String, Pose)> = Vec::new();
                for j in tree.children.get(at.as_str()).into_iter().flatten() {
                    if rigid(j) {
                        next.push((
                            j,
                            j.child.link.clone(),
                            pose.then(&Pose::from_urdf(&j.origin)),
                        ));
                    }
                }
                if let Some(j) = tree.parent.get(at.as_str()) {
                    if rigid(j) {
                        let up = pose.then(&Pose::from_urdf(&j.origin).inverse());
                        next.push((j, j.parent.link.clone(), up));
                    }
                }
                for (j, link, p) in next {
                    if seen.contains(&link) {
                        continue;
                    }
                    if chain.reps.contains_key(&link) {
                        return Err(UrdfError::WrongConnection {
                            joint: j.name.clone(),
                            field: "child",
                            found: link,
                            expected: format!("a module lumped into {rep}, not another chain body"),
                        });
                    }
                    seen.insert(link.clone());
                    members.push((link.clone(), p));
                    queue.push_back((link, p));
                }
            }
            for (m, p) in &members {
                cluster_of.insert(m.clone(), (rep.clone(), *p));
            }
            clusters.insert(
                rep.clone(),
                Cluster {
                    rep: rep.clone(),
                    members,
                },
            );
        }
        if let Some(l) = robot
            .links
            .iter()
            .find(|l| !cluster_of.contains_key(l.name.as_str()))
        {
            let via = tree
                .parent
                .get(l.name.as_str())
                .map(|j| j.name.clone())
                .unwrap_or_default();
            return Err(UrdfError::UnexpectedJoint {
                joint: via,
                parent: l.name.clone(),
            });
        }
        Ok(Self {
            cluster_of,
            clusters,
        })
    }

    /// The origin of a chain joint in its parent chain body's frame.
    pub(super) fn origin_in(&self, j: &Joint, expected_rep: &str) -> Result<Pose, UrdfError> {
        match self.cluster_of.get(j.parent.link.as_str()) {
            Some((rep, pose)) if rep == expected_rep => Ok(pose.then(&Pose::from_urdf(&j.origin))),
            _ => Err(UrdfError::WrongConnection {
                joint: j.name.clone(),
                field: "parent",
                found: j.parent.link.clone(),
                expected: format!("{expected_rep} (or a link fixed to it)"),
            }),
        }
    }
}

/// Lumps clusters into bodies, recording what was lumped or left out.
pub(super) struct Lumper<'a> {
    tree: &'a Tree<'a>,
    clusters: &'a Clusters,
    order: HashMap<&'a str, usize>,
    leave_out_below: Option<f64>,
    /// Links left out (below `leave_out_below`).
    pub(super) warnings: Vec<UrdfWarning>,
    /// `(lumped link, chain body it was lumped into)`.
    pub(super) lumped: Vec<(String, String)>,
}

impl<'a> Lumper<'a> {
    /// A lumper of `clusters` (file order of the members for a reproducible sum).
    pub(super) fn new(
        robot: &'a Robot,
        tree: &'a Tree<'a>,
        clusters: &'a Clusters,
        leave_out_below: Option<f64>,
    ) -> Self {
        let order: HashMap<&str, usize> = robot
            .links
            .iter()
            .enumerate()
            .map(|(k, l)| (l.name.as_str(), k))
            .collect();
        Self {
            tree,
            clusters,
            order,
            leave_out_below,
            warnings: Vec::new(),
            lumped: Vec::new(),
        }
    }

    /// The mass properties of the cluster of chain body `rep`, in its frame (zero when there
    /// is no such body).
    pub(super) fn lump(&mut self, rep: &str) -> MassProperties {
        let Some(c) = self.clusters.clusters.get(rep) else {
            return MassProperties::zero();
        };
        let mut members: Vec<&(String, Pose)> = c.members.iter().collect();
        members.sort_by_key(|(m, _)| self.order.get(m.as_str()).copied().unwrap_or(usize::MAX));
        let mut parts = Vec::new();
        for (m, pose) in members {
            let Some(link) = self.tree.links.get(m.as_str()) else {
                continue;
            };
            let mp = MassProperties::from_urdf(&link.inertial);
            if *m != c.rep {
                if let Some(t) = self.leave_out_below {
                    if mp.mass < t {
                        self.warnings.push(UrdfWarning::LeftOut {
                            link: m.clone(),
                            mass: mp.mass,
                            threshold: t,
                        });
                        continue;
                    }
                }
                self.lumped.push((m.clone(), c.rep.clone()));
            }
            parts.push(mp.transformed(pose));
        }
        MassProperties::combine(&parts)
    }
}
