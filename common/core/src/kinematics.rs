//! Per-sensor kinematics as a streaming estimator: one distance sample in,
//! the source's smoothed distance, approach speed and acceleration out.
//!
//! This is the published per-source processing (see
//! `published-pipeline.md`): raw samples less than 10 ms apart are merged
//! into their mean; distances are smoothed by a trailing mean of the last
//! few samples (5 for the RSU, 2 for the cameras); the approach speed is
//! `-(Δd)/(Δt)` between consecutive smoothed samples, clipped to
//! `[0, 3.5]` m/s; the acceleration is `Δv/Δt`. It knows nothing of ticks,
//! fusion or staleness.

use serde::{Deserialize, Serialize};

use crate::danger::Kinematics;
use crate::source::Source;
use crate::units::{Meters, MetersPerSecond, MetersPerSecond2, TimeNs};

/// The robots' top speed, the upper clip of every approach speed (m/s).
pub const MAX_APPROACH_SPEED: f64 = 3.5;

/// Most samples a smoothing window may hold.
pub const MAX_WINDOW: usize = 16;

/// Settings of one source's estimator.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EstimatorConfig {
    /// Trailing-mean length in samples (1 = no smoothing; at most [`MAX_WINDOW`]).
    pub window: usize,
    /// Samples closer together than this are one measurement (ns).
    pub merge_within_ns: i64,
}

impl EstimatorConfig {
    /// The published settings for a source: 5 samples for the RSU, 2 for cameras.
    pub fn published(s: Source) -> Self {
        EstimatorConfig {
            window: if s == Source::Range { 5 } else { 2 },
            merge_within_ns: 10_000_000,
        }
    }
}

/// Why a sample was refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum SampleError {
    /// NaN, infinite or negative distance.
    #[error("distance is not a finite non-negative number")]
    BadDistance,
    /// Older than the previous sample.
    #[error("sample is older than the previous one")]
    OutOfOrder,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Smoothed {
    time: TimeNs,
    distance: f64,
    speed: f64,
}

/// The streaming estimator of one source.
#[derive(Debug, Clone, PartialEq)]
pub struct KinematicsEstimator {
    cfg: EstimatorConfig,
    /// Raw (merged) distances, newest last; `len` of them are valid.
    raw: [f64; MAX_WINDOW],
    len: usize,
    /// The measurement being merged: first stamp, sum, count.
    group: Option<(TimeNs, f64, u32)>,
    /// Smoothed state after the last *closed* measurement, and the one before it.
    prev: Option<Smoothed>,
    prev_accel: f64,
}

impl KinematicsEstimator {
    /// A new estimator with no history.
    pub fn new(mut cfg: EstimatorConfig) -> Self {
        cfg.window = cfg.window.clamp(1, MAX_WINDOW);
        KinematicsEstimator {
            cfg,
            raw: [0.0; MAX_WINDOW],
            len: 0,
            group: None,
            prev: None,
            prev_accel: 0.0,
        }
    }

    /// Takes one raw distance sample and returns the source's current state.
    /// A sample within the merge interval of the previous one revises the
    /// previous estimate instead of making a new one.
    pub fn push(&mut self, time: TimeNs, distance: Meters) -> Result<Kinematics, SampleError> {
        if !(distance.0.is_finite() && distance.0 >= 0.0) {
            return Err(SampleError::BadDistance);
        }
        match self.group {
            Some((t0, sum, n)) if time.saturating_since(t0) < self.cfg.merge_within_ns => {
                if time < t0 {
                    return Err(SampleError::OutOfOrder);
                }
                self.group = Some((t0, sum + distance.0, n + 1));
            }
            Some((t0, _, _)) if time < t0 => return Err(SampleError::OutOfOrder),
            Some(_) => {
                self.close_group();
                self.group = Some((time, distance.0, 1));
            }
            None => self.group = Some((time, distance.0, 1)),
        }
        Ok(self.current())
    }

    /// Folds the open measurement into the history.
    fn close_group(&mut self) {
        if let Some((t, sum, n)) = self.group.take() {
            let s = self.evaluate(t, sum / f64::from(n));
            self.push_raw(sum / f64::from(n));
            self.prev_accel = s.1;
            self.prev = Some(s.0);
        }
    }

    fn push_raw(&mut self, d: f64) {
        if self.len == self.cfg.window {
            self.raw.copy_within(1..self.len, 0);
            self.len -= 1;
        }
        self.raw[self.len] = d;
        self.len += 1;
    }

    /// Smoothed state and acceleration if measurement `d` at `t` were the newest.
    fn evaluate(&self, t: TimeNs, d: f64) -> (Smoothed, f64) {
        let keep = self.len.min(self.cfg.window - 1);
        let older = &self.raw[self.len - keep..self.len];
        let distance = (older.iter().sum::<f64>() + d) / (keep + 1) as f64;
        match self.prev {
            None => (
                Smoothed {
                    time: t,
                    distance,
                    speed: 0.0,
                },
                0.0,
            ),
            Some(p) => {
                let dt = t.since(p.time).0;
                let speed = (-(distance - p.distance) / dt).clamp(0.0, MAX_APPROACH_SPEED);
                (
                    Smoothed {
                        time: t,
                        distance,
                        speed,
                    },
                    (speed - p.speed) / dt,
                )
            }
        }
    }

    /// The state including the open measurement.
    fn current(&self) -> Kinematics {
        let (t, sum, n) = self.group.expect("called after a push");
        let (s, a) = self.evaluate(t, sum / f64::from(n));
        Kinematics {
            distance: Meters(s.distance),
            speed: MetersPerSecond(s.speed),
            acceleration: MetersPerSecond2(a),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn est(window: usize) -> KinematicsEstimator {
        KinematicsEstimator::new(EstimatorConfig {
            window,
            merge_within_ns: 10_000_000,
        })
    }

    fn ms(t: i64) -> TimeNs {
        TimeNs(t * 1_000_000)
    }

    #[test]
    fn constant_approach_gives_its_speed_and_no_acceleration() {
        let mut e = est(1);
        let mut last = None;
        for i in 0..10 {
            last = Some(e.push(ms(100 * i), Meters(5.0 - 0.1 * i as f64)).unwrap());
        }
        let k = last.unwrap();
        assert!((k.speed.0 - 1.0).abs() < 1e-9);
        assert!(k.acceleration.0.abs() < 1e-6);
    }

    #[test]
    fn trailing_mean_of_the_last_n() {
        let mut e = est(2);
        e.push(ms(0), Meters(4.0)).unwrap();
        let k = e.push(ms(100), Meters(2.0)).unwrap();
        assert_eq!(k.distance, Meters(3.0));
        // speed: (4 - 3) / 0.1 = 10, clipped to 3.5.
        assert_eq!(k.speed.0, MAX_APPROACH_SPEED);
        let k = e.push(ms(200), Meters(2.0)).unwrap();
        assert_eq!(k.distance, Meters(2.0));
    }

    #[test]
    fn close_samples_merge_into_their_mean() {
        let mut e = est(1);
        e.push(ms(0), Meters(3.0)).unwrap();
        let a = e.push(ms(100), Meters(2.0)).unwrap();
        let b = e.push(ms(105), Meters(2.2)).unwrap();
        assert_eq!(a.distance, Meters(2.0));
        assert!((b.distance.0 - 2.1).abs() < 1e-12);
        assert_eq!(
            b.speed.0, MAX_APPROACH_SPEED,
            "9 m/s from 3.0 to 2.1 m, clipped"
        );
        let c = e.push(ms(200), Meters(2.0)).unwrap();
        assert!((c.speed.0 - 1.0).abs() < 1e-9, "from the merged 2.1 m");
    }

    #[test]
    fn receding_car_has_zero_speed_and_bad_samples_are_refused() {
        let mut e = est(1);
        e.push(ms(0), Meters(1.0)).unwrap();
        assert_eq!(e.push(ms(100), Meters(2.0)).unwrap().speed.0, 0.0);
        assert_eq!(
            e.push(ms(150), Meters(f64::NAN)),
            Err(SampleError::BadDistance)
        );
        assert_eq!(e.push(ms(150), Meters(-1.0)), Err(SampleError::BadDistance));
        assert_eq!(e.push(ms(50), Meters(1.0)), Err(SampleError::OutOfOrder));
    }
}
