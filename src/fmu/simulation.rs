//! What an instance simulates, in parts with one job each:
//!
//! * [`Parameters`]: the model's parameters, checked as a whole;
//! * [`Experiment`]: start, stop and current time;
//! * [`Inputs`]: the inputs' values and derivatives;
//! * [`Memory`]: the committed hysteresis memory;
//! * [`Scratch`]: what is kept only to save work, never serialized.
//!
//! The first four are the serializable state ([`super::state_format`]); each
//! keeps its fields to itself. It knows the variables but nothing of an ABI,
//! the call states or the log.
//!
//! The jobs that need several parts are one module each, every one an `impl`
//! of [`Simulation`] that composes the parts: [`super::variables`] (get and
//! set by value reference), [`super::stepping`] (setup, initialization,
//! steps: where the memory is committed) and [`super::derivatives`] (output
//! and partial derivatives). Here: the parts, and the outputs at the current
//! inputs, which every job reads.

use super::experiment::Experiment;
use super::inputs::Inputs;
use super::interface::RealOutput;
use super::memory::Memory;
use super::operators::{estimate_of, Evaluation, Operators};
use super::parameters::Parameters;
use super::scratch::Scratch;

#[derive(Debug, Clone)]
pub struct Simulation {
    pub(super) parameters: Parameters,
    pub(super) experiment: Experiment,
    pub(super) inputs: Inputs,
    pub(super) memory: Memory,
    pub(super) scratch: Scratch,
}

impl Simulation {
    /// The start values of the model description.
    pub fn new() -> Result<Simulation, String> {
        Ok(Simulation::of_parts(
            Parameters::start()?,
            Inputs::start(),
            Experiment::unset(),
            Memory::uninitialized(),
        ))
    }

    /// A simulation of these parts (a restored state), with nothing saved
    /// yet.
    pub(super) fn of_parts(
        parameters: Parameters,
        inputs: Inputs,
        experiment: Experiment,
        memory: Memory,
    ) -> Simulation {
        Simulation {
            parameters,
            experiment,
            inputs,
            memory,
            scratch: Scratch::empty(),
        }
    }

    /// The end of the last step (the start time before the first).
    pub fn time(&self) -> f64 {
        self.experiment.time()
    }

    pub fn is_initialized(&self) -> bool {
        self.memory.is_initialized()
    }

    /// The inputs or the parameters changed: what was saved is stale.
    #[inline(always)]
    pub(super) fn invalidate(&mut self) {
        self.scratch.invalidate();
    }

    /// The committed operators when the outputs can be read from them.
    #[inline(always)]
    pub(super) fn settled_operators(&self) -> Option<&Operators> {
        self.memory
            .operators()
            .filter(|_| self.scratch.is_settled())
    }

    /// The evaluation at the current inputs, computed once per change.
    pub(super) fn evaluation(&mut self) -> Result<&Evaluation, String> {
        let (memory, parameters) = (&self.memory, &self.parameters);
        let inputs = self.inputs.values();
        // Between steps the measurement is not taken: a step takes it.
        self.scratch
            .evaluation(|| Ok(memory.evaluate_at(parameters, inputs, None)?))
    }

    /// The output at the current inputs. The estimates change only with a
    /// step: they are the committed ones (those of fresh operators before
    /// initialization).
    pub(super) fn output(&mut self, output: RealOutput) -> Result<f64, String> {
        if estimate_of(output).is_some() {
            return match self.memory.operators() {
                Some(ops) => Ok(ops.output(output)),
                None => {
                    Ok(Operators::fresh(&self.parameters, self.inputs.values().t)?.output(output))
                }
            };
        }
        match self.settled_operators() {
            Some(ops) => Ok(ops.output(output)),
            None => Ok(self.evaluation()?.output(output)),
        }
    }
}
