//! The loads of a deck's walker ports: forces sampled at a communication
//! point with their rates, the mass riding at each port's footprint, and the
//! announced next change, extrapolated between communication points.
//!
//! Each port `j` carries a load sampled at a communication point `t_s`: a
//! force `F_j` with up to two time derivatives, the point `r_j` it acts at,
//! a mass `m_j` riding on the deck at a footprint `x_j` with the footprint's
//! velocity and acceleration. Between communication points the deck
//! extrapolates them: `F_j(t) = F_j + F_j' tau + F_j'' tau^2 / 2` and
//! `x_j(t) = x_j + x_j' tau + x_j'' tau^2 / 2` with `tau = t - t_s`; `r_j`
//! and `m_j` stay.

use crate::codec::{Reader, Writer};
use crate::physics::coupled::ModeCoefficients;
use crate::physics::deck::{ModalDeck, ModeSample};
use crate::physics::error::{ParamError, StateError};
use nalgebra::{Vector2, Vector3};

/// The load of one port, sampled at a communication point.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PortLoad {
    /// `F_j` (N).
    pub force: [f64; 3],
    /// `F_j'` (N/s) and `F_j''` (N/s^2), for extrapolation (zero: held).
    pub force_rates: [[f64; 3]; 2],
    /// `m_j` (kg): the mass whose inertia the deck adds at the footprint.
    pub mass: f64,
    /// `r_j` (m): where the force acts.
    pub point: [f64; 2],
    /// Footprint `x_j` (m), its velocity (m/s) and acceleration (m/s^2).
    pub footprint: [f64; 2],
    pub footprint_velocity: [f64; 2],
    pub footprint_acceleration: [f64; 2],
    /// A load change announced ahead: from `next_time` on (if it is after
    /// the sample instant), `next_force` with its rates `next_force_rates`
    /// (about `next_time`) acts at `next_point`, and `next_mass` rides on
    /// the deck. A walker announces its next foot change this way, so that
    /// the deck switches at the foot change instead of at the next
    /// communication point.
    pub next_time: f64,
    pub next_point: [f64; 2],
    pub next_force: [f64; 3],
    pub next_force_rates: [[f64; 3]; 2],
    pub next_mass: f64,
}

/// Number of values of a [`PortLoad`].
const LOAD_VALUES: usize = 31;

impl PortLoad {
    /// An unconnected port: no force, no mass.
    pub const NONE: PortLoad = PortLoad {
        force: [0.0; 3],
        force_rates: [[0.0; 3]; 2],
        mass: 0.0,
        point: [0.0; 2],
        footprint: [0.0; 2],
        footprint_velocity: [0.0; 2],
        footprint_acceleration: [0.0; 2],
        next_time: 0.0,
        next_point: [0.0; 2],
        next_force: [0.0; 3],
        next_force_rates: [[0.0; 3]; 2],
        next_mass: 0.0,
    };

    fn from_values(v: &[f64; LOAD_VALUES]) -> Self {
        Self {
            force: [v[0], v[1], v[2]],
            force_rates: [[v[3], v[4], v[5]], [v[6], v[7], v[8]]],
            mass: v[9],
            point: [v[10], v[11]],
            footprint: [v[12], v[13]],
            footprint_velocity: [v[14], v[15]],
            footprint_acceleration: [v[16], v[17]],
            next_time: v[18],
            next_point: [v[19], v[20]],
            next_force: [v[21], v[22], v[23]],
            next_force_rates: [[v[24], v[25], v[26]], [v[27], v[28], v[29]]],
            next_mass: v[30],
        }
    }

    /// Every value, in the order of [`PortLoad::from_values`].
    fn all_values(&self) -> [f64; LOAD_VALUES] {
        let parts: [&[f64]; 14] = [
            &self.force,
            &self.force_rates[0],
            &self.force_rates[1],
            &[self.mass],
            &self.point,
            &self.footprint,
            &self.footprint_velocity,
            &self.footprint_acceleration,
            &[self.next_time],
            &self.next_point,
            &self.next_force,
            &self.next_force_rates[0],
            &self.next_force_rates[1],
            &[self.next_mass],
        ];
        let mut out = [0.0; LOAD_VALUES];
        let mut at = 0;
        for part in parts {
            out[at..at + part.len()].copy_from_slice(part);
            at += part.len();
        }
        out
    }

    /// The load as it acts after the announced change at `next_time`
    /// (without an announcement: the same load).
    pub fn after_change(&self, sample_time: f64) -> PortLoad {
        if self.next_time <= sample_time || self.next_time.is_nan() {
            return *self;
        }
        PortLoad {
            force: self.next_force,
            force_rates: self.next_force_rates,
            mass: self.next_mass,
            point: self.next_point,
            next_time: 0.0,
            ..*self
        }
    }

    /// Whether the port acts on the deck at all.
    pub fn is_active(&self) -> bool {
        self.mass != 0.0
            || self
                .force
                .iter()
                .chain(self.force_rates.iter().flatten())
                .any(|&f| f != 0.0)
    }

    /// `F_j(t_s + tau)`.
    pub fn force_at(&self, tau: f64) -> Vector3<f64> {
        let [r1, r2] = self.force_rates;
        Vector3::from_fn(|c, _| self.force[c] + tau * (r1[c] + 0.5 * tau * r2[c]))
    }

    /// Footprint position, velocity and acceleration at `t_s + tau`.
    pub fn footprint_at(&self, tau: f64) -> (Vector2<f64>, Vector2<f64>, Vector2<f64>) {
        let x = Vector2::from(self.footprint);
        let v = Vector2::from(self.footprint_velocity);
        let a = Vector2::from(self.footprint_acceleration);
        (x + v * tau + a * (0.5 * tau * tau), v + a * tau, a)
    }
}

/// Motion of a deck surface point (m, m/s, m/s^2).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SurfaceMotion {
    pub displacement: [f64; 3],
    pub velocity: [f64; 3],
    pub acceleration: [f64; 3],
}

/// What the deck reports for one port.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PortOutputs {
    /// Under the footprint, following it: `u = Phi(x_j) eta` and its total
    /// time derivatives along `x_j(t)` (what a walker's COM rides on, eq. 6).
    pub surface: SurfaceMotion,
    /// At the load point `r_j` (a fixed material point during a step).
    pub foot: SurfaceMotion,
    /// The force applied to the deck, `f_j = F_j - m_j a_j` (N).
    pub load: [f64; 3],
    /// The footprint the deck evaluated (extrapolated to the current time).
    pub footprint: [f64; 2],
}

/// Everything the deck reports at the current instant.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DeckOutputs {
    pub eta: Vec<f64>,
    pub eta_dot: Vec<f64>,
    pub eta_ddot: Vec<f64>,
    pub ports: Vec<PortOutputs>,
}

/// The load a port applies in one phase: the force polynomial is anchored
/// at `force_time`, the footprint's at the sample instant.
#[derive(Clone, Copy, Debug, Default)]
pub struct Effective {
    pub load: PortLoad,
    pub force_time: f64,
}

/// Every port's sampled load, and what it applies in the current phase.
#[derive(Clone, Debug)]
pub struct Ports {
    loads: Vec<PortLoad>,
    /// When the loads were sampled.
    load_time: f64,
    /// The load each port applies in the current phase (before or after its
    /// announced change), and the rows of `B_j` for its point (mode-major).
    effective: Vec<Effective>,
    rows: Vec<Vector3<f64>>,
}

impl Ports {
    /// `count` unloaded ports on a deck of `modes` modes.
    pub fn new(count: usize, modes: usize) -> Self {
        Self {
            loads: vec![PortLoad::NONE; count],
            load_time: 0.0,
            effective: vec![Effective::default(); count],
            rows: vec![Vector3::zeros(); count * modes],
        }
    }

    pub fn len(&self) -> usize {
        self.loads.len()
    }

    pub fn is_empty(&self) -> bool {
        self.loads.is_empty()
    }

    pub fn loads(&self) -> &[PortLoad] {
        &self.loads
    }

    pub fn load_time(&self) -> f64 {
        self.load_time
    }

    pub fn effective(&self) -> &[Effective] {
        &self.effective
    }

    /// The rows of `B_j` of port `j`.
    pub fn rows(&self, j: usize) -> &[Vector3<f64>] {
        let n = self.rows.len() / self.loads.len().max(1);
        &self.rows[j * n..(j + 1) * n]
    }

    /// Every value must be finite and every mass `>= 0`.
    pub fn validate(loads: &[PortLoad]) -> Result<(), ParamError> {
        for (j, load) in loads.iter().enumerate() {
            let port = j + 1;
            if let Some(bad) = load.all_values().into_iter().find(|v| !v.is_finite()) {
                return Err(ParamError::new(
                    format!("walker[{port}]"),
                    bad,
                    "finite values",
                ));
            }
            if load.mass < 0.0 {
                return Err(ParamError::new(
                    format!("walker[{port}].mass"),
                    load.mass,
                    "finite and >= 0 kg",
                ));
            }
        }
        Ok(())
    }

    /// New loads sampled at `time` (validated); false if nothing changes.
    pub fn set(
        &mut self,
        loads: &[PortLoad],
        time: f64,
        deck: &ModalDeck,
        modes: &[ModeCoefficients],
    ) -> bool {
        if loads == self.loads.as_slice() && self.load_time == time {
            return false;
        }
        self.loads.copy_from_slice(loads);
        self.load_time = time;
        self.update_effective(time, deck, modes);
        true
    }

    /// Whether the announced change of `load` has happened by `time`.
    fn changed(&self, load: &PortLoad, time: f64) -> bool {
        load.next_time > self.load_time && time >= load.next_time
    }

    /// The loads of the phase at `time` and their rows of `B_j`.
    pub fn update_effective(&mut self, time: f64, deck: &ModalDeck, modes: &[ModeCoefficients]) {
        let n = modes.len();
        let mut samples = vec![ModeSample::default(); n];
        for j in 0..self.loads.len() {
            let load = self.loads[j];
            self.effective[j] = if self.changed(&load, time) {
                Effective {
                    load: load.after_change(self.load_time),
                    force_time: load.next_time,
                }
            } else {
                Effective {
                    load,
                    force_time: self.load_time,
                }
            };
            let point = self.effective[j].load.point;
            deck.shapes().evaluate(point[0], point[1], &mut samples);
            for k in 0..n {
                self.rows[j * n + k] = samples[k].value * modes[k].inverse_modal_mass;
            }
        }
    }

    /// The first instant in `(time, t_end)` at which an announced load change
    /// happens or a footprint that carries mass crosses one of `kinks`
    /// (infinite if none).
    pub fn next_break(&self, time: f64, t_end: f64, kinks: &[f64]) -> f64 {
        let low = time - self.load_time + 1e-12 * time.abs().max(1.0);
        let high = t_end - self.load_time;
        let mut limit = f64::INFINITY;
        for load in &self.loads {
            if load.next_time > self.load_time && load.next_time > time {
                limit = limit.min(load.next_time);
            }
        }
        let carrying = self.loads.iter().zip(&self.effective).filter(|(l, e)| {
            l.mass != 0.0
                || e.load.mass != 0.0
                || (l.next_mass != 0.0 && l.next_time > self.load_time)
        });
        for (load, _) in carrying {
            for &kink in kinks {
                if let Some(tau) = first_crossing(
                    load.footprint[0],
                    load.footprint_velocity[0],
                    load.footprint_acceleration[0],
                    kink,
                    low,
                    high,
                ) {
                    limit = limit.min(self.load_time + tau);
                }
            }
        }
        limit
    }

    /// Whether an announced change happens exactly at `t`.
    pub fn changes_at(&self, t: f64) -> bool {
        self.loads.iter().any(|l| l.next_time == t)
    }

    /// Appends the sampled loads, bit-exact.
    pub fn write(&self, w: &mut Writer) {
        w.u64(self.loads.len() as u64);
        w.f64(self.load_time);
        for load in &self.loads {
            w.f64s(&load.all_values());
        }
    }

    /// Reads what [`Ports::write`] wrote for as many ports, valid at `time`;
    /// the phase is rebuilt for `time`.
    pub fn read(&self, r: &mut Reader<'_>) -> Result<Ports, StateError> {
        if r.u64("port count")? != self.loads.len() as u64 {
            return Err(StateError::Invalid("port count"));
        }
        let mut next = self.clone();
        next.load_time = r.f64("load time")?;
        for load in next.loads.iter_mut() {
            let mut v = [0.0; LOAD_VALUES];
            r.f64s_into(&mut v, "port load")?;
            *load = PortLoad::from_values(&v);
        }
        let finite = |values: &[f64]| values.iter().all(|v| v.is_finite());
        if !next.load_time.is_finite() {
            return Err(StateError::Invalid("time"));
        }
        if next
            .loads
            .iter()
            .any(|l| !finite(&l.all_values()) || l.mass < 0.0)
        {
            return Err(StateError::Invalid("port loads"));
        }
        Ok(next)
    }
}

/// The smallest `tau` in `(low, high)` with `x + v tau + a tau^2 / 2 = level`.
fn first_crossing(x: f64, v: f64, a: f64, level: f64, low: f64, high: f64) -> Option<f64> {
    let c = x - level;
    let b = v;
    let quadratic = 0.5 * a;
    let mut roots = [f64::NAN; 2];
    if quadratic.abs() <= 1e-14 * (b.abs() + c.abs()) {
        if b != 0.0 {
            roots[0] = -c / b;
        }
    } else {
        let discriminant = b * b - 4.0 * quadratic * c;
        if discriminant < 0.0 {
            return None;
        }
        let q = -0.5 * (b + b.signum() * discriminant.sqrt());
        roots = [q / quadratic, if q != 0.0 { c / q } else { f64::NAN }];
    }
    roots
        .into_iter()
        .filter(|&r| r > low && r < high)
        .fold(None, |best: Option<f64>, r| {
            Some(best.map_or(r, |b| b.min(r)))
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crossings() {
        assert_eq!(first_crossing(-1.0, 2.0, 0.0, 0.0, 0.0, 1.0), Some(0.5));
        assert_eq!(first_crossing(-1.0, 2.0, 0.0, 0.0, 0.0, 0.4), None);
        let t = first_crossing(49.9, 1.0, -0.2, 50.0, 0.0, 1.0).unwrap();
        assert!((49.9 + t - 0.1 * t * t - 50.0).abs() < 1e-12);
    }
}
