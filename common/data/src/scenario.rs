//! Seeded road-crossing scenarios: a car's ground-truth motion, models of the
//! wheelchair's sensors as the paper's hardware table describes them, and
//! the result in the dataset's layout ([`crate::dataset::Run`]) and as raw
//! per-source sample streams ([`SimSample`]) for live publishing.
//!
//! **What it is for:** exercising the decision core, the evaluator and the
//! live agents on situations the single recorded run does not contain
//! (a car braking, stopping and going, two cars, a far start), with a
//! known truth, reproducibly: the same [`ScenarioConfig`] (seed included)
//! always gives bit-identical output. It is pure: no clock reads, no I/O,
//! no global state; all randomness comes from `ChaCha8Rng` seeded with
//! [`ScenarioConfig::seed`].
//!
//! **What it is not:** a physics or image simulator. The road is 1-D: the
//! car drives along the road axis towards the crossing point, where the
//! wheelchair waits at the kerb, at a fixed lateral offset. The cameras are
//! modelled at the level of a bounding-box width (triangle similarity), not
//! pixels; the RSU as noisy readings inside a cone, not as rays. It is not
//! the decision core either: per-source processing is delegated to
//! [`crossing_core::kinematics::KinematicsEstimator`], the one implementation of the
//! published per-source processing, and resampling follows the published
//! rules (stamps rounded up to the next 10 ms tick, values carried forward,
//! the last delivery on a tick wins).
//!
//! ## Geometry
//!
//! `along` is the car's position along the road, measured from the
//! crossing point, positive on the side it comes from; `lateral` is the
//! fixed offset between the wheelchair and the car's driving line. The
//! wheelchair-to-car distance is `sqrt(along² + lateral²)`: it falls to
//! `lateral` as the car passes and grows again after. Approach speed is
//! `-d(distance)/dt`, positive when closing. The wheelchair's sensors look
//! along the road towards the approaching car; the bearing of a point is
//! its angle from that axis.
//!
//! ## Sensor models (defaults from the paper's hardware table)
//!
//! * RSU ([`RangeSensorModel`]): 10 Hz, 10 m, 20° cone (it sees the car
//!   when the nearest edge of the car's body is within ±10°), four readings
//!   each with Gaussian noise of σ = 5 % of the distance, reported as their
//!   minimum. It measures hull to hull, so it reads a fixed
//!   [`RangeSensorModel::body_offset_m`] less than the tracker's centre to
//!   centre distance (the recorded run shows 0.03–0.2 m).
//! * Cameras ([`CameraModel`]): 30 Hz, 120° field of view, they see the car
//!   only up to a true distance (wheelchair 1.5 m, drone 1.1 m: where they
//!   first detected the car in the recorded run, by the tracker; the cameras
//!   themselves reported about 1.9 m and 1.5 m there), miss a detection with a probability, and measure by triangle
//!   similarity `d = W·f / w_px` (W = 0.24 m, f = 1400 px): the box width
//!   gets a per-frame Gaussian jitter in pixels, and the camera has a
//!   per-run scale error (wrong assumed width / focal length), drawn once.
//! * Tracker ([`TrackerModel`]): 30 Hz, exact (the truth).
//!
//! The drone camera is modelled with the wheelchair's geometry (the same
//! bearing test), since the dataset reports it as a wheelchair-to-car
//! distance; only its range, noise and misses differ.

use std::path::PathBuf;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::dataset::{Cell, Row, Run};
use crate::replay_streams::{StreamSample, StreamSource};
use crossing_core::danger::Kinematics;
use crossing_core::kinematics::{EstimatorConfig, KinematicsEstimator};
use crossing_core::policy::Observed;
use crossing_core::source::{PerSource, Source};
use crossing_core::units::{Meters, Tick, TimeNs};

/// The robots' top speed (m/s): the paper's hardware table.
pub const TOP_SPEED: f64 = 3.5;

/// Which situation to simulate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ScenarioKind {
    /// The car drives past at constant speed.
    Passing,
    /// The car brakes to a stop before the crossing (the paper's second scene).
    Braking,
    /// The car starts slowly and accelerates past the crossing.
    Accelerating,
    /// The car stops before the crossing, waits, then drives on and passes.
    StopAndGo,
    /// Like `passing` but from farther away (the dataset's second setup).
    FarStart,
    /// Two cars, one after the other; the distance is to the nearest car
    /// that has not yet passed the crossing.
    TwoCars,
    /// No car comes: the only car stands 60 m up the road, out of every
    /// sensor's range (not in [`ScenarioKind::ALL`]).
    EmptyRoad,
}

impl ScenarioKind {
    /// Every scene with a car coming, in documentation order.
    pub const ALL: [ScenarioKind; 6] = [
        ScenarioKind::Passing,
        ScenarioKind::Braking,
        ScenarioKind::Accelerating,
        ScenarioKind::StopAndGo,
        ScenarioKind::FarStart,
        ScenarioKind::TwoCars,
    ];

    /// Stable name (configuration, command lines, labels).
    pub const fn name(self) -> &'static str {
        match self {
            ScenarioKind::Passing => "passing",
            ScenarioKind::Braking => "braking",
            ScenarioKind::Accelerating => "accelerating",
            ScenarioKind::StopAndGo => "stop_and_go",
            ScenarioKind::FarStart => "far_start",
            ScenarioKind::TwoCars => "two_cars",
            ScenarioKind::EmptyRoad => "empty_road",
        }
    }
}

impl std::fmt::Display for ScenarioKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for ScenarioKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        ScenarioKind::ALL
            .into_iter()
            .chain([ScenarioKind::EmptyRoad])
            .find(|k| k.name() == s)
            .ok_or_else(|| {
                format!(
                    "unknown scenario `{s}` (expected passing, braking, accelerating, \
                     stop_and_go, far_start, two_cars or empty_road)"
                )
            })
    }
}

/// The range sensor unit (four infrared range sensors, minimum reported).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RangeSensorModel {
    /// Sample rate (Hz). Paper: 10.
    pub rate_hz: f64,
    /// Largest distance it reports (m). Paper: 10.
    pub max_range_m: f64,
    /// Full opening angle of its cone (degrees). Paper: 20.
    pub fov_deg: f64,
    /// Noise σ of each reading as a fraction of the distance. Paper: 5 % accuracy.
    pub sigma_fraction: f64,
    /// Readings whose minimum is reported. Paper: 4.
    pub readings: usize,
    /// How much less than the tracker's centre-to-centre distance it reads
    /// (hull to hull, m). The recorded run shows 0.03–0.2 m.
    pub body_offset_m: f64,
    /// What it reads with no car in its cone (m): a ToF always returns a
    /// range, robomaster_ros its `max_range` when nothing is near.
    pub background_m: f64,
}

impl Default for RangeSensorModel {
    fn default() -> Self {
        RangeSensorModel {
            rate_hz: 10.0,
            max_range_m: 10.0,
            fov_deg: 20.0,
            sigma_fraction: 0.05,
            readings: 4,
            body_offset_m: 0.1,
            background_m: 10.0,
        }
    }
}

/// A camera with a car detector and a triangle-similarity distance.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CameraModel {
    /// Frame rate (Hz). Paper: 30.
    pub rate_hz: f64,
    /// Horizontal field of view (degrees). Paper: 120.
    pub fov_deg: f64,
    /// Farthest distance at which the detector finds the car (m).
    pub max_range_m: f64,
    /// Probability that a frame with the car in view yields no detection.
    pub miss_probability: f64,
    /// σ of the per-run scale error of the distance (fraction), drawn once per run.
    pub scale_sigma: f64,
    /// σ of the per-frame jitter of the bounding box width (pixels).
    pub jitter_px: f64,
    /// Assumed object width `W` of the triangle similarity (m). Published: 0.24.
    pub object_width_m: f64,
    /// Focal length `f` (pixels). Published: 1400 for the 1280x720 cameras.
    pub focal_px: f64,
}

impl CameraModel {
    /// The wheelchair camera: sees the car up to 1.5 m (the recorded run's
    /// first detection was at a tracker distance of 1.47 m, reported as
    /// 1.87 m), 3 % scale error, 1.5 px box jitter, misses 10 % of frames.
    pub fn wheelchair() -> Self {
        CameraModel {
            rate_hz: 30.0,
            fov_deg: 120.0,
            max_range_m: 1.5,
            miss_probability: 0.1,
            scale_sigma: 0.03,
            jitter_px: 1.5,
            object_width_m: 0.24,
            focal_px: 1400.0,
        }
    }

    /// The drone camera: sees the car up to 1.1 m (the recorded run's first
    /// detection was at a tracker distance of about 1.11 m), 5 % scale
    /// error, 2.5 px box jitter, misses 30 % of frames.
    pub fn drone() -> Self {
        CameraModel {
            max_range_m: 1.1,
            miss_probability: 0.3,
            scale_sigma: 0.05,
            jitter_px: 2.5,
            ..CameraModel::wheelchair()
        }
    }
}

impl CameraModel {
    /// Whether the car at `g` is in this camera's field (it looks up the
    /// road) and within its range.
    pub fn sees(&self, g: &Geometry) -> bool {
        let in_field = g.along_m > 0.0 && g.bearing_deg() <= self.fov_deg / 2.0;
        in_field && g.distance_m > 0.0 && g.distance_m <= self.max_range_m
    }
}

impl Default for CameraModel {
    fn default() -> Self {
        CameraModel::wheelchair()
    }
}

/// The motion tracker (ground truth).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrackerModel {
    /// Sample rate (Hz). Paper: 30.
    pub rate_hz: f64,
}

impl Default for TrackerModel {
    fn default() -> Self {
        TrackerModel { rate_hz: 30.0 }
    }
}

/// All sensor models of one run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct SensorConfig {
    /// The RSU.
    pub range: RangeSensorModel,
    /// The wheelchair camera.
    pub wheelchair_camera: CameraModel,
    /// The drone camera.
    pub drone_camera: CameraModel,
    /// The tracker.
    pub tracker: TrackerModel,
    /// Whether the sensors report what they looked at when they saw no car:
    /// the RSU its background, a camera a clear observation up to its range.
    /// Off by default except on the empty road (docs/safety.md, "Clear
    /// observations": the cameras' views have blind spots the decider does
    /// not model).
    pub report_clear: bool,
}

impl SensorConfig {
    /// The defaults: [`CameraModel::wheelchair`] and [`CameraModel::drone`].
    pub fn new() -> Self {
        SensorConfig {
            range: RangeSensorModel::default(),
            wheelchair_camera: CameraModel::wheelchair(),
            drone_camera: CameraModel::drone(),
            tracker: TrackerModel::default(),
            report_clear: false,
        }
    }
}

/// Everything that defines one simulated run. [`ScenarioConfig::new`] gives
/// the defaults of a kind; every field can then be changed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioConfig {
    /// The situation.
    pub kind: ScenarioKind,
    /// Seed of every random draw.
    pub seed: u64,
    /// Length of the run (s); rows cover `[0, duration_s]`.
    pub duration_s: f64,
    /// Along-road position of the (first) car at t = 0 (m).
    pub start_along_m: f64,
    /// Cruise speed along the road (m/s); `accelerating` starts at
    /// `initial_speed_mps` instead.
    pub speed_mps: f64,
    /// Lateral offset between the wheelchair and the car's line (m).
    pub lateral_offset_m: f64,
    /// Half the car's width (m): the RSU sees the car when its nearest edge
    /// is in the cone. RoboMaster EP: 0.12.
    pub car_half_width_m: f64,
    /// `braking`: the wheelchair-to-car distance at which the car stands (m).
    pub stop_distance_m: f64,
    /// `stop_and_go`: the wheelchair-to-car distance at which the car pauses (m).
    pub pause_distance_m: f64,
    /// `stop_and_go`: how long it stands (s).
    pub pause_s: f64,
    /// Deceleration when braking (m/s², positive).
    pub deceleration_mps2: f64,
    /// Acceleration when speeding up (m/s², positive).
    pub acceleration_mps2: f64,
    /// `accelerating`: speed at t = 0 (m/s).
    pub initial_speed_mps: f64,
    /// `two_cars`: the second car enters at `start_along_m` this long after the first (s).
    pub second_car_delay_s: f64,
    /// The sensors.
    pub sensors: SensorConfig,
}

impl ScenarioConfig {
    /// Whether the car at `g` is in the RSU's cone and within its range.
    pub fn range_sees(&self, g: &Geometry) -> bool {
        let m = self.sensors.range;
        let hull = (g.distance_m - m.body_offset_m).max(0.0);
        let in_cone =
            g.along_m > 0.0 && g.edge_bearing_deg(self.car_half_width_m) <= m.fov_deg / 2.0;
        in_cone && hull <= m.max_range_m.min(m.background_m)
    }

    /// Whether any onboard sensor has the car at `g` in view.
    pub fn any_sees(&self, g: &Geometry) -> bool {
        self.range_sees(g)
            || self.sensors.wheelchair_camera.sees(g)
            || self.sensors.drone_camera.sees(g)
    }

    /// The defaults of `kind`, with `seed`.
    pub fn new(kind: ScenarioKind, seed: u64) -> Self {
        let base = ScenarioConfig {
            kind,
            seed,
            duration_s: 6.0,
            start_along_m: 4.0,
            speed_mps: 1.0,
            lateral_offset_m: 0.3,
            car_half_width_m: 0.12,
            stop_distance_m: 1.2,
            pause_distance_m: 2.5,
            pause_s: 1.5,
            deceleration_mps2: 1.5,
            acceleration_mps2: 1.0,
            initial_speed_mps: 0.3,
            second_car_delay_s: 3.0,
            sensors: SensorConfig::new(),
        };
        match kind {
            ScenarioKind::Passing => base,
            ScenarioKind::Braking => ScenarioConfig {
                duration_s: 7.0,
                ..base
            },
            ScenarioKind::Accelerating => ScenarioConfig {
                start_along_m: 5.0,
                acceleration_mps2: 0.5,
                ..base
            },
            ScenarioKind::StopAndGo => ScenarioConfig {
                start_along_m: 4.5,
                duration_s: 9.0,
                ..base
            },
            ScenarioKind::FarStart => ScenarioConfig {
                start_along_m: 7.0,
                duration_s: 9.0,
                ..base
            },
            ScenarioKind::TwoCars => ScenarioConfig {
                duration_s: 9.0,
                ..base
            },
            ScenarioKind::EmptyRoad => ScenarioConfig {
                start_along_m: 60.0,
                speed_mps: 0.0,
                sensors: SensorConfig {
                    report_clear: true,
                    ..base.sensors
                },
                ..base
            },
        }
    }

    /// The label used as the run's `path`: `scenario:<kind>:seed=<seed>`.
    pub fn label(&self) -> String {
        format!("scenario:{}:seed={}", self.kind, self.seed)
    }
}

impl Default for ScenarioConfig {
    fn default() -> Self {
        ScenarioConfig::new(ScenarioKind::Passing, 1)
    }
}

/// Where the car that matters is at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Geometry {
    /// Along-road position from the crossing point (m, positive before it).
    pub along_m: f64,
    /// Lateral offset (m).
    pub lateral_m: f64,
    /// Wheelchair-to-car distance `sqrt(along² + lateral²)` (m).
    pub distance_m: f64,
    /// True approach speed `-d(distance)/dt` (m/s, positive when closing).
    pub approach_speed_mps: f64,
}

impl Geometry {
    /// Bearing of the car's centre from the road axis (degrees, 0..180).
    pub fn bearing_deg(&self) -> f64 {
        self.lateral_m.abs().atan2(self.along_m).to_degrees()
    }

    /// Bearing of the car's nearest lateral edge, for a car `half_width_m`
    /// wide on each side of its line (degrees, 0..180).
    pub fn edge_bearing_deg(&self, half_width_m: f64) -> f64 {
        (self.lateral_m.abs() - half_width_m)
            .max(0.0)
            .atan2(self.along_m)
            .to_degrees()
    }
}

/// One piece of a car's motion: constant acceleration for a while.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Segment {
    /// Start time (s).
    t0: f64,
    /// Along-road position at `t0`.
    s0: f64,
    /// Speed along the road towards the crossing at `t0`.
    v0: f64,
    /// Acceleration (towards the crossing positive).
    a: f64,
}

/// A car's motion: segments in time order, the last one lasting for ever.
#[derive(Debug, Clone, PartialEq)]
struct Motion {
    segments: Vec<Segment>,
}

impl Motion {
    fn builder(t0: f64, s0: f64, v0: f64) -> MotionBuilder {
        MotionBuilder {
            segments: Vec::new(),
            t: t0,
            s: s0,
            v: v0,
        }
    }

    /// (along, speed towards the crossing) at `t`, or `None` before the car exists.
    fn at(&self, t: f64) -> Option<(f64, f64)> {
        let seg = self.segments.iter().rev().find(|g| g.t0 <= t)?;
        let tau = t - seg.t0;
        Some((
            seg.s0 - (seg.v0 * tau + 0.5 * seg.a * tau * tau),
            seg.v0 + seg.a * tau,
        ))
    }
}

struct MotionBuilder {
    segments: Vec<Segment>,
    t: f64,
    s: f64,
    v: f64,
}

impl MotionBuilder {
    /// Constant acceleration `a` for `dur` seconds.
    fn go(mut self, a: f64, dur: f64) -> Self {
        let dur = dur.max(0.0);
        self.segments.push(Segment {
            t0: self.t,
            s0: self.s,
            v0: self.v,
            a,
        });
        self.s -= self.v * dur + 0.5 * a * dur * dur;
        self.v += a * dur;
        self.t += dur;
        self
    }
    /// Cruise until along position `s_end` (no-op if already past it).
    fn cruise_to(self, s_end: f64) -> Self {
        let dur = if self.v > 0.0 {
            (self.s - s_end) / self.v
        } else {
            0.0
        };
        self.go(0.0, dur)
    }
    /// Brake at `dec` to a stop exactly at `s_stop` (cruising until then).
    fn stop_at(self, s_stop: f64, dec: f64) -> Self {
        let v = self.v;
        let braking = v * v / (2.0 * dec);
        self.cruise_to(s_stop + braking).go(-dec, v / dec)
    }
    /// The last segment: constant acceleration for ever.
    fn finish(mut self, a: f64) -> Motion {
        self.segments.push(Segment {
            t0: self.t,
            s0: self.s,
            v0: self.v,
            a,
        });
        Motion {
            segments: self.segments,
        }
    }
}

/// Along-road position at which the wheelchair-to-car distance is `d`.
fn along_for_distance(d: f64, lateral: f64) -> f64 {
    (d * d - lateral * lateral).max(0.0).sqrt()
}

/// The cars of a scenario.
fn motions(cfg: &ScenarioConfig) -> Vec<Motion> {
    let s0 = cfg.start_along_m;
    let v = cfg.speed_mps;
    let lat = cfg.lateral_offset_m;
    match cfg.kind {
        ScenarioKind::Passing | ScenarioKind::FarStart | ScenarioKind::EmptyRoad => {
            vec![Motion::builder(0.0, s0, v).finish(0.0)]
        }
        ScenarioKind::Braking => vec![Motion::builder(0.0, s0, v)
            .stop_at(
                along_for_distance(cfg.stop_distance_m, lat),
                cfg.deceleration_mps2,
            )
            .finish(0.0)],
        ScenarioKind::Accelerating => {
            let v0 = cfg.initial_speed_mps;
            let a = cfg.acceleration_mps2;
            let to_top = if a > 0.0 { (TOP_SPEED - v0) / a } else { 0.0 };
            vec![Motion::builder(0.0, s0, v0).go(a, to_top).finish(0.0)]
        }
        ScenarioKind::StopAndGo => {
            let a = cfg.acceleration_mps2;
            vec![Motion::builder(0.0, s0, v)
                .stop_at(
                    along_for_distance(cfg.pause_distance_m, lat),
                    cfg.deceleration_mps2,
                )
                .go(0.0, cfg.pause_s)
                .go(a, if a > 0.0 { v / a } else { 0.0 })
                .finish(0.0)]
        }
        ScenarioKind::TwoCars => vec![
            Motion::builder(0.0, s0, v).finish(0.0),
            Motion::builder(cfg.second_car_delay_s, s0, v).finish(0.0),
        ],
    }
}

/// The ground truth of a scenario: where the car that matters is, at any time.
#[derive(Debug, Clone, PartialEq)]
pub struct Truth {
    cars: Vec<Motion>,
    lateral: f64,
}

impl Truth {
    /// The truth of `cfg`.
    pub fn new(cfg: &ScenarioConfig) -> Self {
        Truth {
            cars: motions(cfg),
            lateral: cfg.lateral_offset_m,
        }
    }

    /// The car that matters at `t` (s): the nearest one that has not yet
    /// passed the crossing, or, when all have passed, the last to pass.
    /// `None` before any car exists.
    pub fn at(&self, t: f64) -> Option<Geometry> {
        let present: Vec<(f64, f64)> = self.cars.iter().filter_map(|m| m.at(t)).collect();
        let ahead = present
            .iter()
            .filter(|(s, _)| *s >= 0.0)
            .min_by(|a, b| a.0.total_cmp(&b.0));
        let passed = present.iter().max_by(|a, b| a.0.total_cmp(&b.0));
        let &(along, v_along) = ahead.or(passed)?;
        let lat = self.lateral;
        let distance = (along * along + lat * lat).sqrt();
        Some(Geometry {
            along_m: along,
            lateral_m: lat,
            distance_m: distance,
            // d/dt sqrt(s² + l²) = s·ds/dt / d, and ds/dt = -v_along.
            approach_speed_mps: if distance > 0.0 {
                along * v_along / distance
            } else {
                0.0
            },
        })
    }
}

/// A source of simulated samples: the three onboard sources and the tracker.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SimSource {
    /// The range sensor unit.
    Range,
    /// The wheelchair camera.
    WheelchairCamera,
    /// The drone camera.
    DroneCamera,
    /// The motion tracker (ground truth).
    Tracker,
}

impl SimSource {
    /// All four, in table order.
    pub const ALL: [SimSource; 4] = [
        SimSource::Range,
        SimSource::WheelchairCamera,
        SimSource::DroneCamera,
        SimSource::Tracker,
    ];

    /// The onboard source, or `None` for the tracker.
    pub const fn onboard(self) -> Option<Source> {
        match self {
            SimSource::Range => Some(Source::Range),
            SimSource::WheelchairCamera => Some(Source::WheelchairCamera),
            SimSource::DroneCamera => Some(Source::DroneCamera),
            SimSource::Tracker => None,
        }
    }

    /// Stable name: the onboard source's name, or `tracker`.
    pub const fn name(self) -> &'static str {
        match self.onboard() {
            Some(s) => s.name(),
            None => "tracker",
        }
    }

    /// RNG stream of this source's draws (independent per source).
    const fn stream(self) -> u64 {
        match self {
            SimSource::Range => 1,
            SimSource::WheelchairCamera => 2,
            SimSource::DroneCamera => 3,
            SimSource::Tracker => 4,
        }
    }
}

impl From<Source> for SimSource {
    fn from(s: Source) -> Self {
        match s {
            Source::Range => SimSource::Range,
            Source::WheelchairCamera => SimSource::WheelchairCamera,
            Source::DroneCamera => SimSource::DroneCamera,
        }
    }
}

/// What one delivery saw.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SimView {
    /// The car, at the raw distance.
    Car,
    /// The RSU with no car in its cone: its background range.
    Background,
    /// A camera frame without a detection: clear up to the raw distance.
    Clear,
}

/// One raw delivery of one source, as a live sensor node would publish it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SimSample {
    /// When the measurement was taken (since the start of the run).
    pub time: TimeNs,
    /// Which source delivered it.
    pub source: SimSource,
    /// The raw measured distance (m): RSU minimum of four, camera triangle
    /// similarity, tracker truth; the background or the clear range.
    pub raw_distance: Meters,
    /// A car, the RSU's background or a camera's clear view. Only cars
    /// enter the dataset-layout table.
    pub view: SimView,
    /// The source's state after this sample, from its
    /// [`KinematicsEstimator`] (smoothed distance, approach speed, acceleration).
    pub state: Kinematics,
}

/// A simulated run: its configuration, its truth, the raw sample streams and
/// the same data resampled into the dataset's layout.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// The configuration it was made from.
    pub config: ScenarioConfig,
    /// The ground truth.
    pub truth: Truth,
    /// Every delivery of every source, sorted by time (ties in
    /// [`SimSource`] order).
    pub samples: Vec<SimSample>,
    /// The dataset-layout table (100 Hz ticks from 0 to `duration_s`).
    pub run: Run,
}

/// Standard normal draw (Box–Muller; `rand` has no normal distribution
/// without `rand_distr`).
fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>(); // (0, 1]
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

fn rng_for(seed: u64, source: SimSource) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(source.stream());
    rng
}

/// Sample instants of a sensor at `rate_hz` with a random phase, in `[0, duration]`.
fn instants(rng: &mut ChaCha8Rng, rate_hz: f64, duration_s: f64) -> Vec<TimeNs> {
    if !(rate_hz > 0.0 && rate_hz.is_finite()) {
        return Vec::new();
    }
    let period_ns = (1e9 / rate_hz).round() as i64;
    let phase = (rng.random::<f64>() * period_ns as f64) as i64;
    let end = TimeNs::from_secs(duration_s);
    (0..)
        .map(|k| TimeNs(phase + k * period_ns))
        .take_while(|t| *t <= end)
        .collect()
}

/// A raw delivery: (time, distance, what it saw).
type Raw = (TimeNs, f64, SimView);

/// The RSU's raw measurements: (time, minimum of the readings), its
/// background when no car is in its cone (with `report_clear`).
fn range_raw(cfg: &ScenarioConfig, truth: &Truth) -> Vec<Raw> {
    let m = cfg.sensors.range;
    let mut rng = rng_for(cfg.seed, SimSource::Range);
    let mut out = Vec::new();
    for t in instants(&mut rng, m.rate_hz, cfg.duration_s) {
        // Draw the readings whatever the geometry, so that the noise of one
        // sample does not depend on whether earlier ones saw the car.
        let noise: Vec<f64> = (0..m.readings.max(1)).map(|_| gaussian(&mut rng)).collect();
        let background =
            (cfg.sensors.report_clear).then_some((t, m.background_m, SimView::Background));
        let Some(g) = truth.at(t.as_secs()) else {
            out.extend(background);
            continue;
        };
        if !cfg.range_sees(&g) {
            out.extend(background);
            continue;
        }
        let hull = (g.distance_m - m.body_offset_m).max(0.0);
        let reading = noise
            .iter()
            .map(|z| (hull * (1.0 + m.sigma_fraction * z)).max(0.0))
            .fold(f64::INFINITY, f64::min);
        if reading <= m.max_range_m {
            out.push((t, reading, SimView::Car));
        } else {
            out.extend(background);
        }
    }
    out
}

/// A camera's raw measurements: (time, triangle-similarity distance), a
/// clear view up to its range for a frame without a detection (with
/// `report_clear`; a missed car is such a frame too).
fn camera_raw(cfg: &ScenarioConfig, truth: &Truth, source: SimSource, m: &CameraModel) -> Vec<Raw> {
    let mut rng = rng_for(cfg.seed, source);
    let scale = 1.0 + m.scale_sigma * gaussian(&mut rng);
    let wf = m.object_width_m * m.focal_px;
    let mut out = Vec::new();
    for t in instants(&mut rng, m.rate_hz, cfg.duration_s) {
        let miss = rng.random::<f64>() < m.miss_probability;
        let jitter = m.jitter_px * gaussian(&mut rng);
        let clear = (cfg.sensors.report_clear).then_some((t, m.max_range_m, SimView::Clear));
        let Some(g) = truth.at(t.as_secs()) else {
            out.extend(clear);
            continue;
        };
        if miss || !m.sees(&g) {
            out.extend(clear);
            continue;
        }
        // The box the detector would draw for a car seen at `scale`·d.
        let width_px = wf / (g.distance_m * scale) + jitter;
        if width_px <= 1.0 {
            out.extend(clear);
            continue;
        }
        out.push((t, wf / width_px, SimView::Car));
    }
    out
}

/// The tracker's raw measurements: exact distances.
fn tracker_raw(cfg: &ScenarioConfig, truth: &Truth) -> Vec<Raw> {
    let mut rng = rng_for(cfg.seed, SimSource::Tracker);
    instants(&mut rng, cfg.sensors.tracker.rate_hz, cfg.duration_s)
        .into_iter()
        .filter_map(|t| {
            truth
                .at(t.as_secs())
                .map(|g| (t, g.distance_m, SimView::Car))
        })
        .collect()
}

/// Runs each source's raw stream of cars through its estimator; a
/// background or a clear view keeps its distance, with no speed.
fn process(source: SimSource, raw: &[Raw]) -> Vec<SimSample> {
    let cfg = match source.onboard() {
        Some(s) => EstimatorConfig::published(s),
        // The tracker's kinematics are unsmoothed.
        None => EstimatorConfig {
            window: 1,
            ..EstimatorConfig::published(Source::Range)
        },
    };
    let mut est = KinematicsEstimator::new(cfg);
    raw.iter()
        .filter_map(|&(time, d, view)| {
            let state = match view {
                SimView::Car => est.push(time, Meters(d)).ok()?,
                SimView::Background | SimView::Clear => Kinematics {
                    distance: Meters(d),
                    speed: crossing_core::units::MetersPerSecond(0.0),
                    acceleration: crossing_core::units::MetersPerSecond2(0.0),
                },
            };
            Some(SimSample {
                time,
                source,
                raw_distance: Meters(d),
                view,
                state,
            })
        })
        .collect()
}

/// Resamples the streams onto the 100 Hz grid of the dataset's layout.
fn resample(label: String, duration_s: f64, samples: &[SimSample]) -> Run {
    let last = Tick::containing(TimeNs::from_secs(duration_s)).0.max(0);
    let n = (last + 1) as usize;
    // Per source (table order of SimSource), per tick: the last delivery.
    let mut delivered: [Vec<Option<Kinematics>>; 4] = std::array::from_fn(|_| vec![None; n]);
    for s in samples.iter().filter(|s| s.view == SimView::Car) {
        let tick = Tick::containing(s.time).0;
        if (0..=last).contains(&tick) {
            let slot = SimSource::ALL
                .iter()
                .position(|x| *x == s.source)
                .unwrap_or(0);
            delivered[slot][tick as usize] = Some(s.state);
        }
    }
    let mut held: [Option<Kinematics>; 4] = [None; 4];
    let rows = (0..n)
        .map(|i| {
            let mut cells = [Cell::default(); 4];
            for (slot, cell) in cells.iter_mut().enumerate() {
                let new = delivered[slot][i];
                if new.is_some() {
                    held[slot] = new;
                }
                *cell = Cell {
                    state: held[slot],
                    flag: new.is_some(),
                };
            }
            Row {
                line: i + 2,
                time_s: i as f64 / 100.0,
                sources: PerSource([cells[0], cells[1], cells[2]]),
                tracker: cells[3],
            }
        })
        .collect();
    Run {
        path: PathBuf::from(label),
        rows,
    }
}

/// Simulates `cfg`: the truth, every sensor's deliveries, and the table.
pub fn simulate(cfg: &ScenarioConfig) -> Scenario {
    let truth = Truth::new(cfg);
    let s = &cfg.sensors;
    let streams = [
        (SimSource::Range, range_raw(cfg, &truth)),
        (
            SimSource::WheelchairCamera,
            camera_raw(
                cfg,
                &truth,
                SimSource::WheelchairCamera,
                &s.wheelchair_camera,
            ),
        ),
        (
            SimSource::DroneCamera,
            camera_raw(cfg, &truth, SimSource::DroneCamera, &s.drone_camera),
        ),
        (SimSource::Tracker, tracker_raw(cfg, &truth)),
    ];
    let mut samples: Vec<SimSample> = streams
        .iter()
        .flat_map(|(src, raw)| process(*src, raw))
        .collect();
    samples.sort_by_key(|x| (x.time, x.source));
    let run = resample(cfg.label(), cfg.duration_s, &samples);
    Scenario {
        config: *cfg,
        truth,
        samples,
        run,
    }
}

impl Scenario {
    /// Whether the car that matters at `t` is in some onboard sensor's
    /// view (no car at all counts as seen: there is nothing to miss).
    pub fn car_in_view(&self, t: TimeNs) -> bool {
        self.truth
            .at(t.as_secs())
            .is_none_or(|g| self.config.any_sees(&g))
    }

    /// Every delivery as the stream sim-bridge publishes for it — the
    /// cars, the RSU's background and the cameras' clear views — on the
    /// 10 ms grid the table uses (the last delivery of each tick, stamped
    /// at the tick), with the truth as the tracker's stream.
    pub fn streams(&self) -> Vec<StreamSample> {
        let mut out: Vec<StreamSample> = Vec::new();
        let mut seq = [0u64; 4];
        let mut last_tick: [Option<Tick>; 4] = [None; 4];
        for x in &self.samples {
            let i = SimSource::ALL
                .iter()
                .position(|s| *s == x.source)
                .unwrap_or(0);
            let tick = Tick::containing(x.time);
            let sample = StreamSample {
                source: match x.source.onboard() {
                    Some(s) => StreamSource::Onboard(s),
                    None => StreamSource::Tracker,
                },
                seq: seq[i],
                time: tick.time(),
                state: x.state,
                observed: if x.view == SimView::Clear {
                    Observed::Clear
                } else {
                    Observed::Car
                },
            };
            if last_tick[i] == Some(tick) {
                // The table keeps a tick's last delivery: so does the stream.
                if let Some(prev) = out.iter_mut().rev().find(|p| p.source == sample.source) {
                    *prev = StreamSample {
                        seq: prev.seq,
                        ..sample
                    };
                }
                continue;
            }
            last_tick[i] = Some(tick);
            seq[i] += 1;
            out.push(sample);
        }
        out.sort_by_key(|x| x.time);
        out
    }

    /// The samples of one source, in time order.
    pub fn samples_of(&self, source: SimSource) -> impl Iterator<Item = &SimSample> + '_ {
        self.samples.iter().filter(move |s| s.source == source)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kinds_parse_by_name() {
        for k in ScenarioKind::ALL {
            assert_eq!(k.name().parse::<ScenarioKind>(), Ok(k));
        }
        assert!("walking".parse::<ScenarioKind>().is_err());
    }

    #[test]
    fn braking_stops_at_the_stop_distance() {
        let cfg = ScenarioConfig::new(ScenarioKind::Braking, 1);
        let t = Truth::new(&cfg);
        let g = t.at(cfg.duration_s).unwrap();
        assert!((g.distance_m - cfg.stop_distance_m).abs() < 1e-9, "{g:?}");
        assert!(g.approach_speed_mps.abs() < 1e-9);
        // Before braking it cruises.
        let g0 = t.at(0.5).unwrap();
        assert!((g0.along_m - (cfg.start_along_m - 0.5)).abs() < 1e-9);
    }

    #[test]
    fn passing_reaches_the_lateral_offset_and_recedes() {
        let cfg = ScenarioConfig::new(ScenarioKind::Passing, 1);
        let t = Truth::new(&cfg);
        let g = t.at(cfg.start_along_m / cfg.speed_mps).unwrap();
        assert!((g.distance_m - cfg.lateral_offset_m).abs() < 1e-9);
        let after = t.at(cfg.start_along_m / cfg.speed_mps + 1.0).unwrap();
        assert!(after.distance_m > 1.0 && after.approach_speed_mps < 0.0);
    }

    #[test]
    fn two_cars_switch_to_the_second_after_the_first_passes() {
        let cfg = ScenarioConfig::new(ScenarioKind::TwoCars, 1);
        let t = Truth::new(&cfg);
        // First car passes at 4 s; the second entered at 3 s, 4 m away.
        let g = t.at(4.5).unwrap();
        assert!((g.along_m - 2.5).abs() < 1e-9, "{g:?}");
    }

    #[test]
    fn stop_and_go_pauses_then_passes() {
        let cfg = ScenarioConfig::new(ScenarioKind::StopAndGo, 1);
        let t = Truth::new(&cfg);
        let stands: Vec<f64> = (0..900)
            .map(|i| i as f64 / 100.0)
            .filter(|&x| t.at(x).unwrap().approach_speed_mps.abs() < 1e-9)
            .collect();
        assert!(!stands.is_empty());
        let span = stands.last().unwrap() - stands.first().unwrap();
        assert!((span - cfg.pause_s).abs() < 0.02, "stood {span} s");
        assert!(t.at(cfg.duration_s).unwrap().along_m < 0.0, "it passes");
    }
}
