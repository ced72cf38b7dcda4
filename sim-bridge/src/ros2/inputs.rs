//! The RoboMaster robots' ROS 2 topics as this project's inputs, without
//! any network: which topic is which input (the `[ros2]` configuration),
//! the enabled ToF ranges combined into one RSU reading, the tracker's two
//! poses into a truth sample, and camera images into JPEG frames.
//!
//! The live bridge (`sim-bridge ros2`), the bag replay and `preprocess`
//! all convert through [`Converter`], so a bag and a live robot give the
//! same samples. Every refused message is counted by reason.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::{bail, Context, Result};
use crossing_core::Source;
use crossing_ros2::msgs::{CompressedImage, Image, PoseStamped, Range, RosMessage};
use crossing_ros2::rmw_zenoh::{self, qualified_name, Distro};
use crossing_ros2::{Refusal, RefusalCounters};
use crossing_wire::wire::{FrameMsg, RsuReading, TruthSample};
use serde::{Deserialize, Serialize};

/// How ROS 2 reaches Zenoh.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Layout {
    /// rmw_zenoh: `<domain>/<topic>/<type>/<hash>`, attachment on every sample.
    RmwZenoh,
    /// zenoh-bridge-ros2dds: key = topic name (no leading '/'), payload = CDR.
    Ros2dds,
}

/// The `[ros2]` configuration: the robots' namespaces and topic names.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Ros2Config {
    /// rmw_zenoh or the ros2dds bridge.
    pub layout: Layout,
    /// ROS_DOMAIN_ID.
    pub domain: u32,
    /// The wheelchair robot's namespace (RM_w).
    pub wheelchair_namespace: String,
    /// The enabled ToF range topics (one to four), relative to the
    /// wheelchair's namespace: robomaster_ros publishes `range_<i>` only for
    /// a sensor enabled (`tof_<i>:=true`) and connected.
    pub ranges: Vec<String>,
    /// The ranges of one reading lie within this window (ms) of its first.
    pub range_window_ms: f64,
    /// Wheelchair camera topic (sensor_msgs/Image), relative; empty: none.
    pub wheelchair_camera: String,
    /// Its compressed companion (sensor_msgs/CompressedImage); empty: none.
    pub wheelchair_camera_compressed: String,
    /// The drone robot's namespace (RM_d); empty: no drone camera.
    pub drone_namespace: String,
    /// Drone camera topic, relative to the drone's namespace.
    pub drone_camera: String,
    /// Its compressed companion.
    pub drone_camera_compressed: String,
    /// Motion-tracker pose of the wheelchair robot (absolute topic).
    pub wheelchair_pose: String,
    /// Motion-tracker pose of the car robot (absolute topic).
    pub car_pose: String,
    /// The two poses of one truth sample must lie within this window (ms).
    pub pose_window_ms: f64,
    /// Decision output: std_msgs/Bool, relative to the wheelchair's namespace.
    pub safe_topic: String,
    /// Decision output: std_msgs/String with verdict, mode and danger.
    pub status_topic: String,
    /// The wheelchair robot's (and the tracker's) ROS 2 distribution
    /// (rmw_zenoh layout): its inputs are accepted, the decisions
    /// published and advertised on its keys.
    pub distro: Distro,
    /// The drone robot's ROS 2 distribution (rmw_zenoh layout), recognised
    /// with `auto` from the drone's own tokens: its camera is accepted and
    /// subscribed on its keys.
    pub drone_distro: Distro,
    /// More accepted type hashes per ROS type (`"sensor_msgs/msg/Range" = ["RIHS01_..."]`).
    pub extra_type_hashes: BTreeMap<String, Vec<String>>,
    /// The ROS node name this bridge appears as.
    pub node_name: String,
}

impl Default for Ros2Config {
    fn default() -> Self {
        Ros2Config {
            layout: Layout::RmwZenoh,
            domain: 0,
            wheelchair_namespace: "rm_w".into(),
            ranges: ["range_0", "range_1", "range_2", "range_3"]
                .map(String::from)
                .to_vec(),
            range_window_ms: 50.0,
            wheelchair_camera: "camera/image_color".into(),
            wheelchair_camera_compressed: String::new(),
            drone_namespace: "rm_d".into(),
            drone_camera: "camera/image_color".into(),
            drone_camera_compressed: String::new(),
            wheelchair_pose: "/optitrack/rm_w".into(),
            car_pose: "/optitrack/rm_c".into(),
            pose_window_ms: 20.0,
            safe_topic: "crossing/safe_to_cross".into(),
            status_topic: "crossing/status".into(),
            distro: Distro::Auto,
            drone_distro: Distro::Auto,
            extra_type_hashes: BTreeMap::new(),
            node_name: "crossing_bridge".into(),
        }
    }
}

/// What a topic feeds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// The `i`-th configured ToF sensor.
    Range(usize),
    /// A camera's raw images.
    Image(Source),
    /// A camera's compressed images.
    Compressed(Source),
    /// The tracker's pose of the wheelchair.
    WheelchairPose,
    /// The tracker's pose of the car.
    CarPose,
}

impl Role {
    /// The ROS type the topic carries.
    pub fn ros_type(self) -> &'static str {
        match self {
            Role::Range(_) => Range::ROS_TYPE,
            Role::Image(_) => Image::ROS_TYPE,
            Role::Compressed(_) => CompressedImage::ROS_TYPE,
            Role::WheelchairPose | Role::CarPose => PoseStamped::ROS_TYPE,
        }
    }

    /// Whether the drone robot publishes the topic (its camera).
    pub fn is_drone(self) -> bool {
        matches!(
            self,
            Role::Image(Source::DroneCamera) | Role::Compressed(Source::DroneCamera)
        )
    }
}

impl Ros2Config {
    /// Reads the `[ros2]` table of a TOML file (or a file that is only that table's body).
    pub fn load(path: &Path) -> Result<Ros2Config> {
        let text =
            std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        let v: toml::Value =
            toml::from_str(&text).with_context(|| format!("parsing {}", path.display()))?;
        let table = match v.get("ros2") {
            Some(t) => t.clone(),
            None => v,
        };
        let c: Ros2Config = table
            .try_into()
            .with_context(|| format!("{}: in [ros2]", path.display()))?;
        c.validate()?;
        Ok(c)
    }

    /// Checks the values that would otherwise fail late.
    pub fn validate(&self) -> Result<()> {
        if !(self.range_window_ms > 0.0 && self.pose_window_ms > 0.0) {
            bail!("ros2.range_window_ms and ros2.pose_window_ms must be positive");
        }
        if self.ranges.is_empty()
            || self.ranges.len() > 4
            || self.ranges.iter().any(|r| r.is_empty())
        {
            bail!("ros2.ranges: one to four topic names needed (the enabled ToF sensors)");
        }
        let mut seen = self.ranges.clone();
        seen.sort();
        seen.dedup();
        if seen.len() != self.ranges.len() {
            bail!("ros2.ranges: a topic is named twice");
        }
        Ok(())
    }

    /// Every input topic (fully qualified) with its role.
    pub fn topics(&self) -> Vec<(String, Role)> {
        let w = &self.wheelchair_namespace;
        let mut v: Vec<(String, Role)> = self
            .ranges
            .iter()
            .enumerate()
            .map(|(i, t)| (qualified_name(w, t), Role::Range(i)))
            .collect();
        let mut cam = |ns: &str, raw: &str, comp: &str, s: Source| {
            if !raw.is_empty() {
                v.push((qualified_name(ns, raw), Role::Image(s)));
            }
            if !comp.is_empty() {
                v.push((qualified_name(ns, comp), Role::Compressed(s)));
            }
        };
        cam(
            w,
            &self.wheelchair_camera,
            &self.wheelchair_camera_compressed,
            Source::WheelchairCamera,
        );
        if !self.drone_namespace.is_empty() {
            cam(
                &self.drone_namespace,
                &self.drone_camera,
                &self.drone_camera_compressed,
                Source::DroneCamera,
            );
        }
        if !self.wheelchair_pose.is_empty() && !self.car_pose.is_empty() {
            v.push((
                qualified_name("", &self.wheelchair_pose),
                Role::WheelchairPose,
            ));
            v.push((qualified_name("", &self.car_pose), Role::CarPose));
        }
        v
    }

    /// The configured distribution of the robot publishing a role's topic:
    /// `drone_distro` for the drone's camera, `distro` for the rest.
    pub fn distro_of(&self, role: Role) -> Distro {
        if role.is_drone() {
            self.drone_distro
        } else {
            self.distro
        }
    }

    /// Whether `hash` is accepted for a role's topic: `TypeHashNotSupported`
    /// from Humble, one of the type's RIHS01 hashes from Jazzy, as the
    /// publishing robot's distribution ([`Ros2Config::distro_of`]) says;
    /// both with [`Distro::Auto`], where each sample's key says its
    /// distribution.
    pub fn hash_ok(&self, role: Role, hash: &str) -> bool {
        let ros_type = role.ros_type();
        let distro = self.distro_of(role);
        let humble = distro != Distro::Jazzy && hash == rmw_zenoh::HASH_NOT_SUPPORTED;
        let rihs = distro != Distro::Humble
            && crossing_ros2::msgs::accepted_hashes(ros_type).is_some_and(|h| h.contains(&hash));
        humble
            || rihs
            || self
                .extra_type_hashes
                .get(ros_type)
                .is_some_and(|h| h.iter().any(|x| x == hash))
    }

    /// The Zenoh key expression to subscribe for a topic (any hash in the rmw_zenoh layout).
    pub fn subscribe_key(&self, fq_topic: &str, role: Role) -> String {
        match self.layout {
            Layout::RmwZenoh => rmw_zenoh::topic_key_any_hash(
                self.domain,
                fq_topic,
                &crossing_ros2::msgs::dds_type_name(role.ros_type()),
            ),
            Layout::Ros2dds => fq_topic.trim_matches('/').to_owned(),
        }
    }
}

/// A converted sample, in the sender's clock (ns).
#[derive(Debug, Clone, PartialEq)]
pub enum Output {
    /// The RSU's ranges (slots of sensors not in the reading carry its minimum).
    Rsu(RsuReading),
    /// A camera frame for the camera node.
    Frame(FrameMsg),
    /// The tracker's truth.
    Truth(TruthSample),
}

/// Combines the newest sample of each of `N` slots when all lie within a window.
#[derive(Debug, Clone)]
struct Combiner<const N: usize, T: Copy> {
    latest: [Option<(i64, T)>; N],
    window_ns: i64,
    last_emitted: i64,
}

impl<const N: usize, T: Copy> Combiner<N, T> {
    fn new(window_ms: f64) -> Self {
        Combiner {
            latest: [None; N],
            window_ns: (window_ms * 1e6) as i64,
            last_emitted: i64::MIN,
        }
    }
    /// Stores slot `i`; returns the set (stamped with its oldest time) when complete.
    fn push(&mut self, i: usize, t: i64, v: T) -> Option<(i64, [T; N])> {
        self.latest[i] = Some((t, v));
        let all: Option<Vec<(i64, T)>> = self.latest.iter().copied().collect();
        let all = all?;
        let lo = all.iter().map(|x| x.0).min()?;
        let hi = all.iter().map(|x| x.0).max()?;
        if hi - lo > self.window_ns || lo <= self.last_emitted {
            return None;
        }
        self.last_emitted = lo;
        let vals: [T; N] = std::array::from_fn(|k| all[k].1);
        Some((lo, vals))
    }
}

/// What one ToF reading says.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RangeValue {
    /// An object at this distance (m).
    Distance(f64),
    /// No distance: robomaster_ros's invalid reading (`range = max_range`,
    /// also what a too-close object gives) or REP-117 `+Inf`. Not a far
    /// car: it carries no evidence of a clear road.
    NoEvidence,
}

/// The counts of [`RangeRounds`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct RangeCounts {
    /// Enabled sensors absent from a reading's window (counted per sensor).
    pub missing: u64,
    /// Readings withheld because a sensor answered [`RangeValue::NoEvidence`].
    pub withheld: u64,
    /// Samples not newer than the last reading's first (too late to join one).
    pub late: u64,
}

/// One reading being gathered: its first stamp and each sensor's answer.
type Round = (i64, Vec<Option<RangeValue>>);

/// Groups the enabled sensors' samples into readings: a reading opens with
/// the first sample after the last one and takes every sensor's sample
/// stamped within `window_ns` of it; it closes when every enabled sensor
/// answered, or when a sample beyond the window (or a second one of a
/// sensor) arrives. Its distance is the minimum of the sensors that
/// answered; one that did not is counted, not waited for. A reading with
/// a [`RangeValue::NoEvidence`] answer is withheld (counted): the RSU says
/// nothing rather than the other sensors' farther distance.
#[derive(Debug, Clone)]
pub struct RangeRounds {
    n: usize,
    window_ns: i64,
    open: Option<Round>,
    last_start: i64,
    /// What was counted.
    pub counts: RangeCounts,
}

impl RangeRounds {
    /// Readings of `n` sensors within `window_ms`.
    pub fn new(n: usize, window_ms: f64) -> Self {
        RangeRounds {
            n,
            window_ns: (window_ms * 1e6) as i64,
            open: None,
            last_start: i64::MIN,
            counts: RangeCounts::default(),
        }
    }

    /// Sensor `i` read `v` at `t` (ns); returns the reading this closes, if any.
    pub fn push(&mut self, i: usize, t: i64, v: RangeValue) -> Option<Round> {
        if i >= self.n {
            return None;
        }
        if t <= self.last_start {
            self.counts.late += 1;
            return None;
        }
        let mut closed = None;
        if let Some((start, got)) = &self.open {
            if t > start + self.window_ns || t < *start || got[i].is_some() {
                closed = self.close();
            }
        }
        let n = self.n;
        let (_, got) = self.open.get_or_insert_with(|| (t, vec![None; n]));
        got[i] = Some(v);
        if got.iter().all(Option::is_some) {
            return self.close().or(closed);
        }
        closed
    }

    /// Closes the open reading: `None` if withheld (or none open).
    fn close(&mut self) -> Option<Round> {
        let (start, got) = self.open.take()?;
        self.last_start = start;
        self.counts.missing += got.iter().filter(|g| g.is_none()).count() as u64;
        if got.contains(&Some(RangeValue::NoEvidence)) {
            self.counts.withheld += 1;
            return None;
        }
        Some((start, got))
    }
}

/// The four wire slots of a reading: each answered sensor's distance in its
/// slot, every other slot the reading's minimum (so the RSU's distance, the
/// minimum of the four, is the minimum of the sensors that answered).
fn rsu_slots(got: &[Option<RangeValue>]) -> Option<[f64; 4]> {
    let d: Vec<Option<f64>> = got
        .iter()
        .map(|g| match g {
            Some(RangeValue::Distance(x)) => Some(*x),
            _ => None,
        })
        .collect();
    let min = d.iter().flatten().copied().reduce(f64::min)?;
    Some(std::array::from_fn(|k| {
        d.get(k).copied().flatten().unwrap_or(min)
    }))
}

/// Converts ROS 2 messages into this project's inputs.
pub struct Converter {
    roles: BTreeMap<String, Role>,
    /// The ToF sensors' readings.
    pub ranges: RangeRounds,
    poses: Combiner<2, [f64; 3]>,
    seq: [u64; 4],
    prev_truth: Option<(i64, f64, f64)>,
    epoch: u64,
    /// Refused messages by reason.
    pub refusals: RefusalCounters,
    /// Messages on topics not configured.
    pub unknown_topics: u64,
}

/// What a range message says. robomaster_ros (`modules/tof.py`, 0.2.0)
/// writes `range = max_range` (10 m) for every reading the sensor flags
/// invalid, whatever the cause (nothing in range, or an object too close):
/// that and REP-117 `+Inf` are [`RangeValue::NoEvidence`]; REP-117 `-Inf`
/// (too close) is 0 m. NaN and other negative values are refused (`None`).
pub fn range_value(r: &Range) -> Option<RangeValue> {
    let v = r.range;
    if v == f32::NEG_INFINITY {
        return Some(RangeValue::Distance(0.0));
    }
    if v.is_nan() || v < 0.0 {
        return None;
    }
    let m = r.max_range;
    if v == f32::INFINITY || (m.is_finite() && m > 0.0 && v >= m) {
        return Some(RangeValue::NoEvidence);
    }
    Some(RangeValue::Distance(v as f64))
}

fn stamp_or(h: &crossing_ros2::msgs::Header, fallback_ns: i64) -> i64 {
    let t = h.stamp.as_ns();
    if t > 0 {
        t
    } else {
        fallback_ns
    }
}

/// Raw image bytes as 8-bit BGR rows (no padding), or why not.
pub fn image_to_bgr(img: &Image) -> Result<Vec<u8>, Refusal> {
    let ch = match img.encoding.as_str() {
        "bgr8" | "rgb8" => 3,
        "mono8" | "8UC1" => 1,
        "bgra8" | "rgba8" => 4,
        _ => return Err(Refusal::BadValue),
    };
    let (w, h, step) = (img.width as usize, img.height as usize, img.step as usize);
    if w == 0 || h == 0 || w > 8192 || h > 8192 || step < w * ch {
        return Err(Refusal::BadValue);
    }
    if img.data.len() < step * (h - 1) + w * ch {
        return Err(Refusal::BadValue);
    }
    let mut out = Vec::with_capacity(w * h * 3);
    for row in 0..h {
        let r = &img.data[row * step..row * step + w * ch];
        for px in r.chunks_exact(ch) {
            match img.encoding.as_str() {
                "bgr8" | "bgra8" => out.extend_from_slice(&px[..3]),
                "rgb8" | "rgba8" => out.extend_from_slice(&[px[2], px[1], px[0]]),
                _ => out.extend_from_slice(&[px[0], px[0], px[0]]),
            }
        }
    }
    Ok(out)
}

/// BGR rows to JPEG (OpenCV).
pub fn bgr_to_jpeg(bgr: &[u8], width: u32, height: u32) -> Result<Vec<u8>> {
    use opencv::core::{Mat, Scalar, CV_8UC3};
    use opencv::prelude::*;
    let mut m =
        Mat::new_rows_cols_with_default(height as i32, width as i32, CV_8UC3, Scalar::all(0.0))?;
    let dst = m.data_bytes_mut()?;
    if dst.len() != bgr.len() {
        bail!("image size mismatch");
    }
    dst.copy_from_slice(bgr);
    crossing_vision::encode_jpeg(&m)
}

fn jpeg_magic(b: &[u8]) -> bool {
    b.starts_with(&[0xff, 0xd8])
}

impl Converter {
    /// A converter for `cfg`'s topics; `epoch` stamps the RSU readings.
    pub fn new(cfg: &Ros2Config, epoch: u64) -> Self {
        Converter {
            roles: cfg.topics().into_iter().collect(),
            ranges: RangeRounds::new(cfg.ranges.len(), cfg.range_window_ms),
            poses: Combiner::new(cfg.pose_window_ms),
            seq: [0; 4],
            prev_truth: None,
            epoch,
            refusals: RefusalCounters::default(),
            unknown_topics: 0,
        }
    }

    /// The role of a fully qualified topic.
    pub fn role(&self, fq_topic: &str) -> Option<Role> {
        self.roles.get(fq_topic).copied()
    }

    /// Converts one message of `fq_topic` (CDR with header) received at
    /// `recv_ns`. `None`: nothing to publish yet (or refused and counted).
    pub fn on_message(&mut self, fq_topic: &str, cdr: &[u8], recv_ns: i64) -> Option<Output> {
        let Some(role) = self.role(fq_topic) else {
            self.unknown_topics += 1;
            return None;
        };
        match self.convert(role, cdr, recv_ns) {
            Ok(o) => o,
            Err(r) => {
                self.refusals.count(r);
                tracing::debug!(topic = fq_topic, reason = r.name(), "ROS 2 sample refused");
                None
            }
        }
    }

    fn convert(&mut self, role: Role, cdr: &[u8], recv_ns: i64) -> Result<Option<Output>, Refusal> {
        let bad_cdr = |_| Refusal::MalformedCdr;
        match role {
            Role::Range(i) => {
                let r = Range::decode(cdr).map_err(bad_cdr)?;
                let v = range_value(&r).ok_or(Refusal::BadValue)?;
                let t = stamp_or(&r.header, recv_ns);
                let Some((t, got)) = self.ranges.push(i, t, v) else {
                    return Ok(None);
                };
                let Some(ranges) = rsu_slots(&got) else {
                    return Ok(None);
                };
                self.seq[0] += 1;
                Ok(Some(Output::Rsu(RsuReading {
                    epoch: self.epoch,
                    seq: self.seq[0] - 1,
                    time_ns: t,
                    ranges,
                })))
            }
            Role::Image(src) => {
                let img = Image::decode(cdr).map_err(bad_cdr)?;
                let bgr = image_to_bgr(&img)?;
                let jpeg =
                    bgr_to_jpeg(&bgr, img.width, img.height).map_err(|_| Refusal::BadValue)?;
                Ok(Some(self.frame(src, stamp_or(&img.header, recv_ns), jpeg)))
            }
            Role::Compressed(src) => {
                let c = CompressedImage::decode(cdr).map_err(bad_cdr)?;
                let jpeg = if jpeg_magic(&c.data) {
                    c.data
                } else {
                    // PNG (or another format OpenCV reads): re-encode as JPEG.
                    let m = crossing_vision::decode_jpeg(&c.data).map_err(|_| Refusal::BadValue)?;
                    crossing_vision::encode_jpeg(&m).map_err(|_| Refusal::BadValue)?
                };
                Ok(Some(self.frame(src, stamp_or(&c.header, recv_ns), jpeg)))
            }
            Role::WheelchairPose | Role::CarPose => {
                let p = PoseStamped::decode(cdr).map_err(bad_cdr)?;
                if !p.position.iter().all(|x| x.is_finite()) {
                    return Err(Refusal::BadValue);
                }
                let slot = usize::from(role == Role::CarPose);
                let t = stamp_or(&p.header, recv_ns);
                Ok(self.poses.push(slot, t, p.position).map(|(t, [w, c])| {
                    let d = ((c[0] - w[0]).powi(2) + (c[1] - w[1]).powi(2) + (c[2] - w[2]).powi(2))
                        .sqrt();
                    Output::Truth(self.truth(t, d))
                }))
            }
        }
    }

    fn frame(&mut self, src: Source, t: i64, jpeg: Vec<u8>) -> Output {
        let k = if src == Source::DroneCamera { 2 } else { 1 };
        self.seq[k] += 1;
        Output::Frame(FrameMsg {
            source: src,
            seq: self.seq[k] - 1,
            time_ns: t,
            jpeg,
        })
    }

    /// Truth from consecutive distances: approach speed `-(Δd)/(Δt)` and
    /// its change, as the published preprocessing computes them.
    fn truth(&mut self, t: i64, d: f64) -> TruthSample {
        let (v, a) = match self.prev_truth {
            Some((t0, d0, v0)) if t > t0 => {
                let dt = (t - t0) as f64 * 1e-9;
                let v = -(d - d0) / dt;
                (v, (v - v0) / dt)
            }
            _ => (0.0, 0.0),
        };
        self.prev_truth = Some((t, d, v));
        self.seq[3] += 1;
        TruthSample {
            seq: self.seq[3] - 1,
            time_ns: t,
            distance: d,
            speed: v,
            acceleration: a,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crossing_ros2::msgs::{Header, Time};

    fn range(t_ns: i64, v: f32) -> Vec<u8> {
        Range {
            header: Header {
                stamp: Time::from_ns(t_ns),
                frame_id: "tof".into(),
            },
            radiation_type: 1,
            max_range: 10.0,
            range: v,
            variance: Some(0.0),
            ..Default::default()
        }
        .encode()
    }

    #[test]
    fn four_ranges_make_one_reading_with_their_minimum() {
        let cfg = Ros2Config::default();
        let mut c = Converter::new(&cfg, 1);
        let t = 1_000_000_000;
        assert!(c.on_message("/rm_w/range_0", &range(t, 2.0), 0).is_none());
        assert!(c
            .on_message("/rm_w/range_1", &range(t + 2_000_000, 1.5), 0)
            .is_none());
        assert!(c
            .on_message("/rm_w/range_2", &range(t + 4_000_000, 9.5), 0)
            .is_none());
        let Some(Output::Rsu(r)) = c.on_message("/rm_w/range_3", &range(t + 6_000_000, 3.0), 0)
        else {
            panic!("no reading")
        };
        assert_eq!(r.ranges, [2.0, 1.5, 9.5, 3.0]);
        assert_eq!(r.time_ns, t);
        assert_eq!(r.measurement().distance.0, 1.5);
        // The next round's first sensor alone does not make a reading.
        assert!(c
            .on_message("/rm_w/range_0", &range(t + 100_000_000, 1.0), 0)
            .is_none());
        // NaN and garbage are counted refusals.
        assert!(c
            .on_message("/rm_w/range_1", &range(t, f32::NAN), 0)
            .is_none());
        assert!(c.on_message("/rm_w/range_1", &[0, 1, 0, 0, 9], 0).is_none());
        assert_eq!(c.refusals.get(Refusal::BadValue), 1);
        assert_eq!(c.refusals.get(Refusal::MalformedCdr), 1);
        assert!(c.on_message("/elsewhere", &[], 0).is_none());
        assert_eq!(c.unknown_topics, 1);
    }

    fn rsu(o: Option<Output>) -> Option<RsuReading> {
        match o {
            Some(Output::Rsu(r)) => Some(r),
            _ => None,
        }
    }

    #[test]
    fn a_subset_of_sensors_reads_without_waiting_for_the_others() {
        // robomaster_ros publishes range_<i> only for an enabled, connected sensor.
        let cfg = Ros2Config {
            ranges: vec!["range_1".into(), "range_3".into()],
            ..Ros2Config::default()
        };
        cfg.validate().unwrap();
        let mut c = Converter::new(&cfg, 1);
        let t = 1_000_000_000;
        assert!(c.on_message("/rm_w/range_1", &range(t, 2.5), 0).is_none());
        let r = rsu(c.on_message("/rm_w/range_3", &range(t + 1_000_000, 1.25), 0)).unwrap();
        assert_eq!(r.ranges, [2.5, 1.25, 1.25, 1.25]);
        assert_eq!(r.measurement().distance.0, 1.25);
        assert_eq!(r.time_ns, t);
        // range_3 falls silent: the next round closes with range_1 alone
        // when a sample beyond the window arrives, and the silence is counted.
        let t2 = t + 100_000_000;
        assert!(c.on_message("/rm_w/range_1", &range(t2, 2.0), 0).is_none());
        let r = rsu(c.on_message("/rm_w/range_1", &range(t2 + 100_000_000, 1.9), 0)).unwrap();
        assert_eq!((r.time_ns, r.measurement().distance.0), (t2, 2.0));
        assert_eq!(c.ranges.counts.missing, 1);
        // A sensor not configured is an unknown topic, not a slot.
        assert!(c.on_message("/rm_w/range_0", &range(t2, 0.1), 0).is_none());
        assert_eq!(c.unknown_topics, 1);
        // One sensor configured: every sample is a reading.
        let one = Ros2Config {
            ranges: vec!["range_2".into()],
            ..Ros2Config::default()
        };
        let mut c = Converter::new(&one, 1);
        assert!(rsu(c.on_message("/rm_w/range_2", &range(t, 4.0), 0)).is_some());
        assert!(rsu(c.on_message("/rm_w/range_2", &range(t + 100_000_000, 3.9), 0)).is_some());
        // None, five, or a topic twice: refused at load.
        for bad in [
            vec![],
            vec!["range_0".to_string(); 2],
            vec!["range_0".to_string(); 5],
        ] {
            assert!(Ros2Config {
                ranges: bad,
                ..Ros2Config::default()
            }
            .validate()
            .is_err());
        }
    }

    /// Hazard: a ToF flags its reading invalid because the car is too
    /// close; robomaster_ros publishes it as `range = max_range` (10 m), the
    /// value of an empty road. It must not read as a far car.
    #[test]
    fn a_max_range_reading_is_no_far_car_and_withholds_the_reading() {
        let cfg = Ros2Config::default();
        let mut c = Converter::new(&cfg, 1);
        let t = 1_000_000_000;
        for (i, v) in [(0, 6.0), (1, 10.0), (2, 7.0)] {
            assert!(c
                .on_message(&format!("/rm_w/range_{i}"), &range(t + i as i64, v), 0)
                .is_none());
        }
        // The fourth completes the round, but a sensor said max_range: withheld.
        assert!(c
            .on_message("/rm_w/range_3", &range(t + 3, 8.0), 0)
            .is_none());
        assert_eq!(c.ranges.counts.withheld, 1);
        // REP-117 +Inf likewise; -Inf (too close) is 0 m.
        let r = |v: f32| {
            range_value(&Range {
                range: v,
                max_range: 10.0,
                ..Default::default()
            })
        };
        assert_eq!(r(10.0), Some(RangeValue::NoEvidence));
        assert_eq!(r(f32::INFINITY), Some(RangeValue::NoEvidence));
        assert_eq!(r(f32::NEG_INFINITY), Some(RangeValue::Distance(0.0)));
        assert_eq!(r(9.99), Some(RangeValue::Distance(9.99f32 as f64)));
        assert_eq!(r(f32::NAN), None);
        assert_eq!(r(-1.0), None);
        // The next round with honest values reads again.
        let t2 = t + 100_000_000;
        for i in 0..3 {
            c.on_message(&format!("/rm_w/range_{i}"), &range(t2 + i, 6.0), 0);
        }
        let got = rsu(c.on_message("/rm_w/range_3", &range(t2 + 3, 0.5), 0)).unwrap();
        assert_eq!(got.measurement().distance.0, 0.5);
    }

    #[test]
    fn the_documented_ros2_table_is_the_default() {
        let doc = include_str!("../../../docs/ros2.md");
        let start = doc
            .find("```toml\n[ros2]")
            .expect("docs/ros2.md has the [ros2] block")
            + 8;
        let end = start + doc[start..].find("```").unwrap();
        let v: toml::Value = toml::from_str(&doc[start..end]).unwrap();
        let c: Ros2Config = v.get("ros2").unwrap().clone().try_into().unwrap();
        assert_eq!(c, Ros2Config::default());
    }

    #[test]
    fn images_become_bgr() {
        let img = Image {
            height: 1,
            width: 2,
            encoding: "rgb8".into(),
            step: 8,
            data: vec![1, 2, 3, 4, 5, 6, 0, 0],
            ..Default::default()
        };
        assert_eq!(image_to_bgr(&img), Ok(vec![3, 2, 1, 6, 5, 4]));
        let short = Image {
            data: vec![1, 2],
            ..img.clone()
        };
        assert_eq!(image_to_bgr(&short), Err(Refusal::BadValue));
        let odd = Image {
            encoding: "yuv422".into(),
            ..img
        };
        assert_eq!(image_to_bgr(&odd), Err(Refusal::BadValue));
    }

    #[test]
    fn hashes_are_checked() {
        let mut cfg = Ros2Config::default();
        let humble = rmw_zenoh::HASH_NOT_SUPPORTED;
        let r = Role::Range(0);
        let drone = Role::Image(Source::DroneCamera);
        // Auto: each sample's key says its distribution.
        assert!(cfg.hash_ok(r, Range::TYPE_HASHES[1]));
        assert!(cfg.hash_ok(r, humble));
        assert!(!cfg.hash_ok(r, "RIHS01_00"));
        cfg.distro = Distro::Humble;
        assert!(cfg.hash_ok(r, humble));
        assert!(!cfg.hash_ok(r, Range::TYPE_HASHES[0]));
        cfg.distro = Distro::Jazzy;
        assert!(!cfg.hash_ok(r, humble));
        assert!(cfg.hash_ok(r, Range::TYPE_HASHES[0]));
        // The drone's camera goes by the drone's distribution, not the wheelchair's.
        assert!(cfg.hash_ok(drone, humble), "drone_distro auto");
        cfg.drone_distro = Distro::Humble;
        assert!(cfg.hash_ok(drone, humble));
        assert!(!cfg.hash_ok(drone, Image::TYPE_HASHES[0]));
        assert!(!cfg.hash_ok(Role::Image(Source::WheelchairCamera), humble));
        assert_eq!(
            cfg.subscribe_key("/rm_w/range_0", Role::Range(0)),
            "0/rm_w/range_0/sensor_msgs::msg::dds_::Range_/*"
        );
    }
}
