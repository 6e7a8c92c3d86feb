//! Getting and setting variables by value reference, and the input
//! derivatives: each variable goes to the part of the simulation that holds
//! it. Every variable of the model description is matched by name (the
//! generated enums), so a variable added there does not compile until the
//! part that holds it handles it.
//!
//! Setting is all or nothing: a call with one bad value changes nothing, and
//! parameters that depend on each other (alpha, Ms, a) can change together in
//! one call.

use super::interface::{
    name_of, Boolean, Causality, Enumeration, Real, RealIndependent, RealInput, Variability,
};
use super::lifecycle::{settable, NotSettable, State};
use super::simulation::Simulation;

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

impl Simulation {
    /// `values[i]` = the variable `refs[i]`, in order up to the first error.
    /// Inline, as [`Simulation::set_reals`]: the outputs of every step.
    #[inline(always)]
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
                let Some(Real::Output(output)) = Real::from_vr(r) else {
                    return false;
                };
                *v = ops.output(output);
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
        let var = Real::from_vr(r).ok_or_else(|| not_of_type(r, accessed_as))?;
        match var {
            Real::Independent(RealIndependent::Time) => Ok(self.experiment.time()),
            Real::Input(input) => Ok(self.inputs.values().get(input)),
            Real::Output(output) => self.output(output),
            Real::Parameter(p) => Ok(self.parameters.real(p)),
        }
    }

    /// Inline into each ABI's SetReal, with [`super::instance::Instance::set_reals`]:
    /// a master calls it every step.
    #[inline(always)]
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
            let mut inputs = self.inputs.values();
            let all_inputs = refs.iter().zip(values).all(|(&r, &x)| {
                let Some(Real::Input(input)) = Real::from_vr(r) else {
                    return false;
                };
                inputs.set(input, x);
                x.is_finite()
            });
            if all_inputs {
                self.inputs.set_values(inputs);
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
        let mut parameters = self.parameters.values();
        let mut inputs = self.inputs.values();
        let mut parameters_changed = false;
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
                    inputs.set(input, x);
                }
                Real::Parameter(p) => {
                    parameters_changed = true;
                    parameters.set_real(p, x);
                }
                // Refused by the settability check above.
                Real::Output(_) | Real::Independent(_) => {
                    return Err(format!("{} cannot be set", var.name()))
                }
            }
        }
        if parameters_changed {
            let parameters = self.parameters.with(parameters)?;
            self.memory.retune(&self.parameters, &parameters)?;
            self.parameters = parameters;
        }
        self.inputs.set_values(inputs);
        self.invalidate();
        Ok(())
    }

    pub fn get_enumeration(&self, r: u32, accessed_as: &str) -> Result<i32, String> {
        match Enumeration::from_vr(r).ok_or_else(|| not_of_type(r, accessed_as))? {
            Enumeration::Parameter(p) => Ok(self.parameters.enumeration(p)),
        }
    }

    pub fn set_enumerations(
        &mut self,
        refs: &[u32],
        values: &[i64],
        state: State,
        accessed_as: &str,
    ) -> Result<(), String> {
        let mut parameters = self.parameters.values();
        let mut set = vec![];
        for (&r, &x) in refs.iter().zip(values) {
            let var = Enumeration::from_vr(r).ok_or_else(|| not_of_type(r, accessed_as))?;
            check_settable(
                var.name(),
                settable(var.causality(), var.variability(), state),
                state,
            )?;
            match var {
                Enumeration::Parameter(p) => parameters.set_enumeration(p, x)?,
            }
            set.push(format!("{} = {x}", var.name()));
        }
        // A message that names the curve as the one chosen (the values set
        // are checked with the other parameters as a whole).
        let named = |e: String| match set.as_slice() {
            [one] if one.starts_with("anhysteretic") => {
                format!("anhysteretic = {:?}: {e}", parameters.curve_choice())
            }
            _ => format!("{}: {e}", set.join(", ")),
        };
        let parameters = self.parameters.with(parameters).map_err(named)?;
        self.memory.retune(&self.parameters, &parameters)?;
        self.parameters = parameters;
        self.invalidate();
        Ok(())
    }

    pub fn get_boolean(&self, r: u32) -> Result<bool, String> {
        match Boolean::from_vr(r).ok_or_else(|| not_of_type(r, "Boolean"))? {
            Boolean::Parameter(p) => Ok(self.parameters.boolean(p)),
        }
    }

    pub fn set_booleans(
        &mut self,
        refs: &[u32],
        values: &[bool],
        state: State,
    ) -> Result<(), String> {
        let mut parameters = self.parameters.values();
        for (&r, &x) in refs.iter().zip(values) {
            let var = Boolean::from_vr(r).ok_or_else(|| not_of_type(r, "Boolean"))?;
            check_settable(
                var.name(),
                settable(var.causality(), var.variability(), state),
                state,
            )?;
            match var {
                Boolean::Parameter(p) => parameters.set_boolean(p, x),
            }
        }
        let parameters = self.parameters.with(parameters)?;
        self.memory.retune(&self.parameters, &parameters)?;
        self.parameters = parameters;
        self.invalidate();
        Ok(())
    }

    /// Slopes of the inputs over the next step (fmi2SetRealInputDerivatives):
    /// the inputs move linearly, so only order 1 (canInterpolateInputs).
    pub fn set_input_derivatives(
        &mut self,
        refs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> Result<(), String> {
        let mut d = self.inputs.derivatives();
        for ((&r, &order), &x) in refs.iter().zip(orders).zip(values) {
            let var = Real::from_vr(r).ok_or_else(|| not_of_type(r, "Real"))?;
            let Real::Input(input) = var else {
                return Err(format!("{} is not a Real input", var.name()));
            };
            if var.variability() != Variability::Continuous {
                return Err(format!(
                    "{} is a discrete input (a measurement at the communication point): it has \
                     no derivative",
                    var.name()
                ));
            }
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
            d.set(input, x);
        }
        self.inputs.set_derivatives(d);
        Ok(())
    }
}
