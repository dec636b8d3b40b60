//! Log messages reach every kind of importer logger as their exact text: the
//! FMU passes the text as the format with every `%` doubled and no
//! arguments. A logger that formats (here the fmi crate's C logger, which
//! runs `vsnprintf`) prints the text; one that shows the format as it is
//! sees the text with `%%` for each `%`.

mod fmi_support;

use ::fmi::fmi2::binding::{
    fmi2Boolean, fmi2CallbackFunctions, fmi2Component, fmi2Type_fmi2CoSimulation,
};
use fmi_support::{Fmu, Instantiate};
use hsi_walker::fmi as fmu;
use std::ffi::CString;
use std::sync::Mutex;

/// A GUID full of printf directives; the FMU quotes it when it refuses it.
const PERCENT_GUID: &str = "50% %s %% %d %n";

/// Every record the fmi crate's logger passed to the `log` facade:
/// (target = instance name, level, text).
static RECORDS: Mutex<Vec<(String, log::Level, String)>> = Mutex::new(Vec::new());

struct Capture;

impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata<'_>) -> bool {
        true
    }
    fn log(&self, record: &log::Record<'_>) {
        RECORDS.lock().unwrap().push((
            record.target().to_owned(),
            record.level(),
            record.args().to_string(),
        ));
    }
    fn flush(&self) {}
}

fn capture() {
    static INSTALL: std::sync::Once = std::sync::Once::new();
    INSTALL.call_once(|| {
        log::set_logger(&Capture).unwrap();
        log::set_max_level(log::LevelFilter::Trace);
    });
}

fn records_of(instance: &str) -> Vec<(log::Level, String)> {
    RECORDS
        .lock()
        .unwrap()
        .iter()
        .filter(|r| r.0 == instance)
        .map(|r| (r.1, r.2.clone()))
        .collect()
}

/// `fmi2Instantiate` with the fmi crate's formatting logger.
fn instantiate_formatting(name: &str, guid: &str) -> fmi2Component {
    capture();
    let callbacks = fmi2CallbackFunctions {
        logger: Some(::fmi::fmi2::binding::logger::callback_logger_handler),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    };
    let name = CString::new(name).unwrap();
    let guid = CString::new(guid).unwrap();
    // SAFETY: every pointer is valid for the call; the FMU keeps none of
    // the callbacks' memory, only the logger function and the environment.
    unsafe {
        fmu::fmi2Instantiate(
            name.as_ptr(),
            fmi2Type_fmi2CoSimulation,
            guid.as_ptr(),
            std::ptr::null(),
            &callbacks,
            0,
            fmi2Boolean::from(true),
        )
    }
}

#[test]
fn a_formatting_logger_prints_the_exact_text() {
    let c = instantiate_formatting("formatting 100%", PERCENT_GUID);
    assert!(c.is_null());
    let records = records_of("formatting 100%");
    assert_eq!(records.len(), 1, "{records:?}");
    let (level, text) = &records[0];
    assert_eq!(*level, log::Level::Error);
    assert!(
        text.starts_with(&format!(
            "fmi2Instantiate: GUID \"{PERCENT_GUID}\" does not match"
        )),
        "{text}"
    );
    // No `%` added or lost anywhere else in the message either.
    assert_eq!(
        text.matches('%').count(),
        PERCENT_GUID.matches('%').count(),
        "{text}"
    );

    // A message of a running instance: an unknown log category.
    let c = instantiate_formatting("formatting", &fmu::models::walker::guid());
    assert!(!c.is_null());
    let category = CString::new("log%s%%").unwrap();
    let categories = [category.as_ptr()];
    // SAFETY: `c` is a live instance; the array holds one valid C string.
    let status = unsafe { fmu::fmi2SetDebugLogging(c, 1, 1, categories.as_ptr()) };
    assert_eq!(status, fmi_support::warning());
    // SAFETY: `c` is live and not used afterwards.
    unsafe { fmu::fmi2FreeInstance(c) };
    let records = records_of("formatting");
    assert!(
        records
            .iter()
            .any(|(level, text)| *level == log::Level::Warn
                && text == "fmi2SetDebugLogging: unknown log categories ignored: log%s%%"),
        "{records:?}"
    );
}

#[test]
fn a_logger_that_does_not_format_sees_every_percent_doubled() {
    let log = Fmu::instantiate(Instantiate {
        guid: Some(PERCENT_GUID.to_owned()),
        ..Default::default()
    })
    .err()
    .expect("a foreign GUID is refused");
    let messages = log.messages();
    assert_eq!(messages.len(), 1);
    let doubled = PERCENT_GUID.replace('%', "%%");
    assert_eq!(doubled, "50%% %%s %%%% %%d %%n");
    assert!(
        messages[0].format.starts_with(&format!(
            "fmi2Instantiate: GUID \"{doubled}\" does not match"
        )),
        "{}",
        messages[0].format
    );
    assert!(!messages[0].format.contains("%s\""));
}
