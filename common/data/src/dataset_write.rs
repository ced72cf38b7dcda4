//! Writer for the synchronised sensor table in the layout of the published
//! `pre_fusion_data.csv`, the inverse of [`crate::dataset::parse`].
//!
//! It is for saving simulated runs (see [`crate::scenario`]) so that every
//! tool that reads the recorded run reads them too. It computes nothing
//! except the `danger_tracker` column, which the loader ignores and which is
//! written as the published danger function of the tracker's state (as in
//! the published file). It is not a general CSV library: no quoting, no
//! other layouts.
//!
//! Formatting is chosen so that `parse(to_csv_string(run))` gives back the
//! same rows: times with two decimals when that reads back to the same
//! number (otherwise the shortest round-trip form), every other value in
//! Rust's shortest round-trip form (`{}`), empty cells for an undefined
//! state, `True`/`False` flags. A non-finite speed or acceleration (a
//! distance without rates) is written as an empty cell, which the loader
//! reads back as the same "unknown rate". A non-finite distance cannot be
//! represented and is written as an undefined state.

use std::io::Write;

use crate::dataset::{column_stem, Cell, Run};
use crossing_core::danger::DangerParams;
use crossing_core::source::Source;

/// The header line of the published file (without the line break).
pub const HEADER: &str = ",distance_wheelchair,speed_wheelchair,acceleration_wheelchair,\
distance_tracker,speed_tracker,acceleration_tracker,danger_tracker,\
distance_drone,speed_drone,acceleration_drone,\
distance_range,speed_range,acceleration_range,\
wheelchair_data,drone_data,tracker_data,range_data";

fn time_cell(t: f64) -> String {
    let two = format!("{t:.2}");
    if two.parse::<f64>() == Ok(t) {
        two
    } else {
        format!("{t}")
    }
}

fn value(x: f64) -> String {
    if x.is_finite() {
        format!("{x}")
    } else {
        String::new()
    }
}

/// `distance,speed,acceleration` of one cell (all empty when undefined).
fn triple(c: &Cell) -> String {
    match c.state {
        Some(k) if k.distance.is_finite() => format!(
            "{},{},{}",
            value(k.distance.0),
            value(k.speed.0),
            value(k.acceleration.0)
        ),
        _ => ",,".to_string(),
    }
}

fn flag(b: bool) -> &'static str {
    if b {
        "True"
    } else {
        "False"
    }
}

/// Writes `run` as CSV in the published layout (header, then one line per row).
pub fn write_csv(run: &Run, mut w: impl Write) -> std::io::Result<()> {
    // The column order below must match HEADER; the stems keep it honest.
    debug_assert!(HEADER.contains(&format!("distance_{}", column_stem(Source::Range))));
    let published = DangerParams::default();
    writeln!(w, "{HEADER}")?;
    for row in &run.rows {
        let wc = &row.sources[Source::WheelchairCamera];
        let dr = &row.sources[Source::DroneCamera];
        let rg = &row.sources[Source::Range];
        let tr = &row.tracker;
        let danger = match tr.state {
            Some(k) if k.distance.is_finite() => published
                .published(&k)
                .level()
                .map(value)
                .unwrap_or_default(),
            _ => String::new(),
        };
        writeln!(
            w,
            "{},{},{},{},{},{},{},{},{},{}",
            time_cell(row.time_s),
            triple(wc),
            triple(tr),
            danger,
            triple(dr),
            triple(rg),
            flag(wc.flag),
            flag(dr.flag),
            flag(tr.flag),
            flag(rg.flag),
        )?;
    }
    Ok(())
}

/// [`write_csv`] into a string.
pub fn to_csv_string(run: &Run) -> String {
    let mut buf = Vec::new();
    write_csv(run, &mut buf).expect("writing to a Vec cannot fail");
    String::from_utf8(buf).expect("the writer emits ASCII only")
}
