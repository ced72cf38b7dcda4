//! The wheelchair's own camera pipeline: frames (from Zenoh, a video, an
//! image directory or a device) -> detector -> distance, each estimate fed
//! to the decider as a wheelchair-camera [`Measurement`] through the agent's
//! core, exactly like a received estimate (so it is recorded in
//! inputs.jsonl and the offline replay stays exact).
//!
//! Kinematics are left to the decider's published estimator (`kinematics:
//! None`). Not here: the decision logic, and the vision code itself
//! (`common::vision`, including the loop this file starts).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

use anyhow::{anyhow, Context, Result};
use common::keys::Keys;
use common::policy::Measurement;
use common::session::{process_epoch, wall_now};
use common::vision::agent::{open_camera, run_camera_loop, CameraSettings, CameraSpec};
use common::vision::EncodedFrame;
use common::wire::{self, FrameMsg};
use common::{Source, TimeNs};

use crate::agent::Core;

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
            let key = keys.wheelchair_camera_frame();
            Some(
                session
                    .declare_subscriber(&key)
                    .callback(move |sample| {
                        let bytes = sample.payload().to_bytes();
                        let frame = match wire::decode::<FrameMsg>(&bytes) {
                            Ok(f) if f.source == Source::WheelchairCamera => f,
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
    let epoch = process_epoch();
    std::thread::Builder::new()
        .name("wheelchair-camera".into())
        .spawn(move || {
            run_camera_loop(
                pipeline,
                pace,
                max_errors,
                &st,
                wall_now,
                |f| lock(&core).camera_stats(f),
                |e| {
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
