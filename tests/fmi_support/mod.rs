//! Helpers for the FMI tests: an in-process "master" that calls the exported
//! C functions of the library directly, with a logger that collects the
//! FMU's messages.
//!
//! The FMI logger callback is a C variadic function, which stable Rust cannot
//! define. The FMU calls it with the message as the format (every `%`
//! doubled) and no variadic arguments. On the platforms the tests run on
//! (x86-64 System V and AArch64 Linux), the fixed integer/pointer arguments
//! of a variadic call travel in the same registers as those of a
//! non-variadic call, so a non-variadic function with the five fixed
//! parameters, transmuted to the variadic pointer type, receives them.
//! [`collect`] records the format string as received and the text a printf
//! would print from it ([`printed`]).
#![allow(dead_code)]

pub mod calls;

use ::fmi::fmi2::binding::{
    fmi2Boolean, fmi2CallbackFunctions, fmi2CallbackLogger, fmi2Component,
    fmi2ComponentEnvironment, fmi2FMUstate, fmi2Status, fmi2Status_fmi2Error, fmi2Status_fmi2OK,
    fmi2String, fmi2Type, fmi2Type_fmi2CoSimulation,
};
use hsi_walker::fmi as fmu;
use hsi_walker::fmi::framework::{Causality, ValueType};
use hsi_walker::fmi::models::walker as variables;
use std::ffi::{c_char, CStr, CString};
use std::sync::Mutex;

pub const OK: fmi2Status = fmi2Status_fmi2OK;
pub const ERROR: fmi2Status = fmi2Status_fmi2Error;

pub fn warning() -> fmi2Status {
    ::fmi::fmi2::binding::fmi2Status_fmi2Warning
}

#[cfg(not(all(
    target_os = "linux",
    any(target_arch = "x86_64", target_arch = "aarch64")
)))]
compile_error!("the test logger relies on the Linux x86-64/AArch64 calling convention");

/// One message of the FMU.
#[derive(Clone, Debug, PartialEq)]
pub struct Message {
    pub instance: String,
    pub status: fmi2Status,
    pub category: String,
    pub format: String,
    pub text: String,
}

/// Messages collected by [`collect`]; the component environment points here.
#[derive(Debug, Default)]
pub struct Log {
    messages: Mutex<Vec<Message>>,
}

impl Log {
    pub fn messages(&self) -> Vec<Message> {
        self.messages.lock().unwrap().clone()
    }

    pub fn clear(&self) {
        self.messages.lock().unwrap().clear();
    }

    /// Texts of the messages with status `fmi2Error`.
    pub fn errors(&self) -> Vec<String> {
        self.messages()
            .into_iter()
            .filter(|m| m.status == ERROR)
            .map(|m| m.text)
            .collect()
    }

    /// The last error text (panics if there is none).
    pub fn last_error(&self) -> String {
        self.errors().pop().expect("an error message was logged")
    }
}

unsafe fn owned(ptr: *const c_char) -> String {
    if ptr.is_null() {
        "<NULL>".to_owned()
    } else {
        CStr::from_ptr(ptr).to_string_lossy().into_owned()
    }
}

/// What printf prints from a format without arguments: `%%` is `%`; any
/// other directive would read an argument that is not there, and is shown
/// as `<directive without argument>` so that a test comparing texts fails.
pub fn printed(format: &str) -> String {
    let mut out = String::with_capacity(format.len());
    let mut chars = format.chars();
    while let Some(c) = chars.next() {
        if c != '%' {
            out.push(c);
        } else if chars.next() == Some('%') {
            out.push('%');
        } else {
            out.push_str("<directive without argument>");
        }
    }
    out
}

/// The non-variadic stand-in for the logger (see the module documentation).
unsafe extern "C" fn collect(
    environment: fmi2ComponentEnvironment,
    instance: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    format: fmi2String,
) {
    let log = &*(environment as *const Log);
    let format = owned(format);
    let message = Message {
        instance: owned(instance),
        status,
        category: owned(category),
        text: printed(&format),
        format,
    };
    log.messages.lock().unwrap().push(message);
}

type PlainLogger =
    unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String);

/// The logger as the FMI callback type.
pub fn logger() -> fmi2CallbackLogger {
    // SAFETY: see the module documentation; both are `extern "C"` function
    // pointers of the same size.
    Some(unsafe {
        std::mem::transmute::<
            PlainLogger,
            unsafe extern "C" fn(
                fmi2ComponentEnvironment,
                fmi2String,
                fmi2Status,
                fmi2String,
                fmi2String,
                ...
            ),
        >(collect)
    })
}

/// Callbacks with the collecting logger and no memory functions.
pub fn callbacks(log: &Log) -> Box<fmi2CallbackFunctions> {
    Box::new(fmi2CallbackFunctions {
        logger: logger(),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: log as *const Log as fmi2ComponentEnvironment,
    })
}

pub fn vr(name: &str) -> u32 {
    variables::by_name(name)
        .unwrap_or_else(|| panic!("no variable {name}"))
        .vr
}

/// Names of the Real outputs, in value-reference order.
pub fn real_outputs() -> Vec<&'static str> {
    variables::outputs()
        .filter(|v| v.value_type == ValueType::Real)
        .map(|v| v.name)
        .collect()
}

pub fn names_of(value_type: ValueType, causality: Causality) -> Vec<&'static str> {
    variables::VARIABLES
        .iter()
        .filter(|v| v.value_type == value_type && v.causality == causality)
        .map(|v| v.name)
        .collect()
}

/// The paper's gaits as input values.
pub fn gait_values(gait: &hsi_walker::physics::Gait) -> Vec<(&'static str, f64)> {
    vec![
        ("gait.step_length", gait.step_length),
        ("gait.step_width", gait.step_width),
        ("gait.lateral_offset", gait.lateral_offset),
        ("gait.lateral_sway", gait.lateral_sway),
        ("gait.com_height", gait.com_height),
        ("gait.vertical_sway", gait.vertical_sway),
        ("gait.peak_speed", gait.peak_speed),
        ("gait.speed_dip", gait.speed_dip),
    ]
}

/// Arguments of `fmi2Instantiate`.
pub struct Instantiate<'a> {
    pub name: Option<&'a str>,
    pub fmu_type: fmi2Type,
    pub guid: Option<String>,
    pub resources: Option<&'a str>,
    pub logging_on: bool,
}

impl Default for Instantiate<'_> {
    fn default() -> Self {
        Self {
            name: Some("walker"),
            fmu_type: fmi2Type_fmi2CoSimulation,
            guid: Some(fmu::models::walker::guid()),
            resources: Some("file:///tmp/hsi-walker/resources/"),
            logging_on: true,
        }
    }
}

/// One instance, driven like a master does.
pub struct Fmu {
    pub c: fmi2Component,
    pub log: Box<Log>,
    callbacks: Box<fmi2CallbackFunctions>,
    /// The master's time.
    pub t: f64,
}

impl Fmu {
    pub fn new(name: &str) -> Fmu {
        Self::instantiate(Instantiate {
            name: Some(name),
            ..Default::default()
        })
        .unwrap_or_else(|log| panic!("fmi2Instantiate failed: {:?}", log.errors()))
    }

    /// `fmi2Instantiate`; on failure, the log of what the FMU said.
    pub fn instantiate(args: Instantiate<'_>) -> Result<Fmu, Box<Log>> {
        let log = Box::<Log>::default();
        let callbacks = callbacks(&log);
        let name = args.name.map(|n| CString::new(n).unwrap());
        let guid = args.guid.map(|g| CString::new(g).unwrap());
        let resources = args.resources.map(|r| CString::new(r).unwrap());
        let ptr = |s: &Option<CString>| s.as_ref().map_or(std::ptr::null(), |s| s.as_ptr());
        let c = unsafe {
            fmu::fmi2Instantiate(
                ptr(&name),
                args.fmu_type,
                ptr(&guid),
                ptr(&resources),
                &*callbacks,
                0,
                fmi2Boolean::from(args.logging_on),
            )
        };
        if c.is_null() {
            Err(log)
        } else {
            Ok(Fmu {
                c,
                log,
                callbacks,
                t: 0.0,
            })
        }
    }

    pub fn setup(&self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> fmi2Status {
        unsafe {
            fmu::fmi2SetupExperiment(
                self.c,
                fmi2Boolean::from(tolerance.is_some()),
                tolerance.unwrap_or(0.0),
                start,
                fmi2Boolean::from(stop.is_some()),
                stop.unwrap_or(0.0),
            )
        }
    }

    pub fn enter_init(&self) -> fmi2Status {
        unsafe { fmu::fmi2EnterInitializationMode(self.c) }
    }

    pub fn exit_init(&self) -> fmi2Status {
        unsafe { fmu::fmi2ExitInitializationMode(self.c) }
    }

    /// Setup (default tolerance), initialization with `values`, exit.
    pub fn start(&mut self, values: &[(&str, f64)]) {
        assert_eq!(self.setup(None, 0.0, None), OK);
        assert_eq!(self.enter_init(), OK);
        assert_eq!(self.set(values), OK, "{:?}", self.log.errors());
        assert_eq!(self.exit_init(), OK, "{:?}", self.log.errors());
        self.t = 0.0;
    }

    pub fn set(&self, values: &[(&str, f64)]) -> fmi2Status {
        let vrs: Vec<u32> = values.iter().map(|(n, _)| vr(n)).collect();
        let vals: Vec<f64> = values.iter().map(|(_, v)| *v).collect();
        unsafe { fmu::fmi2SetReal(self.c, vrs.as_ptr(), vrs.len(), vals.as_ptr()) }
    }

    pub fn get(&self, names: &[&str]) -> Vec<f64> {
        let (status, values) = self.try_get(names);
        assert_eq!(status, OK, "{:?}", self.log.errors());
        values
    }

    pub fn try_get(&self, names: &[&str]) -> (fmi2Status, Vec<f64>) {
        let vrs: Vec<u32> = names.iter().map(|n| vr(n)).collect();
        let mut values = vec![f64::NAN; vrs.len()];
        let status =
            unsafe { fmu::fmi2GetReal(self.c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) };
        (status, values)
    }

    pub fn get_int(&self, name: &str) -> i32 {
        let vr = vr(name);
        let mut value = -1;
        assert_eq!(
            unsafe { fmu::fmi2GetInteger(self.c, &vr, 1, &mut value) },
            OK
        );
        value
    }

    pub fn get_bool(&self, name: &str) -> bool {
        let vr = vr(name);
        let mut value = -1;
        assert_eq!(
            unsafe { fmu::fmi2GetBoolean(self.c, &vr, 1, &mut value) },
            OK
        );
        assert!(value == 0 || value == 1);
        value == 1
    }

    pub fn do_step(&self, t: f64, h: f64) -> fmi2Status {
        unsafe { fmu::fmi2DoStep(self.c, t, h, 1) }
    }

    /// One step from the master's time.
    pub fn step(&mut self, h: f64) -> fmi2Status {
        let status = self.do_step(self.t, h);
        if status == OK {
            self.t += h;
        }
        status
    }

    /// Every output (Real, then `step.index`, `walker.on_deck`,
    /// `walker.walking`) as one row of bits.
    pub fn row(&self) -> Vec<u64> {
        let mut row: Vec<u64> = self
            .get(&real_outputs())
            .into_iter()
            .map(f64::to_bits)
            .collect();
        row.push(self.get_int("step.index") as u64);
        row.push(u64::from(self.get_bool("walker.on_deck")));
        row.push(u64::from(self.get_bool("walker.walking")));
        row
    }

    /// `n` steps of `h`, the outputs after each.
    pub fn run(&mut self, n: usize, h: f64) -> Vec<Vec<u64>> {
        (0..n)
            .map(|_| {
                assert_eq!(self.step(h), OK, "{:?}", self.log.errors());
                self.row()
            })
            .collect()
    }

    pub fn reset(&mut self) -> fmi2Status {
        self.t = 0.0;
        unsafe { fmu::fmi2Reset(self.c) }
    }

    pub fn terminate(&self) -> fmi2Status {
        unsafe { fmu::fmi2Terminate(self.c) }
    }

    pub fn state(&self) -> hsi_walker::fmi::state::State {
        unsafe { (*(self.c as *const hsi_walker::fmi::instance::Instance)).state() }
    }

    /// `fmi2GetFMUstate` into a new state (must succeed).
    pub fn save(&self) -> fmi2FMUstate {
        let mut state: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(
            unsafe { fmu::fmi2GetFMUstate(self.c, &mut state) },
            OK,
            "{:?}",
            self.log.errors()
        );
        assert!(!state.is_null());
        state
    }

    pub fn restore(&self, state: fmi2FMUstate) -> fmi2Status {
        unsafe { fmu::fmi2SetFMUstate(self.c, state) }
    }

    /// `fmi2FreeFMUstate` (must succeed and clear the pointer).
    pub fn free_state(&self, mut state: fmi2FMUstate) {
        assert_eq!(unsafe { fmu::fmi2FreeFMUstate(self.c, &mut state) }, OK);
        assert!(state.is_null());
    }

    /// `fmi2SerializedFMUstateSize` and `fmi2SerializeFMUstate` (must succeed).
    pub fn serialize(&self, state: fmi2FMUstate) -> Vec<u8> {
        let mut size = 0;
        assert_eq!(
            unsafe { fmu::fmi2SerializedFMUstateSize(self.c, state, &mut size) },
            OK
        );
        let mut bytes = vec![0u8; size];
        assert_eq!(
            unsafe { fmu::fmi2SerializeFMUstate(self.c, state, bytes.as_mut_ptr().cast(), size) },
            OK
        );
        bytes
    }

    /// The serialized bytes of the instance as it is now.
    pub fn snapshot_bytes(&self) -> Vec<u8> {
        let state = self.save();
        let bytes = self.serialize(state);
        self.free_state(state);
        bytes
    }

    /// `fmi2DeSerializeFMUstate` into a new state.
    pub fn deserialize(&self, bytes: &[u8]) -> (fmi2Status, fmi2FMUstate) {
        let mut state: fmi2FMUstate = std::ptr::null_mut();
        let status = unsafe {
            fmu::fmi2DeSerializeFMUstate(self.c, bytes.as_ptr().cast(), bytes.len(), &mut state)
        };
        (status, state)
    }

    /// `fmi2LastSuccessfulTime` through `fmi2GetRealStatus`.
    pub fn fmu_time(&self) -> f64 {
        let mut time = f64::NAN;
        let status = unsafe {
            fmu::fmi2GetRealStatus(
                self.c,
                ::fmi::fmi2::binding::fmi2StatusKind_fmi2LastSuccessfulTime,
                &mut time,
            )
        };
        assert_eq!(status, OK, "{:?}", self.log.errors());
        time
    }

    /// `fmi2FreeInstance` now (the drop then does nothing).
    pub fn free(mut self) {
        unsafe { fmu::fmi2FreeInstance(self.c) };
        self.c = std::ptr::null_mut();
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { fmu::fmi2FreeInstance(self.c) };
        let _ = &self.callbacks;
    }
}

/// A master's script for determinism tests: step `k` has size
/// `script_step(k)`, and before some steps inputs change (the mass now and
/// then, the gait through the paper's three), at points unrelated to the
/// foot changes.
pub fn script_step(k: usize) -> f64 {
    [0.02, 0.05, 0.013, 0.09, 0.031][k % 5]
}

/// The inputs set before step `k` of the script.
pub fn script_inputs(k: usize) -> Vec<(&'static str, f64)> {
    let mut values = Vec::new();
    if k % 97 == 40 {
        values.push(("walker.mass", if (k / 97) % 2 == 0 { 70.0 } else { 95.0 }));
    }
    if k % 131 == 60 {
        let gait = hsi_walker::physics::Gait::PAPER_GAITS[(k / 131) % 3];
        values.extend(gait_values(&gait));
    }
    values
}

impl Fmu {
    /// Steps `range` of the script, the outputs after each.
    pub fn script(&mut self, range: std::ops::Range<usize>) -> Vec<Vec<u64>> {
        range
            .map(|k| {
                let inputs = script_inputs(k);
                if !inputs.is_empty() {
                    assert_eq!(self.set(&inputs), OK, "{:?}", self.log.errors());
                }
                assert_eq!(self.step(script_step(k)), OK, "{:?}", self.log.errors());
                self.row()
            })
            .collect()
    }
}
