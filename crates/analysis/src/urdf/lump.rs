//! Rigid-body algebra of the importer: poses of URDF frames and the exact lumping of bodies
//! joined by fixed joints (mass, CoG and inertia combined by the parallel-axis theorem, each
//! child's frame rotation applied to its inertia tensor).

use aerolink_core::math::rpy_rotation;
use aerolink_core::multilink::RigidBodyParams;
use nalgebra::{Matrix3, Vector3};

/// A rigid transform `x ↦ R x + p` (a URDF `<origin>`: `R = Rz(y) Ry(p) Rx(r)`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Pose {
    /// Rotation.
    pub r: Matrix3<f64>,
    /// Translation \[m\].
    pub p: Vector3<f64>,
}

impl Pose {
    pub(crate) fn identity() -> Self {
        Self {
            r: Matrix3::identity(),
            p: Vector3::zeros(),
        }
    }

    pub(crate) fn from_urdf(o: &urdf_rs::Pose) -> Self {
        Self {
            r: rpy_rotation(o.rpy[0], o.rpy[1], o.rpy[2]),
            p: Vector3::new(o.xyz[0], o.xyz[1], o.xyz[2]),
        }
    }

    /// `self ∘ other`: the frame `other` given in `self`'s frame, expressed in `self`'s parent.
    pub(crate) fn then(&self, other: &Pose) -> Pose {
        Pose {
            r: self.r * other.r,
            p: self.p + self.r * other.p,
        }
    }

    pub(crate) fn inverse(&self) -> Pose {
        let rt = self.r.transpose();
        Pose {
            r: rt,
            p: -(rt * self.p),
        }
    }
}

/// Mass properties of a body: mass \[kg\], CoG \[m\] and the inertia tensor about the CoG
/// [kg m²], both in one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassProperties {
    /// Mass \[kg\].
    pub mass: f64,
    /// Centre of gravity \[m\].
    pub cog: Vector3<f64>,
    /// Inertia about the CoG, in the frame's axes [kg m²].
    pub inertia: Matrix3<f64>,
}

impl MassProperties {
    /// No mass.
    pub fn zero() -> Self {
        Self {
            mass: 0.0,
            cog: Vector3::zeros(),
            inertia: Matrix3::zeros(),
        }
    }

    /// A URDF `<inertial>` in its link's frame (its `<origin>` rotation applied to the tensor).
    pub fn from_urdf(i: &urdf_rs::Inertial) -> Self {
        let o = Pose::from_urdf(&i.origin);
        let t = &i.inertia;
        let local = Matrix3::new(
            t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
        );
        Self {
            mass: i.mass.value,
            cog: o.p,
            inertia: o.r * local * o.r.transpose(),
        }
    }

    /// The same body seen from a frame in which this body's frame sits at `pose`:
    /// `c' = R c + p`, `I' = R I Rᵀ`.
    pub(crate) fn transformed(&self, pose: &Pose) -> Self {
        Self {
            mass: self.mass,
            cog: pose.r * self.cog + pose.p,
            inertia: pose.r * self.inertia * pose.r.transpose(),
        }
    }

    /// The rigid union of bodies given in one frame: `m = Σ m_k`, `c = Σ m_k c_k / m`,
    /// `I = Σ [I_k + m_k (|d_k|² 1 − d_k d_kᵀ)]` with `d_k = c_k − c` (the parallel-axis
    /// theorem, as in DRAGON (127)).
    pub fn combine(parts: &[MassProperties]) -> Self {
        let mass: f64 = parts.iter().map(|b| b.mass).sum();
        if mass <= 0.0 {
            return Self::zero();
        }
        let cog = parts
            .iter()
            .fold(Vector3::zeros(), |acc, b| acc + b.cog * b.mass)
            / mass;
        let inertia = parts.iter().fold(Matrix3::zeros(), |acc, b| {
            let d = b.cog - cog;
            acc + b.inertia + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * b.mass
        });
        Self { mass, cog, inertia }
    }

    /// As the core's parameter struct.
    pub fn to_params(&self) -> RigidBodyParams {
        let i = &self.inertia;
        // Symmetrise: the sums above are symmetric up to rounding.
        let s = |a: usize, b: usize| 0.5 * (i[(a, b)] + i[(b, a)]);
        RigidBodyParams {
            mass: self.mass,
            cog: [self.cog.x, self.cog.y, self.cog.z],
            inertia: [
                [s(0, 0), s(0, 1), s(0, 2)],
                [s(1, 0), s(1, 1), s(1, 2)],
                [s(2, 0), s(2, 1), s(2, 2)],
            ],
        }
    }

    /// From the core's parameter struct.
    pub fn from_params(b: &RigidBodyParams) -> Self {
        Self {
            mass: b.mass,
            cog: b.cog_vector(),
            inertia: b.inertia_matrix(),
        }
    }
}
