//! A `Vec<u8>` field serialized as one byte string (`#[serde(with =
//! "crate::byte_string")]`).
//!
//! In postcard a byte string and a sequence of `u8` are the same bytes (a
//! varint length, then the bytes), so the adapter changes no message on the
//! wire; what it changes is the work: a frame's JPEG is read with one copy
//! instead of one visitor call per byte, and written with one `extend`.
//! Formats that have no byte strings (JSON) still see an array of numbers,
//! and the reader accepts that too.

use std::fmt;

use serde::de::{SeqAccess, Visitor};
use serde::{Deserializer, Serializer};

/// Writes the bytes as one byte string.
pub fn serialize<S: Serializer>(bytes: &[u8], s: S) -> Result<S::Ok, S::Error> {
    s.serialize_bytes(bytes)
}

/// Reads a byte string, or a sequence of `u8` from a format without them.
pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<u8>, D::Error> {
    d.deserialize_byte_buf(ByteBuf)
}

struct ByteBuf;

impl<'de> Visitor<'de> for ByteBuf {
    type Value = Vec<u8>;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a byte string")
    }

    fn visit_bytes<E: serde::de::Error>(self, v: &[u8]) -> Result<Vec<u8>, E> {
        Ok(v.to_vec())
    }

    fn visit_byte_buf<E: serde::de::Error>(self, v: Vec<u8>) -> Result<Vec<u8>, E> {
        Ok(v)
    }

    /// From a format without byte strings; its length hint is not trusted
    /// for the allocation.
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Vec<u8>, A::Error> {
        let mut out = Vec::with_capacity(seq.size_hint().unwrap_or(0).min(4096));
        while let Some(b) = seq.next_element()? {
            out.push(b);
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use serde::{Deserialize, Serialize};

    #[derive(Debug, PartialEq, Serialize, Deserialize)]
    struct AsSeq {
        n: u64,
        bytes: Vec<u8>,
        tail: i64,
    }

    #[derive(Debug, PartialEq, Serialize, Deserialize)]
    struct AsBytes {
        n: u64,
        #[serde(with = "super")]
        bytes: Vec<u8>,
        tail: i64,
    }

    fn both(bytes: Vec<u8>) -> (AsSeq, AsBytes) {
        let seq = AsSeq {
            n: 300,
            bytes: bytes.clone(),
            tail: -7,
        };
        let str = AsBytes {
            n: 300,
            bytes,
            tail: -7,
        };
        (seq, str)
    }

    #[test]
    fn postcard_writes_the_same_bytes_as_a_sequence_of_u8() {
        for len in [0usize, 1, 127, 128, 16_383, 16_384, 200_000] {
            let (seq, str) = both((0..len).map(|i| (i * 31 % 251) as u8).collect());
            let a = postcard::to_allocvec(&seq).unwrap();
            let b = postcard::to_allocvec(&str).unwrap();
            assert_eq!(a, b, "length {len}");
            assert_eq!(postcard::from_bytes::<AsBytes>(&a).unwrap(), str);
        }
    }

    #[test]
    fn a_byte_string_longer_than_the_input_is_refused() {
        let (_, str) = both(vec![9; 1000]);
        let mut b = postcard::to_allocvec(&str).unwrap();
        b.truncate(500);
        assert!(postcard::from_bytes::<AsBytes>(&b).is_err());
    }
}
