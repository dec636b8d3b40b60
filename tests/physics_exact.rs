//! The physics core against solutions that do not come from it: the exact
//! moving-force solution of MODEL.md, linearity in the walker mass, the
//! paper's claims on its three gaits, and independence from the
//! communication grid.

mod common;

use common::*;
use hsi_walker::physics::{BeamDeck, Gait, SolverOptions};
use std::f64::consts::PI;

/// Exact response of a damped oscillator `q'' + 2 zeta omega q' + omega^2 q = p`
/// (constant `p`) after `h` seconds, from `(q, q')` (MODEL.md).
fn oscillator_exact(q: f64, q_dot: f64, p: f64, omega: f64, zeta: f64, h: f64) -> (f64, f64) {
    let a = q - p / (omega * omega);
    let b = q_dot;
    let omega_d = omega * (1.0 - zeta * zeta).sqrt();
    let decay = (-zeta * omega * h).exp();
    let (sin, cos) = (omega_d * h).sin_cos();
    (
        p / (omega * omega) + decay * (a * cos + (b + zeta * omega * a) / omega_d * sin),
        decay * (b * cos - (zeta * omega * b + omega * omega * a) / omega_d * sin),
    )
}

/// A gait at constant speed: no speed dip, no sway.
fn flat_gait() -> Gait {
    Gait {
        speed_dip: 0.0,
        lateral_sway: 0.0,
        vertical_sway: 0.0,
        ..Gait::PAPER_MODERATE
    }
}

#[test]
fn moving_force_matches_the_exact_solution_to_round_off() {
    let gait = flat_gait();
    let deck = BeamDeck::PAPER;
    let mass = 100.0;
    let g = 9.81;
    let period = gait.step_length / gait.peak_speed;
    let masses = deck.modal_masses();
    let omega: Vec<f64> = deck.frequencies_hz.iter().map(|f| 2.0 * PI * f).collect();
    // Modal loads of a foot at (x, y) on the deck: eq. (15) times -m g.
    let load = |x: f64, y: f64| -> [f64; 3] {
        if !(0.0..=deck.length).contains(&x) || y.abs() > deck.width / 2.0 {
            return [0.0; 3];
        }
        let s = (PI * x / deck.length).sin();
        [
            -mass * g * s / masses[0],
            0.0,
            -mass * g * y * s / masses[2],
        ]
    };

    let mut sim = paper_simulation(gait, mass, 1e-12, false);
    let dt = 0.05;
    let count = (crossing_time(&gait) / dt) as usize + 100; // and free vibration after
    let run = run_on_grid(&mut sim, dt, count);

    // Exact: step by step across foot changes and grid points.
    let mut state = [(0.0, 0.0); 3];
    let mut t = 0.0;
    let mut exact = Vec::with_capacity(count);
    for k in 1..=count {
        let t_end = k as f64 * dt;
        while t < t_end {
            let i = (t / period + 1e-9).floor();
            let foot_x = (i + 0.5) * gait.step_length;
            let foot_y = if i as u64 % 2 == 0 { 0.5 } else { -0.5 } * gait.step_width;
            let next = ((i + 1.0) * period).min(t_end);
            let p = load(foot_x, foot_y);
            for mode in 0..3 {
                let (q, q_dot) = state[mode];
                state[mode] = oscillator_exact(
                    q,
                    q_dot,
                    p[mode],
                    omega[mode],
                    deck.damping_ratios[mode],
                    next - t,
                );
            }
            t = next;
        }
        exact.push(state);
    }

    for mode in [0, 2] {
        let eta = column(&run, |o| o.eta[mode]);
        let eta_dot = column(&run, |o| o.eta_dot[mode]);
        let exact_eta: Vec<f64> = exact.iter().map(|s| s[mode].0).collect();
        let exact_eta_dot: Vec<f64> = exact.iter().map(|s| s[mode].1).collect();
        let deviation = relative_deviation(&eta, &exact_eta);
        let deviation_dot = relative_deviation(&eta_dot, &exact_eta_dot);
        eprintln!(
            "mode {}: moving force deviation {deviation:e} {deviation_dot:e}",
            mode + 1
        );
        assert!(
            deviation < 1e-9,
            "mode {}: eta deviates by {deviation:e} of its peak",
            mode + 1
        );
        assert!(
            deviation_dot < 1e-9,
            "mode {}: eta' deviates by {deviation_dot:e} of its peak",
            mode + 1
        );
    }
    assert!(
        peak(column(&run, |o| o.eta[1])) == 0.0,
        "nothing loads the lateral mode"
    );
}

#[test]
fn moving_force_response_is_linear_in_the_mass() {
    let gait = Gait::PAPER_MODERATE;
    let count = (crossing_time(&gait) / 0.1) as usize;
    let light = run_on_grid(&mut paper_simulation(gait, 40.0, 1e-11, false), 0.1, count);
    let heavy = run_on_grid(&mut paper_simulation(gait, 100.0, 1e-11, false), 0.1, count);
    for mode in 0..3 {
        let scaled: Vec<f64> = column(&light, |o| 2.5 * o.eta[mode]);
        let deviation = relative_deviation(&scaled, &column(&heavy, |o| o.eta[mode]));
        assert!(
            deviation < 1e-8,
            "mode {}: 2.5 eta(40 kg) vs eta(100 kg): {deviation:e}",
            mode + 1
        );
    }
}

#[test]
fn interaction_effect_grows_with_the_mass_ratio_and_vanishes_with_it() {
    let gait = Gait::PAPER_FAST;
    let count = (crossing_time(&gait) / 0.1) as usize;
    let effect = |mass: f64| -> f64 {
        let on = run_on_grid(&mut paper_simulation(gait, mass, 1e-11, true), 0.1, count);
        let off = run_on_grid(&mut paper_simulation(gait, mass, 1e-11, false), 0.1, count);
        relative_deviation(&column(&on, |o| o.eta[0]), &column(&off, |o| o.eta[0]))
    };
    let effects = [effect(400.0), effect(100.0), effect(10.0), effect(1.0)];
    assert!(
        effects[1] > 1e-4,
        "the interaction changes eta_1 noticeably at 100 kg: {effects:?}"
    );
    for pair in effects.windows(2) {
        assert!(
            pair[1] < pair[0],
            "effect must shrink with the mass: {effects:?}"
        );
    }
    // First order in m / M: ten times lighter, about ten times smaller.
    let ratio = effects[2] / effects[1];
    assert!(
        (0.07..0.14).contains(&ratio),
        "effect(10 kg)/effect(100 kg) = {ratio}"
    );
    let ratio = effects[3] / effects[1];
    assert!(
        (0.007..0.014).contains(&ratio),
        "effect(1 kg)/effect(100 kg) = {ratio}"
    );
    eprintln!("interaction effect on eta_1 for 400, 100, 10, 1 kg: {effects:?}");
}

#[test]
fn paper_claims_hold_for_the_three_gaits() {
    let peaks: Vec<[f64; 3]> = Gait::PAPER_GAITS
        .iter()
        .map(|gait| {
            let count = ((crossing_time(gait) + 1.0) / 0.01) as usize;
            let run = run_on_grid(
                &mut paper_simulation(*gait, 100.0, SolverOptions::DEFAULT_TOLERANCE, true),
                0.01,
                count,
            );
            std::array::from_fn(|mode| peak(column(&run, |o| o.eta[mode])))
        })
        .collect();
    let [fast, moderate, slow] = [peaks[0], peaks[1], peaks[2]];
    assert!(
        fast[0] > moderate[0] && moderate[0] > slow[0],
        "vertical: {peaks:?}"
    );
    for mode in [1, 2] {
        assert!(
            fast[mode] < moderate[mode] && fast[mode] < slow[mode],
            "mode {}: {peaks:?}",
            mode + 1
        );
    }
}

/// At the default tolerance, on every communication grid from 1 ms to 1 s,
/// eta, eta' and the contact force stay within 1e-6 of their peaks of a
/// converged run on the same grid; grids agree with each other where they meet.
#[test]
fn default_tolerance_is_accurate_on_any_communication_grid() {
    let gait = Gait::PAPER_MODERATE;
    let duration = 20.0;
    let mut runs = Vec::new();
    for dt in [0.001, 0.01, 0.137, 1.0] {
        let count = (duration / dt) as usize;
        let run = run_on_grid(
            &mut paper_simulation(gait, 100.0, SolverOptions::DEFAULT_TOLERANCE, true),
            dt,
            count,
        );
        let converged = run_on_grid(&mut paper_simulation(gait, 100.0, 1e-13, true), dt, count);
        let mut worst: f64 = 0.0;
        for mode in 0..3 {
            for (what, select) in [
                (
                    "eta",
                    Box::new(move |o: &hsi_walker::physics::Outputs| o.eta[mode])
                        as Box<dyn Fn(&_) -> f64>,
                ),
                (
                    "eta_dot",
                    Box::new(move |o: &hsi_walker::physics::Outputs| o.eta_dot[mode]),
                ),
            ] {
                let deviation =
                    relative_deviation(&column(&run, &select), &column(&converged, &select));
                worst = worst.max(deviation);
                assert!(
                    deviation < 1e-6,
                    "dt {dt}: {what}[{}] off by {deviation:e}",
                    mode + 1
                );
            }
        }
        for axis in 0..3 {
            let deviation = relative_deviation(
                &column(&run, |o| o.contact_force[axis]),
                &column(&converged, |o| o.contact_force[axis]),
            );
            worst = worst.max(deviation);
            assert!(
                deviation < 1e-6,
                "dt {dt}: force[{axis}] off by {deviation:e}"
            );
        }
        eprintln!("dt {dt} s: largest deviation from the converged run {worst:e} of the peak");
        runs.push((dt, run));
    }
    // 1 ms and 10 ms grids meet every 10 ms; 1 ms and 0.137 s every 0.137 s.
    let fine = &runs[0].1;
    for (dt, run) in &runs[1..] {
        let stride = (dt / 0.001).round() as usize;
        let matched: Vec<f64> = (0..run.len())
            .map(|k| fine[(k + 1) * stride - 1].1.eta[0])
            .collect();
        let deviation = relative_deviation(&matched, &column(run, |o| o.eta[0]));
        assert!(deviation < 1e-9, "1 ms vs {dt} s grid: {deviation:e}");
    }
}

/// A crowd of flat-gait walkers with the interaction off on the paper's
/// beam: each walker's foot changes are load jumps inside the integrator's
/// steps (it does not stop at them), and the response is the sum of every
/// foot step's exact response to its constant load (MODEL.md). At a tight
/// tolerance it matches to round-off, `eta`, `eta'` and `eta''` alike, on a
/// grid that meets no foot change, with far fewer steps than foot changes.
#[test]
fn a_crowd_of_moving_forces_matches_the_exact_solution_between_its_foot_changes() {
    use hsi_walker::physics::multi_deck::MultiWalkerDeck;
    use hsi_walker::physics::WalkerSetup;
    let deck = BeamDeck::PAPER;
    let masses = deck.modal_masses();
    let omega: Vec<f64> = deck.frequencies_hz.iter().map(|f| 2.0 * PI * f).collect();
    let zeta = deck.damping_ratios;
    let g = 9.81;
    let walkers: Vec<(Gait, f64, WalkerSetup)> = (0..12)
        .map(|j| {
            let gait = Gait {
                speed_dip: 0.0,
                lateral_sway: 0.0,
                vertical_sway: 0.0,
                ..Gait::PAPER_GAITS[j % 3]
            };
            let setup = WalkerSetup {
                start_position: -2.0 + 1.7 * j as f64,
                start_time: 0.0137 + 0.31 * j as f64,
                interaction: false,
                ..WalkerSetup::default()
            };
            (gait, 60.0 + 3.0 * j as f64, setup)
        })
        .collect();
    // Every foot step on the deck: (start, end, modal loads).
    let mut foot_steps = Vec::new();
    let duration = 45.0;
    for (gait, mass, setup) in &walkers {
        let period = gait.step_length / gait.peak_speed;
        for i in 0.. {
            let start = setup.start_time + i as f64 * period;
            if start > duration {
                break;
            }
            let x = setup.start_position + (i as f64 + 0.5) * gait.step_length;
            let y = if i % 2 == 0 { 0.5 } else { -0.5 } * gait.step_width;
            if !(0.0..=deck.length).contains(&x) {
                continue;
            }
            let s = (PI * x / deck.length).sin();
            let loads = [
                -mass * g * s / masses[0],
                0.0,
                -mass * g * y * s / masses[2],
            ];
            foot_steps.push((start, start + period, loads));
        }
    }
    let exact = |t: f64| {
        let mut state = [[0.0; 3]; 3];
        for &(start, end, loads) in &foot_steps {
            for mode in [0, 2] {
                let unit = |tau: f64| {
                    if tau <= 0.0 {
                        (0.0, 0.0)
                    } else {
                        oscillator_exact(0.0, 0.0, 1.0, omega[mode], zeta[mode], tau)
                    }
                };
                let (on, on_rate) = unit(t - start);
                let (off, off_rate) = unit(t - end);
                state[mode][0] += loads[mode] * (on - off);
                state[mode][1] += loads[mode] * (on_rate - off_rate);
                if start <= t && t < end {
                    state[mode][2] += loads[mode];
                }
            }
        }
        for mode in 0..3 {
            let [eta, eta_dot, load] = state[mode];
            let w = omega[mode];
            state[mode][2] = load - 2.0 * zeta[mode] * w * eta_dot - w * w * eta;
        }
        state
    };
    let mut crowd = MultiWalkerDeck::with_walkers(
        deck.build().unwrap(),
        &walkers,
        0,
        SolverOptions { tolerance: 1e-12 },
    )
    .unwrap();
    let dt = 0.05;
    let (mut run, mut reference) = (Vec::new(), Vec::new());
    for k in 1..=(duration / dt) as usize {
        let t = k as f64 * dt;
        crowd.advance_to(t).unwrap();
        let outputs = crowd.outputs();
        run.push([outputs.eta, outputs.eta_dot, outputs.eta_ddot]);
        reference.push(exact(t));
    }
    for mode in [0, 2] {
        for (quantity, name) in ["eta", "eta'", "eta''"].iter().enumerate() {
            let simulated: Vec<f64> = run.iter().map(|r| r[quantity][mode]).collect();
            let exact: Vec<f64> = reference.iter().map(|r| r[mode][quantity]).collect();
            let deviation = relative_deviation(&simulated, &exact);
            eprintln!(
                "crowd of moving forces, mode {}: {name} deviates by {deviation:.1e} of its peak",
                mode + 1
            );
            assert!(deviation < 1e-9, "mode {} {name}: {deviation:e}", mode + 1);
        }
    }
    // The samples of `eta''` the comfort metrics take carry the jumps'
    // part of the state from instant to instant: they too match.
    let interval = 7e-3;
    let mut recorder = Recorder::new(interval);
    let mut sampled = MultiWalkerDeck::with_walkers(
        deck.build().unwrap(),
        &walkers,
        0,
        SolverOptions { tolerance: 1e-12 },
    )
    .unwrap();
    for k in 1..=(duration / dt) as usize {
        let t = k as f64 * dt;
        sampled
            .engine_mut()
            .advance_sampling(t, &mut recorder)
            .unwrap();
    }
    let instants = (0..recorder.samples.len()).map(|i| i as f64 * interval);
    let reference: Vec<_> = instants.map(exact).collect();
    for mode in [0, 2] {
        let simulated: Vec<f64> = recorder.samples.iter().map(|s| s[mode]).collect();
        let exact: Vec<f64> = reference.iter().map(|r| r[mode][2]).collect();
        let deviation = relative_deviation(&simulated, &exact);
        eprintln!(
            "crowd of moving forces, mode {}: sampled eta'' deviates by {deviation:.1e} of its peak",
            mode + 1
        );
        assert!(
            deviation < 1e-9,
            "mode {} sampled eta'': {deviation:e}",
            mode + 1
        );
    }
    // Landing on every foot change would take a step per foot step at least.
    let mut default =
        MultiWalkerDeck::with_walkers(deck.build().unwrap(), &walkers, 0, SolverOptions::default())
            .unwrap();
    default.advance_to(duration).unwrap();
    let tight = crowd.statistics().accepted_steps;
    let steps = default.statistics().accepted_steps;
    eprintln!(
        "{} foot steps on the deck; integrator steps: {tight} at tolerance 1e-12, {steps} at the default",
        foot_steps.len()
    );
    assert!(tight < foot_steps.len() as u64, "{tight} steps");
    assert!(steps * 4 < foot_steps.len() as u64, "{steps} steps");
}
