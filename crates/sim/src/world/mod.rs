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

mod build;
mod contacts;
mod frames;
mod roll_inertia;
pub use self::build::*;
pub use self::contacts::*;
pub use self::frames::*;
pub use self::roll_inertia::{
    roll_inertia_range, roll_inertias, with_roll_inertia, MAX_ROLL_INERTIA,
};

/// Inertias of gimbal `i`'s moving parts about its own axes at pitch angle `theta` [kg m²]:
/// `(about the roll axis: roll + pitch modules, about the pitch axis: pitch module)`.
/// This is the I_φ that actually acts on the body (eq. 13, 15, 22); eq. 15's `2 m l²` only
/// approximates it.
pub fn gimbal_axis_inertias<const N: usize>(
    params: &RobotParams<N>,
    i: usize,
    theta: f64,
) -> (f64, f64) {
    params.gimbal_axis_inertias(i, theta)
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

#[cfg(test)]
mod tests;
