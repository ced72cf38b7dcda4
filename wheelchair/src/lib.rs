//! The wheelchair agent's logic, without transport: [`agent_core`] turns
//! input events (decoded payloads, liveliness changes, clock readings) into
//! decisions through the decision core's `Decider`, for the live agent and
//! for the offline replay of its recordings alike; [`config`] is its
//! settings file; [`outbox`] keeps what the core produced in order until
//! it is published, outside the core's lock.
//!
//! The `wheelchair` binary wires this to Zenoh, the clock and the disk. It
//! links no OpenCV: the camera runs as its own process (`crossing-camera`)
//! and publishes estimates, so a hang in image decoding cannot stop a
//! decision.

#![warn(missing_docs)]

pub mod agent_core;
pub mod config;
pub mod outbox;
