//! One module per subcommand: an `Args` struct for clap and a `run` returning the exit code.

pub mod plan;
pub mod validate;
