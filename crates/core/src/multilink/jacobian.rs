//! Joint axes of the chain and point Jacobians ∂p/∂q at a pose: the J_ri, J_ci of the grasp
//! statics (DRAGON (90), (98)–(99)) and the end-effector Jacobian of the whole-body planner
//! (DRAGON (173)–(176)). Fixed sizes; the root link is held fixed.

use nalgebra::{SMatrix, Vector3};

use super::kinematics::Kinematics;
use super::params::RobotParams;
use crate::math::axis_rotation;

/// One joint axis of the chain at a pose, in CoG axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointAxis {
    /// A point on the axis (CoG frame \[m\]).
    pub origin: Vector3<f64>,
    /// Unit axis (CoG axes).
    pub axis: Vector3<f64>,
    /// Index of the link the axis belongs to (joint between link `link` and `link + 1`).
    pub link: usize,
}

impl Default for JointAxis {
    fn default() -> Self {
        Self {
            origin: Vector3::zeros(),
            axis: Vector3::z(),
            link: 0,
        }
    }
}

impl JointAxis {
    /// Velocity of `point` (CoG frame \[m\]) per unit rate of this joint: `a × (p − o)` \[m/rad\].
    pub fn point_velocity(&self, point: &Vector3<f64>) -> Vector3<f64> {
        self.axis.cross(&(point - self.origin))
    }
}

/// The 2(N − 1) joint axes at a pose, `[pitch_k, yaw_k]` for joint k (the entry of index N − 1
/// is unused).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointAxes<const N: usize> {
    pairs: [[JointAxis; 2]; N],
}

impl<const N: usize> JointAxes<N> {
    /// The axes at the pose of `kin`, in the paper's order `[pitch_1, yaw_1, …]`.
    pub fn new(params: &RobotParams<N>, kin: &Kinematics<N>) -> Self {
        let mut pairs = [[JointAxis::default(); 2]; N];
        for (k, pair) in pairs.iter_mut().enumerate().take(N.saturating_sub(1)) {
            let (Some(link), Some(r), Some(o), Some(&pitch)) = (
                params.links.get(k),
                kin.link_rotations.get(k),
                kin.link_origins.get(k),
                kin.q.pitch.get(k),
            ) else {
                continue;
            };
            let j = &link.joint;
            let pitch_axis = Vector3::from(j.pitch_axis);
            let pitch_origin = o + r * Vector3::from(j.pitch_origin);
            let inter = r * axis_rotation(&pitch_axis, pitch);
            pair[0] = JointAxis {
                origin: pitch_origin,
                axis: r * pitch_axis,
                link: k,
            };
            pair[1] = JointAxis {
                origin: pitch_origin + inter * Vector3::from(j.yaw_origin),
                axis: inter * Vector3::from(j.yaw_axis),
                link: k,
            };
        }
        Self { pairs }
    }

    /// The 2(N − 1) axes in order.
    pub fn iter(&self) -> impl Iterator<Item = &JointAxis> {
        self.pairs.iter().take(N.saturating_sub(1)).flatten()
    }

    /// Number of axes, 2(N − 1).
    pub fn len(&self) -> usize {
        2 * N.saturating_sub(1)
    }

    /// True for a single link (no joints).
    pub fn is_empty(&self) -> bool {
        N < 2
    }

    /// Jacobian ∂p/∂q (3 × J, J = 2(N − 1) \[m/rad\]) of a point `point` (CoG frame \[m\]) fixed
    /// to link `link` (0-based), in CoG axes: column j is `a_j × (p − o_j)` for the joints
    /// between the root and that link, zero for the others (J_ri, J_ci of DRAGON (90)).
    pub fn point_jacobian<const J: usize>(
        &self,
        link: usize,
        point: &Vector3<f64>,
    ) -> SMatrix<f64, 3, J> {
        const { assert!(J + 2 == 2 * N || (N == 0 && J == 0)) };
        let mut jac = SMatrix::<f64, 3, J>::zeros();
        for (mut column, ax) in jac.column_iter_mut().zip(self.iter()) {
            if ax.link < link {
                column.copy_from(&ax.point_velocity(point));
            }
        }
        jac
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]
mod tests {
    //! The point Jacobian against central finite differences of the forward kinematics.
    use super::*;
    use crate::multilink::{JointAngles, RobotModel, DRAGON_QUAD};

    #[test]
    fn point_jacobian_matches_finite_differences_of_a_rotor_position() {
        let model = RobotModel::new(DRAGON_QUAD).unwrap();
        let q = JointAngles::<4>::from_slice(&[0.1, 1.2, -0.2, 1.0, 0.15, 1.3]).unwrap();
        let phi = [0.05, -0.1, 0.0, 0.1];
        let theta = [0.0, 0.1, -0.05, 0.0];
        let kin = model.kinematics(&q, &phi, &theta).unwrap();
        let axes = JointAxes::new(model.params(), &kin);
        // The rotor of the last link, expressed in the root link's frame for the differences
        // (the Jacobian holds the root fixed; the CoG frame moves with q).
        let jac: SMatrix<f64, 3, 6> = axes.point_jacobian(3, &kin.rotor_positions[3]);
        let to_root =
            |k: &Kinematics<4>, p: &Vector3<f64>| k.cog_rotation_in_root * p + k.cog_in_root;
        let mut flat = [0.0; 6];
        q.write_slice(&mut flat);
        let h = 1e-6;
        for col in 0..6 {
            let mut plus = flat;
            let mut minus = flat;
            plus[col] += h;
            minus[col] -= h;
            let kp = model
                .kinematics(&JointAngles::from_slice(&plus).unwrap(), &phi, &theta)
                .unwrap();
            let km = model
                .kinematics(&JointAngles::from_slice(&minus).unwrap(), &phi, &theta)
                .unwrap();
            let fd = (to_root(&kp, &kp.rotor_positions[3]) - to_root(&km, &km.rotor_positions[3]))
                / (2.0 * h);
            let analytic = kin.cog_rotation_in_root * jac.column(col);
            assert!(
                (fd - analytic).norm() < 1e-7,
                "column {col}: {fd} vs {analytic}"
            );
        }
    }
}
