//! The run summary (`run --json`, see `docs/summary.md`), folded from the event stream by an observer.

use serde::{Deserialize, Serialize};
use wsan_model::{Cell, Scenario, SimTime};
use wsan_plan::path_length;
use wsan_world::CellFire;

pub use crate::account::{DeadBy, EnergySummary, MinMeanMax, Reports, SpentJ};
use crate::event::{
    sensor_named, Cause, Deliveries, Event, Layout, Node, NodeId, Observer, RoundDeliveries,
};

mod coverage;
use coverage::Coverage;
pub use coverage::CoverageSummary;

/// Rows and columns.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct GridSize {
    /// Rows.
    pub rows: u32,
    /// Columns.
    pub cols: u32,
    /// Grid changes that happened (`[[grid.changes]]` up to the run's end).
    #[serde(default)]
    pub changes: u64,
}

/// A cell and a time.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct CellTime {
    /// The cell.
    pub cell: Cell,
    /// When, in ns.
    pub time_ns: SimTime,
}

/// Bounding box of every cell that ever burned.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Extent {
    /// Smallest row.
    pub min_row: u32,
    /// Largest row.
    pub max_row: u32,
    /// Smallest column.
    pub min_col: u32,
    /// Largest column.
    pub max_col: u32,
}

/// What the fire did.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct FireSummary {
    /// The scenario's ignitions that took (a cell without fuel does not ignite).
    pub ignitions: Vec<CellTime>,
    /// Cells that ever burned.
    pub burned_cells: u64,
    /// Cells that burned out by themselves.
    pub burned_out_cells: u64,
    /// Cells put out by an actor.
    pub extinguished_cells: u64,
    /// Cells still burning at the end.
    pub burning_at_end: u64,
    /// Bounding box of the burned cells, `null` if none burned.
    pub extent: Option<Extent>,
}

/// Radio traffic.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema,
)]
pub struct Messages {
    /// Transmissions: a broadcast is one; a corner's forward is one per actor link.
    pub sent: u64,
    /// Arrivals at any node, duplicates included.
    pub delivered: u64,
    /// Arrivals that were not a first copy.
    pub duplicates: u64,
    /// Arrivals dropped by link loss.
    pub lost: u64,
}

/// What happened to the alarms.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Alarms {
    /// Detections by sensors.
    pub detections: u64,
    /// Alarms raised (detections the alarm policy let through).
    pub raised: u64,
    /// Alarms whose first copy reached a corner node.
    pub reached_corner: u64,
    /// Alarms whose first copy reached an actor.
    pub reached_actor: u64,
    /// Cells whose alarm never reached any corner node, in row-major order.
    pub undelivered: Vec<Cell>,
    /// Corner nodes every one of whose in-range sensors died (0 top-left, 1 top-right,
    /// 2 bottom-left, 3 bottom-right).
    pub isolated_corners: Vec<u8>,
}

/// What one actor did.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ActorSummary {
    /// Actor index.
    pub id: u32,
    /// Start (home) cell.
    pub start: Cell,
    /// Planner name.
    pub planner: String,
    /// Every cell it stood on, in order, starting at its start.
    pub path: Vec<Cell>,
    /// Steps taken.
    pub moves: u64,
    /// Length travelled in cells (1 per straight step, √2 per diagonal).
    pub length: f64,
    /// Whether every plan it made reached its goal.
    pub reached: bool,
    /// The first plan failure, if any.
    pub failure: Option<String>,
    /// What the failed plan was for: `fire` or `home`.
    pub failure_goal: Option<String>,
    /// When it put out its last cell.
    pub extinguished_ns: Option<SimTime>,
    /// When it arrived home after its last task; `null` if it was not home at the end.
    pub returned_ns: Option<SimTime>,
    /// Every cell it put out, with the time.
    pub extinguished: Vec<CellTime>,
    /// Alarms it received (first copies) and took.
    pub alarms_accepted: u64,
    /// Plans it made.
    pub plans: u64,
    /// Fires it was given (`/dispatch/assign` messages naming it), handed-on ones included.
    #[serde(default)]
    pub tasks: u64,
    /// Cells it put out.
    #[serde(default)]
    pub cells_put_out: u64,
    /// Times it finished refilling its water.
    #[serde(default)]
    pub refills: u64,
    /// Distance walked in metres (`length` · `grid.cell_size_m`).
    #[serde(default)]
    pub distance_m: f64,
    /// Time busy: from taking a fire until it has none left (walking to fires, putting them
    /// out, going to refill and refilling), in ns.
    #[serde(default)]
    pub busy_ns: SimTime,
    /// When it broke down; `null` if it did not.
    #[serde(default)]
    pub broke_down_ns: Option<SimTime>,
    /// Plans after the first for the same task (re-made because what it knew blocked its
    /// path, or could shorten it).
    #[serde(default)]
    pub replans: u64,
    /// Search nodes its plans expanded over the run (`paper`: the cells its rule decided a
    /// step from; D* Lite: each repair's own).
    #[serde(default)]
    pub expanded: u64,
    /// `paper`: steps its rule found blocked (the cell it had chosen was blocked when it
    /// came to take it).
    #[serde(default)]
    pub blocked_steps: u64,
    /// Why the failed plan was made: `task`, `blocked` or `shorter`.
    #[serde(default)]
    pub failure_reason: Option<String>,
}

/// How the fleet did, and what dispatching it took.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct FleetSummary {
    /// The dispatch policy.
    pub policy: String,
    /// When the last burning cell stopped burning (put out or burned out), `null` if a cell
    /// still burned at the end or none ever burned.
    pub all_out_ns: Option<SimTime>,
    /// Cells that ever burned (as `fire.burned_cells`).
    pub burned_cells: u64,
    /// What the dispatch did.
    pub dispatch: DispatchCounts,
    /// The fires an actor heard of that no actor was ever given (nor put out), in cell order,
    /// with why: `no-working-actor` (every actor had broken down), `unreachable` (no working
    /// actor can reach it from where it stands, on the map it knows), `burned-out` (it burned
    /// out by itself first) or `pending` (it still burned, within reach, when the run ended).
    #[serde(default)]
    pub unserved: Vec<UnservedFire>,
    /// Cells that caught fire whose alarm no actor heard: the alarm policy kept it quiet (a
    /// detection near an alarm already raised, under `new-area` or `first-only`) or it never
    /// reached an actor. The actors never learn of them; 0 without actors.
    #[serde(default)]
    pub unheard_cells: u64,
}

/// A fire the fleet heard of and never gave to an actor.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct UnservedFire {
    /// The fire's cell.
    pub cell: Cell,
    /// Why: `no-working-actor`, `unreachable`, `burned-out` or `pending`.
    pub reason: String,
}

/// Dispatch counts.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema,
)]
pub struct DispatchCounts {
    /// Fires given to an actor (every `/dispatch/assign` message).
    pub assignments: u64,
    /// Those that took a fire from another actor (handed on after a breakdown or failure,
    /// or moved by `hungarian`).
    pub reassignments: u64,
    /// Auction bids sent, one per receiving actor.
    pub bids_sent: u64,
    /// Of those, lost on the actors' link.
    pub bids_lost: u64,
}

/// The run summary.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Summary {
    /// The seed the run used.
    pub seed: u64,
    /// Grid size.
    pub grid: GridSize,
    /// The fire.
    pub fire: FireSummary,
    /// The first detection by any sensor.
    pub first_detection: Option<CellTime>,
    /// When the first alarm reached any actor.
    pub alarm_at_actor_ns: Option<SimTime>,
    /// Radio traffic.
    pub messages: Messages,
    /// Alarms.
    pub alarms: Alarms,
    /// Sensors that died in the fire.
    pub sensors_dead: u64,
    /// The actors.
    pub actors: Vec<ActorSummary>,
    /// The fleet as a whole.
    #[serde(default)]
    pub fleet: FleetSummary,
    /// Time of the last event.
    pub end_ns: SimTime,
    /// Whether `until_s` stopped the run with events still scheduled.
    pub cut_short: bool,
    /// The `run.stop_when` state that ended the run; absent when none did.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stopped_by: Option<String>,
    /// The energy account; absent without an energy model and status reports.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub energy: Option<EnergySummary>,
    /// Coverage over the run; present when the scenario names its deployment or sensing
    /// range (`sensors.deployment`, `sensors.sensing_range_m`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coverage: Option<CoverageSummary>,
}

/// Builds a [`Summary`] from the event stream.
#[derive(Debug)]
pub struct SummaryObserver {
    s: Summary,
    /// Coverage as sensors die, when the summary reports it.
    coverage: Option<Coverage>,
    layout: Option<Layout>,
    configured: Vec<(Cell, SimTime)>,
    // Every cell's fire state, as the world keeps it, with the summary's own marks.
    cells: Vec<CellFire>,
    obstacles: Vec<u32>,
    cols: u32,
    cell_size_m: f64,
    /// When a cell last stopped burning.
    last_out: SimTime,
    /// Whether rounds come whole ([`Observer::round_deliveries`]): then their copies are
    /// totalled there, not receiver by receiver (an observer that wraps this one and does
    /// not pass rounds on still gets them totalled).
    rounds: bool,
}

/// A cell's alarm was raised.
const RAISED: u8 = CellFire::SPARE[0];
/// Its first copy reached a corner node.
const CORNERED: u8 = CellFire::SPARE[1];
/// Its first copy reached an actor.
const ACTORED: u8 = CellFire::SPARE[2];

impl SummaryObserver {
    /// A builder for a run of `scenario` (with its seed).
    pub fn new(scenario: &Scenario) -> Self {
        let coverage = scenario
            .deployment
            .named
            .then(|| Coverage::new(scenario, None));
        Self::built(scenario, coverage)
    }

    fn built(scenario: &Scenario, coverage: Option<Coverage>) -> Self {
        let seed = scenario.seed;
        let g = &scenario.grid;
        let actors = scenario
            .actors
            .iter()
            .enumerate()
            .map(|(i, a)| ActorSummary {
                id: i as u32,
                start: a.start,
                planner: a.planner.name().to_string(),
                path: vec![a.start],
                moves: 0,
                length: 0.0,
                reached: true,
                failure: None,
                failure_goal: None,
                extinguished_ns: None,
                returned_ns: None,
                extinguished: Vec::new(),
                alarms_accepted: 0,
                plans: 0,
                tasks: 0,
                cells_put_out: 0,
                refills: 0,
                distance_m: 0.0,
                busy_ns: 0,
                broke_down_ns: None,
                replans: 0,
                expanded: 0,
                blocked_steps: 0,
                failure_reason: None,
            })
            .collect();
        Self {
            s: Summary {
                seed,
                grid: GridSize {
                    rows: g.rows(),
                    cols: g.cols(),
                    changes: 0,
                },
                fire: FireSummary {
                    ignitions: Vec::new(),
                    burned_cells: 0,
                    burned_out_cells: 0,
                    extinguished_cells: 0,
                    burning_at_end: 0,
                    extent: None,
                },
                first_detection: None,
                alarm_at_actor_ns: None,
                messages: Messages::default(),
                alarms: Alarms::default(),
                sensors_dead: 0,
                actors,
                fleet: FleetSummary {
                    policy: scenario.dispatch.policy.name().to_string(),
                    all_out_ns: None,
                    burned_cells: 0,
                    dispatch: DispatchCounts::default(),
                    unserved: Vec::new(),
                    unheard_cells: 0,
                },
                end_ns: 0,
                cut_short: false,
                stopped_by: None,
                energy: None,
                coverage: None,
            },
            coverage,
            layout: None,
            configured: scenario
                .fire
                .ignitions
                .iter()
                .map(|i| (i.cell, i.at_ns))
                .collect(),
            // Filled in when the run starts and says which cells hold fuel.
            cells: vec![CellFire::default(); g.len()],
            obstacles: g.obstacles().map(|c| g.index(c) as u32).collect(),
            cols: g.cols(),
            cell_size_m: scenario.cell_size_m,
            last_out: 0,
            rounds: false,
        }
    }

    fn idx(&self, c: Cell) -> usize {
        (c.row - 1) as usize * self.cols as usize + (c.col - 1) as usize
    }

    /// A first copy of `alarm` reached node `to` at `t`.
    fn first_copy(&mut self, t: SimTime, to: NodeId, alarm: Cell) {
        // At a sensor it changes nothing more here (most of a flood).
        let node = match self.layout {
            Some(l) if to >= l.sensors() => l.node(to),
            _ => return,
        };
        let i = self.idx(alarm);
        match node {
            Some(Node::Corner(_)) if !self.cells[i].marked(CORNERED) => {
                self.cells[i].mark(CORNERED);
                self.s.alarms.reached_corner += 1;
            }
            Some(Node::Actor(_)) => {
                if self.s.alarm_at_actor_ns.is_none() {
                    self.s.alarm_at_actor_ns = Some(t);
                }
                if !self.cells[i].marked(ACTORED) {
                    self.cells[i].mark(ACTORED);
                    self.s.alarms.reached_actor += 1;
                }
            }
            _ => {}
        }
    }

    /// The share of the domain the live sensors cover now, for a scenario that names its
    /// deployment (as the summary's `coverage` is kept); `None` otherwise.
    pub fn coverage_now(&mut self) -> Option<f64> {
        self.coverage.as_mut().map(Coverage::now)
    }

    /// The summary after the last event.
    pub fn finish(mut self) -> Summary {
        let s = &mut self.s;
        s.coverage = self.coverage.take().map(|c| c.finish(&self.cells));
        s.fire.burning_at_end = self.cells.iter().filter(|f| f.is_burning()).count() as u64;
        let cols = self.cols as usize;
        s.alarms.undelivered = self
            .cells
            .iter()
            .enumerate()
            .filter(|(_, f)| f.marked(RAISED) && !f.marked(CORNERED))
            .map(|(i, _)| Cell::new((i / cols) as u32 + 1, (i % cols) as u32 + 1))
            .collect();
        for a in &mut s.actors {
            let length = path_length(&a.path);
            a.length = (length * 1e6).round() / 1e6;
            a.distance_m = (length * self.cell_size_m * 1e6).round() / 1e6;
            a.cells_put_out = a.extinguished.len() as u64;
        }
        s.fleet.burned_cells = s.fire.burned_cells;
        s.fleet.all_out_ns =
            (s.fire.burned_cells > 0 && s.fire.burning_at_end == 0).then_some(self.last_out);
        self.s
    }

    /// Copies delivered to a corner node or an actor, `fresh` when not all duplicates: the
    /// first copies among them. (Out of line, so that whether a sensor's copies were all
    /// duplicates, anyone's guess, is never asked first.)
    #[inline(never)]
    fn at_corner_or_actor(&mut self, t: SimTime, d: &Deliveries<'_>, fresh: bool) {
        if !fresh {
            return;
        }
        for ev in d.events() {
            if let Event::Delivery {
                to,
                alarm,
                duplicate: false,
                ..
            } = ev
            {
                self.first_copy(t, to, alarm);
            }
        }
    }
}

impl SummaryObserver {
    /// Adds `n` copies delivered at `t`, `dup` of them duplicates, to the totals.
    fn total(&mut self, t: SimTime, (n, dup): (u64, u64)) {
        if n > 0 {
            self.s.end_ns = t;
            self.s.messages.delivered += n;
            self.s.messages.duplicates += dup;
        }
    }
}

impl Observer for SummaryObserver {
    fn start(&mut self, layout: &Layout, fuel: &[bool]) {
        self.layout = Some(*layout);
        for (c, &f) in self.cells.iter_mut().zip(fuel) {
            *c = CellFire::new(f, false);
        }
        for &i in &self.obstacles {
            self.cells[i as usize] = CellFire::new(false, true);
        }
    }

    fn deliveries(&mut self, t: SimTime, d: &Deliveries<'_>) {
        // Only first copies at corner nodes and actors change anything but the totals.
        let further = self.layout.is_some_and(|l| d.to() >= l.sensors());
        if self.rounds && !further {
            return;
        }
        let (n, dup) = d.counts();
        if n == 0 {
            return;
        }
        if !self.rounds {
            self.total(t, (n, dup));
        }
        if further {
            self.at_corner_or_actor(t, d, dup < n);
        }
    }

    fn round_deliveries(&mut self, t: SimTime, r: &RoundDeliveries<'_>) {
        self.rounds = true;
        self.total(t, r.counts());
    }

    /// With rounds totalled whole, only corner nodes' and actors' copies are wanted one
    /// receiver at a time.
    fn receivers_from(&self) -> NodeId {
        match self.layout {
            Some(l) if self.rounds => l.sensors(),
            _ => 0,
        }
    }

    fn event(&mut self, t: SimTime, ev: &Event<'_>) {
        self.s.end_ns = t;
        match ev {
            Event::WorldChange { .. } => self.s.grid.changes += 1,
            Event::Sensed { .. } => {}
            Event::Ignition { cell } => {
                let i = self.idx(*cell);
                self.cells[i].ignite();
                self.s.fire.burned_cells += 1;
                if self.configured.contains(&(*cell, t))
                    && !self.s.fire.ignitions.iter().any(|x| x.cell == *cell)
                {
                    self.s.fire.ignitions.push(CellTime {
                        cell: *cell,
                        time_ns: t,
                    });
                }
                let e = self.s.fire.extent.get_or_insert(Extent {
                    min_row: cell.row,
                    max_row: cell.row,
                    min_col: cell.col,
                    max_col: cell.col,
                });
                e.min_row = e.min_row.min(cell.row);
                e.max_row = e.max_row.max(cell.row);
                e.min_col = e.min_col.min(cell.col);
                e.max_col = e.max_col.max(cell.col);
            }
            Event::BurnOut { cell } => {
                let i = self.idx(*cell);
                self.cells[i].burn_out();
                self.s.fire.burned_out_cells += 1;
                self.last_out = t;
            }
            Event::SensorDied {
                cell,
                sensor,
                cause,
            } => {
                if *cause == Cause::Fire {
                    self.s.sensors_dead += 1;
                }
                if let Some(c) = &mut self.coverage {
                    c.die(t, sensor_named(self.cols, *cell, *sensor));
                }
            }
            Event::CornerDied { .. } | Event::EnergyFrame { .. } => {}
            Event::Detection { cell, raised, .. } => {
                self.s.alarms.detections += 1;
                let i = self.idx(*cell);
                if let Some(c) = &mut self.coverage {
                    c.detected(i);
                }
                if self.s.first_detection.is_none() {
                    self.s.first_detection = Some(CellTime {
                        cell: *cell,
                        time_ns: t,
                    });
                }
                if *raised {
                    self.s.alarms.raised += 1;
                    let i = self.idx(*cell);
                    self.cells[i].mark(RAISED);
                }
            }
            Event::Transmit { .. } => self.s.messages.sent += 1,
            Event::Delivery {
                to,
                alarm,
                duplicate,
                ..
            } => {
                self.s.messages.delivered += 1;
                if *duplicate {
                    self.s.messages.duplicates += 1;
                } else {
                    self.first_copy(t, *to, *alarm);
                }
            }
            Event::Loss { .. } => self.s.messages.lost += 1,
            Event::CornerForward { .. } => {}
            Event::ActorAlarm {
                actor, accepted, ..
            } => {
                if *accepted {
                    self.s.actors[*actor as usize].alarms_accepted += 1;
                }
            }
            Event::Plan {
                actor,
                plan,
                goal,
                reason,
            } => {
                let a = &mut self.s.actors[*actor as usize];
                a.plans += 1;
                a.expanded += plan.expanded;
                if *reason != crate::event::Reason::Task {
                    a.replans += 1;
                    if *reason == crate::event::Reason::Blocked && plan.planner == "paper" {
                        a.blocked_steps += 1;
                    }
                }
                if let Some(f) = &plan.failure {
                    if a.failure.is_none() {
                        a.failure = Some(f.name().to_string());
                        a.failure_goal = Some(goal.name().to_string());
                        a.failure_reason = Some(reason.name().to_string());
                        a.reached = false;
                    }
                }
            }
            Event::Move { actor, to, .. } => {
                let a = &mut self.s.actors[*actor as usize];
                a.path.push(*to);
                a.moves += 1;
                // Away again: only a return after its last task counts.
                a.returned_ns = None;
            }
            Event::ExtinguishStart { .. } => {}
            Event::Extinguished { actor, cell } => {
                let i = self.idx(*cell);
                self.cells[i].put_out();
                self.s.fire.extinguished_cells += 1;
                self.last_out = t;
                let a = &mut self.s.actors[*actor as usize];
                a.extinguished.push(CellTime {
                    cell: *cell,
                    time_ns: t,
                });
                a.extinguished_ns = Some(t);
            }
            Event::Returned { actor, .. } => self.s.actors[*actor as usize].returned_ns = Some(t),
            Event::Assign {
                actor, reassigned, ..
            } => {
                self.s.actors[*actor as usize].tasks += 1;
                self.s.fleet.dispatch.assignments += 1;
                self.s.fleet.dispatch.reassignments += u64::from(*reassigned);
            }
            Event::Bid { lost, .. } => {
                self.s.fleet.dispatch.bids_sent += 1;
                self.s.fleet.dispatch.bids_lost += u64::from(*lost);
            }
            Event::Refill { actor, done, .. } => {
                self.s.actors[*actor as usize].refills += u64::from(*done);
            }
            Event::BrokeDown { actor, .. } => {
                self.s.actors[*actor as usize].broke_down_ns = Some(t);
            }
            Event::Finished {
                isolated_corners,
                cut_short,
                stopped_by,
                energy,
                fleet,
            } => {
                for (a, b) in self.s.actors.iter_mut().zip(fleet.busy_ns.iter()) {
                    a.busy_ns = *b;
                }
                self.s.fleet.unheard_cells = fleet.unheard;
                self.s.fleet.unserved = fleet
                    .unserved
                    .iter()
                    .map(|&(cell, why)| UnservedFire {
                        cell,
                        reason: why.name().to_string(),
                    })
                    .collect();
                self.s.alarms.isolated_corners = isolated_corners.to_vec();
                self.s.cut_short = *cut_short;
                self.s.stopped_by = stopped_by.map(|s| s.name().to_string());
                self.s.energy = energy.as_deref().cloned();
            }
        }
    }
}
