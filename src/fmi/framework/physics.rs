//! What one FMU model provides to the framework: its table, its physics
//! built from a configuration, stepping, outputs, and the messages for
//! what changed. The framework's [`Fmu`](super::fmu::Fmu) does the rest
//! (storage, checks, FMU states, get/set) the same way for every model.

use super::inputs::Inputs;
use super::table::Table;
use crate::physics::{ParamError, SolverOptions, StateError};
use std::fmt::Debug;

/// The parts of a model's description and documentation that are its own
/// (empty by default).
#[derive(Clone, Debug, Default)]
pub struct About {
    /// The `description` attribute.
    pub description: &'static str,
    /// The `DefaultExperiment` attributes.
    pub default_experiment: String,
    /// The documentation page's title.
    pub title: String,
    /// The documentation page between its heading and the variable table.
    pub documentation: String,
    /// `resources/README.txt`.
    pub resources_readme: String,
}

/// The value storage of the model with physics `P`.
pub type InputsOf<P> = Inputs<<P as Physics>::Config, <P as Physics>::Outputs>;

/// The physics behind one FMU model.
pub trait Physics: Clone + Debug + Send + Sized + 'static {
    /// `modelName` and `modelIdentifier`.
    const NAME: &'static str;
    /// Whether `fmi2SetRealInputDerivatives` is used (`canInterpolateInputs`).
    const INTERPOLATES_INPUTS: bool = false;
    /// Orders [`Physics::output_rates`] provides (0: none).
    const OUTPUT_RATE_ORDER: i32 = 0;
    /// Every parameter and input value.
    type Config: Clone + Debug + PartialEq + Send + Sync + 'static;
    /// Everything the outputs are read from at one instant.
    type Outputs: Clone + Debug + Send + 'static;
    /// See [`Physics::marks`] (`()` for a physics without events).
    type Marks: Debug + Default + Send + 'static;

    fn table() -> &'static Table<Self::Config, Self::Outputs>;
    fn about() -> About {
        About::default()
    }
    /// The physics at `t = 0`, after it has checked every value.
    fn build(config: &Self::Config, options: SolverOptions) -> Result<Self, ParamError>;
    /// Inputs changed while stepping from `old` to `new`: checks and hands
    /// them over; messages for the log. By default accepted as they are
    /// (each value was checked against its range when set), for
    /// [`Physics::prepare_step`] to take.
    fn apply(&mut self, _old: &Self::Config, _new: &Self::Config) -> Result<Vec<String>, String> {
        Ok(Vec::new())
    }
    /// Before a step, when inputs were set since the last one: they act
    /// from the current time.
    fn prepare_step(&mut self, _inputs: &InputsOf<Self>) -> Result<(), String> {
        Ok(())
    }
    /// Messages for the log at the end of initialization, about the
    /// physics as built (e.g. what it drew from the parameters).
    fn initialization_messages(&self) -> Vec<String> {
        Vec::new()
    }
    fn advance_to(&mut self, t: f64) -> Result<(), String>;
    fn time(&self) -> f64;
    fn outputs(&self, inputs: &InputsOf<Self>) -> Self::Outputs;
    /// The `order`-th time derivatives of the outputs, for outputs without
    /// exact derivative rows (up to [`Physics::OUTPUT_RATE_ORDER`]).
    fn output_rates(&self, _inputs: &InputsOf<Self>, _order: i32) -> Option<Self::Outputs> {
        None
    }
    /// What the messages of a step's discrete changes compare
    /// ([`Physics::events`]), taken before and after every step: cheap,
    /// so that the outputs are computed only when read.
    fn marks(&self, _inputs: &InputsOf<Self>) -> Self::Marks {
        Self::Marks::default()
    }
    /// Messages for the discrete changes of one step.
    fn events(_before: &Self::Marks, _after: &Self::Marks, _time: f64) -> Vec<String> {
        Vec::new()
    }
    /// The dynamic state as places of Reals, for the default codec: a
    /// physics whose state is a few Reals lists them here instead of
    /// writing [`Physics::write_state`] and [`Physics::read_state`].
    fn plain_state(&mut self) -> Vec<&mut f64> {
        Vec::new()
    }
    /// Appends the dynamic state (by default the Reals of
    /// [`Physics::plain_state`]).
    fn write_state(&self, out: &mut Vec<u8>) {
        let mut copy = self.clone();
        let values: Vec<f64> = copy.plain_state().into_iter().map(|v| *v).collect();
        write_reals(out, &values);
    }
    /// Restores what [`Physics::write_state`] wrote.
    fn read_state(&mut self, bytes: &[u8]) -> Result<(), StateError> {
        let places = self.plain_state();
        let values = read_reals(bytes, places.len())?;
        for (place, value) in places.into_iter().zip(values) {
            *place = value;
        }
        Ok(())
    }
    /// Checks a restored physics against the configuration saved with it.
    fn check_restored(&self, _config: &Self::Config) -> Result<(), String> {
        Ok(())
    }
}

/// Appends `values`, each as 8 little-endian bytes.
fn write_reals(out: &mut Vec<u8>, values: &[f64]) {
    out.extend(values.iter().flat_map(|v| v.to_le_bytes()));
}

/// The `n` finite Reals [`write_reals`] wrote, and nothing else.
fn read_reals(bytes: &[u8], n: usize) -> Result<Vec<f64>, StateError> {
    let needed = 8 * n;
    if bytes.len() < needed {
        return Err(StateError::Truncated {
            needed,
            available: bytes.len(),
        });
    }
    if bytes.len() > needed {
        return Err(StateError::TrailingBytes(bytes.len() - needed));
    }
    let values: Vec<f64> = bytes
        .chunks_exact(8)
        .map(|chunk| f64::from_le_bytes(chunk.try_into().expect("8 bytes")))
        .collect();
    if values.iter().any(|v| !v.is_finite()) {
        return Err(StateError::Invalid("a Real of the state is not finite"));
    }
    Ok(values)
}
