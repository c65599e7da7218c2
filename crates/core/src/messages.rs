//! Fixed-size, pointer-free messages exchanged between processes (setpoints and state).
//!
//! Every message is `#[repr(C)]`, has no pointers, no references and no padding-dependent
//! invariants, so it can be placed in shared memory as it is (zero-copy transport, e.g. iceoryx2
//! in `aerolink-sim`; the core itself knows nothing of the transport). Arrays are sized for up to
//! [`MAX_LINKS`] links or [`MAX_MODULES`] modules, with a count saying how many entries are used.
//!
//! Each message starts with a [`MessageHeader`]: a [`MESSAGE_VERSION`], a message-kind tag, a
//! sequence number and a monotonic timestamp in nanoseconds (the clock is the sender's business;
//! on one machine, `CLOCK_MONOTONIC` is shared by all processes). `validate()` checks what a
//! receiver must check before a message may reach a controller: version and kind, finiteness of
//! every number, ranges (quaternion norm, counts) and limits (speeds, wrenches, joint limits of a
//! robot model). It never panics and names the offending field in the returned [`Error`].
//!
//! Joint targets follow the paper's order (DRAGON paper, Sec. 2.1): joint i (between link i and
//! i+1) has a pitch and a yaw angle; the last entry of each array is unused, as in
//! [`JointAngles`].

use nalgebra::{Matrix3, Quaternion, Rotation3, UnitQuaternion, Vector3};

use crate::control::pose::PoseSetpoint;
use crate::multilink::params::RobotParams;
use crate::multilink::JointAngles;
use crate::Error;

mod checks;
pub mod gate;
mod rvm;
pub mod rvm_gate;
use self::checks::*;
pub use self::gate::{GateConfig, Rejection, SetpointGate};
pub use self::rvm::{RvmSetpoint, RvmState};
pub use self::rvm_gate::{RvmGateConfig, RvmSetpointGate};

/// Layout version of every message in this module; a receiver rejects any other.
pub const MESSAGE_VERSION: u32 = 1;
/// Largest number of links of a multilink robot a message can describe.
pub const MAX_LINKS: usize = 8;
/// Largest number of rotor modules on a bar an RVM message can describe.
pub const MAX_MODULES: usize = 8;
/// Largest number of modes an RVM state can carry.
pub const MAX_MODES: usize = 8;
/// Allowed deviation of a quaternion's norm from 1 (a receiver normalises within it).
pub const QUATERNION_NORM_TOLERANCE: f64 = 1e-3;

/// What a message is; the header's `kind` field carries it so that a message read as the wrong
/// type is refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum MessageKind {
    /// [`PoseSetpointMsg`].
    PoseSetpoint = 1,
    /// [`StateSample`].
    StateSample = 2,
    /// [`RvmSetpoint`].
    RvmSetpoint = 3,
    /// [`RvmState`].
    RvmState = 4,
}

/// Header of every message: layout version, kind, sequence number and monotonic timestamp.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(C)]
pub struct MessageHeader {
    /// Layout version, [`MESSAGE_VERSION`].
    pub version: u32,
    /// [`MessageKind`] as `u32`.
    pub kind: u32,
    /// Sequence number: strictly increasing per sender.
    pub sequence: u64,
    /// Monotonic time of sending \[ns\].
    pub timestamp_ns: u64,
}

impl MessageHeader {
    /// A header of the current version for `kind`.
    pub const fn new(kind: MessageKind, sequence: u64, timestamp_ns: u64) -> Self {
        Self {
            version: MESSAGE_VERSION,
            kind: kind as u32,
            sequence,
            timestamp_ns,
        }
    }

    /// Checks the version and the kind.
    pub fn validate(&self, kind: MessageKind) -> Result<(), Error> {
        if self.version != MESSAGE_VERSION {
            return Err(Error::InvalidParameter {
                what: "message header version (expected MESSAGE_VERSION)",
                index: 0,
                value: f64::from(self.version),
            });
        }
        if self.kind != kind as u32 {
            return Err(Error::InvalidParameter {
                what: "message header kind (message read as the wrong type)",
                index: 0,
                value: f64::from(self.kind),
            });
        }
        Ok(())
    }
}

/// Limits a setpoint must respect besides finiteness (defaults generous for a ~7 kg robot).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SetpointLimits {
    /// Largest |coordinate| of a position \[m\].
    pub max_position: f64,
    /// Largest ‖v‖ \[m/s\].
    pub max_speed: f64,
    /// Largest ‖ω‖ \[rad/s\].
    pub max_angular_rate: f64,
    /// Largest ‖f‖ of the external force and of each internal force \[N\].
    pub max_force: f64,
    /// Largest ‖τ‖ of the external torque \[N m\].
    pub max_torque: f64,
}

impl Default for SetpointLimits {
    fn default() -> Self {
        Self {
            max_position: 1000.0,
            max_speed: 10.0,
            max_angular_rate: 10.0,
            max_force: 500.0,
            max_torque: 200.0,
        }
    }
}

/// Flag of [`PoseSetpointMsg::flags`]: the joint targets are given.
pub const FLAG_JOINT_TARGETS: u32 = 1;
/// Flag of [`PoseSetpointMsg::flags`]: the external wrench feed-forward is given (eq. 25, 29).
pub const FLAG_EXTERNAL_WRENCH: u32 = 1 << 1;
/// Flag of [`PoseSetpointMsg::flags`]: internal forces are given.
pub const FLAG_INTERNAL_FORCES: u32 = 1 << 2;
const KNOWN_SETPOINT_FLAGS: u32 = FLAG_JOINT_TARGETS | FLAG_EXTERNAL_WRENCH | FLAG_INTERNAL_FORCES;

/// Setpoint of a multilink robot: CoG pose and twist (the core's [`PoseSetpoint`]), joint
/// targets for up to [`MAX_LINKS`] links and optional external and internal wrenches.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C)]
pub struct PoseSetpointMsg {
    /// Version, kind, sequence number, timestamp.
    pub header: MessageHeader,
    /// Number of links of the robot the setpoint is for (1..=[`MAX_LINKS`]).
    pub link_count: u32,
    /// Which optional parts are given: [`FLAG_JOINT_TARGETS`], [`FLAG_EXTERNAL_WRENCH`],
    /// [`FLAG_INTERNAL_FORCES`].
    pub flags: u32,
    /// Desired CoG position `r^des`, world frame \[m\].
    pub position: [f64; 3],
    /// Desired CoG velocity `v^des`, world frame \[m/s\].
    pub velocity: [f64; 3],
    /// Desired attitude `{W}R_{CoG}^des` as a unit quaternion `[w, x, y, z]`.
    pub attitude: [f64; 4],
    /// Desired angular velocity `ω_des` in the desired frame \[rad/s\].
    pub angular_velocity: [f64; 3],
    /// Joint pitch targets q_{i,pitch} \[rad\] (first `link_count − 1` used).
    pub joint_pitch: [f64; MAX_LINKS],
    /// Joint yaw targets q_{i,yaw} \[rad\] (first `link_count − 1` used).
    pub joint_yaw: [f64; MAX_LINKS],
    /// External force feed-forward `Σ {W}f_ex`, world frame \[N\] (eq. 25).
    pub external_force_world: [f64; 3],
    /// External torque feed-forward about the CoG, CoG frame \[N m\] (eq. 29).
    pub external_torque_cog: [f64; 3],
    /// Internal forces per link, CoG frame \[N\] (first `link_count` used).
    pub internal_forces: [[f64; 3]; MAX_LINKS],
}

impl Default for PoseSetpointMsg {
    fn default() -> Self {
        Self {
            header: MessageHeader::new(MessageKind::PoseSetpoint, 0, 0),
            link_count: 1,
            flags: 0,
            position: [0.0; 3],
            velocity: [0.0; 3],
            attitude: [1.0, 0.0, 0.0, 0.0],
            angular_velocity: [0.0; 3],
            joint_pitch: [0.0; MAX_LINKS],
            joint_yaw: [0.0; MAX_LINKS],
            external_force_world: [0.0; 3],
            external_torque_cog: [0.0; 3],
            internal_forces: [[0.0; 3]; MAX_LINKS],
        }
    }
}

impl PoseSetpointMsg {
    /// Checks the message with [`SetpointLimits::default`]; see [`Self::validate_with`].
    pub fn validate(&self) -> Result<(), Error> {
        self.validate_with(&SetpointLimits::default())
    }

    /// Checks header (version, kind), counts and flags, finiteness of every used number, the
    /// quaternion norm, the position range and the speed and wrench limits of `limits`.
    pub fn validate_with(&self, limits: &SetpointLimits) -> Result<(), Error> {
        self.header.validate(MessageKind::PoseSetpoint)?;
        let links = check_count("setpoint link_count", self.link_count, 1, MAX_LINKS)?;
        if self.flags & !KNOWN_SETPOINT_FLAGS != 0 {
            return Err(Error::InvalidParameter {
                what: "setpoint flags (unknown bits)",
                index: 0,
                value: f64::from(self.flags),
            });
        }
        crate::error::check_finite("setpoint position", &self.position)?;
        for (index, p) in self.position.iter().enumerate() {
            if p.abs() > limits.max_position {
                return Err(Error::OutOfLimits {
                    what: "setpoint position",
                    index,
                    value: *p,
                    lower: -limits.max_position,
                    upper: limits.max_position,
                });
            }
        }
        crate::error::check_finite("setpoint velocity", &self.velocity)?;
        check_norm("setpoint velocity norm", &self.velocity, limits.max_speed)?;
        check_quaternion("setpoint attitude quaternion norm", &self.attitude)?;
        crate::error::check_finite("setpoint angular velocity", &self.angular_velocity)?;
        check_norm(
            "setpoint angular velocity norm",
            &self.angular_velocity,
            limits.max_angular_rate,
        )?;
        if self.flags & FLAG_JOINT_TARGETS != 0 {
            let joints = links.saturating_sub(1);
            for k in 0..joints {
                let p = self.joint_pitch.get(k).copied().unwrap_or(f64::NAN);
                let y = self.joint_yaw.get(k).copied().unwrap_or(f64::NAN);
                if !p.is_finite() {
                    return Err(Error::NonFinite {
                        what: "setpoint joint pitch target",
                        index: k,
                    });
                }
                if !y.is_finite() {
                    return Err(Error::NonFinite {
                        what: "setpoint joint yaw target",
                        index: k,
                    });
                }
            }
        }
        if self.flags & FLAG_EXTERNAL_WRENCH != 0 {
            crate::error::check_finite("setpoint external force", &self.external_force_world)?;
            crate::error::check_finite("setpoint external torque", &self.external_torque_cog)?;
            check_norm(
                "setpoint external force norm",
                &self.external_force_world,
                limits.max_force,
            )?;
            check_norm(
                "setpoint external torque norm",
                &self.external_torque_cog,
                limits.max_torque,
            )?;
        }
        if self.flags & FLAG_INTERNAL_FORCES != 0 {
            for (index, f) in self.internal_forces.iter().take(links).enumerate() {
                if let Some(i) = f.iter().position(|v| !v.is_finite()) {
                    let _ = i;
                    return Err(Error::NonFinite {
                        what: "setpoint internal force (link index)",
                        index,
                    });
                }
                if norm(f) > limits.max_force {
                    return Err(Error::OutOfLimits {
                        what: "setpoint internal force norm (link index)",
                        index,
                        value: norm(f),
                        lower: 0.0,
                        upper: limits.max_force,
                    });
                }
            }
        }
        Ok(())
    }

    /// [`Self::validate_with`] plus the checks against a robot: `link_count == N` and, when
    /// joint targets are given, every target within the joint limits of `params`.
    pub fn validate_for<const N: usize>(
        &self,
        params: &RobotParams<N>,
        limits: &SetpointLimits,
    ) -> Result<(), Error> {
        self.validate_with(limits)?;
        if self.link_count as usize != N {
            return Err(Error::WrongLength {
                what: "setpoint link_count (links of the robot)",
                expected: N,
                got: self.link_count as usize,
            });
        }
        if let Some(q) = self.joint_targets::<N>()? {
            q.check_limits(params)?;
        }
        Ok(())
    }

    /// A message carrying `setpoint` (no joint targets, no internal forces) for an `N`-link
    /// robot; the external wrench flag is set when the feed-forward is non-zero.
    pub fn from_pose_setpoint<const N: usize>(
        setpoint: &PoseSetpoint,
        sequence: u64,
        timestamp_ns: u64,
    ) -> Self {
        let v3 = |v: &Vector3<f64>| [v.x, v.y, v.z];
        let mut msg = Self {
            header: MessageHeader::new(MessageKind::PoseSetpoint, sequence, timestamp_ns),
            link_count: u32::try_from(N).unwrap_or(u32::MAX),
            position: v3(&setpoint.position),
            velocity: v3(&setpoint.velocity),
            attitude: matrix_to_quaternion(&setpoint.attitude),
            angular_velocity: v3(&setpoint.angular_velocity),
            external_force_world: v3(&setpoint.external_force_world),
            external_torque_cog: v3(&setpoint.external_torque_cog),
            ..Self::default()
        };
        if setpoint.external_force_world != Vector3::zeros()
            || setpoint.external_torque_cog != Vector3::zeros()
        {
            msg.flags |= FLAG_EXTERNAL_WRENCH;
        }
        msg
    }

    /// Sets the joint targets (and [`FLAG_JOINT_TARGETS`]); errors when `N > MAX_LINKS`.
    pub fn set_joint_targets<const N: usize>(&mut self, q: &JointAngles<N>) -> Result<(), Error> {
        if N > MAX_LINKS || N == 0 {
            return Err(Error::WrongLength {
                what: "joint targets (links, at most MAX_LINKS)",
                expected: MAX_LINKS,
                got: N,
            });
        }
        self.link_count = u32::try_from(N).unwrap_or(u32::MAX);
        for k in 0..N.saturating_sub(1) {
            if let (Some(dp), Some(dy), Some(p), Some(y)) = (
                self.joint_pitch.get_mut(k),
                self.joint_yaw.get_mut(k),
                q.pitch.get(k),
                q.yaw.get(k),
            ) {
                *dp = *p;
                *dy = *y;
            }
        }
        self.flags |= FLAG_JOINT_TARGETS;
        Ok(())
    }

    /// The core's [`PoseSetpoint`] (after [`Self::validate_with`]; the quaternion normalised).
    pub fn to_pose_setpoint(&self, limits: &SetpointLimits) -> Result<PoseSetpoint, Error> {
        self.validate_with(limits)?;
        let v3 = |v: &[f64; 3]| Vector3::new(v[0], v[1], v[2]);
        let (f, t) = if self.flags & FLAG_EXTERNAL_WRENCH != 0 {
            (
                v3(&self.external_force_world),
                v3(&self.external_torque_cog),
            )
        } else {
            (Vector3::zeros(), Vector3::zeros())
        };
        Ok(PoseSetpoint {
            position: v3(&self.position),
            velocity: v3(&self.velocity),
            attitude: quaternion_to_matrix(&self.attitude),
            angular_velocity: v3(&self.angular_velocity),
            external_force_world: f,
            external_torque_cog: t,
        })
    }

    /// The joint targets for an `N`-link robot, `None` when not given; errors when
    /// `link_count != N` or a target is not finite.
    pub fn joint_targets<const N: usize>(&self) -> Result<Option<JointAngles<N>>, Error> {
        if self.flags & FLAG_JOINT_TARGETS == 0 {
            return Ok(None);
        }
        if self.link_count as usize != N {
            return Err(Error::WrongLength {
                what: "setpoint link_count (links of the robot)",
                expected: N,
                got: self.link_count as usize,
            });
        }
        let mut q = JointAngles::<N>::default();
        for k in 0..N.saturating_sub(1) {
            let p = self.joint_pitch.get(k).copied().unwrap_or(f64::NAN);
            let y = self.joint_yaw.get(k).copied().unwrap_or(f64::NAN);
            if !p.is_finite() || !y.is_finite() {
                return Err(Error::NonFinite {
                    what: "setpoint joint target",
                    index: k,
                });
            }
            if let (Some(dp), Some(dy)) = (q.pitch.get_mut(k), q.yaw.get_mut(k)) {
                *dp = p;
                *dy = y;
            }
        }
        Ok(Some(q))
    }

    /// The internal forces for an `N`-link robot (zero when not given).
    pub fn internal_forces<const N: usize>(&self) -> [Vector3<f64>; N] {
        let mut out = [Vector3::zeros(); N];
        if self.flags & FLAG_INTERNAL_FORCES != 0 {
            for (o, f) in out.iter_mut().zip(self.internal_forces.iter()) {
                *o = Vector3::new(f[0], f[1], f[2]);
            }
        }
        out
    }
}

/// What the controller is doing, as reported in [`StateSample::status`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum ControllerStatus {
    /// Waiting for the first valid setpoint (holding the start pose).
    Waiting = 0,
    /// Tracking the last valid setpoint; setpoints arrive within the timeout.
    Tracking = 1,
    /// Setpoints stopped for longer than the timeout: holding the last valid pose (hover).
    HoverTimeout = 2,
    /// The controller or the simulation failed.
    Failed = 3,
}

impl ControllerStatus {
    /// The status of a `u32` tag, `None` for an unknown one.
    pub fn from_u32(v: u32) -> Option<Self> {
        match v {
            0 => Some(Self::Waiting),
            1 => Some(Self::Tracking),
            2 => Some(Self::HoverTimeout),
            3 => Some(Self::Failed),
            _ => None,
        }
    }

    /// Short name (`waiting`, `tracking`, `hover_timeout`, `failed`).
    pub fn as_str(&self) -> &'static str {
        match self {
            Self::Waiting => "waiting",
            Self::Tracking => "tracking",
            Self::HoverTimeout => "hover_timeout",
            Self::Failed => "failed",
        }
    }
}

/// Counters of setpoints received, accepted and rejected (by reason), carried in the state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[repr(C)]
pub struct SetpointCounters {
    /// Setpoints received.
    pub received: u64,
    /// Setpoints accepted.
    pub accepted: u64,
    /// Rejected: failed `validate()` (non-finite, out of range or limits, wrong robot).
    pub rejected_invalid: u64,
    /// Rejected: older than the maximum age (or from the future).
    pub rejected_stale: u64,
    /// Rejected: sequence number not above the last accepted one.
    pub rejected_sequence: u64,
    /// Times the setpoint timeout fired (fall back to hover).
    pub timeouts: u64,
    /// Sequence number of the last accepted setpoint (0 = none yet).
    pub last_accepted_sequence: u64,
    /// Sequence number of the last rejected setpoint (0 = none yet).
    pub last_rejected_sequence: u64,
}

/// State of a multilink robot at one control period: time, root pose and twist, CoG, joints
/// q, gimbals φ θ, thrusts λ, estimated external wrench, the setpoint in use and the controller
/// status with the setpoint counters.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C)]
pub struct StateSample {
    /// Version, kind, sequence number, timestamp.
    pub header: MessageHeader,
    /// Number of links (1..=[`MAX_LINKS`]).
    pub link_count: u32,
    /// [`ControllerStatus`] as `u32`.
    pub status: u32,
    /// Simulated (or controller) time \[s\].
    pub time: f64,
    /// Root link position, world frame \[m\].
    pub root_position: [f64; 3],
    /// Root link attitude as a unit quaternion `[w, x, y, z]`.
    pub root_attitude: [f64; 4],
    /// Root link velocity, world frame \[m/s\].
    pub root_velocity: [f64; 3],
    /// Root link angular velocity, world frame \[rad/s\].
    pub root_angular_velocity: [f64; 3],
    /// CoG position, world frame \[m\].
    pub cog_position: [f64; 3],
    /// CoG velocity, world frame \[m/s\].
    pub cog_velocity: [f64; 3],
    /// Joint pitch angles \[rad\].
    pub q_pitch: [f64; MAX_LINKS],
    /// Joint yaw angles \[rad\].
    pub q_yaw: [f64; MAX_LINKS],
    /// Gimbal roll angles φ \[rad\].
    pub phi: [f64; MAX_LINKS],
    /// Gimbal pitch angles θ \[rad\].
    pub theta: [f64; MAX_LINKS],
    /// Thrusts λ \[N\].
    pub lambda: [f64; MAX_LINKS],
    /// Estimated external wrench `[f; τ]`, CoG frame \[N, N m\] (zero without an observer).
    pub external_wrench: [f64; 6],
    /// CoG position setpoint in use, world frame \[m\].
    pub setpoint_position: [f64; 3],
    /// Attitude setpoint in use `[w, x, y, z]`.
    pub setpoint_attitude: [f64; 4],
    /// Time since the last accepted setpoint \[s\] (−1 before the first).
    pub since_last_setpoint: f64,
    /// Setpoint counters.
    pub counters: SetpointCounters,
    /// Rotors the controller allocates no thrust (marked out by its rotor monitor): bit i set
    /// for rotor i + 1; only the bits of the first `link_count` rotors may be set.
    pub rotors_out: u32,
    /// Zero (keeps the message a multiple of 8 bytes).
    pub reserved: u32,
}

impl Default for StateSample {
    fn default() -> Self {
        Self {
            header: MessageHeader::new(MessageKind::StateSample, 0, 0),
            link_count: 1,
            status: ControllerStatus::Waiting as u32,
            time: 0.0,
            root_position: [0.0; 3],
            root_attitude: [1.0, 0.0, 0.0, 0.0],
            root_velocity: [0.0; 3],
            root_angular_velocity: [0.0; 3],
            cog_position: [0.0; 3],
            cog_velocity: [0.0; 3],
            q_pitch: [0.0; MAX_LINKS],
            q_yaw: [0.0; MAX_LINKS],
            phi: [0.0; MAX_LINKS],
            theta: [0.0; MAX_LINKS],
            lambda: [0.0; MAX_LINKS],
            external_wrench: [0.0; 6],
            setpoint_position: [0.0; 3],
            setpoint_attitude: [1.0, 0.0, 0.0, 0.0],
            since_last_setpoint: -1.0,
            counters: SetpointCounters::default(),
            rotors_out: 0,
            reserved: 0,
        }
    }
}

impl StateSample {
    /// Checks header, link count, status, finiteness of every number and the quaternion norms.
    pub fn validate(&self) -> Result<(), Error> {
        self.header.validate(MessageKind::StateSample)?;
        check_count("state link_count", self.link_count, 1, MAX_LINKS)?;
        if ControllerStatus::from_u32(self.status).is_none() {
            return Err(Error::InvalidParameter {
                what: "state status (unknown controller status)",
                index: 0,
                value: f64::from(self.status),
            });
        }
        crate::error::check_finite("state time", &[self.time, self.since_last_setpoint])?;
        for (what, v) in [
            ("state root position", &self.root_position[..]),
            ("state root velocity", &self.root_velocity[..]),
            (
                "state root angular velocity",
                &self.root_angular_velocity[..],
            ),
            ("state CoG position", &self.cog_position[..]),
            ("state CoG velocity", &self.cog_velocity[..]),
            ("state joint pitch q", &self.q_pitch[..]),
            ("state joint yaw q", &self.q_yaw[..]),
            ("state gimbal roll phi", &self.phi[..]),
            ("state gimbal pitch theta", &self.theta[..]),
            ("state thrust lambda", &self.lambda[..]),
            ("state external wrench", &self.external_wrench[..]),
            ("state setpoint position", &self.setpoint_position[..]),
        ] {
            crate::error::check_finite(what, v)?;
        }
        check_quaternion("state root attitude quaternion norm", &self.root_attitude)?;
        check_quaternion(
            "state setpoint attitude quaternion norm",
            &self.setpoint_attitude,
        )?;
        let rotors = 1u64 << self.link_count.min(32);
        if u64::from(self.rotors_out) >= rotors || self.reserved != 0 {
            return Err(Error::InvalidParameter {
                what: "state rotors_out (a bit beyond link_count) or reserved (not zero)",
                index: 0,
                value: f64::from(self.rotors_out),
            });
        }
        Ok(())
    }

    /// The rotors out (1-based numbers) of [`Self::rotors_out`].
    pub fn rotors_out_list(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.link_count.min(32) as usize)
            .filter(|i| self.rotors_out & (1 << i) != 0)
            .map(|i| i + 1)
    }

    /// The controller status (`None` for an unknown tag).
    pub fn controller_status(&self) -> Option<ControllerStatus> {
        ControllerStatus::from_u32(self.status)
    }

    /// Fills the setpoint fields from the core's [`PoseSetpoint`].
    pub fn set_setpoint(&mut self, setpoint: &PoseSetpoint) {
        self.setpoint_position = [
            setpoint.position.x,
            setpoint.position.y,
            setpoint.position.z,
        ];
        self.setpoint_attitude = matrix_to_quaternion(&setpoint.attitude);
    }

    /// Fills q, φ, θ, λ of an `N`-link robot (errors when `N > MAX_LINKS`).
    pub fn set_joints<const N: usize>(
        &mut self,
        q: &JointAngles<N>,
        phi: &[f64; N],
        theta: &[f64; N],
        lambda: &[f64; N],
    ) -> Result<(), Error> {
        if N > MAX_LINKS || N == 0 {
            return Err(Error::WrongLength {
                what: "state links (at most MAX_LINKS)",
                expected: MAX_LINKS,
                got: N,
            });
        }
        self.link_count = u32::try_from(N).unwrap_or(u32::MAX);
        for (dst, src) in [
            (&mut self.q_pitch, &q.pitch),
            (&mut self.q_yaw, &q.yaw),
            (&mut self.phi, phi),
            (&mut self.theta, theta),
            (&mut self.lambda, lambda),
        ] {
            for (d, s) in dst.iter_mut().zip(src.iter()) {
                *d = *s;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests;
