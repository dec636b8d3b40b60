//! Getting, setting, freeing and serializing FMU states.

use super::types::*;
use super::{dispatch, input, instance, output, target, OK};
use crate::fmi::state::Call;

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
