//! Rows shared by several models, declared once: the walker's inputs and
//! start parameters (`HsiWalker`, `HsiPedestrian`) and the deck's
//! parameters (`HsiWalker`, `HsiDeck`), with the default experiment of
//! all three.

use crate::fmi::description;
use crate::fmi::framework::{Range, Row};
use crate::physics::{BeamDeck, Gait, WalkerSetup};

/// One of the eight gait parameters of section 2.1.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GaitField {
    /// Field name, e.g. `step_length`.
    pub name: &'static str,
    /// The paper's symbol.
    pub symbol: &'static str,
    pub unit: &'static str,
    pub description: &'static str,
}

/// The gait's fields, in the order of [`gait_to_array`].
pub const GAIT_FIELDS: [GaitField; 8] = [
    GaitField {
        name: "step_length",
        symbol: "b_x",
        unit: "m",
        description: "Step length b_x: forward distance covered in one step; gait changes act from the next foot change",
    },
    GaitField {
        name: "step_width",
        symbol: "b_y",
        unit: "m",
        description: "Step width b_y: lateral distance between left and right foot",
    },
    GaitField {
        name: "lateral_offset",
        symbol: "h_y0",
        unit: "m",
        description: "Mean lateral COM position h_y0 (eq. 4)",
    },
    GaitField {
        name: "lateral_sway",
        symbol: "h_y",
        unit: "m",
        description: "Amplitude h_y of the lateral COM sway (eq. 4)",
    },
    GaitField {
        name: "com_height",
        symbol: "h_z0",
        unit: "m",
        description: "Mean COM height h_z0 above the deck (eq. 5)",
    },
    GaitField {
        name: "vertical_sway",
        symbol: "h_z",
        unit: "m",
        description: "Amplitude h_z of the vertical COM sway (eq. 5); must stay below gait.com_height",
    },
    GaitField {
        name: "peak_speed",
        symbol: "v0",
        unit: "m/s",
        description: "Peak forward speed v0 (eq. 1)",
    },
    GaitField {
        name: "speed_dip",
        symbol: "h_v",
        unit: "m/s",
        description: "Dip h_v of the forward speed at mid-step (eq. 1); 0 <= h_v <= v0, which keeps f = (v0 pi - 2 h_v)/b_x > 0 (eq. 2)",
    },
];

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

/// The gait's fields in [`GAIT_FIELDS`] order.
pub fn gait_to_array(gait: &Gait) -> [f64; 8] {
    [
        gait.step_length,
        gait.step_width,
        gait.lateral_offset,
        gait.lateral_sway,
        gait.com_height,
        gait.vertical_sway,
        gait.peak_speed,
        gait.speed_dip,
    ]
}

/// The gait with fields in [`GAIT_FIELDS`] order.
pub fn gait_from_array(v: [f64; 8]) -> Gait {
    Gait {
        step_length: v[0],
        step_width: v[1],
        lateral_offset: v[2],
        lateral_sway: v[3],
        com_height: v[4],
        vertical_sway: v[5],
        peak_speed: v[6],
        speed_dip: v[7],
    }
}

/// Whether two gaits have the same bits in every field.
pub fn same_gait(a: &Gait, b: &Gait) -> bool {
    let bits = |g: &Gait| gait_to_array(g).map(f64::to_bits);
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
    for (i, field) in GAIT_FIELDS.iter().enumerate() {
        rows.push(Row::input(
            format!("gait.{}", field.name),
            field.unit,
            GAIT_RANGES[i],
            field.description,
            move |c: &C| gait_to_array(&c.clone().as_mut().gait)[i],
            move |c: &mut C, value| {
                let gait = &mut c.as_mut().gait;
                let mut fields = gait_to_array(gait);
                fields[i] = value;
                *gait = gait_from_array(fields);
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
    fn gait_arrays_round_trip() {
        for gait in Gait::PAPER_GAITS {
            assert_eq!(gait_from_array(gait_to_array(&gait)), gait);
        }
    }

    #[test]
    fn default_stop_time_covers_one_crossing() {
        // Moderate gait: f = (1.5 pi - 0.8) / 0.7, mean speed b_x f / pi.
        let f = (1.5 * std::f64::consts::PI - 0.8) / 0.7;
        let mean = 0.7 * f / std::f64::consts::PI;
        assert_eq!(default_stop_time(), (50.0 / mean).ceil() + 2.0);
    }
}
