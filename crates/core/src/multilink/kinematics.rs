//! Forward kinematics of the multilink robot (DRAGON paper, Sec. 2.1 and App. B): the CoG frame,
//! total mass, composite inertia I_Σ(q, φ, θ) (eq. 127), link and gimbal rotations, rotor
//! positions p_Fi, thrust directions u_i and torques v_i (eq. 1–2), and the analytic derivatives
//! of the CoG and of p_Fi with respect to the gimbal angles (the CoG moves with φ, θ because the
//! gimbal modules have mass; p_Fi moves with φ because of the {G}→{F} offset).
//!
//! The CoG frame `{CoG}` has its origin at the composite CoG and the axes of the base link
//! (`RobotParams::base_link`, by default the root link 1).

use nalgebra::{Matrix3, Vector3};

use super::joints::JointAngles;
use super::params::RobotParams;
use crate::math::axis_rotation;
use crate::Error;

/// Everything the controller and the allocator need to know about one pose (q, φ, θ).
/// All vectors and rotations are expressed in `{CoG}` unless a field says otherwise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kinematics<const N: usize> {
    /// Total mass m_Σ \[kg\].
    pub total_mass: f64,
    /// Composite CoG in the root link frame `{L_1}` \[m\].
    pub cog_in_root: Vector3<f64>,
    /// `{L_1}R_{CoG}`: orientation of the CoG frame in the root link frame.
    pub cog_rotation_in_root: Matrix3<f64>,
    /// Composite inertia I_Σ about the CoG in CoG axes [kg m²] (eq. 127).
    pub inertia: Matrix3<f64>,
    /// `{CoG}R_{L_i}`.
    pub link_rotations: [Matrix3<f64>; N],
    /// Origin of `{L_i}` \[m\].
    pub link_origins: [Vector3<f64>; N],
    /// `{CoG}R_{G_i}(φ_i)`: gimbal roll frames.
    pub gimbal_rotations: [Matrix3<f64>; N],
    /// `{CoG}R_{F_i}(φ_i, θ_i)`: thrust frames.
    pub rotor_rotations: [Matrix3<f64>; N],
    /// `{CoG}p_{F_i}`: thrust application points relative to the CoG \[m\].
    pub rotor_positions: [Vector3<f64>; N],
    /// Unit thrust directions u_i (eq. 1).
    pub thrust_directions: [Vector3<f64>; N],
    /// Torque per unit thrust v_i = p_Fi × u_i (eq. 2) \[m\].
    pub thrust_torques: [Vector3<f64>; N],
    /// Gimbal roll axes (the link x axes).
    pub roll_axes: [Vector3<f64>; N],
    /// Gimbal pitch axes (the roll frames' y axes).
    pub pitch_axes: [Vector3<f64>; N],
    /// ∂(CoG position)/∂φ_i: velocity of the CoG point per unit φ̇_i [m/rad].
    pub d_cog_d_phi: [Vector3<f64>; N],
    /// ∂(CoG position)/∂θ_i [m/rad].
    pub d_cog_d_theta: [Vector3<f64>; N],
    /// ∂(position of `{F_i}`)/∂φ_i, the motion of the point itself (not relative to the CoG).
    pub d_rotor_d_phi: [Vector3<f64>; N],
    /// Gimbal roll angles φ used \[rad\].
    pub phi: [f64; N],
    /// Gimbal pitch angles θ used \[rad\].
    pub theta: [f64; N],
    /// Joint angles used.
    pub q: JointAngles<N>,
    // q-only part, kept for cheap gimbal updates (root frame).
    fixed_mass_moment: Vector3<f64>,
    fixed_second_moment: Matrix3<f64>,
    root_link_rotations: [Matrix3<f64>; N],
    root_link_origins: [Vector3<f64>; N],
    /// Origins of the gimbal roll frames `{G_i}` (root frame): q only.
    root_roll_origins: [Vector3<f64>; N],
    /// `cog_rotation_in_root` is exactly the identity (base link = root link): then the
    /// root-to-CoG rotations of [`Self::update`] are skipped (they would multiply by 1 and add 0).
    cog_axes_are_root: bool,
    /// sin/cos of `phi`, `theta` as used for the geometry.
    trig: [GimbalTrig; N],
}

/// `(sin φ, cos φ, sin θ, cos θ)` of one rotor's gimbal angles, the only trigonometry the
/// gimbal geometry needs (the rotations `Rx(φ)`, `Ry(θ)` of eq. 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GimbalTrig {
    /// sin φ.
    pub sin_phi: f64,
    /// cos φ.
    pub cos_phi: f64,
    /// sin θ.
    pub sin_theta: f64,
    /// cos θ.
    pub cos_theta: f64,
}

impl GimbalTrig {
    /// sin and cos of `phi` and `theta` \[rad\] through libm.
    pub fn of(phi: f64, theta: f64) -> Self {
        let (sin_phi, cos_phi) = crate::math::libm_sincos(phi);
        let (sin_theta, cos_theta) = crate::math::libm_sincos(theta);
        Self {
            sin_phi,
            cos_phi,
            sin_theta,
            cos_theta,
        }
    }

    /// [`Self::of`] for every rotor.
    pub fn of_all<const N: usize>(phi: &[f64; N], theta: &[f64; N]) -> [Self; N] {
        let mut out = [Self::of(0.0, 0.0); N];
        for ((slot, p), t) in out.iter_mut().zip(phi.iter()).zip(theta.iter()) {
            *slot = Self::of(*p, *t);
        }
        out
    }
}

fn v3(a: &[f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

/// `m (|r|² I − r rᵀ)`: the point-mass inertia of m at r about the origin.
fn point_inertia(mass: f64, r: &Vector3<f64>) -> Matrix3<f64> {
    (Matrix3::identity() * r.norm_squared() - r * r.transpose()) * mass
}

/// Derivative of [`point_inertia`] for a velocity `dr` of the point.
fn point_inertia_derivative(mass: f64, r: &Vector3<f64>, dr: &Vector3<f64>) -> Matrix3<f64> {
    (Matrix3::identity() * (2.0 * r.dot(dr)) - dr * r.transpose() - r * dr.transpose()) * mass
}

/// Root-frame quantities of one gimbal for given (φ, θ).
struct GimbalPose {
    roll_rotation: Matrix3<f64>,
    rotor_rotation: Matrix3<f64>,
    roll_origin: Vector3<f64>,
    rotor_origin: Vector3<f64>,
    roll_cog: Vector3<f64>,
    pitch_cog: Vector3<f64>,
    roll_axis: Vector3<f64>,
    pitch_axis: Vector3<f64>,
}

impl<const N: usize> Kinematics<N> {
    /// Computes the kinematics of `params` at joint angles `q` and gimbal angles `phi`, `theta`.
    ///
    /// Only finiteness is checked here; [`super::model::RobotModel::kinematics`] also checks
    /// joint limits.
    pub fn compute(
        params: &RobotParams<N>,
        q: &JointAngles<N>,
        phi: &[f64; N],
        theta: &[f64; N],
    ) -> Result<Self, Error> {
        crate::error::check_finite("joint pitch angles", &q.pitch)?;
        crate::error::check_finite("joint yaw angles", &q.yaw)?;
        let mut root_link_rotations = [Matrix3::identity(); N];
        let mut root_link_origins = [Vector3::zeros(); N];
        let mut fixed_mass_moment = Vector3::zeros();
        let mut fixed_second_moment = Matrix3::zeros();
        let mut rotation = Matrix3::identity();
        let mut origin = Vector3::zeros();
        for (i, link) in params.links.iter().enumerate() {
            if let (Some(r), Some(o)) =
                (root_link_rotations.get_mut(i), root_link_origins.get_mut(i))
            {
                *r = rotation;
                *o = origin;
            }
            let body = &link.body;
            let r_cog = origin + rotation * body.cog_vector();
            fixed_mass_moment += r_cog * body.mass;
            fixed_second_moment += rotation * body.inertia_matrix() * rotation.transpose()
                + point_inertia(body.mass, &r_cog);
            if i + 1 < N {
                let j = &link.joint;
                let pitch = q.pitch.get(i).copied().unwrap_or(0.0);
                let yaw = q.yaw.get(i).copied().unwrap_or(0.0);
                let inter_rotation = rotation * axis_rotation(&v3(&j.pitch_axis), pitch);
                let inter_origin = origin + rotation * v3(&j.pitch_origin);
                let ij = &j.inter_joint;
                let r_ij = inter_origin + inter_rotation * ij.cog_vector();
                fixed_mass_moment += r_ij * ij.mass;
                fixed_second_moment +=
                    inter_rotation * ij.inertia_matrix() * inter_rotation.transpose()
                        + point_inertia(ij.mass, &r_ij);
                origin = inter_origin + inter_rotation * v3(&j.yaw_origin);
                rotation = inter_rotation * axis_rotation(&v3(&j.yaw_axis), yaw);
            }
        }
        let mut kin = Self {
            total_mass: params.total_mass(),
            cog_in_root: Vector3::zeros(),
            cog_rotation_in_root: Matrix3::identity(),
            inertia: Matrix3::zeros(),
            link_rotations: [Matrix3::identity(); N],
            link_origins: [Vector3::zeros(); N],
            gimbal_rotations: [Matrix3::identity(); N],
            rotor_rotations: [Matrix3::identity(); N],
            rotor_positions: [Vector3::zeros(); N],
            thrust_directions: [Vector3::z(); N],
            thrust_torques: [Vector3::zeros(); N],
            roll_axes: [Vector3::x(); N],
            pitch_axes: [Vector3::y(); N],
            d_cog_d_phi: [Vector3::zeros(); N],
            d_cog_d_theta: [Vector3::zeros(); N],
            d_rotor_d_phi: [Vector3::zeros(); N],
            phi: [0.0; N],
            theta: [0.0; N],
            q: *q,
            fixed_mass_moment,
            fixed_second_moment,
            root_link_rotations,
            root_link_origins,
            root_roll_origins: [Vector3::zeros(); N],
            cog_axes_are_root: false,
            trig: [GimbalTrig::of(0.0, 0.0); N],
        };
        kin.cog_rotation_in_root = root_link_rotations
            .get(params.base_link)
            .copied()
            .unwrap_or_else(Matrix3::identity);
        kin.cog_axes_are_root = kin.cog_rotation_in_root == Matrix3::identity();
        // The roll frames' origins depend on q only (as in `gimbal_pose`).
        for ((o, link), (rl, ol)) in kin
            .root_roll_origins
            .iter_mut()
            .zip(params.links.iter())
            .zip(root_link_rotations.iter().zip(root_link_origins.iter()))
        {
            *o = ol + rl * v3(&link.gimbal.roll_origin);
        }
        // `{CoG}R_{L_i}` and the roll axes (the links' x axes) depend on q only: computed
        // here, not in every gimbal update.
        let rbt = kin.cog_rotation_in_root.transpose();
        for ((r, axis), rl) in kin
            .link_rotations
            .iter_mut()
            .zip(kin.roll_axes.iter_mut())
            .zip(root_link_rotations.iter())
        {
            *r = rbt * rl;
            let a = rl.column(0).into_owned();
            *axis = if kin.cog_axes_are_root { a } else { rbt * a };
        }
        kin.update_gimbals(params, phi, theta)?;
        Ok(kin)
    }

    fn gimbal_pose(
        &self,
        params: &RobotParams<N>,
        i: usize,
        trig: &GimbalTrig,
    ) -> Option<GimbalPose> {
        let link = params.links.get(i)?;
        let rl = self.root_link_rotations.get(i)?;
        let ol = self.root_link_origins.get(i)?;
        let g = &link.gimbal;
        let roll_rotation = times_rot_x(rl, trig.sin_phi, trig.cos_phi);
        let rotor_rotation = times_rot_y(&roll_rotation, trig.sin_theta, trig.cos_theta);
        let roll_origin = ol + rl * v3(&g.roll_origin);
        // R (0, 0, d) = d R e_z: the products with the zeros are not formed.
        let rotor_origin = roll_origin + roll_rotation.column(2) * g.pitch_offset;
        Some(GimbalPose {
            roll_cog: roll_origin + roll_rotation * g.roll_module.cog_vector(),
            pitch_cog: rotor_origin + rotor_rotation * g.pitch_module.cog_vector(),
            roll_axis: rl.column(0).into_owned(),
            pitch_axis: roll_rotation.column(1).into_owned(),
            roll_rotation,
            rotor_rotation,
            roll_origin,
            rotor_origin,
        })
    }

    /// Recomputes every gimbal-dependent quantity for new `phi`, `theta` at the same q
    /// (the q-dependent part is reused), including the composite inertia I_Σ (eq. 127).
    pub fn update_gimbals(
        &mut self,
        params: &RobotParams<N>,
        phi: &[f64; N],
        theta: &[f64; N],
    ) -> Result<(), Error> {
        self.set_angles(phi, theta, &GimbalTrig::of_all(phi, theta))?;
        self.update(params, true)
    }

    /// [`Self::update_gimbals`] without the composite inertia: the CoG, rotations, rotor
    /// positions, u_i, v_i (eq. 1–2) and the derivatives of eq. 56–59 are updated, `inertia`
    /// keeps its previous value. The allocation iterations call this: they need the geometry
    /// of every trial (φ, θ) but never I_Σ.
    pub fn update_gimbal_geometry(
        &mut self,
        params: &RobotParams<N>,
        phi: &[f64; N],
        theta: &[f64; N],
    ) -> Result<(), Error> {
        self.set_angles(phi, theta, &GimbalTrig::of_all(phi, theta))?;
        self.update(params, false)
    }

    /// Stores the angles (after checking them: on an error nothing changes).
    fn set_angles(
        &mut self,
        phi: &[f64; N],
        theta: &[f64; N],
        trig: &[GimbalTrig; N],
    ) -> Result<(), Error> {
        crate::error::check_finite("gimbal roll angles phi", phi)?;
        crate::error::check_finite("gimbal pitch angles theta", theta)?;
        self.phi = *phi;
        self.theta = *theta;
        self.trig = *trig;
        Ok(())
    }

    /// The stored gimbal angles φ, θ, for a caller that has moved the geometry with
    /// [`Self::gimbal_trig_mut`] and [`Self::update_gimbal_geometry_from_trig`] and now writes
    /// the angles of those sines and cosines (the allocation, when a solve ends).
    pub(crate) fn gimbal_angles_mut(&mut self) -> (&mut [f64; N], &mut [f64; N]) {
        (&mut self.phi, &mut self.theta)
    }

    /// The sines and cosines of the gimbal angles that the geometry uses, for a caller that
    /// writes new ones in place and then calls [`Self::update_gimbal_geometry_from_trig`]: the
    /// allocation iterations, which have them from the vectored forces (eq. 51–53) without
    /// any trigonometric call. Until that caller writes the matching angles
    /// ([`Self::gimbal_angles_mut`]), `phi` and `theta` are those of an earlier pose.
    pub(crate) fn gimbal_trig_mut(&mut self) -> &mut [GimbalTrig; N] {
        &mut self.trig
    }

    /// [`Self::update_gimbal_geometry`] from the stored sines and cosines
    /// ([`Self::gimbal_trig_mut`]); `phi` and `theta` are not read. Non-finite sines or
    /// cosines end in the geometry's own check (an error, nothing half-valid returned).
    pub(crate) fn update_gimbal_geometry_from_trig(
        &mut self,
        params: &RobotParams<N>,
    ) -> Result<(), Error> {
        self.update(params, false)
    }

    /// sin/cos of the gimbal angles of this pose, as the geometry used them.
    pub fn gimbal_trig(&self) -> &[GimbalTrig; N] {
        &self.trig
    }

    /// The gimbal part of the kinematics for the stored angles (`self.phi`, `self.theta`,
    /// `self.trig`, already checked finite).
    fn update(&mut self, params: &RobotParams<N>, with_inertia: bool) -> Result<(), Error> {
        let total_mass = self.total_mass;
        if !(total_mass.is_finite() && total_mass > 0.0) {
            return Err(Error::InvalidParameter {
                what: "total mass must be > 0",
                index: 0,
                value: total_mass,
            });
        }
        let mut mass_moment = self.fixed_mass_moment;
        let mut second_moment = self.fixed_second_moment;
        let rb = self.cog_rotation_in_root;
        let rbt = rb.transpose();
        let same_axes = self.cog_axes_are_root;
        // Everything but p_Fi (and v_i) is independent of the CoG: written in the first pass,
        // which also sums the mass moments; p_Fi follows once the CoG is known. The first pass
        // writes root-frame values straight into the arrays (no temporaries to copy); they are
        // turned into CoG axes afterwards when the two differ.
        // `rotor_positions` holds the root-frame rotor origins until the CoG is known.
        // `0..N`: every index is in range of the `[_; N]` arrays, so their checks fold away.
        for i in 0..N {
            let (
                Some(tr),
                Some(link),
                Some(rl),
                Some(&roll_origin),
                Some(origin_slot),
                Some(roll_rotation),
                Some(rotor_rotation),
            ) = (
                self.trig.get(i),
                params.links.get(i),
                self.root_link_rotations.get(i),
                self.root_roll_origins.get(i),
                self.rotor_positions.get_mut(i),
                self.gimbal_rotations.get_mut(i),
                self.rotor_rotations.get_mut(i),
            )
            else {
                continue;
            };
            let g = &link.gimbal;
            // The gimbal pose of `gimbal_pose`, term by term.
            *roll_rotation = times_rot_x(rl, tr.sin_phi, tr.cos_phi);
            *rotor_rotation = times_rot_y(roll_rotation, tr.sin_theta, tr.cos_theta);
            let rotor_origin = roll_origin + roll_rotation.column(2) * g.pitch_offset;
            let roll_cog = roll_origin + *roll_rotation * g.roll_module.cog_vector();
            let pitch_cog = rotor_origin + *rotor_rotation * g.pitch_module.cog_vector();
            mass_moment += roll_cog * g.roll_module.mass + pitch_cog * g.pitch_module.mass;
            if with_inertia {
                second_moment +=
                    *roll_rotation * g.roll_module.inertia_matrix() * roll_rotation.transpose()
                        + point_inertia(g.roll_module.mass, &roll_cog)
                        + *rotor_rotation
                            * g.pitch_module.inertia_matrix()
                            * rotor_rotation.transpose()
                        + point_inertia(g.pitch_module.mass, &pitch_cog);
            }
            *origin_slot = rotor_origin;
            let a = rl.column(0);
            let b = roll_rotation.column(1);
            if let (
                Some(u),
                Some(pitch_axis),
                Some(d_cog_phi),
                Some(d_cog_theta),
                Some(d_rotor_phi),
            ) = (
                self.thrust_directions.get_mut(i),
                self.pitch_axes.get_mut(i),
                self.d_cog_d_phi.get_mut(i),
                self.d_cog_d_theta.get_mut(i),
                self.d_rotor_d_phi.get_mut(i),
            ) {
                *u = rotor_rotation.column(2).into_owned();
                *pitch_axis = b.into_owned();
                let d_roll_cog = a.cross(&(roll_cog - roll_origin));
                let d_pitch_cog_phi = a.cross(&(pitch_cog - roll_origin));
                let d_pitch_cog_theta = b.cross(&(pitch_cog - rotor_origin));
                *d_cog_phi = (d_roll_cog * g.roll_module.mass
                    + d_pitch_cog_phi * g.pitch_module.mass)
                    / total_mass;
                *d_cog_theta = d_pitch_cog_theta * (g.pitch_module.mass / total_mass);
                *d_rotor_phi = a.cross(&(rotor_origin - roll_origin));
            }
        }
        // Root axes → CoG axes (nothing to do when they are the same axes).
        if !same_axes {
            for r in self
                .gimbal_rotations
                .iter_mut()
                .chain(self.rotor_rotations.iter_mut())
            {
                *r = rbt * *r;
            }
            for v in self
                .thrust_directions
                .iter_mut()
                .chain(self.pitch_axes.iter_mut())
                .chain(self.d_cog_d_phi.iter_mut())
                .chain(self.d_cog_d_theta.iter_mut())
                .chain(self.d_rotor_d_phi.iter_mut())
            {
                *v = rbt * *v;
            }
        }
        let v = |x: Vector3<f64>| if same_axes { x } else { rbt * x };
        let cog = mass_moment / total_mass;
        self.cog_in_root = cog;
        if with_inertia {
            let inertia_root = second_moment - point_inertia(total_mass, &cog);
            let inertia = if same_axes {
                inertia_root
            } else {
                rbt * inertia_root * rb
            };
            // Stored only when finite, so the geometry-only updates, which keep it, need not
            // check it again.
            if !inertia.iter().all(|v| v.is_finite()) {
                return Err(Error::NumericalFailure {
                    what: "forward kinematics",
                });
            }
            self.inertia = inertia;
        }
        for (o, ol) in self
            .link_origins
            .iter_mut()
            .zip(self.root_link_origins.iter())
        {
            *o = v(ol - cog);
        }
        for ((p_slot, t_slot), u) in self
            .rotor_positions
            .iter_mut()
            .zip(self.thrust_torques.iter_mut())
            .zip(self.thrust_directions.iter())
        {
            // The root-frame rotor origin of the first pass.
            let p = v(*p_slot - cog);
            *p_slot = p;
            *t_slot = p.cross(u);
        }
        if !cog.iter().all(|v| v.is_finite()) {
            return Err(Error::NumericalFailure {
                what: "forward kinematics",
            });
        }
        Ok(())
    }

    /// ∂I_Σ/∂φ_i and ∂I_Σ/∂θ_i in CoG axes (eq. 127 differentiated; the parallel-axis terms of
    /// the CoG shift cancel because Σ m_s p_s = 0). Not used on the hot path.
    pub fn inertia_derivatives(
        &self,
        params: &RobotParams<N>,
    ) -> ([Matrix3<f64>; N], [Matrix3<f64>; N]) {
        let mut d_phi = [Matrix3::zeros(); N];
        let mut d_theta = [Matrix3::zeros(); N];
        let rb = self.cog_rotation_in_root;
        let rbt = rb.transpose();
        let cog = self.cog_in_root;
        for i in 0..N {
            let (Some(&p), Some(&t), Some(link)) =
                (self.phi.get(i), self.theta.get(i), params.links.get(i))
            else {
                continue;
            };
            let Some(pose) = self.gimbal_pose(params, i, &GimbalTrig::of(p, t)) else {
                continue;
            };
            let g = &link.gimbal;
            let a = crate::math::skew(&pose.roll_axis);
            let b = crate::math::skew(&pose.pitch_axis);
            let roll_i = pose.roll_rotation
                * g.roll_module.inertia_matrix()
                * pose.roll_rotation.transpose();
            let pitch_i = pose.rotor_rotation
                * g.pitch_module.inertia_matrix()
                * pose.rotor_rotation.transpose();
            let rc = pose.roll_cog - cog;
            let pc = pose.pitch_cog - cog;
            let d_rc_phi = pose.roll_axis.cross(&(pose.roll_cog - pose.roll_origin));
            let d_pc_phi = pose.roll_axis.cross(&(pose.pitch_cog - pose.roll_origin));
            let d_pc_theta = pose.pitch_axis.cross(&(pose.pitch_cog - pose.rotor_origin));
            let dphi = a * roll_i - roll_i * a + a * pitch_i - pitch_i * a
                + point_inertia_derivative(g.roll_module.mass, &rc, &d_rc_phi)
                + point_inertia_derivative(g.pitch_module.mass, &pc, &d_pc_phi);
            let dtheta = b * pitch_i - pitch_i * b
                + point_inertia_derivative(g.pitch_module.mass, &pc, &d_pc_theta);
            set(&mut d_phi, i, rbt * dphi * rb);
            set(&mut d_theta, i, rbt * dtheta * rb);
        }
        (d_phi, d_theta)
    }

    /// World position of the CoG for a root link at `root_position` with attitude `root_rotation`.
    pub fn cog_position_in_world(
        &self,
        root_position: &Vector3<f64>,
        root_rotation: &Matrix3<f64>,
    ) -> Vector3<f64> {
        root_position + root_rotation * self.cog_in_root
    }

    /// `{W}R_{CoG}` for a root link attitude `{W}R_{L_1}`.
    pub fn cog_attitude_in_world(&self, root_rotation: &Matrix3<f64>) -> Matrix3<f64> {
        root_rotation * self.cog_rotation_in_root
    }
}

/// `r Rx(φ)` (s = sin φ, c = cos φ) column by column (the first column is r's own; the products with Rx's zeros
/// are not formed). Written entry by entry (no array of columns to copy).
fn times_rot_x(r: &Matrix3<f64>, s: f64, c: f64) -> Matrix3<f64> {
    let (c0, c1, c2) = (r.column(0), r.column(1), r.column(2));
    Matrix3::new(
        c0.x,
        c1.x * c + c2.x * s,
        c1.x * (-s) + c2.x * c,
        c0.y,
        c1.y * c + c2.y * s,
        c1.y * (-s) + c2.y * c,
        c0.z,
        c1.z * c + c2.z * s,
        c1.z * (-s) + c2.z * c,
    )
}

/// `r Ry(θ)` (s = sin θ, c = cos θ) column by column (the second column is r's own).
fn times_rot_y(r: &Matrix3<f64>, s: f64, c: f64) -> Matrix3<f64> {
    let (c0, c1, c2) = (r.column(0), r.column(1), r.column(2));
    Matrix3::new(
        c0.x * c + c2.x * (-s),
        c1.x,
        c0.x * s + c2.x * c,
        c0.y * c + c2.y * (-s),
        c1.y,
        c0.y * s + c2.y * c,
        c0.z * c + c2.z * (-s),
        c1.z,
        c0.z * s + c2.z * c,
    )
}

fn set<T: Copy, const N: usize>(array: &mut [T; N], i: usize, value: T) {
    if let Some(slot) = array.get_mut(i) {
        *slot = value;
    }
}
