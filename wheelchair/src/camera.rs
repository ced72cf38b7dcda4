//! The wheelchair's own camera pipeline: frames (from Zenoh, a video, an
//! image directory or a device) -> detector -> distance, each estimate fed
//! to the decider as a wheelchair-camera [`Measurement`] through the agent's
//! core, exactly like a received estimate (so it is recorded in
//! inputs.jsonl and the offline replay stays exact).
//!
//! Kinematics are left to the decider's published estimator (`kinematics:
//! None`). Not here: the decision logic, and the vision code itself
//! (`common::vision`, including the loop this file starts).

use std::sync::{Arc, Mutex};

use anyhow::Result;
use common::keys::Keys;
use common::policy::Measurement;
use common::session::{process_epoch, wall_now};
use common::vision::agent::{CameraSettings, CameraSpec};
use common::vision::live::{start_camera, CameraFeed, CameraHandle};
use common::Source;

use crate::agent::Core;

/// Starts the wheelchair camera; each estimate is a measurement for the decider.
pub async fn start(
    session: &zenoh::Session,
    keys: &Keys,
    spec: &CameraSpec,
    settings: &CameraSettings,
    core: Arc<Mutex<Core>>,
) -> Result<CameraHandle> {
    let epoch = process_epoch();
    let stats_core = core.clone();
    start_camera(
        session,
        CameraFeed {
            frame_key: keys.wheelchair_camera_frame(),
            source: Source::WheelchairCamera,
            thread_name: "wheelchair-camera",
        },
        spec,
        settings,
        move |f| lock(&stats_core).camera_stats(f),
        move |e| {
            let m = Measurement {
                source: Source::WheelchairCamera,
                epoch,
                seq: e.estimate.frame_index,
                time: e.estimate.capture_time,
                distance: e.distance,
                kinematics: None,
            };
            let now = wall_now();
            lock(&core).measurement(m, now);
        },
    )
    .await
}

fn lock(c: &Mutex<Core>) -> std::sync::MutexGuard<'_, Core> {
    c.lock().unwrap_or_else(|p| p.into_inner())
}
