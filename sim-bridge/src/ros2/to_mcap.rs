//! `sim-bridge to-mcap`: a wheelchair recording (`inputs.jsonl`,
//! `decisions.jsonl`) as one MCAP file that Foxglove opens: JSON messages
//! with `jsonschema` schemas, one topic per kind of record
//! (`/wheelchair/decisions`, `/wheelchair/inputs/<event>`), log times from
//! the records' own clocks.
//!
//! A converter of finished recordings rather than a second live recorder:
//! the wheelchair's recorder stays the one source of truth.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{anyhow, Context, Result};
use serde_json::{json, Value};

/// `sim-bridge to-mcap` options.
#[derive(Debug, clap::Args)]
pub struct ToMcapArgs {
    /// The wheelchair's record directory (inputs.jsonl, decisions.jsonl).
    pub dir: PathBuf,
    /// The MCAP file to write.
    #[arg(long)]
    pub out: PathBuf,
}

/// A JSON schema describing `v` (types of its fields, recursively).
pub fn schema_of(v: &Value) -> Value {
    match v {
        Value::Null => json!({}),
        Value::Bool(_) => json!({"type": "boolean"}),
        Value::Number(n) if n.is_i64() || n.is_u64() => json!({"type": "integer"}),
        Value::Number(_) => json!({"type": "number"}),
        Value::String(_) => json!({"type": "string"}),
        Value::Array(a) => match a.first() {
            Some(x) => json!({"type": "array", "items": schema_of(x)}),
            None => json!({"type": "array"}),
        },
        Value::Object(o) => {
            let props: serde_json::Map<String, Value> =
                o.iter().map(|(k, x)| (k.clone(), schema_of(x))).collect();
            json!({"type": "object", "properties": props})
        }
    }
}

/// Merges two inferred schemas (a field seen once with a value, once null, ...).
fn merge(a: Value, b: &Value) -> Value {
    match (a, b) {
        (Value::Object(mut x), Value::Object(y)) => {
            if let (Some(Value::Object(px)), Some(Value::Object(py))) =
                (x.get("properties").cloned(), y.get("properties"))
            {
                let mut p = px;
                for (k, v) in py {
                    let m = match p.remove(k) {
                        Some(old) => merge(old, v),
                        None => v.clone(),
                    };
                    p.insert(k.clone(), m);
                }
                x.insert("properties".into(), Value::Object(p));
                Value::Object(x)
            } else if x.is_empty() {
                Value::Object(y.clone())
            } else {
                Value::Object(x)
            }
        }
        (a, _) => a,
    }
}

fn log_time(v: &Value, fallback: u64) -> u64 {
    for k in ["now_ns", "time_ns", "time"] {
        if let Some(t) = v.get(k).and_then(Value::as_i64) {
            return u64::try_from(t).unwrap_or(0);
        }
    }
    fallback
}

/// Writes the recording in `dir` to `out`; returns the messages per topic.
pub fn convert(dir: &Path, out: &Path) -> Result<BTreeMap<String, usize>> {
    let mut topics: BTreeMap<String, Vec<Value>> = BTreeMap::new();
    for (stream, base) in [
        ("decisions", "/wheelchair/decisions"),
        ("inputs", "/wheelchair/inputs"),
    ] {
        // A plain `X.jsonl`, or the agent's segment directory `X/`.
        let p = dir.join(format!("{stream}.jsonl"));
        if !p.exists() && !dir.join(stream).exists() {
            continue;
        }
        let events = crossing_data::segments::read_recording::<Value>(&p)
            .with_context(|| format!("reading {}", p.display()))?
            .events;
        for v in events {
            let topic = match (stream, v.get("event").and_then(Value::as_str)) {
                ("inputs", Some(e)) => format!("{base}/{e}"),
                _ => base.to_string(),
            };
            topics.entry(topic).or_default().push(v);
        }
    }
    if topics.is_empty() {
        return Err(anyhow!(
            "{}: no inputs or decisions recording",
            dir.display()
        ));
    }
    let f = std::io::BufWriter::new(
        std::fs::File::create(out).with_context(|| format!("creating {}", out.display()))?,
    );
    let err = |e: mcap::McapError| anyhow!("writing {}: {e}", out.display());
    let mut w = mcap::Writer::new(f).map_err(err)?;
    let mut counts = BTreeMap::new();
    // Messages of all topics in time order.
    let mut all: Vec<(u64, u16, u32, Vec<u8>)> = Vec::new();
    for (topic, msgs) in &topics {
        let schema = msgs
            .iter()
            .map(schema_of)
            .reduce(|a, b| merge(a, &b))
            .unwrap_or_else(|| json!({"type": "object"}));
        let name = format!("crossing{}", topic.replace('/', "."));
        let sid = w
            .add_schema(&name, "jsonschema", &serde_json::to_vec(&schema)?)
            .map_err(err)?;
        let cid = w
            .add_channel(sid, topic, "json", &BTreeMap::new())
            .map_err(err)?;
        for (i, m) in msgs.iter().enumerate() {
            all.push((log_time(m, i as u64), cid, i as u32, serde_json::to_vec(m)?));
        }
        counts.insert(topic.clone(), msgs.len());
    }
    all.sort_by_key(|m| m.0);
    for (t, cid, seq, data) in all {
        w.write_to_known_channel(
            &mcap::records::MessageHeader {
                channel_id: cid,
                sequence: seq,
                log_time: t,
                publish_time: t,
            },
            &data,
        )
        .map_err(err)?;
    }
    w.finish().map_err(err)?;
    Ok(counts)
}

/// Runs the command.
pub fn run(a: ToMcapArgs) -> Result<()> {
    let counts = convert(&a.dir, &a.out)?;
    crate::event(
        json!({"event": "mcap_written", "out": a.out.display().to_string(), "topics": counts}),
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_and_reads_back() {
        let d = std::env::temp_dir().join(format!("to-mcap-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(
            d.join("decisions.jsonl"),
            "{\"tick\":1,\"time\":10,\"danger\":null}\n{\"tick\":2,\"time\":20,\"danger\":0.5}\n",
        )
        .unwrap();
        std::fs::write(
            d.join("inputs.jsonl"),
            "{\"event\":\"clock\",\"now_ns\":15}\n",
        )
        .unwrap();
        let out = d.join("run.mcap");
        let c = convert(&d, &out).unwrap();
        assert_eq!(c["/wheelchair/decisions"], 2);
        let bytes = std::fs::read(&out).unwrap();
        let msgs: Vec<_> = mcap::MessageStream::new(&bytes)
            .unwrap()
            .map(|m| m.unwrap())
            .collect();
        assert_eq!(msgs.len(), 3);
        assert_eq!(msgs[1].channel.topic, "/wheelchair/inputs/clock");
        let s = msgs[0].channel.schema.as_ref().unwrap();
        assert_eq!(s.encoding, "jsonschema");
        let schema: Value = serde_json::from_slice(&s.data).unwrap();
        assert_eq!(schema["properties"]["danger"]["type"], "number");
        let _ = std::fs::remove_dir_all(&d);
    }
}
