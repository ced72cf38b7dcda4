//! `wheelchair evaluate`: the paper's table from a recorded CSV table, or
//! the live policy applied to an agent's input recording.
//!
//! Both paths only drive shared code: [`crossing_data::evaluate`] for tables,
//! [`wheelchair::agent_core::replay`] (the live agent's own core) for input
//! recordings, and [`crossing_data::score`] to score against truth.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use crossing_core::danger::{Danger, DangerParams, Verdict};
use crossing_core::policy::Decision;
use crossing_core::{DangerVariant, TimeNs};
use crossing_data::dataset;
use crossing_data::evaluate::{evaluate, Series};
use crossing_data::score::{score, LiveScore};
use crossing_record::record::InputEvent;
use crossing_record::segments::read_recording;
use serde::Serialize;
use wheelchair::agent_core::replay;

use wheelchair::config::AgentConfig;

/// Output format.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum Format {
    /// Aligned table.
    Text,
    /// One JSON object.
    Json,
}

/// `wheelchair evaluate` options.
#[derive(Debug, clap::Args)]
pub struct EvaluateArgs {
    /// A dataset table (`.csv`) or an agent's input recording (the `inputs/`
    /// segment directory, or one `.jsonl`/`.jsonl.zst` file).
    input: PathBuf,
    /// Output format.
    #[arg(long, value_enum, default_value = "text")]
    format: Format,
    /// Write the paper's figures (PNG) into this directory (tables only).
    #[arg(long, value_name = "DIR")]
    plot: Option<PathBuf>,
    /// Danger function for tables (default: published, as in the paper).
    #[arg(long, value_enum)]
    variant: Option<Variant>,
    /// Agent settings (TOML) for input recordings: the policy to replay with.
    #[arg(short, long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// For input recordings: the live decision recording (`decisions/`) to
    /// compare, tick by tick.
    #[arg(long, value_name = "FILE")]
    decisions: Option<PathBuf>,
    /// Tables, JSON output: add the per-tick series (times, each source's
    /// and the tracker's distance and danger, the fused dangers) and the
    /// verdict of every fusion on every tick, under `series` and `verdicts`.
    #[arg(long)]
    series: bool,
}

/// Danger function variant, for the command line.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum Variant {
    /// As published (paper reproduction).
    Published,
    /// Guarded (live use).
    Guarded,
}

/// Runs the command.
pub fn run(a: EvaluateArgs) -> Result<()> {
    let name = a.input.to_string_lossy();
    let is_log = a.input.is_dir()
        || [".jsonl", ".json", ".jsonl.zst"]
            .iter()
            .any(|e| name.ends_with(e));
    if is_log {
        evaluate_log(&a)
    } else {
        evaluate_table(&a)
    }
}

fn evaluate_table(a: &EvaluateArgs) -> Result<()> {
    if a.series && !matches!(a.format, Format::Json) {
        bail!("--series needs --format json");
    }
    let cfg = AgentConfig::load(a.config.as_deref())?;
    let run = dataset::load(&a.input)?;
    let variant = match a.variant {
        Some(Variant::Guarded) => DangerVariant::Guarded,
        _ => DangerVariant::Published,
    };
    let ev = evaluate(&run, &cfg.policy.danger, variant);
    match a.format {
        Format::Text => print!("{}", ev.to_text()),
        Format::Json if a.series => {
            let mut v = serde_json::to_value(&ev)?;
            v["series"] = serde_json::to_value(&ev.series)?;
            v["verdicts"] = serde_json::to_value(fused_verdicts(&ev.series, &cfg.policy.danger))?;
            println!("{}", serde_json::to_string_pretty(&v)?);
        }
        Format::Json => println!("{}", serde_json::to_string_pretty(&ev)?),
    }
    if let Some(dir) = &a.plot {
        for p in crate::plot::write_figures(&ev, dir)? {
            eprintln!("wrote {}", p.display());
        }
    }
    Ok(())
}

/// Per tick, the verdict of each fusion (an undefined fused danger is
/// unknown, hence WAIT), as this evaluator decides it.
#[derive(Debug, Serialize)]
struct FusedVerdicts {
    distance_fusion: Vec<Verdict>,
    danger_fusion: Vec<Verdict>,
    voting_fusion: Vec<Verdict>,
}

fn fused_verdicts(s: &Series, p: &DangerParams) -> FusedVerdicts {
    let v = |xs: &[Option<f64>]| -> Vec<Verdict> {
        xs.iter()
            .map(|g| p.verdict(g.map_or(Danger::Unknown, Danger::Level)))
            .collect()
    };
    FusedVerdicts {
        distance_fusion: v(&s.distance_fusion),
        danger_fusion: v(&s.danger_fusion),
        voting_fusion: s
            .voting_wait
            .iter()
            .map(|&w| if w { Verdict::Wait } else { Verdict::Cross })
            .collect(),
    }
}

/// The result of replaying an input recording.
#[derive(Debug, Serialize)]
struct LogReport {
    input: String,
    events: usize,
    ticks: usize,
    score: LiveScore,
    counters: crossing_core::policy::DeciderCounters,
    /// Present with `--decisions`.
    comparison: Option<Comparison>,
    /// Segment ends lost to a crash or a failed write (empty: nothing lost).
    truncated: Vec<String>,
}

#[derive(Debug, Serialize)]
struct Comparison {
    recorded_ticks: usize,
    compared: usize,
    mismatches: usize,
    first_mismatch: Option<(Decision, Decision)>,
}

fn evaluate_log(a: &EvaluateArgs) -> Result<()> {
    if a.plot.is_some() {
        bail!("--plot works on dataset tables (.csv), not on input recordings");
    }
    let cfg = AgentConfig::load(a.config.as_deref())?;
    let rec = read_recording::<InputEvent>(&a.input)?;
    let mut truncated = rec.truncated;
    let events = rec.events;
    let bar = indicatif::ProgressBar::new(events.len() as u64);
    bar.set_message("replaying");
    let (decisions, counters) = replay(&events, cfg.policy, |i| bar.set_position(i as u64));
    bar.finish_and_clear();
    let truth: Vec<(TimeNs, crossing_core::Kinematics)> = events
        .iter()
        .filter_map(|e| match e {
            InputEvent::Truth { truth, .. } => Some((TimeNs(truth.time_ns), truth.kinematics())),
            _ => None,
        })
        .collect();
    let s = score(&decisions, &truth, &cfg.policy.danger);
    let comparison = match &a.decisions {
        None => None,
        Some(p) => {
            let rec = read_recording::<Decision>(p)
                .with_context(|| format!("reading {}", p.display()))?;
            truncated.extend(rec.truncated);
            Some(compare(&rec.events, &decisions))
        }
    };
    let report = LogReport {
        input: a.input.display().to_string(),
        events: events.len(),
        ticks: decisions.len(),
        score: s,
        counters,
        comparison,
        truncated,
    };
    match a.format {
        Format::Json => println!("{}", serde_json::to_string_pretty(&report)?),
        Format::Text => {
            println!(
                "{}: {} events replayed through the live policy, {} ticks decided",
                report.input, report.events, report.ticks
            );
            println!("{}", s.to_text());
            println!("truth: guarded danger of the tracker's kinematics; positive class: dangerous (WAIT)");
            for t in &report.truncated {
                println!("recording truncated: {t}");
            }
            if let Some(c) = &report.comparison {
                println!(
                    "against the live decisions: {} ticks compared, {} mismatches",
                    c.compared, c.mismatches
                );
            }
        }
    }
    Ok(())
}

/// Compares recorded and replayed decisions on the ticks both have.
fn compare(recorded: &[Decision], replayed: &[Decision]) -> Comparison {
    let by_tick: std::collections::HashMap<i64, &Decision> =
        replayed.iter().map(|d| (d.tick.0, d)).collect();
    let mut compared = 0;
    let mut mismatches = 0;
    let mut first = None;
    for r in recorded {
        if let Some(o) = by_tick.get(&r.tick.0) {
            compared += 1;
            if r != *o {
                mismatches += 1;
                first.get_or_insert((*r, **o));
            }
        }
    }
    Comparison {
        recorded_ticks: recorded.len(),
        compared,
        mismatches,
        first_mismatch: first,
    }
}
