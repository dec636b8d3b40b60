//! Passes `fmi2-exports.map` to the linker of the shared library (cdylib
//! only: the test binaries link the rlib and keep their own symbols), so that
//! the `.so` exports the FMI functions and nothing else.
//!
//! rustc writes its own version script for a cdylib, listing every
//! `#[no_mangle]` function of every crate linked in. zig's linker driver
//! (used by `cargo zigbuild`, which `./build-fmu` runs) keeps the last
//! `--version-script` it is given, so ours replaces rustc's. GNU ld refuses a
//! second anonymous version script, so with other linkers the script is not
//! passed and rustc's list stands.

use std::path::Path;

fn main() {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("fmi2-exports.map");
    println!("cargo:rerun-if-changed={}", script.display());
    println!("cargo:rerun-if-env-changed=RUSTC_LINKER");
    let elf = std::env::var("CARGO_CFG_TARGET_OBJECT_FORMAT").map_or_else(
        |_| std::env::var("CARGO_CFG_TARGET_OS").is_ok_and(|os| os == "linux"),
        |format| format == "elf",
    );
    if elf && linker_is_zig() {
        println!(
            "cargo:rustc-cdylib-link-arg=-Wl,--version-script={}",
            script.display()
        );
    }
}

/// Whether cargo links through zig: cargo-zigbuild sets the target's linker
/// to its `zigcc-<target>.sh` wrapper, which cargo hands on as RUSTC_LINKER.
fn linker_is_zig() -> bool {
    std::env::var_os("RUSTC_LINKER")
        .and_then(|linker| {
            Path::new(&linker)
                .file_name()
                .map(|name| name.to_string_lossy().starts_with("zigcc"))
        })
        .unwrap_or(false)
}
