//! The laboratories: experiments that run the agents' code or binaries
//! under controlled conditions and report figures. [`faultlab`] injects
//! network faults between the agents in network namespaces, [`latency`]
//! measures decision latency against bare Zenoh (with [`veto_latency`], how
//! soon a dangerous sample turns CROSS into WAIT), [`frame_latency`]
//! the latency from a camera frame's capture to the decision, [`safety`] scores the live
//! policy's safety per case, [`fuzz_safety`] searches for single faults
//! that make it cross unsafely, and [`filtered_fusion`] re-measures the
//! cameras through environmental filters and scores the fusions;
//! [`calibrate`] fits a camera's focal length.

pub mod calibrate;
pub mod faultlab;
pub mod filtered_fusion;
pub mod frame_latency;
pub mod fuzz_safety;
pub mod latency;
pub mod safety;
pub mod veto_latency;
