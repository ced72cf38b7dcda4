//! Admission of samples before they touch any arithmetic of the estimator.
//!
//! Every measurement the [`crate::policy::Decider`] receives passes three
//! gates, in this order, and a refusal at any of them is counted by reason
//! ([`Rejection`]):
//!
//! 1. **values** ([`check_value`]): finite, non-negative distance; finite
//!    rates; the distance within what the sensor can physically report
//!    ([`Plausibility`]: the RSU's range, a camera's calibration and its
//!    smallest usable box); sender-supplied speed and acceleration bounded;
//! 2. **time** ([`check_time`]): the stamp within a window of the receiver's
//!    clock `now` (not older than `max_age`, not further ahead than the
//!    allowed skew), computed in `i128` so that no stamp can wrap; the
//!    sample's *admitted time* is `min(stamp, now)`, so a stamp from the
//!    future buys no freshness;
//! 3. **order** ([`StreamOrder`]): per source, admitted times strictly
//!    increase. The sequence number is used only to spot a duplicate within
//!    one epoch: no value of it (`u64::MAX` included) can block a stream,
//!    and a new epoch is simply a sample with a newer time.
//!
//! Pure: no clock reads, no allocation.

use serde::{Deserialize, Serialize};

use crate::measurement::{Measurement, Observed, Rejection};
use crate::source::Source;
use crate::units::TimeNs;

/// What each sensor can physically report, from its specification. A value
/// outside is not a car: it is refused and counted.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Plausibility {
    /// Largest distance the RSU reports (m). Its infrared sensors reach
    /// 10 m; a larger reading is background, not a car.
    pub range_max_m: f64,
    /// Width of the object the cameras' triangle similarity assumes (m).
    pub object_width_m: f64,
    /// Focal length of the wheelchair camera (px; RoboMaster: 1400).
    pub wheelchair_camera_focal_px: f64,
    /// Focal length of the drone camera (px; RoboMaster: 1400).
    pub drone_camera_focal_px: f64,
    /// Smallest bounding box (px) a detection is trusted at. With the
    /// defaults a camera's largest distance is 0.24 · 1400 / 16 = 21 m, far
    /// beyond what the cameras see; a 1-px box (336 m) is refused.
    pub min_box_px: f64,
    /// Largest magnitude of a sender-supplied approach speed (m/s). The
    /// published estimator clips at 3.5 m/s.
    pub max_speed_mps: f64,
    /// Largest magnitude of a sender-supplied acceleration (m/s²). The
    /// published estimator's `Δv/Δt` over two 30 Hz frames reaches
    /// 3.5 / 0.02 = 175 m/s².
    pub max_accel_mps2: f64,
}

impl Default for Plausibility {
    fn default() -> Self {
        Plausibility {
            range_max_m: 10.0,
            object_width_m: 0.24,
            wheelchair_camera_focal_px: 1400.0,
            drone_camera_focal_px: 1400.0,
            min_box_px: 16.0,
            max_speed_mps: 5.0,
            max_accel_mps2: 250.0,
        }
    }
}

impl Plausibility {
    /// The largest distance source `s` can report (m).
    pub fn max_distance(&self, s: Source) -> f64 {
        match s {
            Source::Range => self.range_max_m,
            Source::WheelchairCamera => {
                self.object_width_m * self.wheelchair_camera_focal_px / self.min_box_px
            }
            Source::DroneCamera => {
                self.object_width_m * self.drone_camera_focal_px / self.min_box_px
            }
        }
    }

    /// Whether every bound is a finite positive number.
    pub fn is_valid(&self) -> bool {
        [
            self.range_max_m,
            self.object_width_m,
            self.wheelchair_camera_focal_px,
            self.drone_camera_focal_px,
            self.min_box_px,
            self.max_speed_mps,
            self.max_accel_mps2,
        ]
        .iter()
        .all(|v| v.is_finite() && *v > 0.0)
    }
}

/// Gate 1: the values of `m`.
pub fn check_value(m: &Measurement, p: &Plausibility) -> Result<(), Rejection> {
    let finite_rates = m.kinematics.is_none_or(|k| {
        k.speed.is_finite() && k.acceleration.is_finite() && k.distance.is_finite()
    });
    let d_ok = |d: f64| d.is_finite() && d >= 0.0;
    if !(d_ok(m.distance.0) && finite_rates && m.kinematics.is_none_or(|k| d_ok(k.distance.0))) {
        return Err(Rejection::BadValue);
    }
    // A clear observation places no car: rates on it are a malformed claim.
    if m.observed == Observed::Clear && m.kinematics.is_some() {
        return Err(Rejection::BadValue);
    }
    let max_d = p.max_distance(m.source);
    if m.distance.0 > max_d || m.kinematics.is_some_and(|k| k.distance.0 > max_d) {
        return Err(Rejection::Implausible);
    }
    if let Some(k) = m.kinematics {
        if k.speed.0.abs() > p.max_speed_mps || k.acceleration.0.abs() > p.max_accel_mps2 {
            return Err(Rejection::ImplausibleRate);
        }
    }
    Ok(())
}

/// Gate 2: the stamp against the receiver's clock. Returns the admitted time
/// `min(stamp, now)`. Computed in `i128`: no stamp can wrap.
pub fn check_time(
    stamp: TimeNs,
    now: TimeNs,
    max_age_ns: i64,
    max_future_ns: i64,
) -> Result<TimeNs, Rejection> {
    let ahead = i128::from(stamp.0) - i128::from(now.0);
    if ahead > i128::from(max_future_ns) {
        return Err(Rejection::FromTheFuture);
    }
    if -ahead > i128::from(max_age_ns) {
        return Err(Rejection::TooOld);
    }
    Ok(stamp.min(now))
}

/// Gate 3: per-source order of admitted samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct StreamOrder {
    last: Option<(u64, u64, TimeNs)>,
}

impl StreamOrder {
    /// Whether a sample of `epoch`/`seq` admitted at `time` may follow.
    pub fn check(&self, epoch: u64, seq: u64, time: TimeNs) -> Result<(), Rejection> {
        match self.last {
            Some((e, s, _)) if e == epoch && s == seq => Err(Rejection::Duplicate),
            Some((_, _, t)) if time <= t => Err(Rejection::OutOfOrder),
            _ => Ok(()),
        }
    }
    /// Records an admitted sample.
    pub fn record(&mut self, epoch: u64, seq: u64, time: TimeNs) {
        self.last = Some((epoch, seq, time));
    }
    /// Forgets everything (after a clock fault).
    pub fn reset(&mut self) {
        self.last = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::danger::Kinematics;
    use crate::units::{Meters, MetersPerSecond, MetersPerSecond2};

    fn m(source: Source, d: f64) -> Measurement {
        Measurement {
            source,
            epoch: 1,
            seq: 1,
            time: TimeNs(0),
            distance: Meters(d),
            kinematics: None,
            observed: crate::measurement::Observed::Car,
        }
    }

    #[test]
    fn implausible_distances_are_refused_per_sensor() {
        let p = Plausibility::default();
        assert_eq!(check_value(&m(Source::Range, 9.9), &p), Ok(()));
        assert_eq!(
            check_value(&m(Source::Range, 10.5), &p),
            Err(Rejection::Implausible)
        );
        assert!((p.max_distance(Source::DroneCamera) - 21.0).abs() < 1e-9);
        assert_eq!(check_value(&m(Source::DroneCamera, 20.0), &p), Ok(()));
        assert_eq!(
            check_value(&m(Source::DroneCamera, 336.0), &p),
            Err(Rejection::Implausible)
        );
        let mut x = m(Source::DroneCamera, 1.0);
        x.kinematics = Some(Kinematics {
            distance: Meters(1.0),
            speed: MetersPerSecond(40.0),
            acceleration: MetersPerSecond2(0.0),
        });
        assert_eq!(check_value(&x, &p), Err(Rejection::ImplausibleRate));
        x.kinematics = Some(Kinematics {
            distance: Meters(1.0),
            speed: MetersPerSecond(1.0),
            acceleration: MetersPerSecond2(1e4),
        });
        assert_eq!(check_value(&x, &p), Err(Rejection::ImplausibleRate));
        assert_eq!(
            check_value(&m(Source::Range, f64::NAN), &p),
            Err(Rejection::BadValue)
        );
    }

    #[test]
    fn time_window_never_wraps_and_future_is_clamped() {
        let (age, fut) = (1_000_000_000, 5_000_000);
        let now = TimeNs(10_000_000_000);
        assert_eq!(
            check_time(TimeNs(i64::MIN), now, age, fut),
            Err(Rejection::TooOld)
        );
        assert_eq!(
            check_time(TimeNs(i64::MAX), now, age, fut),
            Err(Rejection::FromTheFuture)
        );
        assert_eq!(
            check_time(TimeNs(i64::MIN), TimeNs(i64::MAX), i64::MAX, i64::MAX),
            Err(Rejection::TooOld)
        );
        let ahead = TimeNs(now.0 + 4_000_000);
        assert_eq!(
            check_time(ahead, now, age, fut),
            Ok(now),
            "age from arrival"
        );
        let past = TimeNs(now.0 - 3);
        assert_eq!(check_time(past, now, age, fut), Ok(past));
    }

    #[test]
    fn no_sequence_number_blocks_a_stream() {
        let mut o = StreamOrder::default();
        o.record(1, u64::MAX, TimeNs(10));
        assert_eq!(o.check(1, u64::MAX, TimeNs(20)), Err(Rejection::Duplicate));
        assert_eq!(o.check(1, 0, TimeNs(20)), Ok(()), "seq does not order");
        assert_eq!(o.check(1, 5, TimeNs(10)), Err(Rejection::OutOfOrder));
        assert_eq!(o.check(2, 0, TimeNs(11)), Ok(()), "new epoch, newer time");
        assert_eq!(o.check(2, 0, TimeNs(9)), Err(Rejection::OutOfOrder));
    }
}
