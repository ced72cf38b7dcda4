//! The live policy's configuration ([`PolicyConfig`], `[policy]` in the
//! agent's TOML file) and its validation: a configuration that would weaken
//! a guarantee of the policy is refused with a [`ConfigError`].

use serde::{Deserialize, Serialize};

use crate::admission::Plausibility;
use crate::clock_offset::ClockPolicy;
use crate::danger::{DangerParams, DangerVariant, ParamsError};
use crate::fusion::FusionMethod;
use crate::kinematics::MAX_APPROACH_SPEED;
use crate::source::Source;
use crate::tracking::TrackingConfig;

/// What the wheelchair falls back to when the drone is lost.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "policy")]
pub enum Degraded {
    /// Decide on one local source's own danger (the RSU by default: the
    /// table's most accurate single source). Every other fresh source can
    /// still veto.
    Single {
        /// The source (must not be the drone).
        source: Source,
    },
    /// Fuse the wheelchair's own two sensors with the configured method.
    Local,
}

impl Default for Degraded {
    fn default() -> Self {
        Degraded::Single {
            source: Source::Range,
        }
    }
}

/// Source `s`'s value among three per-source milliseconds, in nanoseconds.
fn ms_of(s: Source, range_ms: u32, wheelchair_camera_ms: u32, drone_camera_ms: u32) -> i64 {
    i64::from(match s {
        Source::Range => range_ms,
        Source::WheelchairCamera => wheelchair_camera_ms,
        Source::DroneCamera => drone_camera_ms,
    }) * 1_000_000
}

/// Staleness deadlines per source, in milliseconds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Deadlines {
    /// RSU (10 Hz nominal; longer than its usual gaps of up to 330 ms).
    pub range_ms: u32,
    /// Wheelchair camera (30 Hz: three frames).
    pub wheelchair_camera_ms: u32,
    /// Drone camera (30 Hz: three frames).
    pub drone_camera_ms: u32,
}

impl Default for Deadlines {
    fn default() -> Self {
        Deadlines {
            range_ms: 350,
            wheelchair_camera_ms: 100,
            drone_camera_ms: 100,
        }
    }
}

impl Deadlines {
    /// The deadline of `s` in nanoseconds.
    pub fn of(&self, s: Source) -> i64 {
        ms_of(
            s,
            self.range_ms,
            self.wheelchair_camera_ms,
            self.drone_camera_ms,
        )
    }

    /// The longest deadline, in nanoseconds.
    pub fn max_ns(&self) -> i64 {
        Source::ALL
            .map(|s| self.of(s))
            .into_iter()
            .max()
            .unwrap_or(0)
    }
}

/// Per source, the longest interval between two samples across which a
/// speed still counts as known, in milliseconds (`[policy.speed_intervals]`).
///
/// A speed from differences (the published estimator's, or a sender's)
/// divides the change of a trailing mean by the last interval alone: after
/// a long interval it is biased low, and a low speed makes a close car look
/// safe (docs/safety.md, rule 4). So the sample after such an interval supports no
/// CROSS; its speed still vetoes (the true speed is higher, not lower).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SpeedIntervals {
    /// RSU (10 Hz nominal: one and a half periods).
    pub range_ms: u32,
    /// Wheelchair camera (30 Hz nominal: one and a half frames).
    pub wheelchair_camera_ms: u32,
    /// Drone camera (30 Hz nominal: one and a half frames).
    pub drone_camera_ms: u32,
}

impl Default for SpeedIntervals {
    fn default() -> Self {
        SpeedIntervals {
            range_ms: 150,
            wheelchair_camera_ms: 50,
            drone_camera_ms: 50,
        }
    }
}

impl SpeedIntervals {
    /// The interval of `s` in nanoseconds.
    pub fn of(&self, s: Source) -> i64 {
        ms_of(
            s,
            self.range_ms,
            self.wheelchair_camera_ms,
            self.drone_camera_ms,
        )
    }
}

/// Per source, the longest age at which a sample may still support CROSS,
/// in milliseconds (`[policy.support_ages]`): twice the nominal period.
///
/// An honest sensor reports every period; a sample older than two periods
/// means its source has gone quiet, and silence is no evidence of a clear
/// road (docs/safety.md, rule 7). Such a sample still vetoes while fresh.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SupportAges {
    /// RSU (10 Hz nominal: two periods).
    pub range_ms: u32,
    /// Wheelchair camera (30 Hz nominal: two frames).
    pub wheelchair_camera_ms: u32,
    /// Drone camera (30 Hz nominal: two frames).
    pub drone_camera_ms: u32,
}

impl Default for SupportAges {
    fn default() -> Self {
        SupportAges {
            range_ms: 200,
            wheelchair_camera_ms: 67,
            drone_camera_ms: 67,
        }
    }
}

impl SupportAges {
    /// The age bound of `s` in nanoseconds.
    pub fn of(&self, s: Source) -> i64 {
        ms_of(
            s,
            self.range_ms,
            self.wheelchair_camera_ms,
            self.drone_camera_ms,
        )
    }
}

/// Everything that shapes the decisions; loaded from the agent's TOML file.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PolicyConfig {
    /// Danger function parameters and threshold.
    pub danger: DangerParams,
    /// Danger function variant of the fusion engines. Live use must keep
    /// `guarded`; the per-source vetoes always use the guarded function.
    pub variant: DangerVariant,
    /// Which fusion decides in full and local mode.
    pub fusion: FusionMethod,
    /// Staleness deadlines.
    pub deadlines: Deadlines,
    /// Longest sample interval across which a speed counts as known.
    pub speed_intervals: SpeedIntervals,
    /// Longest age at which a sample still supports CROSS; also the window
    /// of a source's recent samples judged together.
    pub support_ages: SupportAges,
    /// Fallback when the drone is lost.
    pub degraded: Degraded,
    /// Ticks a WAIT is held after any dangerous tick (published: 10). The
    /// hold also lasts until the deadline of every deciding sample has run
    /// out, counted from the sample's age origin (RSU: 350 ms).
    pub hold_wait_ticks: u32,
    /// How long after a tick's end the clock emits it if no sample did (ms).
    pub tick_grace_ms: u32,
    /// Samples stamped further ahead of `now` than this are refused (ms):
    /// the clock skew allowed between synchronised robots.
    pub max_future_ms: u32,
    /// Samples stamped further in the past than this are refused (ms).
    pub max_age_ms: u32,
    /// A forward clock gap longer than this many ticks restarts the grid
    /// (a clock fault) instead of emitting every missed tick.
    pub max_catchup_ticks: u32,
    /// WAIT for this long after every change of mode (ms).
    pub settle_ms: u32,
    /// Largest plausible approach speed (m/s): a sample's distance is
    /// reduced by this times its age before it is judged. At least the
    /// pipeline's `MAX_APPROACH_SPEED` (3.5).
    pub worst_case_speed: f64,
    /// What each sensor can physically report.
    pub plausibility: Plausibility,
    /// When a remote source's clock counts as synchronised (`[policy.clock]`).
    pub clock: ClockPolicy,
    /// The tracking fusion's filter (`[policy.tracking]`; used with
    /// `fusion = "tracking"`).
    pub tracking: TrackingConfig,
}

impl Default for PolicyConfig {
    fn default() -> Self {
        PolicyConfig {
            danger: DangerParams::default(),
            variant: DangerVariant::Guarded,
            fusion: FusionMethod::Distance,
            deadlines: Deadlines::default(),
            speed_intervals: SpeedIntervals::default(),
            support_ages: SupportAges::default(),
            degraded: Degraded::default(),
            hold_wait_ticks: 10,
            tick_grace_ms: 5,
            max_future_ms: 5,
            max_age_ms: 1000,
            max_catchup_ticks: 500,
            settle_ms: 100,
            worst_case_speed: MAX_APPROACH_SPEED,
            plausibility: Plausibility::default(),
            clock: ClockPolicy::default(),
            tracking: TrackingConfig::default(),
        }
    }
}

/// Why a policy configuration was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConfigError {
    /// The danger parameters are refused.
    #[error(transparent)]
    Danger(#[from] ParamsError),
    /// A staleness deadline of 0 ms: the source could never be fresh.
    #[error("deadline of {0} must be at least 1 ms")]
    ZeroDeadline(Source),
    /// A speed interval of 0 ms: no speed could ever be known.
    #[error("speed interval of {0} must be at least 1 ms")]
    ZeroSpeedInterval(Source),
    /// A support age of 0 ms (nothing could ever support CROSS) or longer
    /// than the source's deadline.
    #[error("support age of {0} must be at least 1 ms and at most its deadline")]
    SupportAge(Source),
    /// A WAIT hold of 0 ticks.
    #[error("hold_wait_ticks must be at least 1")]
    ZeroHold,
    /// `max_age_ms` shorter than a deadline, or 0.
    #[error("max_age_ms must be at least the longest deadline")]
    MaxAgeTooShort,
    /// `max_catchup_ticks` of 0 (every tick would be a clock fault).
    #[error("max_catchup_ticks must be at least 1")]
    ZeroCatchup,
    /// `worst_case_speed` not finite or below `MAX_APPROACH_SPEED`.
    #[error("worst_case_speed must be finite and at least 3.5 m/s")]
    WorstCaseSpeed,
    /// A plausibility bound is not a finite positive number.
    #[error("plausibility bounds must be finite positive numbers")]
    Plausibility,
    /// A clock bound is not a finite positive number.
    #[error("clock.max_uncertainty_ms and clock.max_estimate_age_ms must be positive")]
    Clock,
    /// A tracking setting is not finite, or not positive where it must be.
    #[error("policy.tracking has a setting that is not finite or out of range")]
    Tracking,
    /// The degraded single source is the drone (the drone alone never crosses).
    #[error("the degraded single source must be a local source (range or wheelchair_camera)")]
    DroneAsDegraded,
}

impl PolicyConfig {
    /// Refuses configurations that would weaken the policy's guarantees.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.danger.validate()?;
        for s in Source::ALL {
            if self.deadlines.of(s) == 0 {
                return Err(ConfigError::ZeroDeadline(s));
            }
            if self.speed_intervals.of(s) == 0 {
                return Err(ConfigError::ZeroSpeedInterval(s));
            }
            if self.support_ages.of(s) == 0 || self.support_ages.of(s) > self.deadlines.of(s) {
                return Err(ConfigError::SupportAge(s));
            }
        }
        if self.hold_wait_ticks == 0 {
            return Err(ConfigError::ZeroHold);
        }
        if i64::from(self.max_age_ms) * 1_000_000 < self.deadlines.max_ns() {
            return Err(ConfigError::MaxAgeTooShort);
        }
        if self.max_catchup_ticks == 0 {
            return Err(ConfigError::ZeroCatchup);
        }
        if !(self.worst_case_speed.is_finite() && self.worst_case_speed >= MAX_APPROACH_SPEED) {
            return Err(ConfigError::WorstCaseSpeed);
        }
        if !self.plausibility.is_valid() {
            return Err(ConfigError::Plausibility);
        }
        if !self.clock.is_valid() {
            return Err(ConfigError::Clock);
        }
        if !self.tracking.is_valid() {
            return Err(ConfigError::Tracking);
        }
        if self.degraded
            == (Degraded::Single {
                source: Source::DroneCamera,
            })
        {
            return Err(ConfigError::DroneAsDegraded);
        }
        Ok(())
    }
}
