//! Conversions between the model's f64 nalgebra frames and rapier's f32 glam types, and the model frames of every body at a pose.

use super::*;

/// `f64` nalgebra vector → rapier (`f32` glam) vector.
pub fn to_rapier_vector(v: &Vector3<f64>) -> RVec {
    RVec::new(v.x as f32, v.y as f32, v.z as f32)
}

/// rapier vector → `f64` nalgebra vector.
pub fn from_rapier_vector(v: RVec) -> Vector3<f64> {
    Vector3::new(v.x as f64, v.y as f64, v.z as f64)
}

/// `f64` nalgebra rotation → rapier rotation.
pub fn to_rapier_rotation(q: &UnitQuaternion<f64>) -> RRot {
    RRot::from_xyzw(q.i as f32, q.j as f32, q.k as f32, q.w as f32).normalize()
}

/// rapier rotation → `f64` nalgebra rotation.
pub fn from_rapier_rotation(q: RRot) -> UnitQuaternion<f64> {
    UnitQuaternion::new_normalize(nalgebra::Quaternion::new(
        q.w as f64, q.x as f64, q.y as f64, q.z as f64,
    ))
}

pub(super) fn to_rapier_pose(p: &Isometry3<f64>) -> RPose {
    RPose::from_parts(
        to_rapier_vector(&p.translation.vector),
        to_rapier_rotation(&p.rotation),
    )
}

pub(super) fn from_rapier_pose(p: &RPose) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(from_rapier_vector(p.translation)),
        from_rapier_rotation(p.rotation),
    )
}

pub(super) fn v3(a: &[f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

pub(super) fn axis_rotation(axis: &[f64; 3], angle: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Unit::new_normalize(v3(axis)), angle)
}

pub(super) fn offset(t: Vector3<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::from(t), UnitQuaternion::identity())
}

pub(super) fn rotation(q: UnitQuaternion<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::identity(), q)
}

/// World poses of every frame of the robot for given root pose, q, φ, θ (forward kinematics in
/// `f64`, used to place the bodies; independent of the core's `Kinematics`).
#[derive(Debug, Clone, PartialEq)]
pub struct FramePoses {
    /// `{W}T_{L_i}`.
    pub links: Vec<Isometry3<f64>>,
    /// `{W}T` of the inter-joint frames (N − 1 of them).
    pub inter_joints: Vec<Isometry3<f64>>,
    /// `{W}T_{G_i}` (gimbal roll frames).
    pub rolls: Vec<Isometry3<f64>>,
    /// `{W}T_{F_i}` (thrust frames).
    pub rotors: Vec<Isometry3<f64>>,
}

/// Forward kinematics of the frames (see [`FramePoses`]).
pub fn frame_poses<const N: usize>(
    params: &RobotParams<N>,
    root: &Isometry3<f64>,
    q: &JointAngles<N>,
    phi: &[f64; N],
    theta: &[f64; N],
) -> FramePoses {
    let mut out = FramePoses {
        links: Vec::with_capacity(N),
        inter_joints: Vec::with_capacity(N.saturating_sub(1)),
        rolls: Vec::with_capacity(N),
        rotors: Vec::with_capacity(N),
    };
    let mut link = *root;
    for (i, lp) in params.links.iter().enumerate() {
        let g = &lp.gimbal;
        let roll =
            link * offset(v3(&g.roll_origin)) * rotation(axis_rotation(&[1.0, 0.0, 0.0], phi[i]));
        let rotor = roll
            * offset(Vector3::new(0.0, 0.0, g.pitch_offset))
            * rotation(axis_rotation(&[0.0, 1.0, 0.0], theta[i]));
        out.links.push(link);
        out.rolls.push(roll);
        out.rotors.push(rotor);
        if i + 1 < N {
            let j = &lp.joint;
            let inter = link
                * offset(v3(&j.pitch_origin))
                * rotation(axis_rotation(&j.pitch_axis, q.pitch[i]));
            link =
                inter * offset(v3(&j.yaw_origin)) * rotation(axis_rotation(&j.yaw_axis, q.yaw[i]));
            out.inter_joints.push(inter);
        }
    }
    out
}
