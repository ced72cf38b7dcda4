//! The drone's own camera pipeline: frames (from Zenoh, a video, an image
//! directory or a device) -> detector -> distance, each estimate handed to
//! the agent's core, which runs the kinematics estimator and publishes it
//! exactly like a received camera estimate.
//!
//! Also the drone's settings file (`--config`, a `[vision]` table). Not
//! here: the estimator and the publisher (see `agent`), and the vision code
//! itself (`common::vision`, including the loop this file starts).

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

use anyhow::{anyhow, Context, Result};
use common::keys::Keys;
use common::session::wall_now;
use common::vision::agent::{open_camera, run_camera_loop, CameraSettings, CameraSpec};
use common::vision::EncodedFrame;
use common::wire::{self, DistanceEstimate, FrameMsg};
use common::{Source, TimeNs};
use serde::Deserialize;

use crate::agent::Core;

/// The drone's settings file (TOML).
///
/// ```toml
/// [vision]
/// camera = "zenoh"
/// [vision.detector]
/// kind = "marker"
/// [vision.distance]
/// focal_px = 1400.0   # real RoboMaster cameras; default: sim-bridge's renderer
/// ```
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DroneConfig {
    /// Camera pipeline settings.
    pub vision: CameraSettings,
}

impl DroneConfig {
    /// Reads a settings file; `None` gives the defaults.
    pub fn load(path: Option<&Path>) -> Result<Self> {
        let Some(p) = path else {
            return Ok(DroneConfig::default());
        };
        let text = std::fs::read_to_string(p)
            .with_context(|| format!("reading settings file {}", p.display()))?;
        let c: DroneConfig =
            toml::from_str(&text).with_context(|| format!("in settings file {}", p.display()))?;
        c.vision
            .validate()
            .with_context(|| format!("in settings file {}", p.display()))?;
        Ok(c)
    }
}

/// A running camera; dropping it stops the frame feed and the loop.
pub struct CameraHandle {
    stop: Arc<AtomicBool>,
    _subscriber: Option<zenoh::pubsub::Subscriber<()>>,
}

impl Drop for CameraHandle {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
    }
}

/// Opens the camera and starts its loop on its own thread.
pub async fn start(
    session: &zenoh::Session,
    keys: &Keys,
    spec: &CameraSpec,
    settings: &CameraSettings,
    core: Arc<Mutex<Core>>,
) -> Result<CameraHandle> {
    let cam = open_camera(spec, settings, wall_now())?;
    let subscriber = match cam.frames {
        None => None,
        Some(tx) => {
            let c = core.clone();
            let key = keys.drone_camera_frame();
            Some(
                session
                    .declare_subscriber(&key)
                    .callback(move |sample| {
                        let bytes = sample.payload().to_bytes();
                        let frame = match wire::decode::<FrameMsg>(&bytes) {
                            Ok(f) if f.source == Source::DroneCamera => f,
                            _ => return lock(&c).camera_stats(&mut |s| s.refused += 1),
                        };
                        let ef = EncodedFrame {
                            capture_time: TimeNs(frame.time_ns),
                            jpeg: frame.jpeg,
                        };
                        if tx.try_send(ef).is_err() {
                            lock(&c).camera_stats(&mut |s| s.dropped += 1);
                        }
                    })
                    .await
                    .map_err(|e| anyhow!("subscribing to {key}: {e}"))?,
            )
        }
    };
    let stop = Arc::new(AtomicBool::new(false));
    let st = stop.clone();
    let (pace, max_errors) = (cam.pace, cam.max_consecutive_errors);
    let pipeline = cam.pipeline;
    std::thread::Builder::new()
        .name("drone-camera".into())
        .spawn(move || {
            run_camera_loop(
                pipeline,
                pace,
                max_errors,
                &st,
                wall_now,
                |f| lock(&core).camera_stats(f),
                |e| {
                    let (w, conf) = (e.detection.bbox.w as f32, e.detection.confidence);
                    let input = DistanceEstimate {
                        source: Source::DroneCamera,
                        epoch: 0,
                        seq: e.estimate.frame_index,
                        time_ns: e.estimate.capture_time.0,
                        published_ns: 0,
                        distance: e.distance.0,
                        rates: None,
                        detection: Some((w, conf.clamp(0.0, 1.0))),
                    };
                    lock(&core).forward(input, Some(e.estimate.frame_index));
                },
            )
        })
        .context("starting the camera thread")?;
    Ok(CameraHandle {
        stop,
        _subscriber: subscriber,
    })
}

fn lock(c: &Mutex<Core>) -> std::sync::MutexGuard<'_, Core> {
    c.lock().unwrap_or_else(|p| p.into_inner())
}
