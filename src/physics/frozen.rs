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
//! `U` and `V` keep only the columns in which `m_c B_c` is not zero (in
//! vertical modes alone, one per entry instead of three): `S` of them, at
//! most `3 N`. The system is solved either by LU factors of the
//! `n_m x n_m` matrix or, by the Woodbury identity, of the `S x S` matrix
//! `I + V^T U`: `(I + U V^T)^-1 z = z - U (I + V^T U)^-1 V^T z`. Each node
//! takes the cheaper by its flop count (see [`Solver::cheaper`]): Woodbury
//! while `S` is well below `n_m`, the dense factors beyond. Loadings with
//! ports are evaluated whole at each pass. A walker whose stance foot is
//! off the deck adds nothing and is not evaluated.

use crate::physics::coupled::{added_mass_coupling, convective_coefficients, ModeCoefficients};
use crate::physics::deck::{KinkSide, ModeSample};
use crate::physics::error::SimError;
use crate::physics::gait::Reference;
use crate::physics::heading::HeadedMotion;
use crate::physics::loads::{ActiveWalker, Loading, Scratch, ShareKey};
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
    /// standing, one entry each, as the columns of `U` and `V` they add
    /// (see [`Carried`]).
    carried: Carried,
    solver: Solver,
    /// The factors of `I + U V^T` (dense) or `I + V^T U` (Woodbury).
    factors: Lu,
    /// Each walker's own part, where a later node may take it over.
    kept: Kept,
}

/// Each walker's own part of a node with many walkers, kept for the
/// first node of the next step: the engine freezes the same instant again
/// after a break, though only the walkers the break concerns have changed.
/// A part depends on the instant and on the walker's share alone (and on
/// the side of a kink the footprint is on, if it is on one), so a part
/// taken over is the part a fresh freeze would make, to the bit.
#[derive(Clone, Debug, Default)]
struct Kept {
    /// Whether the parts below are this node's.
    valid: bool,
    /// Walker `j`'s part, `None` if it does not load the deck.
    walkers: Vec<Option<KeptWalker>>,
    /// Walker `j`'s term of the constant load at `[j n..(j + 1) n]`.
    constants: Vec<f64>,
}

#[derive(Clone, Copy, Debug)]
struct KeptWalker {
    /// The share the part was made from.
    key: ShareKey,
    /// The part's entry in `carried`, if it adds columns.
    entry: Option<usize>,
    /// Whether the side of a kink did not matter (the footprint was on
    /// none, or the part has no shapes).
    side_free: bool,
}

/// What a node's freeze does with the walkers' parts (see [`Kept`]).
#[derive(Clone, Copy, Debug, Default)]
pub enum Reuse<'a> {
    /// Makes every part afresh.
    #[default]
    Afresh,
    /// Keeps its parts for a later node at the same instant.
    Keep,
    /// Takes over what this earlier node kept, where it is of the same instant.
    From(&'a FrozenLoad),
}

/// The walkers and standing people whose mass the deck carries, at one
/// node, as the columns of `U` and `V` they add: an entry adds one column
/// per component (`x`, `y`, `z`) in which its column of `U`, `m_c B_c`,
/// is not zero throughout, and only those (in the vertical, lateral and
/// torsional modes of a beam the forward one is; in vertical modes alone
/// only `z` is left). For column `j` and mode `k`: `phi_k(x_s)` at
/// `shapes[j n + k]`, `m_c B_c` at `pushed[j n + k]`, and `c_k` and `d_k`
/// of the module documentation at `coefficients[2 j n + k]` and
/// `[(2 j + 1) n + k]`, so that each loop over the modes runs over
/// contiguous values. `entries[c]`: entry `c`'s columns.
#[derive(Clone, Debug, Default)]
struct Carried {
    count: usize,
    columns: usize,
    shapes: Vec<f64>,
    coefficients: Vec<f64>,
    pushed: Vec<f64>,
    entries: Vec<Columns>,
}

impl Carried {
    /// Starts the node afresh with no entries. The arrays only grow: every
    /// value of a column is written before it is read.
    fn clear(&mut self) {
        self.count = 0;
        self.columns = 0;
    }

    /// One more entry on `n` modes with the columns of `U` of `pushed`:
    /// the columns it adds, each with its component. The caller fills
    /// their shapes and coefficients.
    fn push(&mut self, n: usize, pushed: &PushedColumns) -> Columns {
        let used = Columns {
            first: self.columns,
            ..pushed.columns
        };
        self.columns += used.len;
        grow(&mut self.shapes, self.columns * n, 0.0);
        grow(&mut self.coefficients, 2 * self.columns * n, 0.0);
        grow(&mut self.pushed, self.columns * n, 0.0);
        grow(&mut self.entries, self.count + 1, Columns::default());
        self.entries[self.count] = used;
        self.count += 1;
        self.pushed[used.first * n..][..used.len * n].copy_from_slice(&pushed.values);
        used
    }

    /// The columns from `first` on get the shape values, `c_k` and `d_k`
    /// of the columns `from` of `source`.
    fn copy_columns(&mut self, n: usize, first: usize, source: &Carried, from: Columns) {
        let (from, len) = (from.first, from.len);
        self.shapes[first * n..][..len * n].copy_from_slice(&source.shapes[from * n..][..len * n]);
        self.coefficients[2 * first * n..][..2 * len * n]
            .copy_from_slice(&source.coefficients[2 * from * n..][..2 * len * n]);
    }

    /// Column `j`'s shape values, `c_k` and `d_k`, one per mode, to fill.
    fn column_mut(&mut self, n: usize, j: usize) -> impl Iterator<Item = ColumnEntry<'_>> {
        let (of_eta, of_rate) = self.coefficients[2 * j * n..][..2 * n].split_at_mut(n);
        let shapes = self.shapes[j * n..][..n].iter_mut();
        shapes.zip(of_eta.iter_mut().zip(of_rate))
    }
}

/// The columns of `U` of one walker in one step, or of one person
/// standing: `m B`, component by component, for the components in which
/// it is not zero for some mode (see [`Carried`]). Made when the share is.
#[derive(Clone, Debug, Default)]
pub struct PushedColumns {
    /// The components kept (`first` unused).
    columns: Columns,
    /// Component `columns.component[j]` of `m B_k` at `j n + k`.
    values: Vec<f64>,
}

impl PushedColumns {
    /// The columns of `mass` times `rows`, one row of `B` per mode.
    pub fn new(rows: &[Vector3<f64>], mass: f64) -> Self {
        let mut pushed = Self::default();
        pushed.set(rows, mass);
        pushed
    }

    /// Remakes these columns for `mass` times `rows`, in place.
    pub fn set(&mut self, rows: &[Vector3<f64>], mass: f64) {
        self.columns = Columns::default();
        for i in 0..3 {
            if rows.iter().any(|row| row[i] * mass != 0.0) {
                self.columns.component[self.columns.len] = i;
                self.columns.len += 1;
            }
        }
        self.values.clear();
        for &i in self.columns.components() {
            self.values.extend(rows.iter().map(|row| row[i] * mass));
        }
    }
}

/// Where mode `k` of a column keeps its shape value, `c_k` and `d_k`.
type ColumnEntry<'a> = (&'a mut f64, (&'a mut f64, &'a mut f64));

/// The columns an entry adds ([`Carried::push`]): `first..first + len`,
/// column `first + j` for component `component[j]` of its force.
#[derive(Clone, Copy, Debug, Default)]
struct Columns {
    first: usize,
    len: usize,
    component: [usize; 3],
}

impl Columns {
    fn components(&self) -> &[usize] {
        &self.component[..self.len]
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
    /// The cheaper for `columns` columns of `U` (up to three per walker
    /// carried or person standing) on `modes` modes, counting the
    /// multiply-adds of forming and factoring once and solving
    /// `TYPICAL_PASSES` times: dense `S n^2 + n^3 / 3 + p n^2`, Woodbury
    /// `S^2 n + S^3 + p (2 S n + S^2)`.
    pub fn cheaper(columns: usize, modes: usize) -> Solver {
        let (s, n, p) = (columns as f64, modes as f64, TYPICAL_PASSES as f64);
        let dense = s * n * n + n * n * n / 3.0 + p * n * n;
        let woodbury = s * s * n + s * s * s + p * (2.0 * s * n + s * s);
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

/// Component `i` of [`state_coefficients`], alone, for a footprint moving
/// at `v` with acceleration `a`.
fn component_coefficients(
    (v, a): (Vector2<f64>, Vector2<f64>),
    sample: &ModeSample,
    mode: &ModeCoefficients,
    i: usize,
) -> (f64, f64) {
    let gradient = sample.gradient.row(i);
    let curvature = v.dot(&(sample.hessian[i] * v));
    (
        curvature + gradient.dot(&a.transpose()) - sample.value[i] * mode.omega_squared,
        gradient.dot(&v.transpose()) * 2.0 - sample.value[i] * mode.two_zeta_omega,
    )
}

impl FrozenLoad {
    /// Drops the walkers' parts this node keeps: no later node takes them over.
    pub fn forget(&mut self) {
        self.kept.valid = false;
    }

    /// Walker `w`'s kept `part`, for `walker`'s share, added to a later
    /// node's `constant` and `carried`.
    fn hand_over(
        &self,
        w: usize,
        part: KeptWalker,
        walker: &ActiveWalker,
        constant: &mut [f64],
        carried: &mut Carried,
    ) {
        let n = constant.len();
        let terms = &self.kept.constants[w * n..(w + 1) * n];
        add_terms(constant, None, terms.iter().copied());
        if let Some(c) = part.entry {
            let from = self.carried.entries[c];
            let columns = carried.push(n, &walker.pushed);
            debug_assert_eq!(columns.len, from.len, "the same share's columns");
            carried.copy_columns(n, columns.first, &self.carried, from);
        }
    }
}

impl Loading<'_> {
    /// Evaluates at `t` what of the load does not depend on the state,
    /// taking over what `reuse.from` holds of it at the same instant.
    pub fn freeze(
        &self,
        t: f64,
        side: KinkSide,
        frozen: &mut FrozenLoad,
        reuse: Reuse<'_>,
        scratch: &mut Scratch,
    ) -> Result<(), SimError> {
        let n = self.coefficients.len();
        frozen.time = t;
        frozen.side = side;
        frozen.constant.resize(n, 0.0);
        frozen.kept.valid = false;
        if !self.ports.is_empty() {
            frozen.kind = Kind::Whole;
            return Ok(());
        }
        if !self.one_walker_alone() {
            return self.freeze_walkers(t, side, frozen, reuse, scratch);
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

    /// Walker `walker`'s part at `t`, on `side` of a kink, made afresh:
    /// its terms of the constant load added to `constant`, its columns
    /// pushed onto `carried` if it adds any. With `kept`, the terms are
    /// kept there and the part is described for a later node.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn fresh_part(
        &self,
        walker: &ActiveWalker,
        motion: &HeadedMotion,
        (t, side): (f64, KinkSide),
        constant: &mut [f64],
        kept: Option<&mut [f64]>,
        carried: &mut Carried,
        scratch: &mut Scratch,
    ) -> Option<KeptWalker> {
        let reference = motion.reference(t);
        let force = (walker.gravity - Vector3::from(reference.acceleration)) * walker.mass;
        let values = walker.rows.iter().map(|row| row.dot(&force));
        let keep = kept.is_some();
        add_terms(constant, kept, values);
        let entry = (walker.interaction && walker.mass != 0.0)
            .then(|| self.carry(walker, &reference, side, carried, scratch));
        keep.then(|| {
            let heading = reference.footprint_velocity()[0];
            let on_kink = self.deck.kink_under(reference.footprint()[0], heading);
            KeptWalker {
                key: walker.key(),
                entry,
                side_free: entry.is_none() || on_kink.is_none(),
            }
        })
    }

    /// The columns of walker `walker` moving as `reference`, pushed onto
    /// `carried`: its entry there.
    #[inline(always)]
    fn carry(
        &self,
        walker: &ActiveWalker,
        reference: &Reference,
        side: KinkSide,
        carried: &mut Carried,
        scratch: &mut Scratch,
    ) -> usize {
        let n = self.coefficients.len();
        let columns = carried.push(n, &walker.pushed);
        let samples = scratch.samples();
        let heading = reference.footprint_velocity()[0];
        (self.deck).evaluate_moving(reference.footprint(), heading, side, samples);
        let motion = (
            Vector2::from(reference.footprint_velocity()),
            Vector2::from(reference.footprint_acceleration()),
        );
        for (j, &i) in columns.components().iter().enumerate() {
            let modes = samples.iter().zip(self.coefficients);
            for ((sample, mode), (shape, (of_eta, of_rate))) in
                modes.zip(carried.column_mut(n, columns.first + j))
            {
                *shape = sample.value[i];
                (*of_eta, *of_rate) = component_coefficients(motion, sample, mode, i);
            }
        }
        carried.count - 1
    }

    /// [`Loading::freeze`] for any number of walkers and no ports.
    fn freeze_walkers(
        &self,
        t: f64,
        side: KinkSide,
        frozen: &mut FrozenLoad,
        reuse: Reuse<'_>,
        scratch: &mut Scratch,
    ) -> Result<(), SimError> {
        let n = self.coefficients.len();
        let earlier = match reuse {
            Reuse::From(earlier) if earlier.kept.valid && earlier.time.to_bits() == t.to_bits() => {
                Some(earlier)
            }
            _ => None,
        };
        let keep = matches!(reuse, Reuse::Keep);
        frozen.constant.fill(0.0);
        let (constant, carried, kept) =
            (&mut frozen.constant, &mut frozen.carried, &mut frozen.kept);
        carried.clear();
        if keep {
            kept.walkers.clear();
            grow(&mut kept.constants, self.walkers.len() * n, 0.0);
        }
        let loading = self.walkers.iter().enumerate();
        let loading = loading.filter_map(|(w, walker)| Some((w, walker, walker.loading_motion()?)));
        let at = (t, side);
        match earlier {
            // Most nodes neither take over nor keep: the walkers afresh.
            None if !keep => {
                for (_, walker, motion) in loading {
                    self.fresh_part(walker, motion, at, constant, None, carried, scratch);
                }
            }
            None => {
                kept.walkers.resize(self.walkers.len(), None);
                for (w, walker, motion) in loading {
                    let terms = Some(&mut kept.constants[w * n..(w + 1) * n]);
                    kept.walkers[w] =
                        self.fresh_part(walker, motion, at, constant, terms, carried, scratch);
                }
            }
            Some(earlier) => {
                for (w, walker, motion) in loading {
                    let part = earlier.kept.walkers.get(w).copied().flatten();
                    match part.filter(|part| part.side_free && part.key == walker.key()) {
                        Some(part) => earlier.hand_over(w, part, walker, constant, carried),
                        None => {
                            self.fresh_part(walker, motion, at, constant, None, carried, scratch);
                        }
                    }
                }
            }
        }
        kept.valid = keep;
        for person in self.standing {
            for (u, row) in frozen.constant.iter_mut().zip(&person.rows) {
                *u += row.dot(&person.weight);
            }
            let columns = carried.push(n, &person.pushed);
            for (j, &i) in columns.components().iter().enumerate() {
                let modes = person.at_point.iter().zip(self.coefficients);
                for ((sample, mode), (shape, (of_eta, of_rate))) in
                    modes.zip(carried.column_mut(n, columns.first + j))
                {
                    let value = sample.value[i];
                    (*shape, *of_eta, *of_rate) = (
                        value,
                        -value * mode.omega_squared,
                        -value * mode.two_zeta_omega,
                    );
                }
            }
        }
        let count = carried.count;
        if count == 0 {
            frozen.kind = Kind::Constant;
            return Ok(());
        }
        frozen.kind = Kind::ManyWalkers;
        let columns = carried.columns;
        frozen.solver = if self.push_through {
            Solver::cheaper(columns, n)
        } else {
            Solver::Dense
        };
        let matrix = &mut scratch.matrix_space();
        let (shapes, pushed) = (
            &carried.shapes[..n * columns],
            &carried.pushed[..n * columns],
        );
        let factored = match frozen.solver {
            Solver::Dense => {
                // I + U V^T, n x n: a rank-1 to rank-3 update per entry,
                // row by row.
                matrix.clear();
                matrix.resize(n * n, 0.0);
                for k in 0..n {
                    matrix[k * n + k] = 1.0;
                }
                for entry in &carried.entries[..count] {
                    let phi = move |j: usize| &shapes[(entry.first + j) * n..][..n];
                    let u = move |j: usize| &pushed[(entry.first + j) * n..][..n];
                    let rows = matrix.chunks_exact_mut(n).enumerate();
                    match entry.len {
                        3 => {
                            let (phi_0, phi_1, phi_2) = (phi(0), phi(1), phi(2));
                            let (u_0, u_1, u_2) = (u(0), u(1), u(2));
                            for (k, row) in rows {
                                let (a, b, c) = (u_0[k], u_1[k], u_2[k]);
                                let columns = phi_0.iter().zip(phi_1).zip(phi_2);
                                for (entry, ((p_0, p_1), p_2)) in row.iter_mut().zip(columns) {
                                    *entry += a * p_0 + b * p_1 + c * p_2;
                                }
                            }
                        }
                        2 => {
                            let (phi_0, phi_1, u_0, u_1) = (phi(0), phi(1), u(0), u(1));
                            for (k, row) in rows {
                                let (a, b) = (u_0[k], u_1[k]);
                                for (entry, (p_0, p_1)) in
                                    row.iter_mut().zip(phi_0.iter().zip(phi_1))
                                {
                                    *entry += a * p_0 + b * p_1;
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
                // I + V^T U over the columns: entry (i, j) is the dot
                // product of row i of V^T and column j of U.
                matrix.clear();
                matrix.resize(columns * columns, 0.0);
                for (i, row) in matrix.chunks_exact_mut(columns).enumerate() {
                    let left = &shapes[i * n..(i + 1) * n];
                    for (j, entry) in row.iter_mut().enumerate() {
                        let right = &pushed[j * n..(j + 1) * n];
                        let dot: f64 = left.iter().zip(right).map(|(a, b)| a * b).sum();
                        *entry = dot + if i == j { 1.0 } else { 0.0 };
                    }
                }
                frozen.factors.factor(columns, matrix)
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
                let columns = carried.columns;
                let (coefficients, pushed) = (&carried.coefficients, &carried.pushed);
                for entry in &carried.entries[..carried.count] {
                    // w_c = sum_k (c_k eta_k + d_k eta_k'), then u -= m_c B_c w_c,
                    // over the entry's columns.
                    let mut w = [0.0; 3];
                    for (j, w) in w.iter_mut().enumerate().take(entry.len) {
                        let of_eta = &coefficients[2 * (entry.first + j) * n..][..n];
                        let of_rate = &coefficients[(2 * (entry.first + j) + 1) * n..][..n];
                        *w = dot(of_eta, eta) + dot(of_rate, eta_dot);
                    }
                    let column = move |j: usize| &pushed[(entry.first + j) * n..][..n];
                    match entry.len {
                        3 => {
                            let (u_0, u_1, u_2) = (column(0), column(1), column(2));
                            let columns = u_0.iter().zip(u_1).zip(u_2);
                            for (u, ((c_0, c_1), c_2)) in u.iter_mut().zip(columns) {
                                *u -= c_0 * w[0] + c_1 * w[1] + c_2 * w[2];
                            }
                        }
                        2 => {
                            let (u_0, u_1) = (column(0), column(1));
                            for (u, (c_0, c_1)) in u.iter_mut().zip(u_0.iter().zip(u_1)) {
                                *u -= c_0 * w[0] + c_1 * w[1];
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
                        let shapes = &carried.shapes[..n * columns];
                        projected.extend(shapes.chunks_exact(n).map(|phi| dot(phi, u)));
                        frozen.factors.solve(projected);
                        let pushed = &pushed[..n * columns];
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

/// Adds `values` to `constant`, and keeps them in `kept` if given.
fn add_terms(constant: &mut [f64], kept: Option<&mut [f64]>, values: impl Iterator<Item = f64>) {
    match kept {
        Some(kept) => {
            for ((u, kept), value) in constant.iter_mut().zip(kept).zip(values) {
                *kept = value;
                *u += value;
            }
        }
        None => constant
            .iter_mut()
            .zip(values)
            .for_each(|(u, value)| *u += value),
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

#[cfg(test)]
mod tests;
