//! Packages the shared library of the lag model as its `.fmu`:
//! `package-lag LIBRARY OUT.fmu`.

use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<_> = std::env::args_os().skip(1).collect();
    let [library, out] = &args[..] else {
        eprintln!("usage: package-lag LIBRARY OUT.fmu");
        return ExitCode::from(2);
    };
    let kind = &minimal_fmu::LAG;
    match hsi_walker::fmi::package::write_fmu_for(kind, library.as_ref(), out.as_ref()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("package-lag: {e}");
            ExitCode::FAILURE
        }
    }
}
