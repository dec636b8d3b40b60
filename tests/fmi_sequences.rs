//! Random sequences of FMI calls with random arguments, valid and not:
//! value references known and unknown, values in range, out of range and
//! NaN, step sizes positive, zero, negative and NaN, communication points
//! right and wrong, FMU states saved, restored, freed, serialized and
//! deserialized (whole or damaged), reset, terminate, calls no state
//! allows.
//!
//! After every call the status must be the one a small model of the
//! standard's state machine predicts (written here, independently of the
//! FMU's `src/fmi/state.rs`), the instance must be in the predicted state,
//! nothing may panic across the boundary (a caught panic would show as an
//! unpredicted `fmi2Fatal`), and after an `fmi2OK` every Real output must
//! be finite wherever outputs may be read. The FMU time reported by
//! `fmi2GetRealStatus` must be exactly the one the model computes.

mod fmi_support;

use ::fmi::fmi2::binding::{fmi2FMUstate, fmi2Status, fmi2StatusKind_fmi2LastSuccessfulTime};
use fmi_support::calls::Machine;
use fmi_support::{Fmu, ERROR, OK};
use hsi_walker::fmi as fmu;
use hsi_walker::fmi::framework::{Causality, ValueType};
use hsi_walker::fmi::models::walker::VARIABLES;
use proptest::prelude::*;
use proptest::sample::Index;
use proptest::test_runner::{Config, TestRunner};
use std::sync::atomic::{AtomicUsize, Ordering};

/// Values every combination of which is a valid configuration, per
/// variable (a value drawn from here is never refused, alone or together).
fn safe_interval(name: &str) -> Option<(f64, f64)> {
    Some(match name {
        "walker.mass" => (0.0, 150.0),
        "gait.step_length" => (0.4, 1.0),
        "gait.step_width" => (0.0, 0.3),
        "gait.lateral_offset" => (-0.5, 0.5),
        "gait.lateral_sway" => (0.0, 0.05),
        "gait.com_height" => (0.9, 1.1),
        "gait.vertical_sway" => (0.0, 0.05),
        "gait.peak_speed" => (1.0, 2.0),
        "gait.speed_dip" => (0.0, 0.5),
        "walker.start_position" => (-5.0, 5.0),
        "walker.start_time" => (0.0, 3.0),
        "deck.length" => (20.0, 80.0),
        "deck.width" => (2.0, 6.0),
        "deck.mass_per_area" => (100.0, 400.0),
        "gravity" => (9.0, 10.0),
        _ if name.starts_with("deck.frequency") => (0.5, 3.0),
        _ if name.starts_with("deck.damping_ratio") => (0.0, 0.05),
        _ => return None,
    })
}

const BAD: [f64; 4] = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -1.0];

/// A value for `vr`: from its safe interval, or one of [`BAD`].
#[derive(Clone, Copy, Debug)]
struct Value {
    safe: bool,
    fraction: f64,
    bad: usize,
}

impl Value {
    fn for_vr(self, vr: u32) -> f64 {
        let interval = VARIABLES
            .get(vr as usize)
            .and_then(|v| safe_interval(v.name));
        match interval {
            Some((lo, hi)) if self.safe => lo + self.fraction * (hi - lo),
            _ => BAD[self.bad % BAD.len()],
        }
    }
}

#[derive(Clone, Copy, Debug)]
enum Point {
    Now,
    Off(f64),
    NaN,
}

#[derive(Clone, Debug)]
enum Damage {
    None,
    Truncate(Index),
    Guid(Index),
    Random(Vec<u8>),
}

#[derive(Clone, Debug)]
enum Op {
    /// The call a master would make next in the current state (setup or
    /// enter initialization, exit it, a step of `h`, reset after
    /// terminating, and out of Error through a saved state or a reset), so
    /// that sequences get far beyond the first misuse.
    Advance {
        pick: Index,
        h: f64,
    },
    Setup {
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    },
    EnterInit,
    ExitInit,
    Terminate,
    Reset,
    SetReals(Vec<(u32, Value)>),
    SetInteraction(bool),
    GetReals(Vec<u32>),
    GetInteger(u32),
    GetBoolean(u32),
    DoStep {
        point: Point,
        h: f64,
    },
    LastTime,
    GetState,
    SetState(Index),
    FreeState(Index),
    Serialize(Index),
    Deserialize(Index, Damage),
    CancelStep,
    SetTime,
    Logging(bool),
}

fn value_reference() -> impl Strategy<Value = u32> {
    let n = VARIABLES.len() as u32;
    prop_oneof![
        10 => 0..n,
        1 => n..n + 100,
        1 => Just(u32::MAX),
    ]
}

fn real_reference() -> impl Strategy<Value = u32> {
    let settable: Vec<u32> = VARIABLES
        .iter()
        .filter(|v| safe_interval(v.name).is_some())
        .map(|v| v.vr)
        .collect();
    prop_oneof![3 => proptest::sample::select(settable), 1 => value_reference()]
}

fn value() -> impl Strategy<Value = Value> {
    (proptest::bool::weighted(0.8), 0.0..=1.0f64, 0..BAD.len()).prop_map(|(safe, fraction, bad)| {
        Value {
            safe,
            fraction,
            bad,
        }
    })
}

fn step_size() -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => 1e-4..0.5f64,
        1 => Just(0.0),
        1 => -1.0..0.0f64,
        1 => prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(f64::NEG_INFINITY)],
    ]
}

fn point() -> impl Strategy<Value = Point> {
    prop_oneof![
        8 => Just(Point::Now),
        1 => prop_oneof![1e-6..10.0f64, -10.0..-1e-6f64].prop_map(Point::Off),
        1 => Just(Point::NaN),
    ]
}

fn setup() -> impl Strategy<Value = Op> {
    let tolerance = prop_oneof![
        3 => Just(None),
        3 => (1e-9..1e-6f64).prop_map(Some),
        1 => prop_oneof![Just(0.0), Just(2.0), Just(f64::NAN)].prop_map(Some),
    ];
    let start = prop_oneof![6 => 0.0..2.0f64, 1 => Just(-1.0), 1 => Just(f64::NAN)];
    let stop = prop_oneof![
        3 => Just(None),
        2 => (0.5..20.0f64).prop_map(Some),
        1 => Just(Some(-5.0)),
    ];
    (tolerance, start, stop).prop_map(|(tolerance, start, stop)| Op::Setup {
        tolerance,
        start,
        // A stop time relative to the start (negative: before it).
        stop: stop.map(|s| start + s),
    })
}

fn damage() -> impl Strategy<Value = Damage> {
    prop_oneof![
        4 => Just(Damage::None),
        1 => any::<Index>().prop_map(Damage::Truncate),
        1 => any::<Index>().prop_map(Damage::Guid),
        1 => proptest::collection::vec(any::<u8>(), 0..200).prop_map(Damage::Random),
    ]
}

fn op() -> impl Strategy<Value = Op> {
    prop_oneof![
        50 => (any::<Index>(), 1e-3..0.5f64).prop_map(|(pick, h)| Op::Advance { pick, h }),
        1 => setup(),
        1 => Just(Op::EnterInit),
        1 => Just(Op::ExitInit),
        1 => Just(Op::Terminate),
        1 => Just(Op::Reset),
        3 => proptest::collection::vec((real_reference(), value()), 0..4).prop_map(Op::SetReals),
        1 => any::<bool>().prop_map(Op::SetInteraction),
        2 => proptest::collection::vec(value_reference(), 0..4).prop_map(Op::GetReals),
        1 => value_reference().prop_map(Op::GetInteger),
        1 => value_reference().prop_map(Op::GetBoolean),
        8 => (point(), step_size()).prop_map(|(point, h)| Op::DoStep { point, h }),
        1 => Just(Op::LastTime),
        2 => Just(Op::GetState),
        2 => any::<Index>().prop_map(Op::SetState),
        1 => any::<Index>().prop_map(Op::FreeState),
        1 => any::<Index>().prop_map(Op::Serialize),
        2 => (any::<Index>(), damage()).prop_map(|(i, d)| Op::Deserialize(i, d)),
        1 => Just(Op::CancelStep),
        1 => Just(Op::SetTime),
        1 => any::<bool>().prop_map(Op::Logging),
    ]
}

/// What the model knows of the instance: the state machine state, the FMU
/// time and the stop time.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Model {
    state: Machine,
    time: f64,
    stop: Option<f64>,
}

impl Model {
    fn new() -> Model {
        Model {
            state: Machine::Instantiated,
            time: 0.0,
            stop: None,
        }
    }

    /// `allowed`: the states in which the standard allows the call. A call
    /// outside them is an error that puts the instance in the Error state.
    fn admit(&mut self, allowed: &[Machine]) -> bool {
        if allowed.contains(&self.state) {
            true
        } else {
            self.state = Machine::Error;
            false
        }
    }
}

use Machine::{
    Error as E, InitializationMode as N, Instantiated as I, StepComplete as C, Terminated as T,
};

/// Whether `fmi2SetReal` of these values is accepted in `state`: known Real
/// variables that may be set in that state (inputs always, parameters
/// before the end of initialization), each value within the variable's
/// range. The safe values are also valid together.
fn reals_accepted(pairs: &[(u32, f64)], state: Machine) -> bool {
    pairs
        .iter()
        .all(|&(vr, value)| match VARIABLES.get(vr as usize) {
            Some(var) => {
                var.value_type == ValueType::Real
                    && match var.causality {
                        Causality::Input => true,
                        Causality::Parameter => state != C,
                        Causality::Output => false,
                    }
                    && var.range.contains(value)
            }
            None => false,
        })
}

fn is(vr: u32, value_type: ValueType) -> bool {
    VARIABLES
        .get(vr as usize)
        .is_some_and(|v| v.value_type == value_type)
}

static CASES: AtomicUsize = AtomicUsize::new(0);
static CALLS: AtomicUsize = AtomicUsize::new(0);
/// Successful fmi2DoStep calls, and cases that reached StepComplete.
static STEPS: AtomicUsize = AtomicUsize::new(0);
static STEPPING: AtomicUsize = AtomicUsize::new(0);

/// One sequence: runs each call, predicting and checking it.
struct Run {
    fmu: Fmu,
    model: Model,
    states: Vec<(fmi2FMUstate, Model)>,
    blobs: Vec<(Vec<u8>, Model)>,
    calls: usize,
    /// Successful fmi2DoStep calls.
    steps: usize,
}

impl Run {
    fn new() -> Run {
        Run {
            fmu: Fmu::new("sequence"),
            model: Model::new(),
            states: Vec::new(),
            blobs: Vec::new(),
            calls: 0,
            steps: 0,
        }
    }

    fn call(&mut self, f: impl FnOnce(&Fmu) -> fmi2Status) -> fmi2Status {
        self.calls += 1;
        f(&self.fmu)
    }

    /// Runs `op`; returns the status and the predicted status.
    fn apply(&mut self, op: &Op) -> (fmi2Status, fmi2Status) {
        if let Op::Advance { pick, h } = op {
            let next = match self.model.state {
                I if pick.index(2) == 0 => Op::Setup {
                    tolerance: None,
                    start: 0.0,
                    stop: None,
                },
                I => Op::EnterInit,
                N => Op::ExitInit,
                C => Op::DoStep {
                    point: Point::Now,
                    h: *h,
                },
                T => Op::Reset,
                E if !self.states.is_empty() && pick.index(3) > 0 => Op::SetState(*pick),
                E => Op::Reset,
            };
            return self.apply(&next);
        }
        let m = &mut self.model;
        let c = self.fmu.c;
        match op {
            Op::Advance { .. } => unreachable!("resolved above"),
            Op::Setup {
                tolerance,
                start,
                stop,
            } => {
                let (tolerance, start, stop) = (*tolerance, *start, *stop);
                let valid = tolerance.is_none_or(|t| t > 0.0 && t < 1.0)
                    && start.is_finite()
                    && start >= 0.0
                    && stop.is_none_or(|s| s >= start);
                let expect = if m.admit(&[I]) && valid {
                    m.time = start;
                    m.stop = stop;
                    OK
                } else {
                    ERROR
                };
                (self.call(|f| f.setup(tolerance, start, stop)), expect)
            }
            Op::EnterInit => {
                let expect = if m.admit(&[I]) {
                    m.state = N;
                    OK
                } else {
                    ERROR
                };
                (self.call(Fmu::enter_init), expect)
            }
            Op::ExitInit => {
                let expect = if m.admit(&[N]) {
                    m.state = C;
                    OK
                } else {
                    ERROR
                };
                (self.call(Fmu::exit_init), expect)
            }
            Op::Terminate => {
                let expect = if m.admit(&[C]) {
                    m.state = T;
                    OK
                } else {
                    ERROR
                };
                (self.call(Fmu::terminate), expect)
            }
            Op::Reset => {
                *m = Model::new();
                self.calls += 1;
                (unsafe { fmu::fmi2Reset(c) }, OK)
            }
            Op::SetReals(pairs) => {
                let pairs: Vec<(u32, f64)> =
                    pairs.iter().map(|&(vr, v)| (vr, v.for_vr(vr))).collect();
                let state = m.state;
                let expect = if m.admit(&[I, N, C]) && reals_accepted(&pairs, state) {
                    OK
                } else {
                    ERROR
                };
                let vrs: Vec<u32> = pairs.iter().map(|p| p.0).collect();
                let values: Vec<f64> = pairs.iter().map(|p| p.1).collect();
                let status = self.call(|f| unsafe {
                    fmu::fmi2SetReal(f.c, vrs.as_ptr(), vrs.len(), values.as_ptr())
                });
                (status, expect)
            }
            Op::SetInteraction(on) => {
                let state = m.state;
                let expect = if m.admit(&[I, N, C]) && state != C {
                    OK
                } else {
                    ERROR
                };
                let vr = fmi_support::vr("walker.interaction");
                let value = i32::from(*on);
                let status = self.call(|f| unsafe { fmu::fmi2SetBoolean(f.c, &vr, 1, &value) });
                (status, expect)
            }
            Op::GetReals(vrs) => {
                let known = vrs.iter().all(|&vr| is(vr, ValueType::Real));
                let expect = if m.admit(&[N, C, T, E]) && known {
                    OK
                } else {
                    ERROR
                };
                let mut values = vec![0.0; vrs.len()];
                let status = self.call(|f| unsafe {
                    fmu::fmi2GetReal(f.c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr())
                });
                if status == OK {
                    assert!(values.iter().all(|v| v.is_finite()), "{vrs:?}: {values:?}");
                }
                (status, expect)
            }
            Op::GetInteger(vr) => {
                let expect = if m.admit(&[N, C, T, E]) && is(*vr, ValueType::Integer) {
                    OK
                } else {
                    ERROR
                };
                let mut value = -1;
                (
                    self.call(|f| unsafe { fmu::fmi2GetInteger(f.c, vr, 1, &mut value) }),
                    expect,
                )
            }
            Op::GetBoolean(vr) => {
                let expect = if m.admit(&[N, C, T, E]) && is(*vr, ValueType::Boolean) {
                    OK
                } else {
                    ERROR
                };
                let mut value = -1;
                let status = self.call(|f| unsafe { fmu::fmi2GetBoolean(f.c, vr, 1, &mut value) });
                if status == OK {
                    assert!(value == 0 || value == 1);
                }
                (status, expect)
            }
            Op::DoStep { point, h } => {
                let current = match *point {
                    Point::Now => m.time,
                    Point::Off(delta) => m.time + delta,
                    Point::NaN => f64::NAN,
                };
                let h = *h;
                let end = current + h;
                let past_stop = m
                    .stop
                    .is_some_and(|stop| end > stop + 1e-12 * stop.abs().max(1.0));
                let expect = if !m.admit(&[C]) {
                    ERROR
                } else if matches!(point, Point::Now) && h > 0.0 && h.is_finite() && !past_stop {
                    m.time = end;
                    OK
                } else {
                    ERROR
                };
                let status = self.call(|f| f.do_step(current, h));
                self.steps += usize::from(status == OK);
                (status, expect)
            }
            Op::LastTime => {
                let expect = if m.admit(&[C, T]) { OK } else { ERROR };
                let mut time = f64::NAN;
                let status = self.call(|f| unsafe {
                    fmu::fmi2GetRealStatus(f.c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut time)
                });
                if status == OK {
                    assert_eq!(time.to_bits(), self.model.time.to_bits(), "the FMU time");
                }
                (status, expect)
            }
            Op::GetState => {
                let now = *m;
                let mut state: fmi2FMUstate = std::ptr::null_mut();
                let status = self.call(|f| unsafe { fmu::fmi2GetFMUstate(f.c, &mut state) });
                if status == OK {
                    self.states.push((state, now));
                }
                (status, OK)
            }
            Op::SetState(i) => {
                if self.states.is_empty() {
                    let status = self.call(|f| f.restore(std::ptr::null_mut()));
                    return (status, ERROR);
                }
                let (state, saved) = self.states[i.index(self.states.len())];
                *m = saved;
                (self.call(|f| f.restore(state)), OK)
            }
            Op::FreeState(i) => {
                let mut state = if self.states.is_empty() {
                    std::ptr::null_mut()
                } else {
                    self.states.swap_remove(i.index(self.states.len())).0
                };
                let status = self.call(|f| unsafe { fmu::fmi2FreeFMUstate(f.c, &mut state) });
                assert!(state.is_null());
                (status, OK)
            }
            Op::Serialize(i) => {
                if self.states.is_empty() {
                    let mut size = 0;
                    let status = self.call(|f| unsafe {
                        fmu::fmi2SerializedFMUstateSize(f.c, std::ptr::null_mut(), &mut size)
                    });
                    return (status, ERROR);
                }
                let (state, saved) = self.states[i.index(self.states.len())];
                self.calls += 2;
                self.blobs.push((self.fmu.serialize(state), saved));
                (OK, OK)
            }
            Op::Deserialize(i, damage) => {
                let (bytes, saved, expect) = match (self.blobs.is_empty(), damage) {
                    (true, _) | (false, Damage::Random(_)) => {
                        let random = match damage {
                            Damage::Random(bytes) => bytes.clone(),
                            _ => b"HSIWALKR".to_vec(),
                        };
                        (random, *m, ERROR)
                    }
                    (false, damage) => {
                        let (bytes, saved) = &self.blobs[i.index(self.blobs.len())];
                        match damage {
                            Damage::None => (bytes.clone(), *saved, OK),
                            Damage::Truncate(at) => {
                                (bytes[..at.index(bytes.len())].to_vec(), *saved, ERROR)
                            }
                            Damage::Guid(at) => {
                                let mut forged = bytes.clone();
                                let n = u64::from_le_bytes(forged[12..20].try_into().unwrap());
                                forged[20 + at.index(n as usize)] ^= 0x20;
                                (forged, *saved, ERROR)
                            }
                            Damage::Random(_) => unreachable!(),
                        }
                    }
                };
                self.calls += 1;
                let (status, state) = self.fmu.deserialize(&bytes);
                if status == OK {
                    self.states.push((state, saved));
                } else {
                    assert!(state.is_null());
                }
                (status, expect)
            }
            Op::CancelStep => {
                m.admit(&[]);
                (self.call(|f| unsafe { fmu::fmi2CancelStep(f.c) }), ERROR)
            }
            Op::SetTime => {
                m.admit(&[]);
                (self.call(|f| unsafe { fmu::fmi2SetTime(f.c, 1.0) }), ERROR)
            }
            Op::Logging(all) => {
                let status = if *all {
                    self.call(|f| unsafe { fmu::fmi2SetDebugLogging(f.c, 1, 0, std::ptr::null()) })
                } else {
                    let categories = [c"logStatusError".as_ptr(), c"logStatusFatal".as_ptr()];
                    self.call(|f| unsafe {
                        fmu::fmi2SetDebugLogging(f.c, 1, 2, categories.as_ptr())
                    })
                };
                (status, OK)
            }
        }
    }

    /// After an fmi2OK, every Real output is finite where they may be read.
    fn check_outputs(&mut self) {
        if !matches!(self.model.state, N | C | T | E) {
            return;
        }
        self.calls += 1;
        let (status, values) = self.fmu.try_get(&fmi_support::real_outputs());
        assert_eq!(status, OK, "{:?}", self.fmu.log.errors());
        assert!(values.iter().all(|v| v.is_finite()), "{values:?}");
    }

    fn finish(self) -> usize {
        for (state, _) in &self.states {
            self.fmu.free_state(*state);
        }
        self.calls + self.states.len() + 1
    }
}

fn run(ops: &[Op]) -> Result<(), TestCaseError> {
    let mut run = Run::new();
    let mut stepping = false;
    for (k, op) in ops.iter().enumerate() {
        let (status, expected) = run.apply(op);
        prop_assert_eq!(
            status,
            expected,
            "call {} {:?} in a sequence; last messages: {:?}",
            k,
            op,
            run.fmu
                .log
                .messages()
                .iter()
                .rev()
                .take(3)
                .collect::<Vec<_>>()
        );
        prop_assert_eq!(
            run.fmu.state(),
            run.model.state.observed(),
            "after call {} {:?}",
            k,
            op
        );
        if status == OK {
            run.check_outputs();
        }
        stepping |= run.model.state == C;
    }
    STEPS.fetch_add(run.steps, Ordering::Relaxed);
    let calls = run.finish();
    STEPPING.fetch_add(usize::from(stepping), Ordering::Relaxed);
    CASES.fetch_add(1, Ordering::Relaxed);
    CALLS.fetch_add(calls, Ordering::Relaxed);
    Ok(())
}

#[test]
fn random_call_sequences_follow_the_state_machine() {
    let config = Config {
        cases: 500,
        ..Config::default()
    };
    let mut runner = TestRunner::new(config);
    let started = std::time::Instant::now();
    let result = runner.run(&proptest::collection::vec(op(), 1..=50), |ops| run(&ops));
    if let Err(e) = result {
        panic!("{e}");
    }
    let (cases, steps) = (CASES.load(Ordering::Relaxed), STEPS.load(Ordering::Relaxed));
    let stepping = STEPPING.load(Ordering::Relaxed);
    eprintln!(
        "call sequences: {cases} cases, {} FMI calls in {:.1} s; {stepping} cases reached \
         StepComplete, {steps} steps succeeded",
        CALLS.load(Ordering::Relaxed),
        started.elapsed().as_secs_f64()
    );
    assert!(stepping * 3 > cases, "too few sequences get to step");
}
