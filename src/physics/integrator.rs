//! The Dormand-Prince 5(4) embedded Runge-Kutta pair with its continuous
//! extension of order 4, for `y' = F(t, y)`.
//!
//! The coupled system is linear in `(eta, eta')` with coefficients that are
//! smooth between foot changes: a high-order explicit pair with local error
//! control takes long steps there, and the caller lands exactly on every
//! discontinuity. The last stage is the first of the next step (FSAL); the
//! dense output lets a co-simulation step end inside an integrator step.

use crate::codec::{Reader, Writer};
use crate::physics::error::{ParamError, SimError, StateError};

const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
// Fifth-order weights (also row 7 of the tableau).
const B1: f64 = 35.0 / 384.0;
const B3: f64 = 500.0 / 1113.0;
const B4: f64 = 125.0 / 192.0;
const B5: f64 = -2187.0 / 6784.0;
const B6: f64 = 11.0 / 84.0;
// Fifth- minus fourth-order weights: the local error estimate.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Continuous extension.
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// Scratch space for one step: stage derivatives and the trial state.
#[derive(Clone, Debug, Default)]
pub struct Stages {
    k: [Vec<f64>; 7],
    trial: Vec<f64>,
}

impl Stages {
    pub fn new(dim: usize) -> Self {
        Self {
            k: std::array::from_fn(|_| vec![0.0; dim]),
            trial: vec![0.0; dim],
        }
    }
}

/// The dense-output polynomial of one accepted step on `[start, start + width]`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Interpolant {
    pub start: f64,
    pub width: f64,
    /// Five coefficient vectors, concatenated.
    pub coefficients: Vec<f64>,
}

impl Interpolant {
    /// `y(start + theta width)` for `theta` in `[0, 1]`.
    pub fn evaluate(&self, t: f64, out: &mut [f64]) {
        let dim = out.len();
        let theta = (t - self.start) / self.width;
        let rest = 1.0 - theta;
        let c = &self.coefficients;
        for (j, y) in out.iter_mut().enumerate() {
            *y = c[j]
                + theta
                    * (c[dim + j]
                        + rest
                            * (c[2 * dim + j] + theta * (c[3 * dim + j] + rest * c[4 * dim + j])));
        }
    }
}

/// Result of one attempted step.
pub struct Attempt {
    /// Weighted RMS norm of the local error estimate (accept if <= 1).
    pub error: f64,
}

/// Attempts a step of width `h` from `(t, y)` with `k1 = F(t, y)` already in
/// `fsal`. On return `stages.trial` holds `y(t + h)` and `stages.k[6]`
/// holds `F(t + h, y(t + h))`. `scale(j, y0, y1)` weights component `j` of
/// the error.
pub fn attempt_step<F, S>(
    rhs: &mut F,
    t: f64,
    y: &[f64],
    fsal: &[f64],
    h: f64,
    stages: &mut Stages,
    scale: S,
) -> Result<Attempt, SimError>
where
    F: FnMut(f64, &[f64], &mut [f64]) -> Result<(), SimError>,
    S: Fn(usize, f64, f64) -> f64,
{
    let dim = y.len();
    let Stages { k, trial } = stages;
    k[0].copy_from_slice(fsal);
    let stage = |trial: &mut Vec<f64>, k: &[Vec<f64>; 7], weights: &[(usize, f64)]| {
        for j in 0..dim {
            let mut sum = 0.0;
            for &(s, a) in weights {
                sum += a * k[s][j];
            }
            trial[j] = y[j] + h * sum;
        }
    };
    stage(trial, k, &[(0, A21)]);
    rhs(t + C2 * h, trial, &mut k[1])?;
    stage(trial, k, &[(0, A31), (1, A32)]);
    rhs(t + C3 * h, trial, &mut k[2])?;
    stage(trial, k, &[(0, A41), (1, A42), (2, A43)]);
    rhs(t + C4 * h, trial, &mut k[3])?;
    stage(trial, k, &[(0, A51), (1, A52), (2, A53), (3, A54)]);
    rhs(t + C5 * h, trial, &mut k[4])?;
    stage(
        trial,
        k,
        &[(0, A61), (1, A62), (2, A63), (3, A64), (4, A65)],
    );
    rhs(t + h, trial, &mut k[5])?;
    stage(trial, k, &[(0, B1), (2, B3), (3, B4), (4, B5), (5, B6)]);
    rhs(t + h, trial, &mut k[6])?;

    let mut sum = 0.0;
    for j in 0..dim {
        let estimate = h
            * (E1 * k[0][j]
                + E3 * k[2][j]
                + E4 * k[3][j]
                + E5 * k[4][j]
                + E6 * k[5][j]
                + E7 * k[6][j]);
        let weighted = estimate / scale(j, y[j], trial[j]);
        sum += weighted * weighted;
    }
    let error = (sum / dim.max(1) as f64).sqrt();
    if !error.is_finite() {
        return Err(SimError::NonFinite { time: t });
    }
    Ok(Attempt { error })
}

/// Dense output of the step just attempted from `(t, y)` with width `h`.
pub fn interpolant(t: f64, y: &[f64], h: f64, stages: &Stages, into: &mut Interpolant) {
    let dim = y.len();
    let Stages { k, trial } = stages;
    into.start = t;
    into.width = h;
    into.coefficients.resize(5 * dim, 0.0);
    let c = &mut into.coefficients;
    for j in 0..dim {
        let increment = trial[j] - y[j];
        let r3 = h * k[0][j] - increment;
        c[j] = y[j];
        c[dim + j] = increment;
        c[2 * dim + j] = r3;
        c[3 * dim + j] = increment - h * k[6][j] - r3;
        c[4 * dim + j] = h
            * (D1 * k[0][j]
                + D3 * k[2][j]
                + D4 * k[3][j]
                + D5 * k[4][j]
                + D6 * k[5][j]
                + D7 * k[6][j]);
    }
}

/// The trial state and end derivative of the last attempt.
pub fn accepted(stages: &Stages) -> (&[f64], &[f64]) {
    (&stages.trial, &stages.k[6])
}

/// Step-size factor from the error norm of an attempt (order 5 controller
/// with safety factor and bounded change).
pub fn step_factor(error: f64, after_rejection: bool) -> f64 {
    let factor = if error == 0.0 {
        5.0
    } else {
        (0.9 * error.powf(-0.2)).clamp(0.2, 5.0)
    };
    if after_rejection {
        factor.min(1.0)
    } else {
        factor
    }
}

/// Integrator settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolverOptions {
    /// Relative tolerance of the local error, measured against the largest
    /// magnitude each modal coordinate has reached.
    pub tolerance: f64,
}

impl SolverOptions {
    pub const DEFAULT_TOLERANCE: f64 = 1e-8;

    /// Refuses a tolerance the error control cannot work with.
    pub fn validate(&self) -> Result<(), ParamError> {
        if self.tolerance.is_finite() && self.tolerance > 0.0 && self.tolerance < 1.0 {
            Ok(())
        } else {
            Err(ParamError::new(
                "tolerance",
                self.tolerance,
                "finite, > 0 and < 1",
            ))
        }
    }
}

impl Default for SolverOptions {
    fn default() -> Self {
        Self {
            tolerance: Self::DEFAULT_TOLERANCE,
        }
    }
}

/// Largest `omega h` an integrator step may take. Once a free vibration has
/// decayed below the error floor, accuracy no longer limits the step; the
/// Dormand-Prince pair's amplification `|R(i omega h)|` exceeds 1 from
/// `omega h ~ 1.0` on (1.0045 at 1.57), so larger steps would let an
/// undamped or lightly damped mode grow back. At 0.8 it is 0.99998.
const MAX_OMEGA_STEP: f64 = 0.8;

/// Upper bound of an integrator step (s), for systems with slow modes only.
const MAX_STEP: f64 = 0.25;

/// Absolute error floor, relative to the tolerance, for components that have
/// not moved yet (m, m/s, rad, rad/s).
const ABSOLUTE_ERROR_FLOOR: f64 = 1e-12;

/// Settings of the step-size control.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepControl {
    /// Relative tolerance of the local error, measured against the largest
    /// magnitude each component has reached.
    pub tolerance: f64,
    /// Largest step width (s).
    pub max_step: f64,
}

impl StepControl {
    /// Control for a system whose fastest oscillation is `highest_omega`
    /// (rad/s): steps stay where the pair does not amplify it.
    pub fn new(tolerance: f64, highest_omega: f64) -> Self {
        Self {
            tolerance,
            max_step: (MAX_OMEGA_STEP / highest_omega).min(MAX_STEP),
        }
    }
}

/// An accepted step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Taken {
    pub width: f64,
    /// `t + width`, or exactly the limit when the step landed on it.
    pub end: f64,
    pub landed: bool,
    /// Proposed width of the next step.
    pub next_step: f64,
    pub rejections: u64,
}

/// One error-controlled step from `(t, y)`, `derivative = F(t, y)`, that
/// does not pass `limit` (and lands exactly on it when it comes within 1 %
/// of a step), starting from the proposal `next_step` (0: none yet) and
/// shrinking until the local error passes. Component `j` is weighted by
/// `tolerance * max(|y0_j|, |y1_j|, peaks[j])`. On return `stages` holds the
/// step (see [`accepted`] and [`interpolant`]).
#[allow(clippy::too_many_arguments)]
pub fn controlled_step<F>(
    rhs: &mut F,
    t: f64,
    y: &[f64],
    derivative: &[f64],
    next_step: f64,
    limit: f64,
    control: StepControl,
    peaks: &[f64],
    stages: &mut Stages,
) -> Result<Taken, SimError>
where
    F: FnMut(f64, &[f64], &mut [f64]) -> Result<(), SimError>,
{
    let proposed = if next_step > 0.0 {
        next_step
    } else {
        1e-3 * control.max_step
    }
    .min(control.max_step);
    let tolerance = control.tolerance;
    let floor = tolerance * ABSOLUTE_ERROR_FLOOR;
    let scale =
        |j: usize, y0: f64, y1: f64| floor + tolerance * y0.abs().max(y1.abs()).max(peaks[j]);
    let resolution = 1e-14 * t.abs().max(1.0);
    let mut width = proposed;
    let mut rejections = 0;
    loop {
        let landed = t + 1.01 * width >= limit;
        if landed {
            width = limit - t;
        }
        let attempt = attempt_step(rhs, t, y, derivative, width, stages, scale)?;
        if attempt.error <= 1.0 {
            if stages.trial.iter().any(|v| !v.is_finite()) {
                return Err(SimError::NonFinite { time: t });
            }
            let factor = step_factor(attempt.error, rejections > 0);
            // A landing step is cut short: keep the longer proposal.
            let next_step = if landed && rejections == 0 {
                proposed.max(width * factor)
            } else {
                width * factor
            };
            return Ok(Taken {
                width,
                end: if landed { limit } else { t + width },
                landed,
                next_step,
                rejections,
            });
        }
        rejections += 1;
        width *= step_factor(attempt.error, true);
        if width < resolution {
            return Err(SimError::StepSizeUnderflow {
                time: t,
                step: width,
            });
        }
    }
}

/// Raises each running peak to the magnitude of the new state.
pub fn update_peaks(peaks: &mut [f64], y: &[f64]) {
    for (peak, value) in peaks.iter_mut().zip(y) {
        *peak = peak.max(value.abs());
    }
}

/// Work counters of the integrator since the start.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Statistics {
    pub accepted_steps: u64,
    pub rejected_steps: u64,
    pub rhs_evaluations: u64,
}

/// The integrator's state for `y' = F(t, y)`: the last node, `F` there, the
/// proposed next step, the dense output of the step that ends at the node,
/// the error scale and the work counters. Every engine drives one; it never
/// crosses the limit it is given, so the caller decides where `F` jumps.
#[derive(Clone, Debug)]
pub struct Stepper {
    control: StepControl,
    node_time: f64,
    node: Vec<f64>,
    /// `F(node_time, node)`, valid unless a break or an input change intervened.
    derivative: Vec<f64>,
    derivative_valid: bool,
    /// Proposed width of the next step (0: none yet).
    next_step: f64,
    dense: Interpolant,
    dense_valid: bool,
    /// Largest magnitude of each component so far: the error scale.
    peaks: Vec<f64>,
    statistics: Statistics,
    stages: Stages,
}

impl Stepper {
    /// At rest (`y = 0`) at `t = 0`.
    pub fn new(dim: usize, control: StepControl) -> Self {
        Self {
            control,
            node_time: 0.0,
            node: vec![0.0; dim],
            derivative: vec![0.0; dim],
            derivative_valid: false,
            next_step: 0.0,
            dense: Interpolant::default(),
            dense_valid: false,
            peaks: vec![0.0; dim],
            statistics: Statistics::default(),
            stages: Stages::new(dim),
        }
    }

    pub fn node_time(&self) -> f64 {
        self.node_time
    }

    pub fn node(&self) -> &[f64] {
        &self.node
    }

    pub fn statistics(&self) -> Statistics {
        self.statistics
    }

    /// One error-controlled step from the node that does not pass `limit`
    /// (see [`controlled_step`]); the node, its derivative (FSAL), the dense
    /// output, the peaks and the counters move with it.
    pub fn step<F>(&mut self, rhs: &mut F, limit: f64) -> Result<Taken, SimError>
    where
        F: FnMut(f64, &[f64], &mut [f64]) -> Result<(), SimError>,
    {
        let mut evaluations = 0u64;
        let mut counted = |t: f64, y: &[f64], dy: &mut [f64]| {
            evaluations += 1;
            rhs(t, y, dy)
        };
        if !self.derivative_valid {
            counted(self.node_time, &self.node, &mut self.derivative)?;
            self.derivative_valid = true;
        }
        let taken = controlled_step(
            &mut counted,
            self.node_time,
            &self.node,
            &self.derivative,
            self.next_step,
            limit,
            self.control,
            &self.peaks,
            &mut self.stages,
        )?;
        interpolant(
            self.node_time,
            &self.node,
            taken.width,
            &self.stages,
            &mut self.dense,
        );
        let (y_new, derivative_new) = accepted(&self.stages);
        self.node.copy_from_slice(y_new);
        self.derivative.copy_from_slice(derivative_new);
        self.node_time = taken.end;
        self.dense_valid = true;
        self.next_step = taken.next_step;
        update_peaks(&mut self.peaks, &self.node);
        self.statistics.accepted_steps += 1;
        self.statistics.rejected_steps += taken.rejections;
        self.statistics.rhs_evaluations += evaluations;
        Ok(taken)
    }

    /// `y(t)` for `t` in the last step (dense output), or the node.
    pub fn state_at(&self, t: f64, y: &mut [f64]) {
        if t == self.node_time || !self.dense_valid {
            y.copy_from_slice(&self.node);
        } else {
            self.dense.evaluate(t, y);
        }
    }

    /// Moves the node back to `t` inside the last step, so that an input
    /// change acts from `t` on; `F` is evaluated afresh there.
    pub fn restart_at(&mut self, t: f64) {
        if t < self.node_time && self.dense_valid {
            let mut y = std::mem::take(&mut self.node);
            self.dense.evaluate(t, &mut y);
            self.node = y;
            self.node_time = t;
        }
        self.dense_valid = false;
        self.derivative_valid = false;
    }

    /// `F` jumps at the node (a break): evaluate it afresh before the next step.
    pub fn invalidate_derivative(&mut self) {
        self.derivative_valid = false;
    }

    /// Appends the complete state, bit-exact.
    pub fn write(&self, w: &mut Writer) {
        w.f64(self.node_time);
        w.f64(self.next_step);
        w.f64s(&self.node);
        w.bool(self.derivative_valid);
        w.f64s(&self.derivative);
        w.bool(self.dense_valid);
        if self.dense_valid {
            w.f64(self.dense.start);
            w.f64(self.dense.width);
            w.f64s(&self.dense.coefficients);
        }
        w.f64s(&self.peaks);
        w.u64(self.statistics.accepted_steps);
        w.u64(self.statistics.rejected_steps);
        w.u64(self.statistics.rhs_evaluations);
    }

    /// Reads what [`Stepper::write`] wrote for a stepper of the same
    /// dimension; on error `self` is unchanged.
    pub fn read(&mut self, r: &mut Reader<'_>) -> Result<(), StateError> {
        let dim = self.node.len();
        let mut next = self.clone();
        next.node_time = r.f64("node time")?;
        next.next_step = r.f64("step size")?;
        r.f64s_into(&mut next.node, "node")?;
        next.derivative_valid = r.bool("derivative")?;
        r.f64s_into(&mut next.derivative, "derivative")?;
        next.dense_valid = r.bool("dense output")?;
        next.dense.coefficients.resize(5 * dim, 0.0);
        if next.dense_valid {
            next.dense.start = r.f64("dense start")?;
            next.dense.width = r.f64("dense width")?;
            r.f64s_into(&mut next.dense.coefficients, "dense output")?;
        }
        r.f64s_into(&mut next.peaks, "peaks")?;
        next.statistics = Statistics {
            accepted_steps: r.u64("accepted steps")?,
            rejected_steps: r.u64("rejected steps")?,
            rhs_evaluations: r.u64("evaluations")?,
        };
        let finite = |values: &[f64]| values.iter().all(|v| v.is_finite());
        if !(next.node_time.is_finite() && next.node_time >= 0.0) {
            return Err(StateError::Invalid("time"));
        }
        if !(next.next_step.is_finite() && next.next_step >= 0.0) {
            return Err(StateError::Invalid("step size"));
        }
        if !(finite(&next.node) && finite(&next.derivative) && finite(&next.peaks)) {
            return Err(StateError::Invalid("modal state"));
        }
        if next.dense_valid
            && !(next.dense.start.is_finite()
                && next.dense.width > 0.0
                && next.dense.start <= next.node_time
                && finite(&next.dense.coefficients))
        {
            return Err(StateError::Invalid("dense output"));
        }
        *self = next;
        Ok(())
    }

    /// Whether [`Stepper::state_at`] can report `t`: not after the node,
    /// and inside the last step if its dense output is kept.
    pub fn can_report(&self, t: f64) -> bool {
        t <= self.node_time && (!self.dense_valid || self.dense.start <= t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `y = (sin t, cos t)`: `y' = (y_1, -y_0)`.
    fn oscillator(_t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), SimError> {
        dy[0] = y[1];
        dy[1] = -y[0];
        Ok(())
    }

    /// Errors of one step of width `h` from `t = 0.3`: at the end, and of the
    /// dense output at `theta = 0.37`.
    fn one_step_errors(h: f64) -> (f64, f64, f64) {
        let t0: f64 = 0.3;
        let y0 = [t0.sin(), t0.cos()];
        let mut k1 = [0.0; 2];
        oscillator(t0, &y0, &mut k1).unwrap();
        let mut stages = Stages::new(2);
        let attempt =
            attempt_step(&mut oscillator, t0, &y0, &k1, h, &mut stages, |_, _, _| 1.0).unwrap();
        let (y1, _) = accepted(&stages);
        let t1 = t0 + h;
        let end_error = (y1[0] - t1.sin()).abs().max((y1[1] - t1.cos()).abs());
        let mut dense = Interpolant::default();
        interpolant(t0, &y0, h, &stages, &mut dense);
        let tm = t0 + 0.37 * h;
        let mut ym = [0.0; 2];
        dense.evaluate(tm, &mut ym);
        let dense_error = (ym[0] - tm.sin()).abs().max((ym[1] - tm.cos()).abs());
        (end_error, dense_error, attempt.error)
    }

    #[test]
    fn local_errors_have_the_orders_of_the_pair() {
        let (end_a, dense_a, estimate_a) = one_step_errors(0.2);
        let (end_b, dense_b, estimate_b) = one_step_errors(0.1);
        // Fifth-order solution: local error O(h^6); order-4 dense output and
        // the embedded estimate: O(h^5).
        let order = |a: f64, b: f64| (a / b).log2();
        assert!(
            (order(end_a, end_b) - 6.0).abs() < 0.5,
            "end {}",
            order(end_a, end_b)
        );
        assert!(
            (order(dense_a, dense_b) - 5.0).abs() < 0.5,
            "dense {}",
            order(dense_a, dense_b)
        );
        assert!(
            (order(estimate_a, estimate_b) - 5.0).abs() < 0.5,
            "estimate"
        );
        assert!(
            estimate_a > end_a,
            "the estimate bounds the error of the solution"
        );
    }

    #[test]
    fn dense_output_meets_both_ends_exactly() {
        let t0: f64 = 1.0;
        let y0 = [t0.sin(), t0.cos()];
        let mut k1 = [0.0; 2];
        oscillator(t0, &y0, &mut k1).unwrap();
        let mut stages = Stages::new(2);
        attempt_step(
            &mut oscillator,
            t0,
            &y0,
            &k1,
            0.25,
            &mut stages,
            |_, _, _| 1.0,
        )
        .unwrap();
        let mut dense = Interpolant::default();
        interpolant(t0, &y0, 0.25, &stages, &mut dense);
        let mut at = [0.0; 2];
        dense.evaluate(t0, &mut at);
        assert_eq!(at, y0);
        dense.evaluate(t0 + 0.25, &mut at);
        let (y1, _) = accepted(&stages);
        for j in 0..2 {
            assert!((at[j] - y1[j]).abs() < 1e-15);
        }
    }
}
