//! Setup, initialization and communication steps: where the hysteresis memory
//! is committed, with the time semantics of `docs/model.md` (section "Time
//! semantics"). What a commit did that a host should hear of comes back as
//! [`Notices`]; the instance logs them.

use super::experiment::Experiment;
use super::inputs::{Ramps, RealInputs};
use super::notices::{Committed, Notice, Notices};
use super::operators::Evaluation;
use super::parameters::ToleranceNote;
use super::simulation::Simulation;

/// Why a step was not taken.
#[derive(Debug, Clone, PartialEq)]
pub enum StepFailure {
    /// The arguments or the inputs are wrong (an error).
    Refused(String),
    /// The model could not be integrated over the step; nothing was committed
    /// (a discard).
    Failed(String),
}

impl Simulation {
    /// The experiment's setup (fmi2SetupExperiment, fmi3EnterInitializationMode).
    /// Returns what the host should hear of the tolerance it asked for.
    pub fn setup(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Result<Option<ToleranceNote>, String> {
        let experiment = Experiment::new(start_time, stop_time)?;
        let note = self.parameters.set_importer_tolerance(tolerance)?;
        self.experiment = experiment;
        Ok(note)
    }

    /// Commits the initial evaluation: from the demagnetized state along the
    /// virgin curves to the inputs at the start time.
    pub fn exit_initialization(&mut self) -> Result<Notices, String> {
        self.memory.initialize(
            &self.parameters,
            self.inputs.values(),
            self.scratch.step_slot(),
        )?;
        self.inputs.finish_initialization();
        self.experiment.restart();
        Ok(self.commit())
    }

    /// Makes the step's evaluation the committed state.
    #[inline(always)]
    fn commit(&mut self) -> Notices {
        let notices = self.memory.commit(self.scratch.step_evaluation());
        self.scratch.settle();
        notices
    }

    /// The step `(t, t+h)`: the inputs move over it along their lines
    /// ([`super::inputs::Inputs::ramps`]), the parameters are taken at the
    /// temperature of its end, and the state is committed there.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<Notices, StepFailure> {
        use StepFailure::Refused;
        let end_time = self.experiment.step_end(t, h).map_err(Refused)?;
        let Some(ops) = self.memory.operators() else {
            return Err(Refused("the instance is not initialized".into()));
        };
        let end = self.inputs.at_end_of_step(h);
        if !end.is_finite() {
            return Err(Refused(format!(
                "the inputs at the end of the step are not finite (u_d = {}, H = {}, B = {}, T = {})",
                end.u_d, end.h, end.b, end.t
            )));
        }
        let ramps = self.inputs.ramps(h);
        let warmer = self.parameters.thermal() && end.t != ops.temperature;
        if self.inputs.held_in_next_step() && !warmer {
            ops.evaluate_into(
                self.parameters.series(),
                end,
                &ramps,
                self.scratch.step_slot(),
            )
        } else {
            self.evaluate_along_line(end, &ramps, warmer)
        }
        .map_err(StepFailure::Failed)?;
        self.inputs.finish_step(end);
        self.experiment.advance_to(end_time);
        Ok(self.commit())
    }

    /// With input derivatives the path runs from the committed state to the
    /// inputs set at t (a jump if they differ from the last step's end), then
    /// along the line to `end`: two monotone moves, since hysteresis depends on
    /// the path and not only on its end. At a new temperature (`warmer`) the
    /// parameters change between the two, as a tunable parameter would. The
    /// operators so moved and retuned replace the committed ones and the
    /// evaluation from them to `end` is the step's (an evaluation belongs to
    /// the operators it came from); on an error nothing changes.
    fn evaluate_along_line(
        &mut self,
        end: RealInputs,
        ramps: &Ramps,
        warmer: bool,
    ) -> Result<(), String> {
        let mut ops = self
            .memory
            .operators()
            .cloned()
            .ok_or_else(|| "the instance is not initialized".to_string())?;
        let mut first_pole = false;
        if !self.inputs.held_in_next_step() {
            let at_t = self
                .memory
                .evaluate_at(&self.parameters, self.inputs.values())?;
            first_pole = at_t.pole;
            ops.commit(&at_t);
        }
        if warmer {
            ops.retune_to_temperature(&self.parameters, end.t)?;
        }
        let mut e = Evaluation::EMPTY;
        ops.evaluate_into(self.parameters.series(), end, ramps, &mut e)?;
        // Report the pole rule for either leg.
        e.pole |= first_pole;
        self.memory.replace_operators(ops);
        *self.scratch.step_slot() = e;
        Ok(())
    }

    /// The notices of the last commit, in order, with what they report read
    /// from the state it committed.
    pub fn notices(&self, notices: Notices) -> impl Iterator<Item = Notice> {
        notices.describe(Committed {
            time: self.experiment.time(),
            u_d: self.inputs.values().u_d,
            v_max: self.parameters.v_max(),
            v: self
                .memory
                .operators()
                .map_or(f64::NAN, |ops| ops.inverse.v()),
        })
    }
}
