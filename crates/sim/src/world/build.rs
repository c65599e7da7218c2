//! Building the multibody of the robot from the model: bodies with the model's mass properties, revolute joints, the initial pose.

use super::*;
use crate::config::FrictionModel;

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
    /// Friction model of rigid-body contacts, default [`FrictionModel::Simplified`].
    pub friction_model: FrictionModel,
}

impl Default for WorldSettings {
    fn default() -> Self {
        Self {
            dt: 0.001,
            substeps: 1,
            gravity: aerolink_core::multilink::quad::STANDARD_GRAVITY,
            fixed_root: false,
            friction_model: FrictionModel::Simplified,
        }
    }
}

/// A revolute joint of the world: handle, limits.
#[derive(Debug, Clone, Copy)]
pub(super) struct Revolute {
    pub(super) handle: MultibodyJointHandle,
}

pub(super) fn mass_properties(b: &RigidBodyParams) -> MassProperties {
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
            friction_model,
        } = *settings;
        let params = *model.params();
        q.check_limits(&params)?;
        let poses = frame_poses(&params, root, q, phi, theta);
        let mut physics = PhysicsWorld::new();
        physics.gravity = RVec::new(0.0, 0.0, -(gravity as f32));
        physics.integration_parameters = IntegrationParameters {
            dt: dt as f32,
            num_solver_iterations: substeps.max(1),
            friction_model: match friction_model {
                FrictionModel::Simplified => rapier3d::dynamics::FrictionModel::Simplified,
                FrictionModel::Coulomb => rapier3d::dynamics::FrictionModel::Coulomb,
            },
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

    pub(super) fn all_revolutes(&self) -> impl Iterator<Item = &Revolute> {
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
