//! The coupling models of the library (`HsiDeck`, `HsiPedestrian`) through
//! the exported C functions: the GUID picks the model, the walker's
//! interface is unchanged, the model descriptions parse, and a pedestrian
//! coupled to a deck by a plain Jacobi master reproduces the monolithic
//! `HsiWalker`.

mod coupling_pairs;
mod fmi_support;

use ::fmi::fmi2::schema::Fmi2ModelDescription;
use coupling_pairs::{deck_to_walker, walker_to_deck};
use fmi_support::{Fmu, Instantiate, ERROR, OK};
use hsi_walker::fmi as fmu;
use hsi_walker::fmi::framework::ModelKind;
use hsi_walker::fmi::models::{self, walker};
use hsi_walker::fmi::models::{deck, pedestrian};
use hsi_walker::fmi::package;
use hsi_walker::physics::Gait;
use std::str::FromStr;

/// The walker's GUID is a hash of its interface: the coupling work must
/// not change it.
#[test]
fn the_walker_keeps_its_guid_and_each_model_has_its_own() {
    assert_eq!(walker::guid(), "{12126131-6834-39e0-0d97-47494dc61e54}");
    let models = models::models();
    assert_eq!(models[0].guid(), walker::guid());
    assert_eq!(models[0].name, "HsiWalker");
    for (i, a) in models.iter().enumerate() {
        let xml = (a.model_description)();
        let md = Fmi2ModelDescription::from_str(&xml).expect("valid model description");
        assert_eq!(md.model_name, a.name);
        assert_eq!(md.guid, a.guid());
        assert_eq!(models::by_guid(a.guid()).unwrap().name, a.name);
        for b in &models[i + 1..] {
            assert_ne!(a.guid(), b.guid());
        }
        let names: Vec<String> = package::entries_for(a, b"lib")
            .into_iter()
            .map(|e| e.0)
            .collect();
        assert!(
            names.contains(&package::binary_entry_for(a.name)),
            "{names:?}"
        );
    }
    assert!((models[1].model_description)().contains("canInterpolateInputs=\"true\""));
}

/// One instance of a coupling model, addressed by variable names.
struct Instance {
    fmu: Fmu,
    vr: fn(&str) -> u32,
}

fn deck_vr(name: &str) -> u32 {
    deck::by_name(name)
        .unwrap_or_else(|| panic!("HsiDeck has no {name}"))
        .vr
}

fn pedestrian_vr(name: &str) -> u32 {
    pedestrian::by_name(name)
        .unwrap_or_else(|| panic!("HsiPedestrian has no {name}"))
        .vr
}

impl Instance {
    fn new(kind: &ModelKind, vr: fn(&str) -> u32) -> Instance {
        let fmu = Fmu::instantiate(Instantiate {
            name: Some(kind.name),
            guid: Some(kind.guid().to_owned()),
            ..Default::default()
        })
        .unwrap_or_else(|log| panic!("fmi2Instantiate failed: {:?}", log.errors()));
        Instance { fmu, vr }
    }

    fn set(&self, values: &[(&str, f64)]) -> u32 {
        let vrs: Vec<u32> = values.iter().map(|(n, _)| (self.vr)(n)).collect();
        let vals: Vec<f64> = values.iter().map(|(_, v)| *v).collect();
        unsafe { fmu::fmi2SetReal(self.fmu.c, vrs.as_ptr(), vrs.len(), vals.as_ptr()) }
    }

    fn get(&self, names: &[String]) -> Vec<f64> {
        let vrs: Vec<u32> = names.iter().map(|n| (self.vr)(n)).collect();
        let mut values = vec![f64::NAN; vrs.len()];
        let status =
            unsafe { fmu::fmi2GetReal(self.fmu.c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) };
        assert_eq!(status, OK, "{:?}", self.fmu.log.errors());
        values
    }

    fn start(&self, values: &[(&str, f64)]) {
        assert_eq!(self.fmu.setup(None, 0.0, None), OK);
        assert_eq!(self.fmu.enter_init(), OK);
        assert_eq!(self.set(values), OK, "{:?}", self.fmu.log.errors());
        assert_eq!(self.fmu.exit_init(), OK, "{:?}", self.fmu.log.errors());
    }
}

fn gait_inputs(gait: &Gait) -> Vec<(&'static str, f64)> {
    fmi_support::gait_values(gait)
}

/// A Jacobi master with outputs exchanged after initialization: 6 s of
/// gait 1 at 10 ms. With the force rates as signals the deck's modal
/// amplitudes follow the monolithic FMU to 1e-3 of their peaks; with the
/// second derivatives passed as input derivatives too, to 5e-5 (and at
/// least five times closer).
#[test]
fn a_jacobi_coupling_reproduces_the_monolithic_walker() {
    let plain = jacobi_deviation(false);
    let interpolated = jacobi_deviation(true);
    for k in 0..3 {
        assert!(plain[k] < 1e-3, "eta[{}]: {plain:?}", k + 1);
        assert!(interpolated[k] < 5e-5, "eta[{}]: {interpolated:?}", k + 1);
        assert!(
            interpolated[k] < 0.2 * plain[k],
            "eta[{}]: {interpolated:?}",
            k + 1
        );
    }
}

/// Largest deviation of eta[1..3] from the monolithic FMU relative to the
/// peak; `derivatives`: also pass the walker's second output derivatives of
/// its forces as input derivatives of the deck.
fn jacobi_deviation(derivatives: bool) -> [f64; 3] {
    let gait = Gait::PAPER_FAST;
    let walker = Instance::new(&pedestrian::PEDESTRIAN, pedestrian_vr);
    let bridge = Instance::new(&deck::DECK, deck_vr);
    let mut mono = Fmu::new("monolithic");
    let mut inputs = gait_inputs(&gait);
    inputs.push(("walker.mass", 100.0));
    walker.start(&inputs);
    bridge.start(&[]);
    mono.start(&inputs);
    let forward = walker_to_deck(2);
    let backward = deck_to_walker(2);
    let exchange = |from: &Instance, to: &Instance, pairs: &[(String, String)]| {
        let names: Vec<String> = pairs.iter().map(|p| p.0.clone()).collect();
        let values = from.get(&names);
        let targets: Vec<(&str, f64)> = pairs.iter().map(|p| p.1.as_str()).zip(values).collect();
        assert_eq!(to.set(&targets), OK, "{:?}", to.fmu.log.errors());
        if !derivatives {
            return;
        }
        let forces: Vec<&(String, String)> = pairs
            .iter()
            .filter(|p| p.0.contains("rigid_force."))
            .collect();
        let source: Vec<u32> = forces.iter().map(|p| (from.vr)(&p.0)).collect();
        let target: Vec<u32> = forces.iter().map(|p| (to.vr)(&p.1)).collect();
        let orders = vec![2; source.len()];
        let mut values = vec![0.0; source.len()];
        let status = unsafe {
            fmu::fmi2GetRealOutputDerivatives(
                from.fmu.c,
                source.as_ptr(),
                source.len(),
                orders.as_ptr(),
                values.as_mut_ptr(),
            )
        };
        assert_eq!(status, OK, "{:?}", from.fmu.log.errors());
        let status = unsafe {
            fmu::fmi2SetRealInputDerivatives(
                to.fmu.c,
                target.as_ptr(),
                target.len(),
                orders.as_ptr(),
                values.as_ptr(),
            )
        };
        assert_eq!(status, OK, "{:?}", to.fmu.log.errors());
    };
    let eta: Vec<String> = (1..=3).map(|k| format!("eta[{k}]")).collect();
    let eta_names: Vec<&str> = eta.iter().map(String::as_str).collect();
    let (mut worst, mut peak) = ([0.0f64; 3], [0.0f64; 3]);
    let h = 0.01;
    for n in 0..600 {
        exchange(&walker, &bridge, &forward);
        exchange(&bridge, &walker, &backward);
        let t = n as f64 * h;
        assert_eq!(
            walker.fmu.do_step(t, h),
            OK,
            "{:?}",
            walker.fmu.log.errors()
        );
        assert_eq!(
            bridge.fmu.do_step(t, h),
            OK,
            "{:?}",
            bridge.fmu.log.errors()
        );
        assert_eq!(mono.step(h), OK);
        let split = bridge.get(&eta);
        let reference = mono.get(&eta_names);
        for k in 0..3 {
            worst[k] = worst[k].max((split[k] - reference[k]).abs());
            peak[k] = peak[k].max(reference[k].abs());
        }
    }
    // The walker's contact force is eq. (9) with the deck's acceleration.
    let force = walker.get(&["contact.force.z".to_owned()])[0];
    let reference = mono.get(&["contact.force.z"])[0];
    assert!(
        (force - reference).abs() < 1e-3 * reference.abs(),
        "{force} vs {reference}"
    );
    [0, 1, 2].map(|k| worst[k] / peak[k])
}

#[test]
fn the_deck_interpolates_inputs_and_the_walker_refuses_to() {
    let bridge = Instance::new(&deck::DECK, deck_vr);
    bridge.start(&[("walker[1].point.x", 25.0), ("walker[1].force.z", -500.0)]);
    let vr = deck_vr("walker[1].force.z");
    let (order, value) = (1, -1000.0);
    let status = unsafe { fmu::fmi2SetRealInputDerivatives(bridge.fmu.c, &vr, 1, &order, &value) };
    assert_eq!(status, OK, "{:?}", bridge.fmu.log.errors());
    assert_eq!(bridge.fmu.do_step(0.0, 0.5), OK);
    let load = bridge.get(&["walker[1].load.z".to_owned()])[0];
    assert!((load - (-1000.0)).abs() < 1e-9, "{load}");
    let bad = 3;
    let status = unsafe { fmu::fmi2SetRealInputDerivatives(bridge.fmu.c, &vr, 1, &bad, &value) };
    assert_eq!(status, ERROR);
    assert!(bridge.fmu.log.last_error().contains("order 3"));
    let eta = deck_vr("eta[1]");
    let status = unsafe { fmu::fmi2SetRealInputDerivatives(bridge.fmu.c, &eta, 1, &order, &value) };
    assert_eq!(status, ERROR);
    assert!(bridge.fmu.log.last_error().contains("not an input"));

    let mut walker = Fmu::new("walker");
    walker.start(&[]);
    let vr = fmi_support::vr("walker.mass");
    let status = unsafe { fmu::fmi2SetRealInputDerivatives(walker.c, &vr, 1, &order, &value) };
    assert_eq!(status, ERROR);
    assert!(walker
        .log
        .last_error()
        .contains("canInterpolateInputs is false"));
    assert_eq!(walker.step(0.1), OK);
}

/// FMU states of the coupling models continue bit-identically.
#[test]
fn coupling_models_save_and_restore_their_state() {
    let bridge = Instance::new(&deck::DECK, deck_vr);
    bridge.start(&[
        ("walker[3].point.x", 12.0),
        ("walker[3].point.y", 0.1),
        ("walker[3].force.z", -700.0),
        ("walker[3].mass", 70.0),
        ("walker[3].footprint.x", 11.8),
        ("walker[3].footprint_velocity.x", 1.2),
    ]);
    let names: Vec<String> = deck::VARIABLES
        .iter()
        .filter(|v| v.causality == hsi_walker::fmi::framework::Causality::Output)
        .filter(|v| v.value_type == hsi_walker::fmi::framework::ValueType::Real)
        .map(|v| v.name.to_owned())
        .collect();
    assert_eq!(bridge.fmu.do_step(0.0, 0.3), OK);
    let saved = bridge.fmu.save();
    let bytes = bridge.fmu.serialize(saved);
    assert_eq!(bridge.fmu.do_step(0.3, 0.4), OK);
    let first = bridge.get(&names);
    assert_eq!(bridge.fmu.restore(saved), OK);
    assert_eq!(bridge.fmu.do_step(0.3, 0.4), OK);
    assert_eq!(bridge.get(&names), first);
    let (status, copy) = bridge.fmu.deserialize(&bytes);
    assert_eq!(status, OK, "{:?}", bridge.fmu.log.errors());
    assert_eq!(bridge.fmu.restore(copy), OK);
    assert_eq!(bridge.fmu.do_step(0.3, 0.4), OK);
    let again = bridge.get(&names);
    assert_eq!(
        again.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
        first.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
    );
    bridge.fmu.free_state(saved);
    bridge.fmu.free_state(copy);

    // A deck state is not a walker state.
    let walker = Fmu::new("walker");
    let (status, _) = walker.deserialize(&bytes);
    assert_eq!(status, ERROR);
    assert!(
        walker.log.last_error().contains("GUID"),
        "{}",
        walker.log.last_error()
    );
}

#[test]
fn an_unknown_guid_names_the_models_of_the_library() {
    let log = Fmu::instantiate(Instantiate {
        guid: Some("{00000000-0000-0000-0000-000000000000}".to_owned()),
        ..Default::default()
    })
    .err()
    .expect("refused");
    let error = log.last_error();
    for kind in models::models() {
        assert!(
            error.contains(kind.name) && error.contains(kind.guid()),
            "{error}"
        );
    }
}
