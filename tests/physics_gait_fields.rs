//! The gait's field table is the one the walker FMU describes its gait
//! inputs with: same names, units and descriptions, in the same order.

use hsi_walker::fmi::models::walker::VARIABLES;
use hsi_walker::physics::Gait;

#[test]
fn gait_fields_match_the_walker_variables() {
    let rows: Vec<_> = VARIABLES
        .iter()
        .filter(|v| v.name.starts_with("gait."))
        .collect();
    assert_eq!(rows.len(), Gait::FIELDS.len());
    for (row, field) in rows.iter().zip(&Gait::FIELDS) {
        assert_eq!(row.name, format!("gait.{}", field.name));
        assert_eq!(row.unit, Some(field.unit), "{}", row.name);
        assert_eq!(row.description, field.description, "{}", row.name);
    }
    let gait = Gait::PAPER_SLOW;
    assert_eq!(Gait::from_array(gait.to_array()), gait);
    assert_eq!(gait.to_array()[0], gait.step_length);
    assert_eq!(gait.to_array()[7], gait.speed_dip);
}
