//! A fire model is one type behind [`Model`]: what the fire does when a cell catches and
//! when the front tries a neighbour, which cells hold fuel, and how the scenario's fire
//! starts. The [`World`](super::World) keeps the cells, the sensors and the events; a new
//! model is a file of its own here and one line in [`for_scenario`].

use wsan_model::{FireModel, Scenario, SimTime};

use super::{Effects, WorldEvent};
use crate::cell::CellFire;
use crate::rng::Streams;

/// What a model may read of the world.
pub(crate) struct Land<'a> {
    pub rows: u32,
    pub cols: u32,
    pub cell_size_m: f64,
    pub cells: &'a [CellFire],
    pub streams: &'a Streams,
}

impl Land<'_> {
    /// The neighbour of cell `i` by `(dr, dc)`, if inside the grid.
    #[inline]
    pub fn neighbour(&self, i: u32, (dr, dc): (i32, i32)) -> Option<u32> {
        let r = i64::from(i / self.cols) + i64::from(dr);
        let c = i64::from(i % self.cols) + i64::from(dc);
        (r >= 0 && c >= 0 && r < i64::from(self.rows) && c < i64::from(self.cols))
            .then(|| r as u32 * self.cols + c as u32)
    }
}

/// A fire model.
pub(crate) trait Model: std::fmt::Debug + Send + Sync {
    /// Which cells hold fuel, row-major, before obstacles (which never do): every cell
    /// unless the model says otherwise. `seed` draws a random fuel.
    fn fuel(&self, scn: &Scenario, _seed: u64) -> Vec<bool> {
        vec![true; scn.grid.len()]
    }

    /// Schedules the scenario's first fire: each ignition at its time unless the model
    /// says otherwise.
    fn start(&self, scn: &Scenario, fx: &mut dyn Effects) {
        let cols = scn.grid.cols();
        for ig in &scn.fire.ignitions {
            let i = (ig.cell.row - 1) * cols + (ig.cell.col - 1);
            fx.schedule(ig.at_ns, WorldEvent::Ignite(i));
        }
    }

    /// The neighbours a [`WorldEvent::Spread`]'s `dir` indexes.
    fn offsets(&self) -> &'static [(i32, i32)] {
        &[]
    }

    /// Cell `i` caught fire at `t`: schedules what its fire does next (its spread) and
    /// returns how long it burns before it burns out by itself (`None`: until put out).
    fn ignited(&self, land: &Land<'_>, t: SimTime, i: u32, fx: &mut dyn Effects)
        -> Option<SimTime>;

    /// The front of `from` tries its neighbour `to` (in direction `dir` of
    /// [`Model::offsets`], `off` away): whether `to` catches now.
    fn catches(&self, _land: &Land<'_>, _from: u32, _dir: u8, _off: (i32, i32), _to: u32) -> bool {
        false
    }
}

/// The paper's fire: the ignitions burn until put out; nothing spreads.
#[derive(Debug)]
struct NoSpread;

impl Model for NoSpread {
    fn ignited(&self, _: &Land<'_>, _: SimTime, _: u32, _: &mut dyn Effects) -> Option<SimTime> {
        None
    }
}

/// The model of `scn`'s fire: the one registration of each.
pub(crate) fn for_scenario(scn: &Scenario) -> Box<dyn Model> {
    match &scn.fire.model {
        FireModel::None => Box::new(NoSpread),
        FireModel::Radial(r) => Box::new(super::radial::Radial::new(r)),
        FireModel::Automaton(a) => Box::new(super::automaton::Automaton::new(a)),
        FireModel::Rothermel(r) => Box::new(super::rothermel::Rothermel::new(r, scn.cell_size_m)),
        FireModel::Alexandridis(a) => Box::new(super::alexandridis::Alexandridis::new(a)),
    }
}
