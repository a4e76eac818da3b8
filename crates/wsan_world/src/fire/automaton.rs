//! `automaton`: each burning cell tries each neighbour once, `spread_s` after it caught,
//! with a seeded chance biased by the wind; fuel drawn per cell or read from a map.

use wsan_model::time::after;
use wsan_model::{AutomatonConfig, Fuel, Neighbourhood, Scenario, SimTime};

use super::model::{Land, Model};
use super::{Effects, WorldEvent, MOORE, VON_NEUMANN};
use crate::rng::{Purpose, Streams};

#[derive(Debug)]
pub(crate) struct Automaton(AutomatonConfig);

impl Automaton {
    pub fn new(a: &AutomatonConfig) -> Self {
        Automaton(a.clone())
    }
}

impl Model for Automaton {
    /// Drawn per cell with the fuel density from the seed (one draw per cell, obstacles
    /// included, so the map stays aligned), or read from the fuel map.
    fn fuel(&self, scn: &Scenario, seed: u64) -> Vec<bool> {
        let n = scn.grid.len();
        match &self.0.fuel {
            Fuel::Density(p) => {
                let mut d = Streams::new(seed).stream(Purpose::FUEL, 0, 0);
                (0..n).map(|_| d.chance(*p)).collect()
            }
            Fuel::Map { fuel, .. } => fuel.clone(),
        }
    }

    fn offsets(&self) -> &'static [(i32, i32)] {
        match self.0.neighbourhood {
            Neighbourhood::VonNeumann => &VON_NEUMANN,
            Neighbourhood::Moore => &MOORE,
        }
    }

    fn ignited(&self, _: &Land<'_>, t: SimTime, i: u32, fx: &mut dyn Effects) -> Option<SimTime> {
        if let Some(at) = after(t, self.0.spread_ns) {
            for dir in 0..self.offsets().len() as u8 {
                fx.schedule(at, WorldEvent::Spread { from: i, dir });
            }
        }
        Some(self.0.burn_ns)
    }

    fn catches(&self, land: &Land<'_>, from: u32, dir: u8, (dr, dc): (i32, i32), to: u32) -> bool {
        if !land.cells[from as usize].is_burning() || !land.cells[to as usize].can_ignite() {
            return false;
        }
        let a = &self.0;
        let p = a.wind.map_or(a.spread_probability, |w| {
            w.bias(a.spread_probability, dr, dc)
        });
        land.streams
            .stream(Purpose::SPREAD, u64::from(from), u32::from(dir))
            .chance(p)
    }
}
