//! What the engine reports between its steps: the state at the master's
//! time, the deck's accelerations and every contact there (eq. 14), and the
//! local exact trajectory through an instant for the output derivatives.

use super::{Engine, Instant};
use crate::physics::coupled::Contact;
use crate::physics::deck::KinkSide;
use crate::physics::error::SimError;
use crate::physics::integrator::{accepted, attempt_step, Stages};
use crate::physics::loads::{ActiveWalker, Loading, Report};
use nalgebra::Vector3;

impl Engine {
    /// The state at `time()` as the outputs see it.
    pub fn instant(&self) -> Instant {
        let mut y = vec![0.0; 2 * self.coefficients.len()];
        self.stepper.state_at(self.time, &mut y);
        Instant {
            time: self.time,
            y,
            walkers: (0..self.walkers.len())
                .map(|j| self.walker_now(j))
                .collect(),
        }
    }

    /// `eta''` at `instant` and (if asked) each walker's contact and each
    /// port's extrapolated force, with the walkers' schedules of `instant`.
    pub(super) fn accelerations_at(
        &self,
        instant: &Instant,
        eta_ddot: &mut [f64],
        report: Option<Report<'_>>,
    ) -> Result<(), SimError> {
        let n = self.coefficients.len();
        // The reads' own work space, unless a read is under way (a copy then).
        let mut own;
        let mut borrowed = self.read_scratch.try_borrow_mut();
        let scratch = match borrowed.as_deref_mut() {
            Ok(scratch) => scratch,
            Err(_) => {
                own = self.scratch.clone();
                &mut own
            }
        };
        let samples = scratch.samples();
        // The shares of the step under way serve every walker whose
        // schedule and mass at the instant they were made for (so reusing
        // them changes no result); the others get their own.
        let current = |j: usize| {
            let on_deck = &self.walkers[j];
            (self.active.get(j)).filter(|share| share.made_for(&instant.walkers[j], on_deck.mass))
        };
        let made: Vec<ActiveWalker>;
        let active = if (0..self.walkers.len()).all(|j| current(j).is_some()) {
            &self.active[..]
        } else {
            made = (self.walkers.iter().zip(&instant.walkers))
                .zip(&self.frames)
                .enumerate()
                .map(|(j, ((on_deck, walker), frame))| match current(j) {
                    Some(share) => share.clone(),
                    None => {
                        let frame = frame.clone();
                        on_deck.active(walker, frame, &self.deck, &self.coefficients, samples)
                    }
                })
                .collect();
            &made[..]
        };
        let loading = Loading {
            deck: &self.deck,
            coefficients: &self.coefficients,
            walkers: active,
            standing: &self.standing,
            ports: &self.ports,
            push_through: self.push_through,
        };
        let (eta, eta_dot) = instant.y.split_at(n);
        // The schedules have taken the events at the instant: the load after it.
        let at = (instant.time, KinkSide::Ahead);
        loading.accelerations(at, eta, eta_dot, eta_ddot, scratch, report)
    }

    /// `eta''`, every walker's contact and every port's force at `instant`
    /// (NaN where the system is singular).
    pub fn contacts_at(&self, instant: &Instant) -> (Vec<f64>, Vec<Contact>, Vec<Vector3<f64>>) {
        let mut eta_ddot = vec![0.0; self.coefficients.len()];
        let mut contacts = vec![Contact::default(); self.walkers.len()];
        let mut port_forces = vec![Vector3::zeros(); self.ports.len()];
        let report = Report {
            contacts: &mut contacts,
            port_forces: &mut port_forces,
        };
        if self
            .accelerations_at(instant, &mut eta_ddot, Some(report))
            .is_err()
        {
            eta_ddot.fill(f64::NAN);
            let unknown = Vector3::repeat(f64::NAN);
            contacts.fill(Contact {
                force: unknown,
                com_acceleration: unknown,
                com_position: unknown,
                com_velocity: unknown,
            });
        }
        (eta_ddot, contacts, port_forces)
    }

    /// The local exact trajectory through `instant`, `offset` seconds on
    /// (or back, if negative), with every schedule, mass and load of
    /// `instant`'s phase: one fixed Dormand-Prince step, whose local error
    /// `O(offset^6)` is far below rounding for the tiny offsets this serves.
    pub fn along_trajectory(&self, instant: &Instant, offset: f64) -> Result<Instant, SimError> {
        let n = self.coefficients.len();
        let mut rhs = |t: f64, y: &[f64], dy: &mut [f64]| {
            let at = Instant {
                time: t,
                y: y.to_vec(),
                walkers: instant.walkers.clone(),
            };
            dy[..n].copy_from_slice(&y[n..]);
            self.accelerations_at(&at, &mut dy[n..], None)
        };
        let mut first = vec![0.0; 2 * n];
        rhs(instant.time, &instant.y, &mut first)?;
        let mut stages = Stages::new(2 * n);
        attempt_step(
            &mut rhs,
            instant.time,
            &instant.y,
            &first,
            offset,
            &mut stages,
            |_, _, _| 1.0,
        )?;
        Ok(Instant {
            time: instant.time + offset,
            y: accepted(&stages).0.to_vec(),
            walkers: instant.walkers.clone(),
        })
    }

    /// The shortest time scale of the motion (s): `1 / omega` of the
    /// fastest mode and `1 / (2 f)` of every walker's gait (eq. 5 sways
    /// twice per step).
    pub fn time_scale(&self) -> f64 {
        self.walkers
            .iter()
            .flat_map(|w| [w.walker.segment.gait, w.walker.requested_gait()])
            .map(|gait| 0.5 / gait.frequency())
            .fold(1.0 / self.deck.highest_angular_frequency(), f64::min)
    }
}
