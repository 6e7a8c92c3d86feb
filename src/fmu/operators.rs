//! The compensator and the actuator as one pair: their state
//! ([`Operators`]), both moved over a step ([`Evaluation`]), and how a pair
//! is made from the parameters, moved, committed and read.
//!
//! The compensator's command is the static inverse's field plus the dynamic
//! field of the demand's rate. The actuator is driven by the field (the
//! input H, or in series the compensator's command) or by the flux density
//! (the input B); with a dynamic field the field-driven actuator integrates
//! its static field in time. What the actuator took in (its loss power and
//! the energy of its last cycle) is committed with it.

use super::inputs::{Ramps, RealInputs};
use super::interface::RealOutput;
use super::parameters::{Drive, Parameters};
use ja_physics::dynamic::actuator::{advance, DynamicForwardEval};
use ja_physics::dynamic::{compensator, Losses, Power, Ramp};
use ja_physics::{Direction, FluxDriven, Forward, ForwardEval, Inverse, InverseEval, Model, MU0};

/// A field limit for the flux-driven actuator that no flux density a
/// material takes comes near: the field a flux demands is finite.
pub const FLUX_FIELD_LIMIT: f64 = 1e15;

/// The actuator's hysteresis state, by what drives it.
#[derive(Debug, Clone, PartialEq)]
pub enum Actuator {
    /// The field: the static operator (along the static field where the
    /// dynamic field is not zero) and the time step its integration in time
    /// tries next.
    Field { forward: Forward, time_step: f64 },
    /// The flux density.
    Flux { flux: FluxDriven },
}

/// The energy the actuator took in, by cycles: a cycle ends where its flux
/// density turns from rising to falling (at a maximum).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Energy {
    /// Since the last maximum (or the start), J/m^3.
    pub since_peak: f64,
    /// Over the last complete cycle (0 before one is complete).
    pub last_cycle: f64,
    /// The flux rose in the last step that moved it.
    pub rising: bool,
    /// A maximum was passed: the energy since it is a cycle's.
    pub peaked: bool,
}

impl Energy {
    /// After a step from `(h0, b0)` to `(h1, b1)` (field A/m, flux T), its
    /// energy by the trapezoid rule.
    fn after(self, (h0, b0): (f64, f64), (h1, b1): (f64, f64)) -> Energy {
        if b1 == b0 {
            return self;
        }
        let rising = b1 > b0;
        let step = 0.5 * (h0 + h1) * (b1 - b0);
        let mut e = self;
        if self.rising && !rising {
            // The maximum at the step's start closes a cycle.
            if self.peaked {
                e.last_cycle = self.since_peak;
            }
            e.since_peak = 0.0;
            e.peaked = true;
        }
        e.since_peak += step;
        e.rising = rising;
        e
    }
}

/// The actuator's outputs at the end of a step (or a committed one).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Element {
    /// The applied field (the input H, the command, or the field B demands).
    pub h: f64,
    pub m: f64,
    /// `mu0 (H_hyst + M)`, T.
    pub b: f64,
    /// T/s, over the step's end.
    pub b_rate: f64,
    /// The linear dynamic field's relaxation state (T/s; 0 where it does
    /// not relax).
    pub w: f64,
    pub power: Power,
    pub energy: Energy,
}

impl Element {
    const ZERO: Element = Element {
        h: 0.0,
        m: 0.0,
        b: 0.0,
        b_rate: 0.0,
        w: 0.0,
        power: Power {
            hysteresis: 0.0,
            eddy: 0.0,
            excess: 0.0,
        },
        energy: Energy {
            since_peak: 0.0,
            last_cycle: 0.0,
            rising: false,
            peaked: false,
        },
    };
}

/// The hysteresis state of the compensator and of the actuator, with their
/// committed outputs.
#[derive(Debug, Clone, PartialEq)]
pub struct Operators {
    pub inverse: Inverse,
    /// The compensator's committed command: the static field with the
    /// dynamic field of the last step's demand rate.
    pub command: f64,
    /// The compensator's linear field's relaxation state (T/s).
    pub command_w: f64,
    pub actuator: Actuator,
    pub element: Element,
    /// The dynamic field the operators run with (the parameters at the
    /// committed temperature, as their models are).
    pub losses: Losses,
    /// The temperature of the last commit, K: the parameters are taken at
    /// the temperature of each step's end.
    pub temperature: f64,
}

/// The actuator moved over a step.
#[derive(Debug, Clone)]
pub enum ActuatorEval {
    /// The static field-driven actuator, in place (the common step).
    Static(ForwardEval),
    Dynamic(Box<DynamicForwardEval>),
    Flux(InverseEval),
}

/// Both operators moved over a step from a state, which is not changed:
/// what a commit makes the state.
#[derive(Debug, Clone)]
pub struct Evaluation {
    pub inverse: InverseEval,
    pub command: compensator::Command,
    /// The compensator's relaxation state at the end.
    pub command_w: f64,
    pub actuator: ActuatorEval,
    pub element: Element,
    /// The pole rule was applied on the way (either operator).
    pub pole: bool,
}

impl Evaluation {
    /// Nothing evaluated yet: a slot for [`Operators::evaluate_into`], not an
    /// evaluation to commit.
    pub const EMPTY: Evaluation = Evaluation {
        inverse: InverseEval::EMPTY,
        command: compensator::Command {
            v: 0.0,
            b_rate: 0.0,
            saturated: false,
        },
        command_w: 0.0,
        actuator: ActuatorEval::Static(ForwardEval::EMPTY),
        element: Element::ZERO,
        pole: false,
    };

    pub(super) fn output(&self, output: RealOutput) -> f64 {
        element_output(self.command.v, &self.element, output)
    }
}

fn element_output(command: f64, e: &Element, output: RealOutput) -> f64 {
    match output {
        RealOutput::V => command,
        RealOutput::M => e.m,
        RealOutput::HOfB => e.h,
        RealOutput::BOfH => e.b,
        RealOutput::PHyst => e.power.hysteresis,
        RealOutput::PEddy => e.power.eddy,
        RealOutput::PExc => e.power.excess,
        RealOutput::WCycle => e.energy.last_cycle,
    }
}

/// The static field `now` with the dynamic field of the committed state,
/// whose static field was `static_then` and its total `total_then`: exactly
/// the committed total where the static field did not move.
#[inline]
fn kept_dynamic_field(now: f64, static_then: f64, total_then: f64) -> f64 {
    if now == static_then {
        total_then
    } else {
        now + (total_then - static_then)
    }
}

/// The direction of a slope: that of `rate`, or `last` where it is 0.
fn toward(rate: f64, last: Direction) -> Direction {
    Direction::between(0.0, rate).unwrap_or(last)
}

impl Operators {
    /// Demagnetized operators of the parameters at temperature `t`, at the
    /// start of their virgin curves.
    pub(super) fn fresh(parameters: &Parameters, t: f64) -> Result<Operators, String> {
        let tol = parameters.integration_tolerance();
        let (model, losses) = parameters.at_temperature(t)?;
        let inverse = Inverse::new(model, tol, parameters.v_max()).map_err(|e| e.to_string())?;
        let actuator = match parameters.drive() {
            Drive::Field => Actuator::Field {
                forward: Forward::new(model, tol),
                time_step: f64::INFINITY,
            },
            Drive::Flux => Actuator::Flux {
                flux: FluxDriven::new(model, tol, FLUX_FIELD_LIMIT).map_err(|e| e.to_string())?,
            },
        };
        Ok(Operators {
            inverse,
            command: 0.0,
            command_w: 0.0,
            actuator,
            element: Element::ZERO,
            losses,
            temperature: t,
        })
    }

    /// The model the operators run with.
    pub(super) fn model(&self) -> &Model {
        self.inverse.model()
    }

    /// Both operators moved over `ramps` to `end` (the inputs at the step's
    /// end) into `eval` (unspecified after an error); nothing is committed.
    /// In place: see [`ja_physics::Forward::evaluate_into`].
    #[inline(always)]
    pub(super) fn evaluate_into(
        &self,
        series: bool,
        end: RealInputs,
        ramps: &Ramps,
        eval: &mut Evaluation,
    ) -> Result<(), String> {
        self.inverse
            .evaluate_into(end.u_d, &mut eval.inverse)
            .map_err(|e| format!("compensator at u_d = {:?}: {e}", end.u_d))?;
        let dynamic = !self.losses.is_static();
        let at_rest = ramps.duration() <= 0.0;
        eval.command_w = self.command_w;
        eval.command = if dynamic && at_rest {
            // Between steps the dynamic field is the last step's.
            let v = kept_dynamic_field(eval.inverse.v, self.inverse.v(), self.command);
            let v_max = self.inverse.field_limit();
            compensator::Command {
                v: v.clamp(-v_max, v_max),
                b_rate: 0.0,
                saturated: eval.inverse.saturated || v.abs() > v_max,
            }
        } else if dynamic && self.losses.relaxes() {
            let w = self.compensator_relaxation(&eval.inverse, ramps.u_d)?;
            eval.command_w = w;
            compensator::command_relaxed(
                self.model(),
                &self.losses,
                &eval.inverse,
                ramps.u_d.rate,
                self.inverse.field_limit(),
                w,
            )
        } else if dynamic {
            compensator::command(
                self.model(),
                &self.losses,
                &eval.inverse,
                ramps.u_d.rate,
                self.inverse.field_limit(),
            )
        } else {
            compensator::Command {
                v: eval.inverse.v,
                b_rate: 0.0,
                saturated: eval.inverse.saturated,
            }
        };
        match &self.actuator {
            Actuator::Field { forward, .. } if !dynamic => {
                // In series the actuator is driven by the command of the same step.
                let field = if series { eval.command.v } else { end.h };
                let slot = match &mut eval.actuator {
                    ActuatorEval::Static(slot) => slot,
                    other => {
                        *other = ActuatorEval::Static(ForwardEval::EMPTY);
                        match other {
                            ActuatorEval::Static(slot) => slot,
                            _ => unreachable!("just set"),
                        }
                    }
                };
                forward
                    .evaluate_into(field, slot)
                    .map_err(|e| format!("actuator at H = {field:?}: {e}"))?;
                let (h, m) = (field, slot.m);
                eval.pole = eval.inverse.pole || slot.pole;
                eval.element = self.element_after(h, m, h, ramps.duration(), None);
            }
            Actuator::Field { forward, time_step } => {
                let e = if series {
                    self.series_actuator(forward, *time_step, ramps)
                } else {
                    let h = ramps.h;
                    advance(
                        forward,
                        &self.losses,
                        (*time_step, self.element.w),
                        &|tau| (h.at(tau), h.rate),
                        h.duration,
                    )
                    .map_err(|e| format!("actuator at H = {:?}: {e}", h.end()))
                }?;
                let (h_hyst, m) = (e.forward.h(), e.forward.m());
                let power = self.losses.power_with(h_hyst, e.b_rate, e.w);
                eval.pole = eval.inverse.pole;
                eval.element =
                    self.element_after(e.h, m, h_hyst, ramps.duration(), Some((e.b_rate, power)));
                eval.element.w = e.w;
                eval.actuator = ActuatorEval::Dynamic(Box::new(e));
            }
            Actuator::Flux { flux } => {
                let b = ramps.b.end();
                let mut e = InverseEval::EMPTY;
                flux.evaluate_into(b / MU0, &mut e)
                    .map_err(|err| format!("actuator at B = {b:?}: {err}"))?;
                let rate = ramps.b.rate;
                let w = self.losses.relaxed(self.element.w, rate, ramps.duration());
                let h = if at_rest {
                    // Between steps the dynamic field is the last step's.
                    kept_dynamic_field(e.v, flux.v(), self.element.h)
                } else {
                    e.v + self.losses.field_with(rate, w)
                };
                let m = e.m - e.v;
                let power = self.losses.power_with(e.v, rate, w);
                eval.pole = eval.inverse.pole || e.pole;
                eval.element = self.element_after(h, m, e.v, ramps.duration(), Some((rate, power)));
                if !at_rest {
                    eval.element.w = w;
                }
                eval.actuator = ActuatorEval::Flux(e);
            }
        }
        // Never hand a non-finite output to the host, whatever the state.
        let el = &eval.element;
        let v = eval.command.v;
        if !(v.is_finite() && eval.inverse.m.is_finite() && el.m.is_finite() && el.h.is_finite()) {
            return Err(format!(
                "the model gave a non-finite result (v = {v}, M = {}) at u_d = {}, H = {}, B = {}",
                el.m, end.u_d, end.h, end.b
            ));
        }
        Ok(())
    }

    /// The compensator's relaxation state at the end of the demand's line
    /// `u`, whose end is `end`: along the flux rate at four equally spaced
    /// points of the line (the static compensator moved to each).
    fn compensator_relaxation(&self, end: &InverseEval, u: Ramp) -> Result<f64, String> {
        let model = self.model();
        let rate_at =
            |e: &InverseEval| compensator::flux_rate(model, (e.v, e.m), u.rate, e.saturated);
        let start = compensator::flux_rate(
            model,
            (self.inverse.v(), self.inverse.m()),
            u.rate,
            self.inverse.saturated(),
        );
        let mut rates = [start, 0.0, 0.0, rate_at(end)];
        for (k, r) in rates.iter_mut().enumerate().skip(1).take(2) {
            let e = self
                .inverse
                .evaluate(u.at(u.duration * k as f64 / 3.0))
                .map_err(|e| format!("compensator along u_d: {e}"))?;
            *r = rate_at(&e);
        }
        Ok(self.losses.relaxed_along(self.command_w, rates, u.duration))
    }

    /// The dynamic actuator in series: driven over the step by the dynamic
    /// command along the demand's line.
    fn series_actuator(
        &self,
        forward: &Forward,
        time_step: f64,
        ramps: &Ramps,
    ) -> Result<DynamicForwardEval, String> {
        let u = ramps.u_d;
        let model = self.model();
        let dir = toward(u.rate, self.inverse.direction());
        let field = |tau: f64| match self.inverse.evaluate(u.at(tau)) {
            Ok(e) => {
                let v_max = self.inverse.field_limit();
                let c = if self.losses.relaxes() {
                    // The command's relaxation state along the line to tau.
                    let to_tau = Ramp { duration: tau, ..u };
                    match self.compensator_relaxation(&e, to_tau) {
                        Ok(w) => {
                            compensator::command_relaxed(model, &self.losses, &e, u.rate, v_max, w)
                        }
                        Err(_) => return (f64::NAN, 0.0),
                    }
                } else {
                    compensator::command(model, &self.losses, &e, u.rate, v_max)
                };
                let f = model.susceptibility(e.v, e.m, dir).value;
                let rate = if f > 0.0 { u.rate / f } else { 0.0 };
                (c.v, rate)
            }
            Err(_) => (f64::NAN, 0.0),
        };
        advance(
            forward,
            &self.losses,
            (time_step, self.element.w),
            &field,
            u.duration,
        )
        .map_err(|e| format!("actuator in series at u_d = {:?}: {e}", u.end()))
    }

    /// The element's outputs at the end of a step of `duration` to the
    /// applied field `h`, magnetization `m` and static field `h_hyst`, with
    /// the dynamic flux rate and power where there is a dynamic field (else
    /// the static model's power over the step).
    ///
    /// Over no time (the outputs read between steps) the rate, the power and
    /// the energy are the committed ones: they are those of the last step.
    fn element_after(
        &self,
        h: f64,
        m: f64,
        h_hyst: f64,
        duration: f64,
        dynamic: Option<(f64, Power)>,
    ) -> Element {
        let b = MU0 * (h_hyst + m);
        if duration <= 0.0 {
            return Element {
                h,
                m,
                b,
                ..self.element
            };
        }
        let (b_rate, power) = match dynamic {
            Some(d) => d,
            None => {
                let rate = (b - self.element.b) / duration;
                (rate, self.losses.power(h_hyst, rate))
            }
        };
        Element {
            h,
            m,
            b,
            b_rate,
            w: self.element.w,
            power,
            energy: self
                .element
                .energy
                .after((self.element.h, self.element.b), (h, b)),
        }
    }

    /// Makes `eval`, which came from this state, the state.
    #[inline(always)]
    pub(super) fn commit(&mut self, eval: &Evaluation) {
        self.inverse.commit(&eval.inverse);
        self.command = eval.command.v;
        self.command_w = eval.command_w;
        match (&mut self.actuator, &eval.actuator) {
            (Actuator::Field { forward, .. }, ActuatorEval::Static(e)) => forward.commit(e),
            (Actuator::Field { forward, time_step }, ActuatorEval::Dynamic(e)) => {
                forward.clone_from(&e.forward);
                *time_step = e.step;
            }
            (Actuator::Flux { flux }, ActuatorEval::Flux(e)) => flux.commit(e),
            _ => unreachable!("an evaluation is committed only into the operators it came from"),
        }
        self.element = eval.element;
    }

    /// The output as committed.
    #[inline(always)]
    pub(super) fn output(&self, output: RealOutput) -> f64 {
        element_output(self.command, &self.element, output)
    }

    /// Takes changed parameters at the committed temperature: the state (H,
    /// M) carries over and the next evaluation uses them.
    /// `field_limit_changed`: v_max is not the one of before (the
    /// compensator's limit is set only then).
    pub(super) fn retune(
        &mut self,
        parameters: &Parameters,
        field_limit_changed: bool,
    ) -> Result<(), String> {
        self.retune_at(parameters, self.temperature, field_limit_changed)
    }

    /// The parameters at the temperature `t` (a step's end): the state
    /// carries over.
    pub(super) fn retune_to_temperature(
        &mut self,
        parameters: &Parameters,
        t: f64,
    ) -> Result<(), String> {
        self.retune_at(parameters, t, false)
    }

    fn retune_at(
        &mut self,
        parameters: &Parameters,
        t: f64,
        field_limit_changed: bool,
    ) -> Result<(), String> {
        // The setters that can refuse first, so that a refusal changes
        // nothing.
        let (model, losses) = parameters.at_temperature(t)?;
        if field_limit_changed {
            self.inverse
                .set_field_limit(parameters.v_max())
                .map_err(|e| e.to_string())?;
        }
        let tol = parameters.integration_tolerance();
        self.inverse.set_tolerance(tol);
        self.inverse.set_model(model);
        match &mut self.actuator {
            Actuator::Field { forward, .. } => {
                forward.set_tolerance(tol);
                forward.set_model(model);
            }
            Actuator::Flux { flux } => {
                flux.set_tolerance(tol);
                flux.set_model(model);
            }
        }
        self.losses = losses;
        self.temperature = t;
        Ok(())
    }

    /// How the outputs move with the inputs at the committed state, in the
    /// direction of the inputs' slopes `d` (of the last move where a slope
    /// is 0). In series the actuator's field moves with u_d (dv/du_d >= 0).
    pub(super) fn slopes(&self, series: bool, d: RealInputs) -> Slopes {
        let dir_u = toward(d.u_d, self.inverse.direction());
        let dv_du = self.inverse.slope_toward(dir_u);
        let (f, static_rate) = match &self.actuator {
            Actuator::Field { forward, .. } => {
                let rate_h = if series { d.u_d } else { d.h };
                let f = forward.slope_toward(toward(rate_h, forward.direction()));
                (f, self.static_field_rate(forward.h(), f, self.element.h))
            }
            Actuator::Flux { flux } => {
                let dir = toward(d.b, flux.direction());
                let f = self
                    .model()
                    .susceptibility(flux.v(), flux.magnetization(), dir)
                    .value;
                (f, 0.0)
            }
        };
        Slopes {
            dv_du,
            f,
            static_rate,
        }
    }

    /// As [`Operators::slopes`], at the end of `e`, an evaluation from this
    /// state.
    pub(super) fn slopes_at(&self, e: &Evaluation, series: bool, d: RealInputs) -> Slopes {
        let dir_u = toward(d.u_d, e.inverse.dir);
        let dv_du = self.inverse.slope_at(&e.inverse, dir_u);
        let (f, static_rate) = match (&self.actuator, &e.actuator) {
            (_, ActuatorEval::Static(f)) => {
                let rate_h = if series { d.u_d } else { d.h };
                let dir = toward(rate_h, f.dir);
                (self.model().susceptibility(f.h, f.m, dir).value, 0.0)
            }
            (_, ActuatorEval::Dynamic(f)) => {
                let (h, m) = (f.forward.h(), f.forward.m());
                let rate_h = if series { d.u_d } else { d.h };
                let dir = toward(rate_h, f.forward.direction());
                let slope = self.model().susceptibility(h, m, dir).value;
                (slope, self.static_field_rate(h, slope, e.element.h))
            }
            (_, ActuatorEval::Flux(f)) => {
                let dir = toward(d.b, f.dir);
                (self.model().susceptibility(f.v, f.m - f.v, dir).value, 0.0)
            }
        };
        Slopes {
            dv_du,
            f,
            static_rate,
        }
    }

    /// `dH_hyst/dt` of the field-driven actuator with a dynamic field at its
    /// static field `h_hyst` of slope `f`, under the applied field `h_a` (0
    /// without a dynamic field, where H_hyst is the applied field).
    fn static_field_rate(&self, h_hyst: f64, f: f64, h_a: f64) -> f64 {
        if self.losses.is_static() {
            return 0.0;
        }
        let g = h_a - h_hyst;
        if g == 0.0 {
            0.0
        } else {
            self.losses.rate(g).0 / (MU0 * (1.0 + f))
        }
    }

    /// The operators run without a dynamic field.
    pub(super) fn is_static(&self) -> bool {
        self.losses.is_static()
    }
}

/// How the outputs move: `dv/du_d` (static), the actuator's static
/// susceptibility `F`, and with a dynamic field the rate of its static field
/// at the instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Slopes {
    pub dv_du: f64,
    pub f: f64,
    pub static_rate: f64,
}
