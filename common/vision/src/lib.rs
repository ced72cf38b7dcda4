//! Vision: camera frames to distance estimates with OpenCV (frame sources,
//! detectors, triangle-similarity distance, renderer, environmental filters).
//!
//! The agents use [`VisionPipeline`]: a [`FrameSource`] feeds a [`Detector`],
//! whose best box width becomes a distance with [`DistanceParams`], stamped
//! with the frame's capture time and the time each stage took. Everything is
//! chosen by serde configs ([`VisionConfig`]) so an agent's TOML picks the
//! camera, the detector and the focal length.
//!
//! Not here: smoothing, speed estimation and fusion (the decision core does
//! those on the [`Estimate`]s), and transport (the agents carry
//! [`EncodedFrame`]s over Zenoh).

/// Distance from a box width: the decision core's pure arithmetic, re-exported.
pub use crossing_core::triangle as distance;

pub mod camera;
pub mod colour_table;
pub mod detector;
pub mod filters;
pub mod frame_source;
pub mod jpeg_decode;
pub mod marker;
pub mod render;
pub mod yolo;

use std::time::{Duration, Instant};

use anyhow::Result;
use serde::{Deserialize, Serialize};

pub use detector::{BBox, Detection, Detector, DetectorConfig};
pub use distance::{fit_focal_length, DistanceParams, FocalFit};
pub use filters::{robustness_markdown, robustness_table, Filter, FilterKind, RobustnessRow};
pub use frame_source::{
    encode_jpeg, EncodedFrame, EncodedFrameSource, Frame, FrameFeed, FrameResult, FrameSource,
    FrameSourceConfig,
};
pub use jpeg_decode::{decode_jpeg, decode_jpeg_into, JpegDecoder, Reduction};
pub use marker::{MarkerConfig, MarkerDetector};
pub use render::{CameraModel, CarPose, RenderConfig, Renderer, VideoFormat, VideoSink};
pub use yolo::{YoloConfig, YoloDetector};

use crossing_core::units::{Meters, TimeNs};

/// Time spent on one frame, by stage.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Timings {
    /// Reading and decoding the frame (for a camera: includes waiting for it).
    pub decode: Duration,
    /// Detection (for YOLO: preprocessing, inference and postprocessing).
    pub detect: Duration,
    /// The whole `next_estimate` call.
    pub total: Duration,
}

/// One frame's result.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    /// When the frame was captured.
    pub capture_time: TimeNs,
    /// Index of the frame in its source.
    pub frame_index: u64,
    /// The best (highest-confidence) detection, if any.
    pub detection: Option<Detection>,
    /// Distance from that detection's width; `None` without a detection.
    pub distance: Option<Meters>,
    /// Where the time went.
    pub timings: Timings,
}

/// What [`VisionPipeline::next_estimate`] gave.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Step {
    /// A frame was processed.
    Estimate(Estimate),
    /// The source has ended.
    End,
    /// The source had no frame in time (see [`FrameResult::Stalled`]).
    Stalled {
        /// How long it waited.
        waited: Duration,
    },
}

/// An agent's vision settings, as a TOML table:
///
/// ```toml
/// [vision.source]
/// kind = "camera"
/// device = 0
/// [vision.detector]
/// kind = "yolo"
/// model = "yolov8n-robomaster.onnx"
/// classes = ["robomaster"]
/// roi_min_bottom_row = 280
/// [vision.distance]
/// focal_px = 1400.0
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VisionConfig {
    /// Where frames come from.
    pub source: FrameSourceConfig,
    /// How boxes are found (default: the colour marker).
    #[serde(default)]
    pub detector: DetectorConfig,
    /// Object width and focal length (default: the published 0.24 m, 1400 px).
    #[serde(default)]
    pub distance: DistanceParams,
}

/// Frames in, stamped distance estimates out.
pub struct VisionPipeline {
    source: Box<dyn FrameSource>,
    detector: Box<dyn Detector>,
    params: DistanceParams,
}

impl VisionPipeline {
    /// A pipeline from its parts.
    pub fn new(
        source: Box<dyn FrameSource>,
        detector: Box<dyn Detector>,
        params: DistanceParams,
    ) -> Self {
        VisionPipeline {
            source,
            detector,
            params,
        }
    }

    /// Open the source and build the detector of `cfg`; file timestamps start at `start`.
    pub fn from_config(cfg: &VisionConfig, start: TimeNs) -> Result<Self> {
        Ok(Self::new(
            cfg.source.open(start)?,
            cfg.detector.build()?,
            cfg.distance,
        ))
    }

    /// Read one frame, detect, estimate. Never loops waiting: a stalled or
    /// ended source is reported as such.
    pub fn next_estimate(&mut self) -> Result<Step> {
        let t0 = Instant::now();
        let frame = match self.source.next_frame()? {
            FrameResult::Frame(f) => f,
            FrameResult::End => return Ok(Step::End),
            FrameResult::Stalled { waited } => return Ok(Step::Stalled { waited }),
        };
        let e = estimate_frame(self.detector.as_mut(), &self.params, &frame);
        self.source.recycle(frame.image);
        let mut e = e?;
        e.timings.total = t0.elapsed();
        Ok(Step::Estimate(e))
    }

    /// The distance parameters in use.
    pub fn params(&self) -> &DistanceParams {
        &self.params
    }

    /// Short description of the source and detector, for logs.
    pub fn describe(&self) -> String {
        format!("{} -> {}", self.source.describe(), self.detector.describe())
    }
}

/// Detect in one frame and estimate the distance (the pipeline's step
/// without the source; `timings.total` covers decode + detect here). The
/// detection is in the captured frame's pixels: a reduced decode's boxes
/// are scaled back by its factor.
pub fn estimate_frame(
    detector: &mut dyn Detector,
    params: &DistanceParams,
    frame: &Frame,
) -> Result<Estimate> {
    let t = Instant::now();
    let dets = detector.detect(&frame.image)?;
    let detect = t.elapsed();
    let k = f64::from(frame.reduction.factor());
    let detection = dets
        .into_iter()
        .max_by(|a, b| a.confidence.total_cmp(&b.confidence))
        .map(|d| Detection {
            bbox: BBox {
                x: d.bbox.x * k,
                y: d.bbox.y * k,
                w: d.bbox.w * k,
                h: d.bbox.h * k,
            },
            ..d
        });
    let distance = detection.and_then(|d| params.distance(d.bbox.w));
    Ok(Estimate {
        capture_time: frame.capture_time,
        frame_index: frame.index,
        detection,
        distance,
        timings: Timings {
            decode: frame.decode,
            detect,
            total: frame.decode + detect,
        },
    })
}
