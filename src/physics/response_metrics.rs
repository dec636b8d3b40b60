//! Response metrics of deck accelerations, the quantities the comfort
//! criteria of the design guides bound: the peak `|a|`, the running RMS
//! over a window `T` (ISO 2631-1:1997 eq. (4), linear integration, `T = 1 s`
//! by default as in HiVoSS), its largest value so far, and the same of the
//! frequency-weighted signal (the MTVV, ISO 2631-1:1997 eq. (5); the
//! weightings are [`crate::physics::weighting`]).
//!
//! Each channel is one component of the acceleration at one deck point,
//! `a = sum_k w_k eta_k''` with `w_k` that component of mode `k`'s shape
//! there. It is sampled at the instants `t_i = i dt`, `i = 0, 1, ...`, of a
//! fixed grid from the start, from the integrator's dense output
//! ([`crate::physics::engine::Engine::advance_sampling`]), so the metrics
//! depend neither on the communication step nor on the integrator's steps.
//! Between samples the signal is the line joining them and before `t = 0`
//! it is zero (the deck starts at rest), exactly as
//! `hsi_walker.comfort.metrics` takes a recorded signal. The running RMS at
//! `t_i` is the exact integral of the square of that piecewise-linear signal
//! over `[t_i - T, t_i]`: with `K = floor(T / dt)` whole intervals and the
//! rest `r = T - K dt` of the one before them,
//!
//! `T ms_i = sum_{j = i-K+1..i} dt (a_{j-1}^2 + a_{j-1} a_j + a_j^2) / 3 + r (p^2 + p b + b^2) / 3`,
//!
//! `b = a_{i-K}`, `p = b + (a_{i-K-1} - b) r / dt` (the line's value at
//! `t_i - T`), terms before `t = 0` being zero. The peak of a
//! piecewise-linear signal is at a sample. The metrics change only at
//! sample instants.

use crate::codec::{Reader, Writer};
use crate::physics::engine::ModalSampler;
use crate::physics::error::{ParamError, StateError};
use crate::physics::weighting::{Weighting, WeightingFilter};

/// The running-RMS window of HiVoSS and ISO 2631-1 (s).
pub const DEFAULT_WINDOW: f64 = 1.0;
/// The default sampling interval (s): the linear interpolation between
/// samples is then within `dt^2 / 8 |a''|`, 5e-4 of the amplitude at 10 Hz.
pub const DEFAULT_INTERVAL: f64 = 1e-3;
/// Most samples per window: the window's samples are kept, 16 bytes each.
pub const MAX_WINDOW_SAMPLES: usize = 1_000_000;

/// The sampling interval and the running-RMS window, checked together.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MetricsSettings {
    /// `dt` (s).
    pub interval: f64,
    /// `T` (s).
    pub window: f64,
}

impl Default for MetricsSettings {
    fn default() -> Self {
        Self {
            interval: DEFAULT_INTERVAL,
            window: DEFAULT_WINDOW,
        }
    }
}

impl MetricsSettings {
    /// `K = floor(T / dt)` and `r / dt`, after checking both values; the
    /// errors name the FMU parameters `metrics.sample_interval` and
    /// `metrics.window`. A `T / dt` within 1e-9 of an integer is taken as
    /// that integer.
    pub fn window_samples(&self) -> Result<(usize, f64), ParamError> {
        let Self { interval, window } = *self;
        if !(window.is_finite() && window > 0.0) {
            return Err(ParamError::new(
                "metrics.window",
                window,
                "finite and > 0 s",
            ));
        }
        let smallest = window / MAX_WINDOW_SAMPLES as f64;
        if !(interval.is_finite() && interval >= smallest && interval <= window) {
            return Err(ParamError::new(
                "metrics.sample_interval",
                interval,
                format!(
                    "[metrics.window / {MAX_WINDOW_SAMPLES}, metrics.window] = [{smallest}, {window}] s"
                ),
            ));
        }
        let ratio = window / interval;
        let whole = (ratio + 1e-9).floor().max(1.0);
        Ok((whole as usize, (ratio - whole).max(0.0)))
    }
}

/// The peak and running RMS of one sampled signal.
#[derive(Clone, Debug, PartialEq)]
struct Signal {
    /// The last `K + 2` samples, a ring indexed by sample modulo `K + 2`.
    samples: Vec<f64>,
    peak: f64,
    /// `int a^2` over each of the last `K` intervals, a ring indexed by the
    /// interval's end sample modulo `K`.
    pieces: Vec<f64>,
    /// Their sum.
    sum: f64,
    rms: f64,
    max_rms: f64,
}

impl Signal {
    fn new(whole: usize) -> Self {
        Self {
            samples: vec![0.0; whole + 2],
            peak: 0.0,
            pieces: vec![0.0; whole],
            sum: 0.0,
            rms: 0.0,
            max_rms: 0.0,
        }
    }

    /// Sample `j` (zero before the first), for `j` among the last `K + 2`.
    fn sample(&self, j: i64) -> f64 {
        if j < 0 {
            0.0
        } else {
            self.samples[(j as u64 % self.samples.len() as u64) as usize]
        }
    }

    /// Takes sample `index`, `a` (see the module documentation).
    fn push(&mut self, index: i64, a: f64, settings: &MetricsSettings, rest: f64) {
        let dt = settings.interval;
        self.peak = self.peak.max(a.abs());
        let whole = self.pieces.len() as i64;
        let size = self.samples.len() as u64;
        self.samples[(index as u64 % size) as usize] = a;
        if index == 0 {
            return;
        }
        let slot = ((index - 1) % whole) as usize;
        let b = self.sample(index - 1);
        let piece = dt * (b * b + b * a + a * a) / 3.0;
        self.sum += piece - self.pieces[slot];
        self.pieces[slot] = piece;
        if slot as i64 == whole - 1 {
            // Once per window, the sum afresh: no drift of rounding.
            self.sum = self.pieces.iter().sum();
        }
        // The rest of the interval before the whole ones.
        let first = index - whole;
        let partial = if rest > 0.0 && first >= 1 {
            let b = self.sample(first);
            let p = b + (self.sample(first - 1) - b) * rest;
            rest * dt * (p * p + p * b + b * b) / 3.0
        } else {
            0.0
        };
        self.rms = ((self.sum + partial).max(0.0) / settings.window).sqrt();
        self.max_rms = self.max_rms.max(self.rms);
    }

    fn write(&self, w: &mut Writer) {
        w.f64(self.peak);
        w.f64(self.sum);
        w.f64(self.rms);
        w.f64(self.max_rms);
        w.f64s(&self.samples);
        w.f64s(&self.pieces);
    }

    fn read(&mut self, r: &mut Reader<'_>) -> Result<(), StateError> {
        self.peak = r.f64("peak")?;
        self.sum = r.f64("window sum")?;
        self.rms = r.f64("running RMS")?;
        self.max_rms = r.f64("maximum running RMS")?;
        r.f64s_into(&mut self.samples, "window samples")?;
        r.f64s_into(&mut self.pieces, "window")?;
        let values = [self.peak, self.sum, self.rms, self.max_rms];
        let finite =
            (values.iter().chain(&self.samples).chain(&self.pieces)).all(|v| v.is_finite());
        if !(finite && values.iter().all(|&v| v >= 0.0)) {
            return Err(StateError::Invalid("response metrics"));
        }
        Ok(())
    }
}

/// The weighted signal of a channel: its filter, the filter's state and
/// the weighted signal's metrics.
#[derive(Clone, Debug, PartialEq)]
struct Weighted {
    filter: WeightingFilter,
    state: Vec<f64>,
    signal: Signal,
}

/// One channel: its weights, the signal's metrics and, if it has a
/// frequency weighting, the weighted signal's.
#[derive(Clone, Debug, PartialEq)]
struct Channel {
    weights: Vec<f64>,
    raw: Signal,
    weighted: Option<Weighted>,
}

/// What a channel measures: `a = sum_k weights[k] eta_k''`, and the
/// weighting whose MTVV is kept beside (if any).
#[derive(Clone, Debug, PartialEq)]
pub struct ChannelSpec {
    pub weights: Vec<f64>,
    pub weighting: Option<Weighting>,
}

/// Peak, running RMS and maximum running RMS of several channels, and the
/// MTVV of their weighted signals (see the module documentation).
#[derive(Clone, Debug, PartialEq)]
pub struct ResponseMetrics {
    settings: MetricsSettings,
    /// `r / dt`.
    rest: f64,
    /// Index of the next sample due.
    next: u64,
    channels: Vec<Channel>,
}

impl ResponseMetrics {
    /// The channels of `specs`, nothing sampled yet.
    pub fn new(settings: MetricsSettings, specs: Vec<ChannelSpec>) -> Result<Self, ParamError> {
        let (whole, rest) = settings.window_samples()?;
        let channels = specs
            .into_iter()
            .map(|spec| Channel {
                weights: spec.weights,
                raw: Signal::new(whole),
                weighted: spec.weighting.map(|weighting| {
                    let filter = WeightingFilter::new(&weighting, settings.interval);
                    Weighted {
                        state: vec![0.0; filter.order()],
                        filter,
                        signal: Signal::new(whole),
                    }
                }),
            })
            .collect();
        Ok(Self {
            settings,
            rest,
            next: 0,
            channels,
        })
    }

    pub fn settings(&self) -> MetricsSettings {
        self.settings
    }

    /// The number of channels.
    pub fn channels(&self) -> usize {
        self.channels.len()
    }

    /// Samples taken so far.
    pub fn samples(&self) -> u64 {
        self.next
    }

    /// Largest `|a|` of channel `c` so far (0 before the first sample).
    pub fn peak(&self, c: usize) -> f64 {
        self.channels[c].raw.peak
    }

    /// Running RMS of channel `c` at the last sample.
    pub fn running_rms(&self, c: usize) -> f64 {
        self.channels[c].raw.rms
    }

    /// Largest running RMS of channel `c` at the samples so far.
    pub fn max_running_rms(&self, c: usize) -> f64 {
        self.channels[c].raw.max_rms
    }

    /// The MTVV of channel `c` (ISO 2631-1:1997 eq. 5): the largest running
    /// RMS of its weighted signal so far; NaN without a weighting.
    pub fn mtvv(&self, c: usize) -> f64 {
        (self.channels[c].weighted.as_ref()).map_or(f64::NAN, |w| w.signal.max_rms)
    }

    /// Takes the sample of every channel at the next instant, from `eta''`.
    fn push(&mut self, eta_ddot: &[f64]) {
        let index = self.next as i64;
        for channel in &mut self.channels {
            let a: f64 = (channel.weights.iter().zip(eta_ddot))
                .map(|(w, a)| w * a)
                .sum();
            let previous = channel.raw.sample(index - 1);
            channel.raw.push(index, a, &self.settings, self.rest);
            if let Some(weighted) = &mut channel.weighted {
                let value = if index == 0 {
                    weighted.filter.start(a)
                } else {
                    weighted.filter.step(&mut weighted.state, previous, a)
                };
                weighted
                    .signal
                    .push(index, value, &self.settings, self.rest);
            }
        }
        self.next += 1;
    }

    /// Appends the dynamic state, bit-exact.
    pub fn write(&self, w: &mut Writer) {
        w.u64(self.next);
        for channel in &self.channels {
            channel.raw.write(w);
            if let Some(weighted) = &channel.weighted {
                w.f64s(&weighted.state);
                weighted.signal.write(w);
            }
        }
    }

    /// Reads what [`ResponseMetrics::write`] wrote for the same channels
    /// and settings; on error `self` is unchanged.
    pub fn read(&mut self, r: &mut Reader<'_>) -> Result<(), StateError> {
        let mut next = self.clone();
        next.next = r.u64("sample count")?;
        for channel in &mut next.channels {
            channel.raw.read(r)?;
            if let Some(weighted) = &mut channel.weighted {
                r.f64s_into(&mut weighted.state, "weighting filter")?;
                if !weighted.state.iter().all(|v| v.is_finite()) {
                    return Err(StateError::Invalid("weighting filter"));
                }
                weighted.signal.read(r)?;
            }
        }
        *self = next;
        Ok(())
    }
}

impl ModalSampler for ResponseMetrics {
    fn next_time(&self) -> f64 {
        self.next as f64 * self.settings.interval
    }

    fn interval(&self) -> f64 {
        self.settings.interval
    }

    fn take(&mut self, eta_ddot: &[f64]) {
        self.push(eta_ddot);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::weighting::WK;

    /// One channel of weight 1, with Wk.
    fn unit_channel() -> Vec<ChannelSpec> {
        vec![ChannelSpec {
            weights: vec![1.0],
            weighting: Some(WK),
        }]
    }

    /// Feeds `signal(t_i)` through one channel of weight 1 up to `end`.
    fn run(settings: MetricsSettings, end: f64, signal: impl Fn(f64) -> f64) -> ResponseMetrics {
        let mut metrics = ResponseMetrics::new(settings, unit_channel()).unwrap();
        while metrics.next_time() <= end {
            let a = signal(metrics.next_time());
            metrics.take(&[a]);
        }
        metrics
    }

    #[test]
    fn a_sine_has_its_amplitude_as_peak_and_amplitude_over_root_two_as_rms() {
        // 2 Hz, 10 full windows: the RMS of whole periods is A / sqrt(2),
        // up to the trapezoidal-type error of the linear interpolation,
        // (omega dt)^2 / 12 relative at most.
        let (amplitude, omega) = (0.7, 2.0 * std::f64::consts::PI * 2.0);
        let metrics = run(MetricsSettings::default(), 10.0, |t| {
            amplitude * (omega * t).sin()
        });
        assert!((metrics.peak(0) - amplitude).abs() < 1e-12);
        let exact = amplitude / 2f64.sqrt();
        let bound = exact * (omega * 1e-3).powi(2) / 12.0;
        assert!((metrics.running_rms(0) - exact).abs() <= bound);
        assert!((metrics.max_running_rms(0) - exact).abs() <= bound);
        assert!(bound < 1e-4 * exact);
    }

    #[test]
    fn a_step_ramps_up_over_one_window_then_holds() {
        // a = 0 before 2 s and 1 from 2 s on (one linear ramp of one dt at
        // the step): at 2.5 s the window holds 0.5 s of ones less half a
        // sample, the integral of the ramp's square being dt / 3.
        let settings = MetricsSettings {
            interval: 0.01,
            window: 1.0,
        };
        let signal = |t: f64| if t >= 2.0 - 1e-9 { 1.0 } else { 0.0 };
        let at = run(settings, 2.5 + 1e-9, signal);
        let ramp: f64 = 0.01 / 3.0;
        let exact = (0.5 + ramp).sqrt();
        assert!(
            (at.running_rms(0) - exact).abs() < 1e-12,
            "{}",
            at.running_rms(0)
        );
        let later = run(settings, 5.0 + 1e-9, signal);
        assert!((later.running_rms(0) - 1.0).abs() < 1e-12);
        assert!((later.max_running_rms(0) - 1.0).abs() < 1e-12);
        assert_eq!(later.peak(0), 1.0);
    }

    #[test]
    fn a_decaying_sine_has_its_largest_running_rms_in_the_first_window() {
        // a = exp(-t) sin(omega t) at 5 Hz: a(t - 1)^2 = e^2 a(t)^2, so the
        // mean square over [t - 1, t] rises until t = 1 and falls after;
        // the maximum is at the end of the first window and the RMS at 6 s
        // is e^-5 times it (a(t + 5) = e^-5 a(t)).
        let omega = 2.0 * std::f64::consts::PI * 5.0;
        let signal = |t: f64| (-t).exp() * (omega * t).sin();
        let at_one = run(MetricsSettings::default(), 1.0 + 1e-9, signal);
        let at_six = run(MetricsSettings::default(), 6.0 + 1e-9, signal);
        assert_eq!(at_six.max_running_rms(0), at_one.max_running_rms(0));
        let ratio = at_six.running_rms(0) / at_one.running_rms(0);
        assert!((ratio / (-5f64).exp() - 1.0).abs() < 1e-9, "{ratio}");
        // Closed form of the first window's mean square, whole periods:
        // int_0^1 e^-2t sin^2(omega t) dt = (1 - e^-2) / 4 * (1 - 4 / (4 + 4 omega^2)).
        let exact = ((1.0 - (-2f64).exp()) / 4.0 * (1.0 - 1.0 / (1.0 + omega * omega))).sqrt();
        assert!((at_one.running_rms(0) / exact - 1.0).abs() < 2e-4);
    }

    #[test]
    fn the_running_sum_stays_exact_over_many_windows() {
        // Ten minutes at 1 ms of a signal of varying size: the running sum,
        // refreshed every window, equals the direct window sum.
        let signal = |t: f64| 1e3 * (3.1 * t).sin() + (0.37 * t).cos();
        let settings = MetricsSettings::default();
        let metrics = run(settings, 600.0, signal);
        let i = metrics.samples() - 1;
        let mut sum = 0.0;
        for j in (i - 999)..=i {
            let (b, a) = (signal((j - 1) as f64 * 1e-3), signal(j as f64 * 1e-3));
            sum += 1e-3 * (b * b + b * a + a * a) / 3.0;
        }
        assert!((metrics.running_rms(0) - sum.sqrt()).abs() < 1e-12 * sum.sqrt());
    }

    #[test]
    fn settings_out_of_range_are_refused_naming_the_parameter() {
        let bad = |interval, window| MetricsSettings { interval, window }.window_samples();
        assert!(bad(0.0, 1.0)
            .unwrap_err()
            .to_string()
            .contains("metrics.sample_interval"));
        assert!(bad(2.0, 1.0)
            .unwrap_err()
            .to_string()
            .contains("metrics.sample_interval"));
        assert!(bad(1e-7, 1.0)
            .unwrap_err()
            .to_string()
            .contains("metrics.sample_interval"));
        assert!(bad(1e-3, f64::NAN)
            .unwrap_err()
            .to_string()
            .contains("metrics.window"));
        assert_eq!(bad(1e-3, 1.0).unwrap(), (1000, 0.0));
        assert_eq!(bad(0.004, 2.0).unwrap(), (500, 0.0));
        let (whole, rest) = bad(0.3, 1.0).unwrap();
        assert_eq!(whole, 3);
        assert!((rest - 1.0 / 3.0).abs() < 1e-12);
    }

    #[test]
    fn a_window_of_a_fractional_number_of_samples_takes_the_rest_of_one_interval() {
        // dt = 0.3 s, T = 1 s: 3 whole intervals and a third of the one
        // before. A ramp a = t: int_{t-1}^{t} s^2 ds = t^2 - t + 1/3 for
        // t >= 1, exact for the piecewise-linear signal (the ramp is linear).
        let settings = MetricsSettings {
            interval: 0.3,
            window: 1.0,
        };
        let mut metrics = ResponseMetrics::new(settings, unit_channel()).unwrap();
        for i in 0..=20 {
            let t = i as f64 * 0.3;
            metrics.take(&[t]);
            let expected = if t >= 1.0 {
                (t * t - t + 1.0 / 3.0).sqrt()
            } else {
                // Zero before t = 0: int_0^t s^2 ds.
                (t * t * t / 3.0).sqrt()
            };
            let got = metrics.running_rms(0);
            assert!(
                (got - expected).abs() < 1e-12 * expected.max(1.0),
                "t = {t}: {got} against {expected}"
            );
        }
    }

    #[test]
    fn a_restored_state_continues_bit_for_bit() {
        let signal = |t: f64| (7.0 * t).sin() * (1.0 + t);
        let settings = MetricsSettings::default();
        let mut first = run(settings, 1.5, signal);
        let mut w = Writer::new();
        first.write(&mut w);
        let bytes = w.into_bytes();
        let mut second = ResponseMetrics::new(settings, unit_channel()).unwrap();
        second.read(&mut Reader::new(&bytes)).unwrap();
        for metrics in [&mut first, &mut second] {
            while metrics.next_time() <= 3.0 {
                let a = signal(metrics.next_time());
                metrics.take(&[a]);
            }
        }
        assert_eq!(first, second);
        let mut truncated = second.clone();
        assert!(truncated.read(&mut Reader::new(&bytes[..20])).is_err());
        assert_eq!(truncated, second);
    }
}
