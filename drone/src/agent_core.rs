//! The drone agent without its transport: a camera estimate in, the
//! estimate with approach speed and acceleration out. A clear observation
//! (no car within the camera's range) is forwarded as clear, without rates,
//! and restarts the kinematics estimator: the next car is a new run whose
//! speed starts unknown.
//!
//! Live, [`DroneCore::on_payload`] decodes a payload from the drone camera's
//! estimate key, records it as a [`DroneInputEvent`] and applies it;
//! offline, [`replay`] applies the recorded events through the same
//! [`DroneCore::apply`]. No clock is read: the caller passes `now`, which
//! also stamps `published_ns`.
//!
//! Not here: Zenoh, files, the camera pipeline (a process of its own).

use crossing_core::kinematics::{EstimatorConfig, KinematicsEstimator};
use crossing_core::policy::Observed;
use crossing_core::units::{Meters, TimeNs};
use crossing_core::Source;
use crossing_record::record::DroneInputEvent;
use crossing_wire::wire::{self, DecodeCounters, DecodeError, DistanceEstimate};
use serde::Serialize;
use std::collections::BTreeMap;

/// Where the core's results go.
pub trait Outputs {
    /// An estimate to publish on the drone's estimate key.
    fn estimate(&mut self, e: &DistanceEstimate);
    /// An event to append to the input recording.
    fn input(&mut self, e: &DroneInputEvent);
}

/// Counters of the drone's core, for the status key and `status.json`.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct DroneStatus {
    /// Payloads received.
    pub received: u64,
    /// Estimates produced for publication (cars and clear observations).
    pub produced: u64,
    /// Of those, clear observations.
    pub clear_forwarded: u64,
    /// Refused payloads by reason.
    pub refused: BTreeMap<&'static str, u64>,
    /// Samples the estimator refused (e.g. too close in time).
    pub estimator_refused: u64,
    /// Inputs not newer than the last one forwarded (duplicates, reordering).
    pub out_of_order: u64,
}

/// The drone's forwarding logic; see the module docs.
#[derive(Debug, Clone)]
pub struct DroneCore {
    epoch: u64,
    seq: u64,
    estimator: KinematicsEstimator,
    last_input_ns: Option<i64>,
    refused: DecodeCounters,
    status: DroneStatus,
}

impl DroneCore {
    /// A core whose published estimates carry `epoch`.
    pub fn new(epoch: u64) -> Self {
        DroneCore {
            epoch,
            seq: 0,
            estimator: KinematicsEstimator::new(EstimatorConfig::published(Source::DroneCamera)),
            last_input_ns: None,
            refused: DecodeCounters::default(),
            status: DroneStatus::default(),
        }
    }

    /// Decodes, records and applies one payload from the camera estimate key.
    pub fn on_payload(&mut self, bytes: &[u8], now: TimeNs, out: &mut impl Outputs) {
        let event = match wire::decode::<DistanceEstimate>(bytes).and_then(|e| {
            if e.source == Source::DroneCamera {
                Ok(e)
            } else {
                Err(DecodeError::WrongKind)
            }
        }) {
            Ok(estimate) => DroneInputEvent::Estimate {
                now_ns: now.0,
                estimate,
            },
            Err(e) => DroneInputEvent::Refused {
                now_ns: now.0,
                reason: e.name().to_owned(),
                bytes: bytes.len(),
            },
        };
        out.input(&event);
        if let Some(e) = self.apply(&event) {
            out.estimate(&e);
        }
    }

    /// Applies one event: the only place inputs become published estimates.
    pub fn apply(&mut self, event: &DroneInputEvent) -> Option<DistanceEstimate> {
        self.status.received += 1;
        let (now_ns, input) = match event {
            DroneInputEvent::Refused { reason, .. } => {
                if let Some(e) = DecodeError::ALL.iter().find(|e| e.name() == reason) {
                    self.refused.count(*e);
                }
                return None;
            }
            DroneInputEvent::Estimate { now_ns, estimate } => (*now_ns, estimate),
        };
        if self.last_input_ns.is_some_and(|t| input.time_ns <= t) {
            self.status.out_of_order += 1;
            return None;
        }
        self.last_input_ns = Some(input.time_ns);
        if input.observed == Observed::Clear {
            self.estimator =
                KinematicsEstimator::new(EstimatorConfig::published(Source::DroneCamera));
            self.status.clear_forwarded += 1;
            return Some(self.produce(now_ns, input, None));
        }
        let rates = match input.rates {
            Some(r) => r,
            None => match self
                .estimator
                .push(TimeNs(input.time_ns), Meters(input.distance))
            {
                Ok(k) => (k.speed.0, k.acceleration.0),
                Err(_) => {
                    self.status.estimator_refused += 1;
                    return None;
                }
            },
        };
        Some(self.produce(now_ns, input, Some(rates)))
    }

    /// The drone's estimate of `input` (its own epoch and sequence).
    fn produce(
        &mut self,
        now_ns: i64,
        input: &DistanceEstimate,
        rates: Option<(f64, f64)>,
    ) -> DistanceEstimate {
        let out = DistanceEstimate {
            source: Source::DroneCamera,
            epoch: self.epoch,
            seq: self.seq,
            time_ns: input.time_ns,
            published_ns: now_ns,
            distance: input.distance,
            rates,
            detection: input.detection,
            observed: input.observed,
        };
        self.seq += 1;
        self.status.produced += 1;
        out
    }

    /// What has been counted so far.
    pub fn status(&self) -> DroneStatus {
        DroneStatus {
            refused: DecodeError::ALL
                .iter()
                .filter(|e| self.refused.get(**e) > 0)
                .map(|e| (e.name(), self.refused.get(*e)))
                .collect(),
            ..self.status.clone()
        }
    }
}

/// Replays a drone input recording: the estimates the drone published.
pub fn replay(events: &[DroneInputEvent], epoch: u64) -> (Vec<DistanceEstimate>, DroneStatus) {
    let mut core = DroneCore::new(epoch);
    let out = events.iter().filter_map(|e| core.apply(e)).collect();
    (out, core.status())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Default)]
    struct Collect {
        estimates: Vec<DistanceEstimate>,
        inputs: Vec<DroneInputEvent>,
    }
    impl Outputs for Collect {
        fn estimate(&mut self, e: &DistanceEstimate) {
            self.estimates.push(*e);
        }
        fn input(&mut self, e: &DroneInputEvent) {
            self.inputs.push(e.clone());
        }
    }

    fn camera(seq: u64, t_ms: i64, d: f64) -> Vec<u8> {
        wire::encode(&DistanceEstimate {
            source: Source::DroneCamera,
            epoch: 7,
            seq,
            time_ns: t_ms * 1_000_000,
            published_ns: 0,
            distance: d,
            rates: None,
            detection: Some((40.0, 0.9)),
            observed: Observed::Car,
        })
    }

    #[test]
    fn an_approaching_car_gets_a_positive_speed_and_the_drones_own_epoch() {
        let mut core = DroneCore::new(42);
        let mut out = Collect::default();
        for i in 0..30u64 {
            let t = i as i64 * 33;
            core.on_payload(
                &camera(i, t, 10.0 - 0.033 * i as f64),
                TimeNs(t * 1_000_000),
                &mut out,
            );
        }
        let last = out.estimates.last().unwrap();
        assert_eq!(last.epoch, 42);
        assert_eq!(last.seq as usize, out.estimates.len() - 1);
        let (v, _) = last.rates.unwrap();
        assert!((v - 1.0).abs() < 0.1, "speed {v}");
    }

    fn clear(seq: u64, t_ms: i64, r: f64) -> Vec<u8> {
        wire::encode(&DistanceEstimate {
            source: Source::DroneCamera,
            epoch: 7,
            seq,
            time_ns: t_ms * 1_000_000,
            published_ns: 0,
            distance: r,
            rates: None,
            detection: None,
            observed: Observed::Clear,
        })
    }

    #[test]
    fn a_clear_observation_is_forwarded_clear_and_restarts_the_estimator() {
        let mut core = DroneCore::new(5);
        let mut out = Collect::default();
        let mut t = 0i64;
        for i in 0..20u64 {
            t = i as i64 * 33;
            let d = 8.0 - 0.066 * i as f64;
            core.on_payload(&camera(i, t, d), TimeNs(t * 1_000_000), &mut out);
        }
        assert!(out.estimates.last().unwrap().rates.unwrap().0 > 1.5);
        t += 33;
        core.on_payload(&clear(20, t, 5.54), TimeNs(t * 1_000_000), &mut out);
        let c = *out.estimates.last().unwrap();
        assert_eq!(c.observed, Observed::Clear);
        assert_eq!((c.rates, c.detection, c.distance), (None, None, 5.54));
        assert_eq!((c.epoch, c.seq as usize), (5, out.estimates.len() - 1));
        assert_eq!(core.status().clear_forwarded, 1);
        assert_eq!(core.status().produced as usize, out.estimates.len());
        // The next car starts a new run: what a fresh core makes of it.
        t += 33;
        core.on_payload(&camera(21, t, 3.0), TimeNs(t * 1_000_000), &mut out);
        let mut fresh = DroneCore::new(5);
        let mut fresh_out = Collect::default();
        fresh.on_payload(&camera(21, t, 3.0), TimeNs(t * 1_000_000), &mut fresh_out);
        let next = out.estimates.last().unwrap();
        assert_eq!(next.observed, Observed::Car);
        assert_eq!(next.rates, fresh_out.estimates[0].rates);
        let (replayed, _) = replay(&out.inputs, 5);
        assert_eq!(replayed, out.estimates, "clear observations replay");
    }

    #[test]
    fn a_recording_without_observed_loads_as_cars() {
        let event = DroneInputEvent::Estimate {
            now_ns: 5,
            estimate: wire::decode(&camera(0, 4, 3.0)).unwrap(),
        };
        let mut v = serde_json::to_value(&event).unwrap();
        let old = v["estimate"].as_object_mut().expect("an estimate event");
        assert!(old.remove("observed").is_some(), "{old:?}");
        let e: DroneInputEvent = serde_json::from_value(v).expect("an older line loads");
        assert_eq!(e, event, "observed defaults to car");
        let (out, _) = replay(&[e], 0);
        assert_eq!(out[0].observed, Observed::Car);
    }

    #[test]
    fn reordered_duplicate_and_malformed_inputs_are_counted_not_forwarded() {
        let mut core = DroneCore::new(1);
        let mut out = Collect::default();
        core.on_payload(&camera(2, 100, 5.0), TimeNs(0), &mut out);
        core.on_payload(&camera(2, 100, 5.0), TimeNs(1), &mut out);
        core.on_payload(&camera(1, 50, 5.0), TimeNs(2), &mut out);
        core.on_payload(b"\x01\x01garbage", TimeNs(3), &mut out);
        let mut other = wire::decode::<DistanceEstimate>(&camera(3, 200, 5.0)).unwrap();
        other.source = Source::Range;
        core.on_payload(&wire::encode(&other), TimeNs(4), &mut out);
        let s = core.status();
        assert_eq!(out.estimates.len(), 1);
        assert_eq!(s.out_of_order, 2);
        assert_eq!(s.refused.values().sum::<u64>(), 2);
        assert_eq!(s.refused["wrong_kind"], 1);
        assert_eq!(out.inputs.len(), 5, "every input recorded");
    }

    #[test]
    fn the_recorded_inputs_replay_to_the_published_estimates() {
        let mut core = DroneCore::new(9);
        let mut out = Collect::default();
        for i in 0..50u64 {
            let t = i as i64 * 30;
            let bytes = if i == 20 {
                b"x".to_vec()
            } else {
                camera(i, t, 8.0 - 0.02 * i as f64)
            };
            core.on_payload(&bytes, TimeNs(t * 1_000_000 + 3), &mut out);
        }
        let (replayed, status) = replay(&out.inputs, 9);
        assert_eq!(replayed, out.estimates);
        assert_eq!(status, core.status());
    }
}
