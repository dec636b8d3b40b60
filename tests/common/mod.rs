//! Helpers shared by the physics tests.
#![allow(dead_code)]

use hsi_walker::physics::engine::ModalSampler;
use hsi_walker::physics::{BeamDeck, Gait, Outputs, Simulation, SolverOptions, WalkerSetup};

/// Records `eta''` at every `i interval` from `t = 0`, as the engine's
/// sampling hands it over (`Engine::advance_sampling`).
pub struct Recorder {
    pub interval: f64,
    pub samples: Vec<Vec<f64>>,
}

impl Recorder {
    pub fn new(interval: f64) -> Self {
        Self {
            interval,
            samples: Vec::new(),
        }
    }
}

impl ModalSampler for Recorder {
    fn next_time(&self) -> f64 {
        self.samples.len() as f64 * self.interval
    }
    fn interval(&self) -> f64 {
        self.interval
    }
    fn take(&mut self, eta_ddot: &[f64]) {
        self.samples.push(eta_ddot.to_vec());
    }
}

/// The paper's beam with a walker of `mass` and `gait`.
pub fn paper_simulation(gait: Gait, mass: f64, tolerance: f64, interaction: bool) -> Simulation {
    Simulation::new(
        BeamDeck::PAPER.build().unwrap(),
        WalkerSetup {
            interaction,
            ..WalkerSetup::default()
        },
        gait,
        mass,
        SolverOptions { tolerance },
    )
    .unwrap()
}

/// Time for the COM to walk the paper's 50 m deck (mean speed `b_x / T`).
pub fn crossing_time(gait: &Gait) -> f64 {
    50.0 / (gait.step_length / gait.step_period())
}

/// Outputs at `t = k dt` for `k = 1 ..= count`.
pub fn run_on_grid(sim: &mut Simulation, dt: f64, count: usize) -> Vec<(f64, Outputs)> {
    (1..=count)
        .map(|k| {
            let t = k as f64 * dt;
            sim.advance_to(t).unwrap();
            (t, sim.outputs())
        })
        .collect()
}

/// Largest magnitude of a series.
pub fn peak(values: impl IntoIterator<Item = f64>) -> f64 {
    values.into_iter().fold(0.0, |m, v| m.max(v.abs()))
}

/// Largest `|a - b|` over two series relative to the peak of `b`.
pub fn relative_deviation(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let scale = peak(b.iter().copied());
    assert!(scale > 0.0, "reference series is identically zero");
    peak(a.iter().zip(b).map(|(x, y)| x - y)) / scale
}

/// A column of a run: `select(outputs)` at every grid point.
pub fn column(run: &[(f64, Outputs)], select: impl Fn(&Outputs) -> f64) -> Vec<f64> {
    run.iter().map(|(_, o)| select(o)).collect()
}
