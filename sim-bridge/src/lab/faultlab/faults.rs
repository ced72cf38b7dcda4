//! The faults of the laboratory: what each one is (kind, parameters, when it
//! starts and how long it lasts, in stream time), which bounds apply to it,
//! the range of every parameter (a value outside is a clear error), and
//! applying/removing it on the drone<->wheelchair link with nftables
//! (drops, `numgen random` loss), `tc tbf` (bandwidth) or a SIGKILL of an
//! agent.

use anyhow::{bail, Result};
use serde::Serialize;

use super::lab::Lab;

/// What the fault does to the drone<->wheelchair link.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum FaultKind {
    /// Link dropped both ways.
    Partition,
    /// Only drone->wheelchair packets dropped.
    PartitionOneway,
    /// Random loss, both directions.
    Loss {
        /// Share of packets dropped (%), 1..=100.
        pct: u8,
    },
    /// Token bucket on both ends of the link.
    Bandwidth {
        /// Rate (kbit/s).
        kbit: u32,
    },
    /// Link dropped for half a period, restored for the other half, repeatedly.
    Flap {
        /// Period (ms).
        period_ms: u32,
    },
    /// Drone SIGKILLed, restarted after the fault.
    KillDrone,
    /// Wheelchair SIGKILLed, restarted after the fault.
    KillWheelchair,
}

/// One fault: what, when (stream time of its start, s) and for how long (s).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Fault {
    /// What it does.
    pub kind: FaultKind,
    /// Stream time of the start (s).
    pub at_s: f64,
    /// Length (s); the heal (or restart) comes at `at_s + for_s`.
    pub for_s: f64,
}

/// Which recovery bound applies after the heal.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Recovery {
    /// Sustained full fusion within [`RECOVERY_BOUND_NS`] of the heal (of
    /// the restarted drone's first estimate, for a drone restart).
    Within1s,
    /// Full fusion resumes before the run ends.
    Eventually,
    /// Measured only (heavy loss may stall the link past the run).
    Measured,
}

/// Default stream time of a fault's start (s): the drone has delivered for 3 s.
pub const DEFAULT_AT_S: f64 = 3.0;
/// The drone camera's deadline (ns), for the degradation bound.
pub const DRONE_DEADLINE_NS: i64 = 100_000_000;
/// Recovery bound (ns).
pub const RECOVERY_BOUND_NS: i64 = 1_000_000_000;

/// Parameter ranges the tool accepts; outside them it refuses to run.
pub mod range {
    /// Loss (%).
    pub const LOSS_PCT: (u32, u32) = (1, 100);
    /// Bandwidth (kbit/s): below 8 kbit/s tbf's burst dominates.
    pub const BANDWIDTH_KBIT: (u32, u32) = (8, 1_000_000);
    /// Flap period (ms).
    pub const FLAP_PERIOD_MS: (u32, u32) = (100, 10_000);
    /// Fault start, stream time (s): the link must be up first.
    pub const AT_S: (f64, f64) = (0.5, 60.0);
    /// Fault length and partition length (s).
    pub const FOR_S: (f64, f64) = (0.1, 60.0);
    /// Repeats of each fault.
    pub const REPEAT: (u32, u32) = (1, 50);
}

fn in_range<T: PartialOrd + std::fmt::Display>(
    what: &str,
    v: T,
    r: (T, T),
    unit: &str,
) -> Result<T> {
    if v >= r.0 && v <= r.1 {
        Ok(v)
    } else {
        bail!(
            "{what} {v}{unit} is outside the range this tool can apply: {}{unit} to {}{unit}",
            r.0,
            r.1
        )
    }
}

/// Checks a loss percentage.
pub fn check_loss(pct: u32) -> Result<u8> {
    in_range("--loss", pct, range::LOSS_PCT, " %").map(|p| p as u8)
}
/// Checks a bandwidth.
pub fn check_bandwidth(kbit: u32) -> Result<u32> {
    in_range("--bandwidth", kbit, range::BANDWIDTH_KBIT, " kbit/s")
}
/// Checks a flap period.
pub fn check_flap_period(ms: u32) -> Result<u32> {
    in_range("--flap-period", ms, range::FLAP_PERIOD_MS, " ms")
}
/// Checks a fault start.
pub fn check_at(s: f64) -> Result<f64> {
    if !s.is_finite() {
        bail!("--fault-at must be a number of seconds, not {s}");
    }
    in_range("--fault-at", s, range::AT_S, " s")
}
/// Checks a fault or partition length.
pub fn check_for(what: &str, s: f64) -> Result<f64> {
    if !s.is_finite() {
        bail!("{what} must be a number of seconds, not {s}");
    }
    in_range(what, s, range::FOR_S, " s")
}
/// Checks a repeat count.
pub fn check_repeat(n: u32) -> Result<u32> {
    in_range("--repeat", n, range::REPEAT, "")
}

impl FaultKind {
    /// The named faults of the standard matrix (`loss10`, `bw64k`, ...).
    pub fn parse(s: &str) -> Result<FaultKind> {
        Ok(match s {
            "partition" => FaultKind::Partition,
            "partition_oneway" => FaultKind::PartitionOneway,
            "loss10" => FaultKind::Loss { pct: 10 },
            "loss30" => FaultKind::Loss { pct: 30 },
            "loss60" => FaultKind::Loss { pct: 60 },
            "bw64k" => FaultKind::Bandwidth { kbit: 64 },
            "kill_drone" => FaultKind::KillDrone,
            "kill_wheelchair" => FaultKind::KillWheelchair,
            "flap" => FaultKind::Flap { period_ms: 1000 },
            _ => bail!(
                "unknown fault `{s}` (known: partition, partition_oneway, loss10, loss30, \
                 loss60, bw64k, kill_drone, kill_wheelchair, flap; or --loss/--bandwidth/\
                 --partition/--flap-period)"
            ),
        })
    }

    /// Stable name (`loss45`, `bw64k`, `flap1000ms`, ...).
    pub fn name(self) -> String {
        match self {
            FaultKind::Partition => "partition".into(),
            FaultKind::PartitionOneway => "partition_oneway".into(),
            FaultKind::Loss { pct } => format!("loss{pct}"),
            FaultKind::Bandwidth { kbit } => format!("bw{kbit}k"),
            FaultKind::Flap { period_ms: 1000 } => "flap".into(),
            FaultKind::Flap { period_ms } => format!("flap{period_ms}ms"),
            FaultKind::KillDrone => "kill_drone".into(),
            FaultKind::KillWheelchair => "kill_wheelchair".into(),
        }
    }

    /// The standard length of this kind (s).
    pub fn default_for_s(self) -> f64 {
        match self {
            FaultKind::Partition | FaultKind::PartitionOneway => 4.0,
            FaultKind::Loss { .. } | FaultKind::Bandwidth { .. } | FaultKind::Flap { .. } => 5.0,
            FaultKind::KillDrone | FaultKind::KillWheelchair => 2.0,
        }
    }

    /// The standard matrix.
    pub const MATRIX: [FaultKind; 9] = [
        FaultKind::Partition,
        FaultKind::PartitionOneway,
        FaultKind::Loss { pct: 10 },
        FaultKind::Loss { pct: 30 },
        FaultKind::Loss { pct: 60 },
        FaultKind::Bandwidth { kbit: 64 },
        FaultKind::KillDrone,
        FaultKind::KillWheelchair,
        FaultKind::Flap { period_ms: 1000 },
    ];
}

impl Fault {
    /// `kind` at the default start, for its default length.
    pub fn standard(kind: FaultKind) -> Fault {
        Fault {
            kind,
            at_s: DEFAULT_AT_S,
            for_s: kind.default_for_s(),
        }
    }

    /// Stable name of the kind.
    pub fn name(&self) -> String {
        self.kind.name()
    }

    /// Longest uninterrupted stretch the drone is cut off (ns), if it is.
    fn cut_ns(&self) -> Option<i64> {
        let len = (self.for_s * 1e9) as i64;
        match self.kind {
            FaultKind::Partition | FaultKind::PartitionOneway | FaultKind::KillDrone => Some(len),
            FaultKind::Flap { period_ms } => Some((i64::from(period_ms) * 500_000).min(len)),
            FaultKind::Loss { pct: 100 } => Some(len),
            _ => None,
        }
    }

    /// Whether the fault cuts the drone off long enough for its data to go
    /// stale with margin (deadline + 2 ticks + 100 ms): then the
    /// degradation bound applies.
    pub fn cuts_drone_off(&self) -> bool {
        self.cut_ns()
            .is_some_and(|c| c >= DRONE_DEADLINE_NS + 20_000_000 + 100_000_000)
    }

    /// The recovery bound after the heal.
    pub fn recovery(&self) -> Recovery {
        match self.kind {
            FaultKind::Partition
            | FaultKind::PartitionOneway
            | FaultKind::Flap { .. }
            | FaultKind::KillDrone => Recovery::Within1s,
            FaultKind::Loss { pct } if pct <= 30 => Recovery::Within1s,
            // Above 30 %: measured only, since the link may stall for the
            // rest of the run (docs/faultlab.md, "What each run checks").
            FaultKind::Loss { .. } => Recovery::Measured,
            FaultKind::Bandwidth { .. } | FaultKind::KillWheelchair => Recovery::Eventually,
        }
    }

    /// Applies the network part of the fault (kills are the run's: it owns the processes).
    pub fn apply(&self, lab: &Lab) -> Result<()> {
        match self.kind {
            FaultKind::Partition => lab.drop(true, true, 100),
            FaultKind::PartitionOneway => lab.drop(true, false, 100),
            FaultKind::Loss { pct } => lab.drop(true, true, pct),
            FaultKind::Bandwidth { kbit } => lab.tbf(Some(kbit)),
            FaultKind::Flap { .. } => lab.drop(true, true, 100),
            FaultKind::KillDrone | FaultKind::KillWheelchair => Ok(()),
        }
    }

    /// Removes the network part of the fault.
    pub fn heal(&self, lab: &Lab) -> Result<()> {
        match self.kind {
            FaultKind::Partition
            | FaultKind::PartitionOneway
            | FaultKind::Loss { .. }
            | FaultKind::Flap { .. } => lab.heal_nft(),
            FaultKind::Bandwidth { .. } => lab.tbf(None),
            FaultKind::KillDrone | FaultKind::KillWheelchair => Ok(()),
        }
    }

    /// For a flap: the (down, up) instants relative to the start (ns), all
    /// within the fault; the link is up at `for_s`.
    pub fn flap_schedule(&self) -> Vec<(i64, i64)> {
        let FaultKind::Flap { period_ms } = self.kind else {
            return Vec::new();
        };
        let period = i64::from(period_ms.max(1)) * 1_000_000;
        let len = (self.for_s * 1e9) as i64;
        (0..)
            .map(|k| (k * period, k * period + period / 2))
            .take_while(|(down, _)| *down < len)
            .take(10_000)
            .map(|(down, up)| (down, up.min(len)))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn out_of_range_parameters_are_refused_clearly() {
        let e = check_loss(120).unwrap_err().to_string();
        assert!(
            e.contains("--loss 120 %") && e.contains("1 % to 100 %"),
            "{e}"
        );
        assert!(check_loss(0).is_err());
        assert_eq!(check_loss(45).unwrap(), 45);
        assert!(check_bandwidth(4).is_err());
        assert!(check_flap_period(20).is_err());
        assert!(check_at(0.1).is_err());
        assert!(check_for("--fault-for", f64::NAN).is_err());
        assert!(check_repeat(0).is_err());
        assert!(FaultKind::parse("meteor")
            .unwrap_err()
            .to_string()
            .contains("unknown fault"));
    }

    #[test]
    fn bounds_follow_the_fault() {
        let p = Fault::standard(FaultKind::Partition);
        assert!(p.cuts_drone_off());
        assert_eq!(p.recovery(), Recovery::Within1s);
        let short = Fault { for_s: 0.15, ..p };
        assert!(
            !short.cuts_drone_off(),
            "150 ms: the drone barely goes stale"
        );
        assert_eq!(
            Fault::standard(FaultKind::Loss { pct: 60 }).recovery(),
            Recovery::Measured
        );
        assert_eq!(
            Fault::standard(FaultKind::Loss { pct: 45 }).recovery(),
            Recovery::Measured
        );
        assert_eq!(
            Fault::standard(FaultKind::Bandwidth { kbit: 64 }).recovery(),
            Recovery::Eventually
        );
        let flap = Fault::standard(FaultKind::Flap { period_ms: 1000 });
        assert_eq!(flap.flap_schedule().len(), 5);
        assert_eq!(flap.flap_schedule()[4], (4_000_000_000, 4_500_000_000));
        assert!(flap.cuts_drone_off());
        assert!(!Fault::standard(FaultKind::Flap { period_ms: 200 }).cuts_drone_off());
    }
}
