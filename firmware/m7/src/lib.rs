//! The cases the Cortex-M7 firmware runs, shared with the host check so that both compute the
//! same steps from the same inputs.
//!
//! Each case mirrors `benches/control_step.rs` (group `control_step_quad`) exactly: the built-in
//! [`DRAGON_QUAD`] in the normal form `q = [0, π/2, 0, π/2, 0, π/2]`, root attitude identity
//! (normal form) or [`fig6c_attitude`] (the Fig. 6(c) pose, where the singularity avoidance of
//! DRAGON (82)–(89) engages), a controller built by [`FlightController::with_defaults`], the
//! setpoint at the root attitude, no internal wrench, `dt = 0.025 s`, and an estimate whose root
//! x position varies slowly with the step count `k` (`0.01 · (k mod 100) / 100` m) and whose
//! gimbal angles are the previous command's.
#![no_std]
#![warn(missing_docs)]

use aerolink_core::control::allocation::Command;
use aerolink_core::control::pose::PoseSetpoint;
use aerolink_core::control::{
    ControlMethod, FlightController, RobotEstimate, StageMark, StepOutput,
};
use aerolink_core::multilink::quad::{fig6c_attitude, NORMAL_FORM};
use aerolink_core::multilink::wrench::vectored_force_block;
use aerolink_core::multilink::{JointAngles, RobotModel, DRAGON_QUAD};
use aerolink_core::Error;
use nalgebra::{Cholesky, Matrix3, SMatrix, SVector, Vector3, Vector6};

/// Links of the quad.
pub const N: usize = 4;
/// Untimed steps before the timed ones (as the issue asks: 20 warm-up steps).
pub const WARMUP_STEPS: usize = 20;
/// Timed steps per case (one full period of the slowly varying estimate).
pub const TIMED_STEPS: usize = 100;
/// Control period of every step [s] (as in the criterion bench).
pub const DT: f64 = 0.025;
/// f64 values printed per step: λ, φ, θ of the four rotors.
pub const VALUES_PER_STEP: usize = 3 * N;

/// The robot's pose in a case.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pose {
    /// Normal form, root attitude identity.
    NormalForm,
    /// Normal form rotated to the Fig. 6(c) attitude (`Rx(π/2) Rz(π/4)`).
    Fig6c,
}

/// One firmware case: a control method in a pose.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Case {
    /// Method name as in the criterion bench (`proposed`, `paper_literal`, `conventional`).
    pub method_name: &'static str,
    /// Pose name as in the criterion bench (`normal_form`, `fig6c`).
    pub pose_name: &'static str,
    /// The control method.
    pub method: ControlMethod,
    /// The pose.
    pub pose: Pose,
    /// The allocation's warm start (`AllocatorConfig::warm_start`, off by default; the
    /// `…_warm` cases turn it on).
    pub warm_start: bool,
}

const fn case(
    method_name: &'static str,
    method: ControlMethod,
    pose_name: &'static str,
    pose: Pose,
) -> Case {
    Case {
        method_name,
        pose_name,
        method,
        pose,
        warm_start: false,
    }
}

/// `case` with the allocation's warm start on, named `<method>_warm`.
const fn warm(method_name: &'static str, mut case: Case) -> Case {
    case.method_name = method_name;
    case.warm_start = true;
    case
}

/// Every case, in the order the firmware runs and prints them: the three methods with the
/// default settings, then the proposed and conventional ones with the warm start on.
pub const CASES: [Case; 10] = [
    case(
        "proposed",
        ControlMethod::Proposed,
        "normal_form",
        Pose::NormalForm,
    ),
    case("proposed", ControlMethod::Proposed, "fig6c", Pose::Fig6c),
    case(
        "paper_literal",
        ControlMethod::PaperLiteral,
        "normal_form",
        Pose::NormalForm,
    ),
    case(
        "paper_literal",
        ControlMethod::PaperLiteral,
        "fig6c",
        Pose::Fig6c,
    ),
    case(
        "conventional",
        ControlMethod::Conventional,
        "normal_form",
        Pose::NormalForm,
    ),
    case(
        "conventional",
        ControlMethod::Conventional,
        "fig6c",
        Pose::Fig6c,
    ),
    warm(
        "proposed_warm",
        case("", ControlMethod::Proposed, "normal_form", Pose::NormalForm),
    ),
    warm(
        "proposed_warm",
        case("", ControlMethod::Proposed, "fig6c", Pose::Fig6c),
    ),
    warm(
        "conventional_warm",
        case(
            "",
            ControlMethod::Conventional,
            "normal_form",
            Pose::NormalForm,
        ),
    ),
    warm(
        "conventional_warm",
        case("", ControlMethod::Conventional, "fig6c", Pose::Fig6c),
    ),
];

/// The root attitude `{W}R_{L_1}` of a pose (also the setpoint's attitude).
pub fn attitude(pose: Pose) -> Matrix3<f64> {
    match pose {
        Pose::NormalForm => Matrix3::identity(),
        Pose::Fig6c => fig6c_attitude(),
    }
}

/// A case's controller and estimate, stepped exactly as the criterion bench steps them.
#[derive(Debug, Clone, Copy)]
pub struct Runner {
    controller: FlightController<N>,
    estimate: RobotEstimate<N>,
    setpoint: PoseSetpoint,
    k: u64,
    iterations: StageIterations,
}

/// Iterations of the two allocation stages in one step, as the step's report gives them
/// (`SolveInfo::iterations`: the closed form or the warm start counts as the first; the
/// conventional method has one stage, reported twice). The singularity avoidance's re-solves are
/// not counted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct StageIterations {
    /// Stage 1 (the single stage of the conventional method).
    pub stage1: usize,
    /// Stage 2 (φ fixed).
    pub stage2: usize,
}

impl Runner {
    /// The controller and the initial estimate of `case`.
    pub fn new(case: &Case) -> Result<Self, Error> {
        let model = RobotModel::new(DRAGON_QUAD)?;
        let q = JointAngles::from_slice(&NORMAL_FORM)?;
        let attitude = attitude(case.pose);
        let mut controller = FlightController::with_defaults(model, case.method)?;
        controller.allocator_mut().config.warm_start = case.warm_start;
        Ok(Self {
            controller,
            estimate: RobotEstimate {
                root_position: Vector3::new(0.01, -0.02, 0.005),
                root_velocity: Vector3::new(0.01, 0.0, -0.01),
                root_attitude: attitude,
                root_angular_velocity: Vector3::new(0.02, -0.01, 0.03),
                q,
                phi: [0.0; N],
                theta: [0.0; N],
            },
            setpoint: PoseSetpoint {
                attitude,
                ..PoseSetpoint::default()
            },
            k: 0,
            iterations: StageIterations::default(),
        })
    }

    /// The stage iterations of the last step (zero before the first).
    pub fn last_iterations(&self) -> StageIterations {
        self.iterations
    }

    /// The case's controller (e.g. to change allocator settings between steps).
    pub fn controller_mut(&mut self) -> &mut FlightController<N> {
        &mut self.controller
    }

    /// Steps taken so far.
    pub fn steps(&self) -> u64 {
        self.k
    }

    /// One step: advance the estimate, run [`FlightController::step_probed`], feed the
    /// commanded gimbal angles back as the next estimate's.
    pub fn step<P: FnMut(StageMark)>(&mut self, probe: &mut P) -> Result<Command<N>, Error> {
        let out = self.step_output(probe)?;
        self.iterations = StageIterations {
            stage1: out.report.stage1.iterations,
            stage2: out.report.stage2.iterations,
        };
        Ok(out.command)
    }

    /// [`Self::step`] with the whole [`StepOutput`] (the command and the allocation's report).
    pub fn step_output<P: FnMut(StageMark)>(
        &mut self,
        probe: &mut P,
    ) -> Result<StepOutput<N>, Error> {
        self.k += 1;
        self.estimate.root_position.x = 0.01 * ((self.k % 100) as f64 / 100.0);
        let out = self.controller.step_probed(
            &self.estimate,
            &self.setpoint,
            &[Vector3::zeros(); N],
            DT,
            probe,
        )?;
        self.estimate.phi = out.command.phi;
        self.estimate.theta = out.command.theta;
        Ok(out)
    }
}

/// The bit patterns of a command in print order: λ₁…λ₄, φ₁…φ₄, θ₁…θ₄.
pub fn command_bits(command: &Command<N>) -> [u64; VALUES_PER_STEP] {
    let mut out = [0u64; VALUES_PER_STEP];
    let values = command
        .lambda
        .iter()
        .chain(command.phi.iter())
        .chain(command.theta.iter());
    for (slot, v) in out.iter_mut().zip(values) {
        *slot = v.to_bits();
    }
    out
}

/// The unit of cost: one minimum-norm solve `x = Aᵀ (A Aᵀ)⁻¹ b` of the quad's 6×12
/// vectored-force map A = Q̃ (DRAGON (49)–(50)) in the normal form, by a Cholesky factorisation
/// of the 6×6 normal matrix: the same problem and the same nalgebra calls as the criterion bench
/// `min_norm_cholesky_6x12`, so that the firmware can give every step as a multiple of it too.
#[derive(Debug, Clone, Copy)]
pub struct UnitSolve {
    a: SMatrix<f64, 6, 12>,
    b: Vector6<f64>,
}

impl UnitSolve {
    /// A = Q̃ of the quad in the normal form with zero gimbal angles, b = the gravity wrench
    /// plus a small offset (as in the bench).
    pub fn new() -> Result<Self, Error> {
        let model = RobotModel::new(DRAGON_QUAD)?;
        let q = JointAngles::from_slice(&NORMAL_FORM)?;
        let kin = model.kinematics(&q, &[0.0; N], &[0.0; N])?;
        let mut a = SMatrix::<f64, 6, 12>::zeros();
        for i in 0..N {
            let block = vectored_force_block(&kin, i).ok_or(Error::NumericalFailure {
                what: "unit solve: vectored-force block",
            })?;
            a.fixed_view_mut::<6, 3>(0, 3 * i).copy_from(&block);
        }
        let b = model.gravity_wrench(&Matrix3::identity())
            + Vector6::new(0.3, -0.2, 0.5, 0.05, -0.04, 0.02);
        Ok(Self { a, b })
    }

    /// The solve itself (`None` if A Aᵀ is not positive definite, which it is for the quad).
    pub fn solve(&self) -> Option<SVector<f64, 12>> {
        let chol = Cholesky::new(self.a * self.a.transpose())?;
        Some(self.a.transpose() * chol.solve(&self.b))
    }

    /// ‖A x − b‖ of a solution (≈ 0: the map has full rank).
    pub fn residual(&self, x: &SVector<f64, 12>) -> f64 {
        (self.a * x - self.b).norm()
    }
}
