//! Frequency weightings of whole-body vibration, ISO 2631-1:1997 as defined
//! in ISO 8041: Wk (vertical) and Wd (horizontal), for the MTVV of the
//! response metrics ([`crate::physics::response_metrics`]).
//!
//! Each weighting is the product of second-order sections, with
//! `w_i = 2 pi f_i` (parameters of ISO 8041 as tabulated in the Larson
//! Davis HVM200 Reference Manual, Table 3.1, "Parameters and transfer
//! functions of the frequency weightings (source: ISO 8041)"):
//!
//! - band limiting: high pass `s^2 / (s^2 + w1 s / Q1 + w1^2)` and low pass
//!   `w2^2 / (s^2 + w2 s / Q2 + w2^2)`, `Q1 = Q2 = 1 / sqrt(2)`;
//! - acceleration-velocity transition
//!   `(1 + s / w3) w4^2 / (s^2 + w4 s / Q4 + w4^2)`;
//! - upward step `(s^2 + w5 s / Q5 + w5^2) / (s^2 + w6 s / Q6 + w6^2)`
//!   (Wk only);
//! - gain `K`.
//!
//! The filter runs in continuous time on the piecewise-linear sampled
//! signal, stepped exactly over each sample interval (first-order hold:
//! the exponential of the state matrix augmented with the input and its
//! slope), from rest. `hsi_walker.comfort.weighting` does the same for
//! recorded signals.

use nalgebra::{DMatrix, DVector};
use std::f64::consts::{FRAC_1_SQRT_2, PI};

/// One weighting's parameters (Hz; `None`: the section is absent).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Weighting {
    pub name: &'static str,
    pub f1: f64,
    pub f2: f64,
    pub f3: f64,
    pub f4: f64,
    pub q4: f64,
    /// `(f5, q5, f6, q6)` of the upward step.
    pub step: Option<(f64, f64, f64, f64)>,
    pub gain: f64,
}

/// Wk, vertical whole-body vibration (ISO 2631-1), ISO 8041's parameters.
pub const WK: Weighting = Weighting {
    name: "Wk",
    f1: 0.4,
    f2: 100.0,
    f3: 12.5,
    f4: 12.5,
    q4: 0.63,
    step: Some((2.37, 0.91, 3.35, 0.91)),
    gain: 1.0,
};

/// Wd, horizontal whole-body vibration (ISO 2631-1), ISO 8041's parameters.
pub const WD: Weighting = Weighting {
    name: "Wd",
    f1: 0.4,
    f2: 100.0,
    f3: 2.0,
    f4: 2.0,
    q4: 0.63,
    step: None,
    gain: 1.0,
};

/// `(b2 s^2 + b1 s + b0) / (s^2 + a1 s + a0)` as `([b2, b1, b0], [a1, a0])`.
type Section = ([f64; 3], [f64; 2]);

impl Weighting {
    fn sections(&self) -> Vec<Section> {
        let w = 2.0 * PI;
        let (w1, w2, w3, w4) = (w * self.f1, w * self.f2, w * self.f3, w * self.f4);
        let q = FRAC_1_SQRT_2;
        let mut out = vec![
            ([1.0, 0.0, 0.0], [w1 / q, w1 * w1]),
            ([0.0, 0.0, w2 * w2], [w2 / q, w2 * w2]),
            ([0.0, w4 * w4 / w3, w4 * w4], [w4 / self.q4, w4 * w4]),
        ];
        if let Some((f5, q5, f6, q6)) = self.step {
            let (w5, w6) = (w * f5, w * f6);
            out.push(([1.0, w5 / q5, w5 * w5], [w6 / q6, w6 * w6]));
        }
        out
    }

    /// `|W(j 2 pi f)|`: the gain at `frequency` (Hz).
    pub fn response(&self, frequency: f64) -> f64 {
        let s = nalgebra::Complex::new(0.0, 2.0 * PI * frequency);
        let mut h = nalgebra::Complex::new(self.gain, 0.0);
        for ([b2, b1, b0], [a1, a0]) in self.sections() {
            h *= (s * s * b2 + s * b1 + b0) / (s * s + s * a1 + a0);
        }
        h.norm()
    }

    /// The sections in series as one `(A, B, C, D)`, each in controllable
    /// form, the input of each the output of the one before.
    fn state_space(&self) -> (DMatrix<f64>, DVector<f64>, DVector<f64>, f64) {
        let sections = self.sections();
        let n = 2 * sections.len();
        let mut a = DMatrix::zeros(n, n);
        let mut b = DVector::zeros(n);
        // The input of the next section is `c x + d u`.
        let (mut c, mut d) = (DVector::zeros(n), self.gain);
        for (k, ([b2, b1, b0], [a1, a0])) in sections.into_iter().enumerate() {
            let i = 2 * k;
            a[(i, i + 1)] = 1.0;
            for j in 0..n {
                a[(i + 1, j)] += c[j];
            }
            a[(i + 1, i)] -= a0;
            a[(i + 1, i + 1)] -= a1;
            b[i + 1] = d;
            let mut own = DVector::zeros(n);
            own[i] = b0 - b2 * a0;
            own[i + 1] = b1 - b2 * a1;
            c = own + c * b2;
            d *= b2;
        }
        (a, b, c, d)
    }
}

/// A weighting stepped over a fixed sample interval.
#[derive(Clone, Debug, PartialEq)]
pub struct WeightingFilter {
    /// `x <- phi x + from_value u_0 + from_slope (u_1 - u_0) / dt`.
    phi: DMatrix<f64>,
    from_value: DVector<f64>,
    from_slope: DVector<f64>,
    c: DVector<f64>,
    d: f64,
    interval: f64,
}

impl WeightingFilter {
    pub fn new(weighting: &Weighting, interval: f64) -> Self {
        let (a, b, c, d) = weighting.state_space();
        let n = a.nrows();
        // z = (x, u, u'), u' constant over the interval.
        let mut m = DMatrix::zeros(n + 2, n + 2);
        m.view_mut((0, 0), (n, n)).copy_from(&a);
        m.view_mut((0, n), (n, 1)).copy_from(&b);
        m[(n, n + 1)] = 1.0;
        let e = (m * interval).exp();
        Self {
            phi: e.view((0, 0), (n, n)).into_owned(),
            from_value: e.view((0, n), (n, 1)).column(0).into_owned(),
            from_slope: e.view((0, n + 1), (n, 1)).column(0).into_owned(),
            c,
            d,
            interval,
        }
    }

    /// The size of the filter's state.
    pub fn order(&self) -> usize {
        self.c.len()
    }

    /// The weighted value at the first sample `u`, the state at rest.
    pub fn start(&self, u: f64) -> f64 {
        self.d * u
    }

    /// Steps `state` over one interval from sample `previous` to `u`, and
    /// gives the weighted value at `u`.
    pub fn step(&self, state: &mut [f64], previous: f64, u: f64) -> f64 {
        let x = DVector::from_column_slice(state);
        let slope = (u - previous) / self.interval;
        let next = &self.phi * x + &self.from_value * previous + &self.from_slope * slope;
        state.copy_from_slice(next.as_slice());
        self.c.dot(&next) + self.d * u
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The amplitude the filter gives a sine after its transient.
    fn steady_amplitude(weighting: &Weighting, frequency: f64) -> f64 {
        let dt = 1e-3;
        let filter = WeightingFilter::new(weighting, dt);
        let mut state = vec![0.0; filter.order()];
        let signal = |i: usize| (2.0 * PI * frequency * i as f64 * dt).sin();
        let (settle, count) = (60_000, 20_000);
        let mut peak = 0.0f64;
        for i in 1..settle + count {
            let y = filter.step(&mut state, signal(i - 1), signal(i));
            if i >= settle {
                peak = peak.max(y.abs());
            }
        }
        peak
    }

    #[test]
    fn a_sine_comes_out_scaled_by_the_transfer_functions_gain() {
        // The state-space form and its exact stepping against the product
        // of the sections at s = j w: the amplitude of a sampled sine's
        // peak is within the sampling's (w dt)^2 / 8 of it.
        for (weighting, frequency) in [(&WK, 1.9), (&WK, 8.0), (&WD, 0.9), (&WD, 3.0)] {
            let gain = weighting.response(frequency);
            let got = steady_amplitude(weighting, frequency);
            let bound = (2.0 * PI * frequency * 1e-3).powi(2) / 8.0 + 1e-6;
            assert!(
                (got / gain - 1.0).abs() < bound,
                "{} at {frequency} Hz: {got} against {gain}",
                weighting.name
            );
        }
    }

    #[test]
    fn wk_meets_iso_8041s_design_goal_at_6_31_hz() {
        // ISO 8041-1:2017 Table B.8, design goal of Wk at 6.31 Hz (band 8).
        assert!((WK.response(10f64.powf(0.8)) - 1.054).abs() < 1e-3);
    }
}
