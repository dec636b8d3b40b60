//! The FMI 2.0 C functions exported by the shared library: every function
//! of the standard, including the Model Exchange ones (which report that
//! this FMU is co-simulation only).
//!
//! Each function checks its pointers, turns arrays into slices and hands
//! over to [`Instance::dispatch`], which enforces the state machine and
//! catches panics, so no panic crosses the C boundary.
//!
//! # Safety
//!
//! These functions are meant to be called by an FMI importer, and their
//! contract is the FMI 2.0 standard's: `c` is NULL or a pointer returned by
//! [`fmi2Instantiate`] and not yet freed; arrays have the given length;
//! strings are NUL-terminated; an `fmi2FMUstate` comes from
//! [`fmi2GetFMUstate`] or [`fmi2DeSerializeFMUstate`]. NULL components and
//! NULL arrays of non-zero length are refused with `fmi2Error`.

#![allow(non_snake_case, clippy::missing_safety_doc)]

use crate::fmi::framework::ModelKind;
use crate::fmi::instance::{Failure, Instance, Outcome, SavedState};
use crate::fmi::logging::Logger;
use crate::fmi::models;
use crate::fmi::state::Call;
use ::fmi::fmi2::binding::{
    fmi2Boolean, fmi2Byte, fmi2CallbackFunctions, fmi2Component, fmi2EventInfo, fmi2FMUstate,
    fmi2Integer, fmi2Real, fmi2Status, fmi2StatusKind, fmi2Status_fmi2Error, fmi2Status_fmi2OK,
    fmi2String, fmi2Type, fmi2Type_fmi2CoSimulation, fmi2ValueReference,
};
use std::ffi::{c_char, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

const OK: fmi2Status = fmi2Status_fmi2OK;

/// A C string, if not NULL.
unsafe fn text(ptr: *const c_char) -> Option<String> {
    if ptr.is_null() {
        None
    } else {
        Some(CStr::from_ptr(ptr).to_string_lossy().into_owned())
    }
}

/// `n` elements at `ptr`; NULL is refused unless `n == 0`.
unsafe fn input<'a, T>(ptr: *const T, n: usize, what: &str) -> Result<&'a [T], Failure> {
    if n == 0 {
        Ok(&[])
    } else if ptr.is_null() {
        Err(Failure::Refused(format!("{what} is NULL but nvr = {n}")))
    } else {
        Ok(std::slice::from_raw_parts(ptr, n))
    }
}

/// `n` writable elements at `ptr`; NULL is refused unless `n == 0`.
unsafe fn output<'a, T>(ptr: *mut T, n: usize, what: &str) -> Result<&'a mut [T], Failure> {
    if n == 0 {
        Ok(&mut [])
    } else if ptr.is_null() {
        Err(Failure::Refused(format!("{what} is NULL but nvr = {n}")))
    } else {
        Ok(std::slice::from_raw_parts_mut(ptr, n))
    }
}

/// A writable single value.
unsafe fn target<'a, T>(ptr: *mut T, what: &str) -> Result<&'a mut T, Failure> {
    ptr.as_mut()
        .ok_or_else(|| Failure::Refused(format!("{what} is NULL")))
}

/// Runs `body` on the instance behind `c` (NULL: `fmi2Error`).
unsafe fn with_instance(
    c: fmi2Component,
    call: Call,
    body: impl FnOnce(&mut Instance) -> Outcome,
) -> fmi2Status {
    match (c as *mut Instance).as_mut() {
        Some(instance) => instance.dispatch(call, body),
        None => fmi2Status_fmi2Error,
    }
}

/// A saved state handed out by this library.
unsafe fn saved<'a>(state: fmi2FMUstate) -> Result<&'a mut SavedState, Failure> {
    (state as *mut SavedState)
        .as_mut()
        .filter(|s| s.is_valid())
        .ok_or_else(|| {
            Failure::Refused(
                "FMUstate is NULL or was not made by fmi2GetFMUstate/fmi2DeSerializeFMUstate of \
                 this FMU (or has been freed)"
                    .to_owned(),
            )
        })
}

// ---------------------------------------------------------------------------
// Inquire platform and version

#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

// ---------------------------------------------------------------------------
// Creation, destruction, logging

#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    let created = catch_unwind(AssertUnwindSafe(|| {
        instantiate(
            instanceName,
            fmuType,
            fmuGUID,
            fmuResourceLocation,
            functions,
            loggingOn != 0,
        )
    }));
    match created {
        Ok(Some(instance)) => Box::into_raw(instance) as fmi2Component,
        _ => std::ptr::null_mut(),
    }
}

unsafe fn instantiate(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    logging_on: bool,
) -> Option<Box<Instance>> {
    // Without callbacks there is no way to report anything.
    let functions = functions.as_ref()?;
    let name = text(instance_name).unwrap_or_default();
    let logger = Logger::new(
        functions.logger,
        functions.componentEnvironment,
        CString::new(name.replace('\0', " ")).unwrap_or_default(),
        logging_on,
    );
    let refuse = |message: String| {
        logger.status(fmi2Status_fmi2Error, &format!("fmi2Instantiate: {message}"));
        None
    };
    if name.is_empty() {
        return refuse("instanceName is NULL or empty".to_owned());
    }
    // The GUID names the model: the same library is packaged once per model.
    let given = text(guid);
    let kind = given.as_deref().and_then(models::by_guid);
    if fmu_type != fmi2Type_fmi2CoSimulation {
        return refuse(format!(
            "fmuType {fmu_type} is not supported: {} is a Co-Simulation FMU only \
             (fmi2CoSimulation = {fmi2Type_fmi2CoSimulation})",
            kind.map_or("this FMU", |k| k.name)
        ));
    }
    let Some(kind) = kind else {
        let known = models::models()
            .iter()
            .map(|k| format!("{} {}", k.name, k.guid()))
            .collect::<Vec<_>>()
            .join(", ");
        return refuse(format!(
            "GUID {} does not match the GUID of any model of this binary: the model \
             description belongs to another version (this binary provides {known})",
            given.map_or_else(|| "NULL".to_owned(), |g| format!("{g:?}")),
        ));
    };
    let resources = text(resource_location);
    match Instance::new(logger, kind, resources.as_deref()) {
        Ok(instance) => Some(Box::new(instance)),
        Err((logger, message)) => {
            logger.status(fmi2Status_fmi2Error, &format!("fmi2Instantiate: {message}"));
            None
        }
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    if c.is_null() {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        drop(Box::from_raw(c as *mut Instance));
    }));
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    with_instance(c, Call::SetDebugLogging, |instance| {
        let pointers = input(categories, nCategories, "categories[]")?;
        let mut names = Vec::with_capacity(pointers.len());
        for (i, &p) in pointers.iter().enumerate() {
            names.push(text(p).ok_or_else(|| format!("categories[{i}] is NULL"))?);
        }
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        instance.set_debug_logging(loggingOn != 0, &names)
    })
}

// ---------------------------------------------------------------------------
// Initialization, termination, reset

#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    toleranceDefined: fmi2Boolean,
    tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    with_instance(c, Call::SetupExperiment, |instance| {
        instance.setup_experiment(
            (toleranceDefined != 0).then_some(tolerance),
            startTime,
            (stopTimeDefined != 0).then_some(stopTime),
        )
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    with_instance(
        c,
        Call::EnterInitializationMode,
        Instance::enter_initialization_mode,
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    with_instance(
        c,
        Call::ExitInitializationMode,
        Instance::exit_initialization_mode,
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    with_instance(c, Call::Terminate, Instance::terminate)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    with_instance(c, Call::Reset, Instance::reset)
}

// ---------------------------------------------------------------------------
// Getting and setting variable values

#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    with_instance(c, Call::GetReal, |instance| {
        let vrs = input(vr, nvr, "vr[]")?;
        let values = output(value, nvr, "value[]")?;
        instance.get_real(vrs, values)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    with_instance(c, Call::GetInteger, |instance| {
        let vrs = input(vr, nvr, "vr[]")?;
        let values = output(value, nvr, "value[]")?;
        instance.get_integer(vrs, values)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    with_instance(c, Call::GetBoolean, |instance| {
        let vrs = input(vr, nvr, "vr[]")?;
        let values = output(value, nvr, "value[]")?;
        let mut flags = vec![false; nvr];
        let status = instance.get_boolean(vrs, &mut flags)?;
        for (out, flag) in values.iter_mut().zip(flags) {
            *out = fmi2Boolean::from(flag);
        }
        Ok(status)
    })
}

/// There are no String variables: names what a value reference is instead.
fn no_string_variable(kind: &ModelKind, vr: fmi2ValueReference) -> Failure {
    let what = match kind.variable(vr) {
        Some(var) => format!(
            "value reference {vr} is {}, {} variable",
            var.name,
            var.value_type.with_article()
        ),
        None => format!("unknown value reference {vr}"),
    };
    Failure::Refused(format!("{what}; this FMU has no String variables"))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    with_instance(c, Call::GetString, |instance| {
        let vrs = input(vr, nvr, "vr[]")?;
        output(value, nvr, "value[]")?;
        match vrs.first() {
            Some(&first) => Err(no_string_variable(instance.kind(), first)),
            None => Ok(OK),
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    with_instance(c, Call::SetReal, |instance| {
        let vrs = input(vr, nvr, "vr[]")?;
        let values = input(value, nvr, "value[]")?;
        instance.set_real(vrs, values)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    with_instance(c, Call::SetInteger, |instance| {
        let vrs = input(vr, nvr, "vr[]")?;
        input(value, nvr, "value[]")?;
        instance.set_integer(vrs)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    with_instance(c, Call::SetBoolean, |instance| {
        let vrs = input(vr, nvr, "vr[]")?;
        let values: Vec<bool> = input(value, nvr, "value[]")?
            .iter()
            .map(|&v| v != 0)
            .collect();
        instance.set_boolean(vrs, &values)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    with_instance(c, Call::SetString, |instance| {
        let vrs = input(vr, nvr, "vr[]")?;
        input(value, nvr, "value[]")?;
        match vrs.first() {
            Some(&first) => Err(no_string_variable(instance.kind(), first)),
            None => Ok(OK),
        }
    })
}

// ---------------------------------------------------------------------------
// FMU state

#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    with_instance(c, Call::GetFmuState, |instance| {
        let slot = target(FMUstate, "FMUstate")?;
        let core = instance.snapshot();
        if slot.is_null() {
            *slot = Box::into_raw(Box::new(SavedState::new(core))) as fmi2FMUstate;
        } else {
            saved(*slot)?.core = core;
        }
        Ok(OK)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    with_instance(c, Call::SetFmuState, |instance| {
        let state = saved(FMUstate)?;
        instance.restore(&state.core)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    with_instance(c, Call::FreeFmuState, |_| {
        let slot = target(FMUstate, "FMUstate")?;
        if slot.is_null() {
            return Ok(OK);
        }
        let state = saved(*slot)? as *mut SavedState;
        drop(Box::from_raw(state));
        *slot = std::ptr::null_mut();
        Ok(OK)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    with_instance(c, Call::SerializedFmuStateSize, |instance| {
        let state = saved(FMUstate)?;
        let size = target(size, "size")?;
        *size = instance.serialize(&state.core).len();
        Ok(OK)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    with_instance(c, Call::SerializeFmuState, |instance| {
        let state = saved(FMUstate)?;
        let bytes = instance.serialize(&state.core);
        if size < bytes.len() {
            return Err(format!(
                "the buffer of {size} bytes is too small: the state needs {} bytes \
                 (fmi2SerializedFMUstateSize)",
                bytes.len()
            )
            .into());
        }
        let buffer = output(serializedState.cast::<u8>(), bytes.len(), "serializedState")?;
        buffer.copy_from_slice(&bytes);
        Ok(OK)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    with_instance(c, Call::DeSerializeFmuState, |instance| {
        let bytes = input(serializedState.cast::<u8>(), size, "serializedState")?;
        let slot = target(FMUstate, "FMUstate")?;
        let core = instance.deserialize(bytes)?;
        if slot.is_null() {
            *slot = Box::into_raw(Box::new(SavedState::new(core))) as fmi2FMUstate;
        } else {
            saved(*slot)?.core = core;
        }
        Ok(OK)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    _vUnknown_ref: *const fmi2ValueReference,
    _nUnknown: usize,
    _vKnown_ref: *const fmi2ValueReference,
    _nKnown: usize,
    _dvKnown: *const fmi2Real,
    _dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    with_instance(c, Call::GetDirectionalDerivative, |_| {
        Err(
            "directional derivatives are not provided (providesDirectionalDerivative is false)"
                .into(),
        )
    })
}

// ---------------------------------------------------------------------------
// Co-simulation

#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> fmi2Status {
    with_instance(c, Call::SetRealInputDerivatives, |instance| {
        let vrs = input(vr, nvr, "vr[]")?;
        let orders = input(order, nvr, "order[]")?;
        let values = input(value, nvr, "value[]")?;
        instance.set_input_derivatives(vrs, orders, values)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *mut fmi2Real,
) -> fmi2Status {
    with_instance(c, Call::GetRealOutputDerivatives, |instance| {
        let vrs = input(vr, nvr, "vr[]")?;
        let orders = input(order, nvr, "order[]")?;
        let values = output(value, nvr, "value[]")?;
        instance.get_output_derivatives(vrs, orders, values)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    with_instance(c, Call::DoStep, |instance| {
        instance.do_step(currentCommunicationPoint, communicationStepSize)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    with_instance(c, Call::CancelStep, never_reached)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    with_instance(c, Call::GetStatus, |instance| {
        target(value, "value")?;
        instance.get_status(s)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    with_instance(c, Call::GetRealStatus, |instance| {
        let value = target(value, "value")?;
        let (status, v) = instance.get_real_status(s)?;
        if status == OK {
            *value = v;
        }
        Ok(status)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    with_instance(c, Call::GetIntegerStatus, |instance| {
        target(value, "value")?;
        instance.get_integer_status(s)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    with_instance(c, Call::GetBooleanStatus, |instance| {
        let value = target(value, "value")?;
        let (status, v) = instance.get_boolean_status(s)?;
        if status == OK {
            *value = fmi2Boolean::from(v);
        }
        Ok(status)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    with_instance(c, Call::GetStringStatus, |instance| {
        target(value, "value")?;
        instance.get_string_status(s)
    })
}

/// The body of a call that no state allows (`fmi2CancelStep` and the Model
/// Exchange functions, see [`Call::never_allowed`]): the state machine
/// answers before it would run.
fn never_reached(_: &mut Instance) -> Outcome {
    Err(Failure::Failed(
        "this call is not allowed in any state of this FMU".to_owned(),
    ))
}

// ---------------------------------------------------------------------------
// Model Exchange: not supported (the symbols exist and report it).

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
    with_instance(c, Call::EnterEventMode, never_reached)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2NewDiscreteStates(
    c: fmi2Component,
    _fmi2eventInfo: *mut fmi2EventInfo,
) -> fmi2Status {
    with_instance(c, Call::NewDiscreteStates, never_reached)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
    with_instance(c, Call::EnterContinuousTimeMode, never_reached)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
    c: fmi2Component,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
    _enterEventMode: *mut fmi2Boolean,
    _terminateSimulation: *mut fmi2Boolean,
) -> fmi2Status {
    with_instance(c, Call::CompletedIntegratorStep, never_reached)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetTime(c: fmi2Component, _time: fmi2Real) -> fmi2Status {
    with_instance(c, Call::SetTime, never_reached)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetContinuousStates(
    c: fmi2Component,
    _x: *const fmi2Real,
    _nx: usize,
) -> fmi2Status {
    with_instance(c, Call::SetContinuousStates, never_reached)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetDerivatives(
    c: fmi2Component,
    _derivatives: *mut fmi2Real,
    _nx: usize,
) -> fmi2Status {
    with_instance(c, Call::GetDerivatives, never_reached)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetEventIndicators(
    c: fmi2Component,
    _eventIndicators: *mut fmi2Real,
    _ni: usize,
) -> fmi2Status {
    with_instance(c, Call::GetEventIndicators, never_reached)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetContinuousStates(
    c: fmi2Component,
    _x: *mut fmi2Real,
    _nx: usize,
) -> fmi2Status {
    with_instance(c, Call::GetContinuousStates, never_reached)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
    c: fmi2Component,
    _x_nominal: *mut fmi2Real,
    _nx: usize,
) -> fmi2Status {
    with_instance(c, Call::GetNominalsOfContinuousStates, never_reached)
}
