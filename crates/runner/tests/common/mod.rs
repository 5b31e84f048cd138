//! What the runner's tests share: the shipped scenarios and one closed-loop episode's
//! metrics.

#![allow(dead_code)]

use std::path::Path;

use phantasis_runner::metrics::Metrics;
use phantasis_runner::model::Policy;
use phantasis_runner::scenario::Scenario;

/// Runs of the stand-in's batches; runs `0..RUNS/2` have a phantom suspect, the rest a real one.
pub const RUNS: u64 = 10;

/// A shipped scenario by name.
pub fn scenario(name: &str) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(format!("{name}.toml"));
    Scenario::load(&path).expect("shipped scenario validates")
}

/// The text of a 4 s scenario of a stopped car 4 m long centred at `s_m` on the ego's
/// lane, real with probability `p_real`, the ego at 10 m/s, a detector with `tp` and
/// fp = 0.5, and `tracker` lines added to `[tracker]`.
pub fn stopped_car(s_m: f64, p_real: f64, tp: f64, tracker: &str) -> String {
    format!(
        r#"name = "stopped_car"

[episode]
duration_s = 4.0

[ego]
desired_speed_mps = 10.0

[sensor]
tp = {tp:?}
fp = 0.5

[tracker]
{tracker}

[suspect]
id = 1
p_real = {p_real:?}
ghost_duration_s = 3.0
s_m = {s_m:?}
d_m = 0.0
length_m = 4.0
width_m = 1.8
speed = {{ kind = "stopped" }}
lateral = {{ kind = "keep" }}
"#
    )
}

/// The metrics of one closed-loop episode of `s` at `seed` driven by `policy`.
pub fn closed_loop(s: &Scenario, policy: Policy, seed: u64) -> Metrics {
    let instance = phantasis_runner::draw_instance(s, seed);
    let record = phantasis_runner::episode(
        &instance,
        phantasis_runner::Driver::Planner(policy),
        seed,
        &mut phantasis_runner::planner::Workspace::default(),
    )
    .expect("episode runs");
    phantasis_runner::metrics::compute(&instance, &record)
}
