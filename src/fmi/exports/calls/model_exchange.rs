//! Model Exchange: not supported (the symbols exist and report it).

use super::types::*;
use super::{dispatch, instance, never_reached};
use crate::fmi::state::Call;

/// `fmi2EnterEventMode` (Model Exchange): refused.
///
/// # Safety
///
/// `c` is NULL or a live instance; the other arguments are not used.
pub unsafe fn enter_event_mode(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (the caller's contract).
    let instance = unsafe { instance(c) };
    dispatch(instance, Call::EnterEventMode, never_reached)
}

/// `fmi2NewDiscreteStates` (Model Exchange): refused.
///
/// # Safety
///
/// `c` is NULL or a live instance; the other arguments are not used.
pub unsafe fn new_discrete_states(
    c: fmi2Component,
    _fmi2eventInfo: *mut fmi2EventInfo,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (the caller's contract).
    let instance = unsafe { instance(c) };
    dispatch(instance, Call::NewDiscreteStates, never_reached)
}

/// `fmi2EnterContinuousTimeMode` (Model Exchange): refused.
///
/// # Safety
///
/// `c` is NULL or a live instance; the other arguments are not used.
pub unsafe fn enter_continuous_time_mode(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (the caller's contract).
    let instance = unsafe { instance(c) };
    dispatch(instance, Call::EnterContinuousTimeMode, never_reached)
}

/// `fmi2CompletedIntegratorStep` (Model Exchange): refused.
///
/// # Safety
///
/// `c` is NULL or a live instance; the other arguments are not used.
pub unsafe fn completed_integrator_step(
    c: fmi2Component,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
    _enterEventMode: *mut fmi2Boolean,
    _terminateSimulation: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (the caller's contract).
    let instance = unsafe { instance(c) };
    dispatch(instance, Call::CompletedIntegratorStep, never_reached)
}

/// `fmi2SetTime` (Model Exchange): refused.
///
/// # Safety
///
/// `c` is NULL or a live instance; the other arguments are not used.
pub unsafe fn set_time(c: fmi2Component, _time: fmi2Real) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (the caller's contract).
    let instance = unsafe { instance(c) };
    dispatch(instance, Call::SetTime, never_reached)
}

/// `fmi2SetContinuousStates` (Model Exchange): refused.
///
/// # Safety
///
/// `c` is NULL or a live instance; the other arguments are not used.
pub unsafe fn set_continuous_states(
    c: fmi2Component,
    _x: *const fmi2Real,
    _nx: usize,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (the caller's contract).
    let instance = unsafe { instance(c) };
    dispatch(instance, Call::SetContinuousStates, never_reached)
}

/// `fmi2GetDerivatives` (Model Exchange): refused.
///
/// # Safety
///
/// `c` is NULL or a live instance; the other arguments are not used.
pub unsafe fn get_derivatives(
    c: fmi2Component,
    _derivatives: *mut fmi2Real,
    _nx: usize,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (the caller's contract).
    let instance = unsafe { instance(c) };
    dispatch(instance, Call::GetDerivatives, never_reached)
}

/// `fmi2GetEventIndicators` (Model Exchange): refused.
///
/// # Safety
///
/// `c` is NULL or a live instance; the other arguments are not used.
pub unsafe fn get_event_indicators(
    c: fmi2Component,
    _eventIndicators: *mut fmi2Real,
    _ni: usize,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (the caller's contract).
    let instance = unsafe { instance(c) };
    dispatch(instance, Call::GetEventIndicators, never_reached)
}

/// `fmi2GetContinuousStates` (Model Exchange): refused.
///
/// # Safety
///
/// `c` is NULL or a live instance; the other arguments are not used.
pub unsafe fn get_continuous_states(c: fmi2Component, _x: *mut fmi2Real, _nx: usize) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (the caller's contract).
    let instance = unsafe { instance(c) };
    dispatch(instance, Call::GetContinuousStates, never_reached)
}

/// `fmi2GetNominalsOfContinuousStates` (Model Exchange): refused.
///
/// # Safety
///
/// `c` is NULL or a live instance; the other arguments are not used.
pub unsafe fn get_nominals_of_continuous_states(
    c: fmi2Component,
    _x_nominal: *mut fmi2Real,
    _nx: usize,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (the caller's contract).
    let instance = unsafe { instance(c) };
    dispatch(instance, Call::GetNominalsOfContinuousStates, never_reached)
}
