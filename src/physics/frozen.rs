//! The load `u = eta'' - q` of the stepper's nodes, split into what depends
//! on time only (evaluated once per node and step) and the part linear in
//! the deck's state (evaluated at every pass of the fixed-point iteration).
//!
//! For one walker without ports the push-through form of eq. (14)
//! ([`crate::physics::coupled`]) is linear in `(eta, eta')`:
//!
//! `x_m'' = a_0 + sum_k (c_k eta_k + d_k eta_k')`, `f = m (g - x_m'')`, `u_k = B_k f`
//!
//! with `a_0 = A^-1 (x_r'' + m C g)`,
//! `c_k = A^-1 (v^T H_k v + J_k a_s - omega_k^2 phi_k(x_s))` and
//! `d_k = A^-1 (2 J_k v - 2 zeta_k omega_k phi_k(x_s))` (eq. 13 with
//! `q` of eq. 12), `A = I + m C`. With the interaction off, or before the
//! walker's start, `u` does not depend on the state at all.
//!
//! Any number of walkers without ports: with `U = [m_c B_c]` and
//! `V^T = [Phi(x_s,c)]` over the walkers `c` with the interaction on and
//! the people standing (whose `x_s` is their point and whose `c_k`, `d_k`
//! hold the restoring terms only), the matrix of "Many walkers" is
//! `I + U V^T` and
//!
//! `u = (I + U V^T)^-1 [r_0 - sum_c m_c B_c w_c]`,
//! `r_0 = sum_j m_j B_j (g - x_r,j'')`, `w_c = sum_k (c_ck eta_k + d_ck eta_k')`
//!
//! solved either by LU factors of the `n_m x n_m` matrix or, by the
//! Woodbury identity, of the `3 N x 3 N` matrix `I + V^T U`:
//! `(I + U V^T)^-1 z = z - U (I + V^T U)^-1 V^T z`. Each node takes the
//! cheaper by its flop count (see [`Solver::cheaper`]): Woodbury while
//! `3 N` is well below `n_m`, the dense factors beyond. Loadings with
//! ports are evaluated whole at each pass. A walker whose stance foot is
//! off the deck adds nothing and is not evaluated.

use crate::physics::coupled::{added_mass_coupling, convective_coefficients, ModeCoefficients};
use crate::physics::deck::{KinkSide, ModeSample};
use crate::physics::error::SimError;
use crate::physics::gait::Reference;
use crate::physics::loads::{Loading, Scratch};
use crate::physics::solve::Lu;
use nalgebra::{Matrix3, Vector2, Vector3};

/// One node's load with its time-dependent part evaluated.
#[derive(Clone, Debug, Default)]
pub struct FrozenLoad {
    time: f64,
    /// The limit taken at a kink crossing of a footprint at `time`.
    side: KinkSide,
    kind: Kind,
    /// The load itself where it does not depend on the state.
    constant: Vec<f64>,
    /// `a_0`, `c_k` and `d_k` of the module documentation.
    com_base: Vector3<f64>,
    com_from_eta: Vec<Vector3<f64>>,
    com_from_rate: Vec<Vector3<f64>>,
    /// Many walkers: the walkers carried (interaction on) and the people
    /// standing, one entry each, laid out entry by entry and within an
    /// entry component by component over the modes (see [`Carried`]).
    carried: Carried,
    solver: Solver,
    /// The factors of `I + U V^T` (dense) or `I + V^T U` (Woodbury).
    factors: Lu,
}

/// The walkers and standing people whose mass the deck carries, at one
/// node: for entry `c`, component `i` and mode `k`, `phi_k(x_s)` at
/// `shapes[(3 c + i) n + k]`, `c_k` and `d_k` of the module documentation
/// at `coefficients[(6 c + i) n + k]` and `[(6 c + 3 + i) n + k]`, and the
/// column of `U`, `m_c B_c`, at `pushed[(3 c + i) n + k]`: each loop over
/// the modes runs over contiguous values. `components[c]`: the components
/// in which entry `c`'s column of `U` is not zero throughout (in the
/// vertical, lateral and torsional modes of a beam, the forward one is),
/// the only ones its sums need.
#[derive(Clone, Debug, Default)]
struct Carried {
    count: usize,
    shapes: Vec<f64>,
    coefficients: Vec<f64>,
    pushed: Vec<f64>,
    components: Vec<Components>,
}

/// Up to three component indices, the first `len` of `index` in use.
#[derive(Clone, Copy, Debug, Default)]
struct Components {
    len: usize,
    index: [usize; 3],
}

impl Carried {
    /// Room for one more entry on `n` modes; its index. The arrays only
    /// grow: [`Carried::set`] writes every value of an entry, and nothing
    /// reads past the first `count` entries.
    fn push(&mut self, n: usize) -> usize {
        let c = self.count;
        self.count += 1;
        grow(&mut self.shapes, 3 * n * self.count, 0.0);
        grow(&mut self.coefficients, 6 * n * self.count, 0.0);
        grow(&mut self.pushed, 3 * n * self.count, 0.0);
        grow(&mut self.components, self.count, Components::default());
        c
    }

    /// Finds entry `c`'s components once its columns of `U` are set.
    fn find_components(&mut self, n: usize, c: usize) {
        let mut found = Components::default();
        for i in 0..3 {
            let column = &self.pushed[(3 * c + i) * n..(3 * c + i + 1) * n];
            if column.iter().any(|&value| value != 0.0) {
                found.index[found.len] = i;
                found.len += 1;
            }
        }
        self.components[c] = found;
    }

    /// Entry `c`'s shapes, coefficients and column of `U` for mode `k`.
    fn set(
        &mut self,
        n: usize,
        c: usize,
        k: usize,
        shape: &Vector3<f64>,
        (from_eta, from_rate): (Vector3<f64>, Vector3<f64>),
        pushed: Vector3<f64>,
    ) {
        for i in 0..3 {
            self.shapes[(3 * c + i) * n + k] = shape[i];
            self.coefficients[(6 * c + i) * n + k] = from_eta[i];
            self.coefficients[(6 * c + 3 + i) * n + k] = from_rate[i];
            self.pushed[(3 * c + i) * n + k] = pushed[i];
        }
    }
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
enum Kind {
    #[default]
    Constant,
    OneWalker,
    ManyWalkers,
    Whole,
}

/// How a node solves the many-walker system.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Solver {
    #[default]
    Dense,
    Woodbury,
}

/// Passes of the fixed-point iteration a step typically makes, for the
/// choice of the solver.
const TYPICAL_PASSES: usize = 5;

impl Solver {
    /// The cheaper for `carried` walkers on `modes` modes, counting the
    /// multiply-adds of forming and factoring once and solving
    /// `TYPICAL_PASSES` times: dense `3 N n^2 + n^3 / 3 + p n^2`,
    /// Woodbury `9 N^2 n + 9 N^3 + p (6 N n + 9 N^2)`.
    pub fn cheaper(carried: usize, modes: usize) -> Solver {
        let (c, n, p) = (carried as f64, modes as f64, TYPICAL_PASSES as f64);
        let dense = 3.0 * c * n * n + n * n * n / 3.0 + p * n * n;
        let woodbury = 9.0 * c * c * n + 9.0 * c * c * c + p * (6.0 * c * n + 9.0 * c * c);
        if woodbury < dense {
            Solver::Woodbury
        } else {
            Solver::Dense
        }
    }
}

/// `c_k` and `d_k` of the module documentation for a footprint moving as
/// `reference`, with the shapes there: the convective factors of eq. (13)
/// and the restoring terms of eq. (12) carried through `Phi(x_s) q`.
fn state_coefficients(
    reference: &Reference,
    sample: &ModeSample,
    mode: &ModeCoefficients,
) -> (Vector3<f64>, Vector3<f64>) {
    let v = Vector2::from(reference.footprint_velocity());
    let a = Vector2::from(reference.footprint_acceleration());
    let (of_eta, of_rate) = convective_coefficients(sample, &v, &a);
    (
        of_eta - sample.value * mode.omega_squared,
        of_rate - sample.value * mode.two_zeta_omega,
    )
}

impl Loading<'_> {
    /// Evaluates at `t` what of the load does not depend on the state.
    pub fn freeze(
        &self,
        t: f64,
        side: KinkSide,
        frozen: &mut FrozenLoad,
        scratch: &mut Scratch,
    ) -> Result<(), SimError> {
        let n = self.coefficients.len();
        frozen.time = t;
        frozen.side = side;
        frozen.constant.resize(n, 0.0);
        if !self.ports.is_empty() {
            frozen.kind = Kind::Whole;
            return Ok(());
        }
        if !self.one_walker_alone() {
            return self.freeze_walkers(t, side, frozen, scratch);
        }
        let walker = &self.walkers[0];
        frozen.kind = Kind::Constant;
        let Some(motion) = walker.loading_motion() else {
            frozen.constant.fill(0.0);
            return Ok(());
        };
        let reference = motion.reference(t);
        if !walker.interaction {
            let force = (walker.gravity - Vector3::from(reference.acceleration)) * walker.mass;
            for (u, row) in frozen.constant.iter_mut().zip(&walker.rows) {
                *u = row.dot(&force);
            }
            return Ok(());
        }
        frozen.kind = Kind::OneWalker;
        let samples = scratch.samples();
        let heading = reference.footprint_velocity()[0];
        (self.deck).evaluate_moving(reference.footprint(), heading, side, samples);
        let coupling = added_mass_coupling(samples, &walker.rows, walker.mass);
        let inverse = (Matrix3::identity() + coupling)
            .try_inverse()
            .ok_or(SimError::SingularAddedMass { time: t })?;
        // `f_r` of eq. (13) at rest is `x_r''`.
        let free_com = Vector3::from(reference.acceleration);
        frozen.com_base = inverse * (free_com + coupling * walker.gravity);
        frozen.com_from_eta.resize(n, Vector3::zeros());
        frozen.com_from_rate.resize(n, Vector3::zeros());
        for (k, (sample, mode)) in samples.iter().zip(self.coefficients).enumerate() {
            let (from_eta, from_rate) = state_coefficients(&reference, sample, mode);
            frozen.com_from_eta[k] = inverse * from_eta;
            frozen.com_from_rate[k] = inverse * from_rate;
        }
        Ok(())
    }

    /// [`Loading::freeze`] for any number of walkers and no ports.
    fn freeze_walkers(
        &self,
        t: f64,
        side: KinkSide,
        frozen: &mut FrozenLoad,
        scratch: &mut Scratch,
    ) -> Result<(), SimError> {
        let n = self.coefficients.len();
        frozen.constant.fill(0.0);
        let carried = &mut frozen.carried;
        carried.count = 0;
        for walker in self.walkers {
            let Some(motion) = walker.loading_motion() else {
                continue;
            };
            let reference = motion.reference(t);
            let force = (walker.gravity - Vector3::from(reference.acceleration)) * walker.mass;
            for (u, row) in frozen.constant.iter_mut().zip(&walker.rows) {
                *u += row.dot(&force);
            }
            if !(walker.interaction && walker.mass != 0.0) {
                continue;
            }
            let c = carried.push(n);
            let samples = scratch.samples();
            let heading = reference.footprint_velocity()[0];
            (self.deck).evaluate_moving(reference.footprint(), heading, side, samples);
            let modes = samples.iter().zip(self.coefficients).zip(&walker.rows);
            for (k, ((sample, mode), row)) in modes.enumerate() {
                let coefficients = state_coefficients(&reference, sample, mode);
                carried.set(n, c, k, &sample.value, coefficients, row * walker.mass);
            }
            carried.find_components(n, c);
        }
        for person in self.standing {
            for (u, row) in frozen.constant.iter_mut().zip(&person.rows) {
                *u += row.dot(&person.weight);
            }
            let c = carried.push(n);
            let modes = (person.at_point.iter().zip(self.coefficients)).zip(&person.rows);
            for (k, ((sample, mode), row)) in modes.enumerate() {
                let coefficients = (
                    -sample.value * mode.omega_squared,
                    -sample.value * mode.two_zeta_omega,
                );
                carried.set(n, c, k, &sample.value, coefficients, row * person.mass);
            }
            carried.find_components(n, c);
        }
        let count = carried.count;
        if count == 0 {
            frozen.kind = Kind::Constant;
            return Ok(());
        }
        frozen.kind = Kind::ManyWalkers;
        frozen.solver = if self.push_through {
            Solver::cheaper(count, n)
        } else {
            Solver::Dense
        };
        let matrix = &mut scratch.matrix_space();
        let (shapes, pushed) = (&carried.shapes[..3 * n * count], &carried.pushed);
        let factored = match frozen.solver {
            Solver::Dense => {
                // I + U V^T, n x n: a rank-3 update per entry, row by row.
                matrix.clear();
                matrix.resize(n * n, 0.0);
                for k in 0..n {
                    matrix[k * n + k] = 1.0;
                }
                let entries = shapes.chunks_exact(3 * n).zip(pushed.chunks_exact(3 * n));
                for ((phi, u), components) in entries.zip(&carried.components) {
                    let phi = move |i: usize| &phi[components.index[i] * n..][..n];
                    let u = move |i: usize| &u[components.index[i] * n..][..n];
                    let rows = matrix.chunks_exact_mut(n).enumerate();
                    match components.len {
                        3 => {
                            let (phi_0, phi_1, phi_2) = (phi(0), phi(1), phi(2));
                            let (u_0, u_1, u_2) = (u(0), u(1), u(2));
                            for (k, row) in rows {
                                let (a, b, c) = (u_0[k], u_1[k], u_2[k]);
                                for (l, entry) in row.iter_mut().enumerate() {
                                    *entry += a * phi_0[l] + b * phi_1[l] + c * phi_2[l];
                                }
                            }
                        }
                        2 => {
                            let (phi_0, phi_1, u_0, u_1) = (phi(0), phi(1), u(0), u(1));
                            for (k, row) in rows {
                                let (a, b) = (u_0[k], u_1[k]);
                                for (l, entry) in row.iter_mut().enumerate() {
                                    *entry += a * phi_0[l] + b * phi_1[l];
                                }
                            }
                        }
                        1 => {
                            let (phi_0, u_0) = (phi(0), u(0));
                            for (k, row) in rows {
                                let a = u_0[k];
                                for (entry, phi) in row.iter_mut().zip(phi_0) {
                                    *entry += a * phi;
                                }
                            }
                        }
                        _ => {}
                    }
                }
                frozen.factors.factor(n, matrix)
            }
            Solver::Woodbury => {
                // I + V^T U, 3N x 3N: entry (3 a + i, 3 b + j) is the dot
                // product of row 3 a + i of V^T and column 3 b + j of U.
                let size = 3 * count;
                matrix.clear();
                matrix.resize(size * size, 0.0);
                for (i, row) in matrix.chunks_exact_mut(size).enumerate() {
                    let left = &shapes[i * n..(i + 1) * n];
                    for (j, entry) in row.iter_mut().enumerate() {
                        let right = &pushed[j * n..(j + 1) * n];
                        let dot: f64 = left.iter().zip(right).map(|(a, b)| a * b).sum();
                        *entry = dot + if i == j { 1.0 } else { 0.0 };
                    }
                }
                frozen.factors.factor(size, matrix)
            }
        };
        if !factored {
            return Err(SimError::SingularAddedMass { time: t });
        }
        Ok(())
    }

    /// `u` at the frozen node for the state `(eta, eta')`.
    pub fn frozen_load(
        &self,
        frozen: &FrozenLoad,
        eta: &[f64],
        eta_dot: &[f64],
        u: &mut [f64],
        scratch: &mut Scratch,
    ) -> Result<(), SimError> {
        match frozen.kind {
            Kind::Constant => u.copy_from_slice(&frozen.constant),
            Kind::OneWalker => {
                let walker = &self.walkers[0];
                let mut com = frozen.com_base;
                for k in 0..u.len() {
                    com += frozen.com_from_eta[k] * eta[k] + frozen.com_from_rate[k] * eta_dot[k];
                }
                let force = (walker.gravity - com) * walker.mass;
                for (u, row) in u.iter_mut().zip(&walker.rows) {
                    *u = row.dot(&force);
                }
            }
            Kind::ManyWalkers => {
                let n = u.len();
                u.copy_from_slice(&frozen.constant);
                let carried = &frozen.carried;
                let count = carried.count;
                let coefficients = carried.coefficients[..6 * n * count].chunks_exact(6 * n);
                let entries = coefficients.zip(carried.pushed.chunks_exact(3 * n));
                for ((coefficients, pushed), components) in entries.zip(&carried.components) {
                    // w_c = sum_k (c_k eta_k + d_k eta_k'), then u -= m_c B_c w_c,
                    // in the components where m_c B_c is not zero.
                    let mut w = [0.0; 3];
                    let index = &components.index[..components.len];
                    for (w, &i) in w.iter_mut().zip(index) {
                        let of_eta = &coefficients[i * n..(i + 1) * n];
                        let of_rate = &coefficients[(3 + i) * n..(4 + i) * n];
                        *w = dot(of_eta, eta) + dot(of_rate, eta_dot);
                    }
                    let column = move |i: usize| &pushed[components.index[i] * n..][..n];
                    match components.len {
                        3 => {
                            let (u_0, u_1, u_2) = (column(0), column(1), column(2));
                            for k in 0..n {
                                u[k] -= u_0[k] * w[0] + u_1[k] * w[1] + u_2[k] * w[2];
                            }
                        }
                        2 => {
                            let (u_0, u_1) = (column(0), column(1));
                            for k in 0..n {
                                u[k] -= u_0[k] * w[0] + u_1[k] * w[1];
                            }
                        }
                        1 => {
                            for (u, c) in u.iter_mut().zip(column(0)) {
                                *u -= c * w[0];
                            }
                        }
                        _ => {}
                    }
                }
                match frozen.solver {
                    Solver::Dense => frozen.factors.solve(u),
                    Solver::Woodbury => {
                        // z - U (I + V^T U)^-1 V^T z.
                        let projected = scratch.rhs_space();
                        projected.clear();
                        let shapes = &carried.shapes[..3 * n * count];
                        projected.extend(shapes.chunks_exact(n).map(|phi| dot(phi, u)));
                        frozen.factors.solve(projected);
                        let pushed = &carried.pushed[..3 * n * count];
                        for (column, &y) in pushed.chunks_exact(n).zip(projected.iter()) {
                            for (u, c) in u.iter_mut().zip(column) {
                                *u -= c * y;
                            }
                        }
                    }
                }
            }
            Kind::Whole => {
                self.accelerations((frozen.time, frozen.side), eta, eta_dot, u, scratch, None)?;
                for (k, mode) in self.coefficients.iter().enumerate() {
                    u[k] -= mode.restoring(eta[k], eta_dot[k]);
                }
            }
        }
        Ok(())
    }
}

/// Lengthens `values` to `len` with `fill` if it is shorter.
fn grow<T: Clone>(values: &mut Vec<T>, len: usize, fill: T) {
    if values.len() < len {
        values.resize(len, fill);
    }
}

/// `a . b` over the shorter, in two interleaved sums (which the compiler
/// keeps in one vector register).
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let (mut even, mut odd) = (0.0, 0.0);
    let (pairs_a, pairs_b) = (a.chunks_exact(2), b.chunks_exact(2));
    let (last_a, last_b) = (pairs_a.remainder(), pairs_b.remainder());
    for (x, y) in pairs_a.zip(pairs_b) {
        even += x[0] * y[0];
        odd += x[1] * y[1];
    }
    if let (Some(x), Some(y)) = (last_a.first(), last_b.first()) {
        even += x * y;
    }
    even + odd
}
