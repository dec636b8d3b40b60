//! The FMUs `./build-fmu` ships: their Linux library needs glibc 2.17 at most
//! and exports exactly the FMI 2.0 functions, and it computes bit for bit
//! what the native build of the same crate computes.
//!
//! Reads `target/fmu/*.fmu` (run `./build-fmu` first, as `tests/run` does)
//! and the native release library `target/release/libhsi_walker.so` that
//! `./build-fmu` builds with its packaging tool.
#![cfg(all(target_os = "linux", target_arch = "x86_64"))]

use ::fmi::fmi2::import::Fmi2Import;
use ::fmi::fmi2::instance::{CoSimulation, Common, InstanceCS};
use ::fmi::fmi2::schema::{Causality, ScalarVariableElement};
use ::fmi::traits::FmiImport;
use hsi_walker::fmi::binaries::elf;
use hsi_walker::fmi::{models, package};
use hsi_walker::physics::Gait;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::Command;

mod coupling_pairs;
mod fmi_names;
use coupling_pairs::{deck_to_walker, walker_to_deck};

const MODELS: [&str; 3] = ["HsiWalker", "HsiDeck", "HsiPedestrian"];

fn target_dir() -> PathBuf {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    std::env::var_os("CARGO_TARGET_DIR")
        .map(|d| manifest.join(d))
        .unwrap_or_else(|| manifest.join("target"))
}

fn shipped(model: &str) -> PathBuf {
    let path = target_dir().join("fmu").join(format!("{model}.fmu"));
    assert!(
        path.is_file(),
        "{} not found: build the FMUs first with ./build-fmu",
        path.display()
    );
    path
}

/// The library inside the shipped FMU of `model`, extracted beside the tests.
fn shipped_library(model: &str) -> PathBuf {
    let file = std::fs::File::open(shipped(model)).unwrap();
    let mut archive = zip::ZipArchive::new(file).unwrap();
    let mut entry = archive
        .by_name(&format!("binaries/linux64/{model}.so"))
        .unwrap();
    let mut bytes = Vec::new();
    entry.read_to_end(&mut bytes).unwrap();
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("shipped-{model}.so"));
    std::fs::write(&out, bytes).unwrap();
    out
}

/// (major, minor) of a `GLIBC_x.y` version name.
fn glibc_version(name: &str) -> Option<(u32, u32)> {
    let (major, minor) = name.strip_prefix("GLIBC_")?.split_once('.')?;
    let minor = minor.split('.').next()?;
    Some((major.parse().ok()?, minor.parse().ok()?))
}

/// `objdump -T`'s reading: the defined global symbols and every GLIBC_
/// version the table names.
fn objdump(library: &Path) -> (Vec<String>, Vec<String>) {
    let output = Command::new("objdump")
        .arg("-T")
        .arg(library)
        .output()
        .expect("objdump (binutils) runs");
    assert!(output.status.success(), "objdump -T {}", library.display());
    let text = String::from_utf8(output.stdout).unwrap();
    let mut defined = Vec::new();
    let mut versions = Vec::new();
    for line in text
        .lines()
        .filter(|l| l.contains(" DF ") || l.contains(" DO "))
    {
        let fields: Vec<&str> = line.split_whitespace().collect();
        let name = fields.last().unwrap().to_string();
        versions.extend(
            fields
                .iter()
                .map(|f| f.trim_matches(|c| c == '(' || c == ')'))
                .filter(|f| f.starts_with("GLIBC_"))
                .map(str::to_owned),
        );
        if !line.contains("*UND*") && fields[1] == "g" {
            defined.push(name);
        }
    }
    (defined, versions)
}

fn sorted(mut names: Vec<String>) -> Vec<String> {
    names.sort();
    names
}

#[test]
fn shipped_libraries_need_glibc_2_17_at_most_and_export_exactly_the_fmi2_functions() {
    let standard = sorted(
        fmi_names::standard()
            .iter()
            .map(|s| s.to_string())
            .collect(),
    );
    for model in MODELS {
        let library = shipped_library(model);
        let bytes = std::fs::read(&library).unwrap();
        let exported = sorted(elf::exported_names(&bytes).unwrap());
        assert_eq!(exported, standard, "{model}: exported symbols");
        let needed = elf::needed_versions(&bytes).unwrap();
        assert!(!needed.is_empty(), "{model}: {needed:?}");
        let (defined, named) = objdump(&library);
        assert_eq!(sorted(defined), standard, "{model}: objdump -T");
        for version in needed.iter().map(|n| &n.1).chain(&named) {
            if version.starts_with("GLIBC_") && version != "GLIBC_PRIVATE" {
                let v = glibc_version(version).unwrap_or_else(|| panic!("{version}"));
                assert!(v <= (2, 17), "{model} needs {version}");
            }
        }
    }
}

/// The native release library, packaged as the FMU of `model`.
fn native_fmu(model: &str) -> PathBuf {
    let library = target_dir()
        .join("release")
        .join(package::cdylib_file_name());
    assert!(
        library.is_file(),
        "{} not found: ./build-fmu builds it with package-fmu",
        library.display()
    );
    let bytes = std::fs::read(&library).unwrap();
    let newest = elf::needed_versions(&bytes)
        .unwrap()
        .iter()
        .filter_map(|(_, v)| glibc_version(v))
        .max();
    assert!(
        newest > Some((2, 17)),
        "the native build needs a newer glibc than the portable one: {newest:?}"
    );
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("native-{model}.fmu"));
    let kind = models::by_name(model).unwrap();
    package::write_fmu_for(kind, &library, &out).unwrap();
    out
}

/// An instance of one FMU with its outputs, read all at once.
struct Run {
    // Declared before the import, so that it is freed before the import
    // removes the unpacked FMU.
    instance: InstanceCS,
    _import: Fmi2Import,
    vr: Box<dyn Fn(&str) -> u32>,
    reals: Vec<(String, u32)>,
    integers: Vec<(String, u32)>,
    booleans: Vec<(String, u32)>,
}

impl Run {
    fn new(path: &Path, values: &[(String, f64)]) -> Run {
        let import: Fmi2Import = ::fmi::import::from_path(path).unwrap();
        let md = import.model_description();
        let of = |want: fn(&ScalarVariableElement) -> bool| -> Vec<(String, u32)> {
            md.model_variables
                .variables
                .iter()
                .filter(|v| v.causality == Causality::Output && want(&v.elem))
                .map(|v| (v.name.clone(), v.value_reference))
                .collect()
        };
        let reals = of(|e| matches!(e, ScalarVariableElement::Real(_)));
        let integers = of(|e| matches!(e, ScalarVariableElement::Integer(_)));
        let booleans = of(|e| matches!(e, ScalarVariableElement::Boolean(_)));
        let table: Vec<(String, u32)> = md
            .model_variables
            .variables
            .iter()
            .map(|v| (v.name.clone(), v.value_reference))
            .collect();
        let vr = Box::new(move |name: &str| {
            table
                .iter()
                .find(|v| v.0 == name)
                .unwrap_or_else(|| panic!("no variable {name}"))
                .1
        });
        let mut instance = import.instantiate_cs("compared", false, false).unwrap();
        instance.setup_experiment(Some(1e-8), 0.0, None).unwrap();
        Common::enter_initialization_mode(&mut instance).unwrap();
        let mut run = Run {
            instance,
            _import: import,
            vr,
            reals,
            integers,
            booleans,
        };
        run.set(values);
        Common::exit_initialization_mode(&mut run.instance).unwrap();
        run
    }

    fn set(&mut self, values: &[(String, f64)]) {
        let vrs: Vec<u32> = values.iter().map(|(n, _)| (self.vr)(n)).collect();
        let vals: Vec<f64> = values.iter().map(|v| v.1).collect();
        self.instance.set_real(&vrs, &vals).unwrap();
    }

    fn get(&mut self, names: &[String]) -> Vec<f64> {
        let vrs: Vec<u32> = names.iter().map(|n| (self.vr)(n)).collect();
        let mut values = vec![0.0; vrs.len()];
        self.instance.get_real(&vrs, &mut values).unwrap();
        values
    }

    /// Every output, as (name, bits).
    fn outputs(&mut self) -> Vec<(String, u64)> {
        let vrs: Vec<u32> = self.reals.iter().map(|v| v.1).collect();
        let mut reals = vec![0.0; vrs.len()];
        self.instance.get_real(&vrs, &mut reals).unwrap();
        let vrs: Vec<u32> = self.integers.iter().map(|v| v.1).collect();
        let mut integers = vec![0; vrs.len()];
        self.instance.get_integer(&vrs, &mut integers).unwrap();
        let vrs: Vec<u32> = self.booleans.iter().map(|v| v.1).collect();
        let mut booleans = vec![0; vrs.len()];
        self.instance.get_boolean(&vrs, &mut booleans).unwrap();
        let names = self
            .reals
            .iter()
            .chain(&self.integers)
            .chain(&self.booleans);
        let bits = reals
            .iter()
            .map(|r| r.to_bits())
            .chain(integers.iter().chain(&booleans).map(|&i| i as u64));
        names.map(|n| n.0.clone()).zip(bits).collect()
    }

    fn step(&mut self, t: f64, h: f64) {
        self.instance.do_step(t, h, true).unwrap();
    }
}

fn assert_same(label: &str, t: f64, native: &mut Run, portable: &mut Run) {
    let (a, b) = (native.outputs(), portable.outputs());
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x, y, "{label} at t = {t}: native, portable");
    }
    assert_eq!(a.len(), b.len());
}

fn gait_values(gait: &Gait) -> Vec<(String, f64)> {
    Gait::FIELDS
        .iter()
        .zip(gait.to_array())
        .map(|(field, value)| (format!("gait.{}", field.name), value))
        .collect()
}

/// The paper's three gaits across its 50 m beam (the FMU's defaults), every
/// output at every 10 ms communication point, until the walker is 1 m past
/// the far support.
#[test]
fn the_portable_walker_matches_the_native_one_bit_for_bit_on_the_papers_gaits() {
    let (native_path, portable_path) = (native_fmu("HsiWalker"), shipped("HsiWalker"));
    for (n, gait) in Gait::PAPER_GAITS.iter().enumerate() {
        let values = gait_values(gait);
        let mut native = Run::new(&native_path, &values);
        let mut portable = Run::new(&portable_path, &values);
        let label = format!("gait {}", n + 1);
        let h = 0.01;
        let mut steps = 0;
        loop {
            let t = steps as f64 * h;
            assert_same(&label, t, &mut native, &mut portable);
            if native.get(&["com.position.x".to_owned()])[0] > 51.0 {
                break;
            }
            native.step(t, h);
            portable.step(t, h);
            steps += 1;
            assert!(steps < 10_000, "{label}: no crossing");
        }
        assert!(steps > 2_500, "{label}: {steps} steps");
    }
}

/// The deck with two pedestrians (the fast gait from t = 0 on port 1, the
/// slow one from t = 2 s on port 2), coupled by a Jacobi master at 10 ms:
/// every output of the three FMUs, native and portable, over 20 s.
#[test]
fn the_portable_coupling_fmus_match_the_native_ones_bit_for_bit() {
    let system = |deck: &Path, pedestrian: &Path| {
        let mut first = gait_values(&Gait::PAPER_FAST);
        first.push(("walker.mass".to_owned(), 80.0));
        let mut second = gait_values(&Gait::PAPER_SLOW);
        second.push(("walker.start_time".to_owned(), 2.0));
        vec![
            Run::new(deck, &[]),
            Run::new(pedestrian, &first),
            Run::new(pedestrian, &second),
        ]
    };
    let mut native = system(&native_fmu("HsiDeck"), &native_fmu("HsiPedestrian"));
    let mut portable = system(&shipped("HsiDeck"), &shipped("HsiPedestrian"));
    let exchange = |runs: &mut [Run]| {
        for port in 1..=2 {
            let (forward, backward) = (walker_to_deck(port), deck_to_walker(port));
            let from: Vec<String> = forward.iter().map(|p| p.0.clone()).collect();
            let loads = runs[port].get(&from);
            let to: Vec<(String, f64)> = forward.iter().map(|p| p.1.clone()).zip(loads).collect();
            runs[0].set(&to);
            let from: Vec<String> = backward.iter().map(|p| p.0.clone()).collect();
            let motion = runs[0].get(&from);
            let to: Vec<(String, f64)> = backward.iter().map(|p| p.1.clone()).zip(motion).collect();
            runs[port].set(&to);
        }
    };
    let h = 0.01;
    for n in 0..2000 {
        let t = n as f64 * h;
        exchange(&mut native);
        exchange(&mut portable);
        for (k, (a, b)) in native.iter_mut().zip(portable.iter_mut()).enumerate() {
            assert_same(&format!("FMU {k} of the system"), t, a, b);
            a.step(t, h);
            b.step(t, h);
        }
    }
    let eta = native[0].get(&["eta[1]".to_owned()])[0];
    assert!(
        eta.abs() > 1e-5,
        "the walkers load the deck: eta[1] = {eta}"
    );
}
