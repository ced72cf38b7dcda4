//! The truth-based safety metric over the case list: the recorded run and
//! every simulator scene, replayed through the live policy. (Every scene
//! with 10 seeds runs in `scenarios.rs`; 50 seeds here, ignored.)

use std::path::PathBuf;

use crossing_core::policy::PolicyConfig;
use crossing_core::safety::{SafetyConfig, SafetyReport};
use crossing_data::dataset;
use crossing_data::safety_cases::{assess_run, assess_scenes};

fn summary(rs: &[SafetyReport]) -> (usize, f64, f64) {
    let unsafe_ = rs.iter().map(|r| r.unsafe_cross_ticks).sum();
    let worst = rs
        .iter()
        .filter_map(|r| r.worst_lateness_ms)
        .fold(0.0, f64::max);
    let needless: f64 =
        rs.iter().filter_map(|r| r.needless_wait_share).sum::<f64>() / rs.len().max(1) as f64;
    (unsafe_, worst, needless)
}

fn scenes(seeds: u64) {
    let rs = assess_scenes(seeds, PolicyConfig::default(), &SafetyConfig::default());
    for r in &rs {
        println!("{}", r.to_text());
    }
    let (u, worst, needless) = summary(&rs);
    println!(
        "{} cases, {seeds} seeds per scene: unsafe CROSS ticks {u}, worst lateness {worst:.0} ms, mean needless WAIT share {needless:.3}",
        rs.len()
    );
    // Pooled per scene kind.
    for kind in crossing_data::scenario::ScenarioKind::ALL {
        let mut c = crossing_core::metrics::Confusion::default();
        for r in rs
            .iter()
            .filter(|r| r.case.starts_with(&format!("{kind}/")))
        {
            c.true_positive += r.confusion.true_positive;
            c.false_positive += r.confusion.false_positive;
            c.true_negative += r.confusion.true_negative;
            c.false_negative += r.confusion.false_negative;
        }
        let f = |x: Option<f64>| x.map_or("-".into(), |v| format!("{v:.3}"));
        println!(
            "{kind}: pooled precision {} recall {} needless WAIT {}",
            f(c.precision()),
            f(c.recall()),
            f((c.false_positive + c.true_negative > 0).then(|| {
                c.false_positive as f64 / (c.false_positive + c.true_negative) as f64
            })),
        );
    }
    let bad: Vec<&str> = rs
        .iter()
        .filter(|r| r.unsafe_cross_ticks > 0)
        .map(|r| r.case.as_str())
        .collect();
    assert!(bad.is_empty(), "unsafe CROSS in {bad:?}");
    assert!(rs.iter().all(|r| r.dangerous_ticks > 0 || r.ticks > 0));
}

#[test]
#[ignore = "50 seeds per scene: run with --ignored (about a second in release)"]
fn no_unsafe_cross_in_any_scene_fifty_seeds() {
    scenes(50);
}

#[test]
fn no_unsafe_cross_on_the_recorded_run() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let Some(p) = dataset::recorded_run_for_tests(&root) else {
        return;
    };
    let run = dataset::load(&p).unwrap();
    let r = assess_run(
        "recorded",
        &run,
        PolicyConfig::default(),
        &SafetyConfig::default(),
    );
    println!("{}", r.to_text());
    assert!(r.dangerous_ticks > 0, "the recorded run has danger");
    assert_eq!(r.unsafe_cross_ticks, 0, "{r:?}");
}

/// The paper's offline pipeline is untouched by the live policy: the RMSE
/// column reproduces to the fourth decimal (published variant and fusion).
#[test]
fn published_rmse_column_unchanged() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let Some(p) = dataset::recorded_run_for_tests(&root) else {
        return;
    };
    let run = dataset::load(&p).unwrap();
    let ev = crossing_data::evaluate::evaluate(
        &run,
        &crossing_core::DangerParams::default(),
        crossing_core::DangerVariant::Published,
    );
    for (name, want) in [
        ("range", 0.5817),
        ("wheelchair_camera", 0.9477),
        ("drone_camera", 1.9232),
        ("distance_fusion", 0.4475),
        ("danger_fusion", 0.3611),
    ] {
        let got = ev.row(name).unwrap().rmse.unwrap();
        println!("{name}: RMSE {got:.4}");
        assert!((got - want).abs() < 0.00005, "{name}: {got}");
    }
}

/// With the sensors reporting what they looked at (the RSU its background,
/// the cameras clear views), every scene stays free of unsafe CROSS, and the
/// empty road is crossed once the first samples are in.
#[test]
fn clear_observations_keep_every_scene_safe_and_the_empty_road_crossed() {
    use crossing_data::safety_cases::assess_scenario;
    use crossing_data::scenario::{ScenarioConfig, ScenarioKind};
    let cfg = PolicyConfig::default();
    let s = SafetyConfig::default();
    for kind in ScenarioKind::ALL {
        let mut total = (0usize, 0.0, 0.0);
        for seed in 1..=10 {
            let mut sc = ScenarioConfig::new(kind, seed);
            sc.sensors.report_clear = true;
            let r = assess_scenario(&sc, cfg, &s);
            assert_eq!(r.unsafe_cross_ticks, 0, "{}", r.to_text());
            let safe = (r.ticks - r.dangerous_ticks) as f64;
            total.0 += r.unsafe_cross_ticks;
            total.1 += r.needless_wait_share.unwrap_or(0.0) * safe;
            total.2 += safe;
        }
        println!(
            "{kind} x10 with clear observations: needless WAIT {:.3}",
            total.1 / total.2
        );
    }
    for seed in 1..=10 {
        let r = assess_scenario(&ScenarioConfig::new(ScenarioKind::EmptyRoad, seed), cfg, &s);
        assert_eq!(r.dangerous_ticks, 0);
        // Settling: two RSU samples (up to 200 ms) and 100 ms after the
        // first mode: at most 35 of the 601 ticks.
        let cross = r.confusion.true_negative;
        println!("empty_road/{seed}: CROSS on {cross} of {} ticks", r.ticks);
        assert!(cross * 100 >= (r.ticks - 35) * 95, "{}", r.to_text());
    }
}
