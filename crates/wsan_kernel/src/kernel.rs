//! The time loop: the kernel owns the clock and the event queue, applies each instant's world
//! events and delivers its mail round by round to the node tasks (`round.rs`), carrying out
//! what they did. [`crate::Sim`] drives it an instant at a time: [`Kernel::begin`], then
//! [`Kernel::instant`] until [`Kernel::over`], then [`Kernel::finish`].
//!
//! The other rooms of the kernel hang their parts of it here: the radio and the links
//! (`transmit.rs`), the energy account (`ledger.rs`), the network's milestones (`life.rs`),
//! the dispatcher (`dispatch/`).

use std::borrow::Cow;

use wsan_event::event::Layout;
use wsan_event::mail::{Mail, MailKind, NodeId};
use wsan_event::Reports;
use wsan_model::{Scenario, SimTime, StopWhen};
use wsan_world::rng::Streams;
use wsan_world::{World, WorldEvent};

use crate::dispatch::Dispatch;
use crate::executor::Tasks;
use crate::inbox::Round;
use crate::ledger::Costs;
use crate::life::Life;
use crate::nodes::{Nodes, Output, RunCtx};
use crate::queue::EventQueue;
use crate::radio::Topology;
use crate::sort::SortRoom;
use crate::state::State;

/// The order in which the kernel wakes (and first spawns) the nodes that have mail in a
/// round. Results never depend on it; it exists so tests can prove that.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum WakeOrder {
    /// Increasing node id (the normal order).
    #[default]
    Ascending,
    /// Decreasing node id.
    Descending,
    /// A seeded shuffle per round.
    Shuffled(u64),
}

/// Knobs of one run that are not part of the scenario.
#[derive(Clone, Copy, Debug, Default)]
pub struct RunOptions {
    /// Wake order of node tasks (tests only; results do not depend on it).
    pub wake_order: WakeOrder,
    /// Leave the run's tasks in memory when it ends instead of parking or tearing them
    /// down: for the last run of a process, whose exit hands the memory back anyway
    /// (tearing down a million tasks takes tokio about a tenth of a second). Each such run
    /// keeps its memory until the process ends, so never set it for runs in a loop.
    pub skip_teardown: bool,
}

/// How a run went, besides what the observer saw.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RunStats {
    /// Virtual time of the last event.
    pub end_ns: SimTime,
    /// Rounds (instants with mail, counted once per round).
    pub rounds: u64,
    /// Node tasks spawned by this run. Tasks parked by an earlier run of the same layout on
    /// this thread are woken again instead, and not counted.
    pub tasks: u64,
    /// Times a node was handed mail (at most once per node per round; never for a round
    /// that brought it only copies of alarms it had seen).
    pub wakes: u64,
}

/// The allocations a run grows (the queue's buckets, a round's mail), handed from one run
/// on a thread to the next, empty, so a small run does not regrow them every time.
#[derive(Default)]
pub(crate) struct Buffers {
    queue: EventQueue<WorldEvent, Mail>,
    round: Round,
    out: Vec<(NodeId, Output)>,
    round_mail: Vec<Mail>,
    sort_room: SortRoom,
    scratch: Vec<Mail>,
}

/// Empties a buffer for the next run, keeping its allocation.
fn emptied<T>(v: &mut Vec<T>) -> Vec<T> {
    let mut v = std::mem::take(v);
    v.clear();
    v
}

/// Where the time loop stands between instants.
#[derive(Default)]
pub(crate) struct Clock {
    /// The interval of energy frames, when an observer wants them and a model is on.
    pub frames: Option<SimTime>,
    pub last_frame: Option<SimTime>,
    /// The `run.stop_when` state that ended the run.
    pub stopped: Option<StopWhen>,
    /// Where `run.until_s` cut the run short.
    pub cut_short: Option<SimTime>,
    /// The instant last carried out.
    pub now: SimTime,
}

/// One run's kernel: the scenario, the queue, the node tasks and what the rooms keep.
pub(crate) struct Kernel<'s> {
    pub scn: Cow<'s, Scenario>,
    pub tasks: Tasks,
    pub queue: EventQueue<WorldEvent, Mail>,
    pub topo: Topology,
    pub streams: Streams,
    pub layout: Layout,
    pub opts: RunOptions,
    pub rounds: u64,
    pub wakes: u64,
    pub round_mail: Vec<Mail>,
    pub sort_room: SortRoom,
    pub scratch: Vec<Mail>,
    /// Where a radio graph that finds neighbours when asked writes them.
    pub room: Vec<u32>,
    /// Packet costs, when an energy model is on.
    pub costs: Option<Costs>,
    pub reports: Reports,
    pub life: Life,
    /// The dispatcher: what it learned this round, its policy, a decision it waits for.
    pub dispatch: Dispatch,
    pub clock: Clock,
}

impl<'s> Kernel<'s> {
    /// The kernel of a run of `scn` over `world` (the scenario's, before anything happens).
    pub fn new(
        scn: Cow<'s, Scenario>,
        world: World,
        layout: Layout,
        opts: RunOptions,
        tasks: Tasks,
        bufs: Buffers,
    ) -> Self {
        // Sensors that stand anywhere search for their neighbours when they broadcast, unless
        // they will broadcast more than twice each (alarm floods, by the budget's estimate)
        // or route status reports: then their lists are kept.
        let lists = world.shared_positions().is_some() && {
            let e = wsan_model::budget::Estimate::of(&scn);
            e.floods > 2 || e.report_deliveries > 0
        };
        let topo = Topology::new(
            &scn.grid,
            scn.cell_size_m,
            scn.radio.range_m,
            world.shared_positions(),
            world.cell_starts(),
            lists,
        );
        let ctx = RunCtx {
            layout,
            policy: scn.sensors.alarm,
            grid: scn.grid.clone(),
            cell_size_m: scn.cell_size_m,
            dynamic: scn.is_dynamic(),
            actors: scn.actors.clone(),
            dispatch: scn.dispatch,
        };
        *tasks.shared.state.borrow_mut() = Some(State {
            now: 0,
            round: bufs.round,
            out: bufs.out,
            nodes: Nodes::new(&ctx),
            world,
            ctx,
        });
        Self {
            topo,
            streams: Streams::new(scn.seed),
            costs: Costs::of(&scn, &layout),
            life: Life::new(
                scn.energy.on()
                    || scn.sensors.report_period_ns.is_some()
                    || scn.run.stop_when == Some(StopWhen::Partitioned),
                scn.radio.enabled,
            ),
            dispatch: Dispatch::new(scn.dispatch.policy),
            scn,
            tasks,
            queue: bufs.queue,
            layout,
            opts,
            rounds: 0,
            wakes: 0,
            round_mail: bufs.round_mail,
            sort_room: bufs.sort_room,
            scratch: bufs.scratch,
            room: Vec::new(),
            reports: Reports::default(),
            clock: Clock::default(),
        }
    }

    /// The run's growable allocations, emptied, for the next run on the thread; the run's
    /// state is dropped.
    pub fn buffers(&mut self) -> Buffers {
        let mut queue = std::mem::take(&mut self.queue);
        queue.clear();
        let state = self.tasks.shared.state.borrow_mut().take();
        let (mut round, out) = match state {
            Some(mut s) => (std::mem::take(&mut s.round), emptied(&mut s.out)),
            None => (Round::default(), Vec::new()),
        };
        round.forget();
        Buffers {
            queue,
            round,
            out,
            round_mail: emptied(&mut self.round_mail),
            sort_room: self.sort_room.emptied(),
            scratch: emptied(&mut self.scratch),
        }
    }

    /// Mail from the kernel (the dispatcher) or over the actors' link to actor `a` at `at`.
    pub fn mail_actor(&mut self, at: SimTime, from: NodeId, a: u32, m: MailKind) {
        self.queue.push_mail(
            at,
            Mail {
                dst: self.layout.actor_id(a),
                from,
                kind: m,
            },
        );
    }
}
