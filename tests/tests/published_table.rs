//! The paper's RMSE column, recomputed from the authors' recorded run.

use std::path::PathBuf;

use common::dataset;
use common::evaluate::evaluate;
use common::{DangerParams, DangerVariant};

/// Where the recorded run is: `$CROSSING_DATASET` or `../shared/datasets/...`.
fn dataset_path() -> Option<PathBuf> {
    let p = std::env::var_os("CROSSING_DATASET")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(env!("CARGO_MANIFEST_DIR"))
                .join("../../shared/datasets/decsos2024-exp1/pre_fusion_data.csv")
        });
    if p.exists() {
        return Some(p);
    }
    let msg = format!(
        "RECORDED RUN NOT FOUND at {} (set CROSSING_DATASET)",
        p.display()
    );
    if std::env::var_os("CI").is_some() {
        panic!("{msg}: required in CI");
    }
    eprintln!("WARNING: {msg}; skipping outside CI");
    None
}

#[test]
fn rmse_column_matches_the_paper() {
    let Some(p) = dataset_path() else { return };
    let run = dataset::load(&p).unwrap();
    let ev = evaluate(&run, &DangerParams::default(), DangerVariant::Published);
    println!("{}", ev.to_text());
    for (name, want) in [
        ("range", 0.582),
        ("wheelchair_camera", 0.948),
        ("drone_camera", 1.923),
        ("distance_fusion", 0.4475),
        ("danger_fusion", 0.361),
    ] {
        let got = ev.row(name).unwrap().rmse.unwrap();
        assert!(
            (got - want).abs() <= 0.0005,
            "{name}: RMSE {got:.5}, paper {want}"
        );
    }
}
