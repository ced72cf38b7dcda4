//! Zenoh wiring shared by every binary of the project.
//!
//! * [`session`] — the command-line network options, the Zenoh
//!   configuration they describe, opening a session, the wall clock and
//!   logging set-up;
//! * [`process`] — the runtime, run lifetime (signals, `--duration`),
//!   liveliness token and status queryable every agent declares, and
//!   systemd notifications (`READY=1`, the decision loop's watchdog);
//! * [`status`] — asking a deployment's agents for their status
//!   (`wheelchair status`, `drone status`, `sim-bridge status`).
//!
//! Transport only: what the agents decide lives in their own crates'
//! Zenoh-free cores; this crate never looks inside a payload.

#![warn(missing_docs)]

pub mod process;
pub mod session;
pub mod status;

pub use session::{init_logging, process_epoch, wall_now, NetArgs, ZenohMode};
