//! The wheelchair's decision state machine: which sources are fresh, which
//! mode the system is in, and the verdict of every 10 ms tick — a stated
//! fail-safe policy on top of the published fusion engine.
//!
//! [`Decider`] turns a stream of events — measurements, drone liveliness
//! changes and clock readings, each with the local time `now` at which it
//! happened — into one [`Decision`] per tick, written into a sink the
//! caller provides (no heap allocation on the event path once the sink has
//! capacity). It is pure and deterministic: the live agent feeds it from
//! Zenoh and the wall clock, `wheelchair evaluate` feeds it the same events
//! from the agent's input recording, and both get the same decisions.
//!
//! The live policy (see also `docs/safety.md`):
//! * **admission** ([`crate::admission`]): a sample is checked for value,
//!   plausibility, time window and order before it touches the estimator;
//!   its age counts from `min(stamp, arrival)`; every refusal is counted;
//! * **freshness**: a source whose newest sample is older than its deadline
//!   feeds nothing; the drone is *lost* when its liveliness token
//!   disappears or its data is stale (it then feeds no engine);
//! * **speed known**: a source's speed is known only once it has two
//!   samples of one gap-free run (a gap longer than its deadline restarts
//!   its estimator); an unknown speed never supports CROSS;
//! * **worst case in time**: a sample's distance is reduced by
//!   `worst_case_speed × age` before it is judged;
//! * **veto**: any fresh source (the drone too) that on its own sees the car
//!   at or below `min_distance`, or whose own guarded danger is at or above
//!   the threshold, makes the tick WAIT;
//! * **support**: CROSS needs at least one fresh *local* source (RSU or
//!   wheelchair camera) with a known speed that on its own says CROSS, and
//!   the mode's fusion (robust fused distance, physical acceleration sign)
//!   must say CROSS too; the drone alone never yields CROSS;
//! * **hold**: after a dangerous tick, WAIT is held for `hold_wait_ticks`
//!   and until every deciding sample's deadline has run out, counted from
//!   the sample's own age origin (except a sample that was safe when taken
//!   and vetoes only by its worst case in time); after every change of mode
//!   the verdict is WAIT for `settle_ms`;
//! * **clock**: a jump of `now` forward beyond `max_catchup_ticks`, or
//!   backwards by more than one tick, restarts the grid, forgets every
//!   sample and emits WAIT at once ([`Mode::ClockFault`]);
//! * every [`Decision`] carries `valid_until`: a consumer must treat
//!   silence past it as WAIT.
//!
//! The fusions themselves are [`crate::fusion`]'s; per-source kinematics for
//! raw measurements are [`crate::kinematics`]'s.
//!
//! The rules are numbered as in docs/safety.md ("The live policy in plain
//! words"); each has its function in this module's files:
//! * `config.rs` — [`PolicyConfig`] and its validation (rule 11);
//! * `decision.rs` — what a tick decides: [`Mode`], [`Decision`],
//!   [`SourceUse`], [`DeciderCounters`], [`last_per_tick`];
//! * `decider.rs` — the [`Decider`] state machine: events, the tick grid,
//!   clock faults (rule 9), revisions;
//! * `slot.rs` — what the decider keeps of each source between ticks;
//! * `judge.rs` — every source judged on its own: freshness, the worst case
//!   in time, veto and support (rules 3 to 7);
//! * `rules.rs` — one tick, `Decider::compute`, as the sequence of rules:
//!   the mode and its fusion, the hold and settling (rule 8), the sources
//!   used, the counters;
//! * `belief.rs` — the newest tick's judgement as a [`Belief`] for
//!   observers.

mod belief;
mod config;
mod decider;
mod decision;
mod judge;
mod rules;
mod slot;
#[cfg(test)]
mod tests;

pub use crate::measurement::{Measurement, Observed, Rejection};
pub use belief::{Belief, BeliefTerm, SourceBelief};
pub use config::{ConfigError, Deadlines, Degraded, PolicyConfig, SpeedIntervals, SupportAges};
pub use decider::Decider;
pub use decision::{last_per_tick, DeciderCounters, Decision, Mode, SourceUse, WaitCause};
