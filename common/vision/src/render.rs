//! A synthetic camera: renders the approaching car (a RoboMaster-sized box
//! with a marker-coloured front face) over a textured floor and background,
//! through a pinhole camera, with seeded sensor noise; and writes frames to
//! video files.
//!
//! The renderer's [`CameraModel`] is the ground truth of its images: a test
//! that wants exact distances takes the focal length from
//! [`CameraModel::distance_params`], not from the published 1400 px (which
//! belongs to the real cameras). This is a test fixture, not a simulator:
//! no lighting model, no motion blur, no occlusion by other objects.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use opencv::core::{self, Mat, Point, Rect, Scalar, Size, Vector};
use opencv::prelude::*;
use opencv::{imgproc, videoio};
use serde::{Deserialize, Serialize};

use super::distance::{DistanceParams, ROBOMASTER_WIDTH_M};
use crossing_core::units::Meters;

/// The marker colour painted on the car's front face, BGR (magenta: hue 150
/// on OpenCV's 0..180 scale, saturation 204, value 200).
pub const MARKER_BGR: [u8; 3] = [200, 40, 200];

/// Size of the RoboMaster: length (along its travel), width (the face the
/// camera sees), height, metres.
pub const ROBOMASTER_SIZE_M: (f64, f64, f64) = (0.32, ROBOMASTER_WIDTH_M, 0.27);

/// A pinhole camera looking horizontally along +Z, mounted `mount_height_m`
/// above a flat floor; image x to the right, y down.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraModel {
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// Horizontal focal length, pixels.
    pub fx: f64,
    /// Vertical focal length, pixels.
    pub fy: f64,
    /// Principal point column (pixel centres are at integer coordinates).
    pub cx: f64,
    /// Principal point row.
    pub cy: f64,
    /// Height of the optical centre above the floor, metres.
    pub mount_height_m: f64,
}

impl Default for CameraModel {
    /// 1280x720, 120° horizontal field of view (`fx = 640 / tan 60° ≈ 369.5 px`),
    /// square pixels, centred principal point, 0.5 m above the floor.
    fn default() -> Self {
        CameraModel::from_hfov(1280, 720, 120.0, 0.5)
    }
}

impl CameraModel {
    /// A camera with square pixels and a centred principal point, from its
    /// horizontal field of view in degrees.
    pub fn from_hfov(width: u32, height: u32, hfov_deg: f64, mount_height_m: f64) -> Self {
        let fx = f64::from(width) / 2.0 / (hfov_deg.to_radians() / 2.0).tan();
        CameraModel {
            width,
            height,
            fx,
            fy: fx,
            cx: (f64::from(width) - 1.0) / 2.0,
            cy: (f64::from(height) - 1.0) / 2.0,
            mount_height_m,
        }
    }

    /// Distance parameters that are exact for this camera and the RoboMaster's width.
    pub fn distance_params(&self) -> DistanceParams {
        DistanceParams {
            object_width_m: ROBOMASTER_WIDTH_M,
            focal_px: self.fx,
        }
    }

    /// Image coordinates of camera-frame point `(x, y, z)` (y down), or
    /// `None` behind the camera.
    pub fn project(&self, x: f64, y: f64, z: f64) -> Option<(f64, f64)> {
        if z <= 1e-6 {
            return None;
        }
        Some((self.fx * x / z + self.cx, self.fy * y / z + self.cy))
    }

    fn check(&self) -> Result<()> {
        let ok = |v: f64| v.is_finite() && v > 0.0;
        if self.width < 16 || self.height < 16 || self.width > 8192 || self.height > 8192 {
            bail!(
                "camera size {}x{} outside 16..=8192",
                self.width,
                self.height
            );
        }
        if !ok(self.fx) || !ok(self.fy) || !ok(self.mount_height_m) {
            bail!("camera focal lengths and mount height must be positive");
        }
        if !self.cx.is_finite() || !self.cy.is_finite() {
            bail!("camera principal point must be finite");
        }
        Ok(())
    }
}

/// Settings of [`Renderer`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RenderConfig {
    /// The camera.
    pub camera: CameraModel,
    /// Standard deviation of the per-pixel Gaussian sensor noise, grey levels.
    pub noise_sigma: f64,
    /// Seed of the textures and of the noise sequence.
    pub seed: u64,
    /// Marker colour, BGR.
    pub marker_bgr: [u8; 3],
}

impl Default for RenderConfig {
    fn default() -> Self {
        RenderConfig {
            camera: CameraModel::default(),
            noise_sigma: 3.0,
            seed: 7,
            marker_bgr: MARKER_BGR,
        }
    }
}

/// Where the car is, relative to the camera.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CarPose {
    /// Depth of the car's front face along the optical axis: the distance
    /// triangle similarity estimates.
    pub distance: Meters,
    /// Sideways offset of the car's centre line, metres (positive: to the right).
    pub lateral_m: f64,
}

impl CarPose {
    /// Straight ahead at `d` metres.
    pub fn ahead(d: f64) -> Self {
        CarPose {
            distance: Meters(d),
            lateral_m: 0.0,
        }
    }
}

fn hash64(mut z: u64) -> u64 {
    // SplitMix64 finaliser: a cheap, well-mixed deterministic hash.
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

fn unit(h: u64) -> f64 {
    (h >> 11) as f64 / (1u64 << 53) as f64
}

/// A polygon in image coordinates and its fill colour.
type Face = (Vec<(f64, f64)>, Scalar);

/// Renders frames of the car at given poses.
pub struct Renderer {
    cfg: RenderConfig,
    background: Mat,
    rng: core::RNG,
    noise: Mat,
}

const SUPERSAMPLE: i32 = 4;
const SHIFT: i32 = 4;

impl Renderer {
    /// A renderer; builds the static floor and background once.
    pub fn new(cfg: RenderConfig) -> Result<Self> {
        cfg.camera.check()?;
        if !(cfg.noise_sigma.is_finite() && cfg.noise_sigma >= 0.0) {
            bail!("noise sigma must be a non-negative number");
        }
        let background = Self::scene_background(&cfg)?;
        Ok(Renderer {
            rng: core::RNG::new(cfg.seed ^ 0x5EED)?,
            cfg,
            background,
            noise: Mat::default(),
        })
    }

    /// The configuration in use.
    pub fn config(&self) -> &RenderConfig {
        &self.cfg
    }

    /// Distance parameters exact for this renderer (its `fx`, W = 0.24 m).
    pub fn distance_params(&self) -> DistanceParams {
        self.cfg.camera.distance_params()
    }

    fn scene_background(cfg: &RenderConfig) -> Result<Mat> {
        let cam = cfg.camera;
        let (w, h) = (cam.width as usize, cam.height as usize);
        let mut buf = vec![0u8; w * h * 3];
        let seed = hash64(cfg.seed);
        for v in 0..h {
            let dy = v as f64 - cam.cy;
            for u in 0..w {
                let fine = (unit(hash64(seed ^ ((v * w + u) as u64))) - 0.5) * 16.0;
                let bgr: [f64; 3] = if dy > 0.5 {
                    // Floor: 0.5 m checker tiles of two brownish greys, each
                    // tile slightly different, plus fine grain.
                    let z = cam.fy * cam.mount_height_m / dy;
                    let x = (u as f64 - cam.cx) * z / cam.fx;
                    let (ti, tj) = ((x / 0.5).floor() as i64, (z / 0.5).floor() as i64);
                    let tile = hash64(seed ^ (ti as u64).wrapping_mul(31) ^ (tj as u64) << 20);
                    let base = if (ti + tj).rem_euclid(2) == 0 {
                        118.0
                    } else {
                        92.0
                    };
                    let var = (unit(tile) - 0.5) * 14.0;
                    let g = base + var + fine;
                    [g - 8.0, g, g + 8.0]
                } else {
                    // Background: a wall of vertical panels, lighter towards the top.
                    let panel = hash64(seed ^ 0xABCD ^ (u as u64 / 37));
                    let g = 150.0 + (unit(panel) - 0.5) * 50.0 - dy.abs() * 0.05 + fine;
                    [g + 6.0, g, g - 4.0]
                };
                let o = (v * w + u) * 3;
                for c in 0..3 {
                    buf[o + c] = bgr[c].round().clamp(0.0, 255.0) as u8;
                }
            }
        }
        let mut m =
            Mat::new_rows_cols_with_default(h as i32, w as i32, core::CV_8UC3, Scalar::all(0.0))?;
        m.data_bytes_mut()?.copy_from_slice(&buf);
        Ok(m)
    }

    /// The car's visible faces as polygons in image coordinates, far to
    /// near, each with its colour: top, visible side, front (marker).
    fn faces(&self, pose: &CarPose) -> Result<Vec<Face>> {
        let cam = self.cfg.camera;
        let (len, wid, hei) = ROBOMASTER_SIZE_M;
        let z0 = pose.distance.0;
        if !(z0.is_finite() && z0 >= 0.05) {
            bail!("car distance {z0} m must be at least 0.05 m");
        }
        if !pose.lateral_m.is_finite() {
            bail!("car lateral offset must be finite");
        }
        let z1 = z0 + len;
        let (xl, xr) = (pose.lateral_m - wid / 2.0, pose.lateral_m + wid / 2.0);
        let (yt, yb) = (cam.mount_height_m - hei, cam.mount_height_m);
        let p = |x: f64, y: f64, z: f64| cam.project(x, y, z).context("car behind the camera");
        let body_top = Scalar::new(62.0, 60.0, 58.0, 0.0);
        let body_side = Scalar::new(45.0, 44.0, 43.0, 0.0);
        let [mb, mg, mr] = self.cfg.marker_bgr.map(f64::from);
        let mut faces = Vec::new();
        if yt > 0.0 {
            faces.push((
                vec![
                    p(xl, yt, z0)?,
                    p(xr, yt, z0)?,
                    p(xr, yt, z1)?,
                    p(xl, yt, z1)?,
                ],
                body_top,
            ));
        }
        if xl > 0.0 {
            faces.push((
                vec![
                    p(xl, yt, z0)?,
                    p(xl, yt, z1)?,
                    p(xl, yb, z1)?,
                    p(xl, yb, z0)?,
                ],
                body_side,
            ));
        } else if xr < 0.0 {
            faces.push((
                vec![
                    p(xr, yt, z0)?,
                    p(xr, yt, z1)?,
                    p(xr, yb, z1)?,
                    p(xr, yb, z0)?,
                ],
                body_side,
            ));
        }
        faces.push((
            vec![
                p(xl, yt, z0)?,
                p(xr, yt, z0)?,
                p(xr, yb, z0)?,
                p(xl, yb, z0)?,
            ],
            Scalar::new(mb, mg, mr, 0.0),
        ));
        Ok(faces)
    }

    /// A noise-free frame of the car at `pose` (anti-aliased by 4x4 supersampling).
    pub fn render_clean(&self, pose: &CarPose) -> Result<Mat> {
        let mut frame = self.background.try_clone()?;
        let faces = self.faces(pose)?;
        let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
        for (poly, _) in &faces {
            for &(x, y) in poly {
                x0 = x0.min(x);
                y0 = y0.min(y);
                x1 = x1.max(x);
                y1 = y1.max(y);
            }
        }
        let (w, h) = (frame.cols(), frame.rows());
        let px0 = (x0.floor() as i64 - 2).clamp(0, i64::from(w)) as i32;
        let py0 = (y0.floor() as i64 - 2).clamp(0, i64::from(h)) as i32;
        let px1 = (x1.ceil() as i64 + 3).clamp(0, i64::from(w)) as i32;
        let py1 = (y1.ceil() as i64 + 3).clamp(0, i64::from(h)) as i32;
        if px1 <= px0 || py1 <= py0 {
            return Ok(frame); // the car is out of view
        }
        let rect = Rect::new(px0, py0, px1 - px0, py1 - py0);
        let patch = Mat::roi(&frame, rect)?.try_clone()?;
        let mut big = Mat::default();
        imgproc::resize(
            &patch,
            &mut big,
            Size::new(rect.width * SUPERSAMPLE, rect.height * SUPERSAMPLE),
            0.0,
            0.0,
            imgproc::INTER_NEAREST,
        )?;
        let s = f64::from(SUPERSAMPLE);
        let k = f64::from(1 << SHIFT);
        for (poly, colour) in &faces[..faces.len() - 1] {
            let pts: Vector<Point> = poly
                .iter()
                .map(|&(x, y)| {
                    // Original pixel i covers [i-0.5, i+0.5]; sub-pixel j covers
                    // [x0-0.5 + j/s, x0-0.5 + (j+1)/s], centred at j.
                    let bx = ((x - f64::from(px0) + 0.5) * s - 0.5) * k;
                    let by = ((y - f64::from(py0) + 0.5) * s - 0.5) * k;
                    Point::new(
                        bx.round().clamp(-1e9, 1e9) as i32,
                        by.round().clamp(-1e9, 1e9) as i32,
                    )
                })
                .collect();
            let polys = Vector::<Vector<Point>>::from_iter([pts]);
            imgproc::fill_poly(
                &mut big,
                &polys,
                *colour,
                imgproc::LINE_8,
                SHIFT,
                Point::new(0, 0),
            )?;
        }
        let mut small = Mat::default();
        imgproc::resize(
            &big,
            &mut small,
            Size::new(rect.width, rect.height),
            0.0,
            0.0,
            imgproc::INTER_AREA,
        )?;
        let mut dst = Mat::roi_mut(&mut frame, rect)?;
        small.copy_to(&mut dst)?;
        drop(dst);
        // The front face is an axis-aligned rectangle (the camera looks
        // along +Z): blend it with its exact per-pixel area coverage, so its
        // width in the image is exact to the sub-pixel.
        if let Some((front, colour)) = faces.last() {
            let (u0, u1) = (front[0].0, front[1].0);
            let (v0, v1) = (front[0].1, front[2].1);
            blend_rect(&mut frame, (u0, u1), (v0, v1), colour)?;
        }
        Ok(frame)
    }

    /// A frame of the car at `pose` with sensor noise; the noise sequence
    /// advances with each call (deterministic for a given seed and call order).
    pub fn render(&mut self, pose: &CarPose) -> Result<Mat> {
        let clean = self.render_clean(pose)?;
        if self.cfg.noise_sigma <= 0.0 {
            return Ok(clean);
        }
        self.noise = Mat::new_rows_cols_with_default(
            clean.rows(),
            clean.cols(),
            core::CV_16SC3,
            Scalar::all(0.0),
        )?;
        self.rng.fill(
            &mut self.noise,
            core::RNG_NORMAL,
            &Scalar::all(0.0),
            &Scalar::all(self.cfg.noise_sigma),
            false,
        )?;
        let mut out = Mat::default();
        core::add(
            &clean,
            &self.noise,
            &mut out,
            &core::no_array(),
            core::CV_8UC3,
        )?;
        Ok(out)
    }
}

/// Overlap of pixel `i` (covering `[i-0.5, i+0.5]`) with `[a, b]`.
fn coverage(i: i32, a: f64, b: f64) -> f64 {
    let (p0, p1) = (f64::from(i) - 0.5, f64::from(i) + 0.5);
    (p1.min(b) - p0.max(a)).clamp(0.0, 1.0)
}

/// Paint the rectangle `[u0, u1] x [v0, v1]` (continuous image
/// coordinates) in `colour`, blending edge pixels by their covered area.
fn blend_rect(
    frame: &mut Mat,
    (u0, u1): (f64, f64),
    (v0, v1): (f64, f64),
    colour: &Scalar,
) -> Result<()> {
    let (w, h) = (frame.cols(), frame.rows());
    let x0 = ((u0 - 0.5).floor() as i64).clamp(0, i64::from(w)) as i32;
    let x1 = ((u1 + 1.5).ceil() as i64).clamp(0, i64::from(w)) as i32;
    let y0 = ((v0 - 0.5).floor() as i64).clamp(0, i64::from(h)) as i32;
    let y1 = ((v1 + 1.5).ceil() as i64).clamp(0, i64::from(h)) as i32;
    let step = frame.mat_step().first().copied().unwrap_or(0);
    let data = frame.data_bytes_mut()?;
    let c = [colour[0], colour[1], colour[2]];
    for y in y0..y1 {
        let cy = coverage(y, v0, v1);
        if cy <= 0.0 {
            continue;
        }
        for x in x0..x1 {
            let a = cy * coverage(x, u0, u1);
            if a <= 0.0 {
                continue;
            }
            let o = y as usize * step + x as usize * 3;
            for k in 0..3 {
                let v = f64::from(data[o + k]) * (1.0 - a) + c[k] * a;
                data[o + k] = v.round().clamp(0.0, 255.0) as u8;
            }
        }
    }
    Ok(())
}

/// Container and codec a [`VideoSink`] ended up writing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum VideoFormat {
    /// MPEG-4 part 2 (`mp4v`) in an `.mp4` file.
    Mp4v,
    /// Motion JPEG (`MJPG`) in an `.avi` file (fallback).
    MjpgAvi,
}

/// Writes frames to a video file.
pub struct VideoSink {
    writer: videoio::VideoWriter,
    path: PathBuf,
    format: VideoFormat,
    size: Size,
    frames: u64,
}

impl VideoSink {
    /// Open `path` (its extension is replaced) for `width`x`height` frames at
    /// `fps`: `.mp4` with `mp4v` when this OpenCV build can write it, else
    /// `.avi` with `MJPG`. [`VideoSink::format`] and [`VideoSink::path`] say which.
    pub fn create(path: impl AsRef<Path>, width: u32, height: u32, fps: f64) -> Result<Self> {
        if !(fps.is_finite() && fps > 0.0) {
            bail!("video fps {fps} must be positive");
        }
        let size = Size::new(
            i32::try_from(width).context("width")?,
            i32::try_from(height).context("height")?,
        );
        let mut errors = Vec::new();
        for (ext, cc, format) in [
            ("mp4", ['m', 'p', '4', 'v'], VideoFormat::Mp4v),
            ("avi", ['M', 'J', 'P', 'G'], VideoFormat::MjpgAvi),
        ] {
            let p = path.as_ref().with_extension(ext);
            let s = p
                .to_str()
                .with_context(|| format!("video path {} is not UTF-8", p.display()))?;
            let fourcc = videoio::VideoWriter::fourcc(cc[0], cc[1], cc[2], cc[3])?;
            match videoio::VideoWriter::new(s, fourcc, fps, size, true) {
                Ok(w) if w.is_opened().unwrap_or(false) => {
                    return Ok(VideoSink {
                        writer: w,
                        path: p,
                        format,
                        size,
                        frames: 0,
                    })
                }
                Ok(_) => errors.push(format!("{ext}: writer did not open")),
                Err(e) => errors.push(format!("{ext}: {e}")),
            }
        }
        bail!(
            "no video format could be written at {}: {}",
            path.as_ref().display(),
            errors.join("; ")
        )
    }

    /// Append a frame (must have the size given at creation, 8-bit BGR).
    pub fn write(&mut self, frame: &Mat) -> Result<()> {
        if frame.size()? != self.size || frame.typ() != core::CV_8UC3 {
            bail!(
                "video frame must be {}x{} 8-bit BGR, got {}x{} type {}",
                self.size.width,
                self.size.height,
                frame.cols(),
                frame.rows(),
                frame.typ()
            );
        }
        self.writer.write(frame)?;
        self.frames += 1;
        Ok(())
    }

    /// Finish the file.
    pub fn finish(mut self) -> Result<PathBuf> {
        self.writer.release()?;
        Ok(self.path)
    }

    /// The file being written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The format chosen.
    pub fn format(&self) -> VideoFormat {
        self.format
    }

    /// Frames written so far.
    pub fn frames(&self) -> u64 {
        self.frames
    }
}
