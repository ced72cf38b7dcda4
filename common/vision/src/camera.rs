//! What the drone and the wheelchair share to run a camera: the `--camera`
//! spec, the `[vision]` settings table, the frame loop that turns a
//! [`VisionPipeline`] into stamped distances with per-frame statistics, and
//! the `calibrate` command's implementation.
//!
//! Not here: Zenoh (the agents subscribe to frames themselves and feed an
//! [`EncodedFrameSource`]), publishing, kinematics and fusion. This keeps the
//! `vision` feature free of any network dependency.

use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};

use super::detector::{Detection, DetectorConfig};
use super::distance::{fit_focal_length, DistanceParams, FocalFit};
use super::frame_source::{
    CameraDevice, EncodedFrameSource, FrameFeed, FrameSource, FrameSourceConfig,
};
use super::jpeg_decode::{Reduction, MIN_DECODED_BOX_PX};
use super::render::CameraModel;
use super::{Estimate, Step, Timings, VisionPipeline};
use crossing_core::admission::Plausibility;
use crossing_core::units::{Meters, TimeNs};
use crossing_core::Source;

/// Where an agent's frames come from, as given to `--camera`:
/// `zenoh`, `video:PATH`, `images:DIR` or `device:N` (N an index or a path).
#[derive(Debug, Clone, PartialEq)]
pub enum CameraSpec {
    /// `FrameMsg`s received on the agent's frame key.
    Zenoh,
    /// A video file, paced to its frame rate.
    Video(PathBuf),
    /// A directory of images, paced to the configured frame rate.
    Images(PathBuf),
    /// A live camera.
    Device(CameraDevice),
}

impl FromStr for CameraSpec {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || {
            format!(
                "camera `{s}`: expected `zenoh`, `video:PATH`, `images:DIR` or `device:N` \
                 (N a device index or path)"
            )
        };
        if s == "zenoh" {
            return Ok(CameraSpec::Zenoh);
        }
        let (kind, rest) = s.split_once(':').ok_or_else(bad)?;
        if rest.is_empty() {
            return Err(bad());
        }
        Ok(match kind {
            "video" => CameraSpec::Video(rest.into()),
            "images" => CameraSpec::Images(rest.into()),
            "device" => CameraSpec::Device(match rest.parse::<i32>() {
                Ok(i) if i >= 0 => CameraDevice::Index(i),
                _ => CameraDevice::Path(rest.to_owned()),
            }),
            _ => return Err(bad()),
        })
    }
}

impl std::fmt::Display for CameraSpec {
    /// The spec as `--camera` takes it.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CameraSpec::Zenoh => write!(f, "zenoh"),
            CameraSpec::Video(p) => write!(f, "video:{}", p.display()),
            CameraSpec::Images(d) => write!(f, "images:{}", d.display()),
            CameraSpec::Device(CameraDevice::Index(i)) => write!(f, "device:{i}"),
            CameraSpec::Device(CameraDevice::Path(p)) => write!(f, "device:{p}"),
        }
    }
}

impl CameraSpec {
    /// Whether frames come from a file (and are therefore paced by the agent).
    pub fn is_file(&self) -> bool {
        matches!(self, CameraSpec::Video(_) | CameraSpec::Images(_))
    }
}

/// The `[vision]` table of an agent's settings file.
///
/// ```toml
/// [vision]
/// camera = "zenoh"            # the node's only source; --camera overrides
/// fps = 30.0                  # calibrate: image directories (and videos without a rate)
/// stall_ms = 1000             # report a silent source after this long
/// queue = 8                   # frames buffered from Zenoh; more are dropped (counted)
/// [vision.detector]
/// kind = "marker"             # or "yolo" with model = "...", classes = [...]
/// min_box_px = 16.0          # smallest box trusted: sets the clear range
/// detect_width = 640          # decode Zenoh frames reduced to at least this width
/// [vision.distance]
/// focal_px = 1400.0           # real RoboMaster cameras; default: the renderer's camera
/// object_width_m = 0.24
/// ```
///
/// The default focal length is the renderer's ([`CameraModel::default`],
/// 1280x720 at 120°, about 369.5 px), because `sim-bridge render` makes the
/// frames the agents see in simulation and tests; the published 1400 px
/// belongs to the real 1280x720 cameras and must be set for them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CameraSettings {
    /// Frame source (same syntax as `--camera`); the camera node takes
    /// only `zenoh`, its default.
    pub camera: Option<String>,
    /// Frame rate of image directories, and of videos that do not say
    /// (`sim-bridge calibrate --frames`).
    pub fps: f64,
    /// A source silent this long is reported as stalled (ms).
    pub stall_ms: u64,
    /// Frames queued between the Zenoh callback and the pipeline.
    pub queue: usize,
    /// The detector.
    pub detector: DetectorConfig,
    /// Triangle-similarity parameters; default: the renderer's camera.
    pub distance: Option<DistanceParams>,
    /// Smallest box width (px) a detection is trusted at; default: the
    /// wheelchair's [`Plausibility::min_box_px`]. A frame without a
    /// detection is a clear road up to [`CameraSettings::clear_range`].
    pub min_box_px: f64,
    /// Frames from Zenoh are decoded at the largest JPEG reduction (1/2,
    /// 1/4, 1/8) that leaves them at least this many pixels wide, but never
    /// beyond [`CameraSettings::max_reduction`], and the detector runs on
    /// that; boxes are scaled back to the frame's pixels. `None`: every
    /// pixel is decoded.
    pub detect_width: Option<u32>,
}

impl Default for CameraSettings {
    fn default() -> Self {
        CameraSettings {
            camera: None,
            fps: 30.0,
            stall_ms: 1000,
            queue: 8,
            detector: DetectorConfig::default(),
            distance: None,
            min_box_px: Plausibility::default().min_box_px,
            detect_width: None,
        }
    }
}

impl CameraSettings {
    /// The distance parameters in force (configured, or the renderer's).
    pub fn distance_params(&self) -> DistanceParams {
        self.distance
            .unwrap_or_else(|| CameraModel::default().distance_params())
    }

    /// Checks the values that would otherwise fail late.
    pub fn validate(&self) -> Result<()> {
        if !(self.fps.is_finite() && self.fps > 0.0) {
            bail!("vision.fps must be positive, not {}", self.fps);
        }
        if self.queue == 0 || self.queue > 1024 {
            bail!("vision.queue must be in 1..=1024, not {}", self.queue);
        }
        if self.stall_ms == 0 {
            bail!("vision.stall_ms must be positive");
        }
        let p = self.distance_params();
        if p.distance(1.0).is_none() {
            bail!("vision.distance: focal_px and object_width_m must be positive");
        }
        if self.detect_width == Some(0) {
            bail!("vision.detect_width must be positive");
        }
        if !(self.min_box_px.is_finite() && self.min_box_px > 0.0) {
            bail!(
                "vision.min_box_px must be positive, not {}",
                self.min_box_px
            );
        }
        Ok(())
    }

    /// How far a frame without a detection shows the road clear (m): where
    /// the smallest trusted box would put a car, `W · f / min_box_px`. It is
    /// clamped to the wheelchair's default [`Plausibility::max_distance`]
    /// for `source`, so that the wheelchair never refuses a clear range as
    /// implausible (a camera set up to see further reports no more than the
    /// wheelchair accepts).
    pub fn clear_range(&self, source: Source) -> Meters {
        let p = self.distance_params();
        let own = p.object_width_m * p.focal_px / self.min_box_px;
        Meters(own.min(Plausibility::default().max_distance(source)))
    }

    /// The largest JPEG reduction `detect_width` may choose for `source`:
    /// the one that keeps the smallest box a car inside the clear range
    /// can have (`W · f / clear_range`, at least `min_box_px`) at least
    /// [`MIN_DECODED_BOX_PX`] wide once decoded, so that such a car is
    /// never too small to be found and a frame without a detection stays a
    /// true clear road.
    pub fn max_reduction(&self, source: Source) -> Reduction {
        let p = self.distance_params();
        let box_at_range = p.object_width_m * p.focal_px / self.clear_range(source).0;
        Reduction::keeping_box(box_at_range, MIN_DECODED_BOX_PX)
    }

    /// The camera to use: `--camera` if given, else the settings' own.
    pub fn spec(&self, cli: Option<&CameraSpec>) -> Result<Option<CameraSpec>> {
        if let Some(c) = cli {
            return Ok(Some(c.clone()));
        }
        self.camera
            .as_deref()
            .map(|s| s.parse::<CameraSpec>().map_err(anyhow::Error::msg))
            .transpose()
            .context("in vision.camera")
    }
}

impl CameraSpec {
    /// Opens a file or device source (`video:`, `images:`, `device:`);
    /// files play at their own rate (`fps` for images and for videos that
    /// do not say), stamped from `start`. `zenoh` has no source to open.
    pub fn open_source(&self, fps: f64, start: TimeNs) -> Result<Box<dyn FrameSource>> {
        let config = match self {
            CameraSpec::Zenoh => bail!("`zenoh` frames come from a subscriber, not a source"),
            CameraSpec::Video(p) => FrameSourceConfig::Video {
                path: p.clone(),
                fallback_fps: Some(fps),
            },
            CameraSpec::Images(d) => FrameSourceConfig::Images {
                dir: d.clone(),
                fps: Some(fps),
            },
            CameraSpec::Device(d) => FrameSourceConfig::Camera {
                device: d.clone(),
                width: None,
                height: None,
                fps: None,
            },
        };
        config.open(start)
    }
}

/// The camera node's pipeline on `source`'s JPEG frames from Zenoh, and the feed
/// that fills it (`try_send`; a full queue means the frame is dropped and
/// should be counted).
pub fn open_zenoh_camera(
    settings: &CameraSettings,
    source: Source,
) -> Result<(VisionPipeline, FrameFeed)> {
    settings.validate()?;
    // One frame at a time on one thread: OpenCV's worker pool would cost
    // more in wake-ups on a small robot computer than it saves.
    opencv::core::set_num_threads(1).context("setting OpenCV to one thread")?;
    let (tx, src) =
        EncodedFrameSource::bounded(settings.queue, Duration::from_millis(settings.stall_ms));
    let source =
        Box::new(src.with_reduction(settings.detect_width, settings.max_reduction(source)));
    let detector = settings.detector.build()?;
    Ok((
        VisionPipeline::new(source, detector, settings.distance_params()),
        tx,
    ))
}

/// How many recent frames the percentiles are taken over.
pub const TIMING_WINDOW: usize = 4096;

/// Count, mean, 99th percentile and maximum of one stage's time, ms.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct StageSummary {
    /// Frames measured.
    pub count: u64,
    /// Mean over all frames, ms.
    pub mean_ms: f64,
    /// 99th percentile over the last [`TIMING_WINDOW`] frames, ms.
    pub p99_ms: f64,
    /// Maximum over all frames, ms.
    pub max_ms: f64,
}

/// Running statistics of one stage.
#[derive(Debug, Clone, Default)]
struct StageStats {
    count: u64,
    sum: f64,
    max: f64,
    recent: VecDeque<f64>,
}

impl StageStats {
    fn push(&mut self, d: Duration) {
        let ms = d.as_secs_f64() * 1e3;
        self.count += 1;
        self.sum += ms;
        self.max = self.max.max(ms);
        if self.recent.len() == TIMING_WINDOW {
            self.recent.pop_front();
        }
        self.recent.push_back(ms);
    }
    fn summary(&self) -> StageSummary {
        let mut v: Vec<f64> = self.recent.iter().copied().collect();
        v.sort_by(f64::total_cmp);
        let p99 = if v.is_empty() {
            0.0
        } else {
            v[((v.len() as f64 * 0.99).ceil() as usize).clamp(1, v.len()) - 1]
        };
        StageSummary {
            count: self.count,
            mean_ms: if self.count == 0 {
                0.0
            } else {
                self.sum / self.count as f64
            },
            p99_ms: p99,
            max_ms: self.max,
        }
    }
}

/// Per-frame timing statistics by stage.
#[derive(Debug, Clone, Default)]
pub struct TimingStats {
    decode: StageStats,
    detect: StageStats,
    total: StageStats,
}

/// [`TimingStats`] as reported in an agent's status.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct TimingSummary {
    /// Reading and decoding.
    pub decode: StageSummary,
    /// Detection (inference for YOLO).
    pub detect: StageSummary,
    /// The whole frame's processing (decode + detect; waiting for a frame excluded).
    pub total: StageSummary,
}

impl TimingStats {
    /// Adds one frame's timings.
    pub fn push(&mut self, t: &Timings) {
        self.decode.push(t.decode);
        self.detect.push(t.detect);
        self.total.push(t.total);
    }
    /// The summary.
    pub fn summary(&self) -> TimingSummary {
        TimingSummary {
            decode: self.decode.summary(),
            detect: self.detect.summary(),
            total: self.total.summary(),
        }
    }
}

/// What a camera did, for the agent's status.
#[derive(Debug, Clone, Default)]
pub struct CameraStats {
    /// Source and detector.
    pub describe: String,
    /// Frames processed.
    pub frames: u64,
    /// Frames with a usable detection (an estimate was made).
    pub detections: u64,
    /// Frames without a detection (clear observations).
    pub no_detection: u64,
    /// Frames received over Zenoh but refused (bad payload, wrong camera).
    pub refused: u64,
    /// Frames dropped because the queue was full (the pipeline lagged).
    pub dropped: u64,
    /// Frames whose processing failed (undecodable image, detector error).
    pub errors: u64,
    /// Times the source was silent for `stall_ms`.
    pub stalls: u64,
    /// The source has ended (file finished, sender gone) or failed for good.
    pub ended: bool,
    /// Per-frame timings.
    pub timings: TimingStats,
}

/// [`CameraStats`] as serialised in status.json and on the status key.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct CameraStatus {
    /// Source and detector.
    pub describe: String,
    /// Frames processed.
    pub frames: u64,
    /// Frames with a detection.
    pub detections: u64,
    /// Frames without one.
    pub no_detection: u64,
    /// Refused frame payloads.
    pub refused: u64,
    /// Frames dropped on a full queue.
    pub dropped: u64,
    /// Frames whose processing failed.
    pub errors: u64,
    /// Stalls reported.
    pub stalls: u64,
    /// Whether the source ended.
    pub ended: bool,
    /// Timings by stage (count, mean, p99, max in ms).
    pub timings: TimingSummary,
}

impl CameraStats {
    /// The serialisable form.
    pub fn status(&self) -> CameraStatus {
        CameraStatus {
            describe: self.describe.clone(),
            frames: self.frames,
            detections: self.detections,
            no_detection: self.no_detection,
            refused: self.refused,
            dropped: self.dropped,
            errors: self.errors,
            stalls: self.stalls,
            ended: self.ended,
            timings: self.timings.summary(),
        }
    }
}

/// What one processed frame says, handed to the agent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CameraObservation {
    /// A car was detected at a distance.
    Car(CameraEstimate),
    /// No detection: the road is clear as far as the detector sees.
    Clear(Estimate),
}

impl CameraObservation {
    /// The pipeline's estimate of the frame.
    pub fn estimate(&self) -> &Estimate {
        match self {
            CameraObservation::Car(c) => &c.estimate,
            CameraObservation::Clear(e) => e,
        }
    }
}

/// One frame's usable result, handed to the agent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraEstimate {
    /// The pipeline's estimate (capture time, frame index, timings).
    pub estimate: Estimate,
    /// Its best detection.
    pub detection: Detection,
    /// Its distance.
    pub distance: Meters,
}

/// Runs `pipeline` until the source ends or `stop` is set. `stats` is
/// called with every frame's bookkeeping and `on_observation` with each
/// processed frame that gave a distance (a car) or had no detection
/// (clear); a frame that failed is neither, and the next is decoded: a bad
/// payload says nothing about the next one, and a hostile sender must not
/// be able to switch the camera off. A stalled source is reported (logged
/// once per stall) and asked again: each ask blocks for the stall timeout,
/// so this never spins.
pub fn run_camera_loop(
    mut pipeline: VisionPipeline,
    stop: &AtomicBool,
    mut stats: impl FnMut(&mut dyn FnMut(&mut CameraStats)),
    mut on_observation: impl FnMut(CameraObservation),
) {
    let describe = pipeline.describe();
    stats(&mut |s| s.describe = describe.clone());
    tracing::info!(camera = %describe, "camera pipeline running");
    let mut stalled = false;
    while !stop.load(Ordering::Relaxed) {
        match pipeline.next_estimate() {
            Ok(Step::End) => {
                tracing::info!(camera = %describe, "camera source ended");
                break;
            }
            Ok(Step::Stalled { waited }) => {
                if !stalled {
                    tracing::warn!(camera = %describe, ?waited, "camera source stalled: no frame");
                }
                stalled = true;
                // No sleep here: a Zenoh source blocks for its stall timeout.
                stats(&mut |s| s.stalls += 1);
            }
            Ok(Step::Estimate(e)) => {
                if stalled {
                    tracing::info!(camera = %describe, "camera source delivering again");
                }
                stalled = false;
                tracing::debug!(
                    frame = e.frame_index,
                    decode_ms = e.timings.decode.as_secs_f64() * 1e3,
                    detect_ms = e.timings.detect.as_secs_f64() * 1e3,
                    total_ms = e.timings.total.as_secs_f64() * 1e3,
                    detected = e.detection.is_some(),
                    "frame"
                );
                let usable = match (e.detection, e.distance) {
                    (Some(d), Some(m)) => Some((d, m)),
                    _ => None,
                };
                // `total` here is the processing time (decode + detect):
                // the pipeline's own total also counts waiting for a frame.
                let busy = Timings {
                    total: e.timings.decode + e.timings.detect,
                    ..e.timings
                };
                stats(&mut |s| {
                    s.frames += 1;
                    s.timings.push(&busy);
                    if usable.is_some() {
                        s.detections += 1;
                    } else {
                        s.no_detection += 1;
                    }
                });
                if let Some(o) = observation(e, usable) {
                    on_observation(o);
                }
            }
            Err(err) => {
                stats(&mut |s| s.errors += 1);
                tracing::warn!(camera = %describe, "frame failed: {err:#}");
            }
        }
    }
    stats(&mut |s| s.ended = true);
}

/// A car for a usable detection, clear for none; a detection without a
/// distance says neither.
fn observation(e: Estimate, usable: Option<(Detection, Meters)>) -> Option<CameraObservation> {
    match (usable, e.detection) {
        (Some((detection, distance)), _) => Some(CameraObservation::Car(CameraEstimate {
            estimate: e,
            detection,
            distance,
        })),
        (None, None) => Some(CameraObservation::Clear(e)),
        (None, Some(_)) => None,
    }
}

/// The rows of a two-column CSV whose header must be `header` (blank lines
/// and `#` comments skipped), as `(1-based line, first, second)`.
fn two_column_rows<'t>(
    text: &'t str,
    header: [&str; 2],
    what: &str,
) -> Result<Vec<(usize, &'t str, &'t str)>> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
    let expected = header.join(",");
    let Some((hl, found)) = lines.next() else {
        bail!("empty {what} CSV: expected a `{expected}` header");
    };
    let cols: Vec<&str> = found.split(',').map(str::trim).collect();
    if cols != header {
        bail!("line {hl}: header must be `{expected}`, found `{found}`");
    }
    lines
        .map(|(n, l)| {
            let f: Vec<&str> = l.split(',').map(str::trim).collect();
            match f[..] {
                [x, y] => Ok((n, x, y)),
                _ => bail!(
                    "line {n}: expected 2 fields ({expected}), found {}: `{l}`",
                    f.len()
                ),
            }
        })
        .collect()
}

/// A positive, finite number from a CSV field, or an error naming the line.
fn positive(n: usize, what: &str, s: &str) -> Result<f64> {
    let v: f64 = s
        .parse()
        .map_err(|_| anyhow::anyhow!("line {n}: {what} `{s}` is not a number"))?;
    if !(v.is_finite() && v > 0.0) {
        bail!("line {n}: {what} {v} must be positive and finite");
    }
    Ok(v)
}

/// Reads `box_width_px,distance_m` pairs from CSV text (a header line first;
/// blank lines and `#` comments skipped). Errors name the 1-based line.
pub fn parse_pairs_csv(text: &str) -> Result<Vec<(f64, f64)>> {
    let out = two_column_rows(text, ["box_width_px", "distance_m"], "calibration")?
        .into_iter()
        .map(|(n, w, d)| {
            Ok((
                positive(n, "box_width_px", w)?,
                positive(n, "distance_m", d)?,
            ))
        })
        .collect::<Result<Vec<_>>>()?;
    if out.is_empty() {
        bail!("calibration CSV has a header but no pairs");
    }
    Ok(out)
}

/// Reads a `frame,distance_m` truth CSV (header first): the true distance
/// of each frame index of a video or image directory.
pub fn parse_truth_csv(text: &str) -> Result<Vec<(u64, f64)>> {
    two_column_rows(text, ["frame", "distance_m"], "truth")?
        .into_iter()
        .map(|(n, f, d)| {
            let frame: u64 = f
                .parse()
                .map_err(|_| anyhow::anyhow!("line {n}: frame `{f}` is not a frame index"))?;
            Ok((frame, positive(n, "distance_m", d)?))
        })
        .collect()
}

/// Where `calibrate` takes its pairs from.
#[derive(Debug, Clone, PartialEq)]
pub enum CalibrationInput {
    /// A `box_width_px,distance_m` CSV.
    Pairs(PathBuf),
    /// Frames (a video or an image directory, as a [`CameraSpec`]) and a
    /// `frame,distance_m` truth CSV; the detector measures the widths.
    Frames {
        /// The frames.
        camera: CameraSpec,
        /// The truth.
        truth: PathBuf,
    },
}

/// The outcome of `calibrate`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CalibrationReport {
    /// The fit.
    pub fit: FocalFit,
    /// Object width assumed, m.
    pub object_width_m: f64,
    /// Frames without a detection or without a truth row (frames input only).
    pub skipped_frames: u64,
}

impl CalibrationReport {
    /// One human-readable line.
    pub fn line(&self) -> String {
        format!(
            "focal length f = {:.2} px (W = {} m), RMS residual {:.4} m over n = {} pairs{}",
            self.fit.focal_px,
            self.object_width_m,
            self.fit.rms_residual_m,
            self.fit.n,
            if self.skipped_frames > 0 {
                format!(
                    " ({} frames skipped: no detection or no truth)",
                    self.skipped_frames
                )
            } else {
                String::new()
            }
        )
    }
}

fn read_text(p: &Path) -> Result<String> {
    std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))
}

/// The `sim-bridge calibrate` command: least-squares
/// focal length for an object `object_width_m` wide.
pub fn calibrate(
    input: &CalibrationInput,
    object_width_m: f64,
    settings: &CameraSettings,
) -> Result<CalibrationReport> {
    let (pairs, skipped) = match input {
        CalibrationInput::Pairs(p) => (
            parse_pairs_csv(&read_text(p)?).with_context(|| format!("in {}", p.display()))?,
            0,
        ),
        CalibrationInput::Frames { camera, truth } => {
            if !camera.is_file() {
                bail!("calibrate reads frames from `video:PATH` or `images:DIR` only");
            }
            settings.validate()?;
            let truth: std::collections::BTreeMap<u64, f64> = parse_truth_csv(&read_text(truth)?)
                .with_context(|| format!("in {}", truth.display()))?
                .into_iter()
                .collect();
            let mut pipeline = VisionPipeline::new(
                camera.open_source(settings.fps, TimeNs(0))?,
                settings.detector.build()?,
                settings.distance_params(),
            );
            let mut pairs = Vec::new();
            let mut skipped = 0u64;
            loop {
                match pipeline.next_estimate()? {
                    Step::End => break,
                    Step::Stalled { .. } => bail!("frame source stalled while calibrating"),
                    Step::Estimate(e) => match (e.detection, truth.get(&e.frame_index)) {
                        (Some(d), Some(&t)) => pairs.push((d.bbox.w, t)),
                        _ => skipped += 1,
                    },
                }
            }
            (pairs, skipped)
        }
    };
    let fit = fit_focal_length(&pairs, object_width_m)?;
    Ok(CalibrationReport {
        fit,
        object_width_m,
        skipped_frames: skipped,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::detector::BBox;

    fn estimate(detection: Option<Detection>) -> Estimate {
        Estimate {
            capture_time: TimeNs(5),
            frame_index: 3,
            detection,
            distance: None,
            timings: Timings::default(),
        }
    }

    #[test]
    fn the_clear_range_is_where_the_smallest_trusted_box_puts_a_car() {
        let renderer = CameraSettings::default();
        let f = CameraModel::default().distance_params().focal_px;
        let r = renderer.clear_range(Source::DroneCamera).0;
        assert!((r - 0.24 * f / 16.0).abs() < 1e-9, "{r}");
        assert!((r - 5.54).abs() < 0.01, "renderer's camera: {r}");
        let robomaster = CameraSettings {
            distance: Some(DistanceParams::default()),
            ..CameraSettings::default()
        };
        let r = robomaster.clear_range(Source::WheelchairCamera).0;
        assert!((r - 21.0).abs() < 1e-9, "1400 px: {r}");
        let longer = CameraSettings {
            distance: Some(DistanceParams {
                focal_px: 2800.0,
                ..DistanceParams::default()
            }),
            ..CameraSettings::default()
        };
        let bound = Plausibility::default().max_distance(Source::DroneCamera);
        assert_eq!(longer.clear_range(Source::DroneCamera).0, bound);
        let bad = CameraSettings {
            min_box_px: 0.0,
            ..CameraSettings::default()
        };
        assert!(bad.validate().is_err());
    }

    #[test]
    fn a_frame_without_a_detection_is_clear_and_one_with_a_car_is_a_car() {
        let e = estimate(None);
        assert_eq!(observation(e, None), Some(CameraObservation::Clear(e)));
        let d = Detection {
            bbox: BBox {
                x: 0.0,
                y: 0.0,
                w: 40.0,
                h: 30.0,
            },
            confidence: 0.8,
            class_id: 0,
        };
        let car = observation(estimate(Some(d)), Some((d, Meters(2.0))));
        assert!(matches!(car, Some(CameraObservation::Car(c)) if c.distance == Meters(2.0)));
        assert_eq!(observation(estimate(Some(d)), None), None);
    }

    #[test]
    fn specs_parse() {
        assert_eq!("zenoh".parse::<CameraSpec>(), Ok(CameraSpec::Zenoh));
        assert_eq!(
            "video:/a/b.mp4".parse::<CameraSpec>(),
            Ok(CameraSpec::Video("/a/b.mp4".into()))
        );
        assert_eq!(
            "device:2".parse::<CameraSpec>(),
            Ok(CameraSpec::Device(CameraDevice::Index(2)))
        );
        assert!("video:".parse::<CameraSpec>().is_err());
        for s in [
            "zenoh",
            "video:/a/b.mp4",
            "images:d",
            "device:2",
            "device:/dev/v",
        ] {
            assert_eq!(s.parse::<CameraSpec>().unwrap().to_string(), s);
        }
        assert!("usb".parse::<CameraSpec>().is_err());
    }

    #[test]
    fn pairs_csv_errors_name_the_line() {
        let ok = parse_pairs_csv("box_width_px,distance_m\n100,1.0\n\n50, 2.0\n").unwrap();
        assert_eq!(ok, vec![(100.0, 1.0), (50.0, 2.0)]);
        let e = parse_pairs_csv("box_width_px,distance_m\n100,1.0\n100,x\n").unwrap_err();
        assert!(e.to_string().contains("line 3"), "{e}");
        let e = parse_pairs_csv("w,d\n1,2\n").unwrap_err();
        assert!(e.to_string().contains("line 1"), "{e}");
        let e = parse_pairs_csv("box_width_px,distance_m\n-1,2\n").unwrap_err();
        assert!(e.to_string().contains("line 2"), "{e}");
    }

    #[test]
    fn truth_csv_errors_name_the_line() {
        let ok = parse_truth_csv("frame,distance_m\n0,1.5\n# note\n3,2.0\n").unwrap();
        assert_eq!(ok, vec![(0, 1.5), (3, 2.0)]);
        let e = parse_truth_csv("frame,distance_m\n0,1.5\n-2,1.0\n").unwrap_err();
        assert!(e.to_string().contains("line 3"), "{e}");
        let e = parse_truth_csv("frame,distance_m\n0,NaN\n").unwrap_err();
        assert!(e.to_string().contains("line 2"), "{e}");
        let e = parse_truth_csv("frame,distance_m\n0,1,2\n").unwrap_err();
        assert!(e.to_string().contains("expected 2 fields"), "{e}");
        assert!(parse_truth_csv("").is_err());
    }

    #[test]
    fn timing_summary() {
        let mut t = TimingStats::default();
        for ms in 1..=100u64 {
            let d = Duration::from_millis(ms);
            t.push(&Timings {
                decode: d,
                detect: d,
                total: d,
            });
        }
        let s = t.summary().total;
        assert_eq!(s.count, 100);
        assert!((s.mean_ms - 50.5).abs() < 1e-9);
        assert!((s.p99_ms - 99.0).abs() < 1e-9);
        assert!((s.max_ms - 100.0).abs() < 1e-9);
    }
}
