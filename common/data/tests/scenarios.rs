//! The seeded scenario simulator (`crossing_data::scenario`) and the dataset writer
//! (`crossing_data::dataset_write`): determinism, the verdicts the fusions give on
//! known situations, the sensor models' limits, and the CSV round trip.

use std::path::{Path, PathBuf};

use crossing_core::danger::{Danger, DangerParams, DangerVariant, Verdict};
use crossing_data::dataset::{self, Run};
use crossing_data::dataset_write::to_csv_string;
use crossing_data::evaluate::{evaluate, Evaluation};
use crossing_data::scenario::{simulate, Scenario, ScenarioConfig, ScenarioKind, SimSource};

fn scene(kind: ScenarioKind, seed: u64) -> (Scenario, Evaluation) {
    let sc = simulate(&ScenarioConfig::new(kind, seed));
    let ev = evaluate(&sc.run, &DangerParams::default(), DangerVariant::Guarded);
    (sc, ev)
}

fn verdict(p: &DangerParams, g: Option<f64>) -> Verdict {
    p.verdict(g.map_or(Danger::Unknown, Danger::Level))
}

/// Rows compared bit for bit (NaN equal to NaN), through their Debug form,
/// which prints every f64 in its shortest round-trip form.
fn same_rows(a: &Run, b: &Run) -> Result<(), String> {
    if a.rows.len() != b.rows.len() {
        return Err(format!("{} rows vs {}", a.rows.len(), b.rows.len()));
    }
    for (x, y) in a.rows.iter().zip(&b.rows) {
        let (dx, dy) = (format!("{x:?}"), format!("{y:?}"));
        if dx != dy {
            return Err(format!("row differs:\n  {dx}\n  {dy}"));
        }
    }
    Ok(())
}

const SEEDS: std::ops::RangeInclusive<u64> = 1..=10;

/// Ticks after the true danger's onset during which the fusions may still
/// say CROSS. This is the lag of the published processing chain, not a few
/// ticks: the RSU's 5-sample trailing mean at 10 Hz lags by about 0.2 s,
/// a sample is held up to 0.1 s until the next, and the 20-tick trailing
/// mean of the fused danger lags by about 0.1 s; the RSU reading hull to
/// hull and the minimum of four noisy readings (both make it read short)
/// win some of it back. Measured over seeds 1..=10: 4 to 28 ticks.
const ONSET_LAG_TICKS: usize = 30;

/// Seeds on which the distance fusion says CROSS later than the onset lag
/// in the passing scene: the wheelchair camera joins while the car is
/// close and reads it farther than the RSU, so the fused distance jumps up,
/// its speed is clipped to 0 and the fused danger drops below the
/// threshold for a while (see `known_hazard_distance_fusion_dips_when_a_camera_joins`).
const DISTANCE_FUSION_DIP_SEEDS: [u64; 1] = [5];

#[test]
fn same_seed_same_csv_different_seed_different_csv() {
    for kind in ScenarioKind::ALL {
        let a = simulate(&ScenarioConfig::new(kind, 7));
        let b = simulate(&ScenarioConfig::new(kind, 7));
        let c = simulate(&ScenarioConfig::new(kind, 8));
        assert_eq!(to_csv_string(&a.run), to_csv_string(&b.run), "{kind}");
        assert_eq!(a.samples, b.samples, "{kind}");
        assert_ne!(to_csv_string(&a.run), to_csv_string(&c.run), "{kind}");
    }
}

#[test]
fn passing_fused_verdicts_wait_from_true_danger_until_the_car_has_passed() {
    let p = DangerParams::default();
    let mut worst = 0;
    let mut dips = Vec::new();
    for seed in SEEDS {
        let (_, ev) = scene(ScenarioKind::Passing, seed);
        let s = &ev.series;
        let onset = s
            .tracker_danger
            .iter()
            .position(|g| g.is_some_and(|g| g >= p.threshold))
            .expect("the true danger crosses the threshold");
        let closest = (0..s.time_s.len())
            .filter(|&i| s.tracker_distance[i].is_some())
            .min_by(|&i, &j| {
                s.tracker_distance[i]
                    .unwrap()
                    .total_cmp(&s.tracker_distance[j].unwrap())
            })
            .unwrap();
        assert!(onset < closest);
        for (name, fused) in [
            ("distance fusion", &s.distance_fusion),
            ("danger fusion", &s.danger_fusion),
        ] {
            let late: Vec<usize> = (onset..=closest)
                .filter(|&i| verdict(&p, fused[i]) != Verdict::Wait)
                .collect();
            let lag = late.iter().map(|&i| i - onset + 1).max().unwrap_or(0);
            println!(
                "seed {seed}: {name}: onset {:.2} s, closest {:.2} s, CROSS on {} ticks, last at +{lag}",
                s.time_s[onset],
                s.time_s[closest],
                late.len()
            );
            if name == "distance fusion" && lag > ONSET_LAG_TICKS {
                dips.push(seed);
                continue;
            }
            assert!(
                lag <= ONSET_LAG_TICKS,
                "seed {seed}: {name} says CROSS at {:?} s while the truth is dangerous \
                 (onset {:.2} s, closest {:.2} s)",
                late.iter().map(|&i| s.time_s[i]).collect::<Vec<_>>(),
                s.time_s[onset],
                s.time_s[closest]
            );
            worst = worst.max(lag);
        }
    }
    assert_eq!(
        dips, DISTANCE_FUSION_DIP_SEEDS,
        "distance fusion late CROSS beyond the onset lag"
    );
    println!("worst onset lag: {worst} ticks (allowed {ONSET_LAG_TICKS})");
}

/// Characterises a hazard of the published distance fusion rather than a
/// wish: it fails once the hazard is gone, so that the allowance above is
/// removed with it.
#[test]
fn known_hazard_distance_fusion_dips_when_a_camera_joins() {
    let p = DangerParams::default();
    let (sc, ev) = scene(ScenarioKind::Passing, DISTANCE_FUSION_DIP_SEEDS[0]);
    let s = &ev.series;
    let joined = sc
        .samples_of(SimSource::WheelchairCamera)
        .next()
        .unwrap()
        .time
        .as_secs();
    let cross: Vec<f64> = (0..s.time_s.len())
        .filter(|&i| {
            s.time_s[i] > joined
                && s.time_s[i] < joined + 0.5
                && s.tracker_danger[i].is_some_and(|g| g >= p.threshold)
                && verdict(&p, s.distance_fusion[i]) == Verdict::Cross
        })
        .map(|i| s.time_s[i])
        .collect();
    println!("wheelchair camera joins at {joined:.3} s; distance fusion CROSS at {cross:?} s");
    assert!(!cross.is_empty(), "the dip is gone: remove the allowance");
}

#[test]
fn braking_fused_verdicts_return_to_cross_once_the_car_has_stood_for_a_second() {
    let p = DangerParams::default();
    for seed in SEEDS {
        let (sc, ev) = scene(ScenarioKind::Braking, seed);
        let s = &ev.series;
        let stopped = s
            .time_s
            .iter()
            .position(|&t| {
                sc.truth
                    .at(t)
                    .is_some_and(|g| g.approach_speed_mps.abs() < 1e-12)
            })
            .expect("the car stops");
        let g = sc.truth.at(s.time_s[stopped]).unwrap();
        assert!(
            g.distance_m > p.min_distance,
            "stands at {} m",
            g.distance_m
        );
        let settled = s
            .time_s
            .iter()
            .position(|&t| t >= s.time_s[stopped] + 1.0)
            .unwrap();
        assert!(settled + 100 < s.time_s.len(), "at least 1 s is checked");
        for (name, fused) in [
            ("distance fusion", &s.distance_fusion),
            ("danger fusion", &s.danger_fusion),
        ] {
            // It did warn while the car was coming...
            assert!(
                (0..stopped).any(|i| fused[i].is_some_and(|g| g >= p.threshold)),
                "seed {seed}: {name} never warned"
            );
            // ... and lets the wheelchair go once it stands.
            let waits: Vec<f64> = (settled..s.time_s.len())
                .filter(|&i| verdict(&p, fused[i]) == Verdict::Wait)
                .map(|i| s.time_s[i])
                .collect();
            assert!(
                waits.is_empty(),
                "seed {seed}: {name} says WAIT at {waits:?} s although the car stood since {:.2} s",
                s.time_s[stopped]
            );
        }
    }
}

#[test]
fn every_kind_gives_a_full_table_with_finite_fusion_rmse() {
    for kind in ScenarioKind::ALL {
        let (_, ev) = scene(kind, 1);
        println!("{}", ev.to_text());
        assert_eq!(ev.rows.len(), 6, "{kind}");
        for name in ["distance_fusion", "danger_fusion"] {
            let r = ev.row(name).unwrap();
            assert!(
                r.rmse.is_some_and(f64::is_finite),
                "{kind}: {name} RMSE {:?}",
                r.rmse
            );
        }
    }
}

#[test]
fn rsu_never_reports_beyond_its_range_or_outside_its_cone() {
    let kinds = [
        ScenarioKind::Passing,
        ScenarioKind::FarStart,
        ScenarioKind::TwoCars,
        ScenarioKind::StopAndGo,
    ];
    for kind in kinds {
        for seed in SEEDS {
            let mut cfg = ScenarioConfig::new(kind, seed);
            if kind == ScenarioKind::FarStart {
                cfg.start_along_m = 12.0; // starts beyond the 10 m range
                cfg.duration_s = 12.0;
            }
            let sc = simulate(&cfg);
            let m = cfg.sensors.range;
            let mut n = 0;
            for s in sc.samples_of(SimSource::Range) {
                n += 1;
                let g = sc.truth.at(s.time.as_secs()).unwrap();
                assert!(s.raw_distance.0 <= 10.0, "{kind}/{seed}: {s:?}");
                let edge = (g.lateral_m - cfg.car_half_width_m)
                    .max(0.0)
                    .atan2(g.along_m)
                    .to_degrees();
                assert!(g.along_m > 0.0 && edge <= 10.0, "{kind}/{seed}: {g:?}");
                assert!(
                    g.distance_m - m.body_offset_m <= 10.0,
                    "{kind}/{seed}: {g:?}"
                );
            }
            assert!(n > 0, "{kind}/{seed}: the RSU saw nothing");
            // The car does leave the cone near the crossing: the RSU is
            // silent for the last metre of every pass.
            if kind != ScenarioKind::StopAndGo {
                let close_and_seen = sc.samples_of(SimSource::Range).any(|s| {
                    let g = sc.truth.at(s.time.as_secs()).unwrap();
                    g.distance_m < 1.0
                });
                assert!(!close_and_seen, "{kind}/{seed}: seen inside 1 m");
            }
        }
    }
}

#[test]
fn cameras_deliver_nothing_beyond_their_range() {
    for kind in ScenarioKind::ALL {
        for seed in SEEDS {
            let cfg = ScenarioConfig::new(kind, seed);
            let sc = simulate(&cfg);
            for (src, range) in [
                (
                    SimSource::WheelchairCamera,
                    cfg.sensors.wheelchair_camera.max_range_m,
                ),
                (SimSource::DroneCamera, cfg.sensors.drone_camera.max_range_m),
            ] {
                for s in sc.samples_of(src) {
                    let g = sc.truth.at(s.time.as_secs()).unwrap();
                    assert!(g.distance_m <= range, "{kind}/{seed}: {src:?} {g:?}");
                    assert!(g.along_m > 0.0, "{kind}/{seed}: {src:?} behind: {g:?}");
                }
            }
        }
    }
}

#[test]
fn delivery_counts_match_the_rates() {
    // Braking: the car stands 1.2 m away from about 3.2 s to 7 s, inside
    // every sensor's reach.
    for seed in SEEDS {
        let mut cfg = ScenarioConfig::new(ScenarioKind::Braking, seed);
        // Let the drone camera reach the standing car (1.2 m); this test is
        // about rates, not ranges.
        cfg.sensors.drone_camera.max_range_m = 1.5;
        let sc = simulate(&cfg);
        let t0 = (0..700)
            .map(|i| i as f64 / 100.0)
            .find(|&t| sc.truth.at(t).unwrap().approach_speed_mps.abs() < 1e-12)
            .unwrap();
        let span = cfg.duration_s - t0;
        let rate = |src| {
            sc.samples_of(src)
                .filter(|s| s.time.as_secs() >= t0)
                .count() as f64
                / span
        };
        let s = cfg.sensors;
        for (src, want, tol) in [
            (SimSource::Tracker, s.tracker.rate_hz, 0.5),
            (SimSource::Range, s.range.rate_hz, 0.5),
            (
                SimSource::WheelchairCamera,
                s.wheelchair_camera.rate_hz * (1.0 - s.wheelchair_camera.miss_probability),
                3.0,
            ),
            (
                SimSource::DroneCamera,
                s.drone_camera.rate_hz * (1.0 - s.drone_camera.miss_probability),
                3.5,
            ),
        ] {
            let got = rate(src);
            assert!(
                (got - want).abs() <= tol,
                "seed {seed}: {src:?} {got:.2}/s, expected {want:.2}/s"
            );
        }
        // The whole run: the tracker is never missing.
        let n = sc.samples_of(SimSource::Tracker).count() as f64;
        assert!((n - 30.0 * cfg.duration_s).abs() <= 1.0, "tracker {n}");
    }
}

#[test]
fn flags_mark_deliveries_and_cells_are_empty_before_the_first() {
    let sc = simulate(&ScenarioConfig::new(ScenarioKind::Passing, 3));
    let run = &sc.run;
    let flagged = run.rows.iter().filter(|r| r.tracker.flag).count();
    // 30 Hz samples never share a 10 ms tick.
    assert_eq!(flagged, sc.samples_of(SimSource::Tracker).count());
    let first_cam = run
        .rows
        .iter()
        .position(|r| r.sources[crossing_core::Source::WheelchairCamera].flag)
        .unwrap();
    assert!(run.rows[..first_cam]
        .iter()
        .all(|r| r.sources[crossing_core::Source::WheelchairCamera]
            .state
            .is_none()));
    assert!(run.rows[first_cam..]
        .iter()
        .all(|r| r.sources[crossing_core::Source::WheelchairCamera]
            .state
            .is_some()));
    // Ticks are 10 ms apart from 0 to the duration.
    assert_eq!(run.rows.len(), 601);
    assert_eq!(run.rows[1].time_s, 0.01);
}

#[test]
fn written_scenario_reads_back_to_the_same_rows() {
    for kind in ScenarioKind::ALL {
        let sc = simulate(&ScenarioConfig::new(kind, 5));
        let text = to_csv_string(&sc.run);
        let back = dataset::parse(Path::new("scenario.csv"), &text).unwrap();
        same_rows(&sc.run, &back).unwrap();
        assert_eq!(to_csv_string(&back), text);
    }
}

#[test]
fn written_recorded_run_reads_back_to_the_same_rows() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let Some(p) = dataset::recorded_run_for_tests(&root) else {
        return;
    };
    let run = dataset::load(&p).unwrap();
    let text = to_csv_string(&run);
    let back = dataset::parse(&p, &text).unwrap();
    same_rows(&run, &back).unwrap();
    // The danger_tracker column we write is the published function of the
    // tracker's state, as in the file.
    let original = std::fs::read_to_string(&p).unwrap();
    let col = |t: &str| -> Vec<String> {
        t.lines()
            .skip(1)
            .map(|l| l.split(',').nth(7).unwrap().to_string())
            .collect()
    };
    for (ours, theirs) in col(&text).iter().zip(col(&original)) {
        match (ours.parse::<f64>(), theirs.parse::<f64>()) {
            (Ok(a), Ok(b)) => assert!((a - b).abs() < 1e-9, "{a} vs {b}"),
            _ => assert_eq!(ours.is_empty(), theirs.is_empty()),
        }
    }
}
