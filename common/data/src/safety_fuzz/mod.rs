//! A single-fault safety fuzzer: random scripts of wire messages cut from
//! the simulator's scenes (and an empty road), one source faulty per
//! script, each run through the live [`Decider`] and judged against the
//! script's truth by [`crossing_core::safety::assess`]; an unsafe CROSS is
//! shrunk to a small [`Script`] and saved as a regression case that
//! `sim-bridge inject` can publish to the real wheelchair.
//!
//! * **Generation** ([`generate`]): a seed (ChaCha8, one stream per script
//!   index) picks a scene, a simulator seed and a tick-aligned slice of
//!   2–4 s, most often around the onset of a dangerous episode of the
//!   truth. The honest sources become [`ScriptEvent`]s as their nodes send
//!   them (RSU: raw ranges; wheelchair camera: no rates; drone: its
//!   estimator's rates; truth: the tracker's state), then one [`Fault`]
//!   from the fault model ([`FaultClass::ALL`]) is applied to one source
//!   from a random instant for a random duration.
//! * **Judging** ([`FastRunner`]): the decider's clock is read at every
//!   arrival and at every tick's end plus the tick grace (the instants at
//!   which it closes a tick), which gives the same per-tick decisions as
//!   [`crossing_core::safety::run_live`]'s 1 ms clock.
//! * **Shrinking** ([`shrink`]): the end is cut after the first unsafe
//!   tick, the start dropped, the fault shortened, and the honest sources'
//!   events outside a window before the unsafe tick dropped, for as long as
//!   the script still yields an unsafe CROSS.
//! * **Saving** ([`save`], [`regressions`]): `NAME.json` holds the
//!   [`Script`] (plus the fault's description), `NAME.events.json` the
//!   bare event list `sim-bridge inject FILE` reads (with `--drone-token`).

mod faults;
mod runner;
mod saved;
mod scenes;
mod shrink;

use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc;
use std::time::Instant;

use serde::Serialize;

use crossing_core::danger::DangerParams;
#[cfg(doc)]
use crossing_core::policy::Decider;
use crossing_core::policy::PolicyConfig;

pub use faults::{apply, Fault, FaultClass, FaultSpec, Honest, CLEAR_KEYS, FAULTY_KEYS, RATE_KEYS};
pub use runner::{only_key, source_of, unsafe_cross_times, Attribution, FastRunner, Judge};
pub use saved::{regressions, save, saved_cases, SavedCase};
pub use scenes::{generate, key_name, scene_track, Case, Scene, ScenePool, SceneTrack, SIM_SEEDS};
pub use shrink::shrink;

use crate::hazard_scripts::ScriptKey;
#[cfg(doc)]
use crate::hazard_scripts::{Script, ScriptEvent};
use shrink::storable;

/// What a fuzz run does.
#[derive(Debug, Clone, PartialEq)]
pub struct FuzzConfig {
    /// Stop after this many scripts.
    pub scripts: Option<u64>,
    /// Stop after this much wall time (s).
    pub seconds: Option<f64>,
    /// Seed: script `i` is generated from stream `i` of it.
    pub seed: u64,
    /// Where shrunk cases are saved (none: not saved).
    pub save_dir: Option<PathBuf>,
    /// The policy under test.
    pub policy: PolicyConfig,
    /// The danger parameters the truth is judged by (the project's defaults).
    pub truth: DangerParams,
    /// Shrink (and save) only cases whose fault overrode the honest
    /// sources ([`Attribution::Overridden`]); otherwise every unsafe case.
    pub fault_caused: bool,
    /// Unsafe cases shrunk (and saved) per fault class and faulty key; the
    /// others are only counted.
    pub keep_per_class: u64,
    /// Worker threads (none: every available core), each on its own script indices.
    pub threads: Option<usize>,
}

impl Default for FuzzConfig {
    fn default() -> Self {
        FuzzConfig {
            scripts: Some(1000),
            seconds: None,
            seed: 1,
            save_dir: None,
            policy: PolicyConfig::default(),
            truth: DangerParams::default(),
            fault_caused: true,
            keep_per_class: 2,
            threads: None,
        }
    }
}

/// Counts of one fault class.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct ClassStats {
    /// Scripts with a fault of this class.
    pub scripts: u64,
    /// Of those, with an unsafe CROSS.
    pub unsafe_scripts: u64,
    /// Their unsafe CROSS ticks.
    pub unsafe_ticks: u64,
    /// Of the unsafe scripts, those unsafe without the fault too (the
    /// honest sources alone yield the unsafe CROSS).
    pub honest_unsafe: u64,
    /// Of the unsafe scripts, those whose fault overrode the honest sources.
    pub overridden: u64,
    /// Their overridden ticks.
    pub overridden_ticks: u64,
    /// Of the unsafe scripts, those whose faulty source was the only fresh one.
    pub sole_source: u64,
}

impl ClassStats {
    fn add(&mut self, f: &Found) {
        self.unsafe_scripts += 1;
        self.unsafe_ticks += f.unsafe_ticks as u64;
        match f.attribution {
            Attribution::HonestBaseline => self.honest_unsafe += 1,
            Attribution::Overridden => self.overridden += 1,
            Attribution::SoleSource => self.sole_source += 1,
        }
        self.overridden_ticks += f.overridden_ticks as u64;
    }

    fn merge(&mut self, b: &ClassStats) {
        self.scripts += b.scripts;
        self.unsafe_scripts += b.unsafe_scripts;
        self.unsafe_ticks += b.unsafe_ticks;
        self.honest_unsafe += b.honest_unsafe;
        self.overridden += b.overridden;
        self.overridden_ticks += b.overridden_ticks;
        self.sole_source += b.sole_source;
    }
}

/// One script with an unsafe CROSS.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Found {
    /// The case's name.
    pub name: String,
    /// Its fault's class.
    pub class: FaultClass,
    /// Its unsafe CROSS ticks (before shrinking).
    pub unsafe_ticks: usize,
    /// Why it was unsafe.
    pub attribution: Attribution,
    /// Its unsafe ticks the fault overrode the honest sources on.
    pub overridden_ticks: usize,
    /// Messages of the shrunk script, if it was shrunk.
    pub shrunk_events: Option<usize>,
    /// Duration of the shrunk script (ms), if it was shrunk.
    pub shrunk_ms: Option<i64>,
    /// Where it was saved.
    pub path: Option<PathBuf>,
}

/// The figures of a fuzz run.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct FuzzStats {
    /// Scripts run.
    pub scripts: u64,
    /// Wall time (s).
    pub elapsed_s: f64,
    /// Scripts per second of wall time (all threads).
    pub scripts_per_s: f64,
    /// Per fault class, in [`FaultClass::ALL`] order.
    pub per_class: [ClassStats; FaultClass::COUNT],
    /// The scripts with an unsafe CROSS, by script index.
    pub unsafe_cases: Vec<Found>,
}

impl FuzzStats {
    /// Scripts with an unsafe CROSS.
    pub fn unsafe_scripts(&self) -> u64 {
        self.per_class.iter().map(|c| c.unsafe_scripts).sum()
    }

    /// Unsafe scripts of `a`.
    pub fn attributed(&self, a: Attribution) -> u64 {
        self.unsafe_cases
            .iter()
            .filter(|f| f.attribution == a)
            .count() as u64
    }

    /// A table: totals, one row per class, then the shrunk cases.
    pub fn to_text(&self) -> String {
        let mut s = format!(
            "{} scripts in {:.1} s ({:.0} scripts/s), {} with an unsafe CROSS: {} overridden, {} sole source, {} honest baseline\n{:<20} {:>9} {:>7} {:>8} {:>10} {:>6} {:>6} {:>8}\n",
            self.scripts,
            self.elapsed_s,
            self.scripts_per_s,
            self.unsafe_scripts(),
            self.attributed(Attribution::Overridden),
            self.attributed(Attribution::SoleSource),
            self.attributed(Attribution::HonestBaseline),
            "fault class",
            "scripts",
            "unsafe",
            "ticks",
            "overridden",
            "ticks",
            "sole",
            "baseline"
        );
        for (class, c) in FaultClass::ALL.iter().zip(&self.per_class) {
            s += &format!(
                "{:<20} {:>9} {:>7} {:>8} {:>10} {:>6} {:>6} {:>8}\n",
                class.name(),
                c.scripts,
                c.unsafe_scripts,
                c.unsafe_ticks,
                c.overridden,
                c.overridden_ticks,
                c.sole_source,
                c.honest_unsafe
            );
        }
        for f in self
            .unsafe_cases
            .iter()
            .filter(|f| f.shrunk_events.is_some())
        {
            s += &format!(
                "unsafe: {} ({} ticks) shrunk to {} messages, {} ms{}\n",
                f.name,
                f.unsafe_ticks,
                f.shrunk_events.unwrap_or(0),
                f.shrunk_ms.unwrap_or(0),
                f.path
                    .as_ref()
                    .map_or(String::new(), |p| format!(" -> {}", p.display()))
            );
        }
        s
    }

    fn merge(&mut self, b: &FuzzStats) {
        self.scripts += b.scripts;
        for (a, b) in self.per_class.iter_mut().zip(&b.per_class) {
            a.merge(b);
        }
        self.unsafe_cases.extend(b.unsafe_cases.iter().cloned());
    }
}

/// The state the workers share.
struct Shared<'a> {
    cfg: &'a FuzzConfig,
    next: AtomicU64,
    /// Shrunk cases per (class, faulty key index).
    kept: [[AtomicU64; 8]; FaultClass::COUNT],
    started: Instant,
}

impl Shared<'_> {
    /// The next script index, or `None` when the run is over.
    fn take(&self) -> Option<u64> {
        if let Some(s) = self.cfg.seconds {
            if self.started.elapsed().as_secs_f64() >= s {
                return None;
            }
        }
        let i = self.next.fetch_add(1, Ordering::Relaxed);
        (self.cfg.scripts.is_none_or(|n| i < n)).then_some(i)
    }

    /// Whether one more unsafe case of `class` on `key` is to be shrunk.
    fn keep(&self, class: FaultClass, key: ScriptKey) -> bool {
        let k = &self.kept[class.index()][key.index().min(7)];
        k.fetch_add(1, Ordering::Relaxed) < self.cfg.keep_per_class
    }
}

/// Scripts per batch a worker reports.
const BATCH: u64 = 500;

fn worker(sh: &Shared, tx: &mpsc::Sender<FuzzStats>) {
    let cfg = sh.cfg;
    let judge = Judge {
        policy: cfg.policy,
        truth: cfg.truth,
        fault_caused: cfg.fault_caused,
    };
    let mut pool = ScenePool::default();
    let mut runner = FastRunner::default();
    let mut batch = FuzzStats::default();
    while let Some(i) = sh.take() {
        let case = generate(cfg.seed, i, &mut pool, &cfg.truth);
        let class = case.fault.fault.class();
        let ticks = judge.unsafe_ticks(&mut runner, &case);
        let c = &mut batch.per_class[class.index()];
        c.scripts += 1;
        batch.scripts += 1;
        if ticks > 0 {
            let f = found(&case, ticks, sh, &judge, &mut runner);
            batch.per_class[class.index()].add(&f);
            batch.unsafe_cases.push(f);
        }
        if batch.scripts >= BATCH {
            let _ = tx.send(std::mem::take(&mut batch));
        }
    }
    let _ = tx.send(batch);
}

/// Records an unsafe case with its attribution; shrinks and saves the
/// first few per class and key (with `fault_caused`, only overridden ones).
fn found(case: &Case, ticks: usize, sh: &Shared, judge: &Judge, runner: &mut FastRunner) -> Found {
    let cfg = sh.cfg;
    let (attribution, overridden_ticks) = judge.attribution(runner, case);
    let mut f = Found {
        name: case.name.clone(),
        class: case.fault.fault.class(),
        unsafe_ticks: ticks,
        attribution,
        overridden_ticks,
        shrunk_events: None,
        shrunk_ms: None,
        path: None,
    };
    let kept = !judge.fault_caused || attribution == Attribution::Overridden;
    if !kept || !sh.keep(f.class, case.fault.key) {
        return f;
    }
    let small = shrink(case, judge, runner);
    if let Some(script) = storable(&small, judge, runner).or_else(|| storable(case, judge, runner))
    {
        f.shrunk_events = Some(script.events.len());
        f.shrunk_ms = Some(script.duration_ms);
        if let Some(dir) = &cfg.save_dir {
            f.path = save(&script, &small.fault, dir).ok();
        }
    }
    f
}

/// Runs the fuzzer until `cfg.scripts` scripts or `cfg.seconds` of wall
/// time, calling `progress` with the totals after every batch.
pub fn run(cfg: &FuzzConfig, mut progress: impl FnMut(&FuzzStats)) -> FuzzStats {
    let threads = cfg
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .max(1);
    let sh = Shared {
        cfg,
        next: AtomicU64::new(0),
        kept: std::array::from_fn(|_| std::array::from_fn(|_| AtomicU64::new(0))),
        started: Instant::now(),
    };
    let mut total = FuzzStats::default();
    let (tx, rx) = mpsc::channel();
    std::thread::scope(|s| {
        for _ in 0..threads {
            let tx = tx.clone();
            let sh = &sh;
            s.spawn(move || worker(sh, &tx));
        }
        drop(tx);
        for batch in rx {
            total.merge(&batch);
            total.elapsed_s = sh.started.elapsed().as_secs_f64();
            total.scripts_per_s = total.scripts as f64 / total.elapsed_s.max(1e-9);
            progress(&total);
        }
    });
    total.unsafe_cases.sort_by_key(|f| {
        f.name
            .rsplit('_')
            .next()
            .and_then(|i| i.parse::<u64>().ok())
    });
    total.elapsed_s = sh.started.elapsed().as_secs_f64();
    total.scripts_per_s = total.scripts as f64 / total.elapsed_s.max(1e-9);
    total
}
