//! Rows shared by several models, declared once: the walker's inputs and
//! start parameters (`HsiWalker`, `HsiPedestrian`) and the deck's
//! parameters (`HsiWalker`, `HsiDeck`), with the default experiment of
//! all three.

use crate::fmi::description;
use crate::fmi::framework::{Range, Row};
use crate::physics::{BeamDeck, Gait, WalkerSetup};

/// The values each gait field may take on its own (the physics checks the
/// combinations).
const GAIT_RANGES: [Range; 8] = [
    Range::POSITIVE,
    Range::NON_NEGATIVE,
    Range::ANY,
    Range::NON_NEGATIVE,
    Range::POSITIVE,
    Range::NON_NEGATIVE,
    Range::POSITIVE,
    Range::NON_NEGATIVE,
];

/// Whether two gaits have the same bits in every field.
pub fn same_gait(a: &Gait, b: &Gait) -> bool {
    let bits = |g: &Gait| g.to_array().map(f64::to_bits);
    bits(a) == bits(b)
}

/// The walker's own values: mass, gait and set-up.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WalkerValues {
    pub mass: f64,
    pub gait: Gait,
    pub setup: WalkerSetup,
}

impl Default for WalkerValues {
    /// The start values: 100 kg at the paper's moderate gait.
    fn default() -> Self {
        Self {
            mass: 100.0,
            gait: Gait::PAPER_MODERATE,
            setup: WalkerSetup::default(),
        }
    }
}

/// `walker.mass` and the eight `gait.*` inputs (value references 0 to 8 of
/// the walker models).
pub fn walker_inputs<C, O>() -> Vec<Row<C, O>>
where
    C: AsMut<WalkerValues> + Clone + 'static,
{
    let mut rows = vec![Row::input_at(
        "walker.mass",
        "kg",
        Range::NON_NEGATIVE,
        "Walker mass m; a new value acts from the instant it is set",
        |c: &mut C| &mut c.as_mut().mass,
    )];
    for (i, field) in Gait::FIELDS.iter().enumerate() {
        rows.push(Row::input(
            format!("gait.{}", field.name),
            field.unit,
            GAIT_RANGES[i],
            field.description,
            move |c: &C| c.clone().as_mut().gait.to_array()[i],
            move |c: &mut C, value| {
                let gait = &mut c.as_mut().gait;
                let mut fields = gait.to_array();
                fields[i] = value;
                *gait = Gait::from_array(fields);
            },
        ));
    }
    rows
}

/// `walker.start_position` and `walker.start_time`.
pub fn start_parameters<C, O>() -> Vec<Row<C, O>>
where
    C: AsMut<WalkerValues> + Clone + 'static,
{
    vec![
        Row::parameter_at(
            "walker.start_position",
            "m",
            Range::ANY,
            "Forward COM position x0 at the start of the walk (may be negative: the walk starts before the deck)",
            |c: &mut C| &mut c.as_mut().setup.start_position,
        ),
        Row::parameter_at(
            "walker.start_time",
            "s",
            Range::NON_NEGATIVE,
            "Time t0 of the first step; before it the walker is off the structure and the deck vibrates freely",
            |c: &mut C| &mut c.as_mut().setup.start_time,
        ),
    ]
}

/// `gravity`.
pub fn gravity<C, O>() -> Row<C, O>
where
    C: AsMut<WalkerValues> + Clone + 'static,
{
    Row::parameter_at(
        "gravity",
        "m/s2",
        Range::POSITIVE,
        "Gravitational acceleration g, acting along -z",
        |c: &mut C| &mut c.as_mut().setup.gravity,
    )
}

/// The beam's modes, for descriptions.
pub const MODE_NAMES: [&str; 3] = ["vertical bending", "lateral bending", "torsion"];

/// The parameters of the paper's beam (eq. 15).
pub fn deck_parameters<C, O>() -> Vec<Row<C, O>>
where
    C: AsMut<BeamDeck> + Clone + 'static,
{
    let mut rows = vec![
        Row::parameter_at(
            "deck.length",
            "m",
            Range::POSITIVE,
            "Deck span L (simply supported beam, eq. 15)",
            |c: &mut C| &mut c.as_mut().length,
        ),
        Row::parameter_at(
            "deck.width",
            "m",
            Range::POSITIVE,
            "Deck width W",
            |c: &mut C| &mut c.as_mut().width,
        ),
        Row::parameter_at(
            "deck.mass_per_area",
            "kg/m2",
            Range::POSITIVE,
            "Deck mass per unit area rho; modal masses M1 = M2 = rho W L / 2, M3 = rho L W^3 / 24",
            |c: &mut C| &mut c.as_mut().mass_per_area,
        ),
    ];
    for (k, mode) in MODE_NAMES.iter().enumerate() {
        rows.push(Row::parameter_at(
            format!("deck.frequency[{}]", k + 1),
            "Hz",
            Range::POSITIVE,
            format!("Natural frequency f{} of mode {} ({mode})", k + 1, k + 1),
            move |c: &mut C| &mut c.as_mut().frequencies_hz[k],
        ));
    }
    for k in 0..MODE_NAMES.len() {
        rows.push(Row::parameter_at(
            format!("deck.damping_ratio[{}]", k + 1),
            "1",
            Range::FRACTION,
            format!(
                "Damping ratio zeta{} of mode {} (0 <= zeta < 1)",
                k + 1,
                k + 1
            ),
            move |c: &mut C| &mut c.as_mut().damping_ratios[k],
        ));
    }
    rows
}

/// Stop time of the default experiment: one crossing of the default gait
/// over the default deck, `(L - x0) / mean speed` rounded up, plus 2 s. The
/// mean speed is one step length per step period, `b_x / (pi / f)`.
pub fn default_stop_time() -> f64 {
    let walker = WalkerValues::default();
    let mean_speed = walker.gait.step_length / walker.gait.step_period();
    let distance = BeamDeck::PAPER.length - walker.setup.start_position;
    walker.setup.start_time + (distance / mean_speed).ceil() + 2.0
}

/// `DefaultExperiment` attributes of every model: one crossing.
pub fn crossing_experiment() -> String {
    description::experiment_attributes(default_stop_time())
}

/// `resources/README.txt` of a model that needs no resources.
pub fn resources_readme(name: &str) -> String {
    format!(
        "{name} {}\n\nThe model needs no resource files at run time. See documentation/index.html.\n",
        env!("CARGO_PKG_VERSION")
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_stop_time_covers_one_crossing() {
        // Moderate gait: f = (1.5 pi - 0.8) / 0.7, mean speed b_x f / pi.
        let f = (1.5 * std::f64::consts::PI - 0.8) / 0.7;
        let mean = 0.7 * f / std::f64::consts::PI;
        assert_eq!(default_stop_time(), (50.0 / mean).ceil() + 2.0);
    }
}
