//! The paper's beam with its mode shapes extended to higher half-sines:
//! the `j`-th vertical, lateral and torsional modes are eq. (15)'s shapes
//! with `s_j(x) = sin(j pi x / L)`, taken in turn (vertical 1, lateral 1,
//! torsional 1, vertical 2, ...), with the paper's modal masses
//! (`rho W L / 2`, `rho L W^3 / 24`, the same for every `j`). A deck of any
//! number of modes for measuring how the engine's cost grows with them.

use crate::physics::deck::{
    half_sine_sample, BeamDeck, ModalDeck, ModalProperties, ModeSample, ModeShapes,
};
use crate::physics::error::ParamError;
use std::f64::consts::PI;
use std::sync::Arc;

/// The paper's beam (`beam`) with `modes` half-sine modes; mode family `c`
/// of order `j` vibrates at `j` times the beam's frequency of that family
/// (a deck stiffened like a taut cable rather than a bare beam, so that
/// tens of modes stay in the range footbridge models keep).
pub fn half_sine_deck(beam: &BeamDeck, modes: usize) -> Result<ModalDeck, ParamError> {
    let masses = beam.modal_masses();
    let properties = (0..modes)
        .map(|i| {
            let (family, order) = (i % 3, (i / 3 + 1) as f64);
            ModalProperties {
                frequency_hz: beam.frequencies_hz[family] * order,
                damping_ratio: beam.damping_ratios[family],
                modal_mass: masses[family],
            }
        })
        .collect();
    ModalDeck::new(
        Arc::new(HalfSineShapes {
            length: beam.length,
            width: beam.width,
            modes,
        }),
        properties,
    )
}

/// The shapes of [`half_sine_deck`] on `[0, L] x [-W/2, W/2]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HalfSineShapes {
    pub length: f64,
    pub width: f64,
    pub modes: usize,
}

/// Orders whose `sin_cos` one direct evaluation gives: the first of each
/// span directly, the others by angle addition from it, each adding a few
/// ulp of rounding (a span of 4 keeps every order within about 1e-15).
const RECURRENCE_SPAN: usize = 4;

impl HalfSineShapes {
    /// `(sin, cos)` of `j pi x / L` for the orders `j = first ..` (one per
    /// entry of `out`): `first` and 1 directly, the rest by
    /// `sin((j + 1) a) = sin(j a) cos(a) + cos(j a) sin(a)` and its cosine.
    fn sines(&self, x: f64, first: usize, out: &mut [(f64, f64)]) {
        let angle = PI / self.length * x;
        let (sin_1, cos_1) = angle.sin_cos();
        let (mut sin, mut cos) = if first == 1 {
            (sin_1, cos_1)
        } else {
            (first as f64 * PI / self.length * x).sin_cos()
        };
        for value in out.iter_mut() {
            *value = (sin, cos);
            (sin, cos) = (sin * cos_1 + cos * sin_1, cos * cos_1 - sin * sin_1);
        }
    }
}

impl ModeShapes for HalfSineShapes {
    fn mode_count(&self) -> usize {
        self.modes
    }

    fn evaluate(&self, x: f64, y: f64, out: &mut [ModeSample]) {
        if !self.contains(x, y) {
            out.iter_mut().for_each(|s| *s = ModeSample::default());
            return;
        }
        let orders = out.len().div_ceil(3);
        let mut sines = [(0.0, 0.0); RECURRENCE_SPAN];
        for (block, samples) in out.chunks_mut(3 * RECURRENCE_SPAN).enumerate() {
            let first = block * RECURRENCE_SPAN + 1;
            let span = RECURRENCE_SPAN.min(orders + 1 - first);
            self.sines(x, first, &mut sines[..span]);
            for (i, samples) in samples.chunks_mut(3).enumerate() {
                let k = (first + i) as f64 * PI / self.length;
                let (sin, cos) = sines[i];
                let s = [sin, k * cos, -k * k * sin];
                for (family, sample) in samples.iter_mut().enumerate() {
                    *sample = half_sine_sample(family, s, y);
                }
            }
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

    #[test]
    fn the_recurrence_matches_direct_sines_to_about_1e_15() {
        let beam = BeamDeck::PAPER;
        let shapes = HalfSineShapes {
            length: beam.length,
            width: beam.width,
            modes: 150,
        };
        let mut out = vec![ModeSample::default(); shapes.modes];
        for x in [0.0, 1e-3, 3.7, 12.5, 25.0, 33.3, 49.99, beam.length] {
            shapes.evaluate(x, 0.3, &mut out);
            for (order, samples) in out.chunks(3).enumerate() {
                let k = (order + 1) as f64 * PI / beam.length;
                let (sin, cos) = (k * x).sin_cos();
                let value = samples[0].value[2];
                let slope = samples[0].gradient[(2, 0)];
                // Both carry the rounding of their argument (the direct
                // one of `k x`, the recurrence of `x pi / L` times the
                // order), an ulp or two of `k x`; beyond it, 1e-15.
                let allowed = 1e-15 + 2.0 * f64::EPSILON * (k * x).abs();
                let order = order + 1;
                assert!((value - sin).abs() <= allowed, "order {order} at {x}");
                assert!((slope / k - cos).abs() <= allowed, "order {order} at {x}");
            }
        }
    }

    #[test]
    fn the_first_three_modes_are_the_papers_beam() {
        let beam = BeamDeck::PAPER;
        let deck = half_sine_deck(&beam, 3).unwrap();
        let paper = beam.build().unwrap();
        assert_eq!(deck.modes(), paper.modes());
        let (mut a, mut b) = (
            vec![ModeSample::default(); 3],
            vec![ModeSample::default(); 3],
        );
        for (x, y) in [(3.0, 0.1), (25.0, -1.2), (49.0, 1.9)] {
            deck.shapes().evaluate(x, y, &mut a);
            paper.shapes().evaluate(x, y, &mut b);
            assert_eq!(a, b);
        }
    }
}
