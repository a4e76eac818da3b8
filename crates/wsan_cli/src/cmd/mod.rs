//! One module per command, each a thin wrapper over library calls.

pub mod batch;
pub mod coverage;
pub mod fire;
pub mod plan;
pub mod plot;
pub mod render;
pub mod replay;
pub mod run;
pub mod schema;
pub mod shell;
pub mod verify;
