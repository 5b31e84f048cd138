//! The tracker: gating, nearest-neighbour association, a motion filter (the interacting
//! multiple model of [`imm`](crate::imm), or one constant-velocity Kalman filter), the
//! existence filter and the publication rule per track.
//!
//! One [`Tracker::update`] per sensor cycle:
//!
//! 1. **predict** every track to the cycle's time: the motion prediction over the elapsed
//!    time (for the IMM: mixing and the mode-matched predictions) and the existence
//!    prediction `p <- p_survive · p` (once per call, that is per sensor cycle);
//! 2. **gate**: a detection may update a track when the squared Mahalanobis distance of its
//!    position from the track's predicted position, on the position innovation covariance,
//!    is at most `gate_chi2` (9.21: chi-square, 2 dof, 99 %); for the IMM the predicted
//!    position and covariance are those of the moment-matched mixture of the mode-matched
//!    predictions;
//! 3. **associate** by greedy global nearest neighbour: all gated pairs sorted by distance
//!    (ties: the smaller track id, then the earlier detection), taken in that order when
//!    neither side is taken yet;
//! 4. **update** each associated track: Kalman update with the measured position and
//!    velocity (for the IMM: the mode-matched updates, the mode probabilities from the
//!    likelihoods, the combination), box from the detection, existence
//!    `p <- p·tp / (p·tp + (1-p)·fp)`;
//! 5. **miss** each unassociated track whose predicted centre is in view:
//!    `p <- p·(1-tp) / (p·(1-tp) + (1-p)·(1-fp))`; a track out of view keeps its predicted
//!    `p`; either keeps its motion prediction (and predicted mode probabilities);
//! 6. **birth** a track for each unassociated detection that is not near an existing track
//!    (its squared distance to every track exceeds `4 · gate_chi2`, twice the gate's radius,
//!    see [`BIRTH_EXCLUSION_FACTOR`]): state from the measurement with covariance `R` (for
//!    the IMM: both modes, with the chain's stationary mode probabilities), existence from
//!    `birth_prior` updated by this first detection; ids increase from 1 and are never
//!    reused. A detection near a track that it does not update is dropped;
//! 7. **publish** each track that meets the M-of-N rule of [`publish`](crate::publish) for
//!    the first time: [`Track::published_us`] is this cycle's time;
//! 8. **delete** tracks whose existence fell below `p_delete`; a published track also needs
//!    `delete_misses` missed cycles in a row (see [`crate::publish`]).
//!
//! `tp` and `fp` here are the *assumed* rates (`TrackerSettings::assumed_rates`, default the
//! sensor's true ones). The detections' `origin` is not read by any of these steps; it is
//! copied onto the track as a display of ground truth only.

use phantasis_model::time::micros_to_secs;
use phantasis_model::{
    Detection, DetectorRates, Micros, MotionModel, SensorSettings, Track, TrackerSettings,
};

use crate::error::{check_positive, check_range, SensorError};
use crate::existence::ExistenceModel;
use crate::kalman::{self, Covariance, State};
use crate::motion::{Motion, MotionFilter};
use crate::publish::{HitHistory, PublishRule};

/// A detection whose squared Mahalanobis distance to some track is at most this factor times
/// `gate_chi2` (within twice the gate's radius) and that updates no track starts no track
/// either: it is dropped. Without this, the 1 % of a real object's detections that fall just
/// outside its 99 % gate would each split off a second track that competes with the first.
pub const BIRTH_EXCLUSION_FACTOR: f64 = 4.0;

/// The multi-object tracker with existence estimation.
#[derive(Debug, Clone)]
pub struct Tracker {
    settings: TrackerSettings,
    assumed: DetectorRates,
    existence: ExistenceModel,
    motion: Motion,
    publish: PublishRule,
    pos_noise_m: f64,
    r: Covariance,
    tracks: Vec<Track>,
    /// The motion filter and hit history of each track, in the order of `tracks`.
    filters: Vec<TrackFilter>,
    next_id: u64,
    last_us: Option<Micros>,
}

/// What the tracker keeps of a track beyond its [`Track`]: the motion filter (for the IMM,
/// the mode-matched estimates behind the track's combined estimate) and the hit history of
/// the publication rule.
#[derive(Debug, Clone, Copy, PartialEq)]
struct TrackFilter {
    motion: MotionFilter,
    history: HitHistory,
}

impl Tracker {
    /// Validates the settings and builds an empty tracker.
    ///
    /// The sensor settings give the measurement noise and, unless `assumed_rates` is set,
    /// the rates the existence filter assumes. Rejects inconsistent rates, `p_survive`
    /// outside (0, 1], `birth_prior` outside (0, 1), `p_delete` outside [0, 1), a
    /// non-positive gate, negative noise settings, a steady model noisier than the
    /// maneuvering one (under the IMM), `mode_switch_p` outside (0, 1), a negative
    /// `motion_z`, a publication rule outside `1 <= publish_hits <= publish_cycles <= 32`,
    /// and zero measurement noise (the filter's covariance would be singular).
    pub fn new(
        settings: &TrackerSettings,
        sensor: &SensorSettings,
    ) -> Result<Tracker, SensorError> {
        sensor
            .rates
            .validate()
            .map_err(|source| SensorError::Rates {
                which: "sensor.rates",
                source,
            })?;
        let assumed = settings.assumed_rates.unwrap_or(sensor.rates);
        assumed.validate().map_err(|source| SensorError::Rates {
            which: "tracker.assumed_rates",
            source,
        })?;
        let ps = settings.p_survive;
        if !(ps.is_finite() && ps > 0.0 && ps <= 1.0) {
            return Err(SensorError::Setting {
                field: "tracker.p_survive",
                value: ps,
                reason: "is outside (0, 1]",
            });
        }
        let b = settings.birth_prior;
        if !(b.is_finite() && b > 0.0 && b < 1.0) {
            return Err(SensorError::Setting {
                field: "tracker.birth_prior",
                value: b,
                reason: "is outside (0, 1)",
            });
        }
        let d = settings.p_delete;
        if !(d.is_finite() && (0.0..1.0).contains(&d)) {
            return Err(SensorError::Setting {
                field: "tracker.p_delete",
                value: d,
                reason: "is outside [0, 1)",
            });
        }
        check_positive("tracker.gate_chi2", settings.gate_chi2)?;
        check_range(
            "tracker.accel_noise_mps2",
            settings.accel_noise_mps2,
            0.0,
            f64::MAX,
            "is negative",
        )?;
        check_range(
            "tracker.speed_std_mps",
            settings.speed_std_mps,
            0.0,
            f64::MAX,
            "is negative",
        )?;
        check_motion(settings)?;
        check_publication(settings)?;
        check_positive("sensor.pos_noise_m", sensor.pos_noise_m)?;
        check_positive("sensor.vel_noise_mps", sensor.vel_noise_mps)?;
        Ok(Tracker {
            settings: settings.clone(),
            assumed,
            existence: ExistenceModel::new(settings.p_survive, &assumed),
            motion: Motion::new(settings),
            publish: PublishRule::new(settings),
            pos_noise_m: sensor.pos_noise_m,
            r: kalman::measurement_noise(sensor.pos_noise_m, sensor.vel_noise_mps),
            tracks: Vec::new(),
            filters: Vec::new(),
            next_id: 1,
            last_us: None,
        })
    }

    /// The current tracks, sorted by id.
    pub fn tracks(&self) -> &[Track] {
        &self.tracks
    }

    /// The rates the existence filter assumes.
    pub fn assumed_rates(&self) -> &DetectorRates {
        &self.assumed
    }

    /// The validated settings.
    pub fn settings(&self) -> &TrackerSettings {
        &self.settings
    }

    /// Time of the latest update, µs (`None` before the first).
    pub fn time_us(&self) -> Option<Micros> {
        self.last_us
    }

    /// One sensor cycle at time `t_us` with the cycle's detections. `view(x, y)` says whether
    /// a point (m) is in the sensor's field of view this cycle (e.g.
    /// `&|x, y| detector.in_view(pose, x, y)`); only tracks in view are penalized for a miss.
    ///
    /// Rejects (and leaves the tracker unchanged on) a time before the previous update and a
    /// detection with a non-finite number.
    pub fn update(
        &mut self,
        t_us: Micros,
        detections: &[Detection],
        view: &dyn Fn(f64, f64) -> bool,
    ) -> Result<(), SensorError> {
        if let Some(last_us) = self.last_us {
            if t_us < last_us {
                return Err(SensorError::TimeBackwards { t_us, last_us });
            }
        }
        check_detections(detections)?;
        let dt_s = self.last_us.map_or(0.0, |last| micros_to_secs(t_us - last));
        self.last_us = Some(t_us);

        let mut predicted: Vec<MotionFilter> = self
            .filters
            .iter()
            .map(|f| self.motion.predict(&f.motion, dt_s))
            .collect();
        let gates: Vec<_> = predicted.iter().map(MotionFilter::estimate).collect();
        for track in &mut self.tracks {
            track.existence = self.existence.predict(track.existence);
            track.t_us = t_us;
        }

        let gate = self.settings.gate_chi2;
        let mut pairs = Vec::new();
        let mut near_a_track = vec![false; detections.len()];
        for (ti, g) in gates.iter().enumerate() {
            for (di, det) in detections.iter().enumerate() {
                if let Some(d2) =
                    kalman::position_distance2(&g.x, &g.p, det.x, det.y, self.pos_noise_m)
                {
                    if d2 <= gate {
                        pairs.push((d2, ti, di));
                    }
                    if d2 <= BIRTH_EXCLUSION_FACTOR * gate {
                        near_a_track[di] = true;
                    }
                }
            }
        }
        let (track_to_det, det_taken) = associate(pairs, gates.len(), detections.len());

        for (ti, track) in self.tracks.iter_mut().enumerate() {
            let filter = &mut self.filters[ti];
            match track_to_det[ti] {
                Some(di) => {
                    let det = &detections[di];
                    let z = State::new(det.x, det.y, det.vx, det.vy);
                    predicted[ti] = predicted[ti].update(&z, &self.r);
                    track.existence = self.existence.detected(track.existence);
                    track.length = det.length;
                    track.width = det.width;
                    track.heading = det.heading;
                    track.last_detected_us = t_us;
                    track.detections = track.detections.saturating_add(1);
                    track.origin = det.origin;
                }
                None => {
                    if view(gates[ti].x[0], gates[ti].x[1]) {
                        track.existence = self.existence.missed(track.existence);
                    }
                }
            }
            filter.motion = predicted[ti];
            filter.history = filter.history.next(track_to_det[ti].is_some());
            store(track, filter, &self.publish, t_us);
        }

        let unexplained = |&(di, _): &(usize, &Detection)| !det_taken[di] && !near_a_track[di];
        for (_, det) in detections.iter().enumerate().filter(unexplained) {
            let mut track = Track {
                id: self.next_id,
                existence: self.existence.detected(self.settings.birth_prior),
                x: 0.0,
                y: 0.0,
                vx: 0.0,
                vy: 0.0,
                covariance: [[0.0; 4]; 4],
                length: det.length,
                width: det.width,
                heading: det.heading,
                t_us,
                born_us: t_us,
                last_detected_us: t_us,
                detections: 1,
                maneuver_p: None,
                published_us: None,
                origin: det.origin,
            };
            let filter = TrackFilter {
                motion: self
                    .motion
                    .birth(&State::new(det.x, det.y, det.vx, det.vy), &self.r),
                history: HitHistory::born(),
            };
            store(&mut track, &filter, &self.publish, t_us);
            self.tracks.push(track);
            self.filters.push(filter);
            self.next_id += 1;
        }

        let p_delete = self.settings.p_delete;
        let misses = self.settings.delete_misses;
        let keep: Vec<bool> = self
            .tracks
            .iter()
            .zip(&self.filters)
            .map(|(t, f)| {
                t.existence >= p_delete
                    || (t.published_us.is_some()
                        && misses > 0
                        && f.history.hits_in_last(misses) > 0)
            })
            .collect();
        let mut kept = keep.iter();
        self.tracks.retain(|_| kept.next() == Some(&true));
        let mut kept = keep.iter();
        self.filters.retain(|_| kept.next() == Some(&true));
        Ok(())
    }
}

/// Greedy global nearest neighbour over gated `(distance², track, detection)` pairs:
/// ascending distance, ties broken by track index then detection index. Returns each track's
/// detection and whether each detection was taken.
fn associate(
    mut pairs: Vec<(f64, usize, usize)>,
    n_tracks: usize,
    n_detections: usize,
) -> (Vec<Option<usize>>, Vec<bool>) {
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
    let mut track_to_det = vec![None; n_tracks];
    let mut det_taken = vec![false; n_detections];
    for (_, ti, di) in pairs {
        if track_to_det[ti].is_none() && !det_taken[di] {
            track_to_det[ti] = Some(di);
            det_taken[di] = true;
        }
    }
    (track_to_det, det_taken)
}

fn check_detections(detections: &[Detection]) -> Result<(), SensorError> {
    for (index, d) in detections.iter().enumerate() {
        let fields = [
            ("x", d.x),
            ("y", d.y),
            ("vx", d.vx),
            ("vy", d.vy),
            ("length", d.length),
            ("width", d.width),
            ("heading", d.heading),
        ];
        if let Some((field, value)) = fields.into_iter().find(|(_, v)| !v.is_finite()) {
            return Err(SensorError::NonFiniteDetection {
                index,
                field,
                value,
            });
        }
    }
    Ok(())
}

/// The motion settings: noises not negative (checked with the others), the steady model
/// not noisier than the maneuvering one under the IMM, a switch probability in (0, 1), a
/// significance threshold not negative.
fn check_motion(settings: &TrackerSettings) -> Result<(), SensorError> {
    let steady = settings.steady_accel_noise_mps2;
    check_range(
        "tracker.steady_accel_noise_mps2",
        steady,
        0.0,
        f64::MAX,
        "is negative",
    )?;
    if settings.motion_model == MotionModel::Imm && steady > settings.accel_noise_mps2 {
        return Err(SensorError::Setting {
            field: "tracker.steady_accel_noise_mps2",
            value: steady,
            reason: "is above tracker.accel_noise_mps2 (the maneuvering model's)",
        });
    }
    // (0, 1) as a closed range: the smallest normal number to the largest double below 1.
    check_range(
        "tracker.mode_switch_p",
        settings.mode_switch_p,
        f64::MIN_POSITIVE,
        1.0 - f64::EPSILON / 2.0,
        "is outside (0, 1)",
    )?;
    check_range(
        "tracker.motion_z",
        settings.motion_z,
        0.0,
        f64::MAX,
        "is negative",
    )?;
    check_range(
        "tracker.presence_z",
        settings.presence_z,
        0.0,
        f64::MAX,
        "is negative",
    )
}

/// `1 <= publish_hits <= publish_cycles <= 32`, `delete_misses <= 32`.
fn check_publication(settings: &TrackerSettings) -> Result<(), SensorError> {
    let (m, n) = (settings.publish_hits, settings.publish_cycles);
    let max = TrackerSettings::MAX_PUBLISH_CYCLES;
    let problem = if !(1..=max).contains(&n) {
        Some(("tracker.publish_cycles", n, "is outside [1, 32]"))
    } else if settings.delete_misses > max {
        Some((
            "tracker.delete_misses",
            settings.delete_misses,
            "is outside [0, 32]",
        ))
    } else if !(1..=n).contains(&m) {
        Some((
            "tracker.publish_hits",
            m,
            "is outside [1, tracker.publish_cycles]",
        ))
    } else {
        None
    };
    match problem {
        Some((field, value, reason)) => Err(SensorError::Setting {
            field,
            value: value as f64,
            reason,
        }),
        None => Ok(()),
    }
}

/// Writes a track's estimate and mode probability from its filter, and publishes it at
/// `t_us` when it meets the rule for the first time.
fn store(track: &mut Track, filter: &TrackFilter, rule: &PublishRule, t_us: Micros) {
    let g = filter.motion.estimate();
    track.x = g.x[0];
    track.y = g.x[1];
    track.vx = g.x[2];
    track.vy = g.x[3];
    track.covariance = std::array::from_fn(|i| std::array::from_fn(|j| g.p[(i, j)]));
    track.maneuver_p = filter.motion.maneuver_p();
    if track.published_us.is_none() && rule.met(filter.history) {
        track.published_us = Some(t_us);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn association_takes_the_nearest_pairs_first() {
        // Track 0 is nearest to detection 1, track 1 then only to detection 0; a plain
        // "each track takes its nearest" would give both detection 1.
        let pairs = vec![
            (0.5, 0, 1),
            (1.0, 0, 0),
            (0.8, 1, 1),
            (4.0, 1, 0),
            (2.0, 2, 1),
        ];
        let (t2d, taken) = associate(pairs, 3, 3);
        assert_eq!(t2d, vec![Some(1), Some(0), None]);
        assert_eq!(taken, vec![true, true, false]);
        // Equal distances: the smaller track index wins, then the earlier detection.
        let (t2d, _) = associate(vec![(1.0, 1, 0), (1.0, 0, 0)], 2, 1);
        assert_eq!(t2d, vec![Some(0), None]);
        let (t2d, _) = associate(vec![(1.0, 0, 1), (1.0, 0, 0)], 1, 2);
        assert_eq!(t2d, vec![Some(0)]);
    }

    #[test]
    fn a_detection_just_outside_the_gate_neither_updates_nor_splits_the_track() {
        let sensor = SensorSettings::default();
        let mut tracker = Tracker::new(&TrackerSettings::default(), &sensor).unwrap();
        let at = |x: f64| Detection {
            x,
            y: 0.0,
            vx: 0.0,
            vy: 0.0,
            length: 4.5,
            width: 1.8,
            heading: 0.0,
            origin: phantasis_model::Origin::Real(1),
        };
        let all = |_: f64, _: f64| true;
        for k in 0..10 {
            tracker.update(k * 100_000, &[at(20.0)], &all).unwrap();
        }
        // After exact hits the position variance is at most R (0.09 m²) plus a little
        // process noise, so S lies in [0.09, 0.19] m² per axis: the 99 % gate's radius
        // √(9.21 S) is within [0.91, 1.32] m and twice it within [1.82, 2.65] m.
        let p_before = tracker.tracks()[0].existence;
        tracker.update(1_000_000, &[at(21.6)], &all).unwrap();
        assert_eq!(
            tracker.tracks().len(),
            1,
            "no second track from a gate outlier"
        );
        let (tp, fp, ps) = (sensor.rates.tp, sensor.rates.fp, 0.99);
        let pred = ps * p_before;
        let missed = pred * (1.0 - tp) / (pred * (1.0 - tp) + (1.0 - pred) * (1.0 - fp));
        assert!((tracker.tracks()[0].existence - missed).abs() < 1e-12);
        assert!(
            (tracker.tracks()[0].x - 20.0).abs() < 1e-9,
            "the outlier did not update it"
        );
        // Beyond twice the gate a detection starts a new track.
        tracker.update(1_100_000, &[at(23.5)], &all).unwrap();
        let ids: Vec<u64> = tracker.tracks().iter().map(|t| t.id).collect();
        assert_eq!(ids, vec![1, 2]);
    }

    #[test]
    fn invalid_settings_are_rejected_with_their_field() {
        let sensor = SensorSettings::default();
        let bad = |f: fn(&mut TrackerSettings)| {
            let mut s = TrackerSettings::default();
            f(&mut s);
            Tracker::new(&s, &sensor).unwrap_err()
        };
        assert!(matches!(
            bad(|s| s.p_survive = 1.2),
            SensorError::Setting {
                field: "tracker.p_survive",
                ..
            }
        ));
        assert!(matches!(
            bad(|s| s.birth_prior = 1.0),
            SensorError::Setting {
                field: "tracker.birth_prior",
                ..
            }
        ));
        assert!(matches!(
            bad(|s| s.p_delete = f64::NAN),
            SensorError::Setting {
                field: "tracker.p_delete",
                ..
            }
        ));
        let field_of = |e: SensorError| match e {
            SensorError::Setting { field, .. } => field,
            other => panic!("{other}"),
        };
        type Edit = fn(&mut TrackerSettings);
        let cases: [(Edit, &str); 8] = [
            (
                |s| s.steady_accel_noise_mps2 = 3.5,
                "tracker.steady_accel_noise_mps2",
            ),
            (
                |s| s.steady_accel_noise_mps2 = -0.1,
                "tracker.steady_accel_noise_mps2",
            ),
            (|s| s.mode_switch_p = 0.0, "tracker.mode_switch_p"),
            (|s| s.motion_z = -1.0, "tracker.motion_z"),
            (|s| s.presence_z = -1.0, "tracker.presence_z"),
            (|s| s.publish_hits = 0, "tracker.publish_hits"),
            (|s| s.publish_hits = 4, "tracker.publish_hits"),
            (
                |s| {
                    s.publish_cycles = 33;
                    s.publish_hits = 2;
                },
                "tracker.publish_cycles",
            ),
        ];
        for (f, field) in cases {
            assert_eq!(field_of(bad(f)), field);
        }
        // The steady model's noise is unused by the single filter.
        let cv = TrackerSettings {
            motion_model: MotionModel::Cv,
            steady_accel_noise_mps2: 3.5,
            ..TrackerSettings::default()
        };
        assert!(Tracker::new(&cv, &sensor).is_ok());
        let err = bad(|s| {
            s.assumed_rates = Some(DetectorRates {
                tp: 0.9,
                fp: 0.3,
                tn: None,
                fn_: Some(0.2),
            })
        });
        assert!(matches!(
            &err,
            SensorError::Rates {
                which: "tracker.assumed_rates",
                ..
            }
        ));
        let quiet = SensorSettings {
            pos_noise_m: 0.0,
            ..SensorSettings::default()
        };
        assert!(matches!(
            Tracker::new(&TrackerSettings::default(), &quiet),
            Err(SensorError::Setting {
                field: "sensor.pos_noise_m",
                ..
            })
        ));
    }
}
