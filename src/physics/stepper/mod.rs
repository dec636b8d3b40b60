//! The engine's integrator: variation of constants over the deck's exact
//! modal oscillators, with the load of each step collocated at its
//! Chebyshev-Lobatto nodes.
//!
//! Eq. (12) written per mode is `eta_k'' + 2 zeta_k omega_k eta_k' +
//! omega_k^2 eta_k = u_k`, where `u = eta'' - q` is everything the walkers
//! and ports add (eq. 14 and "Many walkers" in MODEL.md). The free vibration
//! is propagated exactly ([`crate::physics::modal_response`]), so the deck's
//! own oscillation never limits the step; `u` is smooth between the breaks
//! the caller lands on (foot changes, kinks), and its interpolant through
//! `P + 1` nodes converges geometrically with `P`. Where `u` depends on the
//! state (the interaction terms, of the order of the walkers' mass over the
//! modal mass), the node states and loads are iterated to a fixed point.
//!
//! Jumps: where the load jumps by an amount that does not depend on the
//! state (a foot change of a walker with the interaction off), the step
//! goes on. The jump's change of the load is interpolated at its own nodes
//! from its instant to the step's end, at the lowest degree that meets the
//! tolerance, and its response from rest at its instant is added to the
//! state: at the end by the Taylor series of the kernel
//! ([`crate::physics::modal_response::EndResponse`]), inside the step for
//! the dense output likewise on the part of the interval elapsed.
//!
//! Error control: the two highest Chebyshev coefficients of the load (as
//! the deck response they cause) and of the state (the accuracy of the
//! dense output) against the FMI tolerance times the running peak of each
//! component. Steps divide the distance to the next break evenly and keep
//! their width bit for bit while it fits, so that a constant gait reuses one
//! set of weights for the whole crossing and the results depend only on the
//! state, never on the weight cache.
//!
//! Degree: a step takes 5, 9 or 17 nodes ([`DEGREES`]; each set is every
//! other node of the next). A crowd's foot changes come every few
//! milliseconds, where 5 nodes reach the tolerance; one walker's half foot
//! steps need 17. After a step the error of every degree is known at its
//! width: the lower ones from every other node, the higher ones extrapolated
//! by the decay of the Chebyshev coefficients. Each degree then proposes a
//! width, and the next step takes the degree that reaches the next break
//! with the fewest nodes per second. A step whose error is too large is
//! first raised to the next degree at the same width, keeping its prepared
//! nodes and their loads, and only shortened at the highest.

use crate::physics::chebyshev::LobattoNodes;
use crate::physics::coupled::ModeCoefficients;
use crate::physics::error::SimError;
use crate::physics::integrator::{Statistics, Taken};
use crate::physics::modal_response::{EndResponse, GapRule, Oscillator, WeightCache};
use jumps::SwitchedLoad;
use std::sync::OnceLock;
use trail::JumpTrail;

mod jumps;
mod saved;
mod trail;

/// Degrees of the load's interpolant a step may take, lowest first: nested
/// Chebyshev-Lobatto sets, node `i` of one being node `2 i` of the next.
pub const DEGREES: [usize; 3] = [4, 8, 16];

/// The highest degree. Node `i` of degree `DEGREES[l]` is node
/// `i * DEGREE / DEGREES[l]` of the highest: the index [`Forcing`] sees.
pub const DEGREE: usize = DEGREES[LEVELS - 1];

const LEVELS: usize = DEGREES.len();
const TOP: usize = LEVELS - 1;

/// Largest `omega h` of the fastest mode: the dense output interpolates the
/// state with the same nodes, which resolve about this much phase to
/// rounding at the highest degree.
const MAX_PHASE: f64 = 6.0;

/// Upper bound of a step (s).
const MAX_STEP: f64 = 1.0;

/// Absolute error floor, relative to the tolerance, for components that have
/// not moved yet (m, m/s, rad, rad/s).
const ABSOLUTE_ERROR_FLOOR: f64 = 1e-12;

/// The fixed-point iteration stops when the node states change by less
/// than this fraction of the error scale.
const FIXED_POINT_FRACTION: f64 = 1e-3;

/// Iterations after which a step is retried shorter (the iteration
/// contracts like the added mass ratio times `(omega h)^2`).
const MAX_ITERATIONS: usize = 30;

/// The dense output interpolates the whole state, which spares the free
/// vibration's `sin_cos` and `exp` per mode and output, where its error
/// norm is below this or below the forced part's.
const WHOLE_STATE_ERROR: f64 = 1e-3;

/// Widths this close (relative) to the last one reuse its bits.
const SAME_WIDTH: f64 = 1e-12;

/// Without a break ahead, a step keeps the last width until the proposal
/// exceeds it by this factor.
const GROWTH: f64 = 1.5;

/// What the stepper needs from the system: the load `u = eta'' - q` at the
/// nodes of a step. A node is prepared once per step (everything that does
/// not depend on the state) and may then be loaded at several states. Nodes
/// are numbered in the highest degree's set, `0..=DEGREE`.
pub trait Forcing {
    /// Prepares node `node` at time `t`.
    fn prepare(&mut self, node: usize, t: f64) -> Result<(), SimError>;
    /// `u` at prepared node `node` for the state `y` (`eta` then `eta'`).
    fn load(&mut self, node: usize, y: &[f64], u: &mut [f64]) -> Result<(), SimError>;
    /// Whether `u` depends on the state at all (if not, one pass suffices).
    fn depends_on_state(&self) -> bool;
    /// Instants after the node, ascending, at which `u` jumps by an amount
    /// that does not depend on the state (a walker's foot change while the
    /// load depends on no state). A step does not stop at them: each one's
    /// change of the load is integrated exactly from its instant on
    /// ([`Forcing::jump_load`]). None unless `depends_on_state` is false.
    fn jumps(&self) -> &[f64] {
        &[]
    }
    /// At `t` at or after jump `i`: `u` just after it less `u` just before
    /// it, each continued smoothly to `t`.
    fn jump_load(&mut self, _jump: usize, _t: f64, _u: &mut [f64]) -> Result<(), SimError> {
        Ok(())
    }
}

/// The last step: the state at every node, for the dense output.
#[derive(Clone, Debug, Default, PartialEq)]
struct DenseStep {
    start: f64,
    width: f64,
    /// Index into [`DEGREES`].
    level: usize,
    /// Whether `states` holds the whole state at every node, or the start
    /// state and then the forced part at every further node.
    whole_state: bool,
    /// Node-major, `eta` then `eta'` per node.
    states: Vec<f64>,
    /// The load `u` at every node, node-major: its interpolant with `q` of
    /// the dense state gives `eta''` inside the step.
    loads: Vec<f64>,
    /// The jumps of the load inside the step: the states and loads above
    /// leave them out.
    switched: Vec<SwitchedLoad>,
}

/// The integrator's state (see the module documentation).
#[derive(Clone, Debug)]
pub struct Stepper {
    oscillators: Vec<Oscillator>,
    /// The nodes of each degree of [`DEGREES`].
    levels: &'static [LobattoNodes],
    /// The response at a step's end to a jump, per degree.
    end_responses: &'static [EndResponse],
    tolerance: f64,
    max_step: f64,
    cache: WeightCache,
    // Dynamic state, saved by `write`.
    node_time: f64,
    /// `eta` then `eta'` at the node.
    node: Vec<f64>,
    /// `u` at the node, valid unless a break or an input change intervened.
    load: Vec<f64>,
    load_valid: bool,
    /// Width each degree proposes for the next step (0: none yet).
    proposals: [f64; LEVELS],
    /// Width of the last step, whose bits a step of about the same width reuses.
    last_width: f64,
    dense: DenseStep,
    dense_valid: bool,
    /// Largest magnitude of each component so far: the error scale.
    peaks: Vec<f64>,
    statistics: Statistics,
    // Work space, laid out for the degree of the attempt.
    loads: Vec<f64>,
    /// The loads mode-major, as the weights take them.
    loads_by_mode: Vec<f64>,
    states: Vec<f64>,
    next_states: Vec<f64>,
    /// The free vibration from the step's start at the nodes.
    free: Vec<f64>,
    /// The node states less the free vibration from the step's start.
    forced: Vec<f64>,
    /// Whether the last attempt's dense output interpolates the whole state.
    whole_state: bool,
    inverse_scale: Vec<f64>,
    /// The error scale of each component, and its tail and rate.
    error_scales: Vec<f64>,
    tails: Vec<(f64, f64)>,
    /// The jumps of the load inside the last attempt: the first
    /// `switched_count`, and their response at its end.
    switched: Vec<SwitchedLoad>,
    switched_count: usize,
    switched_end: Vec<f64>,
    /// The jumps' part of the state along the sampling grid of the last
    /// step (derived from it: not saved).
    trail: JumpTrail,
}

/// The error norm of component `j`'s tail at a degree: `(j, tail, degree)`.
type Norm<'a> = dyn Fn(usize, f64, usize) -> f64 + 'a;

/// An attempt's outcome: the error norm at each degree (accept if `<= 1`
/// at the attempted one), or `None` if the fixed point was not reached.
type Errors = Option<[f64; LEVELS]>;

/// What depends on the degrees alone: each one's nodes, the series of its
/// jumps' responses and the quadrature of its weights. Made once per
/// process and shared by every stepper: made per stepper, they took about
/// 260 us, a ninth of a run of the paper's crossing.
struct DegreeRules {
    levels: Vec<LobattoNodes>,
    end_responses: Vec<EndResponse>,
    gap_rules: Vec<(usize, GapRule)>,
}

impl DegreeRules {
    fn shared() -> &'static DegreeRules {
        static RULES: OnceLock<DegreeRules> = OnceLock::new();
        RULES.get_or_init(|| {
            let levels: Vec<_> = DEGREES.iter().map(|&p| LobattoNodes::new(p)).collect();
            DegreeRules {
                end_responses: levels.iter().map(EndResponse::new).collect(),
                gap_rules: (levels.iter())
                    .map(|nodes| (nodes.degree(), GapRule::new(nodes)))
                    .collect(),
                levels,
            }
        })
    }
}

impl Stepper {
    /// The deck `modes` at rest at `t = 0`, controlled to `tolerance`.
    pub fn new(modes: &[ModeCoefficients], tolerance: f64) -> Self {
        let oscillators: Vec<Oscillator> = modes.iter().map(Oscillator::of).collect();
        let fastest = modes
            .iter()
            .map(|m| m.omega_squared.sqrt())
            .fold(0.0, f64::max);
        let n = modes.len();
        let count = DEGREE + 1;
        let rules = DegreeRules::shared();
        Self {
            oscillators,
            levels: &rules.levels,
            end_responses: &rules.end_responses,
            tolerance,
            max_step: (MAX_PHASE / fastest).min(MAX_STEP),
            cache: WeightCache::new(&rules.gap_rules),
            node_time: 0.0,
            node: vec![0.0; 2 * n],
            load: vec![0.0; n],
            load_valid: false,
            proposals: [0.0; LEVELS],
            last_width: 0.0,
            dense: DenseStep::default(),
            dense_valid: false,
            peaks: vec![0.0; 2 * n],
            statistics: Statistics::default(),
            loads: vec![0.0; count * n],
            loads_by_mode: vec![0.0; count * n],
            states: vec![0.0; count * 2 * n],
            next_states: vec![0.0; count * 2 * n],
            free: vec![0.0; count * 2 * n],
            forced: vec![0.0; count * 2 * n],
            whole_state: true,
            inverse_scale: vec![0.0; 2 * n],
            error_scales: vec![0.0; 2 * n],
            tails: vec![(0.0, 0.0); 2 * n],
            switched: Vec::new(),
            switched_count: 0,
            switched_end: vec![0.0; 2 * n],
            trail: JumpTrail::default(),
        }
    }

    /// The longest step the deck's fastest mode allows.
    pub fn max_step(&self) -> f64 {
        self.max_step
    }

    /// The width the next step would take without a break ahead.
    pub fn proposed_width(&self) -> f64 {
        self.choose(f64::INFINITY).1.min(self.max_step)
    }

    /// A bound on the width of the next step, towards any limit: the
    /// largest of the widths [`Stepper::step`] may start from (it only
    /// raises the degree or shortens from there), with a margin for the
    /// even division of the distance to a break and the reuse of the last
    /// width's bits, which may lengthen a step by a few parts in 1e9.
    pub fn longest_next_width(&self) -> f64 {
        let first = 1e-2 * self.max_step;
        let longest = (self.proposals.iter())
            .fold(first, |longest, &proposal| longest.max(proposal))
            .min(self.max_step);
        longest * (1.0 + 1e-6)
    }

    /// The start of the last step (the node if no step is kept).
    pub fn step_start(&self) -> f64 {
        if self.dense_valid {
            self.dense.start
        } else {
            self.node_time
        }
    }

    pub fn node_time(&self) -> f64 {
        self.node_time
    }

    pub fn node(&self) -> &[f64] {
        &self.node
    }

    pub fn statistics(&self) -> Statistics {
        self.statistics
    }

    /// The width of the next attempt from `node_time` towards `limit`: the
    /// distance divided evenly into steps no longer than the proposal, with
    /// the last width's bits when it is the same width.
    fn width_towards(&self, limit: f64, desired: f64) -> (f64, bool) {
        let desired = desired.min(self.max_step);
        let interval = limit - self.node_time;
        let (width, landed) = if interval.is_finite() {
            let divisions = (interval / desired * (1.0 - 1e-9)).ceil().max(1.0);
            (interval / divisions, divisions == 1.0)
        } else if self.last_width <= desired && desired < GROWTH * self.last_width {
            // No break ahead: keep the last width (and its weights) until
            // the proposal has grown by a good margin.
            (self.last_width, false)
        } else {
            (desired, false)
        };
        if (width - self.last_width).abs() <= SAME_WIDTH * self.last_width {
            (self.last_width, landed)
        } else {
            (width, landed)
        }
    }

    /// The degree (index into [`DEGREES`]) and width proposal of the next
    /// step towards `limit`: the fewest nodes per second of the widths the
    /// degrees propose; the highest degree and a short step at first.
    fn choose(&self, limit: f64) -> (usize, f64) {
        let mut best = (TOP, 1e-2 * self.max_step, f64::INFINITY);
        for (level, &proposal) in self.proposals.iter().enumerate() {
            if proposal > 0.0 {
                let (width, _) = self.width_towards(limit, proposal);
                let cost = (DEGREES[level] + 1) as f64 / width;
                if cost < best.2 {
                    best = (level, proposal, cost);
                }
            }
        }
        (best.0, best.1)
    }

    /// One error-controlled step from the node that does not pass `limit`
    /// (and lands exactly on it when the remaining distance is one step).
    pub fn step<F: Forcing>(&mut self, forcing: &mut F, limit: f64) -> Result<Taken, SimError> {
        let t0 = self.node_time;
        let mut evaluations = 0u64;
        if !self.load_valid {
            forcing.prepare(0, t0)?;
            forcing.load(0, &self.node, &mut self.load)?;
            evaluations += 1;
            self.load_valid = true;
        }
        let (mut level, mut desired) = self.choose(limit);
        let resolution = 1e-14 * t0.abs().max(1.0);
        let mut rejections = 0;
        let (mut width, mut landed) = self.width_towards(limit, desired);
        debug_assert!(width <= self.longest_next_width());
        let mut raised = false;
        loop {
            let end = if landed { limit } else { t0 + width };
            match self.attempt(forcing, level, width, end, raised, &mut evaluations)? {
                Some(errors) if errors[level] <= 1.0 => {
                    self.accept(level, width, end)?;
                    for (l, proposal) in self.proposals.iter_mut().enumerate() {
                        *proposal = width * step_factor(errors[l], rejections > 0, DEGREES[l]);
                    }
                    // A landing step is cut short: keep the longer proposal.
                    if landed && rejections == 0 {
                        self.proposals[level] = self.proposals[level].max(desired);
                    }
                    self.statistics.rejected_steps += rejections;
                    self.statistics.rhs_evaluations += evaluations;
                    return Ok(Taken {
                        width,
                        end,
                        landed,
                        next_step: self.proposals[level],
                        rejections,
                    });
                }
                // Too coarse: the next degree at the same width.
                Some(_) if level < TOP => {
                    level += 1;
                    raised = true;
                }
                outcome => {
                    let error = outcome.map_or(f64::INFINITY, |errors| errors[level]);
                    desired = width * step_factor(error, true, DEGREES[level]).min(0.5);
                    if desired < resolution {
                        return Err(SimError::StepSizeUnderflow {
                            time: t0,
                            step: desired,
                        });
                    }
                    (width, landed) = self.width_towards(limit, desired);
                    raised = false;
                }
            }
            rejections += 1;
        }
    }

    /// The attempt of degree `DEGREES[level]` becomes the step to `end`.
    fn accept(&mut self, level: usize, width: f64, end: f64) -> Result<(), SimError> {
        let n = self.oscillators.len();
        let dim = 2 * n;
        let last = DEGREES[level];
        let switched = &self.switched[..self.switched_count];
        let smooth_end = &self.states[last * dim..(last + 1) * dim];
        // The end state: the smooth part's plus the jumps' responses.
        let end_state = smooth_end.iter().zip(&self.switched_end);
        let end_state = end_state.map(|(value, jump)| {
            if switched.is_empty() {
                *value
            } else {
                value + jump
            }
        });
        if end_state.clone().any(|v| !v.is_finite()) {
            return Err(SimError::NonFinite {
                time: self.node_time,
            });
        }
        self.trail.forget();
        self.dense.start = self.node_time;
        self.dense.width = width;
        self.dense.level = level;
        self.dense.whole_state = self.whole_state;
        self.dense.states.clear();
        if self.whole_state {
            (self.dense.states).extend_from_slice(&self.states[..(last + 1) * dim]);
        } else {
            (self.dense.states).extend_from_slice(&self.node);
            (self.dense.states).extend_from_slice(&self.forced[dim..(last + 1) * dim]);
        }
        self.dense.loads.clear();
        (self.dense.loads).extend_from_slice(&self.loads[..(last + 1) * n]);
        self.dense.switched.truncate(switched.len());
        for (i, jump) in switched.iter().enumerate() {
            match self.dense.switched.get_mut(i) {
                Some(kept) => kept.clone_from(jump),
                None => self.dense.switched.push(jump.clone()),
            }
        }
        for (node, value) in self.node.iter_mut().zip(end_state) {
            *node = value;
        }
        // The load at the end, at the end state, starts the next step.
        self.load
            .copy_from_slice(&self.loads[last * n..(last + 1) * n]);
        for jump in switched {
            for (u, change) in self
                .load
                .iter_mut()
                .zip(&jump.loads[jump.loads.len() - n..])
            {
                *u += change;
            }
        }
        self.dense_valid = true;
        self.node_time = end;
        self.last_width = width;
        for (peak, value) in self.peaks.iter_mut().zip(&self.node) {
            *peak = peak.max(value.abs());
        }
        self.statistics.accepted_steps += 1;
        self.statistics.steps_by_degree[level] += 1;
        Ok(())
    }

    /// One attempt of degree `DEGREES[level]` and width `width`: the node
    /// states in `self.states` and the error norm of each degree. `raised`:
    /// the last attempt had the same width one degree lower, and its nodes
    /// (every other one of this degree) keep their preparation and loads.
    fn attempt<F: Forcing>(
        &mut self,
        forcing: &mut F,
        level: usize,
        width: f64,
        end: f64,
        raised: bool,
        evaluations: &mut u64,
    ) -> Result<Errors, SimError> {
        let n = self.oscillators.len();
        let dim = 2 * n;
        let degree = DEGREES[level];
        let count = degree + 1;
        let stride = DEGREE / degree;
        let t0 = self.node_time;
        let weights = self
            .cache
            .get(width, &self.oscillators, &self.levels[level]);
        let theta = &self.levels[level].theta;
        let (states, loads) = (&mut self.states, &mut self.loads);
        self.free[..dim].copy_from_slice(&self.node);
        weights.free_states(&self.node, &mut self.free[dim..count * dim]);
        if raised {
            // The coarse nodes move to the even places; the odd ones start
            // from the coarse interpolant of the state.
            for i in (1..=degree / 2).rev() {
                states.copy_within(i * dim..(i + 1) * dim, 2 * i * dim);
                loads.copy_within(i * n..(i + 1) * n, 2 * i * n);
            }
            let coarse = &self.levels[level - 1];
            let mut basis = [0.0; DEGREE / 2 + 1];
            let basis = &mut basis[..degree / 2 + 1];
            for m in (1..count).step_by(2) {
                forcing.prepare(m * stride, t0 + theta[m] * width)?;
                coarse.basis_at(theta[m], basis);
                let guess = &mut self.next_states[m * dim..(m + 1) * dim];
                guess.fill(0.0);
                for (i, l) in basis.iter().enumerate() {
                    let state = &states[2 * i * dim..(2 * i + 1) * dim];
                    for (value, s) in guess.iter_mut().zip(state) {
                        *value += l * s;
                    }
                }
                forcing.load(m * stride, guess, &mut loads[m * n..(m + 1) * n])?;
                states[m * dim..(m + 1) * dim].copy_from_slice(guess);
                *evaluations += 1;
            }
        } else {
            for (m, &theta) in theta.iter().enumerate().skip(1) {
                forcing.prepare(m * stride, t0 + theta * width)?;
            }
            states[..dim].copy_from_slice(&self.node);
            loads[..n].copy_from_slice(&self.load);
            // First guess: the load held at its value at the node.
            for m in 1..count {
                let nodes = m * dim..(m + 1) * dim;
                let forced = &mut self.forced[nodes.clone()];
                weights.held_forced_state(m, &self.load, forced);
                let sums = self.free[nodes.clone()].iter().zip(&*forced);
                for (state, (free, forced)) in states[nodes].iter_mut().zip(sums) {
                    *state = free + forced;
                }
            }
            // A first pass with every load at the first guess of its state:
            // it is the whole answer when the loads do not depend on the
            // states.
            for m in 1..count {
                let state = &states[m * dim..(m + 1) * dim];
                forcing.load(m * stride, state, &mut loads[m * n..(m + 1) * n])?;
                *evaluations += 1;
            }
        }
        let tolerance = self.tolerance;
        let floor = tolerance * ABSOLUTE_ERROR_FLOOR;
        for (j, inverse) in self.inverse_scale.iter_mut().enumerate() {
            *inverse = 1.0 / (floor + tolerance * self.node[j].abs().max(self.peaks[j]));
        }
        // Every state from the loads, and the largest change of a node's
        // state in units of the error scale.
        let mut states_from_loads = |loads: &[f64], states: &mut Vec<f64>, next: &mut Vec<f64>| {
            transpose(&loads[..count * n], n, &mut self.loads_by_mode);
            let forced = &mut self.forced[dim..count * dim];
            weights.forced_states(&self.loads_by_mode, forced);
            next[..dim].copy_from_slice(&self.node);
            let mut change = 0.0f64;
            let later = dim..count * dim;
            let nodes = (next[later.clone()].chunks_exact_mut(dim))
                .zip(states[later.clone()].chunks_exact(dim))
                .zip(self.free[later.clone()].chunks_exact(dim))
                .zip(self.forced[later].chunks_exact(dim));
            for (((new, old), free), forced) in nodes {
                let parts = free.iter().zip(forced);
                let scaled = new.iter_mut().zip(old).zip(parts).zip(&self.inverse_scale);
                for (((new, old), (free, forced)), inverse) in scaled {
                    *new = free + forced;
                    change = change.max((*new - old).abs() * inverse);
                }
            }
            std::mem::swap(states, next);
            if change.is_finite() {
                Ok(change)
            } else {
                Err(SimError::NonFinite { time: t0 })
            }
        };
        // The first pass is the first sweep of the iteration, from the guess.
        let mut last_change =
            states_from_loads(&self.loads, &mut self.states, &mut self.next_states)?;
        let mut converged = !forcing.depends_on_state() || last_change == 0.0;
        // Otherwise iterate: every load at its node's state, then every
        // state from the loads, until the states settle.
        for _ in 0..MAX_ITERATIONS {
            if converged {
                break;
            }
            for m in 1..count {
                let state = &self.states[m * dim..(m + 1) * dim];
                forcing.load(m * stride, state, &mut self.loads[m * n..(m + 1) * n])?;
                *evaluations += 1;
            }
            let change = states_from_loads(&self.loads, &mut self.states, &mut self.next_states)?;
            // The sweeps contract by about `rate`: what is left after this
            // one is about `change rate / (1 - rate)`.
            let rate = change / last_change;
            converged = change == 0.0
                || (rate < 0.5 && change * rate / (1.0 - rate) <= FIXED_POINT_FRACTION);
            last_change = change;
        }
        if !converged {
            return Ok(None);
        }
        // The last sweep left the forced part of the states.
        self.forced[..dim].fill(0.0);
        self.switch_loads(forcing, end)?;
        let (errors, whole_state) = self.errors(level, width);
        self.whole_state = whole_state;
        if errors.iter().any(|e| !e.is_finite()) {
            return Err(SimError::NonFinite { time: t0 });
        }
        Ok(Some(errors))
    }

    /// The error norm of each degree for the node loads and states of an
    /// attempt of degree `DEGREES[level]`: the lower degrees from every
    /// other node, the higher ones by the decay rate of the top Chebyshev
    /// pairs, one pair per two degrees. Also whether the dense output of
    /// the attempted degree interpolates the whole state (see
    /// [`WHOLE_STATE_ERROR`]) or the forced part only.
    fn errors(&mut self, level: usize, width: f64) -> ([f64; LEVELS], bool) {
        let n = self.oscillators.len();
        let dim = 2 * n;
        let degree = DEGREES[level];
        let end = &self.states[degree * dim..(degree + 1) * dim];
        let (node, peaks, tolerance) = (&self.node, &self.peaks, self.tolerance);
        let floor = tolerance * ABSOLUTE_ERROR_FLOOR;
        let scales = self
            .error_scales
            .iter_mut()
            .zip(node.iter().zip(end).zip(peaks));
        for (scale, ((node, end), peak)) in scales {
            *scale = floor + tolerance * node.abs().max(end.abs()).max(*peak);
        }
        let scale = |j: usize| self.error_scales[j];
        // The load's interpolation error oscillates P times across the
        // step: it moves eta by about its size times (h / 2P)^2 and eta'
        // by (h / 2P).
        let load_error = |k: usize, tail: f64, p: usize| {
            let reach = width / (2.0 * p as f64);
            (tail * reach * reach / scale(k)).max(tail * reach / scale(n + k))
        };
        // The dense output's: of the whole state or of its forced part.
        let state_error = |j: usize, tail: f64, _: usize| tail / scale(j);
        let mut tails = std::mem::take(&mut self.tails);
        let mut by_kind = [[0.0f64; LEVELS]; 3];
        let kinds: [(&[f64], usize, &Norm); 3] = [
            (&self.loads, n, &load_error),
            (&self.states, dim, &state_error),
            (&self.forced, dim, &state_error),
        ];
        for ((values, components, norm), errors) in kinds.into_iter().zip(&mut by_kind) {
            let tails = &mut tails[..components];
            for (l, &p) in DEGREES.iter().enumerate().take(level + 1) {
                self.levels[l].tails_and_rates(values, components, degree / p, tails);
                for (j, &(tail, rate)) in tails.iter().enumerate() {
                    errors[l] = errors[l].max(norm(j, tail, p));
                    if l == level {
                        for (higher, &q) in DEGREES.iter().enumerate().skip(level + 1) {
                            let extrapolated = tail * rate.powi(((q - p) / 2) as i32);
                            errors[higher] = errors[higher].max(norm(j, extrapolated, q));
                        }
                    }
                }
            }
        }
        self.tails = tails;
        // Each jump's change of the load, at its own degree whatever the step's.
        for switched in &self.switched[..self.switched_count] {
            for error in &mut by_kind[0] {
                *error = error.max(switched.error);
            }
        }
        let [load, whole, forced] = by_kind;
        let errors = std::array::from_fn(|l| load[l].max(whole[l].min(forced[l])));
        (errors, whole[level] <= forced[level].max(WHOLE_STATE_ERROR))
    }

    /// `y(t)` for `t` in the last step (dense output), or the node: the
    /// interpolant of the state through the nodes, or the free vibration
    /// from the step's start, exact, plus the interpolant of the forced part.
    pub fn state_at(&self, t: f64, y: &mut [f64]) {
        if t == self.node_time || !self.dense_valid {
            y.copy_from_slice(&self.node);
            return;
        }
        self.smooth_state_at(t, y);
        self.add_jump_states(t, y);
    }

    /// [`Stepper::state_at`] inside the last step without its jumps.
    fn smooth_state_at(&self, t: f64, y: &mut [f64]) {
        let (dim, n) = (y.len(), self.oscillators.len());
        let nodes = &self.levels[self.dense.level];
        let mut basis = [0.0; DEGREE + 1];
        let basis = &mut basis[..nodes.theta.len()];
        nodes.basis_at((t - self.dense.start) / self.dense.width, basis);
        let start = &self.dense.states[..dim];
        let first = if self.dense.whole_state {
            y.fill(0.0);
            0
        } else {
            for (k, oscillator) in self.oscillators.iter().enumerate() {
                let e = oscillator.free_propagator(t - self.dense.start);
                y[k] = e[0] * start[k] + e[1] * start[n + k];
                y[n + k] = e[2] * start[k] + e[3] * start[n + k];
            }
            1
        };
        let nodes = basis.iter().zip(self.dense.states.chunks_exact(dim));
        for (l, forced) in nodes.skip(first) {
            for (value, s) in y.iter_mut().zip(forced) {
                *value += l * s;
            }
        }
    }

    /// `y(t)` and `eta''(t)` for `t` in the last step from its dense output:
    /// the state as [`Stepper::state_at`] and `eta'' = u + q`, with `u` the
    /// interpolant of the step's node loads (the collocation's own
    /// approximation of the load, held to the tolerance by the error
    /// control) and `q` the free-vibration terms of eq. (12) at `y(t)`.
    /// `false` (and nothing written) where no step covers `t`. `t` is an
    /// instant `i interval` of a grid from `t = 0` that a sampler walks
    /// through in order: the jumps' part of the state is carried along it
    /// ([`trail`]), which gives the same values as [`Stepper::state_at`]
    /// to rounding at a fraction of the cost.
    pub fn acceleration_at(
        &mut self,
        t: f64,
        interval: f64,
        y: &mut [f64],
        eta_ddot: &mut [f64],
    ) -> bool {
        if !(self.dense_valid && self.dense.start <= t && t <= self.node_time) {
            return false;
        }
        if t == self.node_time {
            y.copy_from_slice(&self.node);
        } else {
            self.smooth_state_at(t, y);
            if !self.dense.switched.is_empty() {
                self.add_trailed_jump_states(t, interval, y);
            }
        }
        let nodes = &self.levels[self.dense.level];
        let mut basis = [0.0; DEGREE + 1];
        let basis = &mut basis[..nodes.theta.len()];
        nodes.basis_at((t - self.dense.start) / self.dense.width, basis);
        let n = eta_ddot.len();
        let (eta, eta_dot) = y.split_at(n);
        for (k, (a, oscillator)) in eta_ddot.iter_mut().zip(&self.oscillators).enumerate() {
            *a = -2.0 * oscillator.decay * eta_dot[k] - oscillator.omega_squared * eta[k];
        }
        for (l, loads) in basis.iter().zip(self.dense.loads.chunks_exact(n)) {
            for (a, u) in eta_ddot.iter_mut().zip(loads) {
                *a += l * u;
            }
        }
        self.add_jump_loads(t, eta_ddot);
        true
    }

    /// Moves the node back to `t` inside the last step, so that an input
    /// change acts from `t` on; the load is evaluated afresh there.
    pub fn restart_at(&mut self, t: f64) {
        if t < self.node_time && self.dense_valid {
            let mut y = std::mem::take(&mut self.node);
            self.state_at(t, &mut y);
            self.node = y;
            self.node_time = t;
        }
        self.dense_valid = false;
        self.load_valid = false;
    }

    /// Starts from `y = (eta, eta')` at the node instead of rest. The error
    /// scale of each mode is then at least the amplitude of its free
    /// vibration from `y` (`eta` and `omega eta` alike): a deck held still
    /// in a static deflection has `eta' = 0`, and its velocity's rounding
    /// noise must not count as error.
    pub fn start_from(&mut self, y: &[f64]) {
        self.node.copy_from_slice(y);
        let n = self.oscillators.len();
        for (k, oscillator) in self.oscillators.iter().enumerate() {
            let omega = oscillator.omega_squared.sqrt();
            let amplitude = y[k].abs().max(y[n + k].abs() / omega);
            self.peaks[k] = self.peaks[k].max(amplitude);
            self.peaks[n + k] = self.peaks[n + k].max(omega * amplitude);
        }
        self.dense_valid = false;
        self.load_valid = false;
    }

    /// The load jumps at the node (a break): evaluate it afresh.
    pub fn invalidate_derivative(&mut self) {
        self.load_valid = false;
    }

    /// Whether [`Stepper::state_at`] can report `t`: not after the node,
    /// and inside the last step if its dense output is kept.
    pub fn can_report(&self, t: f64) -> bool {
        t <= self.node_time && (!self.dense_valid || self.dense.start <= t)
    }
}

/// Node-major values, `n` per node, to mode-major ones.
fn transpose(node_major: &[f64], n: usize, mode_major: &mut [f64]) {
    let count = node_major.len() / n;
    for (i, values) in node_major.chunks_exact(n).enumerate() {
        for (k, &value) in values.iter().enumerate() {
            mode_major[k * count + i] = value;
        }
    }
}

/// Step-size factor from the error norm of an attempt: the error of a
/// degree-`P` interpolant shrinks like `h^(P+1)`.
fn step_factor(error: f64, after_rejection: bool, degree: usize) -> f64 {
    let factor = if error == 0.0 {
        4.0
    } else {
        (0.8 * error.powf(-1.0 / degree as f64)).clamp(0.2, 4.0)
    };
    if after_rejection {
        factor.min(1.0)
    } else {
        factor
    }
}
