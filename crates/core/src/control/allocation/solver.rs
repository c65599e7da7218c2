//! Minimum-norm allocation in the space of vectored forces (DRAGON paper, eq. 45–53 and 62–69,
//! solved to the constrained minimum).
//!
//! Variables: the vectored force `{L_i}f_i` of every rotor (eq. 46; `‖f_i‖ = λ_i`, so
//! `Σ‖f_i‖² = ‖λ‖²`). A rotor is either *free* (λ, φ, θ all follow f_i through eq. 51–53) or has
//! its roll angle *fixed* (f_i stays in the roll frame's x–z plane, eq. 65–69). The constraint
//! `c(F) = Q(θ, φ) λ = w` is nonlinear because p_Fi and the CoG move with φ, θ.
//!
//! Each iteration minimises `‖F − F_ref‖²` subject to the constraint linearised at the current
//! F with its exact Jacobian `A = ∂c/∂F` (built from J_w of eq. 56–59 by the chain rule
//! through eq. 51–53):
//! `F⁺ = F_ref + Aᵀ (A Aᵀ)⁻¹ (ε + A (F − F_ref))`. The first step, taken with the Jacobian of the
//! fixed geometry, is exactly the closed form of eq. 50 (eq. 65 for fixed rolls). At a fixed
//! point `F − F_ref = Aᵀ μ` and `c(F) = w`: the KKT conditions of eq. 45 (with the internal
//! wrench of eq. 73–74 as `F_ref`). Everything is a sum of per-rotor 6×3 blocks, so only 6×6
//! systems are solved.

use nalgebra::{Matrix6x3, Vector3, Vector6};

use crate::math::rot_x;
use crate::multilink::kinematics::{GimbalTrig, Kinematics};
use crate::multilink::params::RobotParams;
use crate::multilink::wrench::{achieved_wrench, stack, vectored_force_to_thrust};
use crate::Error;

/// How one rotor may move in a solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RotorFreedom {
    /// λ, φ, θ all free.
    Free,
    /// φ fixed at the given angle \[rad\]; λ and θ free (eq. 62–69).
    FixedRoll(f64),
    /// The rotor is out (failed or switched off): its columns of A are zero, so its force
    /// stays at its reference F_ref,i (give a zero reference for no force, as the allocator
    /// does), and its gimbal angles stay where they are. The others meet the wrench alone
    /// (N − 1 rotors: 3 (N − 1) coordinates with φ free, 2 (N − 1) with φ fixed; the allocator
    /// uses only the former while a rotor is out, see `Allocator::set_rotors_out`).
    Off,
}

/// Outcome of one minimum-norm solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolveInfo {
    /// Iterations taken (the closed form counts as the first).
    pub iterations: usize,
    /// ‖w − Q(θ, φ) λ‖ at the end.
    pub residual: f64,
    /// Stationarity ‖(F − F_ref) − Aᵀμ‖ / max(‖F‖, 1) at the end (KKT of eq. 45), with μ the
    /// least-squares multiplier, or the last step's μ when that already meets the tolerance
    /// (then this is an upper bound of the least-squares value, found without factorising).
    pub kkt_residual: f64,
    /// Whether both tolerances were met.
    pub converged: bool,
    /// Whether a Gram matrix was rank-deficient (the wrench is not reachable exactly).
    pub rank_deficient: bool,
}

/// Settings of a solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolveSettings {
    /// Wrench residual tolerance ‖ε‖ (N, N m mixed) — default 1e-6 (Sec. 3.3.1: ‖ε‖ ~ 1e-6).
    pub residual_tolerance: f64,
    /// KKT stationarity tolerance (relative) — default 1e-6.
    pub kkt_tolerance: f64,
    /// Iteration cap — default 50.
    pub max_iterations: usize,
}

impl Default for SolveSettings {
    fn default() -> Self {
        Self {
            residual_tolerance: 1e-6,
            kkt_tolerance: 1e-6,
            max_iterations: 50,
        }
    }
}

/// A rotor's freedom with the sine and cosine of a fixed roll computed once per solve (the
/// same libm values [`rot_x`] would compute at every use).
#[derive(Debug, Clone, Copy)]
enum Dof {
    Free,
    FixedRoll { phi: f64, sin: f64, cos: f64 },
    Off,
}

impl Dof {
    fn of(freedom: RotorFreedom) -> Self {
        match freedom {
            RotorFreedom::Free => Dof::Free,
            RotorFreedom::FixedRoll(phi) => {
                let (sin, cos) = crate::math::libm_sincos(phi);
                Dof::FixedRoll { phi, sin, cos }
            }
            RotorFreedom::Off => Dof::Off,
        }
    }

    fn all<const N: usize>(freedom: &[RotorFreedom; N]) -> [Self; N] {
        let mut out = [Dof::Free; N];
        for (slot, f) in out.iter_mut().zip(freedom.iter()) {
            *slot = Dof::of(*f);
        }
        out
    }
}

/// A gimbal angle of a trial pose: known, or `atan2(y, x)` not evaluated yet. The iterations
/// need only the sines and cosines of the angles (taken from the forces); the angles
/// themselves are formed once, when the solve ends ([`Pending::write_into`]).
#[derive(Debug, Clone, Copy)]
enum Angle {
    Known(f64),
    Atan2 { y: f64, x: f64 },
}

impl Angle {
    fn value(self) -> f64 {
        match self {
            Angle::Known(v) => v,
            Angle::Atan2 { y, x } => crate::math::atan2(y, x),
        }
    }
}

/// What [`force_to_angles_trig`] gives for one rotor.
struct RotorAngles {
    /// λ = ‖f‖ (eq. 51).
    lambda: f64,
    /// ρ = √(f_y² + f_z²) of a free rotor (0 otherwise), for [`thrust_gradients_from`].
    rho: f64,
    phi: Angle,
    theta: Angle,
    trig: GimbalTrig,
}

/// (λ, φ, θ) of a vectored force under the rotor's freedom (eq. 51–53, or eq. 66–67 with φ
/// fixed) together with sin/cos of φ and θ, from the force's components instead of sin/cos
/// of the angles: with ρ = √(f_y² + f_z²), sin φ = −f_y/ρ, cos φ = f_z/ρ, θ = atan2(f_x, ρ),
/// sin θ = f_x/λ, cos θ = ρ/λ (the same angles as [`force_to_angles`] up to round-off). Where
/// the spherical map is singular (ρ = 0) the angles of [`force_to_angles`] and libm sin/cos.
/// The `atan2` of the angles is left to the end of the solve ([`Angle::Atan2`]).
#[inline(always)] // Inlined into the allocation iterations: fewer Cortex-M7 instructions (docs/src/firmware.md).
fn force_to_angles_trig(f: &Vector3<f64>, dof: &Dof) -> RotorAngles {
    match *dof {
        Dof::Free => {
            let lambda = crate::math::norm(f);
            let rho = crate::math::sqrt(f.y * f.y + f.z * f.z);
            if rho > 0.0 && rho.is_finite() && lambda.is_finite() {
                RotorAngles {
                    lambda,
                    rho,
                    phi: Angle::Atan2 { y: -f.y, x: f.z },
                    theta: Angle::Atan2 { y: f.x, x: rho },
                    trig: GimbalTrig {
                        sin_phi: -f.y / rho,
                        cos_phi: f.z / rho,
                        sin_theta: f.x / lambda,
                        cos_theta: rho / lambda,
                    },
                }
            } else {
                let (l, p, t) = vectored_force_to_thrust(f);
                RotorAngles {
                    lambda: l,
                    rho,
                    phi: Angle::Known(p),
                    theta: Angle::Known(t),
                    trig: GimbalTrig::of(p, t),
                }
            }
        }
        Dof::FixedRoll { phi, sin, cos } => {
            // Roll-frame x and z components of f (Rx(φ)ᵀ f).
            let x = f.x;
            let z = -sin * f.y + cos * f.z;
            let r = crate::math::sqrt(x * x + z * z);
            let (theta, sin_theta, cos_theta) = if r > 0.0 && r.is_finite() {
                (Angle::Atan2 { y: x, x: z }, x / r, z / r)
            } else {
                let theta = crate::math::atan2(x, z);
                let (s, c) = crate::math::libm_sincos(theta);
                (Angle::Known(theta), s, c)
            };
            RotorAngles {
                lambda: crate::math::norm(f),
                rho: 0.0,
                phi: Angle::Known(phi),
                theta,
                trig: GimbalTrig {
                    sin_phi: sin,
                    cos_phi: cos,
                    sin_theta,
                    cos_theta,
                },
            }
        }
        // No force: λ = 0, which keeps the rotor's angles (see `apply_from`).
        Dof::Off => RotorAngles {
            lambda: 0.0,
            rho: 0.0,
            phi: Angle::Known(0.0),
            theta: Angle::Known(0.0),
            trig: GimbalTrig::of(0.0, 0.0),
        },
    }
}

/// (λ, φ, θ) of a vectored force under the rotor's freedom (λ = 0 and zero angles for a
/// rotor that is [`RotorFreedom::Off`]).
pub fn force_to_angles(f: &Vector3<f64>, freedom: RotorFreedom) -> (f64, f64, f64) {
    match freedom {
        RotorFreedom::Free => vectored_force_to_thrust(f),
        RotorFreedom::FixedRoll(phi) => {
            let in_roll = rot_x(phi).transpose() * f;
            (
                crate::math::norm(f),
                phi,
                crate::math::atan2(in_roll.x, in_roll.z),
            )
        }
        RotorFreedom::Off => (0.0, 0.0, 0.0),
    }
}

/// λ and ρ of every rotor after [`apply`] (see [`RotorAngles`]).
struct Thrusts<const N: usize> {
    lambda: [f64; N],
    rho: [f64; N],
}

/// The gimbal angles of the trial pose that are not in `kin` yet: per rotor the (φ, θ) of the
/// last force applied to it, `None` where no force has been applied in this solve (then the
/// angles are those `kin` held when the solve began). `kin` holds their sines and cosines.
#[derive(Clone, Copy)]
struct Pending<const N: usize>([Option<(Angle, Angle)>; N]);

impl<const N: usize> Pending<N> {
    /// Evaluates the angles and writes them into `kin` (what every apply wrote before the
    /// `atan2` was deferred: the same numbers).
    fn write_into(&self, kin: &mut Kinematics<N>) {
        let (phi, theta) = kin.gimbal_angles_mut();
        for ((pending, p), t) in self.0.iter().zip(phi.iter_mut()).zip(theta.iter_mut()) {
            if let Some((pa, ta)) = pending {
                *p = pa.value();
                *t = ta.value();
            }
        }
    }
}

/// Applies the angles of `forces` to `kin` (their sines and cosines, [`force_to_angles_trig`]:
/// no sin/cos call; the angles go to `pending`) and returns λ, ρ. A (near) zero force keeps the
/// rotor's current angles.
fn apply<const N: usize>(
    params: &RobotParams<N>,
    kin: &mut Kinematics<N>,
    forces: &[Vector3<f64>; N],
    freedom: &[Dof; N],
    pending: &mut Pending<N>,
) -> Result<Thrusts<N>, Error> {
    apply_from(params, kin, forces, freedom, pending, None)
}

/// The gimbal angles of a pose (still to evaluate) and their sines/cosines: what
/// [`apply_from`] falls back to for a (near) zero force, and all that has to be restored to step
/// back from a trial pose (the geometry follows from the forces, the q-part and I_Σ do not
/// change in a solve).
#[derive(Clone, Copy)]
struct Angles<const N: usize> {
    pending: Pending<N>,
    trig: [GimbalTrig; N],
}

impl<const N: usize> Angles<N> {
    fn of(kin: &Kinematics<N>, pending: &Pending<N>) -> Self {
        Self {
            pending: *pending,
            trig: *kin.gimbal_trig(),
        }
    }

    /// The angles that applying `forces` (every λ > 1e-9) left in a pose: the same values,
    /// because [`force_to_angles_trig`] is a function of the force alone.
    fn applied(forces: &[Vector3<f64>; N], freedom: &[Dof; N]) -> Self {
        let mut out = Self {
            pending: Pending([None; N]),
            trig: [GimbalTrig::of(0.0, 0.0); N],
        };
        for (((p, t), f), dof) in out
            .pending
            .0
            .iter_mut()
            .zip(out.trig.iter_mut())
            .zip(forces.iter())
            .zip(freedom.iter())
        {
            let angles = force_to_angles_trig(f, dof);
            *p = Some((angles.phi, angles.theta));
            *t = angles.trig;
        }
        out
    }
}

/// [`apply`] with the angles kept for (near) zero forces given by the caller (`None`: the
/// angles of the current pose). The sines and cosines are written into `kin` in place.
#[inline(always)] // Inlined into the allocation iterations: fewer Cortex-M7 instructions (docs/src/firmware.md).
fn apply_from<const N: usize>(
    params: &RobotParams<N>,
    kin: &mut Kinematics<N>,
    forces: &[Vector3<f64>; N],
    freedom: &[Dof; N],
    pending: &mut Pending<N>,
    fallback: Option<&Angles<N>>,
) -> Result<Thrusts<N>, Error> {
    let mut out = Thrusts {
        lambda: [0.0; N],
        rho: [0.0; N],
    };
    let trig = kin.gimbal_trig_mut();
    for i in 0..N {
        let (Some(f), Some(fr)) = (forces.get(i), freedom.get(i)) else {
            continue;
        };
        let angles = force_to_angles_trig(f, fr);
        if let (Some(ls), Some(rs), Some(ps), Some(trs)) = (
            out.lambda.get_mut(i),
            out.rho.get_mut(i),
            pending.0.get_mut(i),
            trig.get_mut(i),
        ) {
            *ls = angles.lambda;
            *rs = angles.rho;
            // A (near) zero force keeps the previous angles: eq. 52–53 are undefined there.
            if angles.lambda > 1e-9 {
                *ps = Some((angles.phi, angles.theta));
                *trs = angles.trig;
            } else if let Some(fb) = fallback {
                if let (Some(&fp), Some(&ftr)) = (fb.pending.0.get(i), fb.trig.get(i)) {
                    *ps = fp;
                    *trs = ftr;
                }
            }
        }
    }
    kin.update_gimbal_geometry_from_trig(params)?;
    Ok(out)
}

/// Target wrench at the current geometry: the moment of the external force about the CoG moves
/// with the CoG (Sec. 3.5.1): `w + [0; Δc × f_ex]`, Δc the CoG shift since `cog_reference`.
fn target_at<const N: usize>(
    kin: &Kinematics<N>,
    target: &Vector6<f64>,
    external_force: &Vector3<f64>,
    cog_reference: &Vector3<f64>,
) -> Vector6<f64> {
    let shift = kin.cog_rotation_in_root.transpose() * (kin.cog_in_root - cog_reference);
    target + stack(&Vector3::zeros(), &shift.cross(external_force))
}

/// The wrench residual `ε = w − Q(θ, φ) λ` at the current geometry (the target moved with the
/// CoG, [`target_at`]) and its norm.
fn wrench_residual<const N: usize>(
    kin: &Kinematics<N>,
    target: &Vector6<f64>,
    external_force: &Vector3<f64>,
    cog_reference: &Vector3<f64>,
    thrusts: &Thrusts<N>,
) -> (Vector6<f64>, f64) {
    let w = target_at(kin, target, external_force, cog_reference);
    let epsilon = w - achieved_wrench(kin, &thrusts.lambda);
    (epsilon, crate::math::norm(&epsilon))
}

/// One minimum-norm step: `F⁺ = F_ref + Aᵀ (A Aᵀ)⁻¹ rhs` with `rhs = ε + A (F − F_ref)`
/// (`Aᵀ (A Aᵀ)⁺` when `A Aᵀ` is singular), with the factors in `work`. Returns whether
/// `A Aᵀ` had full rank, and the multiplier μ = (A Aᵀ)⁻¹ rhs of the step (`None` for fewer
/// than six free coordinates), for [`stationary_without_factorising`].
fn min_norm_step<const N: usize>(
    work: &Workspace<N>,
    freedom: &[Dof; N],
    forces: &mut [Vector3<f64>; N],
    reference: &[Vector3<f64>; N],
    residual: &Vector6<f64>,
) -> Result<(bool, Option<Vector6<f64>>), Error> {
    let blocks = &work.blocks;
    let mut rhs = *residual;
    for ((b, f), r) in blocks.iter().zip(forces.iter()).zip(reference.iter()) {
        rhs += b * (f - r);
    }
    if work.reduced {
        let mut step = [Vector3::zeros(); N];
        work.reduced_solve(freedom, &rhs, &mut step)?;
        for ((f, r), d) in forces.iter_mut().zip(reference.iter()).zip(step.iter()) {
            *f = r + d;
        }
        // Fewer than six free coordinates: A Aᵀ is rank-deficient by construction.
        return Ok((false, None));
    }
    let (mu, full_rank) = work.factor.solve(&rhs)?;
    for ((b, f), r) in blocks.iter().zip(forces.iter_mut()).zip(reference.iter()) {
        *f = r + b.transpose() * mu;
    }
    Ok((full_rank, Some(mu)))
}

/// Solves `min ‖F − F_ref‖²` s.t. `Q(θ, φ) λ = w` to the constrained minimum.
///
/// `kin` enters with the geometry of the previous solution (warm start; its gimbal angles are
/// overwritten with the solution's), `forces` receives the vectored forces (link frames),
/// `reference` is F_ref (the internal wrench, eq. 74, or zero; for a rotor with φ fixed its
/// projection into the roll plane is used, which has the same minimiser), `cog_reference` the CoG (root
/// frame) at which `target` was computed. Only the geometry of `kin` is updated
/// ([`Kinematics::update_gimbal_geometry`]); its `inertia` keeps the incoming value.
#[allow(clippy::too_many_arguments)]
pub fn solve_min_norm<const N: usize>(
    params: &RobotParams<N>,
    kin: &mut Kinematics<N>,
    target: &Vector6<f64>,
    external_force: &Vector3<f64>,
    cog_reference: &Vector3<f64>,
    reference: &[Vector3<f64>; N],
    freedom: &[RotorFreedom; N],
    settings: &SolveSettings,
    forces: &mut [Vector3<f64>; N],
) -> Result<SolveInfo, Error> {
    solve_min_norm_from(
        params,
        kin,
        target,
        external_force,
        cog_reference,
        reference,
        freedom,
        settings,
        forces,
        None,
    )
}

/// [`solve_min_norm`], started from the vectored forces `start` (e.g. the previous cycle's
/// solution: a warm start) instead of the closed form of eq. 50 / eq. 65 when `start` is
/// `Some`. For a rotor with a fixed roll the start force is first projected into its roll plane.
/// The iteration and its stopping test are the same, so the result meets the same tolerances
/// (‖ε‖, KKT); it differs from the cold start's by at most about those tolerances (both lie
/// within them of the same constrained minimum).
#[allow(clippy::too_many_arguments)]
pub fn solve_min_norm_from<const N: usize>(
    params: &RobotParams<N>,
    kin: &mut Kinematics<N>,
    target: &Vector6<f64>,
    external_force: &Vector3<f64>,
    cog_reference: &Vector3<f64>,
    reference: &[Vector3<f64>; N],
    freedom: &[RotorFreedom; N],
    settings: &SolveSettings,
    forces: &mut [Vector3<f64>; N],
    start: Option<&[Vector3<f64>; N]>,
) -> Result<SolveInfo, Error> {
    let freedom = &Dof::all(freedom);
    let mut pending = Pending([None; N]);
    let reference = &in_roll_planes(reference, freedom);
    let problem = Problem {
        params,
        target,
        external_force,
        cog_reference,
        reference,
        freedom,
        settings,
    };
    let result = iterate(&problem, kin, forces, start, &mut pending);
    // Whatever the outcome, `kin` ends with the angles of the last forces applied, as the
    // sines and cosines of its geometry are.
    pending.write_into(kin);
    result
}

/// `v` with the force of every rotor whose φ is fixed projected into its roll plane,
/// `f − n (n · f)` with `n = (0, cos φ, sin φ)` the roll frame's y axis (eq. 65–69: such a
/// force has no component along n). The other rotors' forces as they are.
fn in_roll_planes<const N: usize>(v: &[Vector3<f64>; N], freedom: &[Dof; N]) -> [Vector3<f64>; N] {
    let mut out = *v;
    for (f, dof) in out.iter_mut().zip(freedom.iter()) {
        if let Dof::FixedRoll { sin, cos, .. } = *dof {
            let n = Vector3::new(0.0, cos, sin);
            *f -= n * n.dot(f);
        }
    }
    out
}

/// The fixed inputs of one solve.
struct Problem<'a, const N: usize> {
    params: &'a RobotParams<N>,
    target: &'a Vector6<f64>,
    external_force: &'a Vector3<f64>,
    cog_reference: &'a Vector3<f64>,
    reference: &'a [Vector3<f64>; N],
    freedom: &'a [Dof; N],
    settings: &'a SolveSettings,
}

/// The iteration of [`solve_min_norm_from`]; the angles of the trial poses are left in
/// `pending`.
fn iterate<const N: usize>(
    problem: &Problem<'_, N>,
    kin: &mut Kinematics<N>,
    forces: &mut [Vector3<f64>; N],
    start: Option<&[Vector3<f64>; N]>,
    pending: &mut Pending<N>,
) -> Result<SolveInfo, Error> {
    let Problem {
        params,
        target,
        external_force,
        cog_reference,
        reference,
        freedom,
        settings,
    } = *problem;
    // The closed form's blocks are built in the workspace (no zeroed array first); a warm start
    // forms its first blocks in the loop.
    let mut work = if start.is_some() {
        Workspace::new(freedom)
    } else {
        let mut complete = true;
        let blocks = core::array::from_fn(|i| {
            geometric_block(kin, freedom, i).unwrap_or_else(|| {
                complete = false;
                Matrix6x3::zeros()
            })
        });
        if !complete {
            return Err(Error::NumericalFailure {
                what: "allocation blocks",
            });
        }
        Workspace::with_blocks(freedom, blocks)
    };
    let mut rank_deficient = false;
    // μ of the last step taken (see `stationary_without_factorising`).
    let mut multiplier: Option<Vector6<f64>> = None;
    let mut thrusts = if let Some(start) = start {
        for ((f, s), dof) in forces.iter_mut().zip(start.iter()).zip(freedom.iter()) {
            *f = match *dof {
                Dof::Free => *s,
                Dof::FixedRoll { sin, cos, .. } => {
                    let n = Vector3::new(0.0, cos, sin);
                    s - n * n.dot(s)
                }
                Dof::Off => Vector3::zeros(),
            };
        }
        apply(params, kin, forces, freedom, pending)?
    } else {
        // Closed form at the incoming geometry (eq. 50 / eq. 65), its blocks in `work`.
        let w0 = target_at(kin, target, external_force, cog_reference);
        // With F = F_ref as the linearisation point, the step gives
        // F_ref + Q̃ᵀ(Q̃Q̃ᵀ)⁻¹(w − Q̃F_ref).
        let mut start_residual = w0;
        for (b, r) in work.blocks.iter().zip(reference.iter()) {
            start_residual -= b * r;
        }
        *forces = *reference;
        work.factorise(freedom)?;
        let (full_rank, mu) = min_norm_step(&work, freedom, forces, reference, &start_residual)?;
        rank_deficient = !full_rank;
        multiplier = mu;
        apply(params, kin, forces, freedom, pending)?
    };
    let mut info = SolveInfo {
        iterations: 1,
        residual: f64::INFINITY,
        kkt_residual: f64::INFINITY,
        converged: false,
        rank_deficient,
    };
    // Residual and stationarity of the previous iterate. Its stationarity is formed only where a
    // test reads it (`None` until then, see `kkt_needed`).
    let mut previous: (f64, Option<f64>) = (f64::INFINITY, Some(f64::INFINITY));
    // The residual ε of the current point and its norm, once known (the first point's is formed
    // at the top of the loop, every later one's at the end of the iteration that reached it).
    let mut known_residual: Option<(Vector6<f64>, f64)> = None;
    loop {
        let (epsilon, residual) = match known_residual.take() {
            Some(known) => known,
            None => wrench_residual(kin, target, external_force, cog_reference, &thrusts),
        };
        info.residual = residual;
        if !exact_blocks_into(
            kin,
            forces,
            &thrusts,
            freedom,
            external_force,
            &mut work.blocks,
        ) {
            // Singular spherical map (zero thrust or thrust along the roll axis): stop here.
            info.kkt_residual = f64::INFINITY;
            break;
        }
        // Stationary already with the last step's μ (or that μ refined once): then with the
        // least-squares μ too, and no factorisation is needed. The result is the same point;
        // only the reported stationarity is this bound.
        if let (true, Some(mu)) = (info.residual <= settings.residual_tolerance, &multiplier) {
            let tolerance = settings.kkt_tolerance;
            if let Some(bound) =
                stationary_without_factorising(&work, forces, reference, mu, tolerance)?
            {
                info.kkt_residual = bound;
                info.converged = true;
                break;
            }
        }
        // One factorisation of A Aᵀ serves the KKT test and the step.
        work.factorise(freedom)?;
        // The stationarity decides nothing while the residual misses its tolerance, the cap is
        // not reached and the residual has not stalled: it is then not formed (nor reported:
        // a later iteration overwrites it). Where the stall test below reads the previous
        // iterate's, that one was formed at the end of the last iteration. Skipping it changes
        // no result while the sums stay far from f64 overflow: its solve fails only for a
        // non-finite right-hand side or solution, and then the step's does too (the same
        // error). Near overflow an error can come later, differ, or not come at all.
        let residual_stalled = residual_stalls(previous.0, info.residual);
        let kkt_needed = info.residual <= settings.residual_tolerance
            || info.iterations >= settings.max_iterations
            || residual_stalled;
        info.kkt_residual = if kkt_needed {
            kkt_residual(&work, freedom, forces, reference)?
        } else {
            f64::INFINITY
        };
        if info.residual <= settings.residual_tolerance
            && info.kkt_residual <= settings.kkt_tolerance
        {
            info.converged = true;
            break;
        }
        if info.iterations >= settings.max_iterations {
            break;
        }
        // A wrench that cannot be met (rank-deficient blocks, e.g. two links with φ fixed)
        // stalls at its least-squares point: stop when neither measure moves any more.
        let stalled = residual_stalled
            && previous.1.is_some_and(|p| {
                (p - info.kkt_residual).abs() <= 1e-12 * (1.0 + info.kkt_residual)
            });
        if stalled {
            break;
        }
        previous = (info.residual, kkt_needed.then_some(info.kkt_residual));
        let previous_forces = *forces;
        // Stepping back only needs the angles: the geometry follows from the forces. When
        // every λ > 1e-9 they are those of `previous_forces` (`Angles::applied`), formed only
        // if the line search steps back; otherwise (a rotor at zero thrust keeps older angles)
        // they are copied now.
        let all_thrusting = thrusts.lambda.iter().all(|&l| l > 1e-9);
        let mut previous_angles = (!all_thrusting).then(|| Angles::of(kin, pending));
        let (full_rank, mu) = min_norm_step(&work, freedom, forces, reference, &epsilon)?;
        rank_deficient |= !full_rank;
        multiplier = mu;
        info.rank_deficient = rank_deficient;
        let full_step = *forces;
        // A (near) zero force keeps the pose's angles: with no fallback the same as with
        // `previous_angles`, which are still the pose's.
        thrusts = apply_from(params, kin, forces, freedom, pending, None)?;
        // Globalisation: halve the step while it increases the wrench residual markedly (far
        // from the solution the linearisation can overshoot); near the solution full steps.
        let mut alpha = 1.0;
        for _ in 0..8 {
            let (epsilon_new, new_residual) =
                wrench_residual(kin, target, external_force, cog_reference, &thrusts);
            if new_residual <= info.residual.max(settings.residual_tolerance) * 1.5 {
                known_residual = Some((epsilon_new, new_residual));
                break;
            }
            alpha *= 0.5;
            for ((f, p), s) in forces
                .iter_mut()
                .zip(previous_forces.iter())
                .zip(full_step.iter())
            {
                *f = p + (s - p) * alpha;
            }
            let fallback =
                previous_angles.get_or_insert_with(|| Angles::applied(&previous_forces, freedom));
            thrusts = apply_from(params, kin, forces, freedom, pending, Some(fallback))?;
        }
        // The next point's residual (where the line search gave up, at its last trial).
        let (next_epsilon, next_residual) = known_residual.unwrap_or_else(|| {
            wrench_residual(kin, target, external_force, cog_reference, &thrusts)
        });
        known_residual = Some((next_epsilon, next_residual));
        // The next iteration's stall test will read this iterate's stationarity: form it while
        // `work` still holds this iterate's blocks and factors.
        if previous.1.is_none() && residual_stalls(previous.0, next_residual) {
            previous.1 = Some(kkt_residual(&work, freedom, &previous_forces, reference)?);
        }
        info.iterations += 1;
    }
    if !info.residual.is_finite() {
        return Err(Error::NumericalFailure {
            what: "minimum-norm allocation",
        });
    }
    Ok(info)
}

/// Whether the wrench residual stalled between two iterates (the first half of the stall test
/// of [`iterate`]): `|previous − now| ≤ 1e-12 (1 + now)`.
fn residual_stalls(previous: f64, now: f64) -> bool {
    (previous - now).abs() <= 1e-12 * (1.0 + now)
}

mod blocks;
mod stationarity;
mod workspace;

pub(crate) use blocks::geometric_blocks;
#[cfg(test)]
use blocks::times_roll_projector;
use blocks::{exact_blocks_into, geometric_block};

use stationarity::{kkt_residual, stationary_without_factorising};
use workspace::Workspace;

#[cfg(test)]
mod tests;
