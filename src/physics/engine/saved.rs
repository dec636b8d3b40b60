//! The engine's dynamic state as bytes (`fmi2GetFMUstate` and its
//! serialization sit on these): written bit-exact, read back only whole and
//! consistent, so that a refused state changes nothing.

use super::{Crossings, Engine};
use crate::codec::{Reader, Writer};
use crate::physics::error::StateError;
use crate::physics::frozen::FrozenLoad;
use crate::physics::walker::validate_mass;
use crate::physics::walker_breaks::lags_off_the_deck;

impl Engine {
    /// Appends the complete dynamic state (everything but deck and
    /// options), bit-exact, after `tag`.
    pub fn write_state(&self, tag: &[u8; 8], out: &mut Vec<u8>) {
        let mut w = Writer::append_to(out);
        w.raw(tag);
        w.u64(self.coefficients.len() as u64);
        for on_deck in &self.walkers {
            w.f64(on_deck.mass);
            on_deck.walker.write(&mut w);
        }
        self.ports.write(&mut w);
        w.f64(self.time);
        self.stepper.write(&mut w);
        *out = w.into_bytes();
    }

    /// The dynamic state as bytes (see [`Engine::write_state`]).
    pub fn state_bytes(&self, tag: &[u8; 8]) -> Vec<u8> {
        let mut out = Vec::new();
        self.write_state(tag, &mut out);
        out
    }

    /// Restores a state written by [`Engine::write_state`] with the same
    /// `tag` for the same deck, walker and port count. On error nothing changes.
    pub fn read_state(&mut self, tag: &[u8; 8], bytes: &[u8]) -> Result<(), StateError> {
        let mut r = Reader::new(bytes);
        if r.take(tag.len(), "tag")? != tag {
            return Err(StateError::WrongFormat);
        }
        let n = self.coefficients.len();
        let found = r.u64("mode count")?;
        if found != n as u64 {
            return Err(StateError::ModeCountMismatch {
                expected: n,
                found: usize::try_from(found).unwrap_or(usize::MAX),
            });
        }
        let mut walkers = self.walkers.clone();
        let mut schedules = Vec::with_capacity(walkers.len());
        for on_deck in &mut walkers {
            on_deck.mass = r.f64("walker mass")?;
            if validate_mass(on_deck.mass).is_err() {
                return Err(StateError::Invalid("walker mass"));
            }
            schedules.push(on_deck.walker.read(&mut r, f64::NEG_INFINITY)?);
        }
        let ports = self.ports.read(&mut r)?;
        let time = r.f64("time")?;
        let mut stepper = self.stepper.clone();
        stepper.read(&mut r)?;
        r.finish()?;
        let node_time = stepper.node_time();
        if !(time.is_finite()
            && time >= 0.0
            && time >= ports.load_time()
            && stepper.can_report(time))
        {
            return Err(StateError::Invalid("time"));
        }
        for ((on_deck, schedule), frame) in walkers.iter_mut().zip(schedules).zip(&self.frames) {
            // A walker moving freely may lag by the jumps of the last step
            // too: its schedule stands as at the step's start.
            let stands_at = if on_deck.moves_freely() {
                stepper.step_start()
            } else {
                node_time
            };
            if !lags_off_the_deck(frame, &self.deck, &schedule, stands_at) {
                return Err(StateError::Invalid("walker schedule"));
            }
            on_deck.walker = schedule;
        }
        let mut ports = ports;
        ports.update_effective(time, &self.deck, &self.coefficients);
        self.walkers = walkers;
        self.event_breaks.fill(f64::NAN);
        // Every walker's share and crossings are found afresh from the
        // restored schedules.
        self.active.clear();
        self.crossings.fill(Crossings::default());
        // Nor does a node take walkers over from a node frozen before.
        self.frozen.iter_mut().for_each(FrozenLoad::forget);
        self.ports = ports;
        self.time = time;
        self.stepper = stepper;
        Ok(())
    }
}
