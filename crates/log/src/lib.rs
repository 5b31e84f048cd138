//! MCAP logs of episodes with Foxglove's well-known schemas, so that a log opens in Foxglove
//! or Lichtblick with no configuration. It will own the writer, the channel layout and the
//! metadata that reproduces a run.
