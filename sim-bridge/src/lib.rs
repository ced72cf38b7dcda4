//! sim-bridge's library: every subcommand's options and code, grouped by
//! role, so that the binary (`main.rs`) only parses the command line and
//! dispatches, and the laboratories' analyses can be unit-tested on
//! hand-made recordings.

pub mod feed;
pub mod lab;
pub mod observe;
pub mod ros2;

/// Prints one JSON event line on stdout for a supervising process. A closed
/// stdout (nobody listening) is not an error.
pub fn event(v: serde_json::Value) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    let _ = writeln!(out, "{v}");
    let _ = out.flush();
}
