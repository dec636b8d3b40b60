//! The stepper's jumps of the load inside a step ([`super::Forcing::jumps`]):
//! each one's change of the load interpolated from its instant to the step's
//! end at its own degree, and its response from rest added to the end state,
//! the dense output and `eta''` inside the step.

use super::{Forcing, Stepper, ABSOLUTE_ERROR_FLOOR, DEGREE, DEGREES};
use crate::physics::error::SimError;

/// The error norm at which a jump's interpolant is taken at the lowest
/// degree that reaches it, leaving room for the step's own.
const JUMP_ERROR: f64 = 0.25;

/// A jump of the load inside a step ([`Forcing::jumps`]): its change of
/// `u` at the Chebyshev-Lobatto nodes of `[time, time + width]`, the rest of
/// the step, at the lowest degree that resolves it (its own). Its response
/// from rest at `time` adds to the state from the rest of the step's load.
#[derive(Clone, Debug, Default, PartialEq)]
pub(super) struct SwitchedLoad {
    pub(super) time: f64,
    pub(super) width: f64,
    /// Index into [`DEGREES`].
    pub(super) level: usize,
    /// Node-major, one value per mode.
    pub(super) loads: Vec<f64>,
    /// The error norm of its interpolant.
    pub(super) error: f64,
}

impl Stepper {
    /// The jumps of the load before `end`, each from its instant to `end`
    /// at the nodes of the lowest degree whose interpolant meets the
    /// tolerance (the highest if none does: its error then rejects the
    /// step), and the sum of their responses at `end`.
    pub(super) fn switch_loads<F: Forcing>(
        &mut self,
        forcing: &mut F,
        end: f64,
    ) -> Result<(), SimError> {
        let n = self.oscillators.len();
        self.switched_count = 0;
        self.switched_end.fill(0.0);
        let mut response = vec![0.0; 2 * n];
        let floor = self.tolerance * ABSOLUTE_ERROR_FLOOR;
        let (node, peaks, tolerance) = (&self.node, &self.peaks, self.tolerance);
        let scale = |j: usize| floor + tolerance * node[j].abs().max(peaks[j]);
        let mut tails = vec![(0.0, 0.0); n];
        for jump in 0..forcing.jumps().len() {
            let time = forcing.jumps()[jump];
            if time >= end {
                break;
            }
            debug_assert!(time > self.node_time && !forcing.depends_on_state());
            if self.switched.len() == jump {
                self.switched.push(SwitchedLoad::default());
            }
            let switched = &mut self.switched[jump];
            switched.time = time;
            switched.width = end - time;
            for (level, (nodes, &p)) in self.levels.iter().zip(&DEGREES).enumerate() {
                let count = nodes.theta.len();
                switched.loads.resize(count * n, 0.0);
                // The nodes of the degree below are every other one of this
                // degree's, at the same instants: move their loads there.
                if level > 0 {
                    for i in (1..=count / 2).rev() {
                        switched.loads.copy_within(i * n..(i + 1) * n, 2 * i * n);
                    }
                }
                let (first, stride) = if level == 0 { (0, 1) } else { (1, 2) };
                let fresh = nodes.theta.iter().enumerate().skip(first);
                for (m, &theta) in fresh.step_by(stride) {
                    let t = if m + 1 == count {
                        end
                    } else {
                        time + theta * switched.width
                    };
                    forcing.jump_load(jump, t, &mut switched.loads[m * n..(m + 1) * n])?;
                }
                // As the step's load error (see `errors`), over its own width.
                nodes.tails_and_rates(&switched.loads, n, 1, &mut tails);
                let reach = switched.width / (2.0 * p as f64);
                switched.level = level;
                switched.error = (tails.iter().enumerate())
                    .map(|(k, &(tail, _))| {
                        (tail * reach * reach / scale(k)).max(tail * reach / scale(n + k))
                    })
                    .fold(0.0, f64::max);
                if switched.error <= JUMP_ERROR {
                    break;
                }
            }
            let level = switched.level;
            let (width, loads) = (switched.width, &switched.loads);
            let end_response = &self.end_responses[level];
            end_response.response(&self.oscillators, width, loads, &mut response);
            for (total, value) in self.switched_end.iter_mut().zip(&response) {
                *total += value;
            }
            self.switched_count = jump + 1;
        }
        Ok(())
    }

    /// Adds to `y` the responses at `t` of the last step's jumps before it.
    pub(super) fn add_jump_states(&self, t: f64, y: &mut [f64]) {
        // Work space only once a jump is under way: most reads meet none.
        let (mut response, mut restricted) = (Vec::new(), Vec::new());
        for switched in self.dense.switched.iter().filter(|s| s.time < t) {
            response.resize(y.len(), 0.0);
            self.add_jump_response(switched, t, (&mut restricted, &mut response), y);
        }
    }

    /// Adds to `y` the response of `switched` at `t` (at or after its
    /// instant), from rest there; `work` is work space.
    pub(super) fn add_jump_response(
        &self,
        switched: &SwitchedLoad,
        t: f64,
        work: (&mut Vec<f64>, &mut [f64]),
        y: &mut [f64],
    ) {
        let (restricted, response) = work;
        let series = &self.end_responses[switched.level];
        let elapsed = (t - switched.time).min(switched.width);
        let interval = (switched.width, &switched.loads[..]);
        series.response_at(&self.oscillators, interval, elapsed, restricted, response);
        for (value, jump) in y.iter_mut().zip(response.iter()) {
            *value += jump;
        }
    }

    /// Adds to `eta_ddot` the changes of the load at `t` of the last
    /// step's jumps at or before it.
    pub(super) fn add_jump_loads(&self, t: f64, eta_ddot: &mut [f64]) {
        for switched in self.dense.switched.iter().filter(|s| s.time <= t) {
            self.add_jump_load(switched, t, eta_ddot);
        }
    }

    /// Adds to `u` the change of the load of `switched` at `t` (at or after
    /// its instant; held at its end value past it).
    pub(super) fn add_jump_load(&self, switched: &SwitchedLoad, t: f64, u: &mut [f64]) {
        let n = u.len();
        let mut basis = [0.0; DEGREE + 1];
        let nodes = &self.levels[switched.level];
        let basis = &mut basis[..nodes.theta.len()];
        nodes.basis_at(((t - switched.time) / switched.width).min(1.0), basis);
        for (l, loads) in basis.iter().zip(switched.loads.chunks_exact(n)) {
            for (value, load) in u.iter_mut().zip(loads) {
                *value += l * load;
            }
        }
    }
}
