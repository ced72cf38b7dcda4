//! The two-minute soak: `scripts/soak.py 120` runs both agents, both camera
//! nodes and the simulated feed (RSU 10 Hz, cameras 30 Hz with rendered
//! frames) and must meet the soak targets: RSS flat within 10 % after the
//! first minute and the agents' first closed recording segments, no
//! decision gap, no unsafe CROSS, recordings within the retention limit.
//! The hour-long run is the same script with 3600.

use std::process::Command;

use crossing_tests::{bin, workspace};

#[test]
fn two_minute_soak_meets_the_targets() {
    let release = bin("wheelchair").parent().unwrap().to_owned();
    let out = crossing_tests::temp_dir("soak");
    let o = Command::new("python3")
        .arg(workspace().join("scripts/soak.py"))
        .args(["120", "--every", "30", "--bin"])
        .arg(&release)
        .arg("--out")
        .arg(&out)
        .output()
        .expect("python3 scripts/soak.py runs");
    let stdout = String::from_utf8_lossy(&o.stdout);
    eprintln!("{stdout}\n{}", String::from_utf8_lossy(&o.stderr));
    let result: serde_json::Value = stdout
        .lines()
        .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
        .find(|v| v["event"] == "soak_result")
        .expect("a soak_result line");
    assert_eq!(result["decision_gaps"], 0, "{result}");
    assert_eq!(result["unsafe_cross_ticks"], 0, "{result}");
    assert_eq!(result["retention_ok"], true, "{result}");
    assert_eq!(result["rss_flat"], true, "{result}");
    assert_eq!(result["feed_failures"], serde_json::json!([]), "{result}");
    assert!(o.status.success(), "{result}");
    let _ = std::fs::remove_dir_all(&out);
}
