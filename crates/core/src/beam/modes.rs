//! Natural frequencies and mass-normalised mode shapes of a clamped–free Euler–Bernoulli bar with
//! K rigidly attached modules (RVM paper, Sec. III-A, eq. 5).
//!
//! The bar is cut at the modules into segments. On each segment the deflection is an exact
//! solution of `EI w'''' = ρA ω² w`; the modules enter the jump conditions of Sec. III-A as nodal
//! terms `−ω² m_j` (shear jump) and `−ω² 𝓘_j` (moment jump) of the assembled dynamic stiffness
//! matrix K(ω). The eigenvalues are bracketed with the Wittrick–Williams count
//! J(ω) = Σ J₀(segments) + s{K(ω)} (the number of natural frequencies below ω), so no root can be
//! skipped, then refined by Illinois regula falsi on det K(ω). The nodal shape comes from inverse
//! iteration on K(ω_n), the segment shapes from the nodal values.
//!
//! Each segment uses one of two bases of the solution space, chosen by λ = β L: for λ < 2 the
//! scaled Krylov–Duncan functions (series, tending to 1, ξ, ξ²/2, ξ³/6), for λ ≥ 2 the bounded
//! functions cos βξ, sin βξ, e^{−βξ}, e^{−β(L−ξ)}. Both stay well conditioned where the usual
//! cos/cosh basis loses digits.

use nalgebra::{ComplexField, Matrix2, Matrix4, SVector, Vector2, Vector4};

use super::params::{BarParams, RvmModule};
use crate::math::libm_sincos;
use crate::Error;

mod continuation;
mod node;
mod segment;
pub use self::continuation::RootSearch;
use self::node::{merge_into, Node};
use self::segment::*;

/// Modules closer than this fraction of l_f to each other or to the free end are one node
/// (`build_nodes`); closer to the clamp they are refused. Two nodes closer than this make the
/// dynamic stiffness ill-conditioned by about (l_f / h)³: measured with two massless modules h
/// apart (which must leave the bare cantilever's frequencies), ω₁ was off by 2e-16 … 6e-10 at
/// h = 1e-2 l_f, 4e-13 … 7e-7 at 1e-3 l_f, 3e-10 … 2e-4 at 1e-4 l_f and by 50–500 % (a wrong
/// root, no error) at 1e-5 … 1e-8 l_f (modules at 0.035, 0.5 and 1.5 m of a 2 m bar); 1.5e-5
/// with one 4e-4 l_f from the free end. A merged module keeps its offset e from the node as a
/// rigid first moment and inertia (exact to first order in e; the rest, of order m e² φφ'', is
/// about 1e-7 of the modal mass for two of the paper's 0.6 kg modules at this tolerance). So
/// modules just beyond this tolerance are known to about 2e-5 relative, modules 1e-2 l_f apart
/// to 1e-9. (It was 1e-9: the fuzz run of the property tests found the wrong roots in between.)
pub const MERGE_TOLERANCE: f64 = 3e-4;
/// Largest module mass (inertia) as a multiple of the bar's mass ρAl_f (of ρAl_f³): far beyond
/// it the dynamic stiffness mixes terms that f64 cannot hold together and the root count loses
/// roots (a 1e300 kg module gave a second frequency above the bare bar's, against Rayleigh's
/// theorem); up to it the frequencies obey Rayleigh (property test) and the clamped–pinned
/// limit of a heavy tip is met (1e7 times the bar, test).
pub const MAX_MODULE_TO_BAR_RATIO: f64 = 1e12;
/// λ = βL below which a segment uses the series (Krylov–Duncan) basis.
const SERIES_LIMIT: f64 = 2.0;
/// Terms of the Krylov–Duncan series (enough for λ < 2 to machine precision).
const SERIES_TERMS: usize = 40;
/// Relative bracket width at which a wavenumber is considered converged.
const ROOT_TOLERANCE: f64 = 1e-15;
/// Iteration cap of the root search (bisection plus regula falsi), per mode.
const ROOT_ITERATIONS: usize = 400;

/// 8-point Gauss–Legendre abscissae on [−1, 1] (positive half).
const GAUSS_X: [f64; 4] = [
    0.183_434_642_495_649_8,
    0.525_532_409_916_329,
    0.796_666_477_413_626_7,
    0.960_289_856_497_536_3,
];
/// 8-point Gauss–Legendre weights matching [`GAUSS_X`].
const GAUSS_W: [f64; 4] = [
    0.362_683_783_378_362,
    0.313_706_645_877_887_3,
    0.222_381_034_453_374_5,
    0.101_228_536_290_376_3,
];

/// Values of the first M mode shapes and their x-derivatives at one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModeValues<const M: usize> {
    /// Φ(x) = [φ_1(x) … φ_M(x)] [1/√kg].
    pub phi: SVector<f64, M>,
    /// Φ'(x) [1/(m √kg)].
    pub dphi: SVector<f64, M>,
    /// Φ''(x) [1/(m² √kg)].
    pub ddphi: SVector<f64, M>,
}

/// Modal model of the bar with K modules: the first M natural frequencies and mode shapes,
/// mass-normalised under eq. (5) (so M_δ = I and K = diag(ω_i²)) and signed so that
/// φ_i(l_f) > 0.
#[derive(Debug, Clone, PartialEq)]
pub struct ModalBeam<const M: usize, const K: usize> {
    bar: BarParams,
    modules: [RvmModule; K],
    /// Distinct module positions strictly inside the bar, ascending.
    inner: [Node; K],
    inner_count: usize,
    /// Mass and inertia of the modules sitting at the free end.
    tip: Node,
    wavenumber: [f64; M],
    omega: [f64; M],
    /// Segment coefficients per mode: `segments[i]\[s\]` for segments ending at inner node s.
    segments: [[Vector4<f64>; K]; M],
    /// Coefficients of the last segment (ending at l_f) per mode.
    last_segment: [Vector4<f64>; M],
    /// ρA ∫ φ_i dx + Σ m_k φ_i(l_k): the modal force of a unit transverse acceleration.
    load: [f64; M],
    /// How the frequencies were found.
    search: RootSearch,
}

/// Storage for the block LDLᵀ factors of K(β): the inverse Schur pivots and coupling blocks of
/// the inner nodes, and the inverse pivot of the free end.
type PivotStore<'a, const K: usize> = (
    &'a mut [Matrix2<f64>; K],
    &'a mut [Matrix2<f64>; K],
    &'a mut Matrix2<f64>,
);

/// One evaluation of the frequency function at a wavenumber.
#[derive(Debug, Clone, Copy)]
struct Evaluation {
    beta: f64,
    /// J(ω): natural frequencies strictly below ω.
    count: usize,
    /// Σ J₀ of the segments (changes where K(ω) has a pole).
    j0: usize,
    /// det K(ω).
    det: f64,
}

/// Checks module `index` for a bar: [`RvmModule::validate`], at least [`MERGE_TOLERANCE`] l_f
/// from the clamp (closer, the first segment is too short for f64), and mass and inertia at
/// most [`MAX_MODULE_TO_BAR_RATIO`] times the bar's ρAl_f and ρAl_f³. [`ModalBeam::new`] runs
/// it; readers of modules (files, options) call it to name their own field.
pub fn check_module_on_bar(module: &RvmModule, index: usize, bar: &BarParams) -> Result<(), Error> {
    module.validate(index, bar.length)?;
    let nearest = MERGE_TOLERANCE * bar.length;
    if module.position <= nearest {
        return Err(Error::OutOfLimits {
            what: "module position (at least MERGE_TOLERANCE l_f = 3e-4 l_f from the clamp)",
            index,
            value: module.position,
            lower: nearest,
            upper: bar.length,
        });
    }
    let bar_mass = bar.mass_per_length() * bar.length;
    let bar_inertia = bar_mass * bar.length * bar.length;
    for (what, value, scale) in [
        (
            "module mass (at most 1e12 times the bar's mass ρAl_f)",
            module.mass,
            bar_mass,
        ),
        (
            "module inertia (at most 1e12 times ρAl_f³ of the bar)",
            module.inertia,
            bar_inertia,
        ),
    ] {
        if value > MAX_MODULE_TO_BAR_RATIO * scale {
            return Err(Error::OutOfLimits {
                what,
                index,
                value,
                lower: 0.0,
                upper: MAX_MODULE_TO_BAR_RATIO * scale,
            });
        }
    }
    Ok(())
}

impl<const M: usize, const K: usize> ModalBeam<M, K> {
    /// Builds the modal model: validates the bar and the modules, finds the first M natural
    /// frequencies (Wittrick–Williams bracketing, cannot skip a root) and the mass-normalised mode
    /// shapes (eq. 5), signed so that φ_i(l_f) > 0.
    pub fn new(bar: BarParams, modules: [RvmModule; K]) -> Result<Self, Error> {
        let mut beam = Self::unsolved(bar, modules)?;
        beam.solve_exact(RootSearch::Exact)?;
        Ok(beam)
    }

    /// Validates the input and sorts the modules into nodes; no frequency is known yet.
    fn unsolved(bar: BarParams, modules: [RvmModule; K]) -> Result<Self, Error> {
        const { assert!(M > 0, "at least one mode") };
        bar.validate()?;
        // Each field may be valid and their products still under- or overflow (E = 5e-324 with
        // I = 1e300 gave EI/ρA = 0, every frequency 0).
        let speed_squared = bar.flexural_rigidity() / bar.mass_per_length();
        let products = [
            bar.flexural_rigidity(),
            bar.mass_per_length(),
            speed_squared,
        ];
        if !products.iter().all(|v| v.is_finite() && *v > 0.0) {
            return Err(Error::NumericalFailure {
                what: "bar EI, ρA or EI/ρA (the product of valid fields under- or overflows)",
            });
        }
        for (j, module) in modules.iter().enumerate() {
            check_module_on_bar(module, j, &bar)?;
        }
        let mut beam = Self {
            bar,
            modules,
            inner: [Node::EMPTY; K],
            inner_count: 0,
            tip: Node {
                x: bar.length,
                ..Node::EMPTY
            },
            wavenumber: [0.0; M],
            omega: [0.0; M],
            segments: [[Vector4::zeros(); K]; M],
            last_segment: [Vector4::zeros(); M],
            load: [0.0; M],
            search: RootSearch::Exact,
        };
        beam.build_nodes();
        Ok(beam)
    }

    /// The exact path: Wittrick–Williams bisection from zero, regula falsi, shapes by inverse
    /// iteration and Gauss–Legendre mass normalisation (eq. 5).
    fn solve_exact(&mut self, search: RootSearch) -> Result<(), Error> {
        self.search = search;
        self.find_wavenumbers()?;
        let speed = self.speed();
        for i in 0..M {
            let beta = self.wavenumber.get(i).copied().unwrap_or(0.0);
            if let Some(w) = self.omega.get_mut(i) {
                *w = beta * beta * speed;
            }
            self.build_shape(i)?;
        }
        Ok(())
    }

    /// √(EI/ρA): ω = β² times this.
    fn speed(&self) -> f64 {
        ComplexField::sqrt(self.bar.flexural_rigidity() / self.bar.mass_per_length())
    }

    /// Sorts the module positions into nodes, merging modules closer than [`MERGE_TOLERANCE`]
    /// `l_f` to each other (a chain of such neighbours is one node, at their centre of mass) or
    /// to the free end (the free-end node, which stays at l_f); the merged modules keep their
    /// offsets from the node as a rigid first moment and inertia ([`Node`]), so two nodes are
    /// always more than the tolerance apart and the result does not depend on the modules'
    /// order. Modules within the tolerance of the clamp are refused by [`Self::unsolved`].
    fn build_nodes(&mut self) {
        let tolerance = MERGE_TOLERANCE * self.bar.length;
        let mut order: [usize; K] = core::array::from_fn(|j| j);
        order.sort_unstable_by(|a, b| {
            let x = |j: &usize| self.modules.get(*j).map_or(0.0, |m| m.position);
            x(a).total_cmp(&x(b))
        });
        let mut last_position = f64::NEG_INFINITY;
        for module in order.iter().filter_map(|j| self.modules.get(*j)) {
            let count = self.inner_count;
            if self.bar.length - module.position <= tolerance {
                merge_into(&mut self.tip, module, true);
            } else if module.position - last_position <= tolerance && count > 0 {
                if let Some(node) = self.inner.get_mut(count - 1) {
                    merge_into(node, module, false);
                }
            } else if let Some(slot) = self.inner.get_mut(count) {
                *slot = Node::of(module);
                self.inner_count = count + 1;
            }
            last_position = module.position;
        }
    }

    /// Number of nodes (distinct inner module positions plus the free end).
    fn node_count(&self) -> usize {
        self.inner_count + 1
    }

    /// Node `i` (0-based; the last one is the free end).
    fn node(&self, i: usize) -> Node {
        if i < self.inner_count {
            self.inner.get(i).copied().unwrap_or(self.tip)
        } else {
            self.tip
        }
    }

    /// Start and length of segment `s` (segment s ends at node s).
    fn segment_span(&self, s: usize) -> (f64, f64) {
        let start = if s == 0 { 0.0 } else { self.node(s - 1).x };
        let end = self.node(s).x;
        (start, end - start)
    }

    /// Assembles K(β) node by node, block LDLᵀ-factorises it and returns the count and det.
    /// When `store` is given, keeps the Schur pivots' inverses and the coupling blocks.
    fn sweep(&self, beta: f64, mut store: Option<PivotStore<'_, K>>) -> Result<Evaluation, Error> {
        let ei = self.bar.flexural_rigidity();
        let speed2 = ei / self.bar.mass_per_length();
        let omega2 = beta * beta * beta * beta * speed2;
        let nodes = self.node_count();
        let mut j0 = 0usize;
        let mut negatives = 0usize;
        let mut det = 1.0_f64;
        let (_, len0) = self.segment_span(0);
        let mut k_before = segment_stiffness(ei, beta, len0)?;
        j0 += clamped_clamped_count(beta * len0);
        let mut previous: Option<(Matrix2<f64>, Matrix2<f64>)> = None; // (D⁻¹, B)
        for i in 0..nodes {
            let node = self.node(i);
            let mut a: Matrix2<f64> = k_before.fixed_view::<2, 2>(2, 2).into_owned();
            a -= node.mass_matrix() * omega2;
            let mut coupling = Matrix2::zeros();
            if i + 1 < nodes {
                let (_, len) = self.segment_span(i + 1);
                let k_after = segment_stiffness(ei, beta, len)?;
                j0 += clamped_clamped_count(beta * len);
                a += k_after.fixed_view::<2, 2>(0, 0);
                coupling = k_after.fixed_view::<2, 2>(0, 2).into_owned();
                k_before = k_after;
            }
            if let Some((d_inv, b)) = previous {
                a -= b.transpose() * d_inv * b;
            }
            // At an eigenvalue (shape recovery) a pivot may be exactly singular: that is fine.
            let neg = match (negative_count(&a), store.is_some()) {
                (Some(n), _) => n,
                (None, true) => 0,
                (None, false) => {
                    return Err(Error::Singular {
                        what: "dynamic stiffness pivot",
                    })
                }
            };
            negatives += neg;
            det *= a.m11 * a.m22 - a.m12 * a.m21;
            let d_inv = regularised_inverse(&a);
            if let Some((inv_store, coupling_store, last)) = store.as_mut() {
                if i + 1 < nodes {
                    if let Some(slot) = inv_store.get_mut(i) {
                        *slot = d_inv;
                    }
                    if let Some(slot) = coupling_store.get_mut(i) {
                        *slot = coupling;
                    }
                } else {
                    **last = d_inv;
                }
            }
            previous = Some((d_inv, coupling));
        }
        if !det.is_finite() {
            return Err(Error::NumericalFailure {
                what: "dynamic stiffness determinant",
            });
        }
        Ok(Evaluation {
            beta,
            count: j0 + negatives,
            j0,
            det,
        })
    }

    /// Evaluates at `beta`, nudging it by a few ulps if it hits a pole or a singular pivot.
    fn evaluate(&self, beta: f64) -> Result<Evaluation, Error> {
        let mut b = beta;
        let mut last = Error::NumericalFailure {
            what: "frequency function",
        };
        for _ in 0..8 {
            match self.sweep(b, None) {
                Ok(e) => return Ok(e),
                Err(e) => last = e,
            }
            b *= 1.0 + 64.0 * f64::EPSILON;
        }
        Err(last)
    }

    /// Finds the wavenumbers β_1 < … < β_M (ω = β² √(EI/ρA)).
    fn find_wavenumbers(&mut self) -> Result<(), Error> {
        let length = self.bar.length;
        let zero = Evaluation {
            beta: 0.0,
            count: 0,
            j0: 0,
            det: 0.0,
        };
        // The bare cantilever has β_n l < nπ; added mass only lowers the frequencies.
        let mut upper = self.evaluate((M as f64 + 1.0) * core::f64::consts::PI / length)?;
        let mut tries = 0;
        while upper.count < M {
            upper = self.evaluate(upper.beta * 2.0)?;
            tries += 1;
            if tries > 60 {
                return Err(Error::NotConverged {
                    what: "upper frequency bound",
                    iterations: tries,
                    residual: upper.beta,
                });
            }
        }
        let mut lower = [zero; M];
        let mut higher = [upper; M];
        for n in 0..M {
            let (mut lo, mut hi) = match (lower.get(n), higher.get(n)) {
                (Some(l), Some(h)) => (*l, *h),
                _ => break,
            };
            let mut iterations = 0;
            // Bisection on the count until exactly this root is isolated, away from poles.
            let beta = loop {
                iterations += 1;
                if iterations > ROOT_ITERATIONS {
                    return Err(Error::NotConverged {
                        what: "natural frequency bracketing",
                        iterations,
                        residual: hi.beta - lo.beta,
                    });
                }
                if hi.beta - lo.beta <= ROOT_TOLERANCE * hi.beta {
                    break 0.5 * (lo.beta + hi.beta);
                }
                if lo.count == n && hi.count == n + 1 && lo.j0 == hi.j0 && lo.beta > 0.0 {
                    break self.regula_falsi(lo, hi)?;
                }
                let mid = self.evaluate(0.5 * (lo.beta + hi.beta))?;
                // Tighten every later bracket with this evaluation too.
                for (m, (l, h)) in lower.iter_mut().zip(higher.iter_mut()).enumerate() {
                    if mid.count <= m && mid.beta > l.beta {
                        *l = mid;
                    }
                    if mid.count > m && mid.beta < h.beta {
                        *h = mid;
                    }
                }
                if mid.count <= n {
                    lo = mid;
                } else {
                    hi = mid;
                }
            };
            if let Some(slot) = self.wavenumber.get_mut(n) {
                *slot = beta;
            }
        }
        Ok(())
    }

    /// Illinois regula falsi on det K(β) in a bracket holding exactly one simple root and no pole.
    fn regula_falsi(&self, lo: Evaluation, hi: Evaluation) -> Result<f64, Error> {
        let (mut a, mut fa) = (lo.beta, lo.det);
        let (mut b, mut fb) = (hi.beta, hi.det);
        if fa == 0.0 {
            return Ok(a);
        }
        if fb == 0.0 || fa.signum() == fb.signum() {
            return Ok(b);
        }
        let mut side = 0i8;
        let mut c = 0.5 * (a + b);
        for _ in 0..ROOT_ITERATIONS {
            let denominator = fb - fa;
            let mut next = if denominator != 0.0 {
                (a * fb - b * fa) / denominator
            } else {
                0.5 * (a + b)
            };
            if !(next > a && next < b) {
                next = 0.5 * (a + b);
            }
            c = next;
            let fc = match self.sweep(c, None) {
                Ok(e) => e.det,
                Err(_) => return Ok(c),
            };
            if fc == 0.0 {
                return Ok(c);
            }
            if fc.signum() == fb.signum() {
                b = c;
                fb = fc;
                if side == -1 {
                    fa *= 0.5;
                }
                side = -1;
            } else {
                a = c;
                fa = fc;
                if side == 1 {
                    fb *= 0.5;
                }
                side = 1;
            }
            if b - a <= ROOT_TOLERANCE * b {
                return Ok(0.5 * (a + b));
            }
        }
        Ok(c)
    }

    /// Mode shape `i`: nodal values by inverse iteration on K(β_i), segment coefficients from
    /// them, mass normalisation under eq. (5) and the sign convention φ_i(l_f) > 0.
    fn build_shape(&mut self, i: usize) -> Result<(), Error> {
        let beta = self.wavenumber.get(i).copied().unwrap_or(0.0);
        let mut inverses = [Matrix2::zeros(); K];
        let mut couplings = [Matrix2::zeros(); K];
        let mut last_inverse = Matrix2::zeros();
        self.sweep(
            beta,
            Some((&mut inverses, &mut couplings, &mut last_inverse)),
        )?;
        let nodes = self.node_count();
        let (inner_values, tip_value) =
            inverse_iteration(nodes, &inverses, &couplings, last_inverse)?;
        let nodal = |n: usize| -> Vector2<f64> {
            if n + 1 < nodes {
                inner_values.get(n).copied().unwrap_or_else(Vector2::zeros)
            } else {
                tip_value
            }
        };
        // Segment coefficients from the end displacements.
        for s in 0..nodes {
            let (_, len) = self.segment_span(s);
            let left = if s == 0 {
                Vector2::zeros()
            } else {
                nodal(s - 1)
            };
            let right = nodal(s);
            let ends = Vector4::new(left.x, left.y, right.x, right.y);
            let d_inv = end_displacements(beta, len)
                .try_inverse()
                .ok_or(Error::Singular {
                    what: "segment end-displacement matrix at a natural frequency",
                })?;
            self.set_coefficients(i, s, d_inv * ends);
        }
        // Mass normalisation, eq. (5): ρA ∫φ² + Σ (m φ(l_k)² + 𝓘 φ'(l_k)²) = 1.
        let rho_a = self.bar.mass_per_length();
        let mut modal_mass = 0.0;
        let mut load = 0.0;
        for s in 0..nodes {
            let (int_sq, int_phi) = self.segment_integrals(i, s);
            modal_mass += rho_a * int_sq;
            load += rho_a * int_phi;
            let node = self.node(s);
            let v = nodal(s);
            let (node_mass, node_load) = node.modal_terms(&v);
            modal_mass += node_mass;
            load += node_load;
        }
        if !(modal_mass.is_finite() && modal_mass > 0.0) {
            return Err(Error::NumericalFailure { what: "modal mass" });
        }
        let mut factor = 1.0 / ComplexField::sqrt(modal_mass);
        if tip_value.x < 0.0 {
            factor = -factor;
        }
        for s in 0..nodes {
            let c = self.coefficients(i, s) * factor;
            self.set_coefficients(i, s, c);
        }
        if let Some(slot) = self.load.get_mut(i) {
            *slot = load * factor;
        }
        Ok(())
    }

    fn coefficients(&self, mode: usize, segment: usize) -> Vector4<f64> {
        if segment < self.inner_count {
            self.segments
                .get(mode)
                .and_then(|m| m.get(segment))
                .copied()
                .unwrap_or_else(Vector4::zeros)
        } else {
            self.last_segment
                .get(mode)
                .copied()
                .unwrap_or_else(Vector4::zeros)
        }
    }

    fn set_coefficients(&mut self, mode: usize, segment: usize, c: Vector4<f64>) {
        let slot = if segment < self.inner_count {
            self.segments.get_mut(mode).and_then(|m| m.get_mut(segment))
        } else {
            self.last_segment.get_mut(mode)
        };
        if let Some(slot) = slot {
            *slot = c;
        }
    }

    /// (∫ φ_i² dx, ∫ φ_i dx) over segment `s` by Gauss–Legendre on pieces with β h ≤ 1.
    fn segment_integrals(&self, i: usize, s: usize) -> (f64, f64) {
        let (_, len) = self.segment_span(s);
        let beta = self.wavenumber.get(i).copied().unwrap_or(0.0);
        let c = self.coefficients(i, s);
        let pieces = ComplexField::ceil(beta * len).clamp(1.0, 4096.0) as usize;
        let h = len / pieces as f64;
        let mut sq = 0.0;
        let mut lin = 0.0;
        for p in 0..pieces {
            let mid = (p as f64 + 0.5) * h;
            for (x, w) in GAUSS_X.iter().zip(GAUSS_W.iter()) {
                for sign in [-1.0, 1.0] {
                    let xi = mid + sign * x * 0.5 * h;
                    let v = (basis(beta, len, xi).row(0) * c).x;
                    sq += w * 0.5 * h * v * v;
                    lin += w * 0.5 * h * v;
                }
            }
        }
        (sq, lin)
    }

    /// The bar.
    pub fn bar(&self) -> &BarParams {
        &self.bar
    }

    /// The modules, in the order given (the column order of b_δm).
    pub fn modules(&self) -> &[RvmModule; K] {
        &self.modules
    }

    /// Natural frequencies ω_i [rad/s], ascending.
    pub fn omega(&self) -> SVector<f64, M> {
        SVector::from_column_slice(&self.omega)
    }

    /// Natural frequencies f_i = ω_i / 2π \[Hz\].
    pub fn frequencies_hz(&self) -> SVector<f64, M> {
        self.omega() / (2.0 * core::f64::consts::PI)
    }

    /// Dimensionless eigenvalues β_i l_f (1.8751, 4.6941, … for the bare cantilever).
    pub fn lambda(&self) -> SVector<f64, M> {
        SVector::from_column_slice(&self.wavenumber) * self.bar.length
    }

    /// Modal mass matrix M_δ of eq. (7): the identity, by the mass normalisation of eq. (5).
    pub fn mass_matrix(&self) -> nalgebra::SMatrix<f64, M, M> {
        nalgebra::SMatrix::identity()
    }

    /// Modal stiffness matrix K of eq. (7): diag(ω_i²) [1/s²].
    pub fn stiffness_matrix(&self) -> nalgebra::SMatrix<f64, M, M> {
        nalgebra::SMatrix::from_diagonal(&self.omega().component_mul(&self.omega()))
    }

    /// Modal load of a unit transverse acceleration: ρA ∫ φ_i dx + Σ_k m_k φ_i(l_k) [√kg·m].
    /// The gravity force of Sec. IV-A is g_δ = g cos θ times this.
    pub fn modal_load(&self) -> SVector<f64, M> {
        SVector::from_column_slice(&self.load)
    }

    /// Φ(x), Φ'(x), Φ''(x) at `x` ∈ [0, l_f].
    pub fn values_at(&self, x: f64) -> Result<ModeValues<M>, Error> {
        if !(x.is_finite() && (0.0..=self.bar.length).contains(&x)) {
            return Err(Error::OutOfLimits {
                what: "evaluation point on the bar",
                index: 0,
                value: x,
                lower: 0.0,
                upper: self.bar.length,
            });
        }
        let nodes = self.node_count();
        let mut s = 0;
        while s + 1 < nodes && x > self.node(s).x {
            s += 1;
        }
        let (start, len) = self.segment_span(s);
        let xi = (x - start).max(0.0).min(len); // (no `clamp`: it panics on NaN bounds)
        let mut phi = SVector::<f64, M>::zeros();
        let mut dphi = SVector::<f64, M>::zeros();
        let mut ddphi = SVector::<f64, M>::zeros();
        for (i, ((p, d), dd)) in phi
            .iter_mut()
            .zip(dphi.iter_mut())
            .zip(ddphi.iter_mut())
            .enumerate()
        {
            let beta = self.wavenumber.get(i).copied().unwrap_or(0.0);
            let b = basis(beta, len, xi);
            let c = self.coefficients(i, s);
            *p = (b.row(0) * c).x;
            *d = (b.row(1) * c).x;
            *dd = (b.row(2) * c).x;
        }
        let out = ModeValues { phi, dphi, ddphi };
        Ok(out)
    }

    /// Φ(l_j)ᵀ for every module: column j holds φ_1(l_j) … φ_M(l_j).
    pub fn phi_at_modules(&self) -> Result<nalgebra::SMatrix<f64, M, K>, Error> {
        let mut out = nalgebra::SMatrix::<f64, M, K>::zeros();
        for (j, module) in self.modules.iter().enumerate() {
            let v = self.values_at(module.position)?;
            out.set_column(j, &v.phi);
        }
        Ok(out)
    }

    /// Φ'(l_j)ᵀ for every module (column j).
    pub fn dphi_at_modules(&self) -> Result<nalgebra::SMatrix<f64, M, K>, Error> {
        let mut out = nalgebra::SMatrix::<f64, M, K>::zeros();
        for (j, module) in self.modules.iter().enumerate() {
            let v = self.values_at(module.position)?;
            out.set_column(j, &v.dphi);
        }
        Ok(out)
    }
}

/// Nodal shape of the mode at a natural frequency: three inverse iterations x ← K⁻¹ x from ones,
/// with K(β) given by its block LDLᵀ factors (inverse Schur pivots, couplings, last pivot).
/// Returns the inner nodes' (w, w') and the free end's, scaled to unit max-norm.
fn inverse_iteration<const K: usize>(
    nodes: usize,
    inverses: &[Matrix2<f64>; K],
    couplings: &[Matrix2<f64>; K],
    last_inverse: Matrix2<f64>,
) -> Result<([Vector2<f64>; K], Vector2<f64>), Error> {
    let inverse_at = |n: usize| {
        if n + 1 < nodes {
            inverses.get(n).copied().unwrap_or(last_inverse)
        } else {
            last_inverse
        }
    };
    let coupling_at = |n: usize| couplings.get(n).copied().unwrap_or_else(Matrix2::zeros);
    // Inverse iteration: x ← K⁻¹ x, twice, starting from ones.
    let mut inner_values = [Vector2::new(1.0, 1.0); K];
    let mut tip_value = Vector2::new(1.0, 1.0);
    for _ in 0..3 {
        // Forward: y_{n} = r_n − B_{n−1}ᵀ D_{n−1}⁻¹ y_{n−1}; stored in place.
        let mut y_prev = Vector2::zeros();
        for n in 0..nodes {
            let r = if n + 1 < nodes {
                inner_values.get(n).copied().unwrap_or_else(Vector2::zeros)
            } else {
                tip_value
            };
            let y = if n == 0 {
                r
            } else {
                r - coupling_at(n - 1).transpose() * (inverse_at(n - 1) * y_prev)
            };
            if n + 1 < nodes {
                if let Some(slot) = inner_values.get_mut(n) {
                    *slot = y;
                }
            } else {
                tip_value = y;
            }
            y_prev = y;
        }
        // Backward: x_last = D⁻¹ y_last; x_n = D_n⁻¹ (y_n − B_n x_{n+1}).
        tip_value = last_inverse * tip_value;
        let mut x_next = tip_value;
        for n in (0..nodes.saturating_sub(1)).rev() {
            if let Some(slot) = inner_values.get_mut(n) {
                let x = inverse_at(n) * (*slot - coupling_at(n) * x_next);
                *slot = x;
                x_next = x;
            }
        }
        let scale = inner_values
            .iter()
            .take(nodes - 1)
            .chain(core::iter::once(&tip_value))
            .fold(0.0_f64, |m, v| m.max(v.amax()));
        if !(scale.is_finite() && scale > 0.0) {
            return Err(Error::NumericalFailure {
                what: "mode shape inverse iteration",
            });
        }
        for v in inner_values.iter_mut() {
            *v /= scale;
        }
        tip_value /= scale;
    }
    Ok((inner_values, tip_value))
}

#[cfg(test)]
pub(crate) mod tests;
