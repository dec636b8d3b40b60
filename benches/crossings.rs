//! Speed of the physics core on the paper's three crossings at 10 ms
//! communication steps and the default tolerance.
//!
//! `cargo bench --bench crossings` prints, per gait: simulated seconds per
//! wall-clock second (best of several repetitions, with and without reading
//! all outputs at every communication point), integrator steps, rejected
//! steps and right-hand-side evaluations, and the wall time per evaluation;
//! then what making an instance costs beside one crossing.

use hsi_walker::physics::{BeamDeck, Gait, Simulation, SolverOptions, WalkerSetup};
use std::hint::black_box;
use std::time::Instant;

const STEP: f64 = 0.01;
const REPETITIONS: usize = 15;

fn crossing(gait: Gait, read_outputs: bool) -> (f64, f64, Simulation) {
    crossing_at(gait, read_outputs, SolverOptions::DEFAULT_TOLERANCE)
}

/// The paper's beam and a 100 kg walker, and the number of communication
/// steps the walker needs to cross it.
fn paper_crossing(gait: Gait, tolerance: f64) -> (Simulation, usize) {
    let mean_speed = gait.step_length / gait.step_period();
    let duration = BeamDeck::PAPER.length / mean_speed;
    let sim = Simulation::new(
        BeamDeck::PAPER.build().unwrap(),
        WalkerSetup::default(),
        gait,
        100.0,
        SolverOptions { tolerance },
    )
    .unwrap();
    (sim, (duration / STEP).ceil() as usize)
}

fn crossing_at(gait: Gait, read_outputs: bool, tolerance: f64) -> (f64, f64, Simulation) {
    let mut best = f64::INFINITY;
    let mut last = None;
    let mut count = 0;
    for _ in 0..REPETITIONS {
        let (mut sim, steps) = paper_crossing(gait, tolerance);
        count = steps;
        let start = Instant::now();
        for k in 1..=count {
            sim.advance_to(k as f64 * STEP).unwrap();
            if read_outputs {
                black_box(sim.outputs());
            }
        }
        best = best.min(start.elapsed().as_secs_f64());
        last = Some(sim);
    }
    (count as f64 * STEP, best, last.unwrap())
}

fn main() {
    println!(
        "paper beam, m = 100 kg, communication step {STEP} s, tolerance {:e}, best of {REPETITIONS}",
        SolverOptions::DEFAULT_TOLERANCE
    );
    println!(
        "{:<10} {:>8} {:>14} {:>14} {:>7} {:>6} {:>8} {:>9}",
        "gait", "sim s", "x real time", "x (+outputs)", "steps", "rej", "rhs", "ns/rhs"
    );
    let mut moderate_crossing = 0.0;
    for (name, gait) in ["1 fast", "2 moderate", "3 slow"]
        .iter()
        .zip(Gait::PAPER_GAITS)
    {
        let (simulated, advance_only, sim) = crossing(gait, false);
        if gait == Gait::PAPER_MODERATE {
            moderate_crossing = advance_only;
        }
        let (_, with_outputs, _) = crossing(gait, true);
        let stats = sim.statistics();
        println!(
            "{:<10} {:>8.2} {:>14.0} {:>14.0} {:>7} {:>6} {:>8} {:>9.1}",
            name,
            simulated,
            simulated / advance_only,
            simulated / with_outputs,
            stats.accepted_steps,
            stats.rejected_steps,
            stats.rhs_evaluations,
            advance_only * 1e9 / stats.rhs_evaluations as f64,
        );
    }
    instance_cost(moderate_crossing);

    // Work against accuracy: gait 2 at several tolerances, the error being the
    // largest deviation of eta_1..3 from a run at 1e-13, relative to each peak.
    let gait = Gait::PAPER_MODERATE;
    let reference = eta_series(gait, 1e-13);
    println!("\ngait 2 moderate: tolerance against work and accuracy");
    println!(
        "{:>10} {:>14} {:>8} {:>12}",
        "tolerance", "x real time", "rhs", "eta error"
    );
    for tolerance in [1e-6, 1e-7, 1e-8, 1e-9, 1e-10] {
        let (simulated, wall, sim) = crossing_at(gait, false, tolerance);
        let series = eta_series(gait, tolerance);
        let error = (0..3)
            .map(|mode| {
                let peak = reference.iter().fold(0.0f64, |m, e| m.max(e[mode].abs()));
                let worst = series
                    .iter()
                    .zip(&reference)
                    .fold(0.0f64, |m, (a, b)| m.max((a[mode] - b[mode]).abs()));
                worst / peak
            })
            .fold(0.0f64, f64::max);
        println!(
            "{:>10.0e} {:>14.0} {:>8} {:>12.2e}",
            tolerance,
            simulated / wall,
            sim.statistics().rhs_evaluations,
            error
        );
    }
    step_size_limit();
}

/// The mean wall time of making a simulation of the paper's crossing
/// (deck, walker and engine), against `crossing` seconds for running one:
/// what a study of many short runs, or an FMU instantiated or reset for
/// each, pays per run besides the integration.
fn instance_cost(crossing: f64) {
    const INSTANCES: u32 = 1000;
    let start = Instant::now();
    for _ in 0..INSTANCES {
        black_box(paper_crossing(
            Gait::PAPER_MODERATE,
            SolverOptions::DEFAULT_TOLERANCE,
        ));
    }
    let each = start.elapsed().as_secs_f64() / f64::from(INSTANCES);
    println!(
        "making an instance: {:.1} us, {:.2} % of gait 2's crossing",
        each * 1e6,
        100.0 * each / crossing
    );
}

/// What limits the integrator's steps: the same 40 s with the gait's
/// forcing made piecewise constant (flat gait, interaction off) and as in
/// the paper. Near-equal step counts mean the modal oscillation itself, not
/// the forcing, sets the step size.
fn step_size_limit() {
    let flat = Gait {
        speed_dip: 0.0,
        lateral_sway: 0.0,
        vertical_sway: 0.0,
        ..Gait::PAPER_MODERATE
    };
    println!("\nwhat limits the step size (40 s, gait 2 parameters, default tolerance)");
    for (name, gait, interaction) in [
        ("flat gait, moving force", flat, false),
        ("paper gait, interaction", Gait::PAPER_MODERATE, true),
    ] {
        let mut sim = Simulation::new(
            BeamDeck::PAPER.build().unwrap(),
            WalkerSetup {
                interaction,
                ..WalkerSetup::default()
            },
            gait,
            100.0,
            SolverOptions::default(),
        )
        .unwrap();
        sim.advance_to(40.0).unwrap();
        let stats = sim.statistics();
        println!(
            "{name:<26} steps {:>6}  rhs {:>6}",
            stats.accepted_steps, stats.rhs_evaluations
        );
    }
}

/// `eta` at every communication point of one crossing.
fn eta_series(gait: Gait, tolerance: f64) -> Vec<[f64; 3]> {
    let (mut sim, count) = paper_crossing(gait, tolerance);
    (1..=count)
        .map(|k| {
            sim.advance_to(k as f64 * STEP).unwrap();
            let eta = sim.outputs().eta;
            [eta[0], eta[1], eta[2]]
        })
        .collect()
}
