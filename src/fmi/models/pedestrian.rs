//! `HsiPedestrian`: the walker of `HsiWalker` without its deck, built on
//! [`ExternalWalker`]. It takes the deck's motion under its footprint as
//! inputs and gives the load, its point and the footprint as outputs.

use super::rows::{self, same_gait, WalkerValues};
use crate::fmi::description;
use crate::fmi::framework::{
    axis, read, About, InputsOf, ModelKind, Physics, Range, Registered, Row, Table, Variable,
};
use crate::physics::external::{DeckMotion, ExternalWalker, WalkerLoad};
use crate::physics::{ParamError, SolverOptions, StateError};
use std::sync::LazyLock;

/// `modelName` and `modelIdentifier`.
pub const MODEL_NAME: &str = "HsiPedestrian";

/// Every parameter and input value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PedestrianConfig {
    pub walker: WalkerValues,
    /// The deck's motion under the footprint.
    pub deck: DeckMotion,
}

impl AsMut<WalkerValues> for PedestrianConfig {
    fn as_mut(&mut self) -> &mut WalkerValues {
        &mut self.walker
    }
}

type C = PedestrianConfig;
type O = WalkerLoad;

fn deck_inputs() -> Vec<Row<C, O>> {
    type Part = fn(&mut DeckMotion) -> &mut [f64; 3];
    let parts: [(Part, &str, &str); 3] = [
        (|d| &mut d.displacement, "displacement", "m"),
        (|d| &mut d.velocity, "velocity", "m/s"),
        (|d| &mut d.acceleration, "acceleration", "m/s2"),
    ];
    let mut rows = Vec::new();
    for (part, name, unit) in parts {
        for c in 0..3 {
            rows.push(Row::input_at(
                format!("deck.{name}.{}", axis(c)),
                unit,
                Range::ANY,
                format!(
                    "Deck surface {name} under the COM footprint, following it (total time \
                     derivative along footprint.*), {} component",
                    axis(c)
                ),
                move |p: &mut C| &mut part(&mut p.deck)[c],
            ));
        }
    }
    rows
}

/// A vector output `name.{x,y,..}` of `n` components.
fn vector(
    n: usize,
    name: &str,
    unit: &'static str,
    text: impl Fn(&str) -> String,
    get: fn(&O, usize) -> f64,
) -> Vec<Row<C, O>> {
    (0..n)
        .map(|c| {
            Row::output(
                format!("{name}.{}", axis(c)),
                unit,
                text(axis(c)),
                move |o: &O| get(o, c),
            )
        })
        .collect()
}

fn contact_outputs() -> Vec<Row<C, O>> {
    let mut rows = Vec::new();
    for (c, row) in vector(
        3,
        "contact.force",
        "N",
        |c| {
            format!(
                "Force of the walker on the deck, eq. (9): m (g - xm''), with the deck \
             acceleration input; {c}"
            )
        },
        |o, c| o.contact_force[c],
    )
    .into_iter()
    .enumerate()
    {
        rows.push(row.depends_on([
            "walker.mass".to_owned(),
            format!("deck.acceleration.{}", axis(c)),
        ]));
    }
    rows.extend(
        vector(
            2,
            "contact.point",
            "m",
            |c| format!("Stance foot r_i, where the force acts, {c}"),
            |o, c| o.contact_point[c],
        )
        .into_iter()
        .map(Row::piecewise_constant),
    );
    rows.push(
        Row::output(
            "contact.mass",
            "kg",
            "Mass the deck carries at the footprint: walker.mass while walking with the \
             interaction on, else 0; contact.force = contact.rigid_force - contact.mass * \
             deck.acceleration",
            |o: &O| o.load_mass,
        )
        .piecewise_constant()
        .depends_on(["walker.mass"]),
    );
    for c in 0..3 {
        rows.push(
            Row::output(
                format!("contact.rigid_force.{}", axis(c)),
                "N",
                format!(
                    "Force the walker would exert on a rigid deck, m (g - x_r''), {}",
                    axis(c)
                ),
                move |o: &O| o.rigid_force[c],
            )
            .derivatives(vec![
                read(move |o: &O| o.rigid_force_rates[0][c]),
                read(move |o: &O| o.rigid_force_rates[1][c]),
            ])
            .depends_on(["walker.mass"]),
        );
    }
    for c in 0..3 {
        rows.push(
            Row::output(
                format!("contact.rigid_force_rate.{}", axis(c)),
                "N/s",
                format!("Time derivative of contact.rigid_force.{}", axis(c)),
                move |o: &O| o.rigid_force_rates[0][c],
            )
            .derivatives(vec![read(move |o: &O| o.rigid_force_rates[1][c])])
            .depends_on(["walker.mass"]),
        );
    }
    rows
}

fn footprint_outputs() -> Vec<Row<C, O>> {
    let parts = [
        ("footprint", "m", "COM footprint x_s = (x_r, y_r)"),
        ("footprint_velocity", "m/s", "Footprint velocity (eq. 17)"),
        (
            "footprint_acceleration",
            "m/s2",
            "Footprint acceleration (eq. 19)",
        ),
    ];
    let mut rows = Vec::new();
    for (order, (name, unit, what)) in parts.into_iter().enumerate() {
        for c in 0..2 {
            // Order n of the footprint is footprint_rates[n - 1].
            let at = move |o: &O, n: usize| {
                if n == 0 {
                    o.footprint[c]
                } else {
                    o.footprint_rates[n - 1][c]
                }
            };
            rows.push(
                Row::output(
                    format!("{name}.{}", axis(c)),
                    unit,
                    format!("{what}, {}", axis(c)),
                    move |o: &O| at(o, order),
                )
                .derivatives(vec![
                    read(move |o: &O| at(o, order + 1)),
                    read(move |o: &O| at(o, order + 2)),
                ]),
            );
        }
    }
    rows
}

fn next_step_outputs() -> Vec<Row<C, O>> {
    let mut rows = vec![Row::output(
        "next_step.time",
        "s",
        "Instant of the next foot change (before the start: the start)",
        |o: &O| o.next_time,
    )
    .piecewise_constant()];
    rows.extend(
        vector(
            2,
            "next_step.point",
            "m",
            |c| format!("Stance foot after the next foot change, {c}"),
            |o, c| o.next_point[c],
        )
        .into_iter()
        .map(Row::piecewise_constant),
    );
    for c in 0..3 {
        rows.push(
            Row::output(
                format!("next_step.rigid_force.{}", axis(c)),
                "N",
                format!(
                    "contact.rigid_force just after the next foot change, {}",
                    axis(c)
                ),
                move |o: &O| o.next_rigid_force[c],
            )
            .derivatives(vec![
                read(move |o: &O| o.next_rigid_force_rates[0][c]),
                read(move |o: &O| o.next_rigid_force_rates[1][c]),
            ])
            .depends_on(["walker.mass"]),
        );
    }
    for c in 0..3 {
        rows.push(
            Row::output(
                format!("next_step.rigid_force_rate.{}", axis(c)),
                "N/s",
                format!(
                    "Time derivative of the rigid force just after the next foot change, {}",
                    axis(c)
                ),
                move |o: &O| o.next_rigid_force_rates[0][c],
            )
            .derivatives(vec![read(move |o: &O| o.next_rigid_force_rates[1][c])])
            .depends_on(["walker.mass"]),
        );
    }
    rows.push(
        Row::output(
            "next_step.mass",
            "kg",
            "contact.mass after the next foot change",
            |o: &O| o.next_load_mass,
        )
        .piecewise_constant()
        .depends_on(["walker.mass"]),
    );
    rows
}

fn com_outputs() -> Vec<Row<C, O>> {
    let mut rows = Vec::new();
    for c in 0..3 {
        rows.push(
            Row::output(
                format!("com.position.{}", axis(c)),
                "m",
                format!("Centre-of-mass position (eq. 6), {}", axis(c)),
                move |o: &O| o.com_position[c],
            )
            .derivatives(vec![
                read(move |o: &O| o.com_velocity[c]),
                read(move |o: &O| o.com_acceleration[c]),
            ])
            .depends_on([format!("deck.displacement.{}", axis(c))]),
        );
    }
    for c in 0..3 {
        rows.push(
            Row::output(
                format!("com.velocity.{}", axis(c)),
                "m/s",
                format!("Centre-of-mass velocity (eq. 10), {}", axis(c)),
                move |o: &O| o.com_velocity[c],
            )
            .derivatives(vec![read(move |o: &O| o.com_acceleration[c])])
            .depends_on([format!("deck.velocity.{}", axis(c))]),
        );
    }
    for c in 0..3 {
        rows.push(
            Row::output(
                format!("com.acceleration.{}", axis(c)),
                "m/s2",
                format!("Centre-of-mass acceleration (eq. 11), {}", axis(c)),
                move |o: &O| o.com_acceleration[c],
            )
            .depends_on([format!("deck.acceleration.{}", axis(c))]),
        );
    }
    rows
}

fn table() -> Table<C, O> {
    let mut rows = rows::walker_inputs();
    rows.extend(rows::start_parameters());
    rows.push(rows::gravity());
    rows.push(Row::flag(
        "walker.interaction",
        "Human-structure interaction (eqs. 6-11: the COM rides on the deck); false: the walker \
         follows its reference trajectory, contact.force = contact.rigid_force and \
         contact.mass = 0 (moving-force model)",
        |p: &C| p.walker.setup.interaction,
        |p: &mut C, on| p.walker.setup.interaction = on,
    ));
    rows.extend(deck_inputs());
    rows.extend(contact_outputs());
    rows.extend(footprint_outputs());
    rows.extend(next_step_outputs());
    rows.extend(com_outputs());
    rows.push(Row::counter(
        "step.index",
        "Index i of the current step (0 during the first step and before the start)",
        |o: &O| o.step_index,
    ));
    rows.push(Row::indicator(
        "walker.walking",
        "Whether the walker has started (time >= walker.start_time)",
        |o: &O| o.walking,
    ));
    let start = PedestrianConfig {
        walker: WalkerValues::default(),
        deck: DeckMotion::default(),
    };
    Table::new(start, rows)
}

static TABLE: LazyLock<Table<C, O>> = LazyLock::new(table);

/// The variable table of `HsiPedestrian`.
pub static VARIABLES: LazyLock<&'static [Variable]> = LazyLock::new(|| TABLE.variables());

/// The variable called `name`.
pub fn by_name(name: &str) -> Option<&'static Variable> {
    TABLE.by_name(name)
}

/// `HsiPedestrian` as one of the library's models.
pub static PEDESTRIAN: ModelKind = ModelKind::of::<Pedestrian>();

/// The pedestrian FMU's physics.
#[derive(Clone, Debug)]
pub struct Pedestrian {
    walker: ExternalWalker,
}

impl Registered for Pedestrian {
    fn kind() -> &'static ModelKind {
        &PEDESTRIAN
    }
}

impl Physics for Pedestrian {
    const NAME: &'static str = MODEL_NAME;
    const INTERPOLATES_INPUTS: bool = true;
    const OUTPUT_RATE_ORDER: i32 = 2;
    type Config = PedestrianConfig;
    type Outputs = WalkerLoad;
    type Marks = (u64, bool);

    fn table() -> &'static Table<C, O> {
        &TABLE
    }

    fn about() -> About {
        let description = "A walker for a deck outside the model: the point-mass walker of HsiWalker whose centre of mass rides on the deck motion given as inputs; it outputs its force on the deck, the stance foot, the footprint and its next foot change";
        About {
            description,
            default_experiment: rows::crossing_experiment(),
            title: MODEL_NAME.to_owned(),
            documentation: super::coupling_page(description, include_str!("pedestrian.html")),
            resources_readme: rows::resources_readme(MODEL_NAME),
        }
    }

    fn build(config: &C, _options: SolverOptions) -> Result<Self, ParamError> {
        let w = &config.walker;
        let walker = ExternalWalker::new(w.setup, w.gait, w.mass)?;
        Ok(Self { walker })
    }

    /// A new mass acts now, a new gait from the next foot change.
    fn apply(&mut self, old: &C, new: &C) -> Result<Vec<String>, String> {
        let time = self.walker.time();
        let (old, new) = (&old.walker, &new.walker);
        let mut messages = Vec::new();
        if new.mass.to_bits() != old.mass.to_bits() {
            self.walker.set_mass(new.mass).map_err(|e| e.to_string())?;
            messages.push(format!(
                "walker.mass = {} kg acts from t = {time} s",
                description::number(new.mass)
            ));
        }
        if !same_gait(&old.gait, &new.gait) {
            self.walker.set_gait(new.gait).map_err(|e| e.to_string())?;
            messages.push(format!(
                "new gait requested at t = {time} s; it acts from the next foot change"
            ));
        }
        Ok(messages)
    }

    fn advance_to(&mut self, t: f64) -> Result<(), String> {
        if self.walker.advance_to(t) {
            Ok(())
        } else {
            Err(format!(
                "cannot advance from t = {} s to t = {t} s",
                self.walker.time()
            ))
        }
    }

    fn time(&self) -> f64 {
        self.walker.time()
    }

    fn outputs(&self, inputs: &InputsOf<Self>) -> WalkerLoad {
        self.walker.outputs(&inputs.at(self.walker.time()).deck)
    }

    /// From [`ExternalWalker::output_derivatives`] for the deck motion as
    /// extrapolated from the inputs; its third and fourth derivatives are the
    /// first and second rates of the `deck.acceleration` inputs (zero
    /// without input derivatives).
    fn output_rates(&self, inputs: &InputsOf<Self>, order: i32) -> Option<WalkerLoad> {
        let index = usize::try_from(order).ok()?.checked_sub(1)?;
        let time = self.walker.time();
        let now = inputs.at(time);
        let still = PedestrianConfig {
            deck: DeckMotion::default(),
            ..now
        };
        let deck_rates = [1, 2].map(|k| inputs.rates_at(k, time, still).deck.acceleration);
        let rates = self.walker.output_derivatives(&now.deck, &deck_rates);
        rates.get(index).copied()
    }

    /// From the outputs, which need no deck state here.
    fn marks(&self, inputs: &InputsOf<Self>) -> (u64, bool) {
        let outputs = self.outputs(inputs);
        (outputs.step_index, outputs.walking)
    }

    fn events(before: &(u64, bool), after: &(u64, bool), time: f64) -> Vec<String> {
        super::walking_events(*before, *after, time)
    }

    fn write_state(&self, out: &mut Vec<u8>) {
        self.walker.write_state(out);
    }

    fn read_state(&mut self, bytes: &[u8]) -> Result<(), StateError> {
        self.walker.read_state(bytes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi::models::walker;

    /// The inputs and parameters shared with HsiWalker have its names and
    /// value references.
    #[test]
    fn shares_the_walker_names_and_value_references() {
        for v in VARIABLES.iter().take(11) {
            let w = walker::by_name(v.name).unwrap_or_else(|| panic!("{}", v.name));
            assert_eq!(w.vr, v.vr, "{}", v.name);
            assert_eq!(w.start, v.start, "{}", v.name);
            assert_eq!(w.range, v.range, "{}", v.name);
        }
    }
}
