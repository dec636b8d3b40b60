//! The walker's step schedule: foot changes `t_i`, stance foot `r_i`
//! (assumption 5, a jump function of time) and gait changes at foot changes.
//!
//! Steps are laid out in segments of constant gait: step `i` of a segment
//! that starts with step `first` at `(t_s, x_s)` spans
//! `[t_s + (i - first) T, t_s + (i - first + 1) T)` from forward position
//! `x_s + (i - first) b_x`. Computing times by multiplication, not by summing
//! periods, keeps them free of drift over long walks.

use crate::codec::{Reader, Writer};
use crate::physics::error::{ParamError, StateError};
use crate::physics::gait::{advance_in_step, finite, positive, Gait, Reference, StepMotion};

/// Where and when a walker starts, and gravity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WalkerSetup {
    /// `x0`: forward position of the COM at the start (m); may be negative.
    pub start_position: f64,
    /// `t0`: time the walker takes its first step (s). Before it the walker
    /// is not on the structure and the deck vibrates freely.
    pub start_time: f64,
    /// `g` (m/s^2), acting along `-z`.
    pub gravity: f64,
    /// Human-structure interaction on (the paper's model, eqs. 10-14). Off,
    /// the walker follows its reference trajectory on a deck that does not
    /// move it, and loads the deck with `m (g - x_r'')`: the moving-force model.
    pub interaction: bool,
    /// The way the walker heads along the deck (MODEL.md, "Walking towards
    /// -x"): its gait, start position and sides are its own, mirrored onto
    /// the deck by `(x, y) -> (L - x, -y)` when it heads towards `-x`.
    pub direction: Direction,
}

/// Which way a walker heads along the deck's `x` axis.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Direction {
    /// From `x = 0` towards `x = L`: the paper's walker.
    #[default]
    PositiveX,
    /// From `x = L` towards `x = 0`.
    NegativeX,
}

/// A person standing still at a fixed deck point (MODEL.md, "Standing
/// people"): a point mass following the deck there, pure added mass.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StandingPerson {
    /// `(x, y)` of the point on the deck (m), in the deck frame.
    pub position: [f64; 2],
    /// Mass (kg).
    pub mass: f64,
}

impl Default for WalkerSetup {
    fn default() -> Self {
        Self {
            start_position: 0.0,
            start_time: 0.0,
            gravity: 9.81,
            interaction: true,
            direction: Direction::PositiveX,
        }
    }
}

/// A run of steps with one gait.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GaitSegment {
    pub first_step: u64,
    pub start_time: f64,
    pub start_x: f64,
    pub gait: Gait,
}

/// One step `i`: `t in [start_time, end_time)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step {
    pub index: u64,
    pub start_time: f64,
    pub end_time: f64,
    /// Forward COM position `x_i` at the step's start.
    pub start_x: f64,
    pub gait: Gait,
}

impl Step {
    /// `s_i`: `+1` for even steps, `-1` for odd ones; eq. (4) sways to `+y`
    /// during step 0.
    pub fn side(&self) -> f64 {
        if self.index % 2 == 0 {
            1.0
        } else {
            -1.0
        }
    }

    /// `r_i = (x_i + b_x / 2, h_y0 + s_i b_y / 2)`: under the COM's sway side at
    /// mid-step, where the COM is highest (MODEL.md).
    pub fn stance_foot(&self) -> [f64; 2] {
        [
            self.start_x + 0.5 * self.gait.step_length,
            self.gait.lateral_offset + 0.5 * self.side() * self.gait.step_width,
        ]
    }

    /// The step's reference motion, eqs. (3)-(5).
    pub fn motion(&self) -> StepMotion {
        StepMotion::new(&self.gait, self.side(), self.start_time, self.start_x)
    }

    /// Reference kinematics at time `t` of this step.
    pub fn reference(&self, t: f64) -> Reference {
        self.motion().reference(t)
    }

    /// The instant in `(after, end_time)` at which the COM's forward position
    /// reaches `x`, if it does. `x_r` is non-decreasing (validated gait), so
    /// bisection on eq. (3) finds it to the last bit.
    pub fn time_reaching(&self, x: f64, after: f64) -> Option<f64> {
        let distance = x - self.start_x;
        let period = self.end_time - self.start_time;
        let tau_after = after - self.start_time;
        if !(distance > advance_in_step(&self.gait, tau_after)
            && distance < advance_in_step(&self.gait, period))
        {
            return None;
        }
        let (mut low, mut high) = (tau_after, period);
        for _ in 0..200 {
            let mid = 0.5 * (low + high);
            if mid <= low || mid >= high {
                break;
            }
            if advance_in_step(&self.gait, mid) < distance {
                low = mid;
            } else {
                high = mid;
            }
        }
        Some(self.start_time + high)
    }
}

/// Where the walker is in its schedule.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Walker {
    /// `t0`.
    pub start_time: f64,
    /// Whether `t0` has been reached.
    pub started: bool,
    /// The step under way (0 before the start).
    pub step: u64,
    pub segment: GaitSegment,
    /// A gait requested during a step, taken up at the next foot change.
    pub pending_gait: Option<Gait>,
}

impl Walker {
    pub fn new(start_position: f64, start_time: f64, gait: Gait) -> Self {
        Self {
            start_time,
            started: false,
            step: 0,
            segment: GaitSegment {
                first_step: 0,
                start_time,
                start_x: start_position,
                gait,
            },
            pending_gait: None,
        }
    }

    /// The step under way (before the start: the first step).
    pub fn current_step(&self) -> Step {
        let segment = &self.segment;
        let n = (self.step - segment.first_step) as f64;
        let period = segment.gait.step_period();
        Step {
            index: self.step,
            start_time: segment.start_time + n * period,
            end_time: segment.start_time + (n + 1.0) * period,
            start_x: segment.start_x + n * segment.gait.step_length,
            gait: segment.gait,
        }
    }

    /// The walker after the next foot change (or after the start), without
    /// changing this one.
    pub fn after_next_event(&self) -> Walker {
        let mut next = *self;
        next.take_next_event();
        next
    }

    /// Starts walking, or changes feet: step `i + 1` begins where step `i`
    /// ends, with the pending gait if one was requested.
    pub fn take_next_event(&mut self) {
        if !self.started {
            self.started = true;
            return;
        }
        let finished = self.current_step();
        self.step += 1;
        if let Some(gait) = self.pending_gait.take() {
            self.segment = GaitSegment {
                first_step: self.step,
                start_time: finished.end_time,
                start_x: finished.start_x + finished.gait.step_length,
                gait,
            };
        }
    }

    /// Time of the next start or foot change.
    pub fn next_event_time(&self) -> f64 {
        if self.started {
            self.current_step().end_time
        } else {
            self.start_time
        }
    }

    /// A new gait: before the start it replaces the first one; during a step
    /// it waits for the next foot change.
    pub fn request_gait(&mut self, gait: Gait) {
        if !self.started {
            self.segment.gait = gait;
            self.pending_gait = None;
        } else if gait == self.segment.gait {
            self.pending_gait = None;
        } else {
            self.pending_gait = Some(gait);
        }
    }

    /// The gait most recently requested.
    pub fn requested_gait(&self) -> Gait {
        self.pending_gait.unwrap_or(self.segment.gait)
    }

    /// The walker as it stands at `time`: every foot change (or the start)
    /// up to `time` taken, at a foot change the new step. A schedule may lag
    /// behind by several foot changes where the integrator stepped across
    /// them (a walker off the deck, see [`crate::physics::engine`]).
    pub fn at(&self, time: f64) -> Walker {
        let mut walker = *self;
        while time >= walker.next_event_time() {
            let before = walker.next_event_time();
            walker.take_next_event();
            if walker.next_event_time() <= before {
                // A step shorter than the resolution of `time`.
                break;
            }
        }
        walker
    }

    /// Appends the schedule, bit-exact.
    pub fn write(&self, w: &mut Writer) {
        w.bool(self.started);
        w.u64(self.step);
        w.u64(self.segment.first_step);
        w.f64(self.segment.start_time);
        w.f64(self.segment.start_x);
        w.f64s(&self.segment.gait.to_array());
        w.bool(self.pending_gait.is_some());
        if let Some(gait) = &self.pending_gait {
            w.f64s(&gait.to_array());
        }
    }

    /// Reads what [`Walker::write`] wrote, for a walker whose state is
    /// valid at `time`; the start time is this walker's.
    pub fn read(&self, r: &mut Reader<'_>, time: f64) -> Result<Walker, StateError> {
        let mut next = *self;
        next.started = r.bool("walking")?;
        next.step = r.u64("step")?;
        next.segment.first_step = r.u64("segment")?;
        next.segment.start_time = r.f64("segment start")?;
        next.segment.start_x = r.f64("segment position")?;
        next.segment.gait = read_gait(r)?;
        next.pending_gait = if r.bool("pending gait")? {
            Some(read_gait(r)?)
        } else {
            None
        };
        let gaits_valid = next.segment.gait.validate().is_ok()
            && next.pending_gait.is_none_or(|gait| gait.validate().is_ok());
        if !gaits_valid
            || next.step < next.segment.first_step
            || !next.segment.start_time.is_finite()
            || !next.segment.start_x.is_finite()
            || (!next.started && next.step != 0)
            || time > next.next_event_time()
        {
            return Err(StateError::Invalid("walker schedule"));
        }
        Ok(next)
    }
}

/// A walker: its setup, mass and gait schedule.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WalkerOnDeck {
    pub setup: WalkerSetup,
    pub mass: f64,
    pub walker: Walker,
}

impl WalkerOnDeck {
    /// Whether its share of the load depends on no state: the interaction
    /// off, or no mass. Its footprint then plays no part in the load.
    pub fn moves_freely(&self) -> bool {
        !self.setup.interaction || self.mass == 0.0
    }

    /// A walker due to start at `setup.start_time`, after checking every value.
    pub fn new(setup: WalkerSetup, gait: Gait, mass: f64) -> Result<Self, ParamError> {
        gait.validate()?;
        validate_mass(mass)?;
        validate_setup(&setup)?;
        Ok(Self {
            setup,
            mass,
            walker: Walker::new(setup.start_position, setup.start_time, gait),
        })
    }

    /// A walker of a crowd, which may have been walking since before `t = 0`
    /// (`setup.start_time < 0`, finite): a crowd already on the deck at the
    /// start. Its schedule is taken up to `t = 0`; what it did before is not
    /// part of the run (the deck starts from the state it is given then).
    pub fn in_crowd(setup: WalkerSetup, gait: Gait, mass: f64) -> Result<Self, ParamError> {
        finite("walker.start_time", setup.start_time, "s")?;
        let checked = WalkerSetup {
            start_time: setup.start_time.max(0.0),
            ..setup
        };
        let mut walker = Self::new(checked, gait, mass)?;
        if setup.start_time < 0.0 {
            walker.setup = setup;
            walker.walker = Walker::new(setup.start_position, setup.start_time, gait).at(0.0);
        }
        Ok(walker)
    }

    /// A new gait from the next foot change after `time` (before the start:
    /// the first step's gait); true if the foot change at `time` itself was
    /// taken on the way. A value that is not a gait is refused.
    pub fn request_gait(&mut self, time: f64, gait: Gait) -> Result<bool, ParamError> {
        gait.validate()?;
        // At a foot change already reported as the new step, the request is
        // for the step after it.
        let at_event = time >= self.walker.next_event_time();
        if at_event {
            self.walker.take_next_event();
        }
        self.walker.request_gait(gait);
        Ok(at_event)
    }
}

fn read_gait(r: &mut Reader<'_>) -> Result<Gait, StateError> {
    let mut values = [0.0; 8];
    r.f64s_into(&mut values, "gait")?;
    Ok(Gait::from_array(values))
}

/// Refuses a walker mass that is not finite and `>= 0`.
pub fn validate_mass(mass: f64) -> Result<(), ParamError> {
    if mass.is_finite() && mass >= 0.0 {
        Ok(())
    } else {
        Err(ParamError::new("walker.mass", mass, "finite and >= 0 kg"))
    }
}

/// Refuses a start or gravity the schedule cannot work with.
pub fn validate_setup(setup: &WalkerSetup) -> Result<(), ParamError> {
    finite("walker.start_position", setup.start_position, "m")?;
    if !(setup.start_time.is_finite() && setup.start_time >= 0.0) {
        return Err(ParamError::new(
            "walker.start_time",
            setup.start_time,
            "finite and >= 0 s",
        ));
    }
    positive("gravity", setup.gravity, "m/s2")
}
