//! The fault laboratory as a test: `sim-bridge faultlab` runs the real
//! wheelchair and drone in their own network namespaces and injects every
//! fault of the matrix on the drone<->wheelchair link; this test asserts
//! on its JSON report (the harness lives only in sim-bridge/src/faultlab.rs).
//!
//! Asserted for every fault: the safety invariant (no CROSS from data older
//! than its deadline), decisions never stop (no step of more than 2 ticks),
//! degradation within the drone deadline + one tick of the last drone
//! sample (faults that cut the drone off), full fusion within 1 s of the
//! heal (partitions, flapping, 10 % and 30 % loss) or of the restarted
//! drone's first estimate, a restarted wheelchair starting with WAIT; 60 %
//! loss is run over TCP and over UDP and only measured (recovery reported,
//! not bounded); and
//! for the whole matrix: under 5 minutes, no namespace left behind.
//! Without the capability to create namespaces it skips (fails in CI).

use std::time::Duration;

use crossing_tests::netlab::{lab_namespaces, require_namespaces, run_faultlab};
use crossing_tests::temp_dir;

const MATRIX_BUDGET: Duration = Duration::from_secs(300);

/// The two tests look at the machine's namespaces: one at a time.
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

#[test]
fn fault_matrix_holds_every_bound() {
    let _g = SERIAL.lock().unwrap_or_else(|p| p.into_inner());
    if !require_namespaces() {
        return;
    }
    let out = temp_dir("faultlab");
    let (report, took) = run_faultlab(&out, &[], MATRIX_BUDGET).expect("the fault matrix ran");
    println!(
        "{}",
        std::fs::read_to_string(out.join("report.md")).unwrap_or_default()
    );
    println!("report and timelines in {}; took {took:?}", out.display());
    assert!(
        took < MATRIX_BUDGET,
        "the matrix took {took:?} (budget {MATRIX_BUDGET:?})"
    );
    let faults = report["faults"].as_array().expect("faults");
    let names: Vec<String> = faults
        .iter()
        .map(|f| {
            format!(
                "{}@{}",
                f["fault"].as_str().unwrap(),
                f["transport"].as_str().unwrap()
            )
        })
        .collect();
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
    let mut failures = Vec::new();
    for f in faults {
        let name = format!("{}@{}", f["fault"], f["transport"]);
        assert_eq!(
            f["invariant_violations"], 0,
            "{name}: CROSS on stale data: {}",
            f["failures"]
        );
        let checks = f["checks"].as_object().expect("checks");
        for must in ["invariant", "no_decision_gap"] {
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
        // (60 % loss may starve the link for the rest of the run: measured, not bounded.)
        assert!(
            fault == "loss60" || f["drone_received"].as_u64().unwrap() > 100,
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

#[test]
fn faultlab_refuses_an_unknown_fault_and_leaves_nothing() {
    let _g = SERIAL.lock().unwrap_or_else(|p| p.into_inner());
    let st = std::process::Command::new(crossing_tests::bin("sim-bridge"))
        .args(["faultlab", "--fault", "meteor", "--out"])
        .arg(temp_dir("faultlab-bad"))
        .output()
        .unwrap();
    assert!(!st.status.success(), "an unknown fault is an error");
    assert!(
        String::from_utf8_lossy(&st.stderr).contains("unknown fault"),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    if require_namespaces() {
        let mine: Vec<String> = lab_namespaces();
        assert!(mine.is_empty(), "{mine:?}");
    }
}
