//! The CI check of issue 9's target: `sim-bridge safety --seeds 10` (the real
//! binary) reports 0 unsafe CROSS ticks in every case — the recorded run
//! replayed live, every simulator scene × 10 seeds (with and without clear
//! observations, and the empty road), every hazard script — the control
//! script still crosses and the empty road is crossed. Prints the table.

use std::process::Command;

use crossing_tests::{bin, dataset_path};

#[test]
fn sim_bridge_safety_reports_no_unsafe_cross_in_any_case() {
    let mut cmd = Command::new(bin("sim-bridge"));
    cmd.args(["safety", "--seeds", "10", "--format", "json", "--check"]);
    let csv = dataset_path();
    if let Some(p) = &csv {
        cmd.arg("--dataset").arg(p);
    }
    let out = cmd.output().expect("sim-bridge safety runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "sim-bridge safety --check failed: {}\n{stdout}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_str(&stdout).expect("JSON report");
    let cases = v["cases"].as_array().expect("cases");
    let kinds = |k: &str| cases.iter().filter(|c| c["kind"] == k).count();
    assert_eq!(
        kinds("scene"),
        13,
        "every car scene, with and without clear observations, and the empty road"
    );
    assert_eq!(kinds("hazard"), 11, "every hazard script and the control");
    assert_eq!(kinds("recorded"), usize::from(csv.is_some()));
    for c in cases {
        assert_eq!(c["unsafe_cross_ticks"], 0, "{}: {c}", c["case"]);
        assert!(c["ticks"].as_u64().unwrap() > 300, "{}: scored", c["case"]);
        if c["kind"] == "hazard" && c["case"] != "control_far_car" {
            assert_eq!(c["cross_in_danger_ticks"], 0, "{}", c["case"]);
        }
        if c["kind"] == "scene" {
            assert_eq!(c["runs"], 10);
        }
    }
    let control = cases
        .iter()
        .find(|c| c["case"] == "control_far_car")
        .unwrap();
    assert!(
        control["confusion"]["true_negative"].as_u64().unwrap() > 100,
        "the control crosses"
    );
    // The empty road is crossed once the first samples are in.
    let empty = cases
        .iter()
        .find(|c| c["case"] == "empty_road x10")
        .unwrap();
    let (cross, ticks) = (
        empty["confusion"]["true_negative"].as_u64().unwrap(),
        empty["ticks"].as_u64().unwrap(),
    );
    assert!(
        cross * 100 >= ticks * 90,
        "empty road crossed on {cross} of {ticks} ticks"
    );
    let text = Command::new(bin("sim-bridge"))
        .args(["safety", "--seeds", "10"])
        .args(
            csv.iter()
                .flat_map(|p| ["--dataset".into(), p.display().to_string()]),
        )
        .output()
        .expect("text table");
    assert!(text.status.success());
    println!("{}", String::from_utf8_lossy(&text.stdout));
}

/// `sim-bridge fuzz-safety`: a short pass of the single-fault fuzzer through
/// the real binary finds no fault that overrides the honest sources, and
/// prints its table (scripts/s, every fault class).
#[test]
fn sim_bridge_fuzz_safety_finds_no_overriding_fault_in_a_short_pass() {
    let out = Command::new(bin("sim-bridge"))
        .args([
            "fuzz-safety",
            "--scripts",
            "3000",
            "--seed",
            "20",
            "--threads",
            "2",
        ])
        .output()
        .expect("sim-bridge fuzz-safety runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    println!("{stdout}");
    assert!(
        out.status.success(),
        "fuzz-safety failed: {}\n{stdout}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("3000 scripts"), "{stdout}");
    assert!(stdout.contains(" 0 overridden"), "{stdout}");
    for class in [
        "silence",
        "duplicate_publisher",
        "lying_rates",
        "lying_clear",
    ] {
        assert!(stdout.contains(class), "{class} in the table");
    }
}
