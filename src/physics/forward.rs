//! The actuator model N: applied field H -> magnetization M (stub API).
use super::integrator::PathError;
use super::susceptibility::Model;
use serde::{Deserialize, Serialize};

/// Forward operator with committed state (H, M, last direction).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Forward {
    model: Model,
    tol: f64,
    h: f64,
    m: f64,
}

/// Result of [`Forward::evaluate`]: the state the operator would have after moving to `h`.
#[derive(Debug, Clone, PartialEq)]
pub struct ForwardEval {
    pub h: f64,
    pub m: f64,
    /// dM/dH at the end, in the direction of the move (or the last one).
    pub slope: f64,
    /// The pole rule was applied somewhere on the way.
    pub pole: bool,
}

impl Forward {
    /// Demagnetized: H = 0, M = 0.
    pub fn new(model: Model, tol: f64) -> Forward {
        Forward {
            model,
            tol,
            h: 0.0,
            m: 0.0,
        }
    }
    /// M after moving monotonically from the committed H to `h`; state unchanged.
    pub fn evaluate(&self, h: f64) -> Result<ForwardEval, PathError> {
        todo!("{h}")
    }
    /// Makes an evaluation the committed state.
    pub fn commit(&mut self, eval: ForwardEval) {
        self.h = eval.h;
        self.m = eval.m;
    }
    pub fn h(&self) -> f64 {
        self.h
    }
    pub fn m(&self) -> f64 {
        self.m
    }
    /// dM/dH at the committed state in the last direction of motion.
    pub fn slope(&self) -> f64 {
        todo!()
    }
    pub fn model(&self) -> &Model {
        &self.model
    }
    /// New parameters; the state (H, M) carries over.
    pub fn set_model(&mut self, model: Model) {
        self.model = model;
    }
    pub fn tolerance(&self) -> f64 {
        self.tol
    }
    pub fn set_tolerance(&mut self, tol: f64) {
        self.tol = super::clamp_tolerance(tol);
    }
}
