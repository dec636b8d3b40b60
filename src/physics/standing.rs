//! People standing still on the deck (MODEL.md, "Standing people"): point
//! masses following the deck at a fixed point `p`, `x_m = p + Phi(p) eta`,
//! loading it with `m (g - Phi(p) eta'')`. Each adds `m Phi(p)^T Phi(p)` to
//! the left of the many-walker equations and `m Phi(p)^T g` to the right:
//! pure added mass (and weight), no damping. They are not walkers: they
//! act whatever the walkers' `interaction` setting, since a mass at rest on
//! the deck has no reference motion to prescribe.

use crate::physics::coupled::{influence, ModeCoefficients};
use crate::physics::deck::{ModalDeck, ModeSample};
use crate::physics::error::ParamError;
use crate::physics::frozen::PushedColumns;
use crate::physics::walker::StandingPerson;
use nalgebra::Vector3;

/// A standing person's share of the deck's equations, fixed for the run.
#[derive(Clone, Debug)]
pub struct StandingLoad {
    /// `m` (kg).
    pub mass: f64,
    /// `m g` (N), along `-z`.
    pub weight: Vector3<f64>,
    /// The shapes at `p`.
    pub at_point: Vec<ModeSample>,
    /// Rows of `B = diag(1/M_k) Phi(p)^T`.
    pub rows: Vec<Vector3<f64>>,
    /// `m B` as the columns of `U` it adds to the many-walker system.
    pub pushed: PushedColumns,
}

impl StandingLoad {
    /// Person `index` (numbered from 0 in messages) in gravity `gravity`
    /// (m/s^2), after checking the mass (finite, > 0) and that the point
    /// is on the deck: a person off it would be inert, and more likely a
    /// mistake than a wish.
    pub fn new(
        index: usize,
        person: &StandingPerson,
        gravity: f64,
        deck: &ModalDeck,
        coefficients: &[ModeCoefficients],
    ) -> Result<Self, ParamError> {
        let name = |field: &str| format!("standing[{index}].{field}");
        if !(person.mass.is_finite() && person.mass > 0.0) {
            return Err(ParamError::new(
                name("mass"),
                person.mass,
                "finite and > 0 kg",
            ));
        }
        let [x, y] = person.position;
        let shapes = deck.shapes();
        let (start, end) = shapes.extent_along_x();
        if !(x.is_finite() && (start..=end).contains(&x)) {
            return Err(ParamError::new(
                name("position.x"),
                x,
                format!("a point on the deck, [{start}, {end}] m"),
            ));
        }
        if !(y.is_finite() && shapes.contains(x, y)) {
            return Err(ParamError::new(
                name("position.y"),
                y,
                "a point on the deck (|y| within half the deck width) m",
            ));
        }
        let mut at_point = vec![ModeSample::default(); coefficients.len()];
        shapes.evaluate(x, y, &mut at_point);
        let mut rows = vec![Vector3::zeros(); coefficients.len()];
        influence(coefficients, &at_point, &mut rows);
        Ok(Self {
            mass: person.mass,
            weight: Vector3::new(0.0, 0.0, -gravity * person.mass),
            at_point,
            pushed: PushedColumns::new(&rows, person.mass),
            rows,
        })
    }

    /// The force on the deck, `m (g - Phi(p) eta'')` (N).
    pub fn force(&self, eta_ddot: &[f64]) -> Vector3<f64> {
        let mut acceleration = Vector3::zeros();
        for (shape, &a) in self.at_point.iter().zip(eta_ddot) {
            acceleration += shape.value * a;
        }
        self.weight - acceleration * self.mass
    }
}
