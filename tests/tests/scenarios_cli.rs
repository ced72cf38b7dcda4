//! `sim-bridge simulate` end to end: every scenario written as a table by
//! the real binary and evaluated by the real `wheelchair evaluate`, and one
//! scenario published live to a running wheelchair.
//!
//! The verdict checks are those of the scenario engineer's library tests
//! (common/tests/scenarios.rs), applied to the binaries' output instead of
//! the library's: the same seeds (1..=10), the same onset allowance
//! (`ONSET_LAG_TICKS` = 30: the lag of the published processing chain, not
//! a few ticks), the same known seed-5 hazard of the distance fusion in the
//! passing scene (the wheelchair camera joins close and reads farther than
//! the RSU, so the fused danger dips), and the same "stood for a second"
//! rule in the braking scene. The truth instants (closest approach, the
//! car standing) come from the library's simulator with the same seed; the
//! file the binary writes is checked to be the library's table byte for byte.

use std::path::Path;
use std::process::Command;
use std::time::Duration;

use crossing_core::danger::{Danger, DangerParams, Verdict};
use crossing_data::dataset_write::to_csv_string;
use crossing_data::scenario::{simulate, ScenarioConfig, ScenarioKind};
use crossing_tests::rig::Rig;
use crossing_tests::{bin, temp_dir, Proc};

/// As in common/tests/scenarios.rs.
const ONSET_LAG_TICKS: usize = 30;
/// As in common/tests/scenarios.rs: distance fusion only.
const DISTANCE_FUSION_DIP_SEEDS: [u64; 1] = [5];
const SEEDS: std::ops::RangeInclusive<u64> = 1..=10;

/// What `wheelchair evaluate --format json --series` printed: the series
/// and the verdicts are the binary's own, nothing is recomputed here.
struct BinSeries {
    time_s: Vec<f64>,
    tracker_danger: Vec<Option<f64>>,
    /// Fused danger, by row name.
    fused: std::collections::HashMap<&'static str, Vec<Option<f64>>>,
    /// Fused verdict, by row name.
    verdicts: std::collections::HashMap<&'static str, Vec<Verdict>>,
}

fn opt_series(v: &serde_json::Value) -> Vec<Option<f64>> {
    v.as_array()
        .expect("a series")
        .iter()
        .map(|x| {
            assert!(x.is_null() || x.is_f64() || x.is_i64() || x.is_u64(), "{x}");
            x.as_f64()
        })
        .collect()
}

impl BinSeries {
    fn from_json(json: &serde_json::Value, what: &str) -> BinSeries {
        let ser = &json["series"];
        let time_s: Vec<f64> = ser["time_s"]
            .as_array()
            .unwrap_or_else(|| panic!("{what}: no series in the JSON output"))
            .iter()
            .map(|x| x.as_f64().expect("time"))
            .collect();
        let mut fused = std::collections::HashMap::new();
        let mut verdicts = std::collections::HashMap::new();
        for name in ["distance_fusion", "danger_fusion"] {
            let f = opt_series(&ser[name]);
            assert_eq!(f.len(), time_s.len(), "{what}: {name}");
            fused.insert(name, f);
        }
        for name in ["distance_fusion", "danger_fusion", "voting_fusion"] {
            let v: Vec<Verdict> = serde_json::from_value(json["verdicts"][name].clone())
                .unwrap_or_else(|e| panic!("{what}: verdicts of {name}: {e}"));
            assert_eq!(v.len(), time_s.len(), "{what}: {name}");
            verdicts.insert(name, v);
        }
        let tracker_danger = opt_series(&ser["tracker_danger"]);
        assert_eq!(tracker_danger.len(), time_s.len(), "{what}");
        BinSeries {
            time_s,
            tracker_danger,
            fused,
            verdicts,
        }
    }
}

/// Writes the scenario with the binary (checked to be the library's table
/// byte for byte) and evaluates the file with the binary: its JSON table,
/// series and verdicts.
fn write_and_evaluate(kind: ScenarioKind, seed: u64, dir: &Path) -> (serde_json::Value, BinSeries) {
    let csv = dir.join(format!("{kind}-{seed}.csv"));
    let st = Command::new(bin("sim-bridge"))
        .args(["simulate", "--scenario", kind.name(), "--seed"])
        .arg(seed.to_string())
        .arg("--write")
        .arg(&csv)
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "simulate {kind} {seed}: {}",
        String::from_utf8_lossy(&st.stderr)
    );
    let written = std::fs::read_to_string(&csv).unwrap();
    let lib = to_csv_string(&simulate(&ScenarioConfig::new(kind, seed)).run);
    assert!(
        written == lib,
        "{kind}/{seed}: the written table is not the library's"
    );
    let out = Command::new(bin("wheelchair"))
        .arg("evaluate")
        .arg(&csv)
        .args(["--variant", "guarded", "--format", "json", "--series"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "evaluate {kind} {seed}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON evaluation");
    let ser = BinSeries::from_json(&json, &format!("{kind}/{seed}"));
    // The verdicts are those of the printed fused dangers (an undefined
    // danger is unknown, hence WAIT).
    let p = DangerParams::default();
    for name in ["distance_fusion", "danger_fusion"] {
        for (g, v) in ser.fused[name].iter().zip(&ser.verdicts[name]) {
            assert_eq!(
                p.verdict(g.map_or(Danger::Unknown, Danger::Level)),
                *v,
                "{kind}/{seed}: {name}"
            );
        }
    }
    (json, ser)
}

#[test]
fn every_scenario_writes_a_table_that_evaluates_to_six_rows() {
    let dir = temp_dir("scenarios-cli");
    for kind in ScenarioKind::ALL {
        let (ev, _) = write_and_evaluate(kind, 1, &dir);
        let rows = ev["rows"].as_array().expect("rows");
        assert_eq!(rows.len(), 6, "{kind}: {rows:?}");
        assert_eq!(ev["variant"], "guarded", "{kind}");
        for r in rows
            .iter()
            .filter(|r| r["name"].as_str().unwrap().ends_with("e_fusion"))
        {
            assert!(
                r["rmse"].as_f64().is_some_and(f64::is_finite),
                "{kind}: {r}"
            );
        }
    }
}

#[test]
fn passing_fused_verdict_waits_from_true_danger_until_the_car_has_passed() {
    let dir = temp_dir("scenarios-cli-passing");
    let p = DangerParams::default();
    let mut dips = Vec::new();
    for seed in SEEDS {
        let (ev, ser) = write_and_evaluate(ScenarioKind::Passing, seed, &dir);
        assert_eq!(ev["threshold"].as_f64(), Some(p.threshold));
        let t: Vec<Option<f64>> = ser.time_s.iter().map(|x| Some(*x)).collect();
        let truth = ser.tracker_danger.clone();
        let onset = truth
            .iter()
            .position(|g| g.is_some_and(|g| g >= p.threshold))
            .expect("the true danger crosses the threshold");
        // The car has passed at its closest approach (the library's truth).
        let sc = simulate(&ScenarioConfig::new(ScenarioKind::Passing, seed));
        let closest = (0..t.len())
            .filter(|&i| sc.truth.at(t[i].unwrap()).is_some())
            .min_by(|&i, &j| {
                let d = |k: usize| sc.truth.at(t[k].unwrap()).unwrap().distance_m;
                d(i).total_cmp(&d(j))
            })
            .unwrap();
        assert!(onset < closest, "seed {seed}");
        for name in ["distance_fusion", "danger_fusion"] {
            let verdicts = &ser.verdicts[name];
            let lag = (onset..=closest)
                .filter(|&i| verdicts[i] != Verdict::Wait)
                .map(|i| i - onset + 1)
                .max()
                .unwrap_or(0);
            if name == "distance_fusion" && lag > ONSET_LAG_TICKS {
                dips.push(seed);
                continue;
            }
            assert!(
                lag <= ONSET_LAG_TICKS,
                "seed {seed}: {name} says CROSS {lag} ticks after the true danger's onset \
                 (allowed {ONSET_LAG_TICKS})"
            );
        }
    }
    assert_eq!(
        dips, DISTANCE_FUSION_DIP_SEEDS,
        "late CROSS beyond the onset lag"
    );
}

#[test]
fn braking_fused_verdict_returns_to_cross_once_the_car_stands() {
    let dir = temp_dir("scenarios-cli-braking");
    let p = DangerParams::default();
    for seed in SEEDS {
        let (_, ser) = write_and_evaluate(ScenarioKind::Braking, seed, &dir);
        let t: Vec<f64> = ser.time_s.clone();
        let sc = simulate(&ScenarioConfig::new(ScenarioKind::Braking, seed));
        let stopped = t
            .iter()
            .position(|&x| {
                sc.truth
                    .at(x)
                    .is_some_and(|g| g.approach_speed_mps.abs() < 1e-12)
            })
            .expect("the car stops");
        let settled = t.iter().position(|&x| x >= t[stopped] + 1.0).unwrap();
        assert!(settled + 100 < t.len(), "at least 1 s is checked");
        for name in ["distance_fusion", "danger_fusion"] {
            let fused = &ser.fused[name];
            let verdicts = &ser.verdicts[name];
            assert!(
                (0..stopped).any(|i| fused[i].is_some_and(|g| g >= p.threshold)),
                "seed {seed}: {name} never warned while the car was coming"
            );
            let waits: Vec<f64> = (settled..t.len())
                .filter(|&i| verdicts[i] == Verdict::Wait)
                .map(|i| t[i])
                .collect();
            assert!(
                waits.is_empty(),
                "seed {seed}: {name} says WAIT at {waits:?} s although the car stood since {:.2} s",
                t[stopped]
            );
        }
    }
}

#[test]
fn simulate_needs_an_output() {
    let out = Command::new(bin("sim-bridge"))
        .args(["simulate", "--scenario", "passing"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let out = Command::new(bin("sim-bridge"))
        .args(["simulate", "--scenario", "nonsense", "--write", "/dev/null"])
        .output()
        .unwrap();
    assert!(!out.status.success(), "an unknown scenario is refused");
}

#[test]
fn published_scenario_reaches_the_wheelchair_sample_for_sample() {
    let mut rig = Rig::start("simulate-publish", &[]).unwrap();
    let args: Vec<String> = [
        "simulate",
        "--scenario",
        "braking",
        "--seed",
        "3",
        "--publish",
        "--lead-ms",
        "1500",
        "--connect",
        &rig.ep.wheelchair,
        "--connect",
        &rig.ep.drone,
        "--prefix",
        &rig.ep.prefix,
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let mut sb = Proc::start("simulate", &bin("sim-bridge"), &args, &rig.dir).unwrap();
    let start = sb
        .wait_json("replay_start", Duration::from_secs(15))
        .unwrap();
    let sc = simulate(&ScenarioConfig::new(ScenarioKind::Braking, 3));
    let streams = crossing_data::replay_streams::streams(&sc.run);
    assert_eq!(start["samples"].as_u64(), Some(streams.len() as u64));
    assert!(sb.wait_exit(Duration::from_secs(30)).unwrap().success());
    std::thread::sleep(Duration::from_millis(300));
    let rec = rig.finish().unwrap();
    rec.assert_every_tick();
    // Every onboard sample of the wheelchair and every truth sample the
    // binary published arrived at the wheelchair, in order, with its
    // sequence number, its stamp (base + scenario time, at speed 1) and
    // its values bit for bit; and nothing else arrived on those streams.
    use crossing_core::Source;
    use crossing_data::record::InputEvent;
    use crossing_data::replay_streams::StreamSource;
    let base = start["base_ns"].as_i64().expect("base_ns");
    for src in [Source::Range, Source::WheelchairCamera] {
        let want: Vec<_> = streams
            .iter()
            .filter(|s| s.source == StreamSource::Onboard(src))
            .collect();
        let got = rec.measurements(src);
        assert!(!want.is_empty(), "{src}: the scenario has samples");
        assert_eq!(
            got.len(),
            want.len(),
            "{src}: samples published vs received"
        );
        let epoch = got[0].1.epoch;
        for (i, (w, (_, m))) in want.iter().zip(&got).enumerate() {
            let k = m
                .kinematics
                .unwrap_or_else(|| panic!("{src} #{i}: no rates"));
            assert_eq!(
                (m.epoch, m.seq, m.time.0, m.distance.0),
                (epoch, w.seq, base + w.time.0, w.state.distance.0),
                "{src} sample #{i}"
            );
            assert_eq!(
                (k.distance.0, k.speed.0, k.acceleration.0),
                (w.state.distance.0, w.state.speed.0, w.state.acceleration.0),
                "{src} sample #{i}: rates"
            );
        }
    }
    let want: Vec<_> = streams
        .iter()
        .filter(|s| s.source == StreamSource::Tracker)
        .collect();
    let got: Vec<_> = rec
        .inputs
        .iter()
        .filter_map(|e| match e {
            InputEvent::Truth { truth, .. } => Some(*truth),
            _ => None,
        })
        .collect();
    assert_eq!(got.len(), want.len(), "truth samples published vs received");
    for (i, (w, t)) in want.iter().zip(&got).enumerate() {
        assert_eq!(
            (t.seq, t.time_ns, t.distance, t.speed, t.acceleration),
            (
                w.seq,
                base + w.time.0,
                w.state.distance.0,
                w.state.speed.0,
                w.state.acceleration.0
            ),
            "truth sample #{i}"
        );
    }
    // The drone camera's samples (none in braking/3) went to the drone,
    // whose estimates reached the wheelchair; no refused payload on any key.
    let drone_samples = streams
        .iter()
        .filter(|s| s.source == StreamSource::Onboard(Source::DroneCamera))
        .count();
    assert_eq!(
        rec.measurements(Source::DroneCamera).is_empty(),
        drone_samples == 0,
        "{drone_samples} drone camera samples published"
    );
    assert!(
        !rec.inputs
            .iter()
            .any(|e| matches!(e, InputEvent::Refused { .. })),
        "a published payload was refused"
    );
    assert!(rec.decisions.iter().any(|d| d.verdict == Verdict::Wait));
}
