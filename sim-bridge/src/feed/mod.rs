//! Feeding the agents: sensor data published on the keys real sensor
//! drivers use. A recorded run or a rosbag2 recording at its original
//! timing ([`replay`]), a seeded simulator scenario ([`simulate`]),
//! rendered camera frames and the detector's robustness under filters
//! ([`render`]), a video, image directory or camera device as frames
//! ([`frames`]), a hand-made script of messages for the hazard tests
//! ([`inject`]), and malformed or hostile payloads ([`hostile`]). All live
//! feeds of samples go through [`replay::publish_streams`], so a simulated
//! run is published exactly as its written table would be replayed.

pub mod frames;
pub mod hostile;
pub mod inject;
pub mod render;
pub mod replay;
pub mod simulate;
