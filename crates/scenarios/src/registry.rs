//! The one table of scenarios (as rapier's `all_examples3.rs` registers every example once):
//! the CLI, `aerolink sim --list`, Python and the studies read names and descriptions here. The
//! scenario enums are defined here (their behaviour is in each family's module, which depends
//! on this one, never the other way).

use serde::Serialize;

/// The flight scenarios.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scenario {
    /// Hover in the normal form.
    Hover,
    /// The aerial transformation of Fig. 12.
    Transform,
    /// Hover in the Fig. 6(c)/Fig. 15 pose.
    VerticalRhombus,
    /// Hover in the normal form, pushed at the end of the last link.
    Disturbance,
    /// Hover in the normal form; rotor 2 stops at t = 5 s (detection, re-allocation,
    /// reconfiguration).
    RotorFailure,
    /// The aerial transformation; rotor 2 stops in the middle of it (t = 7 s).
    RotorFailureTransform,
    /// Hover in the Fig. 6(c) pose; rotor 2 stops at t = 5 s.
    RotorFailureRhombus,
}

/// The two grasping scenarios.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GraspScenario {
    /// Box, 0.32 kg, 0.2 m wide (Fig. 21–22): grasp, ascend/descend, move.
    Box,
    /// Cylinder, 1.0 kg, Ø 0.125 m (Fig. 23–24): grasp, ascend/descend, move, turn.
    Cylinder,
}

/// The two plate scenarios.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlateScenario {
    /// Case 1 (Fig. 17–18): push the 0.05 m side face.
    Side,
    /// Case 2 (Fig. 19–20): drag the plate by its bottom surface with f_n = 5 N.
    Bottom,
}

/// The RVM scenarios.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RvmScenario {
    /// Stationary arm, random force impulses every 3–5 s.
    Disturbance,
    /// The arm moves the bar root up and down.
    ArmMotion,
    /// Gravity compensation switched on at 2 s.
    Sag,
}

/// Which experiment family a scenario belongs to (and so which options and summary it has).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ScenarioFamily {
    /// Free flight of the quad (DRAGON Sec. 5.2): [`crate::flight`].
    Flight,
    /// Grasping with thrust (DRAGON Sec. 5.4.2): [`crate::grasp`].
    Grasp,
    /// Graspless manipulation of the hatch plate (DRAGON App. E): [`crate::plate`].
    Plate,
    /// The flexible bar with RVMs (RVM Sec. IV–V): [`crate::rvm`].
    Rvm,
}

/// A scenario of one family.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ScenarioId {
    /// A flight scenario.
    Flight(Scenario),
    /// A grasp scenario.
    Grasp(GraspScenario),
    /// A plate-pushing scenario.
    Plate(PlateScenario),
    /// An RVM-bar scenario.
    Rvm(RvmScenario),
}

impl ScenarioId {
    /// The family.
    pub fn family(&self) -> ScenarioFamily {
        match self {
            ScenarioId::Flight(_) => ScenarioFamily::Flight,
            ScenarioId::Grasp(_) => ScenarioFamily::Grasp,
            ScenarioId::Plate(_) => ScenarioFamily::Plate,
            ScenarioId::Rvm(_) => ScenarioFamily::Rvm,
        }
    }
}

/// One row of [`SCENARIOS`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ScenarioInfo {
    /// The CLI and Python name (`hover`, `grasp-box`, …).
    pub name: &'static str,
    /// The scenario.
    pub id: ScenarioId,
    /// One line: what is flown and which figure of the paper it reproduces.
    pub description: &'static str,
}

/// Every scenario, once.
pub const SCENARIOS: [ScenarioInfo; 14] = [
    ScenarioInfo {
        name: "hover",
        id: ScenarioId::Flight(Scenario::Hover),
        description: "normal form q = [0, π/2, 0, π/2, 0, π/2], 20 s",
    },
    ScenarioInfo {
        name: "transform",
        id: ScenarioId::Flight(Scenario::Transform),
        description: "Fig. 12: normal form → [−0.6, −π/2, −0.6, 0, 0, π/2] at 0.31 rad/s, then hover (30 s)",
    },
    ScenarioInfo {
        name: "vertical-rhombus",
        id: ScenarioId::Flight(Scenario::VerticalRhombus),
        description: "Fig. 6(c)/15: the square in a vertical plane, links at 45°, singularity avoidance on (20 s)",
    },
    ScenarioInfo {
        name: "disturbance",
        id: ScenarioId::Flight(Scenario::Disturbance),
        description: "normal-form hover, 20 N for 0.1 s sideways on the end of link 4 at t = 5 s (15 s)",
    },
    ScenarioInfo {
        name: "rotor-failure",
        id: ScenarioId::Flight(Scenario::RotorFailure),
        description: "normal-form hover, rotor 2 out at t = 5 s: detected, allocated over three rotors, joints to a three-rotor form (20 s)",
    },
    ScenarioInfo {
        name: "rotor-failure-transform",
        id: ScenarioId::Flight(Scenario::RotorFailureTransform),
        description: "the transformation of Fig. 12 with rotor 2 out at t = 7 s, in the middle of it (20 s)",
    },
    ScenarioInfo {
        name: "rotor-failure-rhombus",
        id: ScenarioId::Flight(Scenario::RotorFailureRhombus),
        description: "hover in the Fig. 6(c) pose, rotor 2 out at t = 5 s (20 s)",
    },
    ScenarioInfo {
        name: "grasp-box",
        id: ScenarioId::Grasp(GraspScenario::Box),
        description: "Fig. 21: box 0.32 kg, 0.2 m, handed over in q = [0, π/4, 0, π/2, 0, π/4], thrust grasp, Alg. 2, up/down, move (22 s)",
    },
    ScenarioInfo {
        name: "grasp-cylinder",
        id: ScenarioId::Grasp(GraspScenario::Cylinder),
        description: "Fig. 23: cylinder 1.0 kg, Ø 0.125 m, same, then a 0.5 rad yaw turn (28 s)",
    },
    ScenarioInfo {
        name: "push-plate-side",
        id: ScenarioId::Plate(PlateScenario::Side),
        description: "Fig. 17: hatch plate 0.8 m, 1 kg, friction 3.5 N, pushed on its side to [0.07, 1.15] m, ψ = 0 (eq. 169–177) (10 s)",
    },
    ScenarioInfo {
        name: "push-plate-bottom",
        id: ScenarioId::Plate(PlateScenario::Bottom),
        description: "Fig. 19: same plate, dragged by its bottom with f_n = 5 N to [−0.04, 0.6] m, ψ = 0 (10 s)",
    },
    ScenarioInfo {
        name: "rvm-disturbance",
        id: ScenarioId::Rvm(RvmScenario::Disturbance),
        description: "stationary arm, 10-20 N x 20 ms impulses at random points every 3-5 s (9-10 s with --rvm off), seeded (24 s)",
    },
    ScenarioInfo {
        name: "rvm-arm-motion",
        id: ScenarioId::Rvm(RvmScenario::ArmMotion),
        description: "the arm moves the bar root up and down by 0.15-0.3 m, no feed-forward of the motion (20 s)",
    },
    ScenarioInfo {
        name: "rvm-sag",
        id: ScenarioId::Rvm(RvmScenario::Sag),
        description: "static sag with RVMs off; gravity compensation ramped in from 2 s, then LQR + trim (28 s)",
    },
];

/// The registry's methods of one family's enum: `from_name`, `name`, `description`, all read
/// from [`SCENARIOS`] (written once here for the four enums).
macro_rules! registered {
    ($enum:ident, $family:ident) => {
        impl $enum {
            /// Parses a CLI name (a row of [`SCENARIOS`] of this family).
            pub fn from_name(name: &str) -> Option<Self> {
                match find(name)?.id {
                    ScenarioId::$family(s) => Some(s),
                    #[allow(unreachable_patterns)]
                    _ => None,
                }
            }

            /// The CLI name.
            pub fn name(&self) -> &'static str {
                name_of(ScenarioId::$family(*self))
            }

            /// One-line description (from [`SCENARIOS`]).
            pub fn description(&self) -> &'static str {
                info(ScenarioId::$family(*self)).map_or("", |s| s.description)
            }
        }
    };
}

registered!(Scenario, Flight);
registered!(GraspScenario, Grasp);
registered!(PlateScenario, Plate);
registered!(RvmScenario, Rvm);

/// The row called `name`.
pub fn find(name: &str) -> Option<&'static ScenarioInfo> {
    SCENARIOS.iter().find(|s| s.name == name)
}

/// The row of `id` (every id has one: the table lists each variant once).
pub fn info(id: ScenarioId) -> Option<&'static ScenarioInfo> {
    SCENARIOS.iter().find(|s| s.id == id)
}

/// The name of `id` (`"?"` only if the table lacked it, which a test rules out).
pub fn name_of(id: ScenarioId) -> &'static str {
    info(id).map_or("?", |s| s.name)
}

/// The names of one family, in table order.
pub fn names(family: ScenarioFamily) -> impl Iterator<Item = &'static str> {
    SCENARIOS
        .iter()
        .filter(move |s| s.id.family() == family)
        .map(|s| s.name)
}
