//! Driving the fault laboratory from the integration tests.
//!
//! The harness itself — namespaces, veth pairs, nftables/tc faults, the
//! agents inside, the analysis and the report — lives in ONE place,
//! `sim-bridge faultlab` (sim-bridge/src/faultlab/). This module only
//! checks that network namespaces can be created here, runs that command
//! (bounded) and returns its JSON report, and cleans up and lists the
//! laboratory's namespaces. It is not a second harness.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use anyhow::{bail, Context, Result};

use crate::{bin, Proc};

/// Name prefix of every namespace the laboratory creates (`cfl-<pid>-...`).
pub const NS_PREFIX: &str = "cfl-";

/// Whether this process can create a network namespace (tries one, deletes it).
pub fn namespaces_available() -> Result<(), String> {
    let name = format!("{NS_PREFIX}{}-probe", std::process::id());
    let out = Command::new("ip")
        .args(["netns", "add", &name])
        .stdin(Stdio::null())
        .output()
        .map_err(|e| format!("cannot run `ip`: {e}"))?;
    if !out.status.success() {
        return Err(String::from_utf8_lossy(&out.stderr).trim().to_owned());
    }
    let _ = Command::new("ip").args(["netns", "del", &name]).status();
    for tool in [["nft", "--version"], ["tc", "-V"]] {
        let ok = Command::new(tool[0])
            .arg(tool[1])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .status()
            .is_ok_and(|s| s.success());
        if !ok {
            return Err(format!("`{}` is not available", tool[0]));
        }
    }
    Ok(())
}

/// `true` when the laboratory can run. Without the capability: in CI (env
/// `CI` set) a panic with a clear message; elsewhere a loud skip notice and
/// `false`.
pub fn require_namespaces() -> bool {
    match namespaces_available() {
        Ok(()) => true,
        Err(why) => {
            let msg = format!(
                "the fault laboratory needs to create network namespaces (root / \
                 CAP_NET_ADMIN, with `ip`, `nft` and `tc`): {why}"
            );
            if std::env::var_os("CI").is_some() {
                panic!("{msg}; this is required in CI");
            }
            eprintln!("\n!!!!!!!! SKIPPING: {msg} !!!!!!!!\n");
            crossing_data::dataset::report_skip(&msg);
            false
        }
    }
}

/// The laboratory's namespaces currently present.
pub fn lab_namespaces() -> Vec<String> {
    let out = Command::new("ip")
        .args(["netns", "list"])
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).into_owned())
        .unwrap_or_default();
    out.lines()
        .filter_map(|l| l.split_whitespace().next())
        .filter(|n| n.starts_with(NS_PREFIX))
        .map(str::to_owned)
        .collect()
}

/// `sim-bridge faultlab --cleanup`: deletes namespaces left by a faultlab
/// process that is gone (and kills what runs inside them).
pub fn cleanup_stale() -> Result<()> {
    let st = Command::new(bin("sim-bridge"))
        .args(["faultlab", "--cleanup"])
        .status()
        .context("running sim-bridge faultlab --cleanup")?;
    anyhow::ensure!(st.success(), "sim-bridge faultlab --cleanup failed: {st}");
    Ok(())
}

/// Runs `sim-bridge faultlab --json --out DIR extra...` within `timeout`
/// and returns its report and how long it took. On timeout it is asked to
/// stop (SIGTERM: it cleans up), then stale namespaces are removed anyway.
pub fn run_faultlab(
    out: &Path,
    extra: &[&str],
    timeout: Duration,
) -> Result<(serde_json::Value, Duration)> {
    let mut args = vec![
        "faultlab".to_string(),
        "--json".into(),
        "--out".into(),
        out.display().to_string(),
    ];
    args.extend(extra.iter().map(|s| s.to_string()));
    let t0 = Instant::now();
    let mut p = Proc::start("faultlab", &bin("sim-bridge"), &args, out)?;
    let report = p.wait_json("faultlab_report", timeout);
    let report = match report {
        Ok(r) => r,
        Err(e) => {
            let _ = p.stop(Duration::from_secs(25));
            let _ = cleanup_stale();
            let log = std::fs::read_to_string(&p.log).unwrap_or_default();
            let tail: String = log
                .lines()
                .rev()
                .take(30)
                .collect::<Vec<_>>()
                .into_iter()
                .rev()
                .collect::<Vec<_>>()
                .join("\n");
            bail!("{e:#}; faultlab log tail:\n{tail}");
        }
    };
    let st = p.wait_exit(Duration::from_secs(30))?;
    anyhow::ensure!(st.success(), "sim-bridge faultlab exited with {st}");
    Ok((report, t0.elapsed()))
}
