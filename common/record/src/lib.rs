//! The agents' recordings, and nothing else, so that a live agent depends
//! only on what it writes.
//!
//! * [`record`] — the JSON Lines recordings (inputs and decisions);
//! * [`segments`] — bounded recordings: rotated, compressed segments with a
//!   retention limit, read back as one recording.
//!
//! It reads and writes files; it opens no socket and decides nothing.

#![warn(missing_docs)]

pub mod record;
pub mod segments;
