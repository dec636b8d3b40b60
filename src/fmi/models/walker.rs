//! `HsiWalker`: the monolithic walker on the paper's beam, built on
//! [`Simulation`] (eqs. 6-15).

use super::rows::{self, same_gait, WalkerValues};
use crate::fmi::description;
use crate::fmi::framework::{
    read, About, Causality, InputsOf, ModelKind, Physics, Registered, Row, Table, Variable,
};
use crate::physics::simulation::Statistics;
use crate::physics::{BeamDeck, Marks, Outputs, ParamError, Simulation, SolverOptions, StateError};
use std::sync::LazyLock;

/// `modelName` and `modelIdentifier`.
pub const MODEL_NAME: &str = "HsiWalker";
pub const MODEL_IDENTIFIER: &str = MODEL_NAME;

/// Every parameter and input value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WalkerConfig {
    pub walker: WalkerValues,
    pub deck: BeamDeck,
}

impl AsMut<WalkerValues> for WalkerConfig {
    fn as_mut(&mut self) -> &mut WalkerValues {
        &mut self.walker
    }
}

impl AsMut<BeamDeck> for WalkerConfig {
    fn as_mut(&mut self) -> &mut BeamDeck {
        &mut self.deck
    }
}

/// The outputs and the integrator's work counters.
#[derive(Clone, Debug)]
pub struct WalkerOutputs {
    pub outputs: Outputs,
    pub statistics: Statistics,
    /// The response metrics of a deck file's sensors (none on the paper's
    /// beam), per channel ([`super::metrics::channels`]).
    pub metrics: Vec<super::metrics::MetricValues>,
}

impl super::metrics::HasMetrics for WalkerOutputs {
    fn metric_values(&self) -> &[super::metrics::MetricValues] {
        &self.metrics
    }
}

type O = WalkerOutputs;

fn pick(values: &[f64], k: usize) -> f64 {
    values.get(k).copied().unwrap_or(f64::NAN)
}

/// The modal outputs `eta`, `eta_dot`, `eta_ddot` of the three modes.
fn modal_outputs() -> Vec<Row<WalkerConfig, O>> {
    let modes = [
        "vertical, m at mid-span",
        "lateral, m at mid-span",
        "torsion, rad at mid-span",
    ];
    let units = [
        ["m", "m/s", "m/s2"],
        ["m", "m/s", "m/s2"],
        ["rad", "rad/s", "rad/s2"],
    ];
    let mut rows = Vec::new();
    for k in 0..3 {
        rows.push(
            Row::output(
                format!("eta[{}]", k + 1),
                units[k][0],
                format!(
                    "Modal amplitude eta{} of mode {} ({})",
                    k + 1,
                    k + 1,
                    modes[k]
                ),
                move |o: &O| pick(&o.outputs.eta, k),
            )
            .derivatives(vec![
                read(move |o: &O| pick(&o.outputs.eta_dot, k)),
                read(move |o: &O| pick(&o.outputs.eta_ddot, k)),
            ]),
        );
    }
    for (k, [_, unit, _]) in units.into_iter().enumerate() {
        rows.push(
            Row::output(
                format!("eta_dot[{}]", k + 1),
                unit,
                format!("Modal velocity d(eta{})/dt", k + 1),
                move |o: &O| pick(&o.outputs.eta_dot, k),
            )
            .derivatives(vec![read(move |o: &O| pick(&o.outputs.eta_ddot, k))]),
        );
    }
    for (k, [_, _, unit]) in units.into_iter().enumerate() {
        rows.push(
            Row::output(
                format!("eta_ddot[{}]", k + 1),
                unit,
                format!("Modal acceleration d2(eta{})/dt2 (eq. 14)", k + 1),
                move |o: &O| pick(&o.outputs.eta_ddot, k),
            )
            .depends_on(["walker.mass"]),
        );
    }
    rows
}

/// The contact force and point, and the COM's motion (shared with the
/// walker on a deck file's deck).
pub(super) fn walker_outputs<C: 'static>() -> Vec<Row<C, O>> {
    let force = [
        "Force of the walker on the deck, x component, eq. (9): f = -m xm'' + m g; zero off the deck",
        "Force of the walker on the deck, y component, eq. (9)",
        "Force of the walker on the deck, z component, eq. (9); about -m g on average",
    ];
    let mut rows = Vec::new();
    for (c, text) in force.into_iter().enumerate() {
        rows.push(
            Row::output(
                format!("contact.force.{}", axis(c)),
                "N",
                text,
                move |o: &O| o.outputs.contact_force[c],
            )
            .depends_on(["walker.mass"]),
        );
    }
    for (c, what) in ["forward", "lateral"].into_iter().enumerate() {
        rows.push(
            Row::output(
                format!("contact.point.{}", axis(c)),
                "m",
                format!("Stance foot r_i, {what} position (constant during a step)"),
                move |o: &O| o.outputs.contact_point[c],
            )
            .piecewise_constant(),
        );
    }
    for (c, what) in ["forward position", "lateral position", "height"]
        .into_iter()
        .enumerate()
    {
        rows.push(
            Row::output(
                format!("com.position.{}", axis(c)),
                "m",
                format!("Centre of mass xm, {what}, eq. (6)"),
                move |o: &O| o.outputs.com_position[c],
            )
            .derivatives(vec![
                read(move |o: &O| o.outputs.com_velocity[c]),
                read(move |o: &O| o.outputs.com_acceleration[c]),
            ]),
        );
    }
    for c in 0..3 {
        rows.push(
            Row::output(
                format!("com.velocity.{}", axis(c)),
                "m/s",
                format!(
                    "Centre-of-mass velocity xm', {} component, eq. (10)",
                    axis(c)
                ),
                move |o: &O| o.outputs.com_velocity[c],
            )
            .derivatives(vec![read(move |o: &O| o.outputs.com_acceleration[c])]),
        );
    }
    for c in 0..3 {
        rows.push(
            Row::output(
                format!("com.acceleration.{}", axis(c)),
                "m/s2",
                format!(
                    "Centre-of-mass acceleration xm'', {} component, eq. (11)",
                    axis(c)
                ),
                move |o: &O| o.outputs.com_acceleration[c],
            )
            .depends_on(["walker.mass"]),
        );
    }
    rows
}

use crate::fmi::framework::axis;

/// `walker.interaction`.
pub(super) fn interaction_flag<C>() -> Row<C, O>
where
    C: AsMut<WalkerValues> + Clone + 'static,
{
    Row::flag(
        "walker.interaction",
        "Human-structure interaction (the paper's model, eqs. 10-14); false: moving-force model, the walker follows its reference trajectory and loads the deck with m (g - x_r'')",
        |c: &C| c.clone().as_mut().setup.interaction,
        |c: &mut C, on| c.as_mut().setup.interaction = on,
    )
}

/// The step index, the walker's state and the integrator's counters.
pub(super) fn status_outputs<C: 'static>() -> Vec<Row<C, O>> {
    vec![
        Row::counter(
            "step.index",
            "Index i of the current step (0 during the first step and before the start)",
            |o: &O| o.outputs.step_index,
        ),
        Row::indicator(
            "walker.on_deck",
            "Whether the stance foot stands on the deck",
            |o: &O| o.outputs.on_deck,
        ),
        Row::indicator(
            "walker.walking",
            "Whether the walker has started (time >= walker.start_time)",
            |o: &O| o.outputs.walking,
        ),
        super::solver_counter("solver.accepted_steps", "accepted", |o: &O| {
            o.statistics.accepted_steps
        }),
        super::solver_counter("solver.rejected_steps", "rejected", |o: &O| {
            o.statistics.rejected_steps
        }),
    ]
}

fn table() -> Table<WalkerConfig, O> {
    let mut rows = rows::walker_inputs();
    rows.extend(rows::start_parameters());
    rows.extend(rows::deck_parameters());
    rows.push(rows::gravity());
    rows.push(interaction_flag());
    rows.extend(modal_outputs());
    rows.extend(walker_outputs());
    rows.extend(status_outputs());
    let start = WalkerConfig {
        walker: WalkerValues::default(),
        deck: BeamDeck::PAPER,
    };
    Table::new(start, rows)
}

static TABLE: LazyLock<Table<WalkerConfig, O>> = LazyLock::new(table);

/// `HsiWalker` as one of the library's models.
pub static WALKER: ModelKind = ModelKind::of::<Walker>();

/// The walker's variables, in value-reference order, usable as a slice.
#[derive(Clone, Copy, Debug)]
pub struct Variables;

impl std::ops::Deref for Variables {
    type Target = [Variable];
    fn deref(&self) -> &[Variable] {
        TABLE.variables()
    }
}

impl IntoIterator for Variables {
    type Item = &'static Variable;
    type IntoIter = std::slice::Iter<'static, Variable>;
    fn into_iter(self) -> Self::IntoIter {
        TABLE.variables().iter()
    }
}

/// Every variable of `HsiWalker`, in value-reference order.
pub const VARIABLES: Variables = Variables;

/// The variable called `name`.
pub fn by_name(name: &str) -> Option<&'static Variable> {
    TABLE.by_name(name)
}

/// Outputs, in value-reference order.
pub fn outputs() -> impl Iterator<Item = &'static Variable> {
    TABLE
        .variables()
        .iter()
        .filter(|v| v.causality == Causality::Output)
}

/// The GUID: the hash of the description with an empty GUID.
pub fn guid() -> String {
    WALKER.guid().to_owned()
}

/// The complete `modelDescription.xml`.
pub fn model_description() -> String {
    (WALKER.model_description)()
}

/// `documentation/index.html`.
pub fn documentation() -> String {
    (WALKER.documentation)()
}

/// `readme` with its variable table replaced by the walker's.
pub fn readme_with_variables(readme: &str) -> Option<String> {
    description::readme_with_variables(readme, TABLE.variables())
}

pub use super::rows::default_stop_time;

/// The physics of `HsiWalker`.
#[derive(Clone, Debug)]
pub struct Walker {
    simulation: Simulation,
}

impl Registered for Walker {
    fn kind() -> &'static ModelKind {
        &WALKER
    }
}

impl Physics for Walker {
    const NAME: &'static str = MODEL_NAME;
    const INTERPOLATES_INPUTS: bool = false;
    const OUTPUT_RATE_ORDER: i32 = 2;
    type Config = WalkerConfig;
    type Outputs = WalkerOutputs;
    type Marks = Marks;

    fn table() -> &'static Table<WalkerConfig, O> {
        &TABLE
    }

    fn about() -> About {
        let documentation = include_str!("walker.html")
            .replace("{version}", env!("CARGO_PKG_VERSION"))
            .replace(
                "{tolerance}",
                &description::number(SolverOptions::DEFAULT_TOLERANCE),
            )
            .replace("{categories}", &description::html_log_categories());
        About {
            description: "A walker on a flexible footbridge: a point-mass walker whose centre of mass follows a prescribed gait deformed with the deck, loading a three-mode deck (vertical, lateral, torsional) at the stance foot",
            default_experiment: rows::crossing_experiment(),
            title: format!("{MODEL_NAME}: a walker on a flexible footbridge"),
            documentation,
            resources_readme: format!(
                "{MODEL_NAME} {}\n\n\
                 The model needs no resource files at run time. See documentation/index.html\n\
                 for the model, its variables and how to use the FMU.\n",
                env!("CARGO_PKG_VERSION")
            ),
        }
    }

    fn build(config: &WalkerConfig, options: SolverOptions) -> Result<Self, ParamError> {
        let w = &config.walker;
        let simulation = Simulation::new(config.deck.build()?, w.setup, w.gait, w.mass, options)?;
        Ok(Self { simulation })
    }

    /// A new mass acts now, a new gait from the next foot change.
    fn apply(&mut self, old: &WalkerConfig, new: &WalkerConfig) -> Result<Vec<String>, String> {
        apply_walker_values(&mut self.simulation, &old.walker, &new.walker)
    }

    fn advance_to(&mut self, t: f64) -> Result<(), String> {
        self.simulation.advance_to(t).map_err(|e| e.to_string())
    }

    fn time(&self) -> f64 {
        self.simulation.time()
    }

    fn outputs(&self, _inputs: &InputsOf<Self>) -> WalkerOutputs {
        WalkerOutputs {
            outputs: self.simulation.outputs(),
            statistics: self.simulation.statistics(),
            metrics: Vec::new(),
        }
    }

    /// From [`Simulation::output_derivatives`]: right-sided at a foot change.
    fn output_rates(&self, _inputs: &InputsOf<Self>, order: i32) -> Option<WalkerOutputs> {
        let index = usize::try_from(order).ok()?.checked_sub(1)?;
        let rates = self.simulation.output_derivatives();
        Some(WalkerOutputs {
            outputs: rates.get(index)?.clone(),
            statistics: Statistics::default(),
            metrics: Vec::new(),
        })
    }

    fn marks(&self, _inputs: &InputsOf<Self>) -> Marks {
        self.simulation.marks()
    }

    fn events(before: &Marks, after: &Marks, time: f64) -> Vec<String> {
        walker_events(before, after, time)
    }

    fn write_state(&self, out: &mut Vec<u8>) {
        self.simulation.write_state(out);
    }

    fn read_state(&mut self, bytes: &[u8]) -> Result<(), StateError> {
        self.simulation.read_state(bytes)
    }

    fn check_restored(&self, config: &WalkerConfig) -> Result<(), String> {
        check_walker_values(&self.simulation, &config.walker)
    }
}

/// Hands changed walker values to a running simulation: a new mass acts
/// now, a new gait from the next foot change; messages for the log.
pub(super) fn apply_walker_values(
    simulation: &mut Simulation,
    old: &WalkerValues,
    new: &WalkerValues,
) -> Result<Vec<String>, String> {
    let time = simulation.time();
    let mut messages = Vec::new();
    let gait_changed = !same_gait(&old.gait, &new.gait);
    if gait_changed {
        new.gait.validate().map_err(|e| e.to_string())?;
    }
    if old.mass.to_bits() != new.mass.to_bits() {
        simulation.set_mass(new.mass).map_err(|e| e.to_string())?;
        messages.push(format!(
            "walker.mass = {} kg acts from t = {time} s",
            description::number(new.mass)
        ));
    }
    if gait_changed {
        simulation.set_gait(new.gait).map_err(|e| e.to_string())?;
        messages.push(format!(
            "new gait requested at t = {time} s; it acts from the next foot change"
        ));
    }
    Ok(messages)
}

/// Messages for the walker's start, foot changes and the stance foot
/// leaving or reaching the deck.
pub(super) fn walker_events(before: &Marks, after: &Marks, time: f64) -> Vec<String> {
    let mut messages = super::walking_events(
        (before.step_index, before.walking),
        (after.step_index, after.walking),
        time,
    );
    if after.on_deck != before.on_deck {
        messages.push(format!(
            "the stance foot is {} the deck at t = {time} s",
            if after.on_deck { "on" } else { "off" }
        ));
    }
    messages
}

/// Checks a restored simulation's mass and gait against the values saved
/// with it.
pub(super) fn check_walker_values(simulation: &Simulation, w: &WalkerValues) -> Result<(), String> {
    if simulation.mass().to_bits() != w.mass.to_bits() || !same_gait(&simulation.gait(), &w.gait) {
        return Err("the simulation's mass or gait differs from the input values".to_owned());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi::framework::{check_range, Range, Start, ValueType};

    /// A value refused on its own is refused by the physics too: the
    /// table's ranges are never stricter than the physics.
    #[test]
    fn ranges_never_refuse_what_the_physics_accepts() {
        let samples = [
            -1e9,
            -1.0,
            -1e-12,
            0.0,
            1e-12,
            0.3,
            0.99,
            1.0,
            1.5,
            1e9,
            f64::NAN,
            f64::INFINITY,
        ];
        for row in TABLE.rows() {
            let var = &row.variable;
            let crate::fmi::framework::table::Access::Real { set, .. } = &row.access else {
                continue;
            };
            for value in samples {
                let mut config = *TABLE.start();
                set(&mut config, value);
                let built = Walker::build(&config, SolverOptions::default());
                if check_range(var, value).is_err() {
                    let e = built.expect_err(&format!("{} = {value}", var.name));
                    assert_eq!(e.name, var.name, "{} = {value}", var.name);
                }
            }
        }
    }

    #[test]
    fn start_values_are_the_papers() {
        let var = by_name("walker.mass").unwrap();
        assert_eq!(var.start, Some(Start::Real(100.0)));
        assert_eq!(var.value_type, ValueType::Real);
        assert_eq!(by_name("deck.length").unwrap().range, Range::POSITIVE);
    }
}
