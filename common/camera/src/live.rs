//! Starting a camera: frames from Zenoh through the pipeline on a thread of
//! their own, each frame's observation handed to a callback.
//!
//! Not here: the pipeline itself ([`crossing_vision::camera::run_camera_loop`])
//! and what is done with an estimate (see `main.rs`: it is published).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use anyhow::{anyhow, Context, Result};

use crossing_core::{Source, TimeNs};
use crossing_vision::camera::{
    open_zenoh_camera, run_camera_loop, CameraObservation, CameraSettings, CameraStats,
};
use crossing_vision::EncodedFrame;
use crossing_wire::wire::{self, FrameMsg};

/// A running camera; dropping it stops the frame feed and the loop.
pub struct CameraHandle {
    stop: Arc<AtomicBool>,
    _subscriber: zenoh::pubsub::Subscriber<()>,
}

impl Drop for CameraHandle {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
    }
}

/// Which camera an agent starts.
#[derive(Debug, Clone)]
pub struct CameraFeed {
    /// Key its frames arrive on.
    pub frame_key: String,
    /// The camera's source (frames of other cameras are refused).
    pub source: Source,
    /// Name of the pipeline's thread.
    pub thread_name: &'static str,
}

/// Opens the camera and runs its loop on a thread of its own, on the frames
/// of `feed.frame_key`; frames that do not decode, or come from another
/// camera, are counted as refused, and frames the pipeline has no room for
/// are counted as dropped (`stats`). Every accepted frame goes to
/// `on_frame` before the pipeline sees it; each processed
/// frame's observation (a car, or clear) goes to `on_observation`.
pub async fn start_camera(
    session: &zenoh::Session,
    feed: CameraFeed,
    settings: &CameraSettings,
    stats: impl Fn(&mut dyn FnMut(&mut CameraStats)) + Clone + Send + Sync + 'static,
    on_frame: impl Fn(&FrameMsg) + Send + Sync + 'static,
    on_observation: impl FnMut(CameraObservation) + Send + 'static,
) -> Result<CameraHandle> {
    let CameraFeed {
        frame_key,
        source,
        thread_name,
    } = feed;
    let (pipeline, tx) = open_zenoh_camera(settings, source)?;
    let count = stats.clone();
    let subscriber = session
        .declare_subscriber(&frame_key)
        .callback(move |sample| {
            let bytes = sample.payload().to_bytes();
            let frame = match wire::decode::<FrameMsg>(&bytes) {
                Ok(f) if f.source == source => f,
                _ => return count(&mut |s| s.refused += 1),
            };
            on_frame(&frame);
            let ef = EncodedFrame {
                capture_time: TimeNs(frame.time_ns),
                jpeg: frame.jpeg,
            };
            if tx.try_send(ef).is_err() {
                count(&mut |s| s.dropped += 1);
            }
        })
        .await
        .map_err(|e| anyhow!("subscribing to {frame_key}: {e}"))?;
    let stop = Arc::new(AtomicBool::new(false));
    let st = stop.clone();
    std::thread::Builder::new()
        .name(thread_name.into())
        .spawn(move || run_camera_loop(pipeline, &st, stats, on_observation))
        .context("starting the camera thread")?;
    Ok(CameraHandle {
        stop,
        _subscriber: subscriber,
    })
}
