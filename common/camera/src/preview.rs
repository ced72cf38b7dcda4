//! The camera node's previews for observers: a few frames a second, each
//! with what the node published for it and the detection's box
//! ([`PreviewMsg`] on `<p>/<robot>/camera/preview`).
//!
//! A frame is picked when it arrives (by capture time, at most `rate_hz`
//! a second) and its JPEG copied as it came; the preview is sent once the
//! pipeline has judged that frame. Frames from a local source (a device, a
//! video) arrive undecoded nowhere, so they have no preview.

use crossing_core::policy::Observed;
use crossing_core::Source;
use crossing_vision::camera::CameraObservation;
use crossing_wire::wire::{PreviewBox, PreviewMsg};
use serde::Deserialize;

/// `[preview]` of the camera node's settings file.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PreviewSettings {
    /// Previews a second at most (0: none).
    pub rate_hz: f64,
}

impl Default for PreviewSettings {
    fn default() -> Self {
        PreviewSettings { rate_hz: 2.0 }
    }
}

impl PreviewSettings {
    /// The settings' errors, for the settings file's message.
    pub fn validate(&self) -> anyhow::Result<()> {
        if !(self.rate_hz.is_finite() && self.rate_hz >= 0.0) {
            anyhow::bail!("preview.rate_hz must be 0 or more, not {}", self.rate_hz);
        }
        Ok(())
    }
}

/// Frames picked for a preview, waiting for their observation.
#[derive(Debug)]
pub struct Previews {
    /// Shortest gap between two picked frames' capture times (ns); `None`: no previews.
    period_ns: Option<i64>,
    /// Capture time of the last frame picked.
    last_ns: Option<i64>,
    /// The picked frame not yet judged: its capture time and JPEG.
    pending: Option<(i64, Vec<u8>)>,
}

impl Previews {
    /// At most `settings.rate_hz` previews a second.
    pub fn new(settings: PreviewSettings) -> Self {
        let period_ns = (settings.rate_hz > 0.0).then(|| (1e9 / settings.rate_hz) as i64);
        Previews {
            period_ns,
            last_ns: None,
            pending: None,
        }
    }

    /// Keeps a copy of the frame captured at `time_ns` when a preview is
    /// due: a period after the last frame picked, or at once when the
    /// capture times went back (a restarted driver).
    pub fn offer(&mut self, time_ns: i64, jpeg: &[u8]) {
        let Some(period) = self.period_ns else {
            return;
        };
        let due = self
            .last_ns
            .is_none_or(|t| time_ns < t || time_ns.saturating_sub(t) >= period);
        if due {
            self.last_ns = Some(time_ns);
            self.pending = Some((time_ns, jpeg.to_vec()));
        }
    }

    /// The preview of the frame `obs` judged, if that frame was picked;
    /// `distance` is what the node published for it (m).
    pub fn take(
        &mut self,
        obs: &CameraObservation,
        source: Source,
        distance: f64,
    ) -> Option<PreviewMsg> {
        let time_ns = obs.estimate().capture_time.0;
        if self.pending.as_ref().is_none_or(|(t, _)| *t != time_ns) {
            return None;
        }
        let (_, jpeg) = self.pending.take()?;
        let (observed, detection) = match obs {
            CameraObservation::Car(c) => (Observed::Car, Some(preview_box(c))),
            CameraObservation::Clear(_) => (Observed::Clear, None),
        };
        Some(PreviewMsg {
            source,
            seq: obs.estimate().frame_index,
            time_ns,
            observed,
            distance,
            detection,
            jpeg,
        })
    }
}

fn preview_box(c: &crossing_vision::camera::CameraEstimate) -> PreviewBox {
    let b = c.detection.bbox;
    PreviewBox {
        x: b.x as f32,
        y: b.y as f32,
        w: b.w as f32,
        h: b.h as f32,
        confidence: c.detection.confidence.clamp(0.0, 1.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crossing_core::units::{Meters, TimeNs};
    use crossing_vision::camera::CameraEstimate;
    use crossing_vision::{BBox, Detection, Estimate, Timings};

    fn clear(t: i64) -> CameraObservation {
        CameraObservation::Clear(Estimate {
            capture_time: TimeNs(t),
            frame_index: t as u64,
            detection: None,
            distance: None,
            timings: Timings::default(),
        })
    }

    fn car(t: i64) -> CameraObservation {
        let detection = Detection {
            bbox: BBox {
                x: 10.0,
                y: 20.0,
                w: 30.0,
                h: 40.0,
            },
            confidence: 0.8,
            class_id: 0,
        };
        let CameraObservation::Clear(e) = clear(t) else {
            unreachable!()
        };
        CameraObservation::Car(CameraEstimate {
            estimate: Estimate {
                detection: Some(detection),
                ..e
            },
            detection,
            distance: Meters(2.0),
        })
    }

    const MS: i64 = 1_000_000;

    #[test]
    fn frames_are_picked_at_the_preview_rate_by_capture_time() {
        let mut p = Previews::new(PreviewSettings { rate_hz: 2.0 });
        let mut sent = vec![];
        // 30 frames a second for 2 s.
        for i in 0..60 {
            let t = i * 33 * MS;
            p.offer(t, &[i as u8]);
            if let Some(m) = p.take(&clear(t), Source::DroneCamera, 1.1) {
                sent.push((m.time_ns, m.jpeg));
            }
        }
        let times: Vec<i64> = sent.iter().map(|s| s.0 / MS).collect();
        assert_eq!(times, vec![0, 528, 1056, 1584]);
        assert_eq!(sent[1].1, vec![16]);
    }

    #[test]
    fn a_preview_carries_the_judged_frames_box_and_no_other_frames() {
        let mut p = Previews::new(PreviewSettings::default());
        p.offer(5 * MS, b"jpeg");
        assert!(p
            .take(&car(6 * MS), Source::WheelchairCamera, 2.0)
            .is_none());
        let m = p.take(&car(5 * MS), Source::WheelchairCamera, 2.0).unwrap();
        assert_eq!(m.observed, Observed::Car);
        assert_eq!(
            m.detection,
            Some(PreviewBox {
                x: 10.0,
                y: 20.0,
                w: 30.0,
                h: 40.0,
                confidence: 0.8
            })
        );
        assert_eq!((m.distance, m.jpeg.as_slice()), (2.0, &b"jpeg"[..]));
        assert!(p
            .take(&car(5 * MS), Source::WheelchairCamera, 2.0)
            .is_none());
    }

    #[test]
    fn no_rate_no_previews_and_a_clock_going_back_picks_at_once() {
        let mut off = Previews::new(PreviewSettings { rate_hz: 0.0 });
        off.offer(0, b"x");
        assert!(off.take(&clear(0), Source::DroneCamera, 1.0).is_none());
        let mut p = Previews::new(PreviewSettings { rate_hz: 1.0 });
        p.offer(10_000 * MS, b"a");
        assert!(p
            .take(&clear(10_000 * MS), Source::DroneCamera, 1.0)
            .is_some());
        p.offer(20 * MS, b"b");
        assert!(p.take(&clear(20 * MS), Source::DroneCamera, 1.0).is_some());
        assert!(PreviewSettings { rate_hz: -1.0 }.validate().is_err());
    }
}
