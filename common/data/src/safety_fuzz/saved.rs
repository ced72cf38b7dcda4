//! Saving: [`save`] writes a shrunk case as a regression case,
//! [`regressions`] and [`saved_cases`] read a folder of them back.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::faults::FaultSpec;
use crate::hazard_scripts::{Script, ScriptKey};

/// A saved case: the [`Script`] and a description of its fault.
#[derive(Debug, Clone, Serialize)]
struct Saved {
    #[serde(flatten)]
    script: Script,
    fault: FaultSpec,
}

/// A saved case as read back: the [`Script`] and its faulty key (the
/// fault's parameters are a description only: JSON stores a NaN as null).
#[derive(Debug, Clone, PartialEq)]
pub struct SavedCase {
    /// The script.
    pub script: Script,
    /// The faulty source (`fault.key`).
    pub faulty: ScriptKey,
}

/// The faulty key of a saved case's JSON.
#[derive(Deserialize)]
struct SavedKey {
    fault: FaultKey,
}

#[derive(Deserialize)]
struct FaultKey {
    key: ScriptKey,
}

/// Writes `NAME.json` (the script and its fault) and `NAME.events.json`
/// (the bare list `sim-bridge inject` reads) into `dir`; returns the first path.
pub fn save(script: &Script, fault: &FaultSpec, dir: &Path) -> std::io::Result<PathBuf> {
    std::fs::create_dir_all(dir)?;
    let path = dir.join(format!("{}.json", script.name));
    let saved = Saved {
        script: script.clone(),
        fault: *fault,
    };
    let text = serde_json::to_string_pretty(&saved).map_err(std::io::Error::other)?;
    std::fs::write(&path, text + "\n")?;
    let events = serde_json::to_string(&script.events).map_err(std::io::Error::other)?;
    std::fs::write(
        dir.join(format!("{}.events.json", script.name)),
        events + "\n",
    )?;
    Ok(path)
}

/// Every saved case in `dir` (`*.json` but not `*.events.json`), by file name.
pub fn regressions(dir: &Path) -> std::io::Result<Vec<Script>> {
    Ok(saved_cases(dir)?.into_iter().map(|s| s.script).collect())
}

/// Every saved case in `dir` with its faulty key (`*.json` but not
/// `*.events.json`), by file name.
pub fn saved_cases(dir: &Path) -> std::io::Result<Vec<SavedCase>> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            let n = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
            n.ends_with(".json") && !n.ends_with(".events.json")
        })
        .collect();
    paths.sort();
    paths
        .iter()
        .map(|p| {
            let text = std::fs::read_to_string(p)?;
            let bad = |e: serde_json::Error| {
                std::io::Error::new(
                    std::io::ErrorKind::InvalidData,
                    format!("{}: {e}", p.display()),
                )
            };
            Ok(SavedCase {
                script: serde_json::from_str::<Script>(&text).map_err(bad)?,
                faulty: serde_json::from_str::<SavedKey>(&text)
                    .map_err(bad)?
                    .fault
                    .key,
            })
        })
        .collect()
}
