//! Observing the agents: recording the wheelchair's decisions and scoring
//! them against the truth ([`record`]), asking an agent for its status
//! ([`status`]), a Zenoh router through which observers join without
//! touching the decision path ([`router`]), and the Foxglove live view
//! ([`view`]) with the channels it shares with recordings
//! ([`view_channels`]) and its layout's plots as a PNG ([`view_plot`]).

pub mod record;
pub mod router;
pub mod status;
pub mod view;
pub mod view_channels;
pub mod view_plot;
