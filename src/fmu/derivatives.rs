//! Output derivatives and partial derivatives of the outputs by the inputs,
//! from the slopes of the operators at the current evaluation.
//!
//! At a reversal a hysteresis operator has two slopes; the one taken is that
//! of the direction the inputs move (their derivatives set for the next step,
//! else those of the last step), or of the last committed move when they do
//! not move.

use super::inputs::RealInputs;
use super::interface::{capabilities, Real, RealInput, RealOutput};
use super::operators::Operators;
use super::simulation::Simulation;
use super::variables::not_of_type;

impl Simulation {
    /// `d^order output / dt^order`, order 1 only: `dM/dt = F*dH/dt`,
    /// `dv/dt = du_d/dt / F` (in series `dM/dt = F * dv/dt`), with the input
    /// derivatives set since the last step, or else those of the last step.
    pub fn output_derivative(&mut self, r: u32, order: i32) -> Result<f64, String> {
        let var = Real::from_vr(r).ok_or_else(|| not_of_type(r, "Real"))?;
        let Real::Output(output) = var else {
            return Err(format!("{} is not an output", var.name()));
        };
        if order != capabilities::MAX_OUTPUT_DERIVATIVE_ORDER {
            return Err(format!(
                "derivative order {order} of {}: maxOutputDerivativeOrder is {}",
                var.name(),
                capabilities::MAX_OUTPUT_DERIVATIVE_ORDER
            ));
        }
        let d = self.inputs.current_derivatives();
        let series = self.parameters.series();
        let (dv_du, dm_dh) = self.slopes(d)?;
        let dv = dv_du * d.u_d;
        Ok(match output {
            RealOutput::V => dv,
            RealOutput::M if series => dm_dh * dv,
            RealOutput::M => dm_dh * d.h,
        })
    }

    /// `d unknown / d known` at the current evaluation, in the direction of
    /// the input derivatives set for the next step.
    pub fn partial_derivative(&mut self, unknown_ref: u32, known_ref: u32) -> Result<f64, String> {
        let u = Real::from_vr(unknown_ref).ok_or_else(|| not_of_type(unknown_ref, "Real"))?;
        let Real::Output(unknown) = u else {
            return Err(format!("unknown {} is not an output", u.name()));
        };
        let k = Real::from_vr(known_ref).ok_or_else(|| not_of_type(known_ref, "Real"))?;
        let Real::Input(known) = k else {
            return Err(format!("known {} is not an input", k.name()));
        };
        let series = self.parameters.series();
        let (dv_du, dm_dh) = self.slopes(self.inputs.derivatives())?;
        Ok(match (unknown, known) {
            (RealOutput::V, RealInput::UD) => dv_du,
            (RealOutput::V, RealInput::H) => 0.0,
            (RealOutput::M, RealInput::UD) if series => dm_dh * dv_du,
            (RealOutput::M, RealInput::UD) => 0.0,
            (RealOutput::M, RealInput::H) if series => 0.0,
            (RealOutput::M, RealInput::H) => dm_dh,
        })
    }

    /// `(dv/du_d, dM/dH)` at the end of the current evaluation, in the
    /// direction of the inputs' slopes `d` (of the last move where a slope
    /// is 0).
    fn slopes(&mut self, d: RealInputs) -> Result<(f64, f64), String> {
        let series = self.parameters.series();
        if let Some(ops) = self.settled_operators() {
            return Ok(ops.slopes(series, d));
        }
        let e = self.evaluation()?.clone();
        let fresh;
        let ops = match self.memory.operators() {
            Some(ops) => ops,
            None => {
                fresh = Operators::fresh(&self.parameters)?;
                &fresh
            }
        };
        Ok(ops.slopes_at(&e, series, d))
    }
}
