//! The coupled walker-deck equations, eqs. (9)-(14).
//!
//! Eq. (14) solves an `n_m x n_m` system for `eta''`. Its matrix
//! `I + m B_i Phi(x_s)` is the identity plus a rank-3 term, so by the
//! push-through identity the same solution comes from a 3x3 system for the
//! COM acceleration `a = x_m''`:
//!
//! `(I_3 + m C) a = f_r + Phi(x_s) q + m C g`, with
//! `C = Phi(x_s) diag(1/M_k) Phi(r_i)^T` and `q = -2 Z Omega eta' - Omega^2 eta`,
//!
//! then `f = m (g - a)` (eq. 9) and `eta'' = B_i f + q` (eq. 12). The cost
//! grows linearly with the number of modes and yields the contact force on
//! the way.

use crate::physics::deck::{ModalDeck, ModalProperties, ModeSample};
use crate::physics::gait::Reference;
use nalgebra::{Matrix3, Vector2, Vector3};

/// Per-mode constants of eq. (12).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModeCoefficients {
    /// `2 zeta_k omega_k`.
    pub two_zeta_omega: f64,
    /// `omega_k^2`.
    pub omega_squared: f64,
    /// `1 / M_k`.
    pub inverse_modal_mass: f64,
}

impl ModeCoefficients {
    pub fn from_properties(mode: &ModalProperties) -> Self {
        let omega = mode.angular_frequency();
        Self {
            two_zeta_omega: 2.0 * mode.damping_ratio * omega,
            omega_squared: omega * omega,
            inverse_modal_mass: 1.0 / mode.modal_mass,
        }
    }

    /// The constants of every mode of `deck`.
    pub fn of_deck(deck: &ModalDeck) -> Vec<Self> {
        deck.modes().iter().map(Self::from_properties).collect()
    }

    /// `q_k = -2 zeta_k omega_k eta_k' - omega_k^2 eta_k`: the free-vibration
    /// part of eq. (12).
    pub fn restoring(&self, eta: f64, eta_dot: f64) -> f64 {
        -self.two_zeta_omega * eta_dot - self.omega_squared * eta
    }
}

/// What eq. (14) gives besides `eta''`, with the COM's position and
/// velocity from the same reference and shapes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Contact {
    /// `f = -m x_m'' + m g`, eq. (9) (N).
    pub force: Vector3<f64>,
    /// `x_m''`, eq. (13).
    pub com_acceleration: Vector3<f64>,
    /// `x_m`, eq. (6).
    pub com_position: Vector3<f64>,
    /// `x_m'`, eq. (10).
    pub com_velocity: Vector3<f64>,
}

impl Contact {
    /// The position and velocity of a COM riding on the deck under its
    /// footprint; the force and acceleration are left to the solve.
    pub fn riding(
        reference: &Reference,
        at_footprint: &[ModeSample],
        eta: &[f64],
        eta_dot: &[f64],
    ) -> Self {
        Self {
            com_position: com_position(reference, at_footprint, eta),
            com_velocity: com_velocity(reference, at_footprint, eta, eta_dot),
            ..Self::default()
        }
    }

    /// A walker that follows its reference regardless of the deck.
    pub fn of_reference(reference: &Reference, force: Vector3<f64>) -> Self {
        Self {
            force,
            com_acceleration: Vector3::from(reference.acceleration),
            com_position: Vector3::from(reference.position),
            com_velocity: Vector3::from(reference.velocity),
        }
    }
}

/// `f_r` of eq. (13): the COM acceleration of eq. (11) without its
/// `Phi(x_s) eta''` term.
pub fn reference_acceleration(
    reference: &Reference,
    at_footprint: &[ModeSample],
    eta: &[f64],
    eta_dot: &[f64],
) -> Vector3<f64> {
    accumulate_convective(
        Vector3::from(reference.acceleration),
        at_footprint,
        &Vector2::from(reference.footprint_velocity()),
        &Vector2::from(reference.footprint_acceleration()),
        eta,
        eta_dot,
    )
}

/// The convective part of the acceleration under a footprint moving with
/// velocity `v` and acceleration `a`, eq. (13):
/// `sum_k [(v^T H_k v + J_k a) eta_k + 2 J_k v eta_k']`.
pub fn convective_acceleration(
    samples: &[ModeSample],
    v: &Vector2<f64>,
    a: &Vector2<f64>,
    eta: &[f64],
    eta_dot: &[f64],
) -> Vector3<f64> {
    accumulate_convective(Vector3::zeros(), samples, v, a, eta, eta_dot)
}

/// `start` plus the convective acceleration, summed mode by mode onto it.
fn accumulate_convective(
    start: Vector3<f64>,
    samples: &[ModeSample],
    v: &Vector2<f64>,
    a: &Vector2<f64>,
    eta: &[f64],
    eta_dot: &[f64],
) -> Vector3<f64> {
    let mut total = start;
    for ((shape, &eta_k), &eta_dot_k) in samples.iter().zip(eta).zip(eta_dot) {
        let (of_eta, of_rate) = convective_coefficients(shape, v, a);
        total += of_eta * eta_k + of_rate * eta_dot_k;
    }
    total
}

/// The factors of `eta_k` and `eta_k'` in the convective acceleration of
/// eq. (13) under a footprint moving with velocity `v` and acceleration
/// `a`: `(v^T H_k v + J_k a, 2 J_k v)`.
pub fn convective_coefficients(
    shape: &ModeSample,
    v: &Vector2<f64>,
    a: &Vector2<f64>,
) -> (Vector3<f64>, Vector3<f64>) {
    let curvature = Vector3::new(
        v.dot(&(shape.hessian[0] * v)),
        v.dot(&(shape.hessian[1] * v)),
        v.dot(&(shape.hessian[2] * v)),
    );
    (curvature + shape.gradient * a, shape.gradient * v * 2.0)
}

/// `m C = m Phi(x_s) diag(1/M_k) Phi(r_i)^T` of the push-through form
/// (`influence` holds the rows of `B_i`).
pub fn added_mass_coupling(
    at_footprint: &[ModeSample],
    influence: &[Vector3<f64>],
    mass: f64,
) -> Matrix3<f64> {
    let mut coupling = Matrix3::zeros();
    for (sample, row) in at_footprint.iter().zip(influence) {
        coupling += sample.value * row.transpose();
    }
    coupling * mass
}

/// `x_m' = x_r' + sum_k (J_k x_s' eta_k + phi_k eta_k')`, eq. (10).
pub fn com_velocity(
    reference: &Reference,
    at_footprint: &[ModeSample],
    eta: &[f64],
    eta_dot: &[f64],
) -> Vector3<f64> {
    let footprint_velocity = Vector2::from(reference.footprint_velocity());
    let mut velocity = Vector3::from(reference.velocity);
    for ((shape, &eta_k), &eta_dot_k) in at_footprint.iter().zip(eta).zip(eta_dot) {
        velocity += shape.gradient * footprint_velocity * eta_k + shape.value * eta_dot_k;
    }
    velocity
}

/// `x_m = x_r + Phi(x_s) eta`, eq. (6).
pub fn com_position(
    reference: &Reference,
    at_footprint: &[ModeSample],
    eta: &[f64],
) -> Vector3<f64> {
    let mut position = Vector3::from(reference.position);
    for (shape, &eta_k) in at_footprint.iter().zip(eta) {
        position += shape.value * eta_k;
    }
    position
}

/// Row `k` of the influence matrix `B_i = diag(1/M_k) Phi(r_i)^T` of
/// eq. (12): how a force at the stance foot drives mode `k`.
pub fn influence(modes: &[ModeCoefficients], at_foot: &[ModeSample], rows: &mut [Vector3<f64>]) {
    for ((row, mode), shape) in rows.iter_mut().zip(modes).zip(at_foot) {
        *row = shape.value * mode.inverse_modal_mass;
    }
}

/// Eq. (14) for a walker of mass `mass` in step `i` (`influence` holds the
/// rows of `B_i`): writes `eta''` and returns the contact force and COM
/// acceleration; `None` if the added-mass matrix is singular.
#[allow(clippy::too_many_arguments)]
pub fn walking_accelerations(
    modes: &[ModeCoefficients],
    mass: f64,
    gravity: &Vector3<f64>,
    reference: &Reference,
    at_footprint: &[ModeSample],
    influence: &[Vector3<f64>],
    eta: &[f64],
    eta_dot: &[f64],
    eta_ddot: &mut [f64],
) -> Option<Contact> {
    let f_r = reference_acceleration(reference, at_footprint, eta, eta_dot);
    let mut rhs = f_r;
    for (k, mode) in modes.iter().enumerate() {
        let q = mode.restoring(eta[k], eta_dot[k]);
        eta_ddot[k] = q;
        rhs += at_footprint[k].value * q;
    }
    let coupling = added_mass_coupling(at_footprint, influence, mass);
    rhs += coupling * gravity;
    let system = Matrix3::identity() + coupling;
    let com_acceleration = system.try_inverse()? * rhs;
    let force = (gravity - com_acceleration) * mass;
    for (k, row) in influence.iter().enumerate() {
        eta_ddot[k] += row.dot(&force);
    }
    Some(Contact {
        force,
        com_acceleration,
        com_position: com_position(reference, at_footprint, eta),
        com_velocity: com_velocity(reference, at_footprint, eta, eta_dot),
    })
}

/// The moving-force model: eq. (12) loaded by `f = m (g - x_r'')`, the walker
/// following its reference trajectory regardless of the deck (the
/// interaction terms of eqs. 13-14 switched off: `f_r = x_r''`, `A = I`).
#[allow(clippy::too_many_arguments)]
pub fn moving_force_accelerations(
    modes: &[ModeCoefficients],
    mass: f64,
    gravity: &Vector3<f64>,
    reference: &Reference,
    influence: &[Vector3<f64>],
    eta: &[f64],
    eta_dot: &[f64],
    eta_ddot: &mut [f64],
) -> Contact {
    let force = (gravity - Vector3::from(reference.acceleration)) * mass;
    for (k, mode) in modes.iter().enumerate() {
        eta_ddot[k] = mode.restoring(eta[k], eta_dot[k]) + influence[k].dot(&force);
    }
    Contact::of_reference(reference, force)
}

/// Eq. (12) with no load: the deck before the walker starts.
pub fn free_accelerations(
    modes: &[ModeCoefficients],
    eta: &[f64],
    eta_dot: &[f64],
    eta_ddot: &mut [f64],
) {
    for (k, mode) in modes.iter().enumerate() {
        eta_ddot[k] = mode.restoring(eta[k], eta_dot[k]);
    }
}
