//! The real inputs of an instance: their values, their time derivatives set
//! for the next step (over which the inputs then move linearly), and those of
//! the last step, which the output derivatives use until new ones are set.
//!
//! Its section of the serialized state ([`super::state_format`]):
//!
//! | field | encoding |
//! |---|---|
//! | u_d, H | f64, f64 |
//! | du_d/dt, dH/dt for the next step, and whether they were set | f64, f64, bool |
//! | du_d/dt, dH/dt of the last step | f64, f64 |

use super::interface::{start, RealInput};
use super::state_format::{Reader, Section, Writer, NOT_FINITE};

/// A number for each real input: their values, or their time derivatives.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RealInputs {
    pub u_d: f64,
    pub h: f64,
}

impl RealInputs {
    pub fn get(self, input: RealInput) -> f64 {
        match input {
            RealInput::UD => self.u_d,
            RealInput::H => self.h,
        }
    }

    #[inline(always)]
    pub fn set(&mut self, input: RealInput, x: f64) {
        match input {
            RealInput::UD => self.u_d = x,
            RealInput::H => self.h = x,
        }
    }

    pub fn is_finite(self) -> bool {
        self.u_d.is_finite() && self.h.is_finite()
    }

    fn write(self, w: &mut Writer) {
        w.f64(self.u_d);
        w.f64(self.h);
    }

    fn read(r: &mut Reader, what: &str) -> Result<RealInputs, String> {
        Ok(RealInputs {
            u_d: r.f64(what)?,
            h: r.f64(what)?,
        })
    }
}

#[derive(Debug, Clone)]
pub struct Inputs {
    values: RealInputs,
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
        Inputs {
            values: RealInputs {
                u_d: start::U_D,
                h: start::H,
            },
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
        RealInputs {
            u_d: self.values.u_d + self.derivatives.u_d * h,
            h: self.values.h + self.derivatives.h * h,
        }
    }

    /// A step ended at `end`: its derivatives become the last step's.
    #[inline(always)]
    pub(super) fn finish_step(&mut self, end: RealInputs) {
        self.values = end;
        self.last_derivatives = self.derivatives;
        self.derivatives = RealInputs::default();
        self.derivatives_set = false;
    }
}

impl Section for Inputs {
    fn write(&self, w: &mut Writer) {
        self.values.write(w);
        self.derivatives.write(w);
        w.bool(self.derivatives_set);
        self.last_derivatives.write(w);
    }

    fn read(r: &mut Reader) -> Result<Inputs, String> {
        let values = RealInputs::read(r, "the inputs")?;
        let derivatives = RealInputs::read(r, "the input derivatives")?;
        let derivatives_set = r.bool("the input derivatives' flag")?;
        let last_derivatives = RealInputs::read(r, "the last input derivatives")?;
        Ok(Inputs {
            values,
            derivatives,
            derivatives_set,
            last_derivatives,
        })
    }

    fn validate(&self) -> Result<(), String> {
        let all = [self.values, self.derivatives, self.last_derivatives];
        if !all.iter().all(|x| x.is_finite()) {
            return Err(NOT_FINITE.into());
        }
        Ok(())
    }
}
