//! The experiment's time: its start, its stop (no step may go past it) and
//! the end of the last step, where the next one must start, with the time
//! semantics of `docs/model.md` (section "Time semantics").
//!
//! Its section of the serialized state ([`super::state_format`]):
//!
//! | field | encoding |
//! |---|---|
//! | start time | f64 |
//! | stop time | optional f64 |
//! | time | f64 |

use super::codec::{Reader, Section, Writer, NOT_FINITE};

/// Relative tolerance on the communication point: masters accumulate t += h
/// in floating point.
const TIME_TOLERANCE: f64 = 1e-9;

#[derive(Debug, Clone)]
pub struct Experiment {
    start_time: f64,
    stop_time: Option<f64>,
    /// The end of the last step (the start time before the first).
    time: f64,
}

impl Experiment {
    /// Before a setup: from 0, without a stop time.
    pub(super) fn unset() -> Experiment {
        Experiment {
            start_time: 0.0,
            stop_time: None,
            time: 0.0,
        }
    }

    /// The experiment of a setup, at its start.
    pub(super) fn new(start_time: f64, stop_time: Option<f64>) -> Result<Experiment, String> {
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
        Ok(Experiment {
            start_time,
            stop_time,
            time: start_time,
        })
    }

    #[inline(always)]
    pub(super) fn time(&self) -> f64 {
        self.time
    }

    /// Back to the start time (the end of initialization).
    pub(super) fn restart(&mut self) {
        self.time = self.start_time;
    }

    /// The end of the step `(t, t+h)`, or why the step may not be taken: it
    /// must start where the last one ended and not go past the stop time.
    #[inline(always)]
    pub(super) fn step_end(&self, t: f64, h: f64) -> Result<f64, String> {
        if !(h.is_finite() && h > 0.0) {
            return Err(format!(
                "communicationStepSize = {h}: must be finite and > 0"
            ));
        }
        if !t.is_finite() {
            return Err(format!("currentCommunicationPoint = {t} is not finite"));
        }
        let tol = TIME_TOLERANCE * self.time.abs().max(h);
        if (t - self.time).abs() > tol {
            return Err(format!(
                "currentCommunicationPoint = {t} is not the end of the previous step, {} \
                 (difference {:e})",
                self.time,
                t - self.time
            ));
        }
        if !(t + h).is_finite() {
            return Err(format!("the end of the step, {t:?} + {h:?}, is not finite"));
        }
        if let Some(stop) = self.stop_time {
            if t + h > stop + TIME_TOLERANCE * stop.abs().max(h) {
                return Err(format!(
                    "the step to {:?} goes past stopTime = {stop:?}",
                    t + h
                ));
            }
        }
        Ok(t + h)
    }

    /// A step ended at `end`.
    #[inline(always)]
    pub(super) fn advance_to(&mut self, end: f64) {
        self.time = end;
    }
}

impl Section for Experiment {
    fn write(&self, w: &mut Writer) {
        w.f64(self.start_time);
        w.optional_f64(self.stop_time);
        w.f64(self.time);
    }

    fn read(r: &mut Reader) -> Result<Experiment, String> {
        let start_time = r.f64("the start time")?;
        let stop_time = r.optional_f64("the stop time")?;
        let time = r.f64("the time")?;
        Ok(Experiment {
            start_time,
            stop_time,
            time,
        })
    }

    fn validate(&self) -> Result<(), String> {
        if !(self.start_time.is_finite() && self.time.is_finite()) {
            return Err(NOT_FINITE.into());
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
