//! Bad arguments through the exported C functions: a NULL instance for
//! every function, NULL arrays with entries, unknown value references,
//! wrong types, non-finite and out-of-range values for every input and
//! parameter, bad step sizes and communication points, steps past the stop
//! time, and serialized states that are truncated, foreign or made up.
//!
//! Every one is *refused*: `fmi2Error` with a logged message, and nothing
//! changes: the instance stays in its state, old values stay in force, and
//! the run goes on exactly as without the refused call.

mod fmi_support;

use ::fmi::fmi2::binding::{
    fmi2FMUstate, fmi2Status, fmi2StatusKind_fmi2DoStepStatus,
    fmi2StatusKind_fmi2LastSuccessfulTime, fmi2StatusKind_fmi2PendingStatus,
    fmi2StatusKind_fmi2Terminated,
};
use fmi_support::calls::{Arguments, Function};
use fmi_support::{vr, Fmu, ERROR, OK};
use hsi_walker::fmi as fmu;
use hsi_walker::fmi::framework::{Bound, Causality, ValueType, Variable};
use hsi_walker::fmi::models::walker::VARIABLES;
use hsi_walker::fmi::state::State;

/// A run some steps in, and the same run without what the test does in
/// between: `check` compares the next steps of both.
struct Twin {
    fmu: Fmu,
    clean: Fmu,
}

impl Twin {
    fn new(name: &str) -> Twin {
        let mut fmu = Fmu::new(name);
        let mut clean = Fmu::new("clean");
        fmu.start(&[]);
        clean.start(&[]);
        fmu.run(23, 0.05);
        clean.run(23, 0.05);
        fmu.log.clear();
        Twin { fmu, clean }
    }

    /// Still in StepComplete, and the runs continue bit-identically.
    fn check(&mut self, what: &str) {
        assert_eq!(self.fmu.state(), State::StepComplete, "{what}");
        assert_eq!(self.fmu.run(3, 0.05), self.clean.run(3, 0.05), "{what}");
    }
}

#[test]
fn a_null_instance_is_refused_by_every_function() {
    let mut args = Arguments::none();
    for function in Function::ALL {
        let status = unsafe { function.call(std::ptr::null_mut(), &mut args) };
        assert_eq!(status, ERROR, "{}", function.name());
        assert!(
            args.created.iter().all(|s| s.is_null()),
            "{}",
            function.name()
        );
    }
    // And with every other argument NULL too.
    let null = std::ptr::null_mut();
    unsafe {
        fmu::fmi2FreeInstance(null);
        assert_eq!(
            fmu::fmi2GetReal(null, std::ptr::null(), 3, null.cast()),
            ERROR
        );
        assert_eq!(
            fmu::fmi2SetReal(null, std::ptr::null(), 3, std::ptr::null()),
            ERROR
        );
        assert_eq!(fmu::fmi2GetFMUstate(null, null.cast()), ERROR);
        assert_eq!(fmu::fmi2FreeFMUstate(null, null.cast()), ERROR);
        assert_eq!(fmu::fmi2SetFMUstate(null, null), ERROR);
        assert_eq!(
            fmu::fmi2DeSerializeFMUstate(null, std::ptr::null(), 9, null.cast()),
            ERROR
        );
        assert_eq!(
            fmu::fmi2SerializeFMUstate(null, null, null.cast(), 9),
            ERROR
        );
        assert_eq!(
            fmu::fmi2SetDebugLogging(null, 1, 2, std::ptr::null()),
            ERROR
        );
        assert_eq!(fmu::fmi2DoStep(null, f64::NAN, -1.0, 0), ERROR);
    }
    eprintln!(
        "NULL instance: {} functions refused, plus 9 calls with every argument NULL",
        Function::ALL.len()
    );
}

/// A named call with its arguments bound.
type Case = (&'static str, Box<dyn FnMut() -> fmi2Status>);

#[test]
fn null_arrays_and_pointers_are_refused() {
    let mut twin = Twin::new("null arrays");
    let c = twin.fmu.c;
    let saved = twin.fmu.save();
    let bytes = twin.fmu.serialize(saved);
    let vrs = [vr("eta[1]"), vr("walker.mass")];
    let (mut real, mut int, mut flag) = ([0.0; 2], [0; 2], [0; 2]);
    let mut text = [std::ptr::null(); 2];
    let mut size = 0usize;
    let (at, len) = (bytes.as_ptr().cast(), bytes.len());
    let nil = std::ptr::null_mut::<u8>();
    let mut calls: Vec<Case> = Vec::new();
    unsafe {
        let n = vrs.as_ptr();
        macro_rules! case {
            ($what:expr, $call:expr) => {
                calls.push(($what, Box::new(move || $call)));
            };
        }
        case!(
            "GetReal vr",
            fmu::fmi2GetReal(c, std::ptr::null(), 2, real.as_mut_ptr())
        );
        case!("GetReal value", fmu::fmi2GetReal(c, n, 2, nil.cast()));
        case!(
            "GetInteger vr",
            fmu::fmi2GetInteger(c, std::ptr::null(), 2, int.as_mut_ptr())
        );
        case!("GetInteger value", fmu::fmi2GetInteger(c, n, 2, nil.cast()));
        case!(
            "GetBoolean vr",
            fmu::fmi2GetBoolean(c, std::ptr::null(), 2, flag.as_mut_ptr())
        );
        case!("GetBoolean value", fmu::fmi2GetBoolean(c, n, 2, nil.cast()));
        case!(
            "GetString vr",
            fmu::fmi2GetString(c, std::ptr::null(), 2, text.as_mut_ptr())
        );
        case!("GetString value", fmu::fmi2GetString(c, n, 2, nil.cast()));
        case!(
            "SetReal vr",
            fmu::fmi2SetReal(c, std::ptr::null(), 2, real.as_ptr())
        );
        case!("SetReal value", fmu::fmi2SetReal(c, n, 2, std::ptr::null()));
        case!(
            "SetInteger vr",
            fmu::fmi2SetInteger(c, std::ptr::null(), 2, int.as_ptr())
        );
        case!(
            "SetInteger value",
            fmu::fmi2SetInteger(c, n, 2, std::ptr::null())
        );
        case!(
            "SetBoolean vr",
            fmu::fmi2SetBoolean(c, std::ptr::null(), 2, flag.as_ptr())
        );
        case!(
            "SetBoolean value",
            fmu::fmi2SetBoolean(c, n, 2, std::ptr::null())
        );
        case!(
            "SetString vr",
            fmu::fmi2SetString(c, std::ptr::null(), 2, text.as_ptr())
        );
        case!(
            "SetString value",
            fmu::fmi2SetString(c, n, 2, std::ptr::null())
        );
        case!(
            "GetRealOutputDerivatives vr",
            fmu::fmi2GetRealOutputDerivatives(c, std::ptr::null(), 1, &1, real.as_mut_ptr())
        );
        case!(
            "GetRealOutputDerivatives order",
            fmu::fmi2GetRealOutputDerivatives(c, n, 1, std::ptr::null(), real.as_mut_ptr())
        );
        case!(
            "GetRealOutputDerivatives value",
            fmu::fmi2GetRealOutputDerivatives(c, n, 1, &1, nil.cast())
        );
        case!(
            "SetDebugLogging categories",
            fmu::fmi2SetDebugLogging(c, 1, 2, std::ptr::null())
        );
        case!("SetDebugLogging entry", {
            let categories = [c"logAll".as_ptr(), std::ptr::null()];
            fmu::fmi2SetDebugLogging(c, 1, 2, categories.as_ptr())
        });
        case!("GetFMUstate", fmu::fmi2GetFMUstate(c, nil.cast()));
        case!("SetFMUstate", fmu::fmi2SetFMUstate(c, std::ptr::null_mut()));
        case!("FreeFMUstate", fmu::fmi2FreeFMUstate(c, nil.cast()));
        case!("SerializedFMUstateSize state", {
            fmu::fmi2SerializedFMUstateSize(c, std::ptr::null_mut(), &mut size)
        });
        case!(
            "SerializedFMUstateSize size",
            fmu::fmi2SerializedFMUstateSize(c, saved, nil.cast())
        );
        case!("SerializeFMUstate state", {
            fmu::fmi2SerializeFMUstate(c, std::ptr::null_mut(), text.as_mut_ptr().cast(), 1)
        });
        case!("SerializeFMUstate buffer", {
            fmu::fmi2SerializeFMUstate(c, saved, nil.cast(), len)
        });
        case!("DeSerializeFMUstate bytes", {
            let mut state: fmi2FMUstate = std::ptr::null_mut();
            let status = fmu::fmi2DeSerializeFMUstate(c, std::ptr::null(), len, &mut state);
            assert!(state.is_null());
            status
        });
        case!("DeSerializeFMUstate state", {
            fmu::fmi2DeSerializeFMUstate(c, at, len, nil.cast())
        });
        case!(
            "GetStatus",
            fmu::fmi2GetStatus(c, fmi2StatusKind_fmi2DoStepStatus, nil.cast())
        );
        case!("GetRealStatus", {
            fmu::fmi2GetRealStatus(c, fmi2StatusKind_fmi2LastSuccessfulTime, nil.cast())
        });
        case!("GetIntegerStatus", {
            fmu::fmi2GetIntegerStatus(c, fmi2StatusKind_fmi2DoStepStatus, nil.cast())
        });
        case!("GetBooleanStatus", {
            fmu::fmi2GetBooleanStatus(c, fmi2StatusKind_fmi2Terminated, nil.cast())
        });
        case!("GetStringStatus", {
            fmu::fmi2GetStringStatus(c, fmi2StatusKind_fmi2PendingStatus, nil.cast())
        });
    }
    let count = calls.len();
    for (what, mut call) in calls {
        twin.fmu.log.clear();
        assert_eq!(call(), ERROR, "{what}");
        let error = twin.fmu.log.last_error();
        assert!(error.contains("NULL"), "{what}: {error}");
        twin.check(what);
    }
    assert_eq!(twin.fmu.snapshot_bytes(), twin.clean.snapshot_bytes());
    twin.fmu.free_state(saved);
    eprintln!("NULL arrays and pointers: {count} calls refused");
}

#[test]
fn unknown_value_references_are_refused() {
    let mut twin = Twin::new("unknown");
    let c = twin.fmu.c;
    let mass = vr("walker.mass");
    let mut cases = 0;
    for unknown in [VARIABLES.len() as u32, 1000, u32::MAX] {
        let (mut real, mut int, mut flag) = (0.0, 0, 0);
        let mut text = std::ptr::null();
        let statuses = unsafe {
            [
                fmu::fmi2GetReal(c, &unknown, 1, &mut real),
                fmu::fmi2GetInteger(c, &unknown, 1, &mut int),
                fmu::fmi2GetBoolean(c, &unknown, 1, &mut flag),
                fmu::fmi2GetString(c, &unknown, 1, &mut text),
                fmu::fmi2SetReal(c, &unknown, 1, &1.0),
                fmu::fmi2SetInteger(c, &unknown, 1, &1),
                fmu::fmi2SetBoolean(c, &unknown, 1, &1),
                fmu::fmi2SetString(c, &unknown, 1, &c"x".as_ptr()),
                fmu::fmi2GetRealOutputDerivatives(c, &unknown, 1, &1, &mut real),
                // A valid reference first: the call is refused as a whole.
                fmu::fmi2SetReal(c, [mass, unknown].as_ptr(), 2, [60.0, 1.0].as_ptr()),
            ]
        };
        for (k, status) in statuses.into_iter().enumerate() {
            assert_eq!(status, ERROR, "call {k} with vr {unknown}");
        }
        cases += statuses.len();
        let errors = twin.fmu.log.errors();
        assert_eq!(errors.len(), statuses.len());
        for error in errors {
            assert!(
                error.contains(&format!("unknown value reference {unknown}")),
                "{error}"
            );
        }
        twin.fmu.log.clear();
        assert_eq!(twin.fmu.get(&["walker.mass"]), vec![100.0]);
        twin.check("unknown value reference");
    }
    eprintln!("unknown value references: {cases} calls refused");
}

fn getter_status(fmu: &Fmu, value_type: Option<ValueType>, var: &Variable) -> fmi2Status {
    let (mut real, mut int, mut flag) = (0.0, 0, 0);
    let mut text = std::ptr::null();
    unsafe {
        match value_type {
            Some(ValueType::Real) => fmu::fmi2GetReal(fmu.c, &var.vr, 1, &mut real),
            Some(ValueType::Integer) => fmu::fmi2GetInteger(fmu.c, &var.vr, 1, &mut int),
            Some(ValueType::Boolean) => fmu::fmi2GetBoolean(fmu.c, &var.vr, 1, &mut flag),
            None => fmu::fmi2GetString(fmu.c, &var.vr, 1, &mut text),
        }
    }
}

fn setter_status(fmu: &Fmu, value_type: Option<ValueType>, var: &Variable) -> fmi2Status {
    unsafe {
        match value_type {
            Some(ValueType::Real) => fmu::fmi2SetReal(fmu.c, &var.vr, 1, &1.0),
            Some(ValueType::Integer) => fmu::fmi2SetInteger(fmu.c, &var.vr, 1, &1),
            Some(ValueType::Boolean) => fmu::fmi2SetBoolean(fmu.c, &var.vr, 1, &1),
            None => fmu::fmi2SetString(fmu.c, &var.vr, 1, &c"1".as_ptr()),
        }
    }
}

/// Every variable through the getters and setters of every other type
/// (`None`: String): refused with a message naming the variable and its
/// type; nothing changes. (That each type is accepted for its own
/// variables is `tests/fmi_description.rs`.)
#[test]
fn every_variable_is_refused_by_the_functions_of_other_types() {
    let mut twin = Twin::new("types");
    let types = [
        Some(ValueType::Real),
        Some(ValueType::Integer),
        Some(ValueType::Boolean),
        None,
    ];
    let mut cases = 0;
    for var in VARIABLES {
        for value_type in types.into_iter().filter(|t| *t != Some(var.value_type)) {
            for (kind, status) in [
                ("get", getter_status(&twin.fmu, value_type, var)),
                ("set", setter_status(&twin.fmu, value_type, var)),
            ] {
                let what = format!("{kind} {} as {value_type:?}", var.name);
                assert_eq!(status, ERROR, "{what}");
                let error = twin.fmu.log.last_error();
                assert!(error.contains(var.name), "{what}: {error}");
                assert!(
                    error.contains(&format!("{} variable", var.value_type.xml_name())),
                    "{what}: {error}"
                );
                cases += 1;
            }
        }
    }
    twin.check("wrong types");
    eprintln!("wrong types: {cases} calls refused");
}

/// Values outside a variable's own range: every non-finite value, `-1`
/// where negative values are not valid, and the excluded or next values at
/// each bound.
fn bad_values(var: &Variable) -> Vec<f64> {
    let mut values = vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -1.0];
    match var.range.min {
        Bound::Inclusive(min) => values.push(min - 1e-9 * min.abs().max(1.0)),
        Bound::Exclusive(min) => values.extend([min, -f64::MIN_POSITIVE]),
        Bound::Unbounded => {}
    }
    match var.range.max {
        Bound::Inclusive(max) => values.push(max + 1e-9 * max.abs().max(1.0)),
        Bound::Exclusive(max) => values.extend([max, max + 1.0]),
        Bound::Unbounded => {}
    }
    values.retain(|&v| !var.range.contains(v));
    values
}

/// For each Real input and parameter, in each state it may be set in:
/// NaN, +Inf, -Inf and values outside its range are refused with a message
/// holding the variable's name, the value and the valid range, and
/// fmi2GetReal still gives the old value (where it may be called: not in
/// Instantiated, where the serialized state shows that nothing changed).
#[test]
fn non_finite_and_out_of_range_values_are_refused_with_the_valid_range() {
    let mut cases = 0;
    let real_settable = VARIABLES
        .iter()
        .filter(|v| v.value_type == ValueType::Real && v.causality != Causality::Output);
    for var in real_settable {
        let states: &[State] = match var.causality {
            Causality::Input => &[
                State::Instantiated,
                State::InitializationMode,
                State::StepComplete,
            ],
            _ => &[State::Instantiated, State::InitializationMode],
        };
        for &state in states {
            let mut fmu = Fmu::new("ranges");
            if state != State::Instantiated {
                assert_eq!(fmu.setup(None, 0.0, None), OK);
                assert_eq!(fmu.enter_init(), OK);
            }
            if state == State::StepComplete {
                assert_eq!(fmu.exit_init(), OK);
                fmu.run(11, 0.1);
            }
            let readable = state != State::Instantiated;
            let old = if readable {
                fmu.get(&[var.name])[0]
            } else {
                0.0
            };
            let before = fmu.snapshot_bytes();
            for value in bad_values(var) {
                let what = format!("{} = {value} in {state:?}", var.name);
                fmu.log.clear();
                assert_eq!(fmu.set(&[(var.name, value)]), ERROR, "{what}");
                let error = fmu.log.last_error();
                assert!(error.starts_with("fmi2SetReal: "), "{what}: {error}");
                assert!(
                    error.contains(&format!("{} = {value}", var.name)),
                    "{what}: {error}"
                );
                assert!(
                    error.contains(&format!("valid is {}", var.range.describe())),
                    "{what}: {error}"
                );
                if readable {
                    assert_eq!(
                        fmu.get(&[var.name])[0].to_bits(),
                        old.to_bits(),
                        "{what}: the old value stays"
                    );
                }
                assert_eq!(fmu.state(), state, "{what}");
                cases += 1;
            }
            assert_eq!(
                fmu.snapshot_bytes(),
                before,
                "{}: nothing changed",
                var.name
            );
        }
    }
    assert!(cases > 150, "{cases}");
    eprintln!("non-finite and out-of-range values: {cases} values refused");
}

/// Negative values where they are valid (and zero where the range starts
/// there) are accepted: the table's ranges are what is checked.
#[test]
fn values_at_and_inside_the_bounds_are_accepted() {
    for var in VARIABLES
        .iter()
        .filter(|v| v.value_type == ValueType::Real && v.causality != Causality::Output)
    {
        for value in [-1.0, 0.0].into_iter().filter(|&v| var.range.contains(v)) {
            let fmu = Fmu::new("inside");
            assert_eq!(fmu.setup(None, 0.0, None), OK);
            assert_eq!(fmu.enter_init(), OK);
            let status = fmu.set(&[(var.name, value)]);
            assert!(
                status == OK || status == fmi_support::warning(),
                "{} = {value}",
                var.name
            );
            assert_eq!(fmu.get(&[var.name]), vec![value], "{}", var.name);
        }
    }
}

#[test]
fn step_sizes_that_are_not_positive_and_finite_are_refused() {
    let mut twin = Twin::new("steps");
    for h in [
        0.0,
        -0.0,
        -f64::MIN_POSITIVE,
        -1e-300,
        -0.05,
        f64::MIN,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NAN,
    ] {
        let t = twin.fmu.t;
        assert_eq!(twin.fmu.do_step(t, h), ERROR, "h = {h}");
        let error = twin.fmu.log.last_error();
        assert!(
            error.contains(&format!("communicationStepSize = {h} s")),
            "{error}"
        );
        assert!(error.contains("finite and > 0"), "{error}");
        assert_eq!(twin.fmu.fmu_time(), t, "h = {h}: the time stays");
        twin.check(&format!("h = {h}"));
        twin.fmu.log.clear();
    }
    // Finite steps ending after the latest time the FMU simulates are
    // refused rather than computed for ages (t + MAX is MAX, still finite).
    for h in [f64::MAX, 1e300, 2.0 * fmu::instance::MAX_TIME] {
        let t = twin.fmu.t;
        assert_eq!(twin.fmu.do_step(t, h), ERROR, "h = {h}");
        let error = twin.fmu.log.last_error();
        assert!(
            error.contains("the latest time this FMU simulates"),
            "{error}"
        );
        assert_eq!(twin.fmu.fmu_time(), t);
        twin.check(&format!("h = {h}"));
    }
    let late = Fmu::new("late");
    assert_eq!(late.setup(None, 2.0 * fmu::instance::MAX_TIME, None), ERROR);
    assert!(late
        .log
        .last_error()
        .contains("the latest time this FMU simulates"));
    assert_eq!(late.state(), State::Instantiated);
}

#[test]
fn communication_points_other_than_the_fmu_time_are_refused() {
    let mut twin = Twin::new("points");
    let offsets: [fn(f64) -> f64; 9] = [
        |_| 0.0,
        |t| t - 0.05,
        |t| t + 0.05,
        |t| t + 1e-6,
        |t| t - 1e-9,
        |t| -t,
        |_| f64::NAN,
        |_| f64::INFINITY,
        |_| f64::NEG_INFINITY,
    ];
    for offset in offsets {
        let t = twin.fmu.t;
        let current = offset(t);
        assert_eq!(twin.fmu.do_step(current, 0.05), ERROR, "{current}");
        let error = twin.fmu.log.last_error();
        assert!(
            error.contains(&format!("currentCommunicationPoint = {current} s")),
            "{error}"
        );
        assert!(error.contains(&format!("FMU time {t} s")), "{error}");
        twin.check(&format!("current = {current}"));
        twin.fmu.log.clear();
    }
    // A few ulps off (a master summing t += h) is the same instant; the
    // FMU's time is then exactly the master's current + h.
    for ulps in [3.0, -3.0] {
        let mut fmu = Fmu::new("ulps");
        fmu.start(&[]);
        fmu.run(23, 0.05);
        let current = fmu.t + ulps * f64::EPSILON * fmu.t;
        assert_ne!(current, fmu.t);
        assert_eq!(fmu.do_step(current, 0.05), OK);
        assert_eq!(fmu.fmu_time(), current + 0.05);
    }
}

#[test]
fn steps_past_the_stop_time_are_refused() {
    let mut fmu = Fmu::new("stop");
    assert_eq!(fmu.setup(None, 0.0, Some(1.0)), OK);
    assert_eq!(fmu.enter_init(), OK);
    assert_eq!(fmu.exit_init(), OK);
    fmu.run(9, 0.1);
    let t = fmu.t;
    let before = fmu.snapshot_bytes();
    assert_eq!(fmu.do_step(t, 0.2), ERROR);
    let error = fmu.log.last_error();
    assert!(error.contains("past stopTime = 1 s"), "{error}");
    assert_eq!(fmu.state(), State::StepComplete);
    assert_eq!(fmu.snapshot_bytes(), before, "nothing changed");
    // The last step may end at the stop time (computed by the master to a
    // few ulps), not beyond.
    assert_eq!(fmu.do_step(t, 1.0 - t), OK);
    let end = fmu.fmu_time();
    assert_eq!(fmu.do_step(end, 1e-9), ERROR);
    // Without a stop time any length goes.
    let mut free = Fmu::new("no stop");
    free.start(&[]);
    assert_eq!(free.step(60.0), OK);
}

/// A serialized state of this instance, at a point where the walker is on
/// the deck with a gait change pending.
fn serialized(fmu: &mut Fmu) -> Vec<u8> {
    fmu.start(&[]);
    fmu.run(41, 0.05);
    assert_eq!(
        fmu.set(&fmi_support::gait_values(
            &hsi_walker::physics::Gait::PAPER_FAST
        )),
        OK
    );
    fmu.snapshot_bytes()
}

/// Deserializes `bytes` (copied into an allocation of exactly their size)
/// into a new state and into an existing one: refused, and neither a new
/// state is made nor the existing one changed.
fn assert_refused(fmu: &Fmu, bytes: &[u8], existing: fmi2FMUstate, existing_bytes: &[u8]) {
    let copy = bytes.to_vec();
    let (status, state) = fmu.deserialize(&copy);
    assert_eq!(status, ERROR, "{} bytes", bytes.len());
    assert!(state.is_null());
    assert!(fmu
        .log
        .last_error()
        .starts_with("fmi2DeSerializeFMUstate: "));
    let mut slot = existing;
    let status =
        unsafe { fmu::fmi2DeSerializeFMUstate(fmu.c, copy.as_ptr().cast(), copy.len(), &mut slot) };
    assert_eq!(status, ERROR, "{} bytes into a state", bytes.len());
    assert_eq!(slot, existing);
    assert_eq!(fmu.serialize(existing), existing_bytes);
}

#[test]
fn every_truncation_of_a_serialized_state_is_refused() {
    let mut fmu = Fmu::new("truncated");
    let bytes = serialized(&mut fmu);
    let existing = fmu.save();
    let existing_bytes = fmu.serialize(existing);
    for len in 0..bytes.len() {
        assert_refused(&fmu, &bytes[..len], existing, &existing_bytes);
        assert!(
            fmu.log.last_error().contains("serialized") || fmu.log.last_error().contains("state"),
            "{len}: {}",
            fmu.log.last_error()
        );
        fmu.log.clear();
    }
    // One byte more is refused too, and the whole is accepted.
    let mut longer = bytes.clone();
    longer.push(0);
    assert_refused(&fmu, &longer, existing, &existing_bytes);
    let (status, state) = fmu.deserialize(&bytes);
    assert_eq!(status, OK);
    fmu.free_state(state);
    fmu.free_state(existing);
    assert_eq!(fmu.state(), State::StepComplete);
    eprintln!(
        "serialized state of {} bytes: all {} truncations refused",
        bytes.len(),
        bytes.len()
    );
}

/// Offset of the GUID text in a serialized state: after the 8-byte tag,
/// the 4-byte format version and the 8-byte GUID length.
const GUID_AT: usize = 20;

fn guid_len(bytes: &[u8]) -> usize {
    u64::from_le_bytes(bytes[12..GUID_AT].try_into().unwrap()) as usize
}

#[test]
fn states_of_another_model_or_version_are_refused() {
    let mut fmu = Fmu::new("foreign");
    let bytes = serialized(&mut fmu);
    let existing = fmu.save();
    let existing_bytes = fmu.serialize(existing);
    let n = guid_len(&bytes);
    assert_eq!(
        &bytes[GUID_AT..GUID_AT + n],
        fmu::models::walker::guid().as_bytes()
    );

    // Another GUID of the same length.
    let mut other = bytes.clone();
    for byte in &mut other[GUID_AT + 1..GUID_AT + n - 1] {
        if byte.is_ascii_hexdigit() {
            *byte = if *byte == b'0' { b'1' } else { b'0' };
        }
    }
    assert_refused(&fmu, &other, existing, &existing_bytes);
    assert!(fmu.log.last_error().contains("GUID"));

    // A shorter GUID, with its length.
    let mut short = bytes[..12].to_vec();
    short.extend_from_slice(&(6u64).to_le_bytes());
    short.extend_from_slice(b"{1234}");
    short.extend_from_slice(&bytes[GUID_AT + n..]);
    assert_refused(&fmu, &short, existing, &existing_bytes);
    assert!(fmu.log.last_error().contains("GUID"));

    // A GUID length that points past the end.
    let mut huge = bytes.clone();
    huge[12..GUID_AT].copy_from_slice(&u64::MAX.to_le_bytes());
    assert_refused(&fmu, &huge, existing, &existing_bytes);

    // Another model's tag.
    let mut tag = bytes.clone();
    tag[..8].copy_from_slice(b"BOUNCING");
    assert_refused(&fmu, &tag, existing, &existing_bytes);
    assert!(fmu
        .log
        .last_error()
        .contains("not a serialized HsiWalker state"));

    // Another format version.
    let mut version = bytes.clone();
    version[8..12].copy_from_slice(&2u32.to_le_bytes());
    assert_refused(&fmu, &version, existing, &existing_bytes);
    assert!(fmu.log.last_error().contains("format version 2"));

    fmu.free_state(existing);
    assert_eq!(fmu.state(), State::StepComplete);
}

/// A state machine code that says "initialized" on a state saved before
/// initialization (no simulation yet, or one not advanced to the start
/// time) is inconsistent and refused.
#[test]
fn states_claiming_an_impossible_state_machine_state_are_refused() {
    let fmu = Fmu::new("codes");
    assert_eq!(fmu.setup(None, 2.0, None), OK);
    assert_eq!(fmu.enter_init(), OK);
    // Not a gait yet (v0 below the dip): no simulation.
    assert_eq!(fmu.set(&[("gait.peak_speed", 0.3)]), fmi_support::warning());
    let incomplete = fmu.snapshot_bytes();
    assert_eq!(fmu.set(&[("gait.speed_dip", 0.1)]), OK);
    // A simulation, still at t = 0 while the FMU time is the start time.
    let unstarted = fmu.snapshot_bytes();
    let existing = fmu.save();
    let existing_bytes = fmu.serialize(existing);

    for (bytes, part) in [
        (&incomplete, "without a simulation"),
        (&unstarted, "at 0 s"),
    ] {
        let code_at = GUID_AT + guid_len(bytes);
        assert_eq!(bytes[code_at], State::InitializationMode.code());
        // As saved: fine.
        let (status, state) = fmu.deserialize(bytes);
        assert_eq!(status, OK, "{:?}", fmu.log.errors());
        fmu.free_state(state);
        for claimed in [State::StepComplete, State::Terminated] {
            let mut forged = bytes.clone();
            forged[code_at] = claimed.code();
            assert_refused(&fmu, &forged, existing, &existing_bytes);
            let error = fmu.log.last_error();
            assert!(
                error.contains("inconsistent") && error.contains(part),
                "{error}"
            );
        }
    }
    fmu.free_state(existing);
    assert_eq!(fmu.state(), State::InitializationMode);
}
