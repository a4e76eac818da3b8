//! The Foxglove view: the forest as a `foxglove.Grid` colour image and the actors with their
//! planned paths as a `foxglove.SceneUpdate`, rebuilt from the run's messages.

use base64::Engine as _;
use serde_json::{json, Value};
use wsan_event::Layout;
use wsan_model::{Cell, SimTime};
pub use wsan_world::{CellFire, Phase};

use crate::format::{Topic, TraceMessage};
use crate::topics::{Msg, RunStart};
use crate::TraceError;

pub mod colour;

/// A cell's sensor died: the view's own mark on the world's [`CellFire`].
const DEAD: u8 = CellFire::SPARE[0];

/// What one message changed in the view.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Changed {
    /// The forest grid (cells, actors or paths).
    pub grid: bool,
    /// The scene (actors or paths).
    pub scene: bool,
    /// The energy layer.
    pub energy: bool,
}

/// Why a message cannot apply to the view: it does not fit the run's start.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ViewError {
    /// A cell outside the grid.
    #[error("cell {0} lies outside the grid")]
    Outside(Cell),
    /// An actor the run does not have.
    #[error("actor {actor} (the trace has {actors} actors)")]
    NoActor {
        /// The actor named.
        actor: u32,
        /// How many there are.
        actors: usize,
    },
    /// An energy frame for another number of sensors.
    #[error("an energy frame of {got} levels (the grid has {want} sensors)")]
    Levels {
        /// Levels in the frame (`None`: not base64).
        got: String,
        /// Sensors.
        want: usize,
    },
    /// A sensor's death naming a sensor the run does not have.
    #[error("sensor #{sensor} died (the trace has no such sensor)")]
    NoSuchSensor {
        /// The sensor named.
        sensor: u32,
    },
    /// A fire event the cell's state does not allow.
    #[error("cell {cell} cannot {what}")]
    Impossible {
        /// The cell.
        cell: Cell,
        /// What it cannot do now ("catch fire: it has no fuel, burned already or is an obstacle").
        what: &'static str,
    },
}

/// The forest as the messages so far describe it.
#[derive(Clone, Debug)]
pub struct ViewState {
    /// Grid rows.
    pub rows: u32,
    /// Grid columns.
    pub cols: u32,
    /// Cell side in metres.
    pub cell_size_m: f64,
    /// Per-cell fire state, row-major, as the world keeps it (and a mark for a dead sensor).
    pub cells: Vec<CellFire>,
    /// Each actor's cell.
    pub actors: Vec<Cell>,
    /// Each actor's current plan.
    pub paths: Vec<Vec<Cell>>,
    /// Every sensor's remaining battery in 255ths at the last energy frame; `None` before
    /// the first (a run without an energy model has none).
    pub energy: Option<Vec<u8>>,
    /// Every cell put out so far (row-major index) and the actor that put it out, in order.
    pub put_out_by: Vec<(usize, u32)>,
    /// Which actors have broken down.
    pub broken: Vec<bool>,
    /// Each cell's track as grid changes left it: `None` as at the start, `Some(true)`
    /// blocked by a change (a fallen tree), `Some(false)` cleared by one.
    pub track: Vec<Option<bool>>,
    /// The cells each `sensed` actor has learned are impassable (blocked or burning), as it
    /// last learned them.
    pub known: Vec<std::collections::BTreeSet<Cell>>,
    /// Which sensors died, by index, when sensors stand anywhere (empty otherwise: a dead
    /// sensor is its cell's mark).
    pub placed_dead: Vec<bool>,
    /// The sensors standing in each cell, when they stand anywhere and whoever draws the
    /// state said where ([`ViewState::place_sensors`]).
    standing: Option<placed::Standing>,
}

impl ViewState {
    /// The state before the first event.
    pub fn new(
        layout: &Layout,
        cell_size_m: f64,
        fuel: &[bool],
        obstacles: &[bool],
        starts: &[Cell],
    ) -> Self {
        Self {
            rows: layout.rows,
            cols: layout.cols,
            cell_size_m,
            cells: fuel
                .iter()
                .zip(obstacles)
                .map(|(&f, &o)| CellFire::new(f, o))
                .collect(),
            actors: starts.to_vec(),
            paths: vec![Vec::new(); starts.len()],
            energy: None,
            put_out_by: Vec::new(),
            broken: vec![false; starts.len()],
            placed_dead: vec![false; layout.placed.unwrap_or(0) as usize],
            standing: None,
            track: vec![None; fuel.len()],
            known: vec![std::collections::BTreeSet::new(); starts.len()],
        }
    }

    /// A forest of `rows` x `cols` cells with fuel wherever there is no obstacle, no actors
    /// and nothing burning: the ground a deployment's picture is drawn on.
    pub fn bare(rows: u32, cols: u32, cell_size_m: f64, obstacles: &[bool]) -> Self {
        let fuel: Vec<bool> = obstacles.iter().map(|o| !o).collect();
        let layout = Layout {
            rows,
            cols,
            actors: 0,
            placed: None,
        };
        Self::new(&layout, cell_size_m, &fuel, obstacles, &[])
    }

    /// The state before the first event, from a trace's `/run/start` message; every cell
    /// and count in it is checked against the grid.
    pub fn from_start(s: &RunStart) -> Result<Self, TraceError> {
        let bad = |reason: String| TraceError::BadMessage {
            topic: Topic::Start.name(),
            time_ns: 0,
            reason,
        };
        let n = u64::from(s.rows) * u64::from(s.cols);
        if s.rows == 0 || s.cols == 0 || n > wsan_model::MAX_CELLS {
            return Err(bad(format!(
                "a {} x {} grid (expected 1 to {} cells)",
                s.rows,
                s.cols,
                wsan_model::MAX_CELLS
            )));
        }
        if !(s.cell_size_m.is_finite() && s.cell_size_m > 0.0) {
            return Err(bad(format!(
                "cell_size_m {} (expected a positive number)",
                s.cell_size_m
            )));
        }
        let n = n as usize;
        let bits = base64::engine::general_purpose::STANDARD
            .decode(&s.fuel)
            .map_err(|e| bad(format!("fuel is not base64: {e}")))?;
        if bits.len() != n.div_ceil(8) {
            return Err(bad(format!(
                "fuel holds {} bytes (expected {} for {n} cells)",
                bits.len(),
                n.div_ceil(8)
            )));
        }
        let fuel: Vec<bool> = (0..n).map(|i| bits[i / 8] >> (i % 8) & 1 == 1).collect();
        let layout = Layout {
            rows: s.rows,
            cols: s.cols,
            actors: s.actors.len() as u32,
            placed: s.sensors,
        };
        let inside = |c: Cell| (1..=s.rows).contains(&c.row) && (1..=s.cols).contains(&c.col);
        let mut obstacles = vec![false; n];
        for &c in &s.obstacles {
            if !inside(c) {
                return Err(bad(format!("obstacle {c} lies outside the grid")));
            }
            obstacles[(c.row - 1) as usize * s.cols as usize + (c.col - 1) as usize] = true;
        }
        let starts: Vec<Cell> = s.actors.iter().map(|a| a.start).collect();
        if let Some(c) = starts.iter().find(|c| !inside(**c)) {
            return Err(bad(format!("actor start {c} lies outside the grid")));
        }
        Ok(Self::new(
            &layout,
            s.cell_size_m,
            &fuel,
            &obstacles,
            &starts,
        ))
    }

    /// Applies one trace message (read back as it is written, see [`Msg::parse`]) and
    /// says what changed. The one way the view changes, for the recorder and for readers.
    pub fn apply_message(&mut self, m: &TraceMessage) -> Result<Changed, TraceError> {
        match Msg::parse(m)? {
            None => Ok(Changed::default()),
            Some(msg) => self.apply(&msg).map_err(|e| TraceError::BadMessage {
                topic: m.topic.name(),
                time_ns: m.time_ns,
                reason: e.to_string(),
            }),
        }
    }

    /// Applies one message and says what changed. A cell outside the grid, an unknown actor
    /// or a fire event the cell's state does not allow is an error, not a panic.
    pub fn apply(&mut self, msg: &Msg) -> Result<Changed, ViewError> {
        const GRID: Changed = Changed {
            grid: true,
            scene: false,
            energy: false,
        };
        const BOTH: Changed = Changed {
            grid: true,
            scene: true,
            energy: false,
        };
        Ok(match msg {
            Msg::Ignition(e) => {
                let i = self.index(e.cell)?;
                if !self.cells[i].ignite() {
                    return Err(ViewError::Impossible {
                        cell: e.cell,
                        what: "catch fire: it has no fuel, burned already or is an obstacle",
                    });
                }
                GRID
            }
            Msg::BurnOut(e) => {
                let i = self.index(e.cell)?;
                if !self.cells[i].burn_out() {
                    return Err(ViewError::Impossible {
                        cell: e.cell,
                        what: "burn out: it is not burning",
                    });
                }
                GRID
            }
            Msg::SensorDied(e) => {
                let i = self.index(e.cell)?;
                self.cells[i].mark(DEAD);
                if let Some(s) = e.sensor {
                    let Some(d) = self.placed_dead.get_mut(s as usize) else {
                        return Err(ViewError::NoSuchSensor { sensor: s });
                    };
                    *d = true;
                }
                GRID
            }
            Msg::EnergyFrame(f) => {
                // One level a sensor: a cell's own, or each of those that stand anywhere.
                let want = if self.placed_dead.is_empty() {
                    self.cells.len()
                } else {
                    self.placed_dead.len()
                };
                match f.decode() {
                    Some(l) if l.len() == want => self.energy = Some(l),
                    other => {
                        return Err(ViewError::Levels {
                            got: other.map_or("non-base64".into(), |l| l.len().to_string()),
                            want,
                        })
                    }
                }
                Changed {
                    energy: true,
                    ..Changed::default()
                }
            }
            Msg::Extinguished(e) => {
                let i = self.index(e.cell)?;
                self.actor(e.actor)?;
                if !self.cells[i].put_out() {
                    return Err(ViewError::Impossible {
                        cell: e.cell,
                        what: "be put out: it is not burning",
                    });
                }
                self.put_out_by.push((i, e.actor));
                GRID
            }
            Msg::Assign(e) => {
                self.index(e.cell)?;
                self.actor(e.actor)?;
                Changed::default()
            }
            Msg::Bid(b) => {
                self.index(b.cell)?;
                self.actor(b.from)?;
                self.actor(b.to)?;
                Changed::default()
            }
            Msg::Refill(e) => {
                self.index(e.cell)?;
                self.actor(e.actor)?;
                Changed::default()
            }
            Msg::BrokeDown(e) => {
                self.index(e.cell)?;
                let a = self.actor(e.actor)?;
                self.broken[a] = true;
                self.paths[a].clear();
                Changed {
                    scene: true,
                    ..Changed::default()
                }
            }
            Msg::Move(e) => {
                self.index(e.to)?;
                let a = self.actor(e.actor)?;
                self.actors[a] = e.to;
                BOTH
            }
            Msg::Plan(p) => {
                let a = self.actor(p.actor)?;
                for &c in &p.path {
                    self.index(c)?;
                }
                self.paths[a] = if p.reached {
                    p.path.clone()
                } else {
                    Vec::new()
                };
                BOTH
            }
            Msg::Returned(e) => {
                let a = self.actor(e.actor)?;
                self.paths[a].clear();
                BOTH
            }
            Msg::WorldChange(w) => {
                let i = self.index(w.cell)?;
                let original = self.cells[i].phase() == Phase::Obstacle;
                self.track[i] = (w.blocked != original).then_some(w.blocked);
                GRID
            }
            Msg::Sensed(m) => {
                let a = self.actor(m.actor)?;
                self.index(m.at)?;
                for c in &m.cells {
                    self.index(c.cell)?;
                    if c.blocked || c.burning {
                        self.known[a].insert(c.cell);
                    } else {
                        self.known[a].remove(&c.cell);
                    }
                }
                Changed {
                    scene: true,
                    ..Changed::default()
                }
            }
            _ => Changed::default(),
        })
    }

    /// The row-major index of a cell inside the grid.
    fn index(&self, c: Cell) -> Result<usize, ViewError> {
        if (1..=self.rows).contains(&c.row) && (1..=self.cols).contains(&c.col) {
            Ok(self.idx(c))
        } else {
            Err(ViewError::Outside(c))
        }
    }

    fn actor(&self, a: u32) -> Result<usize, ViewError> {
        if (a as usize) < self.actors.len() {
            Ok(a as usize)
        } else {
            Err(ViewError::NoActor {
                actor: a,
                actors: self.actors.len(),
            })
        }
    }

    fn idx(&self, c: Cell) -> usize {
        (c.row - 1) as usize * self.cols as usize + (c.col - 1) as usize
    }

    /// Cell `i`'s state as a picture shows it (row-major index).
    pub fn phase(&self, i: usize) -> Phase {
        self.cells[i].phase()
    }

    /// Whether sensor `i` died: the sensor at cell `i`'s centre, or the `i`-th of sensors
    /// that stand anywhere.
    pub fn sensor_dead(&self, i: usize) -> bool {
        if self.placed_dead.is_empty() {
            i < self.cells.len() && self.dead(i)
        } else {
            self.placed_dead.get(i).copied().unwrap_or(false)
        }
    }

    /// Whether cell `i`'s sensor died (a sensor standing in it, where they stand anywhere).
    pub fn dead(&self, i: usize) -> bool {
        self.cells[i].marked(DEAD)
    }

    /// The colour of cell `i`'s state (row-major index), nothing drawn over it.
    pub fn base(&self, i: usize) -> [u8; 4] {
        match self.track[i] {
            Some(true) => return colour::FALLEN,
            Some(false) => return colour::CLEARED,
            None => {}
        }
        match self.phase(i) {
            Phase::Fuel => colour::FUEL,
            Phase::Bare => colour::BARE,
            Phase::Obstacle => colour::OBSTACLE,
            Phase::Burning => colour::BURNING,
            Phase::Burned => colour::BURNED,
            Phase::Extinguished => colour::EXTINGUISHED,
        }
    }

    /// `c` darkened if cell `i`'s sensor is dead.
    pub fn shaded(&self, i: usize, c: [u8; 4]) -> [u8; 4] {
        if self.dead(i) {
            let d = |x: u8| ((u16::from(x) * colour::DEAD_SHADE) >> 8) as u8;
            [d(c[0]), d(c[1]), d(c[2]), 255]
        } else {
            c
        }
    }

    /// The colour of a cell with everything drawn on it.
    pub fn colour(&self, c: Cell) -> [u8; 4] {
        if self.actors.contains(&c) {
            return colour::ACTOR;
        }
        let i = self.idx(c);
        if let Some(a) = (self.phase(i) != Phase::Burning)
            .then(|| self.paths.iter().rposition(|p| p.contains(&c)))
            .flatten()
        {
            self.shaded(i, colour::path(a))
        } else {
            self.shaded(i, self.base(i))
        }
    }

    /// The energy layer's colour of cell `i` (row-major index), if a frame has come: its
    /// sensor's battery, or where sensors stand anywhere the mean of those alive in it
    /// ([`ViewState::placed_energy_colour`]).
    pub fn energy_colour(&self, i: usize) -> Option<[u8; 4]> {
        if !self.placed_dead.is_empty() {
            return self.placed_energy_colour(i);
        }
        let level = *self.energy.as_ref()?.get(i)?;
        Some(if self.dead(i) {
            colour::ENERGY_DEAD
        } else {
            colour::energy(level)
        })
    }

    /// Scene position of a cell centre: x to the right, y up, row 1 at the top.
    pub fn position(&self, c: Cell) -> (f64, f64) {
        let l = self.cell_size_m;
        (
            (f64::from(c.col) - 0.5) * l,
            (f64::from(self.rows - c.row) + 0.5) * l,
        )
    }
}

fn timestamp(t: SimTime) -> Value {
    json!({"sec": t / 1_000_000_000, "nsec": t % 1_000_000_000})
}

pub(crate) fn pose(x: f64, y: f64, z: f64) -> Value {
    json!({"position": {"x": x, "y": y, "z": z}, "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}})
}

/// A `foxglove.Grid` message of the whole forest at `t` (row 1 drawn at the top).
pub fn grid_message(v: &ViewState, t: SimTime) -> Vec<u8> {
    let (rows, cols) = (v.rows, v.cols);
    // Grid data runs along +y row by row from the pose origin: start with the bottom row.
    // Cells first, then paths and actors over them: the colours of [`ViewState::colour`],
    // without searching every path for every cell.
    let at = |c: Cell| ((rows - c.row) as usize * cols as usize + (c.col - 1) as usize) * 4;
    let mut data = vec![0u8; rows as usize * cols as usize * 4];
    for r in 1..=rows {
        for c in 1..=cols {
            let i = v.idx(Cell::new(r, c));
            let k = at(Cell::new(r, c));
            data[k..k + 4].copy_from_slice(&v.shaded(i, v.base(i)));
        }
    }
    for (a, path) in v.paths.iter().enumerate() {
        for c in path {
            let i = v.idx(*c);
            if v.phase(i) != Phase::Burning {
                let k = at(*c);
                data[k..k + 4].copy_from_slice(&v.shaded(i, colour::path(a)));
            }
        }
    }
    for c in &v.actors {
        let k = at(*c);
        data[k..k + 4].copy_from_slice(&colour::ACTOR);
    }
    grid_json(v, t, &data)
}

/// A `foxglove.Grid` message of the energy layer at `t`: each cell coloured by its
/// sensor's remaining battery ([`colour::energy`]), dead sensors dark grey.
pub fn energy_message(v: &ViewState, t: SimTime) -> Vec<u8> {
    let (rows, cols) = (v.rows, v.cols);
    let mut data = vec![0u8; rows as usize * cols as usize * 4];
    for r in 1..=rows {
        for c in 1..=cols {
            let i = v.idx(Cell::new(r, c));
            let k = ((rows - r) as usize * cols as usize + (c - 1) as usize) * 4;
            let rgba = v.energy_colour(i).unwrap_or(colour::ENERGY_DEAD);
            data[k..k + 4].copy_from_slice(&rgba);
        }
    }
    grid_json(v, t, &data)
}

/// A `foxglove.Grid` of RGBA `data` (bottom row first) over the forest.
fn grid_json(v: &ViewState, t: SimTime, data: &[u8]) -> Vec<u8> {
    let cols = v.cols;
    let l = v.cell_size_m;
    let msg = json!({
        "timestamp": timestamp(t),
        "frame_id": "forest",
        "pose": pose(0.0, 0.0, 0.0),
        "column_count": cols,
        "cell_size": {"x": l, "y": l},
        "row_stride": cols * 4,
        "cell_stride": 4,
        "fields": [
            {"name": "red", "offset": 0, "type": 1},
            {"name": "green", "offset": 1, "type": 1},
            {"name": "blue", "offset": 2, "type": 1},
            {"name": "alpha", "offset": 3, "type": 1},
        ],
        "data": base64::engine::general_purpose::STANDARD.encode(data),
    });
    serde_json::to_vec(&msg).unwrap_or_default()
}

pub(crate) fn entity(t: SimTime, id: String) -> serde_json::Map<String, Value> {
    let mut e = serde_json::Map::new();
    e.insert("timestamp".into(), timestamp(t));
    e.insert("frame_id".into(), json!("forest"));
    e.insert("id".into(), json!(id));
    e.insert("lifetime".into(), json!({"sec": 0, "nsec": 0}));
    e.insert("frame_locked".into(), json!(false));
    for k in [
        "metadata",
        "arrows",
        "cubes",
        "spheres",
        "cylinders",
        "lines",
        "triangles",
        "texts",
        "models",
    ] {
        e.insert(k.into(), json!([]));
    }
    e
}

pub(crate) fn rgba(c: [u8; 4]) -> Value {
    json!({"r": f64::from(c[0]) / 255.0, "g": f64::from(c[1]) / 255.0, "b": f64::from(c[2]) / 255.0, "a": f64::from(c[3]) / 255.0})
}

/// A `foxglove.SceneUpdate` with every actor (a green sphere and a label) and its planned
/// path (a cyan line strip through cell centres).
pub fn scene_message(v: &ViewState, t: SimTime) -> Vec<u8> {
    let l = v.cell_size_m;
    let mut entities = Vec::new();
    for (i, (pos, path)) in v.actors.iter().zip(&v.paths).enumerate() {
        let (x, y) = v.position(*pos);
        let mut a = entity(t, format!("actor/{i}"));
        a.insert(
            "spheres".into(),
            json!([{"pose": pose(x, y, 0.5 * l), "size": {"x": 0.8 * l, "y": 0.6 * l, "z": 0.4 * l}, "color": rgba(colour::ACTOR)}]),
        );
        a.insert(
            "texts".into(),
            json!([{"pose": pose(x, y, 1.2 * l), "billboard": true, "font_size": 14.0, "scale_invariant": true,
                     "color": rgba([255, 255, 255, 255]), "text": format!("actor {i}")}]),
        );
        entities.push(Value::Object(a));
        let mut p = entity(t, format!("path/{i}"));
        let points: Vec<Value> = path
            .iter()
            .map(|c| {
                let (x, y) = v.position(*c);
                json!({"x": x, "y": y, "z": 0.3 * l})
            })
            .collect();
        p.insert(
            "lines".into(),
            json!([{"type": 0, "pose": pose(0.0, 0.0, 0.0), "thickness": 0.15 * l, "scale_invariant": false,
                     "points": points, "color": rgba(colour::path(i)), "colors": [], "indices": []}]),
        );
        entities.push(Value::Object(p));
        if v.known[i].is_empty() {
            continue;
        }
        // What the actor has learned by sensing is impassable: a translucent layer of its
        // colour.
        let mut k = entity(t, format!("known/{i}"));
        let [r, g, b, _] = colour::path(i);
        let cubes: Vec<Value> = v.known[i]
            .iter()
            .map(|c| {
                let (x, y) = v.position(*c);
                json!({"pose": pose(x, y, 0.1 * l), "size": {"x": 0.9 * l, "y": 0.9 * l, "z": 0.2 * l},
                       "color": rgba([r, g, b, 110])})
            })
            .collect();
        k.insert("cubes".into(), Value::Array(cubes));
        entities.push(Value::Object(k));
    }
    serde_json::to_vec(&json!({"deletions": [], "entities": entities})).unwrap_or_default()
}

mod placed;

#[cfg(test)]
mod tests;
