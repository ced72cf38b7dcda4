//! The paper's table recomputed from a recorded run: per-source and fused
//! dangers scored against the tracker's.
//!
//! This module only drives the shared pieces — [`DangerParams`] for the
//! per-source rows and [`FusionEngine`] for the fusions — over the rows of a
//! [`Run`] and scores them with [`crossing_core::metrics`]. It has no fusion code
//! of its own.

use serde::Serialize;

use crate::dataset::{Row, Run};
use crate::replay_streams::{streams, StreamSource};
use crossing_core::danger::{Danger, DangerParams, DangerVariant, Verdict};
use crossing_core::fusion::{FusedTick, FusionConfig, FusionEngine, SourceInput, TickInput};
use crossing_core::metrics::{Confusion, Rmse, CONVENTION};
use crossing_core::source::{PerSource, Source, SourceSet};

/// The paper's figures for one row of its table.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PaperFigures {
    /// RMSE of the danger against the tracker's (none for voting).
    pub rmse: Option<f64>,
    /// Accuracy.
    pub accuracy: f64,
    /// Recall.
    pub recall: f64,
    /// Precision.
    pub precision: f64,
}

/// One row of the table: what is scored.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RowKind {
    /// The range sensor unit alone.
    Range,
    /// The wheelchair camera alone.
    WheelchairCamera,
    /// The drone camera alone.
    DroneCamera,
    /// Distance fusion.
    DistanceFusion,
    /// Danger fusion.
    DangerFusion,
    /// Voting fusion.
    VotingFusion,
}

impl RowKind {
    /// All rows in the paper's order.
    pub const ALL: [RowKind; 6] = [
        RowKind::Range,
        RowKind::WheelchairCamera,
        RowKind::DroneCamera,
        RowKind::DistanceFusion,
        RowKind::DangerFusion,
        RowKind::VotingFusion,
    ];

    /// Stable machine name (the JSON `name`).
    pub fn name(self) -> &'static str {
        match self {
            RowKind::Range => "range",
            RowKind::WheelchairCamera => "wheelchair_camera",
            RowKind::DroneCamera => "drone_camera",
            RowKind::DistanceFusion => "distance_fusion",
            RowKind::DangerFusion => "danger_fusion",
            RowKind::VotingFusion => "voting_fusion",
        }
    }

    /// The paper's label.
    pub fn label(self) -> &'static str {
        match self {
            RowKind::Range => "Range sensors",
            RowKind::WheelchairCamera => "AW camera",
            RowKind::DroneCamera => "Drone camera",
            RowKind::DistanceFusion => "Distance fusion",
            RowKind::DangerFusion => "Danger fusion",
            RowKind::VotingFusion => "Voting fusion",
        }
    }

    /// The paper's table (DECSoS 2024, table of results).
    pub fn paper(self) -> PaperFigures {
        let f = |rmse, accuracy, recall, precision| PaperFigures {
            rmse,
            accuracy,
            recall,
            precision,
        };
        match self {
            RowKind::Range => f(Some(0.582), 0.92, 0.89, 0.99),
            RowKind::WheelchairCamera => f(Some(0.948), 0.77, 1.0, 0.59),
            RowKind::DroneCamera => f(Some(1.923), 0.51, 0.63, 0.32),
            RowKind::DistanceFusion => f(Some(0.4475), 0.92, 0.91, 0.95),
            RowKind::DangerFusion => f(Some(0.361), 0.83, 0.78, 0.96),
            RowKind::VotingFusion => f(None, 0.67, 0.50, 0.38),
        }
    }
}

/// One computed row with the paper's figures beside it.
#[derive(Debug, Clone, Serialize)]
pub struct TableRow {
    /// Machine name of the row.
    pub name: &'static str,
    /// The paper's label.
    pub label: &'static str,
    /// Our RMSE (none for voting).
    pub rmse: Option<f64>,
    /// Our accuracy.
    pub accuracy: Option<f64>,
    /// Our recall.
    pub recall: Option<f64>,
    /// Our precision.
    pub precision: Option<f64>,
    /// Confusion counts behind the three ratios.
    pub confusion: Confusion,
    /// Ticks in the RMSE.
    pub rmse_ticks: usize,
    /// Time of the first tick of the row's window (s).
    pub window_start_s: Option<f64>,
    /// The paper's figures.
    pub paper: PaperFigures,
}

/// Per-tick series, for plots and for checking.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Series {
    /// Tick times (s).
    pub time_s: Vec<f64>,
    /// Each source's distance (m), per tick.
    pub distance: [Vec<Option<f64>>; 3],
    /// The tracker's distance (m).
    pub tracker_distance: Vec<Option<f64>>,
    /// Each source's danger.
    pub danger: [Vec<Option<f64>>; 3],
    /// The tracker's danger.
    pub tracker_danger: Vec<Option<f64>>,
    /// Distance fusion.
    pub distance_fusion: Vec<Option<f64>>,
    /// Danger fusion.
    pub danger_fusion: Vec<Option<f64>>,
    /// Voting fusion: true when WAIT.
    pub voting_wait: Vec<bool>,
    /// Tracking fusion: g of the track's worst case.
    pub tracking: Vec<Option<f64>>,
    /// Tracking fusion: the estimated distance (m).
    pub tracking_distance: Vec<Option<f64>>,
    /// Tracking fusion: σ of the estimated distance (m).
    pub tracking_sigma: Vec<Option<f64>>,
}

/// The tracking fusion's row (beyond the paper: it has no figures there).
#[derive(Debug, Clone, Serialize)]
pub struct TrackingRow {
    /// Machine name: `tracking`.
    pub name: &'static str,
    /// Label: `Tracking fusion`.
    pub label: &'static str,
    /// RMSE of its danger against the tracker's (the table's RMSE column).
    pub rmse: Option<f64>,
    /// RMSE of its estimated distance against the tracker's (m).
    pub distance_rmse_m: Option<f64>,
    /// Accuracy.
    pub accuracy: Option<f64>,
    /// Recall.
    pub recall: Option<f64>,
    /// Precision.
    pub precision: Option<f64>,
    /// Confusion counts behind the three ratios.
    pub confusion: Confusion,
    /// Ticks in the danger RMSE.
    pub rmse_ticks: usize,
    /// Ticks in the distance RMSE.
    pub distance_rmse_ticks: usize,
    /// Time of the first tick of the row's window (s).
    pub window_start_s: Option<f64>,
    /// Per source (table order): samples used, gated, on probation.
    pub accepted: [u64; 3],
    /// Per source: samples outside the gate.
    pub gated: [u64; 3],
    /// Per source: samples judged on probation, not used.
    pub probation: [u64; 3],
    /// Per source: trust at the end of the run (1 = full weight).
    pub health: [f64; 3],
}

/// The whole evaluation of a run.
#[derive(Debug, Clone, Serialize)]
pub struct Evaluation {
    /// The file evaluated.
    pub input: String,
    /// Danger function variant used.
    pub variant: DangerVariant,
    /// Decision threshold.
    pub threshold: f64,
    /// How accuracy, recall and precision were computed.
    pub convention: &'static str,
    /// The table.
    pub rows: Vec<TableRow>,
    /// The tracking fusion, beside the paper's rows.
    pub tracking: TrackingRow,
    /// Per-tick values (not printed in JSON output by default).
    #[serde(skip)]
    pub series: Series,
}

/// Runs the published pipeline over `run` and scores every row.
///
/// Per-source dangers come from each row's recorded state; the fusions come
/// from feeding each row, with its delivery flags, through one
/// [`FusionEngine`] over the three onboard sources.
pub fn evaluate(run: &Run, params: &DangerParams, variant: DangerVariant) -> Evaluation {
    let mut engine = FusionEngine::new(FusionConfig {
        params: *params,
        variant,
        members: SourceSet::ALL,
        options: crossing_core::fusion::FusionOptions::PUBLISHED,
    });
    let series = replay(run, &mut engine, params, variant);
    let rows = RowKind::ALL
        .iter()
        .map(|&kind| {
            let (values, informed) = row_values(kind, &series);
            score_row(kind, &values, &informed, &series, params)
        })
        .collect();
    let tracker = engine.tracker().expect("FusionEngine::new always tracks");
    let tracking = tracking_row(&series, params, tracker);
    Evaluation {
        input: run.path.display().to_string(),
        variant,
        threshold: params.threshold,
        convention: CONVENTION,
        rows,
        tracking,
        series,
    }
}

/// Feeds every row of `run` through `engine` and records the per-tick
/// series.
///
/// The tracking fusion takes every sample of every source, as sim-bridge
/// replays them (a row is a sample where its flag is set or its value
/// changed), before the tick they belong to.
fn replay(
    run: &Run,
    engine: &mut FusionEngine,
    params: &DangerParams,
    variant: DangerVariant,
) -> Series {
    let mut series = Series::default();
    let samples = streams(run);
    let mut next = 0;
    for row in &run.rows {
        while let Some(x) = samples.get(next).filter(|x| x.time <= row.time()) {
            if let StreamSource::Onboard(s) = x.source {
                // Refusals are counted by the tracker (reported in the row).
                let _ = engine.measure(s, x.time, x.state.distance);
            }
            next += 1;
        }
        let input = TickInput {
            time: row.time(),
            sources: PerSource(Source::ALL.map(|s| SourceInput {
                state: row.sources[s].state,
                delivered: row.sources[s].flag,
            })),
        };
        let out: FusedTick = engine.step(&input);
        let tracker_danger = row
            .tracker
            .state
            .and_then(|k| params.danger(variant, &k).level());
        series.push_tick(row, &out, tracker_danger);
    }
    series
}

impl Series {
    /// Appends one tick: the row's recorded distances, the engine's output
    /// `out` for it, and the tracker's danger.
    fn push_tick(&mut self, row: &Row, out: &FusedTick, tracker_danger: Option<f64>) {
        let opt = |g: Danger| g.level();
        self.time_s.push(row.time_s);
        for s in Source::ALL {
            self.distance[s.index()].push(row.sources[s].state.map(|k| k.distance.0));
            self.danger[s.index()].push(opt(out.per_source[s]));
        }
        self.tracker_distance
            .push(row.tracker.state.map(|k| k.distance.0));
        self.tracker_danger.push(tracker_danger);
        self.distance_fusion.push(opt(out.distance_fusion));
        self.danger_fusion.push(opt(out.danger_fusion));
        self.voting_wait.push(out.voting == Verdict::Wait);
        self.tracking.push(opt(out.tracking));
        self.tracking_distance.push(out.track.map(|e| e.distance.0));
        self.tracking_sigma
            .push(out.track.map(|e| e.sigma_distance.0));
    }
}

/// The series a table row scores and, per tick, whether that row is
/// informed (its window starts at the first informed tick). Voting has no
/// value; it is informed once any source has a danger.
fn row_values(kind: RowKind, series: &Series) -> (Vec<Option<f64>>, Vec<bool>) {
    let with_informed = |v: &Vec<Option<f64>>| {
        let inf = v.iter().map(Option::is_some).collect();
        (v.clone(), inf)
    };
    match kind {
        RowKind::Range => with_informed(&series.danger[Source::Range.index()]),
        RowKind::WheelchairCamera => {
            with_informed(&series.danger[Source::WheelchairCamera.index()])
        }
        RowKind::DroneCamera => with_informed(&series.danger[Source::DroneCamera.index()]),
        RowKind::DistanceFusion => with_informed(&series.distance_fusion),
        RowKind::DangerFusion => with_informed(&series.danger_fusion),
        RowKind::VotingFusion => {
            let inf = (0..series.time_s.len())
                .map(|i| series.danger.iter().any(|d| d[i].is_some()))
                .collect();
            (vec![None; series.time_s.len()], inf)
        }
    }
}

/// Scores the tracking fusion with the table's convention.
fn tracking_row(
    series: &Series,
    params: &DangerParams,
    tracker: &crossing_core::tracking::Tracker,
) -> TrackingRow {
    let values = &series.tracking;
    let informed: Vec<bool> = values.iter().map(Option::is_some).collect();
    let (rmse, confusion, start) = score(values, &informed, None, series, params);
    let mut distance = Rmse::default();
    if let Some(start) = start {
        for (i, d) in series.tracking_distance.iter().enumerate().skip(start) {
            if let (Some(d), Some(truth)) = (d, series.tracker_distance[i]) {
                distance.add(*d, truth);
            }
        }
    }
    let c = tracker.counters();
    TrackingRow {
        name: "tracking",
        label: "Tracking fusion",
        rmse: rmse.value(),
        distance_rmse_m: distance.value(),
        accuracy: confusion.accuracy(),
        recall: confusion.recall(),
        precision: confusion.precision(),
        confusion,
        rmse_ticks: rmse.count(),
        distance_rmse_ticks: distance.count(),
        window_start_s: start.map(|i| series.time_s[i]),
        accepted: c.accepted.0,
        gated: c.gated.0,
        probation: c.probation.0,
        health: Source::ALL.map(|s| tracker.trust()[s].health),
    }
}

/// RMSE against the tracker's danger and confusion counts of one output
/// series over its window (from its first informed tick), with the
/// table's convention: an undefined value counts as WAIT; `voting_wait`,
/// when given, is the verdict instead of the value.
fn score(
    values: &[Option<f64>],
    informed: &[bool],
    voting_wait: Option<&[bool]>,
    series: &Series,
    params: &DangerParams,
) -> (Rmse, Confusion, Option<usize>) {
    let start = informed.iter().position(|&b| b);
    let mut rmse = Rmse::default();
    let mut confusion = Confusion::default();
    if let Some(start) = start {
        for (i, value) in values.iter().enumerate().skip(start) {
            let Some(truth) = series.tracker_danger[i] else {
                continue;
            };
            let truly = truth >= params.threshold;
            let predicted = match voting_wait {
                Some(w) => w[i],
                None => value.is_none_or(|g| g >= params.threshold),
            };
            confusion.add(predicted, truly);
            if let Some(g) = *value {
                rmse.add(g, truth);
            }
        }
    }
    (rmse, confusion, start)
}

/// One table row of `kind` scored from its `values` and `informed` ticks,
/// with the paper's figures beside it.
fn score_row(
    kind: RowKind,
    values: &[Option<f64>],
    informed: &[bool],
    series: &Series,
    params: &DangerParams,
) -> TableRow {
    let voting = (kind == RowKind::VotingFusion).then_some(&series.voting_wait[..]);
    let (rmse, confusion, start) = score(values, informed, voting, series, params);
    TableRow {
        name: kind.name(),
        label: kind.label(),
        rmse: if kind == RowKind::VotingFusion {
            None
        } else {
            rmse.value()
        },
        accuracy: confusion.accuracy(),
        recall: confusion.recall(),
        precision: confusion.precision(),
        confusion,
        rmse_ticks: rmse.count(),
        window_start_s: start.map(|i| series.time_s[i]),
        paper: kind.paper(),
    }
}

impl Evaluation {
    /// The row with this machine name.
    pub fn row(&self, name: &str) -> Option<&TableRow> {
        self.rows.iter().find(|r| r.name == name)
    }

    /// The table as aligned text, ours beside the paper's.
    pub fn to_text(&self) -> String {
        use std::fmt::Write;
        let f = |x: Option<f64>, p: usize| x.map_or("-".to_string(), |v| format!("{v:.p$}"));
        let mut out = String::new();
        let _ = writeln!(
            out,
            "{} | danger function: {:?} | threshold g* = {}",
            self.input, self.variant, self.threshold
        );
        let _ = writeln!(
            out,
            "{:<16} {:>8} {:>7}   {:>8} {:>6}   {:>8} {:>6}   {:>9} {:>6}   {:>16}",
            "source/fusion",
            "RMSE",
            "paper",
            "accuracy",
            "paper",
            "recall",
            "paper",
            "precision",
            "paper",
            "TP/FP/TN/FN"
        );
        for r in &self.rows {
            let c = r.confusion;
            let _ = writeln!(
                out,
                "{:<16} {:>8} {:>7}   {:>8} {:>6}   {:>8} {:>6}   {:>9} {:>6}   {:>16}",
                r.label,
                f(r.rmse, 4),
                f(r.paper.rmse, 4),
                f(r.accuracy, 3),
                format!("{:.2}", r.paper.accuracy),
                f(r.recall, 3),
                format!("{:.2}", r.paper.recall),
                f(r.precision, 3),
                format!("{:.2}", r.paper.precision),
                format!(
                    "{}/{}/{}/{}",
                    c.true_positive, c.false_positive, c.true_negative, c.false_negative
                ),
            );
        }
        let r = &self.tracking;
        let c = r.confusion;
        let _ = writeln!(
            out,
            "{:<16} {:>8} {:>7}   {:>8} {:>6}   {:>8} {:>6}   {:>9} {:>6}   {:>16}   distance RMSE {} m (beyond the paper)",
            r.label,
            f(r.rmse, 4),
            "-",
            f(r.accuracy, 3),
            "-",
            f(r.recall, 3),
            "-",
            f(r.precision, 3),
            "-",
            format!(
                "{}/{}/{}/{}",
                c.true_positive, c.false_positive, c.true_negative, c.false_negative
            ),
            f(r.distance_rmse_m, 4),
        );
        let _ = writeln!(out, "metrics: {}", self.convention);
        out
    }
}
