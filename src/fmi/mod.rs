//! The FMI 2.0 co-simulation interface of the walker model.
//!
//! The split follows the Modelica Reference FMUs: the model part
//! ([`variables`], [`model`]) knows the variables and the physics; the shared
//! glue ([`state`], [`instance`], [`logging`], [`codec`], [`exports`]) knows
//! the FMI state machine, logging, FMU states and the C functions; the
//! packaging part ([`description`], [`package`]) writes the model
//! description, the documentation and the `.fmu` archive from the same
//! variable table.

pub mod behaviour;
pub mod binaries;
pub mod codec;
pub mod coupling;
pub mod description;
pub mod exports;
pub mod instance;
pub mod logging;
pub mod model;
pub mod package;
pub mod state;
pub mod variables;
pub mod walker;

pub use exports::*;
