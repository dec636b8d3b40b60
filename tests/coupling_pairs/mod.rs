//! How a pedestrian FMU and a deck FMU are wired, output to input: the
//! coupling interface of docs/coupling.md, for the tests that couple them.

/// HsiPedestrian output -> HsiDeck input of walker port `port`.
#[allow(dead_code)]
pub fn walker_to_deck(port: usize) -> Vec<(String, String)> {
    let w = format!("walker[{port}]");
    let mut pairs: Vec<(String, String)> = [
        ("contact.mass", "mass"),
        ("next_step.time", "next_step.time"),
        ("next_step.mass", "next_step.mass"),
    ]
    .iter()
    .map(|(from, to)| (from.to_string(), format!("{w}.{to}")))
    .collect();
    for c in ["x", "y", "z"] {
        for (from, to) in [
            ("contact.rigid_force", "force"),
            ("contact.rigid_force_rate", "force_rate"),
            ("next_step.rigid_force", "next_step.force"),
            ("next_step.rigid_force_rate", "next_step.force_rate"),
        ] {
            pairs.push((format!("{from}.{c}"), format!("{w}.{to}.{c}")));
        }
    }
    for c in ["x", "y"] {
        for name in ["footprint", "footprint_velocity", "footprint_acceleration"] {
            pairs.push((format!("{name}.{c}"), format!("{w}.{name}.{c}")));
        }
        pairs.push((format!("contact.point.{c}"), format!("{w}.point.{c}")));
        pairs.push((
            format!("next_step.point.{c}"),
            format!("{w}.next_step.point.{c}"),
        ));
    }
    pairs
}

/// HsiDeck output of walker port `port` -> HsiPedestrian input.
#[allow(dead_code)]
pub fn deck_to_walker(port: usize) -> Vec<(String, String)> {
    let mut pairs = Vec::new();
    for kind in ["displacement", "velocity", "acceleration"] {
        for c in ["x", "y", "z"] {
            pairs.push((
                format!("walker[{port}].surface.{kind}.{c}"),
                format!("deck.{kind}.{c}"),
            ));
        }
    }
    pairs
}
