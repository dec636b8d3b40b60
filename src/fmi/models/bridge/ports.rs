//! The deck of a deck file with walker ports: `HsiDeck`'s interface (the
//! same port inputs and outputs) with one `eta`, `eta_dot`, `eta_ddot`,
//! `deck.frequency` and `deck.damping_ratio` per mode and the file's
//! sensors. The physics is `HsiDeck`'s ([`Deck`]) on [`FileDeck`].

use super::rows::{self as deck_rows, ModalState};
use super::{BridgeDeck, FileDeck};
use crate::fmi::framework::{About, ModelKind, Table};
use crate::fmi::models::deck::{self as hsi, Deck, DeckConfig, DeckFmuOutputs, PortsDeck, PORTS};
use crate::physics::multi_deck::PortLoad;
use crate::physics::{ModalDeck, ModalProperties, ParamError};
use std::sync::LazyLock;

type C = DeckConfig<FileDeck>;
type O = DeckFmuOutputs;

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

impl ModalState for DeckFmuOutputs {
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

/// The table of `deck` with ports, in `HsiDeck`'s order: the deck's
/// parameters, the port inputs, the modal outputs, the port outputs, the
/// sensors, the counters.
pub fn table(deck: &BridgeDeck) -> Table<C, O> {
    let loads = hsi::load_inputs();
    let mut rows = deck_rows::mode_parameters(deck);
    for j in 0..PORTS {
        rows.extend(hsi::port_inputs(j));
    }
    rows.extend(deck_rows::modal_outputs(deck, &loads));
    for j in 0..PORTS {
        rows.extend(hsi::port_outputs(j));
    }
    rows.extend(deck_rows::sensor_outputs(deck, &loads));
    rows.extend(hsi::solver_outputs());
    let start = DeckConfig {
        deck: FileDeck::of(deck),
        ports: [PortLoad::default(); PORTS],
    };
    Table::new(start, rows)
}

fn about(deck: &BridgeDeck, name: &str) -> About {
    let n = deck.mode_count();
    let description = format!(
        "The footbridge {} for co-simulation with walkers: the {n}-mode deck of a deck file, \
         loaded through {PORTS} walker ports as HsiDeck, with {} sensor points",
        deck.name(),
        deck.sensors.len()
    );
    About {
        description: super::leak(description.clone()),
        default_experiment: super::crossing_experiment(deck.file.length),
        title: format!("{name}: a footbridge deck with walker ports"),
        documentation: super::super::coupling_page(
            &description,
            &super::walker::deck_page(deck, include_str!("ports.html")),
        ),
        resources_readme: super::resources_readme(deck, name),
    }
}

/// The coupling FMU of `deck`, kept for the process lifetime.
pub fn kind(deck: &'static BridgeDeck) -> &'static ModelKind {
    let about = |name: &str| about(deck, name);
    super::leak_kind::<Deck<FileDeck>>(deck, super::PORTS_SUFFIX, table(deck), about)
}

static PAPER_BEAM_TABLE: LazyLock<Table<C, O>> = LazyLock::new(|| {
    let text = super::walker::paper_beam_text(201);
    let deck = BridgeDeck::parse(text, "PaperBeam").expect("a valid deck");
    table(Box::leak(Box::new(deck)))
});

impl PortsDeck for FileDeck {
    const NAME: &'static str = "PaperBeamDeck";

    /// The paper's beam as a deck file; a deck's own table comes with its
    /// [`kind`].
    fn table() -> &'static Table<C, O> {
        &PAPER_BEAM_TABLE
    }

    fn modal(&self) -> Result<ModalDeck, ParamError> {
        self.shapes.deck(&self.modes)
    }
}
