//! Inquiring the platform and version, logging, and the life cycle from
//! setting up the experiment to reset.

use super::types::*;
use super::{dispatch, input, instance, text};
use crate::fmi::instance::Instance;
use crate::fmi::state::Call;

pub fn get_types_platform() -> *const c_char {
    c"default".as_ptr()
}

pub fn get_version() -> *const c_char {
    c"2.0".as_ptr()
}

/// `fmi2SetDebugLogging`.
///
/// # Safety
///
/// `c` is NULL or a live instance; `categories` is NULL or holds `nCategories`
/// pointers, each NULL or a NUL-terminated string.
pub unsafe fn set_debug_logging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (the caller's contract).
    let instance = unsafe { instance(c) };
    dispatch(instance, Call::SetDebugLogging, |instance| {
        // SAFETY: `categories` is NULL or holds `nCategories` elements (the
        // caller's contract).
        let pointers = unsafe { input(categories, nCategories, "categories[]") }?;
        let mut names = Vec::with_capacity(pointers.len());
        for (i, &p) in pointers.iter().enumerate() {
            // SAFETY: each entry is NULL or a NUL-terminated string (the
            // caller's contract).
            let name = unsafe { text(p) };
            names.push(name.ok_or_else(|| format!("categories[{i}] is NULL"))?);
        }
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        instance.set_debug_logging(loggingOn != 0, &names)
    })
}

/// `fmi2SetupExperiment`.
///
/// # Safety
///
/// `c` is NULL or a live instance.
pub unsafe fn setup_experiment(
    c: fmi2Component,
    toleranceDefined: fmi2Boolean,
    tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (the caller's contract).
    let instance = unsafe { instance(c) };
    dispatch(instance, Call::SetupExperiment, |instance| {
        instance.setup_experiment(
            (toleranceDefined != 0).then_some(tolerance),
            startTime,
            (stopTimeDefined != 0).then_some(stopTime),
        )
    })
}

/// `fmi2EnterInitializationMode`.
///
/// # Safety
///
/// `c` is NULL or a live instance.
pub unsafe fn enter_initialization_mode(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (the caller's contract).
    let instance = unsafe { instance(c) };
    dispatch(
        instance,
        Call::EnterInitializationMode,
        Instance::enter_initialization_mode,
    )
}

/// `fmi2ExitInitializationMode`.
///
/// # Safety
///
/// `c` is NULL or a live instance.
pub unsafe fn exit_initialization_mode(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (the caller's contract).
    let instance = unsafe { instance(c) };
    dispatch(
        instance,
        Call::ExitInitializationMode,
        Instance::exit_initialization_mode,
    )
}

/// `fmi2Terminate`.
///
/// # Safety
///
/// `c` is NULL or a live instance.
pub unsafe fn terminate(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (the caller's contract).
    let instance = unsafe { instance(c) };
    dispatch(instance, Call::Terminate, Instance::terminate)
}

/// `fmi2Reset`.
///
/// # Safety
///
/// `c` is NULL or a live instance.
pub unsafe fn reset(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (the caller's contract).
    let instance = unsafe { instance(c) };
    dispatch(instance, Call::Reset, Instance::reset)
}
