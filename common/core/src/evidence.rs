//! What each source has shown of the road beyond its newest sample.
//!
//! The decider judges a source's newest sample; this module keeps what that
//! alone would forget (docs/safety.md, "What the decider remembers"):
//!
//! * **every sample counts, not only the newest**: the nearest reading
//!   among a source's samples of the current tick and, within a window, of
//!   every other epoch than the newest sample's, each moved towards the
//!   wheelchair at the worst-case speed for its age, so that a second
//!   publisher's far samples on the same key cannot hide an honest close
//!   one (within one epoch a newer sample answers an older one, except that
//!   a clear observation does not answer a car seen within the window: a
//!   missed frame is not a car gone);
//! * **two epochs interleaving on one key** (A, B, A) are detected and
//!   counted: such a source may veto but supports no CROSS for a while;
//! * **a car outlives its leaving the view**: a source whose clear view
//!   reaches farther than the car it saw could have gone at the worst-case
//!   speed (the car slipped out of a camera's field, it did not leave its
//!   range) lost that car, not saw it leave: the car is kept as *lost*,
//!   moving towards the wheelchair at the worst-case speed, until a source
//!   sees a car where it may be;
//! * **a car outlives its source's silence**: the last place each source
//!   saw the car is kept after the source falls silent, moving towards the
//!   wheelchair at the worst-case speed, until a source that agreed with it
//!   while both reported (it covers that place) reports again. A source
//!   that contradicted it (read the car much farther) cannot clear it.
//!
//! Fixed-size state, no heap: it is part of the per-event path.

use crate::source::{PerSource, Source, SourceSet};
use crate::units::TimeNs;

/// Recent samples kept per source (a camera delivers 30 a second; the
/// window is at most a few of its periods).
const RECENT: usize = 8;

/// Another source's reading agrees with a car seen at `d` when it is at most
/// this factor farther, plus [`AGREE_SLACK_M`] (the drone camera reads up
/// to 0.4 m long on the recorded run; a cone that misses the car reads the
/// background, metres farther).
const AGREE_FACTOR: f64 = 1.25;
/// See [`AGREE_FACTOR`].
const AGREE_SLACK_M: f64 = 0.3;

/// How much farther than the worst-case speed allows a reading may lie
/// before it counts as the car lost rather than gone (m): the sensors' noise.
const LOST_SLACK_M: f64 = 0.3;

/// Whether a reading at `other` covers a car seen at `seen`: it saw the car
/// there or nearer, not the background behind it.
pub fn agrees(other: f64, seen: f64) -> bool {
    other <= seen * AGREE_FACTOR + AGREE_SLACK_M
}

/// The last place a source saw the car.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    /// Admitted time of the sample it rests on.
    pub time: TimeNs,
    /// The nearest distance the source read then (m).
    pub distance: f64,
    /// The sources that agreed with it on the last tick both were fresh:
    /// their reports stand for this place once its own source is silent.
    pub covered_by: SourceSet,
}

impl Placement {
    /// Where the car may be at `now`: moved towards the wheelchair at
    /// `worst_case_speed` since the sample (m, never below 0).
    pub fn worst_at(&self, now: TimeNs, worst_case_speed: f64) -> f64 {
        let age = now.saturating_since(self.time).max(0) as f64 * 1e-9;
        (self.distance - worst_case_speed * age).max(0.0)
    }
}

/// How far a car seen at `d0` at `t0` may be at `t` (m).
fn reach(t0: TimeNs, d0: f64, t: TimeNs, worst_case_speed: f64) -> f64 {
    d0 + worst_case_speed * t.saturating_since(t0).max(0) as f64 * 1e-9 + LOST_SLACK_M
}

#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct SourceEvidence {
    /// Ring of (admitted time, raw distance, epoch, clear), newest at `next - 1`.
    recent: [(TimeNs, f64, u64, bool); RECENT],
    /// Whether the newest sample is a clear observation.
    newest_clear: bool,
    len: usize,
    next: usize,
    /// The epoch of the newest sample and the one before it.
    epoch: Option<u64>,
    previous_epoch: Option<u64>,
    /// Admitted time of the last sample that went back to the previous epoch.
    interleaved_at: Option<TimeNs>,
    placement: Option<Placement>,
    /// The car the source lost (admitted time, distance then).
    lost: Option<(TimeNs, f64)>,
}

impl SourceEvidence {
    /// The newest sample, if any.
    fn newest(&self) -> Option<(TimeNs, f64, u64, bool)> {
        (self.len > 0).then(|| self.recent[(self.next + RECENT - 1) % RECENT])
    }

    /// Marks the newest car lost when a clear observation of its epoch
    /// covers farther than the car could have gone; a car read again where
    /// the lost one may be is found again.
    fn track_lost(&mut self, t: TimeNs, d: f64, epoch: u64, clear: bool, v: f64) {
        if let Some((t0, d0)) = self.lost {
            if !clear && d <= reach(t0, d0, t, v) {
                self.lost = None;
            }
        }
        if let Some((t0, d0, e0, was_clear)) = self.newest() {
            if clear && e0 == epoch && !was_clear && d > reach(t0, d0, t, v) {
                self.lost = Some(match self.lost {
                    Some(l) if l.1 - v * t.saturating_since(l.0) as f64 * 1e-9 < d0 => l,
                    _ => (t0, d0),
                });
            }
        }
    }
}

/// Per-source memory; see the module documentation.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Evidence {
    sources: PerSource<SourceEvidence>,
}

impl Evidence {
    /// Records an admitted sample of `s` (admitted time `t`, raw distance
    /// `d` — for a clear observation the range it saw clear — sender epoch
    /// `epoch`). Returns whether it went back to the epoch before the
    /// current one (two publishers interleaving).
    pub fn record(
        &mut self,
        s: Source,
        epoch: u64,
        t: TimeNs,
        d: f64,
        clear: bool,
        worst_case_speed: f64,
    ) -> bool {
        let e = &mut self.sources[s];
        e.track_lost(t, d, epoch, clear, worst_case_speed);
        e.recent[e.next] = (t, d, epoch, clear);
        e.newest_clear = clear;
        e.next = (e.next + 1) % RECENT;
        e.len = (e.len + 1).min(RECENT);
        let back = e.epoch != Some(epoch) && e.previous_epoch == Some(epoch);
        if e.epoch != Some(epoch) {
            e.previous_epoch = e.epoch;
            e.epoch = Some(epoch);
        }
        if back {
            e.interleaved_at = Some(t);
        }
        back
    }

    /// The nearest place a sample of `s` puts the car at `now`: its raw
    /// distance moved towards the wheelchair at `worst_case_speed` for its
    /// age, over the samples admitted after `tick_start` and, within
    /// `window_ns` before `now`, those of another epoch than the newest and,
    /// when the newest is a clear observation, the cars. Returns that
    /// distance, the sample's admitted time and whether it is a clear one.
    pub fn nearest_recent(
        &self,
        s: Source,
        now: TimeNs,
        tick_start: TimeNs,
        window_ns: i64,
        worst_case_speed: f64,
    ) -> Option<(f64, TimeNs, bool)> {
        let e = &self.sources[s];
        let newest_epoch = e.epoch?;
        e.recent[..e.len]
            .iter()
            .filter(|&&(t, _, epoch, clear)| {
                let age = now.saturating_since(t).max(0);
                let unanswered = epoch != newest_epoch || (e.newest_clear && !clear);
                t > tick_start || (unanswered && age <= window_ns)
            })
            .map(|&(t, d, _, clear)| {
                let age = now.saturating_since(t).max(0) as f64 * 1e-9;
                ((d - worst_case_speed * age).max(0.0), t, clear)
            })
            .reduce(|a, b| if b.0 < a.0 { b } else { a })
    }

    /// The raw distance of the sample of `s` admitted at `t`, if kept.
    pub fn raw_at(&self, s: Source, t: TimeNs) -> Option<f64> {
        let e = &self.sources[s];
        e.recent[..e.len].iter().find(|x| x.0 == t).map(|x| x.1)
    }

    /// Whether `s` went back to an earlier epoch within `hold_ns` before `now`.
    pub fn interleaving(&self, s: Source, now: TimeNs, hold_ns: i64) -> bool {
        self.sources[s]
            .interleaved_at
            .is_some_and(|t| now.saturating_since(t) <= hold_ns)
    }

    /// Places the car as each fresh source sees it on this tick: `seen[s]`
    /// is `(admitted time of the newest sample, nearest raw distance)` for
    /// every fresh source `s`. Each placement records which other fresh
    /// sources agree with it.
    pub fn place(&mut self, seen: &PerSource<Option<(TimeNs, f64)>>) {
        for s in Source::ALL {
            let Some((time, distance)) = seen[s] else {
                continue;
            };
            let covered_by = Source::ALL
                .into_iter()
                .filter(|&b| b != s)
                .filter(|&b| seen[b].is_some_and(|(_, db)| agrees(db, distance)))
                .fold(SourceSet::EMPTY, SourceSet::with);
            self.sources[s].placement = Some(Placement {
                time,
                distance,
                covered_by,
            });
        }
    }

    /// The placement of a source that is not in `fresh` and that no fresh
    /// source covers: a car it saw and nobody has answered for since.
    pub fn unanswered(&self, s: Source, fresh: SourceSet) -> Option<Placement> {
        if fresh.contains(s) {
            return None;
        }
        self.sources[s]
            .placement
            .filter(|p| p.covered_by.iter().all(|b| !fresh.contains(b)))
    }

    /// The car `s` lost, as a placement nobody covers, if it is still lost.
    pub fn lost(&self, s: Source) -> Option<Placement> {
        self.sources[s].lost.map(|(time, distance)| Placement {
            time,
            distance,
            covered_by: SourceSet::EMPTY,
        })
    }

    /// A source other than the one that lost it sees a car, after the loss,
    /// where the lost car may be (`cars`: per fresh source its newest car
    /// reading, admitted time and distance): it accounts for it now.
    pub fn find_lost(&mut self, cars: &PerSource<Option<(TimeNs, f64)>>, v: f64) {
        for s in Source::ALL {
            let Some((t0, d0)) = self.sources[s].lost else {
                continue;
            };
            let found = Source::ALL
                .into_iter()
                .filter(|&b| b != s)
                .any(|b| cars[b].is_some_and(|(t, d)| t > t0 && d <= reach(t0, d0, t, v)));
            if found {
                self.sources[s].lost = None;
            }
        }
    }

    /// Forgets everything about `s` (a clock fault, an unsynchronised remote
    /// clock): its stamps can no longer be compared with the others.
    pub fn forget(&mut self, s: Source) {
        self.sources[s] = SourceEvidence::default();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ms(t: i64) -> TimeNs {
        TimeNs(t * 1_000_000)
    }

    #[test]
    fn a_far_sample_after_a_close_one_cannot_hide_it() {
        let mut e = Evidence::default();
        e.record(Source::Range, 1, ms(0), 0.3, false, 3.5);
        e.record(Source::Range, 2, ms(1), 6.0, false, 3.5);
        let (n, at, _) = e
            .nearest_recent(Source::Range, ms(30), ms(20), 150_000_000, 3.5)
            .unwrap();
        assert!((n - (0.3 - 3.5 * 0.030)).abs() < 1e-9, "{n}");
        assert_eq!(at, ms(0));
        // Outside the window the other epoch's sample no longer counts, and
        // the newest is not of this tick.
        assert!(e
            .nearest_recent(Source::Range, ms(160), ms(150), 150_000_000, 3.5)
            .is_none());
        // Within one epoch a newer sample answers an older one, except in
        // the same tick: both count there.
        let mut e = Evidence::default();
        e.record(Source::Range, 1, ms(0), 0.3, false, 3.5);
        e.record(Source::Range, 1, ms(100), 6.0, false, 3.5);
        assert!(e
            .nearest_recent(Source::Range, ms(110), ms(100), 150_000_000, 3.5)
            .is_none());
        e.record(Source::Range, 1, ms(112), 0.4, false, 3.5);
        e.record(Source::Range, 1, ms(115), 6.0, false, 3.5);
        let (n, at, _) = e
            .nearest_recent(Source::Range, ms(120), ms(110), 150_000_000, 0.0)
            .unwrap();
        assert_eq!((n, at), (0.4, ms(112)));
        // A clear observation does not answer a car of the window.
        e.record(Source::Range, 1, ms(140), 6.0, true, 3.5);
        let (n, at, clear) = e
            .nearest_recent(Source::Range, ms(150), ms(140), 100_000_000, 0.0)
            .unwrap();
        assert_eq!((n, at, clear), (0.4, ms(112), false));
    }

    #[test]
    fn two_epochs_interleaving_are_detected_and_counted_a_restart_is_not() {
        let mut e = Evidence::default();
        assert!(!e.record(Source::Range, 1, ms(0), 1.0, false, 3.5));
        assert!(!e.record(Source::Range, 2, ms(100), 1.0, false, 3.5)); // a restart
        assert!(!e.record(Source::Range, 2, ms(200), 1.0, false, 3.5));
        assert!(!e.interleaving(Source::Range, ms(200), 1_000_000_000));
        assert!(e.record(Source::Range, 1, ms(201), 6.0, false, 3.5)); // back to epoch 1
        assert!(e.record(Source::Range, 2, ms(300), 1.0, false, 3.5));
        assert!(e.interleaving(Source::Range, ms(900), 1_000_000_000));
        assert!(!e.interleaving(Source::Range, ms(1400), 1_000_000_000));
        assert!(!e.interleaving(Source::WheelchairCamera, ms(300), 1_000_000_000));
    }

    #[test]
    fn a_silent_source_keeps_its_car_until_a_covering_source_reports() {
        let mut e = Evidence::default();
        let mut seen = PerSource([None; 3]);
        // The camera sees 0.3 m; the RSU reads the wall at 6 m (contradicts);
        // the drone sees 0.4 m (agrees).
        seen[Source::WheelchairCamera] = Some((ms(0), 0.3));
        seen[Source::Range] = Some((ms(0), 6.0));
        seen[Source::DroneCamera] = Some((ms(0), 0.4));
        e.place(&seen);
        let only_rsu = SourceSet::EMPTY.with(Source::Range);
        let p = e.unanswered(Source::WheelchairCamera, only_rsu).unwrap();
        assert_eq!(p.distance, 0.3);
        assert_eq!(p.worst_at(ms(1000), 3.5), 0.0);
        // The drone agreed: while it reports, the camera's car is its to answer.
        let with_drone = only_rsu.with(Source::DroneCamera);
        assert!(e.unanswered(Source::WheelchairCamera, with_drone).is_none());
        // A fresh source's own samples speak for it.
        assert!(e
            .unanswered(Source::WheelchairCamera, SourceSet::ALL)
            .is_none());
        // Nearer readings cover the RSU's wall: they would see a car before it.
        let p = e.unanswered(Source::Range, SourceSet::EMPTY).unwrap();
        assert_eq!(
            p.covered_by,
            SourceSet::EMPTY
                .with(Source::WheelchairCamera)
                .with(Source::DroneCamera)
        );
    }

    #[test]
    fn a_reading_farther_than_the_car_could_go_loses_it_until_it_is_seen_again() {
        let mut e = Evidence::default();
        e.record(Source::DroneCamera, 1, ms(0), 1.0, false, 3.5);
        // 100 ms later clear to 1.6 m is within reach (1.0 + 0.35 + 0.3):
        // the car may have left the range.
        e.record(Source::DroneCamera, 1, ms(100), 1.6, true, 3.5);
        assert!(e.lost(Source::DroneCamera).is_none());
        e.record(Source::DroneCamera, 1, ms(133), 1.0, false, 3.5);
        // Clear to 5 m 33 ms later: the car left the field, not the range.
        e.record(Source::DroneCamera, 1, ms(166), 5.0, true, 3.5);
        let l = e.lost(Source::DroneCamera).unwrap();
        assert_eq!((l.time, l.distance), (ms(133), 1.0));
        // The wheelchair camera sees a car at 1.2 m: found.
        let mut cars = PerSource([None; 3]);
        cars[Source::WheelchairCamera] = Some((ms(250), 1.2));
        e.find_lost(&cars, 3.5);
        assert!(e.lost(Source::DroneCamera).is_none());
        // A car reading farther (the RSU's background) loses nothing.
        e.record(Source::Range, 1, ms(0), 1.0, false, 3.5);
        e.record(Source::Range, 1, ms(100), 10.0, false, 3.5);
        assert!(e.lost(Source::Range).is_none());
        // A clear view of a camera loses the car it saw at 0.3 m.
        e.record(Source::WheelchairCamera, 1, ms(300), 0.3, false, 3.5);
        e.record(Source::WheelchairCamera, 1, ms(333), 1.5, true, 3.5);
        assert!(e.lost(Source::WheelchairCamera).is_some());
        // Its own reading near the lost car finds it again.
        e.record(Source::WheelchairCamera, 1, ms(366), 0.5, false, 3.5);
        assert!(e.lost(Source::WheelchairCamera).is_none());
    }

    #[test]
    fn agreement_is_one_sided_towards_nearer() {
        assert!(agrees(0.2, 1.0));
        assert!(agrees(1.5, 1.0));
        assert!(!agrees(6.0, 0.3));
    }
}
