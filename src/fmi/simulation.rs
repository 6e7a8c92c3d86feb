//! What an instance simulates: parameters, inputs and the two operators, with
//! the time semantics of MODEL.md. Knows the variables but nothing of the C
//! ABI, the call states or the logger's callback; it is the serializable part
//! of an FMU state.
//!
//! Hysteresis memory changes only in [`Simulation::exit_initialization`] and
//! [`Simulation::do_step`]. Everything else evaluates from the committed state,
//! so a master that sets inputs and reads outputs repeatedly without a step
//! never accumulates hysteresis.

use super::logger::Logger;
use super::model_description::{self as md, items, start, vr, BaseType, Causality, Variability};
use ja_physics::{
    clamp_tolerance, Curve, Direction, Forward, ForwardEval, Inverse, InverseEval, Model,
    ParamError, ParamName, RawParams, DEFAULT_TOLERANCE,
};
use serde::{Deserialize, Serialize};

/// The two real inputs, or their time derivatives.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Inputs {
    pub u_d: f64,
    pub h: f64,
}

/// The committed hysteresis memory of the compensator and of the actuator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Operators {
    inverse: Inverse,
    forward: Forward,
}

/// Both operators evaluated at the current inputs from the committed state.
#[derive(Debug, Clone)]
pub struct Evaluation {
    pub inverse: InverseEval,
    pub forward: ForwardEval,
}

/// Why a step was not taken.
#[derive(Debug, Clone, PartialEq)]
pub enum StepFailure {
    /// The arguments or the inputs are wrong (fmi2Error).
    Refused(String),
    /// The model could not be integrated over the step; nothing was committed
    /// (fmi2Discard).
    Failed(String),
}

/// How a step went when it was taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepOutcome {
    Ok,
    /// u_d became unreachable in this step: v sits at its limit.
    Saturated,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Simulation {
    model: Model,
    v_max: f64,
    series: bool,
    tolerance: f64,
    inputs: Inputs,
    /// Input derivatives for the next step (0 unless set since the last one).
    derivatives: Inputs,
    /// `derivatives` were set since the last step.
    derivatives_pending: bool,
    /// The input derivatives of the last step: the slopes of the inputs at its
    /// end, for output derivatives read before new ones are set.
    last_derivatives: Inputs,
    start_time: f64,
    /// End of the last step: where the next one must start.
    time: f64,
    /// `None` until fmi2ExitInitializationMode.
    committed: Option<Operators>,
    /// v sat at the limit after the last commit (for one warning per excursion).
    saturated: bool,
    /// The pole rule was in use at the last commit (one event per excursion).
    pole: bool,
    #[serde(skip)]
    /// The evaluation at the current inputs, or why it failed: a failure is
    /// not retried until the inputs or the state change (a failing evaluation
    /// can cost up to the integrator's step limit).
    cache: Option<Result<Evaluation, String>>,
    /// The inputs are those of the last commit and nothing changed since: the
    /// evaluation would move nothing, so outputs and slopes are read from the
    /// committed state without building one.
    #[serde(skip)]
    settled: bool,
}

/// The limit of the compensator. Checked here too because before
/// initialization there is no compensator yet to ask; `Inverse::new` checks
/// it again.
fn check_field_limit(v_max: f64) -> Result<(), ParamError> {
    if v_max.is_finite() && v_max > 0.0 {
        Ok(())
    } else {
        Err(ParamError {
            name: ParamName::FieldLimit,
            value: v_max,
            condition: "finite and v_max > 0",
        })
    }
}

fn curve_of(item: i32) -> Option<Curve> {
    match item {
        items::ANHYSTERETIC_ISING => Some(Curve::Ising),
        items::ANHYSTERETIC_LANGEVIN => Some(Curve::Langevin),
        _ => None,
    }
}

/// The enumeration item of a curve; the anisotropic curve has none (this FMU
/// does not offer it), so it never reaches a model here.
fn item_of(curve: Curve) -> Option<i32> {
    match curve {
        Curve::Ising => Some(items::ANHYSTERETIC_ISING),
        Curve::Langevin => Some(items::ANHYSTERETIC_LANGEVIN),
        Curve::Anisotropic { .. } => None,
    }
}

fn unknown(vr: u32, ty: &str) -> String {
    match md::name_of(vr) {
        Some(name) => format!("value reference {vr} ({name}) is not a {ty} variable"),
        None => format!("unknown value reference {vr}"),
    }
}

/// Relative tolerance on the communication point: masters accumulate t += h
/// in floating point.
const TIME_TOLERANCE: f64 = 1e-9;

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
        let curve = curve_of(start::ANHYSTERETIC).ok_or_else(|| {
            format!(
                "start value of anhysteretic {} is no item",
                start::ANHYSTERETIC
            )
        })?;
        let model = Model::new(raw, curve).map_err(|e| format!("start values: {e}"))?;
        check_field_limit(start::V_MAX).map_err(|e| format!("start values: {e}"))?;
        Ok(Simulation {
            model,
            v_max: start::V_MAX,
            series: start::SERIES,
            tolerance: DEFAULT_TOLERANCE,
            inputs: Inputs {
                u_d: start::U_D,
                h: start::H,
            },
            derivatives: Inputs::default(),
            derivatives_pending: false,
            last_derivatives: Inputs::default(),
            start_time: 0.0,
            time: 0.0,
            committed: None,
            saturated: false,
            pole: false,
            cache: None,
            settled: false,
        })
    }

    pub fn time(&self) -> f64 {
        self.time
    }

    pub fn is_initialized(&self) -> bool {
        self.committed.is_some()
    }

    /// `fmi2SetupExperiment`. Returns a note when the tolerance was clamped.
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
    ) -> Result<Option<String>, String> {
        if !start_time.is_finite() {
            return Err(format!("startTime = {start_time} is not finite"));
        }
        self.start_time = start_time;
        self.time = start_time;
        let Some(tol) = tolerance else {
            return Ok(None);
        };
        if !(tol.is_finite() && tol > 0.0) {
            return Err(format!("tolerance = {tol}: must be finite and > 0"));
        }
        self.tolerance = clamp_tolerance(tol);
        Ok((self.tolerance != tol).then(|| {
            format!(
                "tolerance {tol:e} is outside the integrator's range; using {:e}",
                self.tolerance
            )
        }))
    }

    fn fresh_operators(&self) -> Result<Operators, String> {
        let inverse =
            Inverse::new(self.model, self.tolerance, self.v_max).map_err(|e| e.to_string())?;
        Ok(Operators {
            inverse,
            forward: Forward::new(self.model, self.tolerance),
        })
    }

    fn evaluate_at(&self, inputs: Inputs) -> Result<Evaluation, String> {
        let fresh;
        let ops = match &self.committed {
            Some(ops) => ops,
            None => {
                fresh = self.fresh_operators()?;
                &fresh
            }
        };
        let inverse = ops
            .inverse
            .evaluate(inputs.u_d)
            .map_err(|e| format!("compensator at u_d = {:?}: {e}", inputs.u_d))?;
        // In series the actuator is driven by the command of the same step.
        let field = if self.series { inverse.v } else { inputs.h };
        let forward = ops
            .forward
            .evaluate(field)
            .map_err(|e| format!("actuator at H = {field:?}: {e}"))?;
        // Never hand a non-finite output to the host, whatever the state.
        if !(inverse.v.is_finite() && inverse.m.is_finite() && forward.m.is_finite()) {
            return Err(format!(
                "the model gave a non-finite result (v = {}, M = {}) at u_d = {}, H = {field}",
                inverse.v, forward.m, inputs.u_d
            ));
        }
        Ok(Evaluation { inverse, forward })
    }

    /// `(dv/du_d, dM/dH)` at the end of the current evaluation, in the
    /// direction of its move (of the last committed move if the input did not
    /// change).
    fn slopes(&mut self, d: Inputs) -> Result<(f64, f64), String> {
        // The direction of a further move is that of the input's slope; with
        // no slope, that of the last move.
        let toward = |rate: f64, last| Direction::between(0.0, rate).unwrap_or(last);
        let series = self.series;
        if let Some(ops) = self.settled_operators() {
            let dir_u = toward(d.u_d, ops.inverse.direction());
            let dir_h = toward(if series { d.u_d } else { d.h }, ops.forward.direction());
            return Ok((
                ops.inverse.slope_toward(dir_u),
                ops.forward.slope_toward(dir_h),
            ));
        }
        let e = self.evaluation()?.clone();
        let dir_u = toward(d.u_d, e.inverse.dir);
        // In series the actuator's field moves with u_d (dv/du_d >= 0).
        let dir_h = toward(if self.series { d.u_d } else { d.h }, e.forward.dir);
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

    fn invalidate(&mut self) {
        self.cache = None;
        self.settled = false;
    }

    /// The committed operators when the outputs can be read from them.
    fn settled_operators(&self) -> Option<&Operators> {
        self.committed.as_ref().filter(|_| self.settled)
    }

    /// The evaluation at the current inputs, computed once per change.
    pub fn evaluation(&mut self) -> Result<&Evaluation, String> {
        if self.cache.is_none() {
            self.cache = Some(self.evaluate_at(self.inputs));
        }
        match &self.cache {
            Some(Ok(e)) => Ok(e),
            Some(Err(e)) => Err(e.clone()),
            None => Err("no evaluation".to_string()),
        }
    }

    pub fn get_real(&mut self, r: u32) -> Result<f64, String> {
        let p = self.model.params;
        Ok(match r {
            vr::U_D => self.inputs.u_d,
            vr::H => self.inputs.h,
            vr::V => match self.settled_operators() {
                Some(ops) => ops.inverse.v(),
                None => self.evaluation()?.inverse.v,
            },
            vr::M => match self.settled_operators() {
                Some(ops) => ops.forward.m(),
                None => self.evaluation()?.forward.m,
            },
            vr::MS => p.ms(),
            vr::A => p.a(),
            vr::ALPHA => p.alpha(),
            vr::K => p.k(),
            vr::C => p.c(),
            vr::V_MAX => self.v_max,
            _ => return Err(unknown(r, "Real")),
        })
    }

    /// All values or none: parameters that depend on each other (alpha, Ms, a)
    /// can be changed together in one call.
    pub fn set_reals(&mut self, refs: &[u32], values: &[f64]) -> Result<(), String> {
        let mut raw = self.model.params.raw();
        let mut v_max = self.v_max;
        let mut inputs = self.inputs;
        let mut params_changed = false;
        for (&r, &x) in refs.iter().zip(values) {
            let var = md::lookup(r, BaseType::Real).ok_or_else(|| unknown(r, "Real"))?;
            match var.causality {
                Causality::Input => {
                    if !x.is_finite() {
                        return Err(format!("input {} = {x}: inputs must be finite", var.name));
                    }
                }
                Causality::Parameter => params_changed = true,
                _ => return Err(format!("{} is an output and cannot be set", var.name)),
            }
            match r {
                vr::U_D => inputs.u_d = x,
                vr::H => inputs.h = x,
                vr::MS => raw.ms = x,
                vr::A => raw.a = x,
                vr::ALPHA => raw.alpha = x,
                vr::K => raw.k = x,
                vr::C => raw.c = x,
                vr::V_MAX => v_max = x,
                _ => return Err(unknown(r, "settable Real")),
            }
        }
        if params_changed {
            let model = Model::new(raw, self.model.curve).map_err(|e| e.to_string())?;
            check_field_limit(v_max).map_err(|e| e.to_string())?;
            if let Some(ops) = &mut self.committed {
                if v_max != self.v_max {
                    ops.inverse
                        .set_field_limit(v_max)
                        .map_err(|e| e.to_string())?;
                }
                // The state (H, M) carries over; the next evaluation uses the
                // new parameters.
                ops.inverse.set_model(model);
                ops.forward.set_model(model);
            }
            self.model = model;
            self.v_max = v_max;
        }
        self.inputs = inputs;
        self.invalidate();
        Ok(())
    }

    pub fn get_integer(&self, r: u32) -> Result<i32, String> {
        match r {
            vr::ANHYSTERETIC => item_of(self.model.curve)
                .ok_or_else(|| "the anisotropic curve is not offered by this FMU".to_string()),
            _ => Err(unknown(r, "Integer or Enumeration")),
        }
    }

    fn check_fixed(&self, name: &str) -> Result<(), String> {
        if self.is_initialized() {
            Err(format!(
                "{name} is a fixed parameter: it can only be set before fmi2ExitInitializationMode"
            ))
        } else {
            Ok(())
        }
    }

    pub fn set_integers(&mut self, refs: &[u32], values: &[i32]) -> Result<(), String> {
        let mut curve = self.model.curve;
        for (&r, &x) in refs.iter().zip(values) {
            let var = md::lookup(r, BaseType::Integer)
                .ok_or_else(|| unknown(r, "Integer or Enumeration"))?;
            debug_assert_eq!(var.variability, Variability::Fixed);
            self.check_fixed(var.name)?;
            curve = curve_of(x).ok_or_else(|| {
                format!(
                    "{} = {x}: must be {} (Ising) or {} (Langevin)",
                    var.name,
                    items::ANHYSTERETIC_ISING,
                    items::ANHYSTERETIC_LANGEVIN
                )
            })?;
        }
        let model = Model::new(self.model.params.raw(), curve)
            .map_err(|e| format!("anhysteretic = {curve:?}: {e}"))?;
        self.model = model;
        self.invalidate();
        Ok(())
    }

    pub fn get_boolean(&self, r: u32) -> Result<bool, String> {
        match r {
            vr::SERIES => Ok(self.series),
            _ => Err(unknown(r, "Boolean")),
        }
    }

    pub fn set_booleans(&mut self, refs: &[u32], values: &[bool]) -> Result<(), String> {
        let mut series = self.series;
        for (&r, &x) in refs.iter().zip(values) {
            let var = md::lookup(r, BaseType::Boolean).ok_or_else(|| unknown(r, "Boolean"))?;
            self.check_fixed(var.name)?;
            series = x;
        }
        self.series = series;
        self.invalidate();
        Ok(())
    }

    /// Commits the initial evaluation: from the demagnetized state along the
    /// virgin curves to the inputs at the start time.
    pub fn exit_initialization(&mut self, log: &Logger) -> Result<StepOutcome, String> {
        self.committed = None;
        let ops = self.fresh_operators()?;
        self.committed = Some(ops);
        let eval = match self.evaluate_at(self.inputs) {
            Ok(e) => e,
            Err(e) => {
                self.committed = None;
                return Err(e);
            }
        };
        self.time = self.start_time;
        Ok(self.commit(eval, log))
    }

    fn commit(&mut self, eval: Evaluation, log: &Logger) -> StepOutcome {
        let saturated = eval.inverse.saturated;
        let pole = eval.inverse.pole || eval.forward.pole;
        let (u_d, v) = (self.inputs.u_d, eval.inverse.v);
        if let Some(ops) = &mut self.committed {
            ops.inverse.commit(eval.inverse);
            ops.forward.commit(eval.forward);
        }
        self.cache = None;
        self.settled = true;
        if pole && !self.pole {
            log.event(&format!(
                "t = {}: the susceptibility reached its pole; the pole rule keeps it finite",
                self.time
            ));
        }
        self.pole = pole;
        let outcome = if saturated && !self.saturated {
            log.warning(&format!(
                "t = {}: u_d = {u_d} is not reachable within |v| <= v_max = {}; v saturates at {v}",
                self.time, self.v_max
            ));
            StepOutcome::Saturated
        } else {
            if !saturated && self.saturated {
                log.event(&format!(
                    "t = {}: u_d = {u_d} is reachable again",
                    self.time
                ));
            }
            StepOutcome::Ok
        };
        self.saturated = saturated;
        outcome
    }

    /// `fmi2DoStep(t, h)`: the inputs move over [t, t+h] (linearly with input
    /// derivatives, else held) and the state is committed at the end.
    pub fn do_step(&mut self, t: f64, h: f64, log: &Logger) -> Result<StepOutcome, StepFailure> {
        use StepFailure::Refused;
        if !(h.is_finite() && h > 0.0) {
            return Err(Refused(format!(
                "communicationStepSize = {h}: must be finite and > 0"
            )));
        }
        if !t.is_finite() {
            return Err(Refused(format!(
                "currentCommunicationPoint = {t} is not finite"
            )));
        }
        let tol = TIME_TOLERANCE * self.time.abs().max(h);
        if (t - self.time).abs() > tol {
            return Err(Refused(format!(
                "currentCommunicationPoint = {t} is not the end of the previous step, {} \
                 (difference {:e})",
                self.time,
                t - self.time
            )));
        }
        if !(t + h).is_finite() {
            return Err(Refused(format!(
                "the end of the step, {t:?} + {h:?}, is not finite"
            )));
        }
        if self.committed.is_none() {
            return Err(Refused("the instance is not initialized".into()));
        }
        let end = Inputs {
            u_d: self.inputs.u_d + self.derivatives.u_d * h,
            h: self.inputs.h + self.derivatives.h * h,
        };
        if !(end.u_d.is_finite() && end.h.is_finite()) {
            return Err(Refused(format!(
                "the inputs at the end of the step are not finite (u_d = {}, H = {})",
                end.u_d, end.h
            )));
        }
        let eval = if self.derivatives == Inputs::default() {
            self.evaluate_at(end)
        } else {
            self.evaluate_along_line(end)
        }
        .map_err(StepFailure::Failed)?;
        self.inputs = end;
        self.last_derivatives = self.derivatives;
        self.derivatives = Inputs::default();
        self.derivatives_pending = false;
        self.time = t + h;
        Ok(self.commit(eval, log))
    }

    /// With input derivatives the path runs from the committed state to the
    /// inputs set at t (a jump if they differ from the last step's end), then
    /// along the line to `end`: two monotone moves, since hysteresis depends on
    /// the path and not only on its end.
    fn evaluate_along_line(&self, end: Inputs) -> Result<Evaluation, String> {
        let at_t = self.evaluate_at(self.inputs)?;
        let pole_at_t = (at_t.inverse.pole, at_t.forward.pole);
        let mut moved = self.clone();
        if let Some(ops) = &mut moved.committed {
            ops.inverse.commit(at_t.inverse);
            ops.forward.commit(at_t.forward);
        }
        let mut e = moved.evaluate_at(end)?;
        // Report the pole rule for either leg.
        e.inverse.pole |= pole_at_t.0;
        e.forward.pole |= pole_at_t.1;
        Ok(e)
    }

    /// `fmi2SetRealInputDerivatives`, order 1 only.
    pub fn set_input_derivatives(
        &mut self,
        refs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> Result<(), String> {
        let mut d = self.derivatives;
        for ((&r, &order), &x) in refs.iter().zip(orders).zip(values) {
            let var = md::lookup(r, BaseType::Real).ok_or_else(|| unknown(r, "Real"))?;
            if var.causality != Causality::Input {
                return Err(format!("{} is not a Real input", var.name));
            }
            if order != 1 {
                return Err(format!(
                    "derivative order {order} of {}: only order 1 is supported",
                    var.name
                ));
            }
            if !x.is_finite() {
                return Err(format!("derivative of {} = {x}: must be finite", var.name));
            }
            match r {
                vr::U_D => d.u_d = x,
                _ => d.h = x,
            }
        }
        self.derivatives = d;
        self.derivatives_pending = true;
        Ok(())
    }

    /// `fmi2GetRealOutputDerivatives`, order 1: `dM/dt = F*dH/dt`,
    /// `dv/dt = du_d/dt / F` (in series `dM/dt = F * dv/dt`), from the slopes of
    /// the current evaluation in the direction the inputs move, with the input
    /// derivatives set since the last step, or else those of the last step.
    pub fn output_derivative(&mut self, r: u32, order: i32) -> Result<f64, String> {
        let var = md::lookup(r, BaseType::Real).ok_or_else(|| unknown(r, "Real"))?;
        if var.causality != Causality::Output {
            return Err(format!("{} is not an output", var.name));
        }
        if order != 1 {
            return Err(format!(
                "derivative order {order} of {}: maxOutputDerivativeOrder is 1",
                var.name
            ));
        }
        let d = if self.derivatives_pending {
            self.derivatives
        } else {
            self.last_derivatives
        };
        let series = self.series;
        let (dv_du, dm_dh) = self.slopes(d)?;
        let dv = dv_du * d.u_d;
        Ok(match r {
            vr::V => dv,
            _ if series => dm_dh * dv,
            _ => dm_dh * d.h,
        })
    }

    /// `d unknown / d known` at the current evaluation. At a reversal the
    /// slopes are those in the direction of the pending input derivatives if
    /// any, else of the last move.
    pub fn partial_derivative(&mut self, unknown_ref: u32, known_ref: u32) -> Result<f64, String> {
        let u =
            md::lookup(unknown_ref, BaseType::Real).ok_or_else(|| unknown(unknown_ref, "Real"))?;
        if u.causality != Causality::Output {
            return Err(format!("unknown {} is not an output", u.name));
        }
        let k = md::lookup(known_ref, BaseType::Real).ok_or_else(|| unknown(known_ref, "Real"))?;
        if k.causality != Causality::Input {
            return Err(format!("known {} is not an input", k.name));
        }
        let series = self.series;
        let (dv_du, dm_dh) = self.slopes(self.derivatives)?;
        Ok(match (unknown_ref, known_ref) {
            (vr::V, vr::U_D) => dv_du,
            (vr::V, _) => 0.0,
            (_, vr::U_D) if series => dm_dh * dv_du,
            (_, vr::H) if !series => dm_dh,
            _ => 0.0,
        })
    }

    /// Checks a deserialized simulation: everything a constructor would have
    /// guaranteed, since deserialization bypasses the constructors.
    pub fn validate(&self) -> Result<(), String> {
        let check_model = |m: &Model, what: &str| {
            item_of(m.curve).ok_or_else(|| format!("{what}: unknown anhysteretic curve"))?;
            Model::new(m.params.raw(), m.curve)
                .map(|_| ())
                .map_err(|e| format!("{what}: {e}"))
        };
        check_model(&self.model, "parameters")?;
        check_field_limit(self.v_max).map_err(|e| e.to_string())?;
        let finite = [
            self.tolerance,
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
        // Every tolerance the constructors and fmi2SetupExperiment store is
        // clamped into the integrator's range.
        let in_range = |tol: f64| clamp_tolerance(tol) == tol;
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
        if !in_range(self.tolerance) {
            return Err("a tolerance is out of range".into());
        }
        Ok(())
    }
}
