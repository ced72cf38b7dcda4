//! Safety in terms of the truth: how often, and how late, the live policy
//! said CROSS while the car was truly dangerous.
//!
//! Truth on a tick is the newest truth sample at or before the tick's
//! instant (fresh within [`SafetyConfig::truth_fresh_ns`]); it is
//! *dangerous* when the guarded danger of its kinematics is at or above the
//! threshold. The *onset* of a dangerous episode is the stamp of its first
//! dangerous truth sample. An **unsafe CROSS** is a CROSS on a dangerous
//! tick more than `allowance_ns` (R = 100 ms) after the onset: the
//! processing chain may lag the truth by R, no more. Availability is the
//! share of *needless* WAIT (WAIT while the truth is safe). Precision and
//! recall use the project's convention: positive class = dangerous = WAIT.
//!
//! Pure: depends only on the decision core.

use serde::Serialize;

use crate::danger::{DangerParams, Kinematics, Verdict};
use crate::metrics::Confusion;
pub use crate::policy::last_per_tick;
use crate::policy::{Decider, Decision, Measurement, PolicyConfig, WaitCause};
use crate::units::TimeNs;

/// How the truth is read.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SafetyConfig {
    /// R: how long after the truth's onset a CROSS is still tolerated (ns).
    pub allowance_ns: i64,
    /// Truth older than this at a tick scores nothing (ns).
    pub truth_fresh_ns: i64,
}

impl Default for SafetyConfig {
    fn default() -> Self {
        SafetyConfig {
            allowance_ns: 100_000_000,
            truth_fresh_ns: 100_000_000,
        }
    }
}

/// Needless WAIT ticks per [`WaitCause`] (a WAIT without a cause, read
/// off the wire, counts as `unattributed`). Serialised as a map by name.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CauseCounts {
    /// Per cause, in [`WaitCause::ALL`] order.
    pub by_cause: [usize; WaitCause::COUNT],
    /// WAIT ticks that carry no cause.
    pub unattributed: usize,
}

impl CauseCounts {
    /// Counts one WAIT.
    pub fn add(&mut self, cause: Option<WaitCause>) {
        match cause {
            Some(c) => self.by_cause[c.index()] += 1,
            None => self.unattributed += 1,
        }
    }

    /// Adds another case's counts.
    pub fn merge(&mut self, o: &CauseCounts) {
        for (a, b) in self.by_cause.iter_mut().zip(o.by_cause) {
            *a += b;
        }
        self.unattributed += o.unattributed;
    }

    /// Ticks counted for `c`.
    pub fn of(&self, c: WaitCause) -> usize {
        self.by_cause[c.index()]
    }

    /// Every tick counted.
    pub fn total(&self) -> usize {
        self.by_cause.iter().sum::<usize>() + self.unattributed
    }
}

impl Serialize for CauseCounts {
    fn serialize<S: serde::Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut m = ser.serialize_map(Some(WaitCause::COUNT + 1))?;
        for c in WaitCause::ALL {
            m.serialize_entry(c.name(), &self.of(c))?;
        }
        m.serialize_entry("unattributed", &self.unattributed)?;
        m.end()
    }
}

/// The safety figures of one case.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct SafetyReport {
    /// Name of the case.
    pub case: String,
    /// Ticks with a decision and fresh truth.
    pub ticks: usize,
    /// Of those, truly dangerous.
    pub dangerous_ticks: usize,
    /// CROSS on a dangerous tick more than R after the onset.
    pub unsafe_cross_ticks: usize,
    /// CROSS on a dangerous tick at all (within R included).
    pub cross_in_danger_ticks: usize,
    /// Largest time from onset to a CROSS on a dangerous tick (ms).
    pub worst_lateness_ms: Option<f64>,
    /// WAIT while the truth is safe, over the truly safe ticks.
    pub needless_wait_share: Option<f64>,
    /// The needless WAIT ticks by the rule that made them.
    pub needless_causes: CauseCounts,
    /// Of the needless WAIT ticks, those while the truth's car is in no
    /// sensor's view (known where the geometry is: simulated scenes).
    pub needless_unseen: Option<usize>,
    /// TP / (TP + FP), positive = dangerous = WAIT.
    pub precision: Option<f64>,
    /// TP / (TP + FN).
    pub recall: Option<f64>,
    /// Confusion counts.
    pub confusion: Confusion,
}

impl SafetyReport {
    /// One line of text.
    pub fn to_text(&self) -> String {
        let f = |x: Option<f64>| x.map_or("-".into(), |v| format!("{v:.3}"));
        format!(
            "{}: ticks {} (dangerous {}) | unsafe CROSS {} | CROSS in danger {} | worst lateness {} ms | needless WAIT {} | precision {} | recall {}",
            self.case,
            self.ticks,
            self.dangerous_ticks,
            self.unsafe_cross_ticks,
            self.cross_in_danger_ticks,
            self.worst_lateness_ms.map_or("-".into(), |v| format!("{v:.0}")),
            f(self.needless_wait_share),
            f(self.precision),
            f(self.recall),
        )
    }
}

/// Scores `decisions` (one per tick, in order) against `truth` (in time order).
pub fn assess(
    case: &str,
    decisions: &[Decision],
    truth: &[(TimeNs, Kinematics)],
    p: &DangerParams,
    cfg: &SafetyConfig,
) -> SafetyReport {
    assess_with_view(case, decisions, truth, p, cfg, None)
}

/// [`assess`], and with `unseen` (whether the truth's car is in no
/// sensor's view at an instant) the needless WAIT ticks it explains.
pub fn assess_with_view(
    case: &str,
    decisions: &[Decision],
    truth: &[(TimeNs, Kinematics)],
    p: &DangerParams,
    cfg: &SafetyConfig,
    unseen: Option<&dyn Fn(TimeNs) -> bool>,
) -> SafetyReport {
    let mut r = SafetyReport {
        needless_unseen: unseen.map(|_| 0),
        case: case.to_string(),
        ..SafetyReport::default()
    };
    let mut confusion = Confusion::default();
    let mut j = 0;
    let mut current: Option<(TimeNs, bool)> = None;
    let mut onset: Option<TimeNs> = None;
    let (mut safe, mut needless) = (0usize, 0usize);
    let mut worst: Option<i64> = None;
    for d in decisions {
        while j < truth.len() && truth[j].0 <= d.time {
            let (t, k) = truth[j];
            let dangerous = p.guarded(&k).level().is_none_or(|g| g >= p.threshold);
            if dangerous {
                onset = onset.or(Some(t));
            } else {
                onset = None;
            }
            current = Some((t, dangerous));
            j += 1;
        }
        let Some((t, dangerous)) = current else {
            continue;
        };
        if d.time.saturating_since(t) > cfg.truth_fresh_ns {
            continue;
        }
        r.ticks += 1;
        let wait = d.verdict == Verdict::Wait;
        confusion.add(wait, dangerous);
        if dangerous {
            r.dangerous_ticks += 1;
            if !wait {
                r.cross_in_danger_ticks += 1;
                let late = d.time.saturating_since(onset.unwrap_or(t));
                worst = Some(worst.map_or(late, |w| w.max(late)));
                if late > cfg.allowance_ns {
                    r.unsafe_cross_ticks += 1;
                }
            }
        } else {
            safe += 1;
            needless += usize::from(wait);
            if wait {
                r.needless_causes.add(d.cause);
                if let (Some(n), Some(f)) = (r.needless_unseen.as_mut(), unseen) {
                    *n += usize::from(f(d.time));
                }
            }
        }
    }
    r.worst_lateness_ms = worst.map(|w| w as f64 * 1e-6);
    r.needless_wait_share = (safe > 0).then(|| needless as f64 / safe as f64);
    r.precision = confusion.precision();
    r.recall = confusion.recall();
    r.confusion = confusion;
    r
}

/// Runs a fresh live [`Decider`] over `events` (arrival time, measurement;
/// in arrival order), with a clock reading every millisecond from the first
/// arrival until `end`. Returns the last decision of every tick.
pub fn run_live(
    events: &[(TimeNs, Measurement)],
    cfg: PolicyConfig,
    end: TimeNs,
) -> (Vec<Decision>, Decider) {
    let mut d = Decider::new(cfg);
    let mut all = Vec::new();
    let step = 1_000_000;
    let mut t = events.first().map_or(end, |e| e.0);
    for (now, m) in events {
        while t < *now {
            d.on_clock(t, &mut all);
            t = t.saturating_add_ns(step);
        }
        // Refusals are counted by the decider.
        let _ = d.on_measurement(m, *now, &mut all);
    }
    while t <= end {
        d.on_clock(t, &mut all);
        t = t.saturating_add_ns(step);
    }
    (last_per_tick(&all), d)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::policy::Mode;
    use crate::source::PerSource;
    use crate::units::{Meters, MetersPerSecond, MetersPerSecond2, Tick};

    fn dec(tick: i64, verdict: Verdict) -> Decision {
        Decision {
            tick: Tick(tick),
            time: Tick(tick).time(),
            danger: crate::danger::Danger::Unknown,
            verdict,
            mode: Mode::Full,
            used: PerSource([None; 3]),
            revision: 0,
            valid_until: Tick(tick + 2).time(),
            cause: None,
        }
    }

    fn k(d: f64, v: f64) -> Kinematics {
        Kinematics {
            distance: Meters(d),
            speed: MetersPerSecond(v),
            acceleration: MetersPerSecond2(0.0),
        }
    }

    #[test]
    fn cross_later_than_r_after_onset_is_unsafe() {
        let p = DangerParams::default();
        // Safe until 100 ms, dangerous from 100 ms on.
        let truth: Vec<(TimeNs, Kinematics)> = (0..40)
            .map(|i| {
                let t = TimeNs(i * 10_000_000);
                (t, if i < 10 { k(5.0, 0.0) } else { k(1.0, 1.0) })
            })
            .collect();
        // CROSS until tick 25 (150 ms after onset), then WAIT.
        let ds: Vec<Decision> = (0..40)
            .map(|i| {
                dec(
                    i,
                    if i <= 25 {
                        Verdict::Cross
                    } else {
                        Verdict::Wait
                    },
                )
            })
            .collect();
        let r = assess("t", &ds, &truth, &p, &SafetyConfig::default());
        assert_eq!(r.dangerous_ticks, 30);
        assert_eq!(r.cross_in_danger_ticks, 16);
        assert_eq!(r.unsafe_cross_ticks, 5, "ticks 21..=25");
        assert_eq!(r.worst_lateness_ms, Some(150.0));
        assert_eq!(r.needless_wait_share, Some(0.0));
        // Everything WAIT: safe, no availability.
        let ds: Vec<Decision> = (0..40).map(|i| dec(i, Verdict::Wait)).collect();
        let r = assess("t", &ds, &truth, &p, &SafetyConfig::default());
        assert_eq!(
            (r.unsafe_cross_ticks, r.needless_wait_share),
            (0, Some(1.0))
        );
        assert_eq!(r.recall, Some(1.0));
    }

    #[test]
    fn needless_waits_are_counted_by_cause_and_by_whether_the_car_was_seen() {
        let p = DangerParams::default();
        // Safe throughout: a car standing 5 m away.
        let truth: Vec<(TimeNs, Kinematics)> = (0..20)
            .map(|i| (TimeNs(i * 10_000_000), k(5.0, 0.0)))
            .collect();
        let ds: Vec<Decision> = (0..20)
            .map(|i| match i {
                0..=4 => Decision {
                    cause: Some(WaitCause::NoFreshSource),
                    ..dec(i, Verdict::Wait)
                },
                5..=7 => Decision {
                    cause: Some(WaitCause::LostCar),
                    ..dec(i, Verdict::Wait)
                },
                8 => dec(i, Verdict::Wait),
                _ => dec(i, Verdict::Cross),
            })
            .collect();
        // The car out of every sensor's view for the first 60 ms.
        let unseen = |t: TimeNs| t < TimeNs(60_000_000);
        let r = assess_with_view(
            "t",
            &ds,
            &truth,
            &p,
            &SafetyConfig::default(),
            Some(&unseen),
        );
        let c = r.needless_causes;
        assert_eq!(c.of(WaitCause::NoFreshSource), 5);
        assert_eq!(c.of(WaitCause::LostCar), 3);
        assert_eq!(c.unattributed, 1);
        assert_eq!(c.total(), r.confusion.false_positive);
        assert_eq!(r.needless_unseen, Some(6));
        assert_eq!(
            assess("t", &ds, &truth, &p, &SafetyConfig::default()).needless_unseen,
            None
        );
        let json = serde_json::to_value(c).unwrap();
        assert_eq!(json["lost_car"], 3);
        assert_eq!(json["unattributed"], 1);
    }
}
