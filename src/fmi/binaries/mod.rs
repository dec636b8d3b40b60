//! Checks of the shared libraries an `.fmu` carries: that a file is a shared
//! library of the platform its `binaries/<platform>/` folder names, and that
//! it exports every FMI 2.0 function a co-simulation importer may call.
//!
//! The three formats are read by small parsers of their own (ELF dynamic
//! symbol table, PE export directory, Mach-O symbol table): the checks need
//! a list of exported names and nothing else a general object-file crate
//! would bring.

mod bytes;
pub mod elf;
pub mod macho;
pub mod pe;

use std::fmt;
use std::path::{Path, PathBuf};

/// The functions of `fmi2Functions.h` common to both interface types.
pub const FMI2_COMMON: [&str; 25] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
];

/// The co-simulation functions of `fmi2Functions.h`.
pub const FMI2_CO_SIMULATION: [&str; 9] = [
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

/// Every function a co-simulation FMU must export.
pub fn required_functions() -> impl Iterator<Item = &'static str> {
    FMI2_COMMON.into_iter().chain(FMI2_CO_SIMULATION)
}

/// The FMI 2.0 platforms whose libraries can be checked.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Platform {
    Linux64,
    Win64,
    Darwin64,
}

impl Platform {
    pub const ALL: [Platform; 3] = [Platform::Linux64, Platform::Win64, Platform::Darwin64];

    /// The platform of a `binaries/<folder>/` name.
    pub fn from_folder(folder: &str) -> Option<Platform> {
        Platform::ALL.into_iter().find(|p| p.folder() == folder)
    }

    /// The folder under `binaries/`.
    pub fn folder(self) -> &'static str {
        match self {
            Platform::Linux64 => "linux64",
            Platform::Win64 => "win64",
            Platform::Darwin64 => "darwin64",
        }
    }

    /// The file extension FMI 2.0 prescribes, with the dot.
    pub fn extension(self) -> &'static str {
        match self {
            Platform::Linux64 => ".so",
            Platform::Win64 => ".dll",
            Platform::Darwin64 => ".dylib",
        }
    }

    /// What a library of this platform is, for messages.
    pub fn library_kind(self) -> &'static str {
        match self {
            Platform::Linux64 => "an x86-64 ELF shared object",
            Platform::Win64 => "an x86-64 PE DLL",
            Platform::Darwin64 => "an x86-64 or arm64 Mach-O dylib",
        }
    }

    /// Path of the library of the model `identifier` inside the archive.
    pub fn entry(self, identifier: &str) -> String {
        format!(
            "binaries/{}/{identifier}{}",
            self.folder(),
            self.extension()
        )
    }

    /// The names a library of this platform exports, or why it is not one.
    pub fn exported_names(self, bytes: &[u8]) -> Result<Vec<String>, String> {
        match self {
            Platform::Linux64 => elf::exported_names(bytes),
            Platform::Win64 => pe::exported_names(bytes),
            Platform::Darwin64 => macho::exported_names(bytes),
        }
    }
}

/// Why a library was refused.
#[derive(Clone, Debug, PartialEq)]
pub enum Problem {
    /// The file could not be read.
    Unreadable(String),
    /// Not a shared library of the platform; the reason says what is wrong.
    NotALibrary(String),
    /// A library of the platform lacking these FMI functions.
    MissingFunctions(Vec<&'static str>),
}

/// A refused library: the file, its platform and what is wrong.
#[derive(Clone, Debug, PartialEq)]
pub struct BinaryError {
    pub file: PathBuf,
    pub platform: Platform,
    pub problem: Problem,
}

impl fmt::Display for BinaryError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (file, folder) = (self.file.display(), self.platform.folder());
        match &self.problem {
            Problem::Unreadable(e) => write!(f, "cannot read {file}: {e}"),
            Problem::NotALibrary(reason) => write!(
                f,
                "{file} is not a shared library for {folder} ({}): {reason}",
                self.platform.library_kind()
            ),
            Problem::MissingFunctions(missing) => write!(
                f,
                "{file} does not export the FMI 2.0 co-simulation functions {}",
                missing.join(", ")
            ),
        }
    }
}

impl std::error::Error for BinaryError {}

/// Checks `bytes` as a library for `platform`: a shared library of that
/// platform exporting every function of [`required_functions`].
pub fn check(platform: Platform, bytes: &[u8]) -> Result<(), Problem> {
    let names = platform
        .exported_names(bytes)
        .map_err(Problem::NotALibrary)?;
    let missing: Vec<&'static str> = required_functions()
        .filter(|f| !names.iter().any(|n| n == f))
        .collect();
    if missing.is_empty() {
        Ok(())
    } else {
        Err(Problem::MissingFunctions(missing))
    }
}

/// Reads and checks the library at `file` for `platform`; returns its bytes.
pub fn read_checked(platform: Platform, file: &Path) -> Result<Vec<u8>, BinaryError> {
    let refuse = |problem| BinaryError {
        file: file.to_owned(),
        platform,
        problem,
    };
    let bytes = std::fs::read(file).map_err(|e| refuse(Problem::Unreadable(e.to_string())))?;
    check(platform, &bytes).map_err(refuse)?;
    Ok(bytes)
}

/// A library built elsewhere, from `--binary PLATFORM=PATH`.
#[derive(Clone, Debug, PartialEq)]
pub struct Added {
    pub platform: Platform,
    pub file: PathBuf,
}

impl Added {
    /// Parses `PLATFORM=PATH`, e.g. `win64=target/release/hsi_walker.dll`.
    pub fn parse(text: &str) -> Result<Added, String> {
        let folders = Platform::ALL.map(Platform::folder).join(", ");
        let Some((folder, file)) = text.split_once('=').filter(|(_, f)| !f.is_empty()) else {
            return Err(format!(
                "--binary {text}: expected PLATFORM=PATH with PLATFORM one of {folders}"
            ));
        };
        let platform = Platform::from_folder(folder)
            .ok_or_else(|| format!("--binary {text}: no platform {folder}; known: {folders}"))?;
        Ok(Added {
            platform,
            file: PathBuf::from(file),
        })
    }
}

/// Checks `library`, the library built here, for this host's platform, and
/// returns the archive entries of the `added` libraries for the model
/// `identifier`, each checked. Refuses two libraries for one platform.
pub fn checked_entries(
    identifier: &str,
    library: &Path,
    added: &[Added],
) -> Result<Vec<(String, Vec<u8>)>, String> {
    let own = Platform::from_folder(crate::fmi::package::platform_folder());
    if let Some(platform) = own {
        read_checked(platform, library).map_err(|e| e.to_string())?;
    }
    let mut entries: Vec<(String, Vec<u8>)> = Vec::new();
    for (i, a) in added.iter().enumerate() {
        if Some(a.platform) == own || added[..i].iter().any(|b| b.platform == a.platform) {
            return Err(format!(
                "{}: the FMU already has a library for {}",
                a.file.display(),
                a.platform.folder()
            ));
        }
        let bytes = read_checked(a.platform, &a.file).map_err(|e| e.to_string())?;
        entries.push((a.platform.entry(identifier), bytes));
    }
    Ok(entries)
}
