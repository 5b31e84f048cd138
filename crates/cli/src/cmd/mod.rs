//! One module per subcommand: an `Args` struct for clap and a `run` returning the exit code.

mod load;
mod out;

/// The code version of this build: the package version and `git describe` of its checkout
/// (`build.rs`), as shards, summaries and logs record it.
pub use load::CODE_VERSION;
pub mod mc;
pub mod merge;
pub mod plan;
pub mod progress;
pub mod regress;
pub mod run;
pub mod sense;
pub mod sim;
pub mod sweep;
pub mod validate;
