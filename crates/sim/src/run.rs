//! The one simulation loop. A plant ([`Plant`]: the robot's [`crate::Simulation`], the RVM
//! bar) is stepped at its physics rate; at every control instant (t = 0 first) the scenario's
//! [`RunHooks::control`] reads the sensors and sets the command that the plant holds until the
//! next one (zero-order hold). Scenario behaviour — a hand giving way, a planner, an estimator,
//! metrics, logs — comes in through the other hooks, as rapier's `PhysicsPipeline::step` takes
//! `PhysicsHooks` / `EventHandler`: no scenario writes its own loop.

use std::sync::atomic::{AtomicBool, Ordering};

use serde::Serialize;

use crate::SimError;

/// How a run ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(into = "String")]
pub enum RunOutcome {
    /// The requested duration was simulated.
    Completed,
    /// The state left the divergence bounds.
    Diverged {
        /// What diverged.
        what: String,
    },
    /// The stop flag was raised (e.g. Ctrl-C).
    Interrupted,
    /// The controller returned an error.
    ControllerFailed {
        /// The controller's message.
        message: String,
    },
}

impl RunOutcome {
    /// True for [`RunOutcome::Completed`].
    pub fn completed(&self) -> bool {
        matches!(self, RunOutcome::Completed)
    }
}

impl std::fmt::Display for RunOutcome {
    /// `completed`, `diverged: …`, `interrupted` or `controller failed: …` (the summaries'
    /// `outcome` field).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RunOutcome::Completed => write!(f, "completed"),
            RunOutcome::Diverged { what } => write!(f, "diverged: {what}"),
            RunOutcome::Interrupted => write!(f, "interrupted"),
            RunOutcome::ControllerFailed { message } => write!(f, "controller failed: {message}"),
        }
    }
}

impl From<RunOutcome> for String {
    fn from(o: RunOutcome) -> String {
        o.to_string()
    }
}

/// Summary of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunReport {
    /// Simulated time at the end \[s\].
    pub end_time: f64,
    /// Physics steps taken in this run.
    pub steps: u64,
    /// Controller updates in this run.
    pub control_updates: u64,
    /// How the run ended.
    pub outcome: RunOutcome,
}

/// Something the loop can step: physics at a fixed step, a control period in steps.
pub trait Plant {
    /// Simulated time \[s\].
    fn time(&self) -> f64;
    /// Physics steps taken since the start.
    fn steps(&self) -> u64;
    /// Physics steps between control updates (at least 1).
    fn control_period_steps(&self) -> u64;
    /// One physics step with the held command. [`SimError::Diverged`] ends the run as
    /// [`RunOutcome::Diverged`]; any other error is a failure of the run.
    fn step(&mut self) -> Result<(), SimError>;
}

/// What a control update decided.
#[derive(Debug, Clone, PartialEq)]
pub enum Control {
    /// A command was set; the run goes on.
    Applied,
    /// The run ends with this outcome (the controller failed or gave a non-finite command).
    Stop(RunOutcome),
}

/// A scenario's behaviour in the loop. Only [`RunHooks::control`] is required.
pub trait RunHooks<P: Plant> {
    /// The error of the hooks (the scenario's own error type, which wraps [`SimError`]).
    type Error: From<SimError>;

    /// At each control instant: read the sensors, run the controller, set the plant's command.
    fn control(&mut self, plant: &mut P) -> Result<Control, Self::Error>;

    /// Before each physics step, after the control update of that instant (scenario set-up
    /// between steps: a hand letting go, a push, an impulse).
    fn before_step(&mut self, _plant: &mut P) -> Result<(), Self::Error> {
        Ok(())
    }

    /// After each physics step (metrics, logs, observers of the true state).
    fn after_step(&mut self, _plant: &mut P) -> Result<(), Self::Error> {
        Ok(())
    }

    /// Once at the end of the run, however it ended (finish files here).
    fn finish(&mut self, _plant: &P, _report: &RunReport) -> Result<(), Self::Error> {
        Ok(())
    }
}

/// Runs `plant` for `steps` physics steps with the scenario's `hooks`; a raised `stop` flag
/// (Ctrl-C, SIGTERM) ends the run as [`RunOutcome::Interrupted`]. `finish` is called however
/// the run ends; the first hook error (e.g. a log that cannot be written) is returned, after
/// `finish` has run.
pub fn run_loop<P: Plant, E: From<SimError>>(
    plant: &mut P,
    steps: u64,
    hooks: &mut dyn RunHooks<P, Error = E>,
    stop: Option<&AtomicBool>,
) -> Result<RunReport, E> {
    let mut report = RunReport {
        end_time: plant.time(),
        steps: 0,
        control_updates: 0,
        outcome: RunOutcome::Completed,
    };
    let result = run_steps(plant, steps, hooks, stop, &mut report);
    report.end_time = plant.time();
    let finished = hooks.finish(plant, &report);
    result.and(finished).map(|()| report)
}

fn run_steps<P: Plant, E: From<SimError>>(
    plant: &mut P,
    steps: u64,
    hooks: &mut dyn RunHooks<P, Error = E>,
    stop: Option<&AtomicBool>,
    report: &mut RunReport,
) -> Result<(), E> {
    let period = plant.control_period_steps().max(1);
    for _ in 0..steps {
        if stop.is_some_and(|f| f.load(Ordering::Relaxed)) {
            report.outcome = RunOutcome::Interrupted;
            return Ok(());
        }
        if plant.steps().is_multiple_of(period) {
            match hooks.control(plant)? {
                Control::Applied => report.control_updates += 1,
                Control::Stop(outcome) => {
                    report.outcome = outcome;
                    return Ok(());
                }
            }
        }
        hooks.before_step(plant)?;
        match plant.step() {
            Ok(()) => {}
            Err(SimError::Diverged { what, .. }) => {
                report.steps += 1;
                report.outcome = RunOutcome::Diverged { what };
                return Ok(());
            }
            Err(e) => return Err(e.into()),
        }
        report.steps += 1;
        hooks.after_step(plant)?;
    }
    Ok(())
}
