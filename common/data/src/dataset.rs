//! Loader for the synchronised sensor table of the road-crossing dataset
//! (`pre_fusion_data.csv`): one row per 10 ms tick, per source its
//! distance, speed, acceleration and a delivery flag.
//!
//! It reads and validates; it computes nothing. Errors name the file, the
//! line and the column, because a recording is evidence and a silently
//! misread one is worse than none.

use std::path::{Path, PathBuf};

use crossing_core::danger::Kinematics;
use crossing_core::source::{PerSource, Source};
use crossing_core::units::{Meters, MetersPerSecond, MetersPerSecond2, TimeNs};

/// One source's cell on one row.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Cell {
    /// The forward-filled state, `None` before the first delivery.
    pub state: Option<Kinematics>,
    /// The row's `_data` flag: a new measurement arrived in this tick.
    pub flag: bool,
}

/// One row (tick) of the table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Row {
    /// 1-based line number in the file, for messages.
    pub line: usize,
    /// Time of the tick, seconds from the first tracker stamp.
    pub time_s: f64,
    /// The three onboard sources.
    pub sources: PerSource<Cell>,
    /// The motion tracker (ground truth).
    pub tracker: Cell,
}

impl Row {
    /// The row's time as a timestamp.
    pub fn time(&self) -> TimeNs {
        TimeNs::from_secs(self.time_s)
    }
}

/// A whole recorded run.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// Where it was read from.
    pub path: PathBuf,
    /// Rows in file order (strictly increasing time).
    pub rows: Vec<Row>,
}

/// Why a table could not be read.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// The file could not be opened or read.
    #[error("{path}: cannot read: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// No header, or a header and no rows.
    #[error("{path}: empty file: expected a header line and at least one row")]
    Empty {
        /// The file.
        path: PathBuf,
    },
    /// The header lacks a column the layout needs.
    #[error("{path}:1: missing column `{column}` in the header")]
    MissingColumn {
        /// The file.
        path: PathBuf,
        /// The column's name.
        column: String,
    },
    /// A row has fewer or more cells than the header.
    #[error("{path}:{line}: {found} cells, the header has {expected}")]
    CellCount {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// Cells on the line.
        found: usize,
        /// Cells in the header.
        expected: usize,
    },
    /// A cell is not a number (or not True/False for a flag).
    #[error("{path}:{line}: column `{column}`: `{value}` is not {expected}")]
    BadValue {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// The column's name.
        column: String,
        /// The cell as written.
        value: String,
        /// What was expected there.
        expected: &'static str,
    },
    /// The time column does not increase.
    #[error("{path}:{line}: time {time} s is not after the previous row's {previous} s")]
    TimeBackwards {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// This row's time.
        time: f64,
        /// The previous row's time.
        previous: f64,
    },
}

/// Column-name stem of each source in the dataset's layout.
pub fn column_stem(s: Source) -> &'static str {
    match s {
        Source::Range => "range",
        Source::WheelchairCamera => "wheelchair",
        Source::DroneCamera => "drone",
    }
}

/// Where each needed column sits in the header, by index.
struct Columns {
    time: usize,
    sources: [[usize; 4]; 3],
    tracker: [usize; 4],
}

/// Reads a table from a file.
pub fn load(path: impl AsRef<Path>) -> Result<Run, LoadError> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|source| LoadError::Io {
        path: path.to_owned(),
        source,
    })?;
    parse(path, &text)
}

/// Reads a table from text; `path` only labels messages.
pub fn parse(path: &Path, text: &str) -> Result<Run, LoadError> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let Some((_, header)) = lines.next() else {
        return Err(LoadError::Empty { path: path.into() });
    };
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let cols = header_columns(path, &names)?;
    let mut rows: Vec<Row> = Vec::new();
    for (idx, line) in lines {
        let previous = rows.last().map(|r| r.time_s);
        rows.push(parse_row(path, &names, &cols, idx + 1, line, previous)?);
    }
    if rows.is_empty() {
        return Err(LoadError::Empty { path: path.into() });
    }
    Ok(Run {
        path: path.into(),
        rows,
    })
}

/// Finds every column the layout needs in the header `names`: the time
/// column first, then each source's four columns, then the tracker's.
fn header_columns(path: &Path, names: &[&str]) -> Result<Columns, LoadError> {
    let find = |name: &str| {
        names
            .iter()
            .position(|n| *n == name)
            .ok_or_else(|| LoadError::MissingColumn {
                path: path.into(),
                column: name.to_owned(),
            })
    };
    let quad = |stem: &str| -> Result<[usize; 4], LoadError> {
        Ok([
            find(&format!("distance_{stem}"))?,
            find(&format!("speed_{stem}"))?,
            find(&format!("acceleration_{stem}"))?,
            find(&format!("{stem}_data"))?,
        ])
    };
    // The time column is the first one, unnamed in the published file.
    let time = names
        .iter()
        .position(|n| n.is_empty() || *n == "time" || *n == "timestamp")
        .ok_or_else(|| LoadError::MissingColumn {
            path: path.into(),
            column: "time (first, unnamed)".into(),
        })?;
    Ok(Columns {
        time,
        sources: [
            quad(column_stem(Source::Range))?,
            quad(column_stem(Source::WheelchairCamera))?,
            quad(column_stem(Source::DroneCamera))?,
        ],
        tracker: quad("tracker")?,
    })
}

/// Reads one data line (1-based `lineno`) in this order: its cell count,
/// its time (which must be after the `previous` row's), then each source's
/// cell and the tracker's.
fn parse_row(
    path: &Path,
    names: &[&str],
    cols: &Columns,
    lineno: usize,
    line: &str,
    previous: Option<f64>,
) -> Result<Row, LoadError> {
    let cells: Vec<&str> = line.split(',').map(str::trim).collect();
    if cells.len() != names.len() {
        return Err(LoadError::CellCount {
            path: path.into(),
            line: lineno,
            found: cells.len(),
            expected: names.len(),
        });
    }
    let line = Line {
        path,
        lineno,
        names,
        cells: &cells,
    };
    let time_s = line.number(cols.time)?.ok_or_else(|| LoadError::BadValue {
        path: path.into(),
        line: lineno,
        column: "time".into(),
        value: String::new(),
        expected: "a time in seconds",
    })?;
    check_time_increases(path, lineno, time_s, previous)?;
    Ok(Row {
        line: lineno,
        time_s,
        sources: PerSource([
            line.cell(cols.sources[0])?,
            line.cell(cols.sources[1])?,
            line.cell(cols.sources[2])?,
        ]),
        tracker: line.cell(cols.tracker)?,
    })
}

/// Fails when `time_s` on line `lineno` is not after the `previous` row's.
fn check_time_increases(
    path: &Path,
    lineno: usize,
    time_s: f64,
    previous: Option<f64>,
) -> Result<(), LoadError> {
    match previous {
        Some(previous) if time_s <= previous => Err(LoadError::TimeBackwards {
            path: path.into(),
            line: lineno,
            time: time_s,
            previous,
        }),
        _ => Ok(()),
    }
}

/// One data line split into cells, with what its messages need.
struct Line<'a> {
    path: &'a Path,
    lineno: usize,
    names: &'a [&'a str],
    cells: &'a [&'a str],
}

impl Line<'_> {
    /// The error for cell `c` holding something other than `expected`.
    fn bad_value(&self, c: usize, expected: &'static str) -> LoadError {
        LoadError::BadValue {
            path: self.path.into(),
            line: self.lineno,
            column: self.names[c].to_owned(),
            value: self.cells[c].to_owned(),
            expected,
        }
    }

    /// Cell `c` as a finite number; `None` when empty.
    fn number(&self, c: usize) -> Result<Option<f64>, LoadError> {
        let v = self.cells[c];
        if v.is_empty() {
            return Ok(None);
        }
        match v.parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(Some(x)),
            _ => Err(self.bad_value(c, "a finite number")),
        }
    }

    /// Cell `c` as a delivery flag; empty reads as false.
    fn flag(&self, c: usize) -> Result<bool, LoadError> {
        match self.cells[c] {
            "True" | "true" | "1" => Ok(true),
            "False" | "false" | "0" | "" => Ok(false),
            _ => Err(self.bad_value(c, "True or False")),
        }
    }

    /// One source's cell from its distance, speed, acceleration and flag
    /// columns `q`.
    fn cell(&self, q: [usize; 4]) -> Result<Cell, LoadError> {
        let (d, v, a) = (self.number(q[0])?, self.number(q[1])?, self.number(q[2])?);
        let state = d.map(|d| Kinematics {
            distance: Meters(d),
            // A distance without rates: the rates are unknown, which the
            // danger function turns into an unknown danger.
            speed: MetersPerSecond(v.unwrap_or(f64::NAN)),
            acceleration: MetersPerSecond2(a.unwrap_or(f64::NAN)),
        });
        Ok(Cell {
            state,
            flag: self.flag(q[3])?,
        })
    }
}

/// Environment variable naming the recorded run's CSV file.
pub const DATASET_ENV: &str = "CROSSING_DATASET";

/// Where tests and benchmarks find the authors' recorded run: the file named
/// by `$CROSSING_DATASET`, else `../shared/datasets/decsos2024-exp1/
/// pre_fusion_data.csv` beside the workspace root. The data may not be
/// copied into the repository, so it can be missing: then this says so
/// loudly on stderr and returns `None` — except in CI (`CI` set), where a
/// missing recording is a failure and this panics.
pub fn recorded_run_for_tests(workspace_root: &Path) -> Option<PathBuf> {
    // `shared/` lies beside the checkout; a crate may sit one or two folders
    // deep in it, so look beside each ancestor of the given root.
    const REL: &str = "../shared/datasets/decsos2024-exp1/pre_fusion_data.csv";
    let p = std::env::var_os(DATASET_ENV)
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            workspace_root
                .ancestors()
                .map(|a| a.join(REL))
                .find(|p| p.exists())
                .unwrap_or_else(|| workspace_root.join(REL))
        });
    if p.exists() {
        return Some(p);
    }
    let msg = format!(
        "RECORDED RUN NOT FOUND at {} (set {DATASET_ENV} to pre_fusion_data.csv)",
        p.display()
    );
    if std::env::var_os("CI").is_some() {
        panic!("{msg}: it is required in CI");
    }
    eprintln!("\n!!!!!!!! WARNING: {msg}; SKIPPED outside CI !!!!!!!!\n");
    report_skip(&msg);
    None
}

/// Environment variable naming the file where skipped tests are listed
/// (set by `scripts/test.sh`, which counts them).
pub const SKIP_LOG_ENV: &str = "CROSSING_SKIP_LOG";

/// Records that the running test skips itself: prints
/// `SKIPPED: <test name>: <reason>` on stderr and, when `CROSSING_SKIP_LOG`
/// names a file, appends that line to it, so that `scripts/test.sh` counts
/// the test as skipped rather than passed (libtest calls a test that
/// returns early "ok"). The test name is the test thread's name, which
/// libtest sets to the test's path.
pub fn report_skip(reason: &str) {
    use std::io::Write;
    let name = std::thread::current()
        .name()
        .unwrap_or("<unnamed test>")
        .to_owned();
    let line = format!("SKIPPED: {name}: {}", reason.replace('\n', " "));
    eprintln!("{line}");
    if let Some(path) = std::env::var_os(SKIP_LOG_ENV) {
        // One short append per line: concurrent test threads and processes
        // do not interleave within a line.
        match std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&path)
        {
            Ok(mut f) => {
                let _ = f.write_all(format!("{line}\n").as_bytes());
            }
            Err(e) => eprintln!("cannot append to {}: {e}", Path::new(&path).display()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const HEADER: &str = ",distance_wheelchair,speed_wheelchair,acceleration_wheelchair,distance_tracker,speed_tracker,acceleration_tracker,danger_tracker,distance_drone,speed_drone,acceleration_drone,distance_range,speed_range,acceleration_range,wheelchair_data,drone_data,tracker_data,range_data";

    fn p(text: &str) -> Result<Run, LoadError> {
        parse(Path::new("t.csv"), text)
    }

    #[test]
    fn reads_a_good_table() {
        let t = format!("{HEADER}\n1.0,,0.0,0.0,,,,,,0.0,0.0,2.0,0.1,0.0,False,False,False,True\n1.01,,0.0,0.0,3.0,0.2,0.0,0.1,,0.0,0.0,2.0,0.1,0.0,False,False,True,False\n");
        let run = p(&t).unwrap();
        assert_eq!(run.rows.len(), 2);
        let r = run.rows[0];
        assert!(r.sources[Source::Range].flag);
        assert_eq!(
            r.sources[Source::Range].state.unwrap().distance,
            Meters(2.0)
        );
        assert!(r.sources[Source::WheelchairCamera].state.is_none());
        assert!(run.rows[1].tracker.state.is_some());
    }

    #[test]
    fn errors_name_the_line_and_column() {
        let missing = HEADER.replace(",distance_drone", ",dist_drone");
        let e = p(&format!("{missing}\n")).unwrap_err().to_string();
        assert_eq!(e, "t.csv:1: missing column `distance_drone` in the header");

        let bad =
            format!("{HEADER}\n1.0,,0.0,0.0,,,,,,0.0,0.0,abc,0.1,0.0,False,False,False,True\n");
        let e = p(&bad).unwrap_err().to_string();
        assert_eq!(
            e,
            "t.csv:2: column `distance_range`: `abc` is not a finite number"
        );

        let nan =
            format!("{HEADER}\n1.0,,0.0,0.0,,,,,,0.0,0.0,NaN,0.1,0.0,False,False,False,True\n");
        assert!(matches!(p(&nan), Err(LoadError::BadValue { line: 2, .. })));

        let flag =
            format!("{HEADER}\n1.0,,0.0,0.0,,,,,,0.0,0.0,1,0.1,0.0,False,maybe,False,True\n");
        assert!(p(&flag)
            .unwrap_err()
            .to_string()
            .contains("`drone_data`: `maybe` is not True or False"));

        let back = format!("{HEADER}\n1.0,,0.0,0.0,,,,,,0.0,0.0,,,,False,False,False,False\n0.9,,0.0,0.0,,,,,,0.0,0.0,,,,False,False,False,False\n");
        assert_eq!(
            p(&back).unwrap_err().to_string(),
            "t.csv:3: time 0.9 s is not after the previous row's 1 s"
        );

        let short = format!("{HEADER}\n1.0,2.0\n");
        assert!(matches!(
            p(&short),
            Err(LoadError::CellCount {
                line: 2,
                found: 2,
                ..
            })
        ));

        assert!(matches!(p(""), Err(LoadError::Empty { .. })));
        assert!(matches!(
            p(&format!("{HEADER}\n")),
            Err(LoadError::Empty { .. })
        ));
    }
}
