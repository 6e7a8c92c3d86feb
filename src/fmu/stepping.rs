//! Setup, initialization and communication steps: where the hysteresis memory
//! is committed, with the time semantics of MODEL.md. What happened in a commit
//! that a host should hear of comes back as [`Notice`]s; the instance logs them.

use super::interface::{Real, RealInput};
use super::simulation::{Evaluation, Inputs, Operators, Simulation};
use super::variables::not_of_type;
use ja_physics::clamp_tolerance;

/// Relative tolerance on the communication point: masters accumulate t += h
/// in floating point.
const TIME_TOLERANCE: f64 = 1e-9;

/// Why a step was not taken.
#[derive(Debug, Clone, PartialEq)]
pub enum StepFailure {
    /// The arguments or the inputs are wrong (an error).
    Refused(String),
    /// The model could not be integrated over the step; nothing was committed
    /// (a discard).
    Failed(String),
}

/// Something a commit did that the host should hear of.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Notice {
    /// u_d became unreachable: v sits at the limit (a warning).
    Saturated {
        time: f64,
        u_d: f64,
        v_max: f64,
        v: f64,
    },
    /// u_d is reachable again after a saturation (an event).
    Reachable { time: f64, u_d: f64 },
    /// The susceptibility reached its pole and the pole rule applies (an event).
    Pole { time: f64 },
}

impl Notice {
    pub fn is_warning(&self) -> bool {
        matches!(self, Notice::Saturated { .. })
    }

    pub fn text(&self) -> String {
        match *self {
            Notice::Saturated { time, u_d, v_max, v } => format!(
                "t = {time}: u_d = {u_d} is not reachable within |v| <= v_max = {v_max}; v saturates at {v}"
            ),
            Notice::Reachable { time, u_d } => format!("t = {time}: u_d = {u_d} is reachable again"),
            Notice::Pole { time } => format!(
                "t = {time}: the susceptibility reached its pole; the pole rule keeps it finite"
            ),
        }
    }
}

/// What the setup says of the importer's tolerance.
#[derive(Debug, Clone, PartialEq)]
pub enum ToleranceNote {
    /// Below what double precision resolves: clamped (a warning).
    Clamped(String),
    /// Looser than the parameter, which applies (an event).
    Looser(String),
}

/// What one commit reports, in order: at most a pole event and a saturation
/// warning or a reachable-again event. Only which of them happened: their
/// texts are made from the committed simulation when there is something to
/// report ([`Simulation::notices`]), so that the common step moves two bytes.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Notices {
    pole_began: bool,
    saturation: Option<SaturationChange>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum SaturationChange {
    Began,
    Ended,
}

impl Notices {
    /// Nothing to report (the common step).
    #[inline(always)]
    pub fn is_empty(&self) -> bool {
        !self.pole_began && self.saturation.is_none()
    }
}

impl Simulation {
    /// The experiment's setup (fmi2SetupExperiment, fmi3EnterInitializationMode).
    /// Returns what the host should hear of the tolerance it asked for.
    pub fn setup(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Result<Option<ToleranceNote>, String> {
        if !start_time.is_finite() {
            return Err(format!("startTime = {start_time} is not finite"));
        }
        if let Some(stop) = stop_time {
            if stop.is_nan() || stop < start_time {
                return Err(format!(
                    "stopTime = {stop} is before startTime = {start_time}"
                ));
            }
        }
        let Some(tol) = tolerance else {
            self.start_time = start_time;
            self.stop_time = stop_time;
            self.time = start_time;
            self.importer_tolerance = None;
            return Ok(None);
        };
        if !(tol.is_finite() && tol > 0.0) {
            return Err(format!("tolerance = {tol}: must be finite and > 0"));
        }
        self.start_time = start_time;
        self.stop_time = stop_time;
        self.time = start_time;
        // Only a tighter tolerance than the parameter's changes anything; one
        // below what double precision can resolve is clamped.
        let clamped = clamp_tolerance(tol);
        self.importer_tolerance = Some(clamped);
        Ok(if clamped > tol {
            Some(ToleranceNote::Clamped(format!(
                "tolerance {tol:e} is below the integrator's range; using {clamped:e}"
            )))
        } else if clamped > self.tolerance {
            Some(ToleranceNote::Looser(format!(
                "tolerance {tol:e} is looser than the FMU's parameter tolerance = {:e}, which \
                 applies (set the parameter to integrate more loosely)",
                self.tolerance
            )))
        } else {
            None
        })
    }

    /// Commits the initial evaluation: from the demagnetized state along the
    /// virgin curves to the inputs at the start time.
    pub fn exit_initialization(&mut self) -> Result<Notices, String> {
        self.committed = None;
        let ops = self.fresh_operators()?;
        self.committed = Some(ops);
        self.step_evaluation = match self.evaluate_at(self.inputs) {
            Ok(e) => e,
            Err(e) => {
                self.committed = None;
                return Err(e);
            }
        };
        self.time = self.start_time;
        Ok(self.commit())
    }

    /// Makes `step_evaluation` the committed state.
    #[inline(always)]
    fn commit(&mut self) -> Notices {
        let eval = &self.step_evaluation;
        let saturated = eval.inverse.saturated;
        let pole = eval.inverse.pole || eval.forward.pole;
        if let Some(ops) = &mut self.committed {
            ops.inverse.commit(&eval.inverse);
            ops.forward.commit(&eval.forward);
        }
        self.cache = None;
        self.settled = true;
        let notices = Notices {
            pole_began: pole && !self.pole,
            saturation: match (saturated, self.saturated) {
                (true, false) => Some(SaturationChange::Began),
                (false, true) => Some(SaturationChange::Ended),
                _ => None,
            },
        };
        self.pole = pole;
        self.saturated = saturated;
        notices
    }

    /// The step `(t, t+h)`: the inputs move over it (linearly with input
    /// derivatives, else held) and the state is committed at its end.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<Notices, StepFailure> {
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
        if let Some(stop) = self.stop_time {
            if t + h > stop + TIME_TOLERANCE * stop.abs().max(h) {
                return Err(Refused(format!(
                    "the step to {:?} goes past stopTime = {stop:?}",
                    t + h
                )));
            }
        }
        let Some(ops) = &self.committed else {
            return Err(Refused("the instance is not initialized".into()));
        };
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
        if self.derivatives == Inputs::default() {
            ops.evaluate_into(self.series, end, &mut self.step_evaluation)
        } else {
            self.evaluate_along_line(end).map(|(ops, e)| {
                self.committed = Some(ops);
                self.step_evaluation = e;
            })
        }
        .map_err(StepFailure::Failed)?;
        self.inputs = end;
        self.last_derivatives = self.derivatives;
        self.derivatives = Inputs::default();
        self.derivatives_pending = false;
        self.time = t + h;
        Ok(self.commit())
    }

    /// With input derivatives the path runs from the committed state to the
    /// inputs set at t (a jump if they differ from the last step's end), then
    /// along the line to `end`: two monotone moves, since hysteresis depends on
    /// the path and not only on its end. Returns the operators moved to the
    /// inputs at t and the evaluation from them to `end`, which is committed
    /// into them (an evaluation belongs to the operators it came from); nothing
    /// of this instance changes here.
    fn evaluate_along_line(&self, end: Inputs) -> Result<(Operators, Evaluation), String> {
        let at_t = self.evaluate_at(self.inputs)?;
        let mut ops = self
            .committed
            .clone()
            .ok_or_else(|| "the instance is not initialized".to_string())?;
        ops.inverse.commit(&at_t.inverse);
        ops.forward.commit(&at_t.forward);
        let mut e = Evaluation::EMPTY;
        ops.evaluate_into(self.series, end, &mut e)?;
        // Report the pole rule for either leg.
        e.inverse.pole |= at_t.inverse.pole;
        e.forward.pole |= at_t.forward.pole;
        Ok((ops, e))
    }

    /// The notices of the last commit, in order, with what they report read
    /// from the state it committed.
    pub fn notices(&self, notices: Notices) -> impl Iterator<Item = Notice> {
        let time = self.time;
        let pole = notices.pole_began.then_some(Notice::Pole { time });
        let saturation = notices.saturation.map(|change| match change {
            SaturationChange::Began => Notice::Saturated {
                time,
                u_d: self.inputs.u_d,
                v_max: self.v_max,
                v: self
                    .committed
                    .as_ref()
                    .map_or(f64::NAN, |ops| ops.inverse.v()),
            },
            SaturationChange::Ended => Notice::Reachable {
                time,
                u_d: self.inputs.u_d,
            },
        });
        pole.into_iter().chain(saturation)
    }

    /// Slopes of the inputs over the next step (fmi2SetRealInputDerivatives):
    /// the inputs move linearly, so only order 1 (canInterpolateInputs).
    pub fn set_input_derivatives(
        &mut self,
        refs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> Result<(), String> {
        let mut d = self.derivatives;
        for ((&r, &order), &x) in refs.iter().zip(orders).zip(values) {
            let var = Real::from_vr(r).ok_or_else(|| not_of_type(r, "Real"))?;
            let Real::Input(input) = var else {
                return Err(format!("{} is not a Real input", var.name()));
            };
            if order != 1 {
                return Err(format!(
                    "derivative order {order} of {}: only order 1 is supported",
                    var.name()
                ));
            }
            if !x.is_finite() {
                return Err(format!(
                    "derivative of {} = {x}: must be finite",
                    var.name()
                ));
            }
            match input {
                RealInput::UD => d.u_d = x,
                RealInput::H => d.h = x,
            }
        }
        self.derivatives = d;
        self.derivatives_pending = true;
        Ok(())
    }
}
