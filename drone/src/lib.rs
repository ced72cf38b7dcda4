//! The drone agent's logic, without transport: [`agent_core`] turns the
//! drone camera's distance estimates into estimates with approach speed and
//! acceleration for the wheelchair, live and when replaying a recording.
//!
//! The `drone` binary wires it to Zenoh; the camera pipeline runs as its
//! own process (`crossing-camera --robot drone`).

#![warn(missing_docs)]

pub mod agent_core;
