//! The ground arm holding the bar (RVM paper, Sec. IV-D: "computed torque control for the robot
//! arm"): an n-DoF planar serial arm in the x–z plane, its inverse dynamics by the recursive
//! Newton–Euler algorithm, analytic inverse kinematics for n = 3, and a computed-torque
//! controller τ = M(q)(q̈_d + K_d ė + K_p e + K_i ∫e) + C(q, q̇)q̇ + g(q) with joint torque limits.
//!
//! Default parameters (ASSUMED, a KUKA LBR iiwa 7 R800 folded into its vertical plane, joints
//! A2, A4, A6): link lengths 0.40, 0.40, 0.126 m and torque limits 176, 110, 40 N m from the
//! manufacturer's data sheet (axis torque ratings); link masses 4.0, 3.0, 1.0 kg as uniform
//! rods (assumed; the data sheet gives only the total, 23.9 kg, which includes the base and the
//! out-of-plane links).

use nalgebra::Vector2;

use super::planar::cross2;
use crate::SimError;

/// One link of the planar arm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmLink {
    /// Length from this joint to the next \[m\].
    pub length: f64,
    /// Mass \[kg\].
    pub mass: f64,
    /// Centre of mass along the link from its joint \[m\].
    pub com: f64,
    /// Inertia about the centre of mass, about the joint axis [kg m²].
    pub inertia: f64,
    /// Joint torque limit |τ| ≤ this [N m].
    pub max_torque: f64,
}

impl ArmLink {
    /// A uniform rod of `length` and `mass` with torque limit `max_torque`.
    pub fn rod(length: f64, mass: f64, max_torque: f64) -> Self {
        Self {
            length,
            mass,
            com: length / 2.0,
            inertia: mass * length * length / 12.0,
            max_torque,
        }
    }
}

/// Parameters of the planar arm, base to end-effector.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanarArmParams {
    /// Links, base first (2 or 3).
    pub links: Vec<ArmLink>,
}

impl Default for PlanarArmParams {
    fn default() -> Self {
        Self {
            links: vec![
                ArmLink::rod(0.40, 4.0, 176.0),
                ArmLink::rod(0.40, 3.0, 110.0),
                ArmLink::rod(0.126, 1.0, 40.0),
            ],
        }
    }
}

impl PlanarArmParams {
    /// Checks 2..=3 links with positive length, mass, inertia ≥ 0 and torque limits > 0.
    pub fn validate(&self) -> Result<(), SimError> {
        if !(2..=3).contains(&self.links.len()) {
            return Err(crate::error::invalid(
                "planar arm links",
                self.links.len() as f64,
                "2 or 3",
            ));
        }
        for (i, l) in self.links.iter().enumerate() {
            let ok = l.length.is_finite()
                && l.length > 0.0
                && l.mass.is_finite()
                && l.mass > 0.0
                && l.com.is_finite()
                && l.inertia.is_finite()
                && l.inertia >= 0.0
                && l.max_torque.is_finite()
                && l.max_torque > 0.0;
            if !ok {
                return Err(SimError::Core(aerolink_core::Error::InvalidParameter {
                    what: "arm link length, mass and torque limit (must be > 0 and finite)",
                    index: i,
                    value: f64::NAN,
                }));
            }
        }
        Ok(())
    }

    /// End-effector pose (x, z, ψ) for joints `q`, base at `base`.
    pub fn forward(&self, base: &Vector2<f64>, q: &[f64]) -> (Vector2<f64>, f64) {
        let mut p = *base;
        let mut psi = 0.0;
        for (l, qi) in self.links.iter().zip(q.iter()) {
            psi += qi;
            p += l.length * Vector2::new(psi.cos(), psi.sin());
        }
        (p, psi)
    }

    /// Inverse kinematics of the 3-link arm (elbow with q₂ < 0) for end-effector position `p`
    /// and angle `psi` relative to `base`; `None` out of reach or for other link counts.
    pub fn inverse(&self, base: &Vector2<f64>, p: &Vector2<f64>, psi: f64) -> Option<Vec<f64>> {
        let [l1, l2, l3] = [self.links.first()?, self.links.get(1)?, self.links.get(2)?];
        if self.links.len() != 3 {
            return None;
        }
        let w = p - base - l3.length * Vector2::new(psi.cos(), psi.sin());
        let (a, b) = (l1.length, l2.length);
        let c2 = (w.norm_squared() - a * a - b * b) / (2.0 * a * b);
        if !(-1.0..=1.0).contains(&c2) {
            return None;
        }
        let q2 = -c2.acos();
        let q1 = w.y.atan2(w.x) - (b * q2.sin()).atan2(a + b * q2.cos());
        Some(vec![q1, q2, psi - q1 - q2])
    }

    /// Inverse dynamics τ = M(q) q̈ + C(q, q̇) q̇ + g(q) by recursive Newton–Euler, with a rigid
    /// payload (mass, centre of mass in the end-effector frame, inertia about it) on the last
    /// link and gravity `gravity` along −z.
    pub fn inverse_dynamics(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        payload: &Payload,
        gravity: f64,
    ) -> Vec<f64> {
        let n = self.links.len();
        let mut psi = 0.0;
        let mut omega = 0.0;
        let mut alpha = 0.0;
        // Acceleration of the joint origin; gravity as an upward base acceleration.
        let mut a_origin = Vector2::new(0.0, gravity);
        let mut frames = Vec::with_capacity(n);
        for (i, l) in self.links.iter().enumerate() {
            psi += q.get(i).copied().unwrap_or(0.0);
            omega += qd.get(i).copied().unwrap_or(0.0);
            alpha += qdd.get(i).copied().unwrap_or(0.0);
            let dir = Vector2::new(psi.cos(), psi.sin());
            let normal = Vector2::new(-psi.sin(), psi.cos());
            let acc =
                |r: Vector2<f64>| a_origin + alpha * Vector2::new(-r.y, r.x) - omega * omega * r;
            let mut bodies = vec![(l.mass, dir * l.com, l.inertia)];
            if i + 1 == n {
                let r = dir * (l.length + payload.com[0]) + normal * payload.com[1];
                bodies.push((payload.mass, r, payload.inertia));
            }
            let accs: Vec<(f64, Vector2<f64>, f64, Vector2<f64>)> = bodies
                .into_iter()
                .map(|(m, r, inertia)| (m, r, inertia, acc(r)))
                .collect();
            let r_end = dir * l.length;
            frames.push((accs, r_end, alpha));
            a_origin = acc(r_end);
        }
        let mut tau = vec![0.0; n];
        let mut f_next = Vector2::zeros();
        let mut n_next = -payload.moment;
        for (i, (accs, r_end, alpha_i)) in frames.iter().enumerate().rev() {
            let mut f = f_next;
            let mut moment = cross2(r_end, &f_next) + n_next;
            for (m, r, inertia, a) in accs {
                f += *m * a;
                moment += inertia * alpha_i + cross2(r, &(*m * a));
            }
            if let Some(t) = tau.get_mut(i) {
                *t = moment;
            }
            f_next = f;
            n_next = moment;
        }
        tau
    }
}

/// A rigid payload on the end-effector for the computed-torque model.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Payload {
    /// Mass \[kg\].
    pub mass: f64,
    /// Centre of mass in the end-effector frame (x along the bar, z normal) \[m\].
    pub com: [f64; 2],
    /// Inertia about the centre of mass [kg m²].
    pub inertia: f64,
    /// Pure moment the payload exerts on the end-effector about −y [N m] (besides its weight).
    pub moment: f64,
}

/// Controller gains (meaning, unit, default), in torque units per joint (base first).
///
/// The feedback is in torque units rather than M(q)(K_p e + K_d ė): the arm-only inertia at
/// the wrist (≈ 0.005 kg m²) would make that feedback almost limp, and the bar's root is
/// compliant, so the rigid-bar inertia cannot be used either. Damping is bounded by the
/// explicit step: K_d dt / J < 2.
#[derive(Debug, Clone, PartialEq)]
pub struct ComputedTorqueGains {
    /// Joint stiffness K_p [N m/rad], default [3000, 1500, 300].
    pub stiffness: Vec<f64>,
    /// Joint damping K_d [N m s/rad], default [60, 30, 1.5].
    pub damping: Vec<f64>,
    /// Integral gain K_i [N m/(rad s)], default [2000, 1000, 200].
    pub integral: Vec<f64>,
    /// Integrator clamp |∫e| ≤ this [rad s], default 0.01.
    pub integral_limit: f64,
}

impl Default for ComputedTorqueGains {
    fn default() -> Self {
        Self {
            stiffness: vec![3000.0, 1500.0, 300.0],
            damping: vec![60.0, 30.0, 1.5],
            integral: vec![2000.0, 1000.0, 200.0],
            integral_limit: 0.01,
        }
    }
}

/// The computed-torque controller with its integrator state.
#[derive(Debug, Clone, PartialEq)]
pub struct ComputedTorque {
    /// Gains.
    pub gains: ComputedTorqueGains,
    /// Static load of the bar as an equivalent payload (only its gravity is used).
    pub payload: Payload,
    integral: Vec<f64>,
    /// Number of control updates in which a torque limit clipped a joint.
    pub saturated_updates: u64,
}

impl ComputedTorque {
    /// A controller for `joints` joints.
    pub fn new(gains: ComputedTorqueGains, payload: Payload, joints: usize) -> Self {
        Self {
            gains,
            payload,
            integral: vec![0.0; joints],
            saturated_updates: 0,
        }
    }

    /// Joint torques for the reference (q_d, q̇_d, q̈_d) and the measured (q, q̇), clipped to the
    /// limits; `dt` advances the integrator.
    #[allow(clippy::too_many_arguments)]
    pub fn torques(
        &mut self,
        arm: &PlanarArmParams,
        q_ref: &[f64],
        qd_ref: &[f64],
        qdd_ref: &[f64],
        q: &[f64],
        qd: &[f64],
        gravity: f64,
        dt: f64,
    ) -> Vec<f64> {
        let lim = self.gains.integral_limit;
        let gain = |v: &Vec<f64>, i: usize| v.get(i).or(v.last()).copied().unwrap_or(0.0);
        let mut feedback = Vec::with_capacity(q.len());
        for i in 0..q.len() {
            let e = q_ref.get(i).copied().unwrap_or(0.0) - q.get(i).copied().unwrap_or(0.0);
            let ed = qd_ref.get(i).copied().unwrap_or(0.0) - qd.get(i).copied().unwrap_or(0.0);
            if let Some(s) = self.integral.get_mut(i) {
                *s = (*s + e * dt).clamp(-lim, lim);
            }
            let s = self.integral.get(i).copied().unwrap_or(0.0);
            feedback.push(
                gain(&self.gains.stiffness, i) * e
                    + gain(&self.gains.damping, i) * ed
                    + gain(&self.gains.integral, i) * s,
            );
        }
        // τ = M(q) q̈_d + C(q, q̇) q̇ + g(q) (arm only) + τ_load(q) + feedback.
        let arm_only = arm.inverse_dynamics(q, qd, qdd_ref, &Payload::default(), gravity);
        let zero = vec![0.0; q.len()];
        let with_load = arm.inverse_dynamics(q, &zero, &zero, &self.payload, gravity);
        let without = arm.inverse_dynamics(q, &zero, &zero, &Payload::default(), gravity);
        let tau: Vec<f64> = arm_only
            .iter()
            .zip(with_load.iter().zip(without.iter()))
            .zip(feedback.iter())
            .map(|((a, (b, c)), f)| a + b - c + f)
            .collect();
        let mut clipped = false;
        let out = tau
            .iter()
            .zip(arm.links.iter())
            .map(|(t, l)| {
                let c = if t.is_finite() {
                    t.clamp(-l.max_torque, l.max_torque)
                } else {
                    0.0
                };
                clipped |= c != *t;
                c
            })
            .collect();
        if clipped {
            self.saturated_updates += 1;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    //! RNEA against the closed-form gravity torque and the energy identity; IK inverts FK.
    use super::*;

    #[test]
    fn inverse_kinematics_inverts_forward_kinematics() {
        let arm = PlanarArmParams::default();
        let base = Vector2::new(0.1, 0.9);
        let q = [0.9, -1.7, 0.6];
        let (p, psi) = arm.forward(&base, &q);
        let back = arm.inverse(&base, &p, psi).unwrap_or_default();
        for (a, b) in back.iter().zip(q.iter()) {
            assert!((a - b).abs() < 1e-12, "{back:?} vs {q:?}");
        }
    }

    #[test]
    fn static_torques_match_closed_form_gravity_moments() {
        let arm = PlanarArmParams::default();
        let payload = Payload {
            mass: 1.5,
            com: [0.8, -0.1],
            inertia: 0.3,
            moment: 2.5,
        };
        let q = [0.4, -0.9, 0.3];
        let g = 9.81;
        let tau = arm.inverse_dynamics(&q, &[0.0; 3], &[0.0; 3], &payload, g);
        // Closed form: joint j carries the moment of the weights outboard of it.
        let mut points = Vec::new();
        let mut p = Vector2::zeros();
        let mut psi = 0.0;
        let mut joints = Vec::new();
        for (l, qi) in arm.links.iter().zip(q.iter()) {
            psi += qi;
            joints.push(p);
            let dir = Vector2::new(psi.cos(), psi.sin());
            points.push((joints.len() - 1, p + dir * l.com, l.mass));
            p += dir * l.length;
        }
        let dir = Vector2::new(psi.cos(), psi.sin());
        let normal = Vector2::new(-psi.sin(), psi.cos());
        points.push((2, p + dir * 0.8 + normal * -0.1, payload.mass));
        for (j, pj) in joints.iter().enumerate() {
            let m: f64 = points
                .iter()
                .filter(|(s, _, _)| *s >= j)
                .map(|(_, r, m)| (r.x - pj.x) * m * g)
                .sum::<f64>()
                - payload.moment;
            assert!((tau[j] - m).abs() < 1e-9, "joint {j}: {} vs {m}", tau[j]);
        }
    }

    #[test]
    fn dynamic_torques_satisfy_the_power_balance() {
        // d/dt (kinetic energy) = q̇ᵀ τ without gravity; check by finite differences of the
        // kinetic energy ½ q̇ᵀ M(q) q̇ with M's columns from the RNEA.
        let arm = PlanarArmParams::default();
        let payload = Payload {
            mass: 1.0,
            com: [0.5, 0.0],
            inertia: 0.1,
            moment: 0.0,
        };
        let mass_matrix = |q: &[f64]| {
            let mut m = [[0.0; 3]; 3];
            for c in 0..3 {
                let mut e = [0.0; 3];
                e[c] = 1.0;
                let col = arm.inverse_dynamics(q, &[0.0; 3], &e, &payload, 0.0);
                for r in 0..3 {
                    m[r][c] = col[r];
                }
            }
            m
        };
        let energy = |q: &[f64], qd: &[f64]| {
            let m = mass_matrix(q);
            let mut e = 0.0;
            for r in 0..3 {
                for c in 0..3 {
                    e += 0.5 * qd[r] * m[r][c] * qd[c];
                }
            }
            e
        };
        let q = [0.3, -0.8, 0.5];
        let qd = [0.7, -0.4, 1.1];
        let qdd = [0.2, 0.5, -0.3];
        let tau = arm.inverse_dynamics(&q, &qd, &qdd, &payload, 0.0);
        let power: f64 = tau.iter().zip(qd.iter()).map(|(t, v)| t * v).sum();
        let h = 1e-6;
        let step = |s: f64| {
            let qs: Vec<f64> = (0..3)
                .map(|i| q[i] + s * qd[i] + 0.5 * s * s * qdd[i])
                .collect();
            let vs: Vec<f64> = (0..3).map(|i| qd[i] + s * qdd[i]).collect();
            energy(&qs, &vs)
        };
        let de = (step(h) - step(-h)) / (2.0 * h);
        assert!(
            (de - power).abs() < 1e-6 * power.abs().max(1.0),
            "{de} vs {power}"
        );
    }
}
