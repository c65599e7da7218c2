//! URDF → [`RobotParams`]: the tree is checked, the chain is found by the naming convention,
//! every link joined by a fixed joint (or hanging under a rotor joint, the thrust frame) is
//! lumped exactly into its chain body, and the URDF frames are re-expressed in the core's
//! frames (a joint origin's `rpy` is carried into the child's data, so the core's link frames
//! are the URDF's up to that carried rotation).

use std::collections::{HashMap, HashSet, VecDeque};

use aerolink_core::multilink::quad::{JOINT_LIMIT_MARGIN, ROLL_INERTIA_FIX};
use aerolink_core::multilink::{GimbalParams, JointParams, LinkParams, RobotModel, RobotParams};
use nalgebra::{Matrix3, SymmetricEigen, Vector3};
use urdf_rs::{Joint, JointType, Robot};

use super::error::{UrdfError, UrdfWarning};
use super::lump::{MassProperties, Pose};
use super::naming::{fill, ImportOptions};
use crate::model_file::AnyRobot;

/// Tolerance of the geometric checks (axes, offsets).
const GEOMETRY_TOL: f64 = 1e-9;
/// A joint limit within this of ±π/2 is "the normal form's limit" (dragon_quad.json caveat).
const NORMAL_FORM_LIMIT_TOL: f64 = 1e-3;
/// Built-in quad's rotor mass [kg] (DRAGON (15); INFERRED in dragon_quad.json).
const DEFAULT_ROTOR_MASS: f64 = 0.193;
/// Built-in quad's rotor arm [m] (DRAGON (15)).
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

/// Parses URDF text with `urdf-rs` and imports it (see [`import_urdf`]).
pub fn parse_urdf(text: &str, options: &ImportOptions) -> Result<ImportedRobot, UrdfError> {
    let robot = urdf_rs::read_from_string(text).map_err(|e| {
        // urdf-rs does not say which joint has a type it does not know: find it (xml-rs
        // events, no parsing of our own) so that the error names the element.
        match unknown_joint_type(text) {
            Some((joint, found)) => UrdfError::UnsupportedJointType { joint, found },
            None => UrdfError::Parse {
                reason: e.to_string(),
            },
        }
    })?;
    import_urdf(&robot, options)
}

/// The first `<joint name=… type=…>` whose type URDF does not define.
fn unknown_joint_type(text: &str) -> Option<(String, String)> {
    const KNOWN: [&str; 7] = [
        "revolute",
        "continuous",
        "prismatic",
        "fixed",
        "floating",
        "planar",
        "spherical",
    ];
    for event in xml::reader::EventReader::from_str(text) {
        let Ok(xml::reader::XmlEvent::StartElement {
            name, attributes, ..
        }) = event
        else {
            continue;
        };
        if name.local_name != "joint" {
            continue;
        }
        let attr = |key: &str| {
            attributes
                .iter()
                .find(|a| a.name.local_name == key)
                .map(|a| a.value.clone())
        };
        if let (Some(joint), Some(kind)) = (attr("name"), attr("type")) {
            if !KNOWN.contains(&kind.as_str()) {
                return Some((joint, kind));
            }
        }
    }
    None
}

fn type_name(t: &JointType) -> String {
    format!("{t:?}").to_lowercase()
}

fn check_finite(element: &str, field: &'static str, v: &[f64]) -> Result<(), UrdfError> {
    match v.iter().find(|x| !x.is_finite()) {
        Some(&value) => Err(UrdfError::NonFinite {
            element: element.to_string(),
            field,
            value,
        }),
        None => Ok(()),
    }
}

fn check_numbers(robot: &Robot) -> Result<(), UrdfError> {
    for l in &robot.links {
        let e = format!("link {}", l.name);
        let i = &l.inertial;
        check_finite(&e, "inertial mass", &[i.mass.value])?;
        check_finite(&e, "inertial origin xyz", &i.origin.xyz[..])?;
        check_finite(&e, "inertial origin rpy", &i.origin.rpy[..])?;
        let t = &i.inertia;
        for (field, v) in [
            ("inertia ixx", t.ixx),
            ("inertia ixy", t.ixy),
            ("inertia ixz", t.ixz),
            ("inertia iyy", t.iyy),
            ("inertia iyz", t.iyz),
            ("inertia izz", t.izz),
        ] {
            check_finite(&e, field, &[v])?;
        }
        if i.mass.value < 0.0 {
            return Err(UrdfError::NegativeMass {
                link: l.name.clone(),
                mass: i.mass.value,
            });
        }
        let m = MassProperties::from_urdf(i);
        let massless = i.mass.value == 0.0 && m.inertia.iter().all(|v| *v == 0.0);
        if !massless {
            let min = SymmetricEigen::new(m.inertia).eigenvalues.min();
            if min.is_nan() || min <= 0.0 {
                return Err(UrdfError::NotPositiveDefinite {
                    link: l.name.clone(),
                    min_eigenvalue: min,
                });
            }
        }
    }
    for j in &robot.joints {
        let e = format!("joint {}", j.name);
        check_finite(&e, "origin xyz", &j.origin.xyz[..])?;
        check_finite(&e, "origin rpy", &j.origin.rpy[..])?;
        check_finite(&e, "axis xyz", &j.axis.xyz[..])?;
    }
    Ok(())
}

/// The tree of the URDF: links by name, each link's parent joint and child joints.
struct Tree<'a> {
    links: HashMap<&'a str, &'a urdf_rs::Link>,
    joints: HashMap<&'a str, &'a Joint>,
    parent: HashMap<&'a str, &'a Joint>,
    children: HashMap<&'a str, Vec<&'a Joint>>,
}

impl<'a> Tree<'a> {
    fn new(robot: &'a Robot) -> Result<Self, UrdfError> {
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

/// The role of a chain joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Role {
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

/// A chain body: its URDF link (the cluster's frame) and the members lumped into it.
struct Cluster {
    rep: String,
    members: Vec<(String, Pose)>,
}

fn unit_axis(j: &Joint) -> Result<Vector3<f64>, UrdfError> {
    let a = Vector3::new(j.axis.xyz[0], j.axis.xyz[1], j.axis.xyz[2]);
    let n = a.norm();
    if n == 0.0 {
        return Err(UrdfError::ZeroAxis {
            joint: j.name.clone(),
        });
    }
    Ok(a / n)
}

fn limits(j: &Joint) -> Result<[f64; 2], UrdfError> {
    let e = format!("joint {}", j.name);
    check_finite(&e, "limit lower", &[j.limit.lower])?;
    check_finite(&e, "limit upper", &[j.limit.upper])?;
    if j.limit.lower > j.limit.upper {
        return Err(UrdfError::BadLimits {
            joint: j.name.clone(),
            lower: j.limit.lower,
            upper: j.limit.upper,
            hint: "",
        });
    }
    Ok([j.limit.lower, j.limit.upper])
}

fn positive_limit(j: &Joint, field: &'static str, value: f64) -> Result<f64, UrdfError> {
    check_finite(&format!("joint {}", j.name), field, &[value])?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(UrdfError::NonPositiveLimit {
            joint: j.name.clone(),
            field,
            value,
        })
    }
}

fn v3(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

fn expect_axis(
    j: &Joint,
    got: &Vector3<f64>,
    want: Vector3<f64>,
    what: &str,
) -> Result<(), UrdfError> {
    if (got - want).norm() > GEOMETRY_TOL {
        return Err(UrdfError::UnsupportedGeometry {
            joint: j.name.clone(),
            what: format!(
                "axis is [{:.6}, {:.6}, {:.6}] in the model frame; the DRAGON model needs {what}",
                got.x, got.y, got.z
            ),
        });
    }
    Ok(())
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
    let mut role_of: HashMap<&str, (Role, usize)> = HashMap::new();
    let mut find = |template: &str, role: Role, i: usize| -> Result<&Joint, UrdfError> {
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
    struct LinkJoints<'a> {
        roll: &'a Joint,
        pitch: &'a Joint,
        rotor: &'a Joint,
        joint: Option<(&'a Joint, &'a Joint)>,
    }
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
    let role_joint = |k: usize, b: usize| -> &Joint {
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

    // Clusters: each chain body with what is rigidly attached (fixed joints, thrust frames).
    let rigid = |j: &Joint| {
        j.joint_type == JointType::Fixed
            || role_of
                .get(j.name.as_str())
                .is_some_and(|(r, _)| *r == Role::Rotor)
    };
    let mut cluster_of: HashMap<String, (String, Pose)> = HashMap::new();
    let mut clusters: HashMap<String, Cluster> = HashMap::new();
    for rep in reps.keys() {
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
                if reps.contains_key(&link) {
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

    // Lumping (file order of the members for a reproducible sum).
    let order: HashMap<&str, usize> = robot
        .links
        .iter()
        .enumerate()
        .map(|(k, l)| (l.name.as_str(), k))
        .collect();
    let mut warnings = Vec::new();
    let mut lumped = Vec::new();
    let mut lump = |rep: &str| -> MassProperties {
        let Some(c) = clusters.get(rep) else {
            return MassProperties::zero();
        };
        let mut members: Vec<&(String, Pose)> = c.members.iter().collect();
        members.sort_by_key(|(m, _)| order.get(m.as_str()).copied().unwrap_or(usize::MAX));
        let mut parts = Vec::new();
        for (m, pose) in members {
            let Some(link) = tree.links.get(m.as_str()) else {
                continue;
            };
            let mp = MassProperties::from_urdf(&link.inertial);
            if *m != c.rep {
                if let Some(t) = options.leave_out_below {
                    if mp.mass < t {
                        warnings.push(UrdfWarning::LeftOut {
                            link: m.clone(),
                            mass: mp.mass,
                            threshold: t,
                        });
                        continue;
                    }
                }
                lumped.push((m.clone(), c.rep.clone()));
            }
            parts.push(mp.transformed(pose));
        }
        MassProperties::combine(&parts)
    };

    // The origin of a chain joint in its parent chain body's frame.
    let origin_in = |j: &Joint, expected_rep: &str| -> Result<Pose, UrdfError> {
        match cluster_of.get(j.parent.link.as_str()) {
            Some((rep, pose)) if rep == expected_rep => Ok(pose.then(&Pose::from_urdf(&j.origin))),
            _ => Err(UrdfError::WrongConnection {
                joint: j.name.clone(),
                field: "parent",
                found: j.parent.link.clone(),
                expected: format!("{expected_rep} (or a link fixed to it)"),
            }),
        }
    };

    let rotor_mass = options.rotor_mass.unwrap_or(DEFAULT_ROTOR_MASS);
    let rotor_arm = options.rotor_arm.unwrap_or(DEFAULT_ROTOR_ARM);

    // Carried rotation: URDF frame of a chain body = core frame · carry.
    let mut carry = Matrix3::identity();
    let mut links = Vec::with_capacity(n);
    for (k, lj) in chain.iter().enumerate() {
        let [link_name, inter_name, roll_name, pitch_name] = &bodies[k];
        let body = lump(link_name).transformed(&Pose {
            r: carry,
            p: Vector3::zeros(),
        });
        // Gimbal roll.
        let o = origin_in(lj.roll, link_name)?;
        let roll_axis = carry * o.r * unit_axis(lj.roll)?;
        expect_axis(lj.roll, &roll_axis, Vector3::x(), "the link's +x axis")?;
        let roll_origin = carry * o.p;
        let roll_carry = carry * o.r;
        let roll_module = lump(roll_name).transformed(&Pose {
            r: roll_carry,
            p: Vector3::zeros(),
        });
        // Gimbal pitch.
        let o = origin_in(lj.pitch, roll_name)?;
        let pitch_axis = roll_carry * o.r * unit_axis(lj.pitch)?;
        expect_axis(
            lj.pitch,
            &pitch_axis,
            Vector3::y(),
            "the roll frame's +y axis",
        )?;
        let offset = roll_carry * o.p;
        if offset.x.abs() > GEOMETRY_TOL || offset.y.abs() > GEOMETRY_TOL {
            return Err(UrdfError::UnsupportedGeometry {
                joint: lj.pitch.name.clone(),
                what: format!(
                    "origin [{:.6}, {:.6}, {:.6}] in the roll frame; the DRAGON model needs an offset along z only",
                    offset.x, offset.y, offset.z
                ),
            });
        }
        let f_carry = roll_carry * o.r;
        let pitch_module = lump(pitch_name).transformed(&Pose {
            r: f_carry,
            p: Vector3::zeros(),
        });
        // Rotor: the thrust frame must be {F_i}, the thrust along its z.
        let o = origin_in(lj.rotor, pitch_name)?;
        let thrust_axis = f_carry * o.r * unit_axis(lj.rotor)?;
        expect_axis(
            lj.rotor,
            &thrust_axis,
            Vector3::z(),
            "the gimbal pitch frame's +z axis",
        )?;
        if (f_carry * o.p).norm() > GEOMETRY_TOL {
            return Err(UrdfError::UnsupportedGeometry {
                joint: lj.rotor.name.clone(),
                what: "origin is off the gimbal pitch axis; the thrust must act at {F_i}".into(),
            });
        }
        let thrust = limits(lj.rotor)?;
        if !(thrust[0] >= 0.0 && thrust[1] > thrust[0]) {
            return Err(UrdfError::BadLimits {
                joint: lj.rotor.name.clone(),
                lower: thrust[0],
                upper: thrust[1],
                hint: " (thrust limits [N] need 0 <= lower < upper)",
            });
        }
        let gimbal = GimbalParams {
            roll_origin: v3(&roll_origin),
            pitch_offset: offset.z,
            roll_module: roll_module.to_params(),
            pitch_module: pitch_module.to_params(),
            thrust_min: thrust[0],
            thrust_max: thrust[1],
            roll_limits: limits(lj.roll)?,
            pitch_limits: limits(lj.pitch)?,
            rotor_mass,
            rotor_arm,
        };
        let joint =
            match lj.joint {
                Some((jp, jy)) => {
                    let o = origin_in(jp, link_name)?;
                    let pitch_axis = carry * o.r * unit_axis(jp)?;
                    let pitch_origin = carry * o.p;
                    let inter_carry = carry * o.r;
                    let inter = lump(inter_name).transformed(&Pose {
                        r: inter_carry,
                        p: Vector3::zeros(),
                    });
                    let o = origin_in(jy, inter_name)?;
                    let next = fill(&names.link, k + 2);
                    if jy.child.link != next {
                        return Err(UrdfError::WrongConnection {
                            joint: jy.name.clone(),
                            field: "child",
                            found: jy.child.link.clone(),
                            expected: next,
                        });
                    }
                    let yaw_axis = inter_carry * o.r * unit_axis(jy)?;
                    let yaw_origin = inter_carry * o.p;
                    carry = inter_carry * o.r;
                    let effort = positive_limit(jp, "effort", jp.limit.effort)?
                        .min(positive_limit(jy, "effort", jy.limit.effort)?);
                    let speed = positive_limit(jp, "velocity", jp.limit.velocity)?
                        .min(positive_limit(jy, "velocity", jy.limit.velocity)?);
                    JointParams {
                        pitch_origin: v3(&pitch_origin),
                        pitch_axis: v3(&pitch_axis),
                        yaw_origin: v3(&yaw_origin),
                        yaw_axis: v3(&yaw_axis),
                        inter_joint: inter.to_params(),
                        pitch_limits: limits(jp)?,
                        yaw_limits: limits(jy)?,
                        max_torque: effort,
                        max_speed: speed,
                    }
                }
                // The last link has no joint after it: the core ignores this value.
                None => aerolink_core::multilink::quad::JOINT,
            };
        links.push(LinkParams {
            body: body.to_params(),
            gimbal,
            joint,
        });
    }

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

/// `[joint_pitch, joint_yaw]` names of each joint.
fn chain_names(names: &super::naming::NameMap, n: usize) -> Vec<[String; 2]> {
    (1..n)
        .map(|i| [fill(&names.joint_pitch, i), fill(&names.joint_yaw, i)])
        .collect()
}

/// The built-in model's fixes (crate `aerolink_core::multilink::quad` docs), each warned.
fn apply_fixes(
    links: &mut [LinkParams],
    bodies: &[[String; 4]],
    joints: &[[String; 2]],
    warnings: &mut Vec<UrdfWarning>,
) {
    let n = links.len();
    for (k, link) in links.iter_mut().enumerate() {
        let roll = link.gimbal.roll_module;
        if roll.validate("roll", k).is_err() {
            let mut fixed = roll;
            fixed.inertia[1][1] += ROLL_INERTIA_FIX;
            fixed.inertia[2][2] += ROLL_INERTIA_FIX;
            if fixed.validate("roll", k).is_ok() {
                link.gimbal.roll_module = fixed;
                link.body.inertia[1][1] -= ROLL_INERTIA_FIX;
                link.body.inertia[2][2] -= ROLL_INERTIA_FIX;
                warnings.push(UrdfWarning::RollInertiaFixed {
                    module: bodies[k][2].clone(),
                    link: bodies[k][0].clone(),
                    added: ROLL_INERTIA_FIX,
                });
            }
        }
        if k + 1 < n {
            let j = &mut link.joint;
            for (limits, name) in [
                (&mut j.pitch_limits, &joints[k][0]),
                (&mut j.yaw_limits, &joints[k][1]),
            ] {
                let read = *limits;
                let mut widened = false;
                for (side, sign) in [(0, -1.0), (1, 1.0)] {
                    let l: f64 = limits[side];
                    if (l * sign - core::f64::consts::FRAC_PI_2).abs() < NORMAL_FORM_LIMIT_TOL {
                        limits[side] = l + sign * JOINT_LIMIT_MARGIN;
                        widened = true;
                    }
                }
                if widened {
                    warnings.push(UrdfWarning::JointLimitWidened {
                        joint: name.clone(),
                        limits: read,
                        margin: JOINT_LIMIT_MARGIN,
                    });
                }
            }
        }
    }
}
