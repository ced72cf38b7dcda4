//! The danger function `g(d, v, a)` of the paper, and the verdict it implies.
//!
//! Two variants share one parameter set ([`DangerParams`]):
//!
//! * [`DangerVariant::Published`] is the function exactly as the authors'
//!   analysis code computed it. It exists to reproduce the paper's table and
//!   is **unsafe for live use**: below `1 - eps` (0.4 m) `ln(d + eps) <= 0`,
//!   so a car that is almost touching the wheelchair reads as safe.
//! * [`DangerVariant::Guarded`] is what the live agents decide with. At or
//!   below `min_distance` it reports the largest danger the function can
//!   take, it is finite everywhere, it never goes negative (a negative
//!   numerator would make danger *grow* with distance), and any non-finite
//!   input is [`Danger::Unknown`], which decides WAIT.
//!
//! This module knows nothing about sources, time or fusion.

use serde::{Deserialize, Serialize};

use crate::units::{Meters, MetersPerSecond, MetersPerSecond2};

/// The car's state as one source sees it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Kinematics {
    /// Distance between the wheelchair and the car.
    pub distance: Meters,
    /// Approach speed, positive when the car is closing in.
    pub speed: MetersPerSecond,
    /// Rate of change of the approach speed.
    pub acceleration: MetersPerSecond2,
}

/// Which form of the danger function to evaluate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DangerVariant {
    /// Exactly as published (for reproducing the paper; never for live use).
    Published,
    /// Safe for live use: saturates near the car, finite, never negative.
    #[default]
    Guarded,
}

/// Parameters of the danger function and of the decision threshold.
///
/// Defaults are those of the code that produced the paper's table.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DangerParams {
    /// Weight `k` of the acceleration term against the speed term.
    pub k: f64,
    /// Offset `eps` added to the distance inside the logarithm.
    pub eps: f64,
    /// Speed below which the car contributes nothing (`v_lo`, m/s).
    pub speed_low: f64,
    /// Speed from which the speed term saturates at 1 (`v_hi`, m/s).
    /// The paper's figure says 0.65; the published code uses 0.5.
    pub speed_high: f64,
    /// Acceleration magnitude below which it contributes nothing (m/s^2).
    pub accel_low: f64,
    /// Acceleration magnitude from which its term saturates at ±1 (m/s^2).
    pub accel_high: f64,
    /// Decision threshold `g*`: a danger at or above it means WAIT.
    pub threshold: f64,
    /// Guarded variant only: at or below this distance the danger is maximal.
    pub min_distance: f64,
}

impl Default for DangerParams {
    fn default() -> Self {
        DangerParams {
            k: 0.1,
            eps: 0.6,
            speed_low: 0.05,
            speed_high: 0.5,
            accel_low: 1.0,
            accel_high: 10.0,
            threshold: 1.0,
            min_distance: 0.5,
        }
    }
}

/// Why a parameter set was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParamsError {
    /// A parameter is NaN or infinite.
    #[error("danger parameter `{0}` must be a finite number")]
    NotFinite(&'static str),
    /// The knees are out of order.
    #[error("danger parameters need 0 <= speed_low < speed_high and 0 <= accel_low < accel_high")]
    KneesOutOfOrder,
    /// `k` or the threshold is not positive.
    #[error("danger parameters need k >= 0 and threshold > 0")]
    NotPositive,
    /// With this `min_distance`, `ln(d + eps)` is not positive just above it,
    /// so the guarded function could call a close car safe.
    #[error("min_distance + eps must exceed 1 (got {0}); otherwise ln(d + eps) <= 0 above min_distance and a close car reads as safe")]
    MinDistanceTooSmall(f64),
    /// The threshold is above the guarded function's maximum: a car at the
    /// minimum distance would be judged safe.
    #[error("threshold {threshold} exceeds the guarded maximum danger {max}: a car at min_distance would read as safe")]
    ThresholdUnreachable {
        /// The configured threshold.
        threshold: f64,
        /// The largest value the guarded function takes.
        max: f64,
    },
}

impl DangerParams {
    /// Checks that the guarded function built on these parameters can never
    /// call a car at or below `min_distance` safe.
    pub fn validate(&self) -> Result<(), ParamsError> {
        let named = [
            ("k", self.k),
            ("eps", self.eps),
            ("speed_low", self.speed_low),
            ("speed_high", self.speed_high),
            ("accel_low", self.accel_low),
            ("accel_high", self.accel_high),
            ("threshold", self.threshold),
            ("min_distance", self.min_distance),
        ];
        if let Some((name, _)) = named.iter().find(|(_, v)| !v.is_finite()) {
            return Err(ParamsError::NotFinite(name));
        }
        let ordered = 0.0 <= self.speed_low
            && self.speed_low < self.speed_high
            && 0.0 <= self.accel_low
            && self.accel_low < self.accel_high;
        if !ordered {
            return Err(ParamsError::KneesOutOfOrder);
        }
        if self.k < 0.0 || self.threshold <= 0.0 {
            return Err(ParamsError::NotPositive);
        }
        if self.min_distance + self.eps <= 1.0 {
            return Err(ParamsError::MinDistanceTooSmall(
                self.min_distance + self.eps,
            ));
        }
        let max = self.guarded_max();
        if self.threshold > max {
            return Err(ParamsError::ThresholdUnreachable {
                threshold: self.threshold,
                max,
            });
        }
        Ok(())
    }

    /// The largest value of the guarded function: full speed and full
    /// acceleration terms at `min_distance`.
    pub fn guarded_max(&self) -> f64 {
        (1.0 + self.k) / (self.min_distance + self.eps).ln()
    }

    /// The normalised speed term `v_hat(v)` in [0, 1].
    pub fn speed_term(&self, v: MetersPerSecond) -> f64 {
        let v = v.0;
        if v <= self.speed_low {
            0.0
        } else if v >= self.speed_high {
            1.0
        } else {
            (v - self.speed_low) / (self.speed_high - self.speed_low)
        }
    }

    /// The normalised acceleration term `a_hat(a)` in [-1, 1].
    pub fn accel_term(&self, a: MetersPerSecond2) -> f64 {
        let a = a.0;
        let span = self.accel_high - self.accel_low;
        if a <= -self.accel_high {
            -1.0
        } else if a <= -self.accel_low {
            (a + self.accel_low) / span
        } else if a <= self.accel_low {
            0.0
        } else if a <= self.accel_high {
            (a - self.accel_low) / span
        } else {
            1.0
        }
    }

    /// `g` as the published code computes it:
    /// `(v_hat + k·a_hat) · f(d + 1e-6)`, `f(x) = 1/ln(x + eps)` for `x > 0`, else 0.
    pub fn published(&self, s: &Kinematics) -> Danger {
        let x = s.distance.0 + 1e-6;
        let f = if x <= 0.0 {
            0.0
        } else {
            1.0 / (x + self.eps).ln()
        };
        let g = (self.speed_term(s.speed) + self.k * self.accel_term(s.acceleration)) * f;
        if g.is_nan() {
            Danger::Unknown
        } else {
            Danger::Level(g)
        }
    }

    /// `g` for live use; see the module documentation.
    pub fn guarded(&self, s: &Kinematics) -> Danger {
        if !(s.distance.is_finite() && s.speed.is_finite() && s.acceleration.is_finite()) {
            return Danger::Unknown;
        }
        if s.distance.0 <= self.min_distance {
            return Danger::Level(self.guarded_max());
        }
        let numerator =
            (self.speed_term(s.speed) + self.k * self.accel_term(s.acceleration)).max(0.0);
        Danger::Level(numerator / (s.distance.0 + self.eps).ln())
    }

    /// `g` of the chosen variant.
    pub fn danger(&self, variant: DangerVariant, s: &Kinematics) -> Danger {
        match variant {
            DangerVariant::Published => self.published(s),
            DangerVariant::Guarded => self.guarded(s),
        }
    }

    /// The verdict a danger value implies: CROSS only for a known danger
    /// strictly below the threshold.
    pub fn verdict(&self, g: Danger) -> Verdict {
        match g {
            Danger::Level(v) if v < self.threshold => Verdict::Cross,
            _ => Verdict::Wait,
        }
    }
}

/// A danger value, or the admission that there is none.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Danger {
    /// No value: a source has not delivered, an input was not a number, or a
    /// smoothing window is not yet full. Always decides WAIT.
    Unknown,
    /// A computed danger level (dimensionless; `>= threshold` is dangerous).
    Level(f64),
}

impl Danger {
    /// The level, if known.
    pub fn level(self) -> Option<f64> {
        match self {
            Danger::Level(v) => Some(v),
            Danger::Unknown => None,
        }
    }
}

/// The crossing decision.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Verdict {
    /// Crossing is judged safe now.
    Cross,
    /// Do not cross: danger at or above the threshold, or not known.
    Wait,
}

impl Verdict {
    /// True for [`Verdict::Wait`] (the positive class of the metrics: *dangerous*).
    pub fn is_wait(self) -> bool {
        self == Verdict::Wait
    }
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Verdict::Cross => "CROSS",
            Verdict::Wait => "WAIT",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn k(d: f64, v: f64, a: f64) -> Kinematics {
        Kinematics {
            distance: Meters(d),
            speed: MetersPerSecond(v),
            acceleration: MetersPerSecond2(a),
        }
    }

    #[test]
    fn speed_term_at_every_knee() {
        let p = DangerParams::default();
        let t = |v| p.speed_term(MetersPerSecond(v));
        assert_eq!(t(-1.0), 0.0);
        assert_eq!(t(0.05), 0.0);
        assert!((t(0.275) - 0.5).abs() < 1e-12);
        assert_eq!(t(0.5), 1.0);
        assert_eq!(t(3.0), 1.0);
        assert!(t(0.0500001) > 0.0);
        assert!(t(0.4999999) < 1.0);
    }

    #[test]
    fn accel_term_at_every_knee() {
        let p = DangerParams::default();
        let t = |a| p.accel_term(MetersPerSecond2(a));
        assert_eq!(t(-20.0), -1.0);
        assert_eq!(t(-10.0), -1.0);
        assert!((t(-5.5) + 0.5).abs() < 1e-12);
        assert_eq!(t(-1.0), 0.0);
        assert_eq!(t(0.0), 0.0);
        assert_eq!(t(1.0), 0.0);
        assert!((t(5.5) - 0.5).abs() < 1e-12);
        assert_eq!(t(10.0), 1.0);
        assert_eq!(t(10.0001), 1.0);
    }

    #[test]
    fn published_matches_the_formula() {
        let p = DangerParams::default();
        let g = p.published(&k(2.0, 0.5, 5.5)).level().unwrap();
        let expect = (1.0 + 0.1 * 0.5) / (2.0 + 1e-6 + 0.6f64).ln();
        assert!((g - expect).abs() < 1e-15);
        // x <= 0: f = 0.
        assert_eq!(p.published(&k(-1.0, 1.0, 0.0)), Danger::Level(0.0));
    }

    #[test]
    fn published_calls_a_car_closer_than_0_4_m_safe() {
        // The hazard the guarded variant exists for.
        let p = DangerParams::default();
        let g = p.published(&k(0.3, 1.0, 0.0)).level().unwrap();
        assert!(g < 0.0, "published g at 0.3 m is {g}");
        assert_eq!(p.verdict(Danger::Level(g)), Verdict::Cross);
        // ... and blows up just above 0.4 m.
        let near = p.published(&k(0.4 + 1e-4, 1.0, 0.0)).level().unwrap();
        assert!(near > 1000.0);
    }

    #[test]
    fn guarded_is_maximal_at_and_below_min_distance() {
        let p = DangerParams::default();
        let max = p.guarded_max();
        for d in [-3.0, 0.0, 0.3, 0.4, 0.5] {
            assert_eq!(p.guarded(&k(d, 0.0, -20.0)), Danger::Level(max));
            assert_eq!(p.verdict(p.guarded(&k(d, 0.0, -20.0))), Verdict::Wait);
        }
        assert!(p.guarded(&k(0.5001, 1.0, 20.0)).level().unwrap() <= max);
    }

    #[test]
    fn guarded_non_finite_is_unknown_and_waits() {
        let p = DangerParams::default();
        for s in [
            k(f64::NAN, 0.0, 0.0),
            k(1.0, f64::NAN, 0.0),
            k(1.0, 0.0, f64::INFINITY),
            k(f64::INFINITY, 0.0, 0.0),
        ] {
            assert_eq!(p.guarded(&s), Danger::Unknown);
        }
        assert_eq!(p.verdict(Danger::Unknown), Verdict::Wait);
    }

    #[test]
    fn threshold_is_dangerous_inclusive() {
        let p = DangerParams::default();
        assert_eq!(p.verdict(Danger::Level(1.0)), Verdict::Wait);
        assert_eq!(p.verdict(Danger::Level(0.999)), Verdict::Cross);
        assert_eq!(p.verdict(Danger::Level(f64::INFINITY)), Verdict::Wait);
    }

    #[test]
    fn validation_refuses_unsafe_parameters() {
        let ok = DangerParams::default();
        assert!(ok.validate().is_ok());
        let small = DangerParams {
            min_distance: 0.3,
            ..ok
        };
        assert!(matches!(
            small.validate(),
            Err(ParamsError::MinDistanceTooSmall(_))
        ));
        let high = DangerParams {
            threshold: 50.0,
            ..ok
        };
        assert!(matches!(
            high.validate(),
            Err(ParamsError::ThresholdUnreachable { .. })
        ));
        let nan = DangerParams { k: f64::NAN, ..ok };
        assert_eq!(nan.validate(), Err(ParamsError::NotFinite("k")));
        let knees = DangerParams {
            speed_high: 0.01,
            ..ok
        };
        assert_eq!(knees.validate(), Err(ParamsError::KneesOutOfOrder));
    }

    fn any_f64() -> impl Strategy<Value = f64> {
        prop_oneof![
            8 => -20.0f64..20.0,
            1 => Just(f64::NAN),
            1 => Just(f64::INFINITY),
            1 => Just(f64::NEG_INFINITY),
            1 => any::<f64>(),
        ]
    }

    proptest! {
        #[test]
        fn guarded_is_finite_or_unknown(d in any_f64(), v in any_f64(), a in any_f64()) {
            let p = DangerParams::default();
            match p.guarded(&k(d, v, a)) {
                Danger::Level(g) => prop_assert!(g.is_finite() && g >= 0.0),
                Danger::Unknown => prop_assert!(!(d.is_finite() && v.is_finite() && a.is_finite())),
            }
        }

        #[test]
        fn guarded_is_non_increasing_in_distance(d1 in -5.0f64..50.0, d2 in -5.0f64..50.0,
                                                 v in -5.0f64..5.0, a in -30.0f64..30.0) {
            let p = DangerParams::default();
            let (near, far) = if d1 <= d2 { (d1, d2) } else { (d2, d1) };
            let gn = p.guarded(&k(near, v, a)).level().unwrap();
            let gf = p.guarded(&k(far, v, a)).level().unwrap();
            prop_assert!(gn >= gf, "g({near}) = {gn} < g({far}) = {gf}");
        }

        #[test]
        fn guarded_never_safe_below_min_distance(d in -100.0f64..0.5, v in any_f64(), a in any_f64()) {
            let p = DangerParams::default();
            prop_assert_eq!(p.verdict(p.guarded(&k(d, v, a))), Verdict::Wait);
        }
    }
}
