//! Validates scenario files and prints one nominal and three drawn instances of each.
//!
//! `cargo run -p phantasis-scenario --example check -- scenarios/*.toml`

use rand::SeedableRng;

fn main() {
    for path in std::env::args().skip(1) {
        match phantasis_scenario::Scenario::load(path.as_ref()) {
            Ok(scenario) => {
                let nominal = scenario.nominal();
                println!(
                    "{path}: {} (hash {}), suspect real in the nominal instance: {}",
                    scenario.name(),
                    scenario.content_hash(),
                    nominal.suspect.real
                );
                let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
                for _ in 0..3 {
                    let instance = scenario.draw(&mut rng);
                    println!(
                        "  real {:5} drawn {:?}",
                        instance.suspect.real, instance.drawn
                    );
                }
            }
            Err(err) => eprintln!("{err}"),
        }
    }
}
