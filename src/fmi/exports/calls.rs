//! The bodies of the FMI 2.0 C functions, one plain function per function
//! of the standard (`get_real` for `fmi2GetReal`), including the Model
//! Exchange ones (which report that the FMU is co-simulation only). The
//! exported symbols are thin wrappers made by [`crate::export_fmi2!`].
//!
//! Each function checks its pointers, turns arrays into slices and hands
//! over to [`Instance::dispatch`], which enforces the state machine and
//! catches panics, so no panic crosses the C boundary.
//!
//! The functions are `unsafe` because they trust the importer with what C
//! cannot check, the FMI 2.0 standard's contract, which each function's
//! `# Safety` section states for its arguments. Throughout, "a live
//! instance" means a pointer returned by [`instantiate`], not yet passed
//! to [`free_instance`], and not in another call at the same time (the
//! standard lets a master use an instance from one thread at a time).
//! NULL instances and NULL arrays of non-zero length are refused with
//! `fmi2Error`. An `fmi2FMUstate` is never dereferenced: it is looked up
//! among the instance's live states, so a foreign or freed one is refused
//! with `fmi2Error` too.

#![allow(non_snake_case)]

mod fmu_state;
mod instantiation;
mod lifecycle;
mod model_exchange;
mod stepping;
mod values;

pub use fmu_state::*;
pub use instantiation::*;
pub use lifecycle::*;
pub use model_exchange::*;
pub use stepping::*;
pub use values::*;

use crate::fmi::instance::{Failure, Instance, Outcome};
use crate::fmi::state::Call;
use ::fmi::fmi2::binding::{fmi2Status_fmi2Error, fmi2Status_fmi2OK};
use std::ffi::CStr;

/// The C types of the FMI 2.0 functions' signatures.
pub mod types {
    pub use ::fmi::fmi2::binding::{
        fmi2Boolean, fmi2Byte, fmi2CallbackFunctions, fmi2Component, fmi2EventInfo, fmi2FMUstate,
        fmi2Integer, fmi2Real, fmi2Status, fmi2StatusKind, fmi2String, fmi2Type,
        fmi2ValueReference,
    };
    pub use std::ffi::c_char;
}
use types::*;

const OK: fmi2Status = fmi2Status_fmi2OK;

/// A C string, if not NULL.
///
/// # Safety
///
/// `ptr` is NULL or points to a NUL-terminated string.
unsafe fn text(ptr: *const c_char) -> Option<String> {
    if ptr.is_null() {
        None
    } else {
        // SAFETY: not NULL, and NUL-terminated by this function's contract.
        let text = unsafe { CStr::from_ptr(ptr) };
        Some(text.to_string_lossy().into_owned())
    }
}

/// `n` elements at `ptr`; NULL is refused unless `n == 0`.
///
/// # Safety
///
/// `ptr` is NULL or points to `n` initialised elements that nothing
/// writes during `'a`.
unsafe fn input<'a, T>(ptr: *const T, n: usize, what: &str) -> Result<&'a [T], Failure> {
    if n == 0 {
        Ok(&[])
    } else if ptr.is_null() {
        Err(Failure::Refused(format!("{what} is NULL but nvr = {n}")))
    } else {
        // SAFETY: not NULL, and `n` readable elements by this function's
        // contract.
        Ok(unsafe { std::slice::from_raw_parts(ptr, n) })
    }
}

/// `n` writable elements at `ptr`; NULL is refused unless `n == 0`.
///
/// # Safety
///
/// `ptr` is NULL or points to `n` initialised elements that nothing else
/// reads or writes during `'a`.
unsafe fn output<'a, T>(ptr: *mut T, n: usize, what: &str) -> Result<&'a mut [T], Failure> {
    if n == 0 {
        Ok(&mut [])
    } else if ptr.is_null() {
        Err(Failure::Refused(format!("{what} is NULL but nvr = {n}")))
    } else {
        // SAFETY: not NULL, and `n` writable elements used by nothing else,
        // by this function's contract.
        Ok(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
    }
}

/// A writable single value; NULL is refused.
///
/// # Safety
///
/// `ptr` is NULL or points to an initialised value that nothing else reads
/// or writes during `'a`.
unsafe fn target<'a, T>(ptr: *mut T, what: &str) -> Result<&'a mut T, Failure> {
    // SAFETY: NULL or a valid, unshared value, by this function's contract.
    unsafe { ptr.as_mut() }.ok_or_else(|| Failure::Refused(format!("{what} is NULL")))
}

/// The instance behind `c`, if not NULL.
///
/// # Safety
///
/// `c` is NULL or a live instance (see the module documentation).
unsafe fn instance<'a>(c: fmi2Component) -> Option<&'a mut Instance> {
    // SAFETY: a live instance is a `Box<Instance>` made by `instantiate`
    // that no other call uses, by this function's contract.
    unsafe { c.cast::<Instance>().as_mut() }
}

/// Runs `body` on the instance (NULL: `fmi2Error`).
fn dispatch(
    instance: Option<&mut Instance>,
    call: Call,
    body: impl FnOnce(&mut Instance) -> Outcome,
) -> fmi2Status {
    match instance {
        Some(instance) => instance.dispatch(call, body),
        None => fmi2Status_fmi2Error,
    }
}

/// The body of a call that no state allows (`fmi2CancelStep` and the Model
/// Exchange functions, see [`Call::never_allowed`]): the state machine
/// answers before it would run.
fn never_reached(_: &mut Instance) -> Outcome {
    Err(Failure::Failed(
        "this call is not allowed in any state of this FMU".to_owned(),
    ))
}
