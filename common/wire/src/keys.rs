//! Zenoh key expressions, all under one configurable prefix.
//!
//! The table in the README lists who publishes and who subscribes each key.

/// The default prefix: one crossing site.
pub const DEFAULT_PREFIX: &str = "crossing";

/// Key expressions of one deployment.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Keys {
    prefix: String,
}

impl Keys {
    /// Keys under `prefix` (trailing slashes are ignored).
    pub fn new(prefix: &str) -> Self {
        Keys {
            prefix: prefix.trim_end_matches('/').to_owned(),
        }
    }
    fn k(&self, rest: &str) -> String {
        format!("{}/{}", self.prefix, rest)
    }
    /// RSU driver -> wheelchair: [`crate::wire::RsuReading`] (four raw ranges).
    pub fn rsu_ranges(&self) -> String {
        self.k("wheelchair/rsu/ranges")
    }
    /// RSU driver or replay -> wheelchair: [`crate::wire::DistanceEstimate`].
    pub fn rsu_estimate(&self) -> String {
        self.k("wheelchair/rsu/estimate")
    }
    /// Wheelchair camera pipeline or replay -> wheelchair: `DistanceEstimate`.
    pub fn wheelchair_camera_estimate(&self) -> String {
        self.k("wheelchair/camera/estimate")
    }
    /// Camera driver or sim-bridge -> wheelchair: [`crate::wire::FrameMsg`].
    pub fn wheelchair_camera_frame(&self) -> String {
        self.k("wheelchair/camera/frame")
    }
    /// Wheelchair camera node -> observers: [`crate::wire::PreviewMsg`]
    /// at the node's preview rate.
    pub fn wheelchair_camera_preview(&self) -> String {
        self.k("wheelchair/camera/preview")
    }
    /// Drone camera node -> observers: `PreviewMsg`.
    pub fn drone_camera_preview(&self) -> String {
        self.k("drone/camera/preview")
    }
    /// Camera driver or replay -> drone: `DistanceEstimate` (camera-derived distances).
    pub fn drone_camera_input(&self) -> String {
        self.k("drone/camera/estimate")
    }
    /// Camera driver or sim-bridge -> drone: `FrameMsg`.
    pub fn drone_camera_frame(&self) -> String {
        self.k("drone/camera/frame")
    }
    /// Drone -> wheelchair: `DistanceEstimate` with speed and acceleration.
    pub fn drone_estimate(&self) -> String {
        self.k("drone/estimate")
    }
    /// Wheelchair -> drone (a queryable on the drone): clock-offset
    /// exchanges, [`crate::wire::ClockQuery`] in, [`crate::wire::ClockReply`] out.
    pub fn drone_clock(&self) -> String {
        self.k("drone/clock")
    }
    /// The drone's liveliness token.
    pub fn drone_alive(&self) -> String {
        self.k("drone/alive")
    }
    /// The wheelchair's liveliness token.
    pub fn wheelchair_alive(&self) -> String {
        self.k("wheelchair/alive")
    }
    /// Wheelchair -> anyone: [`crate::wire::DecisionMsg`], every tick.
    pub fn decision(&self) -> String {
        self.k("wheelchair/decision")
    }
    /// Wheelchair -> observers: [`crate::wire::BeliefMsg`], 10 Hz and at
    /// every change of verdict while someone subscribes.
    pub fn belief(&self) -> String {
        self.k("wheelchair/belief")
    }
    /// Tracker or simulator -> recorders: [`crate::wire::TruthSample`].
    pub fn truth(&self) -> String {
        self.k("truth/tracker")
    }
    /// Agents' status (JSON), as a queryable.
    pub fn status(&self, agent: &str) -> String {
        self.k(&format!("{agent}/status"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_live_under_the_prefix() {
        let k = Keys::new("site7/");
        assert_eq!(k.drone_estimate(), "site7/drone/estimate");
        assert_eq!(k.decision(), "site7/wheelchair/decision");
        assert_eq!(k.drone_clock(), "site7/drone/clock");
    }
}
