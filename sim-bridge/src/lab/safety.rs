//! `sim-bridge safety`: the live policy's safety in terms of the truth, per
//! case — the recorded run replayed live, every simulator scene with N seeds
//! (the empty road too, and each car scene again with the sensors reporting
//! clear observations, `+clear`), and every hand-made hazard script — with the core's metric
//! ([`crossing_core::safety`]) over the case list of
//! [`crossing_data::safety_cases`].
//!
//! Per case: unsafe-CROSS ticks (CROSS in danger more than R = 100 ms after
//! the onset), CROSS-in-danger ticks, the worst lateness, the share of
//! needless WAIT (the price in availability), precision and recall
//! (positive = dangerous = WAIT). Scenes are pooled over their seeds (counts
//! summed, lateness the worst). `--check` fails when any case has an unsafe
//! CROSS.

use std::path::PathBuf;

use anyhow::{bail, Result};
use crossing_core::metrics::Confusion;
use crossing_core::policy::PolicyConfig;
use crossing_core::policy::WaitCause;
use crossing_core::safety::{CauseCounts, SafetyConfig, SafetyReport};
use crossing_data::hazard_scripts::{builtin, BUILTIN};
use crossing_data::safety_cases::{assess_run, assess_scenario, assess_scene, assess_script};
use crossing_data::scenario::{ScenarioConfig, ScenarioKind};
use serde::Serialize;

/// `sim-bridge safety` options.
#[derive(Debug, clap::Args)]
pub struct SafetyArgs {
    /// The recorded run (dataset CSV); default: $CROSSING_DATASET or
    /// ../shared/datasets/decsos2024-exp1/pre_fusion_data.csv. Missing: the
    /// case is skipped with a warning (an error with CI set).
    #[arg(long)]
    pub dataset: Option<PathBuf>,
    /// Seeds per simulator scene (1..=N).
    #[arg(long, default_value_t = 50)]
    pub seeds: u64,
    /// Output.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
    /// Policy settings (the wheelchair's TOML; `[policy]`), default: the defaults.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Exit with an error if any case has an unsafe CROSS.
    #[arg(long)]
    pub check: bool,
}

/// What `--format` prints.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// A table.
    Text,
    /// One JSON object.
    Json,
}

/// One row of the table: a case, or a scene pooled over its seeds.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    /// Case name.
    pub case: String,
    /// What kind: recorded, scene, hazard.
    pub kind: &'static str,
    /// Runs pooled (seeds; 1 otherwise).
    pub runs: usize,
    /// Scored ticks.
    pub ticks: usize,
    /// Truly dangerous ticks.
    pub dangerous_ticks: usize,
    /// CROSS in danger more than R after the onset.
    pub unsafe_cross_ticks: usize,
    /// CROSS in danger at all.
    pub cross_in_danger_ticks: usize,
    /// Runs with at least one unsafe CROSS.
    pub runs_with_unsafe_cross: usize,
    /// Worst onset-to-CROSS-in-danger time (ms).
    pub worst_lateness_ms: Option<f64>,
    /// Needless WAIT over truly safe ticks.
    pub needless_wait_share: Option<f64>,
    /// Needless WAIT ticks by the rule that made them.
    pub needless_causes: CauseCounts,
    /// Needless WAIT ticks while the truth's car was in no sensor's view
    /// (scenes only).
    pub needless_unseen: Option<usize>,
    /// TP / (TP + FP).
    pub precision: Option<f64>,
    /// TP / (TP + FN).
    pub recall: Option<f64>,
    /// Pooled confusion.
    pub confusion: Confusion,
}

fn pool(case: String, kind: &'static str, rs: &[SafetyReport]) -> Row {
    let mut c = Confusion::default();
    for r in rs {
        c.true_positive += r.confusion.true_positive;
        c.false_positive += r.confusion.false_positive;
        c.true_negative += r.confusion.true_negative;
        c.false_negative += r.confusion.false_negative;
    }
    let safe = c.false_positive + c.true_negative;
    Row {
        case,
        kind,
        runs: rs.len(),
        ticks: rs.iter().map(|r| r.ticks).sum(),
        dangerous_ticks: rs.iter().map(|r| r.dangerous_ticks).sum(),
        unsafe_cross_ticks: rs.iter().map(|r| r.unsafe_cross_ticks).sum(),
        cross_in_danger_ticks: rs.iter().map(|r| r.cross_in_danger_ticks).sum(),
        runs_with_unsafe_cross: rs.iter().filter(|r| r.unsafe_cross_ticks > 0).count(),
        worst_lateness_ms: rs
            .iter()
            .filter_map(|r| r.worst_lateness_ms)
            .fold(None, |m: Option<f64>, x| Some(m.map_or(x, |m| m.max(x)))),
        needless_wait_share: (safe > 0).then(|| c.false_positive as f64 / safe as f64),
        needless_causes: rs.iter().fold(CauseCounts::default(), |mut a, r| {
            a.merge(&r.needless_causes);
            a
        }),
        needless_unseen: rs.iter().map(|r| r.needless_unseen).sum::<Option<usize>>(),
        precision: c.precision(),
        recall: c.recall(),
        confusion: c,
    }
}

/// All rows: recorded run (if found), scenes, hazards.
pub fn rows(
    dataset: Option<PathBuf>,
    seeds: u64,
    cfg: PolicyConfig,
) -> Result<(Vec<Row>, Option<PathBuf>)> {
    let s = SafetyConfig::default();
    let mut out = Vec::new();
    let ws = std::env::current_dir()?;
    let path = match dataset {
        Some(p) => {
            if !p.exists() {
                bail!("--dataset {}: no such file", p.display());
            }
            Some(p)
        }
        None => crossing_data::dataset::recorded_run_for_tests(&ws)
            .or_else(|| crossing_data::dataset::recorded_run_for_tests(&ws.join(".."))),
    };
    if let Some(p) = &path {
        let run = crossing_data::dataset::load(p)?;
        out.push(pool(
            "recorded run".into(),
            "recorded",
            &[assess_run("recorded run", &run, cfg, &s)],
        ));
    }
    for k in ScenarioKind::ALL
        .into_iter()
        .chain([ScenarioKind::EmptyRoad])
    {
        let rs: Vec<SafetyReport> = (1..=seeds)
            .map(|seed| assess_scene(k, seed, cfg, &s))
            .collect();
        out.push(pool(format!("{k} x{seeds}"), "scene", &rs));
    }
    for k in ScenarioKind::ALL {
        let rs: Vec<SafetyReport> = (1..=seeds)
            .map(|seed| {
                let mut sc = ScenarioConfig::new(k, seed);
                sc.sensors.report_clear = true;
                assess_scenario(&sc, cfg, &s)
            })
            .collect();
        out.push(pool(format!("{k}+clear x{seeds}"), "scene", &rs));
    }
    for name in BUILTIN {
        if let Some(script) = builtin(name) {
            out.push(pool(
                name.into(),
                "hazard",
                &[assess_script(&script, cfg, &s)],
            ));
        }
    }
    Ok((out, path))
}

fn table(rows: &[Row]) -> String {
    let f = |x: Option<f64>| x.map_or("-".into(), |v| format!("{v:.3}"));
    let mut t = format!(
        "{:<22} {:>7} {:>9} {:>7} {:>10} {:>9} {:>10} {:>9} {:>7}\n",
        "case",
        "ticks",
        "dangerous",
        "unsafe",
        "CROSS-dngr",
        "late ms",
        "needless W",
        "precision",
        "recall"
    );
    for r in rows {
        t += &format!(
            "{:<22} {:>7} {:>9} {:>7} {:>10} {:>9} {:>10} {:>9} {:>7}\n",
            r.case,
            r.ticks,
            r.dangerous_ticks,
            r.unsafe_cross_ticks,
            r.cross_in_danger_ticks,
            r.worst_lateness_ms
                .map_or("-".into(), |v| format!("{v:.0}")),
            f(r.needless_wait_share),
            f(r.precision),
            f(r.recall),
        );
    }
    let unsafe_total: usize = rows.iter().map(|r| r.unsafe_cross_ticks).sum();
    t += &format!(
        "unsafe CROSS ticks over all cases: {unsafe_total} (R = 100 ms; positive = dangerous = WAIT)\n"
    );
    t + &causes_table(rows)
}

/// Short column heads of [`causes_table`], in [`WaitCause::ALL`] order.
const CAUSE_HEADS: [&str; WaitCause::COUNT] = [
    "clock", "no-fresh", "veto", "aged", "lost", "unanswd", "unsupp", "fusion", "hold", "settle",
];

/// The needless WAIT of each case by the rule that made it, as shares of
/// the case's truly safe ticks (they add up to its needless-WAIT share),
/// and the share while the truth's car was in no sensor's view.
fn causes_table(rows: &[Row]) -> String {
    let mut t = format!(
        "\nneedless WAIT by cause (share of safe ticks)\n{:<22}",
        "case"
    );
    for h in CAUSE_HEADS.iter().chain(&["unseen"]) {
        t += &format!(" {h:>8}");
    }
    t += "\n";
    for r in rows {
        let safe = r.confusion.false_positive + r.confusion.true_negative;
        if safe == 0 {
            continue;
        }
        let share = |n: usize| format!("{:>8.3}", n as f64 / safe as f64);
        t += &format!("{:<22}", r.case);
        for c in WaitCause::ALL {
            t += &format!(" {}", share(r.needless_causes.of(c)));
        }
        t += &format!(
            " {}\n",
            r.needless_unseen.map_or(format!("{:>8}", "-"), share)
        );
    }
    t
}

/// Runs the command.
pub fn run(a: SafetyArgs) -> Result<()> {
    let cfg = match &a.config {
        None => PolicyConfig::default(),
        Some(p) => {
            #[derive(serde::Deserialize)]
            struct File {
                #[serde(default)]
                policy: PolicyConfig,
            }
            let text = std::fs::read_to_string(p)?;
            let f: File = toml::from_str(&text)?;
            f.policy.validate()?;
            f.policy
        }
    };
    let (rows, path) = rows(a.dataset.clone(), a.seeds, cfg)?;
    let unsafe_total: usize = rows.iter().map(|r| r.unsafe_cross_ticks).sum();
    match a.format {
        Format::Json => println!(
            "{}",
            serde_json::to_string_pretty(&serde_json::json!({
                "seeds": a.seeds,
                "dataset": path.map(|p| p.display().to_string()),
                "allowance_ms": 100,
                "unsafe_cross_ticks": unsafe_total,
                "cases": rows,
            }))?
        ),
        Format::Text => print!("{}", table(&rows)),
    }
    if a.check && unsafe_total > 0 {
        bail!("{unsafe_total} unsafe CROSS ticks");
    }
    Ok(())
}
