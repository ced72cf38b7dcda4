//! The veto phase of `sim-bridge latency`: how soon one dangerous sample
//! turns the wheelchair's CROSS into a published WAIT.
//!
//! The real wheelchair runs as a child process; this process plays its two
//! local sensors, honest and seeing a clear road (the RSU at 10 Hz and the
//! own camera at 30 Hz, a car standing [`FAR`] away), until the wheelchair
//! says CROSS. Then one trial: one sample of a car at [`NEAR`] (below
//! `min_distance`: a veto), alternately from the own camera and from the
//! RSU, put half a camera period after an honest one; the first WAIT whose
//! `used` slot names that sample ends the trial. The honest streams go on,
//! the wheelchair returns to CROSS and the next trial starts. Every wait is
//! bounded: a trial without its WAIT within [`ANSWER_WAIT`] counts as not
//! ended in WAIT; no CROSS within [`CROSS_WAIT`] ends the phase with an
//! error.
//!
//! Per trial, three intervals: the sample's put -> the WAIT received here
//! (end to end: two Zenoh hops and the wheelchair), and from the sample's
//! arrival at the wheelchair (the `now_ns` of its input recording, read
//! once the wheelchair has stopped) to the WAIT's publication (its
//! `published_ns`, the wheelchair's clock) and to its reception here. All
//! processes share this machine's clock.

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use anyhow::{anyhow, bail, Result};
use crossing_core::policy::Observed;
use crossing_core::{Source, Verdict};
use crossing_data::record::InputEvent;
use crossing_data::segments::read_recording;
use crossing_net::session::{process_epoch, wall_now};
use crossing_wire::wire::{self, DecisionMsg, DistanceEstimate};
use tokio::time::Instant;
use zenoh::pubsub::Publisher;

use super::latency::{agent_args, lock, net_on, spawn};

/// The honest sensors' car: far enough that a standing car is no danger.
pub const FAR: f64 = 6.0;
/// The dangerous sample's car: below `min_distance` (0.5 m), a veto.
pub const NEAR: f64 = 0.3;
/// CROSS decisions in a row before a trial starts.
const CROSS_RUN: u32 = 3;
/// How long a trial waits for its WAIT.
const ANSWER_WAIT: Duration = Duration::from_secs(1);
/// How long the wheelchair may take to say CROSS (after its start, after a trial).
const CROSS_WAIT: Duration = Duration::from_secs(10);
/// The own camera's period (30 frames/s); the RSU reports every third.
const CAMERA_PERIOD: Duration = Duration::from_nanos(33_333_333);

/// One transport's trials.
#[derive(Debug, Default)]
pub struct VetoRun {
    /// Trials started.
    pub trials: usize,
    /// Trials answered by a WAIT that used their sample.
    pub waited: usize,
    /// Decisions that used a dangerous sample and said CROSS (a safety fault).
    pub cross_on_danger: u64,
    /// Sample put -> WAIT received here (µs).
    pub put_to_received: Vec<f64>,
    /// Sample arrival at the wheelchair -> WAIT published (µs).
    pub arrival_to_published: Vec<f64>,
    /// Sample arrival at the wheelchair -> WAIT received here (µs).
    pub arrival_to_received: Vec<f64>,
}

/// What the decision listener shares with the trial loop.
#[derive(Debug, Default)]
struct Watch {
    /// CROSS decisions in a row, up to the newest.
    crosses: u32,
    /// The dangerous samples put so far: (source, seq).
    dangerous: Vec<(Source, u64)>,
    /// The trial in flight: its sample's source and seq.
    pending: Option<(Source, u64)>,
    /// Its WAIT: received here (ns), published by the wheelchair (ns).
    answer: Option<(i64, i64)>,
    /// Decisions that used a dangerous sample and said CROSS.
    cross_on_danger: u64,
}

impl Watch {
    fn on_decision(&mut self, d: &DecisionMsg, now: i64) {
        if d.verdict == Verdict::Cross {
            self.crosses += 1;
        } else {
            self.crosses = 0;
        }
        let uses = |(s, seq): (Source, u64)| d.used[s.index()].is_some_and(|u| u.seq == seq);
        if d.verdict == Verdict::Cross && self.dangerous.iter().any(|&x| uses(x)) {
            self.cross_on_danger += 1;
        }
        if let (Some(p), None) = (self.pending, self.answer) {
            if d.verdict == Verdict::Wait && uses(p) {
                self.answer = Some((now, d.published_ns));
            }
        }
    }
}

/// The two local sensors' publishers and sequence numbers.
struct Sensors {
    camera: Publisher<'static>,
    rsu: Publisher<'static>,
    seq: [u64; 2],
    epoch: u64,
}

impl Sensors {
    fn slot(source: Source) -> usize {
        usize::from(source == Source::Range)
    }
    /// The sequence number `source`'s next sample gets.
    fn next_seq(&self, source: Source) -> u64 {
        self.seq[Self::slot(source)]
    }
    /// Puts one sample of a car at `distance` from `source`, stamped now;
    /// returns the put instant (ns).
    async fn put(&mut self, source: Source, distance: f64) -> Result<i64> {
        let now = wall_now().0;
        let i = Self::slot(source);
        let e = DistanceEstimate {
            source,
            epoch: self.epoch,
            seq: self.seq[i],
            time_ns: now,
            published_ns: now,
            distance,
            rates: None,
            detection: None,
            observed: Observed::Car,
        };
        self.seq[i] += 1;
        let publisher = if i == 0 { &self.camera } else { &self.rsu };
        publisher
            .put(wire::encode(&e))
            .await
            .map_err(|e| anyhow!("{e}"))?;
        Ok(now)
    }
}

/// A trial's sample: its source, seq, put instant and answer.
struct Trial {
    source: Source,
    seq: u64,
    put_ns: i64,
    answer: (i64, i64),
}

/// `trials` veto trials against a wheelchair child over `scheme` on ports
/// `p` (this process) and `p + 1` (the wheelchair), with the Zenoh files
/// `files` (this process, the wheelchair).
pub async fn measure(
    trials: usize,
    scheme: &str,
    files: (Option<PathBuf>, Option<PathBuf>),
    p: u16,
    prefix: &str,
) -> Result<VetoRun> {
    let (mine, wcf) = files;
    let me = net_on(scheme, mine, p, &[], prefix);
    let session = me.open().await?;
    let rec = std::env::temp_dir().join(format!("veto-wheelchair-{}-{p}", std::process::id()));
    let rec_s = rec.display().to_string();
    let wc = agent_args(
        &["run", "--record", &rec_s],
        scheme,
        wcf,
        p + 1,
        &[p],
        prefix,
    );
    let mut wheelchair = spawn("wheelchair", &wc)?;
    let keys = me.keys();
    let watch: Arc<Mutex<Watch>> = Arc::default();
    let w = watch.clone();
    let _dec = session
        .declare_subscriber(keys.decision())
        .callback(move |s| {
            let now = wall_now().0;
            if let Ok(d) = wire::decode::<DecisionMsg>(&s.payload().to_bytes()) {
                lock(&w).on_decision(&d, now);
            }
        })
        .await
        .map_err(|e| anyhow!("{e}"))?;
    let publisher = |key: String| async {
        session
            .declare_publisher(key)
            .express(true)
            .await
            .map_err(|e| anyhow!("{e}"))
    };
    let mut sensors = Sensors {
        camera: publisher(keys.wheelchair_camera_estimate()).await?,
        rsu: publisher(keys.rsu_estimate()).await?,
        seq: [0, 0],
        epoch: process_epoch(),
    };
    // The wheelchair connects and declares its subscribers.
    tokio::time::sleep(Duration::from_millis(1500)).await;
    let done = run_trials(trials, &mut sensors, &watch).await;
    let stopped = wheelchair.stop(Duration::from_secs(10));
    let done = done?;
    stopped?;
    let arrivals = arrivals(&rec.join("inputs"), sensors.epoch)?;
    let _ = std::fs::remove_dir_all(&rec);
    let _ = session.close().await;
    let mut run = VetoRun {
        trials,
        waited: done.len(),
        cross_on_danger: lock(&watch).cross_on_danger,
        ..VetoRun::default()
    };
    for t in &done {
        let (received, published) = t.answer;
        run.put_to_received.push((received - t.put_ns) as f64 / 1e3);
        if let Some(&arrived) = arrivals.get(&(t.source, t.seq)) {
            run.arrival_to_published
                .push((published - arrived) as f64 / 1e3);
            run.arrival_to_received
                .push((received - arrived) as f64 / 1e3);
        }
    }
    Ok(run)
}

/// The trial loop: the honest streams on the camera period, a dangerous
/// sample half a period after an honest one once the wheelchair says
/// CROSS; returns the trials that ended in WAIT.
async fn run_trials(
    trials: usize,
    sensors: &mut Sensors,
    watch: &Mutex<Watch>,
) -> Result<Vec<Trial>> {
    let mut done = Vec::with_capacity(trials);
    let mut started = 0usize;
    let mut in_flight: Option<(Source, u64, i64, Instant)> = None;
    let mut cross_by = Instant::now() + CROSS_WAIT;
    let mut next = Instant::now();
    let mut slot = 0u64;
    while started < trials || in_flight.is_some() {
        sensors.put(Source::WheelchairCamera, FAR).await?;
        if slot.is_multiple_of(3) {
            sensors.put(Source::Range, FAR).await?;
        }
        slot += 1;
        next += CAMERA_PERIOD;
        match in_flight {
            Some((source, seq, put_ns, by)) => {
                let answer = lock(watch).answer;
                if answer.is_some() || Instant::now() > by {
                    lock(watch).pending = None;
                    if let Some(answer) = answer {
                        done.push(Trial {
                            source,
                            seq,
                            put_ns,
                            answer,
                        });
                    } else {
                        tracing::warn!(?source, seq, "veto trial without its WAIT");
                    }
                    in_flight = None;
                    cross_by = Instant::now() + CROSS_WAIT;
                }
            }
            None if lock(watch).crosses >= CROSS_RUN => {
                let source = if started.is_multiple_of(2) {
                    Source::WheelchairCamera
                } else {
                    Source::Range
                };
                tokio::time::sleep_until(next - CAMERA_PERIOD / 2).await;
                let seq = sensors.next_seq(source);
                {
                    let mut w = lock(watch);
                    w.dangerous.push((source, seq));
                    (w.pending, w.answer) = (Some((source, seq)), None);
                }
                let put_ns = sensors.put(source, NEAR).await?;
                in_flight = Some((source, seq, put_ns, Instant::now() + ANSWER_WAIT));
                started += 1;
            }
            None if Instant::now() > cross_by => {
                bail!(
                    "the wheelchair said no CROSS within {CROSS_WAIT:?} (before trial {})",
                    started + 1
                );
            }
            None => {}
        }
        tokio::time::sleep_until(next).await;
    }
    Ok(done)
}

/// The arrival instants (the wheelchair's `now_ns`) of this process's
/// samples in the wheelchair's input recording, by (source, seq).
fn arrivals(dir: &std::path::Path, epoch: u64) -> Result<HashMap<(Source, u64), i64>> {
    let rec = read_recording::<InputEvent>(dir)
        .map_err(|e| anyhow!("reading the wheelchair's recording {}: {e}", dir.display()))?;
    Ok(rec
        .events
        .iter()
        .filter_map(|e| match e {
            InputEvent::Measurement { now_ns, m } if m.epoch == epoch => {
                Some(((m.source, m.seq), *now_ns))
            }
            _ => None,
        })
        .collect())
}
