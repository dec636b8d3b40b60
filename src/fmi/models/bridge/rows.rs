//! The rows a deck file's deck adds to a model, one per mode and sensor:
//! `deck.frequency[k]` and `deck.damping_ratio[k]` with the file's values
//! as start values, `eta[k]`, `eta_dot[k]`, `eta_ddot[k]`, and each
//! sensor's displacement, velocity and acceleration.

use super::BridgeDeck;
use crate::fmi::framework::{axis, read, Range, Row};
use crate::fmi::models::metrics::{self, HasMetrics};
use crate::physics::ModalProperties;

/// The modal state an outputs type carries.
pub trait ModalState: 'static {
    fn eta(&self) -> &[f64];
    fn eta_dot(&self) -> &[f64];
    fn eta_ddot(&self) -> &[f64];
}

fn pick(values: &[f64], k: usize) -> f64 {
    values.get(k).copied().unwrap_or(f64::NAN)
}

/// How a mode is named in descriptions: its number and the file's label.
fn mode_title(deck: &BridgeDeck, k: usize) -> String {
    match &deck.file.modes[k].label {
        Some(label) => format!("mode {} ({label})", k + 1),
        None => format!("mode {}", k + 1),
    }
}

/// `deck.frequency[k]` and `deck.damping_ratio[k]` of every mode.
pub fn mode_parameters<C, O>(deck: &BridgeDeck) -> Vec<Row<C, O>>
where
    C: AsMut<Vec<ModalProperties>> + AsRef<Vec<ModalProperties>> + 'static,
{
    let mut rows = Vec::new();
    for k in 0..deck.mode_count() {
        rows.push(Row::parameter(
            format!("deck.frequency[{}]", k + 1),
            "Hz",
            Range::POSITIVE,
            format!(
                "Natural frequency of {} (start value: the deck file's)",
                mode_title(deck, k)
            ),
            move |c: &C| c.as_ref()[k].frequency_hz,
            move |c: &mut C, v| c.as_mut()[k].frequency_hz = v,
        ));
    }
    for k in 0..deck.mode_count() {
        rows.push(Row::parameter(
            format!("deck.damping_ratio[{}]", k + 1),
            "1",
            Range::FRACTION,
            format!(
                "Damping ratio of {} (0 <= zeta < 1; start value: the deck file's)",
                mode_title(deck, k)
            ),
            move |c: &C| c.as_ref()[k].damping_ratio,
            move |c: &mut C, v| c.as_mut()[k].damping_ratio = v,
        ));
    }
    rows
}

/// `eta[k]`, `eta_dot[k]` and `eta_ddot[k]` of every mode; `loads`: the
/// inputs `eta_ddot` depends on directly.
pub fn modal_outputs<C: 'static, O: ModalState>(
    deck: &BridgeDeck,
    loads: &[String],
) -> Vec<Row<C, O>> {
    let n = deck.mode_count();
    let mut rows = Vec::new();
    for k in 0..n {
        let mass = deck.modes[k].modal_mass;
        rows.push(
            Row::output(
                format!("eta[{}]", k + 1),
                "1",
                format!(
                    "Modal amplitude of {}: the deck moves by eta times the file's shape \
                     (modal mass {mass})",
                    mode_title(deck, k)
                ),
                move |o: &O| pick(o.eta(), k),
            )
            .derivatives(vec![
                read(move |o: &O| pick(o.eta_dot(), k)),
                read(move |o: &O| pick(o.eta_ddot(), k)),
            ]),
        );
    }
    for k in 0..n {
        rows.push(
            Row::output(
                format!("eta_dot[{}]", k + 1),
                "1/s",
                format!("Modal velocity d(eta{})/dt", k + 1),
                move |o: &O| pick(o.eta_dot(), k),
            )
            .derivatives(vec![read(move |o: &O| pick(o.eta_ddot(), k))]),
        );
    }
    for k in 0..n {
        rows.push(
            Row::output(
                format!("eta_ddot[{}]", k + 1),
                "1/s2",
                format!("Modal acceleration d2(eta{})/dt2 (eq. 14)", k + 1),
                move |o: &O| pick(o.eta_ddot(), k),
            )
            .depends_on(loads.to_vec()),
        );
    }
    rows
}

/// `shape . values`: a deck point's motion from the modal state.
fn combine(shape: &[f64], values: &[f64]) -> f64 {
    shape.iter().zip(values).map(|(s, v)| s * v).sum()
}

/// Each sensor's displacement `u = Phi(x, y) eta`, velocity `Phi eta'`
/// and acceleration `Phi eta''` (eq. 7 at a fixed deck point).
pub fn sensor_outputs<C: 'static, O: ModalState>(
    deck: &BridgeDeck,
    loads: &[String],
) -> Vec<Row<C, O>> {
    type State<O> = fn(&O) -> &[f64];
    let parts: [(State<O>, &str, &str); 3] = [
        (|o| o.eta(), "displacement", "m"),
        (|o| o.eta_dot(), "velocity", "m/s"),
        (|o| o.eta_ddot(), "acceleration", "m/s2"),
    ];
    let mut rows = Vec::new();
    for sensor in &deck.sensors {
        for (order, (state, kind, unit)) in parts.into_iter().enumerate() {
            for c in 0..3 {
                let shape = sensor.shape[c].clone();
                let higher = parts[order + 1..]
                    .iter()
                    .map(|&(rate, _, _)| {
                        let shape = shape.clone();
                        read(move |o: &O| combine(&shape, rate(o)))
                    })
                    .collect();
                let own = shape.clone();
                let row = Row::output(
                    format!("sensor.{}.{kind}.{}", sensor.name, axis(c)),
                    unit,
                    format!(
                        "Deck {kind} at sensor {} (x = {} m, y = {} m), {} component, \
                         from the modes' shapes there",
                        sensor.name,
                        sensor.x,
                        sensor.y,
                        axis(c)
                    ),
                    move |o: &O| combine(&own, state(o)),
                )
                .derivatives(higher);
                rows.push(if order == 2 {
                    row.depends_on(loads.to_vec())
                } else {
                    row
                });
            }
        }
    }
    rows
}

/// The response metrics of each of `deck`'s sensors, whose channels follow
/// those of `before` other sensors ([`metrics::metric_outputs`]).
pub fn sensor_metric_outputs<C: 'static, O: HasMetrics + 'static>(
    deck: &BridgeDeck,
    before: usize,
) -> Vec<Row<C, O>> {
    let mut rows = Vec::new();
    for (s, sensor) in deck.sensors.iter().enumerate() {
        let place = format!(
            "sensor {} (x = {} m, y = {} m)",
            sensor.name, sensor.x, sensor.y
        );
        let prefix = format!("sensor.{}", sensor.name);
        rows.extend(metrics::metric_outputs(&prefix, &place, before + s));
    }
    rows
}
