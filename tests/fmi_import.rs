//! The packaged FMU through the `fmi` crate's importer, as another tool
//! would use it.
//!
//! The test is self-sufficient: it packages the shared library that cargo
//! built for this test run (the crate is a `cdylib` too, so
//! `target/<profile>/deps/libhsi_walker.so` sits next to the test binary)
//! with the same packaging code as `./build-fmu`, into a temporary
//! directory, then imports and simulates it. The release FMU written by
//! `./build-fmu` is checked the same way by `tests/python`.

use ::fmi::fmi2::import::Fmi2Import;
use ::fmi::fmi2::instance::{CoSimulation, Common};
use ::fmi::traits::{FmiImport, FmiStatus};
use hsi_walker::fmi::models::walker;
use hsi_walker::fmi::package;
use std::path::PathBuf;

fn built_library() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let deps = exe.parent().unwrap();
    let library = deps.join(package::cdylib_file_name());
    assert!(
        library.is_file(),
        "{} not found: cargo builds it with the tests (crate-type cdylib)",
        library.display()
    );
    library
}

fn packaged(name: &str) -> PathBuf {
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    package::write_fmu_for(&walker::WALKER, &built_library(), &out).unwrap();
    out
}

#[test]
fn packaging_twice_gives_identical_archives() {
    let a = std::fs::read(packaged("first.fmu")).unwrap();
    let b = std::fs::read(packaged("second.fmu")).unwrap();
    assert_eq!(a, b);
}

#[test]
fn the_importer_loads_and_simulates_the_fmu() {
    let path = packaged("HsiWalker.fmu");
    let import: Fmi2Import = ::fmi::import::from_path(&path).unwrap();
    let md = import.model_description();
    assert_eq!(md.guid, walker::guid());
    assert_eq!(md.model_name, "HsiWalker");
    for entry in ["documentation/index.html", "resources/README.txt"] {
        assert!(import.archive_path().join(entry).is_file(), "{entry}");
    }
    let vr = |name: &str| {
        md.model_variables
            .variables
            .iter()
            .find(|v| v.name == name)
            .unwrap_or_else(|| panic!("{name}"))
            .value_reference
    };

    let mut instance = import.instantiate_cs("imported", false, true).unwrap();
    assert_eq!(Common::get_version(&instance), "2.0");
    assert_eq!(instance.get_types_platform(), "default");
    instance.setup_experiment(Some(1e-8), 0.0, None).unwrap();
    Common::enter_initialization_mode(&mut instance).unwrap();
    instance
        .set_real(&[vr("walker.mass"), vr("gait.peak_speed")], &[75.0, 1.6])
        .unwrap();
    Common::exit_initialization_mode(&mut instance).unwrap();

    let outputs = [vr("eta[1]"), vr("contact.force.z"), vr("com.position.x")];
    let mut values = [0.0; 3];
    let h = 0.05;
    let mut t = 0.0;
    for _ in 0..100 {
        instance.do_step(t, h, true).unwrap();
        t += h;
    }
    instance.get_real(&outputs, &mut values).unwrap();
    assert!(values.iter().all(|v| v.is_finite()), "{values:?}");
    assert!(values[0] != 0.0);
    assert!(values[2] > 4.0 && values[2] < 8.0, "{values:?}");
    let mut index = [0];
    instance
        .get_integer(&[vr("step.index")], &mut index)
        .unwrap();
    assert!(index[0] > 5);
    let mut on = [0];
    instance
        .get_boolean(&[vr("walker.on_deck")], &mut on)
        .unwrap();
    assert_eq!(on[0], 1);

    // FMU states through the importer.
    let state = instance.get_fmu_state().unwrap();
    let bytes = instance.serialize_fmu_state(&state).unwrap();
    assert!(!bytes.is_empty());
    instance.do_step(t, h, true).unwrap();
    let restored = instance.deserialize_fmu_state(&bytes).unwrap();
    instance.set_fmu_state(&restored).ok().unwrap();
    let mut again = [0.0; 3];
    instance.get_real(&outputs, &mut again).unwrap();
    assert_eq!(again, values);

    // A refused value through the importer.
    assert!(instance.set_real(&[vr("walker.mass")], &[-1.0]).is_err());
    Common::terminate(&mut instance).unwrap();
}
