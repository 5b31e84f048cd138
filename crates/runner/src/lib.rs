//! Orchestration: one closed-loop episode, its metrics, the Monte Carlo on rayon, sweeps and
//! the regression gate. The only crate that knows all others.

pub use phantasis_model as model;
pub use phantasis_planner as planner;
pub use phantasis_scenario as scenario;
pub use phantasis_sensor as sensor;
pub use phantasis_sim as sim;
