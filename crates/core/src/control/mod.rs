//! Pose control, control allocation and actuator models (DRAGON paper, Sec. 2.3 and 3), and the
//! control step that chains them.

pub mod actuators;
pub mod allocation;
pub mod grasp;
pub mod manipulation;
pub mod observer;
pub mod oscillation;
pub mod pose;
pub mod probe;
pub mod rotor_health;
pub mod step;

pub use probe::StageMark;
pub use rotor_health::{RotorHealth, RotorMonitor, RotorMonitorConfig};
pub use step::{ControlMethod, FlightController, Payload, RobotEstimate, StepOutput};
