//! Continuation root search (RVM Sec. III-A, eq. 5): the natural frequencies of a bar whose
//! modules moved a little, found by Newton on det K(β) from the previous configuration's roots.
//!
//! The derivative is analytic: each segment's ∂K/∂β comes from the β-derivative of its basis,
//! and d ln det K / dβ = Σ tr(S_i⁻¹ ∂S_i) is carried through the same block LDLᵀ sweep that gives
//! the Wittrick–Williams count J(ω) and det K(ω). A root is accepted only when J brackets it:
//! one evaluation below it with J = n and one above with J = n + 1, with the same segment count
//! J₀ on both sides (no pole between them), so no root can be skipped. Anything else (the guess
//! too far, a pole between guess and root, no convergence) falls back to the exact search of
//! [`ModalBeam::new`].
//!
//! The shapes then need no quadrature: the nodal vector u comes from inverse iteration on the
//! kept factors, the segment coefficients from D⁻¹, the modal mass of eq. (5) from the exact
//! identity ρA ∫ w² + Σ (m w² + 𝓘 w'²) = −uᵀ ∂K/∂(ω²) u, and ρA ∫ w from the end shears
//! (ρA ω² ∫ w = EI [w''']).

use nalgebra::{Matrix2, SVector, Vector2, Vector4};

use super::segment::{negative_count, regularised_inverse, SegmentAt};
use super::{inverse_iteration, ModalBeam};
use crate::beam::params::{BarParams, RvmModule};
use crate::Error;

/// Newton evaluations per root before the continuation gives up (then: the exact search).
const NEWTON_ITERATIONS: usize = 12;
/// A Newton step below this fraction of β ends the iteration (the root is then x + step, good to
/// ~1e-20 by quadratic convergence; the shapes come from the factors at x, ≤ 1e-12 away).
const NEWTON_ACCEPT: f64 = 1e-12;
/// Once a step is below this fraction of β, a step below [`NEWTON_NOISE`] β that does not
/// shrink tenfold is rounding noise of det K and ends the iteration.
const NEWTON_FLOOR: f64 = 1e-8;
/// Largest rounding noise of a Newton step accepted as such (relative to β).
const NEWTON_NOISE: f64 = 1e-9;
/// Relative distance of a probe placed on the missing side of a converged root.
const PROBE: f64 = 1e-9;

/// How the natural frequencies of a [`ModalBeam`] were found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RootSearch {
    /// The exact search ([`ModalBeam::new`]): Wittrick–Williams bisection from zero, then
    /// regula falsi on det K(ω).
    Exact,
    /// Continuation ([`ModalBeam::new_near`]): Newton on det K(ω) from a guess, each root
    /// bracketed by the Wittrick–Williams count.
    Continued,
    /// [`ModalBeam::new_near`] whose check failed, so the exact search ran instead.
    Fallback,
}

/// The block LDLᵀ factors and the segments of K(β) kept from one evaluation.
#[derive(Debug, Clone, Copy)]
struct Factors<const K: usize> {
    beta: f64,
    inverses: [Matrix2<f64>; K],
    couplings: [Matrix2<f64>; K],
    last_inverse: Matrix2<f64>,
    /// Segments 0 … inner_count − 1 (segment s ends at inner node s).
    segments: [SegmentAt; K],
    /// The segment ending at l_f.
    last_segment: SegmentAt,
}

impl<const K: usize> Factors<K> {
    fn zero() -> Self {
        Self {
            beta: 0.0,
            inverses: [Matrix2::zeros(); K],
            couplings: [Matrix2::zeros(); K],
            last_inverse: Matrix2::zeros(),
            segments: [SegmentAt::zero(); K],
            last_segment: SegmentAt::zero(),
        }
    }
}

/// One evaluation: the count (`None` when a pivot is exactly singular, i.e. β is a root to
/// machine precision), the segments' J₀ and d ln|det K| / dβ.
#[derive(Debug, Clone, Copy)]
struct Point {
    beta: f64,
    count: Option<usize>,
    j0: usize,
    dlog: f64,
}

impl<const M: usize, const K: usize> ModalBeam<M, K> {
    /// Builds the modal model as [`ModalBeam::new`] does, but starts each root search at
    /// `guess` (dimensionless λ_i = β_i l_f, e.g. [`ModalBeam::lambda`] of a neighbouring
    /// configuration, or an extrapolation of several): Newton on det K(ω) with its analytic
    /// derivative, each root checked by the Wittrick–Williams count (no root skipped), shapes
    /// normalised under eq. (5) by −uᵀ ∂K/∂(ω²) u. When a check fails it falls back to the exact
    /// search; [`ModalBeam::root_search`] says which ran. The results agree with
    /// [`ModalBeam::new`] to ~1e-12 relative.
    ///
    /// Errors as [`ModalBeam::new`], and [`Error::InvalidParameter`] when `guess` is not finite,
    /// positive and strictly ascending.
    pub fn new_near(
        bar: BarParams,
        modules: [RvmModule; K],
        guess: &SVector<f64, M>,
    ) -> Result<Self, Error> {
        let mut beam = Self::unsolved(bar, modules)?;
        let mut previous = 0.0;
        for (i, g) in guess.iter().enumerate() {
            if !(g.is_finite() && *g > previous) {
                return Err(Error::InvalidParameter {
                    what: "continuation guess λ_i = β_i l_f (finite, > 0, strictly ascending)",
                    index: i,
                    value: *g,
                });
            }
            previous = *g;
        }
        if beam.solve_continued(guess).is_none() {
            beam.solve_exact(RootSearch::Fallback)?;
        }
        Ok(beam)
    }

    /// How the frequencies were found (exact search, continuation, or continuation that fell
    /// back to the exact search).
    pub fn root_search(&self) -> RootSearch {
        self.search
    }

    /// The continuation path; `None` when any check fails (nothing is kept then).
    fn solve_continued(&mut self, guess: &SVector<f64, M>) -> Option<()> {
        let length = self.bar.length;
        let mut factors = [Factors::<K>::zero(); M];
        let mut roots = [0.0; M];
        let mut floor = 0.0;
        // The point above root n − 1 (count n) is also below root n.
        let mut carried: Option<Point> = None;
        for (n, (slot, kept)) in roots.iter_mut().zip(factors.iter_mut()).enumerate() {
            let g = guess.get(n).copied()? / length;
            let start = g.max(floor * (1.0 + PROBE));
            let (root, above) = self.continued_root(n, start, floor, kept, carried)?;
            *slot = root;
            floor = root;
            carried = Some(above);
        }
        let speed = self.speed();
        for (i, (beta, kept)) in roots.iter().zip(factors.iter()).enumerate() {
            *self.wavenumber.get_mut(i)? = *beta;
            *self.omega.get_mut(i)? = beta * beta * speed;
            self.shape_from_factors(i, kept)?;
        }
        self.search = RootSearch::Continued;
        Some(())
    }

    /// Root n (0-based) by Newton from `start`, above `floor` (root n − 1), bracketed by the
    /// count; `carried` is a point known to have count n (above root n − 1). Keeps the factors
    /// of the last evaluation in `kept`; returns the root and the bracket's upper point.
    fn continued_root(
        &self,
        n: usize,
        start: f64,
        floor: f64,
        kept: &mut Factors<K>,
        carried: Option<Point>,
    ) -> Option<(f64, Point)> {
        let mut x = start;
        let mut below: Option<Point> = None;
        let mut above: Option<Point> = None;
        let mut last_step: Option<f64> = None;
        for _ in 0..NEWTON_ITERATIONS {
            if !(x.is_finite() && x > floor) {
                return None;
            }
            let p = self.evaluate_near(x, Some(kept)).ok()?;
            let Some(count) = p.count else {
                // A pivot is exactly singular: x is a root to machine precision.
                return self.bracketed(n, x, 0.0, below.or(carried), above);
            };
            if count == n {
                if below.is_none_or(|b| p.beta > b.beta) {
                    below = Some(p);
                }
            } else if count == n + 1 {
                if above.is_none_or(|a| p.beta < a.beta) {
                    above = Some(p);
                }
            } else {
                return None; // not next to root n: another root lies between
            }
            let step = -1.0 / p.dlog;
            if !step.is_finite() {
                return None;
            }
            // Accept a small step, or stop where Newton stalls once close to the root: there
            // det K is rounding noise (~1e-13 relative in β, up to ~1e-9 with a very short,
            // stiff segment, where the exact search is no more reproducible), and the count
            // brackets decide.
            let stalled = step.abs() <= NEWTON_NOISE * x
                && last_step
                    .is_some_and(|l| l.abs() <= NEWTON_FLOOR * x && step.abs() > 0.1 * l.abs());
            if step.abs() <= NEWTON_ACCEPT * x || stalled {
                let mut root = if stalled { x } else { x + step };
                if let (Some(l), Some(h)) = (below, above) {
                    root = root.max(l.beta).min(h.beta);
                }
                return self.bracketed(n, root, step, below.or(carried), above);
            }
            let mut next = x + step;
            match (below, above) {
                (Some(l), Some(h)) if !(next > l.beta && next < h.beta) => {
                    next = 0.5 * (l.beta + h.beta);
                }
                (Some(l), None) if next <= l.beta => return None,
                (None, Some(h)) if next >= h.beta => return None,
                _ => {}
            }
            last_step = Some(step);
            x = next;
        }
        None
    }

    /// Confirms that `root` is root n: a point below it with count n and one above it with
    /// count n + 1 (probing a missing side with a count-only evaluation), the same J₀ on both.
    fn bracketed(
        &self,
        n: usize,
        root: f64,
        step: f64,
        below: Option<Point>,
        above: Option<Point>,
    ) -> Option<(f64, Point)> {
        let offset = (PROBE * root).max(16.0 * step.abs());
        let probe = |at: f64, want: usize| -> Option<Point> {
            let q = self.evaluate_near(at, None).ok()?;
            (q.count == Some(want)).then_some(q)
        };
        let hi = match above {
            Some(p) => p,
            None => probe(root + offset, n + 1)?,
        };
        let lo = match below {
            Some(p) if p.j0 == hi.j0 => p,
            _ => probe(root - offset, n)?,
        };
        (lo.j0 == hi.j0 && lo.beta <= root && root <= hi.beta).then_some((root, hi))
    }

    /// Assembles K(β), block LDLᵀ-factorises it and carries d ln|det K| / dβ through the sweep;
    /// keeps the factors and segments in `store`. Without a store only the count is wanted: no
    /// derivative is formed.
    fn evaluate_near(&self, beta: f64, mut store: Option<&mut Factors<K>>) -> Result<Point, Error> {
        let derivative = store.is_some();
        let ei = self.bar.flexural_rigidity();
        let speed2 = ei / self.bar.mass_per_length();
        let omega2 = beta * beta * beta * beta * speed2;
        let domega2 = 4.0 * beta * beta * beta * speed2;
        let nodes = self.node_count();
        if let Some(store) = store.as_deref_mut() {
            store.beta = beta;
        }
        let (_, len0) = self.segment_span(0);
        let mut before = SegmentAt::new(ei, beta, len0, derivative)?;
        let mut j0 = before.j0;
        self.keep_segment(store.as_deref_mut(), 0, before);
        let mut negatives = Some(0usize);
        let mut dlog = 0.0;
        // (D⁻¹, ∂D, B, ∂B) of the previous node.
        let mut previous: Option<[Matrix2<f64>; 4]> = None;
        for i in 0..nodes {
            let node = self.node(i);
            let mut a: Matrix2<f64> = before.k.fixed_view::<2, 2>(2, 2).into_owned();
            let mut da: Matrix2<f64> = before.dk.fixed_view::<2, 2>(2, 2).into_owned();
            let node_mass = node.mass_matrix();
            a -= node_mass * omega2;
            da -= node_mass * domega2;
            let mut coupling = Matrix2::zeros();
            let mut dcoupling = Matrix2::zeros();
            if i + 1 < nodes {
                let (_, len) = self.segment_span(i + 1);
                let after = SegmentAt::new(ei, beta, len, derivative)?;
                j0 += after.j0;
                a += after.k.fixed_view::<2, 2>(0, 0);
                da += after.dk.fixed_view::<2, 2>(0, 0);
                coupling = after.k.fixed_view::<2, 2>(0, 2).into_owned();
                dcoupling = after.dk.fixed_view::<2, 2>(0, 2).into_owned();
                self.keep_segment(store.as_deref_mut(), i + 1, after);
                before = after;
            }
            if let Some([p, dd, b, db]) = previous {
                let pb = p * b;
                a -= b.transpose() * pb;
                if derivative {
                    da -= db.transpose() * pb + pb.transpose() * db - pb.transpose() * dd * pb;
                }
            }
            negatives = match (negatives, negative_count(&a)) {
                (Some(total), Some(here)) => Some(total + here),
                _ => None,
            };
            let d_inv = regularised_inverse(&a);
            if let Some(store) = store.as_deref_mut() {
                dlog += (d_inv * da).trace();
                if i + 1 < nodes {
                    if let Some(slot) = store.inverses.get_mut(i) {
                        *slot = d_inv;
                    }
                    if let Some(slot) = store.couplings.get_mut(i) {
                        *slot = coupling;
                    }
                } else {
                    store.last_inverse = d_inv;
                }
            }
            previous = Some([d_inv, da, coupling, dcoupling]);
        }
        if negatives.is_some() && !dlog.is_finite() {
            return Err(Error::NumericalFailure {
                what: "dynamic stiffness determinant derivative",
            });
        }
        Ok(Point {
            beta,
            count: negatives.map(|n| n + j0),
            j0,
            dlog,
        })
    }

    fn keep_segment(&self, store: Option<&mut Factors<K>>, s: usize, segment: SegmentAt) {
        let Some(store) = store else { return };
        if s < self.inner_count {
            if let Some(slot) = store.segments.get_mut(s) {
                *slot = segment;
            }
        } else {
            store.last_segment = segment;
        }
    }

    /// Mode shape `i` from the factors kept at the last Newton evaluation: nodal values by
    /// inverse iteration, segment coefficients D⁻¹ u, the modal mass of eq. (5) as
    /// −uᵀ ∂K/∂(ω²) u, ρA ∫ φ from the end shears, the sign φ_i(l_f) > 0.
    fn shape_from_factors(&mut self, i: usize, kept: &Factors<K>) -> Option<()> {
        let nodes = self.node_count();
        let (inner, tip) =
            inverse_iteration(nodes, &kept.inverses, &kept.couplings, kept.last_inverse).ok()?;
        let nodal = |n: usize| -> Vector2<f64> {
            if n + 1 < nodes {
                inner.get(n).copied().unwrap_or_else(Vector2::zeros)
            } else {
                tip
            }
        };
        let beta = kept.beta;
        let speed2 = self.bar.flexural_rigidity() / self.bar.mass_per_length();
        let omega2 = beta * beta * beta * beta * speed2;
        let domega2 = 4.0 * beta * beta * beta * speed2;
        let mut modal_mass = 0.0;
        let mut load = 0.0;
        for s in 0..nodes {
            let segment = if s < self.inner_count {
                kept.segments.get(s).copied()?
            } else {
                kept.last_segment
            };
            let left = if s == 0 {
                Vector2::zeros()
            } else {
                nodal(s - 1)
            };
            let right = nodal(s);
            let ends = Vector4::new(left.x, left.y, right.x, right.y);
            let c = segment.d_inv * ends;
            self.set_coefficients(i, s, c);
            // ρA ∫ w² = −eᵀ ∂K/∂(ω²) e on the segment; ρA ∫ w = EI [w''']₀ᴸ / ω².
            modal_mass -= (ends.transpose() * segment.dk * ends).x / domega2;
            let shear = (segment.t.row(0) * c).x + (segment.t.row(2) * c).x;
            load -= shear / omega2;
            let node = self.node(s);
            let (node_mass, node_load) = node.modal_terms(&right);
            modal_mass += node_mass;
            load += node_load;
        }
        if !(modal_mass.is_finite() && modal_mass > 0.0) {
            return None;
        }
        let mut factor = 1.0 / nalgebra::ComplexField::sqrt(modal_mass);
        if tip.x < 0.0 {
            factor = -factor;
        }
        for s in 0..nodes {
            let c = self.coefficients(i, s) * factor;
            self.set_coefficients(i, s, c);
        }
        *self.load.get_mut(i)? = load * factor;
        Some(())
    }
}

#[cfg(test)]
mod tests;
