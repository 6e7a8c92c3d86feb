//! What every exported function of either ABI does before it calls its one
//! method on the instance: panics caught, the instance pointer checked, the
//! call checked against the ABI's table for the current state, and argument
//! pointers turned into slices and strings.

use crate::fmu::{Instance, Outcome, State, Status};
use std::any::Any;
use std::ffi::CStr;
use std::os::raw::{c_char, c_void};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// A set of the core's states: where a row of an ABI's call table allows its
/// functions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct States(u16);

impl States {
    pub const NONE: States = States(0);

    /// The set of `state` alone.
    pub const fn of(state: State) -> States {
        States(1 << state as u16)
    }

    /// This set and `other` together.
    pub const fn or(self, other: States) -> States {
        States(self.0 | other.0)
    }

    pub const fn contains(self, state: State) -> bool {
        self.0 & States::of(state).0 != 0
    }
}

/// A function of an ABI in its call table: its name and its row, the
/// functions allowed in the same states.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Entry<Row> {
    pub name: &'static str,
    pub row: Row,
}

impl<Row> Entry<Row> {
    pub const fn new(name: &'static str, row: Row) -> Entry<Row> {
        Entry { name, row }
    }
}

/// A function of an ABI that acts on an instance, and the ABI's call table in
/// the one shape both ABIs fill (`crate::fmi2::calls`, `crate::fmi3::calls`):
/// each function's [`Entry`], the [`States`] each row allows, and each state's
/// name in the ABI's standard. [`run`] checks every call against it with
/// [`allowed`].
pub trait Call: Copy {
    /// The rows of the ABI's table.
    type Row: Copy;
    type Status: Copy;
    /// The status of a call that failed.
    const ERROR: Self::Status;
    fn entry(self) -> Entry<Self::Row>;
    /// The states in which the functions of `row` may be called.
    fn allowed_states(row: Self::Row) -> States;
    /// The state's name in this ABI's standard, for messages.
    fn state_name(state: State) -> &'static str;
    fn status(status: Status) -> Self::Status;

    fn name(self) -> &'static str {
        self.entry().name
    }
}

/// Whether `call` is legal in `state`.
pub fn allowed<C: Call>(call: C, state: State) -> bool {
    C::allowed_states(call.entry().row).contains(state)
}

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

/// Runs `method` on the instance behind `c` if `call` is legal in its state.
///
/// # Safety
/// `c` is NULL or a pointer to an instance returned by this ABI's instantiate
/// function and not yet freed.
pub unsafe fn run<C: Call>(
    c: *mut c_void,
    call: C,
    method: impl FnOnce(&mut Instance) -> Outcome,
) -> C::Status {
    if c.is_null() {
        // No instance, so no logger to tell.
        return C::ERROR;
    }
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: the caller guarantees c is a live instance.
        let inst = unsafe { &mut *(c as *mut Instance) };
        inst.function = call.name();
        inst.log.call(call.name());
        if !allowed(call, inst.state) {
            let msg = format!("illegal call in state {}", C::state_name(inst.state));
            inst.fail(&msg);
            return C::ERROR;
        }
        match method(inst) {
            Ok(status) => C::status(status),
            Err(msg) => {
                inst.fail(&msg);
                C::ERROR
            }
        }
    }));
    result.unwrap_or_else(|payload| {
        let text = panic_text(payload.as_ref());
        // The instance's memory is intact after an unwind (methods commit only
        // after every fallible step), so it can still log and be recovered.
        let logged = catch_unwind(AssertUnwindSafe(|| {
            // SAFETY: as above; the borrow inside the first closure has ended.
            let inst = unsafe { &mut *(c as *mut Instance) };
            inst.fail(&format!("internal error (panic): {text}"));
        }));
        drop(logged);
        C::ERROR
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
    check_array(ptr.is_null(), n, std::mem::size_of::<T>(), what)?;
    // SAFETY: non-NULL, length checked, validity promised by the caller.
    Ok(unsafe { std::slice::from_raw_parts(ptr, n) })
}

/// Mutable counterpart of [`slice()`].
///
/// # Safety
/// As [`slice()`], and nothing else refers to the elements during the call.
pub unsafe fn slice_mut<'a, T>(ptr: *mut T, n: usize, what: &str) -> Result<&'a mut [T], String> {
    if n == 0 {
        return Ok(&mut []);
    }
    check_array(ptr.is_null(), n, std::mem::size_of::<T>(), what)?;
    // SAFETY: as in `slice`.
    Ok(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
}

fn check_array(null: bool, n: usize, size: usize, what: &str) -> Result<(), String> {
    if null {
        return Err(format!("{what} is NULL"));
    }
    if n.checked_mul(size).is_none_or(|b| b > isize::MAX as usize) {
        return Err(format!("{what}: length {n} is too large"));
    }
    Ok(())
}

/// A single out-parameter.
///
/// # Safety
/// A non-NULL `ptr` is valid for writes.
pub unsafe fn out<'a, T>(ptr: *mut T, what: &str) -> Result<&'a mut T, String> {
    // SAFETY: validity promised by the caller.
    unsafe { ptr.as_mut() }.ok_or_else(|| format!("{what} is NULL"))
}

/// A NUL-terminated UTF-8 string argument.
///
/// # Safety
/// `p` is NULL or a NUL-terminated string.
pub unsafe fn text<'a>(p: *const c_char, what: &str) -> Result<&'a str, String> {
    if p.is_null() {
        return Err(format!("{what} is NULL"));
    }
    // SAFETY: non-NULL and NUL-terminated by the caller's promise.
    unsafe { CStr::from_ptr(p) }
        .to_str()
        .map_err(|_| format!("{what} is not UTF-8"))
}

/// The names of a string array argument (log categories).
///
/// # Safety
/// `ptrs` is NULL or points to `n` pointers, each NULL or a NUL-terminated string.
pub unsafe fn texts<'a>(
    ptrs: *const *const c_char,
    n: usize,
    what: &str,
) -> Result<Vec<&'a str>, String> {
    let ptrs = unsafe { slice(ptrs, n, what)? };
    let mut names = Vec::with_capacity(ptrs.len());
    for (i, &p) in ptrs.iter().enumerate() {
        names.push(unsafe { text(p, &format!("{what}[{i}]"))? });
    }
    Ok(names)
}
