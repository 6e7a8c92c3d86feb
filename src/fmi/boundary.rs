//! The checks every exported function makes before it calls its one method:
//! panics caught, the component pointer checked, the call state checked
//! against the table, argument pointers turned into slices.

use super::instance::{Instance, Outcome};
use super::state_machine::{allowed, Call, State};
use super::types::*;
use std::any::Any;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// The text of a panic payload.
pub fn panic_text(payload: &(dyn Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".to_string()
    }
}

impl Instance {
    /// Logs the failure of `call`. The standard's fmi2Error leaves the
    /// instance in state `error`, from which fmi2Reset, fmi2SetFMUstate,
    /// fmi2Get* and fmi2FreeInstance remain possible.
    pub fn fail(&mut self, call: Call, message: &str) -> fmi2Status {
        self.logger.error(&format!("{}: {message}", call.name()));
        if self.state != State::Fatal {
            self.state = State::Error;
        }
        fmi2Error
    }
}

/// Runs `method` on the instance behind `c` if `call` is legal in its state.
///
/// # Safety
/// `c` is NULL or a pointer returned by `fmi2Instantiate` and not yet freed.
pub unsafe fn run(
    c: fmi2Component,
    call: Call,
    method: impl FnOnce(&mut Instance) -> Outcome,
) -> fmi2Status {
    if c.is_null() {
        // No instance, so no logger to tell.
        return fmi2Error;
    }
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: the caller guarantees c is a live instance.
        let inst = unsafe { &mut *(c as *mut Instance) };
        inst.logger.call(call.name());
        if !allowed(call, inst.state) {
            let msg = format!("illegal call in state {}", inst.state);
            return inst.fail(call, &msg);
        }
        match method(inst) {
            Ok(status) => status.code(),
            Err(msg) => inst.fail(call, &msg),
        }
    }));
    result.unwrap_or_else(|payload| {
        let text = panic_text(payload.as_ref());
        // The instance's memory is intact after an unwind (methods commit only
        // after every fallible step), so it can still log and be recovered.
        let logged = catch_unwind(AssertUnwindSafe(|| {
            // SAFETY: as above; the borrow inside the first closure has ended.
            let inst = unsafe { &mut *(c as *mut Instance) };
            inst.fail(call, &format!("internal error (panic): {text}"));
        }));
        drop(logged);
        fmi2Error
    })
}

/// `n` elements at `ptr`; NULL is accepted only for `n == 0`.
///
/// # Safety
/// A non-NULL `ptr` points to `n` valid elements.
pub unsafe fn slice<'a, T>(ptr: *const T, n: usize, what: &str) -> Result<&'a [T], String> {
    if n == 0 {
        return Ok(&[]);
    }
    if ptr.is_null() {
        return Err(format!("{what} is NULL"));
    }
    if n.checked_mul(std::mem::size_of::<T>())
        .is_none_or(|b| b > isize::MAX as usize)
    {
        return Err(format!("{what}: length {n} is too large"));
    }
    // SAFETY: non-NULL, length checked, validity promised by the caller.
    Ok(unsafe { std::slice::from_raw_parts(ptr, n) })
}

/// Mutable counterpart of [`slice`].
///
/// # Safety
/// As [`slice`], and nothing else refers to the elements during the call.
pub unsafe fn slice_mut<'a, T>(ptr: *mut T, n: usize, what: &str) -> Result<&'a mut [T], String> {
    if n == 0 {
        return Ok(&mut []);
    }
    if ptr.is_null() {
        return Err(format!("{what} is NULL"));
    }
    if n.checked_mul(std::mem::size_of::<T>())
        .is_none_or(|b| b > isize::MAX as usize)
    {
        return Err(format!("{what}: length {n} is too large"));
    }
    // SAFETY: as in `slice`.
    Ok(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
}

/// A single out-parameter.
///
/// # Safety
/// A non-NULL `ptr` is valid for writes.
pub unsafe fn out<'a, T>(ptr: *mut T, what: &str) -> Result<&'a mut T, String> {
    // SAFETY: validity promised by the caller.
    unsafe { ptr.as_mut() }.ok_or_else(|| format!("{what} is NULL"))
}
