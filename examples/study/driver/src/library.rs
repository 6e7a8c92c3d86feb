//! The FMU's shared library, loaded through its FMI 2.0 C ABI, and its
//! instances.
//!
//! The function table is fmi-sys's (bindgen over the standard's headers,
//! libloading underneath). Every function the driver calls is checked at load,
//! so that a later call through the table cannot meet a missing symbol.

use crate::capture;
use fmi_sys::fmi2 as ffi;
use std::ffi::{c_void, CStr, CString};
use std::fmt;
use std::ptr;
use std::sync::Arc;

/// Why something failed: the library could not be used, or an FMI call
/// returned a failing status.
#[derive(Debug)]
pub enum Failure {
    /// The library cannot be loaded, lacks a function or is not FMI 2.0.
    Library(String),
    /// A call failed: its text, with the FMU's messages.
    Call(String),
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Failure::Library(t) | Failure::Call(t) => f.write_str(t),
        }
    }
}

/// The functions the driver calls, checked at load.
const FUNCTIONS: &[&str] = &[
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2GetReal",
    "fmi2SetRealInputDerivatives",
    "fmi2DoStep",
];

fn present(b: &ffi::Fmi2Binding, name: &str) -> bool {
    match name {
        "fmi2GetTypesPlatform" => b.fmi2GetTypesPlatform.is_ok(),
        "fmi2GetVersion" => b.fmi2GetVersion.is_ok(),
        "fmi2Instantiate" => b.fmi2Instantiate.is_ok(),
        "fmi2FreeInstance" => b.fmi2FreeInstance.is_ok(),
        "fmi2SetupExperiment" => b.fmi2SetupExperiment.is_ok(),
        "fmi2EnterInitializationMode" => b.fmi2EnterInitializationMode.is_ok(),
        "fmi2ExitInitializationMode" => b.fmi2ExitInitializationMode.is_ok(),
        "fmi2Terminate" => b.fmi2Terminate.is_ok(),
        "fmi2Reset" => b.fmi2Reset.is_ok(),
        "fmi2SetReal" => b.fmi2SetReal.is_ok(),
        "fmi2SetInteger" => b.fmi2SetInteger.is_ok(),
        "fmi2SetBoolean" => b.fmi2SetBoolean.is_ok(),
        "fmi2GetReal" => b.fmi2GetReal.is_ok(),
        "fmi2SetRealInputDerivatives" => b.fmi2SetRealInputDerivatives.is_ok(),
        "fmi2DoStep" => b.fmi2DoStep.is_ok(),
        _ => false,
    }
}

/// A loaded FMI 2.0 co-simulation library and the callbacks its instances get.
pub struct Library {
    path: String,
    pub(crate) api: ffi::Fmi2Binding,
    /// Boxed: instances keep its address.
    callbacks: Box<ffi::fmi2CallbackFunctions>,
}

// SAFETY: the function table and the library handle may be used from any
// thread; the callbacks are plain function pointers and a NULL environment.
unsafe impl Send for Library {}
unsafe impl Sync for Library {}

fn text(p: *const std::ffi::c_char) -> String {
    if p.is_null() {
        return "NULL".to_owned();
    }
    // SAFETY: a NUL-terminated string returned by the library, read at once.
    unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
}

impl Library {
    pub fn load(path: &str) -> Result<Library, Failure> {
        // SAFETY: loading runs the library's initializers; the library is the
        // FMU's, which any importer loads the same way.
        let api = unsafe { ffi::Fmi2Binding::new(path) }
            .map_err(|e| Failure::Library(format!("cannot load the FMU's library {path}: {e}")))?;
        let missing: Vec<&str> = FUNCTIONS
            .iter()
            .copied()
            .filter(|f| !present(&api, f))
            .collect();
        if !missing.is_empty() {
            return Err(Failure::Library(format!(
                "the library {path} lacks the FMI 2.0 function(s) {}",
                missing.join(", ")
            )));
        }
        // SAFETY: both return static strings (checked present above).
        let (platform, version) =
            unsafe { (text(api.fmi2GetTypesPlatform()), text(api.fmi2GetVersion())) };
        if platform != "default" || version != "2.0" {
            return Err(Failure::Library(format!(
                "the library {path} is FMI {version} with types platform {platform}: \
                 the driver needs FMI 2.0 with the default types"
            )));
        }
        let callbacks = Box::new(ffi::fmi2CallbackFunctions {
            logger: Some(ffi::logger::callback_logger_handler),
            allocateMemory: Some(calloc),
            freeMemory: Some(free),
            stepFinished: None,
            componentEnvironment: ptr::null_mut(),
        });
        Ok(Library {
            path: path.to_owned(),
            api,
            callbacks,
        })
    }

    pub fn path(&self) -> &str {
        &self.path
    }

    /// A co-simulation instance (fmi2Instantiate, not visible, no debug
    /// logging).
    pub fn instantiate(
        self: &Arc<Self>,
        name: &str,
        guid: &CString,
        resources: &CString,
    ) -> Result<Instance, Failure> {
        let name_c = CString::new(name)
            .map_err(|_| Failure::Call(format!("instance name {name:?} contains NUL")))?;
        capture::clear();
        // SAFETY: valid strings, and callbacks that outlive the instance (they
        // live in the library, which the instance keeps).
        let c = unsafe {
            self.api.fmi2Instantiate(
                name_c.as_ptr(),
                ffi::fmi2Type_fmi2CoSimulation,
                guid.as_ptr(),
                resources.as_ptr(),
                &*self.callbacks,
                0,
                0,
            )
        };
        if c.is_null() {
            return Err(Failure::Call(with_messages(format!(
                "fmi2Instantiate of instance '{name}' failed (returned NULL)"
            ))));
        }
        Ok(Instance {
            lib: Arc::clone(self),
            c,
            name: name.to_owned(),
            broken: false,
        })
    }
}

// The memory callbacks FMPy passes too (the C library's).
extern "C" {
    fn calloc(n: usize, size: usize) -> *mut c_void;
    fn free(p: *mut c_void);
}

/// The text and the FMU's messages since the last clear.
pub fn with_messages(text: String) -> String {
    let messages = capture::take();
    if messages.is_empty() {
        format!("{text}; the FMU logged nothing")
    } else {
        format!("{text}; the FMU logged: {}", messages.join(" | "))
    }
}

pub fn status_name(s: ffi::fmi2Status) -> &'static str {
    match s {
        ffi::fmi2Status_fmi2OK => "fmi2OK",
        ffi::fmi2Status_fmi2Warning => "fmi2Warning",
        ffi::fmi2Status_fmi2Discard => "fmi2Discard",
        ffi::fmi2Status_fmi2Error => "fmi2Error",
        ffi::fmi2Status_fmi2Fatal => "fmi2Fatal",
        ffi::fmi2Status_fmi2Pending => "fmi2Pending",
        _ => "an unknown status",
    }
}

/// An instance of the library. Freed on drop, except after fmi2Fatal (the
/// standard allows no further call then).
pub struct Instance {
    lib: Arc<Library>,
    pub(crate) c: ffi::fmi2Component,
    pub(crate) name: String,
    broken: bool,
}

// SAFETY: an FMI 2.0 instance may be called from any thread as long as the
// calls do not overlap; an Instance is owned by one Chain, whose methods take
// it by &mut, and the Python class holding the Chain is bound to one thread.
unsafe impl Send for Instance {}

impl Instance {
    /// Ok for fmi2OK and fmi2Warning (as FMPy), else the failure with the
    /// FMU's messages. `what` says where: the call and its context.
    #[inline(always)]
    pub fn check(
        &mut self,
        status: ffi::fmi2Status,
        what: impl FnOnce() -> String,
    ) -> Result<(), Failure> {
        if status <= ffi::fmi2Status_fmi2Warning {
            Ok(())
        } else {
            Err(self.failed(status, what()))
        }
    }

    #[cold]
    #[inline(never)]
    fn failed(&mut self, status: ffi::fmi2Status, what: String) -> Failure {
        if status == ffi::fmi2Status_fmi2Fatal {
            self.broken = true;
        }
        Failure::Call(with_messages(format!(
            "{what} of instance '{}' returned {} ({status})",
            self.name,
            status_name(status)
        )))
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        if !self.broken {
            // SAFETY: a live instance of this library, not used afterwards.
            unsafe { self.lib.api.fmi2FreeInstance(self.c) }
        }
    }
}
