//! What the decider holds about the road after its newest decision, for
//! observers: per source, the kind of evidence it rests on (a car, a clear
//! view, a car remembered or lost) and the nearest place a car it vouches
//! for can be now (at the worst case in time), and whether that source
//! vetoed or supported the tick; and the tracking filter's estimate when
//! the fusion is tracking. Read on demand from the last tick's judgement:
//! nothing here runs on the per-event path.

use crate::danger::Kinematics;
use crate::source::{PerSource, Source};
use crate::units::{Meters, Tick, TimeNs};

use super::decider::Decider;

/// What a source's part of the belief rests on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BeliefTerm {
    /// Nothing fresh and nothing remembered from it.
    #[default]
    None,
    /// Its fresh newest sample is a car.
    Car,
    /// Its fresh newest sample is a clear view, and it saw no car within
    /// its support age.
    Clear,
    /// A car it saw is still counted: a clear frame after a car seen within
    /// its support age, or its last car after it fell silent (rule 6a).
    Remembered,
    /// A car it lost from its field, moving towards the wheelchair at the
    /// worst-case speed until a source sees it (rule 6a).
    Lost,
}

/// One source's part of the belief.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SourceBelief {
    /// What it rests on.
    pub evidence: BeliefTerm,
    /// The nearest a car it vouches for can be at the tick (for a clear
    /// view: how far the view was clear, less the worst case in time).
    pub nearest: Option<Meters>,
    /// It made the tick WAIT on its own.
    pub vetoes: bool,
    /// It supported CROSS on its own.
    pub supports: bool,
}

/// The decider's belief behind one decision.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Belief {
    /// The decision's tick.
    pub tick: Tick,
    /// The decision's revision.
    pub revision: u32,
    /// Its instant.
    pub time: TimeNs,
    /// Per source.
    pub sources: PerSource<SourceBelief>,
    /// The tracking filter's estimate at the tick, with the tracking fusion.
    pub track: Option<Kinematics>,
}

impl Decider {
    /// The belief behind the newest decision; `None` before the first.
    pub fn belief(&self) -> Option<Belief> {
        let d = self.last?;
        let j = &self.judged;
        let sources = PerSource(Source::ALL.map(|s| {
            let (evidence, nearest) = if j.unanswered.contains(s) {
                let term = if j.lost.contains(s) {
                    BeliefTerm::Lost
                } else {
                    BeliefTerm::Remembered
                };
                (term, j.unanswered_at[s].map(Meters))
            } else if j.fresh.contains(s) {
                let term = match (j.clear.contains(s), j.vetoes.contains(s)) {
                    (false, _) => BeliefTerm::Car,
                    (true, true) => BeliefTerm::Remembered,
                    (true, false) => BeliefTerm::Clear,
                };
                (term, j.seen[s].map(|(_, m)| Meters(m)))
            } else {
                (BeliefTerm::None, None)
            };
            SourceBelief {
                evidence,
                nearest,
                vetoes: j.vetoes.contains(s),
                supports: j.supports.contains(s),
            }
        }));
        let track = self
            .tracker()
            .and_then(|t| t.estimate(d.time))
            .map(|e| e.kinematics());
        Some(Belief {
            tick: d.tick,
            revision: d.revision,
            time: d.time,
            sources,
            track,
        })
    }
}
