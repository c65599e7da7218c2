//! The nodes of the segmented bar (module positions) and how close modules merge into one
//! (`MERGE_TOLERANCE` of `beam::modes`).

use nalgebra::{Matrix2, Vector2};

use crate::beam::params::RvmModule;

/// A node of the segmented bar: a module position with the (summed) mass and inertia there.
/// Modules merged into the node sit at offsets e_k from `x` (small: within the merge
/// tolerance); each moves as a rigid offset, w(x) + e_k w'(x), so the node's mass matrix in
/// (w, w') is `[[mass, moment], [moment, inertia]]` with `moment` = Σ m_k e_k and `inertia` =
/// Σ (𝓘_k + m_k e_k²): exact to first order in e_k for the translation and the rotation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Node {
    pub(super) x: f64,
    pub(super) mass: f64,
    /// First mass moment Σ m_k e_k about `x` \[kg m\] (0 at a centre of mass).
    pub(super) moment: f64,
    pub(super) inertia: f64,
}

impl Node {
    pub(super) const EMPTY: Node = Node {
        x: 0.0,
        mass: 0.0,
        moment: 0.0,
        inertia: 0.0,
    };

    /// The node's mass matrix in (w, w'): `[[mass, moment], [moment, inertia]]`.
    pub(super) fn mass_matrix(&self) -> Matrix2<f64> {
        Matrix2::new(self.mass, self.moment, self.moment, self.inertia)
    }

    /// The node's part of the modal mass (eq. 5) and of the modal load for the nodal
    /// displacement `v` = (w, w'): (vᵀ M v, mass w + moment w').
    pub(super) fn modal_terms(&self, v: &Vector2<f64>) -> (f64, f64) {
        (
            self.mass * v.x * v.x + 2.0 * self.moment * v.x * v.y + self.inertia * v.y * v.y,
            self.mass * v.x + self.moment * v.y,
        )
    }

    /// A node of one module, at its position.
    pub(super) fn of(module: &RvmModule) -> Node {
        Node {
            x: module.position,
            mass: module.mass,
            moment: 0.0,
            inertia: module.inertia,
        }
    }
}

/// Merges `module` into `node`: the node moves to the centre of mass of both (unless `pinned`:
/// the free end stays at l_f; or both are massless), and its first moment and inertia are
/// taken about the new position (see [`Node`]).
pub(super) fn merge_into(node: &mut Node, module: &RvmModule, pinned: bool) {
    let mass = node.mass + module.mass;
    let x = if pinned || mass <= 0.0 {
        node.x
    } else {
        (node.mass * node.x + node.moment + module.mass * module.position) / mass
    };
    // The node's masses sit at offsets e_k about node.x: about x they are e_k + shift.
    let shift = node.x - x;
    let offset = module.position - x;
    node.inertia += 2.0 * node.moment * shift
        + node.mass * shift * shift
        + module.inertia
        + module.mass * offset * offset;
    node.moment += node.mass * shift + module.mass * offset;
    node.mass = mass;
    node.x = x;
}
