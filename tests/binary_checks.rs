//! The checks of libraries built elsewhere (`package-fmu --binary`): files
//! made here by hand (a PE DLL, thin and universal Mach-O dylibs) and the
//! library cargo built for this test run, damaged in the ways a wrong file
//! is wrong.

use hsi_walker::fmi::binaries::{self, Added, Platform, Problem};
use hsi_walker::fmi::package;
use std::io::Read;
use std::path::PathBuf;
use std::process::Command;

mod fmi_names;
use fmi_names::CO_SIMULATION;

fn without(name: &str) -> Vec<&'static str> {
    CO_SIMULATION.into_iter().filter(|n| *n != name).collect()
}

fn put(buffer: &mut Vec<u8>, at: usize, bytes: &[u8]) {
    if buffer.len() < at + bytes.len() {
        buffer.resize(at + bytes.len(), 0);
    }
    buffer[at..at + bytes.len()].copy_from_slice(bytes);
}

/// A minimal x86-64 PE32+ DLL: headers and one `.edata` section holding the
/// export directory with `names` (sorted, as the loader's binary search
/// expects).
fn pe_dll(names: &[&str], machine: u16, characteristics: u16) -> Vec<u8> {
    let mut names: Vec<&str> = names.to_vec();
    names.sort();
    let n = names.len() as u32;
    let (rva, raw) = (0x1000u32, 0x200usize);
    // Export directory (40 bytes), function RVAs, name RVAs, ordinals, strings.
    let functions = 40;
    let name_table = functions + 4 * n;
    let ordinals = name_table + 4 * n;
    let mut strings = ordinals + 2 * n;
    let mut edata = vec![0u8; strings as usize];
    let dll_name = strings;
    edata.extend_from_slice(b"hsi_walker.dll\0");
    strings = edata.len() as u32;
    put(&mut edata, 12, &(rva + dll_name).to_le_bytes());
    put(&mut edata, 16, &1u32.to_le_bytes());
    put(&mut edata, 20, &n.to_le_bytes());
    put(&mut edata, 24, &n.to_le_bytes());
    put(&mut edata, 28, &(rva + functions).to_le_bytes());
    put(&mut edata, 32, &(rva + name_table).to_le_bytes());
    put(&mut edata, 36, &(rva + ordinals).to_le_bytes());
    for (i, name) in names.iter().enumerate() {
        let i = i as u32;
        put(
            &mut edata,
            (functions + 4 * i) as usize,
            &(0x2000 + 16 * i).to_le_bytes(),
        );
        put(
            &mut edata,
            (name_table + 4 * i) as usize,
            &(rva + strings).to_le_bytes(),
        );
        put(
            &mut edata,
            (ordinals + 2 * i) as usize,
            &(i as u16).to_le_bytes(),
        );
        edata.extend_from_slice(name.as_bytes());
        edata.push(0);
        strings = edata.len() as u32;
    }
    let mut file = vec![0u8; raw];
    put(&mut file, 0, b"MZ");
    put(&mut file, 0x3c, &0x40u32.to_le_bytes());
    put(&mut file, 0x40, b"PE\0\0");
    let coff = 0x44;
    put(&mut file, coff, &machine.to_le_bytes());
    put(&mut file, coff + 2, &1u16.to_le_bytes());
    put(&mut file, coff + 16, &240u16.to_le_bytes());
    put(&mut file, coff + 18, &characteristics.to_le_bytes());
    let optional = coff + 20;
    put(&mut file, optional, &0x20bu16.to_le_bytes());
    put(&mut file, optional + 32, &0x1000u32.to_le_bytes()); // section alignment
    put(&mut file, optional + 36, &0x200u32.to_le_bytes()); // file alignment
    put(&mut file, optional + 56, &0x3000u32.to_le_bytes()); // size of image
    put(&mut file, optional + 60, &(raw as u32).to_le_bytes()); // size of headers
    put(&mut file, optional + 68, &3u16.to_le_bytes()); // console subsystem
    put(&mut file, optional + 108, &16u32.to_le_bytes());
    put(&mut file, optional + 112, &rva.to_le_bytes());
    put(
        &mut file,
        optional + 116,
        &(edata.len() as u32).to_le_bytes(),
    );
    let section = optional + 240;
    put(&mut file, section, b".edata\0\0");
    put(&mut file, section + 8, &(edata.len() as u32).to_le_bytes());
    put(&mut file, section + 12, &rva.to_le_bytes());
    put(&mut file, section + 16, &(edata.len() as u32).to_le_bytes());
    put(&mut file, section + 20, &(raw as u32).to_le_bytes());
    put(&mut file, section + 36, &0x4000_0040u32.to_le_bytes());
    file.extend_from_slice(&edata);
    file
}

const CPU_X86_64: u32 = 0x0100_0007;
const CPU_ARM64: u32 = 0x0100_000c;

/// A minimal 64-bit Mach-O of `file_type` (6: dylib) with one LC_SYMTAB:
/// `names` as external defined symbols (with the C underscore), plus a
/// local and an undefined symbol that are not exports.
fn macho(names: &[&str], cpu: u32, file_type: u32) -> Vec<u8> {
    let mut symbols: Vec<(String, u8)> = names.iter().map(|n| (format!("_{n}"), 0x0f)).collect();
    symbols.push(("_fmi2Hidden".to_owned(), 0x0e));
    symbols.push(("_malloc".to_owned(), 0x01));
    let symbol_offset = 32 + 24;
    let string_offset = symbol_offset + 16 * symbols.len();
    let mut strings = vec![0u8];
    let mut file = vec![0u8; string_offset];
    put(&mut file, 0, &0xfeed_facfu32.to_le_bytes());
    put(&mut file, 4, &cpu.to_le_bytes());
    put(
        &mut file,
        8,
        &(if cpu == CPU_X86_64 { 3u32 } else { 0 }).to_le_bytes(),
    );
    put(&mut file, 12, &file_type.to_le_bytes());
    put(&mut file, 16, &1u32.to_le_bytes());
    put(&mut file, 20, &24u32.to_le_bytes());
    for (i, (name, kind)) in symbols.iter().enumerate() {
        let at = symbol_offset + 16 * i;
        put(&mut file, at, &(strings.len() as u32).to_le_bytes());
        put(&mut file, at + 4, &[*kind, u8::from(*kind != 0x01)]);
        put(&mut file, at + 8, &(0x1000 + 16 * i as u64).to_le_bytes());
        strings.extend_from_slice(name.as_bytes());
        strings.push(0);
    }
    let command = [
        2u32,
        24,
        symbol_offset as u32,
        symbols.len() as u32,
        string_offset as u32,
        strings.len() as u32,
    ];
    for (i, word) in command.iter().enumerate() {
        put(&mut file, 32 + 4 * i, &word.to_le_bytes());
    }
    file.extend_from_slice(&strings);
    file
}

/// A universal (fat) file of `slices`, each aligned to 4 KiB.
fn universal(slices: &[(u32, Vec<u8>)]) -> Vec<u8> {
    let mut file = Vec::new();
    put(&mut file, 0, &0xcafe_babeu32.to_be_bytes());
    put(&mut file, 4, &(slices.len() as u32).to_be_bytes());
    for (i, (cpu, bytes)) in slices.iter().enumerate() {
        let offset = 0x1000 * (i + 1);
        let entry = 8 + 20 * i;
        for (k, word) in [*cpu, 0, offset as u32, bytes.len() as u32, 12]
            .iter()
            .enumerate()
        {
            put(&mut file, entry + 4 * k, &word.to_be_bytes());
        }
        put(&mut file, offset, bytes);
    }
    file
}

/// The library cargo built for this test run (the crate is a cdylib too).
fn built_library() -> Vec<u8> {
    let exe = std::env::current_exe().unwrap();
    let library = exe.parent().unwrap().join(package::cdylib_file_name());
    std::fs::read(&library).unwrap_or_else(|e| panic!("{}: {e}", library.display()))
}

fn replace_all(bytes: &mut [u8], from: &[u8], to: &[u8]) -> usize {
    let mut count = 0;
    let mut i = 0;
    while i + from.len() <= bytes.len() {
        if &bytes[i..i + from.len()] == from {
            bytes[i..i + to.len()].copy_from_slice(to);
            count += 1;
        }
        i += 1;
    }
    count
}

fn not_a_library(platform: Platform, bytes: &[u8]) -> String {
    match binaries::check(platform, bytes) {
        Err(Problem::NotALibrary(reason)) => reason,
        other => panic!("{platform:?}: {other:?}"),
    }
}

#[test]
fn hand_made_pe_and_mach_o_libraries_with_the_fmi_functions_pass() {
    assert_eq!(
        binaries::check(Platform::Win64, &pe_dll(&CO_SIMULATION, 0x8664, 0x2022)),
        Ok(())
    );
    let mut names = Platform::Win64
        .exported_names(&pe_dll(&CO_SIMULATION, 0x8664, 0x2022))
        .unwrap();
    names.sort();
    let mut expected: Vec<String> = CO_SIMULATION.iter().map(|s| s.to_string()).collect();
    expected.sort();
    assert_eq!(names, expected);
    for cpu in [CPU_X86_64, CPU_ARM64] {
        let dylib = macho(&CO_SIMULATION, cpu, 6);
        assert_eq!(binaries::check(Platform::Darwin64, &dylib), Ok(()));
        let mut names = Platform::Darwin64.exported_names(&dylib).unwrap();
        names.sort();
        assert_eq!(
            names, expected,
            "the local and undefined symbols are not exports"
        );
    }
    let both = universal(&[
        (CPU_X86_64, macho(&CO_SIMULATION, CPU_X86_64, 6)),
        (CPU_ARM64, macho(&CO_SIMULATION, CPU_ARM64, 6)),
    ]);
    assert_eq!(binaries::check(Platform::Darwin64, &both), Ok(()));
    assert_eq!(binaries::check(Platform::Linux64, &built_library()), Ok(()));
}

#[test]
fn a_library_lacking_an_fmi_function_is_refused_with_the_missing_names() {
    let missing = |p: Platform, bytes: &[u8]| binaries::check(p, bytes);
    assert_eq!(
        missing(
            Platform::Win64,
            &pe_dll(&without("fmi2DoStep"), 0x8664, 0x2022)
        ),
        Err(Problem::MissingFunctions(vec!["fmi2DoStep"]))
    );
    assert_eq!(
        missing(
            Platform::Darwin64,
            &macho(&without("fmi2GetReal"), CPU_ARM64, 6)
        ),
        Err(Problem::MissingFunctions(vec!["fmi2GetReal"]))
    );
    // A universal file is as good as its worst slice.
    let mixed = universal(&[
        (CPU_X86_64, macho(&CO_SIMULATION, CPU_X86_64, 6)),
        (CPU_ARM64, macho(&without("fmi2Terminate"), CPU_ARM64, 6)),
    ]);
    assert_eq!(
        missing(Platform::Darwin64, &mixed),
        Err(Problem::MissingFunctions(vec!["fmi2Terminate"]))
    );
    // The real library with fmi2DoStep renamed in its string tables.
    let mut elf = built_library();
    assert!(replace_all(&mut elf, b"fmi2DoStep\0", b"fmi2DoStop\0") >= 1);
    assert_eq!(
        missing(Platform::Linux64, &elf),
        Err(Problem::MissingFunctions(vec!["fmi2DoStep"]))
    );
    assert_eq!(
        missing(Platform::Win64, &pe_dll(&[], 0x8664, 0x2022)),
        Err(Problem::MissingFunctions(CO_SIMULATION.to_vec()))
    );
}

#[test]
fn files_that_are_not_libraries_of_their_platform_are_refused_with_the_reason() {
    let elf = built_library();
    let truncated = &elf[..elf.len() / 2];
    assert!(not_a_library(Platform::Linux64, truncated).contains("truncated"));
    assert!(not_a_library(Platform::Linux64, &elf[..40]).contains("truncated"));
    let mut arm = elf.clone();
    arm[18..20].copy_from_slice(&183u16.to_le_bytes());
    assert!(not_a_library(Platform::Linux64, &arm).contains("not x86-64"));
    let mut executable = elf.clone();
    executable[16..18].copy_from_slice(&2u16.to_le_bytes());
    assert!(not_a_library(Platform::Linux64, &executable).contains("not a shared object"));

    let text = b"hsi_walker.dll: not really a library\n";
    for platform in Platform::ALL {
        not_a_library(platform, text);
        not_a_library(platform, b"");
    }
    assert!(not_a_library(Platform::Win64, text).contains("MZ"));
    assert!(not_a_library(Platform::Win64, &elf).contains("MZ"));
    assert!(not_a_library(Platform::Darwin64, &elf).contains("Mach-O"));
    let pe = pe_dll(&CO_SIMULATION, 0x8664, 0x2022);
    assert!(not_a_library(Platform::Linux64, &pe).contains("ELF"));
    assert!(
        not_a_library(Platform::Win64, &pe_dll(&CO_SIMULATION, 0x14c, 0x2022)).contains("0x14c")
    );
    assert!(
        not_a_library(Platform::Win64, &pe_dll(&CO_SIMULATION, 0x8664, 0x0022))
            .contains("not a DLL")
    );
    assert!(not_a_library(Platform::Win64, &pe[..pe.len() - 20]).contains("truncated"));
    let executable = macho(&CO_SIMULATION, CPU_X86_64, 2);
    assert!(not_a_library(Platform::Darwin64, &executable).contains("not a dylib"));
    let powerpc = macho(&CO_SIMULATION, 0x0100_0012, 6);
    assert!(not_a_library(Platform::Darwin64, &powerpc).contains("neither x86-64 nor arm64"));
    let dylib = macho(&CO_SIMULATION, CPU_ARM64, 6);
    assert!(not_a_library(Platform::Darwin64, &dylib[..dylib.len() - 8]).contains("truncated"));
}

#[test]
fn binary_options_name_a_known_platform_and_a_path() {
    assert_eq!(
        Added::parse("win64=build/hsi_walker.dll"),
        Ok(Added {
            platform: Platform::Win64,
            file: PathBuf::from("build/hsi_walker.dll")
        })
    );
    for bad in ["win64", "win64=", "win32=x.dll", "=x.dll"] {
        let e = Added::parse(bad).unwrap_err();
        assert!(e.contains(bad) && e.contains("darwin64"), "{e}");
    }
}

/// `package-fmu --binary` end to end: the libraries land under their
/// platform folders, and a wrong file stops the packaging with a message
/// naming it.
#[test]
fn package_fmu_adds_checked_libraries_and_refuses_wrong_ones() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("binary-checks");
    std::fs::create_dir_all(&dir).unwrap();
    let library = dir.join(package::cdylib_file_name());
    std::fs::write(&library, built_library()).unwrap();
    let dll = dir.join("hsi_walker.dll");
    std::fs::write(&dll, pe_dll(&CO_SIMULATION, 0x8664, 0x2022)).unwrap();
    let dylib = dir.join("libhsi_walker.dylib");
    std::fs::write(
        &dylib,
        universal(&[(CPU_ARM64, macho(&CO_SIMULATION, CPU_ARM64, 6))]),
    )
    .unwrap();
    let text = dir.join("notes.dll");
    std::fs::write(&text, "not a library").unwrap();
    let lacking = dir.join("lacking.dll");
    std::fs::write(&lacking, pe_dll(&without("fmi2DoStep"), 0x8664, 0x2022)).unwrap();

    let package = |out: &str, binaries: &[(&str, &PathBuf)]| {
        let mut command = Command::new(env!("CARGO_BIN_EXE_package-fmu"));
        command
            .arg("--model")
            .arg("HsiDeck")
            .arg("--lib")
            .arg(&library);
        command.arg("--out").arg(dir.join(out));
        for (platform, path) in binaries {
            command
                .arg("--binary")
                .arg(format!("{platform}={}", path.display()));
        }
        command.output().unwrap()
    };
    let output = package("Multi.fmu", &[("win64", &dll), ("darwin64", &dylib)]);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let archive =
        zip::ZipArchive::new(std::fs::File::open(dir.join("Multi.fmu")).unwrap()).unwrap();
    let names: Vec<&str> = archive.file_names().collect();
    for entry in [
        "binaries/linux64/HsiDeck.so",
        "binaries/win64/HsiDeck.dll",
        "binaries/darwin64/HsiDeck.dylib",
    ] {
        assert!(names.contains(&entry), "{entry}: {names:?}");
    }
    let mut archive = archive;
    let mut stored = Vec::new();
    archive
        .by_name("binaries/win64/HsiDeck.dll")
        .unwrap()
        .read_to_end(&mut stored)
        .unwrap();
    assert_eq!(stored, std::fs::read(&dll).unwrap());

    for (binaries, says) in [
        (vec![("win64", &text)], "is not a shared library for win64"),
        (
            vec![("win64", &lacking)],
            "does not export the FMI 2.0 co-simulation functions fmi2DoStep",
        ),
        (
            vec![("darwin64", &dll)],
            "is not a shared library for darwin64",
        ),
        (
            vec![("linux64", &library)],
            "already has a library for linux64",
        ),
        (
            vec![("win64", &dll), ("win64", &dll)],
            "already has a library for win64",
        ),
    ] {
        let output = package("Refused.fmu", &binaries);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(!output.status.success(), "{binaries:?}");
        assert!(stderr.contains(says), "{stderr}");
        assert!(
            stderr.contains(&binaries.last().unwrap().1.display().to_string()),
            "{stderr}"
        );
        assert!(!dir.join("Refused.fmu").exists());
    }
}
