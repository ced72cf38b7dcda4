//! The paper's table recomputed from the authors' recorded run, by the
//! library and by the `wheelchair evaluate` binary; and the streaming
//! engine checked against an independent batch computation.

use crossing_core::fusion::{FusionConfig, FusionEngine, SourceInput, TickInput};
use crossing_core::{DangerParams, DangerVariant, PerSource, Source, SourceSet};
use crossing_data::dataset;
use crossing_data::evaluate::evaluate;
use crossing_tests::dataset_path;

const PAPER_RMSE: [(&str, f64); 5] = [
    ("range", 0.582),
    ("wheelchair_camera", 0.948),
    ("drone_camera", 1.923),
    ("distance_fusion", 0.4475),
    ("danger_fusion", 0.361),
];

#[test]
fn rmse_column_matches_the_paper() {
    let Some(p) = dataset_path() else { return };
    let run = dataset::load(&p).unwrap();
    let ev = evaluate(&run, &DangerParams::default(), DangerVariant::Published);
    println!("{}", ev.to_text());
    for (name, want) in PAPER_RMSE {
        let got = ev.row(name).unwrap().rmse.unwrap();
        assert!(
            (got - want).abs() <= 0.0005,
            "{name}: RMSE {got:.5}, paper {want}"
        );
    }
    // The fusions' windows start where the paper says (t = 4.42 s).
    for name in ["distance_fusion", "danger_fusion"] {
        let start = ev.row(name).unwrap().window_start_s.unwrap();
        assert!((start - 4.42).abs() < 1e-9, "{name} starts at {start}");
    }
}

#[test]
fn evaluate_binary_prints_the_table_as_json() {
    let Some(p) = dataset_path() else { return };
    let v = crossing_tests::evaluate_json(&p);
    let rows = v["rows"].as_array().unwrap();
    let names: Vec<&str> = rows.iter().map(|r| r["name"].as_str().unwrap()).collect();
    assert_eq!(
        names,
        [
            "range",
            "wheelchair_camera",
            "drone_camera",
            "distance_fusion",
            "danger_fusion",
            "voting_fusion"
        ]
    );
    for (name, want) in PAPER_RMSE {
        let r = rows.iter().find(|r| r["name"] == name).unwrap();
        let got = r["rmse"].as_f64().unwrap();
        assert!((got - want).abs() <= 0.0005, "{name}: {got}");
        for k in ["accuracy", "recall", "precision"] {
            assert!(
                r[k].as_f64().is_some_and(|x| (0.0..=1.0).contains(&x)),
                "{name}.{k}"
            );
        }
    }
    let voting = rows.iter().find(|r| r["name"] == "voting_fusion").unwrap();
    assert!(voting["rmse"].is_null());
}

#[test]
fn evaluate_binary_writes_the_figures() {
    let Some(p) = dataset_path() else { return };
    crossing_tests::assert_evaluate_plots(
        &p,
        "plots",
        &["distance.png", "danger_sources.png", "danger_fusions.png"],
    );
}

/// An independent batch computation of the two smoothed fusions, written
/// from published-pipeline.md (whole-column operations, as the authors'
/// pandas code did), against the streaming engine fed tick by tick.
#[test]
fn streaming_engine_equals_a_batch_computation() {
    let Some(p) = dataset_path() else { return };
    let run = dataset::load(&p).unwrap();
    let prm = DangerParams::default();
    let n = run.rows.len();
    let t: Vec<f64> = run.rows.iter().map(|r| r.time_s).collect();
    let g = |k: &crossing_core::Kinematics| prm.published(k).level().unwrap_or(f64::NAN);

    // Danger fusion: per-row mean of defined per-source g, then rolling(20).mean().
    let g_mean: Vec<f64> = run
        .rows
        .iter()
        .map(|r| {
            let v: Vec<f64> = Source::ALL
                .iter()
                .filter_map(|s| r.sources[*s].state.map(|k| g(&k)))
                .filter(|x| !x.is_nan())
                .collect();
            if v.is_empty() {
                f64::NAN
            } else {
                v.iter().sum::<f64>() / v.len() as f64
            }
        })
        .collect();
    // Distance fusion: d_F per row; v_F, a_F on delivery instants, forward-filled.
    let d_f: Vec<f64> = run
        .rows
        .iter()
        .map(|r| {
            let v: Vec<f64> = Source::ALL
                .iter()
                .filter_map(|s| r.sources[*s].state.map(|k| k.distance.0))
                .collect();
            if v.is_empty() {
                f64::NAN
            } else {
                v.iter().sum::<f64>() / v.len() as f64
            }
        })
        .collect();
    let instants: Vec<usize> = (0..n)
        .filter(|&i| Source::ALL.iter().any(|s| run.rows[i].sources[*s].flag) && !d_f[i].is_nan())
        .collect();
    let mut v_at = vec![0.0; instants.len()];
    let mut a_at = vec![0.0; instants.len()];
    for j in 1..instants.len() {
        let (i0, i1) = (instants[j - 1], instants[j]);
        let dt = t[i1] - t[i0];
        v_at[j] = (-(d_f[i1] - d_f[i0]) / dt).clamp(0.0, 3.5);
        a_at[j] = -(v_at[j] - v_at[j - 1]) / dt;
    }
    let mut g_f = vec![f64::NAN; n];
    let mut j = None;
    for i in 0..n {
        if instants.get(j.map_or(0, |x: usize| x + 1)) == Some(&i) {
            j = Some(j.map_or(0, |x| x + 1));
        }
        if let (Some(j), false) = (j, d_f[i].is_nan()) {
            g_f[i] = g(&crossing_core::Kinematics {
                distance: crossing_core::Meters(d_f[i]),
                speed: crossing_core::MetersPerSecond(v_at[j]),
                acceleration: crossing_core::MetersPerSecond2(a_at[j]),
            });
        }
    }
    let rolling = |x: &[f64]| -> Vec<f64> {
        (0..n)
            .map(|i| {
                if i < 19 {
                    f64::NAN
                } else {
                    x[i - 19..=i].iter().sum::<f64>() / 20.0
                }
            })
            .collect()
    };
    let (batch_f, batch_d) = (rolling(&g_f), rolling(&g_mean));

    let mut engine = FusionEngine::new(FusionConfig {
        params: prm,
        variant: DangerVariant::Published,
        members: SourceSet::ALL,
        options: crossing_core::fusion::FusionOptions::PUBLISHED,
    });
    let mut defined = 0;
    for (i, r) in run.rows.iter().enumerate() {
        let out = engine.step(&TickInput {
            time: r.time(),
            sources: PerSource(Source::ALL.map(|s| SourceInput {
                state: r.sources[s].state,
                delivered: r.sources[s].flag,
            })),
        });
        for (name, streamed, batch) in [
            ("distance", out.distance_fusion.level(), batch_f[i]),
            ("danger", out.danger_fusion.level(), batch_d[i]),
        ] {
            match streamed {
                Some(x) => {
                    defined += 1;
                    assert!(
                        (x - batch).abs() <= 1e-12,
                        "{name} fusion at t={}: {x} vs {batch}",
                        t[i]
                    );
                }
                None => assert!(
                    batch.is_nan(),
                    "{name} fusion at t={}: none vs {batch}",
                    t[i]
                ),
            }
        }
    }
    assert!(defined > 2 * 400, "most ticks defined ({defined})");
}
