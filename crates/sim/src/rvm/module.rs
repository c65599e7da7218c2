//! The RVM as an actuator (RVM paper, Sec. II-B): two rotors with the directions u_i and
//! positions r_i of the optimised module design (eq. 1–4, [`aerolink_analysis::rvm::design`]),
//! first-order rotor dynamics and thrust limits. A commanded thrust λ in the direction θ_t of
//! the sagittal plane (θ_t = 0: normal to the bar) is split into rotor thrusts by solving the
//! 2 × 2 system [u₁ u₂]_{xz} [f₁; f₂] = λ (sin θ_t, cos θ_t), then clipped to [f_min, f_max].
//!
//! Rotor parameters (ASSUMED, the paper gives none): time constant 0.03 s, f ∈ [−12, 12] N per
//! rotor (a 5-inch propeller on a 2306 motor at 4S gives about 12 N). The rotors are
//! bidirectional (reversible ESCs and propellers): the optimised directions u₁, u₂ lean ±44°
//! from the bar axis in the sagittal plane, so with one-way rotors the module could only push
//! inside that cone and never normal to the bar; the paper states that θ_t "can be arbitrarily
//! determined", which needs thrust of both signs.

use aerolink_analysis::rvm::design::Design;
use nalgebra::{Matrix2, Vector2, Vector3};

use crate::SimError;

/// Rotor model settings (meaning, unit, default).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotorSettings {
    /// First-order time constant of a rotor's thrust \[s\], default 0.03.
    pub time_constant: f64,
    /// Minimum rotor thrust \[N\], default −12 (bidirectional rotors).
    pub f_min: f64,
    /// Maximum rotor thrust \[N\], default 12.
    pub f_max: f64,
}

impl Default for RotorSettings {
    fn default() -> Self {
        Self {
            time_constant: 0.03,
            f_min: -12.0,
            f_max: 12.0,
        }
    }
}

/// One module's two rotors: geometry, lag state and limits.
#[derive(Debug, Clone, PartialEq)]
pub struct RvmActuator {
    /// Rotor thrust directions u_i in the module frame (x along the bar, z normal).
    pub directions: [Vector3<f64>; 2],
    /// Rotor positions r_i in the module frame \[m\].
    pub positions: [Vector3<f64>; 2],
    /// Rotor settings.
    pub settings: RotorSettings,
    /// Thrust direction θ_t in the sagittal plane \[rad\] (0: normal to the bar).
    pub thrust_angle: f64,
    allocation: Matrix2<f64>,
    thrust: [f64; 2],
    command: [f64; 2],
}

impl RvmActuator {
    /// An actuator from the module design; fails when u₁, u₂ do not span the sagittal plane.
    pub fn new(
        design: &Design,
        settings: RotorSettings,
        thrust_angle: f64,
    ) -> Result<Self, SimError> {
        let v = |a: [f64; 3]| Vector3::new(a[0], a[1], a[2]);
        let [u1, u2] = design.u;
        let [r1, r2] = design.r;
        let directions = [v(u1), v(u2)];
        let positions = [v(r1), v(r2)];
        let m = Matrix2::new(u1[0], u2[0], u1[2], u2[2]);
        let allocation = m.try_inverse().ok_or_else(|| {
            crate::error::invalid(
                "module design rotor directions",
                f64::NAN,
                "spanning the x–z plane",
            )
        })?;
        if !(settings.time_constant > 0.0 && settings.f_max > settings.f_min) {
            return Err(crate::error::invalid(
                "rotor settings time_constant, f_max > f_min",
                settings.time_constant,
                "> 0 with f_max > f_min",
            ));
        }
        Ok(Self {
            directions,
            positions,
            settings,
            thrust_angle,
            allocation,
            thrust: [0.0; 2],
            command: [0.0; 2],
        })
    }

    /// Rotor commands for module thrust λ \[N\] along θ_t, clipped to the limits; a non-finite λ
    /// gives f_min (no NaN reaches a rotor).
    pub fn allocate(&self, lambda: f64) -> [f64; 2] {
        let (s, c) = self.thrust_angle.sin_cos();
        let f = self.allocation * Vector2::new(lambda * s, lambda * c);
        let clip = |x: f64| {
            if x.is_finite() {
                x.clamp(self.settings.f_min, self.settings.f_max)
            } else {
                self.settings.f_min
            }
        };
        [clip(f.x), clip(f.y)]
    }

    /// Sets the module thrust command λ \[N\].
    pub fn command(&mut self, lambda: f64) {
        self.command = self.allocate(lambda);
    }

    /// Advances the rotor lag by `dt` (exact first-order step).
    pub fn advance(&mut self, dt: f64) {
        let a = (-dt / self.settings.time_constant).exp();
        for (f, c) in self.thrust.iter_mut().zip(self.command.iter()) {
            *f = c + (*f - c) * a;
        }
    }

    /// Current rotor thrusts \[N\].
    pub fn rotor_thrusts(&self) -> [f64; 2] {
        self.thrust
    }

    /// Sets the rotor thrusts directly (initial state) \[N\].
    pub fn set_rotor_thrusts(&mut self, f: [f64; 2]) {
        self.thrust = f;
        self.command = f;
    }

    /// Net force the module produces along θ_t \[N\] (its component in the commanded direction).
    pub fn produced_thrust(&self) -> f64 {
        let (s, c) = self.thrust_angle.sin_cos();
        let f = self.directions[0] * self.thrust[0] + self.directions[1] * self.thrust[1];
        f.x * s + f.z * c
    }

    /// Rotor forces (force, point) in the module frame for the physics step.
    pub fn forces(&self) -> Vec<(Vector3<f64>, Vector3<f64>)> {
        (0..2)
            .map(|i| (self.directions[i] * self.thrust[i], self.positions[i]))
            .collect()
    }
}
