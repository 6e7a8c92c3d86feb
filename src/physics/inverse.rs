//! The compensator N^-1: desired magnetization u_d -> field command v (stub API).
use super::integrator::PathError;
use super::params::ParamError;
use super::susceptibility::Model;
use serde::{Deserialize, Serialize};

/// Inverse operator with committed state (v, M) and a field limit v_max.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Inverse {
    model: Model,
    tol: f64,
    v_max: f64,
    v: f64,
    m: f64,
}

/// Result of [`Inverse::evaluate`].
#[derive(Debug, Clone, PartialEq)]
pub struct InverseEval {
    /// Field command.
    pub v: f64,
    /// Magnetization the model reaches at `v` (= u_d unless saturated).
    pub m: f64,
    /// dv/du_d = 1/F at the end (0 while saturated).
    pub slope: f64,
    /// u_d was not reachable within |v| <= v_max: v sits at the limit.
    pub saturated: bool,
    pub pole: bool,
}

impl Inverse {
    /// Demagnetized (v = 0, M = 0). `v_max` must be finite and > 0.
    pub fn new(model: Model, tol: f64, v_max: f64) -> Result<Inverse, ParamError> {
        todo!("{model:?}{tol}{v_max}")
    }
    pub fn evaluate(&self, u_d: f64) -> Result<InverseEval, PathError> {
        todo!("{u_d}")
    }
    pub fn commit(&mut self, eval: InverseEval) {
        self.v = eval.v;
        self.m = eval.m;
    }
    pub fn v(&self) -> f64 {
        self.v
    }
    pub fn m(&self) -> f64 {
        self.m
    }
    /// dv/du_d at the committed state in the last direction.
    pub fn slope(&self) -> f64 {
        todo!()
    }
    pub fn model(&self) -> &Model {
        &self.model
    }
    pub fn set_model(&mut self, model: Model) {
        self.model = model;
    }
    pub fn field_limit(&self) -> f64 {
        self.v_max
    }
    /// Must be finite and > 0; on error nothing changes.
    pub fn set_field_limit(&mut self, v_max: f64) -> Result<(), ParamError> {
        todo!("{v_max}")
    }
    pub fn tolerance(&self) -> f64 {
        self.tol
    }
    pub fn set_tolerance(&mut self, tol: f64) {
        self.tol = super::clamp_tolerance(tol);
    }
}
