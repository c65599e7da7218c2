//! The nodes of the segmented bar (module positions) and how close modules merge into one
//! (`MERGE_TOLERANCE` of `beam::modes`).

use crate::beam::params::RvmModule;

/// A node of the segmented bar: a module position with the (summed) mass and inertia there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Node {
    pub(super) x: f64,
    pub(super) mass: f64,
    pub(super) inertia: f64,
}

impl Node {
    pub(super) const EMPTY: Node = Node {
        x: 0.0,
        mass: 0.0,
        inertia: 0.0,
    };
}

/// Merges `module` into `node`: masses and inertias add, the node moves to their centre of mass
/// (unless `pinned`: the free end stays at l_f; or both are massless), and each mass adds
/// `m d²` about the new position to the rotary inertia.
pub(super) fn merge_into(node: &mut Node, module: &RvmModule, pinned: bool) {
    let mass = node.mass + module.mass;
    let x = if pinned || mass <= 0.0 {
        node.x
    } else {
        (node.mass * node.x + module.mass * module.position) / mass
    };
    let d_node = node.x - x;
    let d_module = module.position - x;
    node.inertia +=
        module.inertia + node.mass * d_node * d_node + module.mass * d_module * d_module;
    node.mass = mass;
    node.x = x;
}
