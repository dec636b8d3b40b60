//! The README's variable table is the one the variable table generates, and
//! the README names the quick-start commands that exist.

use hsi_walker::fmi::models::walker::readme_with_variables;
use std::path::Path;

fn readme() -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md")).unwrap()
}

#[test]
fn readme_variable_table_is_current() {
    let text = readme();
    let refreshed =
        readme_with_variables(&text).expect("README.md lacks the variable-table markers");
    assert!(
        refreshed == text,
        "README.md's variable table is stale: run `cargo run --bin package-fmu -- --readme README.md`"
    );
}

#[test]
fn readme_quick_start_commands_exist() {
    let text = readme();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for command in ["examples/paper/run", "tests/run", "build-fmu"] {
        assert!(
            text.contains(command),
            "README.md does not mention {command}"
        );
        assert!(root.join(command).is_file(), "{command} is missing");
    }
}
