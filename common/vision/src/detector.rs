//! The detector interface: one image in, boxes out, whichever method finds
//! them (a YOLO network in [`super::yolo`], a colour marker in
//! [`super::marker`]), and the serde config that picks one.
//!
//! Not here: distance (see [`super::distance`]) or tracking over frames.

use anyhow::Result;
use opencv::core::Mat;
use serde::{Deserialize, Serialize};

use super::marker::{MarkerConfig, MarkerDetector};
use super::yolo::{YoloConfig, YoloDetector};

/// An axis-aligned box in image pixels (top-left corner, width, height);
/// sub-pixel values are allowed.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct BBox {
    /// Left edge.
    pub x: f64,
    /// Top edge.
    pub y: f64,
    /// Width.
    pub w: f64,
    /// Height.
    pub h: f64,
}

impl BBox {
    /// From centre, width and height.
    pub fn from_center(cx: f64, cy: f64, w: f64, h: f64) -> BBox {
        BBox {
            x: cx - w / 2.0,
            y: cy - h / 2.0,
            w,
            h,
        }
    }
    /// Row of the bottom edge.
    pub fn bottom(&self) -> f64 {
        self.y + self.h
    }
    /// Column of the right edge.
    pub fn right(&self) -> f64 {
        self.x + self.w
    }
    /// Area, square pixels.
    pub fn area(&self) -> f64 {
        self.w.max(0.0) * self.h.max(0.0)
    }
    /// Intersection over union with `other` (0 when either is empty).
    pub fn iou(&self, other: &BBox) -> f64 {
        let ix = (self.right().min(other.right()) - self.x.max(other.x)).max(0.0);
        let iy = (self.bottom().min(other.bottom()) - self.y.max(other.y)).max(0.0);
        let inter = ix * iy;
        let union = self.area() + other.area() - inter;
        if union <= 0.0 {
            0.0
        } else {
            inter / union
        }
    }
}

/// One detected object.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Detection {
    /// Where, in the frame's pixels.
    pub bbox: BBox,
    /// Confidence in `[0, 1]`.
    pub confidence: f32,
    /// Class id in the detector's own class list (0 for the marker detector).
    pub class_id: u32,
}

/// Finds objects in a frame.
pub trait Detector: Send {
    /// The detections in `frame` (8-bit BGR), best first. An empty vector
    /// means nothing was found; an error means the frame or the detector is unusable.
    fn detect(&mut self, frame: &Mat) -> Result<Vec<Detection>>;
    /// A short description for logs.
    fn describe(&self) -> String;
}

/// Which detector to build, as written in an agent's TOML
/// (`kind = "yolo"` or `kind = "marker"`, with that detector's fields).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum DetectorConfig {
    /// A YOLOv5/YOLOv8 ONNX network through OpenCV's dnn module.
    Yolo(YoloConfig),
    /// The classical colour-marker detector.
    Marker(MarkerConfig),
}

impl Default for DetectorConfig {
    /// The marker detector with its defaults (needs no model file).
    fn default() -> Self {
        DetectorConfig::Marker(MarkerConfig::default())
    }
}

impl DetectorConfig {
    /// Build the detector (loads and checks the model for YOLO).
    pub fn build(&self) -> Result<Box<dyn Detector>> {
        Ok(match self {
            DetectorConfig::Yolo(c) => Box::new(YoloDetector::new(c.clone())?),
            DetectorConfig::Marker(c) => Box::new(MarkerDetector::new(c.clone())?),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn iou_of_boxes() {
        let a = BBox {
            x: 0.0,
            y: 0.0,
            w: 10.0,
            h: 10.0,
        };
        let b = BBox {
            x: 5.0,
            y: 0.0,
            w: 10.0,
            h: 10.0,
        };
        assert!((a.iou(&b) - 50.0 / 150.0).abs() < 1e-12);
        assert_eq!(a.iou(&BBox::default()), 0.0);
        assert!((a.iou(&a) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn config_parses_from_toml() {
        let c: DetectorConfig = toml::from_str(
            "kind = \"yolo\"\nmodel = \"m.onnx\"\nclasses = [\"motorcycle\", 7]\nroi_min_bottom_row = 280\n",
        )
        .unwrap();
        match c {
            DetectorConfig::Yolo(y) => {
                assert_eq!(y.model.to_str(), Some("m.onnx"));
                assert_eq!(y.roi_min_bottom_row, Some(280.0));
                assert_eq!(y.classes.len(), 2);
            }
            other => panic!("{other:?}"),
        }
        let m: DetectorConfig = toml::from_str("kind = \"marker\"\nmin_area_px = 30\n").unwrap();
        assert!(matches!(m, DetectorConfig::Marker(_)));
    }
}
