//! The drone's own camera pipeline: frames (from Zenoh, a video, an image
//! directory or a device) -> detector -> distance, each estimate handed to
//! the agent's core, which runs the kinematics estimator and publishes it
//! exactly like a received camera estimate.
//!
//! Also the drone's settings file (`--config`, a `[vision]` table). Not
//! here: the estimator and the publisher (see `agent`), and the vision code
//! itself (`common::vision`, including the loop this file starts).

use std::path::Path;
use std::sync::{Arc, Mutex};

use anyhow::{Context, Result};
use common::keys::Keys;
use common::vision::agent::{CameraSettings, CameraSpec};
use common::vision::live::{start_camera, CameraFeed, CameraHandle};
use common::wire::DistanceEstimate;
use common::Source;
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

/// Starts the drone camera; each estimate goes through the core's
/// estimator and publisher like a received camera estimate.
pub async fn start(
    session: &zenoh::Session,
    keys: &Keys,
    spec: &CameraSpec,
    settings: &CameraSettings,
    core: Arc<Mutex<Core>>,
) -> Result<CameraHandle> {
    let stats_core = core.clone();
    start_camera(
        session,
        CameraFeed {
            frame_key: keys.drone_camera_frame(),
            source: Source::DroneCamera,
            thread_name: "drone-camera",
        },
        spec,
        settings,
        move |f| lock(&stats_core).camera_stats(f),
        move |e| {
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
    .await
}

fn lock(c: &Mutex<Core>) -> std::sync::MutexGuard<'_, Core> {
    c.lock().unwrap_or_else(|p| p.into_inner())
}
