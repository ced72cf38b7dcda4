//! Recording formats: the wheelchair's input log and its decision log, as
//! JSON Lines (one self-describing event per line, exact `f64` round trip).
//!
//! The input log holds every event the wheelchair's decider saw, with the
//! local time at which it saw it, plus every payload it refused. Feeding it
//! back through the wheelchair's agent core (`wheelchair::agent_core::replay`)
//! reproduces the live decisions exactly: that is how `wheelchair evaluate`
//! applies the live policy offline. This module reads and writes; it
//! decides nothing itself.

use std::io::Write;
use std::path::Path;

use serde::{de::DeserializeOwned, Deserialize, Serialize};

use crossing_core::clock_offset::ClockEstimate;
use crossing_core::policy::{Decision, Measurement};
use crossing_core::source::Source;
use crossing_wire::wire::TruthSample;

/// One line of the wheelchair's input log.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum InputEvent {
    /// A decoded measurement (accepted or refused by the decider).
    Measurement {
        /// Local time of arrival (ns).
        now_ns: i64,
        /// The measurement.
        m: Measurement,
    },
    /// A liveliness change of a peer's source.
    Liveliness {
        /// Local time (ns).
        now_ns: i64,
        /// Whose token.
        source: Source,
        /// Present or gone.
        alive: bool,
    },
    /// Ground truth, recorded for scoring; never used to decide.
    Truth {
        /// Local time (ns).
        now_ns: i64,
        /// The sample.
        truth: TruthSample,
    },
    /// A payload that did not decode.
    Refused {
        /// Local time (ns).
        now_ns: i64,
        /// Key it arrived on.
        key: String,
        /// The decode error's name.
        reason: String,
        /// Size of the payload.
        bytes: usize,
    },
    /// The clock-offset estimate of a remote source changed (a clock
    /// exchange, or a step of the remote clock): mapping its stamps and
    /// whether it may support CROSS follow from it in `AgentCore::apply`.
    ClockOffset {
        /// Local time (ns).
        now_ns: i64,
        /// The remote source.
        source: Source,
        /// The estimate; `None` while unknown (no exchange yet, or
        /// re-estimating after a step).
        estimate: Option<ClockEstimate>,
        /// The remote clock stepped: samples mapped with the old estimate
        /// are forgotten.
        step: bool,
    },
    /// A clock reading with no other event (written at shutdown so that the
    /// trailing ticks replay too).
    Clock {
        /// Local time (ns).
        now_ns: i64,
    },
}

impl InputEvent {
    /// The local time at which the event happened (ns).
    pub fn now_ns(&self) -> i64 {
        match self {
            InputEvent::Measurement { now_ns, .. }
            | InputEvent::Liveliness { now_ns, .. }
            | InputEvent::Truth { now_ns, .. }
            | InputEvent::Refused { now_ns, .. }
            | InputEvent::ClockOffset { now_ns, .. }
            | InputEvent::Clock { now_ns } => *now_ns,
        }
    }
}

/// Why a log could not be read.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// I/O failure.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The error.
        source: std::io::Error,
    },
    /// A line that is not a valid event.
    #[error("{path}:{line}: {message}")]
    Line {
        /// The file.
        path: String,
        /// 1-based line.
        line: usize,
        /// What is wrong.
        message: String,
    },
}

/// Reads a JSON Lines file of `T`. A torn last line (the writer was killed
/// mid-line) is skipped with a warning; any other bad line is an error.
pub fn read_jsonl<T: DeserializeOwned>(path: &Path) -> Result<Vec<T>, ReadError> {
    let p = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| ReadError::Io {
        path: p.clone(),
        source,
    })?;
    parse_jsonl(&p, &text)
}

/// Parses JSON Lines text of `T` as [`read_jsonl`] does; `label` names the
/// source in errors.
pub fn parse_jsonl<T: DeserializeOwned>(label: &str, text: &str) -> Result<Vec<T>, ReadError> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::with_capacity(lines.len());
    let n = lines.len();
    for (i, line) in lines.iter().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        match serde_json::from_str(line) {
            Ok(v) => out.push(v),
            Err(e) if i + 1 == n && e.is_eof() => {
                tracing::warn!("{label}:{}: torn last line skipped", i + 1);
            }
            Err(e) => {
                return Err(ReadError::Line {
                    path: label.to_owned(),
                    line: i + 1,
                    message: e.to_string(),
                })
            }
        }
    }
    Ok(out)
}

/// Writes one value as a line and flushes, so a killed process loses nothing written.
pub fn write_line<T: Serialize>(w: &mut impl Write, v: &T) -> std::io::Result<()> {
    serde_json::to_writer(&mut *w, v)?;
    w.write_all(b"\n")?;
    w.flush()
}

/// Keeps the last decision of each tick, in tick order.
pub fn last_per_tick(decisions: impl IntoIterator<Item = Decision>) -> Vec<Decision> {
    let mut out: Vec<Decision> = Vec::new();
    for d in decisions {
        match out.last_mut() {
            Some(l) if l.tick == d.tick => *l = d,
            _ => out.push(d),
        }
    }
    out
}

/// One line of the drone's input log: what reached the drone agent, with
/// the local time at which it did. Replaying it through the drone's core
/// gives the estimates it published.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum DroneInputEvent {
    /// A decoded camera estimate.
    Estimate {
        /// Local time of arrival (ns).
        now_ns: i64,
        /// The estimate as received.
        estimate: crossing_wire::wire::DistanceEstimate,
    },
    /// A payload that did not decode, or came from another camera.
    Refused {
        /// Local time (ns).
        now_ns: i64,
        /// The decode error's name.
        reason: String,
        /// Size of the payload.
        bytes: usize,
    },
}
