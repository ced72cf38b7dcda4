//! `sim-bridge to-mcap`: a wheelchair recording (its `inputs` and
//! `decisions` streams) as one MCAP file with the live view's channels and
//! schemas ([`crate::observe::view_channels`]), so a recording opens in the
//! same Foxglove layout as the live view: decisions on `/decision`, the
//! measurements the decider was given on `/estimate/<source>`, the truth on
//! `/truth`, clock offsets on `/clock/<source>`, liveliness changes and
//! refused payloads on `/log`; log times from the records' own clocks.
//!
//! A converter of finished recordings rather than a second live recorder:
//! the wheelchair's recorder stays the one source of truth.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{anyhow, Context, Result};
use crossing_core::policy::Decision;
use crossing_core::DangerParams;
use crossing_data::record::InputEvent;
use foxglove::messages::log::Level;
use serde_json::json;

use crate::observe::view_channels::{ClockView, ViewChannels};

/// `sim-bridge to-mcap` options.
#[derive(Debug, clap::Args)]
pub struct ToMcapArgs {
    /// The wheelchair's record directory (inputs.jsonl, decisions.jsonl, or their segment directories).
    pub dir: PathBuf,
    /// The MCAP file to write.
    #[arg(long)]
    pub out: PathBuf,
    /// The decision threshold shown beside the danger (the wheelchair's `g*`).
    #[arg(long, default_value_t = DangerParams::default().threshold)]
    pub danger_threshold: f64,
    /// Also draw the layout's plots (distance per source vs truth, danger
    /// vs threshold, verdict and mode) into this PNG.
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

/// One record of either stream, for ordering by time.
enum Item {
    Input(InputEvent),
    Decision(Decision),
}

fn read<T: serde::de::DeserializeOwned>(dir: &Path, stream: &str) -> Result<Vec<T>> {
    // A plain `X.jsonl`, or the agent's segment directory `X/`.
    let p = dir.join(format!("{stream}.jsonl"));
    if !p.exists() && !dir.join(stream).exists() {
        return Ok(Vec::new());
    }
    Ok(crossing_data::segments::read_recording::<T>(&p)
        .with_context(|| format!("reading {}", p.display()))?
        .events)
}

/// Logs one input event on its channel; returns the topic it went to.
fn input(ch: &mut ViewChannels, e: &InputEvent) -> Option<String> {
    match e {
        InputEvent::Measurement { m, .. } => {
            ch.measurement(m);
            Some(format!("/estimate/{}", m.source.name()))
        }
        InputEvent::Truth { truth, .. } => {
            ch.truth(truth);
            Some("/truth".into())
        }
        InputEvent::ClockOffset {
            now_ns,
            source,
            estimate,
            step,
        } => {
            let view = ClockView {
                state: None,
                offset_ns: estimate.map(|e| e.offset.0),
                uncertainty_ns: estimate.map(|e| e.uncertainty().0),
                step: *step,
            };
            ch.clock(source.name(), *now_ns, view);
            Some(format!("/clock/{}", source.name()))
        }
        InputEvent::Liveliness {
            now_ns,
            source,
            alive,
        } => {
            let what = if *alive { "up" } else { "gone" };
            ch.log(
                *now_ns,
                Level::Info,
                "wheelchair",
                format!("{} liveliness {what}", source.name()),
            );
            Some("/log".into())
        }
        InputEvent::Refused {
            now_ns,
            key,
            reason,
            bytes,
        } => {
            let text = format!("refused {bytes} bytes on {key}: {reason}");
            ch.log(*now_ns, Level::Warning, "wheelchair", text);
            Some("/log".into())
        }
        InputEvent::Clock { .. } => None,
    }
}

/// The two streams of a recording.
struct Streams {
    inputs: Vec<InputEvent>,
    decisions: Vec<Decision>,
}

fn read_streams(dir: &Path) -> Result<Streams> {
    let inputs: Vec<InputEvent> = read(dir, "inputs")?;
    let decisions: Vec<Decision> = read(dir, "decisions")?;
    if inputs.is_empty() && decisions.is_empty() {
        return Err(anyhow!(
            "{}: no inputs or decisions recording",
            dir.display()
        ));
    }
    Ok(Streams { inputs, decisions })
}

/// Draws the layout's plots of the recording into `png`.
fn plot(s: &Streams, png: &Path, threshold: f64) -> Result<()> {
    let mut measurements = Vec::new();
    let mut truth = Vec::new();
    for e in &s.inputs {
        match e {
            InputEvent::Measurement { m, .. } => measurements.push(*m),
            InputEvent::Truth { truth: t, .. } => truth.push((t.time_ns, t.distance)),
            _ => {}
        }
    }
    crate::observe::view_plot::write(
        png,
        &crate::observe::view_plot::PlotData {
            decisions: &s.decisions,
            measurements: &measurements,
            truth: &truth,
            threshold,
        },
    )
}

/// Writes the recording in `dir` to `out`; returns the messages per topic.
pub fn convert(dir: &Path, out: &Path, threshold: f64) -> Result<BTreeMap<String, usize>> {
    write_mcap(read_streams(dir)?, out, threshold)
}

fn write_mcap(s: Streams, out: &Path, threshold: f64) -> Result<BTreeMap<String, usize>> {
    let Streams { inputs, decisions } = s;
    let mut all: Vec<(i64, Item)> = inputs
        .into_iter()
        .map(|e| (e.now_ns(), Item::Input(e)))
        .chain(decisions.into_iter().map(|d| (d.time.0, Item::Decision(d))))
        .collect();
    all.sort_by_key(|(t, _)| *t);
    let ctx = foxglove::Context::new();
    let writer = ctx
        .mcap_writer()
        .create_new_buffered_file(out)
        .map_err(|e| anyhow!("creating {}: {e}", out.display()))?;
    let mut ch = ViewChannels::new(&ctx, threshold)?;
    let mut counts: BTreeMap<String, usize> = BTreeMap::new();
    for (_, item) in &all {
        let topic = match item {
            Item::Decision(d) => {
                ch.decision(d, None);
                Some("/decision".to_string())
            }
            Item::Input(e) => input(&mut ch, e),
        };
        if let Some(t) = topic {
            *counts.entry(t).or_default() += 1;
        }
    }
    writer
        .close()
        .map_err(|e| anyhow!("writing {}: {e}", out.display()))?;
    Ok(counts)
}

/// Runs the command.
pub fn run(a: ToMcapArgs) -> Result<()> {
    let streams = read_streams(&a.dir)?;
    if let Some(png) = &a.plot {
        plot(&streams, png, a.danger_threshold)?;
    }
    let counts = write_mcap(streams, &a.out, a.danger_threshold)?;
    crate::event(
        json!({"event": "mcap_written", "out": a.out.display().to_string(), "topics": counts}),
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::Value;

    #[test]
    fn writes_the_view_channels_and_reads_back() {
        let d = std::env::temp_dir().join(format!("to-mcap-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        let dec = |tick: i64| {
            let d = Decision {
                tick: crossing_core::Tick(tick),
                time: crossing_core::TimeNs(tick * 10),
                danger: crossing_core::Danger::Unknown,
                verdict: crossing_core::Verdict::Wait,
                mode: crossing_core::policy::Mode::NoFreshSource,
                used: crossing_core::PerSource([None; 3]),
                revision: 0,
                valid_until: crossing_core::TimeNs(tick * 10 + 30),
                cause: Some(crossing_core::policy::WaitCause::NoFreshSource),
            };
            serde_json::to_string(&d).unwrap() + "\n"
        };
        let decision_lines = [dec(1), dec(2)].concat();
        std::fs::write(d.join("decisions.jsonl"), decision_lines).unwrap();
        std::fs::write(
            d.join("inputs.jsonl"),
            "{\"event\":\"refused\",\"now_ns\":15,\"key\":\"k\",\"reason\":\"truncated\",\"bytes\":3}\n",
        )
        .unwrap();
        let out = d.join("run.mcap");
        let c = convert(&d, &out, 1.0).unwrap();
        assert_eq!(c["/decision"], 2, "{c:?}");
        assert_eq!(c["/log"], 1, "{c:?}");
        let bytes = std::fs::read(&out).unwrap();
        let msgs: Vec<_> = mcap::MessageStream::new(&bytes)
            .unwrap()
            .map(|m| m.unwrap())
            .collect();
        assert_eq!(msgs.len(), 3);
        assert_eq!(msgs[1].channel.topic, "/log");
        assert_eq!(msgs[1].log_time, 15);
        let s = msgs[0].channel.schema.as_ref().unwrap();
        assert_eq!(s.encoding, "jsonschema");
        let schema: Value = serde_json::from_slice(&s.data).unwrap();
        assert_eq!(schema["title"], "crossing.Decision");
        let m: Value = serde_json::from_slice(&msgs[2].data).unwrap();
        assert_eq!(
            (m["tick"].as_i64(), m["verdict"].as_str()),
            (Some(2), Some("WAIT"))
        );
        let _ = std::fs::remove_dir_all(&d);
    }
}
