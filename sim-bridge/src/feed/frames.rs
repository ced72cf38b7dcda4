//! `sim-bridge frames`: a video, a directory of images or a camera device as
//! JPEG `FrameMsg`s on a robot's frame key — the driver of a camera that is
//! not on Zenoh, so that the camera node reads every camera the same way.
//!
//! Files play at their own frame rate, stamped from the first frame's
//! instant; a device's frames are stamped when they are read. A frame that
//! cannot be read is counted and skipped; after
//! [`MAX_CONSECUTIVE_ERRORS`] in a row the source is broken and the
//! command fails. Prints `frames_start` and `frames_end` as JSON lines.

use std::time::Duration;

use anyhow::{anyhow, bail, Context, Result};
use crossing_core::{Source, TimeNs};
use crossing_net::session::{wall_now, NetArgs};
use crossing_vision::camera::CameraSpec;
use crossing_vision::frame_source::encode_jpeg_quality;
use crossing_vision::{FrameResult, FrameSource};
use crossing_wire::wire::{self, FrameMsg};
use zenoh::qos::{CongestionControl, Priority};
use zenoh::Wait;

use super::render::CameraName;

/// Consecutive unreadable frames after which a file or device is broken.
pub const MAX_CONSECUTIVE_ERRORS: u32 = 50;

/// `sim-bridge frames` options.
#[derive(Debug, clap::Args)]
pub struct FramesArgs {
    #[command(flatten)]
    pub net: NetArgs,
    /// Whose camera: the frame key the frames go to.
    #[arg(long, value_enum)]
    pub robot: CameraName,
    /// `video:PATH`, `images:DIR` or `device:N` (N an index or a path).
    #[arg(long, value_name = "SPEC")]
    pub camera: CameraSpec,
    /// Frame rate of an image directory, and of a video that does not say.
    #[arg(long, default_value_t = 30.0)]
    pub fps: f64,
    /// JPEG quality of the published frames.
    #[arg(long, default_value_t = 90, value_parser = clap::value_parser!(i32).range(1..=100))]
    pub quality: i32,
    /// Time between the session's opening and a file's first frame (ms),
    /// for the subscribers to be found.
    #[arg(long, default_value_t = 500)]
    pub lead_ms: u64,
}

/// What a run published, for `frames_end`.
#[derive(Debug, Default, Clone, Copy, serde::Serialize)]
struct Counts {
    sent: u64,
    errors: u64,
    stalls: u64,
    late: u64,
}

/// Runs `sim-bridge frames`.
pub async fn run(a: FramesArgs) -> Result<()> {
    if a.camera == CameraSpec::Zenoh {
        bail!("`--camera zenoh` is where frames go, not where they come from: give video:PATH, images:DIR or device:N");
    }
    if !(a.fps.is_finite() && a.fps > 0.0) {
        bail!(
            "--fps must be a positive number of frames a second, not {}",
            a.fps
        );
    }
    let (source, key) = match a.robot {
        CameraName::Drone => (Source::DroneCamera, a.net.keys().drone_camera_frame()),
        CameraName::Wheelchair => (
            Source::WheelchairCamera,
            a.net.keys().wheelchair_camera_frame(),
        ),
    };
    let start = TimeNs(wall_now().0 + a.lead_ms as i64 * 1_000_000);
    let frames = a.camera.open_source(a.fps, start)?;
    let session = a.net.open().await?;
    let publisher = session
        .declare_publisher(key.clone())
        .congestion_control(CongestionControl::Block)
        .priority(Priority::DataHigh)
        .await
        .map_err(|e| anyhow!("declaring the frame publisher on {key}: {e}"))?;
    crate::event(serde_json::json!({
        "event": "frames_start",
        "camera": frames.describe(),
        "key": key,
    }));
    let pace = a.camera.is_file();
    let quality = a.quality;
    let counts = tokio::task::spawn_blocking(move || {
        play(frames, pace, |f| publish(&publisher, source, quality, f))
    })
    .await
    .context("the frame loop panicked")?;
    let (c, failed) = match counts {
        Ok(c) => (c, None),
        Err((c, e)) => (c, Some(e)),
    };
    crate::event(serde_json::json!({ "event": "frames_end", "counts": c }));
    let _ = session.close().await;
    match failed {
        None => Ok(()),
        Some(e) => Err(e.context(format!("after {} frames sent", c.sent))),
    }
}

/// Reads `frames` to their end, each frame (at its capture time, with
/// `pace`) to `out`; the counts, and the error that stopped a broken
/// source with the counts so far.
fn play(
    mut frames: Box<dyn FrameSource>,
    pace: bool,
    mut out: impl FnMut(&crossing_vision::Frame) -> Result<bool>,
) -> std::result::Result<Counts, (Counts, anyhow::Error)> {
    let mut c = Counts::default();
    let mut in_a_row = 0u32;
    loop {
        match frames.next_frame() {
            Ok(FrameResult::End) => return Ok(c),
            Ok(FrameResult::Stalled { .. }) => c.stalls += 1,
            Ok(FrameResult::Frame(f)) => {
                in_a_row = 0;
                if pace {
                    c.late += u64::from(wait_until(f.capture_time));
                }
                match out(&f) {
                    Ok(true) => c.sent += 1,
                    Ok(false) => c.errors += 1,
                    Err(e) => return Err((c, e)),
                }
                frames.recycle(f.image);
            }
            Err(e) => {
                c.errors += 1;
                in_a_row += 1;
                tracing::warn!("frame unreadable: {e:#}");
                if in_a_row >= MAX_CONSECUTIVE_ERRORS {
                    return Err((
                        c,
                        e.context(format!("{in_a_row} frames in a row unreadable")),
                    ));
                }
            }
        }
    }
}

/// Sleeps until `t` on the wall clock; whether `t` was more than a frame
/// period (at 30 frames/s) behind already.
fn wait_until(t: TimeNs) -> bool {
    let wait = t.0 - wall_now().0;
    if wait > 0 {
        std::thread::sleep(Duration::from_nanos(wait as u64));
    }
    -wait > 1_000_000_000 / 30
}

/// Encodes `f` and puts it on the frame key; `false` when the image does
/// not encode (logged here, counted as an error by the caller).
fn publish(
    publisher: &zenoh::pubsub::Publisher<'_>,
    source: Source,
    quality: i32,
    f: &crossing_vision::Frame,
) -> Result<bool> {
    let jpeg = match encode_jpeg_quality(&f.image, quality) {
        Ok(j) => j,
        Err(e) => {
            tracing::warn!("frame {} not encoded: {e:#}", f.index);
            return Ok(false);
        }
    };
    let msg = FrameMsg {
        source,
        seq: f.index,
        time_ns: f.capture_time.0,
        jpeg,
    };
    publisher
        .put(wire::encode(&msg))
        .wait()
        .map_err(|e| anyhow!("publishing a frame: {e}"))?;
    Ok(true)
}
