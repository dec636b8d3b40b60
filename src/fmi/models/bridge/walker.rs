//! The walker on a deck file's deck: `HsiWalker`'s interface (the same
//! walker inputs, start parameters, contact and COM outputs) with one
//! `eta`, `eta_dot`, `eta_ddot`, `deck.frequency` and `deck.damping_ratio`
//! per mode and the file's sensors, built on [`Simulation`].

use super::rows::{self as deck_rows, ModalState};
use super::BridgeDeck;
use crate::fmi::framework::{About, InputsOf, ModelKind, Physics, Table};
use crate::fmi::models::metrics;
use crate::fmi::models::rows::{self, WalkerValues};
use crate::fmi::models::walker::{self as hsi, WalkerOutputs};
use crate::physics::response_metrics::{MetricsSettings, ResponseMetrics};
use crate::physics::{
    Marks, ModalDeck, ModalProperties, ParamError, Simulation, SolverOptions, StateError,
    TabulatedShapes,
};
use std::sync::{Arc, LazyLock};

/// A deck's shapes, shared by every configuration of its model (equal when
/// they are the same shapes).
#[derive(Clone, Debug)]
pub struct SharedShapes(pub Arc<TabulatedShapes>);

impl PartialEq for SharedShapes {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

impl SharedShapes {
    /// The deck with these shapes and `modes`, after checking them.
    pub fn deck(&self, modes: &[ModalProperties]) -> Result<ModalDeck, ParamError> {
        ModalDeck::new(self.0.clone(), modes.to_vec())
    }
}

/// Every parameter and input value.
#[derive(Clone, Debug, PartialEq)]
pub struct BridgeWalkerConfig {
    pub walker: WalkerValues,
    /// Frequency and damping ratio as set; modal masses the file's.
    pub modes: Vec<ModalProperties>,
    pub shapes: SharedShapes,
    /// `(x, y)` of the file's sensors, whose response metrics are output.
    pub sensors: Vec<[f64; 2]>,
    pub metrics: MetricsSettings,
}

impl AsMut<MetricsSettings> for BridgeWalkerConfig {
    fn as_mut(&mut self) -> &mut MetricsSettings {
        &mut self.metrics
    }
}

impl AsRef<MetricsSettings> for BridgeWalkerConfig {
    fn as_ref(&self) -> &MetricsSettings {
        &self.metrics
    }
}

impl AsMut<WalkerValues> for BridgeWalkerConfig {
    fn as_mut(&mut self) -> &mut WalkerValues {
        &mut self.walker
    }
}

impl AsMut<Vec<ModalProperties>> for BridgeWalkerConfig {
    fn as_mut(&mut self) -> &mut Vec<ModalProperties> {
        &mut self.modes
    }
}

impl AsRef<Vec<ModalProperties>> for BridgeWalkerConfig {
    fn as_ref(&self) -> &Vec<ModalProperties> {
        &self.modes
    }
}

impl ModalState for WalkerOutputs {
    fn eta(&self) -> &[f64] {
        &self.outputs.eta
    }
    fn eta_dot(&self) -> &[f64] {
        &self.outputs.eta_dot
    }
    fn eta_ddot(&self) -> &[f64] {
        &self.outputs.eta_ddot
    }
}

type C = BridgeWalkerConfig;
type O = WalkerOutputs;

/// The table of the walker on `deck`, in `HsiWalker`'s order: walker
/// inputs, start parameters, the deck's parameters, gravity, interaction,
/// the metrics' settings, the modal outputs, contact and COM, the sensors
/// and their response metrics, then the status.
pub fn table(deck: &BridgeDeck) -> Table<C, O> {
    let loads = ["walker.mass".to_owned()];
    let mut rows = rows::walker_inputs();
    rows.extend(rows::start_parameters());
    rows.extend(deck_rows::mode_parameters(deck));
    rows.push(rows::gravity());
    rows.push(hsi::interaction_flag());
    rows.extend(metrics::metric_parameters());
    rows.extend(deck_rows::modal_outputs(deck, &loads));
    rows.extend(hsi::walker_outputs());
    rows.extend(deck_rows::sensor_outputs(deck, &loads));
    rows.extend(deck_rows::sensor_metric_outputs(deck, 0));
    rows.extend(hsi::status_outputs());
    let start = BridgeWalkerConfig {
        walker: WalkerValues::default(),
        modes: deck.modes.clone(),
        shapes: SharedShapes(deck.shapes.clone()),
        sensors: deck.sensors.iter().map(|s| [s.x, s.y]).collect(),
        metrics: MetricsSettings::default(),
    };
    Table::new(start, rows)
}

/// The texts of the walker FMU of `deck`.
fn about(deck: &BridgeDeck) -> About {
    let name = deck.name();
    let (n, sensors) = (deck.mode_count(), deck.sensors.len());
    let description = format!(
        "A walker on the footbridge {name}: HsiWalker's point-mass walker (the paper's model) \
         on the {n}-mode deck of a deck file, with {sensors} sensor points"
    );
    About {
        description: super::leak(description.clone()),
        default_experiment: super::crossing_experiment(deck.file.length),
        title: format!("{name}: a walker on a footbridge"),
        documentation: super::super::coupling_page(
            &description,
            &deck_page(deck, include_str!("walker.html")),
        ),
        resources_readme: super::resources_readme(deck, name),
    }
}

/// `page` with the deck's figures filled in.
pub(super) fn deck_page(deck: &BridgeDeck, page: &str) -> String {
    let sensors: Vec<String> = deck
        .sensors
        .iter()
        .map(|s| format!("<code>{}</code> (x = {} m, y = {} m)", s.name, s.x, s.y))
        .collect();
    page.replace("{name}", deck.name())
        .replace("{modes}", &deck.mode_count().to_string())
        .replace("{length}", &deck.file.length.to_string())
        .replace("{width}", &deck.file.width.to_string())
        .replace("{stations}", &deck.file.stations.len().to_string())
        .replace(
            "{sensors}",
            &if sensors.is_empty() {
                "none".to_owned()
            } else {
                sensors.join(", ")
            },
        )
        .replace("{resource}", super::DECK_RESOURCE)
}

/// The walker FMU of `deck`, kept for the process lifetime.
pub fn kind(deck: &'static BridgeDeck) -> &'static ModelKind {
    super::leak_kind::<BridgeWalker>(deck, "", table(deck), |_| about(deck))
}

/// The paper's beam (eq. 15) tabulated at 201 stations as a deck file
/// named `PaperBeam`: the table [`Physics::table`] answers for this type.
pub fn paper_beam_text(stations: usize) -> String {
    use crate::deck_file::{DeckFile, SampleLayout};
    use crate::physics::BeamDeck;
    let beam = BeamDeck::PAPER;
    let deck = beam.build().expect("the paper's beam is valid");
    let x: Vec<f64> = (0..stations)
        .map(|i| beam.length * i as f64 / (stations - 1) as f64)
        .collect();
    let layout = SampleLayout {
        name: "PaperBeam",
        length: beam.length,
        width: beam.width,
        supports: &[],
        stations: &x,
    };
    DeckFile::sample(&deck, &layout).to_toml()
}

static PAPER_BEAM: LazyLock<&'static BridgeDeck> = LazyLock::new(|| {
    let deck = BridgeDeck::parse(paper_beam_text(201), "PaperBeam").expect("a valid deck");
    Box::leak(Box::new(deck))
});

static PAPER_BEAM_TABLE: LazyLock<Table<C, O>> = LazyLock::new(|| table(&PAPER_BEAM));

/// The physics of the walker on a deck file's deck.
#[derive(Clone, Debug)]
pub struct BridgeWalker {
    simulation: Simulation,
    /// The response metrics of the file's sensors.
    metrics: ResponseMetrics,
}

impl Physics for BridgeWalker {
    const NAME: &'static str = "PaperBeam";
    const OUTPUT_RATE_ORDER: i32 = 2;
    type Config = C;
    type Outputs = O;
    type Marks = Marks;

    /// The paper's beam as a deck file; a deck's own table comes with its
    /// [`kind`].
    fn table() -> &'static Table<C, O> {
        &PAPER_BEAM_TABLE
    }

    fn build(config: &C, options: SolverOptions) -> Result<Self, ParamError> {
        let w = &config.walker;
        let deck = config.shapes.deck(&config.modes)?;
        let channels = metrics::channels(&deck, &config.sensors);
        let mut metrics = ResponseMetrics::new(config.metrics, channels)?;
        let mut simulation = Simulation::new(deck, w.setup, w.gait, w.mass, options)?;
        // The metrics hold the sample at t = 0 from the start.
        (simulation.advance_sampling(0.0, &mut metrics)).map_err(|e| {
            ParamError::new(
                "metrics.sample_interval",
                config.metrics.interval,
                e.to_string(),
            )
        })?;
        Ok(Self {
            simulation,
            metrics,
        })
    }

    fn apply(&mut self, old: &C, new: &C) -> Result<Vec<String>, String> {
        hsi::apply_walker_values(&mut self.simulation, &old.walker, &new.walker)
    }

    fn advance_to(&mut self, t: f64) -> Result<(), String> {
        (self.simulation)
            .advance_sampling(t, &mut self.metrics)
            .map_err(|e| e.to_string())
    }

    fn time(&self) -> f64 {
        self.simulation.time()
    }

    fn outputs(&self, _inputs: &InputsOf<Self>) -> O {
        WalkerOutputs {
            outputs: self.simulation.outputs(),
            statistics: self.simulation.statistics(),
            metrics: metrics::values(&self.metrics),
        }
    }

    fn output_rates(&self, _inputs: &InputsOf<Self>, order: i32) -> Option<O> {
        let index = usize::try_from(order).ok()?.checked_sub(1)?;
        let rates = self.simulation.output_derivatives();
        Some(WalkerOutputs {
            outputs: rates.get(index)?.clone(),
            statistics: Default::default(),
            metrics: Vec::new(),
        })
    }

    fn marks(&self, _inputs: &InputsOf<Self>) -> Marks {
        self.simulation.marks()
    }

    fn events(before: &Marks, after: &Marks, time: f64) -> Vec<String> {
        hsi::walker_events(before, after, time)
    }

    /// The walker's and deck's state, then the response metrics'.
    fn write_state(&self, out: &mut Vec<u8>) {
        metrics::write_state(&self.simulation.state_bytes(), &self.metrics, out);
    }

    fn read_state(&mut self, bytes: &[u8]) -> Result<(), StateError> {
        metrics::read_state(
            bytes,
            &mut self.simulation,
            &mut self.metrics,
            |simulation, b| simulation.read_state(b),
            |simulation| simulation.time(),
        )
    }

    fn check_restored(&self, config: &C) -> Result<(), String> {
        hsi::check_walker_values(&self.simulation, &config.walker)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi::framework::check_range;
    use crate::fmi::framework::table::Access;

    /// A value refused on its own is refused by the physics too, naming
    /// the variable: the per-mode ranges are never stricter than the deck.
    #[test]
    fn ranges_never_refuse_what_the_physics_accepts() {
        let table = BridgeWalker::table();
        let samples = [
            -1.0,
            0.0,
            1e-12,
            0.5,
            0.99,
            1.0,
            3.0,
            f64::NAN,
            f64::INFINITY,
        ];
        for row in table.rows() {
            let var = &row.variable;
            let Access::Real { set, .. } = &row.access else {
                continue;
            };
            for value in samples {
                let mut config = table.start().clone();
                set(&mut config, value);
                let built = BridgeWalker::build(&config, SolverOptions::default());
                if check_range(var, value).is_err() {
                    let e = built.expect_err(&format!("{} = {value}", var.name));
                    assert_eq!(e.name, var.name, "{} = {value}", var.name);
                }
            }
        }
    }
}
