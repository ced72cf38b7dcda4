//! Everything the wheelchair, the drone and sim-bridge share.
//!
//! The **decision core** — [`danger`], [`kinematics`], [`fusion`],
//! [`admission`], [`policy`], [`safety`] and [`metrics`] — is pure: no I/O, no clock reads, no Zenoh,
//! no OpenCV. Given the same inputs it gives the same answers, offline on a
//! recording or live on a robot. Around it: [`dataset`] (the published CSV
//! table), [`evaluate`] (the paper's table recomputed), and the I/O pieces
//! the binaries wire together; [`safety_cases`] runs the live policy over
//! the recorded run and the simulated scenes for the [`safety`] metric.

#![warn(missing_docs)]

pub mod admission;
pub mod danger;
pub mod dataset;
pub mod dataset_write;
pub mod evaluate;
pub mod fusion;
pub mod keys;
pub mod kinematics;
pub mod metrics;
pub mod policy;
pub mod record;
pub mod replay_streams;
pub mod safety;
pub mod safety_cases;
pub mod scenario;
pub mod score;
#[cfg(feature = "net")]
pub mod session;
pub mod source;
pub mod units;
#[cfg(feature = "vision")]
pub mod vision;
pub mod wire;

pub use danger::{Danger, DangerParams, DangerVariant, Kinematics, Verdict};
pub use source::{PerSource, Source, SourceSet};
pub use units::{Meters, MetersPerSecond, MetersPerSecond2, Seconds, Tick, TimeNs};
