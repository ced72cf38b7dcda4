//! Where frames come from: a camera device, a video file, a directory of
//! images, or JPEG payloads received in memory (the form frames travel in
//! over Zenoh), all behind the one [`FrameSource`] trait.
//!
//! Every frame carries its capture timestamp ([`TimeNs`]): the wall clock at
//! the read for a camera, `start + index / fps` for files, and whatever the
//! sender stamped for in-memory frames. A source that has nothing to give
//! says so ([`FrameResult::End`] or [`FrameResult::Stalled`]) instead of
//! spinning. This file does not detect or measure anything.

use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use anyhow::{bail, Context, Result};
use opencv::core::{Mat, Vector};
use opencv::prelude::*;
use opencv::{imgcodecs, videoio};
use serde::{Deserialize, Serialize};

use crossing_core::units::TimeNs;

use crate::jpeg_decode::{decode_jpeg_into, JpegDecoder, Reduction};

/// One decoded frame and when it was captured.
#[derive(Debug)]
pub struct Frame {
    /// The image, 8-bit BGR.
    pub image: Mat,
    /// Capture time on the shared clock (or since the start of a recording).
    pub capture_time: TimeNs,
    /// Position of the frame in its source, from 0.
    pub index: u64,
    /// Time spent reading and decoding this frame.
    pub decode: Duration,
    /// How much smaller than the captured frame `image` was decoded: box
    /// coordinates found in it are multiplied by its factor.
    pub reduction: Reduction,
}

/// What asking a source for a frame gave.
#[derive(Debug)]
pub enum FrameResult {
    /// A new frame.
    Frame(Frame),
    /// The source is finished for good (end of file, sender gone).
    End,
    /// No frame arrived in time; the source may deliver later. The caller
    /// decides whether to ask again: the source never retries by itself.
    Stalled {
        /// How long this call waited before giving up.
        waited: Duration,
    },
}

/// A stream of frames.
pub trait FrameSource: Send {
    /// The next frame, or why there is none. Errors are for broken sources
    /// (an unreadable file in a directory, a camera that vanished).
    fn next_frame(&mut self) -> Result<FrameResult>;
    /// A short human-readable description, for logs.
    fn describe(&self) -> String;
    /// Gives back a processed frame's image, for a source that decodes
    /// into it again instead of allocating a new one (default: dropped).
    fn recycle(&mut self, image: Mat) {
        drop(image);
    }
}

fn wall_clock_now() -> TimeNs {
    let d = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .unwrap_or_default();
    TimeNs(i64::try_from(d.as_nanos()).unwrap_or(i64::MAX))
}

fn frame_time(start: TimeNs, index: u64, fps: f64) -> TimeNs {
    TimeNs(start.0 + (index as f64 * 1e9 / fps).round() as i64)
}

/// JPEG quality used by [`encode_jpeg`].
pub const DEFAULT_JPEG_QUALITY: i32 = 90;

/// Encode an 8-bit image as JPEG at [`DEFAULT_JPEG_QUALITY`].
pub fn encode_jpeg(image: &Mat) -> Result<Vec<u8>> {
    encode_jpeg_quality(image, DEFAULT_JPEG_QUALITY)
}

/// Encode an 8-bit image as JPEG at `quality` (1..=100).
pub fn encode_jpeg_quality(image: &Mat, quality: i32) -> Result<Vec<u8>> {
    if image.empty() {
        bail!("cannot JPEG-encode an empty image");
    }
    if !(1..=100).contains(&quality) {
        bail!("JPEG quality {quality} outside 1..=100");
    }
    let mut buf = Vector::<u8>::new();
    let params = Vector::<i32>::from_slice(&[imgcodecs::IMWRITE_JPEG_QUALITY, quality]);
    let ok = imgcodecs::imencode(".jpg", image, &mut buf, &params)
        .context("OpenCV failed to JPEG-encode the image")?;
    if !ok {
        bail!("OpenCV refused to JPEG-encode the image");
    }
    Ok(buf.to_vec())
}

/// A camera device read through V4L2 (or whatever backend OpenCV picks).
pub struct CameraSource {
    cap: videoio::VideoCapture,
    name: String,
    index: u64,
    backoff: Duration,
    stalled_last: bool,
}

impl CameraSource {
    /// Open device `/dev/video<index>`.
    pub fn open_index(index: i32) -> Result<Self> {
        let cap = videoio::VideoCapture::new(index, videoio::CAP_ANY)
            .with_context(|| format!("opening camera index {index}"))?;
        Self::from_capture(cap, format!("camera #{index}"))
    }

    /// Open a device by path (for example `/dev/video2`) or a GStreamer/URL string.
    pub fn open_path(path: &str) -> Result<Self> {
        let cap = videoio::VideoCapture::from_file(path, videoio::CAP_ANY)
            .with_context(|| format!("opening camera {path}"))?;
        Self::from_capture(cap, format!("camera {path}"))
    }

    fn from_capture(cap: videoio::VideoCapture, name: String) -> Result<Self> {
        if !cap.is_opened()? {
            bail!("{name} could not be opened (missing device or no permission?)");
        }
        Ok(CameraSource {
            cap,
            name,
            index: 0,
            backoff: Duration::from_millis(100),
            stalled_last: false,
        })
    }

    /// Ask the driver for a resolution and frame rate (best effort: drivers may ignore it).
    pub fn request_format(&mut self, width: u32, height: u32, fps: f64) -> Result<()> {
        self.cap
            .set(videoio::CAP_PROP_FRAME_WIDTH, f64::from(width))?;
        self.cap
            .set(videoio::CAP_PROP_FRAME_HEIGHT, f64::from(height))?;
        self.cap.set(videoio::CAP_PROP_FPS, fps)?;
        Ok(())
    }

    /// How long a call waits before retrying after the previous call stalled (default 100 ms).
    pub fn set_stall_backoff(&mut self, backoff: Duration) {
        self.backoff = backoff;
    }
}

impl FrameSource for CameraSource {
    fn next_frame(&mut self) -> Result<FrameResult> {
        let t0 = Instant::now();
        if self.stalled_last {
            std::thread::sleep(self.backoff);
        }
        let mut image = Mat::default();
        let ok = self.cap.read(&mut image).context("camera read")?;
        let capture_time = wall_clock_now();
        if !ok || image.empty() {
            self.stalled_last = true;
            return Ok(FrameResult::Stalled {
                waited: t0.elapsed(),
            });
        }
        self.stalled_last = false;
        let index = self.index;
        self.index += 1;
        Ok(FrameResult::Frame(Frame {
            image,
            capture_time,
            index,
            decode: t0.elapsed(),
            reduction: Reduction::Full,
        }))
    }

    fn describe(&self) -> String {
        self.name.clone()
    }
}

/// A video file (MP4, AVI, ...), frame times from the frame index and the file's fps.
pub struct VideoFileSource {
    cap: videoio::VideoCapture,
    path: PathBuf,
    fps: f64,
    start: TimeNs,
    index: u64,
}

impl VideoFileSource {
    /// Open `path`; frame `i` is stamped `start + i / fps`. The fps is the
    /// file's own, or `fallback_fps` when the container does not say.
    pub fn open(path: impl AsRef<Path>, start: TimeNs, fallback_fps: f64) -> Result<Self> {
        let path = path.as_ref().to_path_buf();
        if !path.is_file() {
            bail!("video file {} does not exist", path.display());
        }
        let s = path
            .to_str()
            .with_context(|| format!("video path {} is not UTF-8", path.display()))?;
        let cap = videoio::VideoCapture::from_file(s, videoio::CAP_ANY)
            .with_context(|| format!("opening video {}", path.display()))?;
        if !cap.is_opened()? {
            bail!(
                "video {} could not be opened (unsupported container or codec?)",
                path.display()
            );
        }
        let file_fps = cap.get(videoio::CAP_PROP_FPS).unwrap_or(0.0);
        let fps = if file_fps.is_finite() && file_fps > 0.0 {
            file_fps
        } else if fallback_fps.is_finite() && fallback_fps > 0.0 {
            fallback_fps
        } else {
            bail!(
                "video {} has no frame rate and the fallback {fallback_fps} is not positive",
                path.display()
            );
        };
        Ok(VideoFileSource {
            cap,
            path,
            fps,
            start,
            index: 0,
        })
    }

    /// Frame rate used for the timestamps.
    pub fn fps(&self) -> f64 {
        self.fps
    }
}

impl FrameSource for VideoFileSource {
    fn next_frame(&mut self) -> Result<FrameResult> {
        let t0 = Instant::now();
        let mut image = Mat::default();
        let ok = self
            .cap
            .read(&mut image)
            .with_context(|| format!("reading {}", self.path.display()))?;
        if !ok || image.empty() {
            return Ok(FrameResult::End);
        }
        let index = self.index;
        self.index += 1;
        Ok(FrameResult::Frame(Frame {
            image,
            capture_time: frame_time(self.start, index, self.fps),
            index,
            decode: t0.elapsed(),
            reduction: Reduction::Full,
        }))
    }

    fn describe(&self) -> String {
        format!("video {} @ {:.2} fps", self.path.display(), self.fps)
    }
}

/// The image files of a directory (jpg, jpeg, png, bmp), in file-name order.
pub struct ImageDirSource {
    files: VecDeque<PathBuf>,
    dir: PathBuf,
    fps: f64,
    start: TimeNs,
    index: u64,
}

impl ImageDirSource {
    /// List the images of `dir`; image `i` (in sorted order) is stamped `start + i / fps`.
    pub fn open(dir: impl AsRef<Path>, start: TimeNs, fps: f64) -> Result<Self> {
        let dir = dir.as_ref().to_path_buf();
        if !(fps.is_finite() && fps > 0.0) {
            bail!("image directory fps {fps} must be positive");
        }
        let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
            .with_context(|| format!("listing image directory {}", dir.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.is_file()
                    && p.extension()
                        .and_then(|e| e.to_str())
                        .map(|e| {
                            matches!(
                                e.to_ascii_lowercase().as_str(),
                                "jpg" | "jpeg" | "png" | "bmp"
                            )
                        })
                        .unwrap_or(false)
            })
            .collect();
        files.sort();
        Ok(ImageDirSource {
            files: files.into(),
            dir,
            fps,
            start,
            index: 0,
        })
    }

    /// Number of images not yet read.
    pub fn remaining(&self) -> usize {
        self.files.len()
    }
}

impl FrameSource for ImageDirSource {
    fn next_frame(&mut self) -> Result<FrameResult> {
        let t0 = Instant::now();
        let Some(path) = self.files.pop_front() else {
            return Ok(FrameResult::End);
        };
        let s = path
            .to_str()
            .with_context(|| format!("image path {} is not UTF-8", path.display()))?;
        let image = imgcodecs::imread(s, imgcodecs::IMREAD_COLOR)
            .with_context(|| format!("reading image {}", path.display()))?;
        if image.empty() {
            bail!("{} is not a readable image", path.display());
        }
        let index = self.index;
        self.index += 1;
        Ok(FrameResult::Frame(Frame {
            image,
            capture_time: frame_time(self.start, index, self.fps),
            index,
            decode: t0.elapsed(),
            reduction: Reduction::Full,
        }))
    }

    fn describe(&self) -> String {
        format!("images in {} @ {:.2} fps", self.dir.display(), self.fps)
    }
}

/// A JPEG-encoded frame and its capture time: the payload a camera agent
/// publishes and a remote consumer feeds to [`EncodedFrameSource`].
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct EncodedFrame {
    /// Capture time on the shared clock.
    pub capture_time: TimeNs,
    /// JPEG bytes.
    pub jpeg: Vec<u8>,
}

impl EncodedFrame {
    /// Encode `image` (see [`encode_jpeg`]) with its capture time.
    pub fn encode(image: &Mat, capture_time: TimeNs) -> Result<Self> {
        Ok(EncodedFrame {
            capture_time,
            jpeg: encode_jpeg(image)?,
        })
    }
}

/// The sending end of a bounded [`EncodedFrameSource`]: frames go in, the
/// buffers of decoded frames come back, so a live feed that fills
/// [`FrameFeed::buffer`]s allocates nothing per frame once it runs.
pub struct FrameFeed {
    frames: mpsc::SyncSender<EncodedFrame>,
    spent: mpsc::Receiver<Vec<u8>>,
}

impl FrameFeed {
    /// An empty buffer for the next frame's JPEG: a decoded frame's, or a
    /// new one while none has come back.
    pub fn buffer(&self) -> Vec<u8> {
        let mut b = self.spent.try_recv().unwrap_or_default();
        b.clear();
        b
    }

    /// Queues a frame; fails when the queue is full or the source is gone.
    pub fn try_send(&self, frame: EncodedFrame) -> Result<(), mpsc::TrySendError<EncodedFrame>> {
        self.frames.try_send(frame)
    }
}

/// Frames that arrive as [`EncodedFrame`]s, from a list or over a channel.
///
/// [`FrameResult::Stalled`] after `timeout` without a frame;
/// [`FrameResult::End`] once every sender is dropped and the queue is empty.
pub struct EncodedFrameSource {
    rx: mpsc::Receiver<EncodedFrame>,
    spent: Option<mpsc::SyncSender<Vec<u8>>>,
    timeout: Duration,
    index: u64,
    min_width: Option<u32>,
    max_reduction: Reduction,
    spare: Mat,
    decoder: Option<JpegDecoder>,
}

impl EncodedFrameSource {
    /// A source and the sender that feeds it (for example from a Zenoh subscriber callback).
    pub fn channel(timeout: Duration) -> (mpsc::Sender<EncodedFrame>, Self) {
        let (tx, rx) = mpsc::channel();
        (
            tx,
            EncodedFrameSource {
                rx,
                spent: None,
                timeout,
                index: 0,
                min_width: None,
                max_reduction: Reduction::Full,
                spare: Mat::default(),
                decoder: None,
            },
        )
    }

    /// A source fed through a bounded queue of `capacity` frames: the
    /// feed's `try_send` fails when the consumer lags, so a live feed drops
    /// (and can count) frames instead of queueing without limit; decoded
    /// frames' buffers go back to the feed to be filled again.
    pub fn bounded(capacity: usize, timeout: Duration) -> (FrameFeed, Self) {
        let (tx, rx) = mpsc::sync_channel(capacity);
        let (spent_tx, spent_rx) = mpsc::sync_channel(capacity + 2);
        (
            FrameFeed {
                frames: tx,
                spent: spent_rx,
            },
            EncodedFrameSource {
                rx,
                spent: Some(spent_tx),
                timeout,
                index: 0,
                min_width: None,
                max_reduction: Reduction::Full,
                spare: Mat::default(),
                decoder: None,
            },
        )
    }

    /// Decodes each frame at the largest [`Reduction`] that keeps it at
    /// least `min_width` pixels wide (the detector's working width), but
    /// never beyond `max` (for the camera node,
    /// [`crate::camera::CameraSettings::max_reduction`]: the smallest car
    /// it must find stays findable); `None` decodes every pixel.
    pub fn with_reduction(mut self, min_width: Option<u32>, max: Reduction) -> Self {
        self.min_width = min_width;
        self.max_reduction = max;
        self
    }

    /// Returns a frame's buffer to the feed, if it has one and room.
    fn give_back(&self, buffer: Vec<u8>) {
        if let Some(spent) = &self.spent {
            let _ = spent.try_send(buffer);
        }
    }

    /// A source that plays `frames` in order and then ends.
    pub fn from_frames(frames: impl IntoIterator<Item = EncodedFrame>) -> Self {
        let (tx, src) = Self::channel(Duration::ZERO);
        for f in frames {
            // The receiver is alive (we hold it), so send cannot fail.
            let _ = tx.send(f);
        }
        src
    }
}

impl FrameSource for EncodedFrameSource {
    fn next_frame(&mut self) -> Result<FrameResult> {
        let t0 = Instant::now();
        let ef = match self.rx.recv_timeout(self.timeout) {
            Ok(f) => f,
            Err(mpsc::RecvTimeoutError::Timeout) => {
                return Ok(FrameResult::Stalled {
                    waited: t0.elapsed(),
                })
            }
            Err(mpsc::RecvTimeoutError::Disconnected) => return Ok(FrameResult::End),
        };
        // Decoding time only: waiting for the frame to arrive is not decoding.
        let t0 = Instant::now();
        let reduction = match (self.min_width, crossing_wire::jpeg::check_jpeg(&ef.jpeg)) {
            (Some(w), Ok(size)) => Reduction::keeping_width(size.width, w).min(self.max_reduction),
            _ => Reduction::Full,
        };
        let decoder = match &mut self.decoder {
            Some(d) => d,
            None => self.decoder.insert(JpegDecoder::new()?),
        };
        let mut image = std::mem::take(&mut self.spare);
        let decoded = decode_jpeg_into(decoder, &ef.jpeg, reduction, &mut image);
        self.give_back(ef.jpeg);
        decoded.with_context(|| format!("in-memory frame {}", self.index))?;
        let index = self.index;
        self.index += 1;
        Ok(FrameResult::Frame(Frame {
            image,
            capture_time: ef.capture_time,
            index,
            decode: t0.elapsed(),
            reduction,
        }))
    }

    fn describe(&self) -> String {
        match self.min_width {
            Some(w) => format!("in-memory JPEG frames (decoded at least {w} px wide)"),
            None => "in-memory JPEG frames".to_string(),
        }
    }

    fn recycle(&mut self, image: Mat) {
        self.spare = image;
    }
}

/// A camera: a V4L2 index or a device path.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum CameraDevice {
    /// `/dev/video<N>`.
    Index(i32),
    /// A device path or backend string.
    Path(String),
}

/// Which frame source to open, as written in an agent's TOML
/// (`kind = "camera" | "video" | "images"`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum FrameSourceConfig {
    /// A live camera.
    Camera {
        /// Index or path.
        device: CameraDevice,
        /// Requested width, pixels.
        #[serde(default)]
        width: Option<u32>,
        /// Requested height, pixels.
        #[serde(default)]
        height: Option<u32>,
        /// Requested frame rate.
        #[serde(default)]
        fps: Option<f64>,
    },
    /// A video file.
    Video {
        /// Its path.
        path: PathBuf,
        /// Frame rate to assume when the file does not give one (default 30).
        #[serde(default)]
        fallback_fps: Option<f64>,
    },
    /// A directory of images.
    Images {
        /// The directory.
        dir: PathBuf,
        /// Frame rate for the timestamps (default 30).
        #[serde(default)]
        fps: Option<f64>,
    },
}

impl FrameSourceConfig {
    /// Open the source; file timestamps start at `start`.
    pub fn open(&self, start: TimeNs) -> Result<Box<dyn FrameSource>> {
        Ok(match self {
            FrameSourceConfig::Camera {
                device,
                width,
                height,
                fps,
            } => {
                let mut c = match device {
                    CameraDevice::Index(i) => CameraSource::open_index(*i)?,
                    CameraDevice::Path(p) => CameraSource::open_path(p)?,
                };
                if let (Some(w), Some(h)) = (width, height) {
                    c.request_format(*w, *h, fps.unwrap_or(30.0))?;
                }
                Box::new(c)
            }
            FrameSourceConfig::Video { path, fallback_fps } => Box::new(VideoFileSource::open(
                path,
                start,
                fallback_fps.unwrap_or(30.0),
            )?),
            FrameSourceConfig::Images { dir, fps } => {
                Box::new(ImageDirSource::open(dir, start, fps.unwrap_or(30.0))?)
            }
        })
    }
}
