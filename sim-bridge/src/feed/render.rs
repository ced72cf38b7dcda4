//! `sim-bridge render`: camera frames of the car along the tracker
//! trajectory of a recorded run (dataset CSV) or of a simulated scenario,
//! for the wheelchair and the drone cameras, made with `crossing_vision`'s
//! renderer; published in real time as `FrameMsg` (JPEG) on the frame keys,
//! or written as one MP4 per camera. And `sim-bridge robustness`: the
//! classical detector's detection rate and distance error under each
//! environmental filter and level.
//!
//! Frames are taken at a fixed rate (30/s by default) from the first to the
//! last tracker delivery, the distance linearly interpolated between
//! deliveries (no frame where two deliveries are more than 200 ms apart).
//! Capture stamps follow `replay`'s convention: recording time shifted by a
//! whole number of 10 ms ticks onto the wall clock, printed first as a
//! `replay_start` JSON line. `--base-ns` takes the shift from a running
//! `replay` instead, so frames and the replayed RSU share one clock.
//!
//! Not a camera simulator: no occlusion, no motion blur (see
//! `crossing_vision::render`), and the drone camera is modelled as a second
//! camera looking along the road with a lateral offset, not from the air.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use anyhow::{anyhow, bail, Context, Result};
use crossing_core::units::TICK_NS;
use crossing_core::{Meters, Source};
use crossing_data::dataset::{self, Run};
use crossing_data::replay_streams::{streams, StreamSource};
use crossing_data::scenario::{simulate, ScenarioConfig, ScenarioKind};
use crossing_net::session::{wall_now, NetArgs};
use crossing_vision::{
    encode_jpeg, robustness_markdown, robustness_table, CameraModel, CarPose, DetectorConfig,
    Filter, FilterKind, RenderConfig, Renderer, VideoSink,
};
use crossing_wire::wire::{self, FrameMsg};
use zenoh::qos::{CongestionControl, Priority};

/// Largest gap between tracker deliveries that is interpolated over.
const MAX_GAP_NS: i64 = 200_000_000;

/// Nearest distance rendered (closer frames are skipped and counted).
const MIN_DISTANCE_M: f64 = 0.2;

/// `sim-bridge render` options.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A recorded run (dataset CSV layout): render its tracker trajectory.
    #[arg(required_unless_present = "scenario", conflicts_with = "scenario")]
    pub input: Option<PathBuf>,
    /// Or a simulated scenario: passing, braking, accelerating, stop_and_go, far_start, two_cars.
    #[arg(long)]
    pub scenario: Option<ScenarioKind>,
    /// Seed of the simulated scenario.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Cameras to render (repeatable; default both).
    #[arg(long = "camera", value_name = "CAMERA", value_enum)]
    pub cameras: Vec<CameraName>,
    /// Render seed (textures, sensor noise) of the wheelchair camera.
    #[arg(long, default_value_t = 7)]
    pub wheelchair_seed: u64,
    /// Render seed of the drone camera.
    #[arg(long, default_value_t = 11)]
    pub drone_seed: u64,
    /// Sideways offset of the car seen by the drone camera (m).
    #[arg(long, default_value_t = 0.3)]
    pub drone_lateral_m: f64,
    /// Frames per second.
    #[arg(long, default_value_t = 30.0)]
    pub fps: f64,
    /// Frame width (pixels); the camera keeps its 120° field of view, so
    /// its focal length scales with the width (`W / 2 / tan 60°`).
    #[arg(long, default_value_t = 1280, value_parser = clap::value_parser!(u32).range(64..=4096))]
    pub width: u32,
    /// Frame height (pixels).
    #[arg(long, default_value_t = 720, value_parser = clap::value_parser!(u32).range(64..=4096))]
    pub height: u32,
    /// Per-pixel sensor noise (grey levels; default: the renderer's).
    #[arg(long)]
    pub noise_sigma: Option<f64>,
    /// Environmental filter, `KIND:LEVEL` (fog, rain, brightness, darkness; level 1..3) or `none`.
    #[arg(long, value_name = "KIND:LEVEL", value_parser = parse_filter)]
    pub filter: Option<Filter>,
    /// Write one video per camera into DIR (and `<camera>_truth.csv`: frame,distance_m).
    #[arg(long, value_name = "DIR")]
    pub mp4: Option<PathBuf>,
    /// Publish the frames on the frame keys in real time.
    #[arg(long)]
    pub publish: bool,
    #[command(flatten)]
    pub net: NetArgs,
    /// Wait this long before the first frame, so that the agents connect (ms).
    #[arg(long, default_value_t = 1000)]
    pub lead_ms: u64,
    /// Use this shift onto the wall clock (a `replay_start` line's `base_ns`)
    /// instead of computing one: frames then share a running replay's clock.
    #[arg(long)]
    pub base_ns: Option<i64>,
    /// Take the shift from FILE instead: once the frames ahead are rendered
    /// (`render_ready` line), wait (at most `--base-wait-s`) for FILE to hold
    /// a `replay_start` JSON line or a bare `base_ns`. Lets a test render
    /// first and start the agents and the replay afterwards.
    #[arg(long, value_name = "FILE", conflicts_with = "base_ns")]
    pub base_file: Option<PathBuf>,
    /// How long to wait for `--base-file` (s).
    #[arg(long, default_value_t = 120.0)]
    pub base_wait_s: f64,
    /// Frames rendered ahead of publication (memory: about 150 kB each).
    /// With a long `--lead-ms` (or a replay's long lead) and enough frames
    /// ahead, the whole run is rendered before the first frame is due, so
    /// rendering does not compete with the agents for the CPU.
    #[arg(long, default_value_t = 64, value_parser = clap::value_parser!(u64).range(1..=100_000))]
    pub ahead: u64,
}

/// `sim-bridge robustness` options.
#[derive(Debug, clap::Args)]
pub struct RobustnessArgs {
    /// Distances of the car (m), comma-separated.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "0.5,0.75,1,1.25,1.5,2,2.5,3,3.5,4,4.5,5"
    )]
    pub distances: Vec<f64>,
    /// Render seed.
    #[arg(long, default_value_t = 7)]
    pub seed: u64,
    /// Print JSON rows instead of the Markdown table.
    #[arg(long)]
    pub json: bool,
}

/// A camera `--camera` names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum CameraName {
    /// The wheelchair's camera.
    Wheelchair,
    /// The drone's camera.
    Drone,
}

/// Parses `fog:2` (or `none`).
pub(crate) fn parse_filter(s: &str) -> Result<Filter> {
    if s == "none" {
        return Ok(Filter::NONE);
    }
    let (k, l) = s
        .split_once(':')
        .ok_or_else(|| anyhow!("--filter `{s}`: expected KIND:LEVEL, e.g. fog:2"))?;
    let kind = match k {
        "fog" => FilterKind::Fog,
        "rain" => FilterKind::Rain,
        "brightness" => FilterKind::Brightness,
        "darkness" => FilterKind::Darkness,
        _ => bail!("--filter `{s}`: kind must be fog, rain, brightness or darkness"),
    };
    let level: u8 = l
        .parse()
        .map_err(|_| anyhow!("--filter `{s}`: level must be 1, 2 or 3"))?;
    Filter::new(kind, level).with_context(|| format!("--filter `{s}`"))
}

/// One camera to render.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Cam {
    pub(crate) source: Source,
    pub(crate) render: RenderConfig,
    pub(crate) lateral_m: f64,
}

/// Frame `index` of the plan: when (recording clock, ns) and how far.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PlannedFrame {
    pub(crate) t_ns: i64,
    pub(crate) distance: f64,
}

/// The frame times and distances along the tracker deliveries of `run`;
/// also how many frame slots were skipped (gaps, too close).
pub(crate) fn plan(run: &Run, fps: f64) -> Result<(Vec<PlannedFrame>, usize)> {
    if !(fps.is_finite() && fps > 0.0 && fps <= 240.0) {
        bail!("--fps must be in (0, 240], not {fps}");
    }
    let pts: Vec<(i64, f64)> = streams(run)
        .into_iter()
        .filter(|s| s.source == StreamSource::Tracker)
        .map(|s| (s.time.0, s.state.distance.0))
        .filter(|(_, d)| d.is_finite())
        .collect();
    let (Some(first), Some(last)) = (pts.first(), pts.last()) else {
        bail!("the run has no tracker samples: nothing to render");
    };
    let (t0, t1) = (first.0, last.0);
    let mut frames = Vec::new();
    let mut skipped = 0;
    let mut seg = 0usize;
    for k in 0u64.. {
        let t = t0 + (k as f64 * 1e9 / fps).round() as i64;
        if t > t1 {
            break;
        }
        while seg + 1 < pts.len() && pts[seg + 1].0 < t {
            seg += 1;
        }
        let (a, b) = (pts[seg], pts[(seg + 1).min(pts.len() - 1)]);
        let d = if b.0 <= a.0 || t <= a.0 {
            a.1
        } else {
            if b.0 - a.0 > MAX_GAP_NS {
                skipped += 1;
                continue;
            }
            a.1 + (b.1 - a.1) * (t - a.0) as f64 / (b.0 - a.0) as f64
        };
        if d < MIN_DISTANCE_M {
            skipped += 1;
            continue;
        }
        frames.push(PlannedFrame {
            t_ns: t,
            distance: d,
        });
    }
    Ok((frames, skipped))
}

fn cameras(a: &Args) -> Result<Vec<Cam>> {
    let names: Vec<CameraName> = if a.cameras.is_empty() {
        vec![CameraName::Wheelchair, CameraName::Drone]
    } else {
        a.cameras.clone()
    };
    let mut out = Vec::new();
    for n in names {
        let (source, seed, lateral_m) = match n {
            CameraName::Wheelchair => (Source::WheelchairCamera, a.wheelchair_seed, 0.0),
            CameraName::Drone => (Source::DroneCamera, a.drone_seed, a.drone_lateral_m),
        };
        if !lateral_m.is_finite() {
            bail!("--drone-lateral-m must be finite");
        }
        let mut render = RenderConfig {
            camera: CameraModel::from_hfov(a.width, a.height, 120.0, 0.5),
            seed,
            ..RenderConfig::default()
        };
        if let Some(s) = a.noise_sigma {
            render.noise_sigma = s;
        }
        if !out.iter().any(|c: &Cam| c.source == source) {
            out.push(Cam {
                source,
                render,
                lateral_m,
            });
        }
    }
    Ok(out)
}

/// Renders one frame of `cam` (with the filter).
pub(crate) fn frame(
    r: &mut Renderer,
    cam: &Cam,
    filter: Filter,
    k: usize,
    f: &PlannedFrame,
) -> Result<opencv::core::Mat> {
    let img = r.render(&CarPose {
        distance: Meters(f.distance),
        lateral_m: cam.lateral_m,
    })?;
    if filter == Filter::NONE {
        return Ok(img);
    }
    filter.apply(&img, cam.render.seed.wrapping_add(k as u64))
}

/// Runs `sim-bridge render`.
pub async fn run(a: Args) -> Result<()> {
    if a.mp4.is_none() && !a.publish {
        bail!("say what to do with the frames: --mp4 DIR and/or --publish");
    }
    let run = match (&a.input, a.scenario) {
        (Some(p), None) => dataset::load(p)?,
        (None, Some(kind)) => simulate(&ScenarioConfig::new(kind, a.seed)).run,
        _ => bail!("give a recorded run (CSV) or --scenario, not both"),
    };
    let filter = a.filter.unwrap_or(Filter::NONE);
    let cams = cameras(&a)?;
    let (frames, skipped) = plan(&run, a.fps)?;
    if frames.is_empty() {
        bail!("no frame to render ({skipped} slots skipped: gaps or car too close)");
    }
    tracing::info!(frames = frames.len(), skipped, cameras = cams.len(), filter = %filter.name(), "rendering");
    if let Some(dir) = &a.mp4 {
        write_videos(dir, &cams, filter, &frames, a.fps)?;
    }
    if a.publish {
        publish(&a, cams, filter, frames).await?;
    }
    Ok(())
}

fn write_videos(
    dir: &std::path::Path,
    cams: &[Cam],
    filter: Filter,
    frames: &[PlannedFrame],
    fps: f64,
) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let mut files = Vec::new();
    for cam in cams {
        let t0 = Instant::now();
        let mut r = Renderer::new(cam.render)?;
        let c = cam.render.camera;
        let mut sink = VideoSink::create(dir.join(cam.source.name()), c.width, c.height, fps)?;
        let mut truth = String::from("frame,distance_m\n");
        for (k, f) in frames.iter().enumerate() {
            sink.write(&frame(&mut r, cam, filter, k, f)?)?;
            truth.push_str(&format!("{k},{}\n", f.distance));
        }
        let n = sink.frames();
        let format = sink.format();
        let path = sink.finish()?;
        let tp = dir.join(format!("{}_truth.csv", cam.source.name()));
        std::fs::write(&tp, truth).with_context(|| format!("writing {}", tp.display()))?;
        tracing::info!(file = %path.display(), frames = n, ?format, secs = t0.elapsed().as_secs_f64(), "video written");
        files.push(serde_json::json!({
            "camera": cam.source.name(),
            "path": path,
            "truth": tp,
            "frames": n,
            "format": format!("{format:?}"),
        }));
    }
    crate::event(serde_json::json!({"event": "render_written", "files": files}));
    Ok(())
}

/// A rendered, encoded frame ready to publish.
struct Ready {
    t_ns: i64,
    idx: usize,
    msg: FrameMsg,
}

/// Renders and encodes every frame of every camera into `tx` (which holds
/// `ahead` of them), announcing `render_ready` once the queue is full; stops
/// at the first error (sent) or when the receiver is gone.
fn render_ahead(
    cams: &[Cam],
    filter: Filter,
    frames: &[PlannedFrame],
    ahead: usize,
    tx: &tokio::sync::mpsc::Sender<Result<Ready>>,
) {
    let t0 = Instant::now();
    let mut queued = 0usize;
    let total = frames.len() * cams.len();
    let mut rs = Vec::new();
    for cam in cams {
        match Renderer::new(cam.render) {
            Ok(r) => rs.push(r),
            Err(e) => {
                let _ = tx.blocking_send(Err(e));
                return;
            }
        }
    }
    for (k, f) in frames.iter().enumerate() {
        for (i, cam) in cams.iter().enumerate() {
            let item = frame(&mut rs[i], cam, filter, k, f)
                .and_then(|m| encode_jpeg(&m))
                .map(|jpeg| Ready {
                    t_ns: f.t_ns,
                    idx: i,
                    msg: FrameMsg {
                        source: cam.source,
                        seq: k as u64,
                        time_ns: 0,
                        jpeg,
                    },
                });
            let failed = item.is_err();
            if tx.blocking_send(item).is_err() || failed {
                return;
            }
            queued += 1;
            if queued == total.min(ahead) {
                crate::event(serde_json::json!({
                    "event": "render_ready",
                    "queued": queued,
                    "total": total,
                    "secs": t0.elapsed().as_secs_f64(),
                }));
            }
        }
    }
}

async fn publish(
    a: &Args,
    cams: Vec<Cam>,
    filter: Filter,
    frames: Vec<PlannedFrame>,
) -> Result<()> {
    let keys = a.net.keys();
    let session = a.net.open().await?;
    let mut pubs = Vec::new();
    for cam in &cams {
        let key = match cam.source {
            Source::DroneCamera => keys.drone_camera_frame(),
            _ => keys.wheelchair_camera_frame(),
        };
        pubs.push(
            session
                .declare_publisher(key.clone())
                .congestion_control(CongestionControl::Block)
                .priority(Priority::DataHigh)
                .await
                .map_err(|e| anyhow!("declaring publisher {key}: {e}"))?,
        );
    }
    // Rendering runs ahead on its own thread into a bounded queue (about
    // two seconds of frames), so long runs need no memory for all frames.
    let ahead = a.ahead as usize;
    let (tx, mut rx) = tokio::sync::mpsc::channel::<Result<Ready>>(ahead);
    let n_frames = frames.len();
    let producer = std::thread::Builder::new()
        .name("render".into())
        .spawn(move || render_ahead(&cams, filter, &frames, ahead, &tx))
        .context("starting the render thread")?;
    let t_first = frames_first(&mut rx).await?;
    let base = match (a.base_ns, &a.base_file) {
        (Some(b), _) => b,
        (None, Some(f)) => wait_base_file(f, a.base_wait_s).await?,
        (None, None) => {
            let start = wall_now().0 + a.lead_ms as i64 * 1_000_000;
            (start - t_first.t_ns).div_euclid(TICK_NS) * TICK_NS + TICK_NS
        }
    };
    crate::event(serde_json::json!({
        "event": "replay_start",
        "base_ns": base,
        "speed": 1.0,
        "first_sample_s": t_first.t_ns as f64 * 1e-9,
        "frames": n_frames,
        "cameras": pubs.len(),
    }));
    let (mut sent, mut late, mut worst_late_ms) = (0u64, 0u64, 0.0f64);
    let mut next = Some(Ok(t_first));
    while let Some(item) = next {
        let mut r = item?;
        let at = base + r.t_ns;
        let wait = at - wall_now().0;
        if wait > 0 {
            tokio::time::sleep(Duration::from_nanos(wait as u64)).await;
        } else if -wait > 1_000_000_000 / 30 {
            late += 1;
            worst_late_ms = worst_late_ms.max(-wait as f64 * 1e-6);
        }
        r.msg.time_ns = at;
        pubs[r.idx]
            .put(wire::encode(&r.msg))
            .await
            .map_err(|e| anyhow!("publishing a frame: {e}"))?;
        sent += 1;
        next = rx.recv().await;
    }
    let _ = producer.join();
    if late > 0 {
        tracing::warn!(
            late,
            worst_late_ms,
            "frames published more than a frame period late (rendering too slow)"
        );
    }
    crate::event(serde_json::json!({
        "event": "replay_end",
        "sent": sent,
        "late": late,
        "worst_late_ms": worst_late_ms,
        "end_ns": wall_now().0,
    }));
    let _ = session.close().await;
    Ok(())
}

/// Polls `file` (every 10 ms, at most `wait_s`) for a base: a JSON object
/// with `base_ns` or a bare integer.
async fn wait_base_file(file: &std::path::Path, wait_s: f64) -> Result<i64> {
    if !(wait_s.is_finite() && wait_s > 0.0) {
        bail!("--base-wait-s must be positive");
    }
    let t0 = Instant::now();
    loop {
        if let Ok(text) = std::fs::read_to_string(file) {
            let t = text.trim();
            if let Ok(b) = t.parse::<i64>() {
                return Ok(b);
            }
            if let Some(b) = serde_json::from_str::<serde_json::Value>(t)
                .ok()
                .and_then(|v| v["base_ns"].as_i64())
            {
                return Ok(b);
            }
        }
        if t0.elapsed().as_secs_f64() > wait_s {
            bail!(
                "no base in {} after {wait_s} s (expected a replay_start line or base_ns)",
                file.display()
            );
        }
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
}

async fn frames_first(rx: &mut tokio::sync::mpsc::Receiver<Result<Ready>>) -> Result<Ready> {
    match rx.recv().await {
        Some(r) => r,
        None => bail!("the renderer stopped before the first frame"),
    }
}

/// Runs `sim-bridge robustness`: the marker detector under every filter and level.
pub fn robustness(a: RobustnessArgs) -> Result<()> {
    if a.distances.is_empty()
        || a.distances
            .iter()
            .any(|d| !(d.is_finite() && *d >= MIN_DISTANCE_M))
    {
        bail!("--distances must be numbers of at least {MIN_DISTANCE_M} m");
    }
    let render = RenderConfig {
        seed: a.seed,
        ..RenderConfig::default()
    };
    let mut det = DetectorConfig::default().build()?;
    let params = render.camera.distance_params();
    let rows = robustness_table(render, det.as_mut(), params, &a.distances, &Filter::all())?;
    if a.json {
        for r in &rows {
            println!(
                "{}",
                serde_json::json!({
                    "filter": r.filter.name(),
                    "frames": r.frames,
                    "detected": r.detected,
                    "detection_rate": r.detection_rate(),
                    "mean_rel_error": r.mean_rel_error,
                    "max_rel_error": r.max_rel_error,
                    "gross_errors": r.gross_errors,
                })
            );
        }
    } else {
        println!(
            "Marker detector on rendered 1280x720 frames, car straight ahead at {} distances \
             ({:?} m), f = {:.1} px:\n",
            a.distances.len(),
            a.distances,
            params.focal_px
        );
        print!("{}", robustness_markdown(&rows));
    }
    Ok(())
}
