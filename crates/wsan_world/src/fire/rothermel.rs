//! `rothermel`: the front crosses from a cell's centre to each of its 8 neighbours' in the
//! time Rothermel's ellipse, lit at the first centre, takes along that ray (half at each
//! cell's rate between unlike cells); deterministic.

use wsan_model::time::after;
use wsan_model::{crossing_ns, Landscape, RothermelConfig, Scenario, SimTime};

use super::model::{Land, Model};
use super::{Effects, WorldEvent, MOORE};
use crate::cell::Phase;

#[derive(Debug)]
pub(crate) struct Rothermel {
    landscape: Landscape,
    cell_size_m: f64,
    /// The time from a cell's ignition to each neighbour's, in [`MOORE`]'s order, where
    /// the fire is the same everywhere (`None`: never).
    crossing: [Option<SimTime>; 8],
}

impl Rothermel {
    pub fn new(r: &RothermelConfig, cell_size_m: f64) -> Self {
        let crossing = match &r.landscape {
            Landscape::Uniform(Some(e)) => {
                MOORE.map(|off| crossing_ns(e, e, true, cell_size_m, off))
            }
            _ => [None; 8],
        };
        Rothermel {
            landscape: r.landscape.clone(),
            cell_size_m,
            crossing,
        }
    }
}

impl Model for Rothermel {
    /// Every cell whose fuel burns (not `NB`, not too wet, not NODATA).
    fn fuel(&self, scn: &Scenario, _seed: u64) -> Vec<bool> {
        (0..scn.grid.len())
            .map(|i| self.landscape.at(i).is_some())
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
        // A neighbour that cannot catch now never can (a cell burns once, and what has no
        // fuel never gets any): no event for it.
        let l = &self.landscape;
        let here = l.at(i as usize).copied();
        for (dir, &off) in MOORE.iter().enumerate() {
            let Some(to) = land.neighbour(i, off) else {
                continue;
            };
            if !land.cells[to as usize].can_ignite() {
                continue;
            }
            let d = match (l, here, l.at(to as usize)) {
                (Landscape::Uniform(_), ..) => self.crossing[dir],
                (_, Some(a), Some(b)) => {
                    let same = l.same(i as usize, to as usize);
                    crossing_ns(&a, b, same, self.cell_size_m, off)
                }
                _ => None,
            };
            if let Some(at) = d.and_then(|d| after(t, d)) {
                let dir = dir as u8;
                fx.schedule(at, WorldEvent::Spread { from: i, dir });
            }
        }
        here.and_then(|e| e.burn_ns)
    }

    /// The front passed through `from` (which may have burned out since) and goes on,
    /// unless an actor put `from` out first.
    fn catches(&self, land: &Land<'_>, from: u32, _: u8, _: (i32, i32), to: u32) -> bool {
        land.cells[from as usize].phase() != Phase::Extinguished
            && land.cells[to as usize].can_ignite()
    }
}
