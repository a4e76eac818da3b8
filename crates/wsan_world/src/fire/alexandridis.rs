//! `alexandridis`: each step a burning cell tries each of its 8 neighbours with
//! Alexandridis et al.'s (2008) seeded chance, and burns out by the next.

use wsan_model::time::after;
use wsan_model::{AlexandridisConfig, Scenario, SimTime};

use super::model::{Land, Model};
use super::{Effects, WorldEvent, MOORE};
use crate::cell::Phase;
use crate::rng::Purpose;

#[derive(Debug)]
pub(crate) struct Alexandridis(AlexandridisConfig);

impl Alexandridis {
    pub fn new(a: &AlexandridisConfig) -> Self {
        Alexandridis(a.clone())
    }
}

impl Model for Alexandridis {
    /// Every cell with vegetation (and data in every raster).
    fn fuel(&self, scn: &Scenario, _seed: u64) -> Vec<bool> {
        (0..scn.grid.len())
            .map(|i| self.0.vegetation(i) > 0.0)
            .collect()
    }

    fn offsets(&self) -> &'static [(i32, i32)] {
        &MOORE
    }

    fn ignited(
        &self,
        land: &Land<'_>,
        t: SimTime,
        i: u32,
        fx: &mut dyn Effects,
    ) -> Option<SimTime> {
        let x = &self.0;
        if let Some(at) = after(t, x.step_ns) {
            for (dir, &off) in MOORE.iter().enumerate() {
                let Some(to) = land.neighbour(i, off) else {
                    continue;
                };
                if land.cells[to as usize].can_ignite()
                    && x.p_burn(i as usize, to as usize, off, land.cell_size_m) > 0.0
                {
                    fx.schedule(
                        at,
                        WorldEvent::Spread {
                            from: i,
                            dir: dir as u8,
                        },
                    );
                }
            }
        }
        Some(x.step_ns)
    }

    /// `from` burned through its step (and may have burned out at this same instant),
    /// unless an actor put it out first.
    fn catches(&self, land: &Land<'_>, from: u32, dir: u8, off: (i32, i32), to: u32) -> bool {
        if land.cells[from as usize].phase() == Phase::Extinguished
            || !land.cells[to as usize].can_ignite()
        {
            return false;
        }
        let p = self
            .0
            .p_burn(from as usize, to as usize, off, land.cell_size_m);
        land.streams
            .stream(Purpose::SPREAD, u64::from(from), u32::from(dir))
            .chance(p)
    }
}
