//! Splitting a recorded table into the sample streams its sensors delivered.
//!
//! A row is a sample of a source when the source's `_data` flag is set or
//! its value changed (the authors' resampling merged two raw samples into
//! one tick without setting the flag). sim-bridge publishes these streams on
//! the sensor keys; this module only computes them.

use crate::dataset::Run;
use crossing_core::danger::Kinematics;
use crossing_core::policy::Observed;
use crossing_core::source::Source;
use crossing_core::units::TimeNs;

/// Who a stream sample comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StreamSource {
    /// One of the onboard sources.
    Onboard(Source),
    /// The motion tracker (ground truth).
    Tracker,
}

/// One sample of one stream.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StreamSample {
    /// Whose.
    pub source: StreamSource,
    /// Sequence number within its stream, from 0.
    pub seq: u64,
    /// The row's time (recording clock).
    pub time: TimeNs,
    /// The recorded state.
    pub state: Kinematics,
    /// A car at the state's distance, or the road seen clear up to it (a
    /// recorded table holds cars only).
    pub observed: Observed,
}

/// All streams of a run merged in time order (ties in table order: RSU,
/// wheelchair camera, drone camera, tracker).
pub fn streams(run: &Run) -> Vec<StreamSample> {
    let mut out = Vec::new();
    let mut seq = [0u64; 4];
    let mut prev: [Option<Kinematics>; 4] = [None; 4];
    for row in &run.rows {
        let cells = [
            (
                StreamSource::Onboard(Source::Range),
                row.sources[Source::Range],
            ),
            (
                StreamSource::Onboard(Source::WheelchairCamera),
                row.sources[Source::WheelchairCamera],
            ),
            (
                StreamSource::Onboard(Source::DroneCamera),
                row.sources[Source::DroneCamera],
            ),
            (StreamSource::Tracker, row.tracker),
        ];
        for (i, (src, cell)) in cells.into_iter().enumerate() {
            let Some(state) = cell.state else { continue };
            if cell.flag || prev[i] != Some(state) {
                out.push(StreamSample {
                    source: src,
                    seq: seq[i],
                    time: row.time(),
                    state,
                    observed: Observed::Car,
                });
                seq[i] += 1;
            }
            prev[i] = Some(state);
        }
    }
    out
}
