//! The closed loop: one episode, its metrics, its seeds and random streams, its MCAP log and
//! its path-time figure. Batches of episodes (Monte Carlo, sweeps, shards, the regression
//! gate) are the `phantasis-batch` crate's, built on this one.
//!
//! Key design decision: the episode is one short, visible loop ([`episode::episode`]) that
//! folds pure steps (`sim::step`, `planner::plan`, the tracker's update) over integer time and
//! yields records ([`frame`]); metrics ([`metrics`]), the replans' wall-clock solve times
//! ([`replan_times`]) and logs are functions of those records
//! and never feed back into the loop. Randomness is explicit ([`seeds`]): a run's seed comes
//! from (base seed, scenario name, run index), and the world's and the sensor's draws come
//! from separate streams, so plans are compared on common random numbers, and a run is a
//! function of (scenario, plan, seed) alone: [`replay`] runs it again, e.g. for its log.
//!
//! What a person sees of a run is made from its records too: [`events`] (the moments that
//! matter: collision, suspect confirmed, track lost, plan Z by reason), [`log_scene`] (the
//! static scene and the crossing lanes' hypothetical cars in the plane), [`logging`] (the
//! MCAP log), [`figure`] (the path-time figure) and [`meaning`] (what the plan letters and
//! the suspect mean in a scenario, for every legend).

pub mod diagnostics;
pub mod episode;
pub mod error;
pub mod events;
pub mod figure;
pub mod frame;
pub mod log_scene;
pub mod logging;
pub mod meaning;
pub mod metrics;
pub mod replan_times;
pub mod replay;
pub mod seeds;

pub use episode::{episode, Driver};
pub use error::RunError;
pub use phantasis_model as model;
pub use phantasis_planner as planner;
pub use phantasis_scenario as scenario;
pub use phantasis_sensor as sensor;
pub use phantasis_sim as sim;
pub use replay::{draw_instance, drive, replay_mcap};
