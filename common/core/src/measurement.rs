//! What a source delivers to the decider — one [`Measurement`] of the car —
//! and why the decider may refuse one ([`Rejection`]). Shared by
//! [`crate::admission`], which checks a measurement, and [`crate::policy`],
//! which decides on it.

use serde::{Deserialize, Serialize};

use crate::danger::Kinematics;
use crate::source::Source;
use crate::units::{Meters, TimeNs};

/// What a sample says of the road.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Observed {
    /// The nearest car the sensor sees is at the sample's distance.
    #[default]
    Car,
    /// The sensor looked and saw no car nearer than the sample's distance
    /// (a camera frame without a detection: up to where its detector would
    /// have seen one). It places no car and carries no rates.
    Clear,
}

/// One measurement of the car by one source.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Measurement {
    /// Who measured.
    pub source: Source,
    /// Sender's process epoch: duplicates are detected within it.
    pub epoch: u64,
    /// Sender's sequence number.
    pub seq: u64,
    /// When the measurement was taken (shared clock).
    pub time: TimeNs,
    /// The measured distance.
    pub distance: Meters,
    /// Speed and acceleration when the sender computed them; otherwise the
    /// wheelchair runs the published per-source estimator.
    pub kinematics: Option<Kinematics>,
    /// A car at `distance`, or the road clear up to it.
    #[serde(default)]
    pub observed: Observed,
}

/// Why a measurement was not used. Each is counted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Rejection {
    /// NaN, infinite or negative distance, or non-finite rates.
    BadValue,
    /// Same epoch and sequence number as the last sample used.
    Duplicate,
    /// Admitted time not newer than the last sample used.
    OutOfOrder,
    /// Older than the source's deadline when it arrived.
    Stale,
    /// Stamped further in the future than `max_future_ms`.
    FromTheFuture,
    /// Stamped further in the past than `max_age_ms` (e.g. `i64::MIN`).
    TooOld,
    /// A distance the sensor cannot report (beyond its range or calibration).
    Implausible,
    /// A sender-supplied speed or acceleration beyond physical bounds.
    ImplausibleRate,
}

impl Rejection {
    /// Number of reasons.
    pub const COUNT: usize = 8;
    /// All reasons, for counters.
    pub const ALL: [Rejection; Rejection::COUNT] = [
        Rejection::BadValue,
        Rejection::Duplicate,
        Rejection::OutOfOrder,
        Rejection::Stale,
        Rejection::FromTheFuture,
        Rejection::TooOld,
        Rejection::Implausible,
        Rejection::ImplausibleRate,
    ];
    /// Position in [`Rejection::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }
    /// Stable name.
    pub fn name(self) -> &'static str {
        match self {
            Rejection::BadValue => "bad_value",
            Rejection::Duplicate => "duplicate",
            Rejection::OutOfOrder => "out_of_order",
            Rejection::Stale => "stale",
            Rejection::FromTheFuture => "from_the_future",
            Rejection::TooOld => "too_old",
            Rejection::Implausible => "implausible",
            Rejection::ImplausibleRate => "implausible_rate",
        }
    }
}
