//! The engine's sampling of `eta''` on a fixed grid from its dense output
//! (`Engine::advance_sampling`), which the response metrics of the crowd
//! FMUs take: the samples do not depend on how the advance is divided
//! into communication steps, and they agree with the exact `eta''` of the
//! coupled equations at the same instants, also where a walker's or a
//! port's footprint leaves the deck and the load jumps.

mod common;

use common::Recorder;
use hsi_walker::physics::multi_deck::{MultiWalkerDeck, PortLoad};
use hsi_walker::physics::{BeamDeck, Direction, Gait, SolverOptions, WalkerSetup};

const DURATION: f64 = 4.0;
const INTERVAL: f64 = 1e-3;

/// Twelve walkers of the three paper gaits on the paper's beam, interaction
/// on, spread along it with their first steps spread over half a second.
fn crowd() -> MultiWalkerDeck {
    crowd_of(true)
}

/// [`crowd`] without the interaction: its foot changes are jumps inside
/// the steps, whose part of the state the samples carry from instant to
/// instant.
fn moving_forces() -> MultiWalkerDeck {
    crowd_of(false)
}

fn crowd_of(interaction: bool) -> MultiWalkerDeck {
    let length = BeamDeck::PAPER.length;
    let walkers: Vec<_> = (0..12)
        .map(|j| {
            let setup = WalkerSetup {
                start_position: length * j as f64 / 12.0,
                start_time: 0.5 * (j as f64 * 0.618_033_988_75).fract(),
                interaction,
                ..WalkerSetup::default()
            };
            (Gait::PAPER_GAITS[j % 3], 60.0 + 3.0 * j as f64, setup)
        })
        .collect();
    let deck = BeamDeck::PAPER.build().unwrap();
    MultiWalkerDeck::with_walkers(deck, &walkers, 0, SolverOptions::default()).unwrap()
}

/// Three walkers of the interaction whose footprints leave the paper's
/// beam within `DURATION`: two at `x = L`, one heading `-x` at `x = 0`.
/// Past an end `phi'` at the footprint drops to zero, and the load with it
/// (`f_r`, eq. 13): the step that starts there must see the far side.
fn leaving() -> MultiWalkerDeck {
    let length = BeamDeck::PAPER.length;
    let walkers: Vec<_> = [
        (Gait::PAPER_SLOW, length - 2.0, 0.0, Direction::PositiveX),
        (Gait::PAPER_FAST, length - 3.5, 0.3037, Direction::PositiveX),
        (
            Gait::PAPER_MODERATE,
            length - 2.5,
            0.1411,
            Direction::NegativeX,
        ),
    ]
    .into_iter()
    .map(|(gait, start_position, start_time, direction)| {
        let setup = WalkerSetup {
            start_position,
            start_time,
            direction,
            ..WalkerSetup::default()
        };
        (gait, 75.0, setup)
    })
    .collect();
    let deck = BeamDeck::PAPER.build().unwrap();
    MultiWalkerDeck::with_walkers(deck, &walkers, 0, SolverOptions::default()).unwrap()
}

/// A port carrying 75 kg whose footprint, moving at 1.3 m/s from its one
/// load sample at `t = 0`, leaves the paper's beam at `x = L` at 0.385 s
/// (off the sampling grid): past it the shapes at the footprint vanish, the
/// mass it carries no longer rides on the deck, and the load jumps. Its
/// force stays at a point on the deck.
fn port_leaving() -> MultiWalkerDeck {
    let length = BeamDeck::PAPER.length;
    let deck = BeamDeck::PAPER.build().unwrap();
    let mut sim = MultiWalkerDeck::with_walkers(deck, &[], 1, SolverOptions::default()).unwrap();
    let mut load = PortLoad::NONE;
    load.force = [0.0, 40.0, -735.0];
    load.mass = 75.0;
    load.point = [length - 2.0, 0.3];
    load.footprint = [length - 0.5, 0.3];
    load.footprint_velocity = [1.3, 0.0];
    sim.set_loads(&[load]).unwrap();
    sim
}

/// The samples up to `DURATION` with communication points every `step`.
fn sampled_from(mut deck: MultiWalkerDeck, step: f64) -> Vec<Vec<f64>> {
    let mut recorder = Recorder::new(INTERVAL);
    let count = (DURATION / step - 1e-9).ceil() as usize;
    for k in 1..=count {
        let t = (k as f64 * step).min(DURATION);
        deck.engine_mut()
            .advance_sampling(t, &mut recorder)
            .unwrap();
    }
    recorder.samples
}

#[test]
fn samples_do_not_depend_on_the_communication_grid() {
    for setup in [crowd, moving_forces] {
        assert_samples_do_not_depend_on_the_communication_grid(setup);
    }
}

fn assert_samples_do_not_depend_on_the_communication_grid(setup: fn() -> MultiWalkerDeck) {
    let one = sampled_from(setup(), DURATION);
    assert_eq!(one.len(), (DURATION / INTERVAL).round() as usize + 1);
    for step in [1e-3, 0.01, 0.137, 1.0] {
        let other = sampled_from(setup(), step);
        assert_eq!(other.len(), one.len(), "communication step {step} s");
        let first = (0..one.len()).find(|&i| other[i] != one[i]);
        assert!(
            first.is_none(),
            "communication step {step} s: sample {first:?} differs: {:?} against {:?}",
            first.map(|i| &other[i]),
            first.map(|i| &one[i])
        );
    }
}

#[test]
fn samples_match_the_exact_accelerations_at_their_instants() {
    assert_samples_match_the_exact_accelerations(crowd, 1e-6);
    assert_samples_match_the_exact_accelerations(moving_forces, 1e-6);
}

#[test]
fn samples_match_the_exact_accelerations_where_footprints_leave_the_deck() {
    // Every footprint has left by the end.
    let mut deck = leaving();
    deck.advance_to(DURATION).unwrap();
    assert_eq!(deck.walkers_on_deck(), 0);
    // Taking the near side at the start of those steps left 4e-7 here.
    assert_samples_match_the_exact_accelerations(leaving, 1e-8);
}

#[test]
fn samples_match_the_exact_accelerations_where_a_port_footprint_leaves_the_deck() {
    // The load jumps where the footprint leaves: by far more than the
    // samples are allowed to miss.
    let crossing = 0.5 / 1.3;
    let mut deck = port_leaving();
    deck.advance_to(crossing - 1e-6).unwrap();
    let before = deck.outputs().eta_ddot;
    deck.advance_to(crossing + 1e-6).unwrap();
    let after = deck.outputs().eta_ddot;
    let jump = (before.iter().zip(&after)).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    let peak = before.iter().fold(0.0f64, |m, a| m.max(a.abs()));
    eprintln!(
        "eta'' jumps by {:.2e} of its value where the footprint leaves",
        jump / peak
    );
    assert!(jump > 1e-4 * peak, "{jump:e} against {peak:e}");
    assert_samples_match_the_exact_accelerations(port_leaving, 1e-8);
}

/// The samples of `setup`'s deck at 0.25 s communication steps against
/// `eta''` evaluated at each instant from the state there, within
/// `allowed` of each mode's peak.
fn assert_samples_match_the_exact_accelerations(setup: fn() -> MultiWalkerDeck, allowed: f64) {
    let samples = sampled_from(setup(), 0.25);
    let mut deck = setup();
    let modes = samples[0].len();
    let mut peaks = vec![0.0f64; modes];
    let mut deviations = vec![0.0f64; modes];
    for (i, sample) in samples.iter().enumerate() {
        deck.advance_to(i as f64 * INTERVAL).unwrap();
        let exact = deck.outputs().eta_ddot;
        for k in 0..modes {
            peaks[k] = peaks[k].max(exact[k].abs());
            deviations[k] = deviations[k].max((sample[k] - exact[k]).abs());
        }
    }
    for k in 0..modes {
        let relative = deviations[k] / peaks[k];
        eprintln!(
            "mode {}: sampled eta'' within {relative:.2e} of its peak",
            k + 1
        );
        assert!(relative < allowed, "mode {}: {relative:e}", k + 1);
    }
}

#[test]
fn a_restored_deck_samples_on_bit_for_bit() {
    for setup in [crowd, moving_forces] {
        for saved_at in [1.2345, 2.6789, 3.1234] {
            let mut deck = setup();
            let mut recorder = Recorder::new(INTERVAL);
            deck.engine_mut()
                .advance_sampling(saved_at, &mut recorder)
                .unwrap();
            let state = deck.state_bytes();
            let taken = recorder.samples.len();
            deck.engine_mut()
                .advance_sampling(DURATION, &mut recorder)
                .unwrap();
            // Another deck, restored to the saved state with the samples then.
            let mut restored = setup();
            restored.read_state(&state).unwrap();
            let mut again = Recorder {
                interval: INTERVAL,
                samples: recorder.samples[..taken].to_vec(),
            };
            restored
                .engine_mut()
                .advance_sampling(DURATION, &mut again)
                .unwrap();
            assert_eq!(again.samples, recorder.samples, "saved at {saved_at} s");
        }
    }
}
