//! The flexible bar as a rapier3d multibody (RVM paper, Sec. III-A): a chain of N rigid
//! segments joined by revolute joints about the bending axis, whose implicit joint springs stand
//! for the flexural rigidity EI, root clamped to a fixed mount or to the ground arm's
//! end-effector; the RVMs are rigid bodies on fixed multibody joints at their positions.
//!
//! Discretisation ("hinged rigid segments", midpoint rule of ∫ M/EI dx): segment j spans
//! [jΔl, (j+1)Δl] with its own mass ρAΔl and inertia ρAΔl³/12 about its centre; the joint at
//! x = jΔl carries the bending of [jΔl − Δl/2, jΔl + Δl/2], so k_j = EI/Δl, and the root joint
//! (x = 0, only [0, Δl/2]) has k_0 = 2EI/Δl. The error of the natural frequencies is O(Δl²)
//! (tests/rvm_bar_modes.rs). Large rotations are exact (reduced coordinates).
//!
//! Structural damping, the paper's diagonal modal damping D: mass-proportional C = α M is
//! applied as body forces −α m v_rel and torques −α I ω_rel (velocities relative to the clamp
//! frame's rigid motion), which gives every mode ζ_i = α/(2ω_i) exactly as the core's
//! [`aerolink_core::beam::Damping::Rayleigh`]; the stiffness-proportional part β K is the joint
//! damper c_j = β k_j (rapier's implicit joint damping).
//!
//! Frames: the bar bends in the world x–z plane; all revolute axes are −y, so a positive joint
//! angle turns x towards z (bends the bar up). Each body's frame sits at its proximal joint
//! with x along the body. rapier works in `f32`.

use aerolink_analysis::rvm::bar_file::BarSpec;
use aerolink_core::beam::{Damping, RvmModule};
use nalgebra::{Isometry3, Translation3, Vector2, Vector3};
use rapier3d::dynamics::{
    FixedJointBuilder, IntegrationParameters, MassProperties, MultibodyJointHandle,
    RevoluteJointBuilder, RigidBodyBuilder, RigidBodyHandle,
};
use rapier3d::math::Vector as RVec;
use rapier3d::pipeline::PhysicsWorld;

use super::arm::PlanarArmParams;
use super::planar::{planar_isometry, planar_of, PlanarPose};
use crate::world::{from_rapier_rotation, from_rapier_vector, to_rapier_vector};
use crate::SimError;

/// Where the bar's root is clamped.
#[derive(Debug, Clone, PartialEq)]
pub enum BarMount {
    /// A fixed clamp at world position (x, z) \[m\], bar along +x (the modal model's boundary).
    Fixed {
        /// Clamp position in the x–z plane \[m\].
        position: [f64; 2],
    },
    /// The end-effector of a planar ground arm with base at (x, z) and initial joints `q` \[rad\].
    Arm {
        /// Arm parameters.
        params: PlanarArmParams,
        /// Base position in the x–z plane \[m\].
        base: [f64; 2],
        /// Initial joint angles \[rad\].
        q: Vec<f64>,
    },
}

/// Settings of the bar world (meaning, unit, default).
#[derive(Debug, Clone, PartialEq)]
pub struct BarWorldConfig {
    /// Number of rigid segments N, default 20 (Δl = 10 cm on the 2 m bar; first three
    /// frequencies within 1 % of the continuum, tests/rvm_bar_modes.rs). rapier's multibody
    /// cost grows like N², so 40 segments cost four times as much.
    pub segments: usize,
    /// Physics step \[s\], default 0.002.
    pub dt: f64,
    /// Gravity along world −z [m/s²], default 9.80665.
    pub gravity: f64,
    /// Root mount, default a fixed clamp at (0, 1.5) m.
    pub mount: BarMount,
}

impl Default for BarWorldConfig {
    fn default() -> Self {
        Self {
            segments: 20,
            dt: 0.002,
            gravity: aerolink_core::beam::feedforward::STANDARD_GRAVITY,
            mount: BarMount::Fixed {
                position: [0.0, 1.5],
            },
        }
    }
}

/// Loads applied during one physics step.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BarLoads {
    /// Force on each module \[N\] in the module frame (x along the bar, z normal), with the
    /// point of application in the module frame \[m\] (one entry per rotor, any number).
    pub module_forces: Vec<Vec<(Vector3<f64>, Vector3<f64>)>>,
    /// External point forces: (x along the bar \[m\], world force in x–z \[N\]).
    pub point_forces: Vec<(f64, Vector2<f64>)>,
    /// Arm joint torques [N m] (ignored on a fixed mount).
    pub arm_torques: Vec<f64>,
}

/// The rapier world of the bar, its modules and (optionally) the ground arm.
pub struct BarWorld {
    physics: PhysicsWorld,
    spec: BarSpec,
    modules: Vec<RvmModule>,
    segment_length: f64,
    segment_mass: f64,
    segment_inertia: f64,
    base: RigidBodyHandle,
    arm_links: Vec<RigidBodyHandle>,
    arm_joints: Vec<MultibodyJointHandle>,
    arm: Option<PlanarArmParams>,
    segments: Vec<RigidBodyHandle>,
    bar_joints: Vec<MultibodyJointHandle>,
    module_bodies: Vec<RigidBodyHandle>,
    /// (segment index, offset from the segment's proximal joint \[m\]) of each module.
    module_attach: Vec<(usize, f64)>,
    alpha: f64,
    stiffness: Vec<f64>,
    gravity: f64,
}

impl BarWorld {
    /// Builds the world: the bar of `spec` with `modules`, straight, at rest, on `config.mount`.
    pub fn new(
        spec: &BarSpec,
        modules: &[RvmModule],
        config: &BarWorldConfig,
    ) -> Result<Self, SimError> {
        let n = config.segments;
        if !(2..=400).contains(&n) {
            return Err(crate::error::invalid(
                "bar segments",
                n as f64,
                "in 2..=400",
            ));
        }
        if !(config.dt.is_finite() && config.dt > 0.0 && config.dt <= 0.01) {
            return Err(crate::error::invalid(
                "bar physics step",
                config.dt,
                "in (0, 0.01] s",
            ));
        }
        if !config.gravity.is_finite() {
            return Err(crate::error::invalid("gravity", config.gravity, "finite"));
        }
        spec.bar.validate().map_err(SimError::Core)?;
        let length = spec.bar.length;
        for (i, m) in modules.iter().enumerate() {
            m.validate(i, length).map_err(SimError::Core)?;
        }
        let (alpha, beta) = match spec.damping {
            Damping::Rayleigh { alpha, beta } => (alpha, beta),
            Damping::Ratio(ratio) => {
                return Err(crate::error::invalid(
                    "bar damping ratio",
                    ratio,
                    "given as Rayleigh damping (rayleigh_alpha/beta in the bar file) for the simulated bar",
                ))
            }
        };
        let dl = length / n as f64;
        let rho_a = spec.bar.mass_per_length();
        let ei = spec.bar.flexural_rigidity();
        let seg_mass = rho_a * dl;
        let seg_inertia = seg_mass * dl * dl / 12.0;

        let mut physics = PhysicsWorld::new();
        physics.gravity = RVec::new(0.0, 0.0, -(config.gravity as f32));
        physics.integration_parameters = IntegrationParameters {
            dt: config.dt as f32,
            ..IntegrationParameters::default()
        };
        let body = |mass: f64, com: f64, inertia: f64| {
            let i = inertia.max(1e-9) as f32;
            RigidBodyBuilder::dynamic()
                .additional_mass_properties(MassProperties::new(
                    RVec::new(com as f32, 0.0, 0.0),
                    mass as f32,
                    RVec::new(i, i, i),
                ))
                .linear_damping(0.0)
                .angular_damping(0.0)
                .can_sleep(false)
                .build()
        };
        let (base_pos, arm) = match &config.mount {
            BarMount::Fixed { position } => (*position, None),
            BarMount::Arm { params, base, q } => {
                params.validate()?;
                if q.len() != params.links.len() {
                    return Err(SimError::Core(aerolink_core::Error::WrongLength {
                        what: "arm initial joints",
                        expected: params.links.len(),
                        got: q.len(),
                    }));
                }
                (*base, Some(params.clone()))
            }
        };
        let base = physics.bodies.insert(
            RigidBodyBuilder::fixed()
                .pose(rapier3d::math::Pose::from_parts(
                    RVec::new(base_pos[0] as f32, 0.0, base_pos[1] as f32),
                    rapier3d::math::Rotation::IDENTITY,
                ))
                .build(),
        );
        let axis = RVec::new(0.0, -1.0, 0.0);
        let revolute = |anchor: f64| {
            RevoluteJointBuilder::new(axis)
                .local_anchor1(RVec::new(anchor as f32, 0.0, 0.0))
                .local_anchor2(RVec::ZERO)
                .contacts_enabled(false)
        };
        let refused = || SimError::World {
            what: "rapier refused a multibody joint",
        };
        let mut parent = base;
        let mut parent_len = 0.0;
        let mut arm_links = Vec::new();
        let mut arm_joints = Vec::new();
        if let Some(a) = &arm {
            for link in &a.links {
                let h = physics
                    .bodies
                    .insert(body(link.mass, link.com, link.inertia));
                let j = physics
                    .multibody_joints
                    .insert(parent, h, revolute(parent_len), true)
                    .ok_or_else(refused)?;
                arm_links.push(h);
                arm_joints.push(j);
                parent = h;
                parent_len = link.length;
            }
        }
        let mut segments = Vec::with_capacity(n);
        let mut bar_joints = Vec::with_capacity(n);
        for _ in 0..n {
            let h = physics.bodies.insert(body(seg_mass, dl / 2.0, seg_inertia));
            let j = physics
                .multibody_joints
                .insert(parent, h, revolute(parent_len), true)
                .ok_or_else(refused)?;
            segments.push(h);
            bar_joints.push(j);
            parent = h;
            parent_len = dl;
        }
        let mut module_bodies = Vec::with_capacity(modules.len());
        let mut module_attach = Vec::with_capacity(modules.len());
        for m in modules {
            let s = ((m.position / dl).floor() as usize).min(n - 1);
            let offset = m.position - s as f64 * dl;
            let h = physics.bodies.insert(body(m.mass, 0.0, m.inertia));
            let seg = *segments.get(s).ok_or_else(|| SimError::World {
                what: "module segment missing",
            })?;
            physics
                .multibody_joints
                .insert(
                    seg,
                    h,
                    FixedJointBuilder::new()
                        .local_anchor1(RVec::new(offset as f32, 0.0, 0.0))
                        .local_anchor2(RVec::ZERO)
                        .contacts_enabled(false),
                    true,
                )
                .ok_or_else(refused)?;
            module_bodies.push(h);
            module_attach.push((s, offset));
        }
        let colliders = rapier3d::geometry::ColliderSet::new();
        for (_, b) in physics.bodies.iter_mut() {
            b.recompute_mass_properties_from_colliders(&colliders);
        }
        let mut world = Self {
            physics,
            spec: spec.clone(),
            modules: modules.to_vec(),
            segment_length: dl,
            segment_mass: seg_mass,
            segment_inertia: seg_inertia,
            base,
            arm_links,
            arm_joints,
            arm,
            segments,
            bar_joints,
            module_bodies,
            module_attach,
            alpha,
            stiffness: (0..n)
                .map(|j| if j == 0 { 2.0 * ei / dl } else { ei / dl })
                .collect(),
            gravity: config.gravity,
        };
        // Collapse the fixed root, clear rapier's default joint damping, set the springs.
        let first = *world.bar_joints.first().ok_or_else(|| SimError::World {
            what: "bar without joints",
        })?;
        {
            let physics = &mut world.physics;
            let (mb, _) =
                physics
                    .multibody_joints
                    .get_mut(first)
                    .ok_or_else(|| SimError::World {
                        what: "multibody missing",
                    })?;
            mb.forward_kinematics(&physics.bodies, true);
            mb.damping_mut().fill(0.0);
        }
        for (j, h) in world.bar_joints.clone().iter().enumerate() {
            let k = if j == 0 { 2.0 * ei / dl } else { ei / dl };
            let physics = &mut world.physics;
            let (mb, id) = physics
                .multibody_joints
                .get_mut(*h)
                .ok_or_else(|| SimError::World {
                    what: "bar joint missing",
                })?;
            let dof = mb.link(id).map(|l| l.assembly_id());
            if let Some(link) = mb.link_mut(id) {
                link.joint.set_spring(3, k as f32, 0.0);
            }
            if let Some(slot) = dof.and_then(|d| mb.damping_mut().get_mut(d)) {
                *slot = (beta * k) as f32;
            }
        }
        let q_arm = match &config.mount {
            BarMount::Arm { q, .. } => q.clone(),
            BarMount::Fixed { .. } => Vec::new(),
        };
        world.set_configuration(&q_arm, &vec![0.0; n])?;
        Ok(world)
    }

    /// Puts the arm joints at `q_arm` and the bar joints at `bar_angles` \[rad\], at rest.
    pub fn set_configuration(&mut self, q_arm: &[f64], bar_angles: &[f64]) -> Result<(), SimError> {
        let targets: Vec<(MultibodyJointHandle, f64)> = self
            .arm_joints
            .iter()
            .copied()
            .zip(q_arm.iter().copied())
            .chain(
                self.bar_joints
                    .iter()
                    .copied()
                    .zip(bar_angles.iter().copied()),
            )
            .collect();
        if self.bar_joints.is_empty() {
            return Err(SimError::World {
                what: "bar without joints",
            });
        }
        let physics = &mut self.physics;
        let mb = crate::world::displace_revolute_joints(
            &mut physics.multibody_joints,
            &physics.bodies,
            &targets,
        )?;
        mb.generalized_velocity_mut().fill(0.0);
        mb.forward_kinematics(&physics.bodies, false);
        mb.update_rigid_bodies(&mut physics.bodies, true);
        Ok(())
    }

    /// The bar description.
    pub fn spec(&self) -> &BarSpec {
        &self.spec
    }

    /// The modules on the bar.
    pub fn modules(&self) -> &[RvmModule] {
        &self.modules
    }

    /// Segment length Δl \[m\].
    pub fn segment_length(&self) -> f64 {
        self.segment_length
    }

    /// Number of segments N.
    pub fn segment_count(&self) -> usize {
        self.segments.len()
    }

    /// Physics step \[s\].
    pub fn dt(&self) -> f64 {
        self.physics.integration_parameters.dt as f64
    }

    /// (segment index, offset from its proximal joint \[m\]) at which module k is fixed.
    pub fn module_attachment(&self, k: usize) -> Option<(usize, f64)> {
        self.module_attach.get(k).copied()
    }

    /// The arm parameters, when the bar sits on an arm.
    pub fn arm(&self) -> Option<&PlanarArmParams> {
        self.arm.as_ref()
    }

    /// Mass of one segment ρAΔl \[kg\] and its inertia about its centre ρAΔl³/12 [kg m²].
    pub fn segment_mass_inertia(&self) -> (f64, f64) {
        (self.segment_mass, self.segment_inertia)
    }

    fn body_planar(&self, h: RigidBodyHandle) -> PlanarPose {
        planar_from(&self.physics.bodies, h)
    }

    /// World velocity (x, z) of a point of body `h` given in the body's local frame, and the
    /// body's angular rate about −y.
    fn body_velocity(&self, h: RigidBodyHandle, local: f64) -> (Vector2<f64>, f64) {
        let pose = self.body_planar(h);
        let point = pose.to_world(&Vector2::new(local, 0.0));
        self.physics
            .bodies
            .get(h)
            .map(|b| {
                let v = from_rapier_vector(b.velocity_at_point(RVec::new(
                    point.x as f32,
                    0.0,
                    point.y as f32,
                )));
                let w = from_rapier_vector(b.angvel());
                (Vector2::new(v.x, v.z), -w.y)
            })
            .unwrap_or((Vector2::zeros(), 0.0))
    }

    /// The clamp frame: the bar root (x along the undeformed bar, z normal to it).
    pub fn clamp_pose(&self) -> PlanarPose {
        match (self.arm_links.last(), &self.arm) {
            (Some(h), Some(a)) => {
                let p = self.body_planar(*h);
                let len = a.links.last().map(|l| l.length).unwrap_or(0.0);
                PlanarPose {
                    position: p.to_world(&Vector2::new(len, 0.0)),
                    angle: p.angle,
                }
            }
            _ => self.body_planar(self.base),
        }
    }

    /// Velocity of the clamp origin (x, z) [m/s] and its angular rate [rad/s].
    pub fn clamp_velocity(&self) -> (Vector2<f64>, f64) {
        match (self.arm_links.last(), &self.arm) {
            (Some(h), Some(a)) => {
                let len = a.links.last().map(|l| l.length).unwrap_or(0.0);
                self.body_velocity(*h, len)
            }
            _ => (Vector2::zeros(), 0.0),
        }
    }

    /// World points of the bar's centre line at the N+1 joint stations x = jΔl \[m\].
    pub fn centre_line(&self) -> Vec<Vector2<f64>> {
        let mut points: Vec<Vector2<f64>> = self
            .segments
            .iter()
            .map(|h| self.body_planar(*h).position)
            .collect();
        if let Some(h) = self.segments.last() {
            points.push(
                self.body_planar(*h)
                    .to_world(&Vector2::new(self.segment_length, 0.0)),
            );
        }
        points
    }

    /// Deflection w and slope w' of the bar in the clamp frame at each station x = jΔl: the
    /// local z of the centre-line point and the segment angle relative to the clamp [m, rad].
    pub fn deflection_profile(&self) -> (Vec<f64>, Vec<f64>) {
        let clamp = self.clamp_pose();
        let line = self.centre_line();
        let w = line.iter().map(|p| clamp.to_local(p).y).collect();
        let mut slope: Vec<f64> = self
            .segments
            .iter()
            .map(|h| self.body_planar(*h).angle - clamp.angle)
            .collect();
        if let Some(last) = slope.last().copied() {
            slope.push(last);
        }
        (w, slope)
    }

    /// Tip deflection w(l_f) in the clamp frame \[m\] (positive up).
    pub fn tip_deflection(&self) -> f64 {
        let clamp = self.clamp_pose();
        self.centre_line()
            .last()
            .map(|p| clamp.to_local(p).y)
            .unwrap_or(0.0)
    }

    /// Tip velocity normal to the clamp frame [m/s] relative to the clamp's rigid motion.
    pub fn tip_rate(&self) -> f64 {
        let Some(h) = self.segments.last() else {
            return 0.0;
        };
        let clamp = self.clamp_pose();
        let (v_clamp, w_clamp) = self.clamp_velocity();
        let (v, _) = self.body_velocity(*h, self.segment_length);
        let tip = self
            .body_planar(*h)
            .to_world(&Vector2::new(self.segment_length, 0.0));
        let r = tip - clamp.position;
        let rigid = v_clamp + Vector2::new(-w_clamp * r.y, w_clamp * r.x);
        let rel = v - rigid;
        let (s, c) = clamp.angle.sin_cos();
        -s * rel.x + c * rel.y
    }

    /// Planar pose of module k (its frame: x along the bar, z normal).
    pub fn module_pose(&self, k: usize) -> Option<PlanarPose> {
        self.module_bodies.get(k).map(|h| self.body_planar(*h))
    }

    /// Arm joint angles and rates [rad, rad/s].
    pub fn arm_state(&self) -> (Vec<f64>, Vec<f64>) {
        let mut q = Vec::with_capacity(self.arm_joints.len());
        let mut qd = Vec::with_capacity(self.arm_joints.len());
        for h in &self.arm_joints {
            let (a, r) = self
                .physics
                .multibody_joints
                .get(*h)
                .and_then(|(mb, id)| {
                    let link = mb.link(id)?;
                    let rate = mb.joint_velocity(link).get(0).copied().unwrap_or(0.0);
                    Some((link.joint.coords()[3] as f64, rate as f64))
                })
                .unwrap_or((0.0, 0.0));
            q.push(a);
            qd.push(r);
        }
        (q, qd)
    }

    /// Bar joint angles \[rad\] (relative, root first).
    pub fn bar_angles(&self) -> Vec<f64> {
        self.bar_joints
            .iter()
            .map(|h| {
                self.physics
                    .multibody_joints
                    .get(*h)
                    .and_then(|(mb, id)| mb.link(id).map(|l| l.joint.coords()[3] as f64))
                    .unwrap_or(0.0)
            })
            .collect()
    }

    /// Velocities of the stations relative to the clamp's rigid motion, in the clamp frame's
    /// normal direction [m/s], and the segments' relative angular rates [rad/s].
    pub fn deflection_rates(&self) -> (Vec<f64>, Vec<f64>) {
        let clamp = self.clamp_pose();
        let (v_clamp, w_clamp) = self.clamp_velocity();
        let (s, c) = clamp.angle.sin_cos();
        let mut wd = Vec::with_capacity(self.segments.len() + 1);
        let mut sd = Vec::with_capacity(self.segments.len() + 1);
        let mut push = |h: RigidBodyHandle, local: f64| {
            let pose = self.body_planar(h);
            let p = pose.to_world(&Vector2::new(local, 0.0));
            let (v, w) = self.body_velocity(h, local);
            let r = p - clamp.position;
            let rel = v - (v_clamp + Vector2::new(-w_clamp * r.y, w_clamp * r.x));
            wd.push(-s * rel.x + c * rel.y);
            sd.push(w - w_clamp);
        };
        for h in &self.segments {
            push(*h, 0.0);
        }
        if let Some(h) = self.segments.last() {
            push(*h, self.segment_length);
        }
        (wd, sd)
    }

    /// Applies `loads` plus the structural damping forces and advances one physics step.
    pub fn step(&mut self, loads: &BarLoads) {
        for (_, b) in self.physics.bodies.iter_mut() {
            b.reset_forces(false);
            b.reset_torques(false);
        }
        // Mass-proportional damping about the clamp's rigid motion.
        let clamp = self.clamp_pose();
        let (v_clamp, w_clamp) = self.clamp_velocity();
        let mut damping: Vec<(RigidBodyHandle, Vector2<f64>, Vector2<f64>, f64)> = Vec::new();
        let alpha = self.alpha;
        if alpha > 0.0 {
            for (h, com, mass, inertia) in self.mass_bodies() {
                let pose = self.body_planar(h);
                let p = pose.to_world(&Vector2::new(com, 0.0));
                let (v, w) = self.body_velocity(h, com);
                let r = p - clamp.position;
                let rel = v - (v_clamp + Vector2::new(-w_clamp * r.y, w_clamp * r.x));
                damping.push((h, p, -alpha * mass * rel, -alpha * inertia * (w - w_clamp)));
            }
        }
        let bodies = &mut self.physics.bodies;
        for (h, p, f, t) in damping {
            if let Some(b) = bodies.get_mut(h) {
                b.add_force_at_point(
                    RVec::new(f.x as f32, 0.0, f.y as f32),
                    RVec::new(p.x as f32, 0.0, p.y as f32),
                    false,
                );
                b.add_torque(RVec::new(0.0, -(t as f32), 0.0), false);
            }
        }
        // Module forces in the module frame.
        for (k, forces) in loads.module_forces.iter().enumerate() {
            let Some(h) = self.module_bodies.get(k).copied() else {
                continue;
            };
            let Some(b) = bodies.get_mut(h) else {
                continue;
            };
            let pose = b.position();
            let rot = from_rapier_rotation(pose.rotation);
            let origin = from_rapier_vector(pose.translation);
            for (f, r) in forces {
                let fw = rot * f;
                let pw = origin + rot * r;
                b.add_force_at_point(to_rapier_vector(&fw), to_rapier_vector(&pw), false);
            }
        }
        // External point forces.
        for (x, f) in &loads.point_forces {
            let s = ((x / self.segment_length).floor().max(0.0) as usize)
                .min(self.segments.len().saturating_sub(1));
            let Some(h) = self.segments.get(s).copied() else {
                continue;
            };
            let local = x - s as f64 * self.segment_length;
            let p = {
                let pose = planar_from(bodies, h);
                pose.to_world(&Vector2::new(local, 0.0))
            };
            if let Some(b) = bodies.get_mut(h) {
                b.add_force_at_point(
                    RVec::new(f.x as f32, 0.0, f.y as f32),
                    RVec::new(p.x as f32, 0.0, p.y as f32),
                    false,
                );
            }
        }
        // Arm joint torques: +τ about −y on the child link, −τ on the parent.
        for (j, tau) in loads.arm_torques.iter().enumerate() {
            let t = RVec::new(0.0, -(*tau as f32), 0.0);
            if let Some(b) = self.arm_links.get(j).and_then(|h| bodies.get_mut(*h)) {
                b.add_torque(t, false);
            }
            if j > 0 {
                if let Some(b) = self.arm_links.get(j - 1).and_then(|h| bodies.get_mut(*h)) {
                    b.add_torque(-t, false);
                }
            }
        }
        self.physics.step();
    }

    /// Every massive body of the bar: segments, then modules, as (handle, CoG offset along the
    /// body's x axis \[m\], mass \[kg\], planar inertia about the CoG [kg m²]).
    fn mass_bodies(&self) -> impl Iterator<Item = (RigidBodyHandle, f64, f64, f64)> + '_ {
        let half = self.segment_length / 2.0;
        self.segments
            .iter()
            .map(move |h| (*h, half, self.segment_mass, self.segment_inertia))
            .chain(
                self.module_bodies
                    .iter()
                    .zip(self.modules.iter())
                    .map(|(h, m)| (*h, 0.0, m.mass, m.inertia)),
            )
    }

    /// Mechanical energy of the bar and modules \[J\]: kinetic ½mv² + ½Iω² of every body (world
    /// velocities), elastic ½k_jθ_j² of the joint springs, and gravity m g z.
    pub fn mechanical_energy(&self) -> f64 {
        let mut e = 0.0;
        for (h, com, mass, inertia) in self.mass_bodies() {
            let p = self.body_planar(h).to_world(&Vector2::new(com, 0.0));
            let (v, w) = self.body_velocity(h, com);
            e += 0.5 * mass * v.norm_squared() + 0.5 * inertia * w * w + mass * self.gravity * p.y;
        }
        for (k, theta) in self.stiffness.iter().zip(self.bar_angles().iter()) {
            e += 0.5 * k * theta * theta;
        }
        e
    }

    /// 3D pose of module k (for logs).
    pub fn module_isometry(&self, k: usize) -> Option<Isometry3<f64>> {
        self.module_pose(k).map(|p| planar_isometry(&p))
    }

    /// World points of the arm: base, each joint, the end-effector (x, z) \[m\].
    pub fn arm_points(&self) -> Vec<Vector2<f64>> {
        let mut pts = vec![self.body_planar(self.base).position];
        if let Some(a) = &self.arm {
            for (h, link) in self.arm_links.iter().zip(a.links.iter()) {
                pts.push(
                    self.body_planar(*h)
                        .to_world(&Vector2::new(link.length, 0.0)),
                );
            }
        }
        pts
    }

    /// Total mechanical state is finite (no NaN in any body pose or velocity).
    pub fn is_finite(&self) -> bool {
        self.physics.bodies.iter().all(|(_, b)| {
            let p = b.position();
            from_rapier_vector(p.translation)
                .iter()
                .all(|v| v.is_finite())
                && from_rapier_vector(b.linvel()).iter().all(|v| v.is_finite())
        })
    }
}

fn planar_from(bodies: &rapier3d::dynamics::RigidBodySet, h: RigidBodyHandle) -> PlanarPose {
    bodies
        .get(h)
        .map(|b| {
            let p = b.position();
            planar_of(&Isometry3::from_parts(
                Translation3::from(from_rapier_vector(p.translation)),
                from_rapier_rotation(p.rotation),
            ))
        })
        .unwrap_or(PlanarPose {
            position: Vector2::zeros(),
            angle: 0.0,
        })
}
