//! The wheelchair agent's settings file (TOML).
//!
//! ```toml
//! [policy]
//! fusion = "distance"          # distance | danger | voting
//! hold_wait_ticks = 10
//! [policy.danger]              # danger function and threshold
//! threshold = 1.0
//! min_distance = 0.5
//! [policy.deadlines]
//! drone_camera_ms = 100
//! [policy.degraded]
//! policy = "single"            # or "local"
//! source = "range"
//! [record]                     # bounded recordings (crossing_record::segments)
//! segment_bytes = 4194304      # rotate at 4 MiB ...
//! segment_seconds = 60         # ... or after a minute
//! retention_bytes = 1073741824 # per stream: oldest segments deleted beyond 1 GiB
//! compress = true              # zstd for closed segments
//! ```
//!
//! The camera's own settings (`[vision]`) belong to `crossing-camera`.

use std::path::Path;

use anyhow::{bail, Context, Result};
use crossing_core::policy::PolicyConfig;
use crossing_core::DangerVariant;
use crossing_record::segments::SegmentConfig;
use serde::Deserialize;

/// Everything the agent reads from its settings file.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AgentConfig {
    /// The decision policy.
    pub policy: PolicyConfig,
    /// How the input and decision recordings are cut, compressed and bounded.
    pub record: SegmentConfig,
}

impl AgentConfig {
    /// Reads and validates a settings file; `None` gives the defaults.
    pub fn load(path: Option<&Path>) -> Result<Self> {
        let cfg: AgentConfig = match path {
            None => AgentConfig::default(),
            Some(p) => {
                let text = std::fs::read_to_string(p)
                    .with_context(|| format!("reading settings file {}", p.display()))?;
                toml::from_str(&text)
                    .with_context(|| format!("in settings file {}", p.display()))?
            }
        };
        cfg.policy
            .validate()
            .context("refusing unsafe policy settings")?;
        cfg.record
            .validate()
            .map_err(anyhow::Error::msg)
            .context("refusing recording settings")?;
        Ok(cfg)
    }

    /// Refuses settings that must never decide for a person.
    pub fn check_live(&self) -> Result<()> {
        if self.policy.variant == DangerVariant::Published {
            bail!(
                "policy.variant = \"published\" calls a car closer than 0.4 m safe; \
                 it is for reproducing the paper offline only. Use \"guarded\" (the default)."
            );
        }
        Ok(())
    }
}
