//! The compensator of an instance: the inverse `N^-1` alone, or the adaptive
//! compensator (docs/adaptive.md), which estimates the parameters of the
//! actuator it drives from the measured magnetization `M_meas` and
//! compensates with the estimates.
//!
//! Without adaptation (the default) it is the inverse alone, so that a step
//! costs what it costs without the adaptive compensator. The adaptive one
//! takes over, the inverse's state carried into it, when adaptation is first
//! switched on, and stays: switched off, it moves with the nominal
//! parameters, bit for bit as the inverse would, and keeps its estimator for
//! when adaptation is switched on again.
//!
//! Which step reads which measurement (docs/adaptive.md, "In the FMU"): the
//! step from the communication point t_k reads `M_meas` set before it, the
//! actuator's response at t_k to the command committed there, when the step
//! that ended at t_k was taken with adaptation on; the time since the last
//! measurement is that step's length. The first step after initialization,
//! or after adaptation is switched on, reads none.
//!
//! Its part of the serialized state: `super::memory`.

use ja_physics::adaptive::{AdaptError, AdaptSettings, Adaptive, AdaptiveEval, Estimated};
use ja_physics::{Direction, Inverse, InverseEval, Model};
use std::borrow::Cow;

/// Why an evaluation was not made.
#[derive(Debug, Clone, PartialEq)]
pub enum EvaluationError {
    /// An input is wrong (a measurement refused): an error.
    Refused(String),
    /// The model could not be integrated: the step fails, nothing committed.
    Failed(String),
}

/// The operators' own failures (of the actuator, or of the model's result).
impl From<String> for EvaluationError {
    fn from(message: String) -> EvaluationError {
        EvaluationError::Failed(message)
    }
}

impl From<EvaluationError> for String {
    fn from(e: EvaluationError) -> String {
        match e {
            EvaluationError::Refused(m) | EvaluationError::Failed(m) => m,
        }
    }
}

/// A measurement a step reads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    /// `M_meas`, A/m.
    pub m_meas: f64,
    /// The time since the last measurement, s.
    pub dt: f64,
}

// The inverse stays inline, the adaptive compensator (larger still) boxed:
// the inverse is what every step without adaptation runs.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum Compensator {
    /// The inverse alone: adaptation has not been on.
    Static(Inverse),
    Adaptive {
        adaptive: Box<Adaptive>,
        /// The length of the last committed step, where it was taken with
        /// adaptation on: the time from its measurement to the next one.
        /// 0 where the next step reads no measurement.
        last_step: f64,
    },
}

/// The compensator's error, where the physics gives one, as the step reports
/// it: a refused measurement is the input's fault; anything else is a step
/// that could not be taken.
fn classified(u_d: f64, e: AdaptError) -> EvaluationError {
    match e {
        AdaptError::NonFinite(_)
        | AdaptError::BeyondSaturation { .. }
        | AdaptError::Outlier { .. }
        | AdaptError::TimeStep(_) => EvaluationError::Refused(e.to_string()),
        _ => EvaluationError::Failed(format!("compensator at u_d = {u_d:?}: {e}")),
    }
}

impl Compensator {
    /// The inverse, adapting from its present state where `adapt`.
    pub(super) fn new(
        inverse: Inverse,
        adapt: bool,
        settings: AdaptSettings,
    ) -> Result<Compensator, String> {
        let compensator = Compensator::Static(inverse);
        if adapt {
            compensator.adapting(settings)
        } else {
            Ok(compensator)
        }
    }

    /// This compensator with adaptation switched on (from its present state:
    /// the sensitivities start at zero there).
    fn adapting(self, settings: AdaptSettings) -> Result<Compensator, String> {
        let mut adaptive = match self {
            Compensator::Static(inverse) => {
                Adaptive::new(inverse, settings).map_err(|e| e.to_string())?
            }
            Compensator::Adaptive { adaptive, .. } => *adaptive,
        };
        adaptive.set_adapt(true).map_err(|e| e.to_string())?;
        Ok(Compensator::Adaptive {
            adaptive: Box::new(adaptive),
            last_step: 0.0,
        })
    }

    /// The static compensator as committed (its model the estimates' while
    /// adapting).
    #[inline(always)]
    pub(super) fn inverse(&self) -> &Inverse {
        match self {
            Compensator::Static(inverse) => inverse,
            Compensator::Adaptive { adaptive, .. } => adaptive.inverse(),
        }
    }

    /// The adaptive compensator, where adaptation has been on.
    pub(super) fn adaptive(&self) -> Option<&Adaptive> {
        match self {
            Compensator::Static(_) => None,
            Compensator::Adaptive { adaptive, .. } => Some(adaptive),
        }
    }

    /// The length of the last step taken with adaptation on (0 where the
    /// next step reads no measurement, or without adaptation).
    pub(super) fn last_step(&self) -> f64 {
        match self {
            Compensator::Static(_) => 0.0,
            Compensator::Adaptive { last_step, .. } => *last_step,
        }
    }

    /// The compensator of a stored state, with the length of its last step.
    pub(super) fn adaptive_of(adaptive: Adaptive, last_step: f64) -> Compensator {
        Compensator::Adaptive {
            adaptive: Box::new(adaptive),
            last_step,
        }
    }

    /// The measurement the next step reads, `m_meas` (A/m): while adapting,
    /// after a step taken with adaptation on.
    #[inline(always)]
    pub(super) fn measurement(&self, m_meas: f64) -> Option<Measurement> {
        match self {
            Compensator::Adaptive {
                adaptive,
                last_step,
            } if adaptive.adapt() && *last_step > 0.0 => Some(Measurement {
                m_meas,
                dt: *last_step,
            }),
            _ => None,
        }
    }

    /// The move to `u_d` after `measurement` (where there is one) into the
    /// slots: the static move into `inverse`, and for the adaptive
    /// compensator its whole evaluation into `adaptive`. Nothing is
    /// committed.
    #[inline(always)]
    pub(super) fn evaluate_into(
        &self,
        u_d: f64,
        measurement: Option<Measurement>,
        inverse: &mut InverseEval,
        adaptive: &mut Option<Box<AdaptiveEval>>,
    ) -> Result<(), EvaluationError> {
        match self {
            Compensator::Static(static_inverse) => static_inverse
                .evaluate_into(u_d, inverse)
                .map_err(|e| EvaluationError::Failed(format!("compensator at u_d = {u_d:?}: {e}"))),
            Compensator::Adaptive { adaptive: a, .. } => {
                let eval = match measurement {
                    Some(m) => a.evaluate(u_d, m.m_meas, m.dt),
                    None => a.evaluate_unmeasured(u_d),
                }
                .map_err(|e| classified(u_d, e))?;
                inverse.clone_from(&eval.inverse);
                match adaptive {
                    Some(slot) => **slot = eval,
                    None => *adaptive = Some(Box::new(eval)),
                }
                Ok(())
            }
        }
    }

    /// The model an evaluation moved with (`adaptive` its adaptive part).
    pub(super) fn model_of<'a>(&'a self, adaptive: &'a Option<Box<AdaptiveEval>>) -> &'a Model {
        match (self, adaptive) {
            (Compensator::Adaptive { .. }, Some(eval)) => eval.model(),
            _ => self.inverse().model(),
        }
    }

    /// The static compensator at the committed state with the model of an
    /// evaluation: what moves along a step's line from there.
    pub(super) fn at_model_of(&self, adaptive: &Option<Box<AdaptiveEval>>) -> Cow<'_, Inverse> {
        let inverse = self.inverse();
        let model = self.model_of(adaptive);
        if model == inverse.model() {
            Cow::Borrowed(inverse)
        } else {
            let mut moved = inverse.clone();
            moved.set_model(*model);
            Cow::Owned(moved)
        }
    }

    /// Makes an evaluation of this compensator (its static move `inverse`,
    /// its adaptive part `adaptive`) the committed state, after a step of
    /// `duration` (0: initialization, or a step's first leg).
    #[inline(always)]
    pub(super) fn commit(
        &mut self,
        inverse: &InverseEval,
        adaptive: &Option<Box<AdaptiveEval>>,
        duration: f64,
    ) {
        match (self, adaptive) {
            (Compensator::Static(static_inverse), _) => static_inverse.commit(inverse),
            (
                Compensator::Adaptive {
                    adaptive: a,
                    last_step,
                },
                Some(eval),
            ) => {
                a.commit(eval);
                *last_step = if a.adapt() { duration } else { 0.0 };
            }
            (Compensator::Adaptive { .. }, None) => {
                unreachable!("an adaptive compensator's evaluation has its adaptive part")
            }
        }
    }

    /// dv/du_d at the end of an evaluation for a further move in `dir`.
    pub(super) fn slope_at(
        &self,
        inverse: &InverseEval,
        adaptive: &Option<Box<AdaptiveEval>>,
        dir: Direction,
    ) -> f64 {
        match (self, adaptive) {
            (Compensator::Adaptive { adaptive: a, .. }, Some(eval)) => a.slope_at(eval, dir),
            _ => self.inverse().slope_at(inverse, dir),
        }
    }

    /// Takes changed parameters, the state carried over: the nominal model
    /// `model`, the tolerance `tol`, the field limit where it changed, and
    /// the adaptation's switch and settings. A change of the nominal model
    /// restarts the estimator, one of the parameters estimated too; the
    /// others continue it. Nothing changes on an error.
    pub(super) fn retune(
        &mut self,
        model: Model,
        tol: f64,
        v_max: Option<f64>,
        adapt: bool,
        settings: AdaptSettings,
    ) -> Result<(), String> {
        match self {
            Compensator::Static(inverse) if !adapt => {
                if let Some(v_max) = v_max {
                    inverse.set_field_limit(v_max).map_err(|e| e.to_string())?;
                }
                inverse.set_tolerance(tol);
                inverse.set_model(model);
                Ok(())
            }
            Compensator::Static(inverse) => {
                let mut inverse = inverse.clone();
                if let Some(v_max) = v_max {
                    inverse.set_field_limit(v_max).map_err(|e| e.to_string())?;
                }
                inverse.set_tolerance(tol);
                inverse.set_model(model);
                *self = Compensator::Static(inverse).adapting(settings)?;
                Ok(())
            }
            Compensator::Adaptive {
                adaptive,
                last_step,
            } => {
                let mut a = (**adaptive).clone();
                let err = |e: AdaptError| e.to_string();
                if let Some(v_max) = v_max {
                    a.set_field_limit(v_max).map_err(err)?;
                }
                if tol != a.inverse().tolerance() {
                    a.set_tolerance(tol);
                }
                if model != *a.nominal() {
                    a.set_nominal(model).map_err(err)?;
                }
                if settings != *a.settings() {
                    a.set_settings(settings).map_err(err)?;
                }
                let switched_on = adapt && !a.adapt();
                a.set_adapt(adapt).map_err(err)?;
                **adaptive = a;
                if switched_on || !adapt {
                    *last_step = 0.0;
                }
                Ok(())
            }
        }
    }

    /// The value of `p` the compensator uses and its standard deviation (0
    /// where it is not estimated).
    pub(super) fn estimate(&self, p: Estimated) -> (f64, f64) {
        match self {
            Compensator::Adaptive { adaptive, .. } if adaptive.adapt() => (
                p.value_of(&adaptive.estimates()),
                adaptive.uncertainty()[p as usize].unwrap_or(0.0),
            ),
            _ => (p.value_of(&self.inverse().model().params.raw()), 0.0),
        }
    }
}
