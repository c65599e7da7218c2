//! The App. C–D verdicts of the Fig. 6(c) servo region (issue 15 item 6) per (ω_n, ζ) cell, as
//! `examples/servo_region.rs` computes its boundary table: the conventional attitude loop with
//! the servo (D_conv, continuous or sampled at 40 Hz with 0 / 1 period of latency) and the
//! proposed one (eq. 163; sampled with 1 period), on every axis whose torque φ carries
//! (coupling c of eq. 157 from core's `analyse_pose`). Included with `#[path]` by the simulation
//! side (`examples/servo_region_sim.rs` of the root crate and the scenarios' tests) next to
//! `servo_model.rs`, which the includer must declare as the sibling module `servo_model`.
#![allow(dead_code)]

use aerolink_core::control::oscillation::analyse_pose;
use aerolink_core::control::pose::PoseGains;
use aerolink_core::multilink::quad::{fig6c_attitude, NORMAL_FORM};
use aerolink_core::multilink::{JointAngles, RobotModel, DRAGON_QUAD};
use aerolink_core::stability::routh_hurwitz;

use super::servo_model::{
    conventional_attitude_polynomial, proposed_attitude_polynomial, sampled_attitude_radius,
    AttitudeLoop, Method, CONTROL_RATE,
};

/// Which form of the one-axis loop a verdict is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Form {
    /// Continuous (Routh–Hurwitz).
    Continuous,
    /// Sampled at 40 Hz (ZOH) with this many periods of latency (spectral radius ≥ 1).
    Sampled(usize),
}

/// The Fig. 6(c) pose (normal form, `Rx(π/2) Rz(π/4)`) with Table 2's gains and our model's
/// roll inertia: the couplings of the axes whose torque φ carries.
pub struct Fig6c {
    /// Table 2 gains.
    pub gains: PoseGains,
    /// I_φ of the model (eq. 15) [kg m²].
    pub i_phi: f64,
    /// (axis, c) with c ≠ 0.
    pub couplings: Vec<(usize, f64)>,
}

impl Fig6c {
    /// The analysis set-up of `servo_region.rs`.
    pub fn new() -> Result<Self, aerolink_core::Error> {
        let model = RobotModel::new(DRAGON_QUAD)?;
        let q = JointAngles::from_slice(&NORMAL_FORM)?;
        let gains = PoseGains::default();
        let i_phi = model.roll_inertia()[0];
        let probe = analyse_pose(&model, &q, &fig6c_attitude(), &gains, 625.0, 35.0, i_phi)?;
        let couplings = probe
            .axes
            .iter()
            .enumerate()
            .filter(|(_, a)| a.coupling.abs() > 1e-9)
            .map(|(i, a)| (i, a.coupling))
            .collect();
        Ok(Self {
            gains,
            i_phi,
            couplings,
        })
    }

    fn attitude_loop(&self, w: f64, z: f64, axis: usize, c: f64) -> AttitudeLoop {
        let g = &self.gains;
        AttitudeLoop {
            k_p: w * w,
            k_d: 2.0 * z * w,
            k_tau_p: [g.ktau_p.x, g.ktau_p.y, g.ktau_p.z][axis],
            k_tau_i: [g.ktau_i.x, g.ktau_i.y, g.ktau_i.z][axis],
            k_tau_d: [g.ktau_d.x, g.ktau_d.y, g.ktau_d.z][axis],
            c_i_phi: c * self.i_phi,
        }
    }

    /// True when `method`'s attitude loop is unstable on some coupled axis with the servo
    /// k_φ,p = ω_n², k_φ,d = 2 ζ ω_n, in `form`.
    pub fn unstable(&self, method: Method, w: f64, z: f64, form: Form) -> bool {
        self.couplings.iter().any(|&(axis, c)| {
            let l = self.attitude_loop(w, z, axis, c);
            match form {
                Form::Continuous => {
                    let p = match method {
                        Method::Conventional => conventional_attitude_polynomial(&l),
                        Method::Proposed => proposed_attitude_polynomial(&l),
                    };
                    p.map(|p| !routh_hurwitz(&p).stable).unwrap_or(true)
                }
                Form::Sampled(latency) => {
                    sampled_attitude_radius(&l, method, 1.0 / CONTROL_RATE, latency) >= 1.0
                }
            }
        })
    }

    /// The largest ζ of the 0.005 grid (0.005 … 1.5) at which `method` is unstable in `form`
    /// at ω_n = `w` (0: stable on the whole grid) — the boundary table of `servo_region.rs`.
    pub fn boundary(&self, method: Method, w: f64, form: Form) -> f64 {
        (1..=300)
            .map(|k| 0.005 * k as f64)
            .filter(|&z| self.unstable(method, w, z, form))
            .fold(0.0, f64::max)
    }
}
