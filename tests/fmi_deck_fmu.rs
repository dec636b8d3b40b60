//! The FMUs of a deck file (docs/bridge-fmu.md): the packaged description
//! and the run-time table agree (the crowd's interface is HsiCrowd's with
//! the file's modes and sensors), the deck table is read from the resources
//! through every URI form and refused when missing, corrupt or changed, the
//! paper's beam as a deck file reproduces `HsiWalker` and `HsiDeck`, the
//! sensors are the shapes at their points times the modal state, and decks
//! of 20 and 100 modes package and run.

mod fmi_support;

use ::fmi::fmi2::binding::{fmi2Component, fmi2Type_fmi2CoSimulation};
use ::fmi::fmi2::schema::{Causality as XmlCausality, Fmi2ModelDescription, ScalarVariableElement};
use fmi_support::{callbacks, Log, OK};
use hsi_walker::fmi as fmu;
use hsi_walker::fmi::framework::{FmuModel, ModelKind, Phase, Variable};
use hsi_walker::fmi::models::{bridge, crowd, deck, walker};
use std::f64::consts::PI;
use std::ffi::CString;
use std::path::{Path, PathBuf};
use std::str::FromStr;

const L: f64 = 50.0;
const W: f64 = 4.0;
const RHO: f64 = 200.0;

fn number(v: f64) -> String {
    format!("{v:?}")
}

fn array(values: impl IntoIterator<Item = f64>) -> String {
    let items: Vec<String> = values.into_iter().map(number).collect();
    format!("[{}]", items.join(", "))
}

/// A deck file of `modes` half-sine modes over the paper's beam, written
/// here from eq. (15): mode `k` (from 0) is of family `k % 3` (vertical
/// `uz`, lateral `uy`, torsional `rx`) and order `k / 3 + 1`, at
/// `0.7 (k + 1)` Hz; `stations` evenly spaced; the given sensors.
fn deck_text(name: &str, modes: usize, stations: usize, sensors: &[(&str, f64, f64)]) -> String {
    let x: Vec<f64> = (0..stations)
        .map(|i| L * i as f64 / (stations - 1) as f64)
        .collect();
    let mut text = format!(
        "format = \"hsi-deck\"\nversion = 1\nname = \"{name}\"\nlength = {}\nwidth = {}\nstations = {}\n",
        number(L),
        number(W),
        array(x.iter().copied())
    );
    for k in 0..modes {
        let (family, order) = (k % 3, (k / 3 + 1) as f64);
        let s = x.iter().map(|&x| (order * PI * x / L).sin());
        let column = ["uz", "uy", "rx"][family];
        let mass = if family == 2 {
            RHO * L * W.powi(3) / 24.0
        } else {
            RHO * W * L / 2.0
        };
        text.push_str(&format!(
            "\n[[mode]]\nfrequency = {}\ndamping_ratio = 0.005\nmodal_mass = {}\n{column} = {}\n",
            number(if k < 3 {
                [0.7, 1.4, 1.4][k]
            } else {
                0.7 * (k + 1) as f64
            }),
            number(mass),
            array(s)
        ));
    }
    for (name, x, y) in sensors {
        text.push_str(&format!(
            "\n[[sensor]]\nname = \"{name}\"\nx = {}\ny = {}\n",
            number(*x),
            number(*y)
        ));
    }
    text
}

/// The deck's shape at `(x, y)` from eq. (15), mode `k` as [`deck_text`]
/// makes it: `(phi_x, phi_y, phi_z)`.
fn shape(k: usize, x: f64, y: f64) -> [f64; 3] {
    let s = ((k / 3 + 1) as f64 * PI * x / L).sin();
    match k % 3 {
        0 => [0.0, 0.0, s],
        1 => [0.0, s, 0.0],
        _ => [0.0, 0.0, y * s],
    }
}

const SENSORS: [(&str, f64, f64); 2] = [("mid", 25.0, 0.0), ("edge", 12.6, 1.5)];

fn paper_kinds() -> bridge::BridgeKinds {
    bridge::kinds_of(deck_text("PaperBeam", 3, 401, &SENSORS), "paper.toml").unwrap()
}

fn vr_of(kind: &ModelKind, name: &str) -> u32 {
    (kind.variables)()
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("{} has no {name}", kind.name))
        .vr
}

fn get(model: &mut dyn FmuModel, kind: &ModelKind, names: &[&str]) -> Vec<f64> {
    let vrs: Vec<u32> = names.iter().map(|n| vr_of(kind, n)).collect();
    let mut values = vec![0.0; vrs.len()];
    model.get_reals(&vrs, &mut values).unwrap();
    values
}

fn set(model: &mut dyn FmuModel, kind: &ModelKind, values: &[(&str, f64)], phase: Phase) {
    let vrs: Vec<u32> = values.iter().map(|(n, _)| vr_of(kind, n)).collect();
    let v: Vec<f64> = values.iter().map(|(_, v)| *v).collect();
    model.set_reals(&vrs, &v, phase).unwrap();
}

/// A directory of this test with `deck.toml` holding `text`.
fn resources(label: &str, text: Option<&str>) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("fmi_deck_fmu")
        .join(label)
        .join("res ources");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join(bridge::DECK_RESOURCE);
    match text {
        Some(text) => std::fs::write(&file, text).unwrap(),
        None => {
            let _ = std::fs::remove_file(&file);
        }
    }
    dir
}

fn encoded(dir: &Path) -> String {
    dir.display().to_string().replace(' ', "%20")
}

/// `fmi2Instantiate` with `guid` and resource location `uri`: the instance
/// (NULL if refused) and the log.
fn instantiate(guid: &str, uri: Option<&str>) -> (fmi2Component, Box<Log>) {
    let log = Box::<Log>::default();
    let callbacks = callbacks(&log);
    let guid = CString::new(guid).unwrap();
    let uri = uri.map(|u| CString::new(u).unwrap());
    // SAFETY: valid strings and callbacks; `log` outlives the instance,
    // which the caller frees before dropping it.
    let c = unsafe {
        fmu::fmi2Instantiate(
            c"bridge".as_ptr(),
            fmi2Type_fmi2CoSimulation,
            guid.as_ptr(),
            uri.as_ref().map_or(std::ptr::null(), |u| u.as_ptr()),
            &*callbacks,
            0,
            1,
        )
    };
    (c, log)
}

fn free(c: fmi2Component) {
    // SAFETY: a live instance, not used again.
    unsafe { fmu::fmi2FreeInstance(c) }
}

#[test]
fn the_deck_table_is_read_through_every_uri_form() {
    let kinds = paper_kinds();
    let text = deck_text("PaperBeam", 3, 401, &SENSORS);
    let dir = resources("uris", Some(&text));
    let path = encoded(&dir);
    for uri in [
        format!("file://{path}"),
        format!("file:{path}"),
        format!("file://localhost{path}"),
        format!("file://{path}/"),
    ] {
        for kind in kinds.both() {
            let (c, log) = instantiate(kind.guid(), Some(&uri));
            assert!(!c.is_null(), "{uri}: {:?}", log.errors());
            free(c);
        }
    }
}

#[test]
fn a_missing_corrupt_or_changed_table_is_refused_with_the_reason() {
    let kinds = paper_kinds();
    let guid = kinds.walker.guid();
    let text = deck_text("PaperBeam", 3, 401, &SENSORS);
    // (label, the table's text, the resource URI, what the message says)
    type Case<'a> = (&'a str, Option<String>, Option<String>, &'a [&'a str]);
    let cases: [Case; 7] = [
        (
            "missing",
            None,
            None,
            &["cannot read the deck table", "deck.toml"],
        ),
        (
            "corrupt",
            Some(text.replace("length = 50.0", "length = \"long\"")),
            None,
            &["deck.toml:", "invalid type"],
        ),
        (
            "invalid",
            Some(text.replace("damping_ratio = 0.005", "damping_ratio = 0.5")),
            None,
            &["mode[1].damping_ratio = 0.5", "looks like percent"],
        ),
        (
            "changed",
            Some(text.replacen("frequency = 0.7", "frequency = 0.75", 1)),
            None,
            &["does not match", "belong to different decks", "PaperBeam {"],
        ),
        (
            "comment",
            Some(format!("# edited\n{text}")),
            None,
            &["does not match"],
        ),
        (
            "remote",
            Some(text.clone()),
            Some("file://server/share/resources".to_owned()),
            &["fmuResourceLocation", "names the host \"server\""],
        ),
        (
            "relative",
            Some(text.clone()),
            Some("file:resources".to_owned()),
            &["fmuResourceLocation", "relative path"],
        ),
    ];
    for (label, contents, uri, says) in cases {
        let dir = resources(label, contents.as_deref());
        let uri = uri.unwrap_or_else(|| format!("file://{}", encoded(&dir)));
        let (c, log) = instantiate(guid, Some(&uri));
        assert!(c.is_null(), "{label}");
        let error = log.last_error();
        assert!(error.starts_with("fmi2Instantiate: "), "{label}: {error}");
        for part in says {
            assert!(error.contains(part), "{label}: {part:?} not in {error}");
        }
    }
    let (c, log) = instantiate(guid, None);
    assert!(c.is_null());
    assert!(log.last_error().contains("fmuResourceLocation is NULL"));
}

#[test]
fn the_guid_hashes_the_table_and_the_deck_text() {
    let a = paper_kinds();
    let again = paper_kinds();
    assert_eq!(a.walker.guid(), again.walker.guid());
    let text = deck_text("PaperBeam", 3, 401, &SENSORS);
    let commented = bridge::kinds_of(format!("# a comment\n{text}"), "c.toml").unwrap();
    let other = bridge::kinds_of(deck_text("PaperBeam", 3, 201, &SENSORS), "o.toml").unwrap();
    let guids = [
        a.walker.guid(),
        a.ports.guid(),
        commented.walker.guid(),
        other.walker.guid(),
        walker::WALKER.guid(),
        deck::DECK.guid(),
    ];
    for (i, g) in guids.iter().enumerate() {
        assert!(!guids[..i].contains(g), "{g} twice");
    }
    // The description carries the same GUID the binary checks.
    let md = Fmi2ModelDescription::from_str(&(a.walker.model_description)()).unwrap();
    assert_eq!(md.guid, a.walker.guid());
    assert_eq!(md.model_name, "PaperBeam");
}

/// The packaged description and a live instance made from the resources
/// agree: every variable's value reference, type and causality; every
/// start value is what the instance holds; every parameter set through its
/// XML value reference reads back; no value reference beyond the last.
#[test]
fn the_packaged_description_and_the_run_time_table_agree() {
    let text = deck_text("Agree", 7, 101, &SENSORS);
    let kinds = bridge::kinds_of(text.clone(), "agree.toml").unwrap();
    let dir = resources("agree", Some(&text));
    for kind in kinds.all() {
        let md = Fmi2ModelDescription::from_str(&(kind.model_description)()).unwrap();
        let (c, log) = instantiate(&md.guid, Some(&format!("file://{}", encoded(&dir))));
        assert!(!c.is_null(), "{:?}", log.errors());
        // SAFETY: a live instance.
        unsafe {
            assert_eq!(fmu::fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
            assert_eq!(fmu::fmi2EnterInitializationMode(c), OK);
        }
        let variables = &md.model_variables.variables;
        for v in variables {
            let vr = [v.value_reference];
            match &v.elem {
                ScalarVariableElement::Real(real) => {
                    let mut value = [f64::NAN];
                    // SAFETY: a live instance, one value reference and one value.
                    let status = unsafe { fmu::fmi2GetReal(c, vr.as_ptr(), 1, value.as_mut_ptr()) };
                    assert_eq!(status, OK, "{}: {:?}", v.name, log.errors());
                    if let Some(start) = real.start {
                        assert_eq!(value[0], start, "{}", v.name);
                    }
                    if v.causality == XmlCausality::Parameter {
                        // One changed at a time (the start restored after),
                        // so that no combination of changed values is
                        // refused (a crowd's population is checked whole).
                        let start = value;
                        let new = [value[0] * 0.9 + 0.001];
                        // SAFETY: as above.
                        let status = unsafe { fmu::fmi2SetReal(c, vr.as_ptr(), 1, new.as_ptr()) };
                        assert!(
                            status == OK || status == fmi_support::warning(),
                            "{}",
                            v.name
                        );
                        // SAFETY: as above.
                        let status =
                            unsafe { fmu::fmi2GetReal(c, vr.as_ptr(), 1, value.as_mut_ptr()) };
                        assert_eq!(status, OK, "{}: {:?}", v.name, log.errors());
                        assert_eq!(value, new, "{}", v.name);
                        // SAFETY: as above.
                        let status = unsafe { fmu::fmi2SetReal(c, vr.as_ptr(), 1, start.as_ptr()) };
                        assert_eq!(status, OK, "{}: {:?}", v.name, log.errors());
                    }
                }
                ScalarVariableElement::Integer(_) => {
                    let mut value = [0];
                    // SAFETY: as above.
                    let status =
                        unsafe { fmu::fmi2GetInteger(c, vr.as_ptr(), 1, value.as_mut_ptr()) };
                    assert_eq!(status, OK, "{}", v.name);
                }
                ScalarVariableElement::Boolean(_) => {
                    let mut value = [0];
                    // SAFETY: as above.
                    let status =
                        unsafe { fmu::fmi2GetBoolean(c, vr.as_ptr(), 1, value.as_mut_ptr()) };
                    assert_eq!(status, OK, "{}", v.name);
                }
                other => panic!("{}: {other:?}", v.name),
            }
        }
        let beyond = [variables.len() as u32];
        let mut value = [0.0];
        // SAFETY: as above.
        let status = unsafe { fmu::fmi2GetReal(c, beyond.as_ptr(), 1, value.as_mut_ptr()) };
        assert_ne!(status, OK);
        free(c);
        let table: &[Variable] = (kind.variables)();
        assert_eq!(table.len(), variables.len());
        for (x, t) in variables.iter().zip(table) {
            assert_eq!((x.name.as_str(), x.value_reference), (t.name, t.vr));
        }
    }
    // Per mode: three outputs and two parameters; per sensor nine outputs
    // of its motion and eight response metrics.
    let walker_vars = (kinds.walker.variables)();
    let count = |prefix: &str| {
        walker_vars
            .iter()
            .filter(|v| v.name.starts_with(prefix))
            .count()
    };
    assert_eq!(count("eta["), 7);
    assert_eq!(count("eta_ddot["), 7);
    assert_eq!(count("deck.frequency["), 7);
    assert_eq!(count("deck.damping_ratio["), 7);
    assert_eq!(count("sensor.edge."), 9 + 8);
    assert_eq!(count("metrics."), 2);
    // HsiWalker's walker interface, same names and meanings.
    for v in walker::VARIABLES.iter() {
        let deck_only = v.name.starts_with("deck.") || v.name.starts_with("eta");
        if !deck_only {
            let mine = walker_vars.iter().find(|w| w.name == v.name).expect(v.name);
            assert_eq!(
                (mine.value_type, mine.causality, mine.unit, mine.description),
                (v.value_type, v.causality, v.unit, v.description),
                "{}",
                v.name
            );
        }
    }
    assert!(walker_vars.iter().all(|v| v.name != "deck.length"));
    // HsiCrowd's crowd interface, same names, units and meanings; the
    // beam's deck rows replaced by the file's, the sensor point's range
    // stated with the file's extent.
    let crowd_vars = (kinds.crowd.variables)();
    let count = |prefix: &str| {
        crowd_vars
            .iter()
            .filter(|v| v.name.starts_with(prefix))
            .count()
    };
    assert_eq!(count("eta["), 7);
    assert_eq!(count("eta_dot["), 7);
    assert_eq!(count("eta_ddot["), 7);
    assert_eq!(count("deck.frequency["), 7);
    assert_eq!(count("deck.damping_ratio["), 7);
    // Displacement, velocity and acceleration x/y/z, then the response
    // metrics (peak, running RMS, its maximum, MTVV) lateral and vertical.
    assert_eq!(count("sensor.edge."), 9 + 8);
    assert_eq!(count("sensor.edge.peak_acceleration."), 2);
    for gone in ["deck.length", "deck.width", "deck.mass_per_area"] {
        assert!(crowd_vars.iter().all(|v| v.name != gone), "{gone}");
    }
    let mut kept = 0;
    for v in crowd::VARIABLES.iter() {
        if v.name.starts_with("deck.") || v.name.starts_with("eta") {
            continue;
        }
        let mine = crowd_vars.iter().find(|w| w.name == v.name).expect(v.name);
        assert_eq!(
            (
                mine.value_type,
                mine.causality,
                mine.variability,
                mine.unit,
                mine.start
            ),
            (v.value_type, v.causality, v.variability, v.unit, v.start),
            "{}",
            v.name
        );
        match v.name {
            "sensor.x" => assert!(mine.description.contains("[0, length = 50 m]")),
            "sensor.y" => assert!(mine.description.contains("[-width/2 = 2 m, width/2 = 2 m]")),
            _ => assert_eq!(mine.description, v.description, "{}", v.name),
        }
        kept += 1;
    }
    assert!(kept > 25, "{kept}");
}

/// Runs the walker model `kind` and the analytic `HsiWalker` side by side
/// to `end` (s), with `values` set in both; the largest deviation of each of
/// `eta[1..3]` and `contact.force.z` relative to its peak.
fn against_hsi_walker(kind: &ModelKind, values: &[(&str, f64)], end: f64) -> [f64; 4] {
    let mut mine = (kind.create)().unwrap();
    let mut theirs = (walker::WALKER.create)().unwrap();
    for (model, k) in [(&mut mine, kind), (&mut theirs, &walker::WALKER)] {
        set(model.as_mut(), k, values, Phase::Configuring);
        model.set_tolerance(1e-10).unwrap();
    }
    let names = ["eta[1]", "eta[2]", "eta[3]", "contact.force.z"];
    let (mut deviation, mut peak) = ([0.0f64; 4], [0.0f64; 4]);
    let steps = (end / 0.05).round() as usize;
    for i in 1..=steps {
        let t = i as f64 * 0.05;
        mine.advance_to(t).unwrap();
        theirs.advance_to(t).unwrap();
        let a = get(mine.as_mut(), kind, &names);
        let b = get(theirs.as_mut(), &walker::WALKER, &names);
        for j in 0..4 {
            deviation[j] = deviation[j].max((a[j] - b[j]).abs());
            peak[j] = peak[j].max(b[j].abs());
        }
    }
    [0, 1, 2, 3].map(|j| deviation[j] / peak[j])
}

/// The paper's beam written as a deck file at 0.125 m stations
/// reproduces `HsiWalker` (analytic shapes, eq. 15): the interpolation
/// error of the cubic splines, `h^4`, is about 1e-10 of the peaks at this
/// spacing (docs/deck-file.md, "Accuracy"; measured here 1.1e-10 for
/// `eta[1]`, below 1e-11 for the rest); 1e-9 bounds it. A changed
/// frequency acts in both alike.
#[test]
fn the_papers_beam_as_a_deck_file_reproduces_hsi_walker() {
    let kinds = paper_kinds();
    let crossing = against_hsi_walker(kinds.walker, &[], 40.0);
    println!("eta[1..3], contact.force.z relative deviation: {crossing:?}");
    assert!(crossing.iter().all(|&d| d < 1e-9), "{crossing:?}");
    let changed = [("deck.frequency[1]", 1.9), ("deck.damping_ratio[2]", 0.02)];
    let retuned = against_hsi_walker(kinds.walker, &changed, 20.0);
    println!("with deck.frequency[1] = 1.9 Hz: {retuned:?}");
    assert!(retuned.iter().all(|&d| d < 1e-9), "{retuned:?}");
    // And the change acts: eta[1] differs from the untouched run.
    let untouched = {
        let mut m = (kinds.walker.create)().unwrap();
        m.advance_to(20.0).unwrap();
        get(m.as_mut(), kinds.walker, &["eta[1]"])[0]
    };
    let tuned = {
        let mut m = (kinds.walker.create)().unwrap();
        set(m.as_mut(), kinds.walker, &changed, Phase::Configuring);
        m.advance_to(20.0).unwrap();
        get(m.as_mut(), kinds.walker, &["eta[1]"])[0]
    };
    assert!(
        (tuned - untouched).abs() > 1e-2 * untouched.abs(),
        "{tuned} {untouched}"
    );
}

/// Sensors: displacement, velocity and acceleration are the shapes at the
/// point (eq. 15, written in this test) times `eta`, `eta_dot`, `eta_ddot`;
/// `mid` lies on a station (exact up to rounding), `edge` between two, where
/// the splines' error at 0.125 m spacing is below 1e-9 of the shape.
#[test]
fn sensors_are_the_shapes_at_their_points_times_the_modal_state() {
    let text = deck_text("Sensed", 6, 401, &SENSORS);
    let kinds = bridge::kinds_of(text, "sensed.toml").unwrap();
    for kind in kinds.both() {
        let mut model = (kind.create)().unwrap();
        if kind.name == "SensedDeck" {
            let load = [("walker[1].force.z", -800.0), ("walker[1].point.x", 17.0)];
            let load = [load[0], load[1], ("walker[1].point.y", 0.5)];
            set(model.as_mut(), kind, &load, Phase::Configuring);
        }
        for t in [3.0, 7.5, 12.0] {
            model.advance_to(t).unwrap();
            for (name, x, y) in SENSORS {
                for (part, state) in [
                    ("displacement", "eta"),
                    ("velocity", "eta_dot"),
                    ("acceleration", "eta_ddot"),
                ] {
                    let modal: Vec<String> = (1..=6).map(|k| format!("{state}[{k}]")).collect();
                    let modal: Vec<&str> = modal.iter().map(String::as_str).collect();
                    let q = get(model.as_mut(), kind, &modal);
                    for (c, axis) in ["x", "y", "z"].into_iter().enumerate() {
                        let expected: f64 = (0..6).map(|k| shape(k, x, y)[c] * q[k]).sum();
                        let scale: f64 = (0..6).map(|k| q[k].abs()).sum::<f64>().max(1e-300);
                        let output = format!("sensor.{name}.{part}.{axis}");
                        let got = get(model.as_mut(), kind, &[&output])[0];
                        let tolerance = if name == "mid" { 1e-14 } else { 1e-9 };
                        assert!(
                            (got - expected).abs() <= tolerance * scale,
                            "{} {output} at {t}: {got} vs {expected}",
                            kind.name
                        );
                    }
                }
            }
        }
    }
}

/// The deck with ports of the paper's beam as a deck file reproduces
/// `HsiDeck` under the same port loads (a force between two stations, a
/// riding mass whose footprint moves: the shapes' slopes and curvatures
/// enter), to the splines' interpolation error.
#[test]
fn the_papers_beam_with_ports_reproduces_hsi_deck() {
    let kinds = paper_kinds();
    let load = [
        ("walker[1].force.z", -900.0),
        ("walker[1].force.y", 30.0),
        ("walker[1].mass", 80.0),
        ("walker[1].point.x", 21.06),
        ("walker[1].point.y", -0.4),
        ("walker[1].footprint.x", 21.06),
        ("walker[1].footprint.y", -0.4),
        ("walker[1].footprint_velocity.x", 0.3),
    ];
    let mut mine = (kinds.ports.create)().unwrap();
    let mut theirs = (deck::DECK.create)().unwrap();
    for (model, k) in [(&mut mine, kinds.ports), (&mut theirs, &deck::DECK)] {
        set(model.as_mut(), k, &load, Phase::Configuring);
        model.set_tolerance(1e-10).unwrap();
    }
    let names = ["eta[1]", "eta[2]", "eta[3]", "walker[1].load.z"];
    let mut worst = [0.0f64; 4];
    let mut peak = [0.0f64; 4];
    for i in 1..=200 {
        let t = i as f64 * 0.05;
        mine.advance_to(t).unwrap();
        theirs.advance_to(t).unwrap();
        let a = get(mine.as_mut(), kinds.ports, &names);
        let b = get(theirs.as_mut(), &deck::DECK, &names);
        for j in 0..4 {
            worst[j] = worst[j].max((a[j] - b[j]).abs());
            peak[j] = peak[j].max(b[j].abs());
        }
    }
    let relative = [0, 1, 2, 3].map(|j| worst[j] / peak[j]);
    println!("eta[1..3], walker[1].load.z relative deviation: {relative:?}");
    assert!(relative.iter().all(|&d| d < 1e-9), "{relative:?}");
}

/// Decks of 20 and 100 modes: described, packaged, and run (20 modes to
/// mid-span, 100 modes 3 s), their outputs finite and the walker on the
/// deck.
#[test]
fn decks_of_20_and_100_modes_package_and_run() {
    for (modes, end) in [(20, 20.0), (100, 3.0)] {
        let name = format!("Modes{modes}");
        let text = deck_text(&name, modes, 201, &SENSORS);
        let kinds = bridge::kinds_of(text.clone(), &name).unwrap();
        let archive = fmu::package::archive_for(kinds.walker, b"library").unwrap();
        let mut zip = zip::ZipArchive::new(std::io::Cursor::new(archive)).unwrap();
        let mut stored = String::new();
        std::io::Read::read_to_string(
            &mut zip.by_name("resources/deck.toml").unwrap(),
            &mut stored,
        )
        .unwrap();
        assert_eq!(stored, text);
        assert!(zip.by_name(&format!("binaries/linux64/{name}.so")).is_ok());
        let kind = kinds.walker;
        let mut model = (kind.create)().unwrap();
        set(
            model.as_mut(),
            kind,
            &[("walker.start_position", 1.0)],
            Phase::Configuring,
        );
        model.advance_to(end).unwrap();
        let names: Vec<String> = (1..=modes).map(|k| format!("eta[{k}]")).collect();
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        let eta = get(model.as_mut(), kind, &names);
        assert!(eta.iter().all(|v| v.is_finite()), "{eta:?}");
        assert!(eta[0] != 0.0, "the walker moves the first vertical mode");
        let mut on = [false];
        model
            .get_booleans(&[vr_of(kind, "walker.on_deck")], &mut on)
            .unwrap();
        assert!(on[0]);
    }
}

/// A deck named like one of the library's own models, or a sensor whose
/// name cannot be part of a variable name, is refused with the field.
#[test]
fn names_the_fmus_cannot_carry_are_refused() {
    let e = bridge::kinds_of(deck_text("HsiWalker", 3, 41, &[]), "own.toml").unwrap_err();
    assert!(
        e.contains("name = \"HsiWalker\"") && e.contains("own.toml"),
        "{e}"
    );
    let e = bridge::kinds_of(deck_text("Hsi", 3, 41, &[]), "hsi.toml").unwrap_err();
    assert!(e.contains("HsiDeck") && e.contains("HsiCrowd"), "{e}");
    let e =
        bridge::kinds_of(deck_text("B", 3, 41, &[("mid span", 1.0, 0.0)]), "s.toml").unwrap_err();
    assert!(e.contains("sensor[1].name = \"mid span\""), "{e}");
    let e = bridge::kinds_of(deck_text("2B", 3, 41, &[]), "n.toml").unwrap_err();
    assert!(e.contains("name = \"2B\""), "{e}");
}

/// `package-fmu --deck`: the three FMUs by default, one with `--model`; usage
/// errors exit 2 and write nothing; a bad deck file or model name exits 1
/// naming it.
#[test]
fn package_fmu_writes_a_deck_files_fmus() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("fmi_deck_fmu-package");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let deck = dir.join("bridge.toml");
    std::fs::write(&deck, deck_text("Cli", 4, 41, &SENSORS)).unwrap();
    let library = std::env::current_exe()
        .unwrap()
        .parent()
        .unwrap()
        .join("libhsi_walker.so");
    let run = |args: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_package-fmu"))
            .args(args)
            .env("CARGO_TARGET_DIR", &dir)
            .output()
            .unwrap()
    };
    let (deck, library) = (deck.to_str().unwrap(), library.to_str().unwrap());
    let both = run(&["--deck", deck, "--lib", library]);
    assert!(
        both.status.success(),
        "{}",
        String::from_utf8_lossy(&both.stderr)
    );
    let printed = String::from_utf8_lossy(&both.stdout);
    let lines: Vec<&str> = printed.lines().collect();
    assert_eq!(lines.len(), 3, "{printed}");
    assert!(lines[0].ends_with("fmu/Cli.fmu") && lines[1].ends_with("fmu/CliDeck.fmu"));
    assert!(lines[2].ends_with("fmu/CliCrowd.fmu"));
    for name in ["Cli", "CliDeck", "CliCrowd"] {
        let file = std::fs::File::open(dir.join("fmu").join(format!("{name}.fmu"))).unwrap();
        let mut zip = zip::ZipArchive::new(file).unwrap();
        assert!(zip.by_name("resources/deck.toml").is_ok());
        assert!(zip.by_name(&format!("binaries/linux64/{name}.so")).is_ok());
    }
    let out = dir.join("One.fmu");
    let one = run(&[
        "--deck", deck, "--model", "CliDeck", "--lib", library, "--out",
    ]);
    assert_eq!(
        one.status.code(),
        Some(2),
        "a missing value is a usage error"
    );
    let one = run(&[
        "--deck",
        deck,
        "--lib",
        library,
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(one.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&one.stderr).contains("need --model"));
    assert!(!out.exists());
    let twice = run(&["--deck", deck, "--deck", deck]);
    assert_eq!(twice.status.code(), Some(2));
    let unknown = run(&["--deck", deck, "--model", "HsiWalker"]);
    assert_eq!(unknown.status.code(), Some(1));
    let e = String::from_utf8_lossy(&unknown.stderr);
    assert!(
        e.contains("no model HsiWalker") && e.contains("Cli, CliDeck, CliCrowd"),
        "{e}"
    );
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "format = \"hsi-deck\"\n").unwrap();
    let refused = run(&["--deck", bad.to_str().unwrap()]);
    assert_eq!(refused.status.code(), Some(1));
    let e = String::from_utf8_lossy(&refused.stderr);
    assert!(e.contains("bad.toml") && e.contains("missing field"), "{e}");
}

/// `build-fmu --deck` refuses a missing value or file with status 2
/// before building anything.
#[test]
fn build_fmu_refuses_a_missing_deck_before_building() {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("build-fmu");
    for (args, says) in [
        (vec!["--deck"], "--deck needs a deck file"),
        (vec!["--deck", "/nonexistent/deck.toml"], "no such file"),
    ] {
        let output = std::process::Command::new(&script)
            .args(&args)
            .output()
            .unwrap();
        assert_eq!(output.status.code(), Some(2), "{args:?}");
        let e = String::from_utf8_lossy(&output.stderr);
        assert!(e.contains(says) && !e.contains("Compiling"), "{e}");
    }
}

/// A saved state of a deck file's walker restores through its own kind
/// (the table made from the deck) and continues bit for bit.
#[test]
fn a_saved_state_restores_and_continues_identically() {
    let kinds = bridge::kinds_of(deck_text("Saved", 5, 81, &SENSORS), "saved.toml").unwrap();
    let kind = kinds.walker;
    let mut model = (kind.create)().unwrap();
    set(
        model.as_mut(),
        kind,
        &[("deck.frequency[2]", 1.1)],
        Phase::Configuring,
    );
    model.advance_to(6.3).unwrap();
    let mut writer = fmu::codec::Writer::new();
    model.write(&mut writer);
    let bytes = writer.into_bytes();
    let mut restored = (kind.read)(&mut fmu::codec::Reader::new(&bytes)).unwrap();
    let names = [
        "eta[1]",
        "eta[2]",
        "sensor.edge.acceleration.z",
        "deck.frequency[2]",
    ];
    for t in [6.3, 9.0, 14.5] {
        model.advance_to(t).unwrap();
        restored.advance_to(t).unwrap();
        let a = get(model.as_mut(), kind, &names);
        let b = get(restored.as_mut(), kind, &names);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&a), bits(&b), "{t}");
    }
    // Another deck's kind refuses the bytes (its table has other variables).
    let other = bridge::kinds_of(deck_text("Saved", 4, 81, &SENSORS), "other.toml").unwrap();
    assert!((other.walker.read)(&mut fmu::codec::Reader::new(&bytes)).is_err());
}
