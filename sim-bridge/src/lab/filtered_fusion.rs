//! `sim-bridge filtered-fusion`: how the fusions fare when the cameras see
//! through fog, rain, glare or darkness. The recorded run's two camera
//! columns are measured again from rendered frames of its tracker
//! trajectory, each frame degraded by one environmental filter and read by
//! the marker detector; the recorded RSU column is kept. Per filter it
//! reports the detection rate, the offline table's RMSE of distance fusion
//! and of the tracking fusion (`crossing_data::evaluate`, the code behind
//! `wheelchair evaluate`), and the live policy's unsafe CROSS with each of
//! the two fusions (`crossing_data::safety_cases`, the code behind
//! `sim-bridge safety`).
//!
//! Not a weather model: the filters are `crossing_vision::filters`'
//! image-space degradations, and the frames are `sim-bridge render`'s (no
//! occlusion, no motion blur).

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use crossing_core::danger::{DangerParams, DangerVariant};
use crossing_core::fusion::FusionMethod;
use crossing_core::kinematics::{EstimatorConfig, KinematicsEstimator};
use crossing_core::policy::PolicyConfig;
use crossing_core::safety::SafetyConfig;
use crossing_core::units::TimeNs;
use crossing_core::{Meters, Source};
use crossing_data::dataset::{self, Cell, Run};
use crossing_data::evaluate::{evaluate, RowKind};
use crossing_data::safety_cases::assess_run;
use crossing_vision::{DetectorConfig, Filter, RenderConfig, Renderer};
use serde::Serialize;

use crate::feed::render::{frame, parse_filter, plan, Cam};
use crate::lab::safety::Format;

/// `sim-bridge filtered-fusion` options.
#[derive(Debug, clap::Args)]
pub struct FilteredFusionArgs {
    /// The recorded run (dataset CSV); default: $CROSSING_DATASET or
    /// ../shared/datasets/decsos2024-exp1/pre_fusion_data.csv.
    #[arg(long)]
    pub dataset: Option<PathBuf>,
    /// Filters, comma-separated `KIND:LEVEL` or `none` (default: none and
    /// fog, rain, brightness, darkness at levels 1, 2, 3).
    #[arg(long, value_delimiter = ',', value_parser = parse_filter)]
    pub filters: Vec<Filter>,
    /// Camera frames per second.
    #[arg(long, default_value_t = 30.0)]
    pub fps: f64,
    /// Also write each filter's re-measured run into DIR as `<filter>.csv`
    /// (the dataset layout: `wheelchair evaluate` and `sim-bridge replay` read it).
    #[arg(long, value_name = "DIR")]
    pub write_runs: Option<PathBuf>,
    /// Output: text (a Markdown table) or json (one JSON object per filter).
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
}

/// One filter's figures.
#[derive(Debug, Clone, Serialize)]
pub struct FilterRow {
    /// The filter (`none`, `fog-2`, ...).
    pub filter: String,
    /// Frames rendered per camera.
    pub frames: usize,
    /// Frames with a detection: wheelchair camera, drone camera.
    pub detected: [usize; 2],
    /// RMSE of distance fusion's danger against the tracker's (the table's column).
    pub distance_fusion_rmse: Option<f64>,
    /// RMSE of the tracking fusion's danger against the tracker's.
    pub tracking_rmse: Option<f64>,
    /// RMSE of the tracking fusion's distance against the tracker's (m).
    pub tracking_distance_rmse_m: Option<f64>,
    /// Unsafe CROSS ticks of the live policy deciding with distance fusion.
    pub distance_fusion_unsafe_cross: usize,
    /// Unsafe CROSS ticks of the live policy deciding with the tracking fusion.
    pub tracking_unsafe_cross: usize,
    /// Needless WAIT share, distance fusion live.
    pub distance_fusion_needless_wait: Option<f64>,
    /// Needless WAIT share, tracking fusion live.
    pub tracking_needless_wait: Option<f64>,
}

/// The cameras of the table, as `sim-bridge render` renders them by default.
fn cams() -> [Cam; 2] {
    let cam = |source, seed, lateral_m| Cam {
        source,
        render: RenderConfig {
            seed,
            ..RenderConfig::default()
        },
        lateral_m,
    };
    [
        cam(Source::WheelchairCamera, 7, 0.0),
        cam(Source::DroneCamera, 11, 0.3),
    ]
}

/// `run` with its camera columns measured from frames degraded by `filter`.
/// Returns the new run and the detections per camera.
pub fn remeasured(run: &Run, filter: Filter, fps: f64) -> Result<(Run, usize, [usize; 2])> {
    let (frames, _) = plan(run, fps)?;
    if frames.is_empty() {
        bail!("the run has no renderable tracker trajectory");
    }
    let mut out = run.clone();
    let mut detected = [0usize; 2];
    let mut det = DetectorConfig::default().build()?;
    for (c, cam) in cams().iter().enumerate() {
        let mut renderer = Renderer::new(cam.render)?;
        let params = cam.render.camera.distance_params();
        let mut est = KinematicsEstimator::new(EstimatorConfig::published(cam.source));
        // (row index, state) of every detection, in time order.
        let mut hits = Vec::new();
        for (k, f) in frames.iter().enumerate() {
            let img = frame(&mut renderer, cam, filter, k, f)?;
            let best = det
                .detect(&img)?
                .into_iter()
                .max_by(|a, b| a.confidence.total_cmp(&b.confidence));
            let Some(d) = best.and_then(|b| params.distance(b.bbox.w)) else {
                continue;
            };
            let t = TimeNs(f.t_ns);
            // The row (tick) the frame belongs to: the first at or after it.
            let row = out.rows.partition_point(|r| r.time() < t);
            if row == out.rows.len() {
                break;
            }
            let state = est
                .push(t, Meters(d.0))
                .with_context(|| format!("frame {k} of the {}", cam.source))?;
            hits.push((row, state));
            detected[c] += 1;
        }
        // Forward-filled like the recorded table: a state from the first
        // detection on, flagged on the rows where a frame was detected.
        let mut next = hits.iter().peekable();
        let mut cur = None;
        for (i, r) in out.rows.iter_mut().enumerate() {
            let mut flag = false;
            while let Some(&&(row, state)) = next.peek() {
                if row != i {
                    break;
                }
                cur = Some(state);
                flag = true;
                next.next();
            }
            r.sources[cam.source] = Cell { state: cur, flag };
        }
    }
    Ok((out, frames.len(), detected))
}

/// The figures of one filter (and the re-measured run).
pub fn row(run: &Run, filter: Filter, fps: f64) -> Result<(FilterRow, Run)> {
    let (run, frames, detected) = remeasured(run, filter, fps)?;
    let params = DangerParams::default();
    let ev = evaluate(&run, &params, DangerVariant::Published);
    let distance_fusion_rmse = ev
        .rows
        .iter()
        .find(|r| r.name == RowKind::DistanceFusion.name())
        .and_then(|r| r.rmse);
    let live = |fusion| {
        let cfg = PolicyConfig {
            fusion,
            ..PolicyConfig::default()
        };
        assess_run(&filter.name(), &run, cfg, &SafetyConfig::default())
    };
    let (dist, track) = (live(FusionMethod::Distance), live(FusionMethod::Tracking));
    let row = FilterRow {
        filter: filter.name(),
        frames,
        detected,
        distance_fusion_rmse,
        tracking_rmse: ev.tracking.rmse,
        tracking_distance_rmse_m: ev.tracking.distance_rmse_m,
        distance_fusion_unsafe_cross: dist.unsafe_cross_ticks,
        tracking_unsafe_cross: track.unsafe_cross_ticks,
        distance_fusion_needless_wait: dist.needless_wait_share,
        tracking_needless_wait: track.needless_wait_share,
    };
    Ok((row, run))
}

fn markdown(rows: &[FilterRow]) -> String {
    let f = |x: Option<f64>| x.map_or("–".into(), |v| format!("{v:.3}"));
    let mut s = String::from(
        "| filter | frames | detected (AW / drone) | RMSE distance fusion | RMSE tracking | tracking distance RMSE (m) | unsafe CROSS distance / tracking | needless WAIT distance / tracking |\n\
         | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n",
    );
    for r in rows {
        s += &format!(
            "| {} | {} | {} / {} | {} | {} | {} | {} / {} | {} / {} |\n",
            r.filter,
            r.frames,
            r.detected[0],
            r.detected[1],
            f(r.distance_fusion_rmse),
            f(r.tracking_rmse),
            f(r.tracking_distance_rmse_m),
            r.distance_fusion_unsafe_cross,
            r.tracking_unsafe_cross,
            f(r.distance_fusion_needless_wait),
            f(r.tracking_needless_wait),
        );
    }
    s
}

/// Runs the command.
pub fn run(a: FilteredFusionArgs) -> Result<()> {
    let path = match a.dataset {
        Some(p) => p,
        None => {
            let ws = std::env::current_dir()?;
            dataset::recorded_run_for_tests(&ws)
                .or_else(|| dataset::recorded_run_for_tests(&ws.join("..")))
                .context("the recorded run was not found: give --dataset CSV")?
        }
    };
    let run = dataset::load(&path)?;
    let filters = if a.filters.is_empty() {
        Filter::all()
    } else {
        a.filters.clone()
    };
    let bar = indicatif::ProgressBar::new(filters.len() as u64);
    let mut rows = Vec::new();
    for f in filters {
        bar.set_message(f.name());
        let (r, measured) = row(&run, f, a.fps)?;
        if let Some(dir) = &a.write_runs {
            std::fs::create_dir_all(dir)
                .with_context(|| format!("--write-runs {}", dir.display()))?;
            let p = dir.join(format!("{}.csv", f.name()));
            std::fs::write(&p, crossing_data::dataset_write::to_csv_string(&measured))
                .with_context(|| format!("writing {}", p.display()))?;
        }
        rows.push(r);
        bar.inc(1);
    }
    bar.finish_and_clear();
    if a.format == Format::Json {
        for r in &rows {
            println!("{}", serde_json::to_string(r)?);
        }
    } else {
        println!(
            "{}: camera columns re-measured from rendered frames ({} fps) under each filter; \
             RSU as recorded. RMSE as in the paper's table (danger against the tracker's); \
             unsafe CROSS of the live policy (R = 100 ms).\n",
            path.display(),
            a.fps
        );
        print!("{}", markdown(&rows));
    }
    Ok(())
}
