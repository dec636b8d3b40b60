//! `HsiDeck`: the paper's beam (eq. 15) as a modal deck FMU with
//! [`PORTS`] walker ports, built on [`MultiWalkerDeck`]. Its physics
//! ([`Deck`]) serves any [`PortsDeck`], a deck file's too.

use super::rows::{self, MODE_NAMES};
use crate::fmi::framework::{
    axis, read, About, Inputs, InputsOf, ModelKind, Physics, Range, Registered, Row, Table,
    Variable,
};
use crate::physics::multi_deck::{DeckOutputs, MultiWalkerDeck, PortLoad, SurfaceMotion};
use crate::physics::simulation::Statistics;
use crate::physics::{BeamDeck, ModalDeck, ParamError, SolverOptions, StateError};
use std::sync::LazyLock;

/// `modelName` and `modelIdentifier`.
pub const MODEL_NAME: &str = "HsiDeck";

/// Number of walker ports.
pub const PORTS: usize = 4;

/// Every parameter and input value: the deck's and each port's load (the
/// `force_rate` inputs are the first force rates).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DeckConfig<D = BeamDeck> {
    pub deck: D,
    pub ports: [PortLoad; PORTS],
}

/// The deck a model with walker ports carries: the paper's beam
/// ([`BeamDeck`], `HsiDeck`) or a deck file's deck
/// ([`super::bridge::ports`]). One physics ([`Deck`]) serves both.
pub trait PortsDeck: Clone + std::fmt::Debug + PartialEq + Send + Sync + 'static {
    /// `modelName` of the model whose [`PortsDeck::table`] this is.
    const NAME: &'static str;
    /// The model's static table.
    fn table() -> &'static Table<DeckConfig<Self>, DeckFmuOutputs>;
    /// The model's texts.
    fn about() -> About {
        About::default()
    }
    /// The modal deck, after checking its parameters.
    fn modal(&self) -> Result<ModalDeck, ParamError>;
}

impl<D> AsMut<[PortLoad; PORTS]> for DeckConfig<D> {
    fn as_mut(&mut self) -> &mut [PortLoad; PORTS] {
        &mut self.ports
    }
}

impl AsMut<BeamDeck> for DeckConfig {
    fn as_mut(&mut self) -> &mut BeamDeck {
        &mut self.deck
    }
}

/// The deck's outputs and work counters.
#[derive(Clone, Debug)]
pub struct DeckFmuOutputs {
    pub outputs: DeckOutputs,
    pub statistics: Statistics,
}

type C = DeckConfig;
type O = DeckFmuOutputs;

/// The inputs every load acts through at once: forces, masses, points and
/// footprints of every port (eq. 12 is solved for all of them together).
pub(super) fn load_inputs() -> Vec<String> {
    let mut names = Vec::new();
    for j in 1..=PORTS {
        for c in 0..3 {
            names.push(format!("walker[{j}].force.{}", axis(c)));
        }
        names.push(format!("walker[{j}].mass"));
        for c in 0..2 {
            for what in [
                "point",
                "footprint",
                "footprint_velocity",
                "footprint_acceleration",
            ] {
                names.push(format!("walker[{j}].{what}.{}", axis(c)));
            }
        }
    }
    names
}

/// The inputs of port `j` (shared with the deck of a deck file).
pub(super) fn port_inputs<C>(j: usize) -> Vec<Row<C, O>>
where
    C: AsMut<[PortLoad; PORTS]> + Clone + 'static,
{
    let w = format!("walker[{}]", j + 1);
    let mut rows = Vec::new();
    for c in 0..3 {
        rows.push(Row::input_at(
            format!("{w}.force.{}", axis(c)),
            "N",
            Range::ANY,
            format!(
                "Force F on the deck at {w}.point, {} component; the deck applies \
                 F - {w}.mass times its acceleration under the footprint",
                axis(c)
            ),
            move |d: &mut C| &mut d.as_mut()[j].force[c],
        ));
    }
    for c in 0..3 {
        rows.push(Row::input_at(
            format!("{w}.force_rate.{}", axis(c)),
            "N/s",
            Range::ANY,
            format!(
                "Time derivative of {w}.force.{}: the force is extrapolated linearly \
                 over the communication step (an input derivative set by the master \
                 replaces it)",
                axis(c)
            ),
            move |d: &mut C| &mut d.as_mut()[j].force_rates[0][c],
        ));
    }
    rows.push(Row::input_at(
        format!("{w}.mass"),
        "kg",
        Range::NON_NEGATIVE,
        "Mass riding on the deck at the footprint: its inertia is added to the deck \
         inside the integrator (eq. 14); 0 for a plain force",
        move |d: &mut C| &mut d.as_mut()[j].mass,
    ));
    for c in 0..2 {
        rows.push(Row::input_at(
            format!("{w}.point.{}", axis(c)),
            "m",
            Range::ANY,
            format!("Where the force acts (stance foot), {} coordinate", axis(c)),
            move |d: &mut C| &mut d.as_mut()[j].point[c],
        ));
    }
    type Place = fn(&mut PortLoad) -> &mut [f64; 2];
    let footprints: [(Place, &str, &str, &str); 3] = [
        (|p| &mut p.footprint, "footprint", "m", "COM footprint"),
        (
            |p| &mut p.footprint_velocity,
            "footprint_velocity",
            "m/s",
            "Velocity of the COM footprint",
        ),
        (
            |p| &mut p.footprint_acceleration,
            "footprint_acceleration",
            "m/s2",
            "Acceleration of the COM footprint",
        ),
    ];
    for (place, suffix, unit, what) in footprints {
        for c in 0..2 {
            rows.push(Row::input_at(
                format!("{w}.{suffix}.{}", axis(c)),
                unit,
                Range::ANY,
                format!(
                    "{what}, {} component: where the deck evaluates its motion for the \
                     walker and its added mass; extrapolated over the step",
                    axis(c)
                ),
                move |d: &mut C| &mut place(&mut d.as_mut()[j])[c],
            ));
        }
    }
    rows.push(Row::input_at(
        format!("{w}.next_step.time"),
        "s",
        Range::ANY,
        "Instant of the walker's next foot change; from then on the next_step.* values \
         act (ignored unless later than the communication point)",
        move |d: &mut C| &mut d.as_mut()[j].next_time,
    ));
    for c in 0..2 {
        rows.push(Row::input_at(
            format!("{w}.next_step.point.{}", axis(c)),
            "m",
            Range::ANY,
            format!("Load point after the next foot change, {}", axis(c)),
            move |d: &mut C| &mut d.as_mut()[j].next_point[c],
        ));
    }
    for c in 0..3 {
        rows.push(Row::input_at(
            format!("{w}.next_step.force.{}", axis(c)),
            "N",
            Range::ANY,
            format!("Force just after the next foot change, {}", axis(c)),
            move |d: &mut C| &mut d.as_mut()[j].next_force[c],
        ));
    }
    for c in 0..3 {
        rows.push(Row::input_at(
            format!("{w}.next_step.force_rate.{}", axis(c)),
            "N/s",
            Range::ANY,
            format!(
                "Time derivative of the force just after the next foot change, {}",
                axis(c)
            ),
            move |d: &mut C| &mut d.as_mut()[j].next_force_rates[0][c],
        ));
    }
    rows.push(Row::input_at(
        format!("{w}.next_step.mass"),
        "kg",
        Range::NON_NEGATIVE,
        "Mass riding on the deck after the next foot change",
        move |d: &mut C| &mut d.as_mut()[j].next_mass,
    ));
    rows
}

fn pick(values: &[f64], k: usize) -> f64 {
    values.get(k).copied().unwrap_or(f64::NAN)
}

fn modal_outputs() -> Vec<Row<C, O>> {
    let mut rows = Vec::new();
    for k in 0..3 {
        rows.push(
            Row::output(
                format!("eta[{}]", k + 1),
                ["m", "m", "rad"][k],
                format!(
                    "Modal amplitude eta{} of mode {} ({})",
                    k + 1,
                    k + 1,
                    MODE_NAMES[k]
                ),
                move |o: &O| pick(&o.outputs.eta, k),
            )
            .derivatives(vec![
                read(move |o: &O| pick(&o.outputs.eta_dot, k)),
                read(move |o: &O| pick(&o.outputs.eta_ddot, k)),
            ]),
        );
    }
    for k in 0..3 {
        rows.push(
            Row::output(
                format!("eta_dot[{}]", k + 1),
                ["m/s", "m/s", "rad/s"][k],
                format!("Modal velocity d(eta{})/dt", k + 1),
                move |o: &O| pick(&o.outputs.eta_dot, k),
            )
            .derivatives(vec![read(move |o: &O| pick(&o.outputs.eta_ddot, k))]),
        );
    }
    for k in 0..3 {
        rows.push(
            Row::output(
                format!("eta_ddot[{}]", k + 1),
                ["m/s2", "m/s2", "rad/s2"][k],
                format!(
                    "Modal acceleration d2(eta{})/dt2 (eq. 12 with the added masses)",
                    k + 1
                ),
                move |o: &O| pick(&o.outputs.eta_ddot, k),
            )
            .depends_on(load_inputs()),
        );
    }
    rows
}

/// Which motion of a port: under the footprint or at the load point.
type Motion = fn(&DeckOutputs, usize) -> &SurfaceMotion;

/// Displacement, velocity and acceleration of one motion of port `j`.
fn motion_outputs<C: 'static>(
    j: usize,
    name: &str,
    motion: Motion,
    text: impl Fn(&str, usize) -> String,
) -> Vec<Row<C, O>> {
    let w = format!("walker[{}]", j + 1);
    type Part = fn(&SurfaceMotion) -> &[f64; 3];
    let parts: [(Part, &str, &str); 3] = [
        (|m| &m.displacement, "displacement", "m"),
        (|m| &m.velocity, "velocity", "m/s"),
        (|m| &m.acceleration, "acceleration", "m/s2"),
    ];
    let inputs = |order: usize| -> Vec<String> {
        match (name, order) {
            (_, 2) => load_inputs(),
            ("surface", order) => (0..2)
                .flat_map(|c| {
                    let mut names = vec![format!("{w}.footprint.{}", axis(c))];
                    if order > 0 {
                        names.push(format!("{w}.footprint_velocity.{}", axis(c)));
                    }
                    names
                })
                .collect(),
            _ => (0..2).map(|c| format!("{w}.point.{}", axis(c))).collect(),
        }
    };
    let mut rows = Vec::new();
    for (order, (part, kind, unit)) in parts.into_iter().enumerate() {
        for c in 0..3 {
            let get = move |o: &O| part(motion(&o.outputs, j))[c];
            let higher = parts[order + 1..]
                .iter()
                .map(|&(p, _, _)| read(move |o: &O| p(motion(&o.outputs, j))[c]))
                .collect();
            rows.push(
                Row::output(
                    format!("{w}.{name}.{kind}.{}", axis(c)),
                    unit,
                    text(kind, c),
                    get,
                )
                .derivatives(higher)
                .depends_on(inputs(order)),
            );
        }
    }
    rows
}

/// The outputs of port `j` (shared with the deck of a deck file).
pub(super) fn port_outputs<C: 'static>(j: usize) -> Vec<Row<C, O>> {
    let w = format!("walker[{}]", j + 1);
    let mut rows = motion_outputs(
        j,
        "surface",
        |o, j| &o.ports[j].surface,
        |kind, c| {
            format!(
                "Deck surface {kind} under {w}'s footprint, following it (total time \
             derivative along the footprint; eqs. 6, 10, 11), {}",
                axis(c)
            )
        },
    );
    rows.extend(motion_outputs(
        j,
        "foot",
        |o, j| &o.ports[j].foot,
        |kind, c| format!("Deck surface {kind} at {w}'s load point, {}", axis(c)),
    ));
    for c in 0..3 {
        rows.push(
            Row::output(
                format!("{w}.load.{}", axis(c)),
                "N",
                format!(
                    "Force applied to the deck at {w}.point: force - mass times the deck \
                     acceleration under the footprint, {}",
                    axis(c)
                ),
                move |o: &O| o.outputs.ports[j].load[c],
            )
            .depends_on(load_inputs()),
        );
    }
    rows
}

/// The integrator's counters.
pub(super) fn solver_outputs<C: 'static>() -> Vec<Row<C, O>> {
    vec![
        super::solver_counter("solver.accepted_steps", "accepted", |o: &O| {
            o.statistics.accepted_steps
        }),
        super::solver_counter("solver.rejected_steps", "rejected", |o: &O| {
            o.statistics.rejected_steps
        }),
    ]
}

fn table() -> Table<C, O> {
    let mut rows = rows::deck_parameters();
    for j in 0..PORTS {
        rows.extend(port_inputs(j));
    }
    rows.extend(modal_outputs());
    for j in 0..PORTS {
        rows.extend(port_outputs(j));
    }
    rows.extend(solver_outputs());
    let start = DeckConfig {
        deck: BeamDeck::PAPER,
        ports: [PortLoad::default(); PORTS],
    };
    Table::new(start, rows)
}

static TABLE: LazyLock<Table<C, O>> = LazyLock::new(table);

/// The variable table of `HsiDeck`.
pub static VARIABLES: LazyLock<&'static [Variable]> = LazyLock::new(|| TABLE.variables());

/// The variable called `name`.
pub fn by_name(name: &str) -> Option<&'static Variable> {
    TABLE.by_name(name)
}

/// `HsiDeck` as one of the library's models.
pub static DECK: ModelKind = ModelKind::of::<Deck>();

/// The physics of a deck with walker ports: the deck `D`'s modes on
/// [`MultiWalkerDeck`] (the paper's beam for `HsiDeck`, a deck file's
/// deck for `<name>Deck`).
#[derive(Clone, Debug)]
pub struct Deck<D = BeamDeck> {
    deck: MultiWalkerDeck,
    on: std::marker::PhantomData<D>,
}

impl Registered for Deck {
    fn kind() -> &'static ModelKind {
        &DECK
    }
}

impl PortsDeck for BeamDeck {
    const NAME: &'static str = MODEL_NAME;

    fn table() -> &'static Table<C, O> {
        &TABLE
    }

    fn about() -> About {
        let description = "A modal deck for co-simulation with walkers: the paper's simply supported beam with three modes (vertical, lateral, torsional), loaded through four walker ports, each a force at a point with an optional mass riding on the deck at a footprint";
        About {
            description,
            default_experiment: rows::crossing_experiment(),
            title: MODEL_NAME.to_owned(),
            documentation: super::coupling_page(description, include_str!("deck.html")),
            resources_readme: rows::resources_readme(MODEL_NAME),
        }
    }

    fn modal(&self) -> Result<ModalDeck, ParamError> {
        self.build()
    }
}

impl<D: PortsDeck> Physics for Deck<D> {
    const NAME: &'static str = D::NAME;
    const INTERPOLATES_INPUTS: bool = true;
    const OUTPUT_RATE_ORDER: i32 = 2;
    type Config = DeckConfig<D>;
    type Outputs = DeckFmuOutputs;
    type Marks = ();

    fn table() -> &'static Table<DeckConfig<D>, O> {
        D::table()
    }

    fn about() -> About {
        D::about()
    }

    fn build(config: &DeckConfig<D>, options: SolverOptions) -> Result<Self, ParamError> {
        Ok(Self {
            deck: MultiWalkerDeck::new(config.deck.modal()?, PORTS, options)?,
            on: std::marker::PhantomData,
        })
    }

    /// The loads from the inputs at the current time; force rates are the
    /// master's input derivatives where set, else the `force_rate` inputs.
    fn prepare_step(&mut self, inputs: &InputsOf<Self>) -> Result<(), String> {
        let loads = port_loads(inputs, self.deck.time());
        self.deck.set_loads(&loads).map_err(|e| e.to_string())
    }

    fn advance_to(&mut self, t: f64) -> Result<(), String> {
        self.deck.advance_to(t).map_err(|e| e.to_string())
    }

    fn time(&self) -> f64 {
        self.deck.time()
    }

    fn outputs(&self, _inputs: &InputsOf<Self>) -> DeckFmuOutputs {
        DeckFmuOutputs {
            outputs: self.deck.outputs(),
            statistics: self.deck.statistics(),
        }
    }

    /// From [`MultiWalkerDeck::output_derivatives`], with the port loads
    /// extrapolated as the deck integrates them.
    fn output_rates(&self, _inputs: &InputsOf<Self>, order: i32) -> Option<DeckFmuOutputs> {
        let index = usize::try_from(order).ok()?.checked_sub(1)?;
        let rates = self.deck.output_derivatives();
        Some(DeckFmuOutputs {
            outputs: rates.get(index)?.clone(),
            statistics: Statistics::default(),
        })
    }

    fn write_state(&self, out: &mut Vec<u8>) {
        self.deck.write_state(out);
    }

    fn read_state(&mut self, bytes: &[u8]) -> Result<(), StateError> {
        self.deck.read_state(bytes)
    }
}

/// The port loads from the inputs at `time`; force rates are the
/// master's input derivatives where set, else the `force_rate` inputs.
pub(super) fn port_loads<C>(inputs: &Inputs<C, O>, time: f64) -> Vec<PortLoad>
where
    C: AsMut<[PortLoad; PORTS]> + Clone + 'static,
{
    let mut now = inputs.at(time);
    let mut first = now.clone();
    let mut second = now.clone();
    for (f, s) in first.as_mut().iter_mut().zip(second.as_mut().iter_mut()) {
        f.force = f.force_rates[0];
        f.next_force = f.next_force_rates[0];
        s.force = [0.0; 3];
        s.next_force = [0.0; 3];
    }
    let mut first = inputs.derivatives(1, first);
    let mut second = inputs.derivatives(2, second);
    let (first, second, now) = (*first.as_mut(), *second.as_mut(), *now.as_mut());
    (0..PORTS)
        .map(|j| PortLoad {
            force_rates: [first[j].force, second[j].force],
            next_force_rates: [first[j].next_force, second[j].next_force],
            mass: now[j].mass.max(0.0),
            next_mass: now[j].next_mass.max(0.0),
            ..now[j]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_is_consistent() {
        for (i, v) in VARIABLES.iter().enumerate() {
            assert_eq!(v.vr as usize, i);
        }
        assert!(by_name("walker[4].next_step.mass").is_some());
        assert!(by_name("walker[5].force.z").is_none());
        let orders = TABLE.derivative_orders(0);
        assert_eq!(orders[by_name("eta[1]").unwrap().vr as usize], 2);
        let surface = by_name("walker[2].surface.velocity.z").unwrap();
        assert_eq!(orders[surface.vr as usize], 1);
    }
}
