//! Getting and setting variables by value reference. Every variable of the
//! model description is matched by name (the generated enums), so a variable
//! added there does not compile until it is handled here.
//!
//! Setting is all or nothing: a call with one bad value changes nothing, and
//! parameters that depend on each other (alpha, Ms, a) can change together in
//! one call.

use super::interface::{
    items, name_of, Boolean, BooleanParameter, Causality, Enumeration, EnumerationParameter, Real,
    RealIndependent, RealInput, RealOutput, RealParameter,
};
use super::lifecycle::{settable, NotSettable, State};
use super::simulation::{model_of, CurveChoice, Inputs, Simulation};
use ja_physics::{check_field_limit, check_tolerance};

/// The message for a value reference that is not a variable of the type a
/// function accesses (`accessed_as`, in the words of the ABI).
pub fn not_of_type(vr: u32, accessed_as: &str) -> String {
    match name_of(vr) {
        Some(name) => format!("value reference {vr} ({name}) is not a {accessed_as} variable"),
        None => format!("unknown value reference {vr}"),
    }
}

/// The message for any value reference of a type the FMU has no variables of
/// (`ty` in the words of the ABI: String, Float32, ...).
pub fn none_of_type(vr: u32, ty: &str) -> String {
    match name_of(vr) {
        Some(name) => {
            format!("value reference {vr} ({name}) is not a {ty} variable (the FMU has none)")
        }
        None => format!("unknown value reference {vr} (the FMU has no {ty} variables)"),
    }
}

fn check_settable(
    name: &str,
    settability: Result<(), NotSettable>,
    state: State,
) -> Result<(), String> {
    settability.map_err(|why| match why {
        NotSettable::Causality(Causality::Independent) => {
            format!("{name} is the independent variable and cannot be set")
        }
        NotSettable::Causality(_) => format!("{name} is an output and cannot be set"),
        NotSettable::Fixed => format!(
            "{name} is a fixed parameter: it can only be set before the end of initialization"
        ),
        NotSettable::State => format!("{name} cannot be set in state {state:?}"),
    })
}

fn set_input(inputs: &mut Inputs, input: RealInput, x: f64) {
    match input {
        RealInput::UD => inputs.u_d = x,
        RealInput::H => inputs.h = x,
    }
}

impl Simulation {
    /// `values[i]` = the variable `refs[i]`, in order up to the first error.
    pub fn get_reals(
        &mut self,
        refs: &[u32],
        values: &mut [f64],
        accessed_as: &str,
    ) -> Result<(), String> {
        // What a master does every step: the outputs after a step, read off
        // the committed state. Anything else takes the general path from the
        // start (reading is free of side effects, so the results are the same).
        if let Some(ops) = self.settled_operators() {
            let outputs_only = refs.iter().zip(values.iter_mut()).all(|(&r, v)| {
                *v = match Real::from_vr(r) {
                    Some(Real::Output(RealOutput::V)) => ops.inverse.v(),
                    Some(Real::Output(RealOutput::M)) => ops.forward.m(),
                    _ => return false,
                };
                true
            });
            if outputs_only {
                return Ok(());
            }
        }
        self.get_reals_one_by_one(refs, values, accessed_as)
    }

    #[inline(never)]
    #[cold]
    fn get_reals_one_by_one(
        &mut self,
        refs: &[u32],
        values: &mut [f64],
        accessed_as: &str,
    ) -> Result<(), String> {
        for (&r, v) in refs.iter().zip(values.iter_mut()) {
            *v = self.get_real(r, accessed_as)?;
        }
        Ok(())
    }

    pub fn get_real(&mut self, r: u32, accessed_as: &str) -> Result<f64, String> {
        let p = &self.model.params;
        let var = Real::from_vr(r).ok_or_else(|| not_of_type(r, accessed_as))?;
        Ok(match var {
            Real::Independent(RealIndependent::Time) => self.time,
            Real::Input(RealInput::UD) => self.inputs.u_d,
            Real::Input(RealInput::H) => self.inputs.h,
            Real::Output(RealOutput::V) => match self.settled_operators() {
                Some(ops) => ops.inverse.v(),
                None => self.evaluation()?.inverse.v,
            },
            Real::Output(RealOutput::M) => match self.settled_operators() {
                Some(ops) => ops.forward.m(),
                None => self.evaluation()?.forward.m,
            },
            Real::Parameter(RealParameter::Ms) => p.ms(),
            Real::Parameter(RealParameter::A) => p.a(),
            Real::Parameter(RealParameter::Alpha) => p.alpha(),
            Real::Parameter(RealParameter::K) => p.k(),
            Real::Parameter(RealParameter::C) => p.c(),
            Real::Parameter(RealParameter::VMax) => self.v_max,
            Real::Parameter(RealParameter::Tolerance) => self.tolerance,
            Real::Parameter(RealParameter::KAn) => self.anisotropy.k_an,
            Real::Parameter(RealParameter::Psi) => self.anisotropy.psi,
            Real::Parameter(RealParameter::T) => self.anisotropy.t,
        })
    }

    pub fn set_reals(
        &mut self,
        refs: &[u32],
        values: &[f64],
        state: State,
        accessed_as: &str,
    ) -> Result<(), String> {
        // What a master does every step: finite inputs only. Anything else
        // (parameters, errors) takes the general path, which checks again
        // from the start, so its results and messages are the same. Inputs
        // are settable in a state or not whatever the input, so the state is
        // checked once.
        let input = Real::Input(RealInput::UD);
        if settable(input.causality(), input.variability(), state).is_ok() {
            let mut inputs = self.inputs;
            let all_inputs = refs.iter().zip(values).all(|(&r, &x)| {
                let Some(Real::Input(input)) = Real::from_vr(r) else {
                    return false;
                };
                set_input(&mut inputs, input, x);
                x.is_finite()
            });
            if all_inputs {
                self.inputs = inputs;
                self.invalidate();
                return Ok(());
            }
        }
        self.set_reals_checked(refs, values, state, accessed_as)
    }

    /// Every value checked in order; all or nothing. Out of line: the step's
    /// path above should not pay for its frame.
    #[inline(never)]
    #[cold]
    fn set_reals_checked(
        &mut self,
        refs: &[u32],
        values: &[f64],
        state: State,
        accessed_as: &str,
    ) -> Result<(), String> {
        let mut raw = self.model.params.raw();
        let mut v_max = self.v_max;
        let mut tolerance = self.tolerance;
        let mut anisotropy = self.anisotropy;
        let mut inputs = self.inputs;
        let mut params_changed = false;
        for (&r, &x) in refs.iter().zip(values) {
            let var = Real::from_vr(r).ok_or_else(|| not_of_type(r, accessed_as))?;
            check_settable(
                var.name(),
                settable(var.causality(), var.variability(), state),
                state,
            )?;
            match var {
                Real::Input(input) => {
                    if !x.is_finite() {
                        return Err(format!("input {} = {x}: inputs must be finite", var.name()));
                    }
                    set_input(&mut inputs, input, x);
                }
                Real::Parameter(p) => {
                    params_changed = true;
                    match p {
                        RealParameter::Ms => raw.ms = x,
                        RealParameter::A => raw.a = x,
                        RealParameter::Alpha => raw.alpha = x,
                        RealParameter::K => raw.k = x,
                        RealParameter::C => raw.c = x,
                        RealParameter::VMax => v_max = x,
                        RealParameter::Tolerance => tolerance = x,
                        RealParameter::KAn => anisotropy.k_an = x,
                        RealParameter::Psi => anisotropy.psi = x,
                        RealParameter::T => anisotropy.t = x,
                    }
                }
                // Refused by the settability check above.
                Real::Output(_) | Real::Independent(_) => {
                    return Err(format!("{} cannot be set", var.name()))
                }
            }
        }
        if params_changed {
            let model = model_of(raw, self.choice, anisotropy)?;
            check_field_limit(v_max).map_err(|e| e.to_string())?;
            check_tolerance(tolerance).map_err(|e| e.to_string())?;
            self.tolerance = tolerance;
            self.anisotropy = anisotropy;
            let tol = self.integration_tolerance();
            if let Some(ops) = &mut self.committed {
                ops.inverse.set_tolerance(tol);
                ops.forward.set_tolerance(tol);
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

    pub fn get_enumeration(&self, r: u32, accessed_as: &str) -> Result<i32, String> {
        match Enumeration::from_vr(r).ok_or_else(|| not_of_type(r, accessed_as))? {
            Enumeration::Parameter(EnumerationParameter::Anhysteretic) => Ok(self.choice.item()),
        }
    }

    pub fn set_enumerations(
        &mut self,
        refs: &[u32],
        values: &[i64],
        state: State,
        accessed_as: &str,
    ) -> Result<(), String> {
        let mut choice = self.choice;
        for (&r, &x) in refs.iter().zip(values) {
            let var = Enumeration::from_vr(r).ok_or_else(|| not_of_type(r, accessed_as))?;
            check_settable(
                var.name(),
                settable(var.causality(), var.variability(), state),
                state,
            )?;
            match var {
                Enumeration::Parameter(EnumerationParameter::Anhysteretic) => {
                    choice = i32::try_from(x)
                        .ok()
                        .and_then(CurveChoice::of_item)
                        .ok_or_else(|| {
                            format!(
                                "{} = {x}: must be {} (Ising), {} (Langevin) or {} (Anisotropic)",
                                var.name(),
                                items::ANHYSTERETIC_ISING,
                                items::ANHYSTERETIC_LANGEVIN,
                                items::ANHYSTERETIC_ANISOTROPIC
                            )
                        })?;
                }
            }
        }
        let model = model_of(self.model.params.raw(), choice, self.anisotropy)
            .map_err(|e| format!("anhysteretic = {choice:?}: {e}"))?;
        self.model = model;
        self.choice = choice;
        self.invalidate();
        Ok(())
    }

    pub fn get_boolean(&self, r: u32) -> Result<bool, String> {
        match Boolean::from_vr(r).ok_or_else(|| not_of_type(r, "Boolean"))? {
            Boolean::Parameter(BooleanParameter::Series) => Ok(self.series),
        }
    }

    pub fn set_booleans(
        &mut self,
        refs: &[u32],
        values: &[bool],
        state: State,
    ) -> Result<(), String> {
        let mut series = self.series;
        for (&r, &x) in refs.iter().zip(values) {
            let var = Boolean::from_vr(r).ok_or_else(|| not_of_type(r, "Boolean"))?;
            check_settable(
                var.name(),
                settable(var.causality(), var.variability(), state),
                state,
            )?;
            match var {
                Boolean::Parameter(BooleanParameter::Series) => series = x,
            }
        }
        self.series = series;
        self.invalidate();
        Ok(())
    }
}
