//! The public face of the physics core for one walker on one modal deck,
//! advanced in time by a co-simulation master: the [`Engine`] with one
//! internal walker and no ports. The FMI layer is a shell around this type.

use crate::physics::deck::ModalDeck;
use crate::physics::derivatives::walker_derivatives;
use crate::physics::engine::{Engine, ModalSampler};
use crate::physics::error::{ParamError, SimError, StateError};
use crate::physics::gait::Gait;
pub use crate::physics::integrator::{SolverOptions, Statistics};
use crate::physics::outputs::{walker_marks, walker_outputs};
pub use crate::physics::outputs::{Marks, Outputs};
use crate::physics::walker::Step;
use crate::physics::walker::WalkerOnDeck;
pub use crate::physics::walker::WalkerSetup;

/// One walker on one modal deck (eqs. 6-14), advanced by [`Simulation::advance_to`].
///
/// The integrator's steps never cross a break (the walker's start, a foot
/// change, or the COM footprint crossing a kink of the mode shapes such as a
/// deck end) but may reach past the requested time; the state there comes
/// from the step's dense output. The internal steps therefore do not depend
/// on the communication grid, unless the mass changes (the integration then
/// restarts at the current time).
#[derive(Clone, Debug)]
pub struct Simulation {
    engine: Engine,
}

/// Leading bytes of a serialized state: model tag and format version.
const STATE_TAG: &[u8; 8] = b"HSIWLK02";

impl Simulation {
    /// A deck at rest at `t = 0` with the walker due to start at `setup.start_time`.
    pub fn new(
        deck: ModalDeck,
        setup: WalkerSetup,
        gait: Gait,
        mass: f64,
        options: SolverOptions,
    ) -> Result<Self, ParamError> {
        let walker = WalkerOnDeck::new(setup, gait, mass)?;
        Ok(Self {
            engine: Engine::new(deck, vec![walker], 0, options)?,
        })
    }

    pub fn deck(&self) -> &ModalDeck {
        self.engine.deck()
    }

    pub fn setup(&self) -> WalkerSetup {
        self.engine.walkers()[0].setup
    }

    pub fn options(&self) -> SolverOptions {
        self.engine.options()
    }

    pub fn time(&self) -> f64 {
        self.engine.time()
    }

    pub fn mass(&self) -> f64 {
        self.engine.walkers()[0].mass
    }

    /// The gait most recently requested (it may still wait for the next foot change).
    pub fn gait(&self) -> Gait {
        self.engine.walkers()[0].walker.requested_gait()
    }

    /// The gait of the step under way at the current time.
    pub fn active_step(&self) -> Step {
        self.engine.walker_now(0).current_step()
    }

    pub fn statistics(&self) -> Statistics {
        self.engine.statistics()
    }

    /// A new mass acts from the current instant on.
    pub fn set_mass(&mut self, mass: f64) -> Result<(), ParamError> {
        self.engine.set_mass(0, mass)
    }

    /// A new gait acts from the next foot change (MODEL.md, "Inputs that
    /// change during a run"); before the start it is the first step's gait.
    /// A value that is not a gait is refused and the old gait stays.
    pub fn set_gait(&mut self, gait: Gait) -> Result<(), ParamError> {
        self.engine.set_gait(0, gait)
    }

    /// Advances the coupled state to `t_end >= time()`.
    pub fn advance_to(&mut self, t_end: f64) -> Result<(), SimError> {
        self.engine.advance_to(t_end)
    }

    /// [`Simulation::advance_to`], sampling `eta''` on the way
    /// ([`Engine::advance_sampling`]).
    pub fn advance_sampling(
        &mut self,
        t_end: f64,
        sampler: &mut impl ModalSampler,
    ) -> Result<(), SimError> {
        self.engine.advance_sampling(t_end, sampler)
    }

    /// The outputs at `time()`.
    pub fn outputs(&self) -> Outputs {
        walker_outputs(&self.engine, &self.engine.instant(), 0)
    }

    /// The discrete fields of [`Simulation::outputs`] at `time()`, without
    /// the deck's state or the contact.
    pub fn marks(&self) -> Marks {
        walker_marks(&self.engine, 0)
    }

    /// First and second time derivatives of every `f64` field of
    /// [`Outputs`] at `time()`, within the phase that starts at `time()`
    /// (right-sided at a foot change or other break); discrete fields are
    /// copied. Exact where the outputs hold them, otherwise central
    /// differences along the exact local trajectory, accurate to about
    /// `1e-9` (first) and `1e-7` (second) relative to the output's scale
    /// over the motion's time scale; see [`crate::physics::derivatives`].
    pub fn output_derivatives(&self) -> [Outputs; 2] {
        walker_derivatives(&self.engine, 0)
    }

    /// Appends the complete dynamic state (everything but deck, setup and
    /// options) to `out`, bit-exact.
    pub fn write_state(&self, out: &mut Vec<u8>) {
        self.engine.write_state(STATE_TAG, out);
    }

    /// The dynamic state as bytes (see [`Simulation::write_state`]).
    pub fn state_bytes(&self) -> Vec<u8> {
        self.engine.state_bytes(STATE_TAG)
    }

    /// Restores a state written by [`Simulation::write_state`] for the same
    /// deck and setup. On error nothing changes.
    pub fn read_state(&mut self, bytes: &[u8]) -> Result<(), StateError> {
        self.engine.read_state(STATE_TAG, bytes)
    }

    /// The engine behind this face.
    pub fn engine(&self) -> &Engine {
        &self.engine
    }
}
