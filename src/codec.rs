//! Little-endian byte writer and bounds-checked reader: the one encoding of
//! every serialized state (the FMU's and the physics engines').

use std::fmt;

/// Why bytes could not be read back.
#[derive(Clone, Debug, PartialEq)]
pub enum CodecError {
    /// Fewer bytes left than the field `what` needs.
    Truncated {
        what: String,
        needed: usize,
        offset: usize,
        available: usize,
    },
    /// A length prefix longer than the rest of the bytes.
    BadLength {
        what: String,
        claimed: u64,
        available: usize,
    },
    /// A flag byte other than 0 or 1.
    InvalidFlag { what: String, value: u8 },
    /// A value that must be finite is not.
    NonFinite { what: String, value: f64 },
    /// Bytes left over after a complete state.
    TrailingBytes(usize),
}

impl fmt::Display for CodecError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CodecError::Truncated {
                what,
                needed,
                offset,
                available,
            } => write!(
                f,
                "serialized state is truncated: {what} needs {needed} bytes at offset {offset}, only {available} left"
            ),
            CodecError::BadLength {
                what,
                claimed,
                available,
            } => write!(
                f,
                "serialized state is truncated: {what} claims {claimed} bytes, only {available} left"
            ),
            CodecError::InvalidFlag { what, value } => {
                write!(f, "serialized state has an invalid {what} flag ({value})")
            }
            CodecError::NonFinite { what, value } => {
                write!(f, "serialized state has a non-finite {what} ({value})")
            }
            CodecError::TrailingBytes(n) => {
                write!(f, "serialized state has {n} unexpected trailing bytes")
            }
        }
    }
}

impl std::error::Error for CodecError {}

/// The FMI layer reports codec errors as text.
impl From<CodecError> for String {
    fn from(error: CodecError) -> Self {
        error.to_string()
    }
}

/// Appends fixed-width little-endian fields to a byte vector.
#[derive(Debug, Default)]
pub struct Writer {
    bytes: Vec<u8>,
}

impl Writer {
    pub fn new() -> Self {
        Self::default()
    }

    /// A writer appending to `bytes`.
    pub fn append_to(bytes: &mut Vec<u8>) -> Self {
        Self {
            bytes: std::mem::take(bytes),
        }
    }

    pub fn u8(&mut self, value: u8) {
        self.bytes.push(value);
    }

    pub fn u32(&mut self, value: u32) {
        self.bytes.extend_from_slice(&value.to_le_bytes());
    }

    pub fn u64(&mut self, value: u64) {
        self.bytes.extend_from_slice(&value.to_le_bytes());
    }

    /// Bit-exact (the IEEE 754 bit pattern).
    pub fn f64(&mut self, value: f64) {
        self.u64(value.to_bits());
    }

    pub fn bool(&mut self, value: bool) {
        self.u8(u8::from(value));
    }

    pub fn raw(&mut self, bytes: &[u8]) {
        self.bytes.extend_from_slice(bytes);
    }

    /// A length-prefixed byte string.
    pub fn blob(&mut self, bytes: &[u8]) {
        self.u64(bytes.len() as u64);
        self.raw(bytes);
    }

    /// Every value, bit-exact, without a length (the reader knows it).
    pub fn f64s(&mut self, values: &[f64]) {
        values.iter().for_each(|&v| self.f64(v));
    }

    pub fn into_bytes(self) -> Vec<u8> {
        self.bytes
    }
}

/// Reads what [`Writer`] wrote; every read checks the remaining length and
/// returns an error instead of reading past the end.
#[derive(Debug)]
pub struct Reader<'a> {
    bytes: &'a [u8],
    position: usize,
}

impl<'a> Reader<'a> {
    pub fn new(bytes: &'a [u8]) -> Self {
        Self { bytes, position: 0 }
    }

    pub fn remaining(&self) -> usize {
        self.bytes.len() - self.position
    }

    /// The next `n` bytes, named `what` in the error message.
    pub fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], CodecError> {
        if n > self.remaining() {
            return Err(CodecError::Truncated {
                what: what.to_owned(),
                needed: n,
                offset: self.position,
                available: self.remaining(),
            });
        }
        let slice = &self.bytes[self.position..self.position + n];
        self.position += n;
        Ok(slice)
    }

    pub fn u8(&mut self, what: &str) -> Result<u8, CodecError> {
        Ok(self.take(1, what)?[0])
    }

    pub fn u32(&mut self, what: &str) -> Result<u32, CodecError> {
        let bytes = self.take(4, what)?;
        Ok(u32::from_le_bytes(bytes.try_into().expect("4 bytes")))
    }

    pub fn u64(&mut self, what: &str) -> Result<u64, CodecError> {
        let bytes = self.take(8, what)?;
        Ok(u64::from_le_bytes(bytes.try_into().expect("8 bytes")))
    }

    pub fn f64(&mut self, what: &str) -> Result<f64, CodecError> {
        Ok(f64::from_bits(self.u64(what)?))
    }

    /// A finite `f64`.
    pub fn finite(&mut self, what: &str) -> Result<f64, CodecError> {
        let value = self.f64(what)?;
        if value.is_finite() {
            Ok(value)
        } else {
            Err(CodecError::NonFinite {
                what: what.to_owned(),
                value,
            })
        }
    }

    pub fn bool(&mut self, what: &str) -> Result<bool, CodecError> {
        match self.u8(what)? {
            0 => Ok(false),
            1 => Ok(true),
            value => Err(CodecError::InvalidFlag {
                what: what.to_owned(),
                value,
            }),
        }
    }

    /// A length-prefixed byte string written by [`Writer::blob`].
    pub fn blob(&mut self, what: &str) -> Result<&'a [u8], CodecError> {
        let len = self.u64(what)?;
        let len = usize::try_from(len)
            .ok()
            .filter(|&n| n <= self.remaining())
            .ok_or_else(|| CodecError::BadLength {
                what: what.to_owned(),
                claimed: len,
                available: self.remaining(),
            })?;
        self.take(len, what)
    }

    /// Fills `values` with as many `f64`s.
    pub fn f64s_into(&mut self, values: &mut [f64], what: &str) -> Result<(), CodecError> {
        for value in values {
            *value = self.f64(what)?;
        }
        Ok(())
    }

    /// Fails unless every byte has been consumed.
    pub fn finish(&self) -> Result<(), CodecError> {
        match self.remaining() {
            0 => Ok(()),
            n => Err(CodecError::TrailingBytes(n)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_bounds() {
        let mut w = Writer::new();
        w.u8(7);
        w.u32(0xdead_beef);
        w.f64(-0.0);
        w.bool(true);
        w.blob(b"abc");
        let bytes = w.into_bytes();
        let mut r = Reader::new(&bytes);
        assert_eq!(r.u8("a").unwrap(), 7);
        assert_eq!(r.u32("b").unwrap(), 0xdead_beef);
        assert_eq!(r.f64("c").unwrap().to_bits(), (-0.0f64).to_bits());
        assert!(r.bool("d").unwrap());
        assert_eq!(r.blob("e").unwrap(), b"abc");
        r.finish().unwrap();
        assert!(r.u8("past the end").is_err());

        let mut huge = Writer::new();
        huge.u64(u64::MAX);
        let bytes = huge.into_bytes();
        assert!(Reader::new(&bytes).blob("blob").is_err());
        assert!(Reader::new(&[2]).bool("flag").is_err());
        let nan = f64::NAN.to_bits().to_le_bytes();
        assert!(Reader::new(&nan).finite("x").is_err());
    }
}
