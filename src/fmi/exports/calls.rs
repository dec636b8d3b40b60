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

use crate::fmi::framework::{ModelKind, Registry};
use crate::fmi::instance::{Failure, Instance, Outcome};
use crate::fmi::logging::Logger;
use crate::fmi::state::Call;
use ::fmi::fmi2::binding::{fmi2Status_fmi2Error, fmi2Status_fmi2OK, fmi2Type_fmi2CoSimulation};
use std::ffi::{CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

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

// ---------------------------------------------------------------------------
// Inquire platform and version

pub fn get_types_platform() -> *const c_char {
    c"default".as_ptr()
}

pub fn get_version() -> *const c_char {
    c"2.0".as_ptr()
}

// ---------------------------------------------------------------------------
// Creation, destruction, logging

/// `fmi2Instantiate` of a model of `registry`.
///
/// # Safety
///
/// `instanceName`, `fmuGUID` and `fmuResourceLocation` are NULL or
/// NUL-terminated strings; `functions` is NULL or points to callbacks whose
/// `logger` and `componentEnvironment` stay valid until the instance is
/// freed.
// The standard's seven arguments, and the registry to find the model in.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate(
    registry: &Registry,
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    // SAFETY: NULL or a NUL-terminated string (the caller's contract).
    let name = unsafe { text(instanceName) };
    // SAFETY: as above.
    let guid = unsafe { text(fmuGUID) };
    // SAFETY: as above.
    let resources = unsafe { text(fmuResourceLocation) };
    // SAFETY: NULL or valid callbacks (the caller's contract).
    let functions = unsafe { functions.as_ref() };
    let created = catch_unwind(AssertUnwindSafe(|| {
        let request = Request {
            name,
            fmu_type: fmuType,
            guid,
            resources,
            logging_on: loggingOn != 0,
        };
        create_instance(registry, request, functions)
    }));
    match created {
        Ok(Some(instance)) => Box::into_raw(instance) as fmi2Component,
        _ => std::ptr::null_mut(),
    }
}

/// The arguments of `fmi2Instantiate` other than the callbacks.
struct Request {
    name: Option<String>,
    fmu_type: fmi2Type,
    guid: Option<String>,
    resources: Option<String>,
    logging_on: bool,
}

fn create_instance(
    registry: &Registry,
    request: Request,
    functions: Option<&fmi2CallbackFunctions>,
) -> Option<Box<Instance>> {
    let Request {
        name,
        fmu_type,
        guid: given,
        resources,
        logging_on,
    } = request;
    // Without callbacks there is no way to report anything.
    let functions = functions?;
    let name = name.unwrap_or_default();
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
    // The same library is packaged once per model, named after it: loaded
    // as one model's binary it is that model; otherwise the GUID says which.
    let loaded = loaded_model(registry);
    let kind = match (loaded, given.as_deref()) {
        (Some(model), Some(guid)) => (guid == model.guid()).then_some(model),
        (Some(_), None) => None,
        (None, guid) => guid.and_then(|guid| registry.by_guid(guid)),
    };
    if fmu_type != fmi2Type_fmi2CoSimulation {
        return refuse(format!(
            "fmuType {fmu_type} is not supported: {} is a Co-Simulation FMU only \
             (fmi2CoSimulation = {fmi2Type_fmi2CoSimulation})",
            kind.or(loaded).map_or("this FMU", |k| k.name)
        ));
    }
    let Some(kind) = kind else {
        return refuse(guid_mismatch(registry, given.as_deref(), loaded));
    };
    match Instance::new(logger, kind, resources.as_deref()) {
        Ok(instance) => Some(Box::new(instance)),
        Err((logger, message)) => {
            logger.status(fmi2Status_fmi2Error, &format!("fmi2Instantiate: {message}"));
            None
        }
    }
}

/// Why `given` names no model this library can instantiate: against the
/// model whose binary was loaded, or (not loaded as a model's binary)
/// against every model.
fn guid_mismatch(
    registry: &Registry,
    given: Option<&str>,
    loaded: Option<&'static ModelKind>,
) -> String {
    let quoted = given.map_or_else(|| "NULL".to_owned(), |g| format!("{g:?}"));
    let Some(model) = loaded else {
        let known = registry
            .models()
            .iter()
            .map(|k| format!("{} {}", k.name, k.guid()))
            .collect::<Vec<_>>()
            .join(", ");
        return format!(
            "GUID {quoted} does not match the GUID of any model of this library ({known})"
        );
    };
    let name = model.name;
    let mut message = format!(
        "GUID {quoted} does not match {name}'s GUID {}: the model description belongs to \
         another version of {name}",
        model.guid()
    );
    if let Some(other) = given.and_then(|guid| registry.by_guid(guid)) {
        message.push_str(&format!(
            " (it is {}'s GUID: the importer loaded {name}'s binary with {}'s model description)",
            other.name, other.name
        ));
    }
    message
}

/// The model whose binary this library was loaded as: FMI names the binary
/// after the model identifier (`binaries/<platform>/HsiDeck.so`). `None`
/// when the file has no model's name (the library linked into a program).
fn loaded_model(registry: &Registry) -> Option<&'static ModelKind> {
    let path = library_path()?;
    registry.by_name(path.file_stem()?.to_str()?)
}

/// The file this code was loaded from: the shared library this crate is
/// linked into.
#[cfg(unix)]
fn library_path() -> Option<std::path::PathBuf> {
    use std::os::unix::ffi::OsStrExt;
    let mut info = std::mem::MaybeUninit::<libc::Dl_info>::uninit();
    let address = library_path as *const libc::c_void;
    // SAFETY: dladdr only looks the address up and fills `info`.
    if unsafe { libc::dladdr(address, info.as_mut_ptr()) } == 0 {
        return None;
    }
    // SAFETY: dladdr succeeded, so it filled `info`.
    let info = unsafe { info.assume_init() };
    if info.dli_fname.is_null() {
        return None;
    }
    // SAFETY: a NUL-terminated path owned by the loader, valid while this
    // code is loaded.
    let path = unsafe { CStr::from_ptr(info.dli_fname) };
    Some(std::ffi::OsStr::from_bytes(path.to_bytes()).into())
}

#[cfg(not(unix))]
fn library_path() -> Option<std::path::PathBuf> {
    None
}

/// `fmi2FreeInstance`: frees the instance and the FMU states it still has.
///
/// # Safety
///
/// `c` is NULL or a live instance; it is not used after this call.
pub unsafe fn free_instance(c: fmi2Component) {
    if c.is_null() {
        return;
    }
    // SAFETY: a live instance is the `Box<Instance>` that `instantiate`
    // leaked, given back exactly once (the caller's contract).
    let instance = unsafe { Box::from_raw(c.cast::<Instance>()) };
    let _ = catch_unwind(AssertUnwindSafe(|| drop(instance)));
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

// ---------------------------------------------------------------------------
// Initialization, termination, reset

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

// ---------------------------------------------------------------------------
// Getting and setting variable values

/// `fmi2GetReal`.
///
/// # Safety
///
/// `c` is NULL or a live instance; `vr` and `value` are NULL or hold `nvr` elements.
pub unsafe fn get_real(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (the caller's contract).
    let instance = unsafe { instance(c) };
    dispatch(instance, Call::GetReal, |instance| {
        // SAFETY: `vr` is NULL or holds `nvr` elements (the caller's contract).
        let vrs = unsafe { input(vr, nvr, "vr[]") }?;
        // SAFETY: `value` is NULL or holds `nvr` writable elements (the caller's contract).
        let values = unsafe { output(value, nvr, "value[]") }?;
        instance.get_real(vrs, values)
    })
}

/// `fmi2GetInteger`.
///
/// # Safety
///
/// `c` is NULL or a live instance; `vr` and `value` are NULL or hold `nvr` elements.
pub unsafe fn get_integer(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (the caller's contract).
    let instance = unsafe { instance(c) };
    dispatch(instance, Call::GetInteger, |instance| {
        // SAFETY: `vr` is NULL or holds `nvr` elements (the caller's contract).
        let vrs = unsafe { input(vr, nvr, "vr[]") }?;
        // SAFETY: `value` is NULL or holds `nvr` writable elements (the caller's contract).
        let values = unsafe { output(value, nvr, "value[]") }?;
        instance.get_integer(vrs, values)
    })
}

/// `fmi2GetBoolean`.
///
/// # Safety
///
/// `c` is NULL or a live instance; `vr` and `value` are NULL or hold `nvr` elements.
pub unsafe fn get_boolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (the caller's contract).
    let instance = unsafe { instance(c) };
    dispatch(instance, Call::GetBoolean, |instance| {
        // SAFETY: `vr` is NULL or holds `nvr` elements (the caller's contract).
        let vrs = unsafe { input(vr, nvr, "vr[]") }?;
        // SAFETY: `value` is NULL or holds `nvr` writable elements (the caller's contract).
        let values = unsafe { output(value, nvr, "value[]") }?;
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

/// `fmi2GetString` (there are no String variables).
///
/// # Safety
///
/// `c` is NULL or a live instance; `vr` and `value` are NULL or hold `nvr` elements.
pub unsafe fn get_string(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (the caller's contract).
    let instance = unsafe { instance(c) };
    dispatch(instance, Call::GetString, |instance| {
        // SAFETY: `vr` is NULL or holds `nvr` elements (the caller's contract).
        let vrs = unsafe { input(vr, nvr, "vr[]") }?;
        // SAFETY: `value` is NULL or holds `nvr` writable elements (the caller's contract).
        unsafe { output(value, nvr, "value[]") }?;
        match vrs.first() {
            Some(&first) => Err(no_string_variable(instance.kind(), first)),
            None => Ok(OK),
        }
    })
}

/// `fmi2SetReal`.
///
/// # Safety
///
/// `c` is NULL or a live instance; `vr` and `value` are NULL or hold `nvr` elements.
pub unsafe fn set_real(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (the caller's contract).
    let instance = unsafe { instance(c) };
    dispatch(instance, Call::SetReal, |instance| {
        // SAFETY: `vr` is NULL or holds `nvr` elements (the caller's contract).
        let vrs = unsafe { input(vr, nvr, "vr[]") }?;
        // SAFETY: `value` is NULL or holds `nvr` elements (the caller's contract).
        let values = unsafe { input(value, nvr, "value[]") }?;
        instance.set_real(vrs, values)
    })
}

/// `fmi2SetInteger`.
///
/// # Safety
///
/// `c` is NULL or a live instance; `vr` and `value` are NULL or hold `nvr` elements.
pub unsafe fn set_integer(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (the caller's contract).
    let instance = unsafe { instance(c) };
    dispatch(instance, Call::SetInteger, |instance| {
        // SAFETY: `vr` is NULL or holds `nvr` elements (the caller's contract).
        let vrs = unsafe { input(vr, nvr, "vr[]") }?;
        // SAFETY: `value` is NULL or holds `nvr` elements (the caller's contract).
        unsafe { input(value, nvr, "value[]") }?;
        instance.set_integer(vrs)
    })
}

/// `fmi2SetBoolean`.
///
/// # Safety
///
/// `c` is NULL or a live instance; `vr` and `value` are NULL or hold `nvr` elements.
pub unsafe fn set_boolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (the caller's contract).
    let instance = unsafe { instance(c) };
    dispatch(instance, Call::SetBoolean, |instance| {
        // SAFETY: `vr` is NULL or holds `nvr` elements (the caller's contract).
        let vrs = unsafe { input(vr, nvr, "vr[]") }?;
        // SAFETY: `value` is NULL or holds `nvr` elements (the caller's contract).
        let values: Vec<bool> = unsafe { input(value, nvr, "value[]") }?
            .iter()
            .map(|&v| v != 0)
            .collect();
        instance.set_boolean(vrs, &values)
    })
}

/// `fmi2SetString` (there are no String variables).
///
/// # Safety
///
/// `c` is NULL or a live instance; `vr` and `value` are NULL or hold `nvr` elements.
pub unsafe fn set_string(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (the caller's contract).
    let instance = unsafe { instance(c) };
    dispatch(instance, Call::SetString, |instance| {
        // SAFETY: `vr` is NULL or holds `nvr` elements (the caller's contract).
        let vrs = unsafe { input(vr, nvr, "vr[]") }?;
        // SAFETY: `value` is NULL or holds `nvr` elements (the caller's contract).
        unsafe { input(value, nvr, "value[]") }?;
        match vrs.first() {
            Some(&first) => Err(no_string_variable(instance.kind(), first)),
            None => Ok(OK),
        }
    })
}

// ---------------------------------------------------------------------------
// FMU state

/// `fmi2GetFMUstate`: a new state if `*FMUstate` is NULL, else the
/// instance's live state `*FMUstate` overwritten.
///
/// # Safety
///
/// `c` is NULL or a live instance; `FMUstate` is NULL or points to a writable `fmi2FMUstate`.
pub unsafe fn get_fmu_state(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (the caller's contract).
    let instance = unsafe { instance(c) };
    dispatch(instance, Call::GetFmuState, |instance| {
        // SAFETY: `FMUstate` is NULL or valid for one value (the caller's contract).
        let slot = unsafe { target(FMUstate, "FMUstate") }?;
        *slot = instance.get_fmu_state(*slot)?;
        Ok(OK)
    })
}

/// `fmi2SetFMUstate` of one of the instance's live states.
///
/// # Safety
///
/// `c` is NULL or a live instance.
pub unsafe fn set_fmu_state(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (the caller's contract).
    let instance = unsafe { instance(c) };
    dispatch(instance, Call::SetFmuState, |instance| {
        instance.set_fmu_state(FMUstate)
    })
}

/// `fmi2FreeFMUstate` of one of the instance's live states.
///
/// # Safety
///
/// `c` is NULL or a live instance; `FMUstate` is NULL or points to a writable `fmi2FMUstate`.
pub unsafe fn free_fmu_state(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (the caller's contract).
    let instance = unsafe { instance(c) };
    dispatch(instance, Call::FreeFmuState, |instance| {
        // SAFETY: `FMUstate` is NULL or valid for one value (the caller's contract).
        let slot = unsafe { target(FMUstate, "FMUstate") }?;
        if slot.is_null() {
            return Ok(OK);
        }
        instance.free_fmu_state(*slot)?;
        *slot = std::ptr::null_mut();
        Ok(OK)
    })
}

/// `fmi2SerializedFMUstateSize`.
///
/// # Safety
///
/// `c` is NULL or a live instance; `size` is NULL or points to a writable `size_t`.
pub unsafe fn serialized_fmu_state_size(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (the caller's contract).
    let instance = unsafe { instance(c) };
    dispatch(instance, Call::SerializedFmuStateSize, |instance| {
        // SAFETY: `size` is NULL or valid for one value (the caller's contract).
        let size = unsafe { target(size, "size") }?;
        *size = instance.serialize_fmu_state(FMUstate)?.len();
        Ok(OK)
    })
}

/// `fmi2SerializeFMUstate`.
///
/// # Safety
///
/// `c` is NULL or a live instance; `serializedState` is NULL or holds `size` writable bytes.
pub unsafe fn serialize_fmu_state(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (the caller's contract).
    let instance = unsafe { instance(c) };
    dispatch(instance, Call::SerializeFmuState, |instance| {
        let bytes = instance.serialize_fmu_state(FMUstate)?;
        if size < bytes.len() {
            return Err(format!(
                "the buffer of {size} bytes is too small: the state needs {} bytes \
                 (fmi2SerializedFMUstateSize)",
                bytes.len()
            )
            .into());
        }
        // SAFETY: `serializedState` is NULL or holds `size` >= `bytes.len()`
        // writable bytes (the caller's contract).
        let buffer =
            unsafe { output(serializedState.cast::<u8>(), bytes.len(), "serializedState") }?;
        buffer.copy_from_slice(&bytes);
        Ok(OK)
    })
}

/// `fmi2DeSerializeFMUstate`: into a new state if `*FMUstate` is NULL,
/// else into the instance's live state `*FMUstate`.
///
/// # Safety
///
/// `c` is NULL or a live instance; `serializedState` is NULL or holds `size`
/// bytes; `FMUstate` is
/// NULL or points to a writable `fmi2FMUstate`.
pub unsafe fn deserialize_fmu_state(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (the caller's contract).
    let instance = unsafe { instance(c) };
    dispatch(instance, Call::DeSerializeFmuState, |instance| {
        // SAFETY: `serializedState` is NULL or holds `size` elements (the caller's contract).
        let bytes = unsafe { input(serializedState.cast::<u8>(), size, "serializedState") }?;
        // SAFETY: `FMUstate` is NULL or valid for one value (the caller's contract).
        let slot = unsafe { target(FMUstate, "FMUstate") }?;
        *slot = instance.deserialize_fmu_state(bytes, *slot)?;
        Ok(OK)
    })
}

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

// ---------------------------------------------------------------------------
// Co-simulation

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
