//! The classical colour-marker detector: needs no trained network, so it
//! runs anywhere OpenCV does and is the reference the renderer's tests use.
//!
//! HSV threshold (a lookup in a [`ColourTable`] built from OpenCV's) →
//! morphological open then close → external contours →
//! the largest blob's bounding rectangle, with an optional sub-pixel
//! refinement of the box's left and right edges (see
//! [`MarkerDetector::detect`]). It finds one object (the biggest blob of the
//! marker colour); it does not classify shapes or track over frames.

use anyhow::{bail, Context, Result};
use opencv::core::{self, Mat, Point, Rect, Size, Vector};
use opencv::imgproc;
use opencv::prelude::*;
use serde::{Deserialize, Serialize};

use super::colour_table::{ColourTable, HsvRange};
use super::detector::{BBox, Detection, Detector};

/// Settings of [`MarkerDetector`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MarkerConfig {
    /// Lower HSV bound (OpenCV scale: H 0..180, S and V 0..255). When
    /// `hsv_low[0] > hsv_high[0]` the hue range wraps around 180 (for reds).
    pub hsv_low: [u8; 3],
    /// Upper HSV bound.
    pub hsv_high: [u8; 3],
    /// Side of the square kernel of the opening (removes speckle), pixels; 0 or 1 disables.
    pub open_kernel: u32,
    /// Side of the square kernel of the closing (fills holes), pixels; 0 or 1 disables.
    pub close_kernel: u32,
    /// Blobs with fewer marker pixels are ignored.
    pub min_area_px: f64,
    /// Refine the box's left/right edges to sub-pixel precision from the
    /// colour profile (the width is what the distance depends on).
    pub subpixel: bool,
}

impl Default for MarkerConfig {
    /// A range around the renderer's magenta marker
    /// ([`super::render::MARKER_BGR`], hue 150 on OpenCV's scale).
    fn default() -> Self {
        MarkerConfig {
            hsv_low: [135, 90, 50],
            hsv_high: [165, 255, 255],
            open_kernel: 3,
            close_kernel: 5,
            min_area_px: 30.0,
            subpixel: true,
        }
    }
}

/// Detects the largest blob of the marker colour.
pub struct MarkerDetector {
    cfg: MarkerConfig,
    open_k: Option<Mat>,
    close_k: Option<Mat>,
    colours: ColourTable,
    mask: Mat,
    tmp: Mat,
}

fn kernel(side: u32) -> Result<Option<Mat>> {
    if side <= 1 {
        return Ok(None);
    }
    let s = i32::try_from(side).context("kernel too large")?;
    Ok(Some(imgproc::get_structuring_element(
        imgproc::MORPH_RECT,
        Size::new(s, s),
        Point::new(-1, -1),
    )?))
}

impl MarkerDetector {
    /// A detector with `cfg` (checked: bounds ordered, hue ≤ 180).
    pub fn new(cfg: MarkerConfig) -> Result<Self> {
        if cfg.hsv_low[0] > 180 || cfg.hsv_high[0] > 180 {
            bail!("marker hue bounds must be within 0..=180 (OpenCV scale)");
        }
        for c in 1..3 {
            if cfg.hsv_low[c] > cfg.hsv_high[c] {
                bail!(
                    "marker HSV channel {c}: low {} > high {}",
                    cfg.hsv_low[c],
                    cfg.hsv_high[c]
                );
            }
        }
        if !(cfg.min_area_px.is_finite() && cfg.min_area_px >= 0.0) {
            bail!("marker min_area_px must be a non-negative number");
        }
        if cfg.open_kernel > 51 || cfg.close_kernel > 51 {
            bail!("marker morphology kernels above 51 px are not supported");
        }
        Ok(MarkerDetector {
            open_k: kernel(cfg.open_kernel)?,
            close_k: kernel(cfg.close_kernel)?,
            colours: ColourTable::new(HsvRange {
                low: cfg.hsv_low,
                high: cfg.hsv_high,
            })?,
            cfg,
            mask: Mat::default(),
            tmp: Mat::default(),
        })
    }

    /// The configuration in use.
    pub fn config(&self) -> &MarkerConfig {
        &self.cfg
    }

    fn threshold(&mut self, frame: &Mat) -> Result<()> {
        self.colours.mask(frame, &mut self.mask)?;
        let border = imgproc::morphology_default_border_value()?;
        if let Some(k) = &self.open_k {
            imgproc::morphology_ex(
                &self.mask,
                &mut self.tmp,
                imgproc::MORPH_OPEN,
                k,
                Point::new(-1, -1),
                1,
                core::BORDER_CONSTANT,
                border,
            )?;
            std::mem::swap(&mut self.mask, &mut self.tmp);
        }
        if let Some(k) = &self.close_k {
            imgproc::morphology_ex(
                &self.mask,
                &mut self.tmp,
                imgproc::MORPH_CLOSE,
                k,
                Point::new(-1, -1),
                1,
                core::BORDER_CONSTANT,
                border,
            )?;
            std::mem::swap(&mut self.mask, &mut self.tmp);
        }
        Ok(())
    }
}

/// Sub-pixel left edge and width of the blob in `rect` of `frame` (8UC3,
/// continuous), from the profile of each pixel's colour projected on the
/// blob's own chroma: a neutral (grey, any brightness) background projects
/// to 0 and the marker's interior to 1, and an edge pixel that is a fraction
/// `a` marker projects to `a`, so a row's sum is its width in pixels.
/// `None` when the blob is too small or too colourless for that to hold.
fn refine_width(frame: &Mat, mask: &Mat, rect: Rect) -> Result<Option<(f64, f64)>> {
    let (cols, rows) = (frame.cols(), frame.rows());
    if rect.width < 4 || rect.height < 4 {
        return Ok(None);
    }
    let data = frame.data_bytes()?;
    let step = frame.mat_step().first().copied().unwrap_or(0);
    let px = |x: i32, y: i32| -> [f64; 3] {
        let o = y as usize * step + x as usize * 3;
        [
            f64::from(data[o]),
            f64::from(data[o + 1]),
            f64::from(data[o + 2]),
        ]
    };
    // Interior colour: mask pixels of the central half of the box.
    let (ix0, ix1) = (rect.x + rect.width / 4, rect.x + 3 * rect.width / 4);
    let (iy0, iy1) = (rect.y + rect.height / 4, rect.y + 3 * rect.height / 4);
    let mut sum = [0.0; 3];
    let mut n = 0.0;
    for y in iy0..iy1.max(iy0 + 1) {
        let mrow = mask.at_row::<u8>(y)?;
        for x in ix0..ix1.max(ix0 + 1) {
            if mrow[x as usize] != 0 {
                let p = px(x, y);
                for c in 0..3 {
                    sum[c] += p[c];
                }
                n += 1.0;
            }
        }
    }
    if n < 4.0 {
        return Ok(None);
    }
    let inner = sum.map(|s| s / n);
    let im = (inner[0] + inner[1] + inner[2]) / 3.0;
    let chroma = inner.map(|v| v - im);
    let norm2: f64 = chroma.iter().map(|v| v * v).sum();
    if norm2.sqrt() < 15.0 {
        return Ok(None);
    }
    let proj = |p: [f64; 3]| -> f64 {
        let m = (p[0] + p[1] + p[2]) / 3.0;
        ((p[0] - m) * chroma[0] + (p[1] - m) * chroma[1] + (p[2] - m) * chroma[2]) / norm2
    };
    // Window: the box plus a margin (a third of its width, at least 6 px)
    // so that edges blurred or under-thresholded (fog) still fall inside;
    // baseline from the 2 columns beyond each side.
    let margin = (rect.width / 3).max(6);
    let w0 = (rect.x - margin).max(2);
    let w1 = (rect.x + rect.width + margin).min(cols - 2);
    if w1 - w0 < rect.width || iy1 > rows {
        return Ok(None);
    }
    let mut widths = Vec::with_capacity((iy1 - iy0) as usize);
    let (mut moment, mut mass, mut ends) = (0.0, 0.0, 0.0);
    for y in iy0..iy1.max(iy0 + 1) {
        let base =
            (proj(px(w0 - 2, y)) + proj(px(w0 - 1, y)) + proj(px(w1, y)) + proj(px(w1 + 1, y)))
                / 4.0;
        let scale = 1.0 - base;
        if scale < 0.3 {
            continue;
        }
        let mut row = 0.0;
        for x in w0..w1 {
            let v = (proj(px(x, y)) - base) / scale;
            row += v;
            moment += v * f64::from(x);
            mass += v;
            if x == w0 || x == w1 - 1 {
                ends += v.abs();
            }
        }
        widths.push(row);
    }
    if widths.is_empty() || mass <= 0.0 {
        return Ok(None);
    }
    widths.sort_by(f64::total_cmp);
    let w = widths[widths.len() / 2];
    // The profile must have fallen back to the baseline at both ends of the
    // window (else something else coloured touches the blob), and the width
    // must be plausible for the mask's box: otherwise keep the mask box.
    let end_level = ends / (2.0 * widths.len() as f64);
    let rw = f64::from(rect.width);
    if !(w.is_finite() && end_level < 0.2 && w >= 0.5 * rw && w <= f64::from(w1 - w0)) {
        return Ok(None);
    }
    let cx = moment / mass;
    Ok(Some((cx - w / 2.0, w)))
}

impl Detector for MarkerDetector {
    /// At most one detection: the largest blob of marker pixels. Confidence
    /// is its fill ratio (marker pixels / box area) times `a / (a + min_area)`
    /// for `a` marker pixels, so small and ragged blobs score low.
    fn detect(&mut self, frame: &Mat) -> Result<Vec<Detection>> {
        if frame.empty() {
            bail!("marker detector got an empty frame");
        }
        if frame.typ() != core::CV_8UC3 {
            bail!(
                "marker detector needs an 8-bit 3-channel BGR frame, got type {}",
                frame.typ()
            );
        }
        let owned;
        let frame = if frame.is_continuous() {
            frame
        } else {
            owned = frame.try_clone()?;
            &owned
        };
        self.threshold(frame)?;
        let mut contours = Vector::<Vector<Point>>::new();
        imgproc::find_contours(
            &self.mask,
            &mut contours,
            imgproc::RETR_EXTERNAL,
            imgproc::CHAIN_APPROX_SIMPLE,
            Point::new(0, 0),
        )?;
        let mut best: Option<(f64, Rect)> = None;
        for c in contours.iter() {
            let r = imgproc::bounding_rect(&c)?;
            let a = imgproc::contour_area(&c, false)?;
            // Rank by contour area, tie-broken by box area for thin blobs.
            let key = a + 1e-3 * f64::from(r.area());
            let better = match &best {
                Some((k, _)) => key > *k,
                None => true,
            };
            if better {
                best = Some((key, r));
            }
        }
        let Some((_, rect)) = best else {
            return Ok(vec![]);
        };
        let roi = Mat::roi(&self.mask, rect)?;
        let count = f64::from(core::count_non_zero(&roi)?);
        if count < self.cfg.min_area_px.max(1.0) {
            return Ok(vec![]);
        }
        let fill = count / f64::from(rect.area().max(1));
        let confidence = (fill * count / (count + self.cfg.min_area_px)).clamp(0.0, 1.0) as f32;
        let (x, w) = if self.cfg.subpixel {
            refine_width(frame, &self.mask, rect)?
                .unwrap_or((f64::from(rect.x), f64::from(rect.width)))
        } else {
            (f64::from(rect.x), f64::from(rect.width))
        };
        Ok(vec![Detection {
            bbox: BBox {
                x,
                y: f64::from(rect.y),
                w,
                h: f64::from(rect.height),
            },
            confidence,
            class_id: 0,
        }])
    }

    fn describe(&self) -> String {
        format!(
            "colour marker HSV {:?}..{:?}",
            self.cfg.hsv_low, self.cfg.hsv_high
        )
    }
}
