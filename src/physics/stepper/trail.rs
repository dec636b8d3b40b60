//! The jumps' part of the state at a fixed grid of instants inside the last
//! step ([`Stepper::acceleration_at`]), carried from one instant to the
//! next instead of evaluated afresh at each.
//!
//! The sum of the jumps' responses obeys eq. (12) per mode with the sum of
//! the jumps' loads as its load, from rest at the step's start. From grid
//! instant `a` to the next, `b`, it is therefore the free propagator over
//! `b - a` applied to its value at `a`, plus the response from rest over
//! `[a, b]` to the loads of the jumps already under way (one polynomial
//! there, the sum of their interpolants, collocated at the nodes of the
//! highest degree among them), plus the response at `b` of each jump that
//! starts inside `(a, b)`. Each interval costs one series for every jump
//! under way, where evaluating each jump's response afresh at every instant
//! costs one per jump. The intermediate instants are the grid's own (`i dt`
//! from `t = 0`), so the values depend only on the step and the grid, also
//! after a restore.

use super::Stepper;

/// The jumps' part of the state at the last grid instant reached in the
/// dense step it was carried for.
#[derive(Clone, Debug, Default)]
pub(super) struct JumpTrail {
    /// The dense step (start, width) and grid interval it was carried for;
    /// none if `None`.
    carried_for: Option<(f64, f64, f64)>,
    /// The last instant reached.
    time: f64,
    /// The sum of the jumps' responses at `time`: `eta` then `eta'`.
    state: Vec<f64>,
    // Work space.
    loads: Vec<f64>,
    response: Vec<f64>,
    restricted: Vec<f64>,
}

impl JumpTrail {
    /// The dense step changed (a new step, a restore).
    pub(super) fn forget(&mut self) {
        self.carried_for = None;
    }
}

impl Stepper {
    /// Adds to `y` the jumps' part of the state at grid instant `t` (a
    /// multiple of `interval`) inside the last step, carried on from the
    /// last instant reached, or from the step's start through every grid
    /// instant before `t`.
    pub(super) fn add_trailed_jump_states(&mut self, t: f64, interval: f64, y: &mut [f64]) {
        let dim = y.len();
        let key = Some((self.dense.start, self.dense.width, interval));
        let mut trail = std::mem::take(&mut self.trail);
        if trail.carried_for != key || t < trail.time {
            trail.carried_for = key;
            trail.time = self.dense.start;
            trail.state.clear();
            trail.state.resize(dim, 0.0);
        }
        // Every grid instant after the last one reached, up to `t`.
        let mut index = (trail.time / interval).floor().max(0.0) as u64;
        while trail.time < t {
            let mut next = index as f64 * interval;
            index += 1;
            if next <= trail.time {
                continue;
            }
            if next > t {
                next = t;
            }
            self.carry(&mut trail, next);
        }
        for (value, jump) in y.iter_mut().zip(&trail.state) {
            *value += jump;
        }
        self.trail = trail;
    }

    /// Carries `trail` from its instant on to `next`.
    fn carry(&self, trail: &mut JumpTrail, next: f64) {
        let (a, n) = (trail.time, self.oscillators.len());
        let width = next - a;
        let state = &mut trail.state;
        for (k, oscillator) in self.oscillators.iter().enumerate() {
            let e = oscillator.free_propagator(width);
            let (eta, rate) = (state[k], state[n + k]);
            state[k] = e[0] * eta + e[1] * rate;
            state[n + k] = e[2] * eta + e[3] * rate;
        }
        let under_way = || self.dense.switched.iter().filter(|s| s.time <= a);
        if let Some(level) = under_way().map(|s| s.level).max() {
            let nodes = &self.levels[level];
            let count = nodes.theta.len();
            trail.loads.clear();
            trail.loads.resize(count * n, 0.0);
            for (m, value) in trail.loads.chunks_exact_mut(n).enumerate() {
                let s = if m + 1 == count {
                    next
                } else {
                    a + nodes.theta[m] * width
                };
                for switched in under_way() {
                    self.add_jump_load(switched, s, value);
                }
            }
            trail.response.resize(2 * n, 0.0);
            let series = &self.end_responses[level];
            series.response(&self.oscillators, width, &trail.loads, &mut trail.response);
            for (total, part) in state.iter_mut().zip(&trail.response) {
                *total += part;
            }
        }
        trail.response.resize(2 * n, 0.0);
        for switched in (self.dense.switched.iter()).filter(|s| a < s.time && s.time < next) {
            let work = (&mut trail.restricted, &mut trail.response[..]);
            self.add_jump_response(switched, next, work, state);
        }
        trail.time = next;
    }
}
