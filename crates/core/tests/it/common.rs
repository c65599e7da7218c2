//! Shared helpers of the core's integration tests: a seeded generator and random poses.
#![allow(dead_code, clippy::std_instead_of_core, clippy::indexing_slicing)]

use aerolink_core::multilink::{JointAngles, RobotParams};

/// A small seeded generator (SplitMix64): reproducible test inputs without a dependency.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let u = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }

    /// Uniform index in 0..n.
    pub fn index(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }

    /// Standard normal (Box–Muller).
    pub fn normal(&mut self) -> f64 {
        let u1 = self.uniform(1e-12, 1.0);
        let u2 = self.uniform(0.0, 1.0);
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

/// Random joint angles within the joint limits of `params` (shrunk by `margin`).
pub fn random_joints<const N: usize>(
    rng: &mut Rng,
    params: &RobotParams<N>,
    margin: f64,
) -> JointAngles<N> {
    let mut q = JointAngles::<N>::default();
    for k in 0..N - 1 {
        let j = &params.links[k].joint;
        q.pitch[k] = rng.uniform(j.pitch_limits[0] + margin, j.pitch_limits[1] - margin);
        q.yaw[k] = rng.uniform(j.yaw_limits[0] + margin, j.yaw_limits[1] - margin);
    }
    q
}

/// Random gimbal angles in [−range, range].
pub fn random_angles<const N: usize>(rng: &mut Rng, range: f64) -> [f64; N] {
    let mut a = [0.0; N];
    for v in a.iter_mut() {
        *v = rng.uniform(-range, range);
    }
    a
}
