//! A wheelchair, a drone and a sim-bridge replay on loopback, as separate
//! processes with their own ports and key prefix, and readers for what the
//! wheelchair recorded.

use std::path::{Path, PathBuf};
use std::time::Duration;

use anyhow::Result;
use crossing_core::policy::Decision;
use crossing_core::Source;
use crossing_data::record::InputEvent;
use crossing_data::segments::read_recording;

use crate::{bin, free_port, temp_dir, Proc};

/// Loopback endpoints and prefix of one rig.
#[derive(Debug, Clone)]
pub struct Endpoints {
    /// The wheelchair listens here.
    pub wheelchair: String,
    /// The drone listens here.
    pub drone: String,
    /// sim-bridge listens here (so that a restarted drone finds it at once).
    pub feed: String,
    /// Key prefix, unique per rig.
    pub prefix: String,
}

impl Endpoints {
    /// Fresh ports and a unique prefix.
    pub fn new(label: &str) -> Self {
        Self::with_scheme(label, "tcp")
    }

    /// Fresh ports on `scheme` (`tcp`, `tls`, `quic`) and a unique prefix.
    pub fn with_scheme(label: &str, scheme: &str) -> Self {
        Endpoints {
            wheelchair: format!("{scheme}/127.0.0.1:{}", free_port()),
            drone: format!("{scheme}/127.0.0.1:{}", free_port()),
            feed: format!("{scheme}/127.0.0.1:{}", free_port()),
            prefix: format!("test-{label}-{}", std::process::id()),
        }
    }
}

/// How a rig's processes talk: the endpoint scheme and, per process, a
/// Zenoh configuration file (`--zenoh-config`), e.g. the mutual-TLS files
/// written by `crossing-deploy zenoh-config`.
#[derive(Debug, Clone, Default)]
pub struct RigNet {
    /// Endpoint scheme; `tcp` when `None`.
    pub scheme: Option<String>,
    /// A fixed key prefix (the generated access rules name one); unique per rig when `None`.
    pub prefix: Option<String>,
    /// The wheelchair's configuration file.
    pub wheelchair: Option<PathBuf>,
    /// The drone's.
    pub drone: Option<PathBuf>,
    /// sim-bridge replay's.
    pub feed: Option<PathBuf>,
}

fn config_arg(p: Option<&Path>) -> Vec<String> {
    match p {
        Some(p) => vec!["--zenoh-config".into(), p.display().to_string()],
        None => vec![],
    }
}

/// The running processes of one test.
pub struct Rig {
    /// Endpoints in use.
    pub ep: Endpoints,
    /// Working directory (logs, recordings).
    pub dir: PathBuf,
    /// The wheelchair process.
    pub wheelchair: Proc,
    /// The drone process.
    pub drone: Proc,
    /// Transport settings of its processes.
    pub net: RigNet,
    /// The host's clocks when the rig started.
    pub started: crate::HostClock,
}

impl Rig {
    /// Starts the wheelchair and the drone (the drone connects to the wheelchair).
    pub fn start(label: &str, wheelchair_extra: &[&str]) -> Result<Rig> {
        Self::start_net(label, wheelchair_extra, RigNet::default())
    }

    /// [`Rig::start`] with these transport settings.
    pub fn start_net(label: &str, wheelchair_extra: &[&str], net: RigNet) -> Result<Rig> {
        let mut ep = Endpoints::with_scheme(label, net.scheme.as_deref().unwrap_or("tcp"));
        if let Some(p) = &net.prefix {
            ep.prefix = p.clone();
        }
        let started = crate::HostClock::now();
        let dir = temp_dir(label);
        let mut wa = crate::strings(&[
            "run",
            "--listen",
            &ep.wheelchair,
            "--prefix",
            &ep.prefix,
            "--record",
        ]);
        wa.push(dir.join("wheelchair").display().to_string());
        wa.extend(crate::strings(wheelchair_extra));
        wa.extend(config_arg(net.wheelchair.as_deref()));
        let wheelchair = Proc::start("wheelchair", &bin("wheelchair"), &wa, &dir)?;
        let drone = Self::spawn_drone_with(&ep, &dir, "drone", net.drone.as_deref())?;
        Ok(Rig {
            ep,
            dir,
            wheelchair,
            drone,
            net,
            started,
        })
    }

    /// Starts a drone process (also used to restart one).
    pub fn spawn_drone(ep: &Endpoints, dir: &Path, name: &str) -> Result<Proc> {
        Self::spawn_drone_with(ep, dir, name, None)
    }

    /// `sim-bridge simulate --publish` of one simulator scene straight into
    /// the wheelchair and the drone (the robots' sensor keys), the first
    /// sample `lead_ms` after start.
    pub fn publish_scene(
        ep: &Endpoints,
        dir: &Path,
        scene: &str,
        seed: u64,
        lead_ms: u64,
    ) -> Result<Proc> {
        let args = crate::strings(&[
            "simulate",
            "--scenario",
            scene,
            "--seed",
            &seed.to_string(),
            "--publish",
            "--lead-ms",
            &lead_ms.to_string(),
            "--connect",
            &ep.wheelchair,
            "--connect",
            &ep.drone,
            "--prefix",
            &ep.prefix,
        ]);
        Proc::start("simulate", &bin("sim-bridge"), &args, dir)
    }

    /// Starts a drone process with an optional Zenoh configuration file.
    pub fn spawn_drone_with(
        ep: &Endpoints,
        dir: &Path,
        name: &str,
        zenoh_config: Option<&Path>,
    ) -> Result<Proc> {
        let mut da = crate::strings(&[
            "run",
            "--listen",
            &ep.drone,
            "--connect",
            &ep.wheelchair,
            "--connect",
            &ep.feed,
            "--prefix",
            &ep.prefix,
        ]);
        da.extend(config_arg(zenoh_config));
        Proc::start(name, &bin("drone"), &da, dir)
    }

    /// Starts `sim-bridge replay` of `csv`, connected to both agents.
    pub fn replay(&self, csv: &Path, extra: &[&str]) -> Result<Proc> {
        let mut a = vec!["replay".to_string(), csv.display().to_string()];
        a.extend(crate::strings(&[
            "--listen",
            &self.ep.feed,
            "--connect",
            &self.ep.wheelchair,
            "--connect",
            &self.ep.drone,
            "--prefix",
            &self.ep.prefix,
        ]));
        a.extend(crate::strings(extra));
        a.extend(config_arg(self.net.feed.as_deref()));
        Proc::start("sim-bridge", &bin("sim-bridge"), &a, &self.dir)
    }

    /// Starts `sim-bridge hostile` against `target` as `name`, with an
    /// optional Zenoh configuration file (its identity) and extra options;
    /// the caller waits for its JSON report.
    pub fn hostile_as(
        &self,
        name: &str,
        target: &str,
        epoch: u64,
        zenoh_config: Option<&Path>,
        extra: &[&str],
    ) -> Result<Proc> {
        let mut a = vec!["hostile".to_string()];
        a.extend(crate::strings(&[
            "--connect",
            &self.ep.wheelchair,
            "--connect",
            &self.ep.drone,
            "--prefix",
            &self.ep.prefix,
            "--target",
            target,
            "--epoch",
        ]));
        a.push(epoch.to_string());
        a.extend(config_arg(zenoh_config));
        a.extend(crate::strings(extra));
        Proc::start(name, &bin("sim-bridge"), &a, &self.dir)
    }

    /// Runs `sim-bridge hostile` against `target`, to completion (bounded).
    pub fn hostile(&self, target: &str, epoch: u64) -> Result<()> {
        let mut a = vec!["hostile".to_string()];
        a.extend(crate::strings(&[
            "--connect",
            &self.ep.wheelchair,
            "--connect",
            &self.ep.drone,
            "--prefix",
            &self.ep.prefix,
            "--target",
            target,
            "--lead-ms",
            "300",
            "--epoch",
        ]));
        a.push(epoch.to_string());
        let mut p = Proc::start(
            &format!("hostile-{target}"),
            &bin("sim-bridge"),
            &a,
            &self.dir,
        )?;
        let st = p.wait_exit(Duration::from_secs(15))?;
        anyhow::ensure!(st.success(), "sim-bridge hostile failed: {st}");
        Ok(())
    }

    /// The wheelchair's recording directory.
    pub fn record_dir(&self) -> PathBuf {
        self.dir.join("wheelchair")
    }

    /// Stops the wheelchair cleanly and reads its recordings.
    pub fn finish(&mut self) -> Result<Recording> {
        self.drone.stop(Duration::from_secs(10)).ok();
        self.wheelchair.stop(Duration::from_secs(10))?;
        let mut rec = Recording::read(&self.record_dir())?;
        rec.host_clock_step_ms = self.started.step_ms();
        Ok(rec)
    }
}

impl Drop for Rig {
    fn drop(&mut self) {
        self.drone.kill();
        self.wheelchair.kill();
        // Kept for inspection when the test failed.
        if !std::thread::panicking() {
            let _ = std::fs::remove_dir_all(&self.dir);
        }
    }
}

/// What the wheelchair recorded.
pub struct Recording {
    /// Its directory.
    pub dir: PathBuf,
    /// decisions/: the last decision of every tick.
    pub decisions: Vec<Decision>,
    /// inputs/.
    pub inputs: Vec<InputEvent>,
    /// status.json.
    pub status: serde_json::Value,
    /// How far the host's wall clock was stepped during the run (ms; 0 when
    /// read from a directory).
    pub host_clock_step_ms: i64,
}

impl Recording {
    /// Reads a recording directory.
    pub fn read(dir: &Path) -> Result<Recording> {
        Ok(Recording {
            dir: dir.to_owned(),
            decisions: read_recording(&dir.join("decisions"))?.events,
            inputs: read_recording(&dir.join("inputs"))?.events,
            status: serde_json::from_slice(&std::fs::read(dir.join("status.json"))?)?,
            host_clock_step_ms: 0,
        })
    }

    /// Accepted-or-not measurements of `source`, with their arrival times.
    pub fn measurements(&self, source: Source) -> Vec<(i64, crossing_core::policy::Measurement)> {
        self.inputs
            .iter()
            .filter_map(|e| match e {
                InputEvent::Measurement { now_ns, m } if m.source == source => Some((*now_ns, *m)),
                _ => None,
            })
            .collect()
    }

    /// Asserts that the recorded ticks are contiguous (a decision every tick).
    pub fn assert_every_tick(&self) {
        assert!(
            self.decisions.len() > 100,
            "only {} decisions",
            self.decisions.len()
        );
        for w in self.decisions.windows(2) {
            assert_eq!(
                w[1].tick.0,
                w[0].tick.0 + 1,
                "gap in decisions: {:?} -> {:?}",
                w[0].tick,
                w[1].tick
            );
        }
    }

    /// `wheelchair evaluate DIR/inputs --decisions DIR/decisions --format json`.
    pub fn offline(&self, config: Option<&Path>) -> serde_json::Value {
        let mut cmd = std::process::Command::new(bin("wheelchair"));
        cmd.arg("evaluate")
            .arg(self.dir.join("inputs"))
            .arg("--decisions")
            .arg(self.dir.join("decisions"))
            .args(["--format", "json"]);
        if let Some(c) = config {
            cmd.arg("--config").arg(c);
        }
        let out = cmd.output().expect("wheelchair evaluate runs");
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).expect("JSON report")
    }
}
