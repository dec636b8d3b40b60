//! The response metrics as FMU variables, for the models that output them
//! (the crowd FMUs and a deck file's walker): the parameters
//! `metrics.sample_interval` and `metrics.window`, per sensor the rows
//! `<prefix>.peak_acceleration.y/z`, `.running_rms_acceleration.y/z`,
//! `.max_running_rms_acceleration.y/z` and `.mtvv.y/z` (Wd lateral, Wk
//! vertical, as ISO 2631-1 weights whole-body vibration of standing
//! people), and the metrics' part of the FMU state. The metrics themselves are [`crate::physics::response_metrics`].

use crate::codec::{Reader, Writer};
use crate::fmi::framework::{axis, Range, Row};
use crate::physics::deck::ModeSample;
use crate::physics::engine::ModalSampler;
use crate::physics::response_metrics::{ChannelSpec, MetricsSettings, ResponseMetrics};
use crate::physics::weighting::{Weighting, WD, WK};
use crate::physics::{ModalDeck, StateError};

/// The components a sensor's metrics cover: lateral (`y`) then vertical
/// (`z`), with their ISO 2631-1 weightings. Sensor `s` has channels `2 s`
/// and `2 s + 1`.
pub const METRIC_AXES: [(usize, Weighting); 2] = [(1, WD), (2, WK)];

/// Per channel: the peak, the running RMS, its maximum and the MTVV.
pub type MetricValues = [f64; 4];

/// Outputs that carry the metrics.
pub trait HasMetrics {
    fn metric_values(&self) -> &[MetricValues];
}

/// `metrics.sample_interval` and `metrics.window`.
pub fn metric_parameters<C, O>() -> Vec<Row<C, O>>
where
    C: AsMut<MetricsSettings> + AsRef<MetricsSettings> + Clone + 'static,
    O: 'static,
{
    vec![
        Row::parameter(
            "metrics.sample_interval",
            "s",
            Range::ANY,
            "Interval dt of the fixed grid t_i = i dt on which the response metrics sample the deck acceleration from the integrator's dense output, in [metrics.window / 1e6, metrics.window]",
            |c: &C| c.as_ref().interval,
            |c: &mut C, v| c.as_mut().interval = v,
        ),
        Row::parameter(
            "metrics.window",
            "s",
            Range::ANY,
            "Window T of the running RMS (> 0; 1 s in HiVoSS and ISO 2631-1)",
            |c: &C| c.as_ref().window,
            |c: &mut C, v| c.as_mut().window = v,
        ),
    ]
}

/// The metric outputs of sensor `s`, named `<prefix>.peak_acceleration.y`
/// etc.; `place` says where the sensor is.
pub fn metric_outputs<C: 'static, O: HasMetrics + 'static>(
    prefix: &str,
    place: &str,
    s: usize,
) -> Vec<Row<C, O>> {
    let kinds: [(&str, &str, usize); 4] = [
        (
            "peak_acceleration",
            "Largest |a| so far of the deck acceleration",
            0,
        ),
        (
            "running_rms_acceleration",
            "Running RMS over the last metrics.window (ISO 2631-1 eq. 4, linear integration) of the deck acceleration",
            1,
        ),
        (
            "max_running_rms_acceleration",
            "Largest running RMS so far (unweighted, as HiVoSS classifies) of the deck acceleration",
            2,
        ),
        (
            "mtvv",
            "MTVV (ISO 2631-1:1997 eq. 5): the largest running RMS so far of the deck acceleration weighted by Wd (y) or Wk (z) of ISO 2631-1 (ISO 8041 filters, applied to the piecewise-linear signal from rest)",
            3,
        ),
    ];
    let mut rows = Vec::new();
    for (kind, what, index) in kinds {
        for (offset, &(c, _)) in METRIC_AXES.iter().enumerate() {
            let channel = 2 * s + offset;
            rows.push(
                Row::output(
                    format!("{prefix}.{kind}.{}", axis(c)),
                    "m/s2",
                    format!(
                        "{what} at {place}, {} component, sampled every metrics.sample_interval from t = 0 from the integrator's dense output (independent of the communication step; the signal is linear between samples and zero before t = 0); held between samples",
                        axis(c)
                    ),
                    move |o: &O| {
                        (o.metric_values())
                            .get(channel)
                            .map_or(f64::NAN, |m| m[index])
                    },
                )
                .piecewise_constant(),
            );
        }
    }
    rows
}

/// The channels at `points`: per point its lateral and vertical shape
/// components per mode, with their weightings ([`METRIC_AXES`]).
pub fn channels(deck: &ModalDeck, points: &[[f64; 2]]) -> Vec<ChannelSpec> {
    let mut samples = vec![ModeSample::default(); deck.mode_count()];
    let mut channels = Vec::new();
    for &[x, y] in points {
        deck.shapes().evaluate(x, y, &mut samples);
        for (c, weighting) in METRIC_AXES {
            channels.push(ChannelSpec {
                weights: samples.iter().map(|s| s.value[c]).collect(),
                weighting: Some(weighting),
            });
        }
    }
    channels
}

/// Every channel's peak, running RMS, maximum running RMS and MTVV.
pub fn values(metrics: &ResponseMetrics) -> Vec<MetricValues> {
    (0..metrics.channels())
        .map(|c| {
            [
                metrics.peak(c),
                metrics.running_rms(c),
                metrics.max_running_rms(c),
                metrics.mtvv(c),
            ]
        })
        .collect()
}

/// Appends the physics' own state `physics` (length-prefixed), then the
/// metrics'.
pub fn write_state(physics: &[u8], metrics: &ResponseMetrics, out: &mut Vec<u8>) {
    let mut w = Writer::append_to(out);
    w.blob(physics);
    metrics.write(&mut w);
    *out = w.into_bytes();
}

/// Reads what [`write_state`] wrote into `physics` (by `read`, on a copy)
/// and `metrics`, which must have taken every sample up to the physics'
/// restored `time`. On error both are unchanged.
pub fn read_state<P: Clone>(
    bytes: &[u8],
    physics: &mut P,
    metrics: &mut ResponseMetrics,
    read: impl FnOnce(&mut P, &[u8]) -> Result<(), StateError>,
    time: impl FnOnce(&P) -> f64,
) -> Result<(), StateError> {
    let mut r = Reader::new(bytes);
    let physics_bytes = r.blob("deck state")?;
    let mut restored = metrics.clone();
    restored.read(&mut r)?;
    r.finish()?;
    let mut copy = physics.clone();
    read(&mut copy, physics_bytes)?;
    if restored.next_time() < time(&copy) {
        return Err(StateError::Invalid("response metrics behind the deck"));
    }
    *physics = copy;
    *metrics = restored;
    Ok(())
}
