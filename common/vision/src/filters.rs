//! Environmental image filters (fog, rain, brightness, darkness at three
//! levels each), as the authors' follow-up study applied to camera frames,
//! and the robustness table of a detector under them.
//!
//! The filters act on a finished 8-bit BGR frame, uniformly over the image:
//! fog here does not thicken with depth and rain does not wet the floor. They
//! are stress tests for detectors, not weather physics.

use std::fmt::Write as _;

use anyhow::{bail, Result};
use opencv::core::{self, Mat, Point, Scalar, Size};
use opencv::imgproc;
use opencv::prelude::*;
use serde::{Deserialize, Serialize};

use super::detector::Detector;
use super::distance::DistanceParams;
use super::render::{CarPose, RenderConfig, Renderer};

/// The kind of degradation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FilterKind {
    /// No change.
    None,
    /// Blend towards a light grey veil, plus blur.
    Fog,
    /// Bright slanted streaks, slightly darker and blurred image.
    Rain,
    /// Added brightness (clipping highlights).
    Brightness,
    /// Scaled-down brightness with extra low-light noise.
    Darkness,
}

/// A filter and its strength (1 light, 2 medium, 3 heavy; ignored for `None`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Filter {
    /// What it does.
    pub kind: FilterKind,
    /// How strongly, 1..=3.
    pub level: u8,
}

impl Filter {
    /// The identity filter.
    pub const NONE: Filter = Filter {
        kind: FilterKind::None,
        level: 0,
    };

    /// `kind` at `level` (1..=3).
    pub fn new(kind: FilterKind, level: u8) -> Result<Self> {
        if kind != FilterKind::None && !(1..=3).contains(&level) {
            bail!("filter level {level} outside 1..=3");
        }
        Ok(Filter { kind, level })
    }

    /// No filter, then each of fog, rain, brightness and darkness at levels 1, 2, 3.
    pub fn all() -> Vec<Filter> {
        let mut v = vec![Filter::NONE];
        for kind in [
            FilterKind::Fog,
            FilterKind::Rain,
            FilterKind::Brightness,
            FilterKind::Darkness,
        ] {
            for level in 1..=3 {
                v.push(Filter { kind, level });
            }
        }
        v
    }

    /// A short name such as `fog-2`.
    pub fn name(&self) -> String {
        match self.kind {
            FilterKind::None => "none".into(),
            k => format!("{}-{}", format!("{k:?}").to_lowercase(), self.level),
        }
    }

    fn index(&self) -> usize {
        usize::from(self.level.clamp(1, 3)) - 1
    }

    /// The filtered copy of `frame` (8-bit BGR); `seed` fixes the random parts
    /// (rain streaks, low-light noise).
    pub fn apply(&self, frame: &Mat, seed: u64) -> Result<Mat> {
        if frame.empty() || frame.typ() != core::CV_8UC3 {
            bail!("filters need a non-empty 8-bit BGR frame");
        }
        let i = self.index();
        let mut out = Mat::default();
        match self.kind {
            FilterKind::None => out = frame.try_clone()?,
            FilterKind::Fog => {
                let a = [0.35, 0.55, 0.75][i];
                let veil = Mat::new_rows_cols_with_default(
                    frame.rows(),
                    frame.cols(),
                    core::CV_8UC3,
                    Scalar::new(205.0, 208.0, 210.0, 0.0),
                )?;
                let mut mixed = Mat::default();
                core::add_weighted(frame, 1.0 - a, &veil, a, 0.0, &mut mixed, -1)?;
                let sigma = [1.0, 1.5, 2.0][i];
                imgproc::gaussian_blur(
                    &mixed,
                    &mut out,
                    Size::new(0, 0),
                    sigma,
                    sigma,
                    core::BORDER_REFLECT_101,
                )?;
            }
            FilterKind::Rain => {
                let n = [150, 400, 900][i];
                let mut rng = core::RNG::new(seed ^ 0x0A11)?;
                let mut streaks = frame.try_clone()?;
                let (w, h) = (frame.cols(), frame.rows());
                for _ in 0..n {
                    let x = rng.uniform(0, w)?;
                    let y = rng.uniform(0, h)?;
                    let len = rng.uniform_f64(12.0, 40.0)?;
                    let (dx, dy) = (0.25 * len, len);
                    imgproc::line(
                        &mut streaks,
                        Point::new(x, y),
                        Point::new(x + dx as i32, y + dy as i32),
                        Scalar::new(215.0, 215.0, 215.0, 0.0),
                        1,
                        imgproc::LINE_AA,
                        0,
                    )?;
                }
                let mut mixed = Mat::default();
                core::add_weighted(frame, 0.35, &streaks, 0.55, 0.0, &mut mixed, -1)?;
                imgproc::gaussian_blur(
                    &mixed,
                    &mut out,
                    Size::new(0, 0),
                    0.8,
                    0.8,
                    core::BORDER_REFLECT_101,
                )?;
            }
            FilterKind::Brightness => {
                let beta = [40.0, 80.0, 120.0][i];
                frame.convert_to(&mut out, core::CV_8UC3, 1.0, beta)?;
            }
            FilterKind::Darkness => {
                let alpha = [0.5, 0.3, 0.15][i];
                let sigma = [2.0, 3.0, 4.0][i];
                let mut dark = Mat::default();
                frame.convert_to(&mut dark, core::CV_8UC3, alpha, 0.0)?;
                let mut noise = Mat::new_rows_cols_with_default(
                    frame.rows(),
                    frame.cols(),
                    core::CV_16SC3,
                    Scalar::all(0.0),
                )?;
                let mut rng = core::RNG::new(seed ^ 0xDA4C)?;
                rng.fill(
                    &mut noise,
                    core::RNG_NORMAL,
                    &Scalar::all(0.0),
                    &Scalar::all(sigma),
                    false,
                )?;
                core::add(&dark, &noise, &mut out, &core::no_array(), core::CV_8UC3)?;
            }
        }
        Ok(out)
    }
}

/// How a detector fared under one filter over a sweep of distances.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RobustnessRow {
    /// The filter.
    pub filter: Filter,
    /// Frames tried.
    pub frames: usize,
    /// Frames with a detection.
    pub detected: usize,
    /// Mean of |estimate − truth| / truth over detected frames (NaN if none).
    pub mean_rel_error: f64,
    /// Largest such error (NaN if none).
    pub max_rel_error: f64,
    /// Detected frames whose estimate was off by more than 50 %.
    pub gross_errors: usize,
}

impl RobustnessRow {
    /// Detected frames / frames.
    pub fn detection_rate(&self) -> f64 {
        if self.frames == 0 {
            0.0
        } else {
            self.detected as f64 / self.frames as f64
        }
    }
}

/// Render the car straight ahead at each of `distances` (metres), apply each
/// filter, detect, and measure the distance error with `params` (use
/// [`Renderer::distance_params`] for the renderer's exact focal length).
/// The highest-confidence detection of a frame counts.
pub fn robustness_table(
    render: RenderConfig,
    detector: &mut dyn Detector,
    params: DistanceParams,
    distances: &[f64],
    filters: &[Filter],
) -> Result<Vec<RobustnessRow>> {
    let mut renderer = Renderer::new(render)?;
    let frames: Vec<(f64, Mat)> = distances
        .iter()
        .map(|&d| Ok((d, renderer.render(&CarPose::ahead(d))?)))
        .collect::<Result<_>>()?;
    let mut rows = Vec::with_capacity(filters.len());
    for filter in filters {
        let mut errs = Vec::new();
        for (k, (d, frame)) in frames.iter().enumerate() {
            let f = filter.apply(frame, render.seed.wrapping_add(k as u64))?;
            let best = detector
                .detect(&f)?
                .into_iter()
                .max_by(|a, b| a.confidence.total_cmp(&b.confidence));
            if let Some(det) = best {
                // A detection without a usable width counts as infinitely wrong.
                let e = params
                    .distance(det.bbox.w)
                    .map_or(f64::INFINITY, |est| (est.0 - d).abs() / d);
                errs.push(e);
            }
        }
        let n = errs.len();
        rows.push(RobustnessRow {
            filter: *filter,
            frames: frames.len(),
            detected: n,
            mean_rel_error: if n == 0 {
                f64::NAN
            } else {
                errs.iter().sum::<f64>() / n as f64
            },
            max_rel_error: errs.iter().copied().fold(f64::NAN, f64::max),
            gross_errors: errs.iter().filter(|&&e| e > 0.5).count(),
        });
    }
    Ok(rows)
}

/// The table as Markdown.
pub fn robustness_markdown(rows: &[RobustnessRow]) -> String {
    let mut s = String::from(
        "| filter | frames | detected | detection rate | mean rel. error | max rel. error | off by > 50 % |\n\
         | --- | ---: | ---: | ---: | ---: | ---: | ---: |\n",
    );
    for r in rows {
        let pct = |v: f64| {
            if v.is_nan() {
                "–".to_string()
            } else {
                format!("{:.1} %", 100.0 * v)
            }
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} |",
            r.filter.name(),
            r.frames,
            r.detected,
            pct(r.detection_rate()),
            pct(r.mean_rel_error),
            pct(r.max_rel_error),
            r.gross_errors
        );
    }
    s
}
