//! How the engine's cost grows with modes and walkers.
//!
//! `cargo bench --bench scaling` prints two tables, each row simulated at
//! 10 ms communication steps and the default tolerance: simulated seconds
//! per wall-clock second (best of a few repetitions), integrator steps,
//! node loads per simulated second, wall time per walker and node, the
//! engine's saved-state size, and the largest `eta` deviation from the same
//! run at tolerance 1e-12 relative to the peak.
//!
//! - one walker (gait 2, 100 kg, interaction on) on the paper's beam with
//!   3, 10, 20 and 50 half-sine modes (`half_sines.rs`), for a 40 s
//!   crossing, and the 20 modes sampled at 0.5 m stations as a deck file
//!   (`DeckFile::sample`, interpolated between stations) would give them;
//! - 1, 10, 100 and 1000 walkers on 10 modes (and 1000 on 20), interaction
//!   on and off: walkers of the three paper gaits spread evenly over the
//!   deck from the start, masses 55-100 kg, their first steps spread over
//!   half a second so that their foot changes do not coincide;
//! - Poisson-like traffic (`traffic`, the only table printed by
//!   `cargo bench --bench scaling -- traffic`): 120 walkers of the three
//!   paper gaits arriving at 2 per second over 60 s on 10 modes, each
//!   starting 30 m before the deck and walking on past its far end, so that
//!   most of the crowd is off the deck at any instant; each case again
//!   with `eta''` sampled every millisecond on the way, as the comfort
//!   metrics of the crowd FMUs do (`Engine::advance_sampling`), where the
//!   error column is the larger of the `eta` and the sampled `eta''` ones.
//!
//! `cargo bench --bench scaling -- modes` prints the first table only,
//! `-- crowd` the walkers' table only; `case=1000x20` keeps the rows of
//! that many walkers and modes (or `case=1000x20on`, `case=1000x20off`),
//! and `fast` leaves out the run at tolerance 1e-12 (no error column), for
//! profiling one case. `checksum` prints, before each row, a hash of the
//! bits of every `eta` and sampled `eta''` of the row's run and of its saved
//! state: two builds that print the same hashes computed, but for the odds
//! of a 64-bit hash, the same numbers.

use hsi_walker::deck_file::{DeckFile, SampleLayout};
use hsi_walker::physics::engine::ModalSampler;
use hsi_walker::physics::half_sines::half_sine_deck;
use hsi_walker::physics::multi_deck::MultiWalkerDeck;
use hsi_walker::physics::{BeamDeck, Gait, ModalDeck, SolverOptions, WalkerSetup};
use std::collections::hash_map::DefaultHasher;
use std::hash::{Hash, Hasher};
use std::time::Instant;

const STEP: f64 = 0.01;

struct Case {
    modes: usize,
    /// The half-sines tabulated at this station spacing (m), as from a deck
    /// file; `None`: the analytic shapes.
    stations: Option<f64>,
    walkers: Vec<(Gait, f64, WalkerSetup)>,
    duration: f64,
    /// Interval (s) at which `eta''` is sampled on the way, if it is.
    sampling: Option<f64>,
}

/// Every sample of `eta''`, at `i interval` from `t = 0`.
struct Samples {
    interval: f64,
    taken: Vec<Vec<f64>>,
}

impl ModalSampler for Samples {
    fn next_time(&self) -> f64 {
        self.taken.len() as f64 * self.interval
    }

    fn interval(&self) -> f64 {
        self.interval
    }

    fn take(&mut self, eta_ddot: &[f64]) {
        self.taken.push(eta_ddot.to_vec());
    }
}

/// The largest deviation of `series` from `converged`, relative to the
/// peak of each component.
fn relative_error(series: &[Vec<f64>], converged: &[Vec<f64>]) -> f64 {
    let components = converged.first().map_or(0, Vec::len);
    let mut error = 0.0f64;
    for mode in 0..components {
        let peak = converged.iter().fold(0.0f64, |m, e| m.max(e[mode].abs()));
        let worst = (series.iter().zip(converged))
            .fold(0.0f64, |m, (a, b)| m.max((a[mode] - b[mode]).abs()));
        if peak > 0.0 {
            error = error.max(worst / peak);
        }
    }
    error
}

fn deck(case: &Case) -> ModalDeck {
    let beam = BeamDeck::PAPER;
    let analytic = half_sine_deck(&beam, case.modes).unwrap();
    let Some(spacing) = case.stations else {
        return analytic;
    };
    let count = (beam.length / spacing).round() as usize;
    let stations: Vec<f64> = (0..=count)
        .map(|i| beam.length * i as f64 / count as f64)
        .collect();
    let layout = SampleLayout {
        name: "Bench",
        length: beam.length,
        width: beam.width,
        supports: &[],
        stations: &stations,
    };
    DeckFile::sample(&analytic, &layout)
        .to_modal_deck()
        .unwrap()
}

fn crowd(count: usize, interaction: bool) -> Vec<(Gait, f64, WalkerSetup)> {
    let length = BeamDeck::PAPER.length;
    (0..count)
        .map(|j| {
            let setup = WalkerSetup {
                start_position: length * j as f64 / count as f64,
                start_time: 0.5 * (j as f64 * 0.618_033_988_75).fract(),
                interaction,
                ..WalkerSetup::default()
            };
            (
                Gait::PAPER_GAITS[j % 3],
                55.0 + 45.0 * (j % 10) as f64 / 9.0,
                setup,
            )
        })
        .collect()
}

/// Poisson arrivals at `rate` per second from `t = 0`: exponential gaps
/// from a fixed linear congruential sequence, so every run is the same.
fn traffic(count: usize, rate: f64, interaction: bool) -> Vec<(Gait, f64, WalkerSetup)> {
    let mut seed: u64 = 0x2545_f491_4f6c_dd1d;
    let mut uniform = move || {
        seed = seed
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((seed >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    };
    let mut time = 0.0;
    (0..count)
        .map(|j| {
            time += -uniform().ln() / rate;
            let setup = WalkerSetup {
                start_position: -30.0,
                start_time: time,
                interaction,
                ..WalkerSetup::default()
            };
            (Gait::PAPER_GAITS[j % 3], 55.0 + 45.0 * uniform(), setup)
        })
        .collect()
}

/// One run of a case.
struct Run {
    /// `eta` at every communication point.
    series: Vec<Vec<f64>>,
    /// `eta''` at every sampling instant, if sampled.
    samples: Vec<Vec<f64>>,
    wall: f64,
    sim: MultiWalkerDeck,
}

fn run(case: &Case, tolerance: f64) -> Run {
    let mut sim =
        MultiWalkerDeck::with_walkers(deck(case), &case.walkers, 0, SolverOptions { tolerance })
            .unwrap();
    let count = (case.duration / STEP).round() as usize;
    let mut series = Vec::with_capacity(count);
    let mut samples = case.sampling.map(|interval| Samples {
        interval,
        taken: Vec::with_capacity((case.duration / interval) as usize + 2),
    });
    let start = Instant::now();
    for k in 1..=count {
        let t = k as f64 * STEP;
        match &mut samples {
            Some(samples) => sim.engine_mut().advance_sampling(t, samples).unwrap(),
            None => sim.advance_to(t).unwrap(),
        }
        series.push(sim.engine().instant().y[..case.modes].to_vec());
    }
    Run {
        series,
        samples: samples.map_or_else(Vec::new, |s| s.taken),
        wall: start.elapsed().as_secs_f64(),
        sim,
    }
}

/// The command line's filters (see the module documentation).
struct Filter {
    case: Option<String>,
    fast: bool,
    checksum: bool,
}

impl Filter {
    fn from_args() -> Self {
        let mut filter = Filter {
            case: None,
            fast: false,
            checksum: false,
        };
        for arg in std::env::args().skip(1) {
            if let Some(case) = arg.strip_prefix("case=") {
                filter.case = Some(case.to_string());
            } else if arg == "fast" {
                filter.fast = true;
            } else if arg == "checksum" {
                filter.checksum = true;
            }
        }
        filter
    }

    /// Whether the row of `count` walkers on `modes` modes is kept.
    fn keeps(&self, count: usize, modes: usize, interaction: bool) -> bool {
        let Some(case) = &self.case else {
            return true;
        };
        let name = format!("{count}x{modes}");
        let switch = if interaction { "on" } else { "off" };
        *case == name || *case == format!("{name}{switch}")
    }
}

/// A hash of the bits of every value of a run and of its saved state.
fn bits_hash(series: &[Vec<f64>], samples: &[Vec<f64>], sim: &MultiWalkerDeck) -> u64 {
    let mut hasher = DefaultHasher::new();
    for value in series.iter().chain(samples).flatten() {
        value.to_bits().hash(&mut hasher);
    }
    sim.state_bytes().hash(&mut hasher);
    hasher.finish()
}

fn row(label: &str, case: &Case, filter: &Filter) {
    let repetitions = if case.walkers.len() >= 100 { 1 } else { 3 };
    let mut best = f64::INFINITY;
    let mut last = None;
    for _ in 0..repetitions {
        let run = run(case, SolverOptions::DEFAULT_TOLERANCE);
        best = best.min(run.wall);
        last = Some(run);
    }
    let Run {
        series,
        samples,
        sim,
        ..
    } = last.unwrap();
    if filter.checksum {
        println!(
            "{label:<28} checksum {:016x}",
            bits_hash(&series, &samples, &sim)
        );
    }
    let error = if filter.fast {
        0.0
    } else {
        let converged = run(case, 1e-12);
        relative_error(&series, &converged.series).max(relative_error(&samples, &converged.samples))
    };
    let stats = sim.statistics();
    let nodes_per_second = stats.rhs_evaluations as f64 / case.duration;
    let walkers = case.walkers.len().max(1) as f64;
    println!(
        "{label:<28} {:>10} {:>7} {:>12.0} {:>10.1} {:>9} {:>10.1e}",
        ratio(case.duration / best),
        stats.accepted_steps,
        nodes_per_second,
        best * 1e9 / (stats.rhs_evaluations as f64 * walkers),
        sim.state_bytes().len(),
        error
    );
}

/// A ratio with two significant digits below 100.
fn ratio(value: f64) -> String {
    if value >= 100.0 {
        format!("{value:.0}")
    } else {
        format!("{value:.2}")
    }
}

fn header(title: &str) {
    println!("\n{title}");
    println!(
        "{:<28} {:>10} {:>7} {:>12} {:>10} {:>9} {:>10}",
        "case", "x real", "steps", "loads/sim s", "ns/w/load", "state B", "eta error"
    );
}

fn main() {
    let only_traffic = std::env::args().skip(1).any(|a| a == "traffic");
    let only_modes = std::env::args().skip(1).any(|a| a == "modes");
    let only_crowd = std::env::args().skip(1).any(|a| a == "crowd");
    let filter = Filter::from_args();
    println!(
        "communication step {STEP} s, tolerance {:e}; error against tolerance 1e-12",
        SolverOptions::DEFAULT_TOLERANCE
    );
    if only_traffic {
        traffic_table(&filter);
        return;
    }
    if !only_crowd && filter.case.is_none() {
        modes_table(&filter);
    }
    if only_modes {
        return;
    }
    header("walkers spread over the deck, 10 modes (and 1000 on 20)");
    for (count, modes, duration) in [
        (1, 10, 20.0),
        (10, 10, 20.0),
        (100, 10, 5.0),
        (1000, 10, 1.0),
        (1000, 20, 1.0),
    ] {
        for interaction in [true, false] {
            if !filter.keeps(count, modes, interaction) {
                continue;
            }
            let case = Case {
                modes,
                stations: None,
                walkers: crowd(count, interaction),
                duration,
                sampling: None,
            };
            let label = format!(
                "{count} x {modes} modes, {}",
                if interaction { "on" } else { "off" }
            );
            row(&label, &case, &filter);
        }
    }
    if !only_crowd && filter.case.is_none() {
        traffic_table(&filter);
    }
}

fn modes_table(filter: &Filter) {
    header("one walker (gait 2, 100 kg, interaction on), 40 s crossing");
    for (modes, stations) in [
        (3, None),
        (10, None),
        (20, None),
        (20, Some(0.5)),
        (50, None),
    ] {
        let walker = (Gait::PAPER_MODERATE, 100.0, WalkerSetup::default());
        let case = Case {
            modes,
            stations,
            walkers: vec![walker],
            duration: 40.0,
            sampling: None,
        };
        let label = match stations {
            None => format!("{modes} modes"),
            Some(spacing) => format!("{modes} modes, deck file {spacing} m"),
        };
        row(&label, &case, filter);
    }
}

fn traffic_table(filter: &Filter) {
    header("Poisson traffic: 120 walkers at 2/s from 30 m before the deck, 10 modes, 60 s");
    for sampling in [None, Some(1e-3)] {
        for interaction in [true, false] {
            let case = Case {
                modes: 10,
                stations: None,
                walkers: traffic(120, 2.0, interaction),
                duration: 60.0,
                sampling,
            };
            let switch = if interaction { "on" } else { "off" };
            let label = match sampling {
                None => format!("traffic, {switch}"),
                Some(_) => format!("traffic, {switch}, eta'' 1 ms"),
            };
            row(&label, &case, filter);
        }
    }
}
