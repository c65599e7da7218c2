//! The DRAGON-type multilink robot: parameters, forward kinematics, wrench maps, feasibility.

pub mod feasibility;
pub mod jacobian;
pub mod joints;
pub mod kinematics;
pub mod model;
pub mod params;
pub mod quad;
pub mod wrench;

pub use jacobian::{JointAxes, JointAxis};
pub use joints::JointAngles;
pub use kinematics::Kinematics;
pub use model::RobotModel;
pub use params::{GimbalParams, JointParams, LinkParams, RigidBodyParams, RobotParams};
pub use quad::DRAGON_QUAD;
