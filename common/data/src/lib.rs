//! Recorded and simulated data, and the offline evaluation of it.
//!
//! * [`dataset`] / [`dataset_write`] — the published synchronised CSV table
//!   (errors name file, line and column);
//! * [`record`] / [`segments`] — the agents' recordings, re-exported from
//!   `crossing-record` (their home, which the live agents depend on alone);
//! * [`replay_streams`] — a table turned back into the sensor streams that
//!   produced it;
//! * [`scenario`] — the seeded scenario simulator with ground truth;
//! * [`evaluate`] — the paper's table recomputed from a run;
//! * [`score`] — live decisions scored against the truth;
//! * [`safety_cases`] — the live policy run over the recorded run and every
//!   simulated scene, judged by the core's truth-based safety metric;
//! * [`hazard_scripts`] — the hand-made single-fault hazards as timed wire
//!   messages with their truth (published by `sim-bridge inject`);
//! * [`safety_fuzz`] — the single-fault safety fuzzer: random faulty scripts
//!   over the simulator's scenes, judged by the truth, unsafe ones shrunk
//!   and saved as regression cases.
//!
//! File formats and numbers about runs: it reads and writes files but opens
//! no socket and makes no decision of its own (the decisions are
//! `crossing-core`'s, called exactly as the live agent calls them).

#![warn(missing_docs)]

pub mod dataset;
pub mod dataset_write;
pub mod evaluate;
pub mod hazard_scripts;
pub mod replay_streams;
pub mod safety_cases;
pub mod safety_fuzz;
pub mod scenario;
pub mod score;

pub use crossing_record::{record, segments};
