//! The world wsan simulates, as plain data: the grid and its obstacles, the scenario file
//! and its validation, Moving AI maps, virtual time, and the work and memory a run will
//! need. Pure: no I/O, no async.
//!
//! - [`budget`]: the memory and work a run will need, and the budget it must fit.
//! - [`cell`]: [`Cell`] in the paper's 1-based `[row, col]`, and the [`Grid`].
//! - [`scenario`]: the scenario file, parsed into a validated [`Scenario`].
//! - [`movingai`]: `.map` and `.map.scen` files of the Moving AI benchmarks.
//! - [`raster`]: ESRI ASCII grids (`.asc`) of fuel, vegetation and elevation.
//! - [`rothermel`]: Rothermel's surface fire on the standard fuel models, as BehavePlus
//!   computes it.
//! - [`time`]: [`SimTime`] nanoseconds, the one rounding rule from seconds, the clock's range.
//! - [`error`]: [`ConfigError`], located by file, line, column and dotted key.
//! - [`stats`]: mean, standard deviation and the Student-t interval of some numbers.
//! - [`text`]: escaping what reaches a terminal (control characters, long excerpts).
//!
//! ```
//! use wsan_model::{Cell, Scenario};
//! let s = Scenario::from_toml_str("[grid]\nrows = 20\ncols = 20\nobstacles = [[4, 5]]\n", "demo.toml")?;
//! assert_eq!(s.actors[0].start, Cell::new(10, 10));
//! assert!(s.grid.is_blocked(Cell::new(4, 5)));
//! # Ok::<(), wsan_model::ConfigError>(())
//! ```
#![warn(missing_docs)]

pub mod budget;
pub mod cell;
pub mod error;
pub mod movingai;
pub mod raster;
pub mod rothermel;
pub mod scenario;
pub mod schema;
pub mod stats;
pub mod text;
pub mod time;

pub use cell::{Cell, Grid, MAX_CELLS};
pub use error::ConfigError;
pub use scenario::{
    crossing_ns, to_aj, to_j, ActorConfig, AlarmPolicy, AlexandridisConfig, Attojoules,
    AutomatonConfig, CornerConfig, Deployment, DeploymentConfig, DispatchConfig, DispatchPolicy,
    Ellipse, EnergyConfig, EnergyModel, FireConfig, FireModel, FireSpec, Fuel, GridChange,
    Ignition, Knowledge, KnownMap, Landscape, MapSource, Neighbourhood, NoFire, PlannerKind,
    RadialConfig, RadioConfig, RothermelConfig, RothermelFuel, RunConfig, Scenario, SensorConfig,
    StopWhen, TraceConfig, TraceDetail, Wind,
};
pub use time::SimTime;
