//! How far a remote robot's clock is from the wheelchair's: estimated from
//! NTP-style exchanges of four timestamps, with its drift, its uncertainty,
//! refusals of nonsense and detection of a step of the remote clock.
//!
//! One exchange: the wheelchair sends at `t1` (its clock), the remote
//! receives at `t2` and replies at `t3` (the remote's clock), the
//! wheelchair receives at `t4`. Then
//! `offset = ((t2 - t1) + (t3 - t4)) / 2` (remote minus local) and
//! `round trip = (t4 - t1) - (t3 - t2)`; the true offset lies within half
//! the round trip of the computed one, whatever the two path delays were.
//!
//! [`OffsetEstimator`] keeps a window of recent exchanges; its
//! [`ClockEstimate`] is the exchange with the smallest round trip, moved
//! forward in time by the drift (a least-squares slope through the
//! window's exchanges whose round trip is close to the best). Its uncertainty is half that
//! round trip plus a drift bound times the chosen exchange's age. A new
//! exchange whose offset disagrees with the estimate by far more than both
//! uncertainties is a step of the remote clock: the window restarts and the
//! source has no estimate until it has been re-estimated.
//!
//! [`ClockPolicy`] says when an estimate is good enough for a remote
//! source's samples to support CROSS. Pure arithmetic: no clock is read
//! here, every time is passed in.

use std::collections::VecDeque;

use serde::{Deserialize, Serialize};

use crate::units::{Nanos, TimeNs};

/// Exchanges kept in the window (about 16 s at the steady 1 Hz).
pub const WINDOW: usize = 16;
/// Exchanges needed since the last reset before there is an estimate: one
/// exchange could be an outlier that a step check cannot catch.
pub const MIN_SAMPLES: usize = 3;
/// Largest drift believed (ppm): a quartz clock is within ±100 ppm; a larger
/// slope between two exchanges is noise and is clipped.
pub const MAX_DRIFT_PPM: f64 = 500.0;
/// How fast the uncertainty grows with the chosen exchange's age while the
/// drift is tracked (ppm): the error left in the fitted slope.
pub const TRACKED_DRIFT_ERROR_PPM: f64 = 20.0;
/// The drift is tracked once the good exchanges span this long.
pub const MIN_DRIFT_SPAN: Nanos = Nanos(2_000_000_000);
/// A round trip longer than this is refused: the query timed out long ago,
/// and half of it would be a useless uncertainty.
pub const MAX_ROUND_TRIP: Nanos = Nanos(1_000_000_000);
/// A disagreement smaller than this is never a step (scheduling noise).
pub const STEP_FLOOR: Nanos = Nanos(2_000_000);

/// The four timestamps of one exchange.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Exchange {
    /// Local (wheelchair) clock when the query was sent.
    pub t1: TimeNs,
    /// Remote clock when the query was received.
    pub t2: TimeNs,
    /// Remote clock when the reply was sent.
    pub t3: TimeNs,
    /// Local clock when the reply was received.
    pub t4: TimeNs,
}

/// What one exchange measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct ClockSample {
    /// Local time of the reply's arrival (`t4`).
    pub at: TimeNs,
    /// Remote minus local clock.
    pub offset: Nanos,
    /// Round trip minus the remote's processing time.
    pub rtt: Nanos,
}

/// Why an exchange was refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ClockRefusal {
    /// `t4 < t1`: the reply came back before the query left.
    ReceivedBeforeSent,
    /// `t3 < t2`: the remote replied before it received the query.
    RepliedBeforeReceived,
    /// The remote's processing time exceeds the whole round trip.
    NegativeRoundTrip,
    /// A difference does not fit in 64 bits.
    Overflow,
    /// The round trip exceeds [`MAX_ROUND_TRIP`].
    RoundTripTooLong,
    /// The reply arrived (local clock) before the newest exchange in the
    /// window: the local clock stepped back, or replies crossed.
    OutOfOrder,
}

impl ClockRefusal {
    /// Every reason, in counter order.
    pub const ALL: [ClockRefusal; 6] = [
        ClockRefusal::ReceivedBeforeSent,
        ClockRefusal::RepliedBeforeReceived,
        ClockRefusal::NegativeRoundTrip,
        ClockRefusal::Overflow,
        ClockRefusal::RoundTripTooLong,
        ClockRefusal::OutOfOrder,
    ];
    /// Number of reasons.
    pub const COUNT: usize = Self::ALL.len();
    /// Position in [`ClockRefusal::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }
    /// Stable name (status, logs).
    pub fn name(self) -> &'static str {
        match self {
            ClockRefusal::ReceivedBeforeSent => "received_before_sent",
            ClockRefusal::RepliedBeforeReceived => "replied_before_received",
            ClockRefusal::NegativeRoundTrip => "negative_round_trip",
            ClockRefusal::Overflow => "overflow",
            ClockRefusal::RoundTripTooLong => "round_trip_too_long",
            ClockRefusal::OutOfOrder => "out_of_order",
        }
    }
}

impl Exchange {
    /// The offset and round trip this exchange measured, in widened
    /// arithmetic (no timestamp can overflow it), or why it is nonsense.
    pub fn sample(&self) -> Result<ClockSample, ClockRefusal> {
        let [t1, t2, t3, t4] = [self.t1, self.t2, self.t3, self.t4].map(|t| i128::from(t.0));
        if t4 < t1 {
            return Err(ClockRefusal::ReceivedBeforeSent);
        }
        if t3 < t2 {
            return Err(ClockRefusal::RepliedBeforeReceived);
        }
        let rtt = (t4 - t1) - (t3 - t2);
        if rtt < 0 {
            return Err(ClockRefusal::NegativeRoundTrip);
        }
        let offset = ((t2 - t1) + (t3 - t4)) / 2;
        let rtt = i64::try_from(rtt).map_err(|_| ClockRefusal::Overflow)?;
        let offset = i64::try_from(offset).map_err(|_| ClockRefusal::Overflow)?;
        if rtt > MAX_ROUND_TRIP.0 {
            return Err(ClockRefusal::RoundTripTooLong);
        }
        Ok(ClockSample {
            at: self.t4,
            offset: Nanos(offset),
            rtt: Nanos(rtt),
        })
    }
}

/// The current estimate of a remote clock: `remote = local + offset_at(local)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ClockEstimate {
    /// Local time of the chosen (smallest round trip) exchange.
    pub at: TimeNs,
    /// Remote minus local clock at `at`.
    pub offset: Nanos,
    /// Round trip of the chosen exchange.
    pub rtt: Nanos,
    /// Remote clock rate minus local (ppm): the offset grows by this many
    /// microseconds per second. 0 until tracked.
    pub drift_ppm: f64,
    /// Whether the drift was measured (the window spans [`MIN_DRIFT_SPAN`]).
    pub drift_tracked: bool,
    /// Local time of the newest exchange that entered the window.
    pub updated: TimeNs,
    /// Exchanges in the window.
    pub samples: u32,
}

/// Widened `a * ppm * 1e-6` in nanoseconds, saturating.
fn ppm_of(span_ns: i128, ppm: f64) -> i64 {
    let x = span_ns as f64 * ppm * 1e-6;
    if x.is_finite() {
        x.round().clamp(i64::MIN as f64, i64::MAX as f64) as i64
    } else {
        0
    }
}

impl ClockEstimate {
    /// How fast the uncertainty grows with age (ppm): the error left in a
    /// tracked drift, or the whole believable drift while it is not tracked.
    pub fn growth_ppm(&self) -> f64 {
        if self.drift_tracked {
            TRACKED_DRIFT_ERROR_PPM
        } else {
            MAX_DRIFT_PPM
        }
    }

    /// Remote minus local clock at local time `t` (drift applied).
    pub fn offset_at(&self, t: TimeNs) -> Nanos {
        let span = i128::from(t.0) - i128::from(self.at.0);
        Nanos(self.offset.0.saturating_add(ppm_of(span, self.drift_ppm)))
    }

    /// The bound on the error of [`ClockEstimate::offset_at`] at local time
    /// `t`: half the chosen round trip plus the drift bound times its age.
    pub fn uncertainty_at(&self, t: TimeNs) -> Nanos {
        let span = (i128::from(t.0) - i128::from(self.at.0)).abs();
        Nanos((self.rtt.0 / 2).saturating_add(ppm_of(span, self.growth_ppm())))
    }

    /// The uncertainty at the newest exchange.
    pub fn uncertainty(&self) -> Nanos {
        self.uncertainty_at(self.updated)
    }

    /// A remote stamp on the local clock (saturating).
    pub fn to_local(&self, remote: TimeNs) -> TimeNs {
        let guess = remote.saturating_add_ns(self.offset.0.saturating_neg());
        remote.saturating_add_ns(self.offset_at(guess).0.saturating_neg())
    }
}

/// What an exchange did to the estimator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ClockUpdate {
    /// Refused and counted; the estimate is unchanged.
    Refused(ClockRefusal),
    /// Entered the window.
    Accepted,
    /// Disagreed with the estimate by far more than the uncertainties: the
    /// remote clock stepped. The window restarted with this exchange; there
    /// is no estimate until [`MIN_SAMPLES`] exchanges agree again.
    Step {
        /// The new exchange's offset minus the old estimate's.
        jump: Nanos,
    },
}

/// Counters of the estimator, for the status.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct ClockCounters {
    /// Exchanges offered.
    pub exchanges: u64,
    /// Exchanges that entered the window.
    pub accepted: u64,
    /// Refusals, in [`ClockRefusal::ALL`] order.
    pub refused: [u64; ClockRefusal::COUNT],
    /// Steps of the remote clock detected.
    pub steps: u64,
}

/// The windowed min-round-trip estimator; see the module docs.
#[derive(Debug, Clone, Default)]
pub struct OffsetEstimator {
    window: VecDeque<ClockSample>,
    counters: ClockCounters,
}

impl OffsetEstimator {
    /// An estimator with no exchange yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Exchanges in the window (since the last step).
    pub fn len(&self) -> usize {
        self.window.len()
    }

    /// True before the first exchange, and right after a reset.
    pub fn is_empty(&self) -> bool {
        self.window.is_empty()
    }

    /// What has been counted.
    pub fn counters(&self) -> &ClockCounters {
        &self.counters
    }

    /// Takes one exchange.
    pub fn push(&mut self, x: &Exchange) -> ClockUpdate {
        self.counters.exchanges += 1;
        let s = match x.sample() {
            Ok(s) if self.window.back().is_some_and(|b| s.at < b.at) => {
                Err(ClockRefusal::OutOfOrder)
            }
            r => r,
        };
        let s = match s {
            Ok(s) => s,
            Err(r) => {
                self.counters.refused[r.index()] += 1;
                return ClockUpdate::Refused(r);
            }
        };
        if let Some(e) = self.estimate() {
            let jump = Nanos(s.offset.0.saturating_sub(e.offset_at(s.at).0));
            // Both errors are bounded (NTP: within half a round trip); a
            // disagreement twice their sum is not noise.
            let bound = e
                .uncertainty_at(s.at)
                .0
                .saturating_add(s.rtt.0 / 2)
                .saturating_mul(2)
                .saturating_add(STEP_FLOOR.0);
            if jump.abs().0 > bound {
                self.counters.steps += 1;
                self.window.clear();
                self.window.push_back(s);
                return ClockUpdate::Step { jump };
            }
        }
        if self.window.len() == WINDOW {
            self.window.pop_front();
        }
        self.window.push_back(s);
        self.counters.accepted += 1;
        ClockUpdate::Accepted
    }

    /// The current estimate, once [`MIN_SAMPLES`] exchanges agree.
    pub fn estimate(&self) -> Option<ClockEstimate> {
        if self.window.len() < MIN_SAMPLES {
            return None;
        }
        let best_of = |it: &mut dyn Iterator<Item = &ClockSample>| {
            it.min_by_key(|s| (s.rtt, std::cmp::Reverse(s.at))).copied()
        };
        let best = best_of(&mut self.window.iter())?;
        // The drift: a least-squares slope through the good exchanges (round
        // trip within twice the best plus 0.2 ms), once they span enough time
        // for scheduling noise to stop dominating it.
        let good_rtt = best.rtt.0.saturating_mul(2).saturating_add(200_000);
        let good = || self.window.iter().filter(move |s| s.rtt.0 <= good_rtt);
        let n = good().count();
        let (first, last) = (good().map(|s| s.at).min(), good().map(|s| s.at).max());
        let spans = matches!((first, last), (Some(a), Some(b)) if b.saturating_since(a) >= MIN_DRIFT_SPAN.0);
        let (drift_ppm, drift_tracked) = if n >= 4 && spans {
            // Relative to the chosen exchange, in seconds and microseconds:
            // small numbers, no loss of precision in f64.
            let pts: Vec<(f64, f64)> = good()
                .map(|s| {
                    let x = (i128::from(s.at.0) - i128::from(best.at.0)) as f64 * 1e-9;
                    let y = (i128::from(s.offset.0) - i128::from(best.offset.0)) as f64 * 1e-3;
                    (x, y)
                })
                .collect();
            let k = pts.len() as f64;
            let mx = pts.iter().map(|p| p.0).sum::<f64>() / k;
            let my = pts.iter().map(|p| p.1).sum::<f64>() / k;
            let sxx: f64 = pts.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
            let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
            let slope = sxy / sxx;
            if slope.is_finite() {
                (slope.clamp(-MAX_DRIFT_PPM, MAX_DRIFT_PPM), true)
            } else {
                (0.0, false)
            }
        } else {
            (0.0, false)
        };
        let updated = self.window.back().map_or(best.at, |s| s.at);
        Some(ClockEstimate {
            at: best.at,
            offset: best.offset,
            rtt: best.rtt,
            drift_ppm,
            drift_tracked,
            updated,
            samples: self.window.len() as u32,
        })
    }
}

/// When a remote source's clock counts as synchronised (`[policy.clock]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ClockPolicy {
    /// A remote source whose offset uncertainty exceeds this is veto-only
    /// (ms): its samples may make WAIT, never support CROSS.
    pub max_uncertainty_ms: f64,
    /// An estimate not refreshed by an exchange for this long expires (ms):
    /// the exchange is broken, and the remote clock may have stepped.
    pub max_estimate_age_ms: u32,
}

impl Default for ClockPolicy {
    fn default() -> Self {
        ClockPolicy {
            max_uncertainty_ms: 5.0,
            // Long enough that a partition healed within Zenoh's lease and
            // reconnection costs the drone its sync no longer than the link
            // itself (the fault lab's recovery bound is 1 s); the
            // uncertainty bound, which grows with the estimate's age, still
            // retires a stale estimate (20 ppm x 30 s = 0.6 ms).
            max_estimate_age_ms: 30_000,
        }
    }
}

/// Whether a remote source's clock is good enough for CROSS.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SyncState {
    /// No estimate (never exchanged, or re-estimating after a step).
    Unknown,
    /// Estimated within the bound: the source's samples count in full.
    Synced,
    /// Estimated, but the uncertainty exceeds `max_uncertainty_ms`.
    TooUncertain,
    /// No exchange for `max_estimate_age_ms`.
    Expired,
}

impl ClockPolicy {
    /// Refuses a bound that is not a finite positive number.
    pub fn is_valid(&self) -> bool {
        self.max_uncertainty_ms.is_finite()
            && self.max_uncertainty_ms > 0.0
            && self.max_estimate_age_ms > 0
    }

    /// The state of a remote clock at local time `now`.
    pub fn state(&self, e: Option<&ClockEstimate>, now: TimeNs) -> SyncState {
        let Some(e) = e else {
            return SyncState::Unknown;
        };
        if now.saturating_since(e.updated) > i64::from(self.max_estimate_age_ms) * 1_000_000 {
            return SyncState::Expired;
        }
        if e.uncertainty_at(now).as_ms() > self.max_uncertainty_ms {
            return SyncState::TooUncertain;
        }
        SyncState::Synced
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MS: i64 = 1_000_000;

    /// An exchange at local `t1` with the remote `offset` ahead, one-way
    /// delays `up` and `down`, and `proc` of remote processing (all ns).
    fn ex(t1: i64, offset: i64, up: i64, down: i64, proc: i64) -> Exchange {
        let t2 = t1 + up + offset;
        let t3 = t2 + proc;
        let t4 = t3 - offset + down;
        Exchange {
            t1: TimeNs(t1),
            t2: TimeNs(t2),
            t3: TimeNs(t3),
            t4: TimeNs(t4),
        }
    }

    #[test]
    fn offset_and_round_trip_of_one_exchange() {
        let s = ex(1_000 * MS, 500 * MS, 2 * MS, 2 * MS, MS)
            .sample()
            .unwrap();
        assert_eq!((s.offset, s.rtt), (Nanos(500 * MS), Nanos(4 * MS)));
        // Asymmetric paths: the error is within half the round trip.
        let s = ex(0, -500 * MS, 6 * MS, 0, 0).sample().unwrap();
        assert!((s.offset.0 + 500 * MS).abs() <= s.rtt.0 / 2);
    }

    #[test]
    fn nonsense_is_refused_with_its_reason_and_counted() {
        let t = |a, b, c, d| Exchange {
            t1: TimeNs(a),
            t2: TimeNs(b),
            t3: TimeNs(c),
            t4: TimeNs(d),
        };
        let mut e = OffsetEstimator::new();
        let cases = [
            (t(10, 0, 0, 5), ClockRefusal::ReceivedBeforeSent),
            (t(0, 10, 5, 20), ClockRefusal::RepliedBeforeReceived),
            (t(0, 0, 100, 20), ClockRefusal::NegativeRoundTrip),
            (
                t(i64::MIN, i64::MAX, i64::MAX, i64::MAX),
                ClockRefusal::Overflow,
            ),
            (t(0, 0, 0, 2_000 * MS), ClockRefusal::RoundTripTooLong),
        ];
        for (x, why) in cases {
            assert_eq!(e.push(&x), ClockUpdate::Refused(why), "{x:?}");
        }
        e.push(&ex(1_000 * MS, 0, MS, MS, 0));
        assert_eq!(
            e.push(&ex(500 * MS, 0, MS, MS, 0)),
            ClockUpdate::Refused(ClockRefusal::OutOfOrder)
        );
        let c = e.counters();
        assert_eq!(c.refused, [1, 1, 1, 1, 1, 1]);
        assert_eq!((c.exchanges, c.accepted), (7, 1));
        assert!(e.estimate().is_none(), "one exchange is no estimate");
    }

    #[test]
    fn the_estimate_is_the_exchange_with_the_smallest_round_trip() {
        let mut e = OffsetEstimator::new();
        // The true offset is 200 ms; queued replies (long, asymmetric
        // return paths) pull the computed offset down by half the excess.
        for (i, down) in [30 * MS, 8 * MS, MS / 2, 12 * MS, 40 * MS]
            .iter()
            .enumerate()
        {
            e.push(&ex(i as i64 * 100 * MS, 200 * MS, MS / 2, *down, 0));
        }
        let est = e.estimate().unwrap();
        assert_eq!(est.rtt, Nanos(MS));
        assert_eq!(est.offset, Nanos(200 * MS));
        assert_eq!(est.at, TimeNs(200 * MS + MS));
        assert_eq!(est.uncertainty_at(est.at), Nanos(MS / 2));
        assert!(
            !est.drift_tracked,
            "0.4 s of exchanges: too short for a drift"
        );
        assert_eq!(est.updated.0, 400 * MS + MS / 2 + 40 * MS);
    }

    #[test]
    fn drift_is_tracked_and_extrapolated() {
        let ppm = 100.0;
        let mut e = OffsetEstimator::new();
        let off = |t: i64| 50 * MS + (t as f64 * ppm * 1e-6) as i64;
        for i in 0..WINDOW as i64 {
            let t = i * 1_000 * MS;
            // Every third exchange is slow: the best ones still carry the drift.
            let down = if i % 3 == 0 { 5 * MS } else { MS / 5 };
            e.push(&ex(t, off(t), MS / 5, down, 0));
        }
        let est = e.estimate().unwrap();
        assert!(est.drift_tracked);
        assert!((est.drift_ppm - ppm).abs() < 1.0, "{}", est.drift_ppm);
        // 10 s after the window the extrapolated offset is within 0.1 ms.
        let later = TimeNs(25_000 * MS);
        let err = est.offset_at(later).0 - off(later.0);
        assert!(err.abs() < MS / 10, "error {err} ns");
        // The uncertainty grows with the age of the chosen exchange.
        assert!(est.uncertainty_at(later) > est.uncertainty_at(est.at));
        // A remote stamp maps back onto the local clock.
        let remote = TimeNs(later.0 + off(later.0));
        assert!((est.to_local(remote).0 - later.0).abs() < MS / 10);
    }

    #[test]
    fn a_step_of_the_remote_clock_resets_until_re_estimated() {
        let mut e = OffsetEstimator::new();
        for i in 0..6 {
            assert_eq!(
                e.push(&ex(i * 200 * MS, 10 * MS, MS / 4, MS / 4, 0)),
                ClockUpdate::Accepted
            );
        }
        // Noise within the bounds is no step: a slow exchange disagrees by
        // half its excess round trip.
        assert_eq!(
            e.push(&ex(1_200 * MS, 10 * MS, MS / 4, 6 * MS, 0)),
            ClockUpdate::Accepted
        );
        // The remote clock jumps 300 ms ahead.
        let u = e.push(&ex(1_400 * MS, 310 * MS, MS / 4, MS / 4, 0));
        assert!(
            matches!(u, ClockUpdate::Step { jump } if (jump.0 - 300 * MS).abs() < MS),
            "{u:?}"
        );
        assert_eq!(e.counters().steps, 1);
        assert!(e.estimate().is_none(), "no estimate right after a step");
        e.push(&ex(1_600 * MS, 310 * MS, MS / 4, MS / 4, 0));
        assert!(e.estimate().is_none());
        e.push(&ex(1_800 * MS, 310 * MS, MS / 4, MS / 4, 0));
        let est = e.estimate().expect("re-estimated after three exchanges");
        assert_eq!(est.offset, Nanos(310 * MS));
    }

    #[test]
    fn the_policy_wants_a_fresh_and_certain_estimate() {
        let p = ClockPolicy::default();
        assert_eq!(p.state(None, TimeNs(0)), SyncState::Unknown);
        let est = ClockEstimate {
            at: TimeNs(0),
            offset: Nanos(0),
            rtt: Nanos(2 * MS),
            drift_ppm: 0.0,
            drift_tracked: true,
            updated: TimeNs(0),
            samples: 3,
        };
        assert_eq!(p.state(Some(&est), TimeNs(MS)), SyncState::Synced);
        let wide = ClockEstimate {
            rtt: Nanos(12 * MS),
            ..est
        };
        assert_eq!(p.state(Some(&wide), TimeNs(MS)), SyncState::TooUncertain);
        let expiry = i64::from(p.max_estimate_age_ms) * MS;
        assert_eq!(p.state(Some(&est), TimeNs(expiry)), SyncState::Synced);
        assert_eq!(p.state(Some(&est), TimeNs(expiry + MS)), SyncState::Expired);
        // Untracked drift: 500 ppm of growth, past 5 ms after 8 s.
        let untracked = ClockEstimate {
            drift_tracked: false,
            updated: TimeNs(4_000 * MS),
            ..est
        };
        assert_eq!(
            p.state(Some(&untracked), TimeNs(4_500 * MS)),
            SyncState::Synced
        );
        let untracked = ClockEstimate {
            updated: TimeNs(9_000 * MS),
            ..untracked
        };
        assert_eq!(
            p.state(Some(&untracked), TimeNs(9_000 * MS)),
            SyncState::TooUncertain
        );
        assert!(!ClockPolicy {
            max_uncertainty_ms: f64::NAN,
            ..p
        }
        .is_valid());
    }
}
