//! `HsiCrowd`: a crowd of walkers and standing people on the paper's beam,
//! drawn from the traffic parameters at the end of initialization
//! ([`crate::traffic`]) and solved with the deck on [`MultiWalkerDeck`].

use super::metrics::{self, HasMetrics};
use super::rows::{self, MODE_NAMES};
use crate::fmi::description;
use crate::fmi::framework::{
    axis, read, About, InputsOf, ModelKind, Physics, Range, Registered, Row, Table, Variable,
};
use crate::physics::deck::ModeSample;
use crate::physics::derivatives::{differentiate, Continuous};
use crate::physics::engine::{Engine, Instant};
use crate::physics::multi_deck::MultiWalkerDeck;
use crate::physics::outputs::deck_outputs;
use crate::physics::response_metrics::{MetricsSettings, ResponseMetrics};
use crate::physics::simulation::Statistics;
use crate::physics::{BeamDeck, ModalDeck, ParamError, SolverOptions, StandingPerson, StateError};
use crate::traffic::{to_csv, Population, TrafficClass, TrafficSpec, WalkerRecord};
use std::sync::LazyLock;

/// `modelName` and `modelIdentifier`.
pub const MODEL_NAME: &str = "HsiCrowd";

/// The first line of the walker list in the log; the CSV follows.
pub const LIST_HEADING: &str = "HsiCrowd walker list (CSV):";
/// The first line of the standing people's list in the log; `x,y,mass` follows.
pub const STANDING_HEADING: &str = "HsiCrowd standing people (CSV):";

/// The crowd's own parameter values, on whatever deck: gravity,
/// interaction, traffic, population, standing people and the sensor point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CrowdValues {
    pub gravity: f64,
    pub interaction: bool,
    /// 1..5 for TC1..TC5, 0 for `density`.
    pub traffic_class: i32,
    pub density: f64,
    pub share_positive_x: f64,
    pub seed: i32,
    pub duration: f64,
    pub population: Population,
    pub standing_count: i32,
    pub standing_mass: f64,
    /// `(x, y)` of the sensor point (m).
    pub sensor: [f64; 2],
    /// The sampling of the response metrics.
    pub metrics: MetricsSettings,
}

impl CrowdValues {
    /// The start values on a deck of `length` (m): TC3, the sensor at
    /// mid-span on the centre line.
    pub const fn on_length(length: f64) -> CrowdValues {
        CrowdValues {
            gravity: 9.81,
            interaction: true,
            traffic_class: 3,
            density: 0.5,
            share_positive_x: 0.5,
            seed: 1,
            duration: 60.0,
            population: Population::DEFAULT,
            standing_count: 0,
            standing_mass: 75.0,
            sensor: [length / 2.0, 0.0],
            metrics: MetricsSettings {
                interval: crate::physics::response_metrics::DEFAULT_INTERVAL,
                window: crate::physics::response_metrics::DEFAULT_WINDOW,
            },
        }
    }

    /// The density the traffic parameters give (P/m2) on a deck of `area`
    /// (m2), after checking the class.
    pub fn density(&self, area: f64) -> Result<f64, ParamError> {
        match self.traffic_class {
            0 => Ok(self.density),
            n => TrafficClass::from_number(n)
                .map(|class| class.density(area))
                .ok_or_else(|| {
                    ParamError::new(
                        "traffic.class",
                        f64::from(n),
                        "0 (traffic.density) or 1 to 5 (TC1 to TC5 of HiVoSS)",
                    )
                }),
        }
    }

    /// What the crowd is drawn from, on a deck of `area` (m2).
    pub fn traffic(&self, area: f64) -> Result<TrafficSpec, ParamError> {
        let standing_count = usize::try_from(self.standing_count).map_err(|_| {
            ParamError::new(
                "standing.count",
                f64::from(self.standing_count),
                "an integer >= 0",
            )
        })?;
        Ok(TrafficSpec {
            density: self.density(area)?,
            share_positive_x: self.share_positive_x,
            duration: self.duration,
            seed: i64::from(self.seed),
            population: self.population,
            standing_count,
            standing_mass: self.standing_mass,
        })
    }
}

/// The deck a crowd model carries its crowd on: the paper's beam
/// ([`BeamDeck`], `HsiCrowd`) or a deck file's deck
/// ([`super::bridge::crowd`]). One crowd physics ([`Crowd`]) serves both.
pub trait CrowdDeck: Clone + std::fmt::Debug + PartialEq + Send + Sync + 'static {
    /// `modelName` of the model whose [`CrowdDeck::table`] this is.
    const NAME: &'static str;
    /// The model's static table.
    fn table() -> &'static Table<CrowdConfig<Self>, CrowdOutputs>;
    /// The model's texts.
    fn about() -> About {
        About::default()
    }
    /// The modal deck, after checking its parameters.
    fn modal(&self) -> Result<ModalDeck, ParamError>;
    /// `[length, width]` (m): where the traffic walks and the sensor may be.
    fn extent(&self) -> [f64; 2];
    /// How the sensor messages name the length and width.
    fn extent_names(&self) -> [&'static str; 2];
    /// `(x, y)` of the deck's own sensors (m), whose response metrics are
    /// output after the sensor point's, in this order.
    fn sensor_points(&self) -> Vec<[f64; 2]> {
        Vec::new()
    }
}

/// Every parameter value: the deck's and the crowd's.
#[derive(Clone, Debug, PartialEq)]
pub struct CrowdConfig<D = BeamDeck> {
    pub deck: D,
    pub crowd: CrowdValues,
}

impl<D> AsMut<CrowdValues> for CrowdConfig<D> {
    fn as_mut(&mut self) -> &mut CrowdValues {
        &mut self.crowd
    }
}

impl<D> AsRef<CrowdValues> for CrowdConfig<D> {
    fn as_ref(&self) -> &CrowdValues {
        &self.crowd
    }
}

impl AsMut<BeamDeck> for CrowdConfig {
    fn as_mut(&mut self) -> &mut BeamDeck {
        &mut self.deck
    }
}

impl CrowdConfig {
    /// The start values: TC3 on the paper's beam, sensor at mid-span.
    pub const DEFAULT: CrowdConfig = CrowdConfig {
        deck: BeamDeck::PAPER,
        crowd: CrowdValues::on_length(BeamDeck::PAPER.length),
    };
}

impl CrowdDeck for BeamDeck {
    const NAME: &'static str = MODEL_NAME;

    fn table() -> &'static Table<CrowdConfig, CrowdOutputs> {
        &TABLE
    }

    fn about() -> About {
        let description = "A crowd on a flexible footbridge: walkers drawn from a pedestrian population, arriving at both ends in steady traffic (HiVoSS traffic classes or a density), and people standing still, all loading the paper's three-mode beam";
        let documentation = include_str!("crowd.html")
            .replace("{list_heading}", LIST_HEADING)
            .replace("{standing_heading}", STANDING_HEADING)
            .replace("{header}", WalkerRecord::HEADER);
        About {
            description,
            default_experiment: description::experiment_attributes(
                CrowdConfig::DEFAULT.crowd.duration,
            ),
            title: format!("{MODEL_NAME}: a crowd on a flexible footbridge"),
            documentation: super::coupling_page(description, &documentation),
            resources_readme: rows::resources_readme(MODEL_NAME),
        }
    }

    fn modal(&self) -> Result<ModalDeck, ParamError> {
        self.build()
    }

    fn extent(&self) -> [f64; 2] {
        [self.length, self.width]
    }

    fn extent_names(&self) -> [&'static str; 2] {
        ["deck.length", "deck.width"]
    }
}

/// Everything the outputs are read from at one instant.
#[derive(Clone, Debug, Default)]
pub struct CrowdOutputs {
    pub eta: Vec<f64>,
    pub eta_dot: Vec<f64>,
    pub eta_ddot: Vec<f64>,
    pub sensor_acceleration: [f64; 3],
    pub vertical_load: f64,
    pub walkers_on_deck: u64,
    pub walkers: u64,
    pub statistics: Statistics,
    /// Per channel ([`metrics::channels`]): peak, running RMS and its maximum.
    pub metrics: Vec<super::metrics::MetricValues>,
}

impl HasMetrics for CrowdOutputs {
    fn metric_values(&self) -> &[super::metrics::MetricValues] {
        &self.metrics
    }
}

impl<D> AsMut<MetricsSettings> for CrowdConfig<D> {
    fn as_mut(&mut self) -> &mut MetricsSettings {
        &mut self.crowd.metrics
    }
}

impl<D> AsRef<MetricsSettings> for CrowdConfig<D> {
    fn as_ref(&self) -> &MetricsSettings {
        &self.crowd.metrics
    }
}

impl Continuous for CrowdOutputs {
    fn combine(a: &Self, b: &Self, c: &Self, f: &dyn Fn(f64, f64, f64) -> f64) -> Self {
        let each = |a: &[f64], b: &[f64], c: &[f64]| -> Vec<f64> {
            (0..a.len()).map(|i| f(a[i], b[i], c[i])).collect()
        };
        let s = each(
            &a.sensor_acceleration,
            &b.sensor_acceleration,
            &c.sensor_acceleration,
        );
        CrowdOutputs {
            eta: each(&a.eta, &b.eta, &c.eta),
            eta_dot: each(&a.eta_dot, &b.eta_dot, &c.eta_dot),
            eta_ddot: each(&a.eta_ddot, &b.eta_ddot, &c.eta_ddot),
            sensor_acceleration: [s[0], s[1], s[2]],
            vertical_load: f(a.vertical_load, b.vertical_load, c.vertical_load),
            ..c.clone()
        }
    }
}

type O = CrowdOutputs;

/// What the crowd's rows need of a configuration.
pub trait HasCrowd: AsMut<CrowdValues> + AsRef<CrowdValues> + Clone + 'static {}
impl<T: AsMut<CrowdValues> + AsRef<CrowdValues> + Clone + 'static> HasCrowd for T {}

fn pick(values: &[f64], k: usize) -> f64 {
    values.get(k).copied().unwrap_or(f64::NAN)
}

/// A Real parameter checked by the physics (the description declares
/// only that it is finite), so that an invalid value is refused at the
/// end of initialization with the reason.
fn checked<C: HasCrowd>(
    name: impl Into<String>,
    unit: &'static str,
    description: impl Into<String>,
    place: impl Fn(&mut CrowdValues) -> &mut f64 + Clone + Send + Sync + 'static,
) -> Row<C, O> {
    let write = place.clone();
    let get = move |c: &C| *place(&mut c.as_ref().clone());
    let set = move |c: &mut C, v| *write(c.as_mut()) = v;
    Row::parameter(name, unit, Range::ANY, description, get, set)
}

/// `walker.interaction` and the `traffic.*` parameters.
pub fn traffic_parameters<C: HasCrowd>() -> Vec<Row<C, O>> {
    vec![
        Row::flag(
            "walker.interaction",
            "Human-structure interaction for every walker (the paper's model, eqs. 10-14); false: moving-force crowd, each walker loads the deck with m (g - x_r'')",
            |c: &C| c.as_ref().interaction,
            |c: &mut C, on| c.as_mut().interaction = on,
        ),
        Row::integer(
            "traffic.class",
            "Traffic class of HiVoSS (2008) / EN 1991-2:2023 Annex G: 1 = TC1 (15 people on the deck), 2 = TC2 (0.2 P/m2), 3 = TC3 (0.5 P/m2), 4 = TC4 (1.0 P/m2), 5 = TC5 (1.5 P/m2); 0 = the density traffic.density",
            |c: &C| c.as_ref().traffic_class,
            |c: &mut C, n| c.as_mut().traffic_class = n,
        ),
        checked(
            "traffic.density",
            "1/m2",
            "Walkers per m2 of deck (>= 0), used when traffic.class = 0",
            |c: &mut CrowdValues| &mut c.density,
        ),
        checked(
            "traffic.share_positive_x",
            "1",
            "Share of walkers heading towards +x (from x = 0), in [0, 1]; the others head towards -x from x = L",
            |c: &mut CrowdValues| &mut c.share_positive_x,
        ),
        Row::integer(
            "traffic.seed",
            "The crowd's realisation: the same seed gives the same crowd, bit for bit",
            |c: &C| c.as_ref().seed,
            |c: &mut C, n| c.as_mut().seed = n,
        ),
        checked(
            "traffic.duration",
            "s",
            "Arrivals at both ends are drawn over [0, duration] (>= 0); the deck is populated at the steady density at t = 0",
            |c: &mut CrowdValues| &mut c.duration,
        ),
    ]
}

/// The `population.*` parameters.
pub fn population_parameters<C: HasCrowd>() -> Vec<Row<C, O>> {
    type Part = fn(&mut Population) -> &mut crate::traffic::Truncated;
    let parts: [(&str, &str, &str, Part); 3] = [
        ("mass", "kg", "Body mass, lognormal", |p| &mut p.mass),
        (
            "pacing_frequency",
            "Hz",
            "Pacing (step) frequency, normal, correlated with the speed",
            |p| &mut p.pacing_frequency,
        ),
        (
            "speed",
            "m/s",
            "Mean walking speed, normal, correlated with the pacing frequency",
            |p| &mut p.speed,
        ),
    ];
    let mut out = Vec::new();
    for (name, unit, what, part) in parts {
        type Field = fn(&mut crate::traffic::Truncated) -> &mut f64;
        let fields: [(&str, &str, Field); 4] = [
            ("mean", "mean (> 0)", |t| &mut t.mean),
            ("sd", "standard deviation (>= 0)", |t| &mut t.sd),
            ("min", "lower truncation (> 0)", |t| &mut t.min),
            ("max", "upper truncation (>= the lower one)", |t| &mut t.max),
        ];
        for (field, text, place) in fields {
            out.push(checked(
                format!("population.{name}_{field}"),
                unit,
                format!("{what}: {text}; see docs/crowds.md for the sources"),
                move |c: &mut CrowdValues| place(part(&mut c.population)),
            ));
        }
    }
    out.push(checked(
        "population.correlation",
        "1",
        "Correlation coefficient of pacing frequency and speed, in (-1, 1)",
        |c: &mut CrowdValues| &mut c.population.correlation,
    ));
    out
}

/// `standing.*`, `sensor.x` and `sensor.y`; `length` and `half_width`
/// name the deck's extent in the descriptions.
pub fn placement_parameters<C: HasCrowd>(length: &str, half_width: &str) -> Vec<Row<C, O>> {
    vec![
        Row::integer(
            "standing.count",
            "People standing still (>= 0), placed uniformly at random on the deck by traffic.seed",
            |c: &C| c.as_ref().standing_count,
            |c: &mut C, n| c.as_mut().standing_count = n,
        ),
        checked(
            "standing.mass",
            "kg",
            "Mass of each standing person (> 0)",
            |c: &mut CrowdValues| &mut c.standing_mass,
        ),
        checked(
            "sensor.x",
            "m",
            format!(
                "Forward position of the point whose deck acceleration is output, in [0, {length}]"
            ),
            |c: &mut CrowdValues| &mut c.sensor[0],
        ),
        checked(
            "sensor.y",
            "m",
            format!("Lateral position of the sensor point, in [-{half_width}, {half_width}]"),
            |c: &mut CrowdValues| &mut c.sensor[1],
        ),
    ]
}

/// `gravity`.
pub fn gravity<C: HasCrowd>() -> Row<C, O> {
    Row::parameter_at(
        "gravity",
        "m/s2",
        Range::POSITIVE,
        "Gravitational acceleration g, acting along -z",
        |c: &mut C| &mut c.as_mut().gravity,
    )
}

fn modal_outputs() -> Vec<Row<CrowdConfig, O>> {
    let units = [
        ["m", "m/s", "m/s2"],
        ["m", "m/s", "m/s2"],
        ["rad", "rad/s", "rad/s2"],
    ];
    let mut out = Vec::new();
    for (k, [unit, _, _]) in units.into_iter().enumerate() {
        out.push(
            Row::output(
                format!("eta[{}]", k + 1),
                unit,
                format!("Modal amplitude of mode {} ({})", k + 1, MODE_NAMES[k]),
                move |o: &O| pick(&o.eta, k),
            )
            .derivatives(vec![
                read(move |o: &O| pick(&o.eta_dot, k)),
                read(move |o: &O| pick(&o.eta_ddot, k)),
            ]),
        );
    }
    for (k, [_, unit, _]) in units.into_iter().enumerate() {
        out.push(
            Row::output(
                format!("eta_dot[{}]", k + 1),
                unit,
                format!("Modal velocity d(eta{})/dt", k + 1),
                move |o: &O| pick(&o.eta_dot, k),
            )
            .derivatives(vec![read(move |o: &O| pick(&o.eta_ddot, k))]),
        );
    }
    for (k, [_, _, unit]) in units.into_iter().enumerate() {
        out.push(Row::output(
            format!("eta_ddot[{}]", k + 1),
            unit,
            format!("Modal acceleration d2(eta{})/dt2", k + 1),
            move |o: &O| pick(&o.eta_ddot, k),
        ));
    }
    out
}

/// `sensor.acceleration.*`, the sensor point's response metrics, `crowd.*`
/// and the solver counters.
pub fn crowd_outputs<C: 'static>() -> Vec<Row<C, O>> {
    let mut out = Vec::new();
    for c in 0..3 {
        out.push(Row::output(
            format!("sensor.acceleration.{}", axis(c)),
            "m/s2",
            format!(
                "Deck acceleration at (sensor.x, sensor.y), {} component: sum_k phi_k(sensor) eta_k''",
                axis(c)
            ),
            move |o: &O| o.sensor_acceleration[c],
        ));
    }
    out.extend(metrics::metric_outputs("sensor", "(sensor.x, sensor.y)", 0));
    out.push(Row::output(
        "crowd.vertical_load",
        "N",
        "Total vertical force on the deck from the walkers whose stance foot is on it and the standing people, positive downwards (about the crowd's weight on the deck)",
        |o: &O| o.vertical_load,
    ));
    out.push(Row::counter(
        "crowd.walkers_on_deck",
        "Walkers whose stance foot is on the deck now",
        |o: &O| o.walkers_on_deck,
    ));
    out.push(Row::counter(
        "crowd.walkers",
        "Walkers in the realised crowd (listed in the log at the end of initialization)",
        |o: &O| o.walkers,
    ));
    out.push(super::solver_counter(
        "solver.accepted_steps",
        "accepted",
        |o: &O| o.statistics.accepted_steps,
    ));
    out.push(super::solver_counter(
        "solver.rejected_steps",
        "rejected",
        |o: &O| o.statistics.rejected_steps,
    ));
    out
}

fn table() -> Table<CrowdConfig, O> {
    let mut rows = rows::deck_parameters();
    rows.push(gravity());
    rows.extend(traffic_parameters());
    rows.extend(population_parameters());
    rows.extend(placement_parameters("deck.length", "deck.width/2"));
    rows.extend(metrics::metric_parameters());
    rows.extend(modal_outputs());
    rows.extend(crowd_outputs());
    Table::new(CrowdConfig::DEFAULT, rows)
}

static TABLE: LazyLock<Table<CrowdConfig, O>> = LazyLock::new(table);

/// The variable table of `HsiCrowd`.
pub static VARIABLES: LazyLock<&'static [Variable]> = LazyLock::new(|| TABLE.variables());

/// The variable called `name`.
pub fn by_name(name: &str) -> Option<&'static Variable> {
    TABLE.by_name(name)
}

/// `HsiCrowd` as one of the library's models.
pub static CROWD: ModelKind = ModelKind::of::<Crowd>();

/// The crowd FMU's physics: the realised crowd on its deck `D` (the
/// paper's beam for `HsiCrowd`, a deck file's deck for `<name>Crowd`).
#[derive(Clone, Debug)]
pub struct Crowd<D = BeamDeck> {
    deck: MultiWalkerDeck,
    walkers: Vec<WalkerRecord>,
    standing: Vec<StandingPerson>,
    sensor: [f64; 2],
    /// The sensor point's and the deck's sensors' response metrics.
    metrics: ResponseMetrics,
    on: std::marker::PhantomData<D>,
}

impl Registered for Crowd {
    fn kind() -> &'static ModelKind {
        &CROWD
    }
}

/// The sum over modes of `phi_k(x, y) a_k`.
fn deck_vector(engine: &Engine, point: [f64; 2], modal: &[f64]) -> [f64; 3] {
    let mut samples = vec![ModeSample::default(); modal.len()];
    engine
        .deck()
        .shapes()
        .evaluate(point[0], point[1], &mut samples);
    let mut out = [0.0; 3];
    for (sample, a) in samples.iter().zip(modal) {
        for (c, o) in out.iter_mut().enumerate() {
            *o += sample.value[c] * a;
        }
    }
    out
}

impl<D> Crowd<D> {
    /// The realised walkers.
    pub fn walkers(&self) -> &[WalkerRecord] {
        &self.walkers
    }

    /// The outputs at `instant` of the engine's trajectory within the
    /// current phase (the walkers on the deck are those of `time()`: no
    /// schedule event is taken along it).
    fn outputs_at(&self, instant: &Instant) -> CrowdOutputs {
        let engine = self.deck.engine();
        let deck = deck_outputs(engine, instant);
        let (eta_ddot, contacts, _) = engine.contacts_at(instant);
        let on_deck: Vec<usize> = (0..contacts.len())
            .filter(|&j| engine.walker_on_deck(j))
            .collect();
        let walkers: f64 = on_deck.iter().map(|&j| contacts[j].force.z).sum();
        let standing: f64 = engine.standing().iter().map(|p| p.force(&eta_ddot).z).sum();
        CrowdOutputs {
            sensor_acceleration: deck_vector(engine, self.sensor, &deck.eta_ddot),
            vertical_load: -(walkers + standing),
            walkers_on_deck: on_deck.len() as u64,
            walkers: self.walkers.len() as u64,
            statistics: self.deck.statistics(),
            eta: deck.eta,
            eta_dot: deck.eta_dot,
            eta_ddot: deck.eta_ddot,
            metrics: metrics::values(&self.metrics),
        }
    }
}

/// The sensor point on the deck of `[length, width]`, named as `names`.
fn check_sensor(
    sensor: [f64; 2],
    [length, width]: [f64; 2],
    [length_name, width_name]: [&str; 2],
) -> Result<(), ParamError> {
    let [x, y] = sensor;
    if !(0.0..=length).contains(&x) {
        return Err(ParamError::new(
            "sensor.x",
            x,
            format!("[0, {length_name} = {length}] m"),
        ));
    }
    if !(-0.5 * width..=0.5 * width).contains(&y) {
        return Err(ParamError::new(
            "sensor.y",
            y,
            format!(
                "[-{width_name}/2, {width_name}/2] = [{}, {}] m",
                -0.5 * width,
                0.5 * width
            ),
        ));
    }
    Ok(())
}

impl<D: CrowdDeck> Physics for Crowd<D> {
    const NAME: &'static str = D::NAME;
    const OUTPUT_RATE_ORDER: i32 = 2;
    type Config = CrowdConfig<D>;
    type Outputs = CrowdOutputs;
    type Marks = ();

    fn table() -> &'static Table<CrowdConfig<D>, O> {
        D::table()
    }

    fn about() -> About {
        D::about()
    }

    fn build(config: &CrowdConfig<D>, options: SolverOptions) -> Result<Self, ParamError> {
        let modal = config.deck.modal()?;
        let values = &config.crowd;
        if !(values.gravity.is_finite() && values.gravity > 0.0) {
            return Err(ParamError::new(
                "gravity",
                values.gravity,
                "finite and > 0 m/s2",
            ));
        }
        let extent @ [length, width] = config.deck.extent();
        check_sensor(values.sensor, extent, config.deck.extent_names())?;
        let crowd = values.traffic(length * width)?.realise(length, width)?;
        let walkers: Vec<_> = crowd
            .walkers
            .iter()
            .map(|w| (w.gait, w.mass, w.setup(values.gravity, values.interaction)))
            .collect();
        let mut points = vec![values.sensor];
        points.extend(config.deck.sensor_points());
        let metrics = ResponseMetrics::new(values.metrics, metrics::channels(&modal, &points))?;
        let mut deck = MultiWalkerDeck::with_crowd(modal, &walkers, &crowd.standing, 0, options)?;
        // The crowd is on the deck from the start: no step response of its
        // weight (docs/crowds.md, "The deck at t = 0").
        deck.start_in_static_equilibrium()
            .map_err(|error| ParamError::new("traffic.duration", 0.0, error.to_string()))?;
        // The metrics hold the sample at t = 0 from the start.
        let mut metrics = metrics;
        (deck.engine_mut())
            .advance_sampling(0.0, &mut metrics)
            .map_err(|error| {
                ParamError::new(
                    "metrics.sample_interval",
                    values.metrics.interval,
                    error.to_string(),
                )
            })?;
        Ok(Self {
            deck,
            walkers: crowd.walkers,
            standing: crowd.standing,
            sensor: values.sensor,
            metrics,
            on: std::marker::PhantomData,
        })
    }

    /// The realised crowd as CSV, to reproduce the run (docs/crowds.md);
    /// the headings are `HsiCrowd`'s on every deck, for the tools that read
    /// them.
    fn initialization_messages(&self) -> Vec<String> {
        let mut lines = vec![
            format!(
                "HsiCrowd: {} walkers and {} standing people realised",
                self.walkers.len(),
                self.standing.len()
            ),
            LIST_HEADING.to_owned(),
        ];
        lines.extend(to_csv(&self.walkers).lines().map(str::to_owned));
        if !self.standing.is_empty() {
            lines.push(STANDING_HEADING.to_owned());
            lines.push("x,y,mass".to_owned());
            lines.extend(
                self.standing
                    .iter()
                    .map(|p| format!("{},{},{}", p.position[0], p.position[1], p.mass)),
            );
        }
        lines
    }

    fn advance_to(&mut self, t: f64) -> Result<(), String> {
        (self.deck.engine_mut())
            .advance_sampling(t, &mut self.metrics)
            .map_err(|e| e.to_string())
    }

    fn time(&self) -> f64 {
        self.deck.time()
    }

    fn outputs(&self, _inputs: &InputsOf<Self>) -> CrowdOutputs {
        self.outputs_at(&self.deck.engine().instant())
    }

    /// Central differences along the engine's own trajectory
    /// ([`differentiate`]), exact for `eta` and `eta_dot`.
    fn output_rates(&self, _inputs: &InputsOf<Self>, order: i32) -> Option<CrowdOutputs> {
        let index = usize::try_from(order).ok()?.checked_sub(1)?;
        let rates = differentiate(self.deck.engine(), |instant| self.outputs_at(instant));
        rates.into_iter().nth(index)
    }

    /// The deck's state, then the response metrics'.
    fn write_state(&self, out: &mut Vec<u8>) {
        metrics::write_state(&self.deck.state_bytes(), &self.metrics, out);
    }

    fn read_state(&mut self, bytes: &[u8]) -> Result<(), StateError> {
        metrics::read_state(
            bytes,
            &mut self.deck,
            &mut self.metrics,
            |deck, b| deck.read_state(b),
            |deck| deck.time(),
        )
    }
}
