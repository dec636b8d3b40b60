//! The exact response of one damped modal oscillator of eq. (12),
//! `eta'' + 2 zeta omega eta' + omega^2 eta = u(t)`, over a step whose load
//! `u` is given by its values at the step's Chebyshev-Lobatto nodes
//! (variation of constants):
//!
//! `(eta, eta')(tau) = E(tau) (eta, eta')(0) + integral_0^tau G(tau - s) u(s) ds`
//!
//! with the free propagator `E` and the impulse response
//! `G = (g, g')`, `g(t) = exp(-zeta omega t) sin(omega_d t) / omega_d`.
//! The free vibration is exact whatever the step; only the load is
//! approximated, by its interpolant through the nodes. The weights of the
//! integral depend on the step width alone, so they are computed once per
//! width (composite Gauss-Legendre) and kept in a small cache.

use crate::physics::chebyshev::{gauss_legendre, LobattoNodes};
use crate::physics::coupled::ModeCoefficients;
use std::sync::Arc;

/// One mode's oscillator constants.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Oscillator {
    /// `zeta omega`: the decay rate of the free vibration (1/s).
    pub decay: f64,
    /// `omega_d = omega sqrt(1 - zeta^2)` (rad/s).
    pub damped: f64,
    /// `omega^2`.
    pub omega_squared: f64,
}

impl Oscillator {
    pub fn of(mode: &ModeCoefficients) -> Self {
        let decay = 0.5 * mode.two_zeta_omega;
        Self {
            decay,
            damped: (mode.omega_squared - decay * decay).sqrt(),
            omega_squared: mode.omega_squared,
        }
    }

    /// `(g(t), g'(t))`: the response to a unit impulse of `u`.
    pub fn impulse_response(&self, t: f64) -> [f64; 2] {
        let envelope = (-self.decay * t).exp();
        let (sin, cos) = (self.damped * t).sin_cos();
        [
            envelope * sin / self.damped,
            envelope * (cos - self.decay / self.damped * sin),
        ]
    }

    /// `E(t)` row-major: `[eta from eta, eta from eta', eta' from eta, eta' from eta']`.
    pub fn free_propagator(&self, t: f64) -> [f64; 4] {
        let envelope = (-self.decay * t).exp();
        let (sin, cos) = (self.damped * t).sin_cos();
        let g = envelope * sin / self.damped;
        [
            envelope * (cos + self.decay / self.damped * sin),
            g,
            -self.omega_squared * g,
            envelope * (cos - self.decay / self.damped * sin),
        ]
    }
}

/// Everything one step of width `width` needs, for every mode: at each node
/// `m >= 1` the free propagator from the step's start and the weights of
/// each node's load in the variation-of-constants integral.
#[derive(Debug)]
pub struct StepWeights {
    pub width: f64,
    modes: usize,
    nodes: usize,
    /// `[(m - 1) * modes + k]`: `E_k(theta_m h)`.
    free: Vec<[f64; 4]>,
    /// `[((k * nodes + i) * 2 + part) * (nodes - 1) + m - 1]`: the effect
    /// on `eta_k` (`part` 0) or on `eta_k'` (1) at `theta_m h` of a unit
    /// load of mode `k` at node `i`. A node's load acts on every later node
    /// through one contiguous column, so a sweep over the nodes is a sum of
    /// scaled columns (which vectorises) rather than short dot products.
    columns: Vec<f64>,
    /// `[(m - 1) * modes + k]`: the effect on `eta_k` and on `eta_k'` at
    /// `theta_m h` of a unit load of mode `k` held over the step (the sums
    /// of mode `k`'s column entries for node `m` over the loads' nodes).
    held: Vec<[f64; 2]>,
}

/// The weights of `forced` (`[((m - 1) * modes + k) * nodes + i]`, value
/// and rate) in the column layout of [`StepWeights`].
fn columns(forced: &[[f64; 2]], modes: usize, nodes: usize) -> Vec<f64> {
    let gaps = nodes - 1;
    let mut columns = vec![0.0; modes * nodes * 2 * gaps];
    for (row, weights) in forced.chunks_exact(nodes).enumerate() {
        let (m, k) = (row / modes + 1, row % modes);
        for (i, &[value, rate]) in weights.iter().enumerate() {
            let column = (k * nodes + i) * 2 * gaps;
            columns[column + m - 1] = value;
            columns[column + gaps + m - 1] = rate;
        }
    }
    columns
}

/// Gauss-Legendre points per gap between two nodes: the gaps are at most
/// `pi / (2 P)` of the step, where the impulse response is a polynomial of
/// low degree to rounding, times the Lagrange basis of degree `P`.
pub fn gap_points(degree: usize) -> usize {
    degree / 2 + 8
}

/// The quadrature of [`StepWeights`] for one set of nodes, which does not
/// depend on the width: the Gauss-Legendre rule of [`gap_points`] on
/// `[0, 1]` and the Lagrange basis at its points mapped into each gap.
#[derive(Debug)]
pub struct GapRule {
    points: Vec<f64>,
    weights: Vec<f64>,
    /// `[((m - 1) * points + j) * nodes + i]`: basis function `i` at point
    /// `j` of the gap from node `m - 1` to node `m`.
    basis: Vec<f64>,
}

impl GapRule {
    pub fn new(nodes: &LobattoNodes) -> Self {
        let (points, weights) = gauss_legendre(gap_points(nodes.degree()));
        let count = nodes.theta.len();
        let mut basis = vec![0.0; (count - 1) * points.len() * count];
        let mut rows = basis.chunks_exact_mut(count);
        for gap in nodes.theta.windows(2) {
            for (&x, row) in points.iter().zip(&mut rows) {
                nodes.basis_at(gap[0] + x * (gap[1] - gap[0]), row);
            }
        }
        Self {
            points,
            weights,
            basis,
        }
    }
}

impl StepWeights {
    /// The weights of a step of `width` through `nodes`, whose [`GapRule`]
    /// is `rule`.
    pub fn new(
        width: f64,
        oscillators: &[Oscillator],
        nodes: &LobattoNodes,
        rule: &GapRule,
    ) -> Self {
        let count = nodes.theta.len();
        assert!(count <= MAX_NODES, "at most {MAX_NODES} nodes");
        let gaps = count - 1;
        let modes = oscillators.len();
        let points = rule.points.len();
        debug_assert_eq!(
            rule.basis.len(),
            gaps * points * count,
            "a rule of these nodes"
        );
        let mut free = Vec::with_capacity(gaps * modes);
        let mut forced = vec![[0.0; 2]; gaps * modes * count];
        // The nodes lie symmetrically, so gap `m` and gap `gaps + 1 - m`
        // are equally wide and their quadrature points equally far from
        // their ends: one set of impulse responses serves both, each
        // already times its quadrature weight and the gap.
        let mirrored = |m: usize| m.min(count - m);
        let gap_width = |m: usize| (nodes.theta[m] - nodes.theta[m - 1]) * width;
        let half = gaps.div_ceil(2);
        let mut impulses = vec![[0.0; 2]; half * points * modes];
        for (m, responses) in (1..).zip(impulses.chunks_exact_mut(points * modes)) {
            let gap = gap_width(m);
            for ((&x, &w), responses) in
                (rule.points.iter().zip(&rule.weights)).zip(responses.chunks_exact_mut(modes))
            {
                for (response, oscillator) in responses.iter_mut().zip(oscillators) {
                    let [g, g_dot] = oscillator.impulse_response((1.0 - x) * gap);
                    *response = [w * gap * g, w * gap * g_dot];
                }
            }
        }
        // Node by node: the response at node m is the response at node
        // m - 1 carried over the gap, plus the load over the gap.
        for m in 1..count {
            let end = nodes.theta[m] * width;
            let gap = gap_width(mirrored(m));
            for oscillator in oscillators {
                free.push(oscillator.free_propagator(end));
            }
            let (done, rest) = forced.split_at_mut((m - 1) * modes * count);
            let current = &mut rest[..modes * count];
            if m > 1 {
                let previous = &done[(m - 2) * modes * count..];
                for (k, oscillator) in oscillators.iter().enumerate() {
                    let e = oscillator.free_propagator(gap);
                    for i in 0..count {
                        let [value, rate] = previous[k * count + i];
                        current[k * count + i] =
                            [e[0] * value + e[1] * rate, e[2] * value + e[3] * rate];
                    }
                }
            }
            let responses = &impulses[(mirrored(m) - 1) * points * modes..][..points * modes];
            let basis = &rule.basis[(m - 1) * points * count..][..points * count];
            for (responses, basis) in responses.chunks_exact(modes).zip(basis.chunks_exact(count)) {
                for (k, &[g, g_dot]) in responses.iter().enumerate() {
                    let row = &mut current[k * count..(k + 1) * count];
                    for (entry, &l) in row.iter_mut().zip(basis) {
                        entry[0] += g * l;
                        entry[1] += g_dot * l;
                    }
                }
            }
        }
        let held = (forced.chunks_exact(count))
            .map(|row| {
                let sum = |part: usize| row.iter().map(|w| w[part]).sum();
                [sum(0), sum(1)]
            })
            .collect();
        Self {
            width,
            modes,
            nodes: count,
            free,
            columns: columns(&forced, modes, count),
            held,
        }
    }

    /// `(eta, eta')` of every mode at every node `m >= 1` in free
    /// vibration from the state `start` (`eta` then `eta'`) at the step's
    /// start, into `out` (node-major, `eta` then `eta'` of each node from
    /// node 1 on).
    pub fn free_states(&self, start: &[f64], out: &mut [f64]) {
        let n = self.modes;
        for (state, free) in out.chunks_exact_mut(2 * n).zip(self.free.chunks_exact(n)) {
            let (eta, eta_dot) = state.split_at_mut(n);
            for (k, e) in free.iter().enumerate() {
                eta[k] = e[0] * start[k] + e[1] * start[n + k];
                eta_dot[k] = e[2] * start[k] + e[3] * start[n + k];
            }
        }
    }

    /// `(eta, eta')` of every mode at every node `m >= 1` from rest at the
    /// step's start under the loads at every node (mode-major: `nodes` per
    /// mode), into `out` (laid out as in [`StepWeights::free_states`]): the
    /// part of the state the loads cause.
    pub fn forced_states(&self, loads: &[f64], out: &mut [f64]) {
        let (n, count) = (self.modes, self.nodes);
        let gaps = count - 1;
        let mut forced = [0.0; 2 * (MAX_NODES - 1)];
        let forced = &mut forced[..2 * gaps];
        let mode_columns = self.columns.chunks_exact(2 * gaps * count);
        for (k, (columns, load)) in mode_columns.zip(loads.chunks_exact(count)).enumerate() {
            sum_of_scaled_columns(columns, load, forced);
            let (on_value, on_rate) = forced.split_at(gaps);
            for (state, (on_value, on_rate)) in
                (out.chunks_exact_mut(2 * n)).zip(on_value.iter().zip(on_rate))
            {
                state[k] = *on_value;
                state[n + k] = *on_rate;
            }
        }
    }

    /// [`StepWeights::forced_states`] at node `m >= 1` for a load held at
    /// `load` (one value per mode) over the whole step.
    pub fn held_forced_state(&self, m: usize, load: &[f64], out: &mut [f64]) {
        let n = self.modes;
        let (eta, eta_dot) = out.split_at_mut(n);
        let held = self.held[(m - 1) * n..m * n].iter().zip(load);
        for (k, ([on_value, on_rate], u)) in held.enumerate() {
            eta[k] = on_value * u;
            eta_dot[k] = on_rate * u;
        }
    }
}

/// `(eta, eta')` of every mode `elapsed` seconds after `start`, from rest
/// at `start`, under a load given at the Chebyshev-Lobatto `nodes` of
/// `[start, start + width]` (node-major, one value per mode) and
/// interpolated between them, for `0 <= elapsed <= width`: the
/// variation-of-constants integral of the module documentation by the
/// Gauss-Legendre rule `rule` on `[0, 1]`. It serves a load switched on
/// inside a step (a walker's foot change, [`crate::physics::stepper`]),
/// whose width is its own and whose weights would be used once.
pub fn response_from_rest(
    oscillators: &[Oscillator],
    nodes: &LobattoNodes,
    rule: &(Vec<f64>, Vec<f64>),
    width: f64,
    loads: &[f64],
    elapsed: f64,
    out: &mut [f64],
) {
    let n = oscillators.len();
    out.fill(0.0);
    if elapsed.is_nan() || elapsed <= 0.0 {
        return;
    }
    let mut basis = [0.0; MAX_NODES];
    let basis = &mut basis[..nodes.theta.len()];
    let (gauss_x, gauss_w) = rule;
    for (&x, &w) in gauss_x.iter().zip(gauss_w) {
        let since_start = x * elapsed;
        nodes.basis_at(since_start / width, basis);
        let weight = w * elapsed;
        for (k, oscillator) in oscillators.iter().enumerate() {
            let load: f64 = (basis.iter().zip(loads[k..].iter().step_by(n)))
                .map(|(l, u)| l * u)
                .sum();
            let [g, g_dot] = oscillator.impulse_response(elapsed - since_start);
            out[k] += weight * g * load;
            out[n + k] += weight * g_dot * load;
        }
    }
}

/// The state at the end of an interval `[0, w]` from rest under a load
/// interpolated through its Chebyshev-Lobatto nodes, without a
/// transcendental function: with `lambda = -zeta omega + i omega_d` and
/// `z = lambda w`, `g(t) = Im(e^(lambda t)) / omega_d`, so
///
/// `integral_0^w (g, g')(w - s) u(s) ds = w / omega_d Im((1, lambda) sum_i u_i I_i(z))`,
///
/// `I_i(z) = integral_0^1 e^(z (1 - x)) l_i(x) dx = sum_j z^j m_ij`,
/// `m_ij = integral_0^1 (1 - x)^j / j! l_i(x) dx` (the Lagrange basis
/// `l_i` of the nodes). The moments are computed once per degree; a step
/// keeps `|z| <= omega h` below a few radians, where the series converges
/// in a few dozen terms without cancelling more than three digits.
#[derive(Clone, Debug)]
pub struct EndResponse {
    nodes: LobattoNodes,
    /// The rule of [`response_from_rest`] for these nodes.
    rule: (Vec<f64>, Vec<f64>),
    /// `[j * nodes + i]`: `m_ij`.
    moments: Vec<f64>,
}

/// Terms of the series [`EndResponse`] keeps: `|z|^j / j!` is below
/// `1e-17` of the largest term by `j = 60` for `|z| <= MAX_SERIES_ARGUMENT`.
const SERIES_TERMS: usize = 60;

/// Largest `|z|` the series serves; beyond it [`EndResponse::response`]
/// integrates by Gauss-Legendre quadrature instead.
const MAX_SERIES_ARGUMENT: f64 = 8.0;

impl EndResponse {
    pub fn new(nodes: &LobattoNodes) -> Self {
        let count = nodes.theta.len();
        let (gauss_x, gauss_w) = gauss_legendre((SERIES_TERMS + count) / 2 + 2);
        let mut moments = vec![0.0; SERIES_TERMS * count];
        let mut basis = vec![0.0; count];
        for (&x, &w) in gauss_x.iter().zip(&gauss_w) {
            nodes.basis_at(x, &mut basis);
            let mut power = w;
            for j in 0..SERIES_TERMS {
                if j > 0 {
                    power *= (1.0 - x) / j as f64;
                }
                for (m, l) in moments[j * count..(j + 1) * count].iter_mut().zip(&basis) {
                    *m += power * l;
                }
            }
        }
        Self {
            nodes: nodes.clone(),
            rule: gauss_legendre(rest_response_points(nodes.degree())),
            moments,
        }
    }

    /// `(eta, eta')` of every mode at `width` from rest at 0 under the load
    /// `loads` at the nodes of `[0, width]` (node-major, one value per
    /// mode), into `out` (`eta` then `eta'`).
    pub fn response(&self, oscillators: &[Oscillator], width: f64, loads: &[f64], out: &mut [f64]) {
        let n = oscillators.len();
        let count = self.nodes.theta.len();
        let fastest = (oscillators.iter())
            .map(|o| o.omega_squared.sqrt())
            .fold(0.0, f64::max);
        if fastest * width > MAX_SERIES_ARGUMENT || width.is_nan() {
            let (nodes, rule) = (&self.nodes, &self.rule);
            response_from_rest(oscillators, nodes, rule, width, loads, width, out);
            return;
        }
        // Terms until |z|^j / j! of the fastest mode is below 1e-18 (and
        // past the largest term).
        let size = fastest * width;
        let (mut terms, mut bound) = (1, 1.0);
        while terms < SERIES_TERMS && (bound > 1e-18 || (terms as f64) < size) {
            bound *= size / terms as f64;
            terms += 1;
        }
        // mu_j = sum_i m_ij u_i for every mode at once, then Horner in z.
        let mut mu = vec![0.0; terms * n];
        for (j, mu) in mu.chunks_exact_mut(n).enumerate() {
            let row = &self.moments[j * count..(j + 1) * count];
            for (m, load) in row.iter().zip(loads.chunks_exact(n)) {
                for (mu, u) in mu.iter_mut().zip(load) {
                    *mu += m * u;
                }
            }
        }
        for (k, oscillator) in oscillators.iter().enumerate() {
            let (re, im) = (-oscillator.decay * width, oscillator.damped * width);
            let (mut sum_re, mut sum_im) = (0.0, 0.0);
            for j in (0..terms).rev() {
                let next_re = sum_re * re - sum_im * im + mu[j * n + k];
                sum_im = sum_re * im + sum_im * re;
                sum_re = next_re;
            }
            let scale = width / oscillator.damped;
            out[k] = scale * sum_im;
            // Im(lambda S) = Re(lambda) Im(S) + Im(lambda) Re(S).
            out[n + k] = scale * (-oscillator.decay * sum_im + oscillator.damped * sum_re);
        }
    }
}

impl EndResponse {
    /// [`EndResponse::response`] at `elapsed <= width` into the interval:
    /// the load's interpolant restricted to `[0, elapsed]` is the
    /// interpolant through its own nodes there (the same polynomial), which
    /// `restricted` (work space) takes.
    pub fn response_at(
        &self,
        oscillators: &[Oscillator],
        (width, loads): (f64, &[f64]),
        elapsed: f64,
        restricted: &mut Vec<f64>,
        out: &mut [f64],
    ) {
        if elapsed.is_nan() || elapsed <= 0.0 {
            out.fill(0.0);
            return;
        }
        if elapsed >= width {
            return self.response(oscillators, width, loads, out);
        }
        let (n, nodes) = (oscillators.len(), &self.nodes);
        restricted.clear();
        restricted.resize(nodes.theta.len() * n, 0.0);
        let mut basis = [0.0; MAX_NODES];
        let basis = &mut basis[..nodes.theta.len()];
        for (m, &theta) in nodes.theta.iter().enumerate() {
            nodes.basis_at(theta * elapsed / width, basis);
            let value = &mut restricted[m * n..(m + 1) * n];
            for (l, load) in basis.iter().zip(loads.chunks_exact(n)) {
                for (v, u) in value.iter_mut().zip(load) {
                    *v += l * u;
                }
            }
        }
        self.response(oscillators, elapsed, restricted, out);
    }
}

/// Gauss-Legendre points of [`response_from_rest`] for loads of `degree`:
/// the impulse response turns by at most a few radians over a step (see
/// [`crate::physics::stepper`]), a polynomial of degree 19 to rounding,
/// times the load's interpolant.
pub fn rest_response_points(degree: usize) -> usize {
    degree / 2 + 10
}

/// Most nodes a load interpolant may have in [`response_from_rest`] and
/// in [`StepWeights`].
const MAX_NODES: usize = 33;

/// `sums = sum_i scales[i] columns[i]`, the columns of `sums.len()`
/// entries one after the other: eight entries at a time over every column,
/// so that the compiler keeps the eight sums in vector registers.
fn sum_of_scaled_columns(columns: &[f64], scales: &[f64], sums: &mut [f64]) {
    const LANES: usize = 8;
    let length = sums.len();
    let whole = length / LANES * LANES;
    for start in (0..whole).step_by(LANES) {
        let mut lanes = [0.0; LANES];
        for (column, &scale) in columns.chunks_exact(length).zip(scales) {
            let column: &[f64; LANES] = column[start..start + LANES].try_into().unwrap();
            for (sum, weight) in lanes.iter_mut().zip(column) {
                *sum += weight * scale;
            }
        }
        sums[start..start + LANES].copy_from_slice(&lanes);
    }
    for (j, sum) in sums.iter_mut().enumerate().skip(whole) {
        *sum = (columns.chunks_exact(length).zip(scales))
            .map(|(column, scale)| column[j] * scale)
            .sum();
    }
}

/// The weights of the last few step widths and degrees used (a foot step of
/// a constant gait always has the same width, so the same weights serve
/// every step).
#[derive(Clone, Debug)]
pub struct WeightCache {
    entries: Vec<Arc<StepWeights>>,
    /// Per degree, the quadrature of its weights.
    gap_rules: &'static [(usize, GapRule)],
}

const CACHE_ENTRIES: usize = 8;

impl WeightCache {
    /// A cache for steps of the degrees of `gap_rules`, each with its
    /// quadrature ([`GapRule::new`]).
    pub fn new(gap_rules: &'static [(usize, GapRule)]) -> Self {
        Self {
            entries: Vec::new(),
            gap_rules,
        }
    }

    /// The weights for `width` and the degree of `nodes` (one of the
    /// cache's), computed if not at hand.
    pub fn get(
        &mut self,
        width: f64,
        oscillators: &[Oscillator],
        nodes: &LobattoNodes,
    ) -> Arc<StepWeights> {
        let count = nodes.theta.len();
        if let Some(i) = (self.entries.iter())
            .position(|w| w.width.to_bits() == width.to_bits() && w.nodes == count)
        {
            let found = self.entries.remove(i);
            self.entries.push(found.clone());
            return found;
        }
        let degree = nodes.degree();
        let (_, rule) = (self.gap_rules.iter())
            .find(|(p, _)| *p == degree)
            .expect("a degree of the cache");
        let weights = Arc::new(StepWeights::new(width, oscillators, nodes, rule));
        if self.entries.len() == CACHE_ENTRIES {
            self.entries.remove(0);
        }
        self.entries.push(weights.clone());
        weights
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn oscillator(omega: f64, zeta: f64) -> Oscillator {
        Oscillator::of(&ModeCoefficients {
            two_zeta_omega: 2.0 * zeta * omega,
            omega_squared: omega * omega,
            inverse_modal_mass: 1.0,
        })
    }

    /// The exact response to `u(t) = cos(nu t)` from rest, by the
    /// method of undetermined coefficients plus the free vibration that
    /// cancels the particular solution's initial values.
    fn exact_cosine_response(o: &Oscillator, nu: f64, t: f64) -> [f64; 2] {
        let (w2, c) = (o.omega_squared, 2.0 * o.decay);
        // Particular solution A cos + B sin.
        let det = (w2 - nu * nu).powi(2) + (c * nu).powi(2);
        let a = (w2 - nu * nu) / det;
        let b = c * nu / det;
        let particular = [
            a * (nu * t).cos() + b * (nu * t).sin(),
            -a * nu * (nu * t).sin() + b * nu * (nu * t).cos(),
        ];
        let e = o.free_propagator(t);
        let (q0, q0_dot) = (-a, -b * nu);
        [
            particular[0] + e[0] * q0 + e[1] * q0_dot,
            particular[1] + e[2] * q0 + e[3] * q0_dot,
        ]
    }

    #[test]
    fn free_propagator_and_impulse_response_solve_the_oscillator() {
        let o = oscillator(7.0, 0.05);
        let t = 0.37;
        let e = o.free_propagator(t);
        // E(t) E(t) = E(2t).
        let e2 = o.free_propagator(2.0 * t);
        let product = [
            e[0] * e[0] + e[1] * e[2],
            e[0] * e[1] + e[1] * e[3],
            e[2] * e[0] + e[3] * e[2],
            e[2] * e[1] + e[3] * e[3],
        ];
        for (a, b) in product.iter().zip(&e2) {
            assert!((a - b).abs() < 1e-14);
        }
        // g is the response from (0, 1).
        let [g, g_dot] = o.impulse_response(t);
        assert_eq!([g, g_dot], [e[1], e[3]]);
    }

    #[test]
    fn weights_give_the_exact_response_to_a_smooth_load() {
        let nodes = LobattoNodes::new(16);
        for (omega, zeta, width, nu) in [
            (4.4, 0.005, 0.5, 11.0),
            (8.8, 0.0, 0.9, 6.0),
            (60.0, 0.02, 0.3, 3.0),
            (0.5, 0.3, 0.05, 2.0),
        ] {
            let o = oscillator(omega, zeta);
            let rule = GapRule::new(&nodes);
            let weights = StepWeights::new(width, &[o], &nodes, &rule);
            let loads: Vec<f64> = nodes
                .theta
                .iter()
                .map(|&t| (nu * t * width).cos())
                .collect();
            let mut states = vec![0.0; 2 * (nodes.theta.len() - 1)];
            weights.forced_states(&loads, &mut states);
            for m in 1..nodes.theta.len() {
                let out = &states[2 * (m - 1)..2 * m];
                let exact = exact_cosine_response(&o, nu, nodes.theta[m] * width);
                let scale = 1.0 / o.omega_squared.max(nu * nu);
                assert!(
                    (out[0] - exact[0]).abs() < 1e-12 * scale,
                    "omega {omega} node {m}: {} vs {}",
                    out[0],
                    exact[0]
                );
                assert!((out[1] - exact[1]).abs() < 1e-12 * scale * omega.max(nu));
            }
        }
    }

    #[test]
    fn a_load_switched_on_gets_the_exact_response_by_series_and_by_quadrature() {
        // A cosine load switched on at 0, over widths that turn the mode
        // by 0.01 to 6 radians; the exact response from rest against the
        // series at the end and the quadrature at the end and inside.
        for (degree, width, nu) in [(4, 0.002, 11.0), (8, 0.05, 6.0), (16, 0.5, 3.0)] {
            let nodes = LobattoNodes::new(degree);
            let rule = gauss_legendre(rest_response_points(degree));
            let series = EndResponse::new(&nodes);
            for (omega, zeta) in [(4.4, 0.005), (12.0, 0.0), (60.0, 0.02), (11.9, 0.3)] {
                let o = oscillator(omega, zeta);
                if omega * width > 6.0 {
                    continue;
                }
                let loads: Vec<f64> = (nodes.theta.iter())
                    .map(|&t| (nu * t * width).cos())
                    .collect();
                let scale = 1.0 / o.omega_squared.max(nu * nu);
                let value = 1e-12 * 0.5 * width * width + 1e-15 * scale;
                let rate = 1e-12 * width + 1e-15 * scale * omega.max(nu);
                let mut out = [0.0; 2];
                series.response(&[o], width, &loads, &mut out);
                let exact = exact_cosine_response(&o, nu, width);
                assert!(
                    (out[0] - exact[0]).abs() < value,
                    "{degree} {omega}: {out:?} {exact:?}"
                );
                assert!(
                    (out[1] - exact[1]).abs() < rate,
                    "{degree} {omega}: {out:?} {exact:?}"
                );
                let mut restricted = Vec::new();
                for fraction in [0.3, 1.0] {
                    let t = fraction * width;
                    let exact = exact_cosine_response(&o, nu, t);
                    response_from_rest(&[o], &nodes, &rule, width, &loads, t, &mut out);
                    assert!((out[0] - exact[0]).abs() < value, "{degree} {omega} at {t}");
                    assert!((out[1] - exact[1]).abs() < rate, "{degree} {omega} at {t}");
                    let (series, work) = (&series, &mut restricted);
                    series.response_at(&[o], (width, &loads), t, work, &mut out);
                    assert!((out[0] - exact[0]).abs() < value, "{degree} {omega} at {t}");
                    assert!((out[1] - exact[1]).abs() < rate, "{degree} {omega} at {t}");
                }
            }
        }
    }

    #[test]
    fn weights_of_every_degree_give_the_exact_response_to_a_smooth_load() {
        // Steps short enough for each degree: (nu h)^(P+1) / (P+1)! below rounding.
        for (degree, width) in [(4, 0.002), (8, 0.05), (16, 0.5)] {
            let nodes = LobattoNodes::new(degree);
            let rule = GapRule::new(&nodes);
            for (omega, zeta, nu) in [(4.4, 0.005, 11.0), (60.0, 0.02, 3.0)] {
                let o = oscillator(omega, zeta);
                let weights = StepWeights::new(width, &[o], &nodes, &rule);
                let loads: Vec<f64> = nodes
                    .theta
                    .iter()
                    .map(|&t| (nu * t * width).cos())
                    .collect();
                let last = nodes.theta.len() - 1;
                let mut states = vec![0.0; 2 * last];
                weights.forced_states(&loads, &mut states);
                let out = &states[2 * (last - 1)..];
                let exact = exact_cosine_response(&o, nu, width);
                // The response from rest grows like h^2 / 2 and h; the
                // exact formula cancels terms of the size of `scale`.
                let scale = 1.0 / o.omega_squared.max(nu * nu);
                let value = 1e-12 * 0.5 * width * width + 1e-15 * scale;
                let rate = 1e-12 * width + 1e-15 * scale * omega.max(nu);
                assert!(
                    (out[0] - exact[0]).abs() < value,
                    "degree {degree} omega {omega}: {} vs {}",
                    out[0],
                    exact[0]
                );
                assert!((out[1] - exact[1]).abs() < rate, "degree {degree}");
            }
        }
    }
}
