//! A crowd on a deck file's deck: `HsiCrowd`'s interface (the same
//! traffic, population, standing and sensor-point parameters, `crowd.*`
//! outputs and walker list) with one `eta`, `eta_dot`, `eta_ddot`,
//! `deck.frequency` and `deck.damping_ratio` per mode and the file's
//! sensors. The physics is `HsiCrowd`'s ([`Crowd`]) on [`FileDeck`].

use super::rows::{self as deck_rows, ModalState};
use super::{BridgeDeck, FileDeck};
use crate::fmi::framework::{About, ModelKind, Table};
use crate::fmi::models::crowd::{
    self as hsi, Crowd, CrowdConfig, CrowdDeck, CrowdOutputs, CrowdValues, LIST_HEADING,
    STANDING_HEADING,
};
use crate::fmi::models::metrics;
use crate::physics::{ModalDeck, ModalProperties, ParamError};
use crate::traffic::WalkerRecord;
use std::sync::LazyLock;

/// Suffix of the model identifier of a deck's crowd FMU (`<name>Crowd`).
pub const CROWD_SUFFIX: &str = "Crowd";

type C = CrowdConfig<FileDeck>;
type O = CrowdOutputs;

impl AsMut<Vec<ModalProperties>> for C {
    fn as_mut(&mut self) -> &mut Vec<ModalProperties> {
        &mut self.deck.modes
    }
}

impl AsRef<Vec<ModalProperties>> for C {
    fn as_ref(&self) -> &Vec<ModalProperties> {
        &self.deck.modes
    }
}

impl ModalState for CrowdOutputs {
    fn eta(&self) -> &[f64] {
        &self.eta
    }
    fn eta_dot(&self) -> &[f64] {
        &self.eta_dot
    }
    fn eta_ddot(&self) -> &[f64] {
        &self.eta_ddot
    }
}

impl CrowdDeck for FileDeck {
    const NAME: &'static str = "PaperBeamCrowd";

    /// The paper's beam as a deck file; a deck's own table comes with its
    /// [`kind`].
    fn table() -> &'static Table<C, O> {
        &PAPER_BEAM_TABLE
    }

    fn modal(&self) -> Result<ModalDeck, ParamError> {
        self.shapes.deck(&self.modes)
    }

    fn extent(&self) -> [f64; 2] {
        [self.length, self.width]
    }

    fn extent_names(&self) -> [&'static str; 2] {
        ["length", "width"]
    }

    fn sensor_points(&self) -> Vec<[f64; 2]> {
        self.sensors.clone()
    }
}

/// The table of the crowd on `deck`, in `HsiCrowd`'s order with the
/// deck's rows in place of the beam's: the deck's parameters
/// (frequencies, then damping ratios), gravity, traffic, population,
/// standing people and sensor point, the modal outputs, the crowd's
/// outputs and counters, then the file's sensors and their response
/// metrics.
pub fn table(deck: &BridgeDeck) -> Table<C, O> {
    let (length, width) = (deck.file.length, deck.file.width);
    let mut rows = deck_rows::mode_parameters(deck);
    rows.push(hsi::gravity());
    rows.extend(hsi::traffic_parameters());
    rows.extend(hsi::population_parameters());
    rows.extend(hsi::placement_parameters(
        &format!("length = {length} m"),
        &format!("width/2 = {} m", width / 2.0),
    ));
    rows.extend(metrics::metric_parameters());
    rows.extend(deck_rows::modal_outputs(deck, &[]));
    rows.extend(hsi::crowd_outputs());
    rows.extend(deck_rows::sensor_outputs(deck, &[]));
    // After the sensor point's: its metrics come first.
    rows.extend(deck_rows::sensor_metric_outputs(deck, 1));
    let start = CrowdConfig {
        deck: FileDeck::of(deck),
        crowd: CrowdValues::on_length(length),
    };
    Table::new(start, rows)
}

/// The texts of the crowd FMU of `deck`.
fn about(deck: &BridgeDeck, name: &str) -> About {
    let (n, sensors) = (deck.mode_count(), deck.sensors.len());
    let description = format!(
        "A crowd on the footbridge {}: HsiCrowd's traffic (HiVoSS traffic classes or a \
         density) and standing people on the {n}-mode deck of a deck file, with {sensors} \
         sensor points",
        deck.name()
    );
    let page = super::walker::deck_page(deck, include_str!("crowd.html"))
        .replace("{list_heading}", LIST_HEADING)
        .replace("{standing_heading}", STANDING_HEADING)
        .replace("{header}", WalkerRecord::HEADER);
    About {
        description: super::leak(description.clone()),
        default_experiment: crate::fmi::description::experiment_attributes(
            CrowdValues::on_length(deck.file.length).duration,
        ),
        title: format!("{name}: a crowd on a footbridge"),
        documentation: super::super::coupling_page(&description, &page),
        resources_readme: super::resources_readme(deck, name),
    }
}

/// The crowd FMU of `deck`, kept for the process lifetime.
pub fn kind(deck: &'static BridgeDeck) -> &'static ModelKind {
    let about = |name: &str| about(deck, name);
    super::leak_kind::<Crowd<FileDeck>>(deck, CROWD_SUFFIX, table(deck), about)
}

static PAPER_BEAM_TABLE: LazyLock<Table<C, O>> = LazyLock::new(|| {
    let text = super::walker::paper_beam_text(201);
    let deck = BridgeDeck::parse(text, "PaperBeam").expect("a valid deck");
    table(Box::leak(Box::new(deck)))
});
