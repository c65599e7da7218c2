//! Faults injected into a simulated flight: a rotor that stops or weakens, a gimbal that
//! freezes, motion capture that drops out, a gimbal servo that lags
//! (`aerolink sim <scenario> --fault KIND@T[:ARGS]`).
//!
//! | kind | written | what happens from time T \[s\] |
//! |---|---|---|
//! | [`FaultKind::RotorOut`] | `rotor-out@T:i` | rotor i (1 … N, as the paper numbers the links) gives no thrust |
//! | [`FaultKind::RotorWeak`] | `rotor-weak@T:i:k` | rotor i's maximum thrust is scaled by k ∈ [0, 1] |
//! | [`FaultKind::GimbalStuck`] | `gimbal-stuck@T:i` | gimbal i's servo holds the angles it has at T, whatever it is commanded |
//! | [`FaultKind::MocapLoss`] | `mocap-loss@T:D` | no motion-capture sample for D seconds (the last one is held) |
//! | [`FaultKind::ServoDelay`] | `servo-delay@T:D` | every gimbal servo receives its targets D seconds late |
//!
//! `KIND:ARGS@T` (e.g. `rotor-out:2@5`) is accepted too. Faults are permanent except the
//! motion-capture loss.

use std::collections::VecDeque;

use serde::Serialize;

/// Most faults one run accepts.
pub const MAX_FAULTS: usize = 16;

/// Longest servo delay \[s\].
pub const MAX_SERVO_DELAY: f64 = 1.0;

/// What breaks.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum FaultKind {
    /// The rotor gives no thrust.
    RotorOut {
        /// Rotor index, 0-based (the text form and JSON's `rotor` are 1-based).
        #[serde(serialize_with = "one_based")]
        rotor: usize,
    },
    /// The rotor's maximum thrust is scaled by `scale`.
    RotorWeak {
        /// Rotor index, 0-based.
        #[serde(serialize_with = "one_based")]
        rotor: usize,
        /// Factor on the maximum thrust, in [0, 1].
        scale: f64,
    },
    /// The gimbal's servo holds the angles the gimbal has when the fault starts.
    GimbalStuck {
        /// Gimbal (rotor) index, 0-based.
        #[serde(serialize_with = "one_based")]
        rotor: usize,
    },
    /// No new motion-capture sample for `duration` seconds.
    MocapLoss {
        /// How long \[s\].
        duration: f64,
    },
    /// The gimbal servos receive their targets `delay` seconds late.
    ServoDelay {
        /// The delay \[s\].
        delay: f64,
    },
}

fn one_based<S: serde::Serializer>(index: &usize, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_u64(*index as u64 + 1)
}

impl FaultKind {
    /// The kind's name as written on the command line.
    pub fn name(&self) -> &'static str {
        match self {
            FaultKind::RotorOut { .. } => "rotor-out",
            FaultKind::RotorWeak { .. } => "rotor-weak",
            FaultKind::GimbalStuck { .. } => "gimbal-stuck",
            FaultKind::MocapLoss { .. } => "mocap-loss",
            FaultKind::ServoDelay { .. } => "servo-delay",
        }
    }
}

/// One fault: what breaks and when.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Fault {
    /// When it starts \[s\].
    pub time: f64,
    /// What breaks.
    #[serde(flatten)]
    pub kind: FaultKind,
}

/// A fault that cannot be parsed or does not fit the robot.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FaultError {
    /// Not of the form `KIND@T[:ARGS]`.
    #[error("{given:?}: expected KIND@T[:ARGS], e.g. rotor-out@5:2 (kinds: rotor-out, rotor-weak, gimbal-stuck, mocap-loss, servo-delay)")]
    Syntax {
        /// The text given (shortened).
        given: String,
    },
    /// An unknown kind.
    #[error("unknown fault kind {kind:?}; one of rotor-out, rotor-weak, gimbal-stuck, mocap-loss, servo-delay")]
    UnknownKind {
        /// The kind given (shortened).
        kind: String,
    },
    /// The wrong number of arguments for the kind.
    #[error("{kind}: expects {expected}, got {count} argument(s)")]
    Arguments {
        /// The kind.
        kind: &'static str,
        /// What it expects.
        expected: &'static str,
        /// How many were given.
        count: usize,
    },
    /// An argument that is not a number of the right kind.
    #[error("{kind}: {what} {given:?} is not {expected}")]
    NotANumber {
        /// The kind.
        kind: &'static str,
        /// Which argument.
        what: &'static str,
        /// The text given (shortened).
        given: String,
        /// What it must be.
        expected: &'static str,
    },
    /// An argument out of its range.
    #[error("{kind}: {what} = {value} must be {requirement}")]
    OutOfRange {
        /// The kind.
        kind: &'static str,
        /// Which argument.
        what: &'static str,
        /// The value given.
        value: f64,
        /// Its range.
        requirement: String,
    },
    /// More faults than [`MAX_FAULTS`].
    #[error("at most {MAX_FAULTS} faults per run, got {count}")]
    TooMany {
        /// How many were given.
        count: usize,
    },
}

fn shorten(s: &str) -> String {
    s.chars().take(40).collect()
}

impl std::str::FromStr for Fault {
    type Err = FaultError;

    /// Parses `KIND@T[:ARGS]` or `KIND[:ARGS]@T` (rotors 1-based); the rotor index is checked
    /// against the robot by [`FaultSchedule::new`].
    fn from_str(text: &str) -> Result<Self, FaultError> {
        let syntax = || FaultError::Syntax {
            given: shorten(text),
        };
        let (left, right) = text.split_once('@').ok_or_else(syntax)?;
        let (kind, time, args): (&str, &str, Vec<&str>) = if left.contains(':') {
            let mut parts = left.split(':');
            let kind = parts.next().ok_or_else(syntax)?;
            (kind, right, parts.collect())
        } else {
            let mut parts = right.split(':');
            let time = parts.next().ok_or_else(syntax)?;
            (left, time, parts.collect())
        };
        let kind_name: &'static str = match kind.trim() {
            "rotor-out" => "rotor-out",
            "rotor-weak" => "rotor-weak",
            "gimbal-stuck" => "gimbal-stuck",
            "mocap-loss" => "mocap-loss",
            "servo-delay" => "servo-delay",
            other => {
                return Err(FaultError::UnknownKind {
                    kind: shorten(other),
                })
            }
        };
        let number = |what: &'static str, s: &str| -> Result<f64, FaultError> {
            s.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| FaultError::NotANumber {
                    kind: kind_name,
                    what,
                    given: shorten(s),
                    expected: "a finite number",
                })
        };
        let rotor = |s: &str| -> Result<usize, FaultError> {
            match s.trim().parse::<usize>() {
                Ok(i) if i >= 1 => Ok(i - 1),
                _ => Err(FaultError::NotANumber {
                    kind: kind_name,
                    what: "rotor",
                    given: shorten(s),
                    expected: "a rotor number 1, 2, …",
                }),
            }
        };
        let time = number("time T", time)?;
        if time < 0.0 {
            return Err(FaultError::OutOfRange {
                kind: kind_name,
                what: "time T",
                value: time,
                requirement: ">= 0 s".into(),
            });
        }
        let count = |expected: &'static str, n: usize| -> Result<(), FaultError> {
            if args.len() == n {
                Ok(())
            } else {
                Err(FaultError::Arguments {
                    kind: kind_name,
                    expected,
                    count: args.len(),
                })
            }
        };
        let arg = |k: usize| args.get(k).copied().unwrap_or("");
        let positive_duration = |what: &'static str, s: &str, max: f64| {
            let v = number(what, s)?;
            if v > 0.0 && v <= max {
                Ok(v)
            } else {
                Err(FaultError::OutOfRange {
                    kind: kind_name,
                    what,
                    value: v,
                    requirement: format!("in (0, {max}] s"),
                })
            }
        };
        let kind = match kind_name {
            "rotor-out" => {
                count("a rotor number (rotor-out@T:i)", 1)?;
                FaultKind::RotorOut {
                    rotor: rotor(arg(0))?,
                }
            }
            "rotor-weak" => {
                count("a rotor number and a factor (rotor-weak@T:i:k)", 2)?;
                let scale = number("factor k", arg(1))?;
                if !(0.0..=1.0).contains(&scale) {
                    return Err(FaultError::OutOfRange {
                        kind: kind_name,
                        what: "factor k",
                        value: scale,
                        requirement: "in [0, 1]".into(),
                    });
                }
                FaultKind::RotorWeak {
                    rotor: rotor(arg(0))?,
                    scale,
                }
            }
            "gimbal-stuck" => {
                count("a gimbal number (gimbal-stuck@T:i)", 1)?;
                FaultKind::GimbalStuck {
                    rotor: rotor(arg(0))?,
                }
            }
            "mocap-loss" => {
                count("a duration (mocap-loss@T:D)", 1)?;
                FaultKind::MocapLoss {
                    duration: positive_duration("duration D", arg(0), 3600.0)?,
                }
            }
            _ => {
                count("a delay (servo-delay@T:D)", 1)?;
                FaultKind::ServoDelay {
                    delay: positive_duration("delay D", arg(0), MAX_SERVO_DELAY)?,
                }
            }
        };
        Ok(Fault { time, kind })
    }
}

impl std::fmt::Display for Fault {
    /// The text form, `KIND@T[:ARGS]` with 1-based rotors.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let t = self.time;
        match self.kind {
            FaultKind::RotorOut { rotor } => write!(f, "rotor-out@{t}:{}", rotor + 1),
            FaultKind::RotorWeak { rotor, scale } => {
                write!(f, "rotor-weak@{t}:{}:{scale}", rotor + 1)
            }
            FaultKind::GimbalStuck { rotor } => write!(f, "gimbal-stuck@{t}:{}", rotor + 1),
            FaultKind::MocapLoss { duration } => write!(f, "mocap-loss@{t}:{duration}"),
            FaultKind::ServoDelay { delay } => write!(f, "servo-delay@{t}:{delay}"),
        }
    }
}

/// The faults of one run, checked against the robot.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FaultSchedule {
    faults: Vec<Fault>,
}

impl FaultSchedule {
    /// The faults for a robot with `rotors` rotors: every rotor index must exist, at most
    /// [`MAX_FAULTS`].
    pub fn new(faults: Vec<Fault>, rotors: usize) -> Result<Self, FaultError> {
        if faults.len() > MAX_FAULTS {
            return Err(FaultError::TooMany {
                count: faults.len(),
            });
        }
        for fault in &faults {
            if let FaultKind::RotorOut { rotor }
            | FaultKind::RotorWeak { rotor, .. }
            | FaultKind::GimbalStuck { rotor } = fault.kind
            {
                if rotor >= rotors {
                    return Err(FaultError::OutOfRange {
                        kind: fault.kind.name(),
                        what: "rotor",
                        value: (rotor + 1) as f64,
                        requirement: format!("1 … {rotors} (the robot's rotors)"),
                    });
                }
            }
        }
        Ok(Self { faults })
    }

    /// The faults, in the order given.
    pub fn faults(&self) -> &[Fault] {
        &self.faults
    }

    /// True when there is none.
    pub fn is_empty(&self) -> bool {
        self.faults.is_empty()
    }
}

/// What the faults do to the actuators and sensors at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct FaultEffects<const N: usize> {
    /// Cap on each rotor's thrust \[N\] (∞ when healthy).
    pub thrust_cap: [f64; N],
    /// Gimbals whose servo holds fixed angles (φ, θ).
    pub stuck: [Option<(f64, f64)>; N],
    /// No motion-capture sample now.
    pub mocap_blocked: bool,
    /// Delay of the gimbal targets \[s\] (0 for none).
    pub servo_delay: f64,
}

/// The schedule applied over a run: which faults have started, the stuck angles, the
/// delayed gimbal targets.
#[derive(Debug, Clone)]
pub(crate) struct FaultState<const N: usize> {
    schedule: FaultSchedule,
    started: Vec<bool>,
    stuck: [Option<(f64, f64)>; N],
    /// The longest servo delay scheduled \[s\] (0: none, no history kept).
    longest_delay: f64,
    /// (time, φ targets, θ targets) of the held command, kept while a servo delay can apply.
    history: VecDeque<(f64, [f64; N], [f64; N])>,
}

impl<const N: usize> FaultState<N> {
    pub(crate) fn new(schedule: FaultSchedule) -> Self {
        let started = vec![false; schedule.faults.len()];
        let longest_delay = schedule
            .faults
            .iter()
            .filter_map(|f| match f.kind {
                FaultKind::ServoDelay { delay } => Some(delay),
                _ => None,
            })
            .fold(0.0_f64, f64::max);
        Self {
            schedule,
            started,
            stuck: [None; N],
            longest_delay,
            history: VecDeque::new(),
        }
    }

    pub(crate) fn schedule(&self) -> &FaultSchedule {
        &self.schedule
    }

    /// The faults' effects at `time`, with the gimbals at `phi`, `theta` (for a gimbal that
    /// sticks now) and each rotor's maximum thrust `thrust_max`; returns the faults that
    /// started now as well.
    pub(crate) fn effects(
        &mut self,
        time: f64,
        phi: &[f64; N],
        theta: &[f64; N],
        thrust_max: &[f64; N],
    ) -> (FaultEffects<N>, Vec<Fault>) {
        let mut effects = FaultEffects {
            thrust_cap: [f64::INFINITY; N],
            stuck: [None; N],
            mocap_blocked: false,
            servo_delay: 0.0,
        };
        let mut new = Vec::new();
        for (fault, started) in self.schedule.faults.iter().zip(self.started.iter_mut()) {
            if time + 1e-12 < fault.time {
                continue;
            }
            if !*started {
                *started = true;
                new.push(*fault);
                if let FaultKind::GimbalStuck { rotor } = fault.kind {
                    if let (Some(slot), Some(&p), Some(&t)) =
                        (self.stuck.get_mut(rotor), phi.get(rotor), theta.get(rotor))
                    {
                        *slot = Some((p, t));
                    }
                }
            }
            match fault.kind {
                FaultKind::RotorOut { rotor } => {
                    if let Some(c) = effects.thrust_cap.get_mut(rotor) {
                        *c = 0.0;
                    }
                }
                FaultKind::RotorWeak { rotor, scale } => {
                    if let (Some(c), Some(&m)) =
                        (effects.thrust_cap.get_mut(rotor), thrust_max.get(rotor))
                    {
                        *c = c.min(scale * m);
                    }
                }
                FaultKind::GimbalStuck { .. } => {}
                FaultKind::MocapLoss { duration } => {
                    if time < fault.time + duration {
                        effects.mocap_blocked = true;
                    }
                }
                FaultKind::ServoDelay { delay } => {
                    effects.servo_delay = effects.servo_delay.max(delay);
                }
            }
        }
        effects.stuck = self.stuck;
        (effects, new)
    }

    /// Records the held gimbal targets at `time` (only when a servo delay is scheduled) and
    /// returns the targets `delay` seconds old (the oldest kept when the run is younger).
    pub(crate) fn delayed_targets(
        &mut self,
        time: f64,
        phi: &[f64; N],
        theta: &[f64; N],
        delay: f64,
    ) -> Option<([f64; N], [f64; N])> {
        let longest = self.longest_delay;
        if longest <= 0.0 {
            return None;
        }
        self.history.push_back((time, *phi, *theta));
        while self
            .history
            .get(1)
            .is_some_and(|(t, _, _)| *t <= time - longest - 1e-9)
        {
            self.history.pop_front();
        }
        if delay <= 0.0 {
            return None;
        }
        let mut chosen = self.history.front().map(|(_, p, t)| (*p, *t));
        for (t, p, th) in &self.history {
            if *t <= time - delay + 1e-12 {
                chosen = Some((*p, *th));
            } else {
                break;
            }
        }
        chosen
    }
}
