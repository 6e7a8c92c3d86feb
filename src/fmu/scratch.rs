//! What an instance keeps between calls only to save work: derived from the
//! other parts of the simulation, never serialized (a restored state starts
//! without it), and emptied whenever what it was derived from changes.

use super::operators::Evaluation;

#[derive(Debug, Clone)]
pub struct Scratch {
    /// The evaluation at the current inputs, or why it failed: a failure is
    /// not retried until the inputs or the state change (a failing evaluation
    /// can cost up to the integrator's step limit).
    evaluation: Option<Result<Evaluation, String>>,
    /// The inputs are those of the last commit and nothing changed since: the
    /// evaluation would move nothing, so outputs and slopes are read from the
    /// committed state without building one.
    settled: bool,
    /// The slot a step evaluates into and commits from, so that a step fills
    /// it in place instead of building and moving a whole evaluation (both
    /// operators' steps). Its contents mean nothing outside a commit, which
    /// must follow a successful fill: a failed step may leave a partial
    /// evaluation here (never committed).
    step: Evaluation,
}

impl Scratch {
    pub(super) fn empty() -> Scratch {
        Scratch {
            evaluation: None,
            settled: false,
            step: Evaluation::EMPTY,
        }
    }

    /// The inputs or the parameters changed.
    #[inline(always)]
    pub(super) fn invalidate(&mut self) {
        self.evaluation = None;
        self.settled = false;
    }

    /// The step's evaluation was committed: the inputs are those of the
    /// committed state.
    #[inline(always)]
    pub(super) fn settle(&mut self) {
        self.evaluation = None;
        self.settled = true;
    }

    #[inline(always)]
    pub(super) fn is_settled(&self) -> bool {
        self.settled
    }

    /// The evaluation at the current inputs: `evaluate` once per change.
    pub(super) fn evaluation(
        &mut self,
        evaluate: impl FnOnce() -> Result<Evaluation, String>,
    ) -> Result<&Evaluation, String> {
        match self.evaluation.get_or_insert_with(evaluate) {
            Ok(e) => Ok(e),
            Err(e) => Err(e.clone()),
        }
    }

    /// The slot for a step to evaluate into.
    #[inline(always)]
    pub(super) fn step_slot(&mut self) -> &mut Evaluation {
        &mut self.step
    }

    /// The step's evaluation, to commit.
    #[inline(always)]
    pub(super) fn step_evaluation(&self) -> &Evaluation {
        &self.step
    }
}
