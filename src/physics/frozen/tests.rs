//! The take-over of walkers' parts between nodes at the same instant.

use super::*;
use crate::physics::half_sines::half_sine_deck;
use crate::physics::heading::WalkerFrame;
use crate::physics::ports::Ports;
use crate::physics::walker::Walker;
use crate::physics::{BeamDeck, Gait, ModalDeck, WalkerSetup};

const T: f64 = 2.0;

/// Walkers mid-step at `T`, and the last one starting at `x = 0`, the
/// deck's end, at `T`: its footprint is on a kink. Their schedules at
/// `T` and their shares.
fn shares(
    deck: &ModalDeck,
    coefficients: &[ModeCoefficients],
    masses: &[f64],
) -> (Vec<Walker>, Vec<ActiveWalker>) {
    let mut at_foot = vec![ModeSample::default(); coefficients.len()];
    (masses.iter().enumerate())
        .map(|(j, &mass)| {
            let last = j + 1 == masses.len();
            let setup = WalkerSetup {
                start_position: if last { 0.0 } else { 4.0 + 9.0 * j as f64 },
                start_time: if last { T } else { 0.13 * j as f64 },
                ..WalkerSetup::default()
            };
            let gait = Gait::PAPER_GAITS[j % 3];
            let schedule = Walker::new(setup.start_position, setup.start_time, gait).at(T);
            let frame = WalkerFrame::default();
            let share = ActiveWalker::new(
                &schedule,
                mass,
                &setup,
                frame,
                deck,
                coefficients,
                &mut at_foot,
            );
            (schedule, share)
        })
        .unzip()
}

/// The bits of `u` at a few states of the deck.
fn load_bits(loading: &Loading<'_>, frozen: &FrozenLoad) -> Vec<u64> {
    let n = loading.coefficients.len();
    let mut scratch = Scratch::new(n);
    let mut u = vec![0.0; n];
    let mut bits = Vec::new();
    for state in 0..3 {
        let eta: Vec<f64> = (0..n).map(|k| 1e-3 * (state * n + k) as f64).collect();
        let eta_dot: Vec<f64> = (0..n).map(|k| 2e-3 * (k as f64 - state as f64)).collect();
        loading
            .frozen_load(frozen, &eta, &eta_dot, &mut u, &mut scratch)
            .unwrap();
        bits.extend(u.iter().map(|u| u.to_bits()));
    }
    bits
}

#[test]
fn a_node_takes_over_exactly_the_walkers_left_unchanged_at_its_instant() {
    let deck = half_sine_deck(&BeamDeck::PAPER, 6).unwrap();
    let coefficients = ModeCoefficients::of_deck(&deck);
    let ports = Ports::new(0, coefficients.len());
    let mut scratch = Scratch::new(coefficients.len());
    let (schedules, before) = shares(&deck, &coefficients, &[70.0, 80.0, 90.0, 75.0]);
    // Walker 1's mass changes at `T`; an update that changes nothing
    // keeps the share's key.
    let mut after = before.clone();
    let mut at_foot = vec![ModeSample::default(); coefficients.len()];
    for (j, share) in after.iter_mut().enumerate() {
        let mass = if j == 1 { 85.0 } else { share.mass };
        share.update(&schedules[j], mass, &deck, &coefficients, &mut at_foot);
    }
    let kink_walker = before[3].loading_motion().unwrap().reference(T);
    let heading = kink_walker.footprint_velocity()[0];
    assert!(deck
        .kink_under(kink_walker.footprint()[0], heading)
        .is_some());
    let loading = |walkers| Loading {
        deck: &deck,
        coefficients: &coefficients,
        walkers,
        standing: &[],
        ports: &ports,
        push_through: true,
    };
    let (ending, starting) = (loading(&before[..]), loading(&after[..]));
    let mut freeze = |t: f64, reuse: Reuse<'_>, side: KinkSide| {
        let mut frozen = FrozenLoad::default();
        let keep = matches!(reuse, Reuse::Keep);
        let walkers = if keep { &ending } else { &starting };
        walkers
            .freeze(t, side, &mut frozen, reuse, &mut scratch)
            .unwrap();
        frozen
    };
    // The last node of a step, and the first of the next one afresh.
    let last = freeze(T, Reuse::Keep, KinkSide::Behind);
    let fresh = load_bits(&starting, &freeze(T, Reuse::Afresh, KinkSide::Ahead));
    let taken_over = freeze(T, Reuse::From(&last), KinkSide::Ahead);
    assert_eq!(load_bits(&starting, &taken_over), fresh);
    // Poisoned parts show what is taken over: walkers 0 and 2 only.
    let mut poisoned = |walkers: &[usize], time: f64| {
        let mut last = freeze(time, Reuse::Keep, KinkSide::Behind);
        let n = coefficients.len();
        for &j in walkers {
            last.kept.constants[j * n..(j + 1) * n].fill(f64::NAN);
        }
        let first = freeze(T, Reuse::From(&last), KinkSide::Ahead);
        load_bits(&starting, &first)
    };
    for unchanged in [0, 2] {
        let bits = poisoned(&[unchanged], T);
        assert!(
            bits.iter().all(|&b| f64::from_bits(b).is_nan()),
            "walker {unchanged}"
        );
    }
    assert_eq!(poisoned(&[1, 3], T), fresh, "changed, and on a kink");
    assert_eq!(poisoned(&[0, 1, 2, 3], T + 1e-9), fresh, "another instant");
}
