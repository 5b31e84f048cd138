//! The perception side: the phantom-injecting detector, the existence filter and tracker,
//! and the prediction of tracks into the planner's object list.
//!
//! ```text
//! truths (sim) ──> Detector::observe ──> detections ──> Tracker::update ──> tracks
//!                      (tp, fp, clutter, noise)   (gate, GNN, IMM, existence, M of N)
//!                                                              │
//!                 predict_objects (published tracks) ──> Vec<ObjectPrediction> (planner)
//! ```
//!
//! The crate knows nothing of the simulator: the caller hands the detector the sensor's
//! pose (at the ego's front bumper, along its heading) and a list of [`TruthObject`]s (real
//! objects currently in the world and phantom sources currently active), and hands the
//! prediction a [`PathFrame`](phantasis_model::PathFrame) for the ego's reference path.
//!
//! # Key design decision: the origin rides along, it is never read
//!
//! Every [`Detection`] carries its hidden [`Origin`] — which real object, which phantom
//! source, or clutter — because the metrics need to know what the sensor really saw. That
//! knowledge would make the problem trivial, so nothing downstream of the detector decides
//! with it: gating, association, the Kalman filter and the existence filter read only the
//! measured numbers, and the prediction for the planner reads only the tracks' estimates. A
//! [`Track`] copies the origin of the detection that created or last updated it, as ground
//! truth for teaching displays (a log viewer can colour a ghost track red); a test feeds the
//! tracker the same detections with shuffled origins and checks that every estimate is
//! unchanged.
//!
//! # What reaches the planner, and how it moves
//!
//! Three decisions keep perception artefacts from deciding the closed loop's numbers:
//!
//! - **Motion by an interacting multiple model** ([`imm`]): a steady model (0.3 m/s²) that
//!   averages a standing object's velocity noise away, and a maneuvering one (3 m/s²) that
//!   keeps a lead braking at 8 m/s² inside its gate, weighed per cycle by their likelihoods.
//!   A track exposes the maneuvering model's probability.
//! - **Track management by M of N** ([`publish`]): a track reaches the planner once it was
//!   detected in 2 of its last 3 cycles, so a one-cycle clutter report never does.
//! - **Prediction of significant motion only** ([`predict`]): a speed within `motion_z`
//!   standard deviations of 0 is noise, and the object is predicted standing; a moving one
//!   is extrapolated with the std of the linear extrapolation from its own covariance.
//!
//! Each has a setting that restores the tracker before it (`motion_model = "cv"`,
//! `publish_hits = publish_cycles = 1`, `prediction = "extrapolate"`), bit for bit, for
//! ablations.
//!
//! # Assumed versus true rates
//!
//! The detector draws with the *true* rates of
//! [`SensorSettings::rates`](phantasis_model::SensorSettings); the existence filter updates
//! with the *assumed* rates of
//! [`TrackerSettings::assumed_rates`](phantasis_model::TrackerSettings), which default to the
//! true ones. Keeping them apart lets a scenario study model mismatch: a tracker that
//! believes ghosts are rarer than they are confirms them too early. With matched rates the
//! existence probability is calibrated by construction; the tests check the filter against
//! its closed form in odds, `o_k = o_0 · (tp/fp)^hits · ((1-tp)/(1-fp))^misses` when
//! `p_survive = 1`.
//!
//! # Limited visibility and intentions
//!
//! [`Detector::with_occluders`] adds boxes that block the line of sight
//! ([`visibility`]: nothing behind them is reported, and tracks behind them are not
//! penalized for a miss). [`hypothetical`] places hypothetical vehicles where the sensor
//! cannot see (Taş & Stiller 2018): where a hidden crossing lane meets the visible field,
//! released once a car on the lane shows by braking that it yields ([`release`]), and at the
//! end of the visible part of the ego's own path ([`sight`]). [`intention`] estimates whether
//! a tracked crossing vehicle goes or yields from its deceleration, and [`conflict`] hands the
//! nearest such vehicle to the planner as a crossing conflict. The stateful parts (the
//! intention's log-odds, the observed braking, the view's recent ends) are updated once per
//! sensor cycle; the rest are pure functions of the tracks and the geometry. The planner
//! decides what they mean per policy.
//!
//! # Reproducibility
//!
//! All randomness comes from the RNG passed to [`Detector::observe`], drawn in a fixed,
//! documented order (see [`detector`]); the tracker and the prediction are deterministic,
//! with association ties broken by track id and detection order.

pub mod conflict;
pub mod detector;
pub mod error;
pub mod existence;
pub mod hypothetical;
pub mod imm;
pub mod intention;
pub mod kalman;
mod motion;
pub mod predict;
pub mod publish;
pub mod release;
pub mod sight;
pub mod tracker;
pub mod visibility;

pub use conflict::{nearest_conflict, ConflictScene};
pub use detector::{Detector, View};
pub use error::SensorError;
pub use existence::ExistenceModel;
pub use hypothetical::{hypothetical_objects, lane_state, EgoOnPath, LaneState, Scene};
pub use intention::IntentionFilter;
pub use phantasis_model::{Detection, Origin, SensorPose, Track, TruthObject};
pub use predict::predict_objects;
pub use release::YieldEvidence;
pub use sight::{path_sight_end, SightHistory};
pub use tracker::Tracker;

/// What the unit tests of several modules share.
#[cfg(test)]
mod test_support {
    use phantasis_model::{PathFrame, Track};

    /// A car on the cross street at s = 61.75 m (traffic from the left), its centre `y` m out,
    /// driving toward the path at `toward_mps`, 4.5 m long along its lane; born, detected five
    /// times and published at t = 0, with a zero covariance.
    pub fn crossing_car(id: u64, existence: f64, y: f64, toward_mps: f64) -> Track {
        Track {
            id,
            existence,
            x: 61.75,
            y,
            vx: 0.0,
            vy: -toward_mps,
            covariance: [[0.0; 4]; 4],
            length: 4.5,
            width: 1.8,
            heading: -std::f64::consts::FRAC_PI_2,
            t_us: 0,
            born_us: 0,
            last_detected_us: 0,
            detections: 5,
            maneuver_p: None,
            published_us: Some(0),
            origin: phantasis_model::Origin::Real(1),
        }
    }

    /// A straight path along +x: path and plane coordinates coincide.
    pub struct Straight;

    impl PathFrame for Straight {
        fn to_path(&self, x: f64, y: f64) -> (f64, f64) {
            (x, y)
        }
        fn heading_at(&self, _s: f64) -> f64 {
            0.0
        }
        fn to_plane(&self, s: f64, d: f64) -> (f64, f64) {
            (s, d)
        }
    }
}
