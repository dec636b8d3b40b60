//! Every model's table follows the FMI 2.0 rules, and the walker behaves
//! on the framework as it is documented.

use super::walker::{self, Walker, WalkerConfig};
use super::{models, rows::WalkerValues};
use crate::fmi::framework::fmu::Fmu;
use crate::fmi::framework::{
    Causality, FmuModel, Initial, Phase, Physics, Range, ValueType, Variability,
};
use crate::physics::{BeamDeck, Gait, SolverOptions, WalkerSetup};

#[test]
fn value_references_are_positions_and_names_unique() {
    for kind in models() {
        let variables = (kind.variables)();
        for (i, v) in variables.iter().enumerate() {
            assert_eq!(v.vr as usize, i, "{}", v.name);
            assert!(!v.description.is_empty(), "{}", v.name);
            assert_eq!(
                variables.iter().filter(|w| w.name == v.name).count(),
                1,
                "{}",
                v.name
            );
        }
    }
}

#[test]
fn attributes_are_consistent_with_fmi2_rules() {
    for kind in models() {
        for v in (kind.variables)() {
            match v.causality {
                Causality::Input => {
                    assert!(v.initial.is_none() && v.start.is_some(), "{}", v.name)
                }
                Causality::Parameter => {
                    assert_eq!(v.variability, Variability::Fixed, "{}", v.name);
                    assert_eq!(v.initial, Some(Initial::Exact), "{}", v.name);
                    assert!(v.start.is_some(), "{}", v.name);
                }
                Causality::Output => {
                    assert_eq!(v.initial, Some(Initial::Calculated), "{}", v.name);
                    assert!(v.start.is_none(), "{}", v.name);
                    assert_eq!(v.range, Range::ANY, "{}", v.name);
                }
            }
            match v.value_type {
                ValueType::Real => {
                    assert!(v.unit.is_some(), "{}", v.name);
                    if let Some(start) = v.start {
                        assert!(v.range.contains(start.real().unwrap()), "{}", v.name);
                    }
                }
                _ => {
                    assert_ne!(v.variability, Variability::Continuous, "{}", v.name);
                    assert!(v.unit.is_none(), "{}", v.name);
                    assert_eq!(v.range, Range::ANY, "{}", v.name);
                }
            }
            if v.value_type == ValueType::Boolean {
                assert!(v.start.is_none_or(|s| s.boolean().is_some()), "{}", v.name);
            }
        }
    }
}

#[test]
fn every_unit_has_a_base_unit() {
    for kind in models() {
        for unit in crate::fmi::description::units_of((kind.variables)()) {
            assert!(crate::fmi::description::base_unit(unit).is_some(), "{unit}");
        }
    }
}

#[test]
fn every_model_declares_the_output_derivatives_of_every_real_output() {
    for kind in models() {
        let xml = (kind.model_description)();
        assert!(
            xml.contains("maxOutputDerivativeOrder=\"2\""),
            "{}",
            kind.name
        );
    }
}

#[test]
fn walker_derivative_orders() {
    let orders = Walker::table().derivative_orders(Walker::OUTPUT_RATE_ORDER);
    let order = |name| orders[walker::by_name(name).unwrap().vr as usize];
    // maxOutputDerivativeOrder="2" holds for every Real output.
    for variable in walker::outputs().filter(|v| v.value_type == ValueType::Real) {
        assert_eq!(order(variable.name), 2, "{}", variable.name);
    }
}

#[test]
fn start_config_matches_the_paper() {
    let c: &WalkerConfig = Walker::table().start();
    assert_eq!(c.walker.gait, Gait::PAPER_MODERATE);
    assert_eq!(c.deck, BeamDeck::PAPER);
    assert_eq!(c.walker.setup, WalkerSetup::default());
    assert_eq!(c.walker.mass, 100.0);
    assert_eq!(
        *c,
        WalkerConfig {
            walker: WalkerValues::default(),
            deck: BeamDeck::PAPER
        }
    );
    let model = Fmu::<Walker>::new().unwrap();
    assert_eq!(model.tolerance(), SolverOptions::DEFAULT_TOLERANCE);
}

#[test]
fn configuring_accepts_any_order_and_stepping_refuses_as_a_whole() {
    let mut model = Fmu::<Walker>::new().unwrap();
    let vr = |name| walker::by_name(name).unwrap().vr;
    // v0 below the current dip: stored, reported as incomplete.
    let out = model
        .set_reals(&[vr("gait.peak_speed")], &[0.3], Phase::Configuring)
        .unwrap();
    assert!(out.incomplete.unwrap().contains("gait.speed_dip"));
    assert!(model.ensure_ready().is_err());
    let out = model
        .set_reals(&[vr("gait.speed_dip")], &[0.1], Phase::Configuring)
        .unwrap();
    assert!(out.incomplete.is_none());
    assert!(model.ensure_ready().is_ok());

    // While stepping the same order is refused, and nothing changes.
    let e = model
        .set_reals(&[vr("gait.peak_speed")], &[0.05], Phase::Stepping)
        .unwrap_err();
    assert!(
        e.contains("gait.speed_dip") && e.contains("gait.peak_speed = 0.05"),
        "{e}"
    );
    let mut v = [0.0];
    model.get_reals(&[vr("gait.peak_speed")], &mut v).unwrap();
    assert_eq!(v[0], 0.3);
    // Both in one call are fine: the gait changes, the mass does not.
    let out = model
        .set_reals(
            &[vr("gait.peak_speed"), vr("gait.speed_dip")],
            &[0.05, 0.01],
            Phase::Stepping,
        )
        .unwrap();
    assert!(out.messages.iter().any(|m| m.contains("new gait")));
    assert!(!out.messages.iter().any(|m| m.contains("walker.mass")));
}
