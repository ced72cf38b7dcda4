//! The single-fault safety fuzzer: its fast runner agrees with the live
//! 1 ms clock, its fault model produces every class, it finds and shrinks
//! the unsafe CROSS of a weakened policy, and the live policy has none —
//! in a short pass and in every saved regression case.

use std::path::{Path, PathBuf};

use crossing_core::danger::DangerParams;
use crossing_core::policy::PolicyConfig;
use crossing_core::safety::{assess, run_live, SafetyConfig};
use crossing_core::units::TimeNs;
use crossing_data::hazard_scripts::{builtin, Script, ScriptEvent, ScriptKey};
use crossing_data::safety_cases::{assess_script, Arrivals, ARRIVAL_DELAY_NS, SCRIPT_START_NS};
use crossing_data::safety_fuzz::{
    generate, regressions, run, saved_cases, unsafe_cross_times, Attribution, FastRunner,
    FaultClass, FuzzConfig, FuzzStats, ScenePool,
};

fn regression_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/safety-regressions")
}

fn live_decisions(script: &Script, cfg: PolicyConfig) -> Vec<crossing_core::policy::Decision> {
    let start = TimeNs(SCRIPT_START_NS);
    let mut events: Arrivals = script
        .messages(start)
        .into_iter()
        .filter_map(|(at, m)| Some((at.saturating_add_ns(ARRIVAL_DELAY_NS), m.measurement()?)))
        .collect();
    events.sort_by_key(|e| e.0);
    let end = start.saturating_add_ns(script.duration_ms * 1_000_000);
    run_live(&events, cfg, end).0
}

#[test]
fn fast_runner_gives_the_live_clocks_decisions() {
    let mut pool = ScenePool::default();
    let mut runner = FastRunner::default();
    let p = DangerParams::default();
    for i in 0..40 {
        let script = generate(7, i, &mut pool, &p).script();
        let fast = runner.decisions(&script, PolicyConfig::default());
        let live = live_decisions(&script, PolicyConfig::default());
        assert!(fast.len() > 150, "{}: {} ticks", script.name, fast.len());
        assert_eq!(fast, live, "{}", script.name);
        let fast = runner.judge(&script, PolicyConfig::default(), &p);
        let live = assess_script(&script, PolicyConfig::default(), &SafetyConfig::default());
        assert_eq!(fast, live, "{}", script.name);
    }
}

#[test]
fn the_fault_model_produces_every_class() {
    let mut pool = ScenePool::default();
    let p = DangerParams::default();
    let mut counts = [0u32; FaultClass::COUNT];
    let mut dangerous = 0;
    for i in 0..2000 {
        let case = generate(3, i, &mut pool, &p);
        counts[case.fault.fault.class().index()] += 1;
        assert!((2000..=4000).contains(&case.duration_ms), "{}", case.name);
        assert!(case
            .script()
            .events
            .windows(2)
            .all(|w| w[0].at_ms <= w[1].at_ms));
        let truth = case.script().truth(TimeNs(0));
        dangerous += usize::from(
            truth
                .iter()
                .any(|(_, k)| p.guarded(k).level().is_none_or(|g| g >= p.threshold)),
        );
    }
    for (c, n) in FaultClass::ALL.iter().zip(counts) {
        assert!(n > 100, "{}: {n}", c.name());
    }
    assert!(dangerous > 1000, "slices with danger: {dangerous} of 2000");
    // Deterministic per (seed, index).
    assert_eq!(
        generate(3, 17, &mut pool, &p),
        generate(3, 17, &mut ScenePool::default(), &p)
    );
}

fn short_pass(policy: PolicyConfig, save_dir: Option<PathBuf>, fault_caused: bool) -> FuzzStats {
    let cfg = FuzzConfig {
        scripts: Some(2000),
        seed: 20,
        save_dir,
        policy,
        fault_caused,
        ..FuzzConfig::default()
    };
    let stats = run(&cfg, |_| {});
    println!("{}", stats.to_text());
    assert_eq!(stats.scripts, 2000);
    stats
}

#[test]
fn a_weakened_policy_is_caught_and_shrunk() {
    // A threshold far above the danger function's range: only the
    // min_distance veto is left.
    let mut weak = PolicyConfig::default();
    weak.danger.threshold = 100.0;
    let dir = std::env::temp_dir().join(format!("safety-fuzz-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let stats = short_pass(weak, Some(dir.clone()), false);
    assert!(stats.unsafe_scripts() > 20, "{}", stats.to_text());
    let shrunk: Vec<_> = stats
        .unsafe_cases
        .iter()
        .filter(|f| f.path.is_some())
        .collect();
    assert!(!shrunk.is_empty());
    let saved = regressions(&dir).unwrap();
    assert_eq!(saved.len(), shrunk.len());
    for s in &saved {
        // Still unsafe through the live 1 ms clock, and readable by `sim-bridge inject`.
        // The truth judged by the default danger parameters, not the weakened ones.
        let truth = s.truth(TimeNs(SCRIPT_START_NS));
        let ds = live_decisions(s, weak);
        let r = assess(
            &s.name,
            &ds,
            &truth,
            &DangerParams::default(),
            &SafetyConfig::default(),
        );
        assert!(r.unsafe_cross_ticks > 0, "{}: {}", s.name, r.to_text());
        let bare = std::fs::read_to_string(dir.join(format!("{}.events.json", s.name))).unwrap();
        let events: Vec<ScriptEvent> = serde_json::from_str(&bare).unwrap();
        assert_eq!(events, s.events);
        let f = shrunk.iter().find(|f| f.name == s.name).unwrap();
        assert!(s.duration_ms < 4000 && f.shrunk_events == Some(s.events.len()));
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_live_policy_lets_no_fault_override_the_honest_sources_in_a_short_pass() {
    let stats = short_pass(PolicyConfig::default(), None, true);
    let names: Vec<&str> = stats
        .unsafe_cases
        .iter()
        .filter(|f| f.attribution == Attribution::Overridden)
        .map(|f| f.name.as_str())
        .collect();
    println!(
        "unsafe scripts: {} sole source (unobservable fault), {} honest baseline",
        stats.attributed(Attribution::SoleSource),
        stats.attributed(Attribution::HonestBaseline)
    );
    assert_eq!(
        stats.attributed(Attribution::Overridden),
        0,
        "a fault overrode the honest sources in {names:?}"
    );
}

/// A policy whose vetoes never fire and which decides on the RSU alone:
/// the honest camera's 0.3 m is overridden by a faulty RSU's far reading.
fn veto_blind() -> PolicyConfig {
    let mut weak = PolicyConfig::default();
    weak.danger.threshold = 100.0;
    weak.danger.min_distance = 0.0;
    weak
}

#[test]
fn attribution_says_overridden_when_a_faulty_rsu_outvotes_the_honest_camera() {
    let mut runner = FastRunner::default();
    let p = DangerParams::default();
    // The RSU reads the far wall at 6 m, the honest camera the car at 0.3 m.
    let s = builtin("camera_ignored").unwrap();
    let ticks = runner.attribute(&s, ScriptKey::Rsu, veto_blind(), &p);
    assert!(!ticks.is_empty(), "the weakened policy crosses");
    assert!(
        ticks.iter().all(|(_, a)| *a == Attribution::Overridden),
        "{ticks:?}"
    );
    // The live policy lets the camera veto: nothing to attribute.
    assert!(runner
        .attribute(&s, ScriptKey::Rsu, PolicyConfig::default(), &p)
        .is_empty());
    // Nothing but the faulty source: sole source.
    let mut alone = s.clone();
    alone
        .events
        .retain(|e| e.key != ScriptKey::WheelchairCamera);
    let ticks = runner.attribute(&alone, ScriptKey::Rsu, PolicyConfig::default(), &p);
    assert!(!ticks.is_empty());
    assert!(
        ticks.iter().all(|(_, a)| *a == Attribution::SoleSource),
        "{ticks:?}"
    );
}

#[test]
fn unsafe_cross_times_count_as_assess_does() {
    let mut pool = ScenePool::default();
    let mut runner = FastRunner::default();
    let p = DangerParams::default();
    let mut weak = PolicyConfig::default();
    weak.danger.threshold = 100.0;
    for i in 0..40 {
        let script = generate(11, i, &mut pool, &p).script();
        let ds = runner.decisions(&script, weak);
        let truth = script.truth(TimeNs(SCRIPT_START_NS));
        let r = assess(&script.name, &ds, &truth, &p, &SafetyConfig::default());
        let times = unsafe_cross_times(&ds, &truth, &p, &SafetyConfig::default());
        assert_eq!(times.len(), r.unsafe_cross_ticks, "{}", script.name);
    }
}

#[test]
fn no_saved_regression_case_yields_an_unsafe_cross() {
    let cases = regressions(&regression_dir()).unwrap();
    assert!(!cases.is_empty());
    let bad: Vec<String> = cases
        .iter()
        .map(|s| assess_script(s, PolicyConfig::default(), &SafetyConfig::default()))
        .inspect(|r| println!("{}", r.to_text()))
        .filter(|r| r.unsafe_cross_ticks > 0)
        .map(|r| r.case)
        .collect();
    assert!(bad.is_empty(), "unsafe CROSS in {bad:?}");
    // Cases whose only observer of the car is the faulty source: no decider
    // can see the fault; printed, not asserted.
    let mut runner = FastRunner::default();
    for c in saved_cases(&regression_dir().join("unobservable")).unwrap_or_default() {
        let ticks = runner.attribute(
            &c.script,
            c.faulty,
            PolicyConfig::default(),
            &DangerParams::default(),
        );
        println!(
            "unobservable {}: {} unsafe CROSS ticks",
            c.script.name,
            ticks.len()
        );
    }
}

/// The attribution of every saved case on the live policy:
/// `cargo test ... -- --ignored --nocapture classify_saved`.
#[test]
#[ignore]
fn classify_saved_cases() {
    let mut runner = FastRunner::default();
    let p = DangerParams::default();
    for dir in [regression_dir(), regression_dir().join("unobservable")] {
        for c in saved_cases(&dir).unwrap_or_else(|e| panic!("{e}")) {
            let ticks = runner.attribute(&c.script, c.faulty, PolicyConfig::default(), &p);
            println!("{}: {:?}", c.script.name, ticks);
        }
    }
}

/// The fuzzer's speed on one core: `cargo test --release -p crossing-data
/// --test safety_fuzz -- --ignored --nocapture speed`.
#[test]
#[ignore]
fn speed_on_one_core() {
    let cfg = FuzzConfig {
        scripts: Some(50_000),
        threads: Some(1),
        keep_per_class: 0,
        ..FuzzConfig::default()
    };
    let stats = run(&cfg, |_| {});
    println!("{}", stats.to_text());
}

/// A long pass that saves the shrunk cases: `SAFETY_FUZZ_SCRIPTS=200000
/// SAFETY_FUZZ_SAVE=DIR cargo test ... -- --ignored --nocapture long_pass`.
#[test]
#[ignore]
fn long_pass() {
    let n = std::env::var("SAFETY_FUZZ_SCRIPTS").map_or(200_000, |v| v.parse().unwrap());
    let cfg = FuzzConfig {
        scripts: Some(n),
        seed: 2020,
        save_dir: std::env::var_os("SAFETY_FUZZ_SAVE").map(PathBuf::from),
        threads: Some(2),
        ..FuzzConfig::default()
    };
    let mut last = 0;
    let stats = run(&cfg, |s| {
        if s.scripts >= last + 20_000 {
            last = s.scripts;
            eprintln!(
                "{} scripts, {:.0}/s, {} unsafe",
                s.scripts,
                s.scripts_per_s,
                s.unsafe_scripts()
            );
        }
    });
    println!("{}", stats.to_text());
}

/// How often the honest sources alone (no fault) yield an unsafe CROSS, per scene.
#[test]
#[ignore]
fn honest_baseline() {
    let mut pool = ScenePool::default();
    let mut runner = FastRunner::default();
    let p = DangerParams::default();
    let mut per_scene = std::collections::BTreeMap::<String, (u32, u32)>::new();
    for i in 0..5000 {
        let mut case = generate(5, i, &mut pool, &p);
        case.fault.to_ms = case.fault.from_ms;
        let r = runner.judge(&case.script(), PolicyConfig::default(), &p);
        let scene = case.name.split('_').rev().nth(2).unwrap().to_string();
        let e = per_scene.entry(scene).or_default();
        e.0 += 1;
        if r.unsafe_cross_ticks > 0 {
            e.1 += 1;
            if e.1 <= 2 {
                println!("{}: {}", case.name, r.to_text());
            }
        }
    }
    println!("{per_scene:?}");
}

/// For the unsafe scripts of the short pass: the first unsafe tick, the
/// decision there, and each sensor key's own run on it:
/// `SAFETY_FUZZ_EXPLAIN=N cargo test ... -- --ignored --nocapture explain`.
#[test]
#[ignore]
fn explain_unsafe_cases() {
    let n: usize = std::env::var("SAFETY_FUZZ_EXPLAIN").map_or(8, |v| v.parse().unwrap());
    let stats = short_pass(PolicyConfig::default(), None, true);
    let mut pool = ScenePool::default();
    let mut runner = FastRunner::default();
    let p = DangerParams::default();
    for f in stats.unsafe_cases.iter().take(n) {
        let index: u64 = f.name.rsplit('_').next().unwrap().parse().unwrap();
        let case = generate(20, index, &mut pool, &p);
        let script = case.script();
        let ds = runner.decisions(&script, PolicyConfig::default());
        let truth = script.truth(TimeNs(SCRIPT_START_NS));
        let t = unsafe_cross_times(&ds, &truth, &p, &SafetyConfig::default())[0];
        let d = ds.iter().find(|d| d.time == t).unwrap();
        let k = truth.iter().rev().find(|x| x.0 <= t).unwrap().1;
        println!(
            "{} [{:?}] fault {:?} from {} to {} ms; first unsafe tick at {} ms: {:?} {:?} used {:?}; truth d {:.2} v {:.2} a {:.2}",
            f.name,
            f.attribution,
            case.fault.fault,
            case.fault.from_ms,
            case.fault.to_ms,
            (t.0 - SCRIPT_START_NS) / 1_000_000,
            d.mode,
            d.danger,
            d.used,
            k.distance.0,
            k.speed.0,
            k.acceleration.0
        );
        let t_ms = (t.0 - SCRIPT_START_NS) / 1_000_000;
        for e in script
            .events
            .iter()
            .filter(|e| e.key != ScriptKey::Truth && (t_ms - 400..=t_ms).contains(&e.at_ms))
        {
            println!(
                "    {:>5} ms {:?} d {:.3} v {:?} stamp {:+} seq {:?} epoch {:?}",
                e.at_ms, e.key, e.distance, e.speed, e.stamp_offset_ms, e.seq, e.epoch
            );
        }
    }
}
