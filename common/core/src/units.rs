//! Physical quantities with their units in the type.
//!
//! The decision core passes distances, speeds, accelerations and times
//! between many functions; wrapping each `f64` in a named type makes a
//! swapped argument a compile error instead of a wrong verdict. These are
//! plain newtypes: no checking happens here (validation is the job of the
//! wire decoder and the recording loader).

use serde::{Deserialize, Serialize};

macro_rules! quantity {
    ($(#[$doc:meta])* $name:ident, $unit:literal) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq, PartialOrd, Default, Serialize, Deserialize)]
        #[serde(transparent)]
        pub struct $name(pub f64);

        impl $name {
            /// The raw value, in
            #[doc = $unit]
            pub const fn get(self) -> f64 {
                self.0
            }
            /// True when the value is neither NaN nor infinite.
            pub fn is_finite(self) -> bool {
                self.0.is_finite()
            }
            /// The smaller of two values (`f64::min`: a NaN loses).
            pub fn min(self, other: Self) -> Self {
                $name(self.0.min(other.0))
            }
            /// The larger of two values (`f64::max`: a NaN loses).
            pub fn max(self, other: Self) -> Self {
                $name(self.0.max(other.0))
            }
        }

        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                write!(f, "{:.3} {}", self.0, $unit)
            }
        }
    };
}

quantity!(
    /// A distance in metres (between the wheelchair and the car).
    Meters, "m"
);
quantity!(
    /// An approach speed in metres per second, positive when closing.
    MetersPerSecond, "m/s"
);
quantity!(
    /// An acceleration in metres per second squared.
    MetersPerSecond2, "m/s^2"
);
quantity!(
    /// A duration or a time offset in seconds.
    Seconds, "s"
);

/// A point in time: nanoseconds since the UNIX epoch on the robots' shared
/// (PTP/NTP-synchronised) clock, or since the start of a recording.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default, Serialize, Deserialize,
)]
#[serde(transparent)]
pub struct TimeNs(pub i64);

impl TimeNs {
    /// From seconds, rounded to the nearest nanosecond.
    pub fn from_secs(s: f64) -> Self {
        TimeNs((s * 1e9).round() as i64)
    }
    /// As seconds.
    pub fn as_secs(self) -> f64 {
        self.0 as f64 * 1e-9
    }
    /// `self - earlier`, in seconds (widened: never wraps). A difference
    /// within the `i64` range converts from `i64` (the same rounding as from
    /// `i128`, without the slow wide conversion).
    pub fn since(self, earlier: TimeNs) -> Seconds {
        let ns = match self.0.checked_sub(earlier.0) {
            Some(ns) => ns as f64,
            None => (i128::from(self.0) - i128::from(earlier.0)) as f64,
        };
        Seconds(ns * 1e-9)
    }
    /// `self - earlier` in nanoseconds, saturating at the `i64` range.
    pub fn saturating_since(self, earlier: TimeNs) -> i64 {
        self.0.saturating_sub(earlier.0)
    }
    /// `self + ns`, saturating at the `i64` range.
    pub fn saturating_add_ns(self, ns: i64) -> TimeNs {
        TimeNs(self.0.saturating_add(ns))
    }
}

/// A signed duration or clock offset in nanoseconds (offsets between two
/// robots' clocks may be negative).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default, Serialize, Deserialize,
)]
#[serde(transparent)]
pub struct Nanos(pub i64);

impl Nanos {
    /// The magnitude (saturating at `i64::MAX`).
    pub fn abs(self) -> Nanos {
        Nanos(self.0.saturating_abs())
    }
    /// In milliseconds.
    pub fn as_ms(self) -> f64 {
        self.0 as f64 * 1e-6
    }
}

/// Length of one decision tick: the published pipeline resamples to 100 Hz.
pub const TICK_NS: i64 = 10_000_000;

/// Index of a 10 ms tick on the shared grid (tick `n` covers `((n-1)·10 ms, n·10 ms]`).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default, Serialize, Deserialize,
)]
#[serde(transparent)]
pub struct Tick(pub i64);

impl Tick {
    /// The tick a sample stamped `t` belongs to: stamps are rounded *up* to
    /// the next 10 ms boundary, as the published resampling did, so a sample
    /// is never used before the instant it was taken.
    pub fn containing(t: TimeNs) -> Tick {
        Tick(t.0.div_euclid(TICK_NS) + i64::from(t.0.rem_euclid(TICK_NS) != 0))
    }
    /// The end instant of this tick (the moment its decision refers to),
    /// saturating at the `i64` range.
    pub fn time(self) -> TimeNs {
        TimeNs(self.0.saturating_mul(TICK_NS))
    }
    /// The tick `n` ticks later (saturating).
    pub fn plus(self, n: i64) -> Tick {
        Tick(self.0.saturating_add(n))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stamps_round_up_to_the_next_tick() {
        assert_eq!(Tick::containing(TimeNs(0)), Tick(0));
        assert_eq!(Tick::containing(TimeNs(1)), Tick(1));
        assert_eq!(Tick::containing(TimeNs(TICK_NS)), Tick(1));
        assert_eq!(Tick::containing(TimeNs(TICK_NS + 1)), Tick(2));
        assert_eq!(Tick::containing(TimeNs(-1)), Tick(0));
        assert_eq!(Tick(7).time(), TimeNs(70_000_000));
        // Extremes saturate instead of wrapping.
        assert_eq!(Tick(i64::MAX).time(), TimeNs(i64::MAX));
        assert_eq!(Tick(i64::MAX).plus(1), Tick(i64::MAX));
        assert_eq!(
            TimeNs(i64::MAX).saturating_since(TimeNs(i64::MIN)),
            i64::MAX
        );
        assert!(TimeNs(i64::MAX).since(TimeNs(i64::MIN)).0 > 1.8e10);
    }

    #[test]
    fn since_is_the_wide_difference_rounded_once() {
        let wide = |a: i64, b: i64| (i128::from(a) - i128::from(b)) as f64 * 1e-9;
        let (max, min) = (i64::MAX, i64::MIN);
        for (a, b) in [
            (0, 0),
            (10_000_000, 0),
            (0, 10_000_000),
            ((1 << 53) + 1, 0),
            (max, 0),
            (0, max),
            (-1, max),
            (max, -1),
            (max, min),
            (min, max),
            (min, 1),
        ] {
            let got = TimeNs(a).since(TimeNs(b)).0;
            assert_eq!(got.to_bits(), wide(a, b).to_bits(), "{a} - {b}");
        }
    }
}
