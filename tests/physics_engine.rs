//! The engine's stepper against exact solutions: the free vibration of a
//! lightly damped deck over an hour, superposition of a hundred walkers
//! without interaction, and the many-walker solves (Woodbury and dense)
//! against the literal dense solve of MODEL.md's "Many walkers".

use hsi_walker::physics::coupled::ModeCoefficients;
use hsi_walker::physics::frozen::Solver;
use hsi_walker::physics::half_sines::half_sine_deck;
use hsi_walker::physics::multi_deck::MultiWalkerDeck;
use hsi_walker::physics::stepper::{Forcing, Stepper, DEGREE};
use hsi_walker::physics::{BeamDeck, Gait, SimError, Simulation, SolverOptions, WalkerSetup};
use std::f64::consts::PI;

/// Largest `|a - b|` over every mode and sample, relative to the peak of `|b|`.
fn relative_deviation(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    let mut worst: f64 = 0.0;
    let mut peak: f64 = 0.0;
    for (x, y) in a.iter().zip(b) {
        for (u, v) in x.iter().zip(y) {
            worst = worst.max((u - v).abs());
            peak = peak.max(v.abs());
        }
    }
    worst / peak
}

/// `eta` at `0.5 s, 1 s, ...` up to `duration`.
fn eta_series(deck: &mut MultiWalkerDeck, duration: f64) -> Vec<Vec<f64>> {
    (1..=(duration / 0.5) as usize)
        .map(|k| {
            deck.advance_to(0.5 * k as f64).unwrap();
            deck.outputs().eta
        })
        .collect()
}

#[test]
fn a_lightly_damped_deck_decays_at_exactly_zeta_omega_for_an_hour() {
    let zeta = 0.001;
    let beam = BeamDeck {
        damping_ratios: [zeta; 3],
        ..BeamDeck::PAPER
    };
    let mut sim = Simulation::new(
        beam.build().unwrap(),
        WalkerSetup::default(),
        Gait::PAPER_MODERATE,
        100.0,
        SolverOptions::default(),
    )
    .unwrap();
    // The walker is past the far end after about 40 s.
    let release = 60.0;
    sim.advance_to(release).unwrap();
    let at_release = sim.outputs();
    assert!(at_release.com_position[0] > beam.length + 10.0);
    let mut worst = [0.0f64; 3];
    for k in 1..=360 {
        let t = release + 10.0 * k as f64;
        sim.advance_to(t).unwrap();
        let now = sim.outputs();
        let tau = t - release;
        for (m, worst) in worst.iter_mut().enumerate() {
            // The free vibration of eq. (12) from the state at release.
            let omega = 2.0 * PI * beam.frequencies_hz[m];
            let damped = omega * (1.0 - zeta * zeta).sqrt();
            let (eta0, rate0) = (at_release.eta[m], at_release.eta_dot[m]);
            let envelope = (-zeta * omega * tau).exp();
            let exact = envelope
                * (eta0 * (damped * tau).cos()
                    + (rate0 + zeta * omega * eta0) / damped * (damped * tau).sin());
            let amplitude = (eta0 * eta0 + (rate0 / omega).powi(2)).sqrt();
            *worst = worst.max((now.eta[m] - exact).abs() / amplitude);
        }
    }
    eprintln!("an hour of free vibration at zeta = 0.001: largest deviation {worst:?} of the amplitude at release");
    for (m, w) in worst.iter().enumerate() {
        assert!(*w < 1e-9, "mode {}: {w:e}", m + 1);
    }
}

/// A hundred walkers of the paper's gaits, masses 55-100 kg, starting
/// over the first 40 s at or before the deck's start.
fn hundred_walkers(interaction: bool) -> Vec<(Gait, f64, WalkerSetup)> {
    (0..100)
        .map(|j| {
            let gait = Gait::PAPER_GAITS[j % 3];
            let setup = WalkerSetup {
                start_position: -0.05 * (j % 7) as f64,
                start_time: 0.4 * j as f64,
                interaction,
                ..WalkerSetup::default()
            };
            (gait, 55.0 + 0.45 * j as f64, setup)
        })
        .collect()
}

#[test]
fn a_hundred_walkers_without_interaction_are_the_sum_of_their_single_runs() {
    let deck = half_sine_deck(&BeamDeck::PAPER, 10).unwrap();
    let walkers = hundred_walkers(false);
    let duration = 60.0;
    let options = SolverOptions::default();
    let mut crowd = MultiWalkerDeck::with_walkers(deck.clone(), &walkers, 0, options).unwrap();
    let together = eta_series(&mut crowd, duration);
    let mut sum = vec![vec![0.0; 10]; together.len()];
    for walker in &walkers {
        let mut alone =
            MultiWalkerDeck::with_walkers(deck.clone(), &[*walker], 0, options).unwrap();
        for (total, single) in sum.iter_mut().zip(eta_series(&mut alone, duration)) {
            for (a, b) in total.iter_mut().zip(single) {
                *a += b;
            }
        }
    }
    let deviation = relative_deviation(&together, &sum);
    eprintln!("100 walkers without interaction against the sum of their runs: {deviation:.2e} of the peak");
    assert!(deviation < 1e-8, "{deviation:e}");
}

#[test]
fn the_solver_is_chosen_by_its_flop_count() {
    // Three columns of U on the paper's three modes (one walker whose
    // force has three components there): the 3 x 3 system is no cheaper.
    assert_eq!(Solver::cheaper(3, 3), Solver::Dense);
    assert_eq!(Solver::cheaper(12, 30), Solver::Woodbury);
    assert_eq!(Solver::cheaper(300, 10), Solver::Dense);
    // Vertical modes alone give one column per walker.
    assert_eq!(Solver::cheaper(20, 30), Solver::Woodbury);
    assert_eq!(Solver::cheaper(100, 10), Solver::Dense);
}

/// Walkers with the interaction on, solved by each many-walker path and by
/// the literal dense solve (the engine evaluates a loading with a port
/// whole, through the formula of MODEL.md, at every pass).
fn walkers_solved_three_ways(modes: usize, count: usize) -> f64 {
    let deck = half_sine_deck(&BeamDeck::PAPER, modes).unwrap();
    let walkers = &hundred_walkers(true)[..count];
    let options = SolverOptions::default();
    let duration = 30.0;
    let mut chosen = MultiWalkerDeck::with_walkers(deck.clone(), walkers, 0, options).unwrap();
    let mut dense = MultiWalkerDeck::with_walkers(deck.clone(), walkers, 0, options).unwrap();
    dense.engine_mut().set_push_through(false);
    let mut literal = MultiWalkerDeck::with_walkers(deck, walkers, 1, options).unwrap();
    let reference = eta_series(&mut literal, duration);
    let a = relative_deviation(&eta_series(&mut chosen, duration), &reference);
    let b = relative_deviation(&eta_series(&mut dense, duration), &reference);
    eprintln!("{count} walkers on {modes} modes: chosen solver {a:.2e}, dense {b:.2e} of the peak");
    a.max(b)
}

#[test]
fn many_walker_solves_agree_with_the_literal_dense_solve() {
    // Woodbury chosen (4 walkers, 30 modes) and dense chosen (12 on 10).
    assert!(walkers_solved_three_ways(30, 4) < 1e-9);
    assert!(walkers_solved_three_ways(10, 12) < 1e-9);
}

/// A moving force of constant size crossing a half-sine mode at constant
/// speed: `u_k = A_k sin(Omega_k t)` on every mode, the load of MODEL.md's
/// moving-force solution between two foot changes.
struct MovingForce {
    amplitudes: Vec<f64>,
    frequencies: Vec<f64>,
    times: Vec<f64>,
}

impl Forcing for MovingForce {
    fn prepare(&mut self, node: usize, t: f64) -> Result<(), SimError> {
        self.times[node] = t;
        Ok(())
    }

    fn load(&mut self, node: usize, _: &[f64], u: &mut [f64]) -> Result<(), SimError> {
        let t = self.times[node];
        for ((u, a), f) in u.iter_mut().zip(&self.amplitudes).zip(&self.frequencies) {
            *u = a * (f * t).sin();
        }
        Ok(())
    }

    fn depends_on_state(&self) -> bool {
        false
    }
}

/// `(q, q')` at `t` of `q'' + 2 zeta omega q' + omega^2 q = a sin(nu t)`
/// from rest: the particular solution `c cos + s sin` plus the free
/// vibration that cancels its initial values.
fn exact_sine_response(omega: f64, zeta: f64, a: f64, nu: f64, t: f64) -> (f64, f64) {
    let (detuning, friction) = (omega * omega - nu * nu, 2.0 * zeta * omega * nu);
    let d = detuning * detuning + friction * friction;
    let (c, s) = (-a * friction / d, a * detuning / d);
    let (q0, v0) = (-c, -s * nu);
    let damped = omega * (1.0 - zeta * zeta).sqrt();
    let envelope = (-zeta * omega * t).exp();
    let (sin, cos) = (damped * t).sin_cos();
    let free = envelope * (q0 * cos + (v0 + zeta * omega * q0) / damped * sin);
    let free_rate = envelope * (v0 * cos - (zeta * omega * v0 + omega * omega * q0) / damped * sin);
    let (ps, pc) = (nu * t).sin_cos();
    (
        c * pc + s * ps + free,
        -c * nu * ps + s * nu * pc + free_rate,
    )
}

/// The stepper alone on the paper's three modes under a moving force,
/// landing on a break every `spacing` seconds for `duration`: the largest
/// deviation of `eta` and `eta'` from the exact solution, at every node and
/// between nodes (dense output), relative to each one's peak, and the steps
/// taken at each degree.
fn moving_force_deviation(spacing: f64, duration: f64, tolerance: f64) -> (f64, [u64; 3]) {
    let deck = BeamDeck::PAPER;
    let modes = ModeCoefficients::of_deck(&deck.build().unwrap());
    let omega: Vec<f64> = deck.frequencies_hz.iter().map(|f| 2.0 * PI * f).collect();
    let zeta = deck.damping_ratios;
    // A 700 N force crossing the 30 m beam at 1.5 m/s, on each mode's
    // half-sine (eq. 15) and the modal masses.
    let nu = PI * 1.5 / deck.length;
    let masses = deck.modal_masses();
    let amplitudes: Vec<f64> = masses.iter().map(|m| -700.0 / m).collect();
    let frequencies = vec![nu, nu, 2.0 * nu];
    let exact =
        |k: usize, t: f64| exact_sine_response(omega[k], zeta[k], amplitudes[k], frequencies[k], t);
    let mut force = MovingForce {
        amplitudes: amplitudes.clone(),
        frequencies: frequencies.clone(),
        times: vec![0.0; DEGREE + 1],
    };
    let mut stepper = Stepper::new(&modes, tolerance);
    let samples = (duration / 0.01) as usize;
    let mut peaks = [0.0f64; 6];
    let mut worst = [0.0f64; 6];
    let mut y = [0.0; 6];
    let mut breaks = 1;
    for i in 1..=samples {
        let t = 0.01 * i as f64;
        while stepper.node_time() < t {
            let limit = spacing * breaks as f64;
            stepper.step(&mut force, limit).unwrap();
            if stepper.node_time() == limit {
                breaks += 1;
                stepper.invalidate_derivative();
            }
        }
        stepper.state_at(t, &mut y);
        for k in 0..3 {
            let (q, q_dot) = exact(k, t);
            for (j, (value, exact)) in [(y[k], q), (y[3 + k], q_dot)].into_iter().enumerate() {
                peaks[2 * k + j] = peaks[2 * k + j].max(exact.abs());
                worst[2 * k + j] = worst[2 * k + j].max((value - exact).abs());
            }
        }
    }
    let deviation = (0..6)
        .filter(|&j| peaks[j] > 0.0)
        .map(|j| worst[j] / peaks[j])
        .fold(0.0, f64::max);
    (deviation, stepper.statistics().steps_by_degree)
}

#[test]
fn the_stepper_solves_a_moving_force_exactly_at_low_and_high_degree() {
    // Breaks every 3 ms, as in a crowd: the lowest degree serves.
    let (close, low) = moving_force_deviation(0.003, 3.0, 1e-10);
    // Breaks every 0.4 s, one walker's foot changes: the highest.
    let (far, high) = moving_force_deviation(0.4, 20.0, 1e-10);
    eprintln!(
        "moving force, breaks 3 ms apart: {close:.2e} of the peak, steps by degree {low:?}; \
         0.4 s apart: {far:.2e}, {high:?}"
    );
    assert!(low[0] > 10 * (low[1] + low[2]), "{low:?}");
    assert!(high[2] > 10 * (high[0] + high[1]), "{high:?}");
    assert!(close < 1e-9, "{close:e}");
    assert!(far < 1e-9, "{far:e}");
}

/// `count` walkers of the three paper gaits spread evenly over the deck from
/// the start, masses 55-100 kg, first steps spread over half a second so
/// that their foot changes come every few milliseconds.
fn spread_crowd(count: usize, interaction: bool) -> Vec<(Gait, f64, WalkerSetup)> {
    let length = BeamDeck::PAPER.length;
    (0..count)
        .map(|j| {
            let setup = WalkerSetup {
                start_position: length * j as f64 / count as f64,
                start_time: 0.5 * (j as f64 * 0.618_033_988_75).fract(),
                interaction,
                ..WalkerSetup::default()
            };
            let mass = 55.0 + 45.0 * (j % 10) as f64 / 9.0;
            (Gait::PAPER_GAITS[j % 3], mass, setup)
        })
        .collect()
}

fn crowd_deck(count: usize, tolerance: f64, interaction: bool) -> MultiWalkerDeck {
    let deck = half_sine_deck(&BeamDeck::PAPER, 10).unwrap();
    let walkers = spread_crowd(count, interaction);
    MultiWalkerDeck::with_walkers(deck, &walkers, 0, SolverOptions { tolerance }).unwrap()
}

/// `eta` at every multiple of `step` up to `duration`.
fn eta_on_grid(deck: &mut MultiWalkerDeck, step: f64, duration: f64) -> Vec<Vec<f64>> {
    (1..=(duration / step).round() as usize)
        .map(|k| {
            deck.advance_to(step * k as f64).unwrap();
            deck.outputs().eta
        })
        .collect()
}

#[test]
fn a_crowd_at_the_default_tolerance_stays_within_it_of_a_converged_run() {
    let tolerance = SolverOptions::DEFAULT_TOLERANCE;
    for interaction in [true, false] {
        let mut crowd = crowd_deck(100, tolerance, interaction);
        let run = eta_on_grid(&mut crowd, 0.01, 3.0);
        let converged = eta_on_grid(&mut crowd_deck(100, 1e-12, interaction), 0.01, 3.0);
        let deviation = relative_deviation(&run, &converged);
        let steps = crowd.statistics().steps_by_degree;
        eprintln!(
            "100 walkers, interaction {interaction}, tolerance {tolerance:e}: {deviation:.2e} \
             of the peak from tolerance 1e-12; steps by degree {steps:?}"
        );
        if interaction {
            // Foot changes every few milliseconds: mostly the lowest degree.
            assert!(steps[0] > steps[1] + steps[2], "{steps:?}");
        } else {
            // The foot changes are jumps inside steps: far fewer steps
            // than the 3 s of 100 walkers' foot changes (over 500).
            assert!(steps.iter().sum::<u64>() < 100, "{steps:?}");
        }
        assert!(deviation < tolerance, "{deviation:e}");
    }
}

#[test]
fn a_crowd_restored_mid_run_continues_bit_for_bit() {
    for interaction in [true, false] {
        let tolerance = SolverOptions::DEFAULT_TOLERANCE;
        let mut crowd = crowd_deck(30, tolerance, interaction);
        crowd.advance_to(1.2345).unwrap();
        let bytes = crowd.state_bytes();
        let mut copy = crowd_deck(30, tolerance, interaction);
        copy.advance_to(0.3).unwrap();
        copy.read_state(&bytes).unwrap();
        for k in 1..=150 {
            let t = 1.2345 + 0.01 * k as f64;
            crowd.advance_to(t).unwrap();
            copy.advance_to(t).unwrap();
            assert_eq!(crowd.outputs(), copy.outputs(), "t {t}");
        }
        assert_eq!(crowd.state_bytes(), copy.state_bytes());
        let steps = copy.statistics().steps_by_degree;
        if interaction {
            assert!(steps[0] > 0 && steps[2] > 0, "{steps:?}");
        }
    }
}

/// Two equal crowds of 30 at the default tolerance: one to run, one to
/// restore its states into.
fn twin_crowds(interaction: bool) -> [MultiWalkerDeck; 2] {
    let tolerance = SolverOptions::DEFAULT_TOLERANCE;
    [(); 2].map(|_| crowd_deck(30, tolerance, interaction))
}

#[test]
fn a_state_saved_just_after_an_input_change_restores_and_continues_bit_for_bit() {
    // A new mass or gait moves the node back to the master's time, inside
    // the last step; with the interaction off that step took foot changes
    // as jumps, which the schedules had not yet taken.
    for interaction in [true, false] {
        let [mut crowd, mut copy] = twin_crowds(interaction);
        for k in 1..=60 {
            crowd.advance_to(0.0371 * k as f64).unwrap();
            let j = (7 * k) % 30;
            match k % 3 {
                0 => crowd.set_walker_mass(j, 60.0 + k as f64 / 2.0).unwrap(),
                1 => crowd.set_walker_gait(j, Gait::PAPER_GAITS[k % 3]).unwrap(),
                _ => {}
            }
            let bytes = crowd.state_bytes();
            copy.read_state(&bytes)
                .unwrap_or_else(|e| panic!("interaction {interaction}, change {k}: {e}"));
            assert_eq!(copy.state_bytes(), bytes);
        }
        for k in 1..=100 {
            let t = 0.0371 * 60.0 + 0.01 * k as f64;
            crowd.advance_to(t).unwrap();
            copy.advance_to(t).unwrap();
            assert_eq!(crowd.outputs(), copy.outputs(), "t {t}");
        }
        assert_eq!(crowd.state_bytes(), copy.state_bytes());
    }
}

#[test]
fn outputs_read_with_the_step_s_shares_equal_those_read_afresh() {
    // Reads take the shares of the step under way where the schedule and
    // mass are the ones they were made for; a copy restored from the same
    // state holds no shares and makes every one anew.
    for interaction in [true, false] {
        let [mut crowd, mut copy] = twin_crowds(interaction);
        for k in 1..=120 {
            crowd.advance_to(0.0123 * k as f64).unwrap();
            if k % 7 == 0 {
                // A new mass after the step: its share no longer serves.
                crowd
                    .set_walker_mass(k % 30, 60.0 + k as f64 / 10.0)
                    .unwrap();
            }
            copy.read_state(&crowd.state_bytes()).unwrap();
            assert_eq!(
                crowd.outputs(),
                copy.outputs(),
                "interaction {interaction}, read {k}"
            );
            for j in 0..30 {
                assert_eq!(
                    crowd.walker_outputs(j),
                    copy.walker_outputs(j),
                    "walker {j}"
                );
            }
        }
    }
}

#[test]
fn a_crowd_does_not_depend_on_the_communication_grid() {
    // Grids of 1/64 s and 1/16 s meet exactly every 1/16 s.
    let tolerance = SolverOptions::DEFAULT_TOLERANCE;
    for interaction in [true, false] {
        let crowd = || crowd_deck(30, tolerance, interaction);
        let fine = eta_on_grid(&mut crowd(), 1.0 / 64.0, 2.0);
        let coarse = eta_on_grid(&mut crowd(), 1.0 / 16.0, 2.0);
        for (k, eta) in coarse.iter().enumerate() {
            assert_eq!(eta, &fine[4 * k + 3], "t {}", (k + 1) as f64 / 16.0);
        }
        let mut once = crowd();
        once.advance_to(2.0).unwrap();
        assert_eq!(&once.outputs().eta, coarse.last().unwrap());
    }
}
