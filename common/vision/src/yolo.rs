//! YOLO detection from an ONNX file through OpenCV's dnn module: letterbox
//! preprocessing, decoding of the YOLOv5 (`[1, N, 5 + C]`, with objectness)
//! and YOLOv8 (`[1, 4 + C, N]`) output layouts, class filter, region of
//! interest and non-maximum suppression.
//!
//! The decoding steps are plain functions over `&[f32]` so they can be tested
//! on constructed tensors. This file does not train, download or convert
//! models, and it supports only single-output detection heads of those two
//! layouts (no segmentation or pose heads, no YOLOv10 end-to-end outputs).

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use opencv::core::{self, Mat, Rect2d, Scalar, Size, Vector};
use opencv::prelude::*;
use opencv::{dnn, imgproc};
use serde::{Deserialize, Serialize};

use super::detector::{BBox, Detection, Detector};

/// The 80 COCO class names in the order COCO-trained YOLO models use
/// (`motorcycle` is id 3).
pub const COCO_NAMES: [&str; 80] = [
    "person",
    "bicycle",
    "car",
    "motorcycle",
    "airplane",
    "bus",
    "train",
    "truck",
    "boat",
    "traffic light",
    "fire hydrant",
    "stop sign",
    "parking meter",
    "bench",
    "bird",
    "cat",
    "dog",
    "horse",
    "sheep",
    "cow",
    "elephant",
    "bear",
    "zebra",
    "giraffe",
    "backpack",
    "umbrella",
    "handbag",
    "tie",
    "suitcase",
    "frisbee",
    "skis",
    "snowboard",
    "sports ball",
    "kite",
    "baseball bat",
    "baseball glove",
    "skateboard",
    "surfboard",
    "tennis racket",
    "bottle",
    "wine glass",
    "cup",
    "fork",
    "knife",
    "spoon",
    "bowl",
    "banana",
    "apple",
    "sandwich",
    "orange",
    "broccoli",
    "carrot",
    "hot dog",
    "pizza",
    "donut",
    "cake",
    "chair",
    "couch",
    "potted plant",
    "bed",
    "dining table",
    "toilet",
    "tv",
    "laptop",
    "mouse",
    "remote",
    "keyboard",
    "cell phone",
    "microwave",
    "oven",
    "toaster",
    "sink",
    "refrigerator",
    "book",
    "clock",
    "vase",
    "scissors",
    "teddy bear",
    "hair drier",
    "toothbrush",
];

/// How a detection head lays out its output.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum YoloLayout {
    /// `[1, N, 5 + C]`: per box `cx, cy, w, h, objectness, class scores…`;
    /// confidence = objectness × class score.
    V5,
    /// `[1, 4 + C, N]`: per box (down the columns) `cx, cy, w, h, class scores…`;
    /// confidence = class score.
    V8,
}

/// A recognised output tensor.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OutputShape {
    /// Its layout.
    pub layout: YoloLayout,
    /// Number of candidate boxes `N`.
    pub boxes: usize,
    /// Number of classes `C`.
    pub classes: usize,
}

impl OutputShape {
    /// Number of `f32` values the tensor holds.
    pub fn len(&self) -> usize {
        match self.layout {
            YoloLayout::V5 => self.boxes * (self.classes + 5),
            YoloLayout::V8 => self.boxes * (self.classes + 4),
        }
    }
    /// True for a tensor with no box.
    pub fn is_empty(&self) -> bool {
        self.boxes == 0
    }
}

/// Recognise the layout from the output tensor's `shape`.
///
/// Accepted: rank 3 with a leading batch of 1, or rank 2. `forced` skips the
/// guess; otherwise `classes_hint` (the known class count) decides when it
/// fits exactly one layout, and else the longer axis is taken as the boxes
/// axis (real heads have thousands of boxes and at most a few hundred
/// attributes).
pub fn classify_output(
    shape: &[usize],
    forced: Option<YoloLayout>,
    classes_hint: Option<usize>,
) -> Result<OutputShape> {
    let (a, b) = match shape {
        [1, a, b] | [a, b] => (*a, *b),
        _ => bail!(
            "output shape {shape:?} is not a YOLO detection head: expected [1, N, 5+C] (YOLOv5) or [1, 4+C, N] (YOLOv8)"
        ),
    };
    let v5 = || -> Result<OutputShape> {
        if b < 6 || a == 0 {
            bail!("output shape {shape:?} cannot be YOLOv5 [1, N, 5+C]: needs N ≥ 1 and at least 6 values per box");
        }
        Ok(OutputShape {
            layout: YoloLayout::V5,
            boxes: a,
            classes: b - 5,
        })
    };
    let v8 = || -> Result<OutputShape> {
        if a < 5 || b == 0 {
            bail!("output shape {shape:?} cannot be YOLOv8 [1, 4+C, N]: needs N ≥ 1 and at least 5 rows");
        }
        Ok(OutputShape {
            layout: YoloLayout::V8,
            boxes: b,
            classes: a - 4,
        })
    };
    match forced {
        Some(YoloLayout::V5) => return v5(),
        Some(YoloLayout::V8) => return v8(),
        None => {}
    }
    if let Some(c) = classes_hint {
        match (b == c + 5, a == c + 4) {
            (true, false) => return v5(),
            (false, true) => return v8(),
            _ => {}
        }
    }
    if a > b {
        v5()
    } else if b > a {
        v8()
    } else {
        bail!("output shape {shape:?} is square: set `layout` (v5 or v8) in the detector config")
    }
}

/// Decode raw head output into detections in network-input pixels, keeping
/// boxes whose confidence is at least `conf_threshold` (best class per box).
/// Errors when `data` does not hold exactly `shape.len()` values.
pub fn decode(data: &[f32], shape: &OutputShape, conf_threshold: f32) -> Result<Vec<Detection>> {
    if data.len() != shape.len() {
        bail!(
            "output holds {} values, {:?} needs {}",
            data.len(),
            shape,
            shape.len()
        );
    }
    let (n, c) = (shape.boxes, shape.classes);
    let mut out = Vec::new();
    let mut push = |vals: [f32; 4], conf: f32, cls: usize| {
        if conf >= conf_threshold && conf.is_finite() && vals.iter().all(|v| v.is_finite()) {
            let [cx, cy, w, h] = vals.map(f64::from);
            if w > 0.0 && h > 0.0 {
                out.push(Detection {
                    bbox: BBox::from_center(cx, cy, w, h),
                    confidence: conf,
                    class_id: cls as u32,
                });
            }
        }
    };
    match shape.layout {
        YoloLayout::V5 => {
            for row in data.chunks_exact(c + 5) {
                let obj = row[4];
                if obj < conf_threshold {
                    continue; // obj × score ≤ obj
                }
                let (cls, score) = argmax(&row[5..]);
                push([row[0], row[1], row[2], row[3]], obj * score, cls);
            }
        }
        YoloLayout::V8 => {
            for j in 0..n {
                let mut best = (0usize, f32::NEG_INFINITY);
                for k in 0..c {
                    let s = data[(4 + k) * n + j];
                    if s > best.1 {
                        best = (k, s);
                    }
                }
                let v = |k: usize| data[k * n + j];
                push([v(0), v(1), v(2), v(3)], best.1, best.0);
            }
        }
    }
    Ok(out)
}

fn argmax(s: &[f32]) -> (usize, f32) {
    s.iter().copied().enumerate().fold(
        (0, f32::NEG_INFINITY),
        |b, (i, v)| if v > b.1 { (i, v) } else { b },
    )
}

/// The letterbox transform: scale the source to fit the network input
/// keeping its aspect ratio, centre it, pad the rest with grey 114.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Letterbox {
    /// Source pixels → input pixels.
    pub scale: f64,
    /// Left padding, input pixels.
    pub pad_x: i32,
    /// Top padding, input pixels.
    pub pad_y: i32,
    /// Size of the scaled source inside the input.
    pub inner: (i32, i32),
    /// Network input size.
    pub input: (i32, i32),
    /// Source size.
    pub source: (i32, i32),
}

impl Letterbox {
    /// The transform from a `src_w`x`src_h` frame to a `dst_w`x`dst_h` input.
    pub fn new(src_w: i32, src_h: i32, dst_w: i32, dst_h: i32) -> Result<Self> {
        if src_w <= 0 || src_h <= 0 || dst_w <= 0 || dst_h <= 0 {
            bail!("letterbox sizes must be positive ({src_w}x{src_h} -> {dst_w}x{dst_h})");
        }
        let scale = (f64::from(dst_w) / f64::from(src_w)).min(f64::from(dst_h) / f64::from(src_h));
        let iw = ((f64::from(src_w) * scale).round() as i32).clamp(1, dst_w);
        let ih = ((f64::from(src_h) * scale).round() as i32).clamp(1, dst_h);
        Ok(Letterbox {
            scale,
            pad_x: (dst_w - iw) / 2,
            pad_y: (dst_h - ih) / 2,
            inner: (iw, ih),
            input: (dst_w, dst_h),
            source: (src_w, src_h),
        })
    }

    /// A box in input pixels mapped back to source pixels, clipped to the source frame.
    pub fn to_source(&self, b: BBox) -> BBox {
        let (sw, sh) = (f64::from(self.source.0), f64::from(self.source.1));
        let x0 = ((b.x - f64::from(self.pad_x)) / self.scale).clamp(0.0, sw);
        let y0 = ((b.y - f64::from(self.pad_y)) / self.scale).clamp(0.0, sh);
        let x1 = ((b.right() - f64::from(self.pad_x)) / self.scale).clamp(0.0, sw);
        let y1 = ((b.bottom() - f64::from(self.pad_y)) / self.scale).clamp(0.0, sh);
        BBox {
            x: x0,
            y: y0,
            w: x1 - x0,
            h: y1 - y0,
        }
    }

    /// The letterboxed image (same type as `img`).
    pub fn apply(&self, img: &Mat) -> Result<Mat> {
        if img.cols() != self.source.0 || img.rows() != self.source.1 {
            bail!(
                "letterbox built for {}x{}, got a {}x{} frame",
                self.source.0,
                self.source.1,
                img.cols(),
                img.rows()
            );
        }
        let mut resized = Mat::default();
        imgproc::resize(
            img,
            &mut resized,
            Size::new(self.inner.0, self.inner.1),
            0.0,
            0.0,
            imgproc::INTER_LINEAR,
        )?;
        let mut out = Mat::default();
        core::copy_make_border(
            &resized,
            &mut out,
            self.pad_y,
            self.input.1 - self.inner.1 - self.pad_y,
            self.pad_x,
            self.input.0 - self.inner.0 - self.pad_x,
            core::BORDER_CONSTANT,
            Scalar::all(114.0),
        )?;
        Ok(out)
    }
}

/// Keep detections whose bottom edge is at or below `min_bottom_row` (image
/// rows grow downwards): the published follow-up ignored boxes whose bottom
/// lay above row 280.
pub fn filter_roi(dets: Vec<Detection>, min_bottom_row: Option<f64>) -> Vec<Detection> {
    match min_bottom_row {
        None => dets,
        Some(r) => dets.into_iter().filter(|d| d.bbox.bottom() >= r).collect(),
    }
}

/// Keep detections whose class is in `allowed` (all when `allowed` is empty).
pub fn filter_classes(dets: Vec<Detection>, allowed: &[u32]) -> Vec<Detection> {
    if allowed.is_empty() {
        return dets;
    }
    dets.into_iter()
        .filter(|d| allowed.contains(&d.class_id))
        .collect()
}

/// Non-maximum suppression per class with OpenCV's `NMSBoxes`: boxes of the
/// same class overlapping a better one by IoU > `iou_threshold` are dropped.
/// Result sorted by confidence, best first.
pub fn nms(dets: &[Detection], iou_threshold: f32) -> Result<Vec<Detection>> {
    let mut classes: Vec<u32> = dets.iter().map(|d| d.class_id).collect();
    classes.sort_unstable();
    classes.dedup();
    let mut kept = Vec::new();
    for c in classes {
        let group: Vec<&Detection> = dets.iter().filter(|d| d.class_id == c).collect();
        let boxes: Vector<Rect2d> = group
            .iter()
            .map(|d| Rect2d::new(d.bbox.x, d.bbox.y, d.bbox.w, d.bbox.h))
            .collect();
        let scores: Vector<f32> = group.iter().map(|d| d.confidence).collect();
        let mut idx = Vector::<i32>::new();
        dnn::nms_boxes_f64(&boxes, &scores, 0.0, iou_threshold, &mut idx, 1.0, 0)?;
        for i in idx.iter() {
            if let Some(d) = usize::try_from(i).ok().and_then(|i| group.get(i)) {
                kept.push(**d);
            }
        }
    }
    kept.sort_by(|a, b| b.confidence.total_cmp(&a.confidence));
    Ok(kept)
}

/// A class chosen by id or by name (`3` or `"motorcycle"` in TOML).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum ClassSelector {
    /// Class index.
    Id(u32),
    /// Class name, looked up in the model's class names.
    Name(String),
}

fn default_input() -> u32 {
    640
}
fn default_conf() -> f32 {
    0.25
}
fn default_iou() -> f32 {
    0.45
}

/// Settings of [`YoloDetector`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct YoloConfig {
    /// The ONNX file.
    pub model: PathBuf,
    /// Square network input side, pixels (default 640).
    #[serde(default = "default_input")]
    pub input_size: u32,
    /// Minimum confidence (default 0.25).
    #[serde(default = "default_conf")]
    pub confidence: f32,
    /// NMS IoU threshold (default 0.45).
    #[serde(default = "default_iou")]
    pub nms_iou: f32,
    /// Classes to keep (all when empty). COCO `motorcycle` is 3; a
    /// fine-tuned model's single class is `robomaster`.
    #[serde(default)]
    pub classes: Vec<ClassSelector>,
    /// Class names of the model. Default: COCO's for 80 classes,
    /// `["robomaster"]` for one, `class<i>` otherwise.
    #[serde(default)]
    pub class_names: Option<Vec<String>>,
    /// Ignore boxes whose bottom edge lies above this image row (source pixels).
    #[serde(default)]
    pub roi_min_bottom_row: Option<f64>,
    /// Force the output layout instead of recognising it from the shape.
    #[serde(default)]
    pub layout: Option<YoloLayout>,
}

impl YoloConfig {
    /// Defaults for `model`.
    pub fn new(model: impl Into<PathBuf>) -> Self {
        YoloConfig {
            model: model.into(),
            input_size: default_input(),
            confidence: default_conf(),
            nms_iou: default_iou(),
            classes: vec![],
            class_names: None,
            roi_min_bottom_row: None,
            layout: None,
        }
    }
}

/// Default class names for a model with `n` classes.
pub fn default_class_names(n: usize) -> Vec<String> {
    match n {
        80 => COCO_NAMES.iter().map(|s| s.to_string()).collect(),
        1 => vec!["robomaster".to_string()],
        _ => (0..n).map(|i| format!("class{i}")).collect(),
    }
}

/// Resolve selectors to class ids against `names`.
pub fn resolve_classes(selectors: &[ClassSelector], names: &[String]) -> Result<Vec<u32>> {
    selectors
        .iter()
        .map(|s| match s {
            ClassSelector::Id(i) if (*i as usize) < names.len() => Ok(*i),
            ClassSelector::Id(i) => bail!("class id {i} but the model has {} classes", names.len()),
            ClassSelector::Name(n) => names
                .iter()
                .position(|x| x == n)
                .map(|p| p as u32)
                .with_context(|| {
                    format!(
                        "class `{n}` is not among the model's {} class names",
                        names.len()
                    )
                }),
        })
        .collect()
}

/// A YOLO network loaded from ONNX and checked to be a detection head of a
/// known layout.
pub struct YoloDetector {
    cfg: YoloConfig,
    net: dnn::Net,
    out_names: Vector<String>,
    shape: OutputShape,
    raw_shape: Vec<usize>,
    names: Vec<String>,
    allowed: Vec<u32>,
    letterbox: Option<Letterbox>,
}

// `Detector` requires `Send`; `dnn::Net` is `Send` in the opencv crate, and
// this makes a change there a compile error rather than a surprise.
const _: () = {
    const fn assert_send<T: Send>() {}
    assert_send::<dnn::Net>();
};

impl YoloDetector {
    /// Load `cfg.model`, run it once on a grey frame, and recognise its output.
    pub fn new(cfg: YoloConfig) -> Result<Self> {
        if !(32..=4096).contains(&cfg.input_size) {
            bail!("YOLO input size {} outside 32..=4096", cfg.input_size);
        }
        if !(0.0..=1.0).contains(&cfg.confidence) || !(0.0..=1.0).contains(&cfg.nms_iou) {
            bail!("YOLO confidence and nms_iou must be within [0, 1]");
        }
        let path = &cfg.model;
        if !path.is_file() {
            bail!("YOLO model {} does not exist", path.display());
        }
        let mut net = dnn::read_net_from_onnx(path)
            .with_context(|| format!("{} is not an ONNX model OpenCV can load", path.display()))?;
        if net.empty()? {
            bail!("{} loaded as an empty network", path.display());
        }
        net.set_preferable_backend(dnn::DNN_BACKEND_OPENCV)?;
        net.set_preferable_target(dnn::DNN_TARGET_CPU)?;
        let out_names = net.get_unconnected_out_layers_names()?;
        if out_names.is_empty() {
            bail!("{} has no output", path.display());
        }
        let s = cfg.input_size as i32;
        let grey = Mat::new_rows_cols_with_default(s, s, core::CV_8UC3, Scalar::all(114.0))?;
        let raw = Self::run(&mut net, &out_names, &grey, s)
            .with_context(|| format!("running {} on a {s}x{s} test frame", path.display()))?;
        let raw_shape = mat_shape(&raw);
        let hint = cfg.class_names.as_ref().map(Vec::len);
        let shape = classify_output(&raw_shape, cfg.layout, hint)
            .with_context(|| format!("{} is not a YOLOv5/YOLOv8 detector", path.display()))?;
        let names = match &cfg.class_names {
            Some(n) if n.len() != shape.classes => bail!(
                "{} has {} classes but {} class names were given",
                path.display(),
                shape.classes,
                n.len()
            ),
            Some(n) => n.clone(),
            None => default_class_names(shape.classes),
        };
        let allowed = resolve_classes(&cfg.classes, &names)?;
        Ok(YoloDetector {
            cfg,
            net,
            out_names,
            shape,
            raw_shape,
            names,
            allowed,
            letterbox: None,
        })
    }

    fn run(net: &mut dnn::Net, out_names: &Vector<String>, input: &Mat, s: i32) -> Result<Mat> {
        let blob = dnn::blob_from_image(
            input,
            1.0 / 255.0,
            Size::new(s, s),
            Scalar::all(0.0),
            true,
            false,
            core::CV_32F,
        )?;
        net.set_input(&blob, "", 1.0, Scalar::all(0.0))?;
        let mut outs = Vector::<Mat>::new();
        net.forward(&mut outs, out_names)?;
        if outs.len() != 1 {
            bail!(
                "network has {} outputs; a single detection-head output is expected",
                outs.len()
            );
        }
        let m = outs.get(0)?;
        if m.depth() != core::CV_32F {
            bail!("network output is not 32-bit float");
        }
        Ok(m)
    }

    /// The recognised output layout.
    pub fn output_shape(&self) -> OutputShape {
        self.shape
    }

    /// The model's class names.
    pub fn class_names(&self) -> &[String] {
        &self.names
    }
}

fn mat_shape(m: &Mat) -> Vec<usize> {
    m.mat_size()
        .iter()
        .map(|&d| usize::try_from(d).unwrap_or(0))
        .collect()
}

impl Detector for YoloDetector {
    fn detect(&mut self, frame: &Mat) -> Result<Vec<Detection>> {
        if frame.empty() || frame.typ() != core::CV_8UC3 {
            bail!("YOLO detector needs a non-empty 8-bit BGR frame");
        }
        let s = self.cfg.input_size as i32;
        let lb = match self.letterbox {
            Some(lb) if lb.source == (frame.cols(), frame.rows()) => lb,
            _ => {
                let lb = Letterbox::new(frame.cols(), frame.rows(), s, s)?;
                self.letterbox = Some(lb);
                lb
            }
        };
        let input = lb.apply(frame)?;
        let out = Self::run(&mut self.net, &self.out_names, &input, s)?;
        let shape = mat_shape(&out);
        if shape != self.raw_shape {
            bail!(
                "network output changed shape from {:?} to {:?}",
                self.raw_shape,
                shape
            );
        }
        let out = if out.is_continuous() {
            out
        } else {
            out.try_clone()?
        };
        let data = out.data_typed::<f32>()?;
        let dets = decode(data, &self.shape, self.cfg.confidence)?;
        let dets = filter_classes(dets, &self.allowed);
        let dets: Vec<Detection> = dets
            .into_iter()
            .map(|d| Detection {
                bbox: lb.to_source(d.bbox),
                ..d
            })
            .filter(|d| d.bbox.w > 0.0 && d.bbox.h > 0.0)
            .collect();
        let dets = filter_roi(dets, self.cfg.roi_min_bottom_row);
        nms(&dets, self.cfg.nms_iou)
    }

    fn describe(&self) -> String {
        format!(
            "YOLO {:?} {} ({} boxes, {} classes)",
            self.shape.layout,
            self.cfg.model.display(),
            self.shape.boxes,
            self.shape.classes
        )
    }
}
