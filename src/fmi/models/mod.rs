//! The models this library offers, found by GUID or name. The library is
//! packaged once per model, under each model's identifier
//! (`binaries/<platform>/HsiWalker.so`, `HsiDeck.so`, ...), with that
//! model's description and GUID; `fmi2Instantiate` finds the model by the
//! GUID the importer passes, or for the FMUs of a deck file ([`bridge`])
//! in the deck table of the FMU's resources.

pub mod bridge;
pub mod crowd;
pub mod deck;
pub mod metrics;
pub mod pedestrian;
pub mod rows;
pub mod walker;

use crate::fmi::framework::{ModelKind, Registry, Row};

/// Every model of the library: the monolithic walker first.
static MODELS: [&ModelKind; 4] = [
    &walker::WALKER,
    &deck::DECK,
    &pedestrian::PEDESTRIAN,
    &crowd::CROWD,
];

/// What the library's `fmi2Instantiate` offers: the static models, and
/// those of the deck table in an FMU's resources.
pub static REGISTRY: Registry = Registry::with_resources(&MODELS, bridge::kinds_in_resources);

/// Every model of the library: the monolithic walker first.
pub fn models() -> [&'static ModelKind; 4] {
    MODELS
}

/// The model whose GUID is `guid`.
pub fn by_guid(guid: &str) -> Option<&'static ModelKind> {
    REGISTRY.by_guid(guid)
}

/// The model called `name`.
pub fn by_name(name: &str) -> Option<&'static ModelKind> {
    REGISTRY.by_name(name)
}

/// An integrator work counter.
fn solver_counter<C, O>(
    name: &str,
    what: &str,
    get: impl Fn(&O) -> u64 + Send + Sync + 'static,
) -> Row<C, O> {
    Row::counter(
        name,
        format!("Integrator steps {what} since the start (saturates at 2^31 - 1)"),
        get,
    )
}

/// Messages for a walker's start and foot changes, from (step index,
/// walking) before and after a step.
fn walking_events(before: (u64, bool), after: (u64, bool), time: f64) -> Vec<String> {
    let mut messages = Vec::new();
    if after.1 && !before.1 {
        messages.push(format!("the walker started walking (by t = {time} s)"));
    }
    if after.0 != before.0 {
        messages.push(format!(
            "foot change: step {} under way at t = {time} s",
            after.0
        ));
    }
    messages
}

/// The documentation page of a coupling model between its heading and its
/// variables: what it is, then how to use it (`use_html`).
fn coupling_page(description: &str, use_html: &str) -> String {
    format!(
        "<p>An FMI 2.0 co-simulation FMU (version {}). {}</p>\n{use_html}\n",
        env!("CARGO_PKG_VERSION"),
        crate::fmi::description::escape(description)
    )
}

#[cfg(test)]
mod tests;
