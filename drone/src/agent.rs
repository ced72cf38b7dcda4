//! The live drone agent: camera-derived distances in, estimates with
//! kinematics out, over Zenoh.
//!
//! Input: `DistanceEstimate`s of the drone camera on its camera key (from a
//! camera pipeline or sim-bridge). When an input already carries speed and
//! acceleration (a pre-processed recording) they are passed on unchanged;
//! otherwise the core's per-source estimator computes them. Refused inputs
//! are counted by reason, never forwarded.
//!
//! With `--camera` the drone runs its own camera pipeline instead (see
//! `camera`): each frame's distance goes through the same estimator and is
//! published the same way. `--dump FILE` writes every published estimate as
//! a JSON line.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use anyhow::{anyhow, Result};
use common::kinematics::{EstimatorConfig, KinematicsEstimator};
use common::session::{process_epoch, wall_now, NetArgs};
use common::vision::agent::{CameraSpec, CameraStats, CameraStatus};
use common::wire::{self, DecodeCounters, DecodeError, DistanceEstimate};
use common::{Meters, Source};
use serde::Serialize;
use zenoh::qos::{CongestionControl, Priority};
use zenoh::Wait;

/// `drone run` options.
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    #[command(flatten)]
    net: NetArgs,
    /// This drone's id (names its liveliness token and status key).
    #[arg(long, default_value = "drone")]
    id: String,
    /// Write status.json here every second and at exit.
    #[arg(long, value_name = "DIR")]
    record: Option<PathBuf>,
    /// Stop after this many seconds (default: run until SIGINT/SIGTERM).
    #[arg(long)]
    duration: Option<f64>,
    /// Run the camera pipeline on frames from `zenoh` (the drone frame key),
    /// `video:PATH`, `images:DIR` or `device:N` instead of receiving estimates.
    #[arg(long, value_name = "SPEC")]
    camera: Option<CameraSpec>,
    /// Settings file (TOML) with a `[vision]` table (detector, focal length...).
    #[arg(short, long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Append every published estimate to FILE as a JSON line.
    #[arg(long, value_name = "FILE")]
    dump: Option<PathBuf>,
}

#[derive(Debug, Default, Clone, Serialize)]
struct Status {
    id: String,
    received: u64,
    published: u64,
    refused: BTreeMap<&'static str, u64>,
    estimator_refused: u64,
    out_of_order: u64,
    publish_errors: u64,
    #[serde(skip_serializing_if = "Option::is_none")]
    camera: Option<CameraStatus>,
}

/// One line of `--dump`: the published estimate and, for camera frames, its frame index.
#[derive(Serialize)]
struct DumpLine<'a> {
    frame: Option<u64>,
    #[serde(flatten)]
    estimate: &'a DistanceEstimate,
}

pub(crate) struct Core {
    epoch: u64,
    seq: u64,
    estimator: KinematicsEstimator,
    publisher: zenoh::pubsub::Publisher<'static>,
    refused: DecodeCounters,
    received: u64,
    published: u64,
    estimator_refused: u64,
    /// Inputs not newer than the last one forwarded (duplicates, reordering).
    out_of_order: u64,
    last_input_ns: Option<i64>,
    publish_errors: u64,
    camera: Option<CameraStats>,
    dump: Option<std::io::BufWriter<std::fs::File>>,
}

impl Core {
    fn handle(&mut self, bytes: &[u8]) {
        self.received += 1;
        let input = match wire::decode::<DistanceEstimate>(bytes) {
            Ok(e) if e.source == Source::DroneCamera => e,
            Ok(_) => return self.refused.count(DecodeError::WrongKind),
            Err(e) => return self.refused.count(e),
        };
        self.forward(input, None);
    }

    /// Updates the camera statistics (creating them on first use).
    pub(crate) fn camera_stats(&mut self, f: &mut dyn FnMut(&mut CameraStats)) {
        f(self.camera.get_or_insert_with(CameraStats::default));
    }

    /// Estimator, then publication: for received inputs and camera frames alike.
    pub(crate) fn forward(&mut self, input: DistanceEstimate, frame: Option<u64>) {
        if self.last_input_ns.is_some_and(|t| input.time_ns <= t) {
            self.out_of_order += 1;
            return;
        }
        self.last_input_ns = Some(input.time_ns);
        let rates = match input.rates {
            Some(r) => Some(r),
            None => match self
                .estimator
                .push(common::TimeNs(input.time_ns), Meters(input.distance))
            {
                Ok(k) => Some((k.speed.0, k.acceleration.0)),
                Err(e) => {
                    self.estimator_refused += 1;
                    tracing::debug!("estimator refused a sample: {e}");
                    return;
                }
            },
        };
        let out = DistanceEstimate {
            source: Source::DroneCamera,
            epoch: self.epoch,
            seq: self.seq,
            time_ns: input.time_ns,
            published_ns: wall_now().0,
            distance: input.distance,
            rates,
            detection: input.detection,
        };
        self.seq += 1;
        match self.publisher.put(wire::encode(&out)).wait() {
            Ok(()) => self.published += 1,
            Err(e) => {
                self.publish_errors += 1;
                tracing::warn!("publishing estimate failed: {e}");
            }
        }
        if let Some(w) = &mut self.dump {
            let line = DumpLine {
                frame,
                estimate: &out,
            };
            let ok = serde_json::to_writer(&mut *w, &line).is_ok()
                && writeln!(w).is_ok()
                && w.flush().is_ok();
            if !ok {
                tracing::error!("writing the estimate dump failed; dump stopped");
                self.dump = None;
            }
        }
    }

    fn status(&self, id: &str) -> Status {
        Status {
            id: id.to_owned(),
            received: self.received,
            published: self.published,
            refused: DecodeError::ALL
                .iter()
                .filter(|e| self.refused.get(**e) > 0)
                .map(|e| (e.name(), self.refused.get(*e)))
                .collect(),
            estimator_refused: self.estimator_refused,
            out_of_order: self.out_of_order,
            publish_errors: self.publish_errors,
            camera: self.camera.as_ref().map(CameraStats::status),
        }
    }
}

/// Runs the agent until a signal or `--duration`.
pub fn run(args: RunArgs) -> Result<()> {
    tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()?
        .block_on(run_async(args))
}

async fn run_async(args: RunArgs) -> Result<()> {
    let cfg = crate::camera::DroneConfig::load(args.config.as_deref())?;
    let camera = cfg.vision.spec(args.camera.as_ref())?;
    let dump = match &args.dump {
        None => None,
        Some(p) => Some(std::io::BufWriter::new(std::fs::File::create(p).map_err(
            |e| anyhow!("creating the estimate dump {}: {e}", p.display()),
        )?)),
    };
    let keys = args.net.keys();
    let session = args.net.open().await?;
    let publisher = session
        .declare_publisher(keys.drone_estimate())
        .congestion_control(CongestionControl::Drop)
        .priority(Priority::RealTime)
        .express(true)
        .await
        .map_err(|e| anyhow!("declaring the estimate publisher: {e}"))?;
    let core = Arc::new(Mutex::new(Core {
        epoch: process_epoch(),
        seq: 0,
        estimator: KinematicsEstimator::new(EstimatorConfig::published(Source::DroneCamera)),
        publisher,
        refused: DecodeCounters::default(),
        received: 0,
        published: 0,
        estimator_refused: 0,
        out_of_order: 0,
        last_input_ns: None,
        publish_errors: 0,
        camera: None,
        dump,
    }));
    let _camera = match &camera {
        Some(spec) => {
            Some(crate::camera::start(&session, &keys, spec, &cfg.vision, core.clone()).await?)
        }
        None => None,
    };
    // With its own camera the drone takes no estimates from outside.
    let c = core.clone();
    let _sub = match camera {
        Some(_) => None,
        None => Some(
            session
                .declare_subscriber(keys.drone_camera_input())
                .callback(move |sample| {
                    let bytes = sample.payload().to_bytes();
                    c.lock().unwrap_or_else(|p| p.into_inner()).handle(&bytes);
                })
                .await
                .map_err(|e| anyhow!("subscribing to {}: {e}", keys.drone_camera_input()))?,
        ),
    };
    let _token = session
        .liveliness()
        .declare_token(format!("{}/{}", keys.drone_alive(), args.id))
        .await
        .map_err(|e| anyhow!("declaring liveliness: {e}"))?;
    let sc = core.clone();
    let id = args.id.clone();
    let _status = session
        .declare_queryable(keys.status(&args.id))
        .callback(move |q| {
            let s = sc.lock().unwrap_or_else(|p| p.into_inner()).status(&id);
            let _ = q
                .reply(
                    q.key_expr().clone(),
                    serde_json::to_vec(&s).unwrap_or_default(),
                )
                .wait();
        })
        .await
        .map_err(|e| anyhow!("declaring the status queryable: {e}"))?;
    tracing::info!(prefix = %args.net.prefix, id = %args.id, "drone agent up");

    let deadline = args
        .duration
        .map(|s| tokio::time::Instant::now() + Duration::from_secs_f64(s));
    let mut sigterm = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate())?;
    let mut tick = tokio::time::interval(Duration::from_secs(1));
    loop {
        tokio::select! {
            _ = tick.tick() => {}
            _ = tokio::signal::ctrl_c() => break,
            _ = sigterm.recv() => break,
            _ = async { match deadline { Some(d) => tokio::time::sleep_until(d).await, None => std::future::pending().await } } => break,
        }
        if let Some(dir) = &args.record {
            write_status(
                dir,
                &core
                    .lock()
                    .unwrap_or_else(|p| p.into_inner())
                    .status(&args.id),
            );
        }
    }
    let status = core
        .lock()
        .unwrap_or_else(|p| p.into_inner())
        .status(&args.id);
    if let Some(dir) = &args.record {
        write_status(dir, &status);
    }
    tracing::info!(status = %serde_json::to_string(&status).unwrap_or_default(), "drone agent stopping");
    let _ = session.close().await;
    Ok(())
}

fn write_status(dir: &std::path::Path, s: &Status) {
    common::record::write_json_atomic(&dir.join("status.json"), s);
}
