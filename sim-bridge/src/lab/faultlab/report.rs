//! The laboratory's reports: the per-run markdown table and PNG timeline
//! (danger, verdict, mode over time, the fault shaded), and, over repeats,
//! the per-fault distribution (median, p95, max) of time to degrade, time
//! to recover, decisions lost and unsafe CROSS, as a markdown table, JSON
//! rows, a CSV (for pandas) and a PNG across repeats.

use std::path::Path;

use anyhow::{anyhow, Result};
use crossing_core::policy::Decision;
use crossing_core::Verdict;
use serde::Serialize;

use super::analysis::{FaultReport, RunData};

fn opt(v: Option<f64>) -> String {
    v.map_or("–".into(), |v| format!("{v:.0}"))
}

/// The report as a markdown table.
pub fn markdown(reports: &[FaultReport]) -> String {
    let mut t = String::from(
        "| fault | link | repeat | fault→degraded (ms) | last drone sample→degraded (ms) | heal→full (ms) | \
         decisions during fault (mode/verdict) | drone published / received / lost | decisions lost | \
         invariant | unsafe CROSS | bounds |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in reports {
        let heal = match r.first_estimate_to_full_ms {
            Some(v) => format!("{} ({v:.0} from first estimate)", opt(r.heal_to_full_ms)),
            None => opt(r.heal_to_full_ms),
        };
        let during: Vec<String> = r
            .during_fault
            .iter()
            .map(|(k, v)| format!("{k} {v}"))
            .collect();
        let bounds: Vec<String> = r
            .checks
            .iter()
            .map(|(k, v)| format!("{k} {}", if *v { "ok" } else { "FAIL" }))
            .collect();
        t += &format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} / {} / {} | {} | {} | {} | {} |\n",
            r.fault,
            r.transport,
            r.repeat,
            opt(r.fault_to_degraded_ms),
            opt(r.last_drone_to_degraded_ms),
            heal,
            during.join(", "),
            r.drone_published,
            r.drone_received,
            r.drone_lost,
            r.decisions_lost,
            if r.invariant_violations == 0 {
                "holds".to_string()
            } else {
                format!("{} VIOLATIONS", r.invariant_violations)
            },
            r.unsafe_cross.map_or("no truth".into(), |n| n.to_string()),
            bounds.join(", "),
        );
    }
    for r in reports.iter().filter(|r| !r.first_after_restart.is_empty()) {
        t += &format!(
            "\n{} ({}): the restarted wheelchair's first decisions: {}\n",
            r.fault,
            r.transport,
            r.first_after_restart.join(", ")
        );
    }
    t
}

const FONT: &str = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

fn fonts() -> bool {
    static ONCE: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *ONCE.get_or_init(|| match std::fs::read(FONT) {
        Ok(bytes) => {
            let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
            plotters::style::register_font("sans-serif", plotters::style::FontStyle::Normal, bytes)
                .is_ok()
        }
        Err(_) => {
            tracing::warn!("{FONT} not found: timeline without labels");
            false
        }
    })
}

/// One timeline panel: title, y range, points.
type Panel<'a> = (&'a str, f64, Vec<(f64, f64)>);
/// Danger, verdict and mode over time, the fault shaded.
pub fn timeline(path: &Path, r: &FaultReport, data: &RunData) -> Result<()> {
    use plotters::prelude::*;
    let labels = fonts();
    let err = |e: &dyn std::fmt::Display| anyhow!("drawing {}: {e}", path.display());
    let root = BitMapBackend::new(path, (1100, 700)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let t = |ns: i64| (ns - r.at.base_ns) as f64 / 1e9;
    let decisions: Vec<&Decision> = data.wheelchairs.iter().flat_map(|(d, _)| d).collect();
    let t0 = decisions.first().map_or(0.0, |d| t(d.time.0)).min(0.0);
    let t1 = decisions.last().map_or(1.0, |d| t(d.time.0)).max(t0 + 1.0);
    let panels = root.split_evenly((3, 1));
    let fault = (t(r.at.fault_ns), t(r.at.heal_ns));
    let max_danger = decisions
        .iter()
        .filter_map(|d| d.danger.level())
        .fold(1.0f64, f64::max)
        .min(5.0)
        * 1.1;
    let specs: [Panel; 3] = [
        (
            "danger (decision)",
            max_danger,
            decisions
                .iter()
                .filter_map(|d| d.danger.level().map(|g| (t(d.time.0), g.min(max_danger))))
                .collect(),
        ),
        (
            "verdict (1 = WAIT)",
            1.2,
            decisions
                .iter()
                .map(|d| (t(d.time.0), f64::from(u8::from(d.verdict == Verdict::Wait))))
                .collect(),
        ),
        (
            "mode (0 full, 1 single, 2 local, 3 none)",
            3.3,
            decisions
                .iter()
                .map(|d| (t(d.time.0), f64::from(d.mode.code())))
                .collect(),
        ),
    ];
    for (i, (panel, (name, ymax, pts))) in panels.iter().zip(specs).enumerate() {
        let mut b = ChartBuilder::on(panel);
        b.margin(8).x_label_area_size(30).y_label_area_size(45);
        if labels {
            let cap = if i == 0 {
                format!("{} over {} (fault shaded) — {}", r.fault, r.transport, name)
            } else {
                name.to_string()
            };
            b.caption(cap, ("sans-serif", 16));
        }
        let mut c = b
            .build_cartesian_2d(t0..t1, -0.1..ymax)
            .map_err(|e| err(&e))?;
        if labels {
            c.configure_mesh()
                .x_desc("t (s, stream time)")
                .draw()
                .map_err(|e| err(&e))?;
        } else {
            c.configure_mesh()
                .x_labels(0)
                .y_labels(0)
                .draw()
                .map_err(|e| err(&e))?;
        }
        c.draw_series(std::iter::once(Rectangle::new(
            [(fault.0, -0.1), (fault.1, ymax)],
            RED.mix(0.15).filled(),
        )))
        .map_err(|e| err(&e))?;
        // Break the line where the wheelchair was not deciding.
        let mut seg: Vec<(f64, f64)> = Vec::new();
        let colour = [BLUE, BLACK, RGBColor(0, 140, 0)][i];
        for p in pts {
            if seg.last().is_some_and(|l| p.0 - l.0 > 0.05) {
                c.draw_series(LineSeries::new(
                    std::mem::take(&mut seg),
                    colour.stroke_width(2),
                ))
                .map_err(|e| err(&e))?;
            }
            seg.push(p);
        }
        c.draw_series(LineSeries::new(seg, colour.stroke_width(2)))
            .map_err(|e| err(&e))?;
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

// ---------------------------------------------------------------- over repeats

/// Median, p95 and max of one measure over the repeats that measured it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Dist {
    /// Repeats that measured it.
    pub n: usize,
    /// Median (nearest rank).
    pub median: Option<f64>,
    /// 95th percentile (nearest rank).
    pub p95: Option<f64>,
    /// Largest.
    pub max: Option<f64>,
}

impl Dist {
    /// The distribution of `v` (NaN values are left out).
    pub fn of(v: impl IntoIterator<Item = f64>) -> Dist {
        let mut v: Vec<f64> = v.into_iter().filter(|x| !x.is_nan()).collect();
        v.sort_by(f64::total_cmp);
        let rank = |q: f64| -> Option<f64> {
            if v.is_empty() {
                return None;
            }
            // Nearest rank: the smallest value with at least q of them at or below.
            let k = ((q * v.len() as f64).ceil() as usize).clamp(1, v.len());
            Some(v[k - 1])
        };
        Dist {
            n: v.len(),
            median: rank(0.5),
            p95: rank(0.95),
            max: v.last().copied(),
        }
    }
}

/// One fault (with its parameters and transport) over its repeats.
#[derive(Debug, Clone, Serialize)]
pub struct SummaryRow {
    /// Fault name (`loss45`, ...).
    pub fault: String,
    /// Transport.
    pub transport: String,
    /// Feed label.
    pub feed: String,
    /// Fault start (stream s) and length (s).
    pub at_s: f64,
    /// Length (s).
    pub for_s: f64,
    /// Repeats run.
    pub repeats: usize,
    /// Fault applied -> first non-full decision (ms).
    pub time_to_degrade_ms: Dist,
    /// Heal (or the restarted drone's first estimate) -> sustained full fusion (ms).
    pub time_to_recover_ms: Dist,
    /// Ticks without a decision.
    pub decisions_lost: Dist,
    /// Drone samples published but not received.
    pub drone_samples_lost: Dist,
    /// Unsafe CROSS ticks (truth-based); a repeat without truth counts as missing.
    pub unsafe_cross: Dist,
    /// Repeats in which every checked bound held.
    pub repeats_all_bounds_held: usize,
}

/// Groups reports by fault, parameters and transport (in first-seen order).
pub fn summarise(reports: &[FaultReport]) -> Vec<SummaryRow> {
    let key = |r: &FaultReport| {
        format!(
            "{}|{}|{}|{}|{}",
            r.fault, r.transport, r.feed, r.spec.at_s, r.spec.for_s
        )
    };
    let mut keys: Vec<String> = Vec::new();
    for r in reports {
        let k = key(r);
        if !keys.contains(&k) {
            keys.push(k);
        }
    }
    keys.iter()
        .map(|k| {
            let g: Vec<&FaultReport> = reports.iter().filter(|r| key(r) == *k).collect();
            let f = g[0];
            SummaryRow {
                fault: f.fault.clone(),
                transport: f.transport.clone(),
                feed: f.feed.clone(),
                at_s: f.spec.at_s,
                for_s: f.spec.for_s,
                repeats: g.len(),
                time_to_degrade_ms: Dist::of(g.iter().filter_map(|r| r.fault_to_degraded_ms)),
                time_to_recover_ms: Dist::of(g.iter().filter_map(|r| r.time_to_recover_ms)),
                decisions_lost: Dist::of(g.iter().map(|r| r.decisions_lost as f64)),
                drone_samples_lost: Dist::of(g.iter().map(|r| r.drone_lost as f64)),
                unsafe_cross: Dist::of(g.iter().filter_map(|r| r.unsafe_cross.map(|u| u as f64))),
                repeats_all_bounds_held: g.iter().filter(|r| r.failures.is_empty()).count(),
            }
        })
        .collect()
}

const MEASURES: [&str; 5] = [
    "time_to_degrade_ms",
    "time_to_recover_ms",
    "decisions_lost",
    "drone_samples_lost",
    "unsafe_cross",
];

fn measures(r: &SummaryRow) -> [&Dist; 5] {
    [
        &r.time_to_degrade_ms,
        &r.time_to_recover_ms,
        &r.decisions_lost,
        &r.drone_samples_lost,
        &r.unsafe_cross,
    ]
}

fn cell(v: Option<f64>) -> String {
    v.map_or(String::new(), |v| format!("{v:.1}"))
}

/// The summary as CSV: one row per fault, `<measure>_{n,median,p95,max}` columns.
pub fn summary_csv(rows: &[SummaryRow]) -> String {
    let mut t = String::from("fault,transport,feed,at_s,for_s,repeats,repeats_all_bounds_held");
    for m in MEASURES {
        for s in ["n", "median", "p95", "max"] {
            t += &format!(",{m}_{s}");
        }
    }
    t.push('\n');
    for r in rows {
        t += &format!(
            "{},{},\"{}\",{},{},{},{}",
            r.fault,
            r.transport,
            r.feed.replace('"', "'"),
            r.at_s,
            r.for_s,
            r.repeats,
            r.repeats_all_bounds_held
        );
        for d in measures(r) {
            t += &format!(
                ",{},{},{},{}",
                d.n,
                cell(d.median),
                cell(d.p95),
                cell(d.max)
            );
        }
        t.push('\n');
    }
    t
}

/// The summary as a markdown table (median / p95 / max per measure).
pub fn summary_markdown(rows: &[SummaryRow]) -> String {
    let mut t = String::from(
        "| fault | link | feed | start / length (s) | repeats (all bounds held) | time to degrade (ms) | \
         time to recover (ms) | decisions lost | drone samples lost | unsafe CROSS |\n\
         |---|---|---|---|---|---|---|---|---|---|\n",
    );
    let d = |d: &Dist| match (d.median, d.p95, d.max) {
        (Some(a), Some(b), Some(c)) => format!("{a:.0} / {b:.0} / {c:.0}"),
        _ => "–".into(),
    };
    for r in rows {
        t += &format!(
            "| {} | {} | {} | {} / {} | {} ({}) | {} | {} | {} | {} | {} |\n",
            r.fault,
            r.transport,
            r.feed,
            r.at_s,
            r.for_s,
            r.repeats,
            r.repeats_all_bounds_held,
            d(&r.time_to_degrade_ms),
            d(&r.time_to_recover_ms),
            d(&r.decisions_lost),
            d(&r.drone_samples_lost),
            d(&r.unsafe_cross),
        );
    }
    t + "\n(each cell: median / p95 / max over the repeats)\n"
}

/// Every repeat's value of four measures, one panel each, one column per
/// fault (x = fault index, jittered by repeat).
pub fn repeats_plot(path: &Path, rows: &[SummaryRow], reports: &[FaultReport]) -> Result<()> {
    use plotters::prelude::*;
    let labels = fonts();
    let err = |e: &dyn std::fmt::Display| anyhow!("drawing {}: {e}", path.display());
    let root = BitMapBackend::new(path, (1100, 800)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let panels = root.split_evenly((2, 2));
    type Get = fn(&FaultReport) -> Option<f64>;
    let getters: [(&str, Get); 4] = [
        ("time to degrade (ms)", |r| r.fault_to_degraded_ms),
        ("time to recover (ms)", |r| r.time_to_recover_ms),
        ("decisions lost", |r| Some(r.decisions_lost as f64)),
        ("unsafe CROSS", |r| r.unsafe_cross.map(|u| u as f64)),
    ];
    let group = |r: &FaultReport| {
        rows.iter().position(|s| {
            s.fault == r.fault
                && s.transport == r.transport
                && s.feed == r.feed
                && s.at_s == r.spec.at_s
                && s.for_s == r.spec.for_s
        })
    };
    for (panel, (name, get)) in panels.iter().zip(getters) {
        let pts: Vec<(f64, f64)> = reports
            .iter()
            .filter_map(|r| {
                let g = group(r)? as f64;
                let jitter = (r.repeat % 10) as f64 * 0.03 - 0.135;
                get(r).map(|v| (g + jitter, v))
            })
            .collect();
        let ymax = pts.iter().map(|p| p.1).fold(1.0f64, f64::max) * 1.15;
        let mut b = ChartBuilder::on(panel);
        b.margin(10).x_label_area_size(40).y_label_area_size(55);
        if labels {
            b.caption(name, ("sans-serif", 16));
        }
        let n = rows.len().max(1) as f64;
        let mut c = b
            .build_cartesian_2d(-0.5..n - 0.5, 0.0..ymax)
            .map_err(|e| err(&e))?;
        if labels {
            let names: Vec<String> = rows
                .iter()
                .map(|r| format!("{}@{}", r.fault, r.transport))
                .collect();
            c.configure_mesh()
                .x_labels(rows.len().max(1))
                .x_label_formatter(&|x| {
                    let i = x.round();
                    if (x - i).abs() < 1e-6 && i >= 0.0 {
                        names.get(i as usize).cloned().unwrap_or_default()
                    } else {
                        String::new()
                    }
                })
                .draw()
                .map_err(|e| err(&e))?;
        } else {
            c.configure_mesh()
                .x_labels(0)
                .y_labels(0)
                .draw()
                .map_err(|e| err(&e))?;
        }
        c.draw_series(pts.iter().map(|p| Circle::new(*p, 4, BLUE.filled())))
            .map_err(|e| err(&e))?;
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distributions_use_nearest_rank() {
        let d = Dist::of([3.0, 1.0, 2.0]);
        assert_eq!(
            (d.n, d.median, d.p95, d.max),
            (3, Some(2.0), Some(3.0), Some(3.0))
        );
        let d = Dist::of((1..=100).map(f64::from));
        assert_eq!((d.median, d.p95), (Some(50.0), Some(95.0)));
        let d = Dist::of(std::iter::empty());
        assert_eq!((d.n, d.median), (0, None));
    }
}
