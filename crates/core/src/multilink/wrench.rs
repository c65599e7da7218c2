//! The wrench maps of the vectorable thrust (DRAGON paper, Sec. 2.1 and 3.3): Q (eq. 3–4), the
//! vectored-force map Q̃ (eq. 48–49), its fixed-roll form Q̃' (eq. 68–69), and the analytic
//! Jacobians J_w/λ, J_w/φ, J_w/θ of the allocation residual (eq. 56–59), including the motion
//! of the CoG and of p_Fi with the gimbal angles and the external-force term of Sec. 3.5.1.
//!
//! Wrenches are `[force; torque]` in `{CoG}`, torques about the CoG.

use nalgebra::{Matrix3, Matrix3x2, Matrix6x2, Matrix6x3, SMatrix, Vector3, Vector6};

use super::kinematics::Kinematics;
use crate::math::skew;

/// Q (eq. 4): column i is `[u_i; v_i]`.
pub fn wrench_matrix<const N: usize>(kin: &Kinematics<N>) -> SMatrix<f64, 6, N> {
    let mut q = SMatrix::<f64, 6, N>::zeros();
    for (i, (u, v)) in kin
        .thrust_directions
        .iter()
        .zip(kin.thrust_torques.iter())
        .enumerate()
    {
        q.fixed_view_mut::<3, 1>(0, i).copy_from(u);
        q.fixed_view_mut::<3, 1>(3, i).copy_from(v);
    }
    q
}

/// The wrench `Q(θ, φ) λ` (eq. 3) produced by thrusts `lambda` at this pose.
pub fn achieved_wrench<const N: usize>(kin: &Kinematics<N>, lambda: &[f64; N]) -> Vector6<f64> {
    let mut w = Vector6::zeros();
    for ((u, v), l) in kin
        .thrust_directions
        .iter()
        .zip(kin.thrust_torques.iter())
        .zip(lambda.iter())
    {
        w.fixed_rows_mut::<3>(0).axpy(*l, u, 1.0);
        w.fixed_rows_mut::<3>(3).axpy(*l, v, 1.0);
    }
    w
}

/// `[E₃; [p×]]`: maps a force at p (CoG frame) to its wrench about the CoG.
pub fn force_to_wrench(p: &Vector3<f64>) -> Matrix6x3<f64> {
    let mut m = Matrix6x3::zeros();
    m.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&Matrix3::identity());
    m.fixed_view_mut::<3, 3>(3, 0).copy_from(&skew(p));
    m
}

/// Q̃_col_i (eq. 49): wrench of the vectored force `{L_i}f_i` of rotor i.
pub fn vectored_force_block<const N: usize>(
    kin: &Kinematics<N>,
    i: usize,
) -> Option<Matrix6x3<f64>> {
    let p = kin.rotor_positions.get(i)?;
    let r = kin.link_rotations.get(i)?;
    Some(force_to_wrench_times(p, r))
}

/// `[E₃; [p×]] r` ([`force_to_wrench`] times `r`) without the products with the zeros of
/// `E₃` and `[p×]`: the top block is r, the bottom one the same sums as the full product
/// (up to the sign of a zero).
fn force_to_wrench_times(p: &Vector3<f64>, r: &Matrix3<f64>) -> Matrix6x3<f64> {
    let column = |c: Vector3<f64>| {
        // Rows of [p×] = [[0, −z, y], [z, 0, −x], [−y, x, 0]] times column j.
        nalgebra::Vector6::new(
            c.x,
            c.y,
            c.z,
            -p.z * c.y + p.y * c.z,
            p.z * c.x + -p.x * c.z,
            -p.y * c.x + p.x * c.y,
        )
    };
    Matrix6x3::from_columns(&[
        column(r.column(0).into_owned()),
        column(r.column(1).into_owned()),
        column(r.column(2).into_owned()),
    ])
}

/// The selection `[[1, 0], [0, 0], [0, 1]]` of eq. 69: roll-frame x and z components.
pub fn roll_plane_selection() -> Matrix3x2<f64> {
    Matrix3x2::new(1.0, 0.0, 0.0, 0.0, 0.0, 1.0)
}

/// Q̃'_col_i (eq. 69): wrench of the truncated vectored force `{G_i}f̃_i ∈ R²` (roll-frame x, z)
/// of rotor i with its roll angle fixed.
pub fn fixed_roll_block<const N: usize>(kin: &Kinematics<N>, i: usize) -> Option<Matrix6x2<f64>> {
    let p = kin.rotor_positions.get(i)?;
    let r = kin.gimbal_rotations.get(i)?;
    Some(force_to_wrench(p) * r * roll_plane_selection())
}

/// `{G_i}f̃ → (λ, θ)` of eq. 66–67: `λ = ‖f̃‖`, `θ = atan2(f̃_x, f̃_z)`.
pub fn roll_plane_force_to_thrust(force: &nalgebra::Vector2<f64>) -> (f64, f64) {
    (
        crate::math::norm(force),
        crate::math::atan2(force.x, force.y),
    )
}

/// `{L_i}f → (λ, φ, θ)` of eq. 51–53.
pub fn vectored_force_to_thrust(f: &Vector3<f64>) -> (f64, f64, f64) {
    let lambda = crate::math::norm(f);
    let phi = crate::math::atan2(-f.y, f.z);
    let (s, c) = crate::math::libm_sincos(phi);
    let theta = crate::math::atan2(f.x, -f.y * s + f.z * c);
    (lambda, phi, theta)
}

/// `(λ, φ, θ) → {L_i}f = λ Rx(φ) Ry(θ) b₃` (eq. 1 in the link frame).
pub fn thrust_to_vectored_force(lambda: f64, phi: f64, theta: f64) -> Vector3<f64> {
    let (sp, cp) = crate::math::libm_sincos(phi);
    let (st, ct) = crate::math::libm_sincos(theta);
    Vector3::new(st, -sp * ct, cp * ct) * lambda
}

/// Gradients of (λ, φ, θ) with respect to `{L_i}f` (rows), the inverse of the spherical map of
/// eq. 51–53. `None` where the map is singular (λ = 0 or the rotor along the roll axis).
pub fn thrust_gradients(f: &Vector3<f64>) -> Option<(Vector3<f64>, Vector3<f64>, Vector3<f64>)> {
    thrust_gradients_from(
        f,
        crate::math::norm(f),
        crate::math::sqrt(f.y * f.y + f.z * f.z),
    )
}

/// [`thrust_gradients`] with λ = [`crate::math::norm`]`(f)` and ρ = `√(f_y² + f_z²)` (through
/// [`crate::math::sqrt`]) already computed by the caller (the allocation has them from
/// applying the force: no square root twice).
pub(crate) fn thrust_gradients_from(
    f: &Vector3<f64>,
    lambda: f64,
    rho: f64,
) -> Option<(Vector3<f64>, Vector3<f64>, Vector3<f64>)> {
    let lambda_sq = f.norm_squared();
    let rho_sq = f.y * f.y + f.z * f.z;
    if !(lambda_sq > 1e-18 && rho_sq > 1e-12 * lambda_sq) {
        return None;
    }
    let d_lambda = f / lambda;
    let d_phi = Vector3::new(0.0, -f.z, f.y) / rho_sq;
    let d_theta = Vector3::new(rho, -f.x * f.y / rho, -f.x * f.z / rho) / lambda_sq;
    Some((d_lambda, d_phi, d_theta))
}

/// Gradients of (λ, θ) with respect to the roll-plane force `f̃ = (f̃_x, f̃_z)` (eq. 66–67).
pub fn roll_plane_gradients(f: &nalgebra::Vector2<f64>) -> Option<RollPlaneGradients> {
    let n2 = f.norm_squared();
    if n2 <= 1e-18 {
        return None;
    }
    let n = crate::math::sqrt(n2);
    Some(RollPlaneGradients {
        d_lambda: nalgebra::Vector2::new(f.x / n, f.y / n),
        d_theta: nalgebra::Vector2::new(f.y / n2, -f.x / n2),
    })
}

/// Rows of the gradient of (λ, θ) with respect to a roll-plane force.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RollPlaneGradients {
    /// ∂λ/∂f̃.
    pub d_lambda: nalgebra::Vector2<f64>,
    /// ∂θ/∂f̃.
    pub d_theta: nalgebra::Vector2<f64>,
}

/// The Jacobian of the allocation residual ε = w − Q(θ, φ) λ (eq. 54–59), one 6-vector column
/// per rotor and variable: J_w = [J_w/λ, J_w/φ, J_w/θ].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WrenchJacobian<const N: usize> {
    /// J_w/λ = −Q (eq. 57).
    pub d_lambda: [Vector6<f64>; N],
    /// J_w/φ = ∂w/∂φ − ∂(Qλ)/∂φ (eq. 58).
    pub d_phi: [Vector6<f64>; N],
    /// J_w/θ = ∂w/∂θ − ∂(Qλ)/∂θ (eq. 59).
    pub d_theta: [Vector6<f64>; N],
}

/// Analytic J_w of eq. 56–59 at this pose for thrusts `lambda`.
///
/// `external_force` is the external force (CoG frame) whose moment about the CoG is part of the
/// desired torque (eq. 29): since the CoG moves with φ, θ, that moment changes too (Sec. 3.5.1).
/// The rotor torque changes through u_i, through p_Fi's own motion with φ_i (the {G}→{F}
/// offset), and through the CoG's motion with every gimbal angle.
pub fn wrench_jacobian<const N: usize>(
    kin: &Kinematics<N>,
    lambda: &[f64; N],
    external_force: &Vector3<f64>,
) -> WrenchJacobian<N> {
    let moment_force = moment_force(kin, lambda, external_force);
    let mut jac = WrenchJacobian {
        d_lambda: [Vector6::zeros(); N],
        d_phi: [Vector6::zeros(); N],
        d_theta: [Vector6::zeros(); N],
    };
    for i in 0..N {
        let (Some(&l), Some(dl), Some(dp), Some(dt)) = (
            lambda.get(i),
            jac.d_lambda.get_mut(i),
            jac.d_phi.get_mut(i),
            jac.d_theta.get_mut(i),
        ) else {
            continue;
        };
        wrench_jacobian_columns(kin, i, l, &moment_force, dl, dp, dt);
    }
    jac
}

/// `Σ_i λ_i u_i + f_ex`: the force whose moment about the moving CoG enters J_w/φ and J_w/θ
/// (eq. 58–59); the argument `moment_force` of [`wrench_jacobian_columns`].
pub fn moment_force<const N: usize>(
    kin: &Kinematics<N>,
    lambda: &[f64; N],
    external_force: &Vector3<f64>,
) -> Vector3<f64> {
    let mut total_force = Vector3::zeros();
    for (u, l) in kin.thrust_directions.iter().zip(lambda.iter()) {
        total_force += u * *l;
    }
    total_force + external_force
}

/// The three columns of J_w (eq. 57–59) of rotor `i` with thrust `l`, written into `d_lambda`,
/// `d_phi`, `d_theta` (what [`wrench_jacobian`] holds for that rotor). `moment_force` is
/// [`moment_force`]. The rotor torque per unit thrust is `kin.thrust_torques[i]` (v_i = p_Fi × u_i,
/// eq. 2). Leaves the columns unchanged when `i` is out of range.
#[allow(clippy::too_many_arguments)]
pub fn wrench_jacobian_columns<const N: usize>(
    kin: &Kinematics<N>,
    i: usize,
    l: f64,
    moment_force: &Vector3<f64>,
    d_lambda: &mut Vector6<f64>,
    d_phi: &mut Vector6<f64>,
    d_theta: &mut Vector6<f64>,
) {
    if let Some((nl, np, nt)) = qlambda_jacobian_columns(kin, i, l, moment_force) {
        *d_lambda = -nl;
        *d_phi = -np;
        *d_theta = -nt;
    }
}

/// The columns of −J_w of rotor `i` (eq. 57–59 negated: the derivatives of Qλ − w by λ_i, φ_i,
/// θ_i), which the allocation's blocks `A_i = −J_w ∂(λ, φ, θ)/∂f_i` use without negating each
/// entry; [`wrench_jacobian_columns`] is their negation. Against negating each entry of J_w
/// formed directly, only the sign of a zero can differ (IEEE negation is exact, and
/// `x − y = −(y − x)` unless x = y). `None` when `i` is out of range.
#[inline(always)] // Inlined into the allocation iterations: fewer Cortex-M7 instructions (docs/src/firmware.md).
pub(crate) fn qlambda_jacobian_columns<const N: usize>(
    kin: &Kinematics<N>,
    i: usize,
    l: f64,
    moment_force: &Vector3<f64>,
) -> Option<(Vector6<f64>, Vector6<f64>, Vector6<f64>)> {
    let (Some(u), Some(v), Some(p), Some(a), Some(b), Some(dr), Some(dcp), Some(dct)) = (
        kin.thrust_directions.get(i),
        kin.thrust_torques.get(i),
        kin.rotor_positions.get(i),
        kin.roll_axes.get(i),
        kin.pitch_axes.get(i),
        kin.d_rotor_d_phi.get(i),
        kin.d_cog_d_phi.get(i),
        kin.d_cog_d_theta.get(i),
    ) else {
        return None;
    };
    let du_phi = a.cross(u);
    let du_theta = b.cross(u);
    // ∂(Qλ)/∂φ_i: force λ ∂u; torque λ (∂r_F × u + p × ∂u) − ∂c × Σf.
    let force_phi = du_phi * l;
    let torque_phi = (dr.cross(u) + p.cross(&du_phi)) * l;
    let force_theta = du_theta * l;
    let torque_theta = p.cross(&du_theta) * l;
    // ε = w − Qλ: ∂w/∂φ_i = [0; ∂c × f_ex]; −∂(Qλ)/∂φ_i = −[λ∂u; …] + [0; ∂c × Σf]. Negated:
    // [λ∂u; torque − ∂c × Σf].
    let cog_phi = dcp.cross(moment_force);
    let cog_theta = dct.cross(moment_force);
    Some((
        stack(u, v),
        stack(&force_phi, &(torque_phi - cog_phi)),
        stack(&force_theta, &(torque_theta - cog_theta)),
    ))
}

/// `[a; b]`.
pub fn stack(a: &Vector3<f64>, b: &Vector3<f64>) -> Vector6<f64> {
    Vector6::new(a.x, a.y, a.z, b.x, b.y, b.z)
}
