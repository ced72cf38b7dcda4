//! The tracking fusion's filter: one constant-acceleration Kalman filter over
//! the car's distance, approach speed and approach acceleration, and each
//! camera's scale error, fed asynchronously by every source's raw
//! distances, each with its own measurement noise.
//!
//! * **State** `x = [d, v, a, b_w, b_d]`: distance (m), approach speed
//!   `v = -ḋ` (m/s, positive when closing), approach acceleration `a = v̇`
//!   (m/s², positive when the closing speed grows: the physical sign), and
//!   the relative scale errors of the wheelchair's and the drone's camera.
//!   White-jerk process noise of spectral density
//!   [`TrackingConfig::jerk_psd`].
//! * **Measurements**: the RSU `z = d (1 - short) + w` (its known mean
//!   shortfall, [`SensorNoise::short_fraction`]); a camera
//!   `z = d (1 + b) + w` (an extended Kalman filter: linearised at the
//!   prediction). A camera's
//!   scale error (a wrong assumed width or focal length) is the same on
//!   every frame of a run, so it is a state the filter learns against the
//!   other sources, not white noise (counted as white noise it would make
//!   the filter distrust each frame several times more than the box jitter
//!   warrants).
//!   `w ~ N(0, σ²)` with σ from the sensor's white-noise model
//!   ([`SensorNoise`]) evaluated at the *predicted* distance (a camera's σ
//!   grows with d², so judging a 336 m reading at its own distance would
//!   call it merely noisy).
//! * **Out-of-sequence samples** (a stamp older than the newest one used):
//!   the last [`HISTORY`] accepted measurements are kept with the filter
//!   state just before each; the state before the first newer one is
//!   restored, the late sample applied, and the newer ones re-applied
//!   (counted `refiltered`). A sample older than the whole history is a
//!   counted drop (`too_late`).
//! * **Gating**: a sample whose normalized innovation squared (NIS,
//!   `y²/S`, a Mahalanobis distance) exceeds [`TrackingConfig::gate_nis`]
//!   is not used (counted `gated` per source). After
//!   [`TrackingConfig::reinit_after_gated`] gated samples in a row (nothing
//!   accepted in between) from sources that were trusted in full when the
//!   run began for them, the track is wrong, not the sensors: it restarts on
//!   the newest sample (counted `reinitialised`). A source that has already
//!   disagreed beyond its noise (health below 1) may be the one that is
//!   wrong: its gated samples neither count nor restart the track, just as
//!   its weight in the track is lowered (a track restarted on a
//!   miscalibrated camera's distance carries a wrong speed for long after;
//!   see docs/tracking.md). A track that no trusted source
//!   overthrows still ends after [`TrackingConfig::max_coast_ms`] without
//!   an accepted sample, and the policy's per-source vetoes never depend on
//!   it.
//! * **Trust**: per source, an exponential moving average of its NIS under
//!   its nominal noise; `health = min(1, (health_nis / avg)²)`, floored at
//!   `min_health`. A source that disagrees persistently (fog, a wrong focal
//!   length) gets its measurement variance divided by its health (its
//!   weight falls), and is reported. The square inflates deliberately more
//!   than the consistent `avg / health_nis`: a source that disagrees for
//!   long is more likely wrong than merely noisy. The gate itself stays on
//!   the nominal noise, so low trust never lets a source's outliers in. Trust never removes a source's veto:
//!   the policy judges every source on its own ([`crate::policy`]).
//! * **Danger on the estimate and its uncertainty**: the tracking fusion's
//!   danger is `g` of the distance `k σ_d` closer and the speed `k σ_v`
//!   higher, at the estimated acceleration ([`TrackEstimate::worst_case`]).
//!
//! Fixed-size `nalgebra` matrices and arrays only: no heap; a clone copies
//! the filter and the valid history entries, at most about three kilobytes
//! (eight 5×5 states), and a copy into another tracker (`clone_from`) skips
//! the entries it holds already.

use std::fmt;
use std::sync::atomic::{AtomicU64, Ordering};

use nalgebra::{Matrix5, Vector5};
use serde::{Deserialize, Serialize};

use crate::danger::Kinematics;
use crate::kinematics::MAX_APPROACH_SPEED;
use crate::source::{PerSource, Source, SourceSet};
use crate::units::{Meters, MetersPerSecond, MetersPerSecond2, Seconds, TimeNs};

/// Accepted measurements kept for re-filtering out-of-sequence samples.
/// At the sources' rates (10 + 30 + 30 Hz) eight cover about 110 ms, more
/// than any deadline but the RSU's, whose samples are rarely late by more
/// than one camera frame.
pub const HISTORY: usize = 8;

/// The smallest of four independent N(0, 1) samples (order statistics):
/// its mean is −1.029 and its σ 0.701. The RSU reports the minimum of four
/// readings, so its noise is these times one reading's σ.
pub const MIN_OF_FOUR_MEAN: f64 = -1.029;
/// See [`MIN_OF_FOUR_MEAN`].
pub const MIN_OF_FOUR_SIGMA: f64 = 0.701;

/// A camera's scale error may drift by its own σ over this long (s): the
/// random walk that keeps the filter from ever being certain of it (a
/// camera's pose and the light change during a run).
pub const SCALE_DRIFT_S: f64 = 60.0;

/// Upper bound of a NIS entering a source's moving average, so one wild
/// sample cannot ruin a source's trust for long.
pub const NIS_CAP: f64 = 100.0;

/// The measurement model of one sensor: it reads `d (1 - short_fraction +
/// b) + w`, with white noise `w` of
/// `σ(d)² = (fraction·d)² + (d²·jitter_px / (W·f))² + floor²`
/// and, for a camera, a per-run scale error `b` of σ `scale_sigma`.
///
/// The first white term is a relative error (the RSU's accuracy), the
/// second a camera's bounding-box jitter through triangle similarity
/// (`∂d/∂w = d² / (W·f)`), the third a floor so that σ never reaches 0.
/// `short_fraction` is a known mean shortfall (the RSU's minimum of four
/// readings). The scale error is not white (it is the same on every frame
/// of a run): the filter estimates it as a state ([`Tracker`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorNoise {
    /// Relative σ (fraction of the distance).
    pub sigma_fraction: f64,
    /// σ of the bounding-box width (pixels); 0 for a range sensor.
    pub box_jitter_px: f64,
    /// `W·f` of the triangle similarity (m·px); unused without jitter.
    pub width_focal_m_px: f64,
    /// Smallest σ (m).
    pub floor_m: f64,
    /// σ of the per-run relative scale error (a state of the filter); 0
    /// for a range sensor, whose error is white.
    pub scale_sigma: f64,
    /// Mean shortfall of a reading, as a fraction of the distance.
    pub short_fraction: f64,
}

impl Default for SensorNoise {
    fn default() -> Self {
        SensorNoise::RANGE
    }
}

impl SensorNoise {
    /// The RSU: σ = 3.5 % of the distance, 5.1 % short on average. Each of
    /// its four infrared sensors is accurate to 5 % (the paper's hardware
    /// table, `RangeSensorModel::sigma_fraction` of the simulator,
    /// `crossing_data::scenario`) and the RSU reports their minimum: 0.701
    /// times one reading's σ, 1.029 of them short ([`MIN_OF_FOUR_SIGMA`],
    /// [`MIN_OF_FOUR_MEAN`]). The track removes the shortfall: left in, it
    /// makes a standing car look closer than it is, for as long as it
    /// stands. The RSU's own veto still judges its raw reading (the policy's
    /// per-source rule); only the track is unbiased.
    pub const RANGE: SensorNoise = SensorNoise {
        sigma_fraction: 0.035,
        box_jitter_px: 0.0,
        width_focal_m_px: 336.0,
        floor_m: 0.01,
        scale_sigma: 0.0,
        short_fraction: 0.051,
    };
    /// The wheelchair camera: the simulator's `CameraModel::wheelchair`
    /// (3 % per-run scale error, 1.5 px box jitter) with the published
    /// triangle similarity `W = 0.24 m`, `f = 1400 px` (`W·f = 336 m·px`).
    /// The scale error is a state; the trust score catches a camera whose
    /// error is larger than its prior allows.
    pub const WHEELCHAIR_CAMERA: SensorNoise = SensorNoise {
        sigma_fraction: 0.0,
        box_jitter_px: 1.5,
        width_focal_m_px: 336.0,
        floor_m: 0.01,
        scale_sigma: 0.03,
        short_fraction: 0.0,
    };
    /// The drone camera: the simulator's `CameraModel::drone` (5 % scale
    /// error, 2.5 px jitter), same triangle similarity.
    pub const DRONE_CAMERA: SensorNoise = SensorNoise {
        sigma_fraction: 0.0,
        box_jitter_px: 2.5,
        width_focal_m_px: 336.0,
        floor_m: 0.01,
        scale_sigma: 0.05,
        short_fraction: 0.0,
    };

    /// σ at distance `d` (m).
    pub fn sigma(&self, d: Meters) -> f64 {
        let d = d.0.max(0.0);
        let rel = self.sigma_fraction * d;
        let box_term = if self.width_focal_m_px > 0.0 {
            d * d * self.box_jitter_px / self.width_focal_m_px
        } else {
            0.0
        };
        (rel * rel + box_term * box_term + self.floor_m * self.floor_m).sqrt()
    }

    fn is_valid(&self) -> bool {
        [
            self.sigma_fraction,
            self.box_jitter_px,
            self.width_focal_m_px,
            self.scale_sigma,
            self.short_fraction,
        ]
        .iter()
        .all(|x| x.is_finite() && *x >= 0.0)
            && self.short_fraction < 0.5
            && self.floor_m.is_finite()
            && self.floor_m > 0.0
    }
}

/// Settings of the tracking filter (`[policy.tracking]`). Every default
/// says where its number comes from; none is fitted to a recording.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrackingConfig {
    /// The RSU's noise.
    pub range: SensorNoise,
    /// The wheelchair camera's noise.
    pub wheelchair_camera: SensorNoise,
    /// The drone camera's noise.
    pub drone_camera: SensorNoise,
    /// Spectral density of the white jerk (m²/s⁵). Default 0.72: the
    /// simulator's busiest scene, `stop_and_go`, changes its acceleration
    /// by 1.5, 1.5, 1.0 and 1.0 m/s² in 9 s; a white jerk of density
    /// `q = Σ Δa² / T = 6.5 / 9` gives the acceleration the same mean
    /// square increments (a larger density keeps the speed of a standing
    /// car uncertain, hence dangerous; see docs/tracking.md).
    pub jerk_psd: f64,
    /// σ of the speed of a new track (m/s). Default 3.5, the robots' top
    /// speed (`MAX_APPROACH_SPEED`): a new track knows nothing of the speed,
    /// so its worst case is fast and it says WAIT until it has learnt it.
    pub initial_speed_sigma_mps: f64,
    /// σ of the acceleration of a new track (m/s²). Default 1.5, the
    /// simulator's largest (de)celeration.
    pub initial_accel_sigma_mps2: f64,
    /// A sample whose NIS exceeds this is gated out. Default 10.83, the
    /// 99.9 % point of χ² with one degree of freedom.
    pub gate_nis: f64,
    /// After this many gated samples in a row, from sources trusted in full
    /// when the run began for them, the track restarts. Default 5 (a sixth
    /// of a second of camera frames: longer than any single glitch, shorter
    /// than the RSU's deadline).
    pub reinit_after_gated: u32,
    /// A source joining a track that other sources already support is on
    /// probation for this many samples: they teach its trust (their plain
    /// mean NIS) but do not move the track. Default 3: a tenth of a second
    /// of camera frames; three RSU samples (0.3 s) fit in its 350 ms
    /// deadline. Without it a camera with a small claimed σ and a wrong
    /// focal length would drag an RSU-confirmed track to itself before its
    /// trust had learnt anything.
    pub probation_samples: u32,
    /// The danger is judged `k_sigma` standard deviations on the dangerous
    /// side (distance closer, speed higher). Default 2: one-sided 97.7 %.
    pub k_sigma: f64,
    /// A track with no accepted sample for this long is dropped (ms); the
    /// next sample starts a new one. Default 1000: the policy's `max_age_ms`.
    pub max_coast_ms: u32,
    /// Weight of a new NIS in a source's moving average. Default 0.1
    /// (about the last ten samples).
    pub health_alpha: f64,
    /// A source's average NIS up to this counts as healthy (health 1).
    /// Default 3: a consistent sensor's NIS averages 1 (χ², one degree of
    /// freedom); with `health_alpha = 0.1` the average's σ is about 0.32,
    /// so 3 is six of them above, never reached by an honest sensor.
    pub health_nis: f64,
    /// Lowest health (its variance is inflated at most `1/min_health`
    /// times). Default 0.01.
    pub min_health: f64,
}

impl Default for TrackingConfig {
    fn default() -> Self {
        TrackingConfig {
            range: SensorNoise::RANGE,
            wheelchair_camera: SensorNoise::WHEELCHAIR_CAMERA,
            drone_camera: SensorNoise::DRONE_CAMERA,
            jerk_psd: 0.72,
            initial_speed_sigma_mps: MAX_APPROACH_SPEED,
            initial_accel_sigma_mps2: 1.5,
            gate_nis: 10.83,
            reinit_after_gated: 5,
            probation_samples: 3,
            k_sigma: 2.0,
            max_coast_ms: 1000,
            health_alpha: 0.1,
            health_nis: 3.0,
            min_health: 0.01,
        }
    }
}

impl TrackingConfig {
    /// The noise model of `s`.
    pub fn noise(&self, s: Source) -> &SensorNoise {
        match s {
            Source::Range => &self.range,
            Source::WheelchairCamera => &self.wheelchair_camera,
            Source::DroneCamera => &self.drone_camera,
        }
    }

    /// Whether every number is usable (finite, positive where it must be).
    pub fn is_valid(&self) -> bool {
        Source::ALL.iter().all(|s| self.noise(*s).is_valid())
            && [
                self.jerk_psd,
                self.initial_speed_sigma_mps,
                self.initial_accel_sigma_mps2,
                self.gate_nis,
                self.health_nis,
            ]
            .iter()
            .all(|x| x.is_finite() && *x > 0.0)
            && self.k_sigma.is_finite()
            && self.k_sigma >= 0.0
            && self.reinit_after_gated >= 1
            && self.probation_samples <= 1000
            && self.max_coast_ms >= 1
            && self.health_alpha > 0.0
            && self.health_alpha <= 1.0
            && self.min_health > 0.0
            && self.min_health <= 1.0
    }
}

/// What became of one measurement.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Started a new track.
    Started,
    /// Used, in order.
    Accepted,
    /// Used out of sequence: the newer samples were re-applied after it.
    Refiltered,
    /// Not used: outside the gate.
    Gated,
    /// Not used: the source is on probation (it only taught its trust).
    Probation,
}

/// Why a measurement was refused outright (each counted).
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum TrackError {
    /// NaN, infinite or negative distance.
    #[error("distance is not a finite non-negative number")]
    BadValue,
    /// Older than every state kept for re-filtering.
    #[error("sample older than the re-filtering history")]
    TooLate,
}

/// One source's trust.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SourceTrust {
    /// Moving average of its NIS under its nominal noise (1 when consistent).
    pub nis_avg: f64,
    /// `min(1, (health_nis / nis_avg)²)`, floored at `min_health`: 1 trusted
    /// in full; its measurement variance is divided by this.
    pub health: f64,
}

impl Default for SourceTrust {
    fn default() -> Self {
        SourceTrust {
            nis_avg: 1.0,
            health: 1.0,
        }
    }
}

/// Counters of the filter, per source where it matters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct TrackCounters {
    /// Samples used (in order, out of sequence, or starting a track).
    pub accepted: PerSource<u64>,
    /// Samples outside the gate.
    pub gated: PerSource<u64>,
    /// NaN, infinite or negative distances refused.
    pub bad_value: PerSource<u64>,
    /// Samples of a source on probation (judged, not used).
    pub probation: PerSource<u64>,
    /// Out-of-sequence samples applied by re-filtering.
    pub refiltered: PerSource<u64>,
    /// Out-of-sequence samples older than the history (dropped).
    pub too_late: PerSource<u64>,
    /// Tracks started (the first, after a coast longer than
    /// `max_coast_ms`, and after gating).
    pub tracks_started: u64,
    /// Of those, restarts after `reinit_after_gated` gated samples in a row.
    pub reinitialised: u64,
}

/// The tracked estimate at an instant, with its standard deviations.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TrackEstimate {
    /// The instant.
    pub time: TimeNs,
    /// Estimated distance.
    pub distance: Meters,
    /// Estimated approach speed (positive when closing).
    pub speed: MetersPerSecond,
    /// Estimated approach acceleration (physical sign).
    pub acceleration: MetersPerSecond2,
    /// σ of the distance (m).
    pub sigma_distance: Meters,
    /// σ of the speed (m/s).
    pub sigma_speed: MetersPerSecond,
    /// σ of the acceleration (m/s²).
    pub sigma_acceleration: MetersPerSecond2,
}

impl TrackEstimate {
    /// The kinematics the danger is judged on: the distance `k σ` closer
    /// (not below 0), the speed `k σ` higher, the estimated acceleration.
    pub fn worst_case(&self, k: f64) -> Kinematics {
        Kinematics {
            distance: Meters((self.distance.0 - k * self.sigma_distance.0).max(0.0)),
            speed: MetersPerSecond(self.speed.0 + k * self.sigma_speed.0),
            acceleration: self.acceleration,
        }
    }

    /// The estimate as kinematics (no margin).
    pub fn kinematics(&self) -> Kinematics {
        self.worst_case(0.0)
    }
}

/// Index of `s`'s scale error in the state, if it has one (the cameras).
fn scale_index(s: Source) -> Option<usize> {
    match s {
        Source::Range => None,
        Source::WheelchairCamera => Some(3),
        Source::DroneCamera => Some(4),
    }
}

/// How one sensor's reading relates to the state: `z = d (1 - short + x[scale])`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Model {
    short: f64,
    scale: Option<usize>,
}

impl Model {
    fn of(s: Source, cfg: &TrackingConfig) -> Model {
        Model {
            short: cfg.noise(s).short_fraction,
            scale: scale_index(s),
        }
    }
}

/// Filter state at an instant.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Filter {
    x: Vector5<f64>,
    p: Matrix5<f64>,
    t: TimeNs,
}

impl Filter {
    const ZERO: Filter = Filter {
        x: Vector5::new(0.0, 0.0, 0.0, 0.0, 0.0),
        p: Matrix5::new(
            0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
            0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
        ),
        t: TimeNs(0),
    };

    /// Whether `t` is later than this state's instant (a prediction to it
    /// moves the state).
    fn is_before(&self, t: TimeNs) -> bool {
        t > self.t
    }

    /// The state predicted to `t` (never backwards: an earlier `t` keeps it).
    fn predicted(&self, t: TimeNs, cfg: &TrackingConfig) -> Filter {
        if !self.is_before(t) {
            return *self;
        }
        let dt = t.since(self.t).0;
        let (dt2, dt3) = (dt * dt, dt * dt * dt);
        // d' = -v, v' = a, a' = jerk; the scale errors are constant.
        let mut f = Matrix5::identity();
        f[(0, 1)] = -dt;
        f[(0, 2)] = -dt2 / 2.0;
        f[(1, 2)] = dt;
        // White jerk on [d, ḋ, d̈] is q·[[dt⁵/20, dt⁴/8, dt³/6], [dt⁴/8, dt³/3,
        // dt²/2], [dt³/6, dt²/2, dt]]; v = -ḋ and a = -d̈ flip the signs of
        // the distance's cross terms.
        let q = cfg.jerk_psd;
        let (q00, q01, q02) = (dt3 * dt2 / 20.0, -dt2 * dt2 / 8.0, -dt3 / 6.0);
        let (q11, q12, q22) = (dt3 / 3.0, dt2 / 2.0, dt);
        let mut qm = Matrix5::zeros();
        for (i, j, v) in [
            (0, 0, q00),
            (0, 1, q01),
            (0, 2, q02),
            (1, 1, q11),
            (1, 2, q12),
            (2, 2, q22),
        ] {
            qm[(i, j)] = v * q;
            qm[(j, i)] = v * q;
        }
        for (i, s) in [(3, Source::WheelchairCamera), (4, Source::DroneCamera)] {
            let sb = cfg.noise(s).scale_sigma;
            qm[(i, i)] = sb * sb / SCALE_DRIFT_S * dt;
        }
        Filter {
            x: f * self.x,
            p: f * self.p * f.transpose() + qm,
            t,
        }
    }

    /// Whether every number of the state and its covariance is finite.
    fn is_finite(&self) -> bool {
        let (x, p) = (self.x.as_slice(), self.p.as_slice());
        x.iter().chain(p).all(|v| v.is_finite())
    }

    /// This state as the estimate at `t` (at this state's instant if that is
    /// later), or `None` unless every number is finite.
    fn estimate(&self, t: TimeNs) -> Option<TrackEstimate> {
        let sd = |i: usize| self.p[(i, i)].max(0.0).sqrt();
        self.is_finite().then(|| TrackEstimate {
            time: self.t.max(t),
            distance: Meters(self.x[0]),
            speed: MetersPerSecond(self.x[1]),
            acceleration: MetersPerSecond2(self.x[2]),
            sigma_distance: Meters(sd(0)),
            sigma_speed: MetersPerSecond(sd(1)),
            sigma_acceleration: MetersPerSecond2(sd(2)),
        })
    }

    /// The predicted measurement of a sensor and its Jacobian row.
    fn observe(&self, m: Model) -> (f64, Vector5<f64>) {
        let mut h = Vector5::zeros();
        let gain = 1.0 - m.short + m.scale.map_or(0.0, |k| self.x[k]);
        h[0] = gain;
        if let Some(k) = m.scale {
            h[k] = self.x[0];
        }
        (self.x[0] * gain, h)
    }

    /// The innovation of measurement `z` of a sensor at this state.
    fn innovation(&self, z: f64, m: Model) -> Innovation {
        let (zh, h) = self.observe(m);
        let ph = self.p * h;
        Innovation {
            y: z - zh,
            hph: h.dot(&ph),
            h,
            ph,
        }
    }

    /// The measurement update for measurement `z` with white variance `r`
    /// of a sensor.
    fn update(&mut self, z: f64, r: f64, m: Model) {
        let inn = self.innovation(z, m);
        self.apply(&inn, r);
    }

    /// The measurement update for innovation `inn` (computed at this state)
    /// with white variance `r` (Joseph form: P stays symmetric and positive).
    fn apply(&mut self, inn: &Innovation, r: f64) {
        let Innovation { y, h, ph, hph } = *inn;
        let s = hph + r;
        if !(s.is_finite() && s > 0.0) {
            return;
        }
        let gain: Vector5<f64> = ph / s;
        self.x += gain * y;
        let ikh = Matrix5::identity() - gain * h.transpose();
        let p = ikh * self.p * ikh.transpose() + gain * gain.transpose() * r;
        self.p = (p + p.transpose()) * 0.5;
    }
}

/// A measurement's innovation at a state: `y = z - h(x)`, the Jacobian row
/// `h`, `P h` and `h·P h` (the innovation variance without the noise).
#[derive(Debug, Clone, Copy)]
struct Innovation {
    y: f64,
    h: Vector5<f64>,
    ph: Vector5<f64>,
    hph: f64,
}

impl Innovation {
    /// The normalized innovation squared under white variance `r`.
    fn nis(&self, r: f64) -> f64 {
        self.y * self.y / (self.hph + r)
    }
}

/// One measurement as the filter uses it: `z` read by `source` at `time`,
/// with white variance `r`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Reading {
    time: TimeNs,
    z: f64,
    r: f64,
    source: Source,
}

/// One accepted measurement and the state just before it.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Entry {
    before: Filter,
    reading: Reading,
}

/// Where history stamps come from: every stamp drawn is new in the process.
static NEXT_STAMP: AtomicU64 = AtomicU64::new(1);

/// The stamp of each history slot's entry. A stamp is drawn afresh
/// whenever an entry is written, and moves and is copied with its entry, so
/// two trackers whose slots carry the same stamp hold the same entry there
/// and a copy skips it. 0 marks the initial entry of [`Tracker::new`]. Not
/// part of the state: never compared, shown as `..`.
#[derive(Clone, Copy)]
struct Stamps([u64; HISTORY]);

impl fmt::Debug for Stamps {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("..")
    }
}

impl Stamps {
    /// Gives slot `k` a stamp no entry has had.
    fn renew(&mut self, k: usize) {
        self.0[k] = NEXT_STAMP.fetch_add(1, Ordering::Relaxed);
    }
}

/// The tracking filter; see the module documentation.
///
/// Cloned (and compared) by hand: only the `len` valid history entries
/// are copied, and `clone_from` copies into place only those whose stamps
/// differ; the decider copies the committed filter into the tick it
/// computes on every event, which differs from it by the entries of one
/// tick. The history is a ring, so a sample in order is appended without
/// moving the others.
#[derive(Debug)]
pub struct Tracker {
    cfg: TrackingConfig,
    filter: Option<Filter>,
    /// Accepted measurements in time order, oldest first, as a ring: the
    /// `i`-th is `history[(head + i) % HISTORY]`; `len` valid.
    history: [Entry; HISTORY],
    stamps: Stamps,
    head: usize,
    len: usize,
    trust: PerSource<SourceTrust>,
    counters: TrackCounters,
    gated_in_a_row: u32,
    /// Sources judged in the current run of gated samples, and of those
    /// the ones that were trusted in full when the run began for them:
    /// only these count towards a restart.
    run_judged: SourceSet,
    run_trusted: SourceSet,
    /// Sources with a sample used in the current track.
    support: SourceSet,
    /// Per source, samples judged since the current track started.
    seen: PerSource<u32>,
}

impl Clone for Tracker {
    fn clone(&self) -> Self {
        let mut t = Tracker::new(self.cfg);
        t.clone_from(self);
        t
    }

    fn clone_from(&mut self, src: &Self) {
        let Tracker {
            cfg,
            filter,
            history: _,
            stamps: _,
            head,
            len,
            trust,
            counters,
            gated_in_a_row,
            run_judged,
            run_trusted,
            support,
            seen,
        } = src;
        self.cfg = *cfg;
        self.filter = *filter;
        self.copy_history(src);
        self.head = *head;
        self.len = *len;
        self.trust = *trust;
        self.counters = *counters;
        self.gated_in_a_row = *gated_in_a_row;
        self.run_judged = *run_judged;
        self.run_trusted = *run_trusted;
        self.support = *support;
        self.seen = *seen;
    }
}

impl PartialEq for Tracker {
    /// Equal state: the valid history entries, not the unused rest.
    fn eq(&self, o: &Self) -> bool {
        self.cfg == o.cfg
            && self.filter == o.filter
            && self.len == o.len
            && (0..self.len).all(|i| self.entry(i) == o.entry(i))
            && self.trust == o.trust
            && self.counters == o.counters
            && self.gated_in_a_row == o.gated_in_a_row
            && self.run_judged == o.run_judged
            && self.run_trusted == o.run_trusted
            && self.support == o.support
            && self.seen == o.seen
    }
}

impl Tracker {
    /// A tracker with no track.
    pub fn new(cfg: TrackingConfig) -> Self {
        Tracker {
            cfg,
            filter: None,
            history: [Entry {
                before: Filter::ZERO,
                reading: Reading {
                    time: TimeNs(0),
                    z: 0.0,
                    r: 0.0,
                    source: Source::Range,
                },
            }; HISTORY],
            stamps: Stamps([0; HISTORY]),
            head: 0,
            len: 0,
            trust: PerSource::default(),
            counters: TrackCounters::default(),
            gated_in_a_row: 0,
            run_judged: SourceSet::EMPTY,
            run_trusted: SourceSet::EMPTY,
            support: SourceSet::EMPTY,
            seen: PerSource::default(),
        }
    }

    /// The configuration.
    pub fn config(&self) -> &TrackingConfig {
        &self.cfg
    }

    /// What was counted.
    pub fn counters(&self) -> &TrackCounters {
        &self.counters
    }

    /// Each source's trust.
    pub fn trust(&self) -> &PerSource<SourceTrust> {
        &self.trust
    }

    /// Whether a track exists.
    pub fn has_track(&self) -> bool {
        self.filter.is_some()
    }

    fn max_coast_ns(&self) -> i64 {
        i64::from(self.cfg.max_coast_ms) * 1_000_000
    }

    /// A new track at measurement `z` taken at `t` by `s`. The cameras'
    /// scale errors start from their priors with every track: a track
    /// restarted because it was wrong may have learnt them wrong.
    fn start(&mut self, s: Source, t: TimeNs, z: f64) {
        // The distance the reading implies with the scale error at its
        // prior mean (0): z = d (1 - short).
        let keep = 1.0 - self.cfg.noise(s).short_fraction;
        let z = z / keep;
        let sd = self.cfg.noise(s).sigma(Meters(z)) / keep;
        let (sv, sa) = (
            self.cfg.initial_speed_sigma_mps,
            self.cfg.initial_accel_sigma_mps2,
        );
        let (bw, bd) = (
            self.cfg.wheelchair_camera.scale_sigma,
            self.cfg.drone_camera.scale_sigma,
        );
        let mut p =
            Matrix5::from_diagonal(&Vector5::new(sd * sd, sv * sv, sa * sa, bw * bw, bd * bd));
        if let Some(k) = scale_index(s) {
            // z = d (1 + b) with b unknown: d = z / (1 + b) ≈ z (1 - b).
            let sb2 = p[(k, k)];
            p[(0, 0)] += z * z * sb2;
            p[(0, k)] = -z * sb2;
            p[(k, 0)] = -z * sb2;
        }
        self.filter = Some(Filter {
            x: Vector5::new(z, 0.0, 0.0, 0.0, 0.0),
            p,
            t,
        });
        self.len = 0;
        self.end_gated_run();
        self.support = SourceSet::only(s);
        self.seen = PerSource::default();
        self.seen[s] = 1;
        self.counters.tracks_started += 1;
        self.counters.accepted[s] += 1;
    }

    /// The measurement variance of `s` at the predicted distance, nominal
    /// and inflated by the source's trust.
    fn variances(&self, s: Source, predicted: &Filter) -> (f64, f64) {
        let sd = self.cfg.noise(s).sigma(Meters(predicted.x[0]));
        let r = sd * sd;
        (r, r / self.trust[s].health)
    }

    /// Folds one NIS (under the nominal noise) into `s`'s trust: a plain
    /// mean over its first samples in a track (probation), then the moving
    /// average.
    fn learn(&mut self, s: Source, nis: f64) {
        let n = self.seen[s];
        let t = &mut self.trust[s];
        let nis = if nis.is_finite() {
            nis.min(NIS_CAP)
        } else {
            NIS_CAP
        };
        if n < self.cfg.probation_samples {
            t.nis_avg = (t.nis_avg * f64::from(n) + nis) / f64::from(n + 1);
        } else {
            let a = self.cfg.health_alpha;
            t.nis_avg = (1.0 - a) * t.nis_avg + a * nis;
        }
        t.health = (self.cfg.health_nis / t.nis_avg)
            .powi(2)
            .clamp(self.cfg.min_health, 1.0);
    }

    /// Takes one raw distance `d` measured by `s` at `t`.
    pub fn measure(&mut self, s: Source, t: TimeNs, d: Meters) -> Result<Outcome, TrackError> {
        if !(d.0.is_finite() && d.0 >= 0.0) {
            self.counters.bad_value[s] += 1;
            return Err(TrackError::BadValue);
        }
        let z = d.0;
        let Some(newest) = self.filter.as_ref().map(|f| f.t) else {
            self.start(s, t, z);
            return Ok(Outcome::Started);
        };
        if t.saturating_since(newest) > self.max_coast_ns() {
            // The history spans the gap no longer.
            self.start(s, t, z);
            return Ok(Outcome::Started);
        }
        let late = t < newest;
        let Some(at) = self.position_of(t, late) else {
            self.counters.too_late[s] += 1;
            return Err(TrackError::TooLate);
        };
        let model = Model::of(s, &self.cfg);
        let g = self.base(at).predicted(t, &self.cfg);
        let (r_nominal, r) = self.variances(s, &g);
        let inn = g.innovation(z, model);
        if let Some(outcome) = self.judge(s, t, z, inn.nis(r_nominal)) {
            return Ok(outcome);
        }
        let reading = Reading {
            time: t,
            z,
            r,
            source: s,
        };
        self.accept(reading, at, g, &inn);
        if late {
            self.counters.refiltered[s] += 1;
            Ok(Outcome::Refiltered)
        } else {
            Ok(Outcome::Accepted)
        }
    }

    /// The history position of a sample taken at `t`: in order, after
    /// every entry; out of sequence (`late`), that of the first newer
    /// entry, if the state before it is still kept (`None`: too late).
    fn position_of(&self, t: TimeNs, late: bool) -> Option<usize> {
        if !late {
            return Some(self.len);
        }
        let i = (0..self.len).find(|&i| self.entry(i).reading.time > t)?;
        (self.entry(i).before.t <= t).then_some(i)
    }

    /// The state a sample at history position `at` applies to: the state
    /// before the entry there, or the current state after every entry.
    fn base(&self, at: usize) -> &Filter {
        match self.filter.as_ref() {
            Some(f) if at == self.len => f,
            _ => &self.entry(at).before,
        }
    }

    /// Judges a sample of `s` at `t` reading `z` by its NIS under the
    /// nominal noise: teaches `s`'s trust, and returns what became of the
    /// sample unless it is to be used (gated, restarting the track, or on
    /// probation).
    fn judge(&mut self, s: Source, t: TimeNs, z: f64, nis: f64) -> Option<Outcome> {
        let probation = !self.support.contains(s)
            && !self.support.is_empty()
            && self.seen[s] < self.cfg.probation_samples;
        // Its trust before this sample (a gated sample lowers it at once).
        let trusted = self.trust[s].health >= 1.0;
        self.learn(s, nis);
        self.seen[s] = self.seen[s].saturating_add(1);
        // Gated on the nominal noise: a source's low trust must not widen
        // its own gate (a camera 30 % off would then be let in and drag the
        // track away from the sources that agree with it).
        if nis > self.cfg.gate_nis {
            return Some(self.gated(s, t, z, trusted));
        }
        if probation {
            self.counters.probation[s] += 1;
            return Some(Outcome::Probation);
        }
        None
    }

    /// Counts a gated sample of `s` (`trusted`: in full before it) at `t`
    /// reading `z`, and restarts the track on it when every trusted source
    /// has disagreed long enough.
    fn gated(&mut self, s: Source, t: TimeNs, z: f64, trusted: bool) -> Outcome {
        self.counters.gated[s] += 1;
        if !self.run_judged.contains(s) {
            self.run_judged = self.run_judged.with(s);
            if trusted {
                self.run_trusted = self.run_trusted.with(s);
            }
        }
        if self.run_trusted.contains(s) {
            self.gated_in_a_row += 1;
        }
        if self.gated_in_a_row < self.cfg.reinit_after_gated {
            return Outcome::Gated;
        }
        // Every trusted source disagrees with the track: the track is
        // wrong, not them.
        self.counters.reinitialised += 1;
        self.start(s, t, z);
        Outcome::Started
    }

    /// Uses `reading` at history position `at`: `g` is the state it applies
    /// to predicted to its time, and `inn` its innovation there. The newer
    /// entries are re-applied after it.
    fn accept(&mut self, reading: Reading, at: usize, mut g: Filter, inn: &Innovation) {
        self.end_gated_run();
        let before = *self.base(at);
        g.apply(inn, reading.r);
        self.reapply(at, &mut g);
        self.insert(at, Entry { before, reading });
        self.filter = Some(g);
        self.support = self.support.with(reading.source);
        self.counters.accepted[reading.source] += 1;
    }

    /// Re-applies the entries from position `at` on to `g`, the state after
    /// a late sample; each entry's `before` becomes the state it applies to.
    fn reapply(&mut self, at: usize, g: &mut Filter) {
        for i in at..self.len {
            let k = (self.head + i) % HISTORY;
            self.stamps.renew(k);
            let e = &mut self.history[k];
            e.before = *g;
            let x = e.reading;
            *g = g.predicted(x.time, &self.cfg);
            g.update(x.z, x.r, Model::of(x.source, &self.cfg));
        }
    }

    /// A sample was used: the run of gated samples, if any, is over.
    fn end_gated_run(&mut self) {
        self.gated_in_a_row = 0;
        self.run_judged = SourceSet::EMPTY;
        self.run_trusted = SourceSet::EMPTY;
    }

    /// The `i`-th oldest entry of the history.
    fn entry(&self, i: usize) -> &Entry {
        &self.history[(self.head + i) % HISTORY]
    }

    /// Inserts `e` at position `at`, dropping the oldest entry when full;
    /// the entries after `at` move up by one (none for a sample in order).
    fn insert(&mut self, at: usize, e: Entry) {
        let mut at = at;
        if self.len == HISTORY {
            self.head = (self.head + 1) % HISTORY;
            self.len -= 1;
            at = at.saturating_sub(1);
        }
        for i in (at..self.len).rev() {
            let (from, to) = ((self.head + i) % HISTORY, (self.head + i + 1) % HISTORY);
            self.history[to] = self.history[from];
            self.stamps.0[to] = self.stamps.0[from];
        }
        let k = (self.head + at) % HISTORY;
        self.history[k] = e;
        self.stamps.renew(k);
        self.len += 1;
    }

    /// Makes the valid run of `src`'s history this tracker's, copying only
    /// the entries whose stamps differ (those outside the run are never
    /// read).
    fn copy_history(&mut self, src: &Self) {
        for i in 0..src.len {
            let k = (src.head + i) % HISTORY;
            if self.stamps.0[k] != src.stamps.0[k] {
                self.history[k] = src.history[k];
                self.stamps.0[k] = src.stamps.0[k];
            }
        }
    }

    /// The estimate predicted to `t` (at the newest sample's instant if `t`
    /// is earlier), or `None` without a track or after a coast longer than
    /// `max_coast_ms` (unknown: the policy waits).
    pub fn estimate(&self, t: TimeNs) -> Option<TrackEstimate> {
        let f = self.filter.as_ref()?;
        if t.saturating_since(f.t) > self.max_coast_ns() {
            return None;
        }
        if f.is_before(t) {
            f.predicted(t, &self.cfg).estimate(t)
        } else {
            f.estimate(t)
        }
    }

    /// Time since the newest sample used, at `t`.
    pub fn coast(&self, t: TimeNs) -> Option<Seconds> {
        self.filter.map(|f| t.since(f.t))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ms(t: i64) -> TimeNs {
        TimeNs(t * 1_000_000)
    }

    /// Truth of a constant-acceleration approach: d(t) = d0 - v0 t - a t²/2.
    fn truth(t: f64) -> (f64, f64, f64) {
        let (d0, v0, a) = (4.0, 0.6, 0.4);
        (d0 - v0 * t - a * t * t / 2.0, v0 + a * t, a)
    }

    /// What sensor `s` reads at distance `d` with standard noise `n`, as
    /// its model says (the RSU short, a camera with no scale error).
    fn reading(cfg: &TrackingConfig, s: Source, d: f64, n: f64) -> f64 {
        let m = cfg.noise(s);
        d * (1.0 - m.short_fraction) + m.sigma(Meters(d)) * n
    }

    /// A deterministic standard-normal-ish sequence (sum of uniforms from an
    /// LCG): no RNG crate in the core.
    struct Noise(u64);
    impl Noise {
        fn next(&mut self) -> f64 {
            let mut s = 0.0;
            for _ in 0..12 {
                self.0 = self
                    .0
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                s += (self.0 >> 11) as f64 / (1u64 << 53) as f64;
            }
            s - 6.0
        }
    }

    #[test]
    fn converges_on_a_constant_acceleration_track() {
        let cfg = TrackingConfig::default();
        let mut tr = Tracker::new(cfg);
        let mut noise = Noise(7);
        // RSU at 10 Hz, wheelchair camera at 30 Hz, for 2.5 s.
        let mut events: Vec<(i64, Source)> = (0..26).map(|i| (i * 100, Source::Range)).collect();
        events.extend((0..76).map(|i| (5 + i * 33, Source::WheelchairCamera)));
        events.sort();
        let mut first = None;
        for (t, s) in events {
            let (d, _, _) = truth(t as f64 * 1e-3);
            let z = reading(&cfg, s, d, noise.next());
            tr.measure(s, ms(t), Meters(z)).unwrap();
            if t >= 300 && first.is_none() {
                first = tr.estimate(ms(t));
            }
        }
        let (first, e) = (first.unwrap(), tr.estimate(ms(2500)).unwrap());
        let (d, v, a) = truth(2.5);
        assert!((e.distance.0 - d).abs() < 0.05, "{e:?} vs d = {d}");
        assert!((e.speed.0 - v).abs() < 0.25, "{e:?} vs v = {v}");
        // The filter says how sure it is: the errors lie within 3 σ, and it
        // is far surer at the end than after 0.3 s.
        assert!((e.distance.0 - d).abs() < 3.0 * e.sigma_distance.0);
        assert!((e.speed.0 - v).abs() < 3.0 * e.sigma_speed.0);
        assert!((e.acceleration.0 - a).abs() < 3.0 * e.sigma_acceleration.0);
        assert!(
            e.sigma_speed.0 < 0.5 * first.sigma_speed.0,
            "{first:?} -> {e:?}"
        );
        assert!(e.sigma_distance.0 < first.sigma_distance.0);
        // A 99.9 % gate on about a hundred honest samples: no RSU sample
        // and at most one camera frame (a 3σ one here) falls out.
        let c = tr.counters();
        assert_eq!(c.gated[Source::Range], 0, "{c:?}");
        assert!(c.gated[Source::WheelchairCamera] <= 1, "{c:?}");
        assert!(tr.trust()[Source::Range].health > 0.99);
        assert!(tr.trust()[Source::WheelchairCamera].health > 0.99);
    }

    fn converged() -> Tracker {
        let cfg = TrackingConfig::default();
        let mut tr = Tracker::new(cfg);
        for i in 0..20 {
            let t = i * 100;
            let z = reading(&cfg, Source::Range, truth(t as f64 * 1e-3).0, 0.0);
            tr.measure(Source::Range, ms(t), Meters(z)).unwrap();
        }
        tr
    }

    #[test]
    fn a_clone_copied_into_any_tracker_refilters_exactly_as_the_original() {
        let a = converged();
        assert_eq!(a.len, HISTORY);
        // Into a fresh tracker (no history), and into one with another,
        // shorter track (its stale entries past `len` must not matter).
        let mut fresh = Tracker::new(a.cfg);
        fresh.clone_from(&a);
        let mut other = Tracker::new(a.cfg);
        for i in 0..3 {
            other
                .measure(Source::WheelchairCamera, ms(i * 33), Meters(7.0))
                .unwrap();
        }
        other.clone_from(&a);
        let cloned = a.clone();
        for mut b in [fresh, other, cloned] {
            assert_eq!(b, a);
            let mut a = a.clone();
            // A late sample re-applies the whole kept history.
            let (t, z) = (ms(1850), Meters(a.estimate(ms(1850)).unwrap().distance.0));
            assert_eq!(
                a.measure(Source::Range, t, z),
                b.measure(Source::Range, t, z)
            );
            assert_eq!(b, a);
            assert_eq!(a.estimate(ms(2000)), b.estimate(ms(2000)));
        }
        // A shorter history compares by its valid entries only.
        let mut short = Tracker::new(a.cfg);
        short.clone_from(&Tracker::new(a.cfg));
        assert_eq!(short, Tracker::new(a.cfg));
        assert_ne!(short, a);
    }

    #[test]
    fn a_clone_copied_into_a_diverged_clone_is_exact() {
        // Two clones of one track write different entries into the same
        // history slots (in order, then re-filtered): a copy of either into
        // the other must carry every entry that differs.
        let a = converged();
        let cfg = *a.config();
        let z = |t: i64, n: f64| Meters(reading(&cfg, Source::Range, truth(t as f64 * 1e-3).0, n));
        let (mut b, mut c) = (a.clone(), a.clone());
        assert_eq!(
            b.measure(Source::Range, ms(2000), z(2000, 0.5)),
            Ok(Outcome::Accepted)
        );
        assert_eq!(
            c.measure(Source::Range, ms(2000), z(2000, -0.5)),
            Ok(Outcome::Accepted)
        );
        assert_ne!(b, c);
        b.clone_from(&c);
        assert_eq!(b, c);
        assert_eq!(
            c.measure(Source::Range, ms(1950), z(1950, 0.0)),
            Ok(Outcome::Refiltered)
        );
        b.clone_from(&c);
        assert_eq!(b, c);
        // The copy refilters as the original does.
        let mut d = a.clone();
        d.clone_from(&c);
        let (t, late) = (ms(1850), z(1850, 0.3));
        assert_eq!(
            c.measure(Source::Range, t, late),
            d.measure(Source::Range, t, late)
        );
        assert_eq!(c, d);
        assert_eq!(c.estimate(ms(2100)), d.estimate(ms(2100)));
    }

    #[test]
    fn gating_rejects_a_336_m_outlier() {
        let mut tr = converged();
        let before = tr.estimate(ms(1950)).unwrap();
        let out = tr.measure(Source::DroneCamera, ms(1950), Meters(336.0));
        assert_eq!(out, Ok(Outcome::Gated));
        assert_eq!(tr.counters().gated[Source::DroneCamera], 1);
        assert_eq!(tr.counters().gated[Source::Range], 0);
        let after = tr.estimate(ms(1950)).unwrap();
        assert_eq!(before, after, "a gated sample changes nothing");
        // The next honest sample is used as usual.
        let d = truth(2.0).0;
        assert_eq!(
            tr.measure(Source::Range, ms(2000), Meters(d)),
            Ok(Outcome::Accepted)
        );
    }

    #[test]
    fn persistent_disagreement_restarts_the_track() {
        let mut tr = converged();
        // The car is not where the track says (a second car, say): five
        // samples in a row outside the gate start a new track at the newest.
        for i in 0..4 {
            assert_eq!(
                tr.measure(Source::Range, ms(2000 + 10 * i), Meters(0.8)),
                Ok(Outcome::Gated)
            );
        }
        assert_eq!(
            tr.measure(Source::Range, ms(2040), Meters(0.8)),
            Ok(Outcome::Started)
        );
        assert_eq!(tr.counters().reinitialised, 1);
        // At the distance the RSU's 0.8 m implies (its readings are short).
        let d = 0.8 / (1.0 - SensorNoise::RANGE.short_fraction);
        assert!((tr.estimate(ms(2040)).unwrap().distance.0 - d).abs() < 1e-9);
    }

    #[test]
    fn a_distrusted_source_cannot_restart_the_track() {
        let mut tr = converged();
        // A drone camera reading 40 % long: gated, and its trust falls.
        for i in 0..3 {
            let d = truth((2000 + 10 * i) as f64 * 1e-3).0;
            assert_eq!(
                tr.measure(Source::DroneCamera, ms(2000 + 10 * i), Meters(1.4 * d)),
                Ok(Outcome::Gated)
            );
        }
        // An honest RSU sample ends that run; the drone is now distrusted.
        let d = truth(2.1).0;
        let z = reading(tr.config(), Source::Range, d, 0.0);
        assert_eq!(
            tr.measure(Source::Range, ms(2100), Meters(z)),
            Ok(Outcome::Accepted)
        );
        assert!(tr.trust()[Source::DroneCamera].health < 1.0);
        // Many more of its frames in a row: gated, never a new track.
        for i in 0..20 {
            let t = 2110 + 10 * i;
            let d = truth(t as f64 * 1e-3).0;
            assert_eq!(
                tr.measure(Source::DroneCamera, ms(t), Meters(1.4 * d)),
                Ok(Outcome::Gated),
                "frame {i}"
            );
        }
        assert_eq!(tr.counters().reinitialised, 0);
        // The track is still the RSU's car.
        let e = tr.estimate(ms(2300)).unwrap();
        assert!((e.distance.0 - truth(2.3).0).abs() < 0.1, "{e:?}");
        // A trusted source that disagrees as persistently still restarts it.
        for i in 0..5 {
            let out = tr.measure(Source::WheelchairCamera, ms(2310 + 10 * i), Meters(0.6));
            assert_eq!(
                out,
                Ok(if i < 4 {
                    Outcome::Gated
                } else {
                    Outcome::Started
                })
            );
        }
        assert_eq!(tr.counters().reinitialised, 1);
    }

    #[test]
    fn out_of_sequence_sample_is_refiltered_as_if_in_order() {
        // The same samples, one of them late, give the same estimate as in order.
        let samples: Vec<(i64, Source, f64)> = (0..12)
            .map(|i| {
                let t = i * 40;
                let s = if i % 3 == 0 {
                    Source::Range
                } else {
                    Source::WheelchairCamera
                };
                let cfg = TrackingConfig::default();
                let d = truth(t as f64 * 1e-3).0;
                (
                    t,
                    s,
                    reading(&cfg, s, d, 0.0) + 0.01 * ((i % 4) as f64 - 1.5),
                )
            })
            .collect();
        let mut in_order = Tracker::new(TrackingConfig::default());
        for &(t, s, d) in &samples {
            in_order.measure(s, ms(t), Meters(d)).unwrap();
        }
        let mut late = Tracker::new(TrackingConfig::default());
        let (held, rest): (Vec<_>, Vec<_>) = samples.iter().partition(|x| x.0 == 320);
        for &(t, s, d) in &rest {
            late.measure(s, ms(t), Meters(d)).unwrap();
        }
        let (t, s, d) = held[0];
        assert_eq!(late.measure(s, ms(t), Meters(d)), Ok(Outcome::Refiltered));
        assert_eq!(late.counters().refiltered[s], 1);
        let (a, b) = (
            in_order.estimate(ms(500)).unwrap(),
            late.estimate(ms(500)).unwrap(),
        );
        // Not bit-identical: a re-applied sample keeps the variance it was
        // first judged with (at the distance predicted then).
        assert!((a.distance.0 - b.distance.0).abs() < 1e-4, "{a:?} {b:?}");
        assert!((a.speed.0 - b.speed.0).abs() < 1e-3, "{a:?} {b:?}");
        assert!((a.sigma_distance.0 - b.sigma_distance.0).abs() < 1e-3);
        // Older than everything kept: a counted drop, the estimate unchanged.
        assert_eq!(
            late.measure(Source::Range, ms(-100), Meters(3.0)),
            Err(TrackError::TooLate)
        );
        assert_eq!(late.counters().too_late[Source::Range], 1);
        assert_eq!(late.estimate(ms(500)).unwrap(), b);
    }

    #[test]
    fn nan_and_negative_measurements_are_refused_and_counted() {
        let mut tr = converged();
        let before = tr.estimate(ms(2000)).unwrap();
        for bad in [f64::NAN, -0.5, f64::INFINITY, f64::NEG_INFINITY] {
            assert_eq!(
                tr.measure(Source::WheelchairCamera, ms(1990), Meters(bad)),
                Err(TrackError::BadValue)
            );
        }
        assert_eq!(tr.counters().bad_value[Source::WheelchairCamera], 4);
        assert_eq!(tr.estimate(ms(2000)).unwrap(), before);
        // No track starts on a bad value either.
        let mut fresh = Tracker::new(TrackingConfig::default());
        assert!(fresh
            .measure(Source::Range, ms(0), Meters(f64::NAN))
            .is_err());
        assert!(!fresh.has_track());
        assert_eq!(fresh.estimate(ms(0)), None);
    }

    #[test]
    fn uncertainty_grows_with_no_data_and_the_track_expires() {
        let tr = converged();
        let mut last = tr.estimate(ms(1900)).unwrap();
        for t in [1950, 2100, 2400, 2800] {
            let e = tr.estimate(ms(t)).unwrap();
            assert!(e.sigma_distance.0 > last.sigma_distance.0, "{t}: {e:?}");
            assert!(e.sigma_speed.0 > last.sigma_speed.0, "{t}: {e:?}");
            last = e;
        }
        // The danger is judged on a worst case that moves closer as σ grows.
        let near = tr.estimate(ms(1950)).unwrap().worst_case(2.0);
        let far = tr.estimate(ms(2800)).unwrap().worst_case(2.0);
        let plain = tr.estimate(ms(2800)).unwrap().kinematics();
        assert!(far.distance.0 < plain.distance.0 && far.speed.0 > plain.speed.0);
        assert!(near.distance.0 > far.distance.0);
        // Past max_coast_ms there is no estimate at all (WAIT).
        assert_eq!(tr.estimate(ms(1900 + 1001)), None);
    }

    #[test]
    fn a_biased_camera_loses_trust_and_weight_but_the_rsu_keeps_both() {
        let cfg = TrackingConfig::default();
        let mut tr = Tracker::new(cfg);
        let mut noise = Noise(11);
        // As in the recorded run: the RSU tracks the car from afar, the
        // camera detects it from 1.5 m on, with a focal length 30 % off.
        let mut events: Vec<(i64, Source)> = (0..30).map(|i| (i * 100, Source::Range)).collect();
        events.extend(
            (0..90)
                .map(|i| (5 + i * 33, Source::WheelchairCamera))
                .filter(|(t, _)| truth(*t as f64 * 1e-3).0 < 1.5),
        );
        events.sort();
        let mut worst = 0.0f64;
        let mut health_seen = 1.0f64;
        for (t, s) in events {
            let (d, _, _) = truth(t as f64 * 1e-3);
            let mut z = reading(&cfg, s, d, noise.next());
            if s == Source::WheelchairCamera {
                z *= 1.3;
            }
            tr.measure(s, ms(t), Meters(z)).unwrap();
            if t > 1000 {
                worst = worst.max((tr.estimate(ms(t)).unwrap().distance.0 - d).abs());
            }
            health_seen = health_seen.min(tr.trust()[Source::WheelchairCamera].health);
        }
        let cam = tr.trust()[Source::WheelchairCamera];
        let rsu = tr.trust()[Source::Range];
        assert!(cam.health < 0.1 && cam.nis_avg > 9.0, "camera {cam:?}");
        assert!(health_seen <= cam.health + 1e-12, "it stays down-weighted");
        assert!(rsu.health > 0.9, "rsu {rsu:?}");
        assert!(worst < 0.15, "the estimate stays near the truth: {worst}");
        let c = tr.counters();
        assert!(c.gated[Source::WheelchairCamera] >= 10, "{c:?}");
        assert_eq!(c.gated[Source::Range], 0, "{c:?}");
    }

    #[test]
    fn min_of_four_constants_are_the_order_statistics_of_a_normal() {
        // E and σ of the smallest of four N(0, 1) samples, by integrating
        // its density 4 φ(x) (1 - Φ(x))³ on a fine grid.
        let (h, mut cdf, mut prev) = (1e-4, 0.0f64, 0.0f64);
        let (mut m0, mut m1, mut m2) = (0.0, 0.0, 0.0);
        let phi = |x: f64| (-0.5 * x * x).exp() / (2.0 * core::f64::consts::PI).sqrt();
        for i in 0..160_000 {
            let x = -8.0 + i as f64 * h;
            let p = phi(x);
            cdf += 0.5 * (prev + p) * h;
            prev = p;
            let f = 4.0 * p * (1.0 - cdf).powi(3) * h;
            m0 += f;
            m1 += f * x;
            m2 += f * x * x;
        }
        let mean = m1 / m0;
        let sd = (m2 / m0 - mean * mean).sqrt();
        assert!((mean - MIN_OF_FOUR_MEAN).abs() < 1e-3, "{mean}");
        assert!((sd - MIN_OF_FOUR_SIGMA).abs() < 1e-3, "{sd}");
    }

    #[test]
    fn config_defaults_are_valid_and_nonsense_is_not() {
        assert!(TrackingConfig::default().is_valid());
        for bad in [
            TrackingConfig {
                jerk_psd: 0.0,
                ..TrackingConfig::default()
            },
            TrackingConfig {
                gate_nis: f64::NAN,
                ..TrackingConfig::default()
            },
            TrackingConfig {
                min_health: 0.0,
                ..TrackingConfig::default()
            },
            TrackingConfig {
                range: SensorNoise {
                    floor_m: 0.0,
                    ..SensorNoise::RANGE
                },
                ..TrackingConfig::default()
            },
        ] {
            assert!(!bad.is_valid(), "{bad:?}");
        }
    }
}
