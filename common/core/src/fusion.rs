//! The streaming fusion engine: distance, danger and voting fusion on the
//! 100 Hz tick grid, exactly as the published analysis computed them.
//!
//! Per tick the engine takes, for each source, its latest state (or none)
//! and whether it delivered in that tick, and returns every fusion's danger
//! and verdict. It keeps only what the published definitions need from the
//! past (the last delivery instant of the fused distance and two 20-tick
//! windows), so one step is a few dozen floating-point operations.
//!
//! Beyond the paper, the same engine runs the **tracking fusion**
//! ([`FusionMethod::Tracking`]): a [`Tracker`] fed each member's raw
//! distances as they arrive ([`FusionEngine::measure`], before the tick's
//! [`FusionEngine::step`]), whose estimate is predicted to the tick and
//! judged on its worst case (distance `k σ` closer, speed `k σ` higher).
//! An engine that is never given a measurement has no track and does no
//! tracking work, so the published fusions cost and compute what they did.
//!
//! The engine has no notion of staleness or links: deciding which sources
//! are fresh enough to feed it is the job of [`crate::policy`]. The offline
//! evaluator and the live wheelchair both call [`FusionEngine::step`]; there
//! is no other implementation of these fusions.

use serde::{Deserialize, Serialize};

use crate::danger::{Danger, DangerParams, DangerVariant, Kinematics, Verdict};
pub use crate::kinematics::MAX_APPROACH_SPEED;
use crate::source::{PerSource, Source, SourceSet};
use crate::tracking::{Outcome, TrackError, TrackEstimate, Tracker, TrackingConfig};
use crate::units::{Meters, MetersPerSecond, MetersPerSecond2, TimeNs};

/// Length of the trailing mean applied to the fused dangers (published: 20 ticks).
pub const SMOOTHING_TICKS: usize = 20;

/// What one source contributes to one tick.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SourceInput {
    /// The source's latest state, or `None` when it has none (never
    /// delivered, or judged stale by the policy).
    pub state: Option<Kinematics>,
    /// Whether the source delivered a new measurement in this tick.
    pub delivered: bool,
}

/// Everything the engine needs for one tick.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TickInput {
    /// The tick's instant.
    pub time: TimeNs,
    /// One input per source.
    pub sources: PerSource<SourceInput>,
}

/// Which fusion's output decides.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FusionMethod {
    /// Mean distance, then kinematics and danger of the mean (the paper's best accuracy).
    #[default]
    Distance,
    /// Mean of the per-source dangers.
    Danger,
    /// Majority of the per-source verdicts.
    Voting,
    /// The tracking filter's estimate, judged on its worst case (beyond
    /// the paper; [`crate::tracking`]).
    Tracking,
}

impl std::str::FromStr for FusionMethod {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "distance" => Ok(FusionMethod::Distance),
            "danger" => Ok(FusionMethod::Danger),
            "voting" => Ok(FusionMethod::Voting),
            "tracking" => Ok(FusionMethod::Tracking),
            _ => Err(format!(
                "unknown fusion `{s}` (expected distance, danger, voting or tracking)"
            )),
        }
    }
}

/// The engine's output for one tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FusedTick {
    /// Each source's own danger on this tick (unsmoothed, as in the table's rows).
    pub per_source: PerSource<Danger>,
    /// Mean of the members' defined distances on this tick.
    pub fused_distance: Option<Meters>,
    /// Kinematics of the fused distance (carried forward between deliveries).
    pub fused_speed: MetersPerSecond,
    /// Acceleration of the fused distance, with the configured sign.
    pub fused_acceleration: MetersPerSecond2,
    /// Distance fusion: 20-tick trailing mean of g(fused kinematics).
    pub distance_fusion: Danger,
    /// Danger fusion: 20-tick trailing mean of the mean per-source danger.
    pub danger_fusion: Danger,
    /// Voting fusion: CROSS when a majority of the members vote safe.
    pub voting: Verdict,
    /// Members with a state on this tick.
    pub defined: SourceSet,
    /// Tracking fusion: g of the track's worst case at this tick (unknown
    /// without a track, or with no member defined on the tick).
    pub tracking: Danger,
    /// The track's estimate at this tick, with its uncertainty.
    pub track: Option<TrackEstimate>,
}

impl FusedTick {
    /// The danger a method reports (voting has none: `Unknown`).
    pub fn danger_of(&self, m: FusionMethod) -> Danger {
        match m {
            FusionMethod::Distance => self.distance_fusion,
            FusionMethod::Danger => self.danger_fusion,
            FusionMethod::Voting => Danger::Unknown,
            FusionMethod::Tracking => self.tracking,
        }
    }

    /// The verdict a method reports.
    pub fn verdict_of(&self, m: FusionMethod, p: &DangerParams) -> Verdict {
        match m {
            FusionMethod::Voting => self.voting,
            _ => p.verdict(self.danger_of(m)),
        }
    }
}

/// A trailing mean over a fixed number of ticks; a window holding any
/// undefined value is undefined, as pandas' `rolling(n).mean()` is.
#[derive(Debug, Clone, Copy, PartialEq)]
struct TrailingMean {
    values: [f64; SMOOTHING_TICKS],
    next: usize,
    /// Ticks since the last undefined value entered (saturating).
    defined_run: usize,
}

impl TrailingMean {
    const fn new() -> Self {
        TrailingMean {
            values: [0.0; SMOOTHING_TICKS],
            next: 0,
            defined_run: 0,
        }
    }

    fn push(&mut self, v: Danger) -> Danger {
        match v {
            Danger::Level(x) if !x.is_nan() => {
                self.values[self.next] = x;
                self.defined_run = (self.defined_run + 1).min(SMOOTHING_TICKS);
            }
            _ => {
                self.values[self.next] = f64::NAN;
                self.defined_run = 0;
            }
        }
        self.next = (self.next + 1) % SMOOTHING_TICKS;
        if self.defined_run < SMOOTHING_TICKS {
            return Danger::Unknown;
        }
        // Summed afresh each tick (20 additions) rather than kept as a running
        // sum, so that no rounding error accumulates over a long run.
        // Oldest first, so the result does not depend on where the ring starts.
        let (newer, older) = self.values.split_at(self.next);
        let sum = older.iter().chain(newer).sum::<f64>();
        Danger::Level(sum / SMOOTHING_TICKS as f64)
    }
}

/// Fused distance kinematics: state at the last delivery instant.
#[derive(Debug, Clone, Copy, PartialEq)]
struct FusedKinematics {
    last: Option<(TimeNs, f64, f64)>,
    speed: f64,
    acceleration: f64,
}

/// How the members' distances are combined into the fused distance.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DistanceCombine {
    /// Mean of the defined distances (published; one outlier moves it).
    #[default]
    Mean,
    /// Robust to one outlier: the median of three, the smaller of two, the
    /// only one of one. One implausibly large value cannot make the fused
    /// distance larger than an honest one (live use).
    Robust,
}

/// Sign convention of the fused acceleration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AccelerationSign {
    /// `-(Δv)/Δt`, as the published code computed it (a car speeding up
    /// looks *safer*). For reproducing the paper only.
    #[default]
    Published,
    /// `Δv/Δt`: positive when the approach speed grows (live use).
    Physical,
}

/// Options that differ between the paper's evaluator and the live decider.
/// The default is the published behaviour.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct FusionOptions {
    /// How distances are combined.
    pub distance: DistanceCombine,
    /// Sign of the fused acceleration.
    pub acceleration_sign: AccelerationSign,
}

impl FusionOptions {
    /// Exactly as published (the evaluator's setting).
    pub const PUBLISHED: FusionOptions = FusionOptions {
        distance: DistanceCombine::Mean,
        acceleration_sign: AccelerationSign::Published,
    };
    /// The live decider's setting: robust distance, physical sign.
    pub const LIVE: FusionOptions = FusionOptions {
        distance: DistanceCombine::Robust,
        acceleration_sign: AccelerationSign::Physical,
    };
}

/// Configuration of one engine.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FusionConfig {
    /// Danger function parameters.
    pub params: DangerParams,
    /// Danger function variant (published for reproduction, guarded live).
    pub variant: DangerVariant,
    /// Which sources this engine fuses; the others are ignored.
    pub members: SourceSet,
    /// Published or live combination rules.
    pub options: FusionOptions,
}

/// The robust combination of up to three distances (see [`DistanceCombine::Robust`]).
pub fn robust_distance(values: &[f64]) -> Option<f64> {
    let mut v = [0.0f64; 3];
    let n = values.len().min(3);
    v[..n].copy_from_slice(&values[..n]);
    let v = &mut v[..n];
    v.sort_by(f64::total_cmp);
    match n {
        0 => None,
        1 | 2 => Some(v[0]),
        _ => Some(v[1]),
    }
}

/// The streaming fusion engine. Cloning is how a tick is tentatively
/// computed and later revised, so it stays cheap: a few hundred bytes, plus
/// the tracking filter only when it is on (boxed, so the published fusions
/// do not copy it; `clone_from` reuses its box, so no tick allocates).
#[derive(Debug, PartialEq)]
pub struct FusionEngine {
    cfg: FusionConfig,
    kin: FusedKinematics,
    distance_window: TrailingMean,
    danger_window: TrailingMean,
    tracker: Option<Box<Tracker>>,
}

impl Clone for FusionEngine {
    fn clone(&self) -> Self {
        FusionEngine {
            cfg: self.cfg,
            kin: self.kin,
            distance_window: self.distance_window,
            danger_window: self.danger_window,
            tracker: self.tracker.clone(),
        }
    }

    fn clone_from(&mut self, src: &Self) {
        self.cfg = src.cfg;
        self.kin = src.kin;
        self.distance_window = src.distance_window;
        self.danger_window = src.danger_window;
        // Option and Box forward clone_from: the box is reused when both
        // engines track, so a per-tick copy allocates nothing.
        self.tracker.clone_from(&src.tracker);
    }
}

impl FusionEngine {
    /// A fresh engine with empty history (tracking with the default
    /// [`TrackingConfig`]).
    pub fn new(cfg: FusionConfig) -> Self {
        Self::with_tracking(cfg, Some(TrackingConfig::default()))
    }

    /// A fresh engine whose tracking fusion uses `tracking`; `None`: no
    /// tracking fusion (its danger stays unknown).
    pub fn with_tracking(cfg: FusionConfig, tracking: Option<TrackingConfig>) -> Self {
        FusionEngine {
            cfg,
            kin: FusedKinematics {
                last: None,
                speed: 0.0,
                acceleration: 0.0,
            },
            distance_window: TrailingMean::new(),
            danger_window: TrailingMean::new(),
            tracker: tracking.map(|t| Box::new(Tracker::new(t))),
        }
    }

    /// Feeds the tracking fusion one raw distance `d` that member `s`
    /// measured at `t` (any order; see [`Tracker::measure`]). `None` when
    /// `s` is not a member or tracking is off (ignored).
    pub fn measure(
        &mut self,
        s: Source,
        t: TimeNs,
        d: Meters,
    ) -> Option<Result<Outcome, TrackError>> {
        let tracker = self.tracker.as_mut()?;
        self.cfg
            .members
            .contains(s)
            .then(|| tracker.measure(s, t, d))
    }

    /// The tracking fusion's filter (its trust per source and counters),
    /// when tracking is on.
    pub fn tracker(&self) -> Option<&Tracker> {
        self.tracker.as_deref()
    }

    /// The engine's configuration.
    pub fn config(&self) -> &FusionConfig {
        &self.cfg
    }

    /// Advances by one tick.
    pub fn step(&mut self, input: &TickInput) -> FusedTick {
        let p = self.cfg.params;
        let members = self.cfg.members;
        let mut per_source = PerSource([Danger::Unknown; 3]);
        let mut defined = SourceSet::EMPTY;
        let mut delivered = false;
        let (mut d_sum, mut g_sum, mut g_n, mut safe_votes) = (0.0, 0.0, 0usize, 0usize);
        let mut ds = [0.0f64; 3];
        for s in members.iter() {
            let inp = input.sources[s];
            delivered |= inp.delivered && inp.state.is_some();
            let Some(k) = inp.state else { continue };
            ds[defined.len()] = k.distance.0;
            defined = defined.with(s);
            d_sum += k.distance.0;
            let g = p.danger(self.cfg.variant, &k);
            per_source[s] = g;
            if let Danger::Level(x) = g {
                g_sum += x;
                g_n += 1;
            }
            if p.verdict(g) == Verdict::Cross {
                safe_votes += 1;
            }
        }

        let fused_distance = match self.cfg.options.distance {
            DistanceCombine::Mean => (!defined.is_empty()).then(|| d_sum / defined.len() as f64),
            DistanceCombine::Robust => robust_distance(&ds[..defined.len()]),
        };
        if let (true, Some(d)) = (delivered, fused_distance) {
            self.update_fused_kinematics(input.time, d);
        }
        let g_f = match fused_distance {
            Some(d) => p.danger(
                self.cfg.variant,
                &Kinematics {
                    distance: Meters(d),
                    speed: MetersPerSecond(self.kin.speed),
                    acceleration: MetersPerSecond2(self.kin.acceleration),
                },
            ),
            None => Danger::Unknown,
        };
        let g_d = if g_n == 0 {
            Danger::Unknown
        } else {
            Danger::Level(g_sum / g_n as f64)
        };
        let voting = if !members.is_empty() && safe_votes > members.len() / 2 {
            Verdict::Cross
        } else {
            Verdict::Wait
        };
        // Freshness is the policy's: with no member defined on this tick
        // the track is not consulted (unknown, hence WAIT).
        let (track, tracking) = match self.tracker.as_deref() {
            Some(tr) if !defined.is_empty() && tr.has_track() => {
                let track = tr.estimate(input.time);
                let danger = track.map_or(Danger::Unknown, |e| {
                    p.danger(self.cfg.variant, &e.worst_case(tr.config().k_sigma))
                });
                (track, danger)
            }
            _ => (None, Danger::Unknown),
        };
        FusedTick {
            per_source,
            fused_distance: fused_distance.map(Meters),
            fused_speed: MetersPerSecond(self.kin.speed),
            fused_acceleration: MetersPerSecond2(self.kin.acceleration),
            distance_fusion: self.distance_window.push(g_f),
            danger_fusion: self.danger_window.push(g_d),
            voting,
            defined,
            tracking,
            track,
        }
    }

    /// Published: speed `-(Δd)/(Δt)` between consecutive delivery instants,
    /// clipped to [0, 3.5]; acceleration `-(Δv)/(Δt)` (the published code's
    /// sign) or `Δv/Δt` ([`AccelerationSign::Physical`]); both 0 at the first instant, carried forward until the next.
    fn update_fused_kinematics(&mut self, t: TimeNs, d: f64) {
        let (speed, acceleration) = match self.kin.last {
            None => (0.0, 0.0),
            Some((t0, d0, v0)) => {
                let dt = t.since(t0).0;
                if dt <= 0.0 {
                    // Two deliveries on one instant: the later one replaces
                    // the distance; the rates stay as they were.
                    self.kin.last = Some((t0, d, v0));
                    return;
                }
                let v = (-(d - d0) / dt).clamp(0.0, MAX_APPROACH_SPEED);
                let a = (v - v0) / dt;
                match self.cfg.options.acceleration_sign {
                    AccelerationSign::Published => (v, -a),
                    AccelerationSign::Physical => (v, a),
                }
            }
        };
        self.kin.last = Some((t, d, speed));
        self.kin.speed = speed;
        self.kin.acceleration = acceleration;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn engine(members: SourceSet) -> FusionEngine {
        FusionEngine::new(FusionConfig {
            params: DangerParams::default(),
            variant: DangerVariant::Published,
            members,
            options: FusionOptions::PUBLISHED,
        })
    }

    fn state(d: f64) -> Option<Kinematics> {
        Some(Kinematics {
            distance: Meters(d),
            speed: MetersPerSecond(0.6),
            acceleration: MetersPerSecond2(0.0),
        })
    }

    #[test]
    fn smoothing_needs_twenty_defined_ticks() {
        let mut e = engine(SourceSet::ALL);
        let mut input = TickInput::default();
        input.sources[Source::Range] = SourceInput {
            state: state(2.0),
            delivered: true,
        };
        for i in 0..19 {
            input.time = TimeNs(i * 10_000_000);
            let out = e.step(&input);
            assert_eq!(out.danger_fusion, Danger::Unknown, "tick {i}");
            input.sources[Source::Range].delivered = false;
        }
        input.time = TimeNs(19 * 10_000_000);
        let out = e.step(&input);
        let g = DangerParams::default()
            .published(&state(2.0).unwrap())
            .level()
            .unwrap();
        assert!((out.danger_fusion.level().unwrap() - g).abs() < 1e-12);
        // One undefined tick makes the next twenty windows undefined.
        input.sources[Source::Range].state = None;
        assert_eq!(e.step(&input).danger_fusion, Danger::Unknown);
    }

    #[test]
    fn fused_speed_is_clipped_and_acceleration_negated() {
        let mut e = engine(SourceSet::only(Source::Range));
        let mut input = TickInput::default();
        let mut feed = |t_ms: i64, d: f64| {
            input.time = TimeNs(t_ms * 1_000_000);
            input.sources[Source::Range] = SourceInput {
                state: state(d),
                delivered: true,
            };
            e.step(&input)
        };
        let a = feed(0, 3.0);
        assert_eq!((a.fused_speed.0, a.fused_acceleration.0), (0.0, 0.0));
        let b = feed(100, 2.9); // closing at 1 m/s
        assert!((b.fused_speed.0 - 1.0).abs() < 1e-9);
        assert!(
            (b.fused_acceleration.0 + 10.0).abs() < 1e-6,
            "published sign: -(Δv)/Δt"
        );
        let c = feed(200, 1.0); // 19 m/s: clipped
        assert_eq!(c.fused_speed.0, MAX_APPROACH_SPEED);
        let d = feed(300, 1.5); // backing away: clipped to 0
        assert_eq!(d.fused_speed.0, 0.0);
    }

    #[test]
    fn live_options_robust_distance_and_physical_sign() {
        let mut e = FusionEngine::new(FusionConfig {
            params: DangerParams::default(),
            variant: DangerVariant::Guarded,
            members: SourceSet::ALL,
            options: FusionOptions::LIVE,
        });
        let mut input = TickInput::default();
        input.sources[Source::Range] = SourceInput {
            state: state(0.4),
            delivered: true,
        };
        input.sources[Source::WheelchairCamera] = SourceInput {
            state: state(0.4),
            delivered: true,
        };
        input.sources[Source::DroneCamera] = SourceInput {
            state: state(336.0),
            delivered: true,
        };
        assert_eq!(e.step(&input).fused_distance, Some(Meters(0.4)));
        input.sources[Source::WheelchairCamera].state = None;
        assert_eq!(
            e.step(&input).fused_distance,
            Some(Meters(0.4)),
            "two: the smaller"
        );
        // Physical sign: a car speeding up has a positive acceleration.
        let mut e = FusionEngine::new(FusionConfig {
            params: DangerParams::default(),
            variant: DangerVariant::Guarded,
            members: SourceSet::only(Source::Range),
            options: FusionOptions::LIVE,
        });
        let mut feed = |t_ms: i64, d: f64| {
            let mut input = TickInput {
                time: TimeNs(t_ms * 1_000_000),
                ..TickInput::default()
            };
            input.sources[Source::Range] = SourceInput {
                state: state(d),
                delivered: true,
            };
            e.step(&input)
        };
        feed(0, 3.0);
        let b = feed(100, 2.9);
        assert!((b.fused_acceleration.0 - 10.0).abs() < 1e-6, "{b:?}");
        assert_eq!(robust_distance(&[5.0, 1.0, 3.0]), Some(3.0));
        assert_eq!(robust_distance(&[]), None);
    }

    #[test]
    fn voting_is_a_majority_of_members_and_undefined_votes_wait() {
        let mut e = engine(SourceSet::ALL);
        let mut input = TickInput::default();
        let far = Some(Kinematics {
            distance: Meters(5.0),
            speed: MetersPerSecond(0.0),
            acceleration: MetersPerSecond2(0.0),
        });
        input.sources[Source::Range].state = far;
        assert_eq!(e.step(&input).voting, Verdict::Wait, "1 of 3");
        input.sources[Source::DroneCamera].state = far;
        assert_eq!(e.step(&input).voting, Verdict::Cross, "2 of 3");
        let mut single = engine(SourceSet::only(Source::Range));
        assert_eq!(single.step(&input).voting, Verdict::Cross, "1 of 1");
    }
}
