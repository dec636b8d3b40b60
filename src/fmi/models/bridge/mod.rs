//! FMUs of a deck file's deck (docs/bridge-fmu.md): the walker on that
//! deck ([`walker`], the `HsiWalker` interface with one `eta` per mode and
//! the file's sensors), the deck with walker ports ([`ports`], the
//! `HsiDeck` interface) and a crowd on it ([`crowd`], the `HsiCrowd`
//! interface). Their tables depend on the deck, so they are made
//! at run time from the deck table `resources/deck.toml`: by the packaging
//! tool from the file it is given, and by `fmi2Instantiate` from the copy
//! in the FMU's resources. Both hash the table's text into the GUID, so a
//! binary refuses resources that are not the deck it was described with.

pub mod crowd;
pub mod ports;
pub mod rows;
pub mod walker;

use crate::deck_file::{self, DeckFile};
use crate::fmi::framework::{About, ModelKind, Parts, Physics, Table};
use crate::physics::{ModalProperties, ModeSample, ModeShapes, TabulatedShapes};
use std::path::Path;
use std::sync::{Arc, Mutex};
use walker::SharedShapes;

/// The deck table's file name in the FMU's `resources/`.
pub const DECK_RESOURCE: &str = "deck.toml";

/// Suffix of the model identifier of a deck's coupling FMU (`<name>Deck`).
pub const PORTS_SUFFIX: &str = "Deck";

/// A named deck point and its shapes there: `shape[c][k]` is the `c`
/// component (x, y, z) of mode `k + 1` at the point.
#[derive(Clone, Debug, PartialEq)]
pub struct Sensor {
    pub name: String,
    pub x: f64,
    pub y: f64,
    pub shape: [Vec<f64>; 3],
}

/// A checked deck file as an FMU's deck: its text (hashed into the GUID),
/// the file, its shapes, modal properties and sensors.
#[derive(Debug)]
pub struct BridgeDeck {
    pub text: String,
    pub file: DeckFile,
    pub shapes: Arc<TabulatedShapes>,
    pub modes: Vec<ModalProperties>,
    pub sensors: Vec<Sensor>,
}

/// A deck file's deck as a model with ports or a crowd carries it: the
/// modes as set (modal masses the file's), its shapes, its extent (which
/// a crowd walks and its sensor point is checked against) and its sensors.
#[derive(Clone, Debug, PartialEq)]
pub struct FileDeck {
    pub modes: Vec<ModalProperties>,
    pub shapes: SharedShapes,
    pub length: f64,
    pub width: f64,
    /// `(x, y)` of the file's sensors.
    pub sensors: Vec<[f64; 2]>,
}

impl FileDeck {
    /// The start values of `deck`.
    pub fn of(deck: &BridgeDeck) -> Self {
        Self {
            modes: deck.modes.clone(),
            shapes: SharedShapes(deck.shapes.clone()),
            length: deck.file.length,
            width: deck.file.width,
            sensors: deck.sensors.iter().map(|s| [s.x, s.y]).collect(),
        }
    }
}

/// A C identifier: what FMI asks of a model identifier, and what makes a
/// sensor name one part of a structured variable name.
fn is_identifier(name: &str) -> bool {
    let mut chars = name.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// The first of the library's models `own` that is one of the FMUs a deck
/// called `name` would give (`<name>`, `<name>Deck`, `<name>Crowd`).
fn own_model_among<'a>(name: &str, own: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let ours = [
        name.to_owned(),
        format!("{name}{PORTS_SUFFIX}"),
        format!("{name}{}", crowd::CROWD_SUFFIX),
    ];
    own.into_iter().find(|own| ours.iter().any(|n| n == own))
}

impl BridgeDeck {
    /// The deck of deck-file `text` (`source` names it in messages), after
    /// every check of the file and of what the FMU needs of it: a name that
    /// is none of the library's own models, sensor names that are
    /// identifiers.
    pub fn parse(text: String, source: &str) -> Result<Self, String> {
        let file = deck_file::parse(&text, source).map_err(|e| e.to_string())?;
        let (shapes, modes) = file.modal_parts().map_err(|e| e.to_string())?;
        let name = file.name.as_str();
        if let Some(own) = own_model_among(name, super::models().iter().map(|k| k.name)) {
            let crowd = crowd::CROWD_SUFFIX;
            return Err(format!(
                "{source}: name = {name:?}: expected a name other than the library's own \
                 model {own} (the FMUs of this deck are {name}, {name}{PORTS_SUFFIX} and \
                 {name}{crowd})"
            ));
        }
        let mut samples = vec![ModeSample::default(); modes.len()];
        let mut sensors = Vec::with_capacity(file.sensors.len());
        for (j, point) in file.sensors.iter().enumerate() {
            if !is_identifier(&point.name) {
                return Err(format!(
                    "{source}: sensor[{}].name = {:?}: expected an identifier (a letter or _, \
                     then letters, digits or _): it becomes part of the FMU's variable names \
                     sensor.<name>.acceleration.x, ...",
                    j + 1,
                    point.name
                ));
            }
            shapes.evaluate(point.x, point.y, &mut samples);
            let shape = [0, 1, 2].map(|c| samples.iter().map(|s| s.value[c]).collect());
            sensors.push(Sensor {
                name: point.name.clone(),
                x: point.x,
                y: point.y,
                shape,
            });
        }
        Ok(Self {
            text,
            file,
            shapes,
            modes,
            sensors,
        })
    }

    /// The deck of the deck file at `path`.
    pub fn load(path: &Path) -> Result<Self, String> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("{}: cannot read the deck table: {e}", path.display()))?;
        Self::parse(text, &path.display().to_string())
    }

    /// The model identifier of the walker FMU: the file's `name`.
    pub fn name(&self) -> &str {
        &self.file.name
    }

    pub fn mode_count(&self) -> usize {
        self.modes.len()
    }
}

/// The FMUs of one deck.
#[derive(Clone, Copy, Debug)]
pub struct BridgeKinds {
    /// The walker on the deck (`<name>`).
    pub walker: &'static ModelKind,
    /// The deck with walker ports (`<name>Deck`).
    pub ports: &'static ModelKind,
    /// A crowd on the deck (`<name>Crowd`).
    pub crowd: &'static ModelKind,
}

impl BridgeKinds {
    /// The walker and the deck with ports.
    pub fn both(&self) -> [&'static ModelKind; 2] {
        [self.walker, self.ports]
    }

    /// Every FMU of the deck: walker, ports, crowd.
    pub fn all(&self) -> [&'static ModelKind; 3] {
        [self.walker, self.ports, self.crowd]
    }
}

/// The kinds made so far, by deck-table text: each deck's tables are made
/// and kept once per process, however often it is instantiated.
static MADE: Mutex<Vec<(String, BridgeKinds)>> = Mutex::new(Vec::new());

/// The FMUs of the deck-file `text` (`source` names it in messages).
pub fn kinds_of(text: String, source: &str) -> Result<BridgeKinds, String> {
    let mut made = MADE.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((_, kinds)) = made.iter().find(|(t, _)| *t == text) {
        return Ok(*kinds);
    }
    let deck: &'static BridgeDeck = Box::leak(Box::new(BridgeDeck::parse(text, source)?));
    let kinds = BridgeKinds {
        walker: walker::kind(deck),
        ports: ports::kind(deck),
        crowd: crowd::kind(deck),
    };
    made.push((deck.text.clone(), kinds));
    Ok(kinds)
}

/// The FMUs of the deck file at `path`.
pub fn kinds_of_file(path: &Path) -> Result<BridgeKinds, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("{}: cannot read the deck file: {e}", path.display()))?;
    kinds_of(text, &path.display().to_string())
}

/// The FMUs the deck table in the resources directory `dir` defines (what
/// `fmi2Instantiate` looks for when the GUID is none of the library's
/// own models).
pub fn kinds_in_resources(dir: &Path) -> Result<Vec<&'static ModelKind>, String> {
    let path = dir.join(DECK_RESOURCE);
    let text = std::fs::read_to_string(&path).map_err(|e| {
        format!(
            "cannot read the deck table {}: {e} (an FMU of a deck file reads its deck there)",
            path.display()
        )
    })?;
    Ok(kinds_of(text, &path.display().to_string())?.all().to_vec())
}

/// `DefaultExperiment` of a deck's FMUs: one crossing of the default gait
/// over the deck's length.
fn crossing_experiment(length: f64) -> String {
    let walker = super::rows::WalkerValues::default();
    let mean_speed = walker.gait.step_length / walker.gait.step_period();
    let distance = length - walker.setup.start_position;
    let stop = walker.setup.start_time + (distance / mean_speed).ceil() + 2.0;
    crate::fmi::description::experiment_attributes(stop)
}

/// `resources/README.txt` of a deck's FMUs.
fn resources_readme(deck: &BridgeDeck, name: &str) -> String {
    format!(
        "{name} {}\n\n\
         {DECK_RESOURCE} is the deck table of {}: {} modes, read by fmi2Instantiate.\n\
         Its text is part of the FMU's GUID: an edited table is refused. To change\n\
         the deck, edit the deck file and package the FMU again (docs/bridge-fmu.md).\n",
        env!("CARGO_PKG_VERSION"),
        deck.name(),
        deck.mode_count()
    )
}

/// A text kept for the process lifetime (each deck's tables are made once).
fn leak(text: String) -> &'static str {
    Box::leak(text.into_boxed_str())
}

/// The model `<deck name><suffix>` of `deck` with physics `P`: its table
/// and texts (`about` gets the model's name), the deck table in its
/// resources; kept for the process lifetime.
fn leak_kind<P: Physics>(
    deck: &'static BridgeDeck,
    suffix: &str,
    table: Table<P::Config, P::Outputs>,
    about: impl FnOnce(&str) -> About,
) -> &'static ModelKind {
    let name = leak(format!("{}{suffix}", deck.name()));
    let parts = Parts::<P> {
        name,
        about: about(name),
        table: Box::leak(Box::new(table)),
    };
    ModelKind::leak(parts, vec![(DECK_RESOURCE.to_owned(), deck.text.clone())])
}

#[cfg(test)]
mod tests {
    use super::own_model_among;

    /// Each of the three FMUs of a deck is checked against the library's.
    #[test]
    fn a_deck_name_whose_fmus_clash_with_the_librarys_is_found() {
        let own = ["Foo", "BarDeck", "BazCrowd"];
        assert_eq!(own_model_among("Foo", own), Some("Foo"));
        assert_eq!(own_model_among("Bar", own), Some("BarDeck"));
        assert_eq!(own_model_among("Baz", own), Some("BazCrowd"));
        assert_eq!(own_model_among("Qux", own), None);
        assert_eq!(own_model_among("BazC", own), None);
    }
}
