//! The world wsan simulates, as plain data: the grid and its obstacles, the scenario file
//! and its validation, Moving AI maps, and virtual time. Pure: no I/O, no async.
//!
//! - [`cell`]: [`Cell`] in the paper's 1-based `[row, col]`, and the [`Grid`].
//! - [`scenario`]: the SPEC §7 TOML file, parsed into a validated [`Scenario`].
//! - [`movingai`]: `.map` and `.map.scen` files of the Moving AI benchmarks.
//! - [`time`]: [`SimTime`] nanoseconds and the one rounding rule from seconds.
//! - [`error`]: [`ConfigError`], located by file, line and column.
//!
//! ```
//! use wsan_model::{Cell, Scenario};
//! let s = Scenario::from_toml_str("[grid]\nrows = 20\ncols = 20\nobstacles = [[4, 5]]\n", "demo.toml")?;
//! assert_eq!(s.actors[0].start, Cell::new(10, 10));
//! assert!(s.grid.is_blocked(Cell::new(4, 5)));
//! # Ok::<(), wsan_model::ConfigError>(())
//! ```
#![warn(missing_docs)]

pub mod cell;
pub mod error;
pub mod movingai;
pub mod scenario;
pub mod time;

pub use cell::{Cell, Grid, MAX_CELLS};
pub use error::ConfigError;
pub use scenario::{
    ActorConfig, AlarmPolicy, AutomatonConfig, CornerConfig, FireConfig, FireModel, Fuel, Ignition,
    MapSource, Neighbourhood, PlannerKind, RadioConfig, RunConfig, Scenario, SensorConfig,
    TraceConfig, TraceDetail, Wind,
};
pub use time::SimTime;
