//! The exported FMI 2.0 functions called in-process the way a master does:
//! a full run, the state machine, instantiation checks, refused values,
//! recovery, output derivatives, status calls and logging.

mod fmi_support;

use ::fmi::fmi2::binding::{
    fmi2StatusKind_fmi2DoStepStatus, fmi2StatusKind_fmi2LastSuccessfulTime,
    fmi2StatusKind_fmi2PendingStatus, fmi2StatusKind_fmi2Terminated, fmi2Status_fmi2Discard,
    fmi2Status_fmi2Fatal, fmi2Status_fmi2Warning, fmi2Type_fmi2ModelExchange,
};
use fmi_support::{gait_values, vr, Fmu, Instantiate, ERROR, OK};
use hsi_walker::fmi as fmu;
use hsi_walker::fmi::state::State;
use hsi_walker::physics::Gait;
use std::ffi::{CStr, CString};

#[test]
fn version_and_platform() {
    let version = unsafe { CStr::from_ptr(fmu::fmi2GetVersion()) };
    let platform = unsafe { CStr::from_ptr(fmu::fmi2GetTypesPlatform()) };
    assert_eq!(version.to_str().unwrap(), "2.0");
    assert_eq!(platform.to_str().unwrap(), "default");
}

#[test]
fn full_run_gives_finite_sensible_outputs() {
    let mut fmu = Fmu::new("full run");
    fmu.start(&[]);
    // At t = 0 the deck is at rest and the walker stands on its first foot.
    let first = fmu.get(&["eta[1]", "eta_dot[1]", "contact.point.x", "contact.point.y"]);
    assert_eq!(&first[..2], &[0.0, 0.0]);
    assert!((first[2] - 0.35).abs() < 1e-12 && (first[3] - 0.11).abs() < 1e-12);

    let h = 0.01;
    let (mut fz_sum, mut fz_count, mut on_deck_mid) = (0.0, 0, false);
    let mut last_index = 0;
    while fmu.t < 43.0 - 1e-9 {
        assert_eq!(fmu.step(h), OK, "{:?}", fmu.log.errors());
        let all = fmu.get(&fmi_support::real_outputs());
        assert!(all.iter().all(|v| v.is_finite()), "t = {}: {all:?}", fmu.t);
        let on = fmu.get_bool("walker.on_deck");
        let index = fmu.get_int("step.index");
        assert!(index >= last_index);
        last_index = index;
        if on {
            fz_sum += fmu.get(&["contact.force.z"])[0];
            fz_count += 1;
        }
        if (fmu.t - 20.0).abs() < 0.5 * h {
            on_deck_mid = on;
            let x = fmu.get(&["com.position.x"])[0];
            assert!(x > 20.0 && x < 30.0, "com at {x} m at t = 20 s");
        }
    }
    assert!(on_deck_mid, "the walker is on the deck mid-crossing");
    let mean = fz_sum / fz_count as f64;
    assert!(
        (mean + 100.0 * 9.81).abs() < 0.01 * 981.0,
        "mean contact force {mean} N"
    );
    // Past the far end the foot is off the deck and the force is zero.
    assert!(!fmu.get_bool("walker.on_deck"));
    assert_eq!(fmu.get(&["contact.force.z"])[0], 0.0);
    assert!(fmu.get(&["com.position.x"])[0] > 50.0);
    // Peak vertical response is of the order the paper shows (millimetres).
    let eta1 = fmu.get(&["eta[1]"])[0];
    assert!(eta1.abs() < 0.05);
    assert_eq!(fmu.terminate(), OK);
    // Outputs stay readable after termination.
    assert!(fmu.get(&["eta[1]"])[0].is_finite());
    assert!(fmu.log.errors().is_empty(), "{:?}", fmu.log.errors());
    assert!(fmu
        .log
        .messages()
        .iter()
        .all(|m| m.format == m.text.replace('%', "%%")));
    assert!(fmu
        .log
        .messages()
        .iter()
        .any(|m| m.category == "logEvents" && m.text.contains("foot change")));
}

#[test]
fn instantiate_checks_its_arguments() {
    let refuse = |args: Instantiate<'_>, expect: &str| {
        let log = Fmu::instantiate(args)
            .err()
            .expect("fmi2Instantiate refuses");
        let error = log.last_error();
        assert!(error.contains(expect), "{error}");
    };
    refuse(
        Instantiate {
            guid: Some("{00000000-0000-0000-0000-000000000000}".to_owned()),
            ..Default::default()
        },
        "does not match",
    );
    refuse(
        Instantiate {
            guid: None,
            ..Default::default()
        },
        "GUID NULL",
    );
    refuse(
        Instantiate {
            fmu_type: fmi2Type_fmi2ModelExchange,
            ..Default::default()
        },
        "Co-Simulation",
    );
    refuse(
        Instantiate {
            name: None,
            ..Default::default()
        },
        "instanceName",
    );
    // A GUID mismatch is reported even with logging off.
    let log = Fmu::instantiate(Instantiate {
        guid: Some("wrong".to_owned()),
        logging_on: false,
        ..Default::default()
    })
    .err()
    .unwrap();
    assert_eq!(log.errors().len(), 1);

    // NULL callbacks: NULL, no crash.
    let name = CString::new("x").unwrap();
    let guid = CString::new(fmu::models::walker::guid()).unwrap();
    let c = unsafe {
        fmu::fmi2Instantiate(
            name.as_ptr(),
            1,
            guid.as_ptr(),
            std::ptr::null(),
            std::ptr::null(),
            0,
            1,
        )
    };
    assert!(c.is_null());
}

#[test]
fn resource_locations_are_accepted_in_every_usual_form() {
    for resources in [
        None,
        Some("file:///tmp/some%20dir/resources"),
        Some("file:///tmp/some%20dir/resources/"),
        Some("file:/tmp/resources"),
        Some("file://localhost/tmp/resources/"),
        Some("http://example.org/not/local"),
        Some(""),
    ] {
        let fmu = Fmu::instantiate(Instantiate {
            resources,
            ..Default::default()
        })
        .unwrap_or_else(|log| panic!("{resources:?}: {:?}", log.errors()));
        drop(fmu);
    }
}

#[test]
fn null_logger_and_no_memory_callbacks_are_fine() {
    let log = fmi_support::Log::default();
    let mut callbacks = fmi_support::callbacks(&log);
    callbacks.logger = None;
    let name = CString::new("silent").unwrap();
    let guid = CString::new(fmu::models::walker::guid()).unwrap();
    unsafe {
        let c = fmu::fmi2Instantiate(
            name.as_ptr(),
            1,
            guid.as_ptr(),
            std::ptr::null(),
            &*callbacks,
            0,
            1,
        );
        assert!(!c.is_null());
        // Errors with nobody to tell: still fmi2Error, no crash.
        assert_eq!(fmu::fmi2DoStep(c, 0.0, 0.1, 1), ERROR);
        let bad = vr("walker.mass");
        assert_eq!(fmu::fmi2SetReal(c, &bad, 1, &f64::NAN), ERROR);
        fmu::fmi2FreeInstance(c);
    }
    // A NULL component is refused by every function.
    unsafe {
        assert_eq!(fmu::fmi2Reset(std::ptr::null_mut()), ERROR);
        assert_eq!(fmu::fmi2DoStep(std::ptr::null_mut(), 0.0, 1.0, 0), ERROR);
        fmu::fmi2FreeInstance(std::ptr::null_mut());
    }
}

#[test]
fn calls_in_the_wrong_state_are_errors_and_reset_recovers() {
    let mut fmu = Fmu::new("misuse");
    // Instantiated: no stepping, no getting, no exit.
    assert_eq!(fmu.do_step(0.0, 0.1), ERROR);
    assert!(fmu
        .log
        .last_error()
        .contains("not allowed in state Instantiated"));
    assert_eq!(fmu.state(), State::Error);
    // In Error only inspection, reset and state restore are possible.
    assert_eq!(fmu.setup(None, 0.0, None), ERROR);
    assert!(fmu.log.last_error().contains("fmi2Reset"));
    assert_eq!(fmu.enter_init(), ERROR);
    assert_eq!(fmu.reset(), OK);
    assert_eq!(fmu.state(), State::Instantiated);

    let (status, _) = fmu.try_get(&["eta[1]"]);
    assert_eq!(status, ERROR);
    assert_eq!(fmu.reset(), OK);
    assert_eq!(fmu.exit_init(), ERROR);
    assert_eq!(fmu.reset(), OK);
    assert_eq!(fmu.terminate(), ERROR);
    assert_eq!(fmu.reset(), OK);

    // A run after all that works as usual.
    fmu.start(&[]);
    assert_eq!(fmu.setup(None, 0.0, None), ERROR, "setup after init");
    assert_eq!(fmu.reset(), OK);
    fmu.start(&[]);
    assert_eq!(fmu.enter_init(), ERROR);
    assert_eq!(fmu.reset(), OK);
    fmu.start(&[]);
    fmu.run(10, 0.05);
    assert_eq!(fmu.terminate(), OK);
    assert_eq!(fmu.step(0.05), ERROR, "step after terminate");
    assert_eq!(fmu.terminate(), ERROR);
    assert_eq!(fmu.reset(), OK);
    fmu.start(&[]);
    fmu.run(10, 0.05);

    // Re-running after reset gives the same bits.
    assert_eq!(fmu.reset(), OK);
    fmu.start(&[]);
    let first = fmu.run(50, 0.05);
    assert_eq!(fmu.reset(), OK);
    fmu.start(&[]);
    assert_eq!(fmu.run(50, 0.05), first);
}

#[test]
fn a_failed_integration_leaves_the_error_state_until_reset_or_restore() {
    let mut fmu = Fmu::new("failing");
    fmu.start(&[]);
    fmu.run(20, 0.05);
    let mut saved = std::ptr::null_mut();
    assert_eq!(unsafe { fmu::fmi2GetFMUstate(fmu.c, &mut saved) }, OK);
    let t_saved = fmu.t;
    let expected = fmu.run(10, 0.05);
    unsafe { fmu::fmi2SetFMUstate(fmu.c, saved) };
    fmu.t = t_saved;
    // A valid but absurd mass makes the modal state overflow.
    assert_eq!(fmu.set(&[("walker.mass", 1e300)]), OK);
    assert_eq!(fmu.step(0.05), ERROR);
    assert!(fmu.log.last_error().contains("integration from t = 1"));
    assert_eq!(fmu.state(), State::Error);
    assert_eq!(fmu.step(0.05), ERROR);
    assert!(fmu.log.last_error().contains("not allowed in state Error"));
    // Values can still be inspected.
    assert_eq!(fmu.get(&["walker.mass"]), vec![1e300]);
    // Back to the saved state, and the run continues as before.
    assert_eq!(unsafe { fmu::fmi2SetFMUstate(fmu.c, saved) }, OK);
    assert_eq!(fmu.state(), State::StepComplete);
    assert_eq!(fmu.run(10, 0.05), expected);
    assert_eq!(unsafe { fmu::fmi2FreeFMUstate(fmu.c, &mut saved) }, OK);
    // Or reset.
    assert_eq!(fmu.set(&[("walker.mass", 1e300)]), OK);
    assert_eq!(fmu.step(0.05), ERROR);
    assert_eq!(fmu.reset(), OK);
    fmu.start(&[]);
    fmu.run(10, 0.05);
}

#[test]
fn setting_values_follows_the_variable_kind_and_the_state() {
    let mut fmu = Fmu::new("kinds");
    // Instantiated: inputs and parameters.
    assert_eq!(fmu.set(&[("deck.length", 40.0), ("walker.mass", 70.0)]), OK);
    assert_eq!(fmu.setup(Some(1e-7), 0.0, Some(30.0)), OK);
    assert_eq!(fmu.enter_init(), OK);
    // Initialization mode: still both; outputs never.
    assert_eq!(
        fmu.set(&[("deck.width", 3.0), ("gait.step_width", 0.2)]),
        OK
    );
    assert_eq!(fmu.set(&[("eta[1]", 0.0)]), ERROR);
    assert!(fmu.log.last_error().contains("eta[1] (value reference"));
    assert!(fmu.log.last_error().contains("is an output"));
    // Outputs can be read in initialization mode.
    assert_eq!(fmu.get(&["eta[1]"]), vec![0.0]);
    assert_eq!(fmu.exit_init(), OK);
    assert_eq!(
        fmu.get(&[
            "deck.length",
            "deck.width",
            "walker.mass",
            "gait.step_width"
        ]),
        vec![40.0, 3.0, 70.0, 0.2]
    );
    // Stepping: parameters are fixed.
    assert_eq!(fmu.set(&[("deck.length", 60.0)]), ERROR);
    let error = fmu.log.last_error();
    assert!(
        error.contains("deck.length") && error.contains("fixed parameter"),
        "{error}"
    );
    assert_eq!(fmu.get(&["deck.length"]), vec![40.0]);
    assert_eq!(
        fmu.state(),
        State::StepComplete,
        "a refused set changes nothing"
    );
    // Inputs can change.
    assert_eq!(fmu.set(&[("walker.mass", 90.0)]), OK);
    fmu.run(5, 0.1);

    // Integer and Boolean: outputs refused, the Boolean parameter only before
    // the end of initialization.
    let index = vr("step.index");
    let on = vr("walker.on_deck");
    let interaction = vr("walker.interaction");
    unsafe {
        assert_eq!(fmu::fmi2SetInteger(fmu.c, &index, 1, &3), ERROR);
        assert!(fmu.log.last_error().contains("step.index"));
        assert_eq!(fmu::fmi2SetBoolean(fmu.c, &on, 1, &1), ERROR);
        assert_eq!(fmu::fmi2SetBoolean(fmu.c, &interaction, 1, &0), ERROR);
        assert!(fmu.log.last_error().contains("fixed parameter"));
    }
    assert!(fmu.get_bool("walker.interaction"));
}

#[test]
fn refused_values_name_variable_value_and_range_and_keep_the_old_value() {
    let mut fmu = Fmu::new("refused");
    fmu.start(&[]);
    fmu.run(31, 0.05);
    type Case<'a> = (&'a [(&'a str, f64)], &'a [&'a str]);
    let cases: [Case; 7] = [
        (&[("walker.mass", -5.0)], &["walker.mass = -5", ">= 0 kg"]),
        (
            &[("walker.mass", f64::NAN)],
            &["walker.mass = NaN", "finite"],
        ),
        (
            &[("gait.step_length", -0.7)],
            &["gait.step_length = -0.7", "> 0"],
        ),
        (
            &[("gait.speed_dip", 3.0)],
            &["gait.speed_dip = 3", "gait.peak_speed = 1.5"],
        ),
        (
            &[("gait.peak_speed", 0.1)],
            &["gait.speed_dip = 0.4", "gait.peak_speed = 0.1"],
        ),
        (
            &[("gait.vertical_sway", 1.5)],
            &["gait.vertical_sway = 1.5", "gait.com_height"],
        ),
        (
            &[("gait.peak_speed", f64::INFINITY), ("walker.mass", 80.0)],
            &["gait.peak_speed = inf"],
        ),
    ];
    let names = [
        "walker.mass",
        "gait.step_length",
        "gait.speed_dip",
        "gait.peak_speed",
        "gait.vertical_sway",
    ];
    let before = fmu.get(&names);
    for (values, expected) in cases {
        fmu.log.clear();
        assert_eq!(fmu.set(values), ERROR, "{values:?}");
        let error = fmu.log.last_error();
        for part in expected {
            assert!(error.contains(part), "{values:?}: {error}");
        }
        assert_eq!(fmu.get(&names), before, "old values stay after {values:?}");
        assert_eq!(fmu.state(), State::StepComplete);
    }
    // The run goes on exactly as without the refused calls.
    let after = fmu.run(100, 0.05);
    let mut clean = Fmu::new("clean");
    clean.start(&[]);
    clean.run(31, 0.05);
    assert_eq!(clean.run(100, 0.05), after);
}

#[test]
fn values_before_initialization_may_be_set_in_any_order() {
    let mut fmu = Fmu::new("order");
    assert_eq!(fmu.setup(None, 0.0, None), OK);
    assert_eq!(fmu.enter_init(), OK);
    // Slow walking set dip-last: v0 = 0.3 is below the current dip for a while.
    assert_eq!(fmu.set(&[("gait.peak_speed", 0.3)]), fmi2Status_fmi2Warning);
    let warning = fmu.log.messages().last().unwrap().clone();
    assert_eq!(warning.category, "logStatusWarning");
    assert!(warning.text.contains("gait.speed_dip"), "{}", warning.text);
    // Leaving initialization now is refused (nothing changes) ...
    assert_eq!(fmu.exit_init(), ERROR);
    assert!(fmu.log.last_error().contains("gait.speed_dip = 0.4"));
    assert_eq!(fmu.state(), State::InitializationMode);
    // ... until the values form a gait.
    assert_eq!(fmu.set(&[("gait.speed_dip", 0.1)]), OK);
    assert_eq!(fmu.exit_init(), OK);
    fmu.run(20, 0.1);

    // Values that are wrong on their own are refused at once.
    let fmu = Fmu::new("at once");
    for (name, value) in [
        ("deck.length", 0.0),
        ("deck.frequency[2]", -1.4),
        ("deck.damping_ratio[3]", 1.0),
        ("gravity", f64::NAN),
        ("walker.start_time", -1.0),
        ("walker.mass", -1.0),
    ] {
        assert_eq!(fmu.set(&[(name, value)]), ERROR, "{name}");
        let error = fmu.log.last_error();
        assert!(error.contains(&format!("{name} = ")), "{error}");
        assert!(error.contains("valid is"), "{error}");
    }
    assert_eq!(fmu.state(), State::Instantiated);
}

#[test]
fn unknown_references_wrong_types_and_null_arrays_are_refused() {
    let mut fmu = Fmu::new("arrays");
    fmu.start(&[]);
    let mut value = 0.0;
    let mut int = 0;
    let mut flag = 0;
    let bad = 9999u32;
    let eta = vr("eta[1]");
    let index = vr("step.index");
    unsafe {
        assert_eq!(fmu::fmi2GetReal(fmu.c, &bad, 1, &mut value), ERROR);
        assert!(fmu
            .log
            .last_error()
            .contains("unknown value reference 9999"));
        assert_eq!(fmu::fmi2SetReal(fmu.c, &bad, 1, &1.0), ERROR);
        assert_eq!(fmu::fmi2GetInteger(fmu.c, &eta, 1, &mut int), ERROR);
        assert!(fmu
            .log
            .last_error()
            .contains("eta[1], a Real variable, not Integer"));
        assert_eq!(fmu::fmi2GetReal(fmu.c, &index, 1, &mut value), ERROR);
        assert!(fmu
            .log
            .last_error()
            .contains("an Integer variable, not Real"));
        assert_eq!(fmu::fmi2GetBoolean(fmu.c, &eta, 1, &mut flag), ERROR);
        assert_eq!(
            fmu::fmi2GetReal(fmu.c, std::ptr::null(), 2, &mut value),
            ERROR
        );
        assert!(fmu.log.last_error().contains("vr[] is NULL but nvr = 2"));
        assert_eq!(
            fmu::fmi2GetReal(fmu.c, &eta, 1, std::ptr::null_mut()),
            ERROR
        );
        assert!(fmu.log.last_error().contains("value[] is NULL"));
        assert_eq!(fmu::fmi2SetReal(fmu.c, &eta, 1, std::ptr::null()), ERROR);
        // nvr = 0 with NULL arrays is fine.
        assert_eq!(
            fmu::fmi2GetReal(fmu.c, std::ptr::null(), 0, std::ptr::null_mut()),
            OK
        );
        assert_eq!(
            fmu::fmi2SetReal(fmu.c, std::ptr::null(), 0, std::ptr::null()),
            OK
        );
        // No String variables at all.
        let mut text = std::ptr::null();
        assert_eq!(fmu::fmi2GetString(fmu.c, &eta, 1, &mut text), ERROR);
        assert!(fmu.log.last_error().contains("no String variables"));
        let s = c"x".as_ptr();
        assert_eq!(fmu::fmi2SetString(fmu.c, &bad, 1, &s), ERROR);
        assert_eq!(
            fmu::fmi2GetString(fmu.c, std::ptr::null(), 0, std::ptr::null_mut()),
            OK
        );
    }
    // None of this disturbed the instance.
    assert_eq!(fmu.state(), State::StepComplete);
    fmu.run(3, 0.1);
}

#[test]
fn do_step_checks_time_and_step() {
    let mut fmu = Fmu::new("times");
    fmu.start(&[]);
    assert_eq!(fmu.do_step(0.0, 0.0), ERROR);
    assert!(fmu.log.last_error().contains("communicationStepSize = 0"));
    assert_eq!(fmu.do_step(0.0, -0.1), ERROR);
    assert_eq!(fmu.do_step(0.0, f64::NAN), ERROR);
    assert_eq!(fmu.do_step(0.5, 0.1), ERROR);
    assert!(fmu
        .log
        .last_error()
        .contains("does not match the FMU time 0 s"));
    assert_eq!(fmu.state(), State::StepComplete);

    // A master accumulating t += h drifts by ulps; the FMU follows it.
    let h = 0.1;
    let mut t = 0.0f64;
    for k in 1..=1000 {
        assert_eq!(fmu.do_step(t, h), OK, "{:?}", fmu.log.errors());
        t += h;
        // Also a master computing t = k h is accepted.
        let alternative = k as f64 * h;
        assert!((alternative - t).abs() <= 1e-12 * t.max(1.0));
    }
    let mut now = 0.0;
    unsafe {
        assert_eq!(
            fmu::fmi2GetRealStatus(fmu.c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut now),
            OK
        );
    }
    assert_eq!(now, t, "the FMU keeps the master's sum");
    assert_eq!(
        fmu.do_step(1000.0 * h, h),
        OK,
        "t = k h is within the jitter"
    );
    let now = 1000.0 * h + h;
    assert_eq!(fmu.do_step(now + 1e-6, h), ERROR, "a real gap is not");
    assert_eq!(fmu.do_step(now, h), OK);
}

#[test]
fn start_time_and_tolerance() {
    // startTime > 0: the model is advanced from rest at t = 0.
    let mut late = Fmu::new("late");
    assert_eq!(late.setup(Some(1e-9), 2.0, Some(10.0)), OK);
    assert_eq!(late.enter_init(), OK);
    let in_init = late.get(&["com.position.x"]);
    assert_eq!(late.exit_init(), OK);
    late.t = 2.0;
    let mut early = Fmu::new("early");
    assert_eq!(early.setup(Some(1e-9), 0.0, None), OK);
    assert_eq!(early.enter_init(), OK);
    assert_eq!(early.exit_init(), OK);
    early.run(20, 0.1);
    assert_eq!(late.get(&["com.position.x"]), in_init);
    let (a, b) = (early.get(&["eta[1]"])[0], late.get(&["eta[1]"])[0]);
    assert!((a - b).abs() <= 1e-6 * a.abs(), "{a} vs {b}");
    assert_eq!(late.step(0.1), OK);
    assert_eq!(late.do_step(0.1, 0.1), ERROR, "time runs from startTime");

    let refuse = |tolerance: Option<f64>, start: f64, stop: Option<f64>, part: &str| {
        let fmu = Fmu::new("bad setup");
        assert_eq!(fmu.setup(tolerance, start, stop), ERROR);
        assert!(
            fmu.log.last_error().contains(part),
            "{}",
            fmu.log.last_error()
        );
        assert_eq!(fmu.state(), State::Instantiated);
    };
    refuse(None, -1.0, None, "startTime = -1");
    refuse(None, f64::NAN, None, "startTime = NaN");
    refuse(Some(0.0), 0.0, None, "tolerance = 0");
    refuse(Some(1.0), 0.0, None, "tolerance = 1");
    refuse(Some(f64::NAN), 0.0, None, "tolerance = NaN");
    refuse(None, 5.0, Some(4.0), "stopTime = 4");
}

/// `fmi2GetRealOutputDerivatives` of `vrs` at `orders`: status and values.
fn output_derivatives(
    fmu: &Fmu,
    vrs: &[u32],
    orders: &[i32],
) -> (::fmi::fmi2::binding::fmi2Status, Vec<f64>) {
    let mut values = vec![f64::NAN; vrs.len()];
    let status = unsafe {
        fmu::fmi2GetRealOutputDerivatives(
            fmu.c,
            vrs.as_ptr(),
            vrs.len(),
            orders.as_ptr(),
            values.as_mut_ptr(),
        )
    };
    (status, values)
}

#[test]
fn output_derivatives_are_exact_where_available() {
    let mut fmu = Fmu::new("derivatives");
    fmu.start(&[]);
    fmu.run(123, 0.05);
    let pairs = [
        ("eta[1]", 1, "eta_dot[1]"),
        ("eta[3]", 2, "eta_ddot[3]"),
        ("eta_dot[2]", 1, "eta_ddot[2]"),
        ("com.position.z", 1, "com.velocity.z"),
        ("com.position.x", 2, "com.acceleration.x"),
        ("com.velocity.y", 1, "com.acceleration.y"),
    ];
    let vrs: Vec<u32> = pairs.iter().map(|p| vr(p.0)).collect();
    let orders: Vec<i32> = pairs.iter().map(|p| p.1).collect();
    let (status, values) = output_derivatives(&fmu, &vrs, &orders);
    assert_eq!(status, OK, "{:?}", fmu.log.errors());
    let expected = fmu.get(&pairs.map(|p| p.2));
    assert_eq!(values, expected);

    let one = |name: &str, order: i32| {
        let v = vr(name);
        let mut value = f64::NAN;
        let status = unsafe { fmu::fmi2GetRealOutputDerivatives(fmu.c, &v, 1, &order, &mut value) };
        (status, value)
    };
    assert_eq!(one("contact.point.x", 1), (OK, 0.0));
    assert_eq!(one("contact.point.y", 2), (OK, 0.0));
    // Outputs without an exact derivative row get the model's rates; the
    // third derivative of eta comes out the same along both paths.
    let (status, jerk) = one("eta_ddot[1]", 1);
    assert_eq!(status, OK, "{:?}", fmu.log.errors());
    let (status, same) = one("eta_dot[1]", 2);
    assert_eq!(status, OK);
    assert!((same - jerk).abs() < 1e-6 * jerk.abs(), "{same} {jerk}");
    for (name, order) in [("eta[1]", 3), ("eta[1]", 0), ("walker.mass", 1)] {
        assert_eq!(one(name, order).0, ERROR, "{name} order {order}");
        let error = fmu.log.last_error();
        assert!(error.contains(name), "{error}");
        assert!(error.contains("available"), "{error}");
    }
    assert_eq!(fmu.state(), State::StepComplete);

    // Against central differences of the outputs 1 ms either side.
    let names = ["eta_ddot[1]", "contact.force.z", "com.acceleration.y"];
    let h = 1e-3;
    fmu.step(h);
    let rates = |fmu: &Fmu, order: i32| {
        let vrs: Vec<u32> = names.iter().map(|n| vr(n)).collect();
        let (status, values) = output_derivatives(fmu, &vrs, &vec![order; vrs.len()]);
        assert_eq!(status, OK, "{:?}", fmu.log.errors());
        values
    };
    let before = fmu.get(&names);
    fmu.step(h);
    let (middle, first, second) = (fmu.get(&names), rates(&fmu, 1), rates(&fmu, 2));
    fmu.step(h);
    let after = fmu.get(&names);
    for k in 0..names.len() {
        let slope = (after[k] - before[k]) / (2.0 * h);
        let curvature = (after[k] - 2.0 * middle[k] + before[k]) / (h * h);
        let scale = |rate: f64| 1e-3 * (rate.abs() + 1e-6 * middle[k].abs());
        assert!(
            (first[k] - slope).abs() < scale(first[k]),
            "{} {first:?} {slope}",
            names[k]
        );
        assert!(
            (second[k] - curvature).abs() < 10.0 * scale(second[k]),
            "{} {second:?} {curvature}",
            names[k]
        );
    }

    // Input derivatives are not accepted.
    let mass = vr("walker.mass");
    let status = unsafe { fmu::fmi2SetRealInputDerivatives(fmu.c, &mass, 1, &1, &0.0) };
    assert_eq!(status, ERROR);
    assert!(fmu.log.last_error().contains("canInterpolateInputs"));
}

#[test]
fn status_calls_and_unsupported_functions() {
    let mut fmu = Fmu::new("status");
    fmu.start(&[]);
    fmu.run(3, 0.25);
    unsafe {
        let mut status = OK;
        assert_eq!(
            fmu::fmi2GetStatus(fmu.c, fmi2StatusKind_fmi2DoStepStatus, &mut status),
            fmi2Status_fmi2Discard
        );
        let mut text = std::ptr::null();
        assert_eq!(
            fmu::fmi2GetStringStatus(fmu.c, fmi2StatusKind_fmi2PendingStatus, &mut text),
            fmi2Status_fmi2Discard
        );
        let mut flag = 7;
        assert_eq!(
            fmu::fmi2GetBooleanStatus(fmu.c, fmi2StatusKind_fmi2Terminated, &mut flag),
            OK
        );
        assert_eq!(flag, 0);
        let mut int = 0;
        assert_eq!(
            fmu::fmi2GetIntegerStatus(fmu.c, fmi2StatusKind_fmi2DoStepStatus, &mut int),
            fmi2Status_fmi2Discard
        );
        let mut time = 0.0;
        assert_eq!(
            fmu::fmi2GetRealStatus(fmu.c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut time),
            OK
        );
        assert_eq!(time, 0.75);
        // Only allowed in stepInProgress, which is never entered: a call the
        // state machine does not allow, like any other.
        assert_eq!(fmu::fmi2CancelStep(fmu.c), ERROR);
        assert!(fmu.log.last_error().contains("stepInProgress"));
        assert!(fmu.log.last_error().contains("no step to cancel"));
        assert_eq!(fmu.state(), State::Error);
        // No directional derivatives.
        let v = vr("eta[1]");
        let mut out = 0.0;
        assert_eq!(
            fmu::fmi2GetDirectionalDerivative(fmu.c, &v, 1, &v, 1, &1.0, &mut out),
            ERROR
        );
        assert!(fmu
            .log
            .last_error()
            .contains("providesDirectionalDerivative"));
        // Model Exchange functions exist; no state allows them.
        let mut x = [0.0; 2];
        assert_eq!(fmu::fmi2SetTime(fmu.c, 1.0), ERROR);
        assert!(fmu.log.last_error().contains("fmi2SetTime"));
        assert!(fmu.log.last_error().contains("Model Exchange"));
        assert_eq!(fmu::fmi2EnterEventMode(fmu.c), ERROR);
        assert_eq!(fmu::fmi2EnterContinuousTimeMode(fmu.c), ERROR);
        assert_eq!(fmu::fmi2GetDerivatives(fmu.c, x.as_mut_ptr(), 2), ERROR);
        assert_eq!(fmu::fmi2GetEventIndicators(fmu.c, x.as_mut_ptr(), 2), ERROR);
        assert_eq!(
            fmu::fmi2GetContinuousStates(fmu.c, x.as_mut_ptr(), 2),
            ERROR
        );
        assert_eq!(fmu::fmi2SetContinuousStates(fmu.c, x.as_ptr(), 2), ERROR);
        assert_eq!(
            fmu::fmi2GetNominalsOfContinuousStates(fmu.c, x.as_mut_ptr(), 2),
            ERROR
        );
        let mut info = ::fmi::fmi2::binding::fmi2EventInfo::default();
        assert_eq!(fmu::fmi2NewDiscreteStates(fmu.c, &mut info), ERROR);
        let (mut a, mut b) = (0, 0);
        assert_eq!(
            fmu::fmi2CompletedIntegratorStep(fmu.c, 0, &mut a, &mut b),
            ERROR
        );
    }
    // Status calls are not allowed before initialization ends.
    assert_eq!(fmu.reset(), OK);
    let mut time = 0.0;
    unsafe {
        assert_eq!(
            fmu::fmi2GetRealStatus(fmu.c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut time),
            ERROR
        );
    }
    let _ = fmi2Status_fmi2Fatal;
}

#[test]
fn debug_logging_categories() {
    let mut fmu = Fmu::instantiate(Instantiate {
        logging_on: false,
        ..Default::default()
    })
    .unwrap();
    fmu.start(&[]);
    fmu.run(30, 0.05);
    assert!(
        fmu.log.messages().is_empty(),
        "only errors when logging is off"
    );
    assert_eq!(fmu.do_step(99.0, 0.1), ERROR);
    let messages = fmu.log.messages();
    assert_eq!(messages.len(), 1);
    assert_eq!(messages[0].category, "logStatusError");
    assert_eq!(messages[0].instance, "walker");
    assert_eq!(messages[0].format, messages[0].text.replace('%', "%%"));

    let categories = [c"logEvents".as_ptr()];
    unsafe {
        assert_eq!(
            fmu::fmi2SetDebugLogging(fmu.c, 1, 1, categories.as_ptr()),
            OK
        );
    }
    fmu.log.clear();
    fmu.run(30, 0.05);
    assert!(fmu.log.messages().iter().all(|m| m.category == "logEvents"));
    assert!(!fmu.log.messages().is_empty());
    // Only logEvents is on now: errors are not reported.
    fmu.log.clear();
    assert_eq!(fmu.do_step(99.0, 0.1), ERROR);
    assert!(fmu.log.messages().is_empty());
    unsafe {
        // All on, then all off.
        assert_eq!(fmu::fmi2SetDebugLogging(fmu.c, 1, 0, std::ptr::null()), OK);
        let unknown = [c"logNonsense".as_ptr()];
        assert_eq!(
            fmu::fmi2SetDebugLogging(fmu.c, 1, 1, unknown.as_ptr()),
            fmi2Status_fmi2Warning
        );
        assert!(fmu
            .log
            .messages()
            .last()
            .unwrap()
            .text
            .contains("logNonsense"));
        assert_eq!(fmu::fmi2SetDebugLogging(fmu.c, 0, 0, std::ptr::null()), OK);
        fmu.log.clear();
        assert_eq!(fmu.do_step(99.0, 0.1), ERROR);
        assert!(fmu.log.messages().is_empty());
        assert_eq!(
            fmu::fmi2SetDebugLogging(fmu.c, 1, 2, std::ptr::null()),
            ERROR
        );
    }
    // A '%' in a message is not a format directive.
    let mut fmu = Fmu::new("100% sure");
    assert_eq!(fmu.do_step(0.0, 1.0), ERROR);
    assert_eq!(fmu.log.messages().last().unwrap().instance, "100% sure");
    fmu.reset();
}

#[test]
fn inputs_change_during_the_run() {
    let mut fmu = Fmu::new("inputs");
    fmu.start(&[]);
    fmu.run(100, 0.05);
    // A new mass acts at once on the force.
    let before = fmu.get(&["contact.force.z", "eta[1]", "eta_ddot[1]"]);
    assert_eq!(fmu.set(&[("walker.mass", 50.0)]), OK);
    let after = fmu.get(&["contact.force.z", "eta[1]", "eta_ddot[1]"]);
    assert_ne!(after[0], before[0]);
    assert_ne!(after[2], before[2]);
    assert_eq!(after[1], before[1], "the modal state does not jump");
    // A new gait acts from the next foot change: the stance foot stays.
    let foot = fmu.get(&["contact.point.x", "contact.point.y"]);
    let index = fmu.get_int("step.index");
    assert_eq!(fmu.set(&gait_values(&Gait::PAPER_FAST)), OK);
    assert_eq!(fmu.get(&["contact.point.x", "contact.point.y"]), foot);
    assert_eq!(fmu.get(&["gait.peak_speed"]), vec![2.0]);
    while fmu.get_int("step.index") == index {
        fmu.run(1, 0.01);
    }
    let next = fmu.get(&["contact.point.x", "contact.point.y"]);
    let fast = Gait::PAPER_FAST;
    assert!((next[0] - foot[0] - 0.5 * 0.7 - 0.5 * fast.step_length).abs() < 1e-9);
    assert!((next[1].abs() - 0.5 * fast.step_width).abs() < 1e-12);
}
