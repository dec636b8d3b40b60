//! A deck carrying several walkers solved with it (MODEL.md, "Many
//! walkers"), checked against single-walker runs and against the formula.

// The formula is written index by index, as MODEL.md has it.
#![allow(clippy::needless_range_loop)]

use hsi_walker::physics::multi_deck::MultiWalkerDeck;
use hsi_walker::physics::{BeamDeck, Gait, ModeSample, Simulation, SolverOptions, WalkerSetup};

fn setup(start_position: f64, start_time: f64, interaction: bool) -> WalkerSetup {
    WalkerSetup {
        start_position,
        start_time,
        interaction,
        ..WalkerSetup::default()
    }
}

/// Three walkers of different gaits, masses, starts and start times.
fn crowd(interaction: bool) -> Vec<(Gait, f64, WalkerSetup)> {
    vec![
        (Gait::PAPER_FAST, 100.0, setup(0.0, 0.0, interaction)),
        (Gait::PAPER_MODERATE, 70.0, setup(-1.3, 0.8, interaction)),
        (Gait::PAPER_SLOW, 85.0, setup(4.0, 2.1, interaction)),
    ]
}

/// Largest `|a - b|` over every mode and sample, and the peak of `|b|`.
fn deviation(a: &[Vec<f64>], b: &[Vec<f64>]) -> (f64, f64) {
    let mut worst: f64 = 0.0;
    let mut peak: f64 = 0.0;
    for (x, y) in a.iter().zip(b) {
        for (u, v) in x.iter().zip(y) {
            worst = worst.max((u - v).abs());
            peak = peak.max(v.abs());
        }
    }
    (worst, peak)
}

#[test]
fn without_interaction_walkers_superpose() {
    let options = SolverOptions { tolerance: 1e-10 };
    let walkers = crowd(false);
    let mut deck =
        MultiWalkerDeck::with_walkers(BeamDeck::PAPER.build().unwrap(), &walkers, 0, options)
            .unwrap();
    let mut singles: Vec<Simulation> = walkers
        .iter()
        .map(|&(gait, mass, setup)| {
            Simulation::new(BeamDeck::PAPER.build().unwrap(), setup, gait, mass, options).unwrap()
        })
        .collect();
    for count in [2, 3] {
        let mut together = Vec::new();
        let mut summed = Vec::new();
        let mut deck = if count == 3 {
            deck.clone()
        } else {
            MultiWalkerDeck::with_walkers(
                BeamDeck::PAPER.build().unwrap(),
                &walkers[..2],
                0,
                options,
            )
            .unwrap()
        };
        let mut singles = singles[..count].to_vec();
        for k in 1..=1200 {
            let t = k as f64 * 0.0173;
            deck.advance_to(t).unwrap();
            let mut sum = vec![0.0; 6];
            for single in &mut singles {
                single.advance_to(t).unwrap();
                let out = single.outputs();
                for m in 0..3 {
                    sum[m] += out.eta[m];
                    sum[3 + m] += out.eta_dot[m];
                }
            }
            let out = deck.outputs();
            together.push([out.eta, out.eta_dot].concat());
            summed.push(sum);
        }
        let (worst, peak) = deviation(&together, &summed);
        assert!(
            worst < 1e-8 * peak,
            "{count} walkers: {worst:e} of {peak:e}"
        );
    }
    // The walkers' own outputs are those of the single runs.
    deck.advance_to(9.0).unwrap();
    for (j, single) in singles.iter_mut().enumerate() {
        single.advance_to(9.0).unwrap();
        let (mine, alone) = (deck.walker_outputs(j), single.outputs());
        assert_eq!(mine.step_index, alone.step_index);
        assert_eq!(mine.contact_point, alone.contact_point);
        assert_eq!(mine.com_position, alone.com_position);
        for c in 0..3 {
            assert!((mine.contact_force[c] - alone.contact_force[c]).abs() < 1e-9);
        }
    }
}

#[test]
fn one_walker_through_the_dense_solve_matches_the_push_through_form() {
    for gait in Gait::PAPER_GAITS {
        let options = SolverOptions::default();
        let walker = [(gait, 100.0, WalkerSetup::default())];
        let mut dense =
            MultiWalkerDeck::with_walkers(BeamDeck::PAPER.build().unwrap(), &walker, 0, options)
                .unwrap();
        dense.engine_mut().set_push_through(false);
        let mut monolithic = Simulation::new(
            BeamDeck::PAPER.build().unwrap(),
            WalkerSetup::default(),
            gait,
            100.0,
            options,
        )
        .unwrap();
        let (mut a, mut b) = (Vec::new(), Vec::new());
        let mut forces: f64 = 0.0;
        for k in 1..=3000 {
            let t = k as f64 * 0.01;
            dense.advance_to(t).unwrap();
            monolithic.advance_to(t).unwrap();
            let (x, y) = (dense.walker_outputs(0), monolithic.outputs());
            a.push([x.eta, x.eta_dot, x.eta_ddot].concat());
            b.push([y.eta, y.eta_dot, y.eta_ddot].concat());
            for c in 0..3 {
                forces = forces.max((x.contact_force[c] - y.contact_force[c]).abs());
            }
        }
        let (worst, peak) = deviation(&a, &b);
        assert!(worst < 1e-10 * peak, "{worst:e} of {peak:e}");
        assert!(forces < 1e-10 * 1000.0, "contact force {forces:e}");
    }
}

/// `[M + sum_j m_j Phi(r_j)^T Phi(x_s,j)] eta'' = sum_j m_j Phi(r_j)^T (g - f_r,j) - C eta' - K eta`
/// written out literally for the paper's beam, solved by Cramer's rule.
#[test]
fn the_dense_system_is_the_many_walker_formula() {
    let beam = BeamDeck::PAPER;
    let deck_model = beam.build().unwrap();
    let walkers = crowd(true);
    let mut deck =
        MultiWalkerDeck::with_walkers(deck_model.clone(), &walkers, 0, SolverOptions::default())
            .unwrap();
    let shapes = deck_model.shapes();
    let masses = beam.modal_masses();
    let g = 9.81;
    for t in [0.5, 1.7, 3.3, 6.05, 11.2] {
        deck.advance_to(t).unwrap();
        let out = deck.outputs();
        let (eta, eta_dot) = (&out.eta, &out.eta_dot);
        let mut a = [[0.0; 3]; 3];
        let mut b = [0.0; 3];
        for k in 0..3 {
            let mode = deck_model.modes()[k];
            let omega = mode.angular_frequency();
            a[k][k] = masses[k];
            b[k] = -2.0 * mode.damping_ratio * omega * masses[k] * eta_dot[k]
                - omega * omega * masses[k] * eta[k];
        }
        let mut expected_forces = Vec::new();
        let mut walking = 0;
        for (j, &(_, m, _)) in walkers.iter().enumerate() {
            let walker = deck.engine().walker_now(j);
            if !walker.started {
                expected_forces.push(None);
                continue;
            }
            walking += 1;
            let step = walker.current_step();
            let reference = step.reference(t);
            let r = step.stance_foot();
            let xs = [reference.position[0], reference.position[1]];
            let vs = [reference.velocity[0], reference.velocity[1]];
            let acc_s = [reference.acceleration[0], reference.acceleration[1]];
            let mut at_r = vec![ModeSample::default(); 3];
            let mut at_s = vec![ModeSample::default(); 3];
            shapes.evaluate(r[0], r[1], &mut at_r);
            shapes.evaluate(xs[0], xs[1], &mut at_s);
            // f_r = x_r'' + sum_k [(x_s'^T H_k x_s' + J_k x_s'') eta_k + 2 J_k x_s' eta_k'].
            let mut f_r = reference.acceleration;
            for k in 0..3 {
                for c in 0..3 {
                    let h = at_s[k].hessian[c];
                    let quadratic = vs[0] * (h[(0, 0)] * vs[0] + h[(0, 1)] * vs[1])
                        + vs[1] * (h[(1, 0)] * vs[0] + h[(1, 1)] * vs[1]);
                    let j_a =
                        at_s[k].gradient[(c, 0)] * acc_s[0] + at_s[k].gradient[(c, 1)] * acc_s[1];
                    let j_v = at_s[k].gradient[(c, 0)] * vs[0] + at_s[k].gradient[(c, 1)] * vs[1];
                    f_r[c] += (quadratic + j_a) * eta[k] + 2.0 * j_v * eta_dot[k];
                }
            }
            let gravity = [0.0, 0.0, -g];
            for k in 0..3 {
                for l in 0..3 {
                    a[k][l] += m
                        * (0..3)
                            .map(|c| at_r[k].value[c] * at_s[l].value[c])
                            .sum::<f64>();
                }
                b[k] += m
                    * (0..3)
                        .map(|c| at_r[k].value[c] * (gravity[c] - f_r[c]))
                        .sum::<f64>();
            }
            expected_forces.push(Some((m, f_r, at_s)));
        }
        assert!(walking >= 1, "t = {t}");
        let det = |a: &[[f64; 3]; 3]| {
            a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
                - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
                + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
        };
        let d = det(&a);
        for k in 0..3 {
            let mut replaced = a;
            for row in 0..3 {
                replaced[row][k] = b[row];
            }
            let expected = det(&replaced) / d;
            let scale = expected.abs().max(1e-3);
            assert!(
                (out.eta_ddot[k] - expected).abs() < 1e-10 * scale,
                "t = {t}, mode {}: {} vs {expected}",
                k + 1,
                out.eta_ddot[k]
            );
        }
        // Each walker's force on the deck, f_j = m_j (g - f_r,j - Phi(x_s,j) eta'').
        for (j, expected) in expected_forces.into_iter().enumerate() {
            let Some((m, f_r, at_s)) = expected else {
                continue;
            };
            let outputs = deck.walker_outputs(j);
            if !outputs.on_deck {
                continue;
            }
            for c in 0..3 {
                let acceleration = f_r[c]
                    + (0..3)
                        .map(|k| at_s[k].value[c] * out.eta_ddot[k])
                        .sum::<f64>();
                let gravity = if c == 2 { -g } else { 0.0 };
                let force = m * (gravity - acceleration);
                assert!(
                    (outputs.contact_force[c] - force).abs() < 1e-9 * m * g,
                    "t = {t}, walker {j}"
                );
            }
        }
    }
}

#[test]
fn a_crowd_state_round_trips_and_damage_is_refused() {
    let walkers = crowd(true);
    let build = || {
        MultiWalkerDeck::with_walkers(
            BeamDeck::PAPER.build().unwrap(),
            &walkers,
            1,
            SolverOptions::default(),
        )
        .unwrap()
    };
    let mut deck = build();
    deck.advance_to(3.0).unwrap();
    deck.set_walker_gait(1, Gait::PAPER_FAST).unwrap();
    deck.set_walker_mass(2, 60.0).unwrap();
    let bytes = deck.state_bytes();
    let mut copy = build();
    copy.read_state(&bytes).unwrap();
    deck.advance_to(7.5).unwrap();
    copy.advance_to(7.5).unwrap();
    assert_eq!(deck.outputs(), copy.outputs());
    assert_eq!(deck.walker_outputs(1), copy.walker_outputs(1));
    for length in 0..bytes.len() {
        assert!(copy.read_state(&bytes[..length]).is_err(), "{length}");
    }
    let two = MultiWalkerDeck::with_walkers(
        BeamDeck::PAPER.build().unwrap(),
        &walkers[..2],
        1,
        SolverOptions::default(),
    );
    assert!(two.unwrap().read_state(&bytes).is_err());
}
