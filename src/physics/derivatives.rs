//! First and second time derivatives of the outputs, for a master that
//! extrapolates them (fmi2GetRealOutputDerivatives).
//!
//! Where the model has a derivative as an output it is used exactly
//! (`eta' = eta_dot`, `eta'' = eta_ddot`, `eta_dot' = eta_ddot`, and eqs.
//! 10-11 for the COM: `x_m' = com_velocity`, `x_m'' = com_acceleration`,
//! `com_velocity' = com_acceleration`). Every other output is differentiated
//! by central differences along the exact local trajectory through the
//! current `(t, eta, eta')` with the current phase's right-hand side (no
//! schedule event or load change is taken, so the derivatives are the
//! right-sided ones at a break). With `tau` the shortest time scale of the
//! motion, first derivatives use offsets `h = 1e-5 tau`, second ones
//! `h = 3e-4 tau`, where truncation (`h^2`) and rounding (`eps / h^k`)
//! balance: relative to the output's own scale over `tau`, first
//! derivatives are good to about `1e-9`, second ones to about `1e-7`.
//! A kink of the mode shapes (a deck end) exactly at the current footprint
//! mixes both sides there.

use crate::physics::engine::{Engine, Instant};
use crate::physics::error::SimError;
use crate::physics::outputs::{deck_outputs, walker_outputs, Outputs};
use crate::physics::ports::{DeckOutputs, PortOutputs, SurfaceMotion};

/// Offsets of the first and second differences, in units of the time scale.
const FIRST_OFFSET: f64 = 1e-5;
const SECOND_OFFSET: f64 = 3e-4;

/// Outputs whose continuous fields can be combined field by field.
pub trait Continuous: Sized {
    /// `f(a, b, c)` for every continuous field; discrete fields from `c`.
    fn combine(a: &Self, b: &Self, c: &Self, f: &dyn Fn(f64, f64, f64) -> f64) -> Self;
}

fn each<const N: usize>(
    a: &[f64; N],
    b: &[f64; N],
    c: &[f64; N],
    f: &dyn Fn(f64, f64, f64) -> f64,
) -> [f64; N] {
    std::array::from_fn(|i| f(a[i], b[i], c[i]))
}

fn each_vec(a: &[f64], b: &[f64], c: &[f64], f: &dyn Fn(f64, f64, f64) -> f64) -> Vec<f64> {
    a.iter()
        .zip(b)
        .zip(c)
        .map(|((&a, &b), &c)| f(a, b, c))
        .collect()
}

impl Continuous for Outputs {
    fn combine(a: &Self, b: &Self, c: &Self, f: &dyn Fn(f64, f64, f64) -> f64) -> Self {
        Outputs {
            eta: each_vec(&a.eta, &b.eta, &c.eta, f),
            eta_dot: each_vec(&a.eta_dot, &b.eta_dot, &c.eta_dot, f),
            eta_ddot: each_vec(&a.eta_ddot, &b.eta_ddot, &c.eta_ddot, f),
            contact_force: each(&a.contact_force, &b.contact_force, &c.contact_force, f),
            contact_point: each(&a.contact_point, &b.contact_point, &c.contact_point, f),
            com_position: each(&a.com_position, &b.com_position, &c.com_position, f),
            com_velocity: each(&a.com_velocity, &b.com_velocity, &c.com_velocity, f),
            com_acceleration: each(
                &a.com_acceleration,
                &b.com_acceleration,
                &c.com_acceleration,
                f,
            ),
            ..c.clone()
        }
    }
}

impl Continuous for SurfaceMotion {
    fn combine(a: &Self, b: &Self, c: &Self, f: &dyn Fn(f64, f64, f64) -> f64) -> Self {
        SurfaceMotion {
            displacement: each(&a.displacement, &b.displacement, &c.displacement, f),
            velocity: each(&a.velocity, &b.velocity, &c.velocity, f),
            acceleration: each(&a.acceleration, &b.acceleration, &c.acceleration, f),
        }
    }
}

impl Continuous for DeckOutputs {
    fn combine(a: &Self, b: &Self, c: &Self, f: &dyn Fn(f64, f64, f64) -> f64) -> Self {
        let ports = (a.ports.iter().zip(&b.ports).zip(&c.ports))
            .map(|((a, b), c)| PortOutputs {
                surface: SurfaceMotion::combine(&a.surface, &b.surface, &c.surface, f),
                foot: SurfaceMotion::combine(&a.foot, &b.foot, &c.foot, f),
                load: each(&a.load, &b.load, &c.load, f),
                footprint: each(&a.footprint, &b.footprint, &c.footprint, f),
            })
            .collect();
        DeckOutputs {
            eta: each_vec(&a.eta, &b.eta, &c.eta, f),
            eta_dot: each_vec(&a.eta_dot, &b.eta_dot, &c.eta_dot, f),
            eta_ddot: each_vec(&a.eta_ddot, &b.eta_ddot, &c.eta_ddot, f),
            ports,
        }
    }
}

/// First and second time derivatives of `outputs` at the engine's time, by
/// central differences along the local trajectory (see the module docs);
/// NaN if the trajectory cannot be followed (a singular added-mass matrix).
pub fn differentiate<T: Continuous>(engine: &Engine, outputs: impl Fn(&Instant) -> T) -> [T; 2] {
    let now = engine.instant();
    let centre = outputs(&now);
    differences(engine, &now, &centre, &outputs).unwrap_or_else(|_| {
        let nan = |_, _, _| f64::NAN;
        [
            T::combine(&centre, &centre, &centre, &nan),
            T::combine(&centre, &centre, &centre, &nan),
        ]
    })
}

fn differences<T: Continuous>(
    engine: &Engine,
    now: &Instant,
    centre: &T,
    outputs: &impl Fn(&Instant) -> T,
) -> Result<[T; 2], SimError> {
    central_differences(centre, engine.time_scale(), &|offset| {
        Ok(outputs(&engine.along_trajectory(now, offset)?))
    })
}

/// First and second central differences of `at(offset)` about `centre`
/// (`at(0)`), at the offsets of the module docs for the time scale `scale`.
pub fn central_differences<T: Continuous, E>(
    centre: &T,
    scale: f64,
    at: &dyn Fn(f64) -> Result<T, E>,
) -> Result<[T; 2], E> {
    let h1 = FIRST_OFFSET * scale;
    let first = T::combine(&at(h1)?, &at(-h1)?, centre, &|p, m, _| (p - m) / (2.0 * h1));
    let h2 = SECOND_OFFSET * scale;
    let second = T::combine(&at(h2)?, &at(-h2)?, centre, &|p, m, c| {
        (p - 2.0 * c + m) / (h2 * h2)
    });
    Ok([first, second])
}

/// The derivatives of walker `j`'s outputs at the engine's time.
pub fn walker_derivatives(engine: &Engine, j: usize) -> [Outputs; 2] {
    let mut derivatives = differentiate(engine, |instant| walker_outputs(engine, instant, j));
    exact_walker_derivatives(
        &walker_outputs(engine, &engine.instant(), j),
        &mut derivatives,
    );
    derivatives
}

/// The derivatives of the deck's outputs at the engine's time.
pub fn deck_derivatives(engine: &Engine) -> [DeckOutputs; 2] {
    let mut derivatives = differentiate(engine, |instant| deck_outputs(engine, instant));
    exact_deck_derivatives(&deck_outputs(engine, &engine.instant()), &mut derivatives);
    derivatives
}

/// Replaces the numerical derivatives by the exact ones the walker's
/// outputs carry.
fn exact_walker_derivatives(outputs: &Outputs, derivatives: &mut [Outputs; 2]) {
    let [first, second] = derivatives;
    first.eta.clone_from(&outputs.eta_dot);
    second.eta.clone_from(&outputs.eta_ddot);
    first.eta_dot.clone_from(&outputs.eta_ddot);
    first.com_position = outputs.com_velocity;
    second.com_position = outputs.com_acceleration;
    first.com_velocity = outputs.com_acceleration;
    // The stance foot is a jump function of time (assumption 5).
    first.contact_point = [0.0; 2];
    second.contact_point = [0.0; 2];
}

/// The same for the deck's outputs.
fn exact_deck_derivatives(outputs: &DeckOutputs, derivatives: &mut [DeckOutputs; 2]) {
    let [first, second] = derivatives;
    first.eta.clone_from(&outputs.eta_dot);
    second.eta.clone_from(&outputs.eta_ddot);
    first.eta_dot.clone_from(&outputs.eta_ddot);
    for ((port, d1), d2) in outputs
        .ports
        .iter()
        .zip(&mut first.ports)
        .zip(&mut second.ports)
    {
        // Under the footprint the rates are total derivatives along it; at
        // the load point (fixed during a phase) plain ones.
        for motion in [
            (&port.surface, &mut d1.surface, &mut d2.surface),
            (&port.foot, &mut d1.foot, &mut d2.foot),
        ] {
            let (m, m1, m2) = motion;
            m1.displacement = m.velocity;
            m2.displacement = m.acceleration;
            m1.velocity = m.acceleration;
        }
    }
}
