//! The real inputs of an instance: their values, where they were at the end
//! of the last step, their time derivatives set for the next step, and those
//! of the last step, which the output derivatives use until new ones are set.
//!
//! Over a step an input moves along a line ([`Inputs::ramps`]): with a
//! derivative set, from the value set along it; else from where it was at the
//! end of the last step to the value set, which it reaches at the step's end.
//! A held input (the same value step after step) does not move. The static
//! model's results depend on the end of that line only (docs/model.md, "Time
//! semantics"); the dynamic field on its rate.
//!
//! Its section of the serialized state ([`super::state_format`]):
//!
//! | field | encoding |
//! |---|---|
//! | u_d, H, B, T | f64 each |
//! | u_d, H, B, T at the end of the last step | f64 each |
//! | their derivatives for the next step, and whether they were set | f64 each, bool |
//! | their derivatives of the last step | f64 each |

use super::codec::{Reader, Section, Writer, NOT_FINITE};
use super::interface::{start, RealInput};
use ja_physics::dynamic::Ramp;

/// A number for each real input: their values, or their time derivatives.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RealInputs {
    pub u_d: f64,
    pub h: f64,
    /// T.
    pub b: f64,
    /// The temperature, K.
    pub t: f64,
}

impl RealInputs {
    pub fn get(self, input: RealInput) -> f64 {
        match input {
            RealInput::UD => self.u_d,
            RealInput::H => self.h,
            RealInput::B => self.b,
            RealInput::T => self.t,
        }
    }

    #[inline(always)]
    pub fn set(&mut self, input: RealInput, x: f64) {
        match input {
            RealInput::UD => self.u_d = x,
            RealInput::H => self.h = x,
            RealInput::B => self.b = x,
            RealInput::T => self.t = x,
        }
    }

    pub fn is_finite(self) -> bool {
        self.u_d.is_finite() && self.h.is_finite() && self.b.is_finite() && self.t.is_finite()
    }

    /// Each input plus `rate` times `duration`.
    #[inline(always)]
    fn moved(self, rate: RealInputs, duration: f64) -> RealInputs {
        RealInputs {
            u_d: self.u_d + rate.u_d * duration,
            h: self.h + rate.h * duration,
            b: self.b + rate.b * duration,
            t: self.t + rate.t * duration,
        }
    }

    fn write(self, w: &mut Writer) {
        for x in [self.u_d, self.h, self.b, self.t] {
            w.f64(x);
        }
    }

    fn read(r: &mut Reader, what: &str) -> Result<RealInputs, String> {
        Ok(RealInputs {
            u_d: r.f64(what)?,
            h: r.f64(what)?,
            b: r.f64(what)?,
            t: r.f64(what)?,
        })
    }
}

#[derive(Debug, Clone)]
pub struct Inputs {
    values: RealInputs,
    /// The inputs at the end of the last step (or of initialization): where a
    /// step without derivatives starts its lines.
    line_start: RealInputs,
    /// For the next step: 0 unless set since the last one.
    derivatives: RealInputs,
    /// `derivatives` were set since the last step.
    derivatives_set: bool,
    /// The derivatives of the last step: the inputs' slopes at its end.
    last_derivatives: RealInputs,
}

impl Inputs {
    /// The start values of the model description, not moving.
    pub(super) fn start() -> Inputs {
        let values = RealInputs {
            u_d: start::U_D,
            h: start::H,
            b: start::B,
            t: start::T_INPUT,
        };
        Inputs {
            values,
            line_start: values,
            derivatives: RealInputs::default(),
            derivatives_set: false,
            last_derivatives: RealInputs::default(),
        }
    }

    #[inline(always)]
    pub(super) fn values(&self) -> RealInputs {
        self.values
    }

    #[inline(always)]
    pub(super) fn set_values(&mut self, values: RealInputs) {
        self.values = values;
    }

    /// The derivatives for the next step.
    pub(super) fn derivatives(&self) -> RealInputs {
        self.derivatives
    }

    pub(super) fn set_derivatives(&mut self, derivatives: RealInputs) {
        self.derivatives = derivatives;
        self.derivatives_set = true;
    }

    /// How the inputs move now: the derivatives set since the last step, or
    /// else those of the last step.
    pub(super) fn current_derivatives(&self) -> RealInputs {
        if self.derivatives_set {
            self.derivatives
        } else {
            self.last_derivatives
        }
    }

    /// The inputs are held over the next step: no derivatives were set.
    #[inline(always)]
    pub(super) fn held_in_next_step(&self) -> bool {
        self.derivatives == RealInputs::default()
    }

    /// The inputs at the end of a step of length `h`.
    #[inline(always)]
    pub(super) fn at_end_of_step(&self, h: f64) -> RealInputs {
        self.values.moved(self.derivatives, h)
    }

    /// The lines the inputs move along over a step of length `h` (see the
    /// module).
    pub(super) fn ramps(&self, h: f64) -> Ramps {
        let ramp = |value: f64, start: f64, rate: f64| {
            if self.derivatives_set {
                Ramp {
                    start: value,
                    rate,
                    duration: h,
                }
            } else {
                Ramp::between(start, value, h)
            }
        };
        let (v, s, d) = (self.values, self.line_start, self.derivatives);
        Ramps {
            u_d: ramp(v.u_d, s.u_d, d.u_d),
            h: ramp(v.h, s.h, d.h),
            b: ramp(v.b, s.b, d.b),
        }
    }

    /// A step ended at `end`: its derivatives become the last step's, and the
    /// next step's lines start there.
    #[inline(always)]
    pub(super) fn finish_step(&mut self, end: RealInputs) {
        self.values = end;
        self.line_start = end;
        self.last_derivatives = self.derivatives;
        self.derivatives = RealInputs::default();
        self.derivatives_set = false;
    }

    /// Initialization ended at the values set: the first step's lines start
    /// there.
    pub(super) fn finish_initialization(&mut self) {
        self.line_start = self.values;
    }
}

impl Section for Inputs {
    fn write(&self, w: &mut Writer) {
        self.values.write(w);
        self.line_start.write(w);
        self.derivatives.write(w);
        w.bool(self.derivatives_set);
        self.last_derivatives.write(w);
    }

    fn read(r: &mut Reader) -> Result<Inputs, String> {
        let values = RealInputs::read(r, "the inputs")?;
        let line_start = RealInputs::read(r, "the inputs at the end of the last step")?;
        let derivatives = RealInputs::read(r, "the input derivatives")?;
        let derivatives_set = r.bool("the input derivatives' flag")?;
        let last_derivatives = RealInputs::read(r, "the last input derivatives")?;
        Ok(Inputs {
            values,
            line_start,
            derivatives,
            derivatives_set,
            last_derivatives,
        })
    }

    fn validate(&self) -> Result<(), String> {
        let all = [
            self.values,
            self.line_start,
            self.derivatives,
            self.last_derivatives,
        ];
        if !all.iter().all(|x| x.is_finite()) {
            return Err(NOT_FINITE.into());
        }
        Ok(())
    }
}

/// The inputs over one step: each moving along its line from the step's
/// start ([`Inputs::ramps`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ramps {
    pub u_d: Ramp,
    pub h: Ramp,
    /// `B` in T.
    pub b: Ramp,
}

impl Ramps {
    /// Inputs at rest, over no time: what is read between steps.
    pub fn at_rest(values: RealInputs) -> Ramps {
        let rest = |x| Ramp::between(x, x, 0.0);
        Ramps {
            u_d: rest(values.u_d),
            h: rest(values.h),
            b: rest(values.b),
        }
    }

    pub(super) fn duration(&self) -> f64 {
        self.u_d.duration
    }
}
