//! Output derivatives and partial derivatives of the outputs by the inputs,
//! from the slopes of the operators at the current evaluation.
//!
//! At a reversal a hysteresis operator has two slopes; the one taken is that
//! of the direction the inputs move (their derivatives set for the next step,
//! else those of the last step), or of the last committed move when they do
//! not move.
//!
//! With a dynamic field the field-driven actuator's M and B move with its
//! state, not with the field at an instant (their partial derivatives by the
//! inputs are 0, their time derivatives the state's); the dynamic field's
//! own rate of change is not in the time derivatives of v and H_of_B. The
//! loss outputs are those of the last step: they have no derivatives.

use super::inputs::RealInputs;
use super::interface::{capabilities, Real, RealInput, RealOutput};
use super::operators::{Operators, Slopes};
use super::parameters::Drive;
use super::simulation::Simulation;
use super::variables::not_of_type;
use ja_physics::MU0;

/// How the actuator is driven, as the derivatives need it.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Driven {
    Field { series: bool, dynamic: bool },
    Flux,
}

impl Simulation {
    fn driven(&self, dynamic: bool) -> Driven {
        match self.parameters.drive() {
            Drive::Field => Driven::Field {
                series: self.parameters.series(),
                dynamic,
            },
            Drive::Flux => Driven::Flux,
        }
    }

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
        let (s, dynamic) = self.slopes(d)?;
        let dv = s.dv_du * d.u_d;
        // The actuator's static field's rate, its applied field's and M's.
        let (h_hyst_rate, applied_rate, m_rate) = match self.driven(dynamic) {
            Driven::Field {
                series,
                dynamic: false,
            } => {
                let rate = if series { dv } else { d.h };
                (rate, rate, s.f * rate)
            }
            Driven::Field {
                series,
                dynamic: true,
            } => (
                s.static_rate,
                if series { dv } else { d.h },
                s.f * s.static_rate,
            ),
            Driven::Flux => {
                let rate = d.b / (MU0 * (1.0 + s.f));
                (rate, rate, s.f * rate)
            }
        };
        Ok(match output {
            RealOutput::V => dv,
            RealOutput::M => m_rate,
            RealOutput::HOfB => applied_rate,
            RealOutput::BOfH => MU0 * (h_hyst_rate + m_rate),
            RealOutput::PHyst | RealOutput::PEddy | RealOutput::PExc | RealOutput::WCycle => {
                return Err(format!(
                    "{} has no derivative: the loss outputs are those of the last step",
                    var.name()
                ))
            }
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
        let (s, dynamic) = self.slopes(self.inputs.derivatives())?;
        // How the actuator's applied field moves with this input.
        let (applied, dm, db) = match self.driven(dynamic) {
            Driven::Field { series, dynamic } => {
                let applied = match known {
                    RealInput::UD if series => s.dv_du,
                    RealInput::H if !series => 1.0,
                    _ => 0.0,
                };
                let dm = if dynamic { 0.0 } else { s.f * applied };
                let db = if dynamic { 0.0 } else { MU0 * (applied + dm) };
                (applied, dm, db)
            }
            Driven::Flux => match known {
                RealInput::B => {
                    let dh = 1.0 / (MU0 * (1.0 + s.f));
                    (dh, s.f * dh, 1.0)
                }
                _ => (0.0, 0.0, 0.0),
            },
        };
        Ok(match unknown {
            RealOutput::V => match known {
                RealInput::UD => s.dv_du,
                _ => 0.0,
            },
            RealOutput::M => dm,
            RealOutput::HOfB => applied,
            RealOutput::BOfH => db,
            RealOutput::PHyst | RealOutput::PEddy | RealOutput::PExc | RealOutput::WCycle => 0.0,
        })
    }

    /// The slopes at the end of the current evaluation, in the direction of
    /// the inputs' slopes `d` (of the last move where a slope is 0), and
    /// whether the operators run with a dynamic field.
    fn slopes(&mut self, d: RealInputs) -> Result<(Slopes, bool), String> {
        let series = self.parameters.series();
        if let Some(ops) = self.settled_operators() {
            return Ok((ops.slopes(series, d), !ops.is_static()));
        }
        let e = self.evaluation()?.clone();
        let fresh;
        let ops = match self.memory.operators() {
            Some(ops) => ops,
            None => {
                fresh = Operators::fresh(&self.parameters, self.inputs.values().t)?;
                &fresh
            }
        };
        Ok((ops.slopes_at(&e, series, d), !ops.is_static()))
    }
}
