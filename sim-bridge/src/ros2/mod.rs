//! ROS 2: the RoboMaster robots' topics as this project's inputs and the
//! decisions back out. [`inputs`] converts ROS 2 messages without any
//! network (the one converter), [`bridge`] runs it live against the robots,
//! [`bag`] reads rosbag2 recordings and preprocesses them into the dataset
//! table, and [`to_mcap`] writes a wheelchair recording as MCAP for
//! Foxglove.

pub mod bag;
pub mod bridge;
pub mod inputs;
pub mod to_mcap;
