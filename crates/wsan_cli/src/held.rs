//! A run held by a caller (the Python package's `wsan.Sim`): read and checked as `wsan run`
//! reads a scenario, then stepped, looked at and answered between steps. Its summary is the
//! one `wsan run --json` prints for the same scenario and seed; its picture is the one
//! `wsan render` draws. Errors are the command line's one line, without its prefix.
//!
//! A [`Held`] is not `Send` (the run's tasks live on the thread that made it): a front end
//! keeps it on a thread of its own.

use std::borrow::Cow;
use std::sync::atomic::{AtomicBool, Ordering};

use serde_json::json;
/// A decision as a turn gives it (its parts, for callers that read it natively).
pub use wsan_kernel::{Decision, DecisionActor, DecisionReason, PendingFire};
use wsan_kernel::{Order, RunOptions, Sim, StepError, Summary, SummaryObserver};
use wsan_model::budget::Budget;
use wsan_model::text::oneline;
use wsan_model::{Cell, Scenario, SimTime};
use wsan_trace::{Recorder, RunMeta, Sink, Topic, Trace, TraceMessage};

use crate::input;

/// Keeps every message of a run in memory, for pictures of it while it runs.
#[derive(Default)]
struct Kept(Vec<TraceMessage>);

impl Sink for Kept {
    fn push(&mut self, topic: Topic, time_ns: SimTime, data: &[u8]) -> bool {
        self.0.push(TraceMessage {
            topic,
            time_ns,
            data: data.to_vec(),
        });
        true
    }
}

/// What a held run reports to: its summary, and (for pictures) its trace so far.
struct Watch {
    summary: Option<SummaryObserver>,
    recorder: Option<Recorder<Kept>>,
    fire: FireTally,
}

/// How much has burned: cells that caught fire, and burning cell-time, from the events.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FireTally {
    /// Cells that caught fire so far.
    pub ignited: u64,
    /// Cells burning now.
    pub burning: u64,
    /// Burning cell-nanoseconds up to `at_ns`.
    pub burning_cell_ns: u128,
    /// The time the integral is taken to.
    pub at_ns: SimTime,
}

impl FireTally {
    /// Moves the integral on to `t`.
    fn to(&mut self, t: SimTime) {
        let dt = t.saturating_sub(self.at_ns);
        self.burning_cell_ns += u128::from(self.burning) * u128::from(dt);
        self.at_ns = self.at_ns.max(t);
    }

    /// Burning cell-seconds up to the time it was last moved to.
    pub fn burning_cell_s(&self) -> f64 {
        self.burning_cell_ns as f64 * 1e-9
    }
}

impl wsan_kernel::Observer for Watch {
    fn start(&mut self, layout: &wsan_kernel::Layout, fuel: &[bool]) {
        if let Some(s) = &mut self.summary {
            s.start(layout, fuel);
        }
        if let Some(r) = &mut self.recorder {
            r.start(layout, fuel);
        }
    }
    fn energy_frames(&self) -> Option<SimTime> {
        self.recorder.as_ref().and_then(|r| r.energy_frames())
    }
    fn event(&mut self, t: SimTime, ev: &wsan_kernel::Event<'_>) {
        use wsan_kernel::Event;
        match ev {
            Event::Ignition { .. } => {
                self.fire.to(t);
                self.fire.ignited += 1;
                self.fire.burning += 1;
            }
            Event::BurnOut { .. } | Event::Extinguished { .. } => {
                self.fire.to(t);
                self.fire.burning = self.fire.burning.saturating_sub(1);
            }
            _ => {}
        }
        if let Some(s) = &mut self.summary {
            s.event(t, ev);
        }
        if let Some(r) = &mut self.recorder {
            r.event(t, ev);
        }
    }
    fn deliveries(&mut self, t: SimTime, d: &wsan_kernel::Deliveries<'_>) {
        if let Some(s) = &mut self.summary {
            s.deliveries(t, d);
        }
        if let Some(r) = &mut self.recorder {
            r.deliveries(t, d);
        }
    }
    fn round_deliveries(&mut self, t: SimTime, rd: &wsan_kernel::RoundDeliveries<'_>) {
        if let Some(s) = &mut self.summary {
            s.round_deliveries(t, rd);
        }
        if let Some(r) = &mut self.recorder {
            r.round_deliveries(t, rd);
        }
    }
    fn receivers_from(&self) -> wsan_kernel::NodeId {
        let s = self.summary.as_ref().map(|s| s.receivers_from());
        let r = self.recorder.as_ref().map(|r| r.receivers_from());
        s.into_iter()
            .chain(r)
            .min()
            .unwrap_or(wsan_kernel::NodeId::MAX)
    }
}

/// A cell as a row and a column, as the observation's arrays hold them.
fn pair(c: Cell) -> (i64, i64) {
    (i64::from(c.row), i64::from(c.col))
}

/// The grid and the actors at one instant (what a turn shows), row-major per cell.
#[derive(Clone, Debug)]
pub struct Scene {
    /// Rows of the grid.
    pub rows: u32,
    /// Columns of the grid.
    pub cols: u32,
    /// Every cell's code (`wsan_kernel::cell_code`).
    pub cells: Vec<u8>,
    /// Per actor: row, column, what it is doing (`ActorView::doing`), water left (−1:
    /// unlimited), broken down (0 or 1).
    pub actors: Vec<[i64; 5]>,
}

/// A scenario's state at one instant, row-major where it is per cell.
#[derive(Clone, Debug)]
pub struct Observation {
    /// The grid and the actors.
    pub scene: Scene,
    /// Whether each cell's sensor lives (sensors that stand anywhere: whether a live one
    /// stands in the cell).
    pub sensors_alive: Vec<bool>,
    /// Whether each sensor lives, in sensor order.
    pub sensors: Vec<bool>,
    /// The share of the domain the live sensors cover, for a scenario that names its
    /// deployment (the summary's `coverage`); `None` otherwise.
    pub coverage: Option<f64>,
    /// The pending fires: row, column, when first heard (ns).
    pub fires: Vec<[i64; 3]>,
}

/// How a run is opened.
#[derive(Clone, Copy, Debug)]
struct How {
    seed: Option<u64>,
    /// Keep what pictures need.
    frames: bool,
    /// Someone will answer an external dispatcher.
    caller: bool,
}

/// What a turn ends with: the next decision (or the end) and how the world stands.
#[derive(Clone, Debug)]
pub struct Turn {
    /// Orders of the answer that could not be carried out (dropped).
    pub invalid: u32,
    /// The grid and the actors now.
    pub scene: Scene,
    /// The pending decision, if one waits (as [`Held::pending_decision_json`] gives it).
    pub decision: Option<Decision>,
    /// The decision's costs, actor by actor, fire by fire (its first fires, in its `fires`
    /// order): `None` where the actor is out of action or has no way there.
    pub costs: Vec<Option<u64>>,
    /// How much has burned.
    pub fire: FireTally,
    /// The clock (ns).
    pub now_ns: u64,
}

/// One run, held.
pub struct Held {
    sim: Sim<'static, Watch>,
    /// Its dispatcher is the caller (`policy = "external"`).
    external: bool,
    meta: Option<RunMeta>,
    summary: Option<Summary>,
}

/// One answer for [`Held::decide`]: an actor's index and what it does.
#[derive(Clone, Copy, Debug)]
pub enum Answer {
    /// Take the fire at (row, col).
    Fire(u32, u32, u32),
    /// Carry on.
    CarryOn(u32),
    /// Go home.
    GoHome(u32),
}

impl Held {
    /// The scenario from `source`, read as `wsan run` reads it.
    pub fn open(
        source: crate::api::Source<'_>,
        seed: Option<u64>,
        frames: bool,
        caller: bool,
    ) -> Result<Self, String> {
        let budget = budget()?;
        let l = source.load(&budget)?;
        let how = How {
            seed,
            frames,
            caller,
        };
        Self::start(l.scn, &l.text, &l.origin, &l.what, how, &budget)
    }

    fn start(
        mut scn: Scenario,
        text: &str,
        origin: &str,
        what: &str,
        how: How,
        budget: &Budget,
    ) -> Result<Self, String> {
        let How {
            seed,
            frames,
            caller,
        } = how;
        if let Some(seed) = seed {
            scn.seed = seed;
        }
        if !caller && scn.needs_caller() {
            return Err(oneline(&format!("{what}: {}", Scenario::NEEDS_CALLER)));
        }
        if let Some(why) = scn.deployment_blocker() {
            return Err(oneline(&format!("{what}: {why}")));
        }
        // As `wsan run` holds it (a caller may answer an external dispatcher).
        budget
            .check(&scn)
            .map_err(|e| oneline(&format!("{what}: {e}")))?;
        let meta = frames.then(|| RunMeta::new(text, origin, &scn));
        let external = scn.needs_caller();
        // The trace's coverage, where it keeps one, is the summary's start too.
        let recorder = frames.then(|| Recorder::new(Kept::default(), &scn));
        let start = recorder.as_ref().and_then(Recorder::coverage_decay);
        let watch = Watch {
            summary: Some(SummaryObserver::with_start(&scn, start)),
            recorder,
            fire: FireTally::default(),
        };
        let sim = Sim::from_cow(Cow::Owned(scn), watch, RunOptions::default())
            .map_err(|e| oneline(&e.to_string()))?;
        Ok(Held {
            sim,
            external,
            meta,
            summary: None,
        })
    }

    /// Carries out the next instant; false once the run is over.
    pub fn step(&mut self) -> Result<bool, String> {
        let on = self.sim.step().map_err(step_error)?;
        self.settle();
        Ok(on)
    }

    /// Steps until the next instant would come after `t_ns`, the run ends, a decision
    /// waits, or `stop` is set (then `None`); else whether the run goes on.
    pub fn run_until(&mut self, t_ns: SimTime, stop: &AtomicBool) -> Result<Option<bool>, String> {
        loop {
            if self.sim.is_done() {
                return Ok(Some(false));
            }
            // Nothing left at all: the next step ends the run.
            if self.sim.pending_decision().is_some() || self.sim.next_at().is_some_and(|n| n > t_ns)
            {
                return Ok(Some(true));
            }
            if stop.swap(false, Ordering::Relaxed) {
                return Ok(None);
            }
            self.step()?;
        }
    }

    /// Steps to the end of the run; false if `stop` was set first (the run stopped between
    /// two instants). A decision left unanswered is an error naming it.
    pub fn run_to_end(&mut self, stop: &AtomicBool) -> Result<bool, String> {
        while !self.sim.is_done() {
            if stop.swap(false, Ordering::Relaxed) {
                return Ok(false);
            }
            self.step()?;
        }
        Ok(true)
    }

    /// Once the run is over, its summary is made (once).
    fn settle(&mut self) {
        if self.sim.is_done() && self.summary.is_none() {
            if let Some(obs) = self.sim.observer_mut().summary.take() {
                self.summary = Some(obs.finish());
            }
        }
    }

    /// The share of the domain the live sensors cover now (`None` for a scenario that
    /// names no deployment): the summary's once the run is over and summed up.
    fn coverage_now(&mut self) -> Option<f64> {
        match &self.summary {
            Some(s) => s.coverage.as_ref().map(|c| c.end),
            None => self
                .sim
                .observer_mut()
                .summary
                .as_mut()
                .and_then(SummaryObserver::coverage_now),
        }
    }

    /// Whether its dispatcher is the caller (`[dispatch] policy = "external"`).
    pub fn external(&self) -> bool {
        self.external
    }

    /// The virtual time, ns.
    pub fn now_ns(&self) -> SimTime {
        self.sim.now()
    }

    /// Whether the run is over.
    pub fn done(&self) -> bool {
        self.sim.is_done()
    }

    /// The grid and the actors now.
    pub fn scene(&self) -> Scene {
        let layout = self.sim.layout();
        let actors = self
            .sim
            .actors()
            .iter()
            .map(|a| {
                let (r, c) = pair(a.cell);
                let water = a.water.map_or(-1, i64::from);
                [r, c, i64::from(a.doing), water, i64::from(a.broken)]
            })
            .collect();
        Scene {
            rows: layout.rows,
            cols: layout.cols,
            cells: self.sim.cells(),
            actors,
        }
    }

    /// The state now.
    pub fn observe(&mut self) -> Observation {
        let fires = self
            .sim
            .fires()
            .iter()
            .map(|f| {
                let (r, c) = pair(f.cell);
                [r, c, i64::try_from(f.heard_at_ns).unwrap_or(i64::MAX)]
            })
            .collect();
        Observation {
            scene: self.scene(),
            sensors_alive: self.sim.sensors_alive(),
            sensors: self.sim.each_sensor_alive(),
            coverage: self.coverage_now(),
            fires,
        }
    }

    /// The decision the external dispatcher waits for, as JSON text (`null` if none).
    pub fn pending_decision_json(&mut self) -> String {
        self.sim
            .pending_decision()
            .map_or_else(|| "null".to_string(), |d| decision_json(d).to_string())
    }

    /// Answers the pending decision.
    pub fn decide(&mut self, answers: &[Answer]) -> Result<(), String> {
        let orders: Vec<Order> = answers
            .iter()
            .map(|a| match *a {
                Answer::Fire(actor, row, col) => Order::Fire {
                    actor,
                    cell: Cell::new(row, col),
                },
                Answer::CarryOn(actor) => Order::CarryOn { actor },
                Answer::GoHome(actor) => Order::GoHome { actor },
            })
            .collect();
        self.sim
            .decide(&orders)
            .map_err(|e| oneline(&e.to_string()))
    }

    /// How much has burned, up to now.
    pub fn fire_tally(&mut self) -> FireTally {
        let now = self.sim.now();
        let tally = &mut self.sim.observer_mut().fire;
        tally.to(now);
        *tally
    }

    /// One turn of a caller that answers every decision (a learning environment): carries
    /// out `answers` to the pending decision, dropping the orders that cannot be carried out
    /// (a fire not pending, an actor out of action, no way there), then runs on to the next
    /// decision or the end, weighing each actor's way to its first `cost_fires` fires.
    /// `None` if `stop` was set first.
    pub fn turn(
        &mut self,
        answers: Option<&[Answer]>,
        cost_fires: usize,
        stop: &AtomicBool,
    ) -> Result<Option<Turn>, String> {
        let mut invalid = 0;
        if let (Some(answers), Some(d)) = (answers, self.sim.pending_decision().cloned()) {
            let mut kept = Vec::new();
            for a in answers {
                if let Answer::Fire(actor, row, col) = *a {
                    let cell = Cell::new(row, col);
                    let ok = d.actors.get(actor as usize).is_some_and(|x| !x.out)
                        && d.fires.iter().any(|f| f.cell == cell)
                        && self.sim.cost(actor, cell).ok().flatten().is_some();
                    if !ok {
                        invalid += 1;
                        continue;
                    }
                }
                kept.push(*a);
            }
            self.decide(&kept)?;
        }
        if self.run_until(SimTime::MAX, stop)?.is_none() {
            return Ok(None);
        }
        let decision = self.sim.pending_decision().cloned();
        let mut costs = Vec::new();
        if let Some(d) = &decision {
            let cells: Vec<Cell> = d.fires.iter().take(cost_fires).map(|f| f.cell).collect();
            for a in &d.actors {
                if a.out {
                    costs.extend(std::iter::repeat_n(None, cells.len()));
                } else {
                    let weighed = self
                        .sim
                        .costs(a.index, &cells)
                        .map_err(|e| oneline(&e.to_string()))?;
                    costs.extend(weighed);
                }
            }
        }
        Ok(Some(Turn {
            invalid,
            now_ns: self.sim.now(),
            scene: self.scene(),
            costs,
            fire: self.fire_tally(),
            decision,
        }))
    }

    /// The cost of `actor`'s own plan from where it stands to (row, col), as `hungarian`
    /// weighs it; `None` when its planner finds no way.
    pub fn cost(&mut self, actor: u32, row: u32, col: u32) -> Result<Option<u64>, String> {
        self.sim
            .cost(actor, Cell::new(row, col))
            .map_err(|e| oneline(&e.to_string()))
    }

    /// [`Held::cost`] to each of `cells`, weighed together.
    pub fn costs(&mut self, actor: u32, cells: &[(u32, u32)]) -> Result<Vec<Option<u64>>, String> {
        let cells: Vec<Cell> = cells.iter().map(|&(r, c)| Cell::new(r, c)).collect();
        self.sim
            .costs(actor, &cells)
            .map_err(|e| oneline(&e.to_string()))
    }

    /// The summary as `wsan run --json` prints it; an error before the run is over.
    pub fn summary_json(&self) -> Result<String, String> {
        match &self.summary {
            Some(s) => Ok(crate::report::summary_json(s)),
            None => Err(format!(
                "the run is not over (at {} s): its summary comes after run_to_end()",
                self.sim.now() as f64 * 1e-9
            )),
        }
    }

    /// The picture `wsan render` draws at this instant, as RGB pixels: width, height and
    /// the pixels. An error if the run was opened without frames.
    pub fn frame(&mut self, size: Option<u32>) -> Result<(u32, u32, Vec<u8>), String> {
        let now = self.sim.now();
        let Some(meta) = self.meta.clone() else {
            return Err("this Sim keeps no pictures (it was made with frames=False)".to_string());
        };
        let Some(rec) = self.sim.observer_mut().recorder.as_mut() else {
            return Err("this Sim keeps no pictures".to_string());
        };
        let messages = std::mem::take(&mut rec.sink_mut().0);
        let trace = Trace { meta, messages };
        let drawn = wsan_view::pixels(&trace, now, size);
        rec.sink_mut().0 = trace.messages;
        drawn.map_err(|e| oneline(&e.to_string()))
    }
}

/// The command line's default budget.
fn budget() -> Result<Budget, String> {
    input::budget(None, None, None).map_err(line)
}

fn line(e: input::CliError) -> String {
    oneline(&e.to_string())
}

fn step_error(e: StepError) -> String {
    oneline(&e.to_string())
}

fn cell_json(c: Cell) -> serde_json::Value {
    json!([c.row, c.col])
}

/// A decision as JSON: `at_ns`, `reasons` (`{"kind": "alarm", "cell": [r, c]}`,
/// `{"kind": "free", "actor": i}`, `{"kind": "handed-back", "actor": i, "cell": [r, c]}`),
/// `actors` and `fires`.
fn decision_json(d: &Decision) -> serde_json::Value {
    let reasons: Vec<_> = d
        .reasons
        .iter()
        .map(|r| match *r {
            DecisionReason::Alarm { cell } => json!({"kind": "alarm", "cell": cell_json(cell)}),
            DecisionReason::Free { actor } => json!({"kind": "free", "actor": actor}),
            DecisionReason::HandedBack { actor, cell } => {
                json!({"kind": "handed-back", "actor": actor, "cell": cell_json(cell)})
            }
        })
        .collect();
    let actors: Vec<_> = d
        .actors
        .iter()
        .map(|a| {
            json!({
                "index": a.index,
                "cell": cell_json(a.cell),
                "busy": a.busy,
                "available": a.available,
                "task": a.task.map(cell_json),
                "out": a.out,
            })
        })
        .collect();
    let fires: Vec<_> = d
        .fires
        .iter()
        .map(|f| json!({"cell": cell_json(f.cell), "heard_at_ns": f.heard_at_ns}))
        .collect();
    json!({"at_ns": d.at_ns, "reasons": reasons, "actors": actors, "fires": fires})
}
