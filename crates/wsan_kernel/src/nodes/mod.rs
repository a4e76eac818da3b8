//! The three kinds of node, each a state type and a handler from this instant's mail to
//! outputs: [`sensor`], [`corner`], [`actor`]. A node's task (see the executor) is the thin
//! loop that waits for its inbox and calls its kind's handler; handlers never see tokio.
//!
//! Adding a field to a node kind is a local change: its state type lives in its module, in a
//! table of that kind the run keeps ([`Nodes`]).

pub(crate) mod actor;
pub(crate) mod corner;
pub(crate) mod known;
pub(crate) mod sensor;

use std::collections::BTreeMap;

use wsan_model::{ActorConfig, AlarmPolicy, Cell, DispatchConfig, Grid, SimTime};
use wsan_plan::Plan;

use crate::fleet::{Bid, Fleet};
use wsan_event::event::{Event, Goal, Layout, Reason};
use wsan_event::mail::NodeId;

/// Something a node did, for the kernel to carry out after the round.
#[derive(Debug)]
pub(crate) enum Output {
    /// A sensor broadcasts an alarm to every live node in range.
    Broadcast {
        /// Row-major index of the reported cell.
        alarm: u32,
    },
    /// A corner forwards an alarm over its long links to the actors.
    Forward {
        /// Row-major index of the reported cell.
        alarm: u32,
    },
    /// A sensor sends a status report one hop on toward its corner: its own (a new one,
    /// `origin` is the sender) or one it relays.
    Report {
        /// The sensor that made it.
        origin: u32,
        /// Which of its reports.
        seq: u16,
    },
    /// A corner node received a status report.
    ReportArrived,
    /// An actor puts out the cell (row-major index) it stands on.
    Extinguish {
        /// Actor index.
        actor: u32,
        /// Row-major cell index.
        cell: u32,
    },
    /// An actor's own timer, numbered (`None`: past the end of the clock, never).
    Tick {
        /// When.
        at: Option<SimTime>,
        /// Its number.
        n: u32,
    },
    /// An actor begins to put out the cell (row-major index) it stands on, unless another
    /// began first.
    Claim {
        /// Actor index.
        actor: u32,
        /// Row-major cell index.
        cell: u32,
    },
    /// An actor heard an alarm first (central dispatch): the dispatcher learns of the fire.
    Heard {
        /// Row-major cell index.
        cell: u32,
    },
    /// An actor has no fire left (`hungarian`): the dispatcher answers in this instant.
    Free,
    /// An actor that broke down (or cannot get there) hands a fire back to the dispatcher.
    HandBack {
        /// Row-major cell index.
        cell: u32,
    },
    /// An actor's auction bid, to every other working actor.
    Bid(Bid),
    /// An actor's auction for a cell closes one link latency from now.
    Deadline {
        /// Row-major cell index.
        cell: u32,
    },
    /// A plain event for the observer.
    Event(Event<'static>),
    /// A plan for the observer.
    Plan {
        /// Actor index.
        actor: u32,
        /// What for.
        goal: Goal,
        /// The plan.
        plan: Box<Plan>,
        /// Why it was made.
        reason: Reason,
    },
}

/// Where a handler's outputs go: the round's list, each tagged with its node.
pub(crate) struct Out<'a> {
    pub me: NodeId,
    pub list: &'a mut Vec<(NodeId, Output)>,
}

impl Out<'_> {
    #[inline]
    pub fn push(&mut self, o: Output) {
        self.list.push((self.me, o));
    }
}

/// What every handler may read of the run: the layout and the scenario's settings.
#[derive(Debug)]
pub(crate) struct RunCtx {
    pub layout: Layout,
    pub policy: AlarmPolicy,
    pub grid: Grid,
    /// Cell side, metres (an any-angle segment's time is its length over the speed).
    pub cell_size_m: f64,
    /// Whether the map can change during the run, or some actor learns it or avoids fire:
    /// then each actor plans on what it believes ([`known::Known`]).
    pub dynamic: bool,
    pub actors: Vec<ActorConfig>,
    pub dispatch: DispatchConfig,
}

/// The state of every node of a run, a table per kind.
pub(crate) struct Nodes {
    pub sensors: Vec<sensor::SensorState>,
    pub corners: [corner::CornerState; 4],
    pub actors: Vec<actor::ActorState>,
    /// Which actor each alarmed cell goes to, found once per run (`nearest-start`).
    pub assigned: BTreeMap<Cell, u32>,
    /// What the actors share.
    pub fleet: Fleet,
}

impl Nodes {
    /// The nodes of a run of `ctx`'s layout, before anything happens.
    pub fn new(ctx: &RunCtx) -> Nodes {
        Nodes {
            sensors: (0..ctx.layout.sensors())
                .map(|_| sensor::SensorState::new())
                .collect(),
            corners: [corner::CornerState::new(); 4],
            actors: ctx
                .actors
                .iter()
                .enumerate()
                .map(|(i, cfg)| actor::ActorState::new(i as u32, *cfg, ctx))
                .collect(),
            assigned: BTreeMap::new(),
            fleet: Fleet::new(ctx.dispatch.policy, ctx.actors.len(), !ctx.dynamic),
        }
    }
}
