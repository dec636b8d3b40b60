//! The human-structure interaction model of the paper, in plain Rust.
//!
//! A walker is a point mass at its centre of mass (COM) that follows a
//! prescribed gait trajectory (section 2.1, eqs. 1-5) deformed with the deck
//! (eq. 6); the gravity and inertia forces of the mass (eq. 9) load the deck
//! at the stance foot; the deck is a set of modes (eqs. 7-8, 12). The coupled
//! equations (eqs. 10-14, and their many-walker form) are integrated by one
//! engine ([`engine`]) whose stepper propagates the deck's modes exactly and
//! collocates the walkers' loads between foot changes ([`stepper`]); [`Simulation`] and [`multi_deck::MultiWalkerDeck`] are its
//! faces, [`external::ExternalWalker`] the walker with the deck outside.

pub mod chebyshev;
pub mod coupled;
pub mod deck;
pub mod derivatives;
pub mod engine;
pub mod error;
pub mod external;
pub mod frozen;
pub mod gait;
pub mod half_sines;
pub mod heading;
pub mod integrator;
pub mod loads;
pub mod modal_response;
pub mod multi_deck;
pub mod outputs;
pub mod ports;
pub mod response_metrics;
pub mod simulation;
pub mod solve;
pub mod standing;
pub mod stepper;
pub mod tabulated;
pub mod walker;
pub mod walker_breaks;
pub mod weighting;

pub use deck::{BeamDeck, ModalDeck, ModalProperties, ModeSample, ModeShapes};
pub use error::{ParamError, SimError, StateError};
pub use gait::{Gait, GaitField};
pub use simulation::{Marks, Outputs, Simulation, SolverOptions, WalkerSetup};
pub use tabulated::{AxisShape, ShapeTableError, TabulatedShapes};
pub use walker::{Direction, StandingPerson};
