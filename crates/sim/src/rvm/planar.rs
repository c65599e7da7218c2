//! Planar geometry of the bar's x–z plane: poses, the 2D cross product, and the maps between
//! planar poses and rapier's 3D isometries (rotation about −y).

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector2, Vector3};

/// Planar pose of a body: position (x, z) \[m\] and angle ψ of its x axis above world x \[rad\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarPose {
    /// Position in the x–z plane \[m\].
    pub position: Vector2<f64>,
    /// Angle of the body x axis, counter-clockwise from world x towards world z \[rad\].
    pub angle: f64,
}

impl PlanarPose {
    /// Expresses a world point in this frame (x along the body, z normal to it).
    pub fn to_local(&self, point: &Vector2<f64>) -> Vector2<f64> {
        let d = point - self.position;
        let (s, c) = self.angle.sin_cos();
        Vector2::new(c * d.x + s * d.y, -s * d.x + c * d.y)
    }

    /// Maps a local point of this frame to the world.
    pub fn to_world(&self, local: &Vector2<f64>) -> Vector2<f64> {
        let (s, c) = self.angle.sin_cos();
        self.position + Vector2::new(c * local.x - s * local.y, s * local.x + c * local.y)
    }
}

/// Planar angle → 3D rotation about −y.
pub fn planar_rotation(angle: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&-Vector3::y_axis(), angle)
}

pub(crate) fn planar_isometry(p: &PlanarPose) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(p.position.x, 0.0, p.position.y),
        planar_rotation(p.angle),
    )
}

pub(crate) fn planar_of(iso: &Isometry3<f64>) -> PlanarPose {
    let x_axis = iso.rotation * Vector3::x();
    PlanarPose {
        position: Vector2::new(iso.translation.vector.x, iso.translation.vector.z),
        angle: x_axis.z.atan2(x_axis.x),
    }
}

/// 2D cross product r × f (positive counter-clockwise, x towards z).
pub fn cross2(r: &Vector2<f64>, f: &Vector2<f64>) -> f64 {
    r.x * f.y - r.y * f.x
}
