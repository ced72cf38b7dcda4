//! `sim-bridge`: feeds the agents with recorded or simulated sensor data
//! over the same Zenoh keys real sensor drivers use, bridges ROS 2, runs
//! the laboratories, and records and scores what the wheelchair decides.
//! This file only parses the command line and dispatches to the library.

use clap::{Parser, Subcommand};
use sim_bridge::feed::{frames, hostile, inject, render, replay, simulate};
use sim_bridge::lab::{
    calibrate, faultlab, filtered_fusion, frame_latency, fuzz_safety, latency, safety,
};
use sim_bridge::observe::{record, router, status, view};
use sim_bridge::ros2::{bag, bridge, to_mcap};

#[derive(Parser)]
#[command(
    version,
    about = "Recorded and simulated sensor data for the road-crossing agents"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Publish a recorded run's sensor streams at their original timing (a dataset CSV or a rosbag2 recording).
    Replay(replay::ReplayArgs),
    /// Record the wheelchair's decisions (and the truth) and score them at the end.
    Record(record::RecordArgs),
    /// Score a decisions recording against truth.
    Score(record::ScoreArgs),
    /// Publish a battery of malformed and hostile inputs on the agents' keys.
    Hostile(hostile::HostileArgs),
    /// Measure decision latency (drone publication -> wheelchair decision) against bare Zenoh.
    Latency(latency::LatencyArgs),
    /// Measure frame-to-decision latency (camera capture -> wheelchair decision) on both camera paths.
    FrameLatency(frame_latency::FrameLatencyArgs),
    /// Simulate a scenario with ground truth: publish it live and/or write it as a table.
    Simulate(simulate::Args),
    /// Render camera frames of a run or scenario: publish them on Zenoh or write an MP4.
    Render(render::Args),
    /// Publish a video, an image directory or a camera device as JPEG frames on a robot's frame key.
    Frames(frames::FramesArgs),
    /// Fit a camera's focal length: from box-width/distance pairs, or from frames and their true distances.
    Calibrate(calibrate::CalibrateArgs),
    /// Detection rate and distance error of the marker detector under each filter and level.
    Robustness(render::RobustnessArgs),
    /// RMSE and unsafe CROSS of distance and tracking fusion with the cameras re-measured under each filter.
    FilteredFusion(filtered_fusion::FilteredFusionArgs),
    /// An agent's status for a person (`--json` for scripts, `--watch` to refresh): its counters, the last decision, the clocks.
    Status(status::StatusArgs),
    /// The live view for Foxglove: a WebSocket server (and `--record` MCAP) fed by a read-only Zenoh session.
    View(view::ViewArgs),
    /// A Zenoh router for the operator station: observers join it as clients; it connects to the wheelchair as a peer.
    Router(router::RouterArgs),
    /// Network-fault laboratory: agents in network namespaces, faults, report.
    Faultlab(faultlab::Args),
    /// ROS 2 bridge: the RoboMaster robots' topics in, the decisions out (rmw_zenoh or ros2dds layout).
    Ros2(bridge::Ros2Args),
    /// Turn a rosbag2 recording (MCAP or sqlite3) into the synchronised table (dataset CSV).
    Preprocess(bag::PreprocessArgs),
    /// Write a wheelchair recording (inputs, decisions) as MCAP with the live view's channels.
    ToMcap(to_mcap::ToMcapArgs),
    /// Publish a hand-made script of sensor messages (the hazard tests' publisher).
    Inject(inject::InjectArgs),
    /// The live policy's safety per case: recorded run, scenes x seeds, hazard scripts.
    Safety(safety::SafetyArgs),
    /// Search for single faults that make the live policy cross unsafely: generated fault scripts judged against the truth.
    FuzzSafety(fuzz_safety::FuzzSafetyArgs),
    /// (used by `latency`) publish timestamped probes for the bare-Zenoh floor.
    #[command(hide = true)]
    ProbePub(latency::ProbePubArgs),
}

fn main() -> anyhow::Result<()> {
    crossing_net::session::init_logging();
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()?;
    match Cli::parse().command {
        Command::Replay(a) => rt.block_on(replay::run(a)),
        Command::Record(a) => rt.block_on(record::run(a)),
        Command::Score(a) => record::score_cmd(a),
        Command::Hostile(a) => rt.block_on(hostile::run(a)),
        Command::Latency(a) => rt.block_on(latency::run(a)),
        Command::FrameLatency(a) => rt.block_on(frame_latency::run(a)),
        Command::Simulate(a) => rt.block_on(simulate::run(a)),
        Command::Render(a) => rt.block_on(render::run(a)),
        Command::Frames(a) => rt.block_on(frames::run(a)),
        Command::Calibrate(a) => calibrate::calibrate_command(&a),
        Command::Robustness(a) => render::robustness(a),
        Command::FilteredFusion(a) => filtered_fusion::run(a),
        Command::Status(a) => rt.block_on(status::run(a)),
        Command::View(a) => rt.block_on(view::run(a)),
        Command::Router(a) => rt.block_on(router::run(a)),
        Command::Faultlab(a) => rt.block_on(faultlab::run(a)),
        Command::Ros2(a) => rt.block_on(bridge::run(a)),
        Command::Preprocess(a) => bag::preprocess(a),
        Command::ToMcap(a) => to_mcap::run(a),
        Command::Inject(a) => rt.block_on(inject::run(a)),
        Command::Safety(a) => safety::run(a),
        Command::FuzzSafety(a) => fuzz_safety::run_fuzz(a),
        Command::ProbePub(a) => rt.block_on(latency::probe_pub(a)),
    }
}
