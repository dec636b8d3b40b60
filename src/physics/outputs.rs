//! What the engine reports at the current instant: a walker's outputs
//! (eqs. 6, 9-11) and the deck's with its ports, all in the deck frame.

use crate::physics::coupled::convective_acceleration;
use crate::physics::deck::ModeSample;
use crate::physics::engine::{Engine, Instant};
use crate::physics::ports::{DeckOutputs, PortOutputs, SurfaceMotion};
use crate::physics::walker::Walker;
use nalgebra::Vector3;

/// Everything the model reports at the current instant.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Outputs {
    /// Modal amplitudes `eta` (m, or rad for a rotation mode).
    pub eta: Vec<f64>,
    /// `eta'`.
    pub eta_dot: Vec<f64>,
    /// `eta''`, eq. (14).
    pub eta_ddot: Vec<f64>,
    /// Force of the walker on the deck, eq. (9) (N); zero while the stance
    /// foot is off the deck or before the walker starts.
    pub contact_force: [f64; 3],
    /// Stance foot `r_i` (m).
    pub contact_point: [f64; 2],
    /// COM position `x_m`, eq. (6) (m).
    pub com_position: [f64; 3],
    /// COM velocity `x_m'`, eq. (10) (m/s).
    pub com_velocity: [f64; 3],
    /// COM acceleration `x_m''`, eq. (11) (m/s^2).
    pub com_acceleration: [f64; 3],
    /// Step index `i` (0 during the first step and before the start).
    pub step_index: u64,
    /// Whether the stance foot stands on the deck.
    pub on_deck: bool,
    /// Whether the walker has started (`t >= t0`).
    pub walking: bool,
}

/// The discrete outputs of a walker: what an FMU's event messages compare
/// from one step to the next, known without the deck's state or the
/// walker's contact.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Marks {
    pub step_index: u64,
    pub walking: bool,
    pub on_deck: bool,
}

/// Walker `j`'s [`Marks`] at the engine's time: those of
/// [`walker_outputs`] there.
pub fn walker_marks(engine: &Engine, j: usize) -> Marks {
    marks_of(engine, &engine.walker_now(j), j).0
}

/// The marks of walker `j` on `walker`'s schedule, and its stance foot.
fn marks_of(engine: &Engine, walker: &Walker, j: usize) -> (Marks, [f64; 2]) {
    let step = walker.current_step();
    let contact_point = engine.frame(j).stance_foot(&step);
    let shapes = engine.deck().shapes();
    let marks = Marks {
        step_index: step.index,
        walking: walker.started,
        on_deck: walker.started && shapes.contains(contact_point[0], contact_point[1]),
    };
    (marks, contact_point)
}

/// The outputs of walker `j` at `instant`.
pub fn walker_outputs(engine: &Engine, instant: &Instant, j: usize) -> Outputs {
    let (eta_ddot, contacts, _) = engine.contacts_at(instant);
    let (eta, eta_dot) = instant.y.split_at(eta_ddot.len());
    let (eta, eta_dot) = (eta.to_vec(), eta_dot.to_vec());
    let contact = contacts[j];
    let walker = instant.walkers[j];
    let frame = engine.frame(j);
    let step = walker.current_step();
    let (marks, contact_point) = marks_of(engine, &walker, j);
    let mut outputs = Outputs {
        contact_point,
        step_index: marks.step_index,
        walking: marks.walking,
        on_deck: marks.on_deck,
        ..Outputs::default()
    };
    if !walker.started {
        outputs.com_position = frame.reference(step.reference(step.start_time)).position;
    } else {
        // The contact holds the COM's motion from the reference and shapes
        // its load was evaluated with (on a kink, the side the footprint
        // heads into, as for `eta''`).
        if outputs.on_deck {
            outputs.contact_force = contact.force.into();
        }
        outputs.com_position = contact.com_position.into();
        outputs.com_velocity = contact.com_velocity.into();
        outputs.com_acceleration = contact.com_acceleration.into();
    }
    outputs.eta = eta;
    outputs.eta_dot = eta_dot;
    outputs.eta_ddot = eta_ddot;
    outputs
}

/// The deck's outputs and each port's at `instant`.
pub fn deck_outputs(engine: &Engine, instant: &Instant) -> DeckOutputs {
    let (eta_ddot, _, forces) = engine.contacts_at(instant);
    let n = eta_ddot.len();
    let (eta, eta_dot) = instant.y.split_at(n);
    let (eta, eta_dot) = (eta.to_vec(), eta_dot.to_vec());
    let ports = engine.ports();
    let tau = instant.time - ports.load_time();
    let shapes = engine.deck().shapes();
    let mut samples = vec![ModeSample::default(); n];
    let ports = ports
        .effective()
        .iter()
        .map(|e| &e.load)
        .zip(&forces)
        .map(|(load, force)| {
            let (x, v, a) = load.footprint_at(tau);
            shapes.evaluate(x[0], x[1], &mut samples);
            let mut displacement = Vector3::zeros();
            let mut velocity = Vector3::zeros();
            let mut acceleration = convective_acceleration(&samples, &v, &a, &eta, &eta_dot);
            for k in 0..n {
                let phi = samples[k].value;
                displacement += phi * eta[k];
                velocity += samples[k].gradient * v * eta[k] + phi * eta_dot[k];
                acceleration += phi * eta_ddot[k];
            }
            let load_force = if load.is_active() {
                force - acceleration * load.mass
            } else {
                Vector3::zeros()
            };
            shapes.evaluate(load.point[0], load.point[1], &mut samples);
            let mut foot = [Vector3::zeros(); 3];
            for k in 0..n {
                let phi = samples[k].value;
                foot[0] += phi * eta[k];
                foot[1] += phi * eta_dot[k];
                foot[2] += phi * eta_ddot[k];
            }
            PortOutputs {
                surface: SurfaceMotion {
                    displacement: displacement.into(),
                    velocity: velocity.into(),
                    acceleration: acceleration.into(),
                },
                foot: SurfaceMotion {
                    displacement: foot[0].into(),
                    velocity: foot[1].into(),
                    acceleration: foot[2].into(),
                },
                load: load_force.into(),
                footprint: x.into(),
            }
        })
        .collect();
    DeckOutputs {
        eta,
        eta_dot,
        eta_ddot,
        ports,
    }
}
