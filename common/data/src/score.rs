//! Scoring a sequence of live decisions against ground-truth samples.
//!
//! Truth on a tick is the newest truth sample at or before the tick's
//! instant; its danger is the *guarded* danger function of the tracker's
//! kinematics. On the recorded run (closest approach 0.77 m) that is the
//! paper's `danger_tracker` except where the published numerator goes
//! negative; a simulated car that passes within 0.4 m would otherwise be
//! scored as "truly safe" at the moment it is closest. Only
//! [`crossing_core::metrics`] counts.

use serde::Serialize;

use crossing_core::danger::{DangerParams, Kinematics, Verdict};
use crossing_core::metrics::{Confusion, Rmse};
use crossing_core::policy::{Decision, Mode};
use crossing_core::units::TimeNs;

/// Truth older than this at a tick (three tracker periods) scores nothing.
pub const TRUTH_FRESH_NS: i64 = 100_000_000;

/// How a run of decisions scored.
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct LiveScore {
    /// Ticks with both a decision and a truth value.
    pub ticks: usize,
    /// RMSE of the deciding danger against the truth's, on ticks where both are known.
    pub rmse: Option<f64>,
    /// Ticks in the RMSE.
    pub rmse_ticks: usize,
    /// Accuracy of the verdict (positive class: dangerous = WAIT).
    pub accuracy: Option<f64>,
    /// Recall.
    pub recall: Option<f64>,
    /// Precision.
    pub precision: Option<f64>,
    /// Confusion counts.
    pub confusion: Confusion,
    /// Ticks per mode: full, single sensor, local fusion, no fresh source, clock fault.
    pub ticks_by_mode: [usize; 5],
}

/// Scores `decisions` (one per tick, in order) against `truth` (in time order).
pub fn score(
    decisions: &[Decision],
    truth: &[(TimeNs, Kinematics)],
    p: &DangerParams,
) -> LiveScore {
    let mut rmse = Rmse::default();
    let mut confusion = Confusion::default();
    let mut s = LiveScore::default();
    let mut j = 0;
    let mut current: Option<(TimeNs, Kinematics)> = None;
    for d in decisions {
        while j < truth.len() && truth[j].0 <= d.time {
            current = Some(truth[j]);
            j += 1;
        }
        // Ticks after the truth stopped (the run ended) are not scored.
        let fresh = current.filter(|(t, _)| d.time.0 - t.0 <= TRUTH_FRESH_NS);
        let Some(g_true) = fresh.and_then(|(_, k)| p.guarded(&k).level()) else {
            continue;
        };
        s.ticks += 1;
        s.ticks_by_mode[usize::from(d.mode.code())] += 1;
        confusion.add(d.verdict == Verdict::Wait, g_true >= p.threshold);
        if let Some(g) = d.danger.level() {
            rmse.add(g, g_true);
        }
    }
    s.rmse = rmse.value();
    s.rmse_ticks = rmse.count();
    s.accuracy = confusion.accuracy();
    s.recall = confusion.recall();
    s.precision = confusion.precision();
    s.confusion = confusion;
    s
}

impl LiveScore {
    /// One-paragraph text summary.
    pub fn to_text(&self) -> String {
        let f = |x: Option<f64>| x.map_or("-".into(), |v| format!("{v:.4}"));
        let c = self.confusion;
        format!(
            "ticks scored: {} | RMSE {} (over {} ticks) | accuracy {} | recall {} | precision {} | TP/FP/TN/FN {}/{}/{}/{}\n\
             ticks by mode: full {} | single sensor {} | local fusion {} | no fresh source {} | clock fault {}",
            self.ticks,
            f(self.rmse),
            self.rmse_ticks,
            f(self.accuracy),
            f(self.recall),
            f(self.precision),
            c.true_positive,
            c.false_positive,
            c.true_negative,
            c.false_negative,
            self.ticks_by_mode[Mode::Full.code() as usize],
            self.ticks_by_mode[Mode::SingleSensor.code() as usize],
            self.ticks_by_mode[Mode::LocalFusion.code() as usize],
            self.ticks_by_mode[Mode::NoFreshSource.code() as usize],
            self.ticks_by_mode[Mode::ClockFault.code() as usize],
        )
    }
}
