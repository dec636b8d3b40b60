//! The physics core's contract with its callers: refused parameters, state
//! save and restore, inputs changed during a run, start and exit of the walk.

mod common;

use common::*;
use hsi_walker::physics::{
    BeamDeck, Gait, Marks, ParamError, Simulation, SolverOptions, StateError, WalkerSetup,
};
use std::collections::HashSet;

/// A 100 kg walker set up as `setup` on the paper's beam.
fn paper_walker(setup: WalkerSetup, gait: Gait) -> Simulation {
    let deck = BeamDeck::PAPER.build().unwrap();
    Simulation::new(deck, setup, gait, 100.0, SolverOptions::default()).unwrap()
}

fn moderate() -> Simulation {
    paper_simulation(
        Gait::PAPER_MODERATE,
        100.0,
        SolverOptions::DEFAULT_TOLERANCE,
        true,
    )
}

fn refused_gait(change: impl Fn(&mut Gait)) -> ParamError {
    let mut gait = Gait::PAPER_MODERATE;
    change(&mut gait);
    gait.validate().expect_err("gait must be refused")
}

#[test]
fn gaits_that_are_not_gaits_are_refused_by_name_value_and_range() {
    let cases: Vec<(ParamError, &str, f64)> = vec![
        (
            refused_gait(|g| g.step_length = 0.0),
            "gait.step_length",
            0.0,
        ),
        (
            refused_gait(|g| g.step_length = f64::NAN),
            "gait.step_length",
            f64::NAN,
        ),
        (
            refused_gait(|g| g.step_width = -0.1),
            "gait.step_width",
            -0.1,
        ),
        (
            refused_gait(|g| g.lateral_offset = f64::INFINITY),
            "gait.lateral_offset",
            f64::INFINITY,
        ),
        (
            refused_gait(|g| g.lateral_sway = -0.01),
            "gait.lateral_sway",
            -0.01,
        ),
        (refused_gait(|g| g.com_height = 0.0), "gait.com_height", 0.0),
        (
            refused_gait(|g| g.vertical_sway = 1.5),
            "gait.vertical_sway",
            1.5,
        ),
        (
            refused_gait(|g| g.peak_speed = -1.0),
            "gait.peak_speed",
            -1.0,
        ),
        (refused_gait(|g| g.speed_dip = 2.0), "gait.speed_dip", 2.0),
        (refused_gait(|g| g.speed_dip = -0.1), "gait.speed_dip", -0.1),
    ];
    for (error, name, value) in cases {
        assert_eq!(error.name, name);
        assert!(error.value == value || (error.value.is_nan() && value.is_nan()));
        let message = error.to_string();
        assert!(message.starts_with(name), "{message}");
        assert!(message.contains("valid is"), "{message}");
    }
    // v0 pi <= 2 h_v is refused (it implies h_v > v0) with the range in words.
    let error = refused_gait(|g| {
        g.peak_speed = 1.0;
        g.speed_dip = 1.6;
    });
    assert_eq!(error.name, "gait.speed_dip");
    assert!(
        error.valid.contains("gait.peak_speed = 1"),
        "{}",
        error.valid
    );
    for gait in Gait::PAPER_GAITS {
        gait.validate().unwrap();
    }
}

#[test]
fn bad_deck_walker_and_solver_parameters_are_refused() {
    let deck = |change: fn(&mut BeamDeck)| {
        let mut beam = BeamDeck::PAPER;
        change(&mut beam);
        beam.build().expect_err("deck must be refused")
    };
    assert_eq!(deck(|d| d.length = 0.0).name, "deck.length");
    assert_eq!(deck(|d| d.width = -4.0).name, "deck.width");
    assert_eq!(
        deck(|d| d.mass_per_area = f64::NAN).name,
        "deck.mass_per_area"
    );
    assert_eq!(
        deck(|d| d.frequencies_hz[1] = 0.0).name,
        "deck.frequency[2]"
    );
    assert_eq!(
        deck(|d| d.damping_ratios[2] = 1.0).name,
        "deck.damping_ratio[3]"
    );
    assert_eq!(
        deck(|d| d.damping_ratios[0] = -0.01).name,
        "deck.damping_ratio[1]"
    );

    let build = |setup: WalkerSetup, mass: f64, tolerance: f64| {
        Simulation::new(
            BeamDeck::PAPER.build().unwrap(),
            setup,
            Gait::PAPER_MODERATE,
            mass,
            SolverOptions { tolerance },
        )
        .map(|_| ())
        .unwrap_err()
    };
    let setup = WalkerSetup::default();
    assert_eq!(build(setup, -1.0, 1e-8).name, "walker.mass");
    assert_eq!(build(setup, f64::NAN, 1e-8).name, "walker.mass");
    assert_eq!(
        build(
            WalkerSetup {
                start_time: -1.0,
                ..setup
            },
            100.0,
            1e-8
        )
        .name,
        "walker.start_time"
    );
    assert_eq!(
        build(
            WalkerSetup {
                start_position: f64::NAN,
                ..setup
            },
            100.0,
            1e-8
        )
        .name,
        "walker.start_position"
    );
    assert_eq!(
        build(
            WalkerSetup {
                gravity: 0.0,
                ..setup
            },
            100.0,
            1e-8
        )
        .name,
        "gravity"
    );
    assert_eq!(build(setup, 100.0, 0.0).name, "tolerance");
    assert_eq!(build(setup, 100.0, f64::NAN).name, "tolerance");
}

#[test]
fn refused_inputs_leave_the_run_untouched() {
    let mut sim = moderate();
    sim.advance_to(3.0).unwrap();
    let before = sim.state_bytes();
    assert_eq!(sim.set_mass(-5.0).unwrap_err().name, "walker.mass");
    let bad = Gait {
        speed_dip: 9.0,
        ..Gait::PAPER_FAST
    };
    assert_eq!(sim.set_gait(bad).unwrap_err().name, "gait.speed_dip");
    assert_eq!(sim.state_bytes(), before);
    assert_eq!(sim.gait(), Gait::PAPER_MODERATE);
    assert!(sim.advance_to(2.0).is_err(), "time does not run backwards");
    assert!(sim.advance_to(f64::NAN).is_err());
    assert_eq!(sim.state_bytes(), before);
}

#[test]
fn saved_states_continue_bit_identically() {
    let mut sim = moderate();
    sim.advance_to(7.123).unwrap();
    let copy = sim.clone();
    let bytes = sim.state_bytes();
    let mut restored = moderate();
    restored.read_state(&bytes).unwrap();
    assert_eq!(restored.state_bytes(), bytes);
    let mut runs = [sim, copy, restored];
    for k in 1..=500 {
        let t = 7.123 + k as f64 * 0.013;
        let outputs: Vec<_> = runs
            .iter_mut()
            .map(|run| {
                run.advance_to(t).unwrap();
                run.outputs()
            })
            .collect();
        for other in &outputs[1..] {
            for (a, b) in outputs[0].eta.iter().zip(&other.eta) {
                assert_eq!(a.to_bits(), b.to_bits(), "t = {t}");
            }
            assert_eq!(outputs[0], *other);
        }
    }
}

#[test]
fn damaged_or_foreign_states_are_refused_and_change_nothing() {
    let mut sim = moderate();
    sim.advance_to(4.0).unwrap();
    let bytes = sim.state_bytes();
    let mut target = moderate();
    target.advance_to(1.0).unwrap();
    let untouched = target.state_bytes();
    for length in 0..bytes.len() {
        assert!(
            matches!(
                target.read_state(&bytes[..length]),
                Err(StateError::Truncated { .. }) | Err(StateError::WrongFormat)
            ),
            "prefix of {length} bytes"
        );
    }
    let mut longer = bytes.clone();
    longer.push(0);
    assert_eq!(
        target.read_state(&longer),
        Err(StateError::TrailingBytes(1))
    );
    let mut foreign = bytes.clone();
    foreign[0] ^= 0xff;
    assert_eq!(target.read_state(&foreign), Err(StateError::WrongFormat));
    // A non-finite mass in an otherwise intact state.
    let mut poisoned = bytes.clone();
    let mass_at = 8 + 8;
    poisoned[mass_at..mass_at + 8].copy_from_slice(&f64::NAN.to_bits().to_le_bytes());
    assert!(matches!(
        target.read_state(&poisoned),
        Err(StateError::Invalid(_))
    ));
    // Pseudo-random bytes behind a valid tag.
    let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
    for _ in 0..200 {
        let mut noise = bytes[..8].to_vec();
        for _ in 0..bytes.len() - 8 {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            noise.push(seed as u8);
        }
        assert!(target.read_state(&noise).is_err());
    }
    assert_eq!(target.state_bytes(), untouched);
}

#[test]
fn a_new_gait_starts_at_the_next_foot_change() {
    let old = Gait::PAPER_MODERATE;
    let new = Gait::PAPER_FAST;
    let mut sim = moderate();
    let period = old.step_period();
    sim.advance_to(3.4 * period).unwrap();
    let under_way = sim.active_step();
    assert_eq!(under_way.index, 3);
    sim.set_gait(new).unwrap();
    assert_eq!(sim.gait(), new);
    // The step under way keeps its gait and its end.
    sim.advance_to(3.9 * period).unwrap();
    assert_eq!(sim.active_step(), under_way);
    let just_before = 4.0 * period - 1e-9;
    sim.advance_to(just_before).unwrap();
    let x_before = sim.outputs().com_position[0];
    // At the foot change the new gait takes over where the old step ended.
    sim.advance_to(under_way.end_time).unwrap();
    let next = sim.active_step();
    assert_eq!(next.index, 4);
    assert_eq!(next.gait, new);
    assert_eq!(next.start_time, under_way.end_time);
    assert!((next.start_x - 4.0 * old.step_length).abs() < 1e-12);
    let outputs = sim.outputs();
    assert!(
        (outputs.com_position[0] - x_before).abs() < 1e-8,
        "x_r continuous"
    );
    // Foot under the new gait, on the side that alternation gives step 4.
    let foot = outputs.contact_point;
    assert!((foot[0] - (4.0 * old.step_length + new.step_length / 2.0)).abs() < 1e-12);
    assert!((foot[1] - new.step_width / 2.0).abs() < 1e-12);
    // Following steps last the new period.
    sim.advance_to(under_way.end_time + 2.5 * new.step_period())
        .unwrap();
    let later = sim.active_step();
    assert_eq!(later.index, 6);
    assert!((later.start_time - (under_way.end_time + 2.0 * new.step_period())).abs() < 1e-12);
    assert!((sim.outputs().contact_point[1] - new.step_width / 2.0).abs() < 1e-12);
}

#[test]
fn a_gait_set_exactly_at_a_foot_change_waits_for_the_following_one() {
    let mut sim = moderate();
    let period = Gait::PAPER_MODERATE.step_period();
    sim.advance_to(2.0 * period).unwrap();
    assert_eq!(sim.active_step().index, 2);
    sim.set_gait(Gait::PAPER_SLOW).unwrap();
    assert_eq!(sim.active_step().gait, Gait::PAPER_MODERATE);
    sim.advance_to(3.0 * period + 0.01).unwrap();
    assert_eq!(sim.active_step().gait, Gait::PAPER_SLOW);
}

#[test]
fn a_new_mass_acts_at_once() {
    let mut sim = paper_simulation(Gait::PAPER_MODERATE, 100.0, 1e-10, false);
    sim.advance_to(5.03).unwrap();
    let heavy = sim.outputs().contact_force;
    sim.set_mass(50.0).unwrap();
    let light = sim.outputs().contact_force;
    for c in 0..3 {
        assert!(
            (light[c] - heavy[c] / 2.0).abs() < 1e-9 * heavy[2].abs(),
            "{light:?} vs {heavy:?}"
        );
    }
    sim.advance_to(6.0).unwrap();
    assert!(sim.outputs().contact_force[2] > -600.0);
}

#[test]
fn before_its_start_time_the_walker_is_absent() {
    let setup = WalkerSetup {
        start_time: 2.5,
        start_position: 10.0,
        ..WalkerSetup::default()
    };
    let mut sim = paper_walker(setup, Gait::PAPER_MODERATE);
    sim.advance_to(2.4).unwrap();
    let waiting = sim.outputs();
    assert!(!waiting.walking && !waiting.on_deck);
    assert_eq!(waiting.contact_force, [0.0; 3]);
    assert!(waiting
        .eta
        .iter()
        .chain(&waiting.eta_dot)
        .all(|&e| e == 0.0));
    sim.advance_to(2.5).unwrap();
    let started = sim.outputs();
    assert!(started.walking && started.on_deck);
    assert_eq!(started.step_index, 0);
    assert!((started.contact_point[0] - 10.35).abs() < 1e-12);
    assert!(started.contact_force[2] < -900.0);
    sim.advance_to(3.0).unwrap();
    assert!(sim.outputs().eta[0] < 0.0, "the deck deflects downwards");
}

#[test]
fn a_walker_starting_before_the_deck_loads_it_from_its_first_step_on_it() {
    let gait = Gait::PAPER_MODERATE;
    let setup = WalkerSetup {
        start_position: -2.0,
        ..WalkerSetup::default()
    };
    let mut sim = paper_walker(setup, gait);
    let period = gait.step_period();
    // Steps 0-1 have feet at -1.65 and -0.95 m; step 2's foot (-0.25 m) too; step 3 at 0.45 m.
    sim.advance_to(2.5 * period).unwrap();
    let off = sim.outputs();
    assert!(!off.on_deck && off.contact_force == [0.0; 3]);
    assert!(
        off.eta.iter().all(|&e| e == 0.0),
        "deck untouched: {:?}",
        off.eta
    );
    sim.advance_to(3.5 * period).unwrap();
    let on = sim.outputs();
    assert!(on.on_deck && on.contact_force[2] < -500.0);
}

#[test]
fn after_the_crossing_the_deck_vibrates_freely() {
    let gait = Gait::PAPER_FAST;
    let mut sim = paper_simulation(gait, 100.0, SolverOptions::DEFAULT_TOLERANCE, true);
    let leave = crossing_time(&gait) + 1.0;
    sim.advance_to(leave).unwrap();
    let gone = sim.outputs();
    assert!(!gone.on_deck && gone.contact_force == [0.0; 3]);
    assert!(gone.com_position[0] > 50.0);
    // Free decay: amplitude envelope shrinks by exp(-zeta omega t) per mode 1.
    let omega = 2.0 * std::f64::consts::PI * 0.7;
    let energy =
        |o: &hsi_walker::physics::Outputs| o.eta_dot[0].powi(2) + omega * omega * o.eta[0].powi(2);
    let e0 = energy(&gone);
    sim.advance_to(leave + 20.0).unwrap();
    let e1 = energy(&sim.outputs());
    let expected = (-2.0 * 0.005 * omega * 20.0).exp();
    assert!(
        (e1 / e0 / expected - 1.0).abs() < 0.02,
        "energy ratio {} vs {expected}",
        e1 / e0
    );
}

#[test]
fn lightly_damped_modes_keep_decaying_long_after_the_crossing() {
    // With 0.1 % damping the 1.4 Hz lateral and torsional modes decay by
    // exp(-0.001 * 8.8 * 3400) ~ 1e-13 in the hour after the walker leaves;
    // they must not settle at a level the integrator's own amplification
    // sustains once they are below its error floor.
    let deck = BeamDeck {
        damping_ratios: [0.001; 3],
        ..BeamDeck::PAPER
    };
    let mut sim = Simulation::new(
        deck.build().unwrap(),
        WalkerSetup::default(),
        Gait::PAPER_MODERATE,
        100.0,
        SolverOptions::default(),
    )
    .unwrap();
    let window_peak = |sim: &mut Simulation, from: f64| {
        (0..=200)
            .map(|k| {
                sim.advance_to(from + 0.05 * k as f64).unwrap();
                let eta = sim.outputs().eta;
                eta[1].abs().max(eta[2].abs())
            })
            .fold(0.0, f64::max)
    };
    let after_crossing = window_peak(&mut sim, 50.0);
    let an_hour_later = window_peak(&mut sim, 3450.0);
    // Exact: about 6e-7 m times 1e-13. Far below the error floor the
    // integrator cannot follow the decay exactly, but it must not stall.
    assert!(after_crossing > 1e-7, "{after_crossing:e}");
    assert!(
        an_hour_later < 1e-14,
        "modes 2-3 stalled at {an_hour_later:e}"
    );
}

#[test]
fn the_marks_are_the_discrete_outputs_before_during_and_after_a_crossing() {
    // From before its start time, off the deck, on, and off again beyond it.
    let gait = Gait::PAPER_FAST;
    let setup = WalkerSetup {
        start_time: 0.5,
        start_position: -2.0,
        ..WalkerSetup::default()
    };
    let mut sim = paper_walker(setup, gait);
    let end = 0.5 + crossing_time(&gait) + 2.0;
    let mut seen = (HashSet::new(), HashSet::new(), HashSet::new());
    for k in 0..=(end / 0.01) as usize {
        sim.advance_to(k as f64 * 0.01).unwrap();
        let (marks, outputs) = (sim.marks(), sim.outputs());
        let expected = Marks {
            step_index: outputs.step_index,
            walking: outputs.walking,
            on_deck: outputs.on_deck,
        };
        assert_eq!(marks, expected, "t = {}", sim.time());
        seen.0.insert(marks.step_index);
        seen.1.insert(marks.walking);
        seen.2.insert(marks.on_deck);
    }
    let counts = (seen.0.len(), seen.1.len(), seen.2.len());
    assert!(
        counts.0 > 50 && counts.1 == 2 && counts.2 == 2,
        "{counts:?}"
    );
}
