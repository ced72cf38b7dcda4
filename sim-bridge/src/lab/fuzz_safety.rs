//! `sim-bridge fuzz-safety`: the single-fault safety fuzzer
//! ([`crossing_data::safety_fuzz`]) for N scripts or T seconds. Prints
//! scripts per second, the scripts and unsafe CROSS per fault class with
//! their attribution (docs/safety.md, "The single-fault fuzzer"), and
//! exits with an error when a fault overrode the honest sources.

use std::path::PathBuf;

use anyhow::{bail, Result};
use crossing_data::safety_fuzz::{run, Attribution, FuzzConfig};
use indicatif::{ProgressBar, ProgressStyle};

/// `sim-bridge fuzz-safety` options.
#[derive(Debug, clap::Args)]
pub struct FuzzSafetyArgs {
    /// Stop after this many scripts.
    #[arg(long, default_value_t = 100_000)]
    pub scripts: u64,
    /// Stop after this many seconds instead (wall time; overrides --scripts).
    #[arg(long)]
    pub seconds: Option<f64>,
    /// Seed: script `i` is generated from stream `i` of it.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Worker threads (default: every core).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Save each shrunk overriding case here (NAME.json, NAME.events.json
    /// for `sim-bridge inject --drone-token`).
    #[arg(long)]
    pub save: Option<PathBuf>,
}

/// Runs the fuzzer and prints its table.
pub fn run_fuzz(a: FuzzSafetyArgs) -> Result<()> {
    if let Some(s) = a.seconds {
        if !(s.is_finite() && s > 0.0) {
            bail!("--seconds must be a positive number, not {s}");
        }
    }
    let cfg = FuzzConfig {
        scripts: if a.seconds.is_some() {
            None
        } else {
            Some(a.scripts)
        },
        seconds: a.seconds,
        seed: a.seed,
        save_dir: a.save,
        threads: a.threads,
        ..FuzzConfig::default()
    };
    let bar = ProgressBar::new(cfg.scripts.unwrap_or(0));
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} scripts {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let stats = run(&cfg, |s| {
        bar.set_position(s.scripts);
        bar.set_message(format!(
            "{:.0}/s, {} unsafe",
            s.scripts_per_s,
            s.unsafe_scripts()
        ));
    });
    bar.finish_and_clear();
    println!("{}", stats.to_text());
    let overridden = stats.attributed(Attribution::Overridden);
    if overridden > 0 {
        bail!("{overridden} script(s) in which one fault overrode the honest sources");
    }
    Ok(())
}
