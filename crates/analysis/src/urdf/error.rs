//! Typed errors and warnings of the URDF importer; each names the URDF element (link or joint)
//! and, where it helps, the field. Names read from the file are shown cut to 100 characters
//! ([`clip`]): a message must not echo a huge input.

use std::borrow::Cow;

/// A URDF that cannot be read into a DRAGON-type robot model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum UrdfError {
    /// `urdf-rs` could not read the URDF although the text check before it passed (its
    /// message, long words cut; syntax, numbers, missing elements and joint types are reported
    /// by [`UrdfError::Xml`], [`UrdfError::BadNumber`], [`UrdfError::Structure`] and
    /// [`UrdfError::UnsupportedJointType`] with the element).
    #[error("not a readable URDF: {reason}")]
    Parse {
        /// The parser's message.
        reason: String,
    },
    /// The text is not well-formed XML.
    #[error("line {line}, column {column}: malformed XML: {reason}")]
    Xml {
        /// 1-based line.
        line: u64,
        /// 1-based column.
        column: u64,
        /// The XML parser's message (long words cut).
        reason: String,
    },
    /// An attribute that must hold numbers does not hold the right count of finite numbers.
    #[error("{element}: {field} must be {expected}, got \"{found}\" (line {line})", found = clip(found), expected = clip(expected), element = clip(element))]
    BadNumber {
        /// `link NAME`, `joint NAME` or `material NAME`.
        element: String,
        /// The elements below it and the attribute, e.g. `inertial origin xyz`.
        field: String,
        /// `a finite number`, `3 finite numbers`, …
        expected: &'static str,
        /// The value read (long words cut).
        found: String,
        /// 1-based line of the element.
        line: u64,
    },
    /// A required element or attribute is missing, a single one is given twice, a
    /// `<geometry>` does not hold one shape, or the root is not `<robot>`.
    #[error("{element}: {what} (line {line})", element = clip(element))]
    Structure {
        /// `link NAME`, `joint NAME`, `material NAME` or `robot`.
        element: String,
        /// What is wrong, naming the element or attribute.
        what: String,
        /// 1-based line of the element.
        line: u64,
    },
    /// The URDF writer (`urdf-rs`) failed on an exported model.
    #[error("URDF writer: {reason}")]
    Write {
        /// The writer's message.
        reason: String,
    },
    /// The mapping file beside the URDF is malformed.
    #[error("mapping file {path}: {reason}")]
    Mapping {
        /// The mapping file.
        path: String,
        /// What is wrong.
        reason: String,
    },
    /// Two `<link>`s share a name.
    #[error("link {link}: defined twice", link = clip(link))]
    DuplicateLink {
        /// The link's name.
        link: String,
    },
    /// Two `<joint>`s share a name.
    #[error("joint {joint}: defined twice", joint = clip(joint))]
    DuplicateJoint {
        /// The joint's name.
        joint: String,
    },
    /// A joint names a link that does not exist.
    #[error("joint {joint}: its {role} link {link} does not exist", link = clip(link), joint = clip(joint))]
    MissingLink {
        /// The joint.
        joint: String,
        /// `"parent"` or `"child"`.
        role: &'static str,
        /// The missing link's name.
        link: String,
    },
    /// A link of the chain (by the naming convention) is missing.
    #[error("link {link}: missing (expected link {index} of the chain; at least 2 links needed)", link = clip(link))]
    MissingChainLink {
        /// The expected name.
        link: String,
        /// 1-based index in the chain.
        index: usize,
    },
    /// A joint of the chain (by the naming convention) is missing.
    #[error("joint {joint}: missing (expected the {role} of link {index})", joint = clip(joint))]
    MissingJoint {
        /// The expected name.
        joint: String,
        /// Its role (`"gimbal roll joint"`, …).
        role: &'static str,
        /// 1-based link index.
        index: usize,
    },
    /// A link is the child of two joints.
    #[error("link {link}: child of two joints ({first}, {second})", link = clip(link), first = clip(first), second = clip(second))]
    TwoParents {
        /// The link.
        link: String,
        /// First joint naming it as child.
        first: String,
        /// Second joint naming it as child.
        second: String,
    },
    /// The joints form a cycle.
    #[error("link {link}: its joints form a cycle", link = clip(link))]
    Cycle {
        /// A link on the cycle.
        link: String,
    },
    /// The URDF is not one tree (two links without a parent joint).
    #[error("links {first} and {second}: both have no parent joint; the URDF is not one tree", first = clip(first), second = clip(second))]
    TwoRoots {
        /// First root.
        first: String,
        /// Second root.
        second: String,
    },
    /// A chain body has two moving child joints where the chain allows one.
    #[error("link {link}: two moving children ({first}, {second}) where a chain is expected", link = clip(link), first = clip(first), second = clip(second))]
    TwoChildren {
        /// The body.
        link: String,
        /// The joint of the naming convention.
        first: String,
        /// The extra moving joint.
        second: String,
    },
    /// A moving joint outside the naming convention (a module must be bolted on with a fixed
    /// joint to be lumped).
    #[error("joint {joint}: a moving joint outside the naming convention (parent {parent}); make it fixed to lump its child, or map its name", joint = clip(joint), parent = clip(parent))]
    UnexpectedJoint {
        /// The joint.
        joint: String,
        /// Its parent link.
        parent: String,
    },
    /// A chain joint connects the wrong links.
    #[error("joint {joint}: {field} is {found}, expected {expected}", joint = clip(joint), found = clip(found), expected = clip(expected))]
    WrongConnection {
        /// The joint.
        joint: String,
        /// `"parent"` or `"child"`.
        field: &'static str,
        /// The link it names.
        found: String,
        /// What the chain needs there.
        expected: String,
    },
    /// A joint of the wrong type for its role.
    #[error("joint {joint}: type {found} where {expected} is expected", joint = clip(joint), found = clip(found), expected = clip(expected))]
    WrongJointType {
        /// The joint.
        joint: String,
        /// Its type.
        found: String,
        /// The type(s) its role needs.
        expected: &'static str,
    },
    /// A joint type the model cannot represent (prismatic, floating, planar, spherical).
    #[error("joint {joint}: type {found} is not supported", joint = clip(joint), found = clip(found))]
    UnsupportedJointType {
        /// The joint.
        joint: String,
        /// Its type.
        found: String,
    },
    /// A number is NaN or infinite.
    #[error("{element}: {field} is not finite ({value})", element = clip(element))]
    NonFinite {
        /// `link NAME` or `joint NAME`.
        element: String,
        /// The field (`inertia ixx`, `origin xyz`, `limit lower`, …).
        field: &'static str,
        /// The value read.
        value: f64,
    },
    /// A negative mass.
    #[error("link {link}: mass {mass} is negative", link = clip(link))]
    NegativeMass {
        /// The link.
        link: String,
        /// Its mass \[kg\].
        mass: f64,
    },
    /// A moment of inertia (`ixx`, `iyy`, `izz`) that is not > 0 in a link with mass or inertia.
    #[error("link {link}: inertia {field} must be > 0, got {value}", link = clip(link))]
    NonPositiveInertia {
        /// The link.
        link: String,
        /// `ixx`, `iyy` or `izz`.
        field: &'static str,
        /// The value.
        value: f64,
    },
    /// An inertia tensor that is not symmetric positive definite.
    #[error("link {link}: inertia is not positive definite (smallest eigenvalue {min_eigenvalue:e} kg m²)", link = clip(link))]
    NotPositiveDefinite {
        /// The link.
        link: String,
        /// Smallest eigenvalue [kg m²].
        min_eigenvalue: f64,
    },
    /// A chain body that is invalid after lumping (zero mass, principal moments that violate the
    /// triangle inequality, …), as the core's validation says.
    #[error("link {link}: {source}", link = clip(link))]
    InvalidBody {
        /// The chain body (URDF link name).
        link: String,
        /// The core's verdict.
        source: aerolink_core::Error,
    },
    /// A joint axis of zero length.
    #[error("joint {joint}: axis is the zero vector", joint = clip(joint))]
    ZeroAxis {
        /// The joint.
        joint: String,
    },
    /// Limits with lower > upper, or thrust limits that are not 0 ≤ lower < upper.
    #[error("joint {joint}: limit lower {lower} and upper {upper} are not an interval{hint}", joint = clip(joint))]
    BadLimits {
        /// The joint.
        joint: String,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
        /// Extra explanation (for thrust limits).
        hint: &'static str,
    },
    /// A joint effort or velocity limit that is not > 0.
    #[error("joint {joint}: limit {field} must be > 0, got {value}", joint = clip(joint))]
    NonPositiveLimit {
        /// The joint.
        joint: String,
        /// `effort` or `velocity`.
        field: &'static str,
        /// The value.
        value: f64,
    },
    /// A geometry the DRAGON model cannot represent (a gimbal roll axis that is not the link's
    /// x axis, a thrust frame off the gimbal pitch frame, …).
    #[error("joint {joint}: {what}", joint = clip(joint))]
    UnsupportedGeometry {
        /// The joint.
        joint: String,
        /// What is not representable.
        what: String,
    },
    /// Fewer than 2 or more than 8 links.
    #[error("{count} links named like {template}: aerolink supports 2 to 8", template = clip(template))]
    LinkCount {
        /// Links found.
        count: usize,
        /// The link name template.
        template: String,
    },
    /// An import option out of range.
    #[error("import option {option}: {reason}")]
    BadOption {
        /// The option.
        option: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// The assembled model was refused by the core (joint axes, limits, base link).
    #[error("{element}: {source}", element = clip(element))]
    Invalid {
        /// The element, e.g. `joint joint2_pitch` or `robot`.
        element: String,
        /// The core's verdict.
        source: aerolink_core::Error,
    },
}

/// Something the importer changed or assumed, naming the element; never silent.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum UrdfWarning {
    /// The roll-module inertia violated the triangle inequality (dragon_quad.json caveat);
    /// `diag(0, d, d)` (roll axes) was moved from the link to the module: the pair's kinetic
    /// energy and I_Σ are unchanged.
    #[error("link {module}: inertia violates the triangle inequality; moved diag(0, {added:e}, {added:e}) kg m² from link {link} (dynamics unchanged)", link = clip(link), module = clip(module))]
    RollInertiaFixed {
        /// The roll module.
        module: String,
        /// Its link.
        link: String,
        /// d [kg m²].
        added: f64,
    },
    /// A joint limit at ±π/2 puts the normal form on the limit; widened by the margin.
    #[error("joint {joint}: limits {limits:?} put the normal form on a limit; widened by {margin} rad (dragon_quad.json caveat)", joint = clip(joint))]
    JointLimitWidened {
        /// The joint.
        joint: String,
        /// The limits read `[lower, upper]` \[rad\].
        limits: [f64; 2],
        /// The margin added \[rad\].
        margin: f64,
    },
    /// A URDF carries no rotor mass/arm for I_φ (DRAGON (15)); the built-in quad's were used.
    #[error("rotors: the URDF has no rotor mass/arm for I_phi (DRAGON (15)); using {rotor_mass} kg, {rotor_arm} m (set rotor_mass, rotor_arm in the mapping file)")]
    RotorDefaults {
        /// m_rotor used \[kg\].
        rotor_mass: f64,
        /// l used \[m\].
        rotor_arm: f64,
    },
    /// A light lumped link was left out (import option `leave_out_below`).
    #[error("link {link}: left out ({mass} kg, below {threshold} kg)", link = clip(link))]
    LeftOut {
        /// The link.
        link: String,
        /// Its mass \[kg\].
        mass: f64,
        /// The threshold \[kg\].
        threshold: f64,
    },
}

/// Longest name shown whole in a message, in characters.
const MAX_NAME: usize = 100;

/// `name` as shown in a message: cut to [`MAX_NAME`] characters and `…`.
fn clip(name: &str) -> Cow<'_, str> {
    match name.char_indices().nth(MAX_NAME) {
        Some((at, _)) => Cow::Owned(format!("{}…", &name[..at])),
        None => Cow::Borrowed(name),
    }
}
