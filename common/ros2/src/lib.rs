//! ROS 2 data formats for the RoboMaster robots, in one place: CDR codecs
//! of exactly the message types this project reads and writes, the
//! rmw_zenoh key expressions, sample attachments and liveliness tokens, the
//! zenoh-plugin-ros2dds route tokens, and
//! a reader of rosbag2 recordings (MCAP and sqlite3).
//!
//! It moves bytes to typed messages and back; it decides nothing and opens
//! no network session. Every malformed input is an error value with a
//! reason ([`Refusal`]) that callers count; nothing here panics on input.

pub mod bag;
pub mod cdr;
pub mod msgs;
pub mod rmw_zenoh;
pub mod ros2dds;

/// Why a ROS 2 sample was refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, thiserror::Error, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Refusal {
    /// The CDR bytes are not a message of the expected type (truncated,
    /// bad header, bad string, trailing bytes, absurd lengths).
    #[error("malformed CDR")]
    MalformedCdr,
    /// The key names a type hash this project does not accept for the type.
    #[error("wrong type hash")]
    WrongTypeHash,
    /// The key names another DDS type than the topic's.
    #[error("wrong type name")]
    WrongTypeName,
    /// An rmw_zenoh sample without an attachment (rmw_zenoh drops these too).
    #[error("missing attachment")]
    MissingAttachment,
    /// An attachment that is not the 33-byte rmw_zenoh layout.
    #[error("malformed attachment")]
    MalformedAttachment,
    /// Well-formed, but a value is unusable (NaN range, unknown image encoding, ...).
    #[error("unusable value")]
    BadValue,
}

impl Refusal {
    /// Every reason, in counter order.
    pub const ALL: [Refusal; 6] = [
        Refusal::MalformedCdr,
        Refusal::WrongTypeHash,
        Refusal::WrongTypeName,
        Refusal::MissingAttachment,
        Refusal::MalformedAttachment,
        Refusal::BadValue,
    ];
    /// Stable snake_case name, for status JSON.
    pub fn name(self) -> &'static str {
        match self {
            Refusal::MalformedCdr => "malformed_cdr",
            Refusal::WrongTypeHash => "wrong_type_hash",
            Refusal::WrongTypeName => "wrong_type_name",
            Refusal::MissingAttachment => "missing_attachment",
            Refusal::MalformedAttachment => "malformed_attachment",
            Refusal::BadValue => "bad_value",
        }
    }
    fn index(self) -> usize {
        Refusal::ALL.iter().position(|r| *r == self).unwrap_or(0)
    }
}

/// Counts of refused samples by reason.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct RefusalCounters(pub [u64; 6]);

impl RefusalCounters {
    /// Counts one refusal.
    pub fn count(&mut self, r: Refusal) {
        self.0[r.index()] += 1;
    }
    /// Refusals for `r`.
    pub fn get(&self, r: Refusal) -> u64 {
        self.0[r.index()]
    }
    /// All refusals.
    pub fn total(&self) -> u64 {
        self.0.iter().sum()
    }
    /// As a JSON object `{reason: count}`.
    pub fn to_json(&self) -> serde_json::Value {
        let mut m = serde_json::Map::new();
        for r in Refusal::ALL {
            m.insert(r.name().into(), self.get(r).into());
        }
        serde_json::Value::Object(m)
    }
}
