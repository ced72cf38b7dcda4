//! Distance from a bounding-box width by triangle similarity, and the
//! least-squares focal-length fit that calibrates it.
//!
//! Pure arithmetic over `f64`: no OpenCV type appears here, so the formulas
//! can be checked (and reused) without a camera. This file does not detect
//! anything and does not know where a width came from; see
//! [`super::detector`] for that.

use serde::{Deserialize, Serialize};

use crate::units::Meters;

/// Width of the RoboMaster's face that looks at the camera when it drives
/// straight at it (the published `W`), in metres.
pub const ROBOMASTER_WIDTH_M: f64 = 0.24;

/// Focal length the published pipeline used for its 1280x720 cameras, in pixels.
pub const PUBLISHED_FOCAL_PX: f64 = 1400.0;

/// Parameters of the triangle-similarity estimate `d = W * f / w_px`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DistanceParams {
    /// Real width `W` of the object's visible face, metres.
    pub object_width_m: f64,
    /// Focal length `f` of the camera, pixels (horizontal, at the frame's resolution).
    pub focal_px: f64,
}

impl Default for DistanceParams {
    /// The published values: `W = 0.24 m`, `f = 1400 px`.
    fn default() -> Self {
        DistanceParams {
            object_width_m: ROBOMASTER_WIDTH_M,
            focal_px: PUBLISHED_FOCAL_PX,
        }
    }
}

impl DistanceParams {
    /// The distance for a box `width_px` wide, or `None` when the width is
    /// not a positive finite number (or the parameters are not).
    pub fn distance(&self, width_px: f64) -> Option<Meters> {
        let ok = |v: f64| v.is_finite() && v > 0.0;
        if !ok(width_px) || !ok(self.object_width_m) || !ok(self.focal_px) {
            return None;
        }
        Some(Meters(self.object_width_m * self.focal_px / width_px))
    }

    /// The box width, in pixels, the object would have at `distance`
    /// (`None` for a non-positive distance).
    pub fn expected_width_px(&self, distance: Meters) -> Option<f64> {
        if !(distance.0.is_finite() && distance.0 > 0.0) {
            return None;
        }
        Some(self.object_width_m * self.focal_px / distance.0)
    }
}

/// Result of [`fit_focal_length`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FocalFit {
    /// The focal length minimising the squared distance residuals, pixels.
    pub focal_px: f64,
    /// Root-mean-square distance residual at that focal length, metres.
    pub rms_residual_m: f64,
    /// Number of pairs used.
    pub n: usize,
}

/// Errors of [`fit_focal_length`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    /// No pair was given.
    #[error("focal-length fit needs at least one (width, distance) pair")]
    Empty,
    /// A pair had a non-positive or non-finite width or distance.
    #[error("pair {index} is invalid: width {width_px} px, distance {distance_m} m (both must be positive and finite)")]
    BadPair {
        /// Position of the pair in the input.
        index: usize,
        /// Its width.
        width_px: f64,
        /// Its distance.
        distance_m: f64,
    },
    /// The object width is not positive and finite.
    #[error("object width {0} m must be positive and finite")]
    BadWidth(f64),
}

/// Least-squares focal length from pairs `(box width px, true distance m)`
/// for an object `object_width_m` wide.
///
/// Minimises `Σ (d_i − W f / w_i)²` over `f`; with `x_i = W / w_i` the model
/// is `d = f x`, so `f = Σ d_i x_i / Σ x_i²`. The residual is in metres,
/// which is what the fusion cares about (not in pixels).
pub fn fit_focal_length(pairs: &[(f64, f64)], object_width_m: f64) -> Result<FocalFit, FitError> {
    if !(object_width_m.is_finite() && object_width_m > 0.0) {
        return Err(FitError::BadWidth(object_width_m));
    }
    if pairs.is_empty() {
        return Err(FitError::Empty);
    }
    let mut sxy = 0.0;
    let mut sxx = 0.0;
    for (index, &(w, d)) in pairs.iter().enumerate() {
        let ok = |v: f64| v.is_finite() && v > 0.0;
        if !ok(w) || !ok(d) {
            return Err(FitError::BadPair {
                index,
                width_px: w,
                distance_m: d,
            });
        }
        let x = object_width_m / w;
        sxy += d * x;
        sxx += x * x;
    }
    let f = sxy / sxx;
    let sse: f64 = pairs
        .iter()
        .map(|&(w, d)| {
            let r = d - f * object_width_m / w;
            r * r
        })
        .sum();
    Ok(FocalFit {
        focal_px: f,
        rms_residual_m: (sse / pairs.len() as f64).sqrt(),
        n: pairs.len(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn published_defaults_give_the_published_formula() {
        let p = DistanceParams::default();
        let d = p.distance(140.0).unwrap();
        assert!((d.0 - 0.24 * 1400.0 / 140.0).abs() < 1e-12);
        assert_eq!(p.distance(0.0), None);
        assert_eq!(p.distance(f64::NAN), None);
        assert_eq!(p.distance(-3.0), None);
        let w = p.expected_width_px(Meters(2.4)).unwrap();
        assert!((w - 140.0).abs() < 1e-9);
    }

    #[test]
    fn fit_recovers_an_exact_focal_length() {
        let f = 812.5;
        let pairs: Vec<(f64, f64)> = [0.8, 1.5, 2.0, 3.3, 4.9]
            .iter()
            .map(|&d| (0.24 * f / d, d))
            .collect();
        let fit = fit_focal_length(&pairs, 0.24).unwrap();
        assert!((fit.focal_px - f).abs() < 1e-9, "{fit:?}");
        assert!(fit.rms_residual_m < 1e-12);
        assert_eq!(fit.n, 5);
    }

    #[test]
    fn fit_is_the_least_squares_minimum() {
        let pairs = [(100.0, 3.1), (50.0, 7.0), (200.0, 1.4)];
        let fit = fit_focal_length(&pairs, 0.24).unwrap();
        let sse = |f: f64| -> f64 { pairs.iter().map(|&(w, d)| (d - 0.24 * f / w).powi(2)).sum() };
        assert!(sse(fit.focal_px) <= sse(fit.focal_px + 0.5));
        assert!(sse(fit.focal_px) <= sse(fit.focal_px - 0.5));
        assert!((fit.rms_residual_m - (sse(fit.focal_px) / 3.0).sqrt()).abs() < 1e-12);
    }

    #[test]
    fn fit_rejects_bad_input() {
        assert_eq!(fit_focal_length(&[], 0.24), Err(FitError::Empty));
        assert!(matches!(
            fit_focal_length(&[(10.0, 1.0), (0.0, 2.0)], 0.24),
            Err(FitError::BadPair { index: 1, .. })
        ));
        assert_eq!(
            fit_focal_length(&[(10.0, 1.0)], -1.0),
            Err(FitError::BadWidth(-1.0))
        );
    }
}
