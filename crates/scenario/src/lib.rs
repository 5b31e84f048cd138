//! Scenario files of phantasis: the TOML format, its validation and its randomized draws.
