//! The actuator model N: applied field H -> magnetization M.

use crate::direction::Direction;
use crate::field::{field_settings, first_field_step, FieldOde};
use crate::integrator::{self, Path, PathError, Target};
use crate::memory::{check_finite, stored_tolerance, ForwardMemory, MemoryError};
use crate::params::clamp_tolerance;
use crate::susceptibility::Model;

/// Forward operator with committed state (H, M, last direction).
///
/// Besides the state it keeps the integrator's last step (the path cache), so a
/// monotone sequence of fields reuses one adaptive step sequence whatever the
/// sampling; the cache is dropped on reversal or parameter change.
#[derive(Debug, Clone, PartialEq)]
pub struct Forward {
    model: Model,
    tol: f64,
    h: f64,
    m: f64,
    dir: Direction,
    path: Option<Path>,
}

/// Result of [`Forward::evaluate`]: the state the operator would have after moving to `h`.
#[derive(Debug, Clone, PartialEq)]
pub struct ForwardEval {
    pub h: f64,
    pub m: f64,
    /// Direction of the move (the previous one if `h` did not change).
    pub dir: Direction,
    /// The pole rule was applied somewhere on the way.
    pub pole: bool,
    /// The work of the evaluation, in evaluations of the model's curve (of
    /// F or of the pinning switch).
    pub evaluations: u32,
    path: Option<Path>,
    /// The operator's path is unchanged (and `path` not filled): a commit
    /// keeps it. Which is why an evaluation is committed only into the
    /// operator it was evaluated from.
    keeps_path: bool,
}

impl ForwardEval {
    /// A move that leaves the path as it is (none, or read inside it).
    #[inline]
    fn set_kept(&mut self, h: f64, m: f64, dir: Direction) {
        self.h = h;
        self.m = m;
        self.dir = dir;
        self.pole = false;
        self.evaluations = 0;
        self.keeps_path = true;
    }

    /// Nothing evaluated yet: a slot for [`Forward::evaluate_into`], not an
    /// evaluation to commit.
    pub const EMPTY: ForwardEval = ForwardEval {
        h: 0.0,
        m: 0.0,
        dir: Direction::Up,
        pole: false,
        evaluations: 0,
        path: None,
        keeps_path: false,
    };
}

impl Forward {
    /// Demagnetized: H = 0, M = 0.
    pub fn new(model: Model, tol: f64) -> Forward {
        Forward {
            model,
            tol: clamp_tolerance(tol),
            h: 0.0,
            m: 0.0,
            dir: Direction::Up,
            path: None,
        }
    }

    /// M after moving monotonically from the committed H to `h`; state unchanged.
    pub fn evaluate(&self, h: f64) -> Result<ForwardEval, PathError> {
        let mut eval = ForwardEval::EMPTY;
        self.evaluate_into(h, &mut eval)?;
        Ok(eval)
    }

    /// [`Forward::evaluate`] into `eval` (unspecified after an error), for a
    /// caller that keeps its evaluation in place (the FMU's step): most of an
    /// evaluation is the integrator's path, and each move of it through a
    /// `Result` costs more instructions than reading a sample off that path.
    pub fn evaluate_into(&self, h: f64, eval: &mut ForwardEval) -> Result<(), PathError> {
        if !h.is_finite() {
            return Err(PathError::NonFinite(h));
        }
        let Some(dir) = Direction::between(self.h, h) else {
            eval.set_kept(h, self.m, self.dir);
            return Ok(());
        };
        if let Some(m) = self.read_inside(dir, h) {
            eval.set_kept(h, m, dir);
            return Ok(());
        }
        let ode = FieldOde {
            model: &self.model,
            dir,
        };
        let (path, started) = Path::resume_into(
            &mut eval.path,
            &self.path,
            &ode,
            (self.h, self.m),
            dir,
            first_field_step(&self.model),
        );
        let settings = field_settings(&self.model, self.tol);
        let adv = integrator::advance(&ode, path, Target::At(h), &settings)?;
        eval.h = h;
        eval.m = adv.y;
        eval.dir = dir;
        eval.pole = adv.flagged;
        eval.evaluations = adv.evaluations.saturating_add(started);
        eval.keeps_path = false;
        Ok(())
    }

    /// Makes an evaluation the committed state: only one that `evaluate` or
    /// `evaluate_into` of this operator, in its present state, returned `Ok`
    /// for (not [`ForwardEval::EMPTY`], nor what a failed `evaluate_into`
    /// left, nor another operator's).
    pub fn commit(&mut self, eval: &ForwardEval) {
        self.h = eval.h;
        self.m = eval.m;
        self.dir = eval.dir;
        if !eval.keeps_path {
            Path::copy_option(&mut self.path, &eval.path);
        }
    }

    /// The common sample of a fine sampling: a move to `h` that ends inside
    /// the kept step, read off it (see [`Path::read_inside`]).
    #[inline]
    fn read_inside(&self, dir: Direction, h: f64) -> Option<f64> {
        self.path.as_ref()?.read_inside(dir, h)
    }

    /// Evaluate and commit in one go.
    pub fn step(&mut self, h: f64) -> Result<f64, PathError> {
        // The common sample needs no evaluation's slot (most of which is a
        // path to copy in and out).
        if let Some(dir) = Direction::between(self.h, h) {
            if let Some(m) = self.read_inside(dir, h) {
                self.h = h;
                self.m = m;
                self.dir = dir;
                return Ok(m);
            }
        }
        let mut e = ForwardEval::EMPTY;
        self.evaluate_into(h, &mut e)?;
        self.commit(&e);
        Ok(e.m)
    }

    pub fn h(&self) -> f64 {
        self.h
    }
    pub fn m(&self) -> f64 {
        self.m
    }
    pub fn direction(&self) -> Direction {
        self.dir
    }

    /// dM/dH at the committed state in the last direction of motion.
    pub fn slope(&self) -> f64 {
        self.model.susceptibility(self.h, self.m, self.dir).value
    }

    /// dM/dH at the committed state for a further move in `dir`.
    pub fn slope_toward(&self, dir: Direction) -> f64 {
        self.model.susceptibility(self.h, self.m, dir).value
    }

    /// dM/dH at the end of an evaluation for a further move in `dir` (right
    /// after a reversal this is the reversible slope, not the one of the branch
    /// that led there).
    pub fn slope_at(&self, eval: &ForwardEval, dir: Direction) -> f64 {
        self.model.susceptibility(eval.h, eval.m, dir).value
    }

    pub fn model(&self) -> &Model {
        &self.model
    }

    /// New parameters; the state (H, M) carries over.
    pub fn set_model(&mut self, model: Model) {
        if model != self.model {
            self.model = model;
            self.path = None;
        }
    }

    pub fn tolerance(&self) -> f64 {
        self.tol
    }

    pub fn set_tolerance(&mut self, tol: f64) {
        let tol = clamp_tolerance(tol);
        if tol != self.tol {
            self.tol = tol;
            self.path = None;
        }
    }

    /// The operator's memory as plain data.
    pub fn memory(&self) -> ForwardMemory {
        ForwardMemory {
            model: self.model,
            tolerance: self.tol,
            h: self.h,
            m: self.m,
            dir: self.dir,
            path: self.path.as_ref().map(Path::memory),
        }
    }

    /// The operator with that memory, checked as the constructor would.
    pub fn from_memory(memory: &ForwardMemory) -> Result<Forward, MemoryError> {
        check_finite(&[memory.h, memory.m], "the actuator's state")?;
        Ok(Forward {
            model: memory.model,
            tol: stored_tolerance(memory.tolerance)?,
            h: memory.h,
            m: memory.m,
            dir: memory.dir,
            path: memory.path.as_ref().map(Path::from_memory).transpose()?,
        })
    }
}
