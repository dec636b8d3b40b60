//! Polynomial tools of the modal stepper: Chebyshev-Lobatto nodes on
//! `[0, 1]` with barycentric interpolation through them, the two highest
//! Chebyshev coefficients of the interpolant (the stepper's error
//! estimate), and Gauss-Legendre rules.
//!
//! Interpolation at Chebyshev-Lobatto points converges geometrically for
//! the smooth functions a step carries (the walker's load between two foot
//! changes, the deck's response) and its Lebesgue constant grows only
//! logarithmically, so a degree of 16 costs no accuracy to rounding.

use std::f64::consts::PI;

/// The `degree + 1` Chebyshev-Lobatto points of `[0, 1]`, increasing, with
/// their barycentric weights and the rows that give the two highest
/// Chebyshev coefficients.
#[derive(Clone, Debug, PartialEq)]
pub struct LobattoNodes {
    /// `theta_i = (1 - cos(i pi / P)) / 2`, `i = 0..=P`.
    pub theta: Vec<f64>,
    /// Barycentric weights `(-1)^i`, halved at both ends.
    barycentric: Vec<f64>,
    /// Rows `P - 3 ..= P` of the discrete cosine transform, node by node:
    /// the four highest Chebyshev coefficients are these rows times the
    /// node values.
    highest: Vec<[f64; 4]>,
}

impl LobattoNodes {
    pub fn new(degree: usize) -> Self {
        assert!(degree >= 4, "at least five nodes");
        let p = degree as f64;
        let theta = (0..=degree)
            .map(|i| match i {
                0 => 0.0,
                i if i == degree => 1.0,
                i => 0.5 * (1.0 - (i as f64 * PI / p).cos()),
            })
            .collect();
        let end_half = |i: usize| if i == 0 || i == degree { 0.5 } else { 1.0 };
        let sign = |i: usize| if i % 2 == 0 { 1.0 } else { -1.0 };
        let barycentric = (0..=degree).map(|i| sign(i) * end_half(i)).collect();
        // Discrete cosine transform of type I; the highest row carries a
        // further half.
        let row = |j: usize| -> Vec<f64> {
            let last = if j == degree { 0.5 } else { 1.0 };
            (0..=degree)
                .map(|i| 2.0 / p * last * end_half(i) * ((j * i) as f64 * PI / p).cos())
                .collect()
        };
        let rows = [
            row(degree - 3),
            row(degree - 2),
            row(degree - 1),
            row(degree),
        ];
        let highest = (0..=degree)
            .map(|i| rows.each_ref().map(|row| row[i]))
            .collect();
        Self {
            theta,
            barycentric,
            highest,
        }
    }

    pub fn degree(&self) -> usize {
        self.theta.len() - 1
    }

    /// The Lagrange basis of the nodes at `theta`: `out[i] = l_i(theta)`.
    pub fn basis_at(&self, theta: f64, out: &mut [f64]) {
        if let Some(i) = self.theta.iter().position(|&node| node == theta) {
            out.fill(0.0);
            out[i] = 1.0;
            return;
        }
        // The quotients apart from their sum, so that they are divided two
        // at a time.
        for ((value, &node), &weight) in out.iter_mut().zip(&self.theta).zip(&self.barycentric) {
            *value = weight / (theta - node);
        }
        let total = out.iter().fold(0.0, |total, value| total + value);
        let scale = 1.0 / total;
        out.iter_mut().for_each(|value| *value *= scale);
    }

    /// The error of the interpolant through `values` (one value per node,
    /// `stride` apart starting at `offset`), estimated from its highest
    /// Chebyshev coefficients: the larger of the top pair, times the rate
    /// at which the pairs decay (at most 1), i.e. the size of the next pair.
    /// Pairs, because a function with a symmetry has every other
    /// coefficient zero.
    pub fn tail(&self, values: &[f64], offset: usize, stride: usize) -> f64 {
        self.tail_and_rate(values, offset, stride).0
    }

    /// [`LobattoNodes::tail`] and the rate it decays by per pair of
    /// coefficients (1 where the top pair is no smaller than the one below).
    pub fn tail_and_rate(&self, values: &[f64], offset: usize, stride: usize) -> (f64, f64) {
        tail_of(self.highest_coefficients(values, offset, stride))
    }

    /// The four highest Chebyshev coefficients of the interpolant through
    /// `values` (one value per node, `stride` apart starting at `offset`).
    fn highest_coefficients(&self, values: &[f64], offset: usize, stride: usize) -> [f64; 4] {
        let (mut low, mut high) = ([0.0f64; 2], [0.0f64; 2]);
        let values = values[offset..].iter().step_by(stride);
        for (weights, &value) in self.highest.iter().zip(values) {
            low[0] += weights[0] * value;
            low[1] += weights[1] * value;
            high[0] += weights[2] * value;
            high[1] += weights[3] * value;
        }
        [low[0], low[1], high[0], high[1]]
    }

    /// [`LobattoNodes::tail_and_rate`] of each of the `width` components
    /// of `values`, node-major with `width` values per node and this
    /// degree's nodes every `every`-th node, into `out`: component by
    /// component, the four coefficients summed in registers.
    pub fn tails_and_rates(
        &self,
        values: &[f64],
        width: usize,
        every: usize,
        out: &mut [(f64, f64)],
    ) {
        for (j, out) in out.iter_mut().enumerate().take(width) {
            *out = tail_of(self.highest_coefficients(values, j, every * width));
        }
    }
}

/// The tail and rate of [`LobattoNodes::tail_and_rate`] from the four
/// highest Chebyshev coefficients.
fn tail_of(c: [f64; 4]) -> (f64, f64) {
    let top = c[2].abs().max(c[3].abs());
    let below = c[0].abs().max(c[1].abs());
    if top >= below {
        (top, 1.0)
    } else {
        let rate = top / below;
        (top * rate, rate)
    }
}

/// The `n`-point Gauss-Legendre rule on `[0, 1]`: nodes and weights.
pub fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut nodes = vec![0.0; n];
    let mut weights = vec![0.0; n];
    for i in 0..n {
        // Newton's method on P_n from the usual asymptotic guess.
        let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut derivative = 0.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=n {
                let k = k as f64;
                let p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
                p0 = p1;
                p1 = p2;
            }
            let pn = if n == 0 { 1.0 } else { p1 };
            let pn_minus = if n == 1 { 1.0 } else { p0 };
            derivative = n as f64 * (x * pn - pn_minus) / (x * x - 1.0);
            let dx = pn / derivative;
            x -= dx;
            if dx.abs() <= 1e-16 {
                break;
            }
        }
        nodes[i] = 0.5 * (1.0 - x);
        weights[i] = 1.0 / ((1.0 - x * x) * derivative * derivative);
    }
    (nodes, weights)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_legendre_integrates_polynomials_of_degree_2n_minus_1_exactly() {
        for n in [1, 2, 5, 16, 40] {
            let (x, w) = gauss_legendre(n);
            assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-14, "n {n}");
            for degree in 0..2 * n {
                let integral: f64 = x
                    .iter()
                    .zip(&w)
                    .map(|(x, w)| w * x.powi(degree as i32))
                    .sum();
                let exact = 1.0 / (degree as f64 + 1.0);
                assert!((integral - exact).abs() < 1e-14, "n {n} degree {degree}");
            }
        }
    }

    #[test]
    fn each_degree_is_every_other_node_of_twice_the_degree() {
        for degree in [4, 8] {
            let (coarse, fine) = (LobattoNodes::new(degree), LobattoNodes::new(2 * degree));
            for (i, theta) in coarse.theta.iter().enumerate() {
                assert_eq!(theta.to_bits(), fine.theta[2 * i].to_bits(), "{degree} {i}");
            }
        }
    }

    #[test]
    fn interpolation_reproduces_polynomials_and_converges_for_smooth_functions() {
        let nodes = LobattoNodes::new(12);
        let mut basis = vec![0.0; 13];
        let cubic = |t: f64| 1.0 - 2.0 * t + 0.5 * t * t * t;
        let values: Vec<f64> = nodes.theta.iter().map(|&t| cubic(t)).collect();
        for theta in [0.0, 0.013, 0.37, 0.5, 0.999, 1.0] {
            nodes.basis_at(theta, &mut basis);
            let p: f64 = basis.iter().zip(&values).map(|(l, f)| l * f).sum();
            assert!((p - cubic(theta)).abs() < 1e-14, "{theta}");
        }
        // A polynomial of degree < P - 1 has vanishing top coefficients.
        assert!(nodes.tail(&values, 0, 1) < 1e-14);
        // T_12 (on [0, 1]) is all in the top coefficient: nothing decays.
        let chebyshev = |j: f64| -> Vec<f64> {
            nodes
                .theta
                .iter()
                .map(|&t| (j * (1.0 - 2.0 * t).acos()).cos())
                .collect()
        };
        assert!((nodes.tail(&chebyshev(12.0), 0, 1) - 1.0).abs() < 1e-13);
        // Coefficients 1e-6 (degree 10) and 1e-8 (degree 12): next pair 1e-10.
        let decaying: Vec<f64> = (chebyshev(10.0).iter().zip(chebyshev(12.0)))
            .map(|(a, b)| 1e-6 * a + 1e-8 * b)
            .collect();
        assert!((nodes.tail(&decaying, 0, 1) - 1e-10).abs() < 1e-14);
        let smooth = |t: f64| (3.0 * t).sin();
        let values: Vec<f64> = nodes.theta.iter().map(|&t| smooth(t)).collect();
        nodes.basis_at(0.421, &mut basis);
        let p: f64 = basis.iter().zip(&values).map(|(l, f)| l * f).sum();
        assert!((p - smooth(0.421)).abs() < 1e-10);
    }
}
