//! The reference gait on a rigid surface: section 2.1, eqs. (1)-(5), with the
//! chain-rule derivatives of Appendix A, eqs. (17)-(19).

use crate::physics::error::ParamError;
use std::f64::consts::PI;

/// Gait parameters of section 2.1 (SI units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gait {
    /// `b_x`: forward distance covered in one step (m).
    pub step_length: f64,
    /// `b_y`: lateral distance between left and right foot (m).
    pub step_width: f64,
    /// `h_y0`: mean lateral position of the COM (m).
    pub lateral_offset: f64,
    /// `h_y`: amplitude of the lateral COM sway (m), eq. (4).
    pub lateral_sway: f64,
    /// `h_z0`: mean height of the COM above the deck (m), eq. (5).
    pub com_height: f64,
    /// `h_z`: amplitude of the vertical COM sway (m), eq. (5).
    pub vertical_sway: f64,
    /// `v0`: peak forward speed (m/s), eq. (1).
    pub peak_speed: f64,
    /// `h_v`: dip of the forward speed below `v0` at mid-step (m/s), eq. (1).
    pub speed_dip: f64,
}

/// How one gait parameter is named and described to the outside world.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GaitField {
    /// Field name, e.g. `step_length` (the FMU variable is `gait.<name>`).
    pub name: &'static str,
    /// The paper's symbol, e.g. `b_x`.
    pub symbol: &'static str,
    pub unit: &'static str,
    pub description: &'static str,
}

const fn field(
    name: &'static str,
    symbol: &'static str,
    unit: &'static str,
    description: &'static str,
) -> GaitField {
    GaitField {
        name,
        symbol,
        unit,
        description,
    }
}

impl Gait {
    /// The eight parameters in the order of [`Gait::to_array`].
    pub const FIELDS: [GaitField; 8] = [
        field(
            "step_length",
            "b_x",
            "m",
            "Step length b_x: forward distance covered in one step; gait changes act from the next foot change",
        ),
        field(
            "step_width",
            "b_y",
            "m",
            "Step width b_y: lateral distance between left and right foot",
        ),
        field(
            "lateral_offset",
            "h_y0",
            "m",
            "Mean lateral COM position h_y0 (eq. 4)",
        ),
        field(
            "lateral_sway",
            "h_y",
            "m",
            "Amplitude h_y of the lateral COM sway (eq. 4)",
        ),
        field(
            "com_height",
            "h_z0",
            "m",
            "Mean COM height h_z0 above the deck (eq. 5)",
        ),
        field(
            "vertical_sway",
            "h_z",
            "m",
            "Amplitude h_z of the vertical COM sway (eq. 5); must stay below gait.com_height",
        ),
        field("peak_speed", "v0", "m/s", "Peak forward speed v0 (eq. 1)"),
        field(
            "speed_dip",
            "h_v",
            "m/s",
            "Dip h_v of the forward speed at mid-step (eq. 1); 0 <= h_v <= v0, which keeps f = (v0 pi - 2 h_v)/b_x > 0 (eq. 2)",
        ),
    ];

    /// The parameters in the order of [`Gait::FIELDS`].
    pub fn to_array(&self) -> [f64; 8] {
        [
            self.step_length,
            self.step_width,
            self.lateral_offset,
            self.lateral_sway,
            self.com_height,
            self.vertical_sway,
            self.peak_speed,
            self.speed_dip,
        ]
    }

    /// The gait from parameters in the order of [`Gait::FIELDS`] (not validated).
    pub fn from_array(values: [f64; 8]) -> Gait {
        let [step_length, step_width, lateral_offset, lateral_sway, com_height, vertical_sway, peak_speed, speed_dip] =
            values;
        Gait {
            step_length,
            step_width,
            lateral_offset,
            lateral_sway,
            com_height,
            vertical_sway,
            peak_speed,
            speed_dip,
        }
    }

    /// Trajectory 1 of section 3 (fast walking).
    pub const PAPER_FAST: Gait = Gait {
        step_length: 0.9,
        step_width: 0.20,
        lateral_offset: 0.0,
        lateral_sway: 0.02,
        com_height: 1.0,
        vertical_sway: 0.020,
        peak_speed: 2.0,
        speed_dip: 0.5,
    };
    /// Trajectory 2 of section 3 (moderate walking); the FMU's start values.
    pub const PAPER_MODERATE: Gait = Gait {
        step_length: 0.7,
        step_width: 0.22,
        lateral_offset: 0.0,
        lateral_sway: 0.03,
        com_height: 1.0,
        vertical_sway: 0.015,
        peak_speed: 1.5,
        speed_dip: 0.4,
    };
    /// Trajectory 3 of section 3 (slow walking).
    pub const PAPER_SLOW: Gait = Gait {
        step_length: 0.5,
        step_width: 0.26,
        lateral_offset: 0.0,
        lateral_sway: 0.04,
        com_height: 1.0,
        vertical_sway: 0.010,
        peak_speed: 1.0,
        speed_dip: 0.3,
    };

    /// The paper's three gaits, fast to slow.
    pub const PAPER_GAITS: [Gait; 3] = [Self::PAPER_FAST, Self::PAPER_MODERATE, Self::PAPER_SLOW];

    /// `f = (v0 pi - 2 h_v) / b_x`, eq. (2) (rad/s): the speed oscillates as
    /// `|sin(f t)|`, so one step lasts `pi / f`.
    pub fn frequency(&self) -> f64 {
        (self.peak_speed * PI - 2.0 * self.speed_dip) / self.step_length
    }

    /// Duration of one step, `T = pi / f` (s).
    pub fn step_period(&self) -> f64 {
        PI / self.frequency()
    }

    /// Refuses anything that is not a gait. Besides finiteness and signs,
    /// `0 <= h_v <= v0` keeps the forward speed `v0 - h_v |sin f t|` of eq. (1)
    /// non-negative (the walker never steps backwards) and implies eq. (2)'s
    /// `f > 0`; `h_z < h_z0` keeps the COM above the deck.
    pub fn validate(&self) -> Result<(), ParamError> {
        // Sign of each field, in the order of FIELDS; the last three are
        // checked with the combinations below.
        type Check = fn(&str, f64, &str) -> Result<(), ParamError>;
        const SIGNS: [Check; 5] = [positive, non_negative, finite, non_negative, positive];
        let values = self.to_array();
        for ((check, field), value) in SIGNS.iter().zip(&Self::FIELDS).zip(values) {
            check(&format!("gait.{}", field.name), value, field.unit)?;
        }
        non_negative("gait.vertical_sway", self.vertical_sway, "m")?;
        if self.vertical_sway >= self.com_height {
            return Err(ParamError::new(
                "gait.vertical_sway",
                self.vertical_sway,
                format!(
                    "[0, gait.com_height = {}) m (the COM must stay above the deck)",
                    self.com_height
                ),
            ));
        }
        positive("gait.peak_speed", self.peak_speed, "m/s")?;
        if !(self.speed_dip.is_finite()
            && self.speed_dip >= 0.0
            && self.speed_dip <= self.peak_speed)
        {
            return Err(ParamError::new(
                "gait.speed_dip",
                self.speed_dip,
                format!(
                    "[0, gait.peak_speed = {}] m/s (eq. 1: the forward speed v0 - h_v |sin f t| must not be negative)",
                    self.peak_speed
                ),
            ));
        }
        let frequency = self.frequency();
        if !(frequency.is_finite() && frequency > 0.0) {
            return Err(ParamError::new(
                "gait.step_length",
                self.step_length,
                "a value giving a finite step frequency f = (v0 pi - 2 h_v) / b_x > 0 (eq. 2)",
            ));
        }
        Ok(())
    }
}

pub(crate) fn finite(name: &str, value: f64, unit: &str) -> Result<(), ParamError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(ParamError::new(name, value, format!("finite ({unit})")))
    }
}

pub(crate) fn positive(name: &str, value: f64, unit: &str) -> Result<(), ParamError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ParamError::new(
            name,
            value,
            format!("finite and > 0 {unit}"),
        ))
    }
}

pub(crate) fn non_negative(name: &str, value: f64, unit: &str) -> Result<(), ParamError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(ParamError::new(
            name,
            value,
            format!("finite and >= 0 {unit}"),
        ))
    }
}

/// Reference COM kinematics at one instant (rigid surface), and the footprint
/// `x_s = (x_r, y_r)` with its time derivatives, eqs. (17) and (19).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Reference {
    /// `x_r`, eqs. (3)-(5).
    pub position: [f64; 3],
    /// `x_r'`.
    pub velocity: [f64; 3],
    /// `x_r''`.
    pub acceleration: [f64; 3],
}

impl Reference {
    /// `x_s`: the footprint of the COM on the deck plane.
    pub fn footprint(&self) -> [f64; 2] {
        [self.position[0], self.position[1]]
    }
    /// `x_s'`, eq. (17).
    pub fn footprint_velocity(&self) -> [f64; 2] {
        [self.velocity[0], self.velocity[1]]
    }
    /// `x_s''`, eq. (19).
    pub fn footprint_acceleration(&self) -> [f64; 2] {
        [self.acceleration[0], self.acceleration[1]]
    }
}

/// The constants of one step's reference motion, computed once per step
/// so that each evaluation costs two `sin_cos`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepMotion {
    start_time: f64,
    start_x: f64,
    peak_speed: f64,
    speed_dip: f64,
    /// `f` of eq. (2).
    frequency: f64,
    /// `h_v / f`.
    dip_over_frequency: f64,
    /// `pi / b_x`.
    wavenumber: f64,
    lateral_offset: f64,
    /// `s_i h_y`.
    signed_lateral_sway: f64,
    com_height: f64,
    vertical_sway: f64,
}

impl StepMotion {
    /// The motion of a step of `gait` starting at `(start_time, start_x)`,
    /// swaying to `side` (`+1` for even steps, `-1` for odd ones).
    pub fn new(gait: &Gait, side: f64, start_time: f64, start_x: f64) -> Self {
        let frequency = gait.frequency();
        Self {
            start_time,
            start_x,
            peak_speed: gait.peak_speed,
            speed_dip: gait.speed_dip,
            frequency,
            dip_over_frequency: gait.speed_dip / frequency,
            wavenumber: PI / gait.step_length,
            lateral_offset: gait.lateral_offset,
            signed_lateral_sway: side * gait.lateral_sway,
            com_height: gait.com_height,
            vertical_sway: gait.vertical_sway,
        }
    }

    /// Reference kinematics at time `t`.
    ///
    /// Eq. (3) within one step: `x_r = x_i + v0 tau - (h_v/f)(1 - cos f tau)`.
    /// Eqs. (4)-(5) are written with the step fraction `xi = (x_r - x_i)/b_x`:
    /// `sin(pi (x_r - x0)/b_x) = s_i sin(pi xi)` and
    /// `cos(2 pi (x_r - x0)/b_x) = cos(2 pi xi)` for a constant gait; this
    /// form keeps the alternation of the sway when the gait changes at a
    /// foot change. Time derivatives follow eqs. (17)-(19).
    pub fn reference(&self, t: f64) -> Reference {
        let tau = t - self.start_time;
        let (sin_theta, cos_theta) = (self.frequency * tau).sin_cos();
        let advance = self.peak_speed * tau - self.dip_over_frequency * (1.0 - cos_theta);
        let xd = self.peak_speed - self.speed_dip * sin_theta;
        let xdd = -self.speed_dip * self.frequency * cos_theta;

        let k = self.wavenumber;
        let (sin_lat, cos_lat) = (k * advance).sin_cos();
        let y = self.lateral_offset + self.signed_lateral_sway * sin_lat;
        let y_x = self.signed_lateral_sway * k * cos_lat;
        let y_xx = -self.signed_lateral_sway * k * k * sin_lat;

        // sin and cos of 2 pi xi from those of pi xi, eq. (5).
        let sin_vert = 2.0 * sin_lat * cos_lat;
        let cos_vert = 1.0 - 2.0 * sin_lat * sin_lat;
        let k2 = 2.0 * k;
        let z = self.com_height - self.vertical_sway * cos_vert;
        let z_x = self.vertical_sway * k2 * sin_vert;
        let z_xx = self.vertical_sway * k2 * k2 * cos_vert;

        Reference {
            position: [self.start_x + advance, y, z],
            velocity: [xd, y_x * xd, z_x * xd],
            acceleration: [xdd, y_xx * xd * xd + y_x * xdd, z_xx * xd * xd + z_x * xdd],
        }
    }
}

/// Third and fourth time derivatives of the reference COM trajectory,
/// continuing eqs. (17)-(19) by the chain rule through `x_r(t)`: the rates
/// with which a co-simulation partner can extrapolate the walker's load.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ReferenceRates {
    /// Third time derivative of `x_r`.
    pub jerk: [f64; 3],
    /// Fourth time derivative of `x_r`.
    pub snap: [f64; 3],
}

impl StepMotion {
    /// Third and fourth time derivatives of `x_r` at time `t` of the step.
    ///
    /// With `a = x_r - x_i` and a shape `g(a)` of eqs. (4)-(5), writing
    /// `a_n` for the n-th time derivative of `a` and `g_n` for the n-th
    /// derivative of `g`:
    /// `g_3(t) = g_3 a_1^3 + 3 g_2 a_1 a_2 + g_1 a_3` and
    /// `g_4(t) = g_4 a_1^4 + 6 g_3 a_1^2 a_2 + g_2 (3 a_2^2 + 4 a_1 a_3) + g_1 a_4`,
    /// where `a_3 = h_v f^2 sin(f tau)` and `a_4 = h_v f^3 cos(f tau)` (eq. 1).
    pub fn reference_rates(&self, t: f64) -> ReferenceRates {
        let tau = t - self.start_time;
        let f = self.frequency;
        let (sin_theta, cos_theta) = (f * tau).sin_cos();
        let advance = self.peak_speed * tau - self.dip_over_frequency * (1.0 - cos_theta);
        let d1 = self.peak_speed - self.speed_dip * sin_theta;
        let d2 = -self.speed_dip * f * cos_theta;
        let d3 = self.speed_dip * f * f * sin_theta;
        let d4 = self.speed_dip * f * f * f * cos_theta;
        let chain = |g: [f64; 4]| {
            let [g1, g2, g3, g4] = g;
            (
                g3 * d1 * d1 * d1 + 3.0 * g2 * d1 * d2 + g1 * d3,
                g4 * d1 * d1 * d1 * d1
                    + 6.0 * g3 * d1 * d1 * d2
                    + g2 * (3.0 * d2 * d2 + 4.0 * d1 * d3)
                    + g1 * d4,
            )
        };
        let k = self.wavenumber;
        let (sin_lat, cos_lat) = (k * advance).sin_cos();
        let s = self.signed_lateral_sway;
        let lateral = chain([
            s * k * cos_lat,
            -s * k * k * sin_lat,
            -s * k * k * k * cos_lat,
            s * k * k * k * k * sin_lat,
        ]);
        let k2 = 2.0 * k;
        let (sin_vert, cos_vert) = (k2 * advance).sin_cos();
        let h = self.vertical_sway;
        let vertical = chain([
            h * k2 * sin_vert,
            h * k2 * k2 * cos_vert,
            -h * k2 * k2 * k2 * sin_vert,
            -h * k2 * k2 * k2 * k2 * cos_vert,
        ]);
        ReferenceRates {
            jerk: [d3, lateral.0, vertical.0],
            snap: [d4, lateral.1, vertical.1],
        }
    }
}

/// Reference kinematics `tau` seconds into a step that starts at forward
/// position `start_x` (see [`StepMotion::reference`]).
pub fn reference_in_step(gait: &Gait, side: f64, start_x: f64, tau: f64) -> Reference {
    StepMotion::new(gait, side, 0.0, start_x).reference(tau)
}

/// Forward distance covered `tau` seconds into a step (eq. 3).
pub fn advance_in_step(gait: &Gait, tau: f64) -> f64 {
    let f = gait.frequency();
    gait.peak_speed * tau - gait.speed_dip / f * (1.0 - (f * tau).cos())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The rates are the derivatives of the acceleration: central
    /// differences of the acceleration and of the jerk agree with them.
    #[test]
    fn rates_are_derivatives_of_the_acceleration() {
        for (n, gait) in Gait::PAPER_GAITS.iter().enumerate() {
            for side in [1.0, -1.0] {
                let motion = StepMotion::new(gait, side, 0.3, 1.7);
                for fraction in [0.05, 0.3, 0.5, 0.77, 0.95] {
                    let t = 0.3 + fraction * gait.step_period();
                    let e = 1e-5;
                    let rates = motion.reference_rates(t);
                    let (before, after) = (motion.reference(t - e), motion.reference(t + e));
                    let (rb, ra) = (motion.reference_rates(t - e), motion.reference_rates(t + e));
                    for c in 0..3 {
                        let jerk = (after.acceleration[c] - before.acceleration[c]) / (2.0 * e);
                        let snap = (ra.jerk[c] - rb.jerk[c]) / (2.0 * e);
                        let scale = 1.0 + rates.jerk[c].abs();
                        assert!(
                            (jerk - rates.jerk[c]).abs() < 1e-6 * scale,
                            "gait {n} c {c}: {jerk} vs {}",
                            rates.jerk[c]
                        );
                        let scale = 1.0 + rates.snap[c].abs();
                        assert!(
                            (snap - rates.snap[c]).abs() < 1e-5 * scale,
                            "gait {n} c {c}: {snap} vs {}",
                            rates.snap[c]
                        );
                    }
                }
            }
        }
    }
}
