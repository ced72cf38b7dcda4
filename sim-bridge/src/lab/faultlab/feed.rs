//! What the laboratory feeds the agents: the sample streams of one run,
//! on the recording clock, with the truth (tracker stream) alongside.
//!
//! * `steady`: a standing car 3 m away, every source at its nominal rate.
//!   It tests staleness only: modes and sample counts are exact to read.
//! * `passing`, `braking` (seeded): the simulator's scene
//!   ([`crossing_data::scenario`]), its tracker truth delivered by *every*
//!   source at its nominal rate (RSU 10 Hz, cameras and tracker 30 Hz).
//!   The car moves, so the truth becomes dangerous and safe again and the
//!   truth-based invariant (no unsafe CROSS) is exercised. The simulated
//!   sensors' own view limits (the drone camera sees 1.1 m) are left out on
//!   purpose: the laboratory tests the network, and the drone must deliver
//!   through the whole fault window for the degradation and recovery
//!   bounds to be measurable; the sensor models are scored elsewhere
//!   (`crossing_data::safety_cases`).
//! * `FILE.csv`: a recorded run's streams as recorded (as `replay`
//!   publishes them); bounds that need a delivering drone apply only when
//!   it delivered just before the fault.

use std::path::PathBuf;

use anyhow::{bail, Result};
use crossing_core::danger::Kinematics;
use crossing_core::{Meters, MetersPerSecond, MetersPerSecond2, Source, TimeNs};
use crossing_data::replay_streams::{streams, StreamSample, StreamSource};
use crossing_data::scenario::{simulate, ScenarioConfig, ScenarioKind};

/// A feed of the laboratory.
#[derive(Debug, Clone, PartialEq)]
pub enum Feed {
    /// The standing car.
    Steady,
    /// A moving-car scene of the simulator.
    Scene {
        /// Which scene (passing or braking).
        kind: ScenarioKind,
        /// Its seed.
        seed: u64,
    },
    /// A recorded table (dataset CSV layout).
    Csv(PathBuf),
}

/// Nominal period of each stream (ns).
const STREAMS: [(StreamSource, i64); 4] = [
    (StreamSource::Onboard(Source::Range), 100_000_000),
    (StreamSource::Onboard(Source::WheelchairCamera), 33_333_333),
    (StreamSource::Onboard(Source::DroneCamera), 33_333_333),
    (StreamSource::Tracker, 33_333_333),
];

/// What `--feed` names: a feed before its seed is known.
#[derive(Debug, Clone, PartialEq)]
pub enum FeedSpec {
    /// `steady`.
    Steady,
    /// `passing` or `braking`.
    Scene(ScenarioKind),
    /// A recorded `FILE.csv` (it must exist).
    Csv(PathBuf),
}

impl std::str::FromStr for FeedSpec {
    type Err = anyhow::Error;
    /// `steady`, `passing`, `braking`, or the path of an existing `.csv` file.
    fn from_str(s: &str) -> Result<FeedSpec> {
        Ok(match s {
            "steady" => FeedSpec::Steady,
            "passing" => FeedSpec::Scene(ScenarioKind::Passing),
            "braking" => FeedSpec::Scene(ScenarioKind::Braking),
            p if p.ends_with(".csv") => {
                let p = PathBuf::from(p);
                if !p.is_file() {
                    bail!("--feed {}: no such file", p.display());
                }
                FeedSpec::Csv(p)
            }
            other => bail!("--feed `{other}`: expected steady, passing, braking or FILE.csv"),
        })
    }
}

impl Feed {
    /// The feed `spec` names, a scene with `seed`.
    pub fn new(spec: FeedSpec, seed: u64) -> Feed {
        match spec {
            FeedSpec::Steady => Feed::Steady,
            FeedSpec::Scene(kind) => Feed::Scene { kind, seed },
            FeedSpec::Csv(p) => Feed::Csv(p),
        }
    }

    /// `steady`, `passing`, `braking`, or a path ending in `.csv` (see [`FeedSpec`]).
    pub fn parse(s: &str, seed: u64) -> Result<Feed> {
        Ok(Feed::new(s.parse()?, seed))
    }

    /// Short label for reports (`steady`, `passing:seed=3`, the file name).
    pub fn label(&self) -> String {
        match self {
            Feed::Steady => "steady".into(),
            Feed::Scene { kind, seed } => format!("{kind}:seed={seed}"),
            Feed::Csv(p) => p.display().to_string(),
        }
    }

    /// The feed's argument on the command line of the feeding process.
    pub fn arg(&self) -> String {
        match self {
            Feed::Steady => "steady".into(),
            Feed::Scene { kind, .. } => kind.name().into(),
            Feed::Csv(p) => p.display().to_string(),
        }
    }

    /// Whether the drone delivers throughout (the timing bounds need it).
    pub fn drone_always_delivers(&self) -> bool {
        !matches!(self, Feed::Csv(_))
    }

    /// The streams for `duration_s` of stream time (a CSV: its own length).
    pub fn samples(&self, duration_s: f64) -> Result<Vec<StreamSample>> {
        let duration_s = duration_s.clamp(0.0, 3600.0);
        Ok(match self {
            Feed::Steady => {
                let k = Kinematics {
                    distance: Meters(3.0),
                    speed: MetersPerSecond(0.0),
                    acceleration: MetersPerSecond2(0.0),
                };
                nominal(duration_s, |_| k)
            }
            Feed::Scene { kind, seed } => {
                let mut cfg = ScenarioConfig::new(*kind, *seed);
                cfg.duration_s = duration_s.max(0.1);
                let sc = simulate(&cfg);
                let truth: Vec<(TimeNs, Kinematics)> = streams(&sc.run)
                    .into_iter()
                    .filter(|s| s.source == StreamSource::Tracker)
                    .map(|s| (s.time, s.state))
                    .collect();
                if truth.is_empty() {
                    bail!("scene {} has no truth", cfg.label());
                }
                // Sample and hold: the newest truth at or before each instant.
                nominal(duration_s, |t| {
                    let i = truth.partition_point(|(tt, _)| *tt <= t);
                    truth[i.saturating_sub(1)].1
                })
            }
            Feed::Csv(p) => streams(&crossing_data::dataset::load(p)?),
        })
    }
}

/// Every stream at its nominal period from 0 to `duration_s`, stamps on
/// whole milliseconds (as a 1 kHz sensor clock would), state from `at`.
fn nominal(duration_s: f64, at: impl Fn(TimeNs) -> Kinematics) -> Vec<StreamSample> {
    let end = (duration_s * 1e9) as i64;
    let mut out = Vec::new();
    for (src, period) in STREAMS {
        let mut seq = 0;
        let mut t = 0;
        while t <= end {
            let time = TimeNs(t / 1_000_000 * 1_000_000);
            out.push(StreamSample {
                source: src,
                seq,
                time,
                state: at(time),
                observed: crossing_core::policy::Observed::Car,
            });
            seq += 1;
            t += period;
        }
    }
    out.sort_by_key(|s| s.time.0);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crossing_core::danger::DangerParams;

    #[test]
    fn scenes_move_and_become_dangerous_then_safe() {
        let p = DangerParams::default();
        for kind in ["passing", "braking"] {
            let f = Feed::parse(kind, 1).unwrap();
            let s = f.samples(11.0).unwrap();
            let drone = s
                .iter()
                .filter(|x| x.source == StreamSource::Onboard(Source::DroneCamera))
                .count();
            assert!(
                drone > 300,
                "{kind}: the drone delivers throughout ({drone})"
            );
            let dangerous: Vec<bool> = s
                .iter()
                .filter(|x| x.source == StreamSource::Tracker)
                .map(|x| p.guarded(&x.state).level().is_none_or(|g| g >= p.threshold))
                .collect();
            assert!(dangerous.iter().any(|d| *d), "{kind}: some danger");
            assert!(dangerous.iter().any(|d| !*d), "{kind}: some safety");
        }
        assert!(Feed::parse("nowhere.csv", 1).is_err());
        assert!(Feed::parse("meteor", 1).is_err());
    }
}
