//! `sim-bridge simulate`: a seeded scenario of [`crossing_data::scenario`], written
//! as a table in the dataset's CSV layout and/or published live on the same
//! sensor keys as `sim-bridge replay`.
//!
//! It is for feeding the evaluator and the live agents with situations the
//! recorded run does not contain, reproducibly (same kind and seed, same
//! bytes). It is not a second publisher: live output converts the
//! scenario's table with [`crossing_data::replay_streams::streams`] and hands it to
//! [`crate::feed::replay::publish_streams`], exactly as a replay of the written
//! file would be published.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use crossing_data::scenario::{simulate, ScenarioConfig, ScenarioKind};
use crossing_net::session::NetArgs;

/// `sim-bridge simulate` options.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The situation: passing, braking, accelerating, stop_and_go, far_start or two_cars.
    #[arg(long)]
    pub scenario: ScenarioKind,
    /// Seed of the scenario's randomness (same seed, same output).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Override the scenario's duration (s).
    #[arg(long)]
    pub duration: Option<f64>,
    /// Write the simulated table here (dataset CSV layout).
    #[arg(long, value_name = "FILE.csv")]
    pub write: Option<PathBuf>,
    /// Publish the scenario live on the sensor keys (as `replay` does).
    #[arg(long)]
    pub publish: bool,
    #[command(flatten)]
    pub net: NetArgs,
    /// Playback speed when publishing (1 = real time).
    #[arg(long, default_value_t = 1.0)]
    pub speed: f64,
    /// Wait this long before the first published sample (ms).
    #[arg(long, default_value_t = 1000)]
    pub lead_ms: u64,
    /// Stop publishing after this many seconds of the scenario.
    #[arg(long)]
    pub stop_at: Option<f64>,
    /// The sensors report what they looked at when they saw no car (the
    /// RSU its background, the cameras clear observations): on by default
    /// on the empty road only.
    #[arg(long)]
    pub report_clear: bool,
}

/// Runs the command.
pub async fn run(a: Args) -> Result<()> {
    if a.write.is_none() && !a.publish {
        bail!("nothing to do: give --write FILE.csv and/or --publish");
    }
    let mut cfg = ScenarioConfig::new(a.scenario, a.seed);
    if let Some(d) = a.duration {
        if !(d.is_finite() && d > 0.0 && d <= 3600.0) {
            bail!("--duration must be in (0, 3600] s, not {d}");
        }
        cfg.duration_s = d;
    }
    cfg.sensors.report_clear |= a.report_clear;
    let sc = simulate(&cfg);
    if let Some(path) = &a.write {
        let f =
            std::fs::File::create(path).with_context(|| format!("creating {}", path.display()))?;
        let mut w = std::io::BufWriter::new(f);
        crossing_data::dataset_write::write_csv(&sc.run, &mut w)
            .with_context(|| format!("writing {}", path.display()))?;
        std::io::Write::flush(&mut w).with_context(|| format!("writing {}", path.display()))?;
        tracing::info!(rows = sc.run.rows.len(), file = %path.display(), label = %cfg.label(), "scenario written");
    }
    if a.publish {
        let samples = sc.streams();
        tracing::info!(samples = samples.len(), label = %cfg.label(), "publishing scenario");
        crate::feed::replay::publish_streams(&a.net, &samples, a.speed, a.lead_ms, a.stop_at)
            .await?;
    }
    Ok(())
}
