//! Whether a tracked vehicle on a crossing lane has shown its yield intention, for the
//! release of the lane's hypothetical object: Taş & Stiller 2018 deactivate the reserve once
//! the vehicle's yield intention "becomes clear by reducing its speed so that it can come to
//! full stop before colliding".
//!
//! Every sensor cycle, for each track on a crossing lane's approach side, its speed toward the
//! ego path `u` ([`crossing_speed`](crate::intention::crossing_speed)) is kept over the last `release_window_s` `W`. Once the
//! oldest kept speed is a full window old, its observed deceleration is
//!
//! ```text
//! a = (u(t - W) - u(t)) / W
//! ```
//!
//! A track **has braked** from the first cycle at which `a >= release_decel_mps2` and stays so
//! until `a <= -release_decel_mps2` (it speeds up again: its intention is no longer clear)
//! or it leaves the lane or the tracker. A vehicle that holds its speed never has, one that
//! brakes to a stop at its stop line has from the cycle its braking shows and keeps it while
//! it stands. The other half of the rule, that it can stop before the ego lane, is the
//! caller's (`hypothetical`). Deterministic: the state is a map by track id.

use std::collections::{BTreeMap, VecDeque};

use phantasis_model::time::{micros_to_secs, secs_to_micros};
use phantasis_model::{CrossingLane, Micros, OcclusionSettings, PathFrame, Track};

use crate::intention::crossing_tracks;

#[derive(Debug, Clone, PartialEq)]
struct Evidence {
    /// `(t, u)` of the cycles of the last window, oldest first.
    speeds: VecDeque<(Micros, f64)>,
    braked: bool,
}

/// The yield evidence of the tracks on crossing lanes.
#[derive(Debug, Clone, PartialEq)]
pub struct YieldEvidence {
    window_us: Micros,
    decel_mps2: f64,
    tracks: BTreeMap<u64, Evidence>,
}

impl YieldEvidence {
    /// No evidence yet, with the window and deceleration of `settings` (both must be
    /// positive).
    pub fn new(settings: &OcclusionSettings) -> Result<YieldEvidence, crate::SensorError> {
        crate::error::check_positive("occlusion.release_window_s", settings.release_window_s)?;
        crate::error::check_positive("occlusion.release_decel_mps2", settings.release_decel_mps2)?;
        Ok(YieldEvidence {
            window_us: secs_to_micros(settings.release_window_s),
            decel_mps2: settings.release_decel_mps2,
            tracks: BTreeMap::new(),
        })
    }

    /// One sensor cycle at `t_us`: every track on a crossing lane records its speed toward
    /// the ego path (`r_zone`, m, half the ego lane's width) and updates whether it has braked.
    pub fn update(
        &mut self,
        t_us: Micros,
        tracks: &[Track],
        lanes: &[CrossingLane],
        path: &dyn PathFrame,
        r_zone: f64,
    ) {
        let mut next = BTreeMap::new();
        for (track, u) in crossing_tracks(tracks, lanes, path, r_zone) {
            let mut e = self.tracks.remove(&track.id).unwrap_or(Evidence {
                speeds: VecDeque::new(),
                braked: false,
            });
            e.speeds.push_back((t_us, u));
            // Keep the newest speed that is at least a window old, and everything after it.
            while e
                .speeds
                .get(1)
                .is_some_and(|&(t, _)| t_us - t >= self.window_us)
            {
                e.speeds.pop_front();
            }
            if let Some(&(t0, u0)) = e.speeds.front() {
                if t_us - t0 >= self.window_us {
                    let a = (u0 - u) / micros_to_secs(t_us - t0);
                    if a >= self.decel_mps2 {
                        e.braked = true;
                    } else if a <= -self.decel_mps2 {
                        e.braked = false;
                    }
                }
            }
            next.insert(track.id, e);
        }
        self.tracks = next;
    }

    /// Whether track `id` has braked (module docs).
    pub fn has_braked(&self, id: u64) -> bool {
        self.tracks.get(&id).is_some_and(|e| e.braked)
    }
}
