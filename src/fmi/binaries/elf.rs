//! ELF (linux64): an x86-64 shared object's dynamic symbol table and the
//! symbol versions it needs from other libraries (`.gnu.version_r`), read
//! through the section headers.

use super::bytes::Bytes;

const ET_DYN: u16 = 3;
const EM_X86_64: u16 = 62;
const SHT_DYNSYM: u32 = 11;
const SHT_GNU_VERNEED: u32 = 0x6fff_fffe;

/// One section header: type, file offset, size, linked section, info.
struct Section {
    kind: u32,
    offset: u64,
    size: u64,
    link: u32,
    info: u32,
}

/// The section headers of an x86-64 little-endian ELF shared object.
fn sections(b: Bytes) -> Result<Vec<Section>, String> {
    if b.data.get(..4) != Some(b"\x7fELF".as_slice()) {
        return Err("no ELF header (the file does not start with \\x7fELF)".into());
    }
    if b.u8(4, "ELF class")? != 2 || b.u8(5, "ELF byte order")? != 1 {
        return Err("not a 64-bit little-endian ELF file".into());
    }
    let kind = b.u16(16, "ELF type")?;
    if kind != ET_DYN {
        return Err(format!("ELF type {kind} is not a shared object (3)"));
    }
    let machine = b.u16(18, "ELF machine")?;
    if machine != EM_X86_64 {
        return Err(format!("ELF machine {machine} is not x86-64 (62)"));
    }
    let offset = b.u64(0x28, "section header offset")?;
    let size = u64::from(b.u16(0x3a, "section header size")?);
    let count = u64::from(b.u16(0x3c, "section header count")?);
    if size < 64 {
        return Err(format!("section headers of {size} bytes (64 expected)"));
    }
    (0..count)
        .map(|i| {
            let at = offset + i * size;
            b.slice(at, size, "section header")?;
            Ok(Section {
                kind: b.u32(at + 4, "section type")?,
                offset: b.u64(at + 24, "section offset")?,
                size: b.u64(at + 32, "section size")?,
                link: b.u32(at + 40, "section link")?,
                info: b.u32(at + 44, "section info")?,
            })
        })
        .collect()
}

/// The string table a section links to, as a reader at its offset.
fn linked_strings<'a>(all: &'a [Section], section: &Section) -> Result<&'a Section, String> {
    all.get(section.link as usize)
        .ok_or_else(|| format!("string table section {} does not exist", section.link))
}

/// Names of the symbols the shared object defines and exports (global or
/// weak binding, default or protected visibility).
pub fn exported_names(data: &[u8]) -> Result<Vec<String>, String> {
    let b = Bytes::little(data);
    let all = sections(b)?;
    let dynsym = all
        .iter()
        .find(|s| s.kind == SHT_DYNSYM)
        .ok_or("no dynamic symbol table (.dynsym)")?;
    let strings = linked_strings(&all, dynsym)?;
    b.slice(dynsym.offset, dynsym.size, "dynamic symbol table")?;
    b.slice(strings.offset, strings.size, "dynamic string table")?;
    let mut names = Vec::new();
    for i in 0..dynsym.size / 24 {
        let at = dynsym.offset + i * 24;
        let info = b.u8(at + 4, "symbol")?;
        let visibility = b.u8(at + 5, "symbol")? & 3;
        let section = b.u16(at + 6, "symbol")?;
        let global = matches!(info >> 4, 1 | 2 | 10);
        if section != 0 && global && matches!(visibility, 0 | 3) {
            let name = b.u32(at, "symbol")?;
            names.push(string(b, strings, name)?.to_owned());
        }
    }
    Ok(names)
}

fn string<'a>(b: Bytes<'a>, table: &Section, index: u32) -> Result<&'a str, String> {
    if u64::from(index) >= table.size {
        return Err(format!("symbol name {index} lies outside its string table"));
    }
    b.c_str(table.offset + u64::from(index), "symbol name")
}

/// The versions the shared object needs, as (library, version) pairs, e.g.
/// `("libc.so.6", "GLIBC_2.14")`.
pub fn needed_versions(data: &[u8]) -> Result<Vec<(String, String)>, String> {
    let b = Bytes::little(data);
    let all = sections(b)?;
    let mut versions = Vec::new();
    for needs in all.iter().filter(|s| s.kind == SHT_GNU_VERNEED) {
        let strings = linked_strings(&all, needs)?;
        let mut at = needs.offset;
        for _ in 0..needs.info {
            let count = b.u16(at + 2, "version need")?;
            let file = string(b, strings, b.u32(at + 4, "version need")?)?;
            let mut aux = at + u64::from(b.u32(at + 8, "version need")?);
            for _ in 0..count {
                let name = string(b, strings, b.u32(aux + 8, "version")?)?;
                versions.push((file.to_owned(), name.to_owned()));
                aux += u64::from(b.u32(aux + 12, "version")?);
            }
            at += u64::from(b.u32(at + 12, "version need")?);
        }
    }
    Ok(versions)
}
