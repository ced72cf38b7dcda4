//! rosbag2 recordings of the RoboMaster robots as this project's inputs:
//! [`convert`] reads a bag into the project's input messages (what
//! `sim-bridge replay BAG` publishes live), and `sim-bridge preprocess BAG
//! --out table.csv` turns it into the synchronised table (the dataset's CSV
//! layout) the project evaluates.
//!
//! Both go through [`crate::ros2::inputs::Converter`], exactly as the live
//! bridge converts the robots' topics.
//!
//! Preprocessing follows the authors' pipeline (docs/ros2.md, "rosbag2
//! recordings"): the tracker's distance between the two robots' poses, the RSU as the
//! minimum of the four ranges, camera frames through the detector and
//! triangle similarity; raw samples less than 10 ms apart merged into their
//! mean; trailing means (5 RSU samples, 2 camera samples by default);
//! approach speed `-(Δd)/(Δt)` clipped to [0, 3.5] m/s and acceleration
//! from consecutive speeds; stamps rounded up to the next 10 ms tick,
//! values carried forward, the last sample of a tick kept.

use std::collections::BTreeMap;
use std::path::PathBuf;

use anyhow::{anyhow, Context, Result};
use crossing_core::danger::Kinematics;
use crossing_core::source::PerSource;
use crossing_core::units::{Meters, MetersPerSecond, MetersPerSecond2, TICK_NS};
use crossing_core::Source;
use crossing_data::dataset::{Cell, Row, Run};
use crossing_net::session::process_epoch;
use crossing_ros2::bag::BagCounters;
use crossing_ros2::Refusal;

use crate::ros2::inputs::{Converter, Output, Role, Ros2Config};

/// A bag converted: the outputs in time order, with counters.
pub struct Converted {
    /// Outputs, ordered by their own stamps.
    pub outputs: Vec<(i64, Output)>,
    /// Messages read.
    pub messages: usize,
    /// Span of the bag's receive times (ns).
    pub span_ns: i64,
    /// The converter (for its refusal counters).
    pub converter: Converter,
    /// Topics recorded with a type their role does not decode: topic ->
    /// (recorded type, expected type, messages refused).
    pub wrong_types: BTreeMap<String, (String, &'static str, u64)>,
    /// What the reader passed over (non-CDR, out of order).
    pub bag: BagCounters,
}

fn out_time(o: &Output) -> i64 {
    match o {
        Output::Rsu(r) => r.time_ns,
        Output::Frame(f) => f.time_ns,
        Output::Truth(t) => t.time_ns,
    }
}

/// A ROS type name in its `pkg/msg/Type` form (`pkg/Type` is accepted too).
fn full_type_name(t: &str) -> String {
    match t.split('/').collect::<Vec<_>>()[..] {
        [pkg, name] => format!("{pkg}/msg/{name}"),
        _ => t.to_owned(),
    }
}

/// Where a bag's messages go by the type the bag recorded: the configured
/// topic whose role decodes that type.
struct Routes {
    roles: BTreeMap<String, Role>,
    topics: Vec<(String, Role)>,
}

/// What to do with one recorded message.
enum Route<'a> {
    /// Convert it as a message of this configured topic.
    Topic(&'a str),
    /// Not a configured topic (the converter counts it).
    Unknown,
    /// Recorded as a type its topic's role does not decode: refused.
    WrongType(&'static str),
}

impl Routes {
    fn new(cfg: &Ros2Config) -> Self {
        let t = cfg.topics();
        Routes {
            roles: t.iter().cloned().collect(),
            topics: t,
        }
    }

    /// A camera's raw topic recorded as compressed images (or the other
    /// way) goes to the same camera's topic of the recorded type, if one is
    /// configured; any other mismatch is refused.
    fn route<'a>(&'a self, topic: &'a str, recorded: &str) -> Route<'a> {
        let Some(&role) = self.roles.get(topic) else {
            return Route::Unknown;
        };
        let recorded = full_type_name(recorded);
        if recorded == role.ros_type() {
            return Route::Topic(topic);
        }
        let other = match role {
            Role::Image(s) => Role::Compressed(s),
            Role::Compressed(s) => Role::Image(s),
            _ => return Route::WrongType(role.ros_type()),
        };
        match self.topics.iter().find(|(_, r)| *r == other) {
            Some((t, _)) if other.ros_type() == recorded => Route::Topic(t),
            _ => Route::WrongType(role.ros_type()),
        }
    }
}

/// Reads and converts the bag at `path`, message by message, each topic
/// decoded as the type the bag recorded for it.
pub fn convert(path: &std::path::Path, cfg: &Ros2Config) -> Result<Converted> {
    let mut msgs = crossing_ros2::bag::open(path)?;
    let routes = Routes::new(cfg);
    let mut conv = Converter::new(cfg, process_epoch());
    let mut outputs = Vec::new();
    let mut wrong_types: BTreeMap<String, (String, &'static str, u64)> = BTreeMap::new();
    let (mut count, mut first, mut last) = (0usize, i64::MAX, i64::MIN);
    while let Some(m) = msgs.next() {
        let m = m?;
        count += 1;
        first = first.min(m.time_ns);
        last = last.max(m.time_ns);
        let topic = match routes.route(&m.topic, &m.ros_type) {
            Route::Topic(t) => t,
            Route::Unknown => &m.topic,
            Route::WrongType(expected) => {
                conv.refusals.count(Refusal::WrongTypeName);
                let e = wrong_types.entry(m.topic.clone()).or_insert_with(|| {
                    tracing::warn!(
                        topic = %m.topic,
                        recorded = %m.ros_type,
                        expected,
                        "bag topic recorded as another type: its messages are refused"
                    );
                    (m.ros_type.clone(), expected, 0)
                });
                e.2 += 1;
                continue;
            }
        };
        if let Some(o) = conv.on_message(topic, &m.data, m.time_ns) {
            outputs.push((out_time(&o), o));
        }
        msgs.recycle(m.data);
    }
    outputs.sort_by_key(|(t, _)| *t);
    Ok(Converted {
        outputs,
        messages: count,
        span_ns: if count > 0 { last - first } else { 0 },
        converter: conv,
        wrong_types,
        bag: msgs.counters(),
    })
}

/// `sim-bridge preprocess` options.
#[derive(Debug, clap::Args)]
pub struct PreprocessArgs {
    /// The rosbag2 recording (directory, .mcap or .db3).
    pub input: PathBuf,
    /// The table to write (dataset CSV layout).
    #[arg(long)]
    pub out: PathBuf,
    /// TOML file with a `[ros2]` table; default: robomaster_ros names.
    #[arg(long, value_name = "FILE")]
    pub ros2_config: Option<PathBuf>,
    /// TOML file with a `[vision]` table (detector, distance parameters) for the camera frames.
    #[arg(long, value_name = "FILE")]
    pub vision_config: Option<PathBuf>,
    /// Time zero of the table (ns, bag clock); default: the first tracker sample.
    #[arg(long)]
    pub origin_ns: Option<i64>,
    /// Trailing mean over this many RSU samples (the authors': 5; 1 = none).
    #[arg(long, default_value_t = 5)]
    pub rsu_mean: usize,
    /// Trailing mean over this many camera samples (the authors': 2).
    #[arg(long, default_value_t = 2)]
    pub camera_mean: usize,
}

/// Top speed of the robots: approach speeds are clipped to [0, this] (m/s).
const MAX_SPEED: f64 = 3.5;

/// One source's raw samples through merging, smoothing and rates.
pub fn kinematics_series(raw: &[(i64, f64)], mean_of: usize, clip: bool) -> Vec<(i64, Kinematics)> {
    // Merge samples less than 10 ms apart into their mean.
    let mut merged: Vec<(i64, f64, usize)> = Vec::new();
    for &(t, d) in raw {
        match merged.last_mut() {
            Some(last) if t - last.0 < TICK_NS => {
                last.1 += d;
                last.2 += 1;
            }
            _ => merged.push((t, d, 1)),
        }
    }
    let merged: Vec<(i64, f64)> = merged
        .into_iter()
        .map(|(t, s, n)| (t, s / n as f64))
        .collect();
    let n = mean_of.max(1);
    let mut out: Vec<(i64, Kinematics)> = Vec::new();
    for i in 0..merged.len() {
        let lo = (i + 1).saturating_sub(n);
        let w = &merged[lo..=i];
        let d = w.iter().map(|x| x.1).sum::<f64>() / w.len() as f64;
        let t = merged[i].0;
        let (v, a) = match out.last() {
            Some((t0, k0)) if t > *t0 => {
                let dt = (t - t0) as f64 * 1e-9;
                let mut v = -(d - k0.distance.0) / dt;
                if clip {
                    v = v.clamp(0.0, MAX_SPEED);
                }
                (v, (v - k0.speed.0) / dt)
            }
            _ => (0.0, 0.0),
        };
        out.push((
            t,
            Kinematics {
                distance: Meters(d),
                speed: MetersPerSecond(v),
                acceleration: MetersPerSecond2(a),
            },
        ));
    }
    out
}

/// Builds the synchronised table from per-source series (origin-relative ns).
pub fn table(series: [&[(i64, Kinematics)]; 4], path: PathBuf) -> Run {
    let tick = |t: i64| t.div_euclid(TICK_NS) + i64::from(t.rem_euclid(TICK_NS) != 0);
    let all_ticks = series.iter().flat_map(|s| s.iter().map(|(t, _)| tick(*t)));
    let (Some(first), Some(last)) = (all_ticks.clone().min(), all_ticks.max()) else {
        return Run {
            path,
            rows: Vec::new(),
        };
    };
    let mut idx = [0usize; 4];
    let mut state: [Option<Kinematics>; 4] = [None; 4];
    let mut rows = Vec::new();
    for (line, k) in (first..=last).enumerate() {
        let mut flag = [false; 4];
        for s in 0..4 {
            while idx[s] < series[s].len() && tick(series[s][idx[s]].0) <= k {
                state[s] = Some(series[s][idx[s]].1);
                flag[s] = true;
                idx[s] += 1;
            }
        }
        let cell = |s: usize| Cell {
            state: state[s],
            flag: flag[s],
        };
        rows.push(Row {
            line: line + 2,
            time_s: k as f64 * 0.01,
            sources: PerSource([cell(0), cell(1), cell(2)]),
            tracker: cell(3),
        });
    }
    Run { path, rows }
}

#[derive(serde::Deserialize, Default)]
struct VisionFile {
    #[serde(default)]
    vision: crossing_vision::camera::CameraSettings,
}

/// The camera settings of `[vision]` in `file` (default: the defaults).
fn load_vision(file: Option<&std::path::Path>) -> Result<crossing_vision::camera::CameraSettings> {
    let Some(p) = file else {
        return Ok(crossing_vision::camera::CameraSettings::default());
    };
    let text = std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
    Ok(toml::from_str::<VisionFile>(&text)
        .with_context(|| format!("parsing {}", p.display()))?
        .vision)
}

/// Runs `preprocess`.
pub fn preprocess(a: PreprocessArgs) -> Result<()> {
    let cfg = match &a.ros2_config {
        Some(p) => Ros2Config::load(p)?,
        None => Ros2Config::default(),
    };
    let vision = load_vision(a.vision_config.as_deref())?;
    let t0 = std::time::Instant::now();
    let c = convert(&a.input, &cfg)?;
    let read_s = t0.elapsed().as_secs_f64();
    let mut raw: [Vec<(i64, f64)>; 4] = Default::default();
    let mut detector = None;
    let params = vision.distance_params();
    let mut frames = [0u64; 2];
    let mut detected = [0u64; 2];
    for (t, o) in &c.outputs {
        match o {
            Output::Rsu(r) => raw[0].push((*t, r.measurement().distance.0)),
            Output::Truth(tr) => raw[3].push((*t, tr.distance)),
            Output::Frame(f) => {
                let k = if f.source == Source::DroneCamera {
                    2
                } else {
                    1
                };
                frames[k - 1] += 1;
                if detector.is_none() {
                    detector = Some(vision.detector.build()?);
                }
                let Some(det) = detector.as_mut() else {
                    continue;
                };
                let img = match crossing_vision::decode_jpeg(&f.jpeg) {
                    Ok(m) => m,
                    Err(e) => {
                        tracing::warn!("frame at {t} ns not decodable: {e}");
                        continue;
                    }
                };
                if let Some(best) = det.detect(&img)?.first() {
                    if let Some(d) = params.distance(best.bbox.w) {
                        raw[k].push((*t, d.0));
                        detected[k - 1] += 1;
                    }
                }
            }
        }
    }
    let origin = match a.origin_ns {
        Some(o) => o,
        None => raw[3]
            .first()
            .or(raw[0].first())
            .map(|x| x.0)
            .ok_or_else(|| anyhow!("{}: no tracker or range samples", a.input.display()))?,
    };
    let series: Vec<Vec<(i64, Kinematics)>> = raw
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let rel: Vec<(i64, f64)> = r.iter().map(|(t, d)| (t - origin, *d)).collect();
            let mean = match i {
                0 => a.rsu_mean,
                1 | 2 => a.camera_mean,
                _ => 1,
            };
            kinematics_series(&rel, mean, true)
        })
        .collect();
    let run = table(
        [&series[0], &series[1], &series[2], &series[3]],
        a.out.clone(),
    );
    let f =
        std::fs::File::create(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    crossing_data::dataset_write::write_csv(&run, std::io::BufWriter::new(f))?;
    let total_s = t0.elapsed().as_secs_f64();
    crate::event(serde_json::json!({
        "event": "preprocessed",
        "out": a.out.display().to_string(),
        "rows": run.rows.len(),
        "bag_messages": c.messages,
        "samples": {"rsu": raw[0].len(), "wheelchair_camera": raw[1].len(), "drone_camera": raw[2].len(), "tracker": raw[3].len()},
        "frames": {"wheelchair": frames[0], "drone": frames[1]},
        "detected": {"wheelchair": detected[0], "drone": detected[1]},
        "refusals": c.converter.refusals.to_json(),
        "wrong_types": c.wrong_types.iter().map(|(t, (rec, exp, n))| (t.clone(), serde_json::json!({"recorded": rec, "expected": exp, "refused": n}))).collect::<serde_json::Map<_, _>>(),
        "bag_not_cdr": c.bag.not_cdr,
        "bag_out_of_order": c.bag.out_of_order,
        "origin_ns": origin,
        "bag_span_s": c.span_ns as f64 * 1e-9,
        "read_convert_s": read_s,
        "total_s": total_s,
        "speedup_vs_recording": if read_s > 0.0 { c.span_ns as f64 * 1e-9 / read_s } else { f64::INFINITY },
    }));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_go_by_their_recorded_type() {
        let cfg = Ros2Config {
            wheelchair_camera: "camera/image_color".into(),
            wheelchair_camera_compressed: "camera/image_color/compressed".into(),
            ..Ros2Config::default()
        };
        let routes = Routes::new(&cfg);
        let raw = "/rm_w/camera/image_color";
        let compressed = "/rm_w/camera/image_color/compressed";
        let range0 = "/rm_w/range_0";
        let to = |topic, ty| match routes.route(topic, ty) {
            Route::Topic(t) => Ok(t.to_owned()),
            Route::WrongType(e) => Err(e),
            Route::Unknown => Err("unknown"),
        };
        assert_eq!(to(range0, "sensor_msgs/msg/Range"), Ok(range0.to_owned()));
        assert_eq!(to(range0, "sensor_msgs/Range"), Ok(range0.to_owned()));
        assert_eq!(
            to(range0, "rm_msgs/msg/Range"),
            Err("sensor_msgs/msg/Range")
        );
        assert_eq!(
            to(range0, "sensor_msgs/msg/Image"),
            Err("sensor_msgs/msg/Range")
        );
        // A camera topic recorded as the other image type goes to that type's topic.
        assert_eq!(to(raw, "sensor_msgs/msg/Image"), Ok(raw.to_owned()));
        assert_eq!(
            to(raw, "sensor_msgs/msg/CompressedImage"),
            Ok(compressed.to_owned())
        );
        assert_eq!(to(compressed, "sensor_msgs/msg/Image"), Ok(raw.to_owned()));
        assert_eq!(
            to(raw, "sensor_msgs/msg/Range"),
            Err("sensor_msgs/msg/Image")
        );
        assert_eq!(to("/elsewhere", "sensor_msgs/msg/Range"), Err("unknown"));
        // Without a compressed topic configured, compressed images on the raw one are refused.
        let only_raw = Ros2Config {
            wheelchair_camera_compressed: String::new(),
            ..cfg
        };
        let routes = Routes::new(&only_raw);
        assert!(matches!(
            routes.route(raw, "sensor_msgs/msg/CompressedImage"),
            Route::WrongType("sensor_msgs/msg/Image")
        ));
    }

    #[test]
    fn merge_smooth_and_rates() {
        // Two samples 5 ms apart merge; speeds are clipped to [0, 3.5] m/s
        // (the robots' top speed; 0 for a receding car).
        let raw = [
            (0, 3.0),
            (5_000_000, 2.0),
            (100_000_000, 2.0),
            (200_000_000, 2.5),
        ];
        let s = kinematics_series(&raw, 1, true);
        assert_eq!(s.len(), 3);
        assert_eq!(s[0].1.distance.0, 2.5);
        // 0.5 m in 100 ms is 5 m/s, above the top speed.
        assert_eq!(s[1].1.speed.0, MAX_SPEED);
        assert_eq!(s[2].1.speed.0, 0.0);
        let smooth = kinematics_series(&raw, 2, false);
        assert!((smooth[1].1.distance.0 - 2.25).abs() < 1e-12);
    }

    #[test]
    fn the_table_carries_values_forward_on_ticks() {
        let k = |d| Kinematics {
            distance: Meters(d),
            speed: MetersPerSecond(0.0),
            acceleration: MetersPerSecond2(0.0),
        };
        let rsu = [(10_000_000, k(2.0)), (31_000_000, k(1.0))];
        let run = table([&rsu, &[], &[], &[]], "t.csv".into());
        assert_eq!(run.rows.len(), 4); // ticks 1..=4 (31 ms rounds up to 40 ms)
        assert!(run.rows[0].sources[Source::Range].flag);
        assert!(!run.rows[1].sources[Source::Range].flag);
        assert_eq!(run.rows[2].sources[Source::Range].state, Some(k(2.0)));
        assert_eq!(run.rows[3].sources[Source::Range].state, Some(k(1.0)));
        assert!(run.rows[3].tracker.state.is_none());
    }
}
