//! Output derivatives (for fmi2GetRealOutputDerivatives): the numerical ones
//! against the exact rates the model has, and against finite differences of
//! a finely sampled tight-tolerance run.

// The stencils are written index by index.
#![allow(clippy::needless_range_loop)]

use hsi_walker::physics::derivatives::differentiate;
use hsi_walker::physics::external::{DeckMotion, ExternalWalker, WalkerLoad};
use hsi_walker::physics::multi_deck::{MultiWalkerDeck, PortLoad};
use hsi_walker::physics::outputs::walker_outputs;
use hsi_walker::physics::{BeamDeck, Gait, Outputs, Simulation, SolverOptions, WalkerSetup};

fn paper(gait: Gait, tolerance: f64) -> Simulation {
    Simulation::new(
        BeamDeck::PAPER.build().unwrap(),
        WalkerSetup::default(),
        gait,
        100.0,
        SolverOptions { tolerance },
    )
    .unwrap()
}

/// Largest `|a - b|` relative to the largest `|b|` (at least `floor`).
fn relative(a: &[f64], b: &[f64], floor: f64) -> f64 {
    let scale = b.iter().fold(floor, |m, v| m.max(v.abs()));
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
        / scale
}

#[test]
fn numerical_derivatives_reproduce_the_exact_rates() {
    for gait in Gait::PAPER_GAITS {
        let mut sim = paper(gait, 1e-8);
        for t in [0.73, 5.2, 13.9] {
            sim.advance_to(t).unwrap();
            let engine = sim.engine();
            let [first, second] = differentiate(engine, |i| walker_outputs(engine, i, 0));
            let out = sim.outputs();
            // The documented accuracy: relative to the output's scale over
            // the time scale tau of the motion.
            let tau = engine.time_scale();
            let check = |numerical: &[f64], exact: &[f64], of: &[f64], order: i32, bound: f64| {
                let scale = of.iter().fold(0.0f64, |m, v| m.max(v.abs())) / tau.powi(order);
                let error = numerical
                    .iter()
                    .zip(exact)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                assert!(error < bound * scale, "t = {t}: {error:e} of {scale:e}");
            };
            check(&first.eta, &out.eta_dot, &out.eta, 1, 1e-9);
            check(&first.eta_dot, &out.eta_ddot, &out.eta_dot, 1, 1e-9);
            check(&second.eta, &out.eta_ddot, &out.eta, 2, 1e-7);
            check(
                &first.com_position,
                &out.com_velocity,
                &out.com_position,
                1,
                1e-9,
            );
            check(
                &first.com_velocity,
                &out.com_acceleration,
                &out.com_velocity,
                1,
                1e-9,
            );
            check(
                &second.com_position,
                &out.com_acceleration,
                &out.com_position,
                2,
                1e-7,
            );
            // And plainly relative to the rates themselves where they are not tiny.
            assert!(relative(&first.eta, &out.eta_dot, 1e-12) < 1e-8, "t = {t}");
            assert!(
                relative(&second.eta, &out.eta_ddot, 1e-12) < 1e-6,
                "t = {t}"
            );
        }
    }
}

/// One output field as numbers.
type Field = fn(&Outputs) -> Vec<f64>;

/// The fourth-order central differences `(f', f'')` of samples at
/// `t + k d`, `k = -2..=2`.
fn five_point(
    samples: &[Outputs; 5],
    d: f64,
    field: impl Fn(&Outputs) -> Vec<f64>,
) -> [Vec<f64>; 2] {
    let v: Vec<Vec<f64>> = samples.iter().map(&field).collect();
    let n = v[0].len();
    let first = (0..n)
        .map(|i| (v[0][i] - 8.0 * v[1][i] + 8.0 * v[3][i] - v[4][i]) / (12.0 * d))
        .collect();
    let second = (0..n)
        .map(|i| {
            (-v[0][i] + 16.0 * v[1][i] - 30.0 * v[2][i] + 16.0 * v[3][i] - v[4][i]) / (12.0 * d * d)
        })
        .collect();
    [first, second]
}

#[test]
fn derivatives_match_a_finely_sampled_run() {
    let gait = Gait::PAPER_MODERATE;
    let d = 2e-3;
    for t in [3.1, 9.47] {
        let mut sim = paper(gait, 1e-8);
        sim.advance_to(t).unwrap();
        let derivatives = sim.output_derivatives();
        // Stay inside one step.
        let step = sim.active_step();
        assert!(t - 2.0 * d > step.start_time && t + 2.0 * d < step.end_time);
        let mut fine = paper(gait, 1e-13);
        let samples: [Outputs; 5] = std::array::from_fn(|k| {
            fine.advance_to(t + (k as f64 - 2.0) * d).unwrap();
            fine.outputs()
        });
        let fields: [(&str, Field); 6] = [
            ("eta_dot", |o| o.eta_dot.clone()),
            ("eta_ddot", |o| o.eta_ddot.clone()),
            ("contact_force", |o| o.contact_force.to_vec()),
            ("com_position", |o| o.com_position.to_vec()),
            ("com_velocity", |o| o.com_velocity.to_vec()),
            ("com_acceleration", |o| o.com_acceleration.to_vec()),
        ];
        for (name, field) in fields {
            let [first, second] = five_point(&samples, d, field);
            let e1 = relative(&field(&derivatives[0]), &first, 1e-9);
            let e2 = relative(&field(&derivatives[1]), &second, 1e-9);
            assert!(e1 < 1e-5, "t = {t}, {name}': {e1:e}");
            assert!(e2 < 1e-3, "t = {t}, {name}'': {e2:e}");
        }
        assert_eq!(derivatives[0].step_index, samples[2].step_index);
        assert_eq!(derivatives[0].contact_point, [0.0; 2]);
    }
}

/// At a foot change the derivatives are those of the step that starts there.
#[test]
fn at_a_foot_change_the_derivatives_are_right_sided() {
    let gait = Gait::PAPER_FAST;
    let mut sim = paper(gait, 1e-8);
    sim.advance_to(2.0).unwrap();
    let change = sim.active_step().end_time;
    sim.advance_to(change).unwrap();
    let derivatives = sim.output_derivatives();
    let d = 1e-3;
    let mut fine = paper(gait, 1e-13);
    let samples: Vec<Outputs> = (0..5)
        .map(|k| {
            fine.advance_to(change + k as f64 * d).unwrap();
            fine.outputs()
        })
        .collect();
    // Forward differences of fourth order for the first derivative.
    let forward = |field: fn(&Outputs) -> Vec<f64>| -> Vec<f64> {
        let v: Vec<Vec<f64>> = samples.iter().map(field).collect();
        (0..v[0].len())
            .map(|i| {
                (-25.0 * v[0][i] + 48.0 * v[1][i] - 36.0 * v[2][i] + 16.0 * v[3][i] - 3.0 * v[4][i])
                    / (12.0 * d)
            })
            .collect()
    };
    let force = forward(|o| o.contact_force.to_vec());
    let e = relative(&derivatives[0].contact_force, &force, 1e-9);
    assert!(e < 1e-4, "{e:e}");
    let acceleration = forward(|o| o.eta_ddot.clone());
    assert!(relative(&derivatives[0].eta_ddot, &acceleration, 1e-9) < 1e-4);
}

#[test]
fn deck_derivatives_follow_the_extrapolated_loads() {
    let mut load = PortLoad::NONE;
    load.force = [0.0, 40.0, -800.0];
    load.force_rates = [[0.0, 5.0, 300.0], [0.0, -2.0, 900.0]];
    load.mass = 70.0;
    load.point = [12.0, 0.1];
    load.footprint = [11.8, 0.02];
    load.footprint_velocity = [1.3, 0.05];
    load.footprint_acceleration = [0.2, -0.1];
    let build = |tolerance: f64| {
        let mut deck = MultiWalkerDeck::new(
            BeamDeck::PAPER.build().unwrap(),
            1,
            SolverOptions { tolerance },
        )
        .unwrap();
        deck.advance_to(1.0).unwrap();
        deck.set_loads(&[load]).unwrap();
        deck
    };
    let t = 1.37;
    let mut deck = build(1e-8);
    deck.advance_to(t).unwrap();
    let [first, second] = deck.output_derivatives();
    let d = 2e-3;
    let mut fine = build(1e-13);
    let samples: Vec<_> = (0..5)
        .map(|k| {
            fine.advance_to(t + (k as f64 - 2.0) * d).unwrap();
            fine.outputs()
        })
        .collect();
    let load_at = |k: usize, c: usize| samples[k].ports[0].load[c];
    for c in 0..3 {
        let fd1 = (load_at(0, c) - 8.0 * load_at(1, c) + 8.0 * load_at(3, c) - load_at(4, c))
            / (12.0 * d);
        let fd2 = (-load_at(0, c) + 16.0 * load_at(1, c) - 30.0 * load_at(2, c)
            + 16.0 * load_at(3, c)
            - load_at(4, c))
            / (12.0 * d * d);
        let scale = 1.0 + fd1.abs();
        assert!(
            (first.ports[0].load[c] - fd1).abs() < 1e-5 * scale,
            "{c}: {} vs {fd1}",
            first.ports[0].load[c]
        );
        let scale = 1.0 + fd2.abs();
        assert!(
            (second.ports[0].load[c] - fd2).abs() < 1e-3 * scale,
            "{c}: {} vs {fd2}",
            second.ports[0].load[c]
        );
    }
    let out = deck.outputs();
    assert_eq!(first.eta, out.eta_dot);
    assert_eq!(
        first.ports[0].surface.displacement,
        out.ports[0].surface.velocity
    );
}

/// A deck motion known in closed form: `u_c(t) = A_c sin(w t + p_c)`.
fn deck_motion(t: f64) -> (DeckMotion, [[f64; 3]; 2]) {
    let amplitude = [0.001, 0.004, -0.012];
    let phase = [0.3, 1.1, -0.4];
    let w = 4.4;
    let at = |order: i32| -> [f64; 3] {
        std::array::from_fn(|c| {
            let angle = w * t + phase[c] + f64::from(order) * std::f64::consts::FRAC_PI_2;
            amplitude[c] * w.powi(order) * angle.sin()
        })
    };
    let motion = DeckMotion {
        displacement: at(0),
        velocity: at(1),
        acceleration: at(2),
    };
    (motion, [at(3), at(4)])
}

#[test]
fn pedestrian_derivatives_match_differences_of_its_outputs() {
    type LoadField = fn(&WalkerLoad) -> Vec<f64>;
    let fields: [(&str, LoadField); 8] = [
        ("contact_force", |o| o.contact_force.to_vec()),
        ("rigid_force", |o| o.rigid_force.to_vec()),
        ("rigid_force_rates", |o| o.rigid_force_rates.concat()),
        ("footprint", |o| o.footprint.to_vec()),
        ("footprint_rates", |o| o.footprint_rates.concat()),
        ("com_position", |o| o.com_position.to_vec()),
        ("com_velocity", |o| o.com_velocity.to_vec()),
        ("com_acceleration", |o| o.com_acceleration.to_vec()),
    ];
    for interaction in [true, false] {
        let setup = WalkerSetup {
            interaction,
            ..WalkerSetup::default()
        };
        let mut walker = ExternalWalker::new(setup, Gait::PAPER_SLOW, 80.0).unwrap();
        let t = 4.31;
        assert!(walker.advance_to(t));
        let (motion, rates) = deck_motion(t);
        let [first, second] = walker.output_derivatives(&motion, &rates);
        let d = 2e-3;
        let samples: Vec<WalkerLoad> = (0..5)
            .map(|k| {
                let s = t + (k as f64 - 2.0) * d;
                let mut at = ExternalWalker::new(setup, Gait::PAPER_SLOW, 80.0).unwrap();
                assert!(at.advance_to(s));
                assert_eq!(at.active_step(), walker.active_step(), "one step");
                at.outputs(&deck_motion(s).0)
            })
            .collect();
        for (name, field) in fields {
            let v: Vec<Vec<f64>> = samples.iter().map(field).collect();
            for i in 0..v[0].len() {
                let fd1 = (v[0][i] - 8.0 * v[1][i] + 8.0 * v[3][i] - v[4][i]) / (12.0 * d);
                let fd2 = (-v[0][i] + 16.0 * v[1][i] - 30.0 * v[2][i] + 16.0 * v[3][i] - v[4][i])
                    / (12.0 * d * d);
                let (a, b) = (field(&first)[i], field(&second)[i]);
                assert!(
                    (a - fd1).abs() < 1e-5 * (1.0 + fd1.abs()),
                    "{interaction} {name}[{i}]': {a} vs {fd1}"
                );
                assert!(
                    (b - fd2).abs() < 1e-3 * (1.0 + fd2.abs()),
                    "{interaction} {name}[{i}]'': {b} vs {fd2}"
                );
            }
        }
    }
}
