//! A validated robot of any supported link count (N = 2..=8), whatever file it was read from:
//! [`crate::model_file`] (TOML) and [`crate::urdf`] (URDF) both build one.

use aerolink_core::multilink::RobotModel;

/// A validated robot of any supported link count. (Variants differ in size by design: each
/// holds its model inline, on the stack, as the core does; the enum is made once per command.)
#[derive(Debug, Clone)]
#[allow(clippy::large_enum_variant)]
pub enum AnyRobot {
    /// 2 links.
    L2(RobotModel<2>),
    /// 3 links.
    L3(RobotModel<3>),
    /// 4 links.
    L4(RobotModel<4>),
    /// 5 links.
    L5(RobotModel<5>),
    /// 6 links.
    L6(RobotModel<6>),
    /// 7 links.
    L7(RobotModel<7>),
    /// 8 links.
    L8(RobotModel<8>),
}

/// Runs `$body` with `$model` bound to the `RobotModel<N>` inside an [`AnyRobot`].
#[macro_export]
macro_rules! with_robot {
    ($robot:expr, $model:ident => $body:expr) => {
        match $robot {
            $crate::robot::AnyRobot::L2($model) => $body,
            $crate::robot::AnyRobot::L3($model) => $body,
            $crate::robot::AnyRobot::L4($model) => $body,
            $crate::robot::AnyRobot::L5($model) => $body,
            $crate::robot::AnyRobot::L6($model) => $body,
            $crate::robot::AnyRobot::L7($model) => $body,
            $crate::robot::AnyRobot::L8($model) => $body,
        }
    };
}
