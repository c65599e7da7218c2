//! Feasible control force polygon and torque convex (DRAGON paper, Sec. 2.2, eq. 5–10) and their
//! truncated forms with the gimbal roll angles φ fixed (Sec. 3.6.2, eq. 77–81).
//!
//! All four sets are *zonotopes* `Z = {Σ_k γ_k g_k | −1 ≤ γ_k ≤ 1}` centred at the origin. Their
//! support function is `h(n) = Σ_k |n · g_k|`, and the guaranteed minimum control force/torque
//! (eq. 7, 10) is the radius of the largest ball centred at the origin inside `Z`:
//!
//! ```text
//! r(Z) = min_{‖n‖ = 1} h(n) = min_{n ∈ facet normals} Σ_k |n · g_k|
//! ```
//!
//! The minimum over the unit circle/sphere is attained at a facet normal: between two kinks of
//! `h` (directions with `n · g_k = 0`) `h` is a positive sinusoid along any great circle, hence
//! concave there, so its minimum lies at a vertex of the arrangement of the great circles
//! `n · g_k = 0`. In 2-D those vertices are `n ⟂ g_i` (eq. 6–7); in 3-D they are
//! `n ∥ g_i × g_j` (eq. 9–10). The equations of the paper are written for unit generators
//! (where `|n · g_k| = ‖g_i × g_k‖/‖g_i‖`); the functions here take any generators.
//!
//! Units: the robot-level generators are normalised, γ ∈ [−1, 1] per unit thrust, so f_min is
//! dimensionless (N per N of thrust) and τ_min is in metres (N m per N of thrust).
//!
//! Everything is allocation-free: the robot-level functions generate the k-th generator on
//! the fly from the kinematics instead of filling a buffer, so any N works.

use nalgebra::{Matrix3, Vector2, Vector3};

use super::kinematics::Kinematics;
use crate::Error;

/// Relative threshold below which two generators are treated as parallel,
/// `‖g_i × g_j‖ ≤ PARALLEL_TOLERANCE ‖g_i‖ ‖g_j‖`, and below which an inscribed radius is
/// reported as exactly 0, `r ≤ PARALLEL_TOLERANCE Σ_k ‖g_k‖` (rank deficiency).
///
/// Skipping a nearly parallel pair changes the radius by at most about
/// `PARALLEL_TOLERANCE Σ_k ‖g_k‖` (the skipped normal lies on a great circle on which the
/// other generator of the pair contributes less than that).
pub const PARALLEL_TOLERANCE: f64 = 1e-9;

/// Relative threshold below which a generator is treated as zero,
/// `‖g‖ ≤ ZERO_TOLERANCE max_k ‖g_k‖`; zero generators define no facet.
pub const ZERO_TOLERANCE: f64 = 1e-12;

/// The guaranteed minimum control force and torque of one pose (eq. 7, 10, 77–78 with 82–83).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Feasibility {
    /// f_min with free gimbals (eq. 5–7), dimensionless; always N_r (Sec. 2.2.1).
    pub f_min: f64,
    /// τ_min with free gimbals (eq. 8–10) \[m\] (N m per N of thrust).
    pub tau_min: f64,
    /// f'_min(φ) with φ fixed (eq. 77, 79), dimensionless, in the plane ⟂ the "up" direction.
    pub f_min_fixed_phi: f64,
    /// τ'_min(φ) with φ fixed (eq. 78, 80–81) \[m\].
    pub tau_min_fixed_phi: f64,
}

/// Support function of a 2-D zonotope, `h(n) = Σ_k |n · g_k|` (the distance from the origin
/// to the supporting line with unit normal `n`; eq. 6 for unit `n`).
pub fn support_2d(generators: &[Vector2<f64>], n: &Vector2<f64>) -> f64 {
    generators.iter().map(|g| n.dot(g).abs()).sum()
}

/// Support function of a 3-D zonotope, `h(n) = Σ_k |n · g_k|` (eq. 9 for unit `n`).
pub fn support_3d(generators: &[Vector3<f64>], n: &Vector3<f64>) -> f64 {
    generators.iter().map(|g| n.dot(g).abs()).sum()
}

/// Inscribed radius of the 2-D zonotope `{Σ_k γ_k g_k, |γ_k| ≤ 1}` (eq. 6–7 generalised to
/// non-unit generators): `min_i Σ_k |n_i · g_k|` over the unit edge normals `n_i ⟂ g_i`.
///
/// Zero generators define no edge; fewer than two independent directions give 0 (the polygon
/// is flat). A non-finite generator gives 0, the conservative answer.
pub fn zonotope_inradius_2d(generators: &[Vector2<f64>]) -> f64 {
    zonotope_inradius_2d_with_normal(generators).0
}

/// [`zonotope_inradius_2d`] together with the unit edge normal that attains it (`None` when
/// there is no non-zero finite generator).
pub fn zonotope_inradius_2d_with_normal(
    generators: &[Vector2<f64>],
) -> (f64, Option<Vector2<f64>>) {
    inradius_2d_by(generators.len(), |k| generators.get(k).copied())
}

/// Inscribed radius of the 3-D zonotope `{Σ_k γ_k g_k, |γ_k| ≤ 1}` (eq. 9–10):
/// `min Σ_k |n · g_k|` over the facet normals `n = (g_i × g_j)/‖g_i × g_j‖`.
///
/// Pairs with `‖g_i × g_j‖ ≤` [`PARALLEL_TOLERANCE`] `‖g_i‖ ‖g_j‖` are skipped; rank < 3 gives
/// 0. A non-finite generator gives 0, the conservative answer.
pub fn zonotope_inradius_3d(generators: &[Vector3<f64>]) -> f64 {
    zonotope_inradius_3d_with_normal(generators).0
}

/// [`zonotope_inradius_3d`] together with the unit facet normal that attains it (`None` when
/// fewer than two non-parallel generators exist; for rank 2 the normal of their plane).
pub fn zonotope_inradius_3d_with_normal(
    generators: &[Vector3<f64>],
) -> (f64, Option<Vector3<f64>>) {
    inradius_3d_by(generators.len(), |k| generators.get(k).copied())
}

/// Scale data shared by the 2-D and 3-D routines: `(max ‖g‖, Σ ‖g‖)`, or `None` when a
/// generator is missing or non-finite.
fn norms_by<V, F>(count: usize, generator: &F, norm: impl Fn(&V) -> f64) -> Option<(f64, f64)>
where
    F: Fn(usize) -> Option<V>,
{
    let mut max = 0.0_f64;
    let mut sum = 0.0_f64;
    for k in 0..count {
        let n = norm(&generator(k)?);
        if !n.is_finite() {
            return None;
        }
        max = max.max(n);
        sum += n;
    }
    Some((max, sum))
}

/// Generator counts up to this are evaluated once into a stack array before the facet search
/// (which reads every generator O(count²) times); 2N for N ≤ 8.
const GENERATOR_CACHE: usize = 16;

/// `generator(0..count)` evaluated once, or `None` when `count` exceeds the cache.
fn cache_generators<V: Copy, F>(count: usize, generator: &F) -> Option<[Option<V>; GENERATOR_CACHE]>
where
    F: Fn(usize) -> Option<V>,
{
    if count > GENERATOR_CACHE {
        return None;
    }
    let mut cache = [None; GENERATOR_CACHE];
    for (k, slot) in cache.iter_mut().enumerate().take(count) {
        *slot = generator(k);
    }
    Some(cache)
}

fn inradius_2d_by<F>(count: usize, generator: F) -> (f64, Option<Vector2<f64>>)
where
    F: Fn(usize) -> Option<Vector2<f64>>,
{
    match cache_generators(count, &generator) {
        Some(cache) => inradius_2d_of(count, |k| cache.get(k).copied().flatten()),
        None => inradius_2d_of(count, generator),
    }
}

fn inradius_3d_by<F>(count: usize, generator: F) -> (f64, Option<Vector3<f64>>)
where
    F: Fn(usize) -> Option<Vector3<f64>>,
{
    if count > GENERATOR_CACHE {
        return inradius_3d_of(count, generator);
    }
    let mut cache = [Vector3::zeros(); GENERATOR_CACHE];
    for (k, slot) in cache.iter_mut().enumerate().take(count) {
        match generator(k) {
            Some(g) => *slot = g,
            // A missing generator: the conservative answer, as in `inradius_3d_of`.
            None => return (0.0, None),
        }
    }
    match cache.get(..count) {
        Some(g) => inradius_3d_slice(g),
        None => (0.0, None),
    }
}

/// [`inradius_3d_of`] for generators in a slice, with the same facets, tolerances and
/// tie-breaking, arranged for fewer operations (the result agrees to round-off): a facet's
/// support `Σ_k |n · g_k|` with `n = c/‖c‖`, `c = g_i × g_j`, is computed as `Σ_k |c · g_k| / ‖c‖`,
/// the facets are compared through `(Σ_k |c · g_k|)² / ‖c‖²`, and the zero and parallel tests
/// are made on squared norms, so that one square root per generator and one for the best facet
/// remain (instead of one per pair) and no normal is formed for the other facets.
fn inradius_3d_slice(g: &[Vector3<f64>]) -> (f64, Option<Vector3<f64>>) {
    let mut norms_sq = [0.0_f64; GENERATOR_CACHE];
    let mut max_sq = 0.0_f64;
    let mut sum_norm = 0.0_f64;
    for (slot, gk) in norms_sq.iter_mut().zip(g.iter()) {
        let n2 = gk.norm_squared();
        if !n2.is_finite() {
            return (0.0, None);
        }
        *slot = n2;
        max_sq = max_sq.max(n2);
        sum_norm += crate::math::sqrt(n2);
    }
    if max_sq <= 0.0 {
        return (0.0, None);
    }
    // ‖g‖ ≤ ZERO_TOLERANCE max ‖g‖ ⇔ ‖g‖² ≤ ZERO_TOLERANCE² max ‖g‖².
    let zero_sq = ZERO_TOLERANCE * ZERO_TOLERANCE * max_sq;
    let parallel_sq = PARALLEL_TOLERANCE * PARALLEL_TOLERANCE;
    // Best facet so far: (h², c, ‖c‖²).
    let mut best: Option<(f64, Vector3<f64>, f64)> = None;
    for (i, (gi, &li_sq)) in g.iter().zip(norms_sq.iter()).enumerate() {
        if li_sq <= zero_sq {
            continue;
        }
        for (gj, &lj_sq) in g.iter().zip(norms_sq.iter()).skip(i + 1) {
            if lj_sq <= zero_sq {
                continue;
            }
            let c = gi.cross(gj);
            let lc_sq = c.norm_squared();
            if lc_sq <= parallel_sq * li_sq * lj_sq {
                continue;
            }
            let support: f64 = g.iter().map(|gk| c.dot(gk).abs()).sum();
            let h_sq = support * support / lc_sq;
            if best.is_none_or(|(b, _, _)| h_sq < b) {
                best = Some((h_sq, c, lc_sq));
            }
        }
    }
    finish(
        best.map(|(h_sq, c, lc_sq)| {
            let lc = crate::math::sqrt(lc_sq);
            (crate::math::sqrt(h_sq), c / lc)
        }),
        sum_norm,
    )
}

fn inradius_2d_of<F>(count: usize, generator: F) -> (f64, Option<Vector2<f64>>)
where
    F: Fn(usize) -> Option<Vector2<f64>>,
{
    let Some((max_norm, sum_norm)) =
        norms_by(count, &generator, |g: &Vector2<f64>| crate::math::norm(g))
    else {
        return (0.0, None);
    };
    if max_norm <= 0.0 {
        return (0.0, None);
    }
    let support = |n: &Vector2<f64>| -> f64 {
        (0..count)
            .filter_map(&generator)
            .map(|g| n.dot(&g).abs())
            .sum()
    };
    let mut best: Option<(f64, Vector2<f64>)> = None;
    for i in 0..count {
        let Some(g) = generator(i) else { continue };
        let len = crate::math::norm(&g);
        if len <= ZERO_TOLERANCE * max_norm {
            continue;
        }
        let n = Vector2::new(-g.y, g.x) / len;
        let h = support(&n);
        if best.is_none_or(|(b, _)| h < b) {
            best = Some((h, n));
        }
    }
    finish(best, sum_norm)
}

fn inradius_3d_of<F>(count: usize, generator: F) -> (f64, Option<Vector3<f64>>)
where
    F: Fn(usize) -> Option<Vector3<f64>>,
{
    let Some((max_norm, sum_norm)) =
        norms_by(count, &generator, |g: &Vector3<f64>| crate::math::norm(g))
    else {
        return (0.0, None);
    };
    if max_norm <= 0.0 {
        return (0.0, None);
    }
    let support = |n: &Vector3<f64>| -> f64 {
        (0..count)
            .filter_map(&generator)
            .map(|g| n.dot(&g).abs())
            .sum()
    };
    let mut best: Option<(f64, Vector3<f64>)> = None;
    for i in 0..count {
        let Some(gi) = generator(i) else { continue };
        let li = crate::math::norm(&gi);
        if li <= ZERO_TOLERANCE * max_norm {
            continue;
        }
        for j in (i + 1)..count {
            let Some(gj) = generator(j) else { continue };
            let lj = crate::math::norm(&gj);
            if lj <= ZERO_TOLERANCE * max_norm {
                continue;
            }
            let c = gi.cross(&gj);
            let lc = crate::math::norm(&c);
            if lc <= PARALLEL_TOLERANCE * li * lj {
                continue;
            }
            let n = c / lc;
            let h = support(&n);
            if best.is_none_or(|(b, _)| h < b) {
                best = Some((h, n));
            }
        }
    }
    finish(best, sum_norm)
}

/// Rounds a radius below the rank-deficiency threshold to exactly 0; no facet → 0.
fn finish<V>(best: Option<(f64, V)>, sum_norm: f64) -> (f64, Option<V>) {
    match best {
        Some((h, n)) if h.is_finite() => {
            if h <= PARALLEL_TOLERANCE * sum_norm {
                (0.0, Some(n))
            } else {
                (h, Some(n))
            }
        }
        Some((_, n)) => (0.0, Some(n)),
        None => (0.0, None),
    }
}

/// `p × e_j` for j = 0, 1, 2 (x, y, z), written out.
fn cross_axis(p: &Vector3<f64>, j: usize) -> Vector3<f64> {
    match j {
        0 => Vector3::new(0.0, p.z, -p.y),
        1 => Vector3::new(-p.z, 0.0, p.x),
        _ => Vector3::new(p.y, -p.x, 0.0),
    }
}

/// f_min with free gimbals (eq. 5–7): the inscribed radius of the polygon spanned by
/// `u_xy_i1 = [1, 0]ᵀ`, `u_xy_i2 = [0, 1]ᵀ` for every rotor, in the `{CoG}` x–y plane.
///
/// The polygon is the square of half-width N_r whatever the pose, so this is N_r
/// (Sec. 2.2.1); it is computed through the general routine for uniformity.
pub fn f_min<const N: usize>(kin: &Kinematics<N>) -> f64 {
    let _ = kin;
    inradius_2d_by(2 * N, |k| {
        Some(if k % 2 == 0 {
            Vector2::x()
        } else {
            Vector2::y()
        })
    })
    .0
}

/// τ_min with free gimbals (eq. 8–10) \[m\]: the inscribed radius of the torque convex spanned by
/// `v'_ij = p_Fi × e_j`, j = x, y, z, with p_Fi the rotor positions relative to the CoG in
/// `{CoG}` (`Kinematics::rotor_positions`). Frame-independent (a rotation of the frame rotates
/// the convex). Units: N m per N of thrust.
pub fn tau_min<const N: usize>(kin: &Kinematics<N>) -> f64 {
    tau_min_with_normal(kin).0
}

/// [`tau_min`] and the unit torque direction (in `{CoG}`) of the facet that attains it — the
/// weakest torque direction.
pub fn tau_min_with_normal<const N: usize>(kin: &Kinematics<N>) -> (f64, Option<Vector3<f64>>) {
    inradius_3d_by(3 * N, |k| {
        kin.rotor_positions.get(k / 3).map(|p| cross_axis(p, k % 3))
    })
}

/// The lateral-force generator of rotor i with φ_i fixed, in 3-D: the unit horizontal direction
/// of the gimbal roll frame's x–z plane, `(R_{CoG,G_i} e_y) × up / ‖…‖` (the plane in which
/// θ_i turns the thrust has normal `R_{CoG,G_i} e_y`, the pitch axis). Zero when that plane is
/// (nearly) horizontal.
fn fixed_phi_force_direction<const N: usize>(
    kin: &Kinematics<N>,
    i: usize,
    up: &Vector3<f64>,
) -> Option<Vector3<f64>> {
    let pitch_axis = kin.gimbal_rotations.get(i)?.column(1).into_owned();
    let w = pitch_axis.cross(up);
    let len = crate::math::norm(&w);
    if len.is_finite() && len > PARALLEL_TOLERANCE {
        Some(w / len)
    } else {
        Some(Vector3::zeros())
    }
}

/// f'_min(φ) with φ fixed (eq. 77, 79), taking the `{CoG}` z axis as "up": the inscribed
/// radius of the polygon spanned, one per rotor, by the unit horizontal direction u_θi in which
/// θ_i can still move the thrust of rotor i.
///
/// With φ_i fixed, the thrust of rotor i can only turn in the x–z plane of its roll frame
/// `{G_i}`; the horizontal line of that plane is `u_θi ∥ (R_{CoG,G_i} e_y) × e_z`. This is
/// eq. 79 written with the robot's own rotations. Special cases:
/// * horizontal link: u_θi is the link axis, i.e. the x–y projection of `R_{CoG,G_i} e_x`
///   (the direction in which θ moves a vertical thrust);
/// * vertical link (the case the paper writes eq. 79 for): u_θi is the normalised x–y
///   projection of `R_{CoG,G_i} e_z`, which turns with φ_i + ψ_{L_i} as in eq. 79 (up to the
///   paper's sign convention for the angles).
///
/// A rotor whose roll-frame x–z plane is (nearly) horizontal contributes no generator.
/// For a `{CoG}` frame that is not level use [`f_min_fixed_phi_with_up`].
pub fn f_min_fixed_phi<const N: usize>(kin: &Kinematics<N>) -> f64 {
    let up = Vector3::z();
    inradius_2d_by(N, |i| {
        fixed_phi_force_direction(kin, i, &up).map(|d| Vector2::new(d.x, d.y))
    })
    .0
}

/// [`f_min_fixed_phi`] (eq. 77, 79) with an arbitrary "up" direction `up` (in `{CoG}`, e.g.
/// `Rᵀ e_z` for the attitude `R = {W}R_{CoG}`): the polygon lies in the plane ⟂ `up`.
/// Errors if `up` is zero or not finite.
pub fn f_min_fixed_phi_with_up<const N: usize>(
    kin: &Kinematics<N>,
    up: &Vector3<f64>,
) -> Result<f64, Error> {
    let up = unit_up(up)?;
    // An orthonormal basis (t1, t2) of the plane ⟂ up; the radius does not depend on which.
    let seed = if up.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let t1 = {
        let c = up.cross(&seed);
        c / crate::math::norm(&c)
    };
    let t2 = up.cross(&t1);
    Ok(inradius_2d_by(N, |i| {
        fixed_phi_force_direction(kin, i, &up).map(|d| Vector2::new(d.dot(&t1), d.dot(&t2)))
    })
    .0)
}

/// f'_min(φ) of DRAGON (77) with DRAGON (79) read literally, as the paper-era DRAGON controller computes
/// it (`calcFeasibleControlFxyDists`): the generator of rotor i is the normalised projection of
/// its roll frame's z axis `R_{CoG,G_i}(φ_i) e_z` (the thrust direction at θ_i = 0) on the plane
/// ⟂ `up` — for a vertical link the same line as [`f_min_fixed_phi_with_up`]'s u_θi, for a
/// tilted link (Fig. 6(c): 45°) not. A rotor whose thrust is (nearly) parallel to `up`
/// contributes its projection's direction however small the projection is; an exactly parallel
/// one contributes nothing. Used to compare with the paper's Fig. 7–8 numbers
/// (`docs/src/fidelity.md`, item 5). Errors if `up` is zero or not finite.
pub fn f_min_fixed_phi_thrust_projection<const N: usize>(
    kin: &Kinematics<N>,
    up: &Vector3<f64>,
) -> Result<f64, Error> {
    let up = unit_up(up)?;
    let seed = if up.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let t1 = {
        let c = up.cross(&seed);
        c / crate::math::norm(&c)
    };
    let t2 = up.cross(&t1);
    Ok(inradius_2d_by(N, |i| {
        let z = kin.gimbal_rotations.get(i)?.column(2).into_owned();
        let v = Vector2::new(z.dot(&t1), z.dot(&t2));
        let len = crate::math::norm(&v);
        Some(if len.is_finite() && len > ZERO_TOLERANCE {
            v / len
        } else {
            Vector2::zeros()
        })
    })
    .0)
}

fn unit_up(up: &Vector3<f64>) -> Result<Vector3<f64>, Error> {
    crate::error::check_finite("up direction", up.as_slice())?;
    let len = crate::math::norm(up);
    if !(len.is_finite() && len > 0.0) {
        return Err(Error::InvalidParameter {
            what: "up direction must be non-zero",
            index: 0,
            value: len,
        });
    }
    Ok(up / len)
}

/// τ'_min(φ) with φ fixed (eq. 78, 80–81) \[m\]: the inscribed radius of the torque convex
/// spanned by `v''_i1 = p_Fi × (R_{CoG,G_i}(φ_i) e_x)` and `v''_i2 = p_Fi × (R_{CoG,G_i}(φ_i) e_z)`
/// (the torques of the forces θ_i and λ_i can still produce in the roll plane).
/// Frame-independent; N m per N of thrust.
pub fn tau_min_fixed_phi<const N: usize>(kin: &Kinematics<N>) -> f64 {
    tau_min_fixed_phi_with_normal(kin).0
}

/// [`tau_min_fixed_phi`] and the unit torque direction (in `{CoG}`) of the facet attaining it.
pub fn tau_min_fixed_phi_with_normal<const N: usize>(
    kin: &Kinematics<N>,
) -> (f64, Option<Vector3<f64>>) {
    inradius_3d_by(2 * N, |k| {
        let i = k / 2;
        let p = kin.rotor_positions.get(i)?;
        let r = kin.gimbal_rotations.get(i)?;
        let axis = if k % 2 == 0 { r.column(0) } else { r.column(2) };
        Some(p.cross(&axis))
    })
}

/// The two generators of τ'_min(φ) (eq. 80–81) of one rotor: `p_Fi × (R_{CoG,G_i} e_x)` and
/// `p_Fi × (R_{CoG,G_i} e_z)`, in the order of [`tau_min_fixed_phi_with_normal`].
#[inline(always)]
fn tau_generator_pair(p: &Vector3<f64>, r: &Matrix3<f64>) -> [Vector3<f64>; 2] {
    [p.cross(&r.column(0)), p.cross(&r.column(2))]
}

/// Whether `τ'_min(φ) ≥ bound` (eq. 78, 80–81) follows from a lower bound that needs no facet
/// search; `false` means "not shown", not "smaller" (then compute [`tau_min_fixed_phi`]).
///
/// For the generators `g_k` of [`tau_min_fixed_phi`] and any unit `n`, the support
/// `Σ_k |n · g_k| ≥ (Σ_k (n · g_k)²)^½ = (nᵀ M n)^½ ≥ λ_min(M)^½` with `M = Σ_k g_k g_kᵀ`, so a
/// positive definite `M − b² I` (leading minors, with `b²` raised by 1e-9 relative and by
/// `64 ε trace(M)` for round-off) shows it. The facet search returns 0 only when its generators are parallel or
/// zero within [`PARALLEL_TOLERANCE`] / [`ZERO_TOLERANCE`] or its radius is below
/// `PARALLEL_TOLERANCE Σ_k ‖g_k‖`; both bound λ_min(M) or the radius by
/// `2N t² trace(M)` (t the larger tolerance), so the test also requires `b²` above that. The
/// singularity avoidance's decision (eq. 82) uses it: in the normal form λ_min(M)^½ ≈ 0.34 m
/// against τ̲ = 0.15 m, and the 28-facet search is skipped.
pub fn tau_min_fixed_phi_at_least<const N: usize>(kin: &Kinematics<N>, bound: f64) -> bool {
    if !(bound.is_finite() && bound > 0.0) {
        return false;
    }
    // The six distinct entries of the symmetric M.
    let (mut xx, mut xy, mut xz, mut yy, mut yz, mut zz) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for (p, r) in kin.rotor_positions.iter().zip(kin.gimbal_rotations.iter()) {
        for g in tau_generator_pair(p, r) {
            xx += g.x * g.x;
            xy += g.x * g.y;
            xz += g.x * g.z;
            yy += g.y * g.y;
            yz += g.y * g.z;
            zz += g.z * g.z;
        }
    }
    let trace = xx + yy + zz;
    let tolerance = PARALLEL_TOLERANCE.max(ZERO_TOLERANCE);
    // Round-off: 1e-9 relative, and an absolute slack of the order of the rounding of M's
    // entries and minors (ε trace(M)), which matters only for bounds near 1e-8 of ‖g‖.
    let b2 = bound * bound * (1.0 + 1e-9) + 64.0 * f64::EPSILON * trace;
    // (N as f64: a count, exact for any array length a robot has.)
    if !(trace.is_finite() && b2 > 2.0 * N as f64 * tolerance * tolerance * trace) {
        return false;
    }
    let (a, d, f) = (xx - b2, yy - b2, zz - b2);
    let minor2 = a * d - xy * xy;
    let det = a * (d * f - yz * yz) - xy * (xy * f - yz * xz) + xz * (xy * yz - d * xz);
    a > 0.0 && minor2 > 0.0 && det > 0.0
}

/// Whether `τ'_min(φ) < bound` (eq. 78, 80–81) follows from the support along the unit
/// direction `n`; `false` means "not shown", not "larger" (then compute [`tau_min_fixed_phi`]).
///
/// τ'_min is the inradius of the zonotope of the generators `g_k` of [`tau_min_fixed_phi`],
/// the smallest support `Σ_k |m · g_k|` over unit directions m, so every direction bounds it
/// from above. The facet search finds that minimum up to round-off and to its tolerances (it
/// skips facets of generators parallel or zero within [`PARALLEL_TOLERANCE`] /
/// [`ZERO_TOLERANCE`], which moves its result by less than `2 PARALLEL_TOLERANCE Σ_k ‖g_k‖`),
/// so the test asks for the support below `bound (1 − 1e-6)` less four times that slack, with
/// `Σ_k ‖g_k‖ ≤ (2N Σ_k ‖g_k‖²)^½`: then the facet search's τ'_min is below `bound` too.
pub fn tau_min_fixed_phi_below<const N: usize>(
    kin: &Kinematics<N>,
    bound: f64,
    n: &Vector3<f64>,
) -> bool {
    let unit = n.norm_squared();
    if !(bound.is_finite() && bound > 0.0 && (unit - 1.0).abs() <= 1e-12) {
        return false;
    }
    let (mut support, mut squares) = (0.0, 0.0);
    for (p, r) in kin.rotor_positions.iter().zip(kin.gimbal_rotations.iter()) {
        for g in tau_generator_pair(p, r) {
            support += n.dot(&g).abs();
            squares += g.norm_squared();
        }
    }
    // (N as f64: a count, exact for any array length a robot has.)
    let slack = 4.0 * 2.0 * PARALLEL_TOLERANCE * crate::math::sqrt(2.0 * N as f64 * squares);
    support.is_finite() && slack.is_finite() && support < bound * (1.0 - 1e-6) - slack
}

/// All four measures of [`Feasibility`] for one pose, with the `{CoG}` z axis as "up" for
/// f'_min (eq. 5–10, 77–81).
pub fn feasibility<const N: usize>(kin: &Kinematics<N>) -> Feasibility {
    Feasibility {
        f_min: f_min(kin),
        tau_min: tau_min(kin),
        f_min_fixed_phi: f_min_fixed_phi(kin),
        tau_min_fixed_phi: tau_min_fixed_phi(kin),
    }
}

/// [`feasibility`] with f'_min taken in the plane ⟂ `up` (see [`f_min_fixed_phi_with_up`]).
pub fn feasibility_with_up<const N: usize>(
    kin: &Kinematics<N>,
    up: &Vector3<f64>,
) -> Result<Feasibility, Error> {
    Ok(Feasibility {
        f_min_fixed_phi: f_min_fixed_phi_with_up(kin, up)?,
        ..feasibility(kin)
    })
}

#[cfg(test)]
#[allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]
mod tests {
    use super::*;
    use crate::math::{rot_x, rot_z};
    use crate::multilink::quad::{DRAGON_QUAD, NORMAL_FORM};
    use crate::multilink::{JointAngles, RobotModel, RobotParams};

    #[test]
    fn unit_square_and_cube_have_the_textbook_inradius() {
        // Square [-1,1]² (generators e_x, e_y): inradius 1; scaled by 2 and 3 along x, y: 2.
        assert_eq!(zonotope_inradius_2d(&[Vector2::x(), Vector2::y()]), 1.0);
        let r = zonotope_inradius_2d(&[Vector2::new(2.0, 0.0), Vector2::new(0.0, 3.0)]);
        assert!((r - 2.0).abs() < 1e-15);
        // Cube: 1; box with half-widths (1, 2, 0.5): 0.5.
        let cube = [Vector3::x(), Vector3::y(), Vector3::z()];
        assert!((zonotope_inradius_3d(&cube) - 1.0).abs() < 1e-15);
        let boxed = [Vector3::x(), Vector3::y() * 2.0, Vector3::z() * 0.5];
        let (r, n) = zonotope_inradius_3d_with_normal(&boxed);
        assert!((r - 0.5).abs() < 1e-15);
        assert!((n.unwrap().z.abs() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn regular_hexagon_inradius_is_its_apothem() {
        // Three unit generators 60° apart give a regular hexagon of side 1; apothem √3.
        let g: [Vector2<f64>; 3] = core::array::from_fn(|k| {
            let a = k as f64 * core::f64::consts::FRAC_PI_3;
            Vector2::new(a.cos(), a.sin())
        });
        assert!((zonotope_inradius_2d(&g) - 3.0_f64.sqrt()).abs() < 1e-14);
    }

    #[test]
    fn degenerate_generator_sets_give_zero() {
        assert_eq!(zonotope_inradius_2d(&[]), 0.0);
        assert_eq!(zonotope_inradius_2d(&[Vector2::zeros(); 3]), 0.0);
        let parallel = [
            Vector2::new(1.0, 2.0),
            Vector2::new(-2.0, -4.0),
            Vector2::zeros(),
        ];
        assert_eq!(zonotope_inradius_2d(&parallel), 0.0);
        let collinear = [Vector3::new(1.0, 2.0, 3.0), Vector3::new(2.0, 4.0, 6.0)];
        assert_eq!(zonotope_inradius_3d_with_normal(&collinear), (0.0, None));
        let planar = [Vector3::x(), Vector3::y(), Vector3::new(1.0, 1.0, 0.0)];
        let (r, n) = zonotope_inradius_3d_with_normal(&planar);
        assert_eq!(r, 0.0);
        assert!((n.unwrap().z.abs() - 1.0).abs() < 1e-15);
        assert_eq!(
            zonotope_inradius_3d(&[Vector3::x(), Vector3::new(f64::NAN, 0.0, 0.0)]),
            0.0
        );
        // Duplicated generators are harmless: two copies of the cube's generators → 2.
        let doubled = [
            Vector3::x(),
            Vector3::y(),
            Vector3::z(),
            Vector3::x(),
            Vector3::y(),
            Vector3::z(),
        ];
        assert!((zonotope_inradius_3d(&doubled) - 2.0).abs() < 1e-15);
    }

    #[test]
    fn rotating_the_generators_does_not_change_the_3d_inradius() {
        let g = [
            Vector3::new(0.3, -0.2, 0.9),
            Vector3::new(-0.5, 0.7, 0.1),
            Vector3::new(0.2, 0.4, -0.6),
            Vector3::new(1.1, 0.0, 0.3),
        ];
        let r = rot_x(0.7) * rot_z(-1.3);
        let rotated: [Vector3<f64>; 4] = core::array::from_fn(|k| r * g[k]);
        let a = zonotope_inradius_3d(&g);
        assert!(a > 0.0);
        assert!((a - zonotope_inradius_3d(&rotated)).abs() < 1e-12 * a);
    }

    #[test]
    fn quad_at_hover_in_normal_form_matches_a_hand_count() {
        let model = RobotModel::new(DRAGON_QUAD).unwrap();
        let q = JointAngles::from_slice(&NORMAL_FORM).unwrap();
        let kin = model.kinematics(&q, &[0.0; 4], &[0.0; 4]).unwrap();
        let f = feasibility(&kin);
        assert_eq!(f.f_min, 4.0);
        // Links of the square point along ±x and ±y (each unit u_θ along its link): the
        // polygon is the square of half-width 2.
        assert!(
            (f.f_min_fixed_phi - 2.0).abs() < 1e-12,
            "{}",
            f.f_min_fixed_phi
        );
        // Fixing φ removes generators, so the truncated convex is inside the free one.
        assert!(f.tau_min_fixed_phi > 0.0 && f.tau_min_fixed_phi <= f.tau_min);
        let up = f_min_fixed_phi_with_up(&kin, &Vector3::new(0.0, 0.0, 2.0)).unwrap();
        assert!((up - f.f_min_fixed_phi).abs() < 1e-12);
        assert!(f_min_fixed_phi_with_up(&kin, &Vector3::zeros()).is_err());
    }

    #[test]
    fn f_min_is_n_for_any_link_count() {
        let kin2 = RobotModel::new(RobotParams::<2>::dragon_like())
            .unwrap()
            .kinematics(
                &JointAngles::from_slice(&[0.3, -0.4]).unwrap(),
                &[0.1; 2],
                &[0.2; 2],
            )
            .unwrap();
        assert_eq!(f_min(&kin2), 2.0);
    }
}
