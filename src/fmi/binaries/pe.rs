//! PE (win64): an x86-64 DLL's export directory, the names of the
//! functions `GetProcAddress` finds.

use super::bytes::Bytes;

const MACHINE_AMD64: u16 = 0x8664;
const CHARACTERISTICS_DLL: u16 = 0x2000;
const MAGIC_PE32_PLUS: u16 = 0x20b;

/// One section: virtual address and size, file offset and size.
struct Section {
    address: u32,
    size: u32,
    offset: u32,
}

fn file_offset(sections: &[Section], rva: u32) -> Result<u64, String> {
    sections
        .iter()
        .find(|s| rva >= s.address && rva - s.address < s.size)
        .map(|s| u64::from(rva - s.address) + u64::from(s.offset))
        .ok_or_else(|| format!("address {rva:#x} lies in no section"))
}

/// Names in the export directory of an x86-64 (PE32+) DLL.
pub fn exported_names(data: &[u8]) -> Result<Vec<String>, String> {
    let b = Bytes::little(data);
    if data.get(..2) != Some(b"MZ".as_slice()) {
        return Err("no DOS header (the file does not start with MZ)".into());
    }
    let pe = u64::from(b.u32(0x3c, "PE header offset")?);
    if b.slice(pe, 4, "PE signature")? != b"PE\0\0" {
        return Err("no PE signature".into());
    }
    let coff = pe + 4;
    let machine = b.u16(coff, "machine")?;
    if machine != MACHINE_AMD64 {
        return Err(format!("machine {machine:#x} is not x86-64 (0x8664)"));
    }
    if b.u16(coff + 18, "characteristics")? & CHARACTERISTICS_DLL == 0 {
        return Err("an executable, not a DLL".into());
    }
    let optional = coff + 20;
    if b.u16(optional, "optional header")? != MAGIC_PE32_PLUS {
        return Err("not a 64-bit (PE32+) image".into());
    }
    let directories = b.u32(optional + 108, "data directory count")?;
    let (export_rva, export_size) = if directories > 0 {
        (
            b.u32(optional + 112, "export directory")?,
            b.u32(optional + 116, "export directory")?,
        )
    } else {
        (0, 0)
    };
    let sections_at = optional + u64::from(b.u16(coff + 16, "optional header size")?);
    let sections = (0..u64::from(b.u16(coff + 2, "section count")?))
        .map(|i| {
            let at = sections_at + 40 * i;
            let virtual_size = b.u32(at + 8, "section header")?;
            let raw_size = b.u32(at + 16, "section header")?;
            Ok(Section {
                address: b.u32(at + 12, "section header")?,
                size: virtual_size.max(raw_size),
                offset: b.u32(at + 20, "section header")?,
            })
        })
        .collect::<Result<Vec<_>, String>>()?;
    if export_rva == 0 || export_size == 0 {
        return Ok(Vec::new());
    }
    let directory = file_offset(&sections, export_rva)?;
    let count = b.u32(directory + 24, "export directory")?;
    let names = file_offset(&sections, b.u32(directory + 32, "export directory")?)?;
    (0..u64::from(count))
        .map(|i| {
            let rva = b.u32(names + 4 * i, "export name table")?;
            Ok(b.c_str(file_offset(&sections, rva)?, "export name")?
                .to_owned())
        })
        .collect()
}
