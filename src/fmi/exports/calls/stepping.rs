//! Co-simulation: input and output derivatives, steps and status.

use super::types::*;
use super::{dispatch, input, instance, never_reached, output, target, OK};
use crate::fmi::state::Call;

/// `fmi2GetDirectionalDerivative`: not provided.
///
/// # Safety
///
/// `c` is NULL or a live instance; the arrays are not used.
pub unsafe fn get_directional_derivative(
    c: fmi2Component,
    _vUnknown_ref: *const fmi2ValueReference,
    _nUnknown: usize,
    _vKnown_ref: *const fmi2ValueReference,
    _nKnown: usize,
    _dvKnown: *const fmi2Real,
    _dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (the caller's contract).
    let instance = unsafe { instance(c) };
    dispatch(instance, Call::GetDirectionalDerivative, |_| {
        Err(
            "directional derivatives are not provided (providesDirectionalDerivative is false)"
                .into(),
        )
    })
}

/// `fmi2SetRealInputDerivatives`.
///
/// # Safety
///
/// `c` is NULL or a live instance; `vr` and `order` and `value` are NULL or
/// hold `nvr` elements.
pub unsafe fn set_real_input_derivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (the caller's contract).
    let instance = unsafe { instance(c) };
    dispatch(instance, Call::SetRealInputDerivatives, |instance| {
        // SAFETY: `vr` is NULL or holds `nvr` elements (the caller's contract).
        let vrs = unsafe { input(vr, nvr, "vr[]") }?;
        // SAFETY: `order` is NULL or holds `nvr` elements (the caller's contract).
        let orders = unsafe { input(order, nvr, "order[]") }?;
        // SAFETY: `value` is NULL or holds `nvr` elements (the caller's contract).
        let values = unsafe { input(value, nvr, "value[]") }?;
        instance.set_input_derivatives(vrs, orders, values)
    })
}

/// `fmi2GetRealOutputDerivatives`.
///
/// # Safety
///
/// `c` is NULL or a live instance; `vr` and `order` and `value` are NULL or
/// hold `nvr` elements.
pub unsafe fn get_real_output_derivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (the caller's contract).
    let instance = unsafe { instance(c) };
    dispatch(instance, Call::GetRealOutputDerivatives, |instance| {
        // SAFETY: `vr` is NULL or holds `nvr` elements (the caller's contract).
        let vrs = unsafe { input(vr, nvr, "vr[]") }?;
        // SAFETY: `order` is NULL or holds `nvr` elements (the caller's contract).
        let orders = unsafe { input(order, nvr, "order[]") }?;
        // SAFETY: `value` is NULL or holds `nvr` writable elements (the caller's contract).
        let values = unsafe { output(value, nvr, "value[]") }?;
        instance.get_output_derivatives(vrs, orders, values)
    })
}

/// `fmi2DoStep`: computes the whole step before it returns.
///
/// # Safety
///
/// `c` is NULL or a live instance.
pub unsafe fn do_step(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (the caller's contract).
    let instance = unsafe { instance(c) };
    dispatch(instance, Call::DoStep, |instance| {
        instance.do_step(currentCommunicationPoint, communicationStepSize)
    })
}

/// `fmi2CancelStep`: never allowed (no step is ever in progress).
///
/// # Safety
///
/// `c` is NULL or a live instance.
pub unsafe fn cancel_step(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (the caller's contract).
    let instance = unsafe { instance(c) };
    dispatch(instance, Call::CancelStep, never_reached)
}

/// `fmi2GetStatus`.
///
/// # Safety
///
/// `c` is NULL or a live instance; `value` is NULL or points to a writable `fmi2Status`.
pub unsafe fn get_status(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (the caller's contract).
    let instance = unsafe { instance(c) };
    dispatch(instance, Call::GetStatus, |instance| {
        // SAFETY: `value` is NULL or valid for one value (the caller's contract).
        unsafe { target(value, "value") }?;
        instance.get_status(s)
    })
}

/// `fmi2GetRealStatus`.
///
/// # Safety
///
/// `c` is NULL or a live instance; `value` is NULL or points to a writable `fmi2Real`.
pub unsafe fn get_real_status(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (the caller's contract).
    let instance = unsafe { instance(c) };
    dispatch(instance, Call::GetRealStatus, |instance| {
        // SAFETY: `value` is NULL or valid for one value (the caller's contract).
        let value = unsafe { target(value, "value") }?;
        let (status, v) = instance.get_real_status(s)?;
        if status == OK {
            *value = v;
        }
        Ok(status)
    })
}

/// `fmi2GetIntegerStatus`.
///
/// # Safety
///
/// `c` is NULL or a live instance; `value` is NULL or points to a writable `fmi2Integer`.
pub unsafe fn get_integer_status(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (the caller's contract).
    let instance = unsafe { instance(c) };
    dispatch(instance, Call::GetIntegerStatus, |instance| {
        // SAFETY: `value` is NULL or valid for one value (the caller's contract).
        unsafe { target(value, "value") }?;
        instance.get_integer_status(s)
    })
}

/// `fmi2GetBooleanStatus`.
///
/// # Safety
///
/// `c` is NULL or a live instance; `value` is NULL or points to a writable `fmi2Boolean`.
pub unsafe fn get_boolean_status(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (the caller's contract).
    let instance = unsafe { instance(c) };
    dispatch(instance, Call::GetBooleanStatus, |instance| {
        // SAFETY: `value` is NULL or valid for one value (the caller's contract).
        let value = unsafe { target(value, "value") }?;
        let (status, v) = instance.get_boolean_status(s)?;
        if status == OK {
            *value = fmi2Boolean::from(v);
        }
        Ok(status)
    })
}

/// `fmi2GetStringStatus`.
///
/// # Safety
///
/// `c` is NULL or a live instance; `value` is NULL or points to a writable `fmi2String`.
pub unsafe fn get_string_status(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (the caller's contract).
    let instance = unsafe { instance(c) };
    dispatch(instance, Call::GetStringStatus, |instance| {
        // SAFETY: `value` is NULL or valid for one value (the caller's contract).
        unsafe { target(value, "value") }?;
        instance.get_string_status(s)
    })
}
