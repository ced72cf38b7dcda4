//! The tracking fusion (issue 13) on the authors' recorded run, through the
//! `wheelchair evaluate` binary: its row beside the paper's, its figures,
//! and its plot with the uncertainty band.
//!
//! Of the issue's targets on this run, distance RMSE at most 0.30 m is met
//! (asserted); recall at least 0.98 with precision at least 0.90 is NOT,
//! with noise numbers from the sensor models (nothing is fitted to the
//! run). The test asserts what holds, with a margin, and prints the honest
//! figures.

use crossing_tests::{dataset_path, evaluate_json};

#[test]
fn evaluate_prints_a_tracking_row_beside_the_papers_rows() {
    let Some(p) = dataset_path() else { return };
    let v = evaluate_json(&p);
    // The paper's six rows stay as they were; tracking is beside them.
    assert_eq!(v["rows"].as_array().unwrap().len(), 6);
    let r = &v["tracking"];
    assert_eq!(r["name"], "tracking");
    let get = |k: &str| r[k].as_f64().unwrap_or_else(|| panic!("{k} in {r}"));
    let (rmse, d_rmse) = (get("rmse"), get("distance_rmse_m"));
    let (acc, rec, prec) = (get("accuracy"), get("recall"), get("precision"));
    println!(
        "tracking: danger RMSE {rmse:.4}, distance RMSE {d_rmse:.4} m, accuracy {acc:.3}, \
         recall {rec:.3}, precision {prec:.3}, gated {}, health {}",
        r["gated"], r["health"]
    );
    println!(
        "targets: distance RMSE <= 0.30 m: {}; recall >= 0.98 with precision >= 0.90: {}",
        d_rmse <= 0.30,
        rec >= 0.98 && prec >= 0.90
    );
    // What holds (measured: distance RMSE 0.248 m, recall 0.967,
    // precision 0.807, accuracy 0.832), with a margin; the distance RMSE
    // target itself.
    assert!(d_rmse <= 0.30, "distance RMSE {d_rmse}");
    assert!(rec >= 0.96, "recall {rec}");
    assert!(prec >= 0.78, "precision {prec}");
    // Its accuracy and its recall are above every published fusion's on
    // this run.
    for name in ["distance_fusion", "danger_fusion", "voting_fusion"] {
        let row = v["rows"]
            .as_array()
            .unwrap()
            .iter()
            .find(|x| x["name"] == name)
            .unwrap();
        let other = row["accuracy"].as_f64().unwrap();
        assert!(acc > other, "accuracy {acc} vs {name} {other}");
        let other = row["recall"].as_f64().unwrap();
        assert!(rec > other, "recall {rec} vs {name} {other}");
    }
    // The window starts with the first source (the RSU at 4.23 s).
    assert!((get("window_start_s") - 4.23).abs() < 1e-9, "{r}");
    // Every source delivered samples to the track.
    for i in 0..3 {
        assert!(r["accepted"][i].as_u64().unwrap() >= 1, "{r}");
    }
    let text = crossing_tests::run_ok("wheelchair", &["evaluate".as_ref(), p.as_os_str()]);
    let text = String::from_utf8_lossy(&text);
    assert!(
        text.lines()
            .any(|l| l.starts_with("Tracking fusion") && l.contains("distance RMSE")),
        "{text}"
    );
}

#[test]
fn evaluate_plots_the_tracking_estimate_with_its_band() {
    let Some(p) = dataset_path() else { return };
    crossing_tests::assert_evaluate_plots(
        &p,
        "tracking-plots",
        &["tracking.png", "tracking_danger.png"],
    );
}

/// Every simulator scene, 50 seeds, through the live policy exactly as
/// sim-bridge publishes it (`crossing_data::safety_cases`, the generator
/// the binaries use): the tracking fusion against distance fusion, unsafe
/// CROSS ticks (the truth-based metric of `crossing_core::safety`) and
/// needless WAIT ticks (WAIT while the truth is safe). Asserted: no unsafe
/// CROSS for either fusion in any scene, with either degraded policy; with
/// `degraded = local` (where the fusion decides) fewer needless WAIT ticks
/// with tracking than with distance fusion in every scene (the issue's
/// target), and never more with the default policy.
#[test]
fn simulator_scenes_tracking_against_distance_fusion() {
    use crossing_core::fusion::FusionMethod;
    use crossing_core::policy::{Degraded, PolicyConfig};
    use crossing_core::safety::SafetyConfig;
    use crossing_data::safety_cases::assess_scene;
    use crossing_data::scenario::ScenarioKind;

    const SEEDS: u64 = 50;
    let s = SafetyConfig::default();
    // The default policy falls back to the RSU alone when the drone is not
    // fresh (most of every scene: the drone camera sees the car only
    // within 1.1 m), and a single-sensor verdict reads no fusion; with
    // `degraded = local` the mode's fusion decides then too.
    for degraded in [Degraded::default(), Degraded::Local] {
        let with = |fusion| PolicyConfig {
            fusion,
            degraded,
            ..PolicyConfig::default()
        };
        println!("degraded policy {degraded:?}:");
        let mut fewer = Vec::new();
        for kind in ScenarioKind::ALL {
            let mut unsafe_ = [0usize; 2];
            let mut needless = [0usize; 2];
            for seed in 1..=SEEDS {
                for (i, f) in [FusionMethod::Distance, FusionMethod::Tracking]
                    .into_iter()
                    .enumerate()
                {
                    let r = assess_scene(kind, seed, with(f), &s);
                    unsafe_[i] += r.unsafe_cross_ticks;
                    needless[i] += r.confusion.false_positive;
                }
            }
            println!(
                "  {kind:<13} x{SEEDS}: unsafe CROSS ticks distance {} tracking {}; \
                 needless WAIT ticks distance {} tracking {}",
                unsafe_[0], unsafe_[1], needless[0], needless[1]
            );
            assert_eq!(unsafe_[1], 0, "{kind}: tracking fusion crossed unsafely");
            assert_eq!(unsafe_[0], 0, "{kind}: distance fusion crossed unsafely");
            if degraded == Degraded::Local {
                assert!(
                    needless[1] < needless[0],
                    "{kind}: tracking {} needless WAIT ticks, distance fusion {}",
                    needless[1],
                    needless[0]
                );
            } else {
                assert!(needless[1] <= needless[0], "{kind}: {needless:?}");
            }
            fewer.push((kind, needless[1] < needless[0]));
        }
        println!("  fewer needless WAIT with tracking: {fewer:?}");
    }
}

/// The README's `[policy.tracking]` block is exactly the defaults, and a
/// settings file with it is accepted by the agent's own loader.
#[test]
fn readme_tracking_settings_are_the_defaults() {
    let readme = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../deploy/wheelchair/wheelchair.toml"),
    )
    .unwrap();
    let start = readme
        .find("\n[policy.tracking]")
        .expect("README documents [policy.tracking]")
        + 1;
    let block: String = readme[start..]
        .lines()
        .take_while(|l| !l.starts_with("```"))
        .map(|l| format!("{l}\n"))
        .collect();
    let dir = crossing_tests::temp_dir("tracking-readme");
    let file = dir.join("w.toml");
    std::fs::write(&file, format!("[policy]\nfusion = \"tracking\"\n{block}")).unwrap();
    let cfg = wheelchair::config::AgentConfig::load(Some(&file)).unwrap();
    assert_eq!(
        cfg.policy.fusion,
        crossing_core::fusion::FusionMethod::Tracking
    );
    assert_eq!(
        cfg.policy.tracking,
        crossing_core::tracking::TrackingConfig::default(),
        "{block}"
    );
    cfg.policy.validate().unwrap();
    let _ = std::fs::remove_dir_all(dir);
}

/// Two cars (`two_cars`): the sensors see the nearest car that has not yet
/// passed. When the first passes, every source jumps to the second; the
/// single track stays on the first (nearer, so WAIT) until five samples in
/// a row disagree, then restarts on the second: the nearest threat decides.
/// Fed the raw samples of the scene's generator straight into the filter.
#[test]
fn two_cars_the_track_moves_to_the_second_car_after_the_first_passes() {
    use crossing_core::tracking::{Tracker, TrackingConfig};
    use crossing_data::scenario::{simulate, ScenarioConfig, ScenarioKind};
    for seed in 1..=10 {
        let sc = simulate(&ScenarioConfig::new(ScenarioKind::TwoCars, seed));
        let mut tr = Tracker::new(TrackingConfig::default());
        let mut restarts_after_pass = 0;
        let mut late_error = 0.0f64;
        let mut late_samples = 0;
        let passed_s = sc.config.start_along_m / sc.config.speed_mps;
        for x in &sc.samples {
            let Some(s) = x.source.onboard() else {
                continue;
            };
            let before = tr.counters().tracks_started;
            let _ = tr.measure(s, x.time, x.raw_distance);
            let t = x.time.as_secs();
            if t > passed_s && tr.counters().tracks_started > before {
                restarts_after_pass += 1;
            }
            // Well after the switch the estimate follows the second car.
            if t > passed_s + 1.0 {
                let truth = sc.truth.at(t).unwrap().distance_m;
                let e = tr.estimate(x.time).unwrap();
                late_error = late_error.max((e.distance.0 - truth).abs() / truth);
                late_samples += 1;
            }
        }
        assert!(restarts_after_pass >= 1, "seed {seed}: no new track");
        assert!(
            late_samples >= 10,
            "seed {seed}: {late_samples} samples on the second car"
        );
        assert!(
            late_error < 0.25,
            "seed {seed}: relative error {late_error}"
        );
    }
}

/// The tracking filter's noise numbers are the simulator's sensor models
/// (the core cannot depend on `crossing-data`, so they are written twice;
/// this keeps the two equal).
#[test]
fn tracking_noise_is_the_simulators_sensor_models() {
    use crossing_core::tracking::SensorNoise;
    use crossing_core::tracking::{MIN_OF_FOUR_MEAN, MIN_OF_FOUR_SIGMA};
    use crossing_data::scenario::{CameraModel, RangeSensorModel};
    // The RSU reports the minimum of four readings of the simulator's σ.
    let rsu = RangeSensorModel::default();
    assert_eq!(rsu.readings, 4);
    let (range, sim) = (SensorNoise::RANGE, rsu.sigma_fraction);
    assert!((range.sigma_fraction - MIN_OF_FOUR_SIGMA * sim).abs() < 5e-4);
    assert!((range.short_fraction + MIN_OF_FOUR_MEAN * sim).abs() < 5e-4);
    assert_eq!(range.scale_sigma, 0.0);
    for (noise, cam) in [
        (SensorNoise::WHEELCHAIR_CAMERA, CameraModel::wheelchair()),
        (SensorNoise::DRONE_CAMERA, CameraModel::drone()),
    ] {
        // The per-run scale error is a state, the jitter white.
        assert_eq!(noise.scale_sigma, cam.scale_sigma, "{cam:?}");
        assert_eq!(noise.sigma_fraction, 0.0, "{cam:?}");
        assert_eq!(noise.short_fraction, 0.0, "{cam:?}");
        assert_eq!(noise.box_jitter_px, cam.jitter_px, "{cam:?}");
        assert!(
            (noise.width_focal_m_px - cam.object_width_m * cam.focal_px).abs() < 1e-9,
            "{cam:?}"
        );
    }
}
