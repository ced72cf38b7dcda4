//! `sim-bridge calibrate`: a camera's least-squares focal length from
//! box-width/distance pairs, or from frames (a video or an image
//! directory) and their true distances, measured by the camera node's own
//! detector.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use crossing_vision::camera::{calibrate, CalibrationInput, CameraSettings, CameraSpec};

/// `calibrate` options.

#[derive(Debug, Clone, clap::Args)]
pub struct CalibrateArgs {
    /// CSV of `box_width_px,distance_m` pairs (header line first).
    #[arg(
        value_name = "PAIRS_CSV",
        required_unless_present = "frames",
        conflicts_with = "frames"
    )]
    pub pairs: Option<PathBuf>,
    /// Or measure the widths on frames: `video:PATH` or `images:DIR` (needs --truth).
    #[arg(long, value_name = "SPEC", requires = "truth")]
    pub frames: Option<CameraSpec>,
    /// `frame,distance_m` CSV: the true distance of each frame index.
    #[arg(long, value_name = "CSV")]
    pub truth: Option<PathBuf>,
    /// Width of the object's visible face (m).
    #[arg(long, default_value_t = crossing_vision::distance::ROBOMASTER_WIDTH_M)]
    pub object_width_m: f64,
    /// The camera node's settings file: its `[vision]` table chooses the
    /// detector (frames only; other tables are ignored).
    #[arg(short, long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Print the report as JSON instead of a sentence.
    #[arg(long)]
    pub json: bool,
}

/// Runs `calibrate` with `settings` (the camera's `[vision]` table) and prints the fit.
pub fn calibrate_command(a: &CalibrateArgs) -> Result<()> {
    let settings = load_settings(a.config.as_deref())?;
    let settings = &settings;
    let input = match (&a.pairs, &a.frames, &a.truth) {
        (Some(p), None, _) => CalibrationInput::Pairs(p.clone()),
        (None, Some(f), Some(t)) => CalibrationInput::Frames {
            camera: f.clone(),
            truth: t.clone(),
        },
        _ => bail!("give either a pairs CSV or --frames SPEC --truth CSV"),
    };
    let r = calibrate(&input, a.object_width_m, settings)?;
    if a.json {
        println!("{}", serde_json::to_string(&r)?);
    } else {
        println!("{}", r.line());
    }
    Ok(())
}

/// The `[vision]` table of a camera node's settings file (default: the
/// node's defaults).
fn load_settings(path: Option<&std::path::Path>) -> Result<CameraSettings> {
    #[derive(serde::Deserialize, Default)]
    #[serde(default)]
    struct Node {
        vision: CameraSettings,
    }
    let Some(p) = path else {
        return Ok(CameraSettings::default());
    };
    let text = std::fs::read_to_string(p)
        .with_context(|| format!("reading settings file {}", p.display()))?;
    let node: Node =
        toml::from_str(&text).with_context(|| format!("in settings file {}", p.display()))?;
    Ok(node.vision)
}
