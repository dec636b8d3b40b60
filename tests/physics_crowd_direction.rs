//! Walkers heading -x (MODEL.md, "Walking towards -x"): the mirror image
//! of a +x walker under the half turn `(x, y) -> (L - x, -y)`. Checked
//! against the +x twin on a deck that the half turn maps onto itself
//! (the paper's beam and its higher half-sines, whose modes change sign by
//! `(-1)^(j+1)` vertically and `(-1)^j` laterally and in torsion), and on a
//! deck that it does not, against a +x walker on the mirrored deck built
//! here from the mirrored table.

use hsi_walker::physics::half_sines::half_sine_deck;
use hsi_walker::physics::multi_deck::MultiWalkerDeck;
use hsi_walker::physics::{
    AxisShape, BeamDeck, Direction, Gait, ModalDeck, ModalProperties, Outputs, SolverOptions,
    TabulatedShapes, WalkerSetup,
};
use std::f64::consts::PI;
use std::sync::Arc;

const OPTIONS: SolverOptions = SolverOptions { tolerance: 1e-10 };

/// A gait off the centre line, so that the mirror moves it to the other side.
const OFF_CENTRE: Gait = Gait {
    lateral_offset: 0.3,
    ..Gait::PAPER_MODERATE
};

fn setup(direction: Direction, interaction: bool, start: f64, time: f64) -> WalkerSetup {
    WalkerSetup {
        start_position: start,
        start_time: time,
        interaction,
        direction,
        ..WalkerSetup::default()
    }
}

/// One walker on `deck` as a crowd of one; `dense` takes the `n x n` solve
/// instead of the push-through form.
fn single(deck: ModalDeck, gait: Gait, setup: WalkerSetup, dense: bool) -> MultiWalkerDeck {
    let mut d = MultiWalkerDeck::with_walkers(deck, &[(gait, 90.0, setup)], 0, OPTIONS).unwrap();
    d.engine_mut().set_push_through(!dense);
    d
}

/// The outputs of both runs every 37 ms over `duration` seconds.
fn side_by_side(
    a: &mut MultiWalkerDeck,
    b: &mut MultiWalkerDeck,
    duration: f64,
) -> Vec<(Outputs, Outputs)> {
    (1..=(duration / 0.037) as usize)
        .map(|k| {
            let t = k as f64 * 0.037;
            a.advance_to(t).unwrap();
            b.advance_to(t).unwrap();
            (a.walker_outputs(0), b.walker_outputs(0))
        })
        .collect()
}

/// Largest `|mirrored(a) - b|` of the modal state, relative to its peak,
/// and of the contact force, COM and stance foot, relative to theirs;
/// `signs[k]` is how mode `k` maps under the half turn.
fn mirror_deviations(pairs: &[(Outputs, Outputs)], signs: &[f64], length: f64) -> [f64; 4] {
    let mut worst = [0.0f64; 4];
    let mut peak = [0.0f64; 4];
    let mut note = |i: usize, a: f64, b: f64| {
        worst[i] = worst[i].max((a - b).abs());
        peak[i] = peak[i].max(b.abs());
    };
    for (mirrored, twin) in pairs {
        assert_eq!(mirrored.on_deck, twin.on_deck);
        assert_eq!(mirrored.step_index, twin.step_index);
        for (k, &sign) in signs.iter().enumerate() {
            note(0, mirrored.eta[k], sign * twin.eta[k]);
            note(0, mirrored.eta_dot[k], sign * twin.eta_dot[k]);
            note(0, mirrored.eta_ddot[k], sign * twin.eta_ddot[k]);
        }
        for (c, turn) in [-1.0, -1.0, 1.0].into_iter().enumerate() {
            note(1, mirrored.contact_force[c], turn * twin.contact_force[c]);
            note(2, mirrored.com_velocity[c], turn * twin.com_velocity[c]);
            let acceleration = turn * twin.com_acceleration[c];
            note(2, mirrored.com_acceleration[c], acceleration);
        }
        note(3, mirrored.com_position[0], length - twin.com_position[0]);
        note(3, mirrored.com_position[1], -twin.com_position[1]);
        note(3, mirrored.com_position[2], twin.com_position[2]);
        note(3, mirrored.contact_point[0], length - twin.contact_point[0]);
        note(3, mirrored.contact_point[1], -twin.contact_point[1]);
    }
    std::array::from_fn(|i| worst[i] / peak[i])
}

/// How closely a walker and its mirrored twin agree. To rounding, unless
/// rounding can change the steps, after which they agree to the
/// integrator's tolerance: without the interaction the foot changes are
/// jumps inside steps chosen by the error control, whose estimates the two
/// runs round differently; and two deck tables' splines differ in rounding,
/// which at a support's slope jump is enough for other steps.
fn allowed(interaction: bool, supported: bool) -> f64 {
    if !interaction || supported {
        20.0 * OPTIONS.tolerance
    } else {
        1e-12
    }
}

/// `(-1)^(j+1)` for the vertical mode of order `j`, `(-1)^j` for the
/// lateral and torsional ones, in the half-sine decks' order of modes.
fn half_sine_signs(modes: usize) -> Vec<f64> {
    (0..modes)
        .map(|i| {
            let (family, order) = (i % 3, (i / 3 + 1) as i32);
            if family == 0 {
                (-1.0f64).powi(order + 1)
            } else {
                (-1.0f64).powi(order)
            }
        })
        .collect()
}

#[test]
fn a_walker_heading_minus_x_mirrors_its_twin_on_the_papers_beam() {
    let beam = BeamDeck::PAPER;
    for interaction in [true, false] {
        for (modes, dense) in [(3, false), (3, true), (6, true)] {
            let deck = || half_sine_deck(&beam, modes).unwrap();
            let mut mirrored = single(
                deck(),
                OFF_CENTRE,
                setup(Direction::NegativeX, interaction, -0.4, 0.3),
                dense,
            );
            let mut twin = single(
                deck(),
                OFF_CENTRE,
                setup(Direction::PositiveX, interaction, -0.4, 0.3),
                dense,
            );
            let pairs = side_by_side(&mut mirrored, &mut twin, 45.0);
            let worst = mirror_deviations(&pairs, &half_sine_signs(modes), beam.length);
            eprintln!("interaction {interaction}, {modes} modes, dense {dense}: {worst:?}");
            for (i, what) in ["modes", "force", "COM rates", "points"].iter().enumerate() {
                assert!(worst[i] < allowed(interaction, false), "{what}: {worst:?}");
            }
            assert!(pairs.iter().any(|(a, _)| a.on_deck));
        }
    }
}

#[test]
fn the_first_foot_of_a_walker_heading_minus_x_is_on_its_own_side() {
    let beam = BeamDeck::PAPER;
    let gait = Gait {
        lateral_offset: 0.1,
        ..Gait::PAPER_FAST
    };
    let mut d = single(
        beam.build().unwrap(),
        gait,
        setup(Direction::NegativeX, true, 0.0, 0.0),
        false,
    );
    d.advance_to(0.01).unwrap();
    let out = d.walker_outputs(0);
    // MODEL.md: at deck y = -h_y0, the first foot at y = -(h_y0 + b_y / 2).
    let expected = [
        beam.length - 0.5 * gait.step_length,
        -(gait.lateral_offset + 0.5 * gait.step_width),
    ];
    assert!((out.contact_point[0] - expected[0]).abs() < 1e-12);
    assert!((out.contact_point[1] - expected[1]).abs() < 1e-15);
    assert!(out.on_deck && out.walking);
    // Heading -x: the COM moves towards -x and sways first to deck -y.
    assert!(out.com_velocity[0] < -1.0, "{:?}", out.com_velocity);
    assert!(out.com_velocity[1] < 0.0, "{:?}", out.com_velocity);
    assert!((out.com_position[1] + gait.lateral_offset).abs() < 0.05);
}

/// A deck the half turn does not map onto itself: two spans (10 to 22 m
/// and 22 to 40 m) with shapes of no symmetry in any DOF.
fn lopsided_dofs(x: f64) -> [[f64; 6]; 2] {
    let xi = (x - 10.0) / 30.0;
    let hump = (PI * xi).sin();
    let tilt = 1.0 + 0.6 * xi;
    [
        [
            0.002 * hump * xi,
            0.05 * hump * (1.0 - xi),
            hump * tilt,
            0.2 * hump * xi * xi,
            0.01 * hump,
            0.01 * hump * tilt,
        ],
        [
            -0.001 * hump,
            0.8 * (2.0 * PI * xi).sin().abs() * tilt,
            0.1 * hump * (1.0 - xi),
            -0.4 * hump * tilt,
            0.0,
            0.05 * (PI * xi * xi).sin(),
        ],
    ]
}

/// The table of [`lopsided_dofs`] at `stations`, or of its half turn about
/// the deck centre (25 m): DOF `(u0, theta) -> (R u0, R theta)` at
/// `50 - x`, `R = diag(-1, -1, 1)`; with or without the interior support.
fn lopsided_deck(mirror: bool, supported: bool) -> ModalDeck {
    let stations: Vec<f64> = (0..=60).map(|i| 10.0 + 0.5 * i as f64).collect();
    let half_turn = [-1.0, -1.0, 1.0, -1.0, -1.0, 1.0];
    let modes: Vec<AxisShape> = (0..2)
        .map(|k| AxisShape {
            dofs: std::array::from_fn(|d| {
                stations
                    .iter()
                    .map(|&x| {
                        if mirror {
                            half_turn[d] * lopsided_dofs(50.0 - x)[k][d]
                        } else {
                            lopsided_dofs(x)[k][d]
                        }
                    })
                    .collect()
            }),
        })
        .collect();
    let support = if mirror { 28.0 } else { 22.0 };
    let supports = if supported { vec![support] } else { vec![] };
    let shapes = TabulatedShapes::new(&stations, 3.0, &supports, &modes).unwrap();
    let properties = vec![
        ModalProperties {
            frequency_hz: 1.9,
            damping_ratio: 0.01,
            modal_mass: 9000.0,
        },
        ModalProperties {
            frequency_hz: 0.9,
            damping_ratio: 0.007,
            modal_mass: 12000.0,
        },
    ];
    ModalDeck::new(Arc::new(shapes), properties).unwrap()
}

#[test]
fn a_walker_heading_minus_x_equals_a_plus_x_walker_on_the_mirrored_deck() {
    for (interaction, dense, supported) in [
        (true, false, false),
        (true, true, false),
        (false, false, false),
        (true, false, true),
        (false, true, true),
    ] {
        {
            let start = 9.0;
            let mut mirrored = single(
                lopsided_deck(false, supported),
                OFF_CENTRE,
                setup(Direction::NegativeX, interaction, start, 0.2),
                dense,
            );
            let mut twin = single(
                lopsided_deck(true, supported),
                OFF_CENTRE,
                setup(Direction::PositiveX, interaction, start, 0.2),
                dense,
            );
            let pairs = side_by_side(&mut mirrored, &mut twin, 25.0);
            // The two decks have the same modes: eta is the same, not mirrored.
            let worst = mirror_deviations(&pairs, &[1.0, 1.0], 50.0);
            eprintln!("interaction {interaction}, dense {dense}, support {supported}: {worst:?}");
            for (i, what) in ["modes", "force", "COM rates", "points"].iter().enumerate() {
                assert!(
                    worst[i] < allowed(interaction, supported),
                    "{what}: {worst:?}"
                );
            }
            assert!(pairs.iter().any(|(a, _)| a.on_deck));
            assert!(pairs.iter().any(|(a, _)| !a.on_deck && a.walking));
        }
    }
}

#[test]
fn a_walker_on_an_external_deck_heads_plus_x() {
    use hsi_walker::physics::external::ExternalWalker;
    let refused = ExternalWalker::new(
        setup(Direction::NegativeX, true, 0.0, 0.0),
        Gait::PAPER_FAST,
        80.0,
    )
    .unwrap_err();
    assert_eq!(refused.name, "walker.direction");
}

#[test]
fn a_walker_heading_minus_x_on_a_support_sees_the_span_ahead() {
    use hsi_walker::physics::gait::Reference;
    use hsi_walker::physics::heading::WalkerFrame;
    let deck = lopsided_deck(false, true);
    let frame = WalkerFrame::new(Direction::NegativeX, deck.shapes());
    let at = |x: f64| {
        frame.reference(Reference {
            position: [x, 0.2, 1.0],
            velocity: [1.5, 0.1, 0.0],
            acceleration: [-0.3, 0.2, 0.5],
        })
    };
    // Own x 28 is the support at deck x 22: taken just left of it, where
    // the walker is heading; elsewhere the plain half turn.
    let on_support = at(28.0);
    assert!(on_support.position[0] < 22.0);
    assert_eq!(
        on_support.position[0],
        f64::from_bits(22.0f64.to_bits() - 1)
    );
    assert_eq!(at(27.0).position, [23.0, -0.2, 1.0]);
    assert_eq!(at(27.0).velocity, [-1.5, -0.1, 0.0]);
    assert_eq!(at(27.0).acceleration, [0.3, -0.2, 0.5]);
    // The deck's ends are not moved: on the deck at both.
    assert_eq!(at(10.0).position[0], 40.0);
    assert_eq!(at(40.0).position[0], 10.0);
}
