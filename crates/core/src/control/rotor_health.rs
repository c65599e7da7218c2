//! Rotor-failure detection from the momentum observer's residual (DRAGON (103)–(104)), for
//! the allocation over the remaining rotors
//! ([`crate::control::allocation::Allocator::set_rotors_out`]).
//!
//! A rotor that gives less thrust than it is commanded looks, to the momentum observer, like
//! an external wrench: rotor i losing δ_i of its thrust adds `−q_i δ_i`, where
//! `q_i = [{W}R_{CoG} u_i; p_i × u_i]` is its wrench per newton (eq. 3; u_i the thrust
//! direction, p_i the rotor's position, CoG frame). The monitor runs its own observer of
//! eq. 104 (faster than the one Alg. 2 uses: a rotor must be found within a fraction of a
//! second) and tests one hypothesis per rotor, "rotor i alone lost δ_i":
//!
//! ```text
//! δ_i = argmin ‖W (ŵ_ex + q_i δ_i)‖,   W = diag(1, 1, 1, 1/ℓ, 1/ℓ, 1/ℓ),
//! ```
//!
//! (ℓ the RMS lever arm of the rotors, so that forces and torques weigh alike). The rotor whose
//! hypothesis leaves the least of the residual unexplained is the suspect, and `δ_i / λ_i`
//! (λ_i the thrust commanded in the last period) the share of thrust it lost. A rotor whose loss stays above [`RotorMonitorConfig::fail_fraction`] for
//! [`RotorMonitorConfig::confirm_time`] while the fit explains the residual (an external push
//! is a wrench that no loss of thrust explains) is marked failed and stays so until
//! [`RotorMonitor::reset`]: the latch and the confirmation time are the hysteresis, so noise
//! does not toggle it. Everything is on the stack; nothing allocates.

use nalgebra::{Matrix3, Vector3, Vector6};

use super::observer::{ExternalWrenchObserver, ObserverConfig};
use super::pose::RigidState;
use crate::multilink::Kinematics;
use crate::Error;

/// Settings of the [`RotorMonitor`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotorMonitorConfig {
    /// Gain K_w of the monitor's own momentum observer (eq. 104) \[1/s\], default 20 on every
    /// axis (time constant 50 ms; Alg. 2's observer of Table 2 has 0.2 / 0.4 s).
    pub observer_gain: Vector6<f64>,
    /// Share of its commanded thrust a rotor must have lost to count as failed, default 0.5.
    pub fail_fraction: f64,
    /// Share of lost thrust above which a rotor is reported weak, default 0.2.
    pub weak_fraction: f64,
    /// How long a loss must last before the rotor is marked \[s\], default 0.05.
    pub confirm_time: f64,
    /// Largest share of the weighted residual the loss fit may leave unexplained for a loss
    /// to count, default 0.5 (a push sideways is not a loss of thrust).
    pub max_unexplained: f64,
    /// Rotors commanded less than this are not judged \[N\], default 1.
    pub min_thrust: f64,
    /// Rotors that must remain: no rotor is marked out when fewer would be left, default 3
    /// (two-axis gimbals: the single stage the allocator runs with rotors out has 3 (N − k)
    /// coordinates, and fewer than three rotors cannot meet the wrench's six in general).
    pub min_rotors: usize,
}

impl Default for RotorMonitorConfig {
    fn default() -> Self {
        Self {
            observer_gain: Vector6::repeat(20.0),
            fail_fraction: 0.5,
            weak_fraction: 0.2,
            confirm_time: 0.05,
            max_unexplained: 0.5,
            min_thrust: 1.0,
            min_rotors: 3,
        }
    }
}

impl RotorMonitorConfig {
    /// Checks the settings: gains finite and > 0, 0 < weak ≤ fail ≤ 1, times and thrust ≥ 0
    /// and finite, 0 < max_unexplained ≤ 1.
    pub fn validate(&self) -> Result<(), Error> {
        ObserverConfig {
            gain: self.observer_gain,
        }
        .validate()?;
        let fraction = |what: &'static str, v: f64, low: f64| {
            if v.is_finite() && v > low && v <= 1.0 {
                Ok(())
            } else {
                Err(Error::InvalidParameter {
                    what,
                    index: 0,
                    value: v,
                })
            }
        };
        fraction(
            "rotor monitor fail_fraction (0, 1]",
            self.fail_fraction,
            0.0,
        )?;
        fraction(
            "rotor monitor weak_fraction (0, 1]",
            self.weak_fraction,
            0.0,
        )?;
        fraction(
            "rotor monitor max_unexplained (0, 1]",
            self.max_unexplained,
            0.0,
        )?;
        if self.weak_fraction > self.fail_fraction {
            return Err(Error::InvalidParameter {
                what: "rotor monitor weak_fraction (must be <= fail_fraction)",
                index: 0,
                value: self.weak_fraction,
            });
        }
        for (what, v) in [
            ("rotor monitor confirm_time (>= 0)", self.confirm_time),
            ("rotor monitor min_thrust (>= 0)", self.min_thrust),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::InvalidParameter {
                    what,
                    index: 0,
                    value: v,
                });
            }
        }
        Ok(())
    }
}

/// What the monitor concluded about one rotor.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RotorHealth {
    /// Gives what it is commanded (or is not judged: commanded below the minimum thrust).
    #[default]
    Healthy,
    /// Has lost more than [`RotorMonitorConfig::weak_fraction`] of its thrust for the
    /// confirmation time; still allocated.
    Weak,
    /// Has lost more than [`RotorMonitorConfig::fail_fraction`]; marked out (latched).
    Failed,
}

impl RotorHealth {
    /// Lower-case name (`healthy`, `weak`, `failed`) for logs and JSON.
    pub fn as_str(&self) -> &'static str {
        match self {
            RotorHealth::Healthy => "healthy",
            RotorHealth::Weak => "weak",
            RotorHealth::Failed => "failed",
        }
    }
}

/// Rotor-failure detection on the momentum observer's residual (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotorMonitor<const N: usize> {
    config: RotorMonitorConfig,
    observer: ExternalWrenchObserver,
    loss: [f64; N],
    unexplained: f64,
    failing_for: [f64; N],
    weak_for: [f64; N],
    health: [RotorHealth; N],
}

impl<const N: usize> RotorMonitor<N> {
    /// A monitor with every rotor healthy; errors on invalid settings or N > 6 (six wrench
    /// components cannot tell more than six rotors apart).
    pub fn new(config: RotorMonitorConfig) -> Result<Self, Error> {
        config.validate()?;
        if N > 6 {
            return Err(Error::InvalidParameter {
                what: "rotor monitor: at most 6 rotors (a 6-D wrench residual)",
                index: 0,
                value: N as f64,
            });
        }
        Ok(Self {
            config,
            observer: ExternalWrenchObserver::new(ObserverConfig {
                gain: config.observer_gain,
            })?,
            loss: [0.0; N],
            unexplained: 0.0,
            failing_for: [0.0; N],
            weak_for: [0.0; N],
            health: [RotorHealth::Healthy; N],
        })
    }

    /// The settings.
    pub fn config(&self) -> &RotorMonitorConfig {
        &self.config
    }

    /// Every rotor healthy again, the observer restarted (e.g. after a repair or a landing).
    pub fn reset(&mut self) {
        self.observer.reset();
        self.loss = [0.0; N];
        self.unexplained = 0.0;
        self.failing_for = [0.0; N];
        self.weak_for = [0.0; N];
        self.health = [RotorHealth::Healthy; N];
    }

    /// Each rotor's health.
    pub fn health(&self) -> &[RotorHealth; N] {
        &self.health
    }

    /// The rotors marked failed (`true`), for
    /// [`crate::control::allocation::Allocator::set_rotors_out`].
    pub fn rotors_out(&self) -> [bool; N] {
        self.health.map(|h| h == RotorHealth::Failed)
    }

    /// The estimated share of its commanded thrust each rotor lost at the last update (0 for
    /// rotors not judged).
    pub fn loss(&self) -> &[f64; N] {
        &self.loss
    }

    /// The share of the weighted observer residual the loss fit left unexplained at the last
    /// update (0 when there was no residual to explain).
    pub fn unexplained(&self) -> f64 {
        self.unexplained
    }

    /// The monitor's observer estimate ŵ_ex `[{W}f; {CoG}τ]` (eq. 104).
    pub fn residual(&self) -> Vector6<f64> {
        self.observer.estimate()
    }

    /// One update, `dt` \[s\] after the previous one: `kin` is the robot at the measured
    /// angles, `state` the CoG state, `mass` / `inertia` the model (eq. 19–20, with a payload
    /// if one is carried), `commanded` the thrusts \[N\] held since the previous update. Returns
    /// the rotors marked out. The first update only starts the observer.
    #[allow(clippy::too_many_arguments)]
    pub fn update(
        &mut self,
        kin: &Kinematics<N>,
        state: &RigidState,
        mass: f64,
        inertia: &Matrix3<f64>,
        commanded: &[f64; N],
        gravity: f64,
        dt: f64,
    ) -> Result<[bool; N], Error> {
        crate::error::check_finite("rotor monitor commanded thrust", commanded)?;
        let applied = crate::multilink::wrench::achieved_wrench(kin, commanded);
        let residual = self
            .observer
            .update(mass, inertia, state, &applied, gravity, dt)?;
        self.fit(kin, &state.attitude, commanded, &residual);
        let out_now = self
            .health
            .iter()
            .filter(|h| **h == RotorHealth::Failed)
            .count();
        let mut candidate: Option<(usize, f64)> = None;
        let explained = self.unexplained <= self.config.max_unexplained;
        for i in 0..N {
            let (Some(&loss), Some(failing), Some(weak), Some(health)) = (
                self.loss.get(i),
                self.failing_for.get_mut(i),
                self.weak_for.get_mut(i),
                self.health.get_mut(i),
            ) else {
                continue;
            };
            if *health == RotorHealth::Failed {
                continue;
            }
            *failing = if explained && loss > self.config.fail_fraction {
                *failing + dt
            } else {
                0.0
            };
            if explained && loss > self.config.weak_fraction {
                *weak += dt;
            } else if loss < 0.5 * self.config.weak_fraction {
                *weak = 0.0;
            }
            *health = if *weak >= self.config.confirm_time {
                RotorHealth::Weak
            } else {
                RotorHealth::Healthy
            };
            if *failing >= self.config.confirm_time && candidate.is_none_or(|(_, l)| loss > l) {
                candidate = Some((i, loss));
            }
        }
        // One rotor at a time, and never below the rotors the allocation needs.
        if let Some((i, _)) = candidate {
            if N.saturating_sub(out_now + 1) >= self.config.min_rotors {
                if let Some(h) = self.health.get_mut(i) {
                    *h = RotorHealth::Failed;
                }
            }
        }
        Ok(self.rotors_out())
    }

    /// The loss fit of the module docs over the rotors commanded at least the minimum thrust
    /// and not yet failed, one hypothesis per rotor (a single rotor losing thrust): rotor i
    /// alone explains the residual with `δ_i = −q_iᵀ r / q_iᵀ q_i` (weighted) and leaves
    /// `‖r + q_i δ_i‖ / ‖r‖` unexplained. The rotor that explains most is kept; the others
    /// report no loss. (Fitting all rotors at once is not enough: four vertical thrusts in a
    /// plane span only f_z, τ_x, τ_y, and one rotor's loss equals a combination of the other
    /// three's gains and losses.)
    fn fit(
        &mut self,
        kin: &Kinematics<N>,
        attitude: &Matrix3<f64>,
        commanded: &[f64; N],
        residual: &Vector6<f64>,
    ) {
        self.loss = [0.0; N];
        self.unexplained = 0.0;
        let lever_sq = kin
            .thrust_torques
            .iter()
            .map(|t| t.norm_squared())
            .sum::<f64>()
            / (N.max(1) as f64);
        let lever = crate::math::sqrt(lever_sq);
        if !(lever > 1e-6 && lever.is_finite()) {
            return;
        }
        let weigh = |w: &Vector6<f64>| {
            let mut v = *w;
            for t in v.iter_mut().skip(3) {
                *t /= lever;
            }
            v
        };
        let r = weigh(residual);
        let r_norm = crate::math::norm(&r);
        if !(r_norm > 0.0 && r_norm.is_finite()) {
            return;
        }
        let mut best: Option<(usize, f64, f64)> = None;
        for i in 0..N {
            let (Some(&l), Some(h), Some(u), Some(t)) = (
                commanded.get(i),
                self.health.get(i),
                kin.thrust_directions.get(i),
                kin.thrust_torques.get(i),
            ) else {
                continue;
            };
            if l < self.config.min_thrust || *h == RotorHealth::Failed {
                continue;
            }
            let force_world: Vector3<f64> = attitude * u;
            let q = weigh(&Vector6::new(
                force_world.x,
                force_world.y,
                force_world.z,
                t.x,
                t.y,
                t.z,
            ));
            let qq = q.dot(&q);
            if !(qq > 0.0 && qq.is_finite()) {
                continue;
            }
            // ŵ_ex ≈ −q_i δ_i.
            let delta = -q.dot(&r) / qq;
            let left = crate::math::norm(&(r + q * delta)) / r_norm;
            if best.is_none_or(|(_, _, u)| left < u) {
                best = Some((i, delta / l, left));
            }
        }
        match best {
            Some((i, share, left)) if share.is_finite() && left.is_finite() => {
                if let Some(slot) = self.loss.get_mut(i) {
                    *slot = share;
                }
                self.unexplained = left;
            }
            _ => self.unexplained = 1.0,
        }
    }
}
