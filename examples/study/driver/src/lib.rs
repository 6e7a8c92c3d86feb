//! The study's native driver (Python module `ja_study_driver`): whole
//! simulations of the packaged FMU's compensated chain through the FMU's FMI
//! 2.0 C ABI, a batch per call.
//!
//!     chain = Chain(library_path, guid, resource_uri)
//!     dostep_ns, dosteps = chain.run(step, inputs, amp_limit, amp_slew,
//!                                    wiring, compensator, actuator,
//!                                    v, H, u, saturated, profile=False)
//!
//! The caller (examples/study/simulate.py) reads the value references and
//! types from the FMU's model description and computes the inputs; this
//! module knows no variable by name. `wiring` is (compensator input,
//! compensator output, actuator input, actuator output); `compensator` and
//! `actuator` are (real_vr, real, integer_vr, integer, boolean_vr, boolean):
//! the variables set in initialization mode and their values, one row per
//! simulation. Arrays are buffers (numpy): float64, int32 for integers and
//! booleans, int64 for `saturated`; per simulation and step, row-major.
//!
//! A failing FMI status raises FmuError with the FMU's log messages; a library
//! that cannot be loaded or is not FMI 2.0 raises LibraryError; arrays of the
//! wrong sizes raise ValueError. After a failure the chain's instances are
//! freed and the next run makes new ones. The GIL is released while the FMU
//! runs.

mod capture;
mod chain;
mod library;

use pyo3::buffer::{Element, PyBuffer};
use pyo3::create_exception;
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use std::sync::Arc;
use std::time::Instant;

create_exception!(
    ja_study_driver,
    FmuError,
    PyRuntimeError,
    "An FMI call returned a failing status; the text has the FMU's messages."
);
create_exception!(
    ja_study_driver,
    LibraryError,
    PyOSError,
    "The FMU's library cannot be loaded, lacks a function or is not FMI 2.0."
);

fn py_err(f: library::Failure) -> PyErr {
    match f {
        library::Failure::Library(t) => LibraryError::new_err(t),
        library::Failure::Call(t) => FmuError::new_err(t),
    }
}

/// (real_vr, real, integer_vr, integer, boolean_vr, boolean)
type SettingsArg = (
    Vec<u32>,
    PyBuffer<f64>,
    Vec<u32>,
    PyBuffer<i32>,
    Vec<u32>,
    PyBuffer<i32>,
);

fn read<T: Element + Copy>(py: Python<'_>, b: &PyBuffer<T>) -> PyResult<Vec<T>> {
    b.to_vec(py)
}

fn settings(py: Python<'_>, a: &SettingsArg) -> PyResult<chain::Settings> {
    Ok(chain::Settings {
        real_vr: a.0.clone(),
        real: read(py, &a.1)?,
        integer_vr: a.2.clone(),
        integer: read(py, &a.3)?,
        boolean_vr: a.4.clone(),
        boolean: read(py, &a.5)?,
    })
}

fn write<T: Element + Copy>(
    py: Python<'_>,
    b: &PyBuffer<T>,
    data: &[T],
    what: &str,
) -> PyResult<()> {
    if b.readonly() {
        return Err(PyValueError::new_err(format!(
            "{what}: the buffer is read-only"
        )));
    }
    if b.item_count() != data.len() {
        return Err(PyValueError::new_err(format!(
            "{what}: {} items, the batch has {}",
            b.item_count(),
            data.len()
        )));
    }
    b.copy_from_slice(py, data)
}

/// Two FMU instances, compensator and actuator, of one library; not shared
/// between threads (each thread makes its own).
#[pyclass(unsendable, module = "ja_study_driver")]
struct Chain {
    inner: chain::Chain,
}

#[pymethods]
impl Chain {
    #[new]
    fn new(py: Python<'_>, library: &str, guid: &str, resource_uri: &str) -> PyResult<Chain> {
        let lib = py
            .detach(|| library::Library::load(library))
            .map_err(py_err)?;
        let inner = chain::Chain::new(Arc::new(lib), guid, resource_uri).map_err(py_err)?;
        Ok(Chain { inner })
    }

    /// The path of the loaded library.
    #[getter]
    fn library(&self) -> String {
        self.inner.library().path().to_owned()
    }

    /// Whether the chain holds live instances (made by the first run, freed
    /// after a failure).
    #[getter]
    fn has_instances(&self) -> bool {
        self.inner.has_instances()
    }

    /// Runs a batch of simulations; returns (nanoseconds inside fmi2DoStep,
    /// number of fmi2DoStep calls), both 0 unless profile.
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (step, inputs, amp_limit, amp_slew, wiring, compensator, actuator, v, h, u, saturated, profile = false))]
    fn run(
        &mut self,
        py: Python<'_>,
        step: PyBuffer<f64>,
        inputs: PyBuffer<f64>,
        amp_limit: PyBuffer<f64>,
        amp_slew: PyBuffer<f64>,
        wiring: (u32, u32, u32, u32),
        compensator: SettingsArg,
        actuator: SettingsArg,
        v: PyBuffer<f64>,
        h: PyBuffer<f64>,
        u: PyBuffer<f64>,
        saturated: PyBuffer<i64>,
        profile: bool,
    ) -> PyResult<(u64, u64)> {
        let step = read(py, &step)?;
        let sims = step.len();
        let input = read(py, &inputs)?;
        if sims == 0 {
            return Ok((0, 0));
        }
        if input.len() % sims != 0 {
            return Err(PyValueError::new_err(format!(
                "inputs: {} values are not a whole number of steps for {sims} simulations",
                input.len()
            )));
        }
        let batch = chain::Batch {
            sims,
            steps: input.len() / sims,
            step,
            input,
            amp_limit: read(py, &amp_limit)?,
            amp_slew: read(py, &amp_slew)?,
            compensator: settings(py, &compensator)?,
            actuator: settings(py, &actuator)?,
            wiring: chain::Wiring {
                comp_in: wiring.0,
                comp_out: wiring.1,
                act_in: wiring.2,
                act_out: wiring.3,
            },
        };
        for (what, n) in [
            ("amp_limit", batch.amp_limit.len()),
            ("amp_slew", batch.amp_slew.len()),
        ] {
            if n != sims {
                return Err(PyValueError::new_err(format!(
                    "{what}: {n} values for {sims} simulations"
                )));
            }
        }
        if let Some(bad) = batch.step.iter().find(|h| !(h.is_finite() && **h > 0.0)) {
            return Err(PyValueError::new_err(format!(
                "step: {bad} is not a positive step size"
            )));
        }
        batch
            .compensator
            .check(sims, "compensator")
            .and_then(|_| batch.actuator.check(sims, "actuator"))
            .map_err(PyValueError::new_err)?;
        let inner = &mut self.inner;
        let out = py.detach(|| inner.run(&batch, profile)).map_err(py_err)?;
        write(py, &v, &out.v, "v")?;
        write(py, &h, &out.h, "H")?;
        write(py, &u, &out.u, "u")?;
        write(py, &saturated, &out.saturated, "saturated")?;
        Ok((out.dostep_ns, out.dosteps))
    }
}

/// Nanoseconds one timed window around nothing takes (the profiler's own cost
/// per timed fmi2DoStep), the mean of `samples`.
#[pyfunction]
#[pyo3(signature = (samples = 100_000))]
fn timer_overhead_ns(samples: u32) -> f64 {
    let mut ns = 0u64;
    for _ in 0..samples {
        let t0 = Instant::now();
        ns += t0.elapsed().as_nanos() as u64;
    }
    ns as f64 / samples.max(1) as f64
}

#[pymodule]
fn ja_study_driver(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let captures = capture::install();
    m.add("captures_fmu_log", captures)?;
    m.add("FmuError", m.py().get_type::<FmuError>())?;
    m.add("LibraryError", m.py().get_type::<LibraryError>())?;
    m.add_class::<Chain>()?;
    m.add_function(wrap_pyfunction!(timer_overhead_ns, m)?)?;
    Ok(())
}
