//! One module per subcommand: its clap arguments and its `run`.

pub mod batch;
pub mod bench;
pub mod hand;
pub mod manipulate;
pub mod plan;
pub mod quality;
pub mod reconstruct;
pub mod run;
pub mod views;
