//! The compensated chain: u_d -> compensator -> [amplifier] -> actuator, one
//! communication step at a time, for a batch of simulations.
//!
//! The calls are FMPy's in the study's Python driver (examples/study/
//! simulate.py), in the same order with the same numbers, so that the results
//! are the same bit for bit: per step, the compensator's input at the step's
//! start (fmi2SetReal) and the derivative that takes it linearly to the new
//! value (fmi2SetRealInputDerivatives, order 1), fmi2DoStep, fmi2GetReal of its
//! output; the amplifier (magnitude and slew-rate limit, in double precision as
//! the Python code writes it); the same for the actuator.

use crate::library::{Failure, Instance, Library};
use fmi_sys::fmi2 as ffi;
use std::ffi::CString;
use std::sync::Arc;
use std::time::Instant;

/// What one instance gets in initialization mode, per simulation: the values
/// of the Real, Integer (and Enumeration) and Boolean variables, set in that
/// order, one call per type (none for a type without variables).
pub struct Settings {
    pub real_vr: Vec<u32>,
    /// simulations x real_vr.len(), row-major
    pub real: Vec<f64>,
    pub integer_vr: Vec<u32>,
    pub integer: Vec<i32>,
    pub boolean_vr: Vec<u32>,
    pub boolean: Vec<i32>,
}

impl Settings {
    /// Checks the value arrays' sizes against the number of simulations.
    pub fn check(&self, sims: usize, who: &str) -> Result<(), String> {
        for (what, vr, n) in [
            ("real", self.real_vr.len(), self.real.len()),
            ("integer", self.integer_vr.len(), self.integer.len()),
            ("boolean", self.boolean_vr.len(), self.boolean.len()),
        ] {
            if vr * sims != n {
                return Err(format!(
                    "{who}: {n} {what} values for {vr} variables and {sims} simulations"
                ));
            }
        }
        Ok(())
    }
}

/// The chain's variables: the compensator's input and output, the actuator's
/// input and output.
#[derive(Clone, Copy)]
pub struct Wiring {
    pub comp_in: u32,
    pub comp_out: u32,
    pub act_in: u32,
    pub act_out: u32,
}

/// A batch of simulations of the same length.
pub struct Batch {
    pub sims: usize,
    pub steps: usize,
    /// communication step size, per simulation
    pub step: Vec<f64>,
    /// the compensator's input at the end of each step, sims x steps
    pub input: Vec<f64>,
    /// the amplifier's magnitude and slew-rate limits (inf: none), per simulation
    pub amp_limit: Vec<f64>,
    pub amp_slew: Vec<f64>,
    pub compensator: Settings,
    pub actuator: Settings,
    pub wiring: Wiring,
}

/// Per step and simulation (sims x steps): the compensator's output v, the
/// actuator's input H, its output u; per simulation the compensator steps that
/// returned fmi2Warning; with profiling, the time inside fmi2DoStep.
pub struct Outputs {
    pub v: Vec<f64>,
    pub h: Vec<f64>,
    pub u: Vec<f64>,
    pub saturated: Vec<i64>,
    pub dostep_ns: u64,
    pub dosteps: u64,
}

/// Two instances of one library, kept between simulations (fmi2Reset takes
/// them back to the state after fmi2Instantiate) and dropped after a failure.
pub struct Chain {
    lib: Arc<Library>,
    guid: CString,
    resources: CString,
    pair: Option<[Instance; 2]>,
}

const NAMES: [&str; 2] = ["compensator", "actuator"];

impl Chain {
    pub fn new(lib: Arc<Library>, guid: &str, resources: &str) -> Result<Chain, Failure> {
        let c = |s: &str, what: &str| {
            CString::new(s).map_err(|_| Failure::Call(format!("{what} {s:?} contains NUL")))
        };
        Ok(Chain {
            guid: c(guid, "GUID")?,
            resources: c(resources, "resource location")?,
            lib,
            pair: None,
        })
    }

    pub fn library(&self) -> &Library {
        &self.lib
    }

    /// Whether the chain holds two live instances (for the tests of reuse).
    pub fn has_instances(&self) -> bool {
        self.pair.is_some()
    }

    pub fn run(&mut self, b: &Batch, profile: bool) -> Result<Outputs, Failure> {
        let n = b.sims * b.steps;
        let mut out = Outputs {
            v: vec![0.0; n],
            h: vec![0.0; n],
            u: vec![0.0; n],
            saturated: vec![0; b.sims],
            dostep_ns: 0,
            dosteps: 0,
        };
        for s in 0..b.sims {
            let result = if profile {
                self.simulate::<true>(b, s, &mut out)
            } else {
                self.simulate::<false>(b, s, &mut out)
            };
            if let Err(e) = result {
                return Err(match e {
                    Failure::Call(t) => Failure::Call(format!("simulation {s} of the batch: {t}")),
                    other => other,
                });
            }
        }
        Ok(out)
    }

    /// The instances, instantiated or reset; taken out of self, so that a
    /// failure drops (frees) them.
    fn take_pair(&mut self) -> Result<[Instance; 2], Failure> {
        match self.pair.take() {
            Some(mut pair) => {
                for inst in pair.iter_mut() {
                    // SAFETY: a live instance of this library.
                    let st = unsafe { self.lib.api.fmi2Reset(inst.c) };
                    inst.check(st, || "fmi2Reset".to_owned())?;
                }
                Ok(pair)
            }
            None => {
                let comp = self
                    .lib
                    .instantiate(NAMES[0], &self.guid, &self.resources)?;
                let act = self
                    .lib
                    .instantiate(NAMES[1], &self.guid, &self.resources)?;
                Ok([comp, act])
            }
        }
    }

    fn simulate<const PROFILE: bool>(
        &mut self,
        b: &Batch,
        s: usize,
        out: &mut Outputs,
    ) -> Result<(), Failure> {
        crate::capture::clear();
        let [mut comp, mut act] = self.take_pair()?;
        let api = &self.lib.api;
        initialize(api, &mut comp, &b.compensator, s)?;
        initialize(api, &mut act, &b.actuator, s)?;

        let w = b.wiring;
        let step = b.step[s];
        let amp_limit = b.amp_limit[s];
        let amp_slew = b.amp_slew[s];
        let limited = amp_limit.is_finite() || amp_slew.is_finite();
        let dmax = amp_slew * step;
        let (cc, ca) = (comp.c, act.c);
        let order: ffi::fmi2Integer = 1;
        let row = s * b.steps..(s + 1) * b.steps;
        let input = &b.input[row.clone()];
        let (v, h, u) = (
            &mut out.v[row.clone()],
            &mut out.h[row.clone()],
            &mut out.u[row],
        );
        let (mut last_ud, mut last_h, mut amp_out, mut t) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        let mut saturated = 0i64;
        let mut ns = 0u64;
        let mut value: ffi::fmi2Real;
        let mut got: ffi::fmi2Real = 0.0;
        for i in 0..b.steps {
            let target = input[i];
            let at = |call: &'static str| move || format!("{call} at step {i} (t = {t})");
            // SAFETY (every call below): live instances of this library;
            // pointers to single values that outlive the call.
            value = last_ud;
            let st = unsafe { api.fmi2SetReal(cc, &w.comp_in, 1, &value) };
            comp.check(st, at("fmi2SetReal"))?;
            value = (target - last_ud) / step;
            let st = unsafe { api.fmi2SetRealInputDerivatives(cc, &w.comp_in, 1, &order, &value) };
            comp.check(st, at("fmi2SetRealInputDerivatives"))?;
            let st = if PROFILE {
                let t0 = Instant::now();
                let st = unsafe { api.fmi2DoStep(cc, t, step, 1) };
                ns += t0.elapsed().as_nanos() as u64;
                st
            } else {
                unsafe { api.fmi2DoStep(cc, t, step, 1) }
            };
            comp.check(st, at("fmi2DoStep"))?;
            saturated += (st == ffi::fmi2Status_fmi2Warning) as i64;
            let st = unsafe { api.fmi2GetReal(cc, &w.comp_out, 1, &mut got) };
            comp.check(st, at("fmi2GetReal"))?;
            let vi = got;
            last_ud = target;
            let hi = if limited {
                // magnitude and slew-rate limit, as the main job's Amplifier
                let mut d = vi - amp_out;
                d = if d > dmax {
                    dmax
                } else if d < -dmax {
                    -dmax
                } else {
                    d
                };
                amp_out += d;
                amp_out = if amp_out > amp_limit {
                    amp_limit
                } else if amp_out < -amp_limit {
                    -amp_limit
                } else {
                    amp_out
                };
                amp_out
            } else {
                vi
            };
            value = last_h;
            let st = unsafe { api.fmi2SetReal(ca, &w.act_in, 1, &value) };
            act.check(st, at("fmi2SetReal"))?;
            value = (hi - last_h) / step;
            let st = unsafe { api.fmi2SetRealInputDerivatives(ca, &w.act_in, 1, &order, &value) };
            act.check(st, at("fmi2SetRealInputDerivatives"))?;
            let st = if PROFILE {
                let t0 = Instant::now();
                let st = unsafe { api.fmi2DoStep(ca, t, step, 1) };
                ns += t0.elapsed().as_nanos() as u64;
                st
            } else {
                unsafe { api.fmi2DoStep(ca, t, step, 1) }
            };
            act.check(st, at("fmi2DoStep"))?;
            let st = unsafe { api.fmi2GetReal(ca, &w.act_out, 1, &mut got) };
            act.check(st, at("fmi2GetReal"))?;
            v[i] = vi;
            h[i] = hi;
            u[i] = got;
            last_h = hi;
            t += step;
        }
        for inst in [&mut comp, &mut act] {
            // SAFETY: a live instance of this library.
            let st = unsafe { api.fmi2Terminate(inst.c) };
            inst.check(st, || "fmi2Terminate".to_owned())?;
        }
        out.saturated[s] = saturated;
        if PROFILE {
            out.dostep_ns += ns;
            out.dosteps += 2 * b.steps as u64;
        }
        self.pair = Some([comp, act]);
        Ok(())
    }
}

/// fmi2SetupExperiment (start time 0, no tolerance, no stop time), initialization
/// mode, the settings of simulation s, and out of it: FMPy's calls.
fn initialize(
    api: &ffi::Fmi2Binding,
    inst: &mut Instance,
    set: &Settings,
    s: usize,
) -> Result<(), Failure> {
    let c = inst.c;
    // SAFETY (every call): a live instance; arrays of the lengths passed.
    let st = unsafe { api.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0) };
    inst.check(st, || "fmi2SetupExperiment".to_owned())?;
    let st = unsafe { api.fmi2EnterInitializationMode(c) };
    inst.check(st, || "fmi2EnterInitializationMode".to_owned())?;
    if !set.real_vr.is_empty() {
        let k = set.real_vr.len();
        let values = &set.real[s * k..(s + 1) * k];
        let st = unsafe { api.fmi2SetReal(c, set.real_vr.as_ptr(), k, values.as_ptr()) };
        inst.check(st, || "fmi2SetReal of the parameters".to_owned())?;
    }
    if !set.integer_vr.is_empty() {
        let k = set.integer_vr.len();
        let values = &set.integer[s * k..(s + 1) * k];
        let st = unsafe { api.fmi2SetInteger(c, set.integer_vr.as_ptr(), k, values.as_ptr()) };
        inst.check(st, || "fmi2SetInteger of the parameters".to_owned())?;
    }
    if !set.boolean_vr.is_empty() {
        let k = set.boolean_vr.len();
        let values = &set.boolean[s * k..(s + 1) * k];
        let st = unsafe { api.fmi2SetBoolean(c, set.boolean_vr.as_ptr(), k, values.as_ptr()) };
        inst.check(st, || "fmi2SetBoolean of the parameters".to_owned())?;
    }
    let st = unsafe { api.fmi2ExitInitializationMode(c) };
    inst.check(st, || "fmi2ExitInitializationMode".to_owned())?;
    Ok(())
}
