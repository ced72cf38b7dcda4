//! The paper's figures as PNG files (plotters): distance per source against
//! the tracker, and danger per source and per fusion against the threshold;
//! beyond the paper, the tracking fusion's estimate with its ±2σ band.

use std::path::Path;

use anyhow::{anyhow, Context, Result};
use crossing_data::evaluate::Evaluation;
use plotters::prelude::*;

const FONT: &str = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

/// Registers a system font for labels; without one the plots still draw, unlabelled.
fn fonts() -> bool {
    static ONCE: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *ONCE.get_or_init(|| match std::fs::read(FONT) {
        Ok(bytes) => {
            let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
            plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).is_ok()
        }
        Err(_) => {
            tracing::warn!(
                "{FONT} not found (apt-get install fonts-dejavu-core): plots without labels"
            );
            false
        }
    })
}

type Line<'a> = (&'a str, RGBColor, &'a [Option<f64>]);

/// A shaded band between a lower and an upper series.
type Band<'a> = (RGBColor, &'a [Option<f64>], &'a [Option<f64>]);

/// What a chart draws besides its lines.
#[derive(Clone, Copy, Default)]
struct Decor<'a> {
    /// A horizontal line (the danger threshold).
    threshold: Option<f64>,
    /// A shaded band (an uncertainty interval).
    band: Option<Band<'a>>,
}

fn chart(
    path: &Path,
    title: &str,
    y_label: &str,
    t: &[f64],
    lines: &[Line],
    y_max: f64,
    decor: Decor,
) -> Result<()> {
    let Decor { threshold, band } = decor;
    let labels = fonts();
    let root = BitMapBackend::new(path, (1000, 600)).into_drawing_area();
    let err = |e: &dyn std::fmt::Display| anyhow!("drawing {}: {e}", path.display());
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let (t0, t1) = (
        t.first().copied().unwrap_or(0.0),
        t.last().copied().unwrap_or(1.0),
    );
    let mut builder = ChartBuilder::on(&root);
    builder
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(55);
    if labels {
        builder.caption(title, ("sans-serif", 22));
    }
    let mut c = builder
        .build_cartesian_2d(t0..t1, 0.0..y_max)
        .map_err(|e| err(&e))?;
    if labels {
        c.configure_mesh()
            .x_desc("t (s)")
            .y_desc(y_label)
            .draw()
            .map_err(|e| err(&e))?;
    } else {
        c.configure_mesh()
            .disable_mesh()
            .x_labels(0)
            .y_labels(0)
            .draw()
            .map_err(|e| err(&e))?;
    }
    if let Some(g) = threshold {
        c.draw_series(LineSeries::new(
            [(t0, g), (t1, g)],
            BLACK.mix(0.4).stroke_width(1),
        ))
        .map_err(|e| err(&e))?;
    }
    if let Some((colour, lo, hi)) = band {
        for pts in band_polygons(t, lo, hi, y_max) {
            c.draw_series(std::iter::once(Polygon::new(
                pts,
                colour.mix(0.25).filled(),
            )))
            .map_err(|e| err(&e))?;
        }
    }
    for (name, colour, ys) in lines {
        let colour = *colour;
        for (i, s) in line_segments(t, ys, y_max).into_iter().enumerate() {
            let series = c
                .draw_series(LineSeries::new(s, colour.stroke_width(2)))
                .map_err(|e| err(&e))?;
            if i == 0 && labels {
                series.label(*name).legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(2))
                });
            }
        }
    }
    if labels {
        c.configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(|e| err(&e))?;
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

/// The band between `lo` and `hi` as one polygon per defined stretch: the
/// lower edge forwards, the upper edge back.
fn band_polygons(
    t: &[f64],
    lo: &[Option<f64>],
    hi: &[Option<f64>],
    y_max: f64,
) -> Vec<Vec<(f64, f64)>> {
    let mut stretch: Vec<(f64, f64, f64)> = Vec::new();
    let mut stretches = Vec::new();
    for ((x, l), h) in t.iter().zip(lo).zip(hi) {
        match (l, h) {
            (Some(l), Some(h)) => stretch.push((*x, l.clamp(0.0, y_max), h.clamp(0.0, y_max))),
            _ if !stretch.is_empty() => stretches.push(std::mem::take(&mut stretch)),
            _ => {}
        }
    }
    stretches.push(stretch);
    stretches
        .into_iter()
        .filter(|s| s.len() > 1)
        .map(|st| {
            st.iter()
                .map(|p| (p.0, p.1))
                .chain(st.iter().rev().map(|p| (p.0, p.2)))
                .collect()
        })
        .collect()
}

/// A series as line segments: undefined stretches break the line rather
/// than drawing through them.
fn line_segments(t: &[f64], ys: &[Option<f64>], y_max: f64) -> Vec<Vec<(f64, f64)>> {
    let mut segment: Vec<(f64, f64)> = Vec::new();
    let mut segments = Vec::new();
    for (x, y) in t.iter().zip(ys.iter()) {
        match y {
            Some(y) => segment.push((*x, y.clamp(-1.0, y_max))),
            None if !segment.is_empty() => segments.push(std::mem::take(&mut segment)),
            None => {}
        }
    }
    segments.push(segment);
    segments
}

/// Writes `distance.png`, `danger_sources.png`, `danger_fusions.png` and
/// `tracking.png` (the tracking fusion's distance with its ±2σ band and its
/// danger, against the tracker) into `dir`.
pub fn write_figures(ev: &Evaluation, dir: &Path) -> Result<Vec<std::path::PathBuf>> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let s = &ev.series;
    let (range, wc, drone) = (RGBColor(230, 130, 0), RED, BLUE);
    let g = Some(ev.threshold);
    let out = [
        dir.join("distance.png"),
        dir.join("danger_sources.png"),
        dir.join("danger_fusions.png"),
        dir.join("tracking.png"),
        dir.join("tracking_danger.png"),
    ];
    chart(
        &out[0],
        "Distance per source against the tracker",
        "distance (m)",
        &s.time_s,
        &[
            ("range sensors", range, &s.distance[0]),
            ("AW camera", wc, &s.distance[1]),
            ("drone camera", drone, &s.distance[2]),
            ("tracker", BLACK, &s.tracker_distance),
        ],
        3.5,
        Decor::default(),
    )?;
    chart(
        &out[1],
        "Danger per source (threshold g* grey)",
        "danger g",
        &s.time_s,
        &[
            ("range sensors", range, &s.danger[0]),
            ("AW camera", wc, &s.danger[1]),
            ("drone camera", drone, &s.danger[2]),
            ("tracker", BLACK, &s.tracker_danger),
        ],
        3.5,
        Decor {
            threshold: g,
            band: None,
        },
    )?;
    chart(
        &out[2],
        "Danger of the fusions (threshold g* grey)",
        "danger g",
        &s.time_s,
        &[
            ("distance fusion", RGBColor(0, 140, 0), &s.distance_fusion),
            ("danger fusion", MAGENTA, &s.danger_fusion),
            ("tracker", BLACK, &s.tracker_danger),
        ],
        3.5,
        Decor {
            threshold: g,
            band: None,
        },
    )?;
    write_tracking_figures(ev, [&out[3], &out[4]])?;
    Ok(out.to_vec())
}

/// `tracking.png` (the tracking fusion's distance with its ±2σ band) and
/// `tracking_danger.png`, against the tracker.
fn write_tracking_figures(ev: &Evaluation, out: [&Path; 2]) -> Result<()> {
    let s = &ev.series;
    let (range, wc, drone) = (RGBColor(230, 130, 0), RED, BLUE);
    let g = Some(ev.threshold);
    let band = |sign: f64| -> Vec<Option<f64>> {
        s.tracking_distance
            .iter()
            .zip(&s.tracking_sigma)
            .map(|(d, sd)| Some(d.as_ref()? + sign * 2.0 * sd.as_ref()?))
            .collect()
    };
    let (lo, hi) = (band(-1.0), band(1.0));
    let teal = RGBColor(0, 130, 140);
    chart(
        out[0],
        "Tracking fusion: estimate with its ±2σ band against the tracker",
        "distance (m)",
        &s.time_s,
        &[
            ("tracking estimate", teal, &s.tracking_distance),
            ("range sensors", range, &s.distance[0]),
            ("AW camera", wc, &s.distance[1]),
            ("drone camera", drone, &s.distance[2]),
            ("tracker", BLACK, &s.tracker_distance),
        ],
        3.5,
        Decor {
            threshold: None,
            band: Some((teal, &lo, &hi)),
        },
    )?;
    chart(
        out[1],
        "Tracking fusion: danger of the worst case (threshold g* grey)",
        "danger g",
        &s.time_s,
        &[
            ("tracking fusion", teal, &s.tracking),
            ("distance fusion", RGBColor(0, 140, 0), &s.distance_fusion),
            ("tracker", BLACK, &s.tracker_danger),
        ],
        3.5,
        Decor {
            threshold: g,
            band: None,
        },
    )
}
