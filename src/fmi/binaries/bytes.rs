//! Bounds-checked little- and big-endian reads for the format parsers: a
//! truncated or corrupt file gives an error, never a panic.

/// A byte slice with checked reads at absolute offsets.
#[derive(Clone, Copy)]
pub struct Bytes<'a> {
    pub data: &'a [u8],
    pub big_endian: bool,
}

impl<'a> Bytes<'a> {
    pub fn little(data: &'a [u8]) -> Bytes<'a> {
        Bytes {
            data,
            big_endian: false,
        }
    }

    pub fn big(data: &'a [u8]) -> Bytes<'a> {
        Bytes {
            data,
            big_endian: true,
        }
    }

    /// `len` bytes at `offset`, or an error naming what was being read.
    pub fn slice(&self, offset: u64, len: u64, what: &str) -> Result<&'a [u8], String> {
        let start = usize::try_from(offset).ok();
        let end = offset
            .checked_add(len)
            .and_then(|e| usize::try_from(e).ok());
        match (start, end) {
            (Some(s), Some(e)) if e <= self.data.len() => Ok(&self.data[s..e]),
            _ => Err(format!(
                "truncated: the {what} at byte {offset} ({len} bytes) lies beyond the end of the file ({} bytes)",
                self.data.len()
            )),
        }
    }

    fn array<const N: usize>(&self, offset: u64, what: &str) -> Result<[u8; N], String> {
        let s = self.slice(offset, N as u64, what)?;
        let mut a = [0; N];
        a.copy_from_slice(s);
        if self.big_endian {
            a.reverse();
        }
        Ok(a)
    }

    pub fn u8(&self, offset: u64, what: &str) -> Result<u8, String> {
        Ok(self.array::<1>(offset, what)?[0])
    }

    pub fn u16(&self, offset: u64, what: &str) -> Result<u16, String> {
        self.array(offset, what).map(u16::from_le_bytes)
    }

    pub fn u32(&self, offset: u64, what: &str) -> Result<u32, String> {
        self.array(offset, what).map(u32::from_le_bytes)
    }

    pub fn u64(&self, offset: u64, what: &str) -> Result<u64, String> {
        self.array(offset, what).map(u64::from_le_bytes)
    }

    /// The NUL-terminated string at `offset`.
    pub fn c_str(&self, offset: u64, what: &str) -> Result<&'a str, String> {
        let rest = self.slice(offset, 0, what).map(|_| {
            let start = offset as usize;
            &self.data[start..]
        })?;
        let end = rest
            .iter()
            .position(|&b| b == 0)
            .ok_or_else(|| format!("truncated: the {what} at byte {offset} has no end"))?;
        std::str::from_utf8(&rest[..end])
            .map_err(|_| format!("the {what} at byte {offset} is not UTF-8"))
    }
}
