//! FMU-state pointers are checked against the instance's own live states
//! before anything is read through them: a freed pointer, a pointer of
//! another instance, an arbitrary value, a double free are all refused with
//! fmi2Error and a message naming the call and the pointer, and the
//! instance goes on exactly as if the calls had not been made.

mod fmi_support;

use ::fmi::fmi2::binding::fmi2FMUstate;
use fmi_support::{Fmu, ERROR, OK};
use hsi_walker::fmi as fmu;
use hsi_walker::fmi::state::State;

fn started(name: &str) -> Fmu {
    let mut fmu = Fmu::new(name);
    fmu.start(&[]);
    fmu.run(25, 0.05);
    fmu
}

/// Every call that takes an existing FMU state, with `state`: each must be
/// refused, leave `*FMUstate` alone, and say which call and pointer.
fn all_refused(fmu: &Fmu, state: fmi2FMUstate) {
    let pointer = format!("{state:p}");
    let check = |status, call: &str| {
        assert_eq!(status, ERROR, "{call} with {pointer}");
        let error = fmu.log.last_error();
        assert!(
            error.starts_with(&format!(
                "{call}: FMUstate {pointer} is not a live FMU state"
            )),
            "{error}"
        );
    };
    check(fmu.restore(state), "fmi2SetFMUstate");

    let mut slot = state;
    // SAFETY: `fmu.c` is live; `slot` is a valid place for the pointer.
    check(
        unsafe { fmu::fmi2FreeFMUstate(fmu.c, &mut slot) },
        "fmi2FreeFMUstate",
    );
    assert_eq!(slot, state);

    let mut size = 7;
    // SAFETY: as above; `size` is a valid place for the size.
    check(
        unsafe { fmu::fmi2SerializedFMUstateSize(fmu.c, state, &mut size) },
        "fmi2SerializedFMUstateSize",
    );
    assert_eq!(size, 7);

    let mut buffer = vec![0u8; 100_000];
    // SAFETY: as above; the buffer holds the length given.
    check(
        unsafe {
            fmu::fmi2SerializeFMUstate(fmu.c, state, buffer.as_mut_ptr().cast(), buffer.len())
        },
        "fmi2SerializeFMUstate",
    );
    assert!(buffer.iter().all(|&b| b == 0));

    let mut slot = state;
    // SAFETY: as above.
    check(
        unsafe { fmu::fmi2GetFMUstate(fmu.c, &mut slot) },
        "fmi2GetFMUstate",
    );
    assert_eq!(slot, state);

    let bytes = fmu.snapshot_bytes();
    let mut slot = state;
    // SAFETY: as above; `bytes` holds the length given.
    check(
        unsafe {
            fmu::fmi2DeSerializeFMUstate(fmu.c, bytes.as_ptr().cast(), bytes.len(), &mut slot)
        },
        "fmi2DeSerializeFMUstate",
    );
    assert_eq!(slot, state);
    assert_eq!(fmu.state(), State::StepComplete);
}

#[test]
fn foreign_freed_and_arbitrary_pointers_are_refused_and_change_nothing() {
    let mut fmu = started("checked");
    let mut twin = started("twin");
    let other = started("other");

    // A freed state, through a copy the importer kept.
    let kept = fmu.save();
    let freed = kept;
    fmu.free_state(kept);
    all_refused(&fmu, freed);

    // A double free: the first succeeded above, the second is refused.
    let mut again = freed;
    // SAFETY: `fmu.c` is live; `again` is a valid place for the pointer.
    assert_eq!(unsafe { fmu::fmi2FreeFMUstate(fmu.c, &mut again) }, ERROR);
    assert!(fmu.log.last_error().contains(&format!("{freed:p}")));

    // A live state of another instance: refused here, still fine there.
    let theirs = other.save();
    all_refused(&fmu, theirs);
    assert_eq!(other.restore(theirs), OK);
    other.free_state(theirs);

    // Values that were never states, including misaligned ones.
    for address in [1usize, 0x1000, 0xdead_beef, usize::MAX - 7, usize::MAX] {
        all_refused(&fmu, std::ptr::without_provenance_mut(address));
    }
    // The instance's own live states still work among all this.
    let mine = fmu.save();
    all_refused(&fmu, freed);
    assert_eq!(fmu.restore(mine), OK);
    fmu.free_state(mine);

    // Refusals changed nothing: the run goes on like its twin's.
    assert_eq!(fmu.run(120, 0.05), twin.run(120, 0.05));
}

#[test]
fn free_instance_frees_the_states_still_live() {
    let fmu = started("leaves states behind");
    for _ in 0..3 {
        fmu.save();
    }
    let (status, state) = fmu.deserialize(&fmu.snapshot_bytes());
    assert_eq!(status, OK);
    assert!(!state.is_null());
    // fmi2FreeInstance frees them (tests/memcheck shows nothing leaks).
    fmu.free();
}
