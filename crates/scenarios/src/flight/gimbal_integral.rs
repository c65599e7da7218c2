//! The gimbal integral of the scenarios' controller
//! ([`super::CoreFlightController::set_gimbal_integral`]): each gimbal command plus the integral
//! of its servo's tracking error, for the servos' steady-state error under load.

use aerolink_core::control::allocation::Command;
use aerolink_core::multilink::RobotParams;
use aerolink_sim::sensors::SensorReadings;

/// Gain of the gimbal integral \[1/s\]: a time constant of 1 s, far slower than the gimbal
/// servos (ω_n of tens of rad/s, DRAGON (13)), so that it removes their steady-state error
/// without acting on their dynamics.
pub const GIMBAL_INTEGRAL_GAIN: f64 = 1.0;

/// Largest correction the gimbal integral adds to a gimbal command \[rad\].
pub const GIMBAL_INTEGRAL_LIMIT: f64 = 0.1;

/// The gimbal integral's state: the corrections (φ, θ per rotor) and the allocation's angles
/// of the last step, whose difference from the encoders' reading is integrated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct GimbalIntegral<const N: usize> {
    phi: [f64; N],
    theta: [f64; N],
    last: Option<([f64; N], [f64; N])>,
}

impl<const N: usize> GimbalIntegral<N> {
    /// No correction yet.
    pub(super) fn new() -> Self {
        Self {
            phi: [0.0; N],
            theta: [0.0; N],
            last: None,
        }
    }

    /// Integrates the last step's allocated angles against the encoders' reading and returns
    /// `command`'s gimbal angles plus the corrections, within the gimbal limits of `params`.
    pub(super) fn apply(
        &mut self,
        dt: f64,
        sensors: &SensorReadings<N>,
        command: &Command<N>,
        params: &RobotParams<N>,
    ) -> ([f64; N], [f64; N]) {
        let (mut phi, mut theta) = (command.phi, command.theta);
        // The allocation's angles of the last step are what the encoders should read now.
        let step = |c: &mut f64, wanted: f64, read: f64| {
            let next = *c + GIMBAL_INTEGRAL_GAIN * dt * (wanted - read);
            if next.is_finite() {
                *c = next.clamp(-GIMBAL_INTEGRAL_LIMIT, GIMBAL_INTEGRAL_LIMIT);
            }
        };
        if let Some((wanted_phi, wanted_theta)) = self.last {
            for i in 0..N {
                if let (Some(c), Some(&s), Some(&r)) =
                    (self.phi.get_mut(i), wanted_phi.get(i), sensors.phi.get(i))
                {
                    step(c, s, r);
                }
                if let (Some(c), Some(&s), Some(&r)) = (
                    self.theta.get_mut(i),
                    wanted_theta.get(i),
                    sensors.theta.get(i),
                ) {
                    step(c, s, r);
                }
            }
        }
        for (i, link) in params.links.iter().enumerate() {
            let g = &link.gimbal;
            if let (Some(p), Some(c)) = (phi.get_mut(i), self.phi.get(i)) {
                *p = within_limits(*p + c, g.roll_limits);
            }
            if let (Some(t), Some(c)) = (theta.get_mut(i), self.theta.get(i)) {
                *t = within_limits(*t + c, g.pitch_limits);
            }
        }
        self.last = Some((command.phi, command.theta));
        (phi, theta)
    }
}

/// `x` within `[limits[0], limits[1]]` (validated limits, lower ≤ upper; NaN stays NaN).
fn within_limits(x: f64, limits: [f64; 2]) -> f64 {
    x.max(limits[0]).min(limits[1])
}
