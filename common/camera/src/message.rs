//! What the camera node publishes for one processed frame: a car at its
//! distance, or a clear road up to the camera's clear range (docs/wire.md,
//! docs/safety.md rule 6a).

use crossing_core::policy::Observed;
use crossing_core::units::Meters;
use crossing_core::Source;
use crossing_vision::camera::CameraObservation;
use crossing_wire::wire::DistanceEstimate;

/// The estimate for `obs`, stamped with the frame's capture time and
/// `published_ns`. A clear frame reports `clear_range` with no rates and
/// no detection (the decoder refuses a clear observation with either).
pub fn estimate_message(
    obs: &CameraObservation,
    source: Source,
    epoch: u64,
    published_ns: i64,
    clear_range: Meters,
) -> DistanceEstimate {
    let e = obs.estimate();
    let (distance, detection, observed) = match obs {
        CameraObservation::Car(c) => {
            let (w, conf) = (c.detection.bbox.w as f32, c.detection.confidence);
            (c.distance.0, Some((w, conf.clamp(0.0, 1.0))), Observed::Car)
        }
        CameraObservation::Clear(_) => (clear_range.0, None, Observed::Clear),
    };
    DistanceEstimate {
        source,
        epoch,
        seq: e.frame_index,
        time_ns: e.capture_time.0,
        published_ns,
        distance,
        rates: None,
        detection,
        observed,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crossing_core::units::TimeNs;
    use crossing_vision::camera::{CameraEstimate, CameraSettings};
    use crossing_vision::{BBox, Detection, Estimate, Timings};
    use crossing_wire::wire;

    fn frame(index: u64) -> Estimate {
        Estimate {
            capture_time: TimeNs(1_000 + index as i64),
            frame_index: index,
            detection: None,
            distance: None,
            timings: Timings::default(),
        }
    }

    #[test]
    fn a_frame_without_a_detection_is_a_clear_observation_at_the_clear_range() {
        let settings = CameraSettings::default();
        let r = settings.clear_range(Source::DroneCamera);
        let obs = CameraObservation::Clear(frame(7));
        let m = estimate_message(&obs, Source::DroneCamera, 3, 99, r);
        assert_eq!(m.observed, Observed::Clear);
        assert_eq!((m.rates, m.detection), (None, None));
        assert_eq!(m.distance, r.0);
        assert!((m.distance - 0.24 * 640.0 / 60f64.to_radians().tan() / 16.0).abs() < 1e-6);
        assert_eq!(
            (m.seq, m.time_ns, m.epoch, m.published_ns),
            (7, 1_007, 3, 99)
        );
        let back: DistanceEstimate = wire::decode(&wire::encode(&m)).expect("decodes");
        assert_eq!(back, m);
    }

    #[test]
    fn a_frame_with_a_detection_is_a_car_at_its_distance() {
        let detection = Detection {
            bbox: BBox {
                x: 1.0,
                y: 2.0,
                w: 40.0,
                h: 30.0,
            },
            confidence: 1.5,
            class_id: 0,
        };
        let obs = CameraObservation::Car(CameraEstimate {
            estimate: Estimate {
                detection: Some(detection),
                ..frame(2)
            },
            detection,
            distance: Meters(2.2),
        });
        let m = estimate_message(&obs, Source::WheelchairCamera, 1, 0, Meters(5.0));
        assert_eq!(m.observed, Observed::Car);
        assert_eq!(m.distance, 2.2);
        assert_eq!(m.detection, Some((40.0, 1.0)));
        assert_eq!(m.rates, None);
    }
}
