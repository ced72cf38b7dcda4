//! The three onboard sources and small fixed-size maps over them.
//!
//! Every per-source array in the system is indexed by [`Source`], so that
//! "the RSU's value" can never be confused with "slot 0".

use serde::{Deserialize, Serialize};

/// A sensor that sees the car and feeds the fusion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Source {
    /// The wheelchair's range sensor unit: minimum of its four infrared ranges.
    Range,
    /// The wheelchair's own camera.
    WheelchairCamera,
    /// The drone's camera (reaches the wheelchair over the radio link).
    DroneCamera,
}

impl Source {
    /// All sources, in table order.
    pub const ALL: [Source; 3] = [Source::Range, Source::WheelchairCamera, Source::DroneCamera];

    /// Position in per-source arrays.
    pub const fn index(self) -> usize {
        match self {
            Source::Range => 0,
            Source::WheelchairCamera => 1,
            Source::DroneCamera => 2,
        }
    }

    /// Stable name used in tables, JSON and configuration.
    pub const fn name(self) -> &'static str {
        match self {
            Source::Range => "range",
            Source::WheelchairCamera => "wheelchair_camera",
            Source::DroneCamera => "drone_camera",
        }
    }

    /// The name the paper's table gives it.
    pub const fn paper_name(self) -> &'static str {
        match self {
            Source::Range => "Range sensors",
            Source::WheelchairCamera => "AW camera",
            Source::DroneCamera => "Drone camera",
        }
    }

    /// Wire code (stable across versions).
    pub const fn code(self) -> u8 {
        self.index() as u8
    }

    /// From a wire code.
    pub fn from_code(c: u8) -> Option<Source> {
        Source::ALL.get(c as usize).copied()
    }
}

impl std::fmt::Display for Source {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Source {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Source::ALL
            .into_iter()
            .find(|x| x.name() == s)
            .ok_or_else(|| {
                format!("unknown source `{s}` (expected range, wheelchair_camera or drone_camera)")
            })
    }
}

/// A set of sources, as a bit mask.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(transparent)]
pub struct SourceSet(pub u8);

impl SourceSet {
    /// No source.
    pub const EMPTY: SourceSet = SourceSet(0);
    /// All three sources.
    pub const ALL: SourceSet = SourceSet(0b111);

    /// The set holding just `s`.
    pub const fn only(s: Source) -> SourceSet {
        SourceSet(1 << s.index())
    }
    /// This set with `s` added.
    pub const fn with(self, s: Source) -> SourceSet {
        SourceSet(self.0 | (1 << s.index()))
    }
    /// This set without `s`.
    pub const fn without(self, s: Source) -> SourceSet {
        SourceSet(self.0 & !(1 << s.index()))
    }
    /// Whether `s` is in the set.
    pub const fn contains(self, s: Source) -> bool {
        self.0 & (1 << s.index()) != 0
    }
    /// Number of members.
    pub const fn len(self) -> usize {
        self.0.count_ones() as usize
    }
    /// True when empty.
    pub const fn is_empty(self) -> bool {
        self.0 == 0
    }
    /// Members in table order.
    pub fn iter(self) -> impl Iterator<Item = Source> {
        Source::ALL.into_iter().filter(move |s| self.contains(*s))
    }
}

impl std::fmt::Display for SourceSet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let names: Vec<&str> = self.iter().map(Source::name).collect();
        if names.is_empty() {
            f.write_str("none")
        } else {
            f.write_str(&names.join("+"))
        }
    }
}

/// One value per source.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct PerSource<T>(pub [T; 3]);

impl<T> std::ops::Index<Source> for PerSource<T> {
    type Output = T;
    fn index(&self, s: Source) -> &T {
        &self.0[s.index()]
    }
}

impl<T> std::ops::IndexMut<Source> for PerSource<T> {
    fn index_mut(&mut self, s: Source) -> &mut T {
        &mut self.0[s.index()]
    }
}
