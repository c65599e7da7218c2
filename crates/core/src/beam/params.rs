//! Parameters of the flexible bar, of the RVMs attached to it and of the modal damping
//! (RVM paper, Sec. III-A).

use crate::Error;

/// A uniform Euler–Bernoulli bar clamped at x = 0 (the arm's end-effector), free at `length`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BarParams {
    /// Young's modulus E \[Pa\], > 0.
    pub youngs_modulus: f64,
    /// Second moment of area I of the section about the bending axis \[m⁴\], > 0.
    pub second_moment: f64,
    /// Density ρ [kg/m³], > 0.
    pub density: f64,
    /// Cross-section area A \[m²\], > 0.
    pub area: f64,
    /// Length l_f \[m\], > 0.
    pub length: f64,
}

impl BarParams {
    /// A bar of rectangular section `width × thickness` bending across its thickness:
    /// I = w t³ / 12, A = w t.
    pub fn rectangular(
        youngs_modulus: f64,
        density: f64,
        width: f64,
        thickness: f64,
        length: f64,
    ) -> Self {
        Self {
            youngs_modulus,
            second_moment: width * thickness * thickness * thickness / 12.0,
            density,
            area: width * thickness,
            length,
        }
    }

    /// The paper's experimental bar (Sec. V): 2 m of aluminium (E = 70 GPa, ρ = 2700 kg/m³),
    /// section 40 mm × 3 mm bending across the 3 mm thickness.
    pub fn rvm_paper() -> Self {
        Self::rectangular(70.0e9, 2700.0, 0.040, 0.003, 2.0)
    }

    /// Flexural rigidity EI [N m²].
    pub fn flexural_rigidity(&self) -> f64 {
        self.youngs_modulus * self.second_moment
    }

    /// Mass per unit length ρA [kg/m].
    pub fn mass_per_length(&self) -> f64 {
        self.density * self.area
    }

    /// Checks that every parameter is finite and strictly positive.
    pub fn validate(&self) -> Result<(), Error> {
        let fields = [
            (
                "bar youngs_modulus must be finite and > 0",
                self.youngs_modulus,
            ),
            (
                "bar second_moment must be finite and > 0",
                self.second_moment,
            ),
            ("bar density must be finite and > 0", self.density),
            ("bar area must be finite and > 0", self.area),
            ("bar length must be finite and > 0", self.length),
        ];
        for (what, value) in fields {
            if !(value.is_finite() && value > 0.0) {
                return Err(Error::InvalidParameter {
                    what,
                    index: 0,
                    value,
                });
            }
        }
        Ok(())
    }
}

/// One RVM rigidly attached to the bar, modelled as a point mass with rotary inertia
/// (Sec. III-A jump conditions).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RvmModule {
    /// Attachment position l_j along the bar \[m\], in (0, l_f].
    pub position: f64,
    /// Mass m_{m,j} \[kg\], ≥ 0.
    pub mass: f64,
    /// Rotary inertia 𝓘_{m,j} about the bending axis [kg m²], ≥ 0.
    pub inertia: f64,
    /// Thrust direction θ_{t,j}^L relative to the bar normal \[rad\]; 0 = thrust normal to the bar
    /// (eq. 9: the thrust enters through cos θ_{t,j}^L).
    pub thrust_angle: f64,
}

impl RvmModule {
    /// A module at `position` with mass and inertia and thrust normal to the bar.
    pub fn new(position: f64, mass: f64, inertia: f64) -> Self {
        Self {
            position,
            mass,
            inertia,
            thrust_angle: 0.0,
        }
    }

    /// Checks finiteness, non-negative mass and inertia and `0 < position ≤ length`.
    pub fn validate(&self, index: usize, length: f64) -> Result<(), Error> {
        if !self.position.is_finite() {
            return Err(Error::NonFinite {
                what: "module position",
                index,
            });
        }
        if !(self.mass.is_finite() && self.mass >= 0.0) {
            return Err(Error::InvalidParameter {
                what: "module mass must be finite and >= 0",
                index,
                value: self.mass,
            });
        }
        if !(self.inertia.is_finite() && self.inertia >= 0.0) {
            return Err(Error::InvalidParameter {
                what: "module inertia must be finite and >= 0",
                index,
                value: self.inertia,
            });
        }
        if !self.thrust_angle.is_finite() {
            return Err(Error::NonFinite {
                what: "module thrust_angle",
                index,
            });
        }
        if !(self.position > 0.0 && self.position <= length) {
            return Err(Error::OutOfLimits {
                what: "module position (must lie on the bar, 0 < x <= length)",
                index,
                value: self.position,
                lower: 0.0,
                upper: length,
            });
        }
        Ok(())
    }
}

/// Modal damping added to eq. (10) for the gramian (Sec. IV-C): the damping matrix is diagonal in
/// the mass-normalised modes, entry 2 ζ_i ω_i.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Damping {
    /// The same damping ratio ζ for every mode (ζ ≥ 0).
    Ratio(f64),
    /// Rayleigh damping C = α M + β K, i.e. ζ_i = α / (2 ω_i) + β ω_i / 2 (α, β ≥ 0).
    Rayleigh {
        /// Mass-proportional coefficient α [1/s].
        alpha: f64,
        /// Stiffness-proportional coefficient β \[s\].
        beta: f64,
    },
}

impl Damping {
    /// Damping ratio ζ_i of a mode of natural frequency `omega` [rad/s].
    pub fn ratio_at(&self, omega: f64) -> f64 {
        match *self {
            Damping::Ratio(zeta) => zeta,
            Damping::Rayleigh { alpha, beta } => {
                if omega > 0.0 {
                    0.5 * (alpha / omega + beta * omega)
                } else {
                    0.0
                }
            }
        }
    }

    /// Checks finiteness and non-negativity of the coefficients.
    pub fn validate(&self) -> Result<(), Error> {
        let (a, b) = match *self {
            Damping::Ratio(zeta) => (zeta, 0.0),
            Damping::Rayleigh { alpha, beta } => (alpha, beta),
        };
        for (index, value) in [a, b].into_iter().enumerate() {
            if !(value.is_finite() && value >= 0.0) {
                return Err(Error::InvalidParameter {
                    what: "damping coefficient must be finite and >= 0",
                    index,
                    value,
                });
            }
        }
        Ok(())
    }
}
