//! Mach-O (darwin64): a dylib's external defined symbols from its symbol
//! table (`LC_SYMTAB`), for x86-64 and arm64 files and universal files
//! holding them.

use super::bytes::Bytes;

const MH_MAGIC_64: u32 = 0xfeed_facf;
const FAT_MAGIC: u32 = 0xcafe_babe;
const FAT_MAGIC_64: u32 = 0xcafe_babf;
const CPU_X86_64: u32 = 0x0100_0007;
const CPU_ARM64: u32 = 0x0100_000c;
const MH_DYLIB: u32 = 6;
const LC_SYMTAB: u32 = 2;
const N_STAB: u8 = 0xe0;
const N_PEXT: u8 = 0x10;
const N_TYPE: u8 = 0x0e;
const N_SECT: u8 = 0x0e;
const N_EXT: u8 = 0x01;

/// Names (without the leading underscore of C symbols) that the dylib
/// exports; in a universal file, those every x86-64 or arm64 slice exports.
pub fn exported_names(data: &[u8]) -> Result<Vec<String>, String> {
    let magic = Bytes::big(data).u32(0, "Mach-O header")?;
    if magic != FAT_MAGIC && magic != FAT_MAGIC_64 {
        return thin(data);
    }
    let b = Bytes::big(data);
    let wide = magic == FAT_MAGIC_64;
    let entry = if wide { 32 } else { 20 };
    let mut common: Option<Vec<String>> = None;
    for i in 0..u64::from(b.u32(4, "universal header")?) {
        let at = 8 + entry * i;
        let cpu = b.u32(at, "universal architecture")?;
        if cpu != CPU_X86_64 && cpu != CPU_ARM64 {
            continue;
        }
        let (offset, size) = if wide {
            (b.u64(at + 8, "slice")?, b.u64(at + 16, "slice")?)
        } else {
            (
                u64::from(b.u32(at + 8, "slice")?),
                u64::from(b.u32(at + 12, "slice")?),
            )
        };
        let names = thin(b.slice(offset, size, "universal slice")?)?;
        common = Some(match common {
            None => names,
            Some(old) => old.into_iter().filter(|n| names.contains(n)).collect(),
        });
    }
    common.ok_or_else(|| "a universal file without an x86-64 or arm64 slice".into())
}

/// One 64-bit little-endian Mach-O file.
fn thin(data: &[u8]) -> Result<Vec<String>, String> {
    let b = Bytes::little(data);
    if b.u32(0, "Mach-O header")? != MH_MAGIC_64 {
        return Err("no 64-bit Mach-O header (magic 0xfeedfacf)".into());
    }
    let cpu = b.u32(4, "CPU type")?;
    if cpu != CPU_X86_64 && cpu != CPU_ARM64 {
        return Err(format!("CPU type {cpu:#x} is neither x86-64 nor arm64"));
    }
    let kind = b.u32(12, "file type")?;
    if kind != MH_DYLIB {
        return Err(format!("file type {kind} is not a dylib (6)"));
    }
    let mut at = 32;
    for _ in 0..b.u32(16, "load command count")? {
        let command = b.u32(at, "load command")?;
        let size = b.u32(at + 4, "load command")?;
        if size < 8 {
            return Err(format!("load command at byte {at} of {size} bytes"));
        }
        if command == LC_SYMTAB {
            return symbols(b, at);
        }
        at += u64::from(size);
    }
    Err("no symbol table (LC_SYMTAB)".into())
}

fn symbols(b: Bytes, command: u64) -> Result<Vec<String>, String> {
    let offset = u64::from(b.u32(command + 8, "LC_SYMTAB")?);
    let count = u64::from(b.u32(command + 12, "LC_SYMTAB")?);
    let strings = u64::from(b.u32(command + 16, "LC_SYMTAB")?);
    let strings_size = u64::from(b.u32(command + 20, "LC_SYMTAB")?);
    b.slice(offset, 16 * count, "symbol table")?;
    b.slice(strings, strings_size, "string table")?;
    let mut names = Vec::new();
    for i in 0..count {
        let at = offset + 16 * i;
        let kind = b.u8(at + 4, "symbol")?;
        let exported = kind & N_STAB == 0
            && kind & N_PEXT == 0
            && kind & N_TYPE == N_SECT
            && kind & N_EXT != 0;
        if exported {
            let name = u64::from(b.u32(at, "symbol")?);
            if name >= strings_size {
                return Err(format!("symbol name {name} lies outside the string table"));
            }
            let name = b.c_str(strings + name, "symbol name")?;
            names.push(name.strip_prefix('_').unwrap_or(name).to_owned());
        }
    }
    Ok(names)
}
