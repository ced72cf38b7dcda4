//! Scoring a series of dangers or verdicts against the tracker's truth.
//!
//! The paper's convention is kept and stated: the positive class is
//! *dangerous* (a false positive is "a safe situation recognised as
//! dangerous"). What a window is and what an undefined value counts as is
//! decided by the caller and written beside every figure ([`Convention`]).

use serde::Serialize;

/// Root mean square error accumulator.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Rmse {
    sum_sq: f64,
    n: usize,
}

impl Rmse {
    /// Adds one pair.
    pub fn add(&mut self, estimate: f64, truth: f64) {
        let e = estimate - truth;
        self.sum_sq += e * e;
        self.n += 1;
    }
    /// Number of pairs added.
    pub fn count(&self) -> usize {
        self.n
    }
    /// The RMSE, or `None` with no pairs.
    pub fn value(&self) -> Option<f64> {
        (self.n > 0).then(|| (self.sum_sq / self.n as f64).sqrt())
    }
}

/// Confusion counts with *dangerous* as the positive class.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct Confusion {
    /// Dangerous, and called dangerous.
    pub true_positive: usize,
    /// Safe, but called dangerous (a needless WAIT).
    pub false_positive: usize,
    /// Safe, and called safe.
    pub true_negative: usize,
    /// Dangerous, but called safe: the error that can kill.
    pub false_negative: usize,
}

impl Confusion {
    /// Adds one tick.
    pub fn add(&mut self, predicted_dangerous: bool, truly_dangerous: bool) {
        match (predicted_dangerous, truly_dangerous) {
            (true, true) => self.true_positive += 1,
            (true, false) => self.false_positive += 1,
            (false, false) => self.true_negative += 1,
            (false, true) => self.false_negative += 1,
        }
    }
    /// Ticks counted.
    pub fn total(&self) -> usize {
        self.true_positive + self.false_positive + self.true_negative + self.false_negative
    }
    /// (TP + TN) / total.
    pub fn accuracy(&self) -> Option<f64> {
        ratio(self.true_positive + self.true_negative, self.total())
    }
    /// TP / (TP + FN): how many dangerous ticks were caught.
    pub fn recall(&self) -> Option<f64> {
        ratio(self.true_positive, self.true_positive + self.false_negative)
    }
    /// TP / (TP + FP): how many WAITs were needed.
    pub fn precision(&self) -> Option<f64> {
        ratio(self.true_positive, self.true_positive + self.false_positive)
    }
}

fn ratio(a: usize, b: usize) -> Option<f64> {
    (b > 0).then(|| a as f64 / b as f64)
}

/// How the classification figures were computed, printed with them.
pub const CONVENTION: &str = "positive class = dangerous (g >= threshold, verdict WAIT); \
window = from the row's first defined output (for voting: first row with any member defined) \
to the end, on ticks where the tracker's danger is defined; \
an undefined output inside the window counts as dangerous (WAIT)";

/// The stated convention, as a value for JSON output.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Convention {
    /// Human-readable statement of the convention.
    pub statement: &'static str,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn confusion_ratios() {
        let mut c = Confusion::default();
        c.add(true, true);
        c.add(true, false);
        c.add(false, false);
        c.add(false, true);
        c.add(true, true);
        assert_eq!(c.total(), 5);
        assert_eq!(c.accuracy(), Some(0.6));
        assert_eq!(c.recall(), Some(2.0 / 3.0));
        assert_eq!(c.precision(), Some(2.0 / 3.0));
        assert_eq!(Confusion::default().recall(), None);
    }

    #[test]
    fn rmse_of_known_errors() {
        let mut r = Rmse::default();
        assert_eq!(r.value(), None);
        r.add(1.0, 0.0);
        r.add(-1.0, 0.0);
        r.add(3.0, 1.0);
        assert!((r.value().unwrap() - 2.0f64.sqrt()).abs() < 1e-15);
    }
}
