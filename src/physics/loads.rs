//! The right-hand side of the deck with its walkers and ports: `eta''` from
//! `(t, eta, eta')` (MODEL.md, "Many walkers", divided through by `M`):
//!
//! `[I + sum_j m_j B_j Phi(x_s,j)] eta'' = q + sum_j B_j m_j (g - f_r,j) + sum_p B_p (F_p - m_p C_p)`
//!
//! with `B_j = diag(1/M_k) Phi(r_j)^T`, `q = -2 Z Omega eta' - Omega^2 eta`,
//! `f_r,j` of eq. (13) for walker `j` and, for a port `p`, the extrapolated
//! force `F_p`, the mass `m_p` riding at its footprint and the convective
//! acceleration `C_p` there (see [`crate::physics::ports`]). A walker with
//! the interaction off adds `B_j m_j (g - x_r,j'')` and nothing on the left.
//! A standing person adds `B_s m_s g` on the right and `m_s B_s Phi(p_s)`
//! on the left ([`crate::physics::standing`]). A walker whose stance foot
//! is off the deck has `B_j = 0` and is left out of the solve. One walker,
//! nobody standing and no port is eq. (14), solved by the 3x3 push-through
//! form of [`crate::physics::coupled`]; anything else by a dense solve.

use crate::physics::coupled::{
    convective_acceleration, free_accelerations, influence, moving_force_accelerations,
    reference_acceleration, walking_accelerations, Contact, ModeCoefficients,
};
use crate::physics::deck::{KinkSide, ModalDeck, ModeSample};
use crate::physics::error::SimError;
use crate::physics::frozen::PushedColumns;
use crate::physics::heading::{HeadedMotion, WalkerFrame};
use crate::physics::ports::Ports;
use crate::physics::solve::solve_in_place;
use crate::physics::standing::StandingLoad;
use crate::physics::walker::{Walker, WalkerSetup};
use nalgebra::Vector3;
use std::sync::atomic::{AtomicU64, Ordering};

/// A walker's share of the right-hand side during one step of its schedule.
#[derive(Clone, Debug)]
pub struct ActiveWalker {
    /// The reference motion of the step under way, in the deck frame;
    /// `None` before the start.
    pub motion: Option<HeadedMotion>,
    /// Whether the stance foot of the step under way is on the deck: only
    /// then does the walker load it (`B_j` is zero otherwise).
    pub on_deck: bool,
    /// How the walker's own frame lies on the deck.
    pub frame: WalkerFrame,
    pub mass: f64,
    pub interaction: bool,
    pub gravity: Vector3<f64>,
    /// Rows of `B_j` at the stance foot (zero before the start).
    pub rows: Vec<Vector3<f64>>,
    /// `m_j B_j` as the columns of `U` it adds to the many-walker system.
    pub pushed: PushedColumns,
    /// The schedule this share was last made for: an update with the same
    /// schedule and mass changes nothing and is skipped.
    schedule: Option<Walker>,
    /// Which making of a share this is (see [`ActiveWalker::key`]).
    made: u64,
}

/// Counts the makings of shares, so that each has a key of its own.
static MAKINGS: AtomicU64 = AtomicU64::new(0);

impl ActiveWalker {
    /// `walker`'s share in its current step; `at_foot` is work space of
    /// one sample per mode.
    pub fn new(
        walker: &Walker,
        mass: f64,
        setup: &WalkerSetup,
        frame: WalkerFrame,
        deck: &ModalDeck,
        coefficients: &[ModeCoefficients],
        at_foot: &mut [ModeSample],
    ) -> Self {
        let mut active = Self {
            motion: None,
            on_deck: false,
            frame,
            mass,
            interaction: setup.interaction,
            gravity: Vector3::new(0.0, 0.0, -setup.gravity),
            rows: vec![Vector3::zeros(); coefficients.len()],
            pushed: PushedColumns::default(),
            schedule: None,
            made: 0,
        };
        active.update(walker, mass, deck, coefficients, at_foot);
        active
    }

    /// The share of the same walker in its current step, with `mass`, on
    /// the same deck; `at_foot` is work space of one sample per mode.
    pub fn update(
        &mut self,
        walker: &Walker,
        mass: f64,
        deck: &ModalDeck,
        coefficients: &[ModeCoefficients],
        at_foot: &mut [ModeSample],
    ) {
        if self.made_for(walker, mass) {
            return;
        }
        self.schedule = Some(*walker);
        self.made = MAKINGS.fetch_add(1, Ordering::Relaxed) + 1;
        self.mass = mass;
        self.motion = None;
        self.on_deck = false;
        self.rows.fill(Vector3::zeros());
        if walker.started {
            let step = walker.current_step();
            let [x, y] = self.frame.stance_foot(&step);
            self.on_deck = deck.shapes().contains(x, y);
            if self.on_deck {
                deck.shapes().evaluate(x, y, at_foot);
                influence(coefficients, at_foot, &mut self.rows);
            }
            self.motion = Some(self.frame.motion(&step));
        }
        self.pushed.set(&self.rows, mass);
    }

    /// Whether this is the share [`ActiveWalker::update`] would make for
    /// `walker` with `mass` (the same walker, deck and frame assumed).
    pub fn made_for(&self, walker: &Walker, mass: f64) -> bool {
        self.schedule == Some(*walker) && self.mass.to_bits() == mass.to_bits()
    }

    /// This making of the share: only a share and its copies have its key,
    /// and a share keeps it until an update changes it.
    pub fn key(&self) -> ShareKey {
        ShareKey(self.made)
    }

    /// The reference motion while the walker loads the deck.
    pub fn loading_motion(&self) -> Option<&HeadedMotion> {
        self.motion.as_ref().filter(|_| self.on_deck)
    }

    /// Adds `sign B_j m_j (g - x_r'')` at `t` to `u`: the share of a walker
    /// with the interaction off (MODEL.md "Many walkers"), zero while it
    /// does not load the deck. Valid past the end of its step, continued
    /// smoothly: a jump's share before the change is taken after it.
    pub fn add_free_load(&self, t: f64, sign: f64, u: &mut [f64]) {
        let Some(motion) = self.loading_motion() else {
            return;
        };
        let reference = motion.reference(t);
        let force = (self.gravity - Vector3::from(reference.acceleration)) * (sign * self.mass);
        for (u, row) in u.iter_mut().zip(&self.rows) {
            *u += row.dot(&force);
        }
    }
}

/// See [`ActiveWalker::key`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ShareKey(u64);

/// Work space of the right-hand side.
#[derive(Clone, Debug)]
pub struct Scratch {
    samples: Vec<ModeSample>,
    /// The shapes at each walker's footprint (walker-major).
    footprints: Vec<ModeSample>,
    /// Each walker's `f_r` of eq. (13).
    reference_accelerations: Vec<Vector3<f64>>,
    matrix: Vec<f64>,
    rhs: Vec<f64>,
}

impl Scratch {
    /// One sample per mode, to work in.
    pub fn samples(&mut self) -> &mut [ModeSample] {
        &mut self.samples
    }

    /// Work space for a matrix, of any size.
    pub fn matrix_space(&mut self) -> &mut Vec<f64> {
        &mut self.matrix
    }

    /// Work space for a vector, of any size.
    pub fn rhs_space(&mut self) -> &mut Vec<f64> {
        &mut self.rhs
    }

    /// Work space for `modes` modes; what only the dense solve needs is
    /// sized on first use, so that copies for one walker stay cheap.
    pub fn new(modes: usize) -> Self {
        Self {
            samples: vec![ModeSample::default(); modes],
            footprints: Vec::new(),
            reference_accelerations: Vec::new(),
            matrix: Vec::new(),
            rhs: Vec::new(),
        }
    }
}

/// What the right-hand side reports besides `eta''`, when asked.
pub struct Report<'a> {
    /// Each walker's contact force and COM acceleration.
    pub contacts: &'a mut [Contact],
    /// Each port's extrapolated force `F_p`.
    pub port_forces: &'a mut [Vector3<f64>],
}

/// The inputs of the right-hand side in one phase of every schedule.
pub struct Loading<'a> {
    pub deck: &'a ModalDeck,
    pub coefficients: &'a [ModeCoefficients],
    pub walkers: &'a [ActiveWalker],
    pub standing: &'a [StandingLoad],
    pub ports: &'a Ports,
    /// Whether one walker without ports may use the 3x3 push-through form.
    pub push_through: bool,
}

impl Loading<'_> {
    /// Whether `eta''` depends on the deck's state other than through the
    /// free vibration `q`: a walker on the deck with the interaction on, a
    /// standing person, or a port carrying a mass.
    pub fn depends_on_state(&self) -> bool {
        self.walkers
            .iter()
            .any(|w| w.interaction && w.loading_motion().is_some() && w.mass != 0.0)
            || !self.standing.is_empty()
            || self
                .ports
                .effective()
                .iter()
                .any(|p| p.load.is_active() && p.load.mass != 0.0)
    }

    /// `eta''` at `(t, eta, eta')`, with the shapes at a footprint on a
    /// kink taken on `side` of it.
    pub fn accelerations(
        &self,
        (t, side): (f64, KinkSide),
        eta: &[f64],
        eta_dot: &[f64],
        eta_ddot: &mut [f64],
        scratch: &mut Scratch,
        report: Option<Report<'_>>,
    ) -> Result<(), SimError> {
        if self.one_walker_alone() {
            let contact = self.one_walker(t, side, eta, eta_dot, eta_ddot, scratch)?;
            if let Some(report) = report {
                report.contacts[0] = contact;
            }
            return Ok(());
        }
        self.dense((t, side), eta, eta_dot, eta_ddot, scratch, report)
    }

    /// Whether the 3x3 push-through form of eq. (14) applies: one walker,
    /// nobody standing, no port.
    pub fn one_walker_alone(&self) -> bool {
        self.push_through
            && self.walkers.len() == 1
            && self.standing.is_empty()
            && self.ports.is_empty()
    }

    /// Eq. (14) for the only walker, as the monolithic model has it.
    fn one_walker(
        &self,
        t: f64,
        side: KinkSide,
        eta: &[f64],
        eta_dot: &[f64],
        eta_ddot: &mut [f64],
        scratch: &mut Scratch,
    ) -> Result<Contact, SimError> {
        let walker = &self.walkers[0];
        let Some(motion) = &walker.motion else {
            free_accelerations(self.coefficients, eta, eta_dot, eta_ddot);
            return Ok(Contact::default());
        };
        let reference = motion.reference(t);
        if !walker.interaction {
            return Ok(moving_force_accelerations(
                self.coefficients,
                walker.mass,
                &walker.gravity,
                &reference,
                &walker.rows,
                eta,
                eta_dot,
                eta_ddot,
            ));
        }
        let heading = reference.footprint_velocity()[0];
        (self.deck).evaluate_moving(reference.footprint(), heading, side, &mut scratch.samples);
        walking_accelerations(
            self.coefficients,
            walker.mass,
            &walker.gravity,
            &reference,
            &scratch.samples,
            &walker.rows,
            eta,
            eta_dot,
            eta_ddot,
        )
        .ok_or(SimError::SingularAddedMass { time: t })
    }

    /// The `n_m x n_m` system of every walker and port, solved densely.
    fn dense(
        &self,
        (t, side): (f64, KinkSide),
        eta: &[f64],
        eta_dot: &[f64],
        eta_ddot: &mut [f64],
        scratch: &mut Scratch,
        mut report: Option<Report<'_>>,
    ) -> Result<(), SimError> {
        let n = self.coefficients.len();
        let Scratch {
            samples,
            footprints,
            reference_accelerations,
            matrix,
            rhs,
        } = scratch;
        footprints.resize(n * self.walkers.len(), ModeSample::default());
        reference_accelerations.resize(self.walkers.len(), Vector3::zeros());
        matrix.clear();
        matrix.resize(n * n, 0.0);
        rhs.resize(n, 0.0);
        for (k, mode) in self.coefficients.iter().enumerate() {
            rhs[k] = mode.restoring(eta[k], eta_dot[k]);
            matrix[k * n + k] = 1.0;
        }
        let mut implicit = false;
        for (j, walker) in self.walkers.iter().enumerate() {
            let Some(motion) = walker.loading_motion() else {
                continue;
            };
            let reference = motion.reference(t);
            let at_footprint = &mut footprints[j * n..(j + 1) * n];
            let (force_free, carried) = if walker.interaction {
                let heading = reference.footprint_velocity()[0];
                (self.deck).evaluate_moving(reference.footprint(), heading, side, at_footprint);
                let f_r = reference_acceleration(&reference, at_footprint, eta, eta_dot);
                reference_accelerations[j] = f_r;
                (f_r, walker.mass)
            } else {
                (Vector3::from(reference.acceleration), 0.0)
            };
            let load = (walker.gravity - force_free) * walker.mass;
            add_load(n, &walker.rows, &load, carried, at_footprint, matrix, rhs);
            implicit |= carried != 0.0;
            if let Some(report) = report.as_mut() {
                // With the interaction on, the force and COM acceleration
                // follow from the solve below.
                report.contacts[j] = if walker.interaction {
                    Contact::riding(&reference, at_footprint, eta, eta_dot)
                } else {
                    Contact::of_reference(&reference, load)
                };
            }
        }
        for person in self.standing {
            let (rows, samples) = (&person.rows, &person.at_point);
            add_load(n, rows, &person.weight, person.mass, samples, matrix, rhs);
            implicit = true;
        }
        let tau = t - self.ports.load_time();
        for (p, effective) in self.ports.effective().iter().enumerate() {
            let load = &effective.load;
            if !load.is_active() {
                continue;
            }
            let force = load.force_at(t - effective.force_time);
            if load.mass != 0.0 {
                let (x, v, a) = load.footprint_at(tau);
                (self.deck).evaluate_moving([x[0], x[1]], v[0], side, samples);
                let convective = convective_acceleration(samples, &v, &a, eta, eta_dot);
                let inertia = force - convective * load.mass;
                add_load(
                    n,
                    self.ports.rows(p),
                    &inertia,
                    load.mass,
                    samples,
                    matrix,
                    rhs,
                );
                implicit = true;
            } else {
                add_load(n, self.ports.rows(p), &force, 0.0, samples, matrix, rhs);
            }
            if let Some(report) = report.as_mut() {
                report.port_forces[p] = force;
            }
        }
        if implicit {
            solve_in_place(n, matrix, rhs).ok_or(SimError::SingularAddedMass { time: t })?;
        }
        eta_ddot.copy_from_slice(&rhs[..n]);
        if let Some(report) = report {
            for (j, walker) in self.walkers.iter().enumerate() {
                let Some(motion) = &walker.motion else {
                    continue;
                };
                if !walker.interaction {
                    if !walker.on_deck {
                        let reference = motion.reference(t);
                        let a = Vector3::from(reference.acceleration);
                        let force = (walker.gravity - a) * walker.mass;
                        report.contacts[j] = Contact::of_reference(&reference, force);
                    }
                    continue;
                }
                let at_footprint = &mut footprints[j * n..(j + 1) * n];
                if !walker.on_deck {
                    // Off the deck the walker is out of the solve, but its
                    // COM still rides on the deck under its footprint.
                    let reference = motion.reference(t);
                    let heading = reference.footprint_velocity()[0];
                    let footprint = reference.footprint();
                    (self.deck).evaluate_moving(footprint, heading, side, at_footprint);
                    reference_accelerations[j] =
                        reference_acceleration(&reference, at_footprint, eta, eta_dot);
                    report.contacts[j] = Contact::riding(&reference, at_footprint, eta, eta_dot);
                }
                let mut a = reference_accelerations[j];
                for (shape, &eta_ddot_k) in at_footprint.iter().zip(eta_ddot.iter()) {
                    a += shape.value * eta_ddot_k;
                }
                let contact = &mut report.contacts[j];
                contact.force = (walker.gravity - a) * walker.mass;
                contact.com_acceleration = a;
            }
        }
        Ok(())
    }
}

/// Adds `B load` to the right and `mass B Phi(at_footprint)` to the left.
fn add_load(
    n: usize,
    rows: &[Vector3<f64>],
    load: &Vector3<f64>,
    mass: f64,
    at_footprint: &[ModeSample],
    matrix: &mut [f64],
    rhs: &mut [f64],
) {
    for k in 0..n {
        rhs[k] += rows[k].dot(load);
        if mass != 0.0 {
            let weighted = rows[k] * mass;
            for (l, shape) in at_footprint.iter().enumerate() {
                matrix[k * n + l] += weighted.dot(&shape.value);
            }
        }
    }
}
