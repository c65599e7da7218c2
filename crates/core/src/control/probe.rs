//! Stage marks of the control step, for profiling on a flight computer (DESIGN.md, "hot path").
//!
//! [`super::FlightController::step_probed`] and [`super::allocation::Allocator::allocate_probed`]
//! call a caller-supplied closure with a [`StageMark`] each time a stage of the step has
//! finished, so that firmware can read a cycle counter between stages without the core knowing
//! of any clock. The plain `step`/`allocate` pass an empty closure, which compiles away.

/// The stage of the control step that has just finished.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StageMark {
    /// Forward kinematics at the measured (q, φ, θ) and the CoG state (Sec. 2.1, eq. 19–20).
    Kinematics,
    /// Pose control: the desired full and truncated wrenches (eq. 23–30, 40–44).
    PoseControl,
    /// Stage 1 of the allocation, or the single stage of the conventional method
    /// (DRAGON (45)–(53), (31)–(32)).
    Stage1,
    /// Singularity avoidance after stage 1 (DRAGON (82)–(89)); marked even when it is off.
    SingularityAvoidance,
    /// Stage 2 with φ fixed (DRAGON (62)–(69)) and the large-thrust avoidance of Alg. 1;
    /// marked (at once) for the conventional method too.
    Stage2,
    /// Limits, final residual and the feasibility diagnostics of the command (eq. 77–78).
    Output,
}

impl StageMark {
    /// Every mark in the order a step emits them.
    pub const ALL: [StageMark; 6] = [
        StageMark::Kinematics,
        StageMark::PoseControl,
        StageMark::Stage1,
        StageMark::SingularityAvoidance,
        StageMark::Stage2,
        StageMark::Output,
    ];

    /// Lower-case name used in JSON (`kinematics`, `pose_control`, `stage1`,
    /// `singularity_avoidance`, `stage2`, `output`).
    pub fn as_str(&self) -> &'static str {
        match self {
            StageMark::Kinematics => "kinematics",
            StageMark::PoseControl => "pose_control",
            StageMark::Stage1 => "stage1",
            StageMark::SingularityAvoidance => "singularity_avoidance",
            StageMark::Stage2 => "stage2",
            StageMark::Output => "output",
        }
    }

    /// Position of the mark in [`StageMark::ALL`].
    pub fn index(&self) -> usize {
        *self as usize
    }
}
