//! A GUID that does not fit is checked against the model whose binary the
//! importer loaded: the same library, copied as `HsiDeck.so` (as
//! `./build-fmu` packages it), refuses HsiWalker's GUID and a stranger's by
//! naming HsiDeck and HsiDeck's GUID, and accepts HsiDeck's own.

mod fmi_support;

use ::fmi::fmi2::binding::{
    fmi2Boolean, fmi2CallbackFunctions, fmi2Component, fmi2String, fmi2Type,
    fmi2Type_fmi2CoSimulation,
};
use fmi_support::{callbacks, Log};
use hsi_walker::fmi::models;
use std::ffi::{CStr, CString};
use std::path::PathBuf;

type Instantiate = unsafe extern "C" fn(
    fmi2String,
    fmi2Type,
    fmi2String,
    fmi2String,
    *const fmi2CallbackFunctions,
    fmi2Boolean,
    fmi2Boolean,
) -> fmi2Component;
type FreeInstance = unsafe extern "C" fn(fmi2Component);

/// The library built with this test (the cdylib beside the test binary),
/// copied to a directory of its own under the name `model`.so and loaded.
fn load_as(model: &str) -> (Instantiate, FreeInstance) {
    let deps = std::env::current_exe()
        .unwrap()
        .parent()
        .unwrap()
        .to_owned();
    let built = deps.join("libhsi_walker.so");
    assert!(
        built.exists(),
        "{} is built with the tests",
        built.display()
    );
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("fmi_guid-{model}"));
    std::fs::create_dir_all(&dir).unwrap();
    let copy = dir.join(format!("{model}.so"));
    std::fs::copy(&built, &copy).unwrap();
    let path = CString::new(copy.to_str().unwrap()).unwrap();
    // SAFETY: a NUL-terminated path; the library's initialisers are Rust's.
    let library = unsafe { libc::dlopen(path.as_ptr(), libc::RTLD_NOW | libc::RTLD_LOCAL) };
    assert!(!library.is_null(), "dlopen {}", copy.display());
    let symbol = |name: &CStr| {
        // SAFETY: `library` is a live handle; `name` is NUL-terminated.
        let address = unsafe { libc::dlsym(library, name.as_ptr()) };
        assert!(!address.is_null(), "{name:?}");
        address
    };
    // The library stays loaded (it registers thread-local destructors).
    // SAFETY: the exported functions have exactly these C signatures.
    unsafe {
        (
            std::mem::transmute::<*mut libc::c_void, Instantiate>(symbol(c"fmi2Instantiate")),
            std::mem::transmute::<*mut libc::c_void, FreeInstance>(symbol(c"fmi2FreeInstance")),
        )
    }
}

/// `fmi2Instantiate` through `instantiate`: the instance, and the log.
fn instantiate(instantiate: Instantiate, guid: &str) -> (fmi2Component, Box<Log>) {
    let log = Box::<Log>::default();
    let callbacks = callbacks(&log);
    let guid = CString::new(guid).unwrap();
    // SAFETY: valid strings and callbacks; `log` outlives the instance,
    // which the caller frees before dropping it.
    let c = unsafe {
        instantiate(
            c"deck".as_ptr(),
            fmi2Type_fmi2CoSimulation,
            guid.as_ptr(),
            std::ptr::null(),
            &*callbacks,
            0,
            1,
        )
    };
    (c, log)
}

#[test]
fn a_foreign_guid_is_compared_with_the_loaded_models_own() {
    let walker = models::by_name("HsiWalker").unwrap().guid().to_owned();
    let deck = models::by_name("HsiDeck").unwrap().guid().to_owned();
    let (instantiate_deck, free) = load_as("HsiDeck");

    let (c, log) = instantiate(instantiate_deck, &walker);
    assert!(
        c.is_null(),
        "HsiDeck's binary refuses HsiWalker's description"
    );
    let error = log.last_error();
    assert!(
        error.starts_with(&format!(
            "fmi2Instantiate: GUID \"{walker}\" does not match HsiDeck's GUID {deck}"
        )),
        "{error}"
    );
    assert!(error.contains("HsiWalker's GUID"), "{error}");

    let (c, log) = instantiate(instantiate_deck, "{a stranger}");
    assert!(c.is_null());
    let error = log.last_error();
    assert!(
        error.starts_with(&format!(
            "fmi2Instantiate: GUID \"{{a stranger}}\" does not match HsiDeck's GUID {deck}: \
             the model description belongs to another version of HsiDeck"
        )),
        "{error}"
    );

    let (c, log) = instantiate(instantiate_deck, &deck);
    assert!(!c.is_null(), "{:?}", log.errors());
    // SAFETY: `c` is a live instance of the loaded library.
    unsafe { free(c) };
}
