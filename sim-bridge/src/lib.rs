//! sim-bridge's library part: the network-fault laboratory's machinery
//! (namespaces, faults, feeds, one run, the analysis of the bounds and the
//! reports), so that the analysis can be unit-tested on hand-made
//! recordings. The `sim-bridge faultlab` command (src/faultlab/mod.rs, in
//! the binary) only parses options and drives it.

/// The fault laboratory (the command is `sim-bridge faultlab`).
pub mod faultlab {
    pub mod analysis;
    pub mod faults;
    pub mod feed;
    pub mod lab;
    pub mod report;
    pub mod run;
}
