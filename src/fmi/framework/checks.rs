//! The checks every set and get goes through, whatever the model: the
//! value reference and its type, whether the variable may be set now, a
//! value against its own range, and the integrator tolerance.

use super::variable::{Causality, ValueType, Variable};

/// When a set happens: before the end of initialization (parameters and
/// inputs can be set; the physics is rebuilt) or between communication
/// steps (only inputs; the running physics is told).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    Configuring,
    Stepping,
}

/// Looks up `vr` in `variables` and checks its type.
pub fn lookup(variables: &[Variable], vr: u32, expected: ValueType) -> Result<&Variable, String> {
    let var = variables.get(vr as usize).ok_or_else(|| {
        format!(
            "unknown value reference {vr} (this FMU has value references 0 to {})",
            variables.len().saturating_sub(1)
        )
    })?;
    if var.value_type != expected {
        return Err(format!(
            "value reference {vr} is {}, {} variable, not {}",
            var.name,
            var.value_type.with_article(),
            expected.xml_name()
        ));
    }
    Ok(var)
}

/// Checks that `var` may be set in `phase`.
pub fn check_settable(var: &Variable, phase: Phase) -> Result<(), String> {
    match (var.causality, phase) {
        (Causality::Output, _) => Err(format!(
            "{} (value reference {}) is an output and cannot be set",
            var.name, var.vr
        )),
        (Causality::Parameter, Phase::Stepping) => Err(format!(
            "{} (value reference {}) is a fixed parameter: it can be set only before \
             fmi2ExitInitializationMode (call fmi2Reset to change it)",
            var.name, var.vr
        )),
        _ => Ok(()),
    }
}

/// Checks a Real value against its variable's own range.
pub fn check_range(var: &Variable, value: f64) -> Result<(), String> {
    if var.range.contains(value) {
        return Ok(());
    }
    let unit = var.unit.filter(|u| *u != "1").unwrap_or("");
    Err(format!(
        "{} = {value} is out of range: valid is {} {unit}",
        var.name,
        var.range.describe()
    )
    .trim_end()
    .to_owned())
}

/// Checks an integrator tolerance: finite and in (0, 1).
pub fn check_tolerance(tolerance: f64) -> Result<(), String> {
    if tolerance.is_finite() && tolerance > 0.0 && tolerance < 1.0 {
        Ok(())
    } else {
        Err(format!(
            "tolerance = {tolerance} is out of range: valid is a finite relative tolerance > 0 and < 1"
        ))
    }
}

/// `name = value, ...` of a set call, for messages.
pub fn listing(variables: &[Variable], vrs: &[u32], values: &[f64]) -> String {
    vrs.iter()
        .zip(values)
        .filter_map(|(&vr, value)| {
            variables
                .get(vr as usize)
                .map(|v| format!("{} = {value}", v.name))
        })
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi::models::walker;

    #[test]
    fn range_messages() {
        let mass = walker::by_name("walker.mass").unwrap();
        let e = check_range(mass, -1.0).unwrap_err();
        assert_eq!(
            e,
            "walker.mass = -1 is out of range: valid is finite and >= 0 kg"
        );
        let zeta = walker::by_name("deck.damping_ratio[2]").unwrap();
        let e = check_range(zeta, f64::NAN).unwrap_err();
        assert!(e.contains("NaN") && e.ends_with(">= 0 and < 1"), "{e}");
        assert!(check_range(zeta, 0.02).is_ok());
    }

    #[test]
    fn tolerance_checks() {
        assert!(check_tolerance(1e-6).is_ok());
        for bad in [0.0, -1e-6, 1.0, f64::NAN, f64::INFINITY] {
            assert!(check_tolerance(bad).is_err(), "{bad}");
        }
    }
}
