//! Deployment files for one crossing: its own certificate authority and a
//! certificate per robot, sensor driver and operator station ([`certs`]),
//! and one Zenoh configuration per identity with mutual TLS, deny-by-default
//! access control and size limits ([`zenoh_files`], rules in [`acl`]).
//!
//! A separate crate (not a `sim-bridge` subcommand) because it is what an
//! installer runs on a trusted machine: it needs neither OpenCV nor the
//! simulator, and the CA key it handles should live nowhere near the robots'
//! software.

#![warn(missing_docs)]

pub mod acl;
pub mod certs;
pub mod zenoh_files;
