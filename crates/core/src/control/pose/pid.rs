//! `sat(·)` of the pose controller (DRAGON (23)–(30), (40)–(44)): the source controller's
//! per-axis PID with its error clamp, term limits, sum limit, integral clamp and conditional
//! integration (the parent module's "Limits").

use nalgebra::Vector3;

use super::PidLimits;

/// One axis' gains and limits.
#[derive(Debug, Clone, Copy)]
struct AxisPid {
    kp: f64,
    ki: f64,
    kd: f64,
    limit_err_p: f64,
    limit_p: f64,
    limit_i: f64,
    limit_d: f64,
    limit_sum: f64,
}

/// One axis' output.
#[derive(Debug, Clone, Copy)]
struct AxisOut {
    full: f64,
    truncated: f64,
    integral: f64,
    saturated: bool,
}

/// Three axes' output.
#[derive(Debug, Clone, Copy)]
pub(super) struct GroupOut {
    pub(super) full: Vector3<f64>,
    pub(super) truncated: Vector3<f64>,
    pub(super) integral: Vector3<f64>,
    pub(super) saturated: [bool; 3],
}

/// Component `K` of a vector (0: x, 1: y, 2: z): field access, no fallible indexing, and
/// (a constant `K`) no call through a function pointer.
fn component<const K: usize>(v: &Vector3<f64>) -> f64 {
    match K {
        0 => v.x,
        1 => v.y,
        _ => v.z,
    }
}

/// Symmetric clamp `x ∈ [−limit, limit]` (limit > 0, possibly ∞), and whether it clipped. Never
/// panics (unlike `f64::clamp` with NaN bounds).
fn clamp_sym(x: f64, limit: f64) -> (f64, bool) {
    if x > limit {
        (limit, true)
    } else if x < -limit {
        (-limit, true)
    } else {
        (x, false)
    }
}

/// Per-axis PID with error clamp, term limits, sum limit, integral clamp and conditional
/// integration (see the module doc).
/// `splitted` says whether the truncated output is used (its saturation then counts).
#[inline(always)] // Inlined into the three axes: fewer Cortex-M7 instructions (docs/src/firmware.md).
fn pid_axis(
    g: &AxisPid,
    err_p: f64,
    err_d: f64,
    integral: f64,
    dt: f64,
    splitted: bool,
    hold_growth: bool,
) -> AxisOut {
    let (e, s_err) = clamp_sym(err_p, g.limit_err_p);
    let (p_term, s_p) = clamp_sym(g.kp * e, g.limit_p);
    let (d_term, s_d) = clamp_sym(g.kd * err_d, g.limit_d);
    // Conditional integration: hold the integral while the total output, with the integral as
    // it stands, is at the sum limit in the direction the error would push it.
    let (i_old, _) = clamp_sym(g.ki * integral, g.limit_i);
    let pre = p_term + i_old + d_term;
    let held = pre.abs() >= g.limit_sum && pre * e > 0.0;
    let candidate = if held {
        integral
    } else if hold_growth {
        // The actuators saturate: the integral may shrink toward zero, not grow or pass it.
        let next = integral + e * dt;
        if next * integral <= 0.0 {
            0.0
        } else if next.abs() < integral.abs() {
            next
        } else {
            integral
        }
    } else {
        integral + e * dt
    };
    // Integral clamp so that |K_i ∫e| ≤ limit_i; a zero gain keeps the integral at zero.
    let integral_max = if g.ki > 0.0 { g.limit_i / g.ki } else { 0.0 };
    let (new_integral, s_int) = clamp_sym(candidate, integral_max);
    let s_int = s_int && g.ki > 0.0;
    let (i_term, _) = clamp_sym(g.ki * new_integral, g.limit_i);
    let (full, s_sum) = clamp_sym(p_term + i_term + d_term, g.limit_sum);
    let (truncated, s_tr) = clamp_sym(p_term + i_term, g.limit_sum);
    AxisOut {
        full,
        truncated,
        integral: new_integral,
        saturated: s_err || s_p || s_d || held || s_int || s_sum || (splitted && s_tr),
    }
}

/// The inputs of one three-axis PID group (translation or rotation): gains, limits, errors,
/// the integral, and the step's settings.
pub(super) struct GroupInputs<'a> {
    pub(super) kp: &'a Vector3<f64>,
    pub(super) ki: &'a Vector3<f64>,
    pub(super) kd: &'a Vector3<f64>,
    pub(super) limits: &'a PidLimits,
    pub(super) err_p: &'a Vector3<f64>,
    pub(super) err_d: &'a Vector3<f64>,
    pub(super) integral: &'a Vector3<f64>,
    pub(super) dt: f64,
    pub(super) splitted: bool,
    pub(super) hold_growth: bool,
}

impl GroupInputs<'_> {
    /// Runs [`pid_axis`] on the three axes.
    pub(super) fn run(&self) -> GroupOut {
        let (x, y, z) = (self.axis::<0>(), self.axis::<1>(), self.axis::<2>());
        GroupOut {
            full: Vector3::new(x.full, y.full, z.full),
            truncated: Vector3::new(x.truncated, y.truncated, z.truncated),
            integral: Vector3::new(x.integral, y.integral, z.integral),
            saturated: [x.saturated, y.saturated, z.saturated],
        }
    }

    /// [`pid_axis`] on axis `K` (see [`component`]).
    fn axis<const K: usize>(&self) -> AxisOut {
        let c = component::<K>;
        let g = AxisPid {
            kp: c(self.kp),
            ki: c(self.ki),
            kd: c(self.kd),
            limit_err_p: c(&self.limits.error_p),
            limit_p: c(&self.limits.p),
            limit_i: c(&self.limits.i),
            limit_d: c(&self.limits.d),
            limit_sum: c(&self.limits.sum),
        };
        pid_axis(
            &g,
            c(self.err_p),
            c(self.err_d),
            c(self.integral),
            self.dt,
            self.splitted,
            self.hold_growth,
        )
    }
}
