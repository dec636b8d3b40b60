//! [`ModelKind`]: the static side of a model (its name, description,
//! GUID and how to make an instance), and the [`Registry`] of the models
//! one shared library offers.

use super::fmu::Fmu;
use super::model::FmuModel;
use super::physics::{About, Physics};
use super::variable::{Causality, ValueType, Variable};
use crate::fmi::codec::Reader;
use crate::fmi::description::{self, Spec};
use std::fmt::Debug;
use std::sync::OnceLock;

/// A model with its entry in the registry.
pub trait Registered: Physics {
    /// `ModelKind::of::<Self>()`, kept in a static.
    fn kind() -> &'static ModelKind;
}

/// One model of the library: its static description and how to make it.
pub struct ModelKind {
    /// `modelName` and `modelIdentifier`.
    pub name: &'static str,
    /// The complete `modelDescription.xml`.
    pub model_description: fn() -> String,
    /// `documentation/index.html`.
    pub documentation: fn() -> String,
    /// `resources/README.txt`.
    pub resources_readme: fn() -> String,
    /// The model at its start values.
    pub create: fn() -> Result<Box<dyn FmuModel>, String>,
    /// Reads what [`FmuModel::write`] wrote.
    pub read: fn(&mut Reader<'_>) -> Result<Box<dyn FmuModel>, String>,
    /// The variables, in value-reference order.
    pub variables: fn() -> &'static [Variable],
    /// The description filled with a GUID.
    describe: fn(&str) -> String,
    guid: OnceLock<String>,
}

impl Debug for ModelKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ModelKind")
            .field("name", &self.name)
            .finish_non_exhaustive()
    }
}

fn spec_of<P: Physics>(about: &About) -> Spec<'_> {
    let table = P::table();
    let derivative_orders = table.derivative_orders(P::OUTPUT_RATE_ORDER);
    // The capability flag is FMU-wide: the order every Real output honours.
    let max_output_derivative_order = table
        .variables()
        .iter()
        .zip(&derivative_orders)
        .filter(|(v, _)| v.causality == Causality::Output && v.value_type == ValueType::Real)
        .map(|(_, &order)| order)
        .min()
        .unwrap_or(0);
    Spec {
        name: P::NAME,
        description: about.description,
        can_interpolate_inputs: P::INTERPOLATES_INPUTS,
        max_output_derivative_order,
        default_experiment: &about.default_experiment,
        variables: table.variables(),
        dependencies: table.dependencies(),
        derivative_orders,
    }
}

fn describe<P: Physics>(guid: &str) -> String {
    description::fill(&spec_of::<P>(&P::about()), guid)
}

/// The description filled with its GUID (computed here, so that a model
/// needs no static of its own to be described).
fn model_description<P: Physics>() -> String {
    describe::<P>(&description::guid_of_description(&describe::<P>("")))
}

fn documentation<P: Physics>() -> String {
    let about = P::about();
    description::documentation(&spec_of::<P>(&about), &about.title, &about.documentation)
}

fn resources_readme<P: Physics>() -> String {
    P::about().resources_readme
}

fn create<P: Physics>() -> Result<Box<dyn FmuModel>, String> {
    Ok(Box::new(Fmu::<P>::new()?))
}

fn read<P: Physics>(input: &mut Reader<'_>) -> Result<Box<dyn FmuModel>, String> {
    Ok(Box::new(Fmu::<P>::read(input)?))
}

fn variables<P: Physics>() -> &'static [Variable] {
    P::table().variables()
}

impl ModelKind {
    /// The model with physics `P`.
    pub const fn of<P: Physics>() -> Self {
        Self {
            name: P::NAME,
            model_description: model_description::<P>,
            documentation: documentation::<P>,
            resources_readme: resources_readme::<P>,
            create: create::<P>,
            read: read::<P>,
            variables: variables::<P>,
            describe: describe::<P>,
            guid: OnceLock::new(),
        }
    }

    /// The GUID: the hash of the description filled with an empty GUID
    /// (computed once).
    pub fn guid(&self) -> &str {
        self.guid
            .get_or_init(|| description::guid_of_description(&(self.describe)("")))
    }

    /// The variable with value reference `vr`.
    pub fn variable(&self, vr: u32) -> Option<&'static Variable> {
        (self.variables)().get(vr as usize)
    }
}

/// The models one shared library offers, found by GUID or name.
#[derive(Debug)]
pub struct Registry {
    models: &'static [&'static ModelKind],
}

impl Registry {
    pub const fn new(models: &'static [&'static ModelKind]) -> Self {
        Self { models }
    }

    pub fn models(&self) -> &'static [&'static ModelKind] {
        self.models
    }

    /// The model whose GUID is `guid`.
    pub fn by_guid(&self, guid: &str) -> Option<&'static ModelKind> {
        self.models.iter().copied().find(|kind| kind.guid() == guid)
    }

    /// The model called `name`.
    pub fn by_name(&self, name: &str) -> Option<&'static ModelKind> {
        self.models.iter().copied().find(|kind| kind.name == name)
    }
}
