//! Starting a camera: frames from Zenoh through the pipeline on a thread of
//! their own, each frame's observation handed to a callback.
//!
//! Not here: the pipeline itself ([`crossing_vision::camera::run_camera_loop`])
//! and what is done with an estimate (see `main.rs`: it is published).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

use anyhow::{anyhow, Context, Result};

use crossing_core::{Source, TimeNs};
use crossing_vision::camera::{
    open_zenoh_camera, run_camera_loop, CameraObservation, CameraSettings, CameraStats,
};
use crossing_vision::EncodedFrame;
use crossing_wire::wire::{self, FrameMsg, FrameRef, Message};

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
    on_frame: impl Fn(&FrameRef) + Send + Sync + 'static,
    on_observation: impl FnMut(CameraObservation) + Send + 'static,
) -> Result<CameraHandle> {
    let CameraFeed {
        frame_key,
        source,
        thread_name,
    } = feed;
    let (pipeline, feed) = open_zenoh_camera(settings, source)?;
    let count = stats.clone();
    // A frame arrives in fragments; they are joined here, in a buffer kept
    // from frame to frame, and the JPEG is copied once into a buffer the
    // pipeline hands back: no allocation per frame once the feed runs.
    let state = Mutex::new((feed, Vec::new()));
    let subscriber = session
        .declare_subscriber(&frame_key)
        .callback(move |sample| {
            let payload = sample.payload();
            if payload.len() > FrameMsg::MAX_BYTES {
                return count(&mut |s| s.refused += 1);
            }
            let mut state = state.lock().unwrap_or_else(|e| e.into_inner());
            let (feed, joined) = &mut *state;
            let frame = match wire::decode_frame(contiguous(payload, joined)) {
                Ok(f) if f.source == source => f,
                _ => return count(&mut |s| s.refused += 1),
            };
            on_frame(&frame);
            let mut jpeg = feed.buffer();
            jpeg.extend_from_slice(frame.jpeg);
            let ef = EncodedFrame {
                capture_time: TimeNs(frame.time_ns),
                jpeg,
            };
            if feed.try_send(ef).is_err() {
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

/// The payload's bytes: its one slice as it is, or its fragments joined
/// into `buf`.
fn contiguous<'a>(payload: &'a zenoh::bytes::ZBytes, buf: &'a mut Vec<u8>) -> &'a [u8] {
    let mut slices = payload.slices();
    match (slices.next(), slices.next()) {
        (Some(one), None) => one,
        _ => {
            buf.clear();
            payload.slices().for_each(|s| buf.extend_from_slice(s));
            buf
        }
    }
}
