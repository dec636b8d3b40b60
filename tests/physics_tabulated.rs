//! Tabulated mode shapes against shapes known in closed form: the paper's
//! beam (eq. 15) sampled at stations, a two-span shape with a slope jump at
//! its interior support, a whole crossing on the sampled beam, and the
//! refusal of malformed tables.

mod common;

use common::*;
use hsi_walker::physics::tabulated::{DOF_NAMES, MIN_STATIONS_PER_SPAN};
use hsi_walker::physics::{
    AxisShape, BeamDeck, Gait, ModalDeck, ModeSample, ModeShapes, ShapeTableError, Simulation,
    SolverOptions, TabulatedShapes, WalkerSetup,
};
use nalgebra::{Matrix2, Matrix3x2, Vector3};
use std::f64::consts::PI;
use std::sync::Arc;

const L: f64 = 50.0;
const W: f64 = 4.0;

fn beam() -> hsi_walker::physics::deck::BeamShapes {
    hsi_walker::physics::deck::BeamShapes {
        length: L,
        width: W,
    }
}

/// `count + 1` evenly spaced stations on `[start, end]`.
fn even_stations(start: f64, end: f64, count: usize) -> Vec<f64> {
    (0..=count)
        .map(|i| start + (end - start) * i as f64 / count as f64)
        .collect()
}

/// Largest differences of two sets of shapes over a set of points: of the
/// values, the slopes `d/dx`, the curvatures `d^2/dx^2`, and the remaining
/// derivatives (those in `y`: rotations and their slopes).
fn worst_differences(
    a: &dyn ModeShapes,
    b: &dyn ModeShapes,
    points: impl IntoIterator<Item = (f64, f64)>,
) -> [f64; 4] {
    let n = b.mode_count();
    assert_eq!(a.mode_count(), n);
    let (mut sa, mut sb) = (
        vec![ModeSample::default(); n],
        vec![ModeSample::default(); n],
    );
    let mut worst = [0.0f64; 4];
    for (x, y) in points {
        a.evaluate(x, y, &mut sa);
        b.evaluate(x, y, &mut sb);
        for (p, q) in sa.iter().zip(&sb) {
            let gradient = p.gradient - q.gradient;
            worst[0] = worst[0].max((p.value - q.value).amax());
            worst[1] = worst[1].max(gradient.column(0).amax());
            worst[3] = worst[3].max(gradient.column(1).amax());
            for c in 0..3 {
                let hessian = p.hessian[c] - q.hessian[c];
                worst[2] = worst[2].max(hessian[(0, 0)].abs());
                worst[3] = worst[3].max(hessian[(0, 1)].abs().max(hessian[(1, 0)].abs()));
                worst[3] = worst[3].max(hessian[(1, 1)].abs());
            }
        }
    }
    worst
}

/// Points between stations (no spacing used here divides the offsets
/// evenly) on the deck, across its width, including near both ends.
fn off_station_points(start: f64, end: f64) -> Vec<(f64, f64)> {
    let count = 1999;
    let mut points = Vec::new();
    for j in 0..count {
        let x = start + (end - start) * (j as f64 + 0.2957) / count as f64;
        for y in [-0.5 * W, -1.3, 0.0, 0.77, 0.5 * W] {
            points.push((x, y));
        }
    }
    points
}

#[test]
fn sampled_beam_converges_at_the_splines_orders() {
    let exact = beam();
    let divisions = [25, 50, 100, 200, 400];
    let points = off_station_points(0.0, L);
    let errors: Vec<[f64; 4]> = divisions
        .iter()
        .map(|&n| {
            let table = TabulatedShapes::sample(&exact, &even_stations(0.0, L, n), W, &[]).unwrap();
            worst_differences(&table, &exact, points.iter().copied())
        })
        .collect();
    let orders: Vec<[f64; 4]> = (0..divisions.len())
        .map(|k| {
            std::array::from_fn(|c| match k {
                0 => f64::NAN,
                _ => (errors[k - 1][c] / errors[k][c]).log2(),
            })
        })
        .collect();
    eprintln!("spacing  value     order  d/dx      order  d2/dx2    order  d/dy etc. order");
    for (k, n) in divisions.iter().enumerate() {
        let (e, o) = (errors[k], orders[k]);
        eprintln!(
            "L/{n:<5} {:9.3e} {:5.2}  {:9.3e} {:5.2}  {:9.3e} {:5.2}  {:9.3e} {:5.2}",
            e[0], o[0], e[1], o[1], e[2], o[2], e[3], o[3]
        );
    }
    // Never slower than the expected orders; at them (within 0.25) from
    // L/100 to L/400, once the tables are in the asymptotic range (from
    // L/25 to L/100 the slopes still converge faster than h^3).
    let expected = [4.0, 3.0, 2.0, 3.0];
    for (k, n) in divisions.iter().enumerate().skip(1) {
        for c in 0..4 {
            let order = orders[k][c];
            assert!(
                order > expected[c] - 0.25,
                "L/{n}: quantity {c} converges at {order}, slower than {}",
                expected[c]
            );
            assert!(
                k < 3 || order < expected[c] + 0.25,
                "L/{n}: quantity {c} converges at {order} instead of {}",
                expected[c]
            );
        }
    }
    // Relative to the shapes' scales (1, pi/L, (pi/L)^2, times W/2 for torsion).
    let k = PI / L;
    let last = errors[divisions.len() - 1];
    assert!(last[0] < 1e-10, "value error {:e} at L/400", last[0]);
    assert!(last[1] < 1e-8 * k, "slope error {:e} at L/400", last[1]);
    assert!(
        last[2] < 1e-5 * k * k,
        "curvature error {:e} at L/400",
        last[2]
    );
    assert!(
        last[3] < 1e-8 * k,
        "y-derivative error {:e} at L/400",
        last[3]
    );
}

#[test]
fn shapes_vanish_off_the_deck_which_ends_at_the_first_and_last_station() {
    let exact = beam();
    let table = TabulatedShapes::sample(&exact, &even_stations(0.0, L, 50), W, &[]).unwrap();
    assert_eq!(table.kinks_along_x(), vec![0.0, L]);
    assert_eq!(table.extent(), (0.0, L));
    assert_eq!(table.width(), W);
    let mut samples = vec![ModeSample::default(); 3];
    for (x, y) in [
        (-1e-9, 0.0),
        (-3.0, 1.0),
        (L + 1e-9, 0.0),
        (L + 7.0, -1.0),
        (25.0, 0.5 * W + 1e-9),
        (25.0, -0.5 * W - 1e-9),
        (10.0, 9.0),
        (f64::NAN, 0.0),
    ] {
        samples.fill(ModeSample {
            value: Vector3::repeat(1.0),
            gradient: Matrix3x2::repeat(1.0),
            hessian: [Matrix2::repeat(1.0); 3],
        });
        table.evaluate(x, y, &mut samples);
        assert!(
            samples.iter().all(|s| *s == ModeSample::default()),
            "not zero at ({x}, {y}): {samples:?}"
        );
    }
    for i in -8..=208 {
        for j in -12..=12 {
            let (x, y) = (i as f64 * 0.25, j as f64 * 0.2);
            assert_eq!(table.contains(x, y), exact.contains(x, y), "({x}, {y})");
        }
    }
    // A deck that does not start at x = 0.
    let shifted = TabulatedShapes::sample(&exact, &even_stations(10.0, 40.0, 30), W, &[]).unwrap();
    assert_eq!(shifted.kinks_along_x(), vec![10.0, 40.0]);
    assert!(!shifted.contains(9.99, 0.0) && shifted.contains(10.0, 0.0));
    assert!(shifted.contains(40.0, 2.0) && !shifted.contains(40.01, 0.0));
}

/// Two spans over a pier at `x = L/2`: vertical `|sin(2 pi x / L)|`, a
/// torsion `theta_x = |sin|` and an axial-twist `theta_z = sin(2 pi x / L)`
/// (smooth, but still split at the pier).
#[derive(Debug)]
struct TwoSpan;

impl TwoSpan {
    const K: f64 = 2.0 * PI / L;

    /// `(s, s', s'')` of `|sin(K x)|`.
    fn folded_sine(x: f64) -> [f64; 3] {
        let sign = if x < 0.5 * L { 1.0 } else { -1.0 };
        let (sin, cos) = (Self::K * x).sin_cos();
        let k = Self::K;
        [sign * sin, sign * k * cos, -sign * k * k * sin]
    }
}

impl ModeShapes for TwoSpan {
    fn mode_count(&self) -> usize {
        2
    }

    fn evaluate(&self, x: f64, y: f64, out: &mut [ModeSample]) {
        if !self.contains(x, y) {
            out.fill(ModeSample::default());
            return;
        }
        let [s, s1, s2] = Self::folded_sine(x);
        let k = Self::K;
        let (sin, cos) = (k * x).sin_cos();
        let [t, t1, t2] = [sin, k * cos, -k * k * sin];
        let zero = Matrix2::zeros();
        // Mode 1: u0_z = s, theta_x = s: phi_z = (1 + y) s.
        out[0] = ModeSample {
            value: Vector3::new(0.0, 0.0, (1.0 + y) * s),
            gradient: Matrix3x2::new(0.0, 0.0, 0.0, 0.0, (1.0 + y) * s1, s),
            hessian: [zero, zero, Matrix2::new((1.0 + y) * s2, s1, s1, 0.0)],
        };
        // Mode 2: u0_y = s, theta_z = t: phi_x = -y t, phi_y = s.
        out[1] = ModeSample {
            value: Vector3::new(-y * t, s, 0.0),
            gradient: Matrix3x2::new(-y * t1, -t, s1, 0.0, 0.0, 0.0),
            hessian: [
                Matrix2::new(-y * t2, -t1, -t1, 0.0),
                Matrix2::new(s2, 0.0, 0.0, 0.0),
                zero,
            ],
        };
    }

    fn kinks_along_x(&self) -> Vec<f64> {
        vec![0.0, 0.5 * L, L]
    }

    fn contains(&self, x: f64, y: f64) -> bool {
        (0.0..=L).contains(&x) && y.abs() <= 0.5 * W
    }
}

#[test]
fn an_interior_support_splits_the_spline_and_keeps_the_slope_jump() {
    let exact = TwoSpan;
    let stations = even_stations(0.0, L, 100);
    let table = TabulatedShapes::sample(&exact, &stations, W, &[0.5 * L]).unwrap();
    assert_eq!(table.kinks_along_x(), vec![0.0, 0.5 * L, L]);
    assert_eq!(table.supports(), &[0.5 * L]);

    let k = TwoSpan::K;
    let points = off_station_points(0.0, L);
    let [value, slope, curvature, across] =
        worst_differences(&table, &exact, points.iter().copied());
    eprintln!(
        "two spans at L/100: value {value:e}, d/dx {slope:e}, d2/dx2 {curvature:e}, d/dy {across:e}"
    );
    // Spline accuracy at h = 0.5 m: (5/384) h^4 |f''''| and its derivatives, times 1 + W/2.
    assert!(value < 3e-7, "value error {value:e}");
    assert!(slope < 1e-5 * k, "slope error {slope:e}");
    assert!(curvature < 3e-3 * k * k, "curvature error {curvature:e}");
    assert!(across < 1e-5 * k, "y-derivative error {across:e}");

    // One spline across the pier smears the kink over the stations near it.
    let unsplit = TabulatedShapes::sample(&exact, &stations, W, &[]).unwrap();
    let [smeared, ..] = worst_differences(&unsplit, &exact, points.iter().copied());
    assert!(smeared > 1e3 * value, "without the support: {smeared:e}");

    // The slope of u0_z jumps from -K to +K at the pier.
    let mut left = vec![ModeSample::default(); 2];
    let mut right = vec![ModeSample::default(); 2];
    table.evaluate(0.5 * L - 1e-9, 0.0, &mut left);
    table.evaluate(0.5 * L, 0.0, &mut right);
    let (before, after) = (left[0].gradient[(2, 0)], right[0].gradient[(2, 0)]);
    assert!(
        (before + k).abs() < 1e-5 * k,
        "slope before the pier {before}"
    );
    assert!((after - k).abs() < 1e-5 * k, "slope after the pier {after}");
    assert!(left[0].value.z.abs() < 1e-9 && right[0].value.z.abs() < 1e-12);
    // The lateral mode's twist theta_z = sin is smooth: no jump in its slope.
    let (twist_before, twist_after) = (-left[1].gradient[(0, 1)], -right[1].gradient[(0, 1)]);
    assert!(twist_before.abs() < 1e-9 && twist_after.abs() < 1e-12);
}

/// The paper's modal properties on `shapes`.
fn paper_deck_with(shapes: Arc<dyn ModeShapes>) -> ModalDeck {
    let modes = BeamDeck::PAPER.build().unwrap().modes().to_vec();
    ModalDeck::new(shapes, modes).unwrap()
}

fn crossing(deck: ModalDeck, gait: Gait, dt: f64, count: usize) -> Vec<[f64; 3]> {
    let mut sim = Simulation::new(
        deck,
        WalkerSetup {
            interaction: true,
            ..WalkerSetup::default()
        },
        gait,
        100.0,
        SolverOptions { tolerance: 1e-11 },
    )
    .unwrap();
    run_on_grid(&mut sim, dt, count)
        .iter()
        .map(|(_, o)| [o.eta[0], o.eta[1], o.eta[2]])
        .collect()
}

#[test]
fn a_crossing_of_the_sampled_beam_matches_the_analytic_beam() {
    let gait = Gait::PAPER_FAST;
    let dt = 0.05;
    let count = ((crossing_time(&gait) + 2.0) / dt) as usize;
    let reference = crossing(BeamDeck::PAPER.build().unwrap(), gait, dt, count);
    let mut deviations = Vec::new();
    for spacing in [2.0, 1.0, 0.5] {
        let stations = even_stations(0.0, L, (L / spacing) as usize);
        let table = TabulatedShapes::sample(&beam(), &stations, W, &[]).unwrap();
        let run = crossing(paper_deck_with(Arc::new(table)), gait, dt, count);
        let worst: [f64; 3] = std::array::from_fn(|mode| {
            let a: Vec<f64> = run.iter().map(|e| e[mode]).collect();
            let b: Vec<f64> = reference.iter().map(|e| e[mode]).collect();
            relative_deviation(&a, &b)
        });
        eprintln!(
            "spacing {spacing} m: largest eta deviation / peak = {:.3e}, {:.3e}, {:.3e}",
            worst[0], worst[1], worst[2]
        );
        deviations.push(worst.iter().copied().fold(0.0, f64::max));
    }
    assert!(
        deviations[2] <= 1e-5,
        "0.5 m spacing: eta off by {:e} of its peak",
        deviations[2]
    );
    assert!(
        deviations[0] > deviations[2],
        "finer stations must not do worse: {deviations:?}"
    );
}

fn table(stations: &[f64], width: f64, supports: &[f64], modes: &[AxisShape]) -> ShapeTableError {
    TabulatedShapes::new(stations, width, supports, modes).expect_err("table must be refused")
}

fn flat_mode(count: usize) -> AxisShape {
    AxisShape {
        dofs: std::array::from_fn(|d| vec![d as f64; count]),
    }
}

#[test]
fn malformed_tables_are_refused_with_their_specific_error() {
    let stations = even_stations(0.0, 7.0, 7); // x_i = i
    let good = [flat_mode(8), flat_mode(8)];
    assert!(TabulatedShapes::new(&stations, W, &[4.0], &good).is_ok());
    assert_eq!(MIN_STATIONS_PER_SPAN, 4);

    let mut cases: Vec<(ShapeTableError, ShapeTableError, &[&str])> = Vec::new();
    for width in [0.0, -1.0, f64::INFINITY] {
        cases.push((
            table(&stations, width, &[], &good),
            ShapeTableError::Width { value: width },
            &["deck.width", "> 0"],
        ));
    }
    cases.push((
        table(&stations, W, &[], &[]),
        ShapeTableError::NoModes,
        &["at least one mode"],
    ));
    let mut repeated = stations.clone();
    repeated[3] = 2.0;
    cases.push((
        table(&repeated, W, &[], &good),
        ShapeTableError::NotIncreasing {
            index: 3,
            value: 2.0,
            previous: 2.0,
        },
        &["x_3 = 2", "x_2 = 2", "strictly greater"],
    ));
    let mut decreasing = stations.clone();
    decreasing[5] = 1.5;
    cases.push((
        table(&decreasing, W, &[], &good),
        ShapeTableError::NotIncreasing {
            index: 5,
            value: 1.5,
            previous: 4.0,
        },
        &["x_5 = 1.5", "x_4 = 4"],
    ));
    let mut infinite = stations.clone();
    infinite[6] = f64::INFINITY;
    cases.push((
        table(&infinite, W, &[], &good),
        ShapeTableError::NonFiniteStation {
            index: 6,
            value: f64::INFINITY,
        },
        &["x_6 = inf", "finite"],
    ));
    cases.push((
        table(&stations[..3], W, &[], &[flat_mode(3)]),
        ShapeTableError::TooFewStations {
            span: 1,
            first: 0,
            count: 3,
        },
        &["span 1", "3 stations", "at least 4"],
    ));
    cases.push((
        table(&stations, W, &[5.0], &good),
        ShapeTableError::TooFewStations {
            span: 2,
            first: 5,
            count: 3,
        },
        &["span 2", "x_5", "3 stations"],
    ));
    cases.push((
        table(&stations, W, &[3.0, 2.0], &good),
        ShapeTableError::TooFewStations {
            span: 1,
            first: 0,
            count: 3,
        },
        &["span 1", "x_0"],
    ));
    for (support, nearest) in [(3.4, 3), (3.6, 4), (0.0, 0), (7.0, 7), (9.0, 7)] {
        cases.push((
            table(&stations, W, &[support], &good),
            ShapeTableError::SupportNotAtStation {
                value: support,
                nearest,
                nearest_value: nearest as f64,
            },
            &["support", "interior station"],
        ));
    }
    let mut short = good.clone();
    short[1].dofs[3].pop();
    cases.push((
        table(&stations, W, &[], &short),
        ShapeTableError::WrongLength {
            mode: 2,
            dof: 3,
            found: 7,
            expected: 8,
        },
        &["mode 2 theta_x", "7 values", "expected 8"],
    ));
    for value in [f64::NAN, f64::NEG_INFINITY] {
        let mut bad = good.clone();
        bad[0].dofs[2][4] = value;
        cases.push((
            table(&stations, W, &[], &bad),
            ShapeTableError::NonFiniteValue {
                mode: 1,
                dof: 2,
                index: 4,
                value,
            },
            &["mode 1 u0_z", "x_4", "finite"],
        ));
    }

    for (got, want, words) in &cases {
        let text = got.to_string();
        // NaN != NaN: compare the messages as well as the variants.
        assert_eq!(text, want.to_string());
        if !matches!(want, ShapeTableError::NonFiniteValue { value, .. } if value.is_nan()) {
            assert_eq!(got, want);
        }
        for word in words.iter() {
            assert!(text.contains(word), "{text:?} lacks {word:?}");
        }
    }
    // A NaN support is refused, naming the value.
    let nan = table(&stations, W, &[f64::NAN], &good);
    assert!(nan.to_string().contains("support at x = NaN"), "{nan}");
    assert_eq!(DOF_NAMES[3], "theta_x");
}

/// A shape curved at the deck ends (as over a pier or at a clamped
/// abutment): the not-a-knot spline assumes nothing there and keeps its
/// orders (zero end curvature, natural ends, would leave values at `h^2`
/// and curvatures not converging near the ends).
#[test]
fn end_curvature_is_not_assumed() {
    let k = 1.3 * PI / L;
    let shape = |x: f64| [(k * x).cos(), -k * (k * x).sin(), -k * k * (k * x).cos()];
    let errors: Vec<[f64; 3]> = [50, 100, 200]
        .iter()
        .map(|&n| {
            let stations = even_stations(0.0, L, n);
            let mut mode = AxisShape {
                dofs: std::array::from_fn(|_| vec![0.0; n + 1]),
            };
            mode.dofs[2] = stations.iter().map(|&x| shape(x)[0]).collect();
            let table = TabulatedShapes::new(&stations, W, &[], &[mode]).unwrap();
            let mut sample = [ModeSample::default()];
            let mut worst = [0.0f64; 3];
            for (x, _) in off_station_points(0.0, L) {
                table.evaluate(x, 0.0, &mut sample);
                let got = [
                    sample[0].value.z,
                    sample[0].gradient[(2, 0)],
                    sample[0].hessian[2][(0, 0)],
                ];
                for c in 0..3 {
                    worst[c] = worst[c].max((got[c] - shape(x)[c]).abs());
                }
            }
            worst
        })
        .collect();
    for (n, e) in [50, 100, 200].iter().zip(&errors) {
        eprintln!(
            "curved ends, L/{n}: value {:.3e}, d/dx {:.3e}, d2/dx2 {:.3e}",
            e[0], e[1], e[2]
        );
    }
    for pair in errors.windows(2) {
        for (c, expected) in [4.0, 3.0, 2.0].into_iter().enumerate() {
            let order = (pair[0][c] / pair[1][c]).log2();
            assert!(
                order > expected - 0.25,
                "derivative {c} converges at {order}, slower than {expected}"
            );
        }
    }
}
