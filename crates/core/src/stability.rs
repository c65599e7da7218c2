//! Stability of the linearised loops of the DRAGON paper: the characteristic polynomials of
//! App. C–D (eq. 137, 146–147, 162–163) and of the conventional actuator loop (Sec. 3.1.3,
//! eq. 38–39), a Routh–Hurwitz test, and the β / c I_φ estimates of eq. 166–168.
//!
//! Sign convention: a polynomial is *stable* (Hurwitz) when all its roots lie in the open left
//! half-plane, Re s < 0. The paper's "all poles negative" means the same.
//!
//! Everything is allocation-free: polynomials have a fixed maximum degree
//! [`MAX_DEGREE`] = 7 and are stored as coefficient arrays in **ascending** powers.

use core::ops::Add;

use crate::Error;

/// Largest degree a [`Polynomial`] can have (the loops of App. C–D have degree 5).
pub const MAX_DEGREE: usize = 7;

/// Relative threshold of the Routh table: an entry computed as `(a b − c d)/a` is set to exactly
/// 0 when `|a b − c d| ≤ ROUTH_TOLERANCE (|a b| + |c d|)` (cancellation to round-off level).
/// A zero met this way is treated as a true zero, which is the conservative reading: a
/// polynomial with a root within round-off of the imaginary axis is reported unstable.
pub const ROUTH_TOLERANCE: f64 = 1e-9;

/// Size of the ε that replaces a zero pivot, relative to the largest entry of its row.
pub const ROUTH_EPSILON: f64 = 1e-9;

/// A real polynomial `p(s) = Σ_k c_k s^k` of degree ≤ [`MAX_DEGREE`], coefficients in
/// **ascending** powers (`coeffs()[k]` multiplies `s^k`). The leading coefficient
/// `coeffs()[degree]` is non-zero unless the polynomial is the constant 0, and every
/// coefficient is finite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Polynomial {
    coeffs: [f64; MAX_DEGREE + 1],
    degree: usize,
}

impl Polynomial {
    /// From coefficients in ascending powers (`[c_0, c_1, …]`, at most `MAX_DEGREE + 1` of
    /// them); trailing zeros are dropped. Errors on a non-finite coefficient or too many.
    pub fn from_ascending(coeffs: &[f64]) -> Result<Self, Error> {
        if coeffs.len() > MAX_DEGREE + 1 {
            return Err(Error::WrongLength {
                what: "polynomial coefficients",
                expected: MAX_DEGREE + 1,
                got: coeffs.len(),
            });
        }
        crate::error::check_finite("polynomial coefficients", coeffs)?;
        let mut out = [0.0; MAX_DEGREE + 1];
        for (slot, c) in out.iter_mut().zip(coeffs.iter()) {
            *slot = *c;
        }
        Ok(Self::from_array(out))
    }

    /// From coefficients in descending powers (`[c_n, …, c_1, c_0]`, as written in the paper).
    pub fn from_descending(coeffs: &[f64]) -> Result<Self, Error> {
        if coeffs.len() > MAX_DEGREE + 1 {
            return Err(Error::WrongLength {
                what: "polynomial coefficients",
                expected: MAX_DEGREE + 1,
                got: coeffs.len(),
            });
        }
        crate::error::check_finite("polynomial coefficients", coeffs)?;
        let mut out = [0.0; MAX_DEGREE + 1];
        for (slot, c) in out.iter_mut().zip(coeffs.iter().rev()) {
            *slot = *c;
        }
        Ok(Self::from_array(out))
    }

    fn from_array(coeffs: [f64; MAX_DEGREE + 1]) -> Self {
        let degree = coeffs.iter().rposition(|c| *c != 0.0).unwrap_or(0);
        Self { coeffs, degree }
    }

    /// Coefficients in ascending powers; entries above [`Self::degree`] are 0.
    pub fn coeffs(&self) -> &[f64; MAX_DEGREE + 1] {
        &self.coeffs
    }

    /// Degree (0 for a constant, including the zero polynomial).
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// Coefficient of `s^k` (0 above the degree).
    pub fn coefficient(&self, k: usize) -> f64 {
        self.coeffs.get(k).copied().unwrap_or(0.0)
    }

    /// Value at a real `s` (Horner).
    pub fn eval(&self, s: f64) -> f64 {
        self.coeffs.iter().rev().fold(0.0, |acc, c| acc * s + c)
    }
}

impl Add for Polynomial {
    type Output = Polynomial;

    fn add(self, rhs: Polynomial) -> Polynomial {
        let mut out = [0.0; MAX_DEGREE + 1];
        for ((o, a), b) in out
            .iter_mut()
            .zip(self.coeffs.iter())
            .zip(rhs.coeffs.iter())
        {
            *o = a + b;
        }
        Polynomial::from_array(out)
    }
}

/// Outcome of [`routh_hurwitz`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RouthResult {
    /// All roots in the open left half-plane (Re s < 0).
    pub stable: bool,
    /// Sign changes in the first column = number of roots with Re s > 0 (roots on the
    /// imaginary axis are not counted; see [`routh_hurwitz`] for the degenerate cases).
    pub sign_changes: usize,
    /// A whole row vanished and was replaced by the derivative of its auxiliary polynomial:
    /// the polynomial has roots symmetric about the origin (e.g. on the imaginary axis).
    pub zero_row: bool,
    /// A zero pivot (first-column element, rest of its row non-zero) was replaced by ε.
    pub zero_pivot: bool,
    /// First column of the Routh table, `degree + 1` entries (the rest 0), after the
    /// substitutions above, for a polynomial normalised to a positive leading coefficient.
    pub first_column: [f64; MAX_DEGREE + 1],
}

/// Width of a Routh row: ⌈(MAX_DEGREE + 1)/2⌉ entries plus one zero of padding.
const ROW: usize = MAX_DEGREE / 2 + 2;

/// Routh–Hurwitz test of `poly`.
///
/// The table is built in the usual way, `r_k[j] = (r_{k−1}[0] r_{k−2}[j+1] −
/// r_{k−2}[0] r_{k−1}[j+1]) / r_{k−1}[0]`, entries that cancel to round-off level
/// ([`ROUTH_TOLERANCE`]) being set to 0. Two degenerate cases are handled:
///
/// * **a whole row is zero** (roots symmetric about the origin, e.g. ±jω or ±σ): the row is
///   replaced by the coefficients of `A'(s)`, the derivative of the auxiliary polynomial `A(s)`
///   formed by the row above (auxiliary-polynomial rule). The sign changes still count the
///   roots with Re s > 0; the roots on the imaginary axis make the polynomial unstable;
/// * **only the pivot is zero**: it is replaced by a small positive ε ([`ROUTH_EPSILON`] times
///   the largest entry of its row) and the table continued (ε-method); the sign changes then
///   count the right-half-plane roots in the limit ε → 0⁺. A zero pivot never occurs for a
///   Hurwitz polynomial, so `stable` is `false` in this case whatever the count.
///
/// `stable` is therefore `true` exactly when no degenerate case was met and the whole first
/// column has one sign; it never depends on the value of ε. A constant non-zero polynomial
/// (no roots) is stable; the zero polynomial is not.
pub fn routh_hurwitz(poly: &Polynomial) -> RouthResult {
    let n = poly.degree();
    let lead = poly.coefficient(n);
    let mut first_column = [0.0; MAX_DEGREE + 1];
    if n == 0 {
        let stable = lead != 0.0;
        if let Some(f) = first_column.get_mut(0) {
            *f = lead.abs();
        }
        return RouthResult {
            stable,
            sign_changes: 0,
            zero_row: false,
            zero_pivot: false,
            first_column,
        };
    }
    let sign = if lead < 0.0 { -1.0 } else { 1.0 };
    // Rows 0 and 1 from the coefficients: r_0 = [a_n, a_{n−2}, …], r_1 = [a_{n−1}, a_{n−3}, …].
    let mut prev = [0.0; ROW];
    let mut curr = [0.0; ROW];
    for (j, slot) in prev.iter_mut().enumerate() {
        if let Some(k) = n.checked_sub(2 * j) {
            *slot = sign * poly.coefficient(k);
        }
    }
    for (j, slot) in curr.iter_mut().enumerate() {
        if let Some(k) = n.checked_sub(2 * j + 1) {
            *slot = sign * poly.coefficient(k);
        }
    }
    let mut zero_row = false;
    let mut zero_pivot = false;
    if let Some(f) = first_column.get_mut(0) {
        *f = prev.first().copied().unwrap_or(0.0);
    }
    // Row k (power s^{n−k}) is `curr`; `prev` is row k − 1.
    for k in 1..=n {
        fix_degenerate_row(&mut curr, &prev, n + 1 - k, &mut zero_row, &mut zero_pivot);
        if let Some(f) = first_column.get_mut(k) {
            *f = curr.first().copied().unwrap_or(0.0);
        }
        if k == n {
            break;
        }
        let next = next_row(&prev, &curr);
        prev = curr;
        curr = next;
    }
    let mut sign_changes = 0;
    let mut all_positive = true;
    for pair in first_column.get(..=n).unwrap_or(&[]).windows(2) {
        if let [a, b] = pair {
            if (*a > 0.0) != (*b > 0.0) {
                sign_changes += 1;
            }
        }
    }
    for f in first_column.get(..=n).unwrap_or(&[]) {
        if f.is_nan() || *f <= 0.0 {
            all_positive = false;
        }
    }
    RouthResult {
        stable: all_positive && !zero_row && !zero_pivot,
        sign_changes,
        zero_row,
        zero_pivot,
        first_column,
    }
}

/// `r_{k+1}` from `r_{k−1}` (`above`) and `r_k` (`row`, non-zero pivot), with round-off
/// cancellation set to exactly 0.
fn next_row(above: &[f64; ROW], row: &[f64; ROW]) -> [f64; ROW] {
    let mut out = [0.0; ROW];
    let p = row.first().copied().unwrap_or(0.0);
    let a0 = above.first().copied().unwrap_or(0.0);
    if p == 0.0 {
        return out;
    }
    for (j, slot) in out.iter_mut().enumerate() {
        let x = p * above.get(j + 1).copied().unwrap_or(0.0);
        let y = a0 * row.get(j + 1).copied().unwrap_or(0.0);
        let d = x - y;
        *slot = if d.abs() <= ROUTH_TOLERANCE * (x.abs() + y.abs()) {
            0.0
        } else {
            d / p
        };
    }
    out
}

/// Applies the auxiliary-polynomial rule (whole row zero) or the ε-method (zero pivot) to
/// `row`; `above_power` is the power of s of the first entry of `above`.
fn fix_degenerate_row(
    row: &mut [f64; ROW],
    above: &[f64; ROW],
    above_power: usize,
    zero_row: &mut bool,
    zero_pivot: &mut bool,
) {
    if row.iter().all(|x| *x == 0.0) {
        // A(s) = Σ_j above[j] s^{p − 2j}; the row becomes the coefficients of A'(s).
        *zero_row = true;
        for (j, (slot, a)) in row.iter_mut().zip(above.iter()).enumerate() {
            let power = above_power.saturating_sub(2 * j);
            *slot = if 2 * j <= above_power {
                power as f64 * a
            } else {
                0.0
            };
        }
    }
    let scale = row.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    if let Some(pivot) = row.first_mut() {
        if *pivot == 0.0 {
            *zero_pivot = true;
            *pivot = if scale > 0.0 {
                ROUTH_EPSILON * scale
            } else {
                ROUTH_EPSILON
            };
        }
    }
}

/// The gains of one axis (the one-dimensional gains the paper converts the matrices to).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GainSet {
    /// Servo P gain k_φ,p of the roll actuator (eq. 13) [1/s²]. Default 625 (an illustrative
    /// servo; the paper gives no value).
    pub k_phi_p: f64,
    /// Servo D gain k_φ,d (eq. 13) [1/s]. Default 35 (illustrative).
    pub k_phi_d: f64,
    /// Position P gain k_f,p (eq. 23) [1/s²]. Default 3.6 (Table 2, x/y).
    pub k_f_p: f64,
    /// Position I gain k_f,i (eq. 23) [1/s³]. Default 0.03 (Table 2, x/y).
    pub k_f_i: f64,
    /// Position D gain k_f,d (eq. 23) [1/s]. Default 4 (Table 2, x/y).
    pub k_f_d: f64,
    /// Attitude P gain k_τ,p (eq. 26) [1/s²]. Default 15 (Table 2, roll/pitch).
    pub k_tau_p: f64,
    /// Attitude I gain k_τ,i (eq. 26) [1/s³]. Default 0.3 (Table 2, roll/pitch; printed there
    /// as a second "K_τ,p").
    pub k_tau_i: f64,
    /// Attitude D gain k_τ,d (eq. 26) [1/s]. Default 5 (Table 2).
    pub k_tau_d: f64,
}

impl Default for GainSet {
    fn default() -> Self {
        Self {
            k_phi_p: 625.0,
            k_phi_d: 35.0,
            k_f_p: 3.6,
            k_f_i: 0.03,
            k_f_d: 4.0,
            k_tau_p: 15.0,
            k_tau_i: 0.3,
            k_tau_d: 5.0,
        }
    }
}

impl GainSet {
    fn check(&self) -> Result<(), Error> {
        crate::error::check_finite(
            "gains [k_phi_p, k_phi_d, k_f_p, k_f_i, k_f_d, k_tau_p, k_tau_i, k_tau_d]",
            &[
                self.k_phi_p,
                self.k_phi_d,
                self.k_f_p,
                self.k_f_i,
                self.k_f_d,
                self.k_tau_p,
                self.k_tau_i,
                self.k_tau_d,
            ],
        )
    }
}

/// D(s) of the conventional position loop (eq. 137):
/// `s⁵ + k_φd s⁴ + k_φp (s³ + k_fd s² + k_fp s + k_fi)`.
pub fn conventional_position_polynomial(gains: &GainSet) -> Result<Polynomial, Error> {
    gains.check()?;
    let g = gains;
    Polynomial::from_descending(&[
        1.0,
        g.k_phi_d,
        g.k_phi_p,
        g.k_phi_p * g.k_f_d,
        g.k_phi_p * g.k_f_p,
        g.k_phi_p * g.k_f_i,
    ])
}

/// N'(s) of the proposed position loop (eq. 146):
/// `k_fd (s⁴ + k_φd s³) + k_φp (k_fd s² + k_fp s + k_fi)`.
pub fn proposed_position_numerator(gains: &GainSet) -> Result<Polynomial, Error> {
    gains.check()?;
    let g = gains;
    Polynomial::from_descending(&[
        g.k_f_d,
        g.k_f_d * g.k_phi_d,
        g.k_phi_p * g.k_f_d,
        g.k_phi_p * g.k_f_p,
        g.k_phi_p * g.k_f_i,
    ])
}

/// D'(s) of the proposed position loop (eq. 147): `s⁵ + k_φd s⁴ + k_φp s³ + N'(s)`.
pub fn proposed_position_polynomial(gains: &GainSet) -> Result<Polynomial, Error> {
    let base = Polynomial::from_descending(&[1.0, gains.k_phi_d, gains.k_phi_p, 0.0, 0.0, 0.0])?;
    Ok(base + proposed_position_numerator(gains)?)
}

/// N(s) of the proposed attitude loop (eq. 162) for a coupling `c I_φ` (eq. 157, 168):
/// `k_τd (s⁴ + k_φd s³) + k_φp (k_τd s² + k_τp s + k_τi) − k_φp c I_φ (k_τp s³ + k_τi s²)`.
pub fn proposed_attitude_numerator(gains: &GainSet, c_i_phi: f64) -> Result<Polynomial, Error> {
    gains.check()?;
    crate::error::check_finite("c I_phi", &[c_i_phi])?;
    let g = gains;
    let ci = c_i_phi;
    Polynomial::from_descending(&[
        g.k_tau_d,
        g.k_tau_d * g.k_phi_d - g.k_phi_p * ci * g.k_tau_p,
        g.k_phi_p * g.k_tau_d - g.k_phi_p * ci * g.k_tau_i,
        g.k_phi_p * g.k_tau_p,
        g.k_phi_p * g.k_tau_i,
    ])
}

/// D(s) of the proposed attitude loop (eq. 163): `s⁵ + k_φd s⁴ + k_φp s³ + N(s)`, with N(s) of
/// eq. 162; its s² and s³ coefficients are a_2, a_3 of eq. 164–165.
pub fn proposed_attitude_polynomial(gains: &GainSet, c_i_phi: f64) -> Result<Polynomial, Error> {
    let base = Polynomial::from_descending(&[1.0, gains.k_phi_d, gains.k_phi_p, 0.0, 0.0, 0.0])?;
    Ok(base + proposed_attitude_numerator(gains, c_i_phi)?)
}

/// k' of eq. 39, `k' = k_φp k_τd β I_φ / I_Σ` [1/s]. Errors unless `i_sigma` > 0 and all
/// inputs are finite.
pub fn k_prime(gains: &GainSet, beta: f64, i_phi: f64, i_sigma: f64) -> Result<f64, Error> {
    gains.check()?;
    crate::error::check_finite("[beta, I_phi, I_sigma]", &[beta, i_phi, i_sigma])?;
    if i_sigma <= 0.0 {
        return Err(Error::InvalidParameter {
            what: "I_sigma must be positive",
            index: 0,
            value: i_sigma,
        });
    }
    Ok(gains.k_phi_p * gains.k_tau_d * beta * i_phi / i_sigma)
}

/// Denominator of G(s) of the conventional actuator loop (eq. 38):
/// `s² + (k_φd − k') s + k_φp`.
pub fn conventional_actuator_polynomial(
    gains: &GainSet,
    k_prime: f64,
) -> Result<Polynomial, Error> {
    gains.check()?;
    crate::error::check_finite("k'", &[k_prime])?;
    Polynomial::from_descending(&[1.0, gains.k_phi_d - k_prime, gains.k_phi_p])
}

/// β of eq. 167, `β ≈ 1 / (m_Σ g L)` [rad/(N m)]: the torque-to-roll-angle gain near hover,
/// with L the link length approximating the rotor distance from the CoG. Errors unless all
/// three inputs are positive and finite.
pub fn beta_estimate(total_mass: f64, gravity: f64, link_length: f64) -> Result<f64, Error> {
    crate::error::check_positive("total mass must be positive", 0, total_mass)?;
    crate::error::check_positive("gravity must be positive", 0, gravity)?;
    crate::error::check_positive("link length must be positive", 0, link_length)?;
    Ok(1.0 / (total_mass * gravity * link_length))
}

/// The bound of eq. 168, `c I_φ ≤ I_φ N_r / (m_Σ g L)` (= `I_φ N_r β` with β of eq. 167)
/// \[s²\]. Errors on non-positive mass, gravity, link length, a negative `i_phi` or no rotors.
pub fn c_i_phi_bound(
    i_phi: f64,
    rotor_count: usize,
    total_mass: f64,
    gravity: f64,
    link_length: f64,
) -> Result<f64, Error> {
    let beta = beta_estimate(total_mass, gravity, link_length)?;
    if !(i_phi.is_finite() && i_phi >= 0.0) {
        return Err(Error::InvalidParameter {
            what: "I_phi must be non-negative",
            index: 0,
            value: i_phi,
        });
    }
    if rotor_count == 0 {
        return Err(Error::InvalidParameter {
            what: "rotor count must be positive",
            index: 0,
            value: 0.0,
        });
    }
    Ok(i_phi * rotor_count as f64 * beta)
}

/// The roll-actuator inertia at which the conventional actuator loop loses its damping,
/// `k_φd − k' = 0` (eq. 38–39): `I_φ* = k_φd I_Σ / (k_φp k_τd β)` [kg m²]. Above it G(s) has
/// poles in the right half-plane. Returns +∞ when `k_φp k_τd β ≤ 0` (k' never grows) and 0
/// when `k_φd ≤ 0` (unstable for any I_φ). Errors unless `i_sigma` > 0 and inputs are finite.
pub fn critical_roll_inertia(gains: &GainSet, beta: f64, i_sigma: f64) -> Result<f64, Error> {
    gains.check()?;
    crate::error::check_finite("beta", &[beta])?;
    crate::error::check_positive("I_sigma must be positive", 0, i_sigma)?;
    if gains.k_phi_d <= 0.0 {
        return Ok(0.0);
    }
    let rate = gains.k_phi_p * gains.k_tau_d * beta;
    if rate.is_nan() || rate <= 0.0 {
        return Ok(f64::INFINITY);
    }
    let i = gains.k_phi_d * i_sigma / rate;
    if i.is_finite() {
        Ok(i)
    } else {
        Ok(f64::INFINITY)
    }
}

/// Stability of every loop for one axis, gain set and inertia (eq. 38–39, 137, 147, 163).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StabilityReport {
    /// k' of eq. 39 [1/s].
    pub k_prime: f64,
    /// Damping margin `k_φd − k'` of G(s) (eq. 38) [1/s]; the conventional actuator loop is
    /// stable iff it is positive (with k_φp > 0).
    pub margin: f64,
    /// The coupling c I_φ used for eq. 162–163 \[s²\].
    pub c_i_phi: f64,
    /// G(s) of eq. 38 (conventional method, actuator with D term through φ) is stable.
    pub conventional_actuator_stable: bool,
    /// D(s) of eq. 137 (conventional position loop) is stable.
    pub conventional_position_stable: bool,
    /// D'(s) of eq. 147 (proposed position loop) is stable.
    pub proposed_position_stable: bool,
    /// D(s) of eq. 163 (proposed attitude loop) is stable.
    pub proposed_attitude_stable: bool,
    /// Routh–Hurwitz details of G(s)'s denominator (eq. 38).
    pub conventional_actuator: RouthResult,
    /// Routh–Hurwitz details of eq. 137.
    pub conventional_position: RouthResult,
    /// Routh–Hurwitz details of eq. 147.
    pub proposed_position: RouthResult,
    /// Routh–Hurwitz details of eq. 163.
    pub proposed_attitude: RouthResult,
}

/// Analyses one axis: k' (eq. 39) from β, I_φ and I_Σ, then Routh–Hurwitz on G(s) (eq. 38),
/// D(s) (eq. 137), D'(s) (eq. 147) and the attitude D(s) (eq. 163) with the coupling
/// `c_i_phi` (e.g. the bound [`c_i_phi_bound`] of eq. 168, or 0 as in the first step of the
/// paper's gain search). Errors on non-finite inputs or `i_sigma` ≤ 0.
pub fn analyse(
    gains: &GainSet,
    beta: f64,
    i_phi: f64,
    i_sigma: f64,
    c_i_phi: f64,
) -> Result<StabilityReport, Error> {
    let kp = k_prime(gains, beta, i_phi, i_sigma)?;
    let conventional_actuator = routh_hurwitz(&conventional_actuator_polynomial(gains, kp)?);
    let conventional_position = routh_hurwitz(&conventional_position_polynomial(gains)?);
    let proposed_position = routh_hurwitz(&proposed_position_polynomial(gains)?);
    let proposed_attitude = routh_hurwitz(&proposed_attitude_polynomial(gains, c_i_phi)?);
    Ok(StabilityReport {
        k_prime: kp,
        margin: gains.k_phi_d - kp,
        c_i_phi,
        conventional_actuator_stable: conventional_actuator.stable,
        conventional_position_stable: conventional_position.stable,
        proposed_position_stable: proposed_position.stable,
        proposed_attitude_stable: proposed_attitude.stable,
        conventional_actuator,
        conventional_position,
        proposed_position,
        proposed_attitude,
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

    fn poly(desc: &[f64]) -> Polynomial {
        Polynomial::from_descending(desc).unwrap()
    }

    #[test]
    fn coefficient_order_and_degree() {
        let p = poly(&[2.0, 0.0, -1.0, 3.0]);
        assert_eq!(p.degree(), 3);
        assert_eq!(&p.coeffs()[..4], &[3.0, -1.0, 0.0, 2.0]);
        assert_eq!(
            p,
            Polynomial::from_ascending(&[3.0, -1.0, 0.0, 2.0, 0.0]).unwrap()
        );
        // p(2) = 16 − 2 + 3.
        assert_eq!(p.eval(2.0), 17.0);
        assert!(Polynomial::from_ascending(&[1.0; 9]).is_err());
        assert!(Polynomial::from_ascending(&[f64::NAN]).is_err());
    }

    #[test]
    fn textbook_tables() {
        // (s + 1)(s + 2)(s + 3): stable.
        let r = routh_hurwitz(&poly(&[1.0, 6.0, 11.0, 6.0]));
        assert!(r.stable && r.sign_changes == 0);
        // s³ + s² + 2 s + 8 = (s + 2)(s² − s + 4): two RHP roots.
        let r = routh_hurwitz(&poly(&[1.0, 1.0, 2.0, 8.0]));
        assert!(!r.stable);
        assert_eq!(r.sign_changes, 2);
        // Zero pivot (ε-method): s⁴ + s³ + 2 s² + 2 s + 3 has two RHP roots.
        let r = routh_hurwitz(&poly(&[1.0, 1.0, 2.0, 2.0, 3.0]));
        assert!(!r.stable && r.zero_pivot && !r.zero_row);
        assert_eq!(r.sign_changes, 2);
        // Zero row: s⁴ + 5 s² + 4 = (s² + 1)(s² + 4), roots on the axis, none in the RHP.
        let r = routh_hurwitz(&poly(&[1.0, 0.0, 5.0, 0.0, 4.0]));
        assert!(!r.stable && r.zero_row);
        assert_eq!(r.sign_changes, 0);
        // Root at the origin: s (s + 1).
        let r = routh_hurwitz(&poly(&[1.0, 1.0, 0.0]));
        assert!(!r.stable && r.sign_changes == 0);
        // Negative leading coefficient: −(s + 1) is stable.
        assert!(routh_hurwitz(&poly(&[-1.0, -1.0])).stable);
        // Constants.
        assert!(routh_hurwitz(&poly(&[2.0])).stable);
        assert!(!routh_hurwitz(&poly(&[0.0])).stable);
    }

    #[test]
    fn paper_position_loop_with_table2_gains_is_stable() {
        let g = GainSet::default();
        let d = conventional_position_polynomial(&g).unwrap();
        // s⁵ + 35 s⁴ + 625 s³ + 2500 s² + 2250 s + 18.75, written out by hand.
        assert_eq!(&d.coeffs()[..6], &[18.75, 2250.0, 2500.0, 625.0, 35.0, 1.0]);
        assert!(routh_hurwitz(&d).stable);
        // D'(s) = s⁵ + (k_φd + k_fd) s⁴ + (k_φp + k_fd k_φd) s³ + k_φp k_fd s² + …
        let dp = proposed_position_polynomial(&g).unwrap();
        assert_eq!(
            &dp.coeffs()[..6],
            &[18.75, 2250.0, 2500.0, 765.0, 39.0, 1.0]
        );
        assert!(routh_hurwitz(&dp).stable);
    }

    #[test]
    fn attitude_coefficients_match_eq_164_165() {
        let g = GainSet::default();
        let ci = 0.01;
        let d = proposed_attitude_polynomial(&g, ci).unwrap();
        let a2 = g.k_phi_p * (g.k_tau_d - ci * g.k_tau_i);
        let a3 = g.k_phi_d * g.k_tau_d + g.k_phi_p - ci * g.k_phi_p * g.k_tau_p;
        assert!((d.coefficient(2) - a2).abs() < 1e-12);
        assert!((d.coefficient(3) - a3).abs() < 1e-12);
        assert_eq!(d.coefficient(5), 1.0);
        assert_eq!(d.coefficient(4), g.k_phi_d + g.k_tau_d);
    }

    #[test]
    fn beta_and_bound_follow_eq_167_168() {
        let b = beta_estimate(7.355, 9.80665, 0.424).unwrap();
        assert!((b * 7.355 * 9.80665 * 0.424 - 1.0).abs() < 1e-15);
        let c = c_i_phi_bound(0.0048, 4, 7.355, 9.80665, 0.424).unwrap();
        assert!((c - 0.0048 * 4.0 * b).abs() < 1e-18);
        assert!(beta_estimate(0.0, 9.8, 0.4).is_err());
        assert!(c_i_phi_bound(0.01, 0, 7.0, 9.8, 0.4).is_err());
    }

    #[test]
    fn critical_inertia_zeroes_the_margin() {
        let g = GainSet::default();
        let (beta, i_sigma) = (0.03, 0.4);
        let ic = critical_roll_inertia(&g, beta, i_sigma).unwrap();
        let kp = k_prime(&g, beta, ic, i_sigma).unwrap();
        assert!((g.k_phi_d - kp).abs() < 1e-12);
        let none = GainSet { k_tau_d: 0.0, ..g };
        assert_eq!(
            critical_roll_inertia(&none, beta, i_sigma).unwrap(),
            f64::INFINITY
        );
        assert!(critical_roll_inertia(&g, beta, 0.0).is_err());
    }
}
