//! Contacts: the sponge-ball end-effectors, free objects held by a hand, supports with friction, and the forces between them (DRAGON Sec. 5.1).

use super::*;

/// Collision group of the end-effector balls (they touch only [`OBJECT_GROUP`] bodies).
pub(super) const END_EFFECTOR_GROUP: rapier3d::geometry::Group = rapier3d::geometry::Group::GROUP_1;

/// Collision group of free objects (they touch only the end-effectors).
pub(super) const OBJECT_GROUP: rapier3d::geometry::Group = rapier3d::geometry::Group::GROUP_2;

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
    pub(super) body: RigidBodyHandle,
    pub(super) collider: rapier3d::geometry::ColliderHandle,
}

/// The two end-effector sponges (one, two or four balls each): on the tip of link 1 and on the tip
/// of link N.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EndEffectors {
    /// Per end-effector its ball colliders (the first `balls` are used).
    pub(super) colliders: [[rapier3d::geometry::ColliderHandle; 4]; 2],
    /// Balls per end-effector (1 without spread, 2, or 4 with
    /// [`ContactSettings::lateral_half_spread`]).
    pub(super) balls: usize,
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
    pub(super) fn apply_hand(&mut self) {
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
pub(super) const SUPPORT_GROUP: rapier3d::geometry::Group = rapier3d::geometry::Group::GROUP_3;

/// A fixed support in the world (e.g. the frame a hatch plate rests on).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SupportHandle {
    pub(super) collider: rapier3d::geometry::ColliderHandle,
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
