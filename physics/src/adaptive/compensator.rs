//! The adaptive compensator: the compensator `N^-1` with the estimator in
//! front of it (docs/adaptive.md, "The adaptive compensator").
//!
//! Per communication step it receives the demand `u_d` and the measurement
//! `M_meas` of the actuator's response to its committed command, pairs the
//! measurement with its own prediction of it (its committed M, the
//! sensitivities there), updates the estimates, sets its model to them with
//! its state (v, M) carried over, and moves to `u_d`. Without adaptation it
//! is the compensator, bit for bit.

use super::estimator::{Estimator, EstimatorMemory, Update, MEASUREMENT_LIMIT};
use super::parameters::{Estimated, PARAMETER_COUNT};
use super::sensitivity::PathSensitivity;
use super::settings::AdaptSettings;
use super::AdaptError;
use crate::direction::Direction;
use crate::inverse::{Inverse, InverseEval};
use crate::memory::{InverseMemory, MemoryError};
use crate::params::RawParams;
use crate::susceptibility::Model;

/// The compensator with online estimation of its parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct Adaptive {
    inverse: Inverse,
    /// The parameters the user gave: the compensator's without adaptation,
    /// the estimator's prior with it.
    nominal: Model,
    adapt: bool,
    estimator: Estimator,
    /// `dM/dp` at the committed (v, M), along the path since adaptation
    /// began.
    sensitivity: PathSensitivity,
    /// The last committed move changed the field: its M is at a new point
    /// of the path.
    fresh: bool,
    /// What the last committed measurement did.
    update: Option<Update>,
}

/// Result of [`Adaptive::evaluate`]: the state the operator would have
/// after the measurement and the move to `u_d`.
#[derive(Debug, Clone, PartialEq)]
pub struct AdaptiveEval {
    /// The compensator's move (v, M, direction, saturation, pole).
    pub inverse: InverseEval,
    /// What the measurement did (`None` without adaptation).
    pub update: Option<Update>,
    /// Evaluations of the model's curve by the sensitivities' integration.
    pub sensitivity_evaluations: u32,
    model: Model,
    estimator: Estimator,
    sensitivity: PathSensitivity,
    fresh: bool,
}

impl AdaptiveEval {
    /// The field command.
    pub fn v(&self) -> f64 {
        self.inverse.v
    }
    /// The model the move was made with (the estimates').
    pub fn model(&self) -> &Model {
        &self.model
    }
    /// The estimates after the measurement.
    pub fn estimates(&self) -> RawParams {
        self.estimator.estimates()
    }
    /// Their standard deviations, as [`Adaptive::uncertainty`].
    pub fn uncertainty(&self) -> [Option<f64>; PARAMETER_COUNT] {
        self.estimator.uncertainty()
    }
    /// The measurement offset estimated, A/m.
    pub fn offset(&self) -> f64 {
        self.estimator.offset()
    }
}

/// The adaptive compensator's memory as plain data.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveMemory {
    /// The compensator's, with the model it moves with (the estimates').
    pub inverse: InverseMemory,
    pub nominal: Model,
    pub settings: AdaptSettings,
    pub adapt: bool,
    pub estimator: EstimatorMemory,
    pub sensitivity: PathSensitivity,
    pub fresh: bool,
}

impl Adaptive {
    /// The compensator `inverse` (its model the nominal parameters) with
    /// adaptation off. The settings are checked now, the curve when
    /// adaptation is switched on.
    pub fn new(inverse: Inverse, settings: AdaptSettings) -> Result<Adaptive, AdaptError> {
        settings.check().map_err(AdaptError::Setting)?;
        let nominal = *inverse.model();
        Ok(Adaptive {
            inverse,
            nominal,
            adapt: false,
            estimator: Estimator::new(&nominal, settings),
            sensitivity: PathSensitivity::ZERO,
            fresh: false,
            update: None,
        })
    }

    /// Switches adaptation on or off. On: the sensitivities start at zero
    /// at the committed point (those of the path before are not known; they
    /// build up along the path, and the estimates move only once the data
    /// determine them), from the estimates as they are. Off: the
    /// compensator returns to the nominal parameters, its state (v, M)
    /// carried over; the estimator keeps its state.
    pub fn set_adapt(&mut self, adapt: bool) -> Result<(), AdaptError> {
        if adapt == self.adapt {
            return Ok(());
        }
        if adapt {
            check_curve(&self.nominal)?;
            self.sensitivity = PathSensitivity::ZERO;
            self.fresh = false;
        } else {
            self.inverse.set_model(self.nominal);
        }
        self.adapt = adapt;
        Ok(())
    }

    pub fn adapt(&self) -> bool {
        self.adapt
    }

    /// New nominal parameters: the compensator takes them (state carried
    /// over) and the estimator starts again from them.
    pub fn set_nominal(&mut self, model: Model) -> Result<(), AdaptError> {
        if self.adapt {
            check_curve(&model)?;
        }
        self.nominal = model;
        self.inverse.set_model(model);
        self.estimator = Estimator::new(&model, *self.estimator.settings());
        self.sensitivity = PathSensitivity::ZERO;
        self.fresh = false;
        Ok(())
    }

    pub fn nominal(&self) -> &Model {
        &self.nominal
    }

    pub fn settings(&self) -> &AdaptSettings {
        self.estimator.settings()
    }

    /// New settings, checked (nothing changes on error). The estimator
    /// starts again from the nominal parameters where the unknowns change
    /// (the parameters estimated, the offset); otherwise it continues from
    /// its state under the new settings.
    pub fn set_settings(&mut self, settings: AdaptSettings) -> Result<(), AdaptError> {
        settings.check().map_err(AdaptError::Setting)?;
        let old = *self.estimator.settings();
        if settings.parameters != old.parameters || settings.offset != old.offset {
            self.estimator = Estimator::new(&self.nominal, settings);
            self.sensitivity = PathSensitivity::ZERO;
            self.fresh = false;
        } else {
            let memory = self.estimator.memory();
            self.estimator = Estimator::from_memory(&self.nominal, settings, &memory)
                .map_err(AdaptError::Settings)?;
        }
        Ok(())
    }

    /// The state after the measurement `m_meas` (A/m: the actuator's
    /// magnetization at the committed command, `dt` seconds after the last
    /// measurement) and the move to `u_d`; the operator is unchanged.
    /// Without adaptation `m_meas` and `dt` are not used and the move is the
    /// compensator's. A measurement that is not finite, lies beyond
    /// [`MEASUREMENT_LIMIT`] times the estimated Ms or is an outlier is
    /// refused with an error.
    pub fn evaluate(&self, u_d: f64, m_meas: f64, dt: f64) -> Result<AdaptiveEval, AdaptError> {
        if !self.adapt {
            return Ok(AdaptiveEval {
                inverse: self.inverse.evaluate(u_d).map_err(AdaptError::Path)?,
                update: None,
                sensitivity_evaluations: 0,
                model: *self.inverse.model(),
                estimator: self.estimator,
                sensitivity: self.sensitivity,
                fresh: false,
            });
        }
        if !m_meas.is_finite() {
            return Err(AdaptError::NonFinite(m_meas));
        }
        let ms = self.estimator.estimates().ms;
        if m_meas.abs() > MEASUREMENT_LIMIT * ms {
            return Err(AdaptError::BeyondSaturation {
                measurement: m_meas,
                limit: MEASUREMENT_LIMIT * ms,
            });
        }
        if !(dt.is_finite() && dt > 0.0) {
            return Err(AdaptError::TimeStep(dt));
        }
        let residual = m_meas - self.inverse.m();
        let (estimator, update) =
            self.estimator
                .update(residual, &self.sensitivity.s, self.fresh, dt)?;
        self.moved(u_d, estimator, Some(update))
    }

    /// The state after the move to `u_d` without a measurement (the move
    /// that leaves initialization, where no response to a command is
    /// measured yet): the estimates stay, the sensitivities follow the move.
    /// Without adaptation the compensator's move.
    pub fn evaluate_unmeasured(&self, u_d: f64) -> Result<AdaptiveEval, AdaptError> {
        if !self.adapt {
            return self.evaluate(u_d, 0.0, 0.0);
        }
        self.moved(u_d, self.estimator, None)
    }

    /// The move to `u_d` with the estimator's model, and the sensitivities
    /// along it.
    fn moved(
        &self,
        u_d: f64,
        estimator: Estimator,
        update: Option<Update>,
    ) -> Result<AdaptiveEval, AdaptError> {
        let model = estimator.model();
        let inverse = if model == *self.inverse.model() {
            self.inverse.evaluate(u_d)
        } else {
            let mut moved = self.inverse.clone();
            moved.set_model(model);
            moved.evaluate(u_d)
        }
        .map_err(AdaptError::Path)?;
        let atol = self.sensitivity_tolerance(&estimator, &model);
        let from = (self.inverse.v(), self.inverse.m());
        let moved = self
            .sensitivity
            .advance(&model, self.settings().parameters, &atol, from, inverse.v)
            .map_err(AdaptError::Path)?;
        Ok(AdaptiveEval {
            fresh: inverse.v != self.inverse.v(),
            inverse,
            update,
            sensitivity_evaluations: moved.evaluations,
            model,
            estimator,
            sensitivity: moved.sensitivity,
        })
    }

    /// The local error bounds of the sensitivities' integration: the
    /// model's tolerance (of Ms) on M and on each `dM/dtheta`, the change
    /// of M per unit of the estimator's coordinate (`dp/dtheta` times
    /// `dM/dp`).
    fn sensitivity_tolerance(
        &self,
        estimator: &Estimator,
        model: &Model,
    ) -> [f64; 1 + PARAMETER_COUNT] {
        let atol = self.inverse.tolerance() * model.params.ms();
        let raw = model.params.raw();
        let mut out = [atol; 1 + PARAMETER_COUNT];
        for p in Estimated::ALL {
            let jacobian = estimator.jacobian(p, p.value_of(&raw)).abs();
            out[1 + p as usize] = atol / jacobian;
        }
        out
    }

    /// Makes an evaluation the committed state: only one that `evaluate` of
    /// this operator, in its present state, returned `Ok` for.
    pub fn commit(&mut self, eval: &AdaptiveEval) {
        self.inverse.set_model(eval.model);
        self.inverse.commit(&eval.inverse);
        self.estimator = eval.estimator;
        self.sensitivity = eval.sensitivity;
        self.fresh = eval.fresh;
        self.update = eval.update;
    }

    /// What the last committed measurement did (`None` without adaptation,
    /// or before the first measurement).
    pub fn last_update(&self) -> Option<&Update> {
        self.update.as_ref()
    }

    /// Evaluate and commit in one go; returns v.
    pub fn step(&mut self, u_d: f64, m_meas: f64, dt: f64) -> Result<f64, AdaptError> {
        if !self.adapt {
            return self.inverse.step(u_d).map_err(AdaptError::Path);
        }
        let eval = self.evaluate(u_d, m_meas, dt)?;
        self.commit(&eval);
        Ok(eval.inverse.v)
    }

    /// The compensator (its model the estimates' while adapting).
    pub fn inverse(&self) -> &Inverse {
        &self.inverse
    }

    pub fn v(&self) -> f64 {
        self.inverse.v()
    }

    pub fn m(&self) -> f64 {
        self.inverse.m()
    }

    /// dv/du_d at the end of an evaluation for a further move in `dir`.
    pub fn slope_at(&self, eval: &AdaptiveEval, dir: Direction) -> f64 {
        let mut inverse = self.inverse.clone();
        inverse.set_model(eval.model);
        inverse.slope_at(&eval.inverse, dir)
    }

    /// The estimates (the nominal values of the parameters not estimated).
    pub fn estimates(&self) -> RawParams {
        self.estimator.estimates()
    }

    /// The standard deviation of each estimate, in its unit; `None` for a
    /// parameter not estimated. In the order of [`Estimated::ALL`].
    pub fn uncertainty(&self) -> [Option<f64>; PARAMETER_COUNT] {
        self.estimator.uncertainty()
    }

    /// The estimator (its directions and their uncertainty).
    pub fn estimator(&self) -> &Estimator {
        &self.estimator
    }

    /// The measurement offset estimated, A/m.
    pub fn offset(&self) -> f64 {
        self.estimator.offset()
    }

    /// `dM/dp` at the committed point (zero for a parameter not estimated).
    pub fn sensitivity(&self) -> &[f64; PARAMETER_COUNT] {
        &self.sensitivity.s
    }

    pub fn set_tolerance(&mut self, tol: f64) {
        self.inverse.set_tolerance(tol);
        self.sensitivity.step = 0.0;
    }

    pub fn set_field_limit(&mut self, v_max: f64) -> Result<(), AdaptError> {
        self.inverse
            .set_field_limit(v_max)
            .map_err(AdaptError::Parameter)
    }

    pub fn memory(&self) -> AdaptiveMemory {
        AdaptiveMemory {
            inverse: self.inverse.memory(),
            nominal: self.nominal,
            settings: *self.estimator.settings(),
            adapt: self.adapt,
            estimator: self.estimator.memory(),
            sensitivity: self.sensitivity,
            fresh: self.fresh,
        }
    }

    /// The operator with that memory, checked as the constructors would.
    pub fn from_memory(memory: &AdaptiveMemory) -> Result<Adaptive, MemoryError> {
        let inverse = Inverse::from_memory(&memory.inverse)?;
        memory
            .settings
            .check()
            .map_err(|e| MemoryError(e.to_string()))?;
        if memory.adapt {
            check_curve(&memory.nominal).map_err(|e| MemoryError(e.to_string()))?;
        }
        if inverse.model().curve != memory.nominal.curve {
            return Err(MemoryError(
                "the compensator's curve is not the nominal model's".into(),
            ));
        }
        let estimator = Estimator::from_memory(&memory.nominal, memory.settings, &memory.estimator)
            .map_err(MemoryError)?;
        if !memory.sensitivity.is_valid() {
            return Err(MemoryError("the sensitivities are not finite".into()));
        }
        Ok(Adaptive {
            inverse,
            nominal: memory.nominal,
            adapt: memory.adapt,
            estimator,
            sensitivity: memory.sensitivity,
            fresh: memory.fresh,
            update: None,
        })
    }
}

/// Adaptation integrates the sensitivities with the curve's second
/// derivative: the Ising and Langevin curves have it.
fn check_curve(model: &Model) -> Result<(), AdaptError> {
    if model.curve.with_curvature(0.0).is_some() {
        Ok(())
    } else {
        Err(AdaptError::Curve(model.curve.name()))
    }
}
