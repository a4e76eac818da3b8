//! The fire and the sensors' lives as pure state: what each world event changes, and what it
//! schedules next. The kernel owns the clock and hands events in; what they cause comes back
//! through [`Effects`], so this is tested without a runtime.
//!
//! Models: `none` (the ignitions burn until put out), `radial` (a cell ignites when a front
//! from an ignition, at `speed_mps`, reaches its centre), `automaton` (each burning cell
//! tries each neighbour after `spread_s`, with a seeded chance biased by the wind),
//! `rothermel` (the front crosses from a cell's centre to each of its 8 neighbours' in the
//! time Rothermel's ellipse takes along that ray) and `alexandridis` (each step a burning
//! cell tries its 8 neighbours with Alexandridis et al.'s seeded chance). Every live sensor
//! whose sensing disc (`sensing_range_m` round its cell's centre) meets a burning cell's
//! square samples at the next multiple of `sample_period_s` and detects that cell after
//! `detection_delay_s`; a sensor dies if its own cell still burns `survive_burning_s` after
//! it caught fire.

use wsan_model::time::after;
use wsan_model::{Grid, GridChange, Scenario, SensorConfig, SimTime};

use crate::cell::CellFire;
use crate::energy::{Batteries, Spend};
use crate::rng::Streams;
pub use crate::sensing::watched;
use crate::sensing::Sensing;

mod alexandridis;
mod automaton;
pub(crate) mod model;
mod radial;
mod rothermel;

use model::{Land, Model};

/// Something scheduled in the world.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WorldEvent {
    /// A cell catches fire (if it can).
    Ignite(u32),
    /// A cell burns out (if it still burns).
    BurnOut(u32),
    /// A burning cell tries its neighbour in direction `dir` of the neighbourhood.
    Spread {
        /// The burning cell.
        from: u32,
        /// The neighbour's place in the neighbourhood's list.
        dir: u8,
    },
    /// A sensor samples its temperature, `cell` burning within its range.
    Sample {
        /// The sensor.
        sensor: u32,
        /// The cell it may see burning.
        cell: u32,
    },
    /// A sensor whose cell burns reaches the end of its survival.
    SensorDeath(u32),
    /// A battery-powered node's drain may have emptied it (node index: sensors, then corners).
    Drained(u32),
    /// The scenario's grid change number `k` (`Scenario::changes`) happens.
    Change(u32),
}

/// What an actor that knows the true map learns the moment it happens, in the order it
/// happens: [`World::news`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum News {
    /// A cell became blocked or free for the actors.
    Track {
        /// Row-major cell index.
        cell: u32,
        /// Whether it is blocked now.
        blocked: bool,
    },
    /// A cell caught fire or stopped burning (kept only when some actor avoids burning
    /// cells: one with full knowledge reads it, one that senses looks again at the cells in
    /// its sight the news names).
    Fire {
        /// Row-major cell index.
        cell: u32,
        /// Whether it burns now.
        burning: bool,
    },
}

/// Why a node died.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Cause {
    /// Its cell burned too long.
    Fire,
    /// Its battery could not pay for what it had to do next.
    Battery,
}

impl Cause {
    /// `fire` or `battery`, as traces and summaries write it.
    pub fn name(self) -> &'static str {
        match self {
            Cause::Fire => "fire",
            Cause::Battery => "battery",
        }
    }

    /// The cause a name stands for.
    pub fn from_name(s: &str) -> Option<Cause> {
        match s {
            "fire" => Some(Cause::Fire),
            "battery" => Some(Cause::Battery),
            _ => None,
        }
    }
}

/// What a world event did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Happened {
    /// A cell caught fire.
    Ignition(u32),
    /// A cell burned out by itself.
    BurnOut(u32),
    /// A cell's sensor died.
    SensorDied {
        /// The sensor.
        sensor: u32,
        /// The cell it stands in.
        cell: u32,
        /// Why.
        cause: Cause,
    },
    /// A corner node's battery ran out.
    CornerDied(u8),
    /// A cell became blocked (`true`) or free for the actors.
    Changed(u32, bool),
}

/// Where a world event's consequences go.
pub trait Effects {
    /// Schedule `ev` at `at`.
    fn schedule(&mut self, at: SimTime, ev: WorldEvent);
    /// Something happened now.
    fn happened(&mut self, what: Happened);
    /// A sensor's detection of fire in `cell` reaches the sensor at `at`.
    fn detected(&mut self, at: SimTime, sensor: u32, cell: u32);
}

/// The four orthogonal neighbours, in the order their draws are addressed by.
pub const VON_NEUMANN: [(i32, i32); 4] = [(-1, 0), (0, -1), (0, 1), (1, 0)];
/// All eight neighbours, in the order their draws are addressed by.
pub const MOORE: [(i32, i32); 8] = [
    (-1, -1),
    (-1, 0),
    (-1, 1),
    (0, -1),
    (0, 1),
    (1, -1),
    (1, 0),
    (1, 1),
];

/// The world of one run: every cell's fire and every sensor's life.
#[derive(Debug)]
pub struct World {
    rows: u32,
    cols: u32,
    cells: Vec<CellFire>,
    alive: Vec<bool>,
    deaths: u64,
    /// Every sensor that died, in the order it did.
    dead: Vec<u32>,
    battery_deaths: u64,
    corner_deaths: u8,
    energy: Option<Batteries>,
    model: Box<dyn Model>,
    /// The model's [`Model::offsets`].
    offsets: &'static [(i32, i32)],
    cell_size_m: f64,
    sensors: SensorConfig,
    /// Where the sensors stand and which cells each senses.
    sensing: Sensing,
    streams: Streams,
    /// Where actors may go now: the scenario's obstacles, changed by its grid changes (kept
    /// only in a run whose actors plan on what they believe of the map).
    track: Option<Grid>,
    changes: Vec<GridChange>,
    news: Vec<News>,
    /// Whether fires go in the news.
    fire_news: bool,
}

impl World {
    /// The world of `scn` before anything happens: fuel drawn from its seed.
    pub fn new(scn: &Scenario) -> World {
        let g = &scn.grid;
        let sensing = Sensing::new(scn);
        let sensors = sensing.count(g.len());
        let model = model::for_scenario(scn);
        let cells = fuel_of(&*model, scn, scn.seed)
            .into_iter()
            .enumerate()
            .map(|(i, fuel)| CellFire::new(fuel, g.is_blocked(g.cell(i))))
            .collect();
        World {
            rows: g.rows(),
            cols: g.cols(),
            cells,
            alive: vec![true; sensors],
            deaths: 0,
            dead: Vec::new(),
            battery_deaths: 0,
            corner_deaths: 0,
            energy: scn
                .energy
                .on()
                .then(|| Batteries::new(&scn.energy, sensors as u32, scn.sensors.sample_period_ns)),
            offsets: model.offsets(),
            model,
            cell_size_m: scn.cell_size_m,
            sensors: scn.sensors,
            sensing,
            streams: Streams::new(scn.seed),
            track: scn.is_dynamic().then(|| scn.grid.clone()),
            changes: scn.changes.clone(),
            news: Vec::new(),
            fire_news: scn.actors.iter().any(|a| a.avoid_burning),
        }
    }

    /// Where actors may go now: the scenario's obstacles as its grid changes left them;
    /// `None` in a run whose map cannot change and whose actors know it
    /// ([`Scenario::is_dynamic`]).
    pub fn track(&self) -> Option<&Grid> {
        self.track.as_ref()
    }

    /// Everything that changed what an actor may know, oldest first: the grid changes, and
    /// the fires' starts and ends when some actor avoids burning cells. Each actor reads on
    /// from where it stopped.
    pub fn news(&self) -> &[News] {
        &self.news
    }

    fn fire_news(&mut self, cell: u32, burning: bool) {
        if self.fire_news {
            self.news.push(News::Fire { cell, burning });
        }
    }

    /// Every cell's fire, row-major.
    pub fn cells(&self) -> &[CellFire] {
        &self.cells
    }

    /// How many sensors.
    pub fn sensors(&self) -> u32 {
        self.alive.len() as u32
    }

    /// The cell sensor `i` stands in, row-major.
    #[inline]
    pub fn sensor_cell(&self, i: u32) -> u32 {
        match &self.sensing {
            Sensing::Grid { .. } => i,
            Sensing::Placed(p) => p.standing.cell(i),
        }
    }

    /// Where the sensors stand, metres from the domain's top-left corner, when they stand
    /// anywhere; `None` for one at every cell centre.
    pub fn positions(&self) -> Option<&[(f64, f64)]> {
        match &self.sensing {
            Sensing::Grid { .. } => None,
            Sensing::Placed(p) => Some(&p.positions),
        }
    }

    /// [`World::positions`], shared.
    pub fn shared_positions(&self) -> Option<std::sync::Arc<Vec<(f64, f64)>>> {
        match &self.sensing {
            Sensing::Grid { .. } => None,
            Sensing::Placed(p) => Some(p.positions.clone()),
        }
    }

    /// Where each cell's sensors start, when the sensors stand anywhere and come numbered
    /// by the cell they stand in (as random drops do): the table the world looks them up
    /// by, to be shared rather than counted again.
    pub fn cell_starts(&self) -> Option<crate::CellStarts> {
        match &self.sensing {
            Sensing::Placed(p) => p.cell_starts(),
            Sensing::Grid { .. } => None,
        }
    }

    /// Whether sensor `i` lives.
    #[inline]
    pub fn alive(&self, i: u32) -> bool {
        self.alive[i as usize]
    }

    /// Whether any sensor has died.
    #[inline]
    pub fn any_dead(&self) -> bool {
        self.deaths > 0
    }

    /// Which sensors live, row-major.
    pub fn alive_table(&self) -> &[bool] {
        &self.alive
    }

    /// How many sensors have died, of any cause.
    pub fn deaths(&self) -> u64 {
        self.deaths
    }

    /// Every sensor that has died, in the order it did (of any cause).
    pub fn dead(&self) -> &[u32] {
        &self.dead
    }

    /// How many sensors have died of their battery.
    pub fn battery_deaths(&self) -> u64 {
        self.battery_deaths
    }

    /// The batteries, if an energy model is on.
    pub fn batteries(&self) -> Option<&Batteries> {
        self.energy.as_ref()
    }

    /// Whether any battery-powered corner node has died.
    #[inline]
    pub fn any_corner_dead(&self) -> bool {
        self.corner_deaths > 0
    }

    /// Whether corner `k` still lives (a mains-powered one always does).
    #[inline]
    pub fn corner_alive(&self, k: u8) -> bool {
        self.energy
            .as_ref()
            .is_none_or(|b| b.lives(self.alive.len() as u32 + u32::from(k)))
    }

    /// Node `node` (a sensor index, or `sensors + k` for corner `k`) pays `cost` at `t`
    /// for sending or receiving a packet: true if it could, false if its battery could not
    /// and it died (reported through `fx`). Without an energy model every packet is free.
    pub fn charge(
        &mut self,
        t: SimTime,
        node: u32,
        cost: wsan_model::Attojoules,
        what: Spend,
        fx: &mut impl Effects,
    ) -> bool {
        let Some(b) = self.energy.as_mut() else {
            return true;
        };
        if b.charge(node, t, cost, what, |at| {
            fx.schedule(at, WorldEvent::Drained(node))
        }) {
            return true;
        }
        self.died(node, fx);
        false
    }

    /// A battery-powered node died of its battery: mark and report it.
    fn died(&mut self, node: u32, fx: &mut impl Effects) {
        let n = self.alive.len() as u32;
        if node < n {
            if self.alive[node as usize] {
                self.alive[node as usize] = false;
                self.deaths += 1;
                self.dead.push(node);
                self.battery_deaths += 1;
                fx.happened(Happened::SensorDied {
                    sensor: node,
                    cell: self.sensor_cell(node),
                    cause: Cause::Battery,
                });
            }
        } else {
            self.corner_deaths += 1;
            fx.happened(Happened::CornerDied((node - n) as u8));
        }
    }

    /// Schedules the scenario's ignitions: each at its time, or for a radial fire each cell
    /// when the nearest front reaches it (a front too slow to reach a cell within the clock
    /// never ignites it).
    pub fn start(&mut self, scn: &Scenario, fx: &mut impl Effects) {
        if let Some(b) = self.energy.as_mut().filter(|b| b.drains()) {
            let n = b.sensors()
                + if scn.energy.corners_battery_aj.is_some() {
                    4
                } else {
                    0
                };
            for i in 0..n {
                if let Some(at) = b.first_due(i) {
                    fx.schedule(at, WorldEvent::Drained(i));
                }
            }
        }
        for (k, ch) in scn.changes.iter().enumerate() {
            fx.schedule(ch.at_ns, WorldEvent::Change(k as u32));
        }
        self.model.start(scn, fx);
    }

    /// What the fire model may read of the world.
    fn land(&self) -> Land<'_> {
        Land {
            rows: self.rows,
            cols: self.cols,
            cell_size_m: self.cell_size_m,
            cells: &self.cells,
            streams: &self.streams,
        }
    }

    /// Carries out world event `ev` at `t`.
    pub fn apply(&mut self, t: SimTime, ev: WorldEvent, fx: &mut impl Effects) {
        match ev {
            WorldEvent::Ignite(i) => self.ignite(t, i, fx),
            WorldEvent::BurnOut(i) => {
                if self.cells[i as usize].burn_out() {
                    self.fire_news(i, false);
                    fx.happened(Happened::BurnOut(i));
                }
            }
            WorldEvent::Change(k) => {
                let ch = self.changes[k as usize];
                let cell = (ch.cell.row - 1) * self.cols + (ch.cell.col - 1);
                if let Some(track) = self.track.as_mut() {
                    track.set_blocked(ch.cell, ch.blocked);
                }
                self.news.push(News::Track {
                    cell,
                    blocked: ch.blocked,
                });
                fx.happened(Happened::Changed(cell, ch.blocked));
            }
            WorldEvent::Spread { from, dir } => {
                let Some(&off) = self.offsets.get(dir as usize) else {
                    return;
                };
                let land = self.land();
                let Some(to) = land.neighbour(from, off) else {
                    return;
                };
                if self.model.catches(&land, from, dir, off, to) {
                    self.ignite(t, to, fx);
                }
            }
            WorldEvent::Sample { sensor, cell } => {
                if self.cells[cell as usize].is_burning() && self.alive[sensor as usize] {
                    if let Some(at) = after(t, self.sensors.detection_delay_ns) {
                        fx.detected(at, sensor, cell);
                    }
                }
            }
            WorldEvent::SensorDeath(i) => {
                // Only a sensor whose cell still burns dies: a cell put out (or burned out)
                // before then cancels the death. A cell burns once, so still burning means
                // burning since the ignition that scheduled this.
                let cell = self.sensor_cell(i);
                if self.cells[cell as usize].is_burning() && self.alive[i as usize] {
                    self.alive[i as usize] = false;
                    self.deaths += 1;
                    self.dead.push(i);
                    if let Some(b) = self.energy.as_mut() {
                        b.kill(i, t);
                    }
                    fx.happened(Happened::SensorDied {
                        sensor: i,
                        cell,
                        cause: Cause::Fire,
                    });
                }
            }
            WorldEvent::Drained(i) => {
                if self.energy.as_mut().is_some_and(|b| b.drained(i, t)) {
                    self.died(i, fx);
                }
            }
        }
    }

    /// An actor puts cell `i` out; false if it was not burning.
    pub fn put_out(&mut self, i: u32) -> bool {
        let out = self.cells[i as usize].put_out();
        if out {
            self.fire_news(i, false);
        }
        out
    }

    /// Schedules at `at` the samples of cell `i` by every sensor whose disc meets it.
    #[inline(never)]
    fn sample_round(&mut self, at: SimTime, i: u32, fx: &mut impl Effects) {
        let watch = match &mut self.sensing {
            Sensing::Grid { watch } => &*watch,
            Sensing::Placed(p) => {
                for &sensor in p.watchers(i) {
                    fx.schedule(at, WorldEvent::Sample { sensor, cell: i });
                }
                return;
            }
        };
        let (r, c) = (i64::from(i / self.cols), i64::from(i % self.cols));
        for &(dr, dc) in watch {
            // The sensor that sees this cell at offset (dr, dc) from its own.
            let (sr, sc) = (r - i64::from(dr), c - i64::from(dc));
            if sr >= 0 && sc >= 0 && sr < i64::from(self.rows) && sc < i64::from(self.cols) {
                let sensor = (sr * i64::from(self.cols) + sc) as u32;
                fx.schedule(at, WorldEvent::Sample { sensor, cell: i });
            }
        }
    }

    #[inline]
    fn ignite(&mut self, t: SimTime, i: u32, fx: &mut impl Effects) {
        if !self.cells[i as usize].ignite() {
            return;
        }
        self.fire_news(i, true);
        fx.happened(Happened::Ignition(i));
        // Every time below is checked: one past the end of the clock never comes.
        let (period, survive) = (
            self.sensors.sample_period_ns,
            self.sensors.survive_burning_ns,
        );
        let sample_at = match period {
            0 => Some(t),
            p => t.div_ceil(p).checked_mul(p),
        };
        if let Some(at) = sample_at {
            if matches!(&self.sensing, Sensing::Grid { watch } if watch.len() == 1) {
                // The cell's own sensor only (the default range).
                fx.schedule(at, WorldEvent::Sample { sensor: i, cell: i });
            } else {
                self.sample_round(at, i, fx);
            }
        }
        if let Some(at) = survive.and_then(|d| after(t, d)) {
            match &self.sensing {
                Sensing::Grid { .. } => fx.schedule(at, WorldEvent::SensorDeath(i)),
                Sensing::Placed(p) => {
                    for sensor in p.standing.sensors(i) {
                        fx.schedule(at, WorldEvent::SensorDeath(sensor));
                    }
                }
            }
        }
        let burn = self.model.ignited(&self.land(), t, i, fx);
        if let Some(at) = burn.and_then(|b| after(t, b)) {
            fx.schedule(at, WorldEvent::BurnOut(i));
        }
    }
}

/// Which cells hold fuel under `model`, row-major; obstacles never do.
pub(crate) fn fuel_of(model: &dyn Model, scn: &Scenario, seed: u64) -> Vec<bool> {
    let g = &scn.grid;
    let mut fuel = model.fuel(scn, seed);
    for (i, f) in fuel.iter_mut().enumerate() {
        *f = *f && !g.is_blocked(g.cell(i));
    }
    fuel
}

#[cfg(test)]
mod tests;
