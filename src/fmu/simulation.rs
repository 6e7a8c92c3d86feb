//! What an instance simulates: parameters, inputs and the two operators, and
//! their evaluation at the current inputs from the committed state. It knows
//! the variables but nothing of an ABI, the call states or the log; it is the
//! serializable part of an FMU state.
//!
//! The jobs on it are in their own modules: [`super::variables`] (get and set),
//! [`super::stepping`] (initialization, steps, commits) and
//! [`super::derivatives`] (output and partial derivatives). Hysteresis memory
//! changes only in the stepping; everything else evaluates from the committed
//! state, so a master that sets inputs and reads outputs repeatedly without a
//! step never accumulates hysteresis.

use super::interface::{items, start};
use ja_physics::{
    check_field_limit, check_tolerance, Anisotropy, Curve, Direction, Forward, ForwardEval,
    Inverse, InverseEval, Model, RawParams,
};

/// The two real inputs, or their time derivatives.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Inputs {
    pub u_d: f64,
    pub h: f64,
}

/// The committed hysteresis memory of the compensator and of the actuator.
#[derive(Debug, Clone, PartialEq)]
pub struct Operators {
    pub inverse: Inverse,
    pub forward: Forward,
}

impl Operators {
    /// Both operators moved to `inputs` into `eval` (unspecified after an
    /// error); nothing is committed. In place: see
    /// [`ja_physics::Forward::evaluate_into`].
    #[inline(always)]
    pub(super) fn evaluate_into(
        &self,
        series: bool,
        inputs: Inputs,
        eval: &mut Evaluation,
    ) -> Result<(), String> {
        self.inverse
            .evaluate_into(inputs.u_d, &mut eval.inverse)
            .map_err(|e| format!("compensator at u_d = {:?}: {e}", inputs.u_d))?;
        // In series the actuator is driven by the command of the same step.
        let field = if series { eval.inverse.v } else { inputs.h };
        self.forward
            .evaluate_into(field, &mut eval.forward)
            .map_err(|e| format!("actuator at H = {field:?}: {e}"))?;
        // Never hand a non-finite output to the host, whatever the state.
        let (v, m_inverse, m) = (eval.inverse.v, eval.inverse.m, eval.forward.m);
        if !(v.is_finite() && m_inverse.is_finite() && m.is_finite()) {
            return Err(format!(
                "the model gave a non-finite result (v = {v}, M = {m}) at u_d = {}, H = {field}",
                inputs.u_d
            ));
        }
        Ok(())
    }
}

/// Both operators evaluated at the current inputs from the committed state.
#[derive(Debug, Clone)]
pub struct Evaluation {
    pub inverse: InverseEval,
    pub forward: ForwardEval,
}

impl Evaluation {
    /// Nothing evaluated yet: a slot for `Operators::evaluate_into`, not an
    /// evaluation to commit.
    pub const EMPTY: Evaluation = Evaluation {
        inverse: InverseEval::EMPTY,
        forward: ForwardEval::EMPTY,
    };
}

/// Serialized by [`super::state_format`], field by field.
#[derive(Debug, Clone)]
pub struct Simulation {
    /// The parameters and the curve, checked; the curve follows from
    /// `choice` and, for the anisotropic one, `anisotropy` with Ms and a.
    pub(super) model: Model,
    /// The parameter `anhysteretic`.
    pub(super) choice: CurveChoice,
    /// The parameters K_an, psi and t (kept as given: the anisotropic curve
    /// holds only their combination beta).
    pub(super) anisotropy: Anisotropy,
    pub(super) v_max: f64,
    pub(super) series: bool,
    /// The parameter `tolerance`: the integrator's tolerance unless the
    /// importer asks for a tighter one.
    pub(super) tolerance: f64,
    /// The importer's tolerance from the setup, clamped into the integrator's
    /// range; it can only tighten the integration.
    pub(super) importer_tolerance: Option<f64>,
    pub(super) inputs: Inputs,
    /// Input derivatives for the next step (0 unless set since the last one).
    pub(super) derivatives: Inputs,
    /// `derivatives` were set since the last step.
    pub(super) derivatives_pending: bool,
    /// The input derivatives of the last step: the slopes of the inputs at its
    /// end, for output derivatives read before new ones are set.
    pub(super) last_derivatives: Inputs,
    pub(super) start_time: f64,
    /// Steps may not go past it (FMI 2.0 and 3.0: an error).
    pub(super) stop_time: Option<f64>,
    /// End of the last step: where the next one must start.
    pub(super) time: f64,
    /// `None` until initialization mode is left.
    pub(super) committed: Option<Operators>,
    /// v sat at the limit after the last commit (for one warning per excursion).
    pub(super) saturated: bool,
    /// The pole rule was in use at the last commit (one event per excursion).
    pub(super) pole: bool,
    /// The evaluation at the current inputs, or why it failed: a failure is
    /// not retried until the inputs or the state change (a failing evaluation
    /// can cost up to the integrator's step limit). Not serialized.
    pub(super) cache: Option<Result<Evaluation, String>>,
    /// The inputs are those of the last commit and nothing changed since: the
    /// evaluation would move nothing, so outputs and slopes are read from the
    /// committed state without building one. Not serialized.
    pub(super) settled: bool,
    /// The slot a step evaluates into and commits from, so that a step fills
    /// it in place instead of building an evaluation (240 bytes, as many
    /// instructions to initialize as a step's other bookkeeping). Its contents
    /// mean nothing outside `commit`, which must follow a successful fill: a
    /// failed step may leave a partial evaluation here (never committed).
    /// Not serialized.
    pub(super) step_evaluation: Evaluation,
}

/// The items of the parameter `anhysteretic`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CurveChoice {
    Ising,
    Langevin,
    /// The anisotropic curve, mixed with Langevin's by 1 - t.
    Anisotropic,
}

impl CurveChoice {
    pub fn of_item(item: i32) -> Option<CurveChoice> {
        match item {
            items::ANHYSTERETIC_ISING => Some(CurveChoice::Ising),
            items::ANHYSTERETIC_LANGEVIN => Some(CurveChoice::Langevin),
            items::ANHYSTERETIC_ANISOTROPIC => Some(CurveChoice::Anisotropic),
            _ => None,
        }
    }

    pub fn item(self) -> i32 {
        match self {
            CurveChoice::Ising => items::ANHYSTERETIC_ISING,
            CurveChoice::Langevin => items::ANHYSTERETIC_LANGEVIN,
            CurveChoice::Anisotropic => items::ANHYSTERETIC_ANISOTROPIC,
        }
    }
}

/// The model of the raw parameters with the chosen curve, checked. The
/// anisotropy is checked whatever the curve (its values are parameters of
/// the FMU), and it shapes the curve for Ms and a.
pub(super) fn model_of(
    raw: RawParams,
    choice: CurveChoice,
    anisotropy: Anisotropy,
) -> Result<Model, String> {
    let anisotropic = anisotropy.curve(raw.ms, raw.a).map_err(|e| e.to_string())?;
    let curve = match choice {
        CurveChoice::Ising => Curve::Ising,
        CurveChoice::Langevin => Curve::Langevin,
        CurveChoice::Anisotropic => anisotropic,
    };
    Model::new(raw, curve).map_err(|e| e.to_string())
}

impl Simulation {
    /// The start values of the model description.
    pub fn new() -> Result<Simulation, String> {
        let raw = RawParams {
            ms: start::MS,
            a: start::A,
            alpha: start::ALPHA,
            k: start::K,
            c: start::C,
        };
        let choice = CurveChoice::of_item(start::ANHYSTERETIC).ok_or_else(|| {
            format!(
                "start value of anhysteretic {} is no item",
                start::ANHYSTERETIC
            )
        })?;
        let anisotropy = Anisotropy {
            k_an: start::K_AN,
            psi: start::PSI,
            t: start::T,
        };
        let model = model_of(raw, choice, anisotropy).map_err(|e| format!("start values: {e}"))?;
        check_field_limit(start::V_MAX).map_err(|e| format!("start values: {e}"))?;
        check_tolerance(start::TOLERANCE).map_err(|e| format!("start values: {e}"))?;
        Ok(Simulation {
            model,
            choice,
            anisotropy,
            v_max: start::V_MAX,
            series: start::SERIES,
            tolerance: start::TOLERANCE,
            importer_tolerance: None,
            inputs: Inputs {
                u_d: start::U_D,
                h: start::H,
            },
            derivatives: Inputs::default(),
            derivatives_pending: false,
            last_derivatives: Inputs::default(),
            start_time: 0.0,
            stop_time: None,
            time: 0.0,
            committed: None,
            saturated: false,
            pole: false,
            cache: None,
            settled: false,
            step_evaluation: Evaluation::EMPTY,
        })
    }

    /// The end of the last step (the start time before the first).
    pub fn time(&self) -> f64 {
        self.time
    }

    pub fn is_initialized(&self) -> bool {
        self.committed.is_some()
    }

    /// The tolerance the operators integrate with: the parameter, or the
    /// importer's when that is tighter. Importers pass their own solvers'
    /// defaults (1e-4 is common); those must not loosen an exact model.
    pub(super) fn integration_tolerance(&self) -> f64 {
        match self.importer_tolerance {
            Some(t) => t.min(self.tolerance),
            None => self.tolerance,
        }
    }

    pub(super) fn fresh_operators(&self) -> Result<Operators, String> {
        let tol = self.integration_tolerance();
        let inverse = Inverse::new(self.model, tol, self.v_max).map_err(|e| e.to_string())?;
        Ok(Operators {
            inverse,
            forward: Forward::new(self.model, tol),
        })
    }

    /// Both operators moved from the committed state (fresh ones before
    /// initialization) to `inputs`; nothing is committed.
    pub(super) fn evaluate_at(&self, inputs: Inputs) -> Result<Evaluation, String> {
        let mut eval = Evaluation::EMPTY;
        match &self.committed {
            Some(ops) => ops.evaluate_into(self.series, inputs, &mut eval)?,
            None => self
                .fresh_operators()?
                .evaluate_into(self.series, inputs, &mut eval)?,
        }
        Ok(eval)
    }

    /// `(dv/du_d, dM/dH)` at the end of the current evaluation, in the
    /// direction of the inputs' slopes `d` (of the last move where a slope
    /// is 0).
    pub(super) fn slopes(&mut self, d: Inputs) -> Result<(f64, f64), String> {
        let toward = |rate: f64, last| Direction::between(0.0, rate).unwrap_or(last);
        // In series the actuator's field moves with u_d (dv/du_d >= 0).
        let rate_h = if self.series { d.u_d } else { d.h };
        if let Some(ops) = self.settled_operators() {
            let dir_u = toward(d.u_d, ops.inverse.direction());
            let dir_h = toward(rate_h, ops.forward.direction());
            return Ok((
                ops.inverse.slope_toward(dir_u),
                ops.forward.slope_toward(dir_h),
            ));
        }
        let e = self.evaluation()?.clone();
        let dir_u = toward(d.u_d, e.inverse.dir);
        let dir_h = toward(rate_h, e.forward.dir);
        let fresh;
        let ops = match &self.committed {
            Some(ops) => ops,
            None => {
                fresh = self.fresh_operators()?;
                &fresh
            }
        };
        Ok((
            ops.inverse.slope_at(&e.inverse, dir_u),
            ops.forward.slope_at(&e.forward, dir_h),
        ))
    }

    pub(super) fn invalidate(&mut self) {
        self.cache = None;
        self.settled = false;
    }

    /// The committed operators when the outputs can be read from them.
    pub(super) fn settled_operators(&self) -> Option<&Operators> {
        self.committed.as_ref().filter(|_| self.settled)
    }

    /// The evaluation at the current inputs, computed once per change.
    pub(super) fn evaluation(&mut self) -> Result<&Evaluation, String> {
        if self.cache.is_none() {
            self.cache = Some(self.evaluate_at(self.inputs));
        }
        match &self.cache {
            Some(Ok(e)) => Ok(e),
            Some(Err(e)) => Err(e.clone()),
            None => Err("no evaluation".to_string()),
        }
    }

    /// Checks a deserialized simulation: everything a constructor would have
    /// guaranteed, since deserialization bypasses the constructors.
    pub fn validate(&self) -> Result<(), String> {
        let check_model = |m: &Model, what: &str| {
            Model::new(m.params.raw(), m.curve)
                .map(|_| ())
                .map_err(|e| format!("{what}: {e}"))
        };
        check_model(&self.model, "parameters")?;
        let expected = model_of(self.model.params.raw(), self.choice, self.anisotropy)
            .map_err(|e| format!("parameters: {e}"))?;
        if expected != self.model {
            return Err(
                "the curve does not follow from anhysteretic, K_an, psi, t, Ms and a".into(),
            );
        }
        check_field_limit(self.v_max).map_err(|e| e.to_string())?;
        check_tolerance(self.tolerance).map_err(|e| e.to_string())?;
        let finite = [
            self.inputs.u_d,
            self.inputs.h,
            self.derivatives.u_d,
            self.derivatives.h,
            self.last_derivatives.u_d,
            self.last_derivatives.h,
            self.start_time,
            self.time,
        ];
        if finite.iter().any(|x| !x.is_finite()) {
            return Err("a time, input or tolerance is not finite".into());
        }
        // Every tolerance the constructors and the setup store is clamped into
        // the integrator's range.
        let in_range = |tol: f64| ja_physics::clamp_tolerance(tol) == tol;
        if let Some(ops) = &self.committed {
            check_model(ops.inverse.model(), "compensator parameters")?;
            check_model(ops.forward.model(), "actuator parameters")?;
            check_field_limit(ops.inverse.field_limit()).map_err(|e| e.to_string())?;
            let state = [
                ops.inverse.v(),
                ops.inverse.m(),
                ops.forward.h(),
                ops.forward.m(),
                ops.inverse.tolerance(),
                ops.forward.tolerance(),
            ];
            if state.iter().any(|x| !x.is_finite()) {
                return Err("the hysteresis state is not finite".into());
            }
            if !(in_range(ops.inverse.tolerance()) && in_range(ops.forward.tolerance())) {
                return Err("a tolerance is out of range".into());
            }
        }
        if !self.importer_tolerance.is_none_or(in_range) {
            return Err("a tolerance is out of range".into());
        }
        if self
            .stop_time
            .is_some_and(|s| s.is_nan() || s < self.start_time)
        {
            return Err("the stop time is before the start time".into());
        }
        Ok(())
    }
}
