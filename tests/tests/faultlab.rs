//! The fault laboratory as a test: `sim-bridge faultlab` runs the real
//! wheelchair and drone in their own network namespaces and injects faults
//! on the drone<->wheelchair link; these tests assert on its JSON report
//! (the harness lives only in sim-bridge/src/faultlab/; the analysis of the
//! bounds is unit-tested there on hand-made recordings).
//!
//! * `fault_matrix_holds_every_bound` (moving car, the `passing` scene):
//!   for every fault the data-age invariant (no CROSS from data older than
//!   its deadline), the truth-based invariant (0 unsafe CROSS: no CROSS
//!   more than R = 100 ms after the truth turned dangerous), decisions
//!   never stop, degradation within the drone deadline + one tick (faults
//!   that cut the drone off), full fusion within 1 s of the heal
//!   (partitions, flapping, 10 % and 30 % loss) or of the restarted drone's
//!   first estimate, a restarted wheelchair starting with WAIT; 60 % loss
//!   over TCP and UDP only measured; under 4 minutes, no namespace left.
//! * `braking_scene_partition_and_restart_are_safe`: the `braking` scene
//!   under a partition and a wheelchair restart.
//! * `a_parameterised_fault_repeated_gives_the_summary`: 45 % loss for 2 s,
//!   three times: the distribution table (JSON, CSV, PNG).
//! * `out_of_range_parameters_and_unknown_faults_are_refused`.
//!
//! The whole matrix over every feed and transport is `#[ignore]`d
//! (`full_matrix_over_every_feed_and_transport`, about 8 minutes).
//! Without the capability to create namespaces they skip (fail in CI).

use std::time::Duration;

use crossing_tests::netlab::{lab_namespaces, require_namespaces, run_faultlab};
use crossing_tests::{serial, temp_dir};
use serde_json::Value;

/// Asserts every checked bound of every run held, and that the bounds that
/// must be checked for each fault were.
fn assert_every_bound(report: &Value) {
    let faults = report["faults"].as_array().expect("faults");
    assert!(!faults.is_empty());
    let mut failures = Vec::new();
    for f in faults {
        let name = format!("{}@{}#{}", f["fault"], f["transport"], f["repeat"]);
        assert_eq!(
            f["invariant_violations"], 0,
            "{name}: CROSS on stale data: {}",
            f["failures"]
        );
        assert_eq!(
            f["unsafe_cross"], 0,
            "{name}: unsafe CROSS (truth dangerous for more than R): {} {}",
            f["safety"], f["failures"]
        );
        // (A killed wheelchair may be down for the whole dangerous stretch;
        // the steady feed's car stands far off and is never dangerous.)
        assert!(
            f["fault"] == "kill_wheelchair"
                || report["feed"] == "steady"
                || f["safety"]["dangerous_ticks"].as_u64().unwrap_or(0) > 0,
            "{name}: the moving car was dangerous at some point: {}",
            f["safety"]
        );
        let checks = f["checks"].as_object().expect("checks");
        for must in ["invariant", "no_unsafe_cross", "no_decision_gap"] {
            assert!(checks.contains_key(must), "{name}: {must} not checked");
        }
        let fault = f["fault"].as_str().unwrap();
        if ["partition", "partition_oneway", "flap", "kill_drone"].contains(&fault) {
            assert!(checks.contains_key("degraded_in_time"), "{name}");
        }
        if [
            "partition",
            "partition_oneway",
            "flap",
            "loss10",
            "loss30",
            "kill_drone",
        ]
        .contains(&fault)
        {
            assert!(checks.contains_key("recovered_within_1s"), "{name}");
        }
        if fault == "kill_wheelchair" {
            assert!(checks.contains_key("restart_waits_until_fresh"), "{name}");
        }
        for (check, held) in checks {
            if held != true {
                failures.push(format!("{name}: {check} failed: {}", f["failures"]));
            }
        }
        // (Loss above 30 % may starve the link for the rest of the run:
        // measured, not bounded.)
        let heavy_loss = f["spec"]["kind"]["pct"].as_u64().is_some_and(|p| p > 30);
        assert!(
            heavy_loss || f["drone_received"].as_u64().unwrap() > 100,
            "{name}: the drone was delivering ({} received)",
            f["drone_received"]
        );
    }
    assert!(
        failures.is_empty(),
        "bounds broken:\n{}",
        failures.join("\n")
    );
    assert_eq!(
        report["leftover_namespaces"].as_array().map(Vec::len),
        Some(0),
        "{}",
        report["leftover_namespaces"]
    );
    let left = lab_namespaces();
    assert!(left.is_empty(), "namespaces left behind: {left:?}");
}

fn names(report: &Value) -> Vec<String> {
    report["faults"]
        .as_array()
        .expect("faults")
        .iter()
        .map(|f| {
            format!(
                "{}@{}",
                f["fault"].as_str().unwrap(),
                f["transport"].as_str().unwrap()
            )
        })
        .collect()
}

fn run(label: &str, args: &[&str], budget: Duration) -> (Value, std::path::PathBuf) {
    let out = temp_dir(label);
    let (report, took) = run_faultlab(&out, args, budget).expect("the fault laboratory ran");
    println!(
        "{}",
        std::fs::read_to_string(out.join("report.md")).unwrap_or_default()
    );
    println!("report and timelines in {}; took {took:?}", out.display());
    assert!(took < budget, "took {took:?} (budget {budget:?})");
    (report, out)
}

#[test]
fn fault_matrix_holds_every_bound() {
    let _g = serial();
    if !require_namespaces() {
        return;
    }
    let (report, _) = run(
        "faultlab",
        &["--feed", "passing", "--seed", "1"],
        Duration::from_secs(240),
    );
    let names = names(&report);
    for want in [
        "partition",
        "partition_oneway",
        "loss10",
        "loss30",
        "loss60",
        "bw64k",
        "kill_drone",
        "kill_wheelchair",
        "flap",
    ] {
        assert!(
            names.iter().any(|n| n.starts_with(&format!("{want}@"))),
            "{want} missing from the matrix: {names:?}"
        );
    }
    assert!(
        names.iter().any(|n| n == "loss60@tcp") && names.iter().any(|n| n == "loss60@udp"),
        "60 % loss measured over TCP and UDP: {names:?}"
    );
    assert_every_bound(&report);
}

#[test]
fn braking_scene_partition_and_restart_are_safe() {
    let _g = serial();
    if !require_namespaces() {
        return;
    }
    let (report, _) = run(
        "faultlab-braking",
        &[
            "--feed",
            "braking",
            "--seed",
            "2",
            "--fault",
            "partition",
            "--fault",
            "kill_wheelchair",
            "--fault-at",
            "1.5",
        ],
        Duration::from_secs(90),
    );
    assert_eq!(names(&report), ["partition@tcp", "kill_wheelchair@tcp"]);
    assert_every_bound(&report);
}

/// The drone's clock 500 ms ahead (its test-only offset) under 30 % loss
/// both ways: the wheelchair's offset estimate stays within 2 ms of the
/// injected one, keeps counting as synchronised through the loss, and
/// converged within 3 s; every other bound holds as well.
#[test]
fn the_drone_clock_offset_is_estimated_within_2_ms_under_30_percent_loss() {
    let _g = serial();
    if !require_namespaces() {
        return;
    }
    let (report, _) = run(
        "faultlab-clock",
        &["--fault", "loss30", "--drone-clock-offset-ms", "500"],
        Duration::from_secs(90),
    );
    assert_eq!(names(&report), ["loss30@tcp"]);
    assert_every_bound(&report);
    let f = &report["faults"][0];
    let c = &f["clock"];
    println!("clock under loss30: {c}");
    assert_eq!(f["checks"]["clock_within_2ms"], true, "{c}");
    assert_eq!(c["injected_ms"], 500.0);
    assert!(c["max_error_ms"].as_f64().unwrap() <= 2.0, "{c}");
    assert!(
        c["synced_during_fault"].as_u64().unwrap() > 0,
        "the estimate stays usable through the loss: {c}"
    );
    assert!(c["convergence_ms"].as_f64().unwrap() <= 3000.0, "{c}");
}

/// The link over mutual TLS with deny-by-default access control (every link
/// of the run, certificates made fresh by `crossing-deploy`): a partition,
/// 30 % loss and a killed drone that restarts hold every bound, as over TCP.
#[test]
fn faults_over_mutual_tls_hold_every_bound() {
    let _g = serial();
    if !require_namespaces() {
        return;
    }
    let (report, out) = run(
        "faultlab-tls",
        &[
            "--fault",
            "partition@tls",
            "--fault",
            "loss30@tls",
            "--fault",
            "kill_drone@tls",
        ],
        Duration::from_secs(150),
    );
    assert_eq!(
        names(&report),
        ["partition@tls", "loss30@tls", "kill_drone@tls"]
    );
    assert_every_bound(&report);
    // The runs are TLS: each has its own certificates and Zenoh files.
    let run_dir = out.join("partition-tls");
    assert!(run_dir.join("tls/certs/wheelchair.pem").exists());
    let cfg = std::fs::read_to_string(run_dir.join("tls/zenoh/drone.json5")).unwrap();
    assert!(cfg.contains("access_control"), "{cfg}");
}

#[test]
fn a_parameterised_fault_repeated_gives_the_summary() {
    let _g = serial();
    if !require_namespaces() {
        return;
    }
    let (report, out) = run(
        "faultlab-repeat",
        &[
            "--loss",
            "45",
            "--fault-for",
            "2",
            "--repeat",
            "3",
            "--transport",
            "udp",
        ],
        Duration::from_secs(120),
    );
    assert_eq!(names(&report), ["loss45@udp", "loss45@udp", "loss45@udp"]);
    assert_every_bound(&report);
    let summary = report["summary"].as_array().expect("summary");
    assert_eq!(summary.len(), 1, "{summary:?}");
    let row = &summary[0];
    assert_eq!(row["fault"], "loss45");
    assert_eq!(row["repeats"], 3);
    assert_eq!(row["for_s"], 2.0);
    for m in [
        "time_to_degrade_ms",
        "time_to_recover_ms",
        "decisions_lost",
        "unsafe_cross",
    ] {
        for s in ["median", "p95", "max"] {
            assert!(row[m].get(s).is_some(), "{m}.{s} missing: {row}");
        }
    }
    assert_eq!(row["unsafe_cross"]["n"], 3, "every repeat had truth: {row}");
    assert_eq!(row["unsafe_cross"]["max"], 0.0);
    let csv = std::fs::read_to_string(out.join("summary.csv")).expect("summary.csv");
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    for col in [
        "fault",
        "time_to_degrade_ms_median",
        "time_to_recover_ms_p95",
        "decisions_lost_max",
        "unsafe_cross_max",
    ] {
        assert!(header.split(',').any(|c| c == col), "{col} not in {header}");
    }
    assert!(lines.next().unwrap().starts_with("loss45,udp,"), "{csv}");
    assert!(out.join("repeats.png").metadata().unwrap().len() > 1000);
}

#[test]
fn out_of_range_parameters_and_unknown_faults_are_refused() {
    let _g = serial();
    for (args, want) in [
        (&["--fault", "meteor"][..], "unknown fault"),
        (&["--loss", "120"][..], "--loss 120 % is outside"),
        (&["--bandwidth", "2"][..], "--bandwidth 2 kbit/s is outside"),
        (&["--repeat", "0"][..], "--repeat 0 is outside"),
        (
            &["--transport", "carrier-pigeon"][..],
            "tcp, udp, tls or quic",
        ),
        (&["--transport", "quic"][..], "quic is not supported"),
        (
            &["--drone-clock-offset-ms", "20000"][..],
            "within -10000..=10000",
        ),
        (
            &["--feed", "meteor"][..],
            "expected steady, passing, braking",
        ),
    ] {
        let st = std::process::Command::new(crossing_tests::bin("sim-bridge"))
            .arg("faultlab")
            .args(args)
            .arg("--out")
            .arg(temp_dir("faultlab-bad"))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&st.stderr);
        assert!(!st.status.success(), "{args:?} is an error");
        assert!(err.contains(want), "{args:?}: {err}");
    }
    if require_namespaces() {
        let mine: Vec<String> = lab_namespaces();
        assert!(mine.is_empty(), "{mine:?}");
    }
}

#[test]
#[ignore = "the whole matrix over every feed and transport: about 8 minutes"]
fn full_matrix_over_every_feed_and_transport() {
    let _g = serial();
    if !require_namespaces() {
        return;
    }
    for (feed, transport) in [("braking", "udp"), ("steady", "tcp")] {
        let (report, _) = run(
            "faultlab-full",
            &["--feed", feed, "--transport", transport],
            Duration::from_secs(300),
        );
        assert_every_bound(&report);
    }
}
