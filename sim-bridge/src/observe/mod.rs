//! Observing the agents: recording the wheelchair's decisions and scoring
//! them against the truth ([`record`]), asking an agent for its status
//! counters ([`status`]), and a Zenoh router through which observers join
//! without touching the decision path ([`router`]).

pub mod record;
pub mod router;
pub mod status;
