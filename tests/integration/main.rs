//! wsan's integration tests, one module per behaviour.

mod changing;
mod config_files;
mod determinism;
mod energy;
mod extremes;
mod fire;
mod fleet;
mod golden;
mod layering;
mod movingai;
mod paper_scenario;
mod placed;
mod planners;
mod radio_flood;
mod reference;
mod robustness;
mod sim;
mod trace;
