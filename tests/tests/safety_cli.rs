//! The CI check of issue 9's target: `sim-bridge safety --seeds 10` (the real
//! binary) reports 0 unsafe CROSS ticks in every case — the recorded run
//! replayed live, every simulator scene × 10 seeds, every hazard script —
//! and the control script still crosses. Prints the table.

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
    assert_eq!(kinds("scene"), 6, "every scene");
    assert_eq!(kinds("hazard"), 7, "every hazard script and the control");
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
