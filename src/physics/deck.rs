//! The deck as a set of modes: section 2.2, eqs. (7)-(8), with the shape
//! derivatives of Appendix A, eqs. (20)-(24), and the paper's beam, eq. (15).

use crate::physics::error::ParamError;
use crate::physics::gait::positive;
use nalgebra::{Matrix2, Matrix3x2, Vector3};
use std::f64::consts::PI;
use std::fmt::Debug;
use std::sync::Arc;

/// One mode shape `phi^(k)` evaluated at a deck point `(x, y)`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ModeSample {
    /// `(phi_x, phi_y, phi_z)`: displacement per unit modal amplitude.
    pub value: Vector3<f64>,
    /// `d phi / d(x, y)`, eq. (20): row `c` is the gradient of component `c`.
    pub gradient: Matrix3x2<f64>,
    /// `d^2 phi_c / d(x, y)^2` for `c = x, y, z`, eqs. (21)-(24).
    pub hessian: [Matrix2<f64>; 3],
}

/// The shapes of a deck's modes, with their first and second derivatives.
///
/// Implementations return zero samples off the deck: a walker there neither
/// loads the deck nor has its trajectory deformed.
pub trait ModeShapes: Debug + Send + Sync {
    /// Number of modes `n_m`.
    fn mode_count(&self) -> usize;
    /// Evaluates every mode at `(x, y)` into `out` (length `mode_count()`).
    fn evaluate(&self, x: f64, y: f64, out: &mut [ModeSample]);
    /// Forward positions where the shapes are not smooth (the deck's ends);
    /// the integrator lands on the instants the COM footprint crosses them.
    fn kinks_along_x(&self) -> Vec<f64>;
    /// Whether `(x, y)` is on the deck (where a stance foot loads it).
    fn contains(&self, x: f64, y: f64) -> bool;
    /// `(x_a, x_b)`: the deck's ends along `x`, about whose centre a walker
    /// heading `-x` is mirrored; by default the first and last kink.
    fn extent_along_x(&self) -> (f64, f64) {
        let kinks = self.kinks_along_x();
        let first = kinks.first().copied().unwrap_or(0.0);
        (first, kinks.last().copied().unwrap_or(first))
    }
}

/// Modal properties of one mode, eq. (12) and (16).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModalProperties {
    /// Natural frequency `f_k` (Hz); `omega_k = 2 pi f_k`.
    pub frequency_hz: f64,
    /// Damping ratio `zeta_k` (1).
    pub damping_ratio: f64,
    /// Modal mass `M_k = integral of rho |phi^(k)|^2` (kg, or kg m^2 for a
    /// rotation mode).
    pub modal_mass: f64,
}

impl ModalProperties {
    /// `omega_k` (rad/s).
    pub fn angular_frequency(&self) -> f64 {
        2.0 * PI * self.frequency_hz
    }
}

/// A deck: its mode shapes and the properties of each mode.
#[derive(Clone, Debug)]
pub struct ModalDeck {
    modes: Vec<ModalProperties>,
    shapes: Arc<dyn ModeShapes>,
    /// [`ModeShapes::kinks_along_x`], kept for [`ModalDeck::evaluate_moving`].
    kinks: Vec<f64>,
}

/// Which limit the shapes at a moving footprint take where it crosses a
/// kink: the load jumps there (eq. 14 has `phi'` through `f_r`, eq. 13),
/// and a step landing on the crossing must see the side it integrates.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum KinkSide {
    /// Inside a step, where no crossing lies: the shapes at the point.
    #[default]
    Either,
    /// The start of a step: the side the footprint heads into.
    Ahead,
    /// The end of a step: the side it comes from.
    Behind,
}

/// A footprint this close to a kink (relative to `max(|x|, 1 m)`) is on it:
/// the crossing instant and the footprint there agree to a few ulps.
const ON_KINK: f64 = 1e-12;

impl ModalDeck {
    /// A deck from shapes and per-mode properties (messages number modes from 1).
    pub fn new(
        shapes: Arc<dyn ModeShapes>,
        modes: Vec<ModalProperties>,
    ) -> Result<Self, ParamError> {
        if shapes.mode_count() != modes.len() {
            return Err(ParamError::new(
                "deck.mode_count",
                modes.len() as f64,
                format!("{} (the number of mode shapes)", shapes.mode_count()),
            ));
        }
        for (k, mode) in modes.iter().enumerate() {
            let index = k + 1;
            positive(&format!("deck.frequency[{index}]"), mode.frequency_hz, "Hz")?;
            if !(mode.damping_ratio.is_finite() && (0.0..1.0).contains(&mode.damping_ratio)) {
                return Err(ParamError::new(
                    format!("deck.damping_ratio[{index}]"),
                    mode.damping_ratio,
                    "[0, 1) (underdamped modes)",
                ));
            }
            positive(&format!("deck.modal_mass[{index}]"), mode.modal_mass, "kg")?;
        }
        let kinks = shapes.kinks_along_x();
        Ok(Self {
            modes,
            shapes,
            kinks,
        })
    }

    /// The shapes at a footprint `(x, y)` moving along `x` at `heading`
    /// (`x_s'`, eq. 17): on a kink, the limit `side` asks for, taken a few
    /// ulps off it; elsewhere, and for [`KinkSide::Either`], at the point.
    pub fn evaluate_moving(
        &self,
        [x, y]: [f64; 2],
        heading: f64,
        side: KinkSide,
        out: &mut [ModeSample],
    ) {
        let towards = match side {
            KinkSide::Either => 0.0,
            KinkSide::Ahead => heading.signum(),
            KinkSide::Behind => -heading.signum(),
        };
        let x = match self.kink_under(x, heading).filter(|_| towards != 0.0) {
            Some(kink) => kink + towards * 4.0 * f64::EPSILON * kink.abs().max(1.0),
            None => x,
        };
        self.shapes.evaluate(x, y, out);
    }

    /// The kink under a footprint at `x` moving along `x` at `heading`, if
    /// any: only there does [`ModalDeck::evaluate_moving`] depend on the side.
    pub fn kink_under(&self, x: f64, heading: f64) -> Option<f64> {
        let on = |kink: f64| (x - kink).abs() <= ON_KINK * kink.abs().max(1.0);
        (self.kinks.iter().copied()).find(|&kink| heading != 0.0 && on(kink))
    }

    pub fn mode_count(&self) -> usize {
        self.modes.len()
    }

    pub fn modes(&self) -> &[ModalProperties] {
        &self.modes
    }

    /// The largest `omega_k` (rad/s): what bounds a stable integrator step.
    pub fn highest_angular_frequency(&self) -> f64 {
        self.modes
            .iter()
            .map(ModalProperties::angular_frequency)
            .fold(0.0, f64::max)
    }

    pub fn shapes(&self) -> &dyn ModeShapes {
        self.shapes.as_ref()
    }
}

/// The paper's beam of section 3: length `L`, width `W`, mass per area `rho`,
/// and three modes, eq. (15): vertical `(0, 0, s)`, lateral `(0, s, 0)`,
/// torsional `(0, 0, y s)` with `s(x) = sin(pi x / L)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BeamDeck {
    /// `L` (m).
    pub length: f64,
    /// `W` (m).
    pub width: f64,
    /// `rho` (kg/m^2).
    pub mass_per_area: f64,
    /// Natural frequencies of the vertical, lateral, torsional mode (Hz).
    pub frequencies_hz: [f64; 3],
    /// Damping ratios of the three modes (1).
    pub damping_ratios: [f64; 3],
}

impl BeamDeck {
    /// The beam of section 3: 50 m by 4 m, 200 kg/m^2, 0.7/1.4/1.4 Hz, 0.5 %.
    pub const PAPER: BeamDeck = BeamDeck {
        length: 50.0,
        width: 4.0,
        mass_per_area: 200.0,
        frequencies_hz: [0.7, 1.4, 1.4],
        damping_ratios: [0.005, 0.005, 0.005],
    };

    /// Modal masses as the integral of `rho |phi|^2` over `W x L`:
    /// `M_1 = M_2 = rho W L / 2`, `M_3 = rho L W^3 / 24`.
    pub fn modal_masses(&self) -> [f64; 3] {
        let translational = self.mass_per_area * self.width * self.length / 2.0;
        let torsional = self.mass_per_area * self.length * self.width.powi(3) / 24.0;
        [translational, translational, torsional]
    }

    /// The modal deck, after checking every parameter.
    pub fn build(&self) -> Result<ModalDeck, ParamError> {
        positive("deck.length", self.length, "m")?;
        positive("deck.width", self.width, "m")?;
        positive("deck.mass_per_area", self.mass_per_area, "kg/m2")?;
        let masses = self.modal_masses();
        let modes = (0..3)
            .map(|k| ModalProperties {
                frequency_hz: self.frequencies_hz[k],
                damping_ratio: self.damping_ratios[k],
                modal_mass: masses[k],
            })
            .collect();
        ModalDeck::new(
            Arc::new(BeamShapes {
                length: self.length,
                width: self.width,
            }),
            modes,
        )
    }
}

/// Mode `family` of eq. (15) (0 vertical `(0, 0, s)`, 1 lateral
/// `(0, s, 0)`, 2 torsional `(0, 0, y s)`, a rotation about the x axis) at
/// lateral position `y`, from `s = (s(x), s'(x), s''(x))`.
pub(crate) fn half_sine_sample(family: usize, s: [f64; 3], y: f64) -> ModeSample {
    let [s, s_x, s_xx] = s;
    let zero = Matrix2::zeros();
    match family {
        0 => ModeSample {
            value: Vector3::new(0.0, 0.0, s),
            gradient: Matrix3x2::new(0.0, 0.0, 0.0, 0.0, s_x, 0.0),
            hessian: [zero, zero, Matrix2::new(s_xx, 0.0, 0.0, 0.0)],
        },
        1 => ModeSample {
            value: Vector3::new(0.0, s, 0.0),
            gradient: Matrix3x2::new(0.0, 0.0, s_x, 0.0, 0.0, 0.0),
            hessian: [zero, Matrix2::new(s_xx, 0.0, 0.0, 0.0), zero],
        },
        _ => ModeSample {
            value: Vector3::new(0.0, 0.0, y * s),
            gradient: Matrix3x2::new(0.0, 0.0, 0.0, 0.0, y * s_x, s),
            hessian: [zero, zero, Matrix2::new(y * s_xx, s_x, s_x, 0.0)],
        },
    }
}

/// The three half-sine shapes of eq. (15) on `[0, L] x [-W/2, W/2]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BeamShapes {
    pub length: f64,
    pub width: f64,
}

impl ModeShapes for BeamShapes {
    fn mode_count(&self) -> usize {
        3
    }

    fn evaluate(&self, x: f64, y: f64, out: &mut [ModeSample]) {
        if !self.contains(x, y) {
            out.iter_mut().for_each(|s| *s = ModeSample::default());
            return;
        }
        let k = PI / self.length;
        let (sin, cos) = (k * x).sin_cos();
        let s = [sin, k * cos, -k * k * sin];
        for (family, sample) in out.iter_mut().enumerate() {
            *sample = half_sine_sample(family, s, y);
        }
    }

    fn kinks_along_x(&self) -> Vec<f64> {
        vec![0.0, self.length]
    }

    fn contains(&self, x: f64, y: f64) -> bool {
        (0.0..=self.length).contains(&x) && y.abs() <= 0.5 * self.width
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The vertical mode's value and slope at `x` heading `heading`.
    fn vertical(deck: &ModalDeck, x: f64, heading: f64, side: KinkSide) -> (f64, f64) {
        let mut out = [ModeSample::default(); 3];
        deck.evaluate_moving([x, 0.3], heading, side, &mut out);
        (out[0].value[2], out[0].gradient[(2, 0)])
    }

    #[test]
    fn a_footprint_on_a_kink_takes_the_side_asked_for() {
        let deck = BeamDeck::PAPER.build().unwrap();
        let length = BeamDeck::PAPER.length;
        let slope = PI / length;
        let just_short = length * (1.0 - f64::EPSILON);
        for x in [just_short, length, length * (1.0 + f64::EPSILON)] {
            // Leaving at x = L heading +x: off the deck ahead, on it behind.
            assert_eq!(vertical(&deck, x, 1.3, KinkSide::Ahead), (0.0, 0.0));
            let (value, gradient) = vertical(&deck, x, 1.3, KinkSide::Behind);
            assert!(value.abs() < 1e-13 && (gradient + slope).abs() < 1e-13 * slope);
            // Entering there heading -x: the other way round.
            assert_eq!(vertical(&deck, x, -1.3, KinkSide::Behind), (0.0, 0.0));
            let (_, gradient) = vertical(&deck, x, -1.3, KinkSide::Ahead);
            assert!((gradient + slope).abs() < 1e-13 * slope);
        }
        for x in [-1e-300, 0.0, 1e-16] {
            assert_eq!(vertical(&deck, x, -1.3, KinkSide::Ahead), (0.0, 0.0));
            let (_, gradient) = vertical(&deck, x, 1.3, KinkSide::Ahead);
            assert!((gradient - slope).abs() < 1e-13 * slope);
        }
        // Off a kink, and inside a step, the shapes at the point itself.
        let mut direct = [ModeSample::default(); 3];
        for x in [0.01, 20.0, length - 1e-6] {
            deck.shapes().evaluate(x, 0.3, &mut direct);
            let at_point = (direct[0].value[2], direct[0].gradient[(2, 0)]);
            for side in [KinkSide::Ahead, KinkSide::Behind, KinkSide::Either] {
                assert_eq!(vertical(&deck, x, 1.3, side), at_point);
            }
        }
        assert_eq!(
            vertical(&deck, length * 1.1, 1.3, KinkSide::Either),
            (0.0, 0.0)
        );
    }
}
