//! What crosses the network between the robots, and where.
//!
//! * [`wire`] — the messages: `[version, kind, postcard body]`, validated on
//!   decode, every refusal a counted [`wire::DecodeError`];
//! * [`keys`] — the Zenoh key expressions under a deployment's prefix;
//! * [`jpeg`] — a camera frame's format and dimensions, checked before
//!   any image decoder runs;
//! * [`byte_string`] — a frame's bytes read and written as one byte string
//!   (the same bytes on the wire as a sequence of `u8`).
//!
//! Bytes in, typed messages out (and back): no transport, no clock, no
//! decisions. Not here: opening sessions (`crossing-net`), what a message
//! means for a decision (`crossing-core`).

#![warn(missing_docs)]

pub mod byte_string;
pub mod jpeg;
pub mod keys;
pub mod wire;

pub use keys::Keys;
