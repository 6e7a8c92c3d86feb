//! The compensator and the actuator as one pair: their state
//! ([`Operators`]), both moved to inputs ([`Evaluation`]), and how a pair is
//! made from the parameters, moved, committed and read. In series the
//! actuator is driven by the compensator's command, else by the input H.

use super::inputs::RealInputs;
use super::interface::RealOutput;
use super::parameters::Parameters;
use ja_physics::{Direction, Forward, ForwardEval, Inverse, InverseEval};

/// The hysteresis state of the compensator and of the actuator.
#[derive(Debug, Clone, PartialEq)]
pub struct Operators {
    pub inverse: Inverse,
    pub forward: Forward,
}

/// Both operators moved to some inputs from a state, which is not changed:
/// what a commit makes the state.
#[derive(Debug, Clone)]
pub struct Evaluation {
    pub inverse: InverseEval,
    pub forward: ForwardEval,
}

impl Evaluation {
    /// Nothing evaluated yet: a slot for [`Operators::evaluate_into`], not an
    /// evaluation to commit.
    pub const EMPTY: Evaluation = Evaluation {
        inverse: InverseEval::EMPTY,
        forward: ForwardEval::EMPTY,
    };

    pub(super) fn output(&self, output: RealOutput) -> f64 {
        match output {
            RealOutput::V => self.inverse.v,
            RealOutput::M => self.forward.m,
        }
    }
}

/// The direction of a slope: that of `rate`, or `last` where it is 0.
fn toward(rate: f64, last: Direction) -> Direction {
    Direction::between(0.0, rate).unwrap_or(last)
}

impl Operators {
    /// Demagnetized operators of the parameters, at the start of their virgin
    /// curves.
    pub(super) fn fresh(parameters: &Parameters) -> Result<Operators, String> {
        let tol = parameters.integration_tolerance();
        let model = parameters.model();
        let inverse = Inverse::new(model, tol, parameters.v_max()).map_err(|e| e.to_string())?;
        Ok(Operators {
            inverse,
            forward: Forward::new(model, tol),
        })
    }

    /// Both operators moved to `inputs` into `eval` (unspecified after an
    /// error); nothing is committed. In place: see
    /// [`ja_physics::Forward::evaluate_into`].
    #[inline(always)]
    pub(super) fn evaluate_into(
        &self,
        series: bool,
        inputs: RealInputs,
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

    /// Makes `eval`, which came from this state, the state.
    #[inline(always)]
    pub(super) fn commit(&mut self, eval: &Evaluation) {
        self.inverse.commit(&eval.inverse);
        self.forward.commit(&eval.forward);
    }

    /// The output as committed.
    #[inline(always)]
    pub(super) fn output(&self, output: RealOutput) -> f64 {
        match output {
            RealOutput::V => self.inverse.v(),
            RealOutput::M => self.forward.m(),
        }
    }

    /// Takes changed parameters: the state (H, M) carries over and the next
    /// evaluation uses them. `field_limit_changed`: v_max is not the one of
    /// before (the compensator's limit is set only then).
    pub(super) fn retune(
        &mut self,
        parameters: &Parameters,
        field_limit_changed: bool,
    ) -> Result<(), String> {
        // The one setter that can refuse first, so that a refusal changes
        // nothing.
        if field_limit_changed {
            self.inverse
                .set_field_limit(parameters.v_max())
                .map_err(|e| e.to_string())?;
        }
        let tol = parameters.integration_tolerance();
        self.inverse.set_tolerance(tol);
        self.forward.set_tolerance(tol);
        self.inverse.set_model(parameters.model());
        self.forward.set_model(parameters.model());
        Ok(())
    }

    /// `(dv/du_d, dM/dH)` of the committed state, in the direction of the
    /// inputs' slopes `d` (of the last move where a slope is 0). In series
    /// the actuator's field moves with u_d (dv/du_d >= 0).
    pub(super) fn slopes(&self, series: bool, d: RealInputs) -> (f64, f64) {
        let rate_h = if series { d.u_d } else { d.h };
        let dir_u = toward(d.u_d, self.inverse.direction());
        let dir_h = toward(rate_h, self.forward.direction());
        (
            self.inverse.slope_toward(dir_u),
            self.forward.slope_toward(dir_h),
        )
    }

    /// As [`Operators::slopes`], at the end of `e`, an evaluation from this
    /// state.
    pub(super) fn slopes_at(&self, e: &Evaluation, series: bool, d: RealInputs) -> (f64, f64) {
        let rate_h = if series { d.u_d } else { d.h };
        let dir_u = toward(d.u_d, e.inverse.dir);
        let dir_h = toward(rate_h, e.forward.dir);
        (
            self.inverse.slope_at(&e.inverse, dir_u),
            self.forward.slope_at(&e.forward, dir_h),
        )
    }
}
