//! Plain CDR (XCDR1, as Fast-CDR and rosbag2 write it): a 4-byte
//! encapsulation header, then the fields in order, each primitive aligned
//! to its own size counted from the end of the header.
//!
//! Written here rather than taken from a crate: the `cdr` crate on
//! crates.io has had no release since 2021 and is serde-driven, which makes
//! the two layouts of `sensor_msgs/Range` and bounded, counted refusals
//! awkward; the subset needed (integers, floats, strings, byte sequences)
//! is small. The reader reads both byte orders; the writer writes little
//! endian, as ROS 2 does on every host this project runs on.

/// The encapsulation header of little-endian plain CDR.
pub const HEADER_LE: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// Largest string or sequence length accepted (bytes or elements): an
/// absurd length is a malformed message, not an allocation.
pub const MAX_LEN: usize = 64 << 20;

/// Why CDR bytes could not be read.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum CdrError {
    /// Fewer than 4 bytes, or an encapsulation other than plain CDR.
    #[error("bad encapsulation header")]
    Header,
    /// The message ended inside a field.
    #[error("truncated")]
    Truncated,
    /// A string without its NUL, not UTF-8, or longer than allowed.
    #[error("bad string")]
    BadString,
    /// A length beyond [`MAX_LEN`] or beyond the message.
    #[error("bad length")]
    BadLength,
    /// Bytes left over after the message (more than alignment padding).
    #[error("trailing bytes")]
    Trailing,
}

/// Reads one CDR message.
pub struct Reader<'a> {
    body: &'a [u8],
    pos: usize,
    little: bool,
}

macro_rules! prim {
    ($name:ident, $t:ty, $n:expr) => {
        /// Reads one aligned primitive.
        pub fn $name(&mut self) -> Result<$t, CdrError> {
            let b = self.take_aligned($n)?;
            let arr: [u8; $n] = b.try_into().map_err(|_| CdrError::Truncated)?;
            Ok(if self.little {
                <$t>::from_le_bytes(arr)
            } else {
                <$t>::from_be_bytes(arr)
            })
        }
    };
}

impl<'a> Reader<'a> {
    /// Starts reading `bytes` (header included).
    pub fn new(bytes: &'a [u8]) -> Result<Self, CdrError> {
        if bytes.len() < 4 || bytes[0] != 0 {
            return Err(CdrError::Header);
        }
        let little = match bytes[1] {
            0x01 => true,
            0x00 => false,
            _ => return Err(CdrError::Header),
        };
        Ok(Reader {
            body: &bytes[4..],
            pos: 0,
            little,
        })
    }

    fn take_aligned(&mut self, n: usize) -> Result<&'a [u8], CdrError> {
        let start = self.pos.div_ceil(n) * n;
        self.take_at(start, n)
    }

    fn take_at(&mut self, start: usize, n: usize) -> Result<&'a [u8], CdrError> {
        let end = start.checked_add(n).ok_or(CdrError::Truncated)?;
        let b = self.body.get(start..end).ok_or(CdrError::Truncated)?;
        self.pos = end;
        Ok(b)
    }

    prim!(u8, u8, 1);
    prim!(u16, u16, 2);
    prim!(u32, u32, 4);
    prim!(i32, i32, 4);
    prim!(i64, i64, 8);
    prim!(f32, f32, 4);
    prim!(f64, f64, 8);

    /// A `bool` (one byte, 0 or 1).
    pub fn bool(&mut self) -> Result<bool, CdrError> {
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            _ => Err(CdrError::BadLength),
        }
    }

    fn len(&mut self) -> Result<usize, CdrError> {
        let n = self.u32()? as usize;
        if n > MAX_LEN || n > self.body.len().saturating_sub(self.pos) {
            return Err(CdrError::BadLength);
        }
        Ok(n)
    }

    /// A `string`: u32 length with the NUL, the bytes, the NUL.
    pub fn string(&mut self) -> Result<String, CdrError> {
        let n = self.len()?;
        if n == 0 {
            // Some writers encode "" as length 0; accept it.
            return Ok(String::new());
        }
        let b = self.take_at(self.pos, n)?;
        let (text, nul) = b.split_at(n - 1);
        if nul != [0] || text.contains(&0) {
            return Err(CdrError::BadString);
        }
        String::from_utf8(text.to_vec()).map_err(|_| CdrError::BadString)
    }

    /// A `uint8[]` / `byte[]` sequence.
    pub fn bytes(&mut self) -> Result<Vec<u8>, CdrError> {
        let n = self.len()?;
        Ok(self.take_at(self.pos, n)?.to_vec())
    }

    /// A sequence length, for sequences of structures (bounded by the bytes left).
    pub fn seq_len(&mut self) -> Result<usize, CdrError> {
        self.len()
    }

    /// Bytes not yet read.
    pub fn remaining(&self) -> usize {
        self.body.len().saturating_sub(self.pos)
    }

    /// Ends the message: at most 3 bytes of zero padding may follow (some
    /// writers pad the serialised size to a multiple of 4).
    pub fn finish(self) -> Result<(), CdrError> {
        let rest = &self.body[self.pos.min(self.body.len())..];
        if rest.len() < 4 && rest.iter().all(|b| *b == 0) {
            Ok(())
        } else {
            Err(CdrError::Trailing)
        }
    }
}

/// Writes one little-endian CDR message.
#[derive(Debug, Default)]
pub struct Writer {
    body: Vec<u8>,
}

macro_rules! wprim {
    ($name:ident, $t:ty, $n:expr) => {
        /// Writes one aligned primitive.
        pub fn $name(&mut self, v: $t) -> &mut Self {
            self.align($n);
            self.body.extend_from_slice(&v.to_le_bytes());
            self
        }
    };
}

impl Writer {
    /// An empty message.
    pub fn new() -> Self {
        Writer::default()
    }
    fn align(&mut self, n: usize) {
        while !self.body.len().is_multiple_of(n) {
            self.body.push(0);
        }
    }
    wprim!(u8, u8, 1);
    wprim!(u16, u16, 2);
    wprim!(u32, u32, 4);
    wprim!(i32, i32, 4);
    wprim!(i64, i64, 8);
    wprim!(f32, f32, 4);
    wprim!(f64, f64, 8);

    /// A `bool`.
    pub fn bool(&mut self, v: bool) -> &mut Self {
        self.u8(v as u8)
    }
    /// A `string` (length with the NUL, bytes, NUL). A NUL inside `s` would
    /// cut it for every reader, so it is written as the replacement character.
    pub fn string(&mut self, s: &str) -> &mut Self {
        let s = s.replace('\0', "\u{fffd}");
        self.u32(s.len() as u32 + 1);
        self.body.extend_from_slice(s.as_bytes());
        self.body.push(0);
        self
    }
    /// A `uint8[]` sequence.
    pub fn bytes(&mut self, b: &[u8]) -> &mut Self {
        self.u32(b.len() as u32);
        self.body.extend_from_slice(b);
        self
    }
    /// The message, header included.
    pub fn finish(self) -> Vec<u8> {
        let mut out = Vec::with_capacity(4 + self.body.len());
        out.extend_from_slice(&HEADER_LE);
        out.extend_from_slice(&self.body);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn aligns_from_the_end_of_the_header() {
        let mut w = Writer::new();
        w.u8(7).f64(1.5).string("ab").u8(1).f32(2.0);
        let b = w.finish();
        // u8, 7 pad, f64, u32 len=3, "ab\0", u8, 3 pad (to 4), f32
        assert_eq!(b.len(), 4 + 1 + 7 + 8 + 4 + 3 + 1 + 4);
        let mut r = Reader::new(&b).unwrap();
        assert_eq!(r.u8().unwrap(), 7);
        assert_eq!(r.f64().unwrap(), 1.5);
        assert_eq!(r.string().unwrap(), "ab");
        assert_eq!(r.u8().unwrap(), 1);
        assert_eq!(r.f32().unwrap(), 2.0);
        r.finish().unwrap();
    }

    #[test]
    fn reads_big_endian() {
        let b = [0, 0, 0, 0, 0, 0, 0, 5];
        assert_eq!(Reader::new(&b).unwrap().u32().unwrap(), 5);
    }

    #[test]
    fn refuses_bad_input() {
        assert_eq!(Reader::new(&[0, 1]).err(), Some(CdrError::Header));
        assert_eq!(Reader::new(&[0, 7, 0, 0]).err(), Some(CdrError::Header));
        let mut r = Reader::new(&[0, 1, 0, 0, 1, 2]).unwrap();
        assert_eq!(r.u32(), Err(CdrError::Truncated));
        // A string claiming 4 GB.
        let mut r = Reader::new(&[0, 1, 0, 0, 0xff, 0xff, 0xff, 0xff, b'a']).unwrap();
        assert_eq!(r.string(), Err(CdrError::BadLength));
        // A string without its NUL.
        let mut r = Reader::new(&[0, 1, 0, 0, 2, 0, 0, 0, b'a', b'b']).unwrap();
        assert_eq!(r.string(), Err(CdrError::BadString));
        let r = Reader::new(&[0, 1, 0, 0, 1, 2, 3, 4]).unwrap();
        assert_eq!(r.finish(), Err(CdrError::Trailing));
    }
}
