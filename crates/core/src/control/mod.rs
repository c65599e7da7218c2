//! Pose control, control allocation and actuator models (DRAGON paper, Sec. 2.3 and 3).

pub mod actuators;
pub mod allocation;
pub mod pose;
