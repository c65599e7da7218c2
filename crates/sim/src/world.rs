//! The rapier3d world of an N-link DRAGON-type robot (DRAGON paper, Sec. 2.1, Fig. 3).
//!
//! One reduced-coordinates multibody (rapier multibody joints): the root link on a free joint;
//! for each 2-DoF joint an inter-joint body on a revolute pitch joint and the next link on a
//! revolute yaw joint; for each gimbal a roll body (the roll module, `{G_i}`) on a revolute joint
//! about the link's x axis and a pitch body (the pitch module with both rotors, `{F_i}`) on a
//! revolute joint about the roll frame's y axis. Every body carries the real mass, CoG and
//! inertia of the model; the robot's bodies have no colliders, except the sponge-ball
//! end-effectors [`RobotWorld::attach_end_effectors`] adds, which touch only free objects
//! ([`RobotWorld::add_object`]). Gravity acts along world −z.
//!
//! Body frames coincide with the frames of the model: a body's pose *is* `{L_i}`, the
//! inter-joint frame, `{G_i}` or `{F_i}`. rapier works in `f32` (the workspace uses the
//! `rapier3d` crate); this module converts at its boundary and offers `f64` nalgebra values.

use aerolink_core::multilink::{JointAngles, RigidBodyParams, RobotModel, RobotParams};
use nalgebra::{Isometry3, Matrix3, Translation3, Unit, UnitQuaternion, Vector3};
use rapier3d::dynamics::{
    IntegrationParameters, JointAxis, MassProperties, MotorModel, Multibody, MultibodyJointHandle,
    MultibodyJointSet, RevoluteJointBuilder, RigidBodyBuilder, RigidBodyHandle, RigidBodySet,
    RigidBodyType,
};
use rapier3d::math::{Matrix as RMat, Pose as RPose, Rotation as RRot, Vector as RVec};
use rapier3d::pipeline::PhysicsWorld;

use crate::SimError;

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

fn to_rapier_pose(p: &Isometry3<f64>) -> RPose {
    RPose::from_parts(
        to_rapier_vector(&p.translation.vector),
        to_rapier_rotation(&p.rotation),
    )
}

fn from_rapier_pose(p: &RPose) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(from_rapier_vector(p.translation)),
        from_rapier_rotation(p.rotation),
    )
}

fn v3(a: &[f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

fn axis_rotation(axis: &[f64; 3], angle: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Unit::new_normalize(v3(axis)), angle)
}

fn offset(t: Vector3<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::from(t), UnitQuaternion::identity())
}

fn rotation(q: UnitQuaternion<f64>) -> Isometry3<f64> {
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

/// Inertias of gimbal `i`'s moving parts about its own axes at pitch angle `theta` [kg m²]:
/// `(about the roll axis: roll + pitch modules, about the pitch axis: pitch module)`.
/// This is the I_φ that actually acts on the body (eq. 13, 15, 22); eq. 15's `2 m l²` only
/// approximates it.
pub fn gimbal_axis_inertias<const N: usize>(
    params: &RobotParams<N>,
    i: usize,
    theta: f64,
) -> (f64, f64) {
    let Some(link) = params.links.get(i) else {
        return (0.0, 0.0);
    };
    let g = &link.gimbal;
    let x = Vector3::x();
    let about_axis =
        |b: &RigidBodyParams, r: &Matrix3<f64>, c: &Vector3<f64>, axis: &Vector3<f64>| {
            let i_rot = r * b.inertia_matrix() * r.transpose();
            let perp = c - axis * axis.dot(c);
            axis.dot(&(i_rot * axis)) + b.mass * perp.norm_squared()
        };
    let roll_part = about_axis(
        &g.roll_module,
        &Matrix3::identity(),
        &g.roll_module.cog_vector(),
        &x,
    );
    let ry = *axis_rotation(&[0.0, 1.0, 0.0], theta)
        .to_rotation_matrix()
        .matrix();
    let pitch_cog_in_roll =
        Vector3::new(0.0, 0.0, g.pitch_offset) + ry * g.pitch_module.cog_vector();
    let pitch_about_roll = about_axis(&g.pitch_module, &ry, &pitch_cog_in_roll, &x);
    let y = Vector3::y();
    let pitch_about_pitch = about_axis(
        &g.pitch_module,
        &Matrix3::identity(),
        &g.pitch_module.cog_vector(),
        &y,
    );
    (roll_part + pitch_about_roll, pitch_about_pitch)
}

/// Total linear momentum P [kg m/s] and angular momentum L about the system CoG [kg m²/s], world
/// frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Momentum {
    /// P = Σ m_b v_b.
    pub linear: Vector3<f64>,
    /// L = Σ (I_b ω_b + m_b (c_b − c) × v_b).
    pub angular: Vector3<f64>,
}

/// Integration and environment settings of a [`RobotWorld`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorldSettings {
    /// Physics step \[s\], default 0.001.
    pub dt: f64,
    /// rapier solver substeps per step, default 1.
    pub substeps: usize,
    /// Gravity acceleration along world −z [m/s²], default 9.80665 (0 for none).
    pub gravity: f64,
    /// Hold the root link fixed in the world, default false.
    pub fixed_root: bool,
}

impl Default for WorldSettings {
    fn default() -> Self {
        Self {
            dt: 0.001,
            substeps: 1,
            gravity: aerolink_core::multilink::quad::STANDARD_GRAVITY,
            fixed_root: false,
        }
    }
}

/// A revolute joint of the world: handle, limits.
#[derive(Debug, Clone, Copy)]
struct Revolute {
    handle: MultibodyJointHandle,
}

/// The rapier world of one robot. See the module documentation.
pub struct RobotWorld<const N: usize> {
    physics: PhysicsWorld,
    params: RobotParams<N>,
    links: Vec<RigidBodyHandle>,
    inter_joints: Vec<RigidBodyHandle>,
    rolls: Vec<RigidBodyHandle>,
    rotors: Vec<RigidBodyHandle>,
    joint_pitch: Vec<Revolute>,
    joint_yaw: Vec<Revolute>,
    gimbal_roll: Vec<Revolute>,
    gimbal_pitch: Vec<Revolute>,
    /// Torque limit of each joint servo `[pitch, yaw]` [N m] (the model's τ_max unless changed).
    joint_torque_limits: Vec<[f64; 2]>,
    /// A hand holding an object (a spring to an anchor pose plus the object's weight).
    hand: Option<(RigidBodyHandle, Hand)>,
}

fn mass_properties(b: &RigidBodyParams) -> MassProperties {
    let i = &b.inertia;
    let col = |c: usize| RVec::new(i[0][c] as f32, i[1][c] as f32, i[2][c] as f32);
    MassProperties::with_inertia_matrix(
        to_rapier_vector(&b.cog_vector()),
        b.mass as f32,
        RMat::from_cols(col(0), col(1), col(2)),
    )
}

/// Turns the revolute joints of one multibody to the given angles \[rad\] (`targets`: joint
/// handle and angle; the first handle names the multibody) by applying the displacements from
/// their current coordinates. Returns the multibody so that the caller can set its velocities;
/// the caller then runs its forward kinematics and updates the rigid bodies.
pub(crate) fn displace_revolute_joints<'a>(
    joints: &'a mut MultibodyJointSet,
    bodies: &RigidBodySet,
    targets: &[(MultibodyJointHandle, f64)],
) -> Result<&'a mut Multibody, SimError> {
    let first = targets
        .first()
        .map(|t| t.0)
        .ok_or_else(|| SimError::World {
            what: "multibody without joints",
        })?;
    let (mb, _) = joints.get_mut(first).ok_or_else(|| SimError::World {
        what: "multibody missing",
    })?;
    mb.forward_kinematics(bodies, true);
    let mut disp = vec![0.0f32; mb.ndofs()];
    for (handle, angle) in targets {
        let (mb_j, link_id) = joints.get(*handle).ok_or_else(|| SimError::World {
            what: "multibody joint missing",
        })?;
        let link = mb_j.link(link_id).ok_or_else(|| SimError::World {
            what: "multibody link missing",
        })?;
        let current = link.joint.coords()[3] as f64;
        if let Some(slot) = disp.get_mut(link.assembly_id()) {
            *slot = (*angle - current) as f32;
        }
    }
    let (mb, _) = joints.get_mut(first).ok_or_else(|| SimError::World {
        what: "multibody missing",
    })?;
    mb.apply_displacements(&disp);
    Ok(mb)
}

impl<const N: usize> RobotWorld<N> {
    /// Builds the world with the root link `{L_1}` at `root` and the robot at (q, φ, θ), at rest.
    pub fn new(
        model: &RobotModel<N>,
        root: &Isometry3<f64>,
        q: &JointAngles<N>,
        phi: &[f64; N],
        theta: &[f64; N],
        settings: &WorldSettings,
    ) -> Result<Self, SimError> {
        let WorldSettings {
            dt,
            substeps,
            gravity,
            fixed_root,
        } = *settings;
        let params = *model.params();
        q.check_limits(&params)?;
        let poses = frame_poses(&params, root, q, phi, theta);
        let mut physics = PhysicsWorld::new();
        physics.gravity = RVec::new(0.0, 0.0, -(gravity as f32));
        physics.integration_parameters = IntegrationParameters {
            dt: dt as f32,
            num_solver_iterations: substeps.max(1),
            ..IntegrationParameters::default()
        };
        let body = |pose: &Isometry3<f64>, b: &RigidBodyParams, fixed: bool| {
            let builder = if fixed {
                RigidBodyBuilder::fixed()
            } else {
                RigidBodyBuilder::dynamic()
            };
            builder
                .pose(to_rapier_pose(pose))
                .additional_mass_properties(mass_properties(b))
                .linear_damping(0.0)
                .angular_damping(0.0)
                .can_sleep(false)
                .build()
        };
        let mut links = Vec::with_capacity(N);
        let mut inter_joints = Vec::new();
        let mut rolls = Vec::with_capacity(N);
        let mut rotors = Vec::with_capacity(N);
        for (i, lp) in params.links.iter().enumerate() {
            links.push(physics.bodies.insert(body(
                &poses.links[i],
                &lp.body,
                fixed_root && i == 0,
            )));
            rolls.push(
                physics
                    .bodies
                    .insert(body(&poses.rolls[i], &lp.gimbal.roll_module, false)),
            );
            rotors.push(physics.bodies.insert(body(
                &poses.rotors[i],
                &lp.gimbal.pitch_module,
                false,
            )));
            if i + 1 < N {
                inter_joints.push(physics.bodies.insert(body(
                    &poses.inter_joints[i],
                    &lp.joint.inter_joint,
                    false,
                )));
            }
        }
        let mut insert = |parent: RigidBodyHandle,
                          child: RigidBodyHandle,
                          axis: &[f64; 3],
                          anchor: Vector3<f64>,
                          limits: Option<[f64; 2]>,
                          max_torque: Option<f64>|
         -> Result<Revolute, SimError> {
            let mut builder = RevoluteJointBuilder::new(to_rapier_vector(&v3(axis)))
                .local_anchor1(to_rapier_vector(&anchor))
                .local_anchor2(RVec::ZERO)
                .contacts_enabled(false);
            if let Some(l) = limits {
                builder = builder.limits([l[0] as f32, l[1] as f32]);
            }
            if let Some(t) = max_torque {
                builder = builder
                    .motor_model(MotorModel::ForceBased)
                    .motor_max_force(t as f32);
            }
            let handle = physics
                .multibody_joints
                .insert(parent, child, builder, true)
                .ok_or_else(|| SimError::World {
                    what: "rapier refused a multibody joint",
                })?;
            Ok(Revolute { handle })
        };
        let mut joint_pitch = Vec::new();
        let mut joint_yaw = Vec::new();
        let mut gimbal_roll = Vec::with_capacity(N);
        let mut gimbal_pitch = Vec::with_capacity(N);
        for (i, lp) in params.links.iter().enumerate() {
            if i + 1 < N {
                let j = &lp.joint;
                joint_pitch.push(insert(
                    links[i],
                    inter_joints[i],
                    &j.pitch_axis,
                    v3(&j.pitch_origin),
                    Some(j.pitch_limits),
                    Some(j.max_torque),
                )?);
                joint_yaw.push(insert(
                    inter_joints[i],
                    links[i + 1],
                    &j.yaw_axis,
                    v3(&j.yaw_origin),
                    Some(j.yaw_limits),
                    Some(j.max_torque),
                )?);
            }
        }
        for (i, lp) in params.links.iter().enumerate() {
            let g = &lp.gimbal;
            gimbal_roll.push(insert(
                links[i],
                rolls[i],
                &[1.0, 0.0, 0.0],
                v3(&g.roll_origin),
                None,
                None,
            )?);
            gimbal_pitch.push(insert(
                rolls[i],
                rotors[i],
                &[0.0, 1.0, 0.0],
                Vector3::new(0.0, 0.0, g.pitch_offset),
                None,
                None,
            )?);
        }
        let colliders = rapier3d::geometry::ColliderSet::new();
        for (_, b) in physics.bodies.iter_mut() {
            b.recompute_mass_properties_from_colliders(&colliders);
        }
        let mut world = Self {
            physics,
            params,
            links,
            inter_joints,
            rolls,
            rotors,
            joint_pitch,
            joint_yaw,
            gimbal_roll,
            gimbal_pitch,
            joint_torque_limits: params
                .links
                .iter()
                .map(|l| [l.joint.max_torque; 2])
                .collect(),
            hand: None,
        };
        world.set_configuration(q, phi, theta)?;
        Ok(world)
    }

    fn all_revolutes(&self) -> impl Iterator<Item = &Revolute> {
        self.joint_pitch
            .iter()
            .chain(self.joint_yaw.iter())
            .chain(self.gimbal_roll.iter())
            .chain(self.gimbal_pitch.iter())
    }

    /// Puts the joints and gimbals at (q, φ, θ) with zero joint rates, keeping the root pose,
    /// and clears rapier's default joint damping (0.1 per angular DoF, which would also damp the
    /// free root's rotation and break momentum conservation).
    pub fn set_configuration(
        &mut self,
        q: &JointAngles<N>,
        phi: &[f64; N],
        theta: &[f64; N],
    ) -> Result<(), SimError> {
        let mut targets: Vec<(MultibodyJointHandle, f64)> = Vec::new();
        for i in 0..N.saturating_sub(1) {
            targets.push((self.joint_pitch[i].handle, q.pitch[i]));
            targets.push((self.joint_yaw[i].handle, q.yaw[i]));
        }
        for i in 0..N {
            targets.push((self.gimbal_roll[i].handle, phi[i]));
            targets.push((self.gimbal_pitch[i].handle, theta[i]));
        }
        let physics = &mut self.physics;
        let mb =
            displace_revolute_joints(&mut physics.multibody_joints, &physics.bodies, &targets)?;
        mb.damping_mut().fill(0.0);
        let root_dofs = mb.ndofs().saturating_sub(targets.len());
        let mut vel = mb.generalized_velocity_mut();
        for k in root_dofs..vel.len() {
            vel[k] = 0.0;
        }
        mb.forward_kinematics(&physics.bodies, false);
        mb.update_rigid_bodies(&mut physics.bodies, true);
        Ok(())
    }
}

/// Joint and gimbal angles and rates read from the multibody.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointState<const N: usize> {
    /// Joint angles q \[rad\].
    pub q: JointAngles<N>,
    /// Joint rates q̇ [rad/s] (same layout as `q`).
    pub q_rate: JointAngles<N>,
    /// Gimbal roll angles φ \[rad\].
    pub phi: [f64; N],
    /// Gimbal roll rates φ̇ [rad/s].
    pub phi_rate: [f64; N],
    /// Gimbal pitch angles θ \[rad\].
    pub theta: [f64; N],
    /// Gimbal pitch rates θ̇ [rad/s].
    pub theta_rate: [f64; N],
}

/// Forces and torques to apply during the next physics step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Actuation<const N: usize> {
    /// Thrust λ_i at `{F_i}` along its z axis \[N\].
    pub thrust: [f64; N],
    /// Servo torque about each gimbal roll axis, on the roll body (reaction on the link) [N m].
    pub roll_torque: [f64; N],
    /// Servo torque about each gimbal pitch axis, on the pitch body (reaction on the roll body)
    /// [N m].
    pub pitch_torque: [f64; N],
    /// Joint servo references (position \[rad\], rate [rad/s]) for `[pitch_i]`, `[yaw_i]`.
    pub joint_reference: [[crate::actuators::JointReference; 2]; N],
    /// External force on the end of each link (world frame) \[N\], applied at the link's
    /// `joint.pitch_origin` (one link length along its x axis).
    pub external_force: [Vector3<f64>; N],
}

impl<const N: usize> Default for Actuation<N> {
    fn default() -> Self {
        Self {
            thrust: [0.0; N],
            roll_torque: [0.0; N],
            pitch_torque: [0.0; N],
            joint_reference: [[crate::actuators::JointReference::default(); 2]; N],
            external_force: [Vector3::zeros(); N],
        }
    }
}

impl<const N: usize> RobotWorld<N> {
    /// The robot parameters the world was built from.
    pub fn params(&self) -> &RobotParams<N> {
        &self.params
    }

    /// Physics step \[s\].
    pub fn dt(&self) -> f64 {
        self.physics.integration_parameters.dt as f64
    }

    fn revolute(&self, r: &Revolute) -> (f64, f64) {
        self.physics
            .multibody_joints
            .get(r.handle)
            .and_then(|(mb, id)| {
                let link = mb.link(id)?;
                let rate = mb.joint_velocity(link).get(0).copied().unwrap_or(0.0);
                Some((link.joint.coords()[3] as f64, rate as f64))
            })
            .unwrap_or((0.0, 0.0))
    }

    /// Joint and gimbal angles and rates.
    pub fn joint_state(&self) -> JointState<N> {
        let mut s = JointState {
            q: JointAngles::default(),
            q_rate: JointAngles::default(),
            phi: [0.0; N],
            phi_rate: [0.0; N],
            theta: [0.0; N],
            theta_rate: [0.0; N],
        };
        for i in 0..N.saturating_sub(1) {
            (s.q.pitch[i], s.q_rate.pitch[i]) = self.revolute(&self.joint_pitch[i]);
            (s.q.yaw[i], s.q_rate.yaw[i]) = self.revolute(&self.joint_yaw[i]);
        }
        for i in 0..N {
            (s.phi[i], s.phi_rate[i]) = self.revolute(&self.gimbal_roll[i]);
            (s.theta[i], s.theta_rate[i]) = self.revolute(&self.gimbal_pitch[i]);
        }
        s
    }

    fn pose_of(&self, h: RigidBodyHandle) -> Isometry3<f64> {
        self.physics
            .bodies
            .get(h)
            .map(|b| from_rapier_pose(b.position()))
            .unwrap_or_else(Isometry3::identity)
    }

    /// `{W}T_{L_i}` of link i (0-based).
    pub fn link_pose(&self, i: usize) -> Isometry3<f64> {
        self.links
            .get(i)
            .map_or_else(Isometry3::identity, |h| self.pose_of(*h))
    }

    /// `{W}T_{G_i}` of gimbal i's roll frame.
    pub fn roll_pose(&self, i: usize) -> Isometry3<f64> {
        self.rolls
            .get(i)
            .map_or_else(Isometry3::identity, |h| self.pose_of(*h))
    }

    /// `{W}T_{F_i}` of rotor i's thrust frame.
    pub fn rotor_pose(&self, i: usize) -> Isometry3<f64> {
        self.rotors
            .get(i)
            .map_or_else(Isometry3::identity, |h| self.pose_of(*h))
    }

    /// `{W}T` of inter-joint body i (0-based, N − 1 of them).
    pub fn inter_joint_pose(&self, i: usize) -> Isometry3<f64> {
        self.inter_joints
            .get(i)
            .map_or_else(Isometry3::identity, |h| self.pose_of(*h))
    }

    /// Root link pose `{W}T_{L_1}`.
    pub fn root_pose(&self) -> Isometry3<f64> {
        self.link_pose(0)
    }

    /// Velocity of a body's CoG and its angular velocity (world), from the multibody's
    /// generalized velocities and body Jacobians at the current configuration. (rapier only
    /// refreshes the rigid bodies' own velocity fields at the start of the next step, so after a
    /// step they lag the poses by one step.)
    fn body_velocity(&self, h: RigidBodyHandle) -> (Vector3<f64>, Vector3<f64>) {
        let mbs = &self.physics.multibody_joints;
        let Some(link) = mbs.rigid_body_link(h) else {
            return (Vector3::zeros(), Vector3::zeros());
        };
        let Some(mb) = mbs.get_multibody(link.multibody) else {
            return (Vector3::zeros(), Vector3::zeros());
        };
        let j = mb.body_jacobian(link.id);
        let gv = mb.generalized_velocity();
        if j.ncols() != gv.len() || gv.is_empty() {
            return (Vector3::zeros(), Vector3::zeros());
        }
        let v = j * gv;
        (
            Vector3::new(v[0] as f64, v[1] as f64, v[2] as f64),
            Vector3::new(v[3] as f64, v[4] as f64, v[5] as f64),
        )
    }

    /// World CoG of a body from its pose and the model's mass properties.
    fn body_com(&self, h: RigidBodyHandle, p: &RigidBodyParams) -> Vector3<f64> {
        (self.pose_of(h) * nalgebra::Point3::from(p.cog_vector())).coords
    }

    /// Root link twist: velocity of the `{L_1}` origin [m/s] and angular velocity [rad/s], both
    /// in world axes.
    pub fn root_twist(&self) -> (Vector3<f64>, Vector3<f64>) {
        let Some(h) = self.links.first().copied() else {
            return (Vector3::zeros(), Vector3::zeros());
        };
        let (v, w) = self.body_velocity(h);
        let com = self.body_com(h, &self.params.links[0].body);
        let origin = self.pose_of(h).translation.vector;
        (v + w.cross(&(origin - com)), w)
    }

    /// Every body with its parameters (links, inter-joints, roll modules, pitch modules).
    fn bodies_with_params(&self) -> Vec<(RigidBodyHandle, RigidBodyParams)> {
        let mut out = Vec::with_capacity(4 * N);
        for (i, lp) in self.params.links.iter().enumerate() {
            out.push((self.links[i], lp.body));
            out.push((self.rolls[i], lp.gimbal.roll_module));
            out.push((self.rotors[i], lp.gimbal.pitch_module));
            if let Some(h) = self.inter_joints.get(i) {
                out.push((*h, lp.joint.inter_joint));
            }
        }
        out
    }

    /// Total mass of the rapier bodies \[kg\].
    pub fn total_mass(&self) -> f64 {
        self.bodies_with_params()
            .iter()
            .filter_map(|(h, _)| self.physics.bodies.get(*h))
            .map(|b| b.mass() as f64)
            .sum()
    }

    /// System CoG \[m\] and its velocity [m/s], world frame, from the bodies' poses and velocities
    /// and the model's mass properties.
    pub fn cog(&self) -> (Vector3<f64>, Vector3<f64>) {
        let mut m = 0.0;
        let mut c = Vector3::zeros();
        let mut v = Vector3::zeros();
        for (h, p) in self.bodies_with_params() {
            m += p.mass;
            c += self.body_com(h, &p) * p.mass;
            v += self.body_velocity(h).0 * p.mass;
        }
        if m > 0.0 {
            (c / m, v / m)
        } else {
            (c, v)
        }
    }

    /// Composite inertia about the system CoG in world axes [kg m²], from the bodies' poses and
    /// the model's mass properties.
    pub fn composite_inertia(&self) -> Matrix3<f64> {
        let (c, _) = self.cog();
        let mut out = Matrix3::zeros();
        for (h, p) in self.bodies_with_params() {
            if let Some(b) = self.physics.bodies.get(h) {
                let pose = from_rapier_pose(b.position());
                let r = *pose.rotation.to_rotation_matrix().matrix();
                let d = pose * nalgebra::Point3::from(p.cog_vector()) - nalgebra::Point3::from(c);
                out += r * p.inertia_matrix() * r.transpose()
                    + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * p.mass;
            }
        }
        out
    }

    /// Total momentum (see [`Momentum`]) from the bodies' velocities, the model's mass
    /// properties and the bodies' poses.
    pub fn momentum(&self) -> Momentum {
        let (c, _) = self.cog();
        let mut linear = Vector3::zeros();
        let mut angular = Vector3::zeros();
        for (h, p) in self.bodies_with_params() {
            let pose = self.pose_of(h);
            let r = *pose.rotation.to_rotation_matrix().matrix();
            let com = self.body_com(h, &p);
            let (v, w) = self.body_velocity(h);
            linear += v * p.mass;
            angular += r * p.inertia_matrix() * r.transpose() * w + (com - c).cross(&v) * p.mass;
        }
        Momentum { linear, angular }
    }

    /// Upper bound of the angular speed of every body, `|ω_root| + Σ |q̇_k|` over the joint and
    /// gimbal rates [rad/s] (for the divergence check; NaN when a rate is not finite).
    pub fn max_angular_rate(&self) -> f64 {
        // The generalized rates bound every body's angular rate: |ω_b| ≤ |ω_root| + Σ|q̇|, so
        // this is cheap (no Jacobian products) and never under-reports.
        let Some((mb, _)) = self
            .gimbal_roll
            .first()
            .and_then(|r| self.physics.multibody_joints.get(r.handle))
        else {
            return 0.0;
        };
        let gv = mb.generalized_velocity();
        let revolutes = self.all_revolutes().count();
        let root_dofs = gv.len().saturating_sub(revolutes);
        let mut bound = 0.0;
        if root_dofs == 6 {
            bound += Vector3::new(gv[3] as f64, gv[4] as f64, gv[5] as f64).norm();
        }
        for v in gv.iter().skip(root_dofs) {
            bound += (*v as f64).abs();
        }
        if gv.iter().all(|v| v.is_finite()) {
            bound
        } else {
            f64::NAN
        }
    }

    /// Sets the root's generalized velocity: linear velocity of the root body's CoG `v` [m/s]
    /// and angular velocity `w` [rad/s], world frame. With zero joint rates the whole robot
    /// moves as one rigid body. No effect with a fixed root.
    pub fn set_root_velocity(&mut self, v: &Vector3<f64>, w: &Vector3<f64>) {
        let Some(first) = self.gimbal_roll.first().map(|r| r.handle) else {
            return;
        };
        let revolutes = self.all_revolutes().count();
        let physics = &mut self.physics;
        if let Some((mb, _)) = physics.multibody_joints.get_mut(first) {
            if mb.ndofs() == revolutes + 6 {
                let mut vel = mb.generalized_velocity_mut();
                for k in 0..3 {
                    vel[k] = v[k] as f32;
                    vel[k + 3] = w[k] as f32;
                }
            }
        }
    }

    /// Applies `act` (replacing whatever was applied before: rapier keeps forces until they are
    /// reset) and advances the physics by one step.
    pub fn step(&mut self, act: &Actuation<N>, joint_servo: &crate::config::JointServoConfig) {
        for (_, b) in self.physics.bodies.iter_mut() {
            {
                b.reset_forces(false);
                b.reset_torques(false);
            }
        }
        self.apply_hand();
        for i in 0..N {
            let rotor = self.rotor_pose(i);
            let roll = self.roll_pose(i);
            let thrust = rotor.rotation * Vector3::z() * act.thrust[i];
            let point = rotor.translation.vector;
            let roll_axis = roll.rotation * Vector3::x();
            let pitch_axis = roll.rotation * Vector3::y();
            let bodies = &mut self.physics.bodies;
            if let Some(b) = bodies.get_mut(self.rotors[i]) {
                b.add_force_at_point(to_rapier_vector(&thrust), to_rapier_vector(&point), false);
                b.add_torque(to_rapier_vector(&(pitch_axis * act.pitch_torque[i])), false);
            }
            if let Some(b) = bodies.get_mut(self.rolls[i]) {
                b.add_torque(
                    to_rapier_vector(
                        &(roll_axis * act.roll_torque[i] - pitch_axis * act.pitch_torque[i]),
                    ),
                    false,
                );
            }
            if let Some(b) = bodies.get_mut(self.links[i]) {
                b.add_torque(to_rapier_vector(&(-roll_axis * act.roll_torque[i])), false);
            }
            let push = act.external_force[i];
            if push != Vector3::zeros() {
                let end = self.params.links[i].joint.pitch_origin;
                let point = self.link_pose(i) * nalgebra::Point3::new(end[0], end[1], end[2]);
                if let Some(b) = self.physics.bodies.get_mut(self.links[i]) {
                    b.add_force_at_point(
                        to_rapier_vector(&push),
                        to_rapier_vector(&point.coords),
                        false,
                    );
                }
            }
        }
        for i in 0..N.saturating_sub(1) {
            for (k, r) in [self.joint_pitch[i], self.joint_yaw[i]].iter().enumerate() {
                let reference = act.joint_reference[i][k];
                if let Some((mb, id)) = self.physics.multibody_joints.get_mut(r.handle) {
                    if let Some(link) = mb.link_mut(id) {
                        link.joint.data.set_motor(
                            JointAxis::AngX,
                            reference.position as f32,
                            reference.velocity as f32,
                            joint_servo.stiffness as f32,
                            joint_servo.damping as f32,
                        );
                        if let Some(limit) = self.joint_torque_limits.get(i).map(|l| l[k]) {
                            link.joint
                                .data
                                .set_motor_max_force(JointAxis::AngX, limit as f32);
                        }
                    }
                }
            }
        }
        self.physics.step();
    }

    /// True when the root link is fixed in the world.
    pub fn root_is_fixed(&self) -> bool {
        self.links
            .first()
            .and_then(|h| self.physics.bodies.get(*h))
            .is_some_and(|b| b.body_type() == RigidBodyType::Fixed)
    }
}

/// Collision group of the end-effector balls (they touch only [`OBJECT_GROUP`] bodies).
const END_EFFECTOR_GROUP: rapier3d::geometry::Group = rapier3d::geometry::Group::GROUP_1;
/// Collision group of free objects (they touch only the end-effectors).
const OBJECT_GROUP: rapier3d::geometry::Group = rapier3d::geometry::Group::GROUP_2;

/// Contact settings of the sponge-ball end-effectors and the objects they touch (DRAGON paper,
/// Sec. 5.1, Fig. 11 A2: soft sponge balls, radius 0.03 m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactSettings {
    /// Ball radius \[m\], default 0.03 (Table 1).
    pub radius: f64,
    /// Each sponge is two balls of [`Self::radius`] this far above and below the link axis
    /// (link z) \[m\], default 0.02: a squeezed sponge touches over an area, which resists
    /// the object turning about the line between the two contacts; a single ball's point
    /// contact would not (rapier has no rolling or torsional friction).
    pub half_spread: f64,
    /// Horizontal spread of each sponge \[m\], default 0: with a value w > 0 each sponge is four
    /// balls, at ±w along link y (across the link, in the plane of the yaw joints) and
    /// ±[`Self::half_spread`] along link z. A sponge ball squeezed flat against an object touches
    /// over a patch of a few centimetres; on a round object two contacts side by side resist the
    /// object rolling on the sponge about its vertical axis (a single contact, or two stacked
    /// vertically, let it roll freely: rapier has no rolling friction). 0: the two balls of
    /// `half_spread` only.
    pub lateral_half_spread: f64,
    /// Distance of each ball's centre beyond its link tip along the link axis \[m\], default
    /// 0.03 (the ball sits on the tip).
    pub tip_offset: f64,
    /// Coulomb friction coefficient of ball and object surfaces (rapier averages the two),
    /// default 1.0 (sponge on cardboard/plastic).
    pub friction: f64,
    /// Restitution, default 0 (a sponge does not bounce).
    pub restitution: f64,
    /// Contact compliance: natural frequency of rapier's soft contact constraint \[Hz\],
    /// default 30 (rapier's default; the sponge's give).
    pub natural_frequency: f64,
    /// Damping ratio of the soft contact constraint, default 5.
    pub damping_ratio: f64,
}

impl Default for ContactSettings {
    fn default() -> Self {
        Self {
            radius: 0.03,
            half_spread: 0.02,
            lateral_half_spread: 0.0,
            tip_offset: 0.03,
            friction: 1.0,
            restitution: 0.0,
            natural_frequency: 30.0,
            damping_ratio: 5.0,
        }
    }
}

impl ContactSettings {
    /// Checks every value: radius, natural frequency and damping ratio > 0; spreads, tip
    /// offset and friction >= 0; restitution in [0, 1]; all finite.
    pub fn validate(&self) -> Result<(), SimError> {
        use crate::config::{non_negative, positive};
        positive("contact radius", self.radius)?;
        non_negative("contact half_spread", self.half_spread)?;
        non_negative("contact lateral_half_spread", self.lateral_half_spread)?;
        non_negative("contact tip_offset", self.tip_offset)?;
        non_negative("contact friction", self.friction)?;
        non_negative("contact restitution", self.restitution)?;
        if self.restitution > 1.0 {
            return Err(crate::error::invalid(
                "contact restitution",
                self.restitution,
                "<= 1",
            ));
        }
        positive("contact natural_frequency", self.natural_frequency)?;
        positive("contact damping_ratio", self.damping_ratio)
    }
}

/// Shape of a free object.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ObjectShape {
    /// A box with these full side lengths (x, y, z of its body frame) \[m\].
    Cuboid([f64; 3]),
    /// An upright cylinder (axis = body z) of this diameter and height \[m\].
    Cylinder {
        /// Diameter \[m\].
        diameter: f64,
        /// Height \[m\].
        height: f64,
    },
}

/// A compliant hand holding an object: it carries the object's weight and pulls it toward the
/// pose where it was handed over with a spring and damper (a human hand's give).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hand {
    /// Where the hand holds the object (set by [`RobotWorld::add_object`]).
    pub anchor: Isometry3<f64>,
    /// Translational stiffness [N/m], default 150.
    pub stiffness: f64,
    /// Translational damping [N s/m], default 15.
    pub damping: f64,
    /// Rotational stiffness [N m/rad], default 0.5.
    pub angular_stiffness: f64,
    /// Rotational damping [N m s/rad], default 0.05.
    pub angular_damping: f64,
}

impl Default for Hand {
    fn default() -> Self {
        Self {
            anchor: Isometry3::identity(),
            stiffness: 150.0,
            damping: 15.0,
            angular_stiffness: 0.5,
            angular_damping: 0.05,
        }
    }
}

/// A free object in the world (body and collider handles).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObjectHandle {
    body: RigidBodyHandle,
    collider: rapier3d::geometry::ColliderHandle,
}

/// The two end-effector sponges (one, two or four balls each): on the tip of link 1 and on the tip
/// of link N.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EndEffectors {
    /// Per end-effector its ball colliders (the first `balls` are used).
    colliders: [[rapier3d::geometry::ColliderHandle; 4]; 2],
    /// Balls per end-effector (1 without spread, 2, or 4 with
    /// [`ContactSettings::lateral_half_spread`]).
    balls: usize,
    /// Sponge centres (midpoint of its balls) in their link frames \[m\].
    pub local_centres: [Vector3<f64>; 2],
}

impl<const N: usize> RobotWorld<N> {
    /// Attaches the two sponges of `settings` (massless ball colliders: two stacked balls, or
    /// four with [`ContactSettings::lateral_half_spread`]) beyond the tip of link 1 (its origin,
    /// along −x) and of link N (its length along +x), and sets rapier's contact softness to the
    /// sponge's compliance.
    pub fn attach_end_effectors(&mut self, settings: &ContactSettings) -> EndEffectors {
        use rapier3d::geometry::{ColliderBuilder, InteractionGroups, InteractionTestMode};
        let groups =
            InteractionGroups::new(END_EFFECTOR_GROUP, OBJECT_GROUP, InteractionTestMode::And);
        let last_tip = self
            .params
            .links
            .last()
            .map_or(0.0, |l| l.joint.pitch_origin[0]);
        let local_centres = [
            Vector3::new(-settings.tip_offset, 0.0, 0.0),
            Vector3::new(last_tip + settings.tip_offset, 0.0, 0.0),
        ];
        let bodies = [self.links.first().copied(), self.links.last().copied()];
        let (h, w) = (settings.half_spread, settings.lateral_half_spread);
        // (y, z) of each ball relative to the sponge centre, link frame.
        let offsets: &[(f64, f64)] = if w > 0.0 {
            &[(w, h), (w, -h), (-w, h), (-w, -h)]
        } else if h > 0.0 {
            &[(0.0, h), (0.0, -h)]
        } else {
            // One ball (no spread): two coincident balls would double the contact stiffness.
            &[(0.0, 0.0)]
        };
        let mut colliders = [[rapier3d::geometry::ColliderHandle::invalid(); 4]; 2];
        for ((slots, body), centre) in colliders.iter_mut().zip(bodies).zip(local_centres) {
            let Some(body) = body else { continue };
            for (slot, (dy, dz)) in slots.iter_mut().zip(offsets) {
                let collider = ColliderBuilder::ball(settings.radius as f32)
                    .translation(to_rapier_vector(&(centre + Vector3::new(0.0, *dy, *dz))))
                    .density(0.0)
                    .friction(settings.friction as f32)
                    .restitution(settings.restitution as f32)
                    .collision_groups(groups)
                    .build();
                *slot = self.physics.insert_collider(collider, Some(body));
            }
        }
        let ip = &mut self.physics.integration_parameters;
        // Fresh contact data every step: with recycled manifolds a squeezed object creeps down
        // between the sponges.
        ip.contact_recycling = false;
        ip.contact_softness = rapier3d::dynamics::SpringCoefficients::new(
            settings.natural_frequency as f32,
            settings.damping_ratio as f32,
        );
        EndEffectors {
            colliders,
            balls: offsets.len(),
            local_centres,
        }
    }

    /// World positions of the two end-effector ball centres \[m\].
    pub fn end_effector_centres(&self, ee: &EndEffectors) -> [Vector3<f64>; 2] {
        [
            (self.link_pose(0) * nalgebra::Point3::from(ee.local_centres[0])).coords,
            (self.link_pose(N.saturating_sub(1)) * nalgebra::Point3::from(ee.local_centres[1]))
                .coords,
        ]
    }

    /// Adds a free (dynamic) object of `mass` \[kg\] (uniform density) at `pose`, at rest;
    /// `hand`: held by a compliant hand at `pose` until [`Self::release_object`].
    pub fn add_object(
        &mut self,
        shape: ObjectShape,
        mass: f64,
        pose: &Isometry3<f64>,
        settings: &ContactSettings,
        hand: Option<Hand>,
    ) -> ObjectHandle {
        use rapier3d::geometry::{ColliderBuilder, InteractionGroups, InteractionTestMode};
        let body = self.physics.bodies.insert(
            RigidBodyBuilder::dynamic()
                .pose(to_rapier_pose(pose))
                .can_sleep(false)
                .linear_damping(0.0)
                .angular_damping(0.0)
                .build(),
        );
        let collider = match shape {
            ObjectShape::Cuboid(s) => ColliderBuilder::cuboid(
                (s[0] / 2.0) as f32,
                (s[1] / 2.0) as f32,
                (s[2] / 2.0) as f32,
            ),
            ObjectShape::Cylinder { diameter, height } => {
                ColliderBuilder::cylinder((height / 2.0) as f32, (diameter / 2.0) as f32)
                    // rapier's cylinder axis is y; the object's is z.
                    .rotation(RVec::new(core::f32::consts::FRAC_PI_2, 0.0, 0.0))
            }
        }
        .mass(mass as f32)
        .friction(settings.friction as f32)
        .restitution(settings.restitution as f32)
        .collision_groups(InteractionGroups::new(
            OBJECT_GROUP,
            END_EFFECTOR_GROUP,
            InteractionTestMode::And,
        ))
        .build();
        let collider = self.physics.insert_collider(collider, Some(body));
        if let Some(mut h) = hand {
            h.anchor = *pose;
            self.hand = Some((body, h));
        }
        ObjectHandle { body, collider }
    }

    /// The hand lets go of the object (from the next step on only gravity and contacts act).
    pub fn release_object(&mut self, object: &ObjectHandle) {
        if self.hand.is_some_and(|(b, _)| b == object.body) {
            self.hand = None;
        }
    }

    /// Moves the hand holding `object` to `anchor` (the hand follows the robot before the
    /// grasp); no effect when no hand holds it.
    pub fn move_hand(&mut self, object: &ObjectHandle, anchor: &Isometry3<f64>) {
        if let Some((b, hand)) = self.hand.as_mut() {
            if *b == object.body {
                hand.anchor = *anchor;
            }
        }
    }

    /// True while a hand holds `object`.
    pub fn object_is_held(&self, object: &ObjectHandle) -> bool {
        self.hand.is_some_and(|(b, _)| b == object.body)
    }

    /// Applies the hand's wrench (after the forces were reset).
    fn apply_hand(&mut self) {
        let Some((h, hand)) = self.hand else { return };
        let gravity = -(self.physics.gravity.z as f64);
        let Some(b) = self.physics.bodies.get_mut(h) else {
            return;
        };
        let pose = from_rapier_pose(b.position());
        let com = from_rapier_vector(b.center_of_mass());
        let v = from_rapier_vector(b.linvel());
        let w = from_rapier_vector(b.angvel());
        let m = b.mass() as f64;
        let rot_err = (hand.anchor.rotation * pose.rotation.inverse()).scaled_axis();
        let force = Vector3::new(0.0, 0.0, m * gravity)
            + (hand.anchor.translation.vector - pose.translation.vector) * hand.stiffness
            - v * hand.damping;
        let torque = rot_err * hand.angular_stiffness - w * hand.angular_damping;
        b.add_force_at_point(to_rapier_vector(&force), to_rapier_vector(&com), true);
        b.add_torque(to_rapier_vector(&torque), true);
    }

    /// Pose of an object `{W}T_{obj}`.
    pub fn object_pose(&self, object: &ObjectHandle) -> Isometry3<f64> {
        self.pose_of(object.body)
    }

    /// Mass of an object as rapier sees it \[kg\].
    pub fn object_mass(&self, object: &ObjectHandle) -> f64 {
        self.physics
            .bodies
            .get(object.body)
            .map_or(0.0, |b| b.mass() as f64)
    }

    /// Normal contact force the object exerts on each end-effector ball in the last step
    /// (world frame \[N\]): the solver's normal impulses of the pair divided by the step.
    pub fn contact_forces(&self, ee: &EndEffectors, object: &ObjectHandle) -> [Vector3<f64>; 2] {
        let dt = self.dt().max(1e-12);
        ee.colliders.map(|balls| {
            balls
                .iter()
                .take(ee.balls)
                .map(|c| {
                    self.physics.contact_pair(*c, object.collider).map_or(
                        Vector3::zeros(),
                        |pair| {
                            // The impulse pushes collider 2 away from collider 1.
                            let on_second = from_rapier_vector(pair.total_impulse()) / dt;
                            if pair.collider1 == *c {
                                -on_second
                            } else {
                                on_second
                            }
                        },
                    )
                })
                .sum()
        })
    }
}

impl<const N: usize> RobotWorld<N> {
    /// Torque limit of each joint servo `[pitch_i, yaw_i]` [N m].
    pub fn joint_torque_limits(&self) -> &[[f64; 2]] {
        &self.joint_torque_limits
    }

    /// Sets the torque limit of joint `i`'s pitch (`axis` 0) or yaw (`axis` 1) servo [N m]
    /// (clamped to 0 ..= the model's τ_max; a current-limited servo). Out-of-range indices are
    /// ignored.
    pub fn set_joint_torque_limit(&mut self, i: usize, axis: usize, limit: f64) {
        let max = self.params.links.get(i).map_or(0.0, |l| l.joint.max_torque);
        if let Some(slot) = self
            .joint_torque_limits
            .get_mut(i)
            .and_then(|l| l.get_mut(axis))
        {
            *slot = if limit.is_finite() {
                limit.clamp(0.0, max)
            } else {
                max
            };
        }
    }
}

/// Collision group of fixed supports (they touch only [`OBJECT_GROUP`] bodies).
const SUPPORT_GROUP: rapier3d::geometry::Group = rapier3d::geometry::Group::GROUP_3;

/// A fixed support in the world (e.g. the frame a hatch plate rests on).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SupportHandle {
    collider: rapier3d::geometry::ColliderHandle,
}

impl<const N: usize> RobotWorld<N> {
    /// Adds a fixed box of full side lengths `size` \[m\] at `pose` on which `object` can rest
    /// and slide (DRAGON paper, Sec. 5.3: the hatch plate on its frame). The support touches
    /// free objects only (not the robot); `object` is made to collide with supports as well as
    /// with the end-effectors. The Coulomb friction of the pair is `friction`: the support's
    /// coefficient is combined with the object's by rapier's `Min` rule (which wins over the
    /// objects' `Average`), so it is `friction` whenever the object's own coefficient (the
    /// sponge's, [`ContactSettings::friction`]) is larger.
    pub fn add_support(
        &mut self,
        size: [f64; 3],
        pose: &Isometry3<f64>,
        friction: f64,
        object: &ObjectHandle,
    ) -> Result<SupportHandle, SimError> {
        use rapier3d::dynamics::CoefficientCombineRule;
        for (name, side) in ["support size x", "support size y", "support size z"]
            .into_iter()
            .zip(size.iter())
        {
            crate::config::positive(name, *side)?;
        }
        crate::config::non_negative("support friction", friction)?;
        use rapier3d::geometry::{ColliderBuilder, InteractionGroups, InteractionTestMode};
        let body = self
            .physics
            .bodies
            .insert(RigidBodyBuilder::fixed().pose(to_rapier_pose(pose)).build());
        let collider = ColliderBuilder::cuboid(
            (size[0] / 2.0) as f32,
            (size[1] / 2.0) as f32,
            (size[2] / 2.0) as f32,
        )
        .friction(friction as f32)
        .friction_combine_rule(CoefficientCombineRule::Min)
        .restitution(0.0)
        .collision_groups(InteractionGroups::new(
            SUPPORT_GROUP,
            OBJECT_GROUP,
            InteractionTestMode::And,
        ))
        .build();
        let collider = self.physics.insert_collider(collider, Some(body));
        if let Some(c) = self.physics.colliders.get_mut(object.collider) {
            c.set_collision_groups(InteractionGroups::new(
                OBJECT_GROUP,
                END_EFFECTOR_GROUP | SUPPORT_GROUP,
                InteractionTestMode::And,
            ));
        }
        Ok(SupportHandle { collider })
    }

    /// Normal force the support exerts on `object` in the last step (world frame \[N\]): the
    /// solver's normal impulses of the pair divided by the step (friction not included).
    pub fn support_force(&self, support: &SupportHandle, object: &ObjectHandle) -> Vector3<f64> {
        let dt = self.dt().max(1e-12);
        self.physics
            .contact_pair(support.collider, object.collider)
            .map_or(Vector3::zeros(), |pair| {
                // The impulse pushes collider 2 away from collider 1.
                let on_second = from_rapier_vector(pair.total_impulse()) / dt;
                if pair.collider1 == object.collider {
                    -on_second
                } else {
                    on_second
                }
            })
    }

    /// Linear velocity of an object's centre of mass, world frame \[m/s\].
    pub fn object_velocity(&self, object: &ObjectHandle) -> Vector3<f64> {
        self.physics
            .bodies
            .get(object.body)
            .map_or(Vector3::zeros(), |b| from_rapier_vector(b.linvel()))
    }
}
