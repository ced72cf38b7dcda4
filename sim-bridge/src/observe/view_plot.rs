//! The live view's layout plots as one PNG (plotters), drawn from a
//! wheelchair recording: distance per source against the truth, danger
//! against the threshold, and the verdict with the mode on one timeline
//! (`sim-bridge to-mcap DIR --out F --plot P`).

use std::path::Path;

use anyhow::{anyhow, Result};
use crossing_core::policy::{Decision, Measurement};
use crossing_core::{Source, Verdict};
use plotters::prelude::*;

use super::view_channels::mode_index;

const FONT: &str = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

/// Registers a system font for labels; without one the plot draws unlabelled.
fn fonts() -> bool {
    static ONCE: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *ONCE.get_or_init(|| match std::fs::read(FONT) {
        Ok(bytes) => {
            let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
            plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).is_ok()
        }
        Err(_) => false,
    })
}

/// What the plot shows, in seconds from the first decision.
pub struct PlotData<'a> {
    /// The recorded decisions.
    pub decisions: &'a [Decision],
    /// The recorded measurements.
    pub measurements: &'a [Measurement],
    /// The truth: (time ns, distance m).
    pub truth: &'a [(i64, f64)],
    /// The decision threshold.
    pub threshold: f64,
}

const COLOURS: [RGBColor; 3] = [
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
];

/// A labelled, coloured line of (s, value) points.
type Line<'a> = (&'a str, RGBColor, Vec<(f64, f64)>);

type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

/// One panel: `lines` of (label, colour, points) over `t0..t1`, `0..y_max`.
fn panel(
    area: &Area,
    title: &str,
    y_label: &str,
    (t0, t1, y_max): (f64, f64, f64),
    lines: &[Line],
) -> Result<()> {
    let labels = fonts();
    let err = |e: &dyn std::fmt::Display| anyhow!("drawing {title}: {e}");
    let mut b = ChartBuilder::on(area);
    b.margin(10).x_label_area_size(30).y_label_area_size(55);
    if labels {
        b.caption(title, ("sans-serif", 18));
    }
    let mut c = b
        .build_cartesian_2d(t0..t1, 0.0..y_max)
        .map_err(|e| err(&e))?;
    let mut mesh = c.configure_mesh();
    if labels {
        mesh.x_desc("t (s)").y_desc(y_label);
    } else {
        mesh.x_labels(0).y_labels(0);
    }
    mesh.draw().map_err(|e| err(&e))?;
    for (name, colour, pts) in lines {
        let colour = *colour;
        let s = c
            .draw_series(LineSeries::new(pts.iter().copied(), colour.stroke_width(2)))
            .map_err(|e| err(&e))?;
        if labels {
            s.label(*name).legend(move |(x, y)| {
                PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(2))
            });
        }
    }
    if labels {
        c.configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(|e| err(&e))?;
    }
    Ok(())
}

/// Draws the three panels of the layout into `path` (1000 x 900 px).
pub fn write(path: &Path, d: &PlotData) -> Result<()> {
    let Some(first) = d.decisions.first() else {
        return Err(anyhow!("no decisions to plot"));
    };
    let t0 = first.time.0;
    let s = |t: i64| (t - t0) as f64 / 1e9;
    let t1 = d.decisions.last().map_or(1.0, |l| s(l.time.0)).max(0.01);
    let root = BitMapBackend::new(path, (1000, 900)).into_drawing_area();
    root.fill(&WHITE)
        .map_err(|e| anyhow!("drawing {}: {e}", path.display()))?;
    let areas = root.split_evenly((3, 1));
    let in_range = |t: f64| (0.0..=t1).contains(&t);
    let mut dist: Vec<Line> = vec![(
        "truth",
        BLACK,
        d.truth
            .iter()
            .map(|(t, x)| (s(*t), *x))
            .filter(|p| in_range(p.0))
            .collect(),
    )];
    for src in Source::ALL {
        let pts: Vec<(f64, f64)> = d
            .measurements
            .iter()
            .filter(|m| m.source == src)
            .map(|m| (s(m.time.0), m.distance.0))
            .filter(|p| in_range(p.0))
            .collect();
        dist.push((src.name(), COLOURS[src.index()], pts));
    }
    let d_max = dist
        .iter()
        .flat_map(|l| l.2.iter().map(|p| p.1))
        .fold(1.0_f64, f64::max)
        .min(50.0);
    panel(
        &areas[0],
        "distance per source vs truth",
        "m",
        (0.0, t1, d_max * 1.05),
        &dist,
    )?;
    let danger: Vec<(f64, f64)> = d
        .decisions
        .iter()
        .filter_map(|x| x.danger.level().map(|g| (s(x.time.0), g)))
        .collect();
    let g_max = danger
        .iter()
        .map(|p| p.1)
        .fold(d.threshold * 2.0, f64::max)
        .min(d.threshold * 5.0);
    let threshold = vec![(0.0, d.threshold), (t1, d.threshold)];
    panel(
        &areas[1],
        "danger vs threshold",
        "danger",
        (0.0, t1, g_max),
        &[
            ("danger", COLOURS[0], danger),
            ("threshold g*", BLACK, threshold),
        ],
    )?;
    let cross: Vec<(f64, f64)> = d
        .decisions
        .iter()
        .map(|x| {
            (
                s(x.time.0),
                f64::from(u8::from(x.verdict == Verdict::Cross)),
            )
        })
        .collect();
    let mode: Vec<(f64, f64)> = d
        .decisions
        .iter()
        .map(|x| (s(x.time.0), f64::from(mode_index(x.mode))))
        .collect();
    panel(
        &areas[2],
        "decision: CROSS (1) / WAIT (0); mode (0 full ... 3 no fresh source, 4 clock fault)",
        "",
        (0.0, t1, 4.2),
        &[("CROSS", COLOURS[1], cross), ("mode", COLOURS[2], mode)],
    )?;
    root.present()
        .map_err(|e| anyhow!("writing {}: {e}", path.display()))?;
    Ok(())
}
