//! Joint angles of an N-link robot in the paper's order `[pitch_1, yaw_1, …, pitch_{N−1}, yaw_{N−1}]`.

use super::params::RobotParams;
use crate::Error;

/// Joint angles of the N − 1 two-DoF joints \[rad\]. Index i is the joint between link i and i+1;
/// the last entry of each array is unused (stable Rust cannot size an array N − 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointAngles<const N: usize> {
    /// Pitch angles q_{i,pitch} \[rad\].
    pub pitch: [f64; N],
    /// Yaw angles q_{i,yaw} \[rad\].
    pub yaw: [f64; N],
}

impl<const N: usize> Default for JointAngles<N> {
    fn default() -> Self {
        Self {
            pitch: [0.0; N],
            yaw: [0.0; N],
        }
    }
}

impl<const N: usize> JointAngles<N> {
    /// Reads `[pitch_1, yaw_1, …]` (length 2(N−1)); errors on a wrong length or a non-finite value.
    pub fn from_slice(q: &[f64]) -> Result<Self, Error> {
        let expected = 2 * N.saturating_sub(1);
        if q.len() != expected {
            return Err(Error::WrongLength {
                what: "joint angles q",
                expected,
                got: q.len(),
            });
        }
        crate::error::check_finite("joint angles q", q)?;
        let mut out = Self::default();
        for (k, pair) in q.chunks_exact(2).enumerate() {
            if let (Some(p), Some(y), [a, b]) = (out.pitch.get_mut(k), out.yaw.get_mut(k), pair) {
                *p = *a;
                *y = *b;
            }
        }
        Ok(out)
    }

    /// Writes `[pitch_1, yaw_1, …]` into `out` (length 2(N−1)); returns the count written.
    pub fn write_slice(&self, out: &mut [f64]) -> usize {
        let mut n = 0;
        for k in 0..N.saturating_sub(1) {
            if let (Some(p), Some(y)) = (self.pitch.get(k), self.yaw.get(k)) {
                if let Some(slot) = out.get_mut(2 * k) {
                    *slot = *p;
                    n += 1;
                }
                if let Some(slot) = out.get_mut(2 * k + 1) {
                    *slot = *y;
                    n += 1;
                }
            }
        }
        n
    }

    /// Checks finiteness and the joint limits of `params`.
    pub fn check_limits(&self, params: &RobotParams<N>) -> Result<(), Error> {
        for (k, link) in params.links.iter().enumerate().take(N.saturating_sub(1)) {
            let j = &link.joint;
            let p = self.pitch.get(k).copied().unwrap_or(0.0);
            let y = self.yaw.get(k).copied().unwrap_or(0.0);
            for (what, v, l) in [
                ("joint pitch angle", p, j.pitch_limits),
                ("joint yaw angle", y, j.yaw_limits),
            ] {
                if !v.is_finite() {
                    return Err(Error::NonFinite { what, index: k });
                }
                if v < l[0] || v > l[1] {
                    return Err(Error::OutOfLimits {
                        what,
                        index: k,
                        value: v,
                        lower: l[0],
                        upper: l[1],
                    });
                }
            }
        }
        Ok(())
    }
}
