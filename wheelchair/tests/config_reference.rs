//! The annotated settings file `deploy/wheelchair/wheelchair.toml` is the
//! reference of the wheelchair's configuration: it parses, with the agent's
//! own loader, to exactly the defaults, and it writes out every key the
//! defaults have, so no key can be added without being documented there.

use std::path::PathBuf;

use crossing_core::policy::PolicyConfig;
use crossing_data::segments::SegmentConfig;
use wheelchair::config::AgentConfig;

fn reference_file() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../deploy/wheelchair/wheelchair.toml")
}

/// The defaults as a TOML document, one table per section of
/// [`AgentConfig`]. The destructuring names every field: a new section
/// fails to compile here until it is added (and then documented).
fn defaults_as_toml() -> toml::Table {
    let AgentConfig { policy, record } = AgentConfig::default();
    let mut t = toml::Table::new();
    t.insert(
        "policy".into(),
        toml::Value::try_from(policy).expect("the policy defaults serialise"),
    );
    t.insert(
        "record".into(),
        toml::Value::try_from(record).expect("the record defaults serialise"),
    );
    t
}

/// Every dotted key path of `v` (tables walked, other values are leaves).
fn key_paths(prefix: &str, v: &toml::Value, out: &mut Vec<String>) {
    if let toml::Value::Table(t) = v {
        for (k, sub) in t {
            let path = if prefix.is_empty() {
                k.clone()
            } else {
                format!("{prefix}.{k}")
            };
            out.push(path.clone());
            key_paths(&path, sub, out);
        }
    }
}

#[test]
fn reference_file_parses_to_exactly_the_defaults() {
    let cfg = AgentConfig::load(Some(&reference_file())).expect("the reference file loads");
    let AgentConfig { policy, record } = &cfg;
    assert_eq!(*policy, PolicyConfig::default());
    assert_eq!(*record, SegmentConfig::default());
    cfg.check_live()
        .expect("the reference settings may decide live");
}

#[test]
fn reference_file_writes_out_every_default_key() {
    let text = std::fs::read_to_string(reference_file()).unwrap();
    let file: toml::Table = toml::from_str(&text).unwrap();
    let file = toml::Value::Table(file);
    let mut expected = Vec::new();
    key_paths("", &toml::Value::Table(defaults_as_toml()), &mut expected);
    assert!(expected.len() > 60, "walked only {} keys", expected.len());
    let missing: Vec<&String> = expected
        .iter()
        .filter(|path| path.split('.').try_fold(&file, |v, k| v.get(k)).is_none())
        .collect();
    assert!(
        missing.is_empty(),
        "keys of the defaults missing from {}: {missing:?}",
        reference_file().display()
    );
    let mut written = Vec::new();
    key_paths("", &file, &mut written);
    let unknown: Vec<&String> = written.iter().filter(|p| !expected.contains(p)).collect();
    assert!(
        unknown.is_empty(),
        "keys that are not settings: {unknown:?}"
    );
}
