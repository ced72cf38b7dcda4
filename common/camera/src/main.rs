//! `crossing-camera`: one robot's camera pipeline as a process of its own.
//!
//! JPEG frames from Zenoh go through the detector and triangle similarity; each processed frame becomes a
//! `DistanceEstimate` on the robot's camera estimate key — the same key a
//! recorded or simulated camera uses: a car at its distance, or, for a frame
//! without a detection, a clear road up to the camera's clear range
//! ([`CameraSettings::clear_range`]). A frame that failed is neither.
//!
//! * `--robot wheelchair`: frames on `<p>/wheelchair/camera/frame`,
//!   estimates on `<p>/wheelchair/camera/estimate` (to the wheelchair's
//!   decider, which runs the per-source estimator);
//! * `--robot drone`: frames on `<p>/drone/camera/frame`, estimates on
//!   `<p>/drone/camera/estimate` (to the drone agent, which adds speed and
//!   acceleration).
//!
//! A few frames a second also go out as previews for observers, each with
//! its detection's box, on `<p>/<robot>/camera/preview` (`[preview]
//! rate_hz`, [`preview`]).
//!
//! Keeping OpenCV here means a hang or crash in image decoding cannot stop
//! a decision, and the deciding processes start in milliseconds. The node
//! decodes with libjpeg-turbo and links only OpenCV's core, image
//! processing and DNN modules, so it carries none of the image codecs' and
//! video I/O's dependencies; a video, an image directory or a local device
//! reaches it as frames on Zenoh from `sim-bridge frames`, and
//! `sim-bridge calibrate` fits the focal length.

mod live;
mod message;
mod preview;

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use anyhow::{anyhow, bail, Context, Result};
use clap::{Parser, Subcommand, ValueEnum};
use crossing_core::units::Meters;
use crossing_core::Source;
use crossing_net::process::{declare_status, write_json_atomic, Lifetime, Wake};
use crossing_net::session::{process_epoch, wall_now, NetArgs};
use crossing_record::record::write_line;
use crossing_vision::camera::{
    CameraObservation, CameraSettings, CameraSpec, CameraStats, CameraStatus,
};
use crossing_wire::wire::{self, DistanceEstimate};
use serde::{Deserialize, Serialize};
use zenoh::qos::{CongestionControl, Priority};
use zenoh::Wait;

#[derive(Parser)]
#[command(version, about = "A robot's camera: frames in, distance estimates out")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run the camera node.
    Run(RunArgs),
}

/// Which robot's camera this is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Robot {
    Wheelchair,
    Drone,
}

/// `crossing-camera run` options.
#[derive(Debug, clap::Args)]
struct RunArgs {
    #[command(flatten)]
    net: NetArgs,
    /// Whose camera: its frame and estimate keys.
    #[arg(long, value_enum)]
    robot: Robot,
    /// Frames from `zenoh`, the robot's frame key: the default and the
    /// node's only source (`sim-bridge frames` publishes a `video:PATH`,
    /// `images:DIR` or `device:N` there).
    #[arg(long, value_name = "SPEC")]
    camera: Option<CameraSpec>,
    /// Settings file (TOML) with a `[vision]` table (detector, focal length...).
    #[arg(short, long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Write status.json (frames, detections, timings) here every second.
    #[arg(long, value_name = "DIR")]
    record: Option<PathBuf>,
    /// Stop after this many seconds (default: until SIGINT/SIGTERM or the
    /// end of a file source).
    #[arg(long)]
    duration: Option<f64>,
    /// Status key id (default: `<robot>-camera`).
    #[arg(long)]
    id: Option<String>,
    /// Append every published estimate to FILE as a JSON line (with its frame index).
    #[arg(long, value_name = "FILE")]
    dump: Option<PathBuf>,
}

/// The node's status: the pipeline's counters and what was published.
#[derive(Debug, Clone, Serialize)]
struct Status {
    id: String,
    camera: CameraStatus,
    /// Estimates published (cars and clear observations).
    published: u64,
    /// Of those, clear observations.
    clear_published: u64,
    /// Previews published.
    previews_published: u64,
    publish_errors: u64,
    /// The distance a clear observation reports (m).
    clear_range_m: f64,
}

/// One line of `--dump`: the published estimate and its frame index.
#[derive(Serialize)]
struct DumpLine<'a> {
    frame: u64,
    #[serde(flatten)]
    estimate: &'a DistanceEstimate,
}

/// Where estimates and previews go (put by the detector thread alone), and
/// what happened to them.
struct Out {
    publisher: zenoh::pubsub::Publisher<'static>,
    preview_publisher: zenoh::pubsub::Publisher<'static>,
    /// Never locked across a put: the status queryable, on a Zenoh thread,
    /// never waits for one.
    sent: Mutex<Sent>,
}

/// The counters and the dump behind [`Out`].
struct Sent {
    dump: Option<std::io::BufWriter<std::fs::File>>,
    published: u64,
    clear_published: u64,
    previews_published: u64,
    publish_errors: u64,
}

/// The camera node's settings file.
///
/// ```toml
/// [vision]
/// camera = "zenoh"
/// [vision.detector]
/// kind = "marker"
/// [vision.distance]
/// focal_px = 1400.0   # real RoboMaster cameras; default: sim-bridge's renderer
/// [preview]
/// rate_hz = 2.0       # frames a second sent to observers with their boxes
/// ```
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CameraConfig {
    /// Camera pipeline settings.
    pub vision: CameraSettings,
    /// Previews for observers.
    pub preview: preview::PreviewSettings,
}

impl CameraConfig {
    /// Reads a settings file; `None` gives the defaults.
    pub fn load(path: Option<&Path>) -> Result<Self> {
        let Some(p) = path else {
            return Ok(CameraConfig::default());
        };
        let text = std::fs::read_to_string(p)
            .with_context(|| format!("reading settings file {}", p.display()))?;
        let c: CameraConfig =
            toml::from_str(&text).with_context(|| format!("in settings file {}", p.display()))?;
        c.vision
            .validate()
            .and_then(|()| c.preview.validate())
            .with_context(|| format!("in settings file {}", p.display()))?;
        Ok(c)
    }
}

fn main() -> Result<()> {
    crossing_net::init_logging();
    match Cli::parse().command {
        Command::Run(a) => crossing_net::process::runtime()?.block_on(run(a)),
    }
}

/// Where a frame's estimate goes: the camera and its clear range.
#[derive(Debug, Clone, Copy)]
struct Publishing {
    source: Source,
    epoch: u64,
    clear_range: Meters,
}

/// Publishes one frame's estimate (counted in `out`), its preview when the
/// frame was picked for one, and appends the estimate to the dump; a dump
/// that cannot be written is stopped, the publishing goes on.
fn publish_estimate(
    out: &Out,
    previews: &Mutex<preview::Previews>,
    p: Publishing,
    obs: &CameraObservation,
) {
    let msg = message::estimate_message(obs, p.source, p.epoch, wall_now().0, p.clear_range);
    let clear = matches!(obs, CameraObservation::Clear(_));
    let preview = lock(previews).take(obs, p.source, msg.distance);
    let preview_sent = preview.map(|pv| out.preview_publisher.put(wire::encode(&pv)).wait());
    let sent = out.publisher.put(wire::encode(&msg)).wait();
    let o = &mut *lock(&out.sent);
    match preview_sent {
        Some(Ok(())) => o.previews_published += 1,
        Some(Err(err)) => {
            o.publish_errors += 1;
            tracing::warn!("publishing a camera preview failed: {err}");
        }
        None => {}
    }
    match sent {
        Ok(()) => {
            o.published += 1;
            o.clear_published += u64::from(clear);
        }
        Err(err) => {
            o.publish_errors += 1;
            tracing::warn!("publishing a camera estimate failed: {err}");
        }
    }
    if let Some(w) = &mut o.dump {
        let line = DumpLine {
            frame: obs.estimate().frame_index,
            estimate: &msg,
        };
        if write_line(w, &line).is_err() {
            tracing::error!("writing the estimate dump failed; dump stopped");
            o.dump = None;
        }
    }
}

/// The node reads frames from Zenoh only: a file or a device is published
/// there by `sim-bridge frames`, and the error says so.
fn zenoh_only(spec: Option<&CameraSpec>, robot: Robot) -> Result<()> {
    let Some(spec) = spec.filter(|s| **s != CameraSpec::Zenoh) else {
        return Ok(());
    };
    let robot = robot.to_possible_value().map(|v| v.get_name().to_owned());
    bail!(
        "camera `{spec}`: the camera node reads its frames from Zenoh; publish them there with \
         `sim-bridge frames --robot {} --camera {spec}` beside it and run this node with \
         `--camera zenoh`",
        robot.unwrap_or_default()
    )
}

fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}

async fn run(args: RunArgs) -> Result<()> {
    let cfg = CameraConfig::load(args.config.as_deref())?;
    let spec = cfg.vision.spec(args.camera.as_ref())?;
    zenoh_only(spec.as_ref(), args.robot)?;
    let keys = args.net.keys();
    let (source, frame_key, estimate_key, preview_key, name) = match args.robot {
        Robot::Wheelchair => (
            Source::WheelchairCamera,
            keys.wheelchair_camera_frame(),
            keys.wheelchair_camera_estimate(),
            keys.wheelchair_camera_preview(),
            "wheelchair-camera",
        ),
        Robot::Drone => (
            Source::DroneCamera,
            keys.drone_camera_frame(),
            keys.drone_camera_input(),
            keys.drone_camera_preview(),
            "drone-camera",
        ),
    };
    let id = args.id.clone().unwrap_or_else(|| name.to_owned());
    let session = args.net.open().await?;
    let publisher = session
        .declare_publisher(estimate_key.clone())
        .congestion_control(CongestionControl::Drop)
        .priority(Priority::RealTime)
        .express(true)
        .await
        .map_err(|e| anyhow!("declaring the estimate publisher on {estimate_key}: {e}"))?;
    let preview_publisher = session
        .declare_publisher(preview_key.clone())
        .congestion_control(CongestionControl::Drop)
        .priority(Priority::DataLow)
        .await
        .map_err(|e| anyhow!("declaring the preview publisher on {preview_key}: {e}"))?;
    let dump = match &args.dump {
        Some(p) => Some(std::io::BufWriter::new(
            std::fs::File::create(p).with_context(|| format!("creating {}", p.display()))?,
        )),
        None => None,
    };
    let out = Arc::new(Out {
        publisher,
        preview_publisher,
        sent: Mutex::new(Sent {
            dump,
            published: 0,
            clear_published: 0,
            previews_published: 0,
            publish_errors: 0,
        }),
    });
    let previews = Arc::new(Mutex::new(preview::Previews::new(cfg.preview)));
    let stats = Arc::new(Mutex::new(CameraStats::default()));
    let publishing = Publishing {
        source,
        epoch: process_epoch(),
        clear_range: cfg.vision.clear_range(source),
    };
    let st = stats.clone();
    let o = out.clone();
    let (picked, judged) = (previews.clone(), previews);
    let _camera = live::start_camera(
        &session,
        live::CameraFeed {
            frame_key,
            source,
            thread_name: name,
        },
        &cfg.vision,
        move |f| f(&mut lock(&st)),
        move |frame| lock(&picked).offer(frame.time_ns, frame.jpeg),
        move |obs| publish_estimate(&o, &judged, publishing, &obs),
    )
    .await?;
    let status = {
        let (stats, out, id) = (stats.clone(), out.clone(), id.clone());
        move || {
            let o = lock(&out.sent);
            Status {
                id: id.clone(),
                camera: lock(&stats).status(),
                published: o.published,
                clear_published: o.clear_published,
                previews_published: o.previews_published,
                publish_errors: o.publish_errors,
                clear_range_m: publishing.clear_range.0,
            }
        }
    };
    let _status = declare_status(&session, keys.status(&id), status.clone()).await?;
    tracing::info!(prefix = %args.net.prefix, robot = ?args.robot,
        clear_range_m = publishing.clear_range.0, "camera node up");
    let write_status = || {
        if let Some(dir) = &args.record {
            write_json_atomic(&dir.join("status.json"), &status());
        }
    };
    let mut lifetime = Lifetime::new(args.duration)?;
    while lifetime.wait(Duration::from_secs(1)).await == Wake::Timer {
        write_status();
    }
    write_status();
    let _ = session.close().await;
    Ok(())
}
