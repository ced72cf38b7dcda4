//! The decision core of the safe road-crossing system: what the wheelchair
//! decides, and nothing about how data reaches it.
//!
//! * [`danger`] — the danger function `g(d, v, a)` and its verdict;
//! * [`kinematics`] — the per-source streaming estimator (distance, speed,
//!   acceleration from stamped distances);
//! * [`fusion`] — the streaming fusion engine on the 100 Hz grid (distance,
//!   danger and voting fusion, exactly as published);
//! * [`admission`] — what a sample must be before it touches any
//!   arithmetic: stamped within a window of the receiver's clock, plausible
//!   for its sensor, in order;
//! * [`policy`] — the live `Decider`: freshness, veto rules, modes,
//!   degradation, the verdict of every tick;
//! * [`safety`] — the truth-based safety metric (unsafe CROSS, lateness,
//!   needless WAIT) and the live policy run over a stream of events;
//! * [`clock_offset`] — the offset of a remote robot's clock from the
//!   wheelchair's, estimated from NTP-style timestamp exchanges;
//! * [`tracking`] — the tracking fusion's filter: a constant-acceleration
//!   Kalman filter fed by every source's raw distances, with gating,
//!   out-of-sequence re-filtering and per-source trust;
//! * [`metrics`] — RMSE and confusion counts;
//! * [`triangle`] — distance from a box width by triangle similarity, and the
//!   focal-length fit (pure arithmetic; the cameras' image work is
//!   `crossing-vision`'s).
//!
//! It is pure: no I/O, no clock reads, no logging, no Zenoh, no OpenCV; its
//! only dependencies are `serde`, `thiserror` and `nalgebra` (fixed-size
//! matrices, no default features), and Cargo keeps it so. The
//! same events give the same decisions offline on a recording and live on a
//! robot. Not here: wire formats (`crossing-wire`), files and simulation
//! (`crossing-data`), transport (`crossing-net`).

#![warn(missing_docs)]

pub mod admission;
pub mod clock_offset;
pub mod danger;
pub mod evidence;
pub mod fusion;
pub mod kinematics;
pub mod measurement;
pub mod metrics;
pub mod policy;
pub mod safety;
pub mod source;
pub mod tracking;
pub mod triangle;
pub mod units;

pub use danger::{Danger, DangerParams, DangerVariant, Kinematics, Verdict};
pub use source::{PerSource, Source, SourceSet};
pub use units::{Meters, MetersPerSecond, MetersPerSecond2, Nanos, Seconds, Tick, TimeNs};
