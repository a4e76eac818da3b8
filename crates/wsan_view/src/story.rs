//! A run told from its trace alone: the forest, the actors, where they have been and where
//! they are going, at any instant.

use wsan_model::{Cell, SimTime};
use wsan_trace::replay::start;
use wsan_trace::topics::{Msg, RunStart};
use wsan_trace::view::ViewState;
use wsan_trace::{Topic, Trace, TraceError};

/// Whether a story needs a topic's messages: not the radio copies nor the Foxglove views,
/// which are most of a big trace (pass to [`wsan_trace::read_topics`]).
pub fn needs(topic: Topic) -> bool {
    !matches!(
        topic,
        Topic::Transmit
            | Topic::Delivery
            | Topic::Duplicate
            | Topic::Loss
            | Topic::ViewGrid
            | Topic::ViewScene
            | Topic::ViewEnergy
    )
}

/// The state of a run at one instant, after every message at or before it.
#[derive(Clone, Debug)]
pub struct Snapshot {
    /// The instant, ns.
    pub time_ns: SimTime,
    /// Cells, dead sensors, actor positions and their current plans.
    pub view: ViewState,
    /// Every cell each actor has stood on, in order, from its start.
    pub trails: Vec<Vec<Cell>>,
    /// Per actor: the index in its current plan of the cell it stands on.
    pub progress: Vec<usize>,
    /// When each cell caught fire, ns, row-major (`u64::MAX`: not yet).
    pub arrival_ns: Vec<SimTime>,
}

impl Snapshot {
    /// The part of actor `a`'s plan still ahead of it, from the cell it stands on.
    pub fn ahead(&self, a: usize) -> &[Cell] {
        let plan = &self.view.paths[a];
        plan.get(self.progress[a]..).unwrap_or(&[])
    }
}

/// Walks a trace forward in time, one snapshot at a time.
pub struct Story<'a> {
    trace: &'a Trace,
    start: RunStart,
    next: usize,
    snap: Snapshot,
}

impl<'a> Story<'a> {
    /// The run before its first event. Fails if the trace's layout is malformed.
    pub fn new(trace: &'a Trace) -> Result<Self, TraceError> {
        let start = start(trace)?;
        let view = ViewState::from_start(&start)?;
        let actors = view.actors.len();
        let snap = Snapshot {
            time_ns: 0,
            trails: view.actors.iter().map(|c| vec![*c]).collect(),
            progress: vec![0; actors],
            arrival_ns: vec![SimTime::MAX; view.cells.len()],
            view,
        };
        Ok(Self {
            trace,
            start,
            next: 1,
            snap,
        })
    }

    /// Says where the trace's sensors that stand anywhere stand, for the energy layer's
    /// cells ([`ViewState::place_sensors`]).
    pub fn place_sensors(&mut self, positions: &[(f64, f64)]) -> bool {
        self.snap.view.place_sensors(positions)
    }

    /// The layout the trace starts with.
    pub fn layout(&self) -> &RunStart {
        &self.start
    }

    /// The time of the trace's last message, ns.
    pub fn end_ns(&self) -> SimTime {
        self.trace.messages.last().map_or(0, |m| m.time_ns)
    }

    /// Applies every message at or before `t` (which must not go back in time).
    pub fn advance_to(&mut self, t: SimTime) -> Result<&Snapshot, TraceError> {
        while let Some(m) = self.trace.messages.get(self.next) {
            if m.time_ns > t {
                break;
            }
            // Read once; the view checks every cell and actor index the message names, so
            // indexing below is safe.
            let Some(msg) = Msg::parse(m)? else {
                self.next += 1;
                continue;
            };
            self.snap
                .view
                .apply(&msg)
                .map_err(|e| TraceError::BadMessage {
                    topic: m.topic.name(),
                    time_ns: m.time_ns,
                    reason: e.to_string(),
                })?;
            match msg {
                Msg::Plan(p) => self.snap.progress[p.actor as usize] = 0,
                Msg::Ignition(e) => {
                    let cols = self.snap.view.cols as usize;
                    let i = (e.cell.row - 1) as usize * cols + (e.cell.col - 1) as usize;
                    self.snap.arrival_ns[i] = m.time_ns;
                }
                Msg::Move(v) => {
                    let a = v.actor as usize;
                    self.snap.trails[a].push(v.to);
                    let p = self.snap.progress[a];
                    if self.snap.view.paths[a].get(p + 1) == Some(&v.to) {
                        self.snap.progress[a] = p + 1;
                    }
                }
                _ => {}
            }
            self.next += 1;
        }
        self.snap.time_ns = self.snap.time_ns.max(t);
        Ok(&self.snap)
    }
}
