//! The stepper's complete state, bit-exact, for FMU states and restore.

use super::{jumps::SwitchedLoad, Stepper, DEGREES, LEVELS};
use crate::codec::{Reader, Writer};
use crate::physics::error::StateError;
use crate::physics::integrator::Statistics;

/// Jumps a saved dense step may hold: far more than a step of the largest
/// crowd meets (a foot change every few microseconds).
const MAX_SAVED_JUMPS: u64 = 10_000_000;

impl Stepper {
    /// Appends the complete state, bit-exact.
    pub fn write(&self, w: &mut Writer) {
        w.f64(self.node_time);
        for &proposal in &self.proposals {
            w.f64(proposal);
        }
        w.f64(self.last_width);
        w.f64s(&self.node);
        w.bool(self.load_valid);
        w.f64s(&self.load);
        w.bool(self.dense_valid);
        if self.dense_valid {
            w.u64(DEGREES[self.dense.level] as u64);
            w.bool(self.dense.whole_state);
            w.f64(self.dense.start);
            w.f64(self.dense.width);
            w.f64s(&self.dense.states);
            w.f64s(&self.dense.loads);
            w.u64(self.dense.switched.len() as u64);
            for switched in &self.dense.switched {
                w.f64(switched.time);
                w.f64(switched.width);
                w.u64(DEGREES[switched.level] as u64);
                w.f64(switched.error);
                w.f64s(&switched.loads);
            }
        }
        w.f64s(&self.peaks);
        w.u64(self.statistics.accepted_steps);
        w.u64(self.statistics.rejected_steps);
        w.u64(self.statistics.rhs_evaluations);
        for &steps in &self.statistics.steps_by_degree {
            w.u64(steps);
        }
    }

    /// Reads what [`Stepper::write`] wrote for a stepper of the same
    /// modes; on error `self` is unchanged.
    pub fn read(&mut self, r: &mut Reader<'_>) -> Result<(), StateError> {
        let mut next = self.clone();
        next.trail.forget();
        next.node_time = r.f64("node time")?;
        for proposal in &mut next.proposals {
            *proposal = r.f64("step size")?;
        }
        next.last_width = r.f64("last step size")?;
        r.f64s_into(&mut next.node, "node")?;
        next.load_valid = r.bool("load")?;
        r.f64s_into(&mut next.load, "load")?;
        next.dense_valid = r.bool("dense output")?;
        if next.dense_valid {
            let degree = r.u64("dense degree")?;
            next.dense.level = DEGREES
                .iter()
                .position(|&p| p as u64 == degree)
                .ok_or(StateError::Invalid("dense output degree"))?;
            next.dense.whole_state = r.bool("dense output kind")?;
            next.dense.start = r.f64("dense start")?;
            next.dense.width = r.f64("dense width")?;
            next.dense
                .states
                .resize((degree as usize + 1) * self.node.len(), 0.0);
            r.f64s_into(&mut next.dense.states, "dense output")?;
            next.dense
                .loads
                .resize((degree as usize + 1) * self.load.len(), 0.0);
            r.f64s_into(&mut next.dense.loads, "dense loads")?;
            let jumps = r.u64("jumps")?;
            if jumps > MAX_SAVED_JUMPS {
                return Err(StateError::Invalid("jumps"));
            }
            next.dense.switched.clear();
            for _ in 0..jumps {
                let time = r.f64("jump time")?;
                let width = r.f64("jump width")?;
                let degree = r.u64("jump degree")?;
                let level = (DEGREES.iter().position(|&p| p as u64 == degree))
                    .ok_or(StateError::Invalid("jump degree"))?;
                let mut switched = SwitchedLoad {
                    time,
                    width,
                    level,
                    error: r.f64("jump error")?,
                    loads: vec![0.0; (degree as usize + 1) * self.load.len()],
                };
                r.f64s_into(&mut switched.loads, "jump loads")?;
                next.dense.switched.push(switched);
            }
        }
        r.f64s_into(&mut next.peaks, "peaks")?;
        next.statistics = Statistics {
            accepted_steps: r.u64("accepted steps")?,
            rejected_steps: r.u64("rejected steps")?,
            rhs_evaluations: r.u64("evaluations")?,
            steps_by_degree: [0; LEVELS],
        };
        for steps in &mut next.statistics.steps_by_degree {
            *steps = r.u64("steps by degree")?;
        }
        let finite = |values: &[f64]| values.iter().all(|v| v.is_finite());
        if !(next.node_time.is_finite() && next.node_time >= 0.0) {
            return Err(StateError::Invalid("time"));
        }
        let width_ok = |w: f64| w.is_finite() && w >= 0.0;
        if !(next.proposals.iter().all(|&w| width_ok(w)) && width_ok(next.last_width)) {
            return Err(StateError::Invalid("step size"));
        }
        if !(finite(&next.node) && finite(&next.load) && finite(&next.peaks)) {
            return Err(StateError::Invalid("modal state"));
        }
        let jump_ok = |s: &SwitchedLoad| {
            s.time > next.dense.start
                && s.time < next.node_time
                && s.width > 0.0
                && (s.time + s.width - next.node_time).abs() <= 1e-9 * next.node_time.max(1.0)
                && finite(&s.loads)
        };
        if next.dense_valid
            && !(next.dense.start.is_finite()
                && next.dense.width > 0.0
                && next.dense.start <= next.node_time
                && finite(&next.dense.states)
                && finite(&next.dense.loads)
                && next.dense.switched.iter().all(jump_ok))
        {
            return Err(StateError::Invalid("dense output"));
        }
        *self = next;
        Ok(())
    }
}
