//! The world a run changes, as pure functions of the scenario and seeded draws, below the
//! kernel and unit-tested without a runtime.
//!
//! - [`rng`]: one ChaCha key per purpose from the seed, and counter-addressed streams, so
//!   every draw is a function of what it decides.
//! - [`cell`]: [`CellFire`], a cell's fire state in one byte, read by the kernel, the run
//!   summary and the trace view alike.
//! - [`fire`]: the [`World`]: what each world event (ignition, spread, burn-out, sampling,
//!   a sensor's death) changes and schedules next; each fire model a type behind one trait
//!   (`fire/model.rs`), in a file of its own.
//! - [`fuel`]: which cells can burn.
//! - [`coverage`]: where the sensors stand and how well their sensing discs cover the domain.
//! - [`radio_graph`]: who hears whom among sensors that stand anywhere.
//! - [`par`]: work split over threads without changing its result.
//!
//! ```
//! use wsan_model::Scenario;
//! let scn = Scenario::from_toml_str(
//!     "[grid]\nrows = 3\ncols = 3\nobstacles = [[1, 2]]\n[fire]\nmodel = \"automaton\"\nfuel_density = 1.0\n",
//!     "demo.toml",
//! )?;
//! let fuel = wsan_world::fuel(&scn, scn.seed);
//! assert_eq!(fuel.iter().filter(|f| **f).count(), 8, "every cell but the obstacle");
//! # Ok::<(), wsan_model::ConfigError>(())
//! ```
#![warn(missing_docs)]

pub mod cell;
pub mod coverage;
pub mod energy;
pub mod fire;
mod lists;
pub mod par;
pub mod radio_graph;
pub mod rng;
mod sensing;

pub use cell::{CellFire, Phase};
pub use energy::{Batteries, Spend, Totals};
pub use fire::{Cause, Effects, Happened, News, World, WorldEvent};
pub use lists::{CellStarts, Lists};
pub use radio_graph::RadioGraph;
pub use sensing::stands_in;

use wsan_model::Scenario;

/// Which cells hold fuel, row-major: for the automaton, drawn per cell with the fuel
/// density from the seed (one draw per cell, obstacles included, so the map stays aligned)
/// or read from the fuel map; for Rothermel's every cell if its fuel burns; for the other
/// models every cell. Obstacles never do.
pub fn fuel(scn: &Scenario, seed: u64) -> Vec<bool> {
    fire::fuel_of(&*fire::model::for_scenario(scn), scn, seed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fuel_follows_the_density_and_the_seed() {
        let text =
            "[grid]\nrows = 40\ncols = 40\n[fire]\nmodel = \"automaton\"\nfuel_density = 0.3\n";
        let scn = Scenario::from_toml_str(text, "t.toml").expect("valid");
        let a = fuel(&scn, 1);
        assert_eq!(a, fuel(&scn, 1));
        assert_ne!(a, fuel(&scn, 2));
        let n = a.iter().filter(|f| **f).count();
        assert!((380..580).contains(&n), "{n} of 1600 at 0.3");
        let none =
            Scenario::from_toml_str("[grid]\nrows = 4\ncols = 4\n", "t.toml").expect("valid");
        assert!(fuel(&none, 9).iter().all(|f| *f));
    }
}
