//! `sim-bridge filtered-fusion` (the real binary, real OpenCV on rendered
//! frames): the recorded run with its camera columns re-measured through a
//! clear view and through heavy fog. The fog must blind the detector (else
//! this test shows nothing), the cameras must help the tracking fusion's
//! distance when they see, and neither fusion may give an unsafe CROSS in
//! either case: with the cameras blind and the drone silent the RSU decides
//! alone, the case that found hazard k of docs/safety.md.

use crossing_tests::{dataset_path, run_ok};

#[test]
fn fog_blinds_the_cameras_and_no_fusion_crosses_unsafely() {
    let Some(p) = dataset_path() else { return };
    let out = run_ok(
        "sim-bridge",
        &[
            "filtered-fusion".as_ref(),
            "--dataset".as_ref(),
            p.as_os_str(),
            "--filters".as_ref(),
            "none,fog:3".as_ref(),
            "--format".as_ref(),
            "json".as_ref(),
        ],
    );
    let rows: Vec<serde_json::Value> = String::from_utf8_lossy(&out)
        .lines()
        .map(|l| serde_json::from_str(l).expect("one JSON object per filter"))
        .collect();
    assert_eq!(rows.len(), 2, "{rows:?}");
    let (clear, fog) = (&rows[0], &rows[1]);
    assert_eq!(clear["filter"], "none");
    assert_eq!(fog["filter"], "fog-3");
    let detected = |r: &serde_json::Value, i: usize| r["detected"][i].as_u64().unwrap();
    let frames = clear["frames"].as_u64().unwrap();
    assert!(frames > 100, "{clear}");
    for cam in 0..2 {
        assert!(
            detected(clear, cam) * 10 >= frames * 9,
            "clear view: {clear}"
        );
        assert!(detected(fog, cam) * 10 <= frames, "heavy fog: {fog}");
    }
    let dist = |r: &serde_json::Value| r["tracking_distance_rmse_m"].as_f64().unwrap();
    assert!(dist(clear) < dist(fog), "clear {clear} vs fog {fog}");
    for r in &rows {
        assert_eq!(r["distance_fusion_unsafe_cross"], 0, "{r}");
        assert_eq!(r["tracking_unsafe_cross"], 0, "{r}");
        assert!(r["distance_fusion_rmse"].as_f64().is_some(), "{r}");
    }
    println!("{rows:#?}");
}
