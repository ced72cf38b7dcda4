//! `sim-bridge frame-latency`: how long from a camera frame's capture to
//! the wheelchair's first decision that used that frame's estimate, on both
//! camera paths, beside bare Zenoh's floor for a frame-sized payload.
//!
//! This process plays both cameras: it renders JPEG frames of a car (the
//! `sim-bridge render` renderer, at `--width` x `--height`), and publishes
//! them at `--fps` on the two frame keys, each stamped with the wall clock
//! at its publication (the capture instant: a robot's camera driver hands
//! over JPEG frames, so encoding is not part of the path). The real
//! binaries run as child processes: the two `crossing-camera` nodes, the
//! drone agent and the wheelchair. The paths are
//!
//! * own camera: frame -> wheelchair camera node -> wheelchair decision;
//! * drone camera: frame -> drone camera node -> drone agent -> wheelchair
//!   decision.
//!
//! Each estimate carries its frame's capture stamp (`time_ns`) and its
//! sequence number; this process listens to the estimates (sequence ->
//! stamp) and to the decisions, and the first decision whose `used` slot
//! names a new sequence ends that frame's interval. A stamp this process did
//! not publish is not counted. All processes share this machine's clock.
//! With `--tls-dir DIR` (Zenoh files from `crossing-deploy zenoh-config`
//! for `sim-bridge`, `wheelchair`, `drone`, `wheelchair-camera` and
//! `drone-camera`, made for `--prefix`) every resolution is measured again
//! over mutual TLS with access control, in the same run.
//!
//! Output: one JSON line per row (`event: "frame_latency"`), figures in ms.

use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use anyhow::{anyhow, bail, Context, Result};
use crossing_core::{Meters, Source};
use crossing_net::session::wall_now;
use crossing_vision::{encode_jpeg, CameraModel, CarPose, RenderConfig, Renderer};
use crossing_wire::wire::{self, DecisionMsg, DistanceEstimate, FrameMsg};
use zenoh::qos::{CongestionControl, Priority};

use super::latency::{agent_args, bare_zenoh, first_decision_ns, lock, net_on, percentiles, spawn};

/// `sim-bridge frame-latency` options.
#[derive(Debug, clap::Args)]
pub struct FrameLatencyArgs {
    /// Frames per camera in each measurement.
    #[arg(long, default_value_t = 600)]
    frames: usize,
    /// Frames per second of each camera.
    #[arg(long, default_value_t = 30.0)]
    fps: f64,
    /// Resolutions, `WIDTHxHEIGHT` (repeatable; default 640x360 and 1280x720).
    #[arg(long = "size", value_name = "WxH", value_parser = parse_size)]
    sizes: Vec<(u32, u32)>,
    /// First of 60 consecutive loopback ports to use.
    #[arg(long, default_value_t = 17700)]
    base_port: u16,
    /// Also measure over mutual TLS with the Zenoh files in this directory.
    #[arg(long, value_name = "DIR")]
    tls_dir: Option<PathBuf>,
    /// Key prefix (must be the one the --tls-dir files were made for).
    #[arg(long)]
    prefix: Option<String>,
}

fn parse_size(s: &str) -> Result<(u32, u32)> {
    let (w, h) = s
        .split_once('x')
        .ok_or_else(|| anyhow!("--size `{s}`: expected WIDTHxHEIGHT, e.g. 640x360"))?;
    let (w, h): (u32, u32) = (w.parse()?, h.parse()?);
    if !(64..=4096).contains(&w) || !(64..=4096).contains(&h) {
        bail!("--size `{s}`: each side must be in 64..=4096");
    }
    Ok((w, h))
}

/// A camera path through the system.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum CameraPath {
    /// Frame -> wheelchair camera node -> decision.
    OwnCamera,
    /// Frame -> drone camera node -> drone agent -> decision.
    DroneCamera,
}

impl CameraPath {
    fn name(self) -> &'static str {
        match self {
            CameraPath::OwnCamera => "own_camera",
            CameraPath::DroneCamera => "drone_camera",
        }
    }
    /// The decision's `used` slot that names this path's estimates.
    fn slot(self) -> Source {
        match self {
            CameraPath::OwnCamera => Source::WheelchairCamera,
            CameraPath::DroneCamera => Source::DroneCamera,
        }
    }
}

/// Per path: estimate sequence -> capture stamp, and estimate sequence ->
/// arrival of the first decision that used it. The two are joined after
/// the run: a decision may reach this process before the estimate it used
/// does (they come from different processes), and that decision is still
/// the first.
#[derive(Default)]
struct Tally {
    stamps: HashMap<u64, i64>,
    first_use: HashMap<u64, i64>,
}

impl Tally {
    /// Capture -> first decision (ms), for every estimate of a frame this
    /// process published that a decision used.
    fn intervals(&self, published: &HashSet<i64>) -> Vec<f64> {
        let mut ours = self.stamps.clone();
        ours.retain(|_, capture| published.contains(capture));
        first_decision_ns(&ours, &self.first_use)
            .into_iter()
            .map(|ns| ns as f64 / 1e6)
            .collect()
    }
}

/// What the listeners share.
#[derive(Default)]
struct Shared {
    published: HashSet<i64>,
    own: Tally,
    drone: Tally,
}

impl Shared {
    fn tally(&mut self, p: CameraPath) -> &mut Tally {
        match p {
            CameraPath::OwnCamera => &mut self.own,
            CameraPath::DroneCamera => &mut self.drone,
        }
    }
}

/// One row of the report.
fn row(transport: &str, (w, h): (u32, u32), path: &str, v: &[f64]) {
    let mut r = serde_json::json!({
        "event": "frame_latency",
        "transport": transport,
        "width": w,
        "height": h,
        "path": path,
        "n": v.len(),
    });
    if let Some((p50, p99, max)) = percentiles(v.to_vec()) {
        r["p50_ms"] = p50.into();
        r["p99_ms"] = p99.into();
        r["max_ms"] = max.into();
        r["slowest_ms"] = slowest(v, SLOWEST).into();
    }
    crate::event(r);
}

/// How many of the slowest frames each row lists.
const SLOWEST: usize = 5;

/// The `n` largest of `v`, largest first, rounded to 0.1 ms.
fn slowest(v: &[f64], n: usize) -> Vec<f64> {
    let mut v = v.to_vec();
    v.sort_by(|a, b| b.total_cmp(a));
    v.truncate(n);
    v.into_iter().map(|x| (x * 10.0).round() / 10.0).collect()
}

/// JPEG frames of a car coming from 4 m to 2.5 m and back, for each camera.
fn render_frames(size: (u32, u32), n: usize) -> Result<[Vec<Vec<u8>>; 2]> {
    let n = n.clamp(2, 120);
    let mut out = [Vec::new(), Vec::new()];
    for (i, (seed, lateral_m)) in [(7u64, 0.0), (11, 0.3)].into_iter().enumerate() {
        let mut r = Renderer::new(RenderConfig {
            camera: CameraModel::from_hfov(size.0, size.1, 120.0, 0.5),
            seed,
            ..RenderConfig::default()
        })?;
        for k in 0..n {
            let phase = (k as f64 / n as f64 * std::f64::consts::TAU).cos();
            let img = r.render(&CarPose {
                distance: Meters(3.25 + 0.75 * phase),
                lateral_m,
            })?;
            out[i].push(encode_jpeg(&img)?);
        }
    }
    Ok(out)
}

/// The camera nodes' settings for frames of `width` (the renderer's focal length).
fn camera_config(dir: &Path, width: u32) -> Result<PathBuf> {
    let p = dir.join(format!("camera-{width}.toml"));
    let focal = CameraModel::from_hfov(width, 9 * width / 16, 120.0, 0.5).fx;
    std::fs::write(
        &p,
        format!("[vision.distance]\nfocal_px = {focal}\nobject_width_m = 0.24\n"),
    )
    .with_context(|| format!("writing {}", p.display()))?;
    Ok(p)
}

/// Zenoh files of (this process, wheelchair, drone, wheelchair camera, drone camera).
type Files = [Option<PathBuf>; 5];

/// What every measurement at one resolution shares.
struct Setup<'a> {
    args: &'a FrameLatencyArgs,
    size: (u32, u32),
    frames: [Vec<Vec<u8>>; 2],
    prefix: &'a str,
    work: &'a Path,
}

/// One measurement over `scheme` on ports `p..p+5`: (own camera, drone
/// camera) intervals in ms.
async fn measure(
    s: &Setup<'_>,
    scheme: &str,
    files: Files,
    p: u16,
) -> Result<(Vec<f64>, Vec<f64>)> {
    let (a, size, frames, prefix, work) = (s.args, s.size, &s.frames, s.prefix, s.work);
    let [mine, wcf, drf, wcamf, dcamf] = files;
    let me = net_on(scheme, mine, p, &[], prefix);
    let session = me.open().await?;
    let rec = work.join(format!("wheelchair-{p}"));
    let cfg = camera_config(work, size.0)?;
    let (rec_s, cfg_s) = (rec.display().to_string(), cfg.display().to_string());
    let wc = agent_args(
        &["run", "--record", &rec_s],
        scheme,
        wcf,
        p + 1,
        &[p],
        prefix,
    );
    let dr = agent_args(&["run"], scheme, drf, p + 2, &[p, p + 1], prefix);
    let cam = |robot: &str, f: Option<PathBuf>, listen: u16, connect: &[u16]| {
        let head = [
            "run", "--robot", robot, "--camera", "zenoh", "--config", &cfg_s,
        ];
        agent_args(&head, scheme, f, listen, connect, prefix)
    };
    let _children = [
        spawn("wheelchair", &wc)?,
        spawn("drone", &dr)?,
        spawn(
            "crossing-camera",
            &cam("wheelchair", wcamf, p + 3, &[p, p + 1]),
        )?,
        spawn("crossing-camera", &cam("drone", dcamf, p + 4, &[p, p + 2]))?,
    ];
    let keys = me.keys();
    let shared: Arc<Mutex<Shared>> = Arc::default();
    let mut subs = Vec::new();
    for (path, key) in [
        (CameraPath::OwnCamera, keys.wheelchair_camera_estimate()),
        (CameraPath::DroneCamera, keys.drone_estimate()),
    ] {
        let sh = shared.clone();
        subs.push(
            session
                .declare_subscriber(key)
                .callback(move |s| {
                    if let Ok(e) = wire::decode::<DistanceEstimate>(&s.payload().to_bytes()) {
                        lock(&sh).tally(path).stamps.insert(e.seq, e.time_ns);
                    }
                })
                .await
                .map_err(|e| anyhow!("{e}"))?,
        );
    }
    let sh = shared.clone();
    subs.push(
        session
            .declare_subscriber(keys.decision())
            .callback(move |s| {
                let now = wall_now().0;
                let Ok(d) = wire::decode::<DecisionMsg>(&s.payload().to_bytes()) else {
                    return;
                };
                let sh = &mut *lock(&sh);
                for path in [CameraPath::OwnCamera, CameraPath::DroneCamera] {
                    if let Some(u) = d.used[path.slot().index()] {
                        sh.tally(path).first_use.entry(u.seq).or_insert(now);
                    }
                }
            })
            .await
            .map_err(|e| anyhow!("{e}"))?,
    );
    let mut pubs = Vec::new();
    for key in [keys.wheelchair_camera_frame(), keys.drone_camera_frame()] {
        pubs.push(
            session
                .declare_publisher(key)
                .congestion_control(CongestionControl::Drop)
                .priority(Priority::DataHigh)
                .express(true)
                .await
                .map_err(|e| anyhow!("{e}"))?,
        );
    }
    // The camera nodes load OpenCV and the agents connect: give them time.
    tokio::time::sleep(Duration::from_millis(3000)).await;
    let period = Duration::from_secs_f64(1.0 / a.fps);
    let mut next = tokio::time::Instant::now();
    for k in 0..a.frames {
        for (i, (source, publisher)) in [Source::WheelchairCamera, Source::DroneCamera]
            .into_iter()
            .zip(&pubs)
            .enumerate()
        {
            let jpeg = frames[i][k % frames[i].len()].clone();
            let now = wall_now().0;
            lock(&shared).published.insert(now);
            let msg = FrameMsg {
                source,
                seq: k as u64,
                time_ns: now,
                jpeg,
            };
            publisher
                .put(wire::encode(&msg))
                .await
                .map_err(|e| anyhow!("{e}"))?;
        }
        next += period;
        tokio::time::sleep_until(next).await;
    }
    tokio::time::sleep(Duration::from_millis(500)).await;
    drop(subs);
    let sh = std::mem::take(&mut *lock(&shared));
    let _ = std::fs::remove_dir_all(&rec);
    let _ = session.close().await;
    Ok((
        sh.own.intervals(&sh.published),
        sh.drone.intervals(&sh.published),
    ))
}

/// Runs the benchmark and prints its rows.
pub async fn run(a: FrameLatencyArgs) -> Result<()> {
    if !(a.fps.is_finite() && a.fps > 0.0 && a.fps <= 240.0) {
        bail!("--fps must be in (0, 240]");
    }
    if a.frames == 0 {
        bail!("--frames must be positive");
    }
    let sizes = if a.sizes.is_empty() {
        vec![(640, 360), (1280, 720)]
    } else {
        a.sizes.clone()
    };
    let prefix = a
        .prefix
        .clone()
        .unwrap_or_else(|| format!("framelat{}", std::process::id()));
    let work = std::env::temp_dir().join(format!("frame-latency-{}", std::process::id()));
    std::fs::create_dir_all(&work).with_context(|| format!("creating {}", work.display()))?;
    let mut p = a.base_port;
    for &size in &sizes {
        let frames = render_frames(size, (2.0 * a.fps) as usize)?;
        let bytes = frames[0].iter().map(Vec::len).sum::<usize>() / frames[0].len();
        let floor = bare_zenoh(p, &prefix, a.frames, a.fps, bytes).await?;
        let floor: Vec<f64> = floor.iter().map(|us| us / 1e3).collect();
        row("tcp", size, "bare_zenoh_floor", &floor);
        let setup = Setup {
            args: &a,
            size,
            frames,
            prefix: &prefix,
            work: &work,
        };
        let plain = measure(&setup, "tcp", Default::default(), p + 5).await?;
        row("tcp", size, CameraPath::OwnCamera.name(), &plain.0);
        row("tcp", size, CameraPath::DroneCamera.name(), &plain.1);
        if let Some(d) = &a.tls_dir {
            let f = |n: &str| Some(d.join(format!("{n}.json5")));
            let files = [
                f("sim-bridge"),
                f("wheelchair"),
                f("drone"),
                f("wheelchair-camera"),
                f("drone-camera"),
            ];
            let tls = measure(&setup, "tls", files, p + 10).await?;
            row("tls", size, CameraPath::OwnCamera.name(), &tls.0);
            row("tls", size, CameraPath::DroneCamera.name(), &tls.1);
        }
        p += 20;
    }
    let _ = std::fs::remove_dir_all(&work);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_slowest_frames_are_listed_largest_first() {
        assert_eq!(
            slowest(&[3.0, 21.04, 5.5, 0.2, 18.96, 7.0, 6.0], 5),
            [21.0, 19.0, 7.0, 6.0, 5.5]
        );
        assert_eq!(slowest(&[1.0], 5), [1.0]);
    }

    #[test]
    fn a_frame_whose_decision_came_first_is_still_measured() {
        // Frame 1's first decision arrived before its estimate (the stamp
        // was inserted after); frame 2's capture was not published here.
        let mut t = Tally::default();
        t.first_use
            .extend([(0, 11_000_000), (1, 24_000_000), (2, 30_000_000)]);
        t.stamps
            .extend([(0, 1_000_000), (1, 20_000_000), (2, 25_000_000)]);
        let published = HashSet::from([1_000_000, 20_000_000]);
        assert_eq!(t.intervals(&published), vec![10.0, 4.0]);
    }
}
