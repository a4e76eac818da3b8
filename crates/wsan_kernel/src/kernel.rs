//! The kernel: owns time, the queue, the world (fire and sensor liveness) and the radio;
//! drives the node tasks round by round.

use std::cell::{Cell as StdCell, RefCell};
use std::future::poll_fn;
use std::rc::Rc;
use std::task::Poll;

use wsan_model::time::{after, seconds_to_clock};
use wsan_model::{FireModel, Neighbourhood, Scenario, SimTime};
use wsan_world::rng::{Purpose, Streams};

use crate::event::{Corner, Deliveries, Event, Layout, NodeId, Observer};
use crate::nodes;
use crate::queue::EventQueue;
use crate::radio::Topology;
use crate::runtime::{fire_bits::*, Mail, MailKind, NodeCtx, Output, SeenMore, Shared, Slot};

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
    /// Leave the run's tasks and state in memory when it ends instead of tearing them down:
    /// for the last run of a process, whose exit hands the memory back anyway (tearing down
    /// a million tasks takes tokio about a tenth of a second). Each such run keeps its
    /// memory until the process ends, so never set it for runs in a loop.
    pub skip_teardown: bool,
}

/// How a run went, besides what the observer saw.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RunStats {
    /// Virtual time of the last event.
    pub end_ns: SimTime,
    /// Rounds (instants with mail, counted once per round).
    pub rounds: u64,
    /// Node tasks spawned by this run. Sensor and corner tasks parked by an earlier run of
    /// the same layout on this thread are woken again instead, and not counted.
    pub tasks: u64,
    /// Times a node was handed mail (at most once per node per round; never for a round
    /// that brought it only copies of alarms it had seen).
    pub wakes: u64,
}

/// Errors that stop a run before it starts.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The tokio runtime could not be built.
    #[error("cannot start the simulation runtime: {0}")]
    Runtime(#[from] std::io::Error),
}

#[derive(Clone, Copy, Debug)]
enum World {
    Ignite(u32),
    BurnOut(u32),
    Spread { from: u32, dir: u8 },
    Sample(u32),
    SensorDeath(u32),
}

const VON_NEUMANN: [(i32, i32); 4] = [(-1, 0), (0, -1), (0, 1), (1, 0)];
const MOORE: [(i32, i32); 8] = [
    (-1, -1),
    (-1, 0),
    (-1, 1),
    (0, -1),
    (0, 1),
    (1, -1),
    (1, 0),
    (1, 1),
];

struct Kernel<'s> {
    scn: &'s Scenario,
    shared: Rc<Shared>,
    queue: EventQueue<World, Mail>,
    topo: Topology,
    streams: Streams,
    alive: Vec<bool>,
    spawned: Vec<bool>,
    actor_tasks: Vec<tokio::task::JoinHandle<()>>,
    layout: Layout,
    opts: RunOptions,
    rounds: u64,
    tasks: u64,
    wakes: u64,
    round_mail: Vec<Mail>,
    sort_tmp: Vec<Mail>,
    scratch: Vec<Mail>,
    deaths: u64,
}

/// Runs `scn` with its seed, reporting every event to `obs`.
pub fn run(scn: &Scenario, obs: &mut dyn Observer) -> Result<RunStats, RunError> {
    run_with(scn, obs, RunOptions::default())
}

/// [`run`] with options. The observer is called through a trait object: the kernel is
/// compiled once, not once per observer type in every crate that runs it.
pub fn run_with(
    scn: &Scenario,
    obs: &mut dyn Observer,
    opts: RunOptions,
) -> Result<RunStats, RunError> {
    let seed = scn.seed;
    // One current-thread runtime per thread, reused by every run on it: building one costs
    // more than a whole small run.
    thread_local! {
        static RUNTIME: std::cell::OnceCell<tokio::runtime::Runtime> = const { std::cell::OnceCell::new() };
    }
    RUNTIME.with(|cell| {
        let rt = match cell.get() {
            Some(rt) => rt,
            None => {
                let built = tokio::runtime::Builder::new_current_thread().build()?;
                cell.get_or_init(|| built)
            }
        };
        let layout = Layout {
            rows: scn.grid.rows(),
            cols: scn.grid.cols(),
            actors: scn.actors.len() as u32,
        };
        let pool = match POOL.with(|p| p.borrow_mut().take()) {
            Some(pool) if pool.layout == layout => pool,
            // Another layout: the old pool's tasks are torn down here.
            _ => Pool::new(layout),
        };
        let Pool {
            local,
            mut slots,
            mut spawned,
            ..
        } = pool;
        let n = layout.sensors() as usize;
        for (i, slot) in slots.iter_mut().enumerate() {
            slot.state = crate::runtime::IDLE;
            slot.seen = crate::runtime::NO_ALARM;
            if i >= n + 4 {
                // Actors carry state of their own: a fresh task each run.
                slot.waker = None;
                spawned[i] = false;
            }
        }
        let bufs = BUFFERS.with(|b| b.borrow_mut().take()).unwrap_or_default();
        let mut k = Kernel::new(scn, seed, opts, slots, spawned, bufs);
        let run = crate::runtime::install(Rc::clone(&k.shared));
        let stats = local.block_on(rt, k.main(obs));
        drop(run);
        for a in k.actor_tasks.drain(..) {
            a.abort();
        }
        if opts.skip_teardown {
            // The tasks stay parked, never to be woken: no task, waker or slot is dropped.
            std::mem::forget(local);
            std::mem::forget(k);
        } else {
            let bufs = k.buffers();
            BUFFERS.with(|b| *b.borrow_mut() = Some(bufs));
            let slots = std::mem::take(&mut *k.shared.slots.borrow_mut());
            let spawned = std::mem::take(&mut k.spawned);
            POOL.with(|p| {
                *p.borrow_mut() = Some(Pool {
                    layout,
                    local,
                    slots,
                    spawned,
                })
            });
        }
        Ok(stats)
    })
}

/// Passes every event on and remembers the time of the last one.
struct Stamped<'o, O: Observer + ?Sized> {
    inner: &'o mut O,
    last: SimTime,
}

impl<O: Observer + ?Sized> Observer for Stamped<'_, O> {
    fn start(&mut self, layout: &Layout, fuel: &[bool]) {
        self.inner.start(layout, fuel);
    }
    fn event(&mut self, t: SimTime, ev: &Event<'_>) {
        self.last = t;
        self.inner.event(t, ev);
    }
    fn deliveries(&mut self, t: SimTime, d: &Deliveries<'_>) {
        if d.any_alarm() {
            self.last = t;
        }
        self.inner.deliveries(t, d);
    }
}

/// A thread's sensor and corner tasks, parked between runs of one layout: they keep no state
/// of their own (a node's seen alarms are in its inbox slot, reset each run), so the next
/// run of that layout wakes them instead of spawning and tearing down a task per node.
/// Actors, which do keep state, get a fresh task each run.
struct Pool {
    layout: Layout,
    local: tokio::task::LocalSet,
    slots: Vec<Slot>,
    spawned: Vec<bool>,
}

impl Pool {
    fn new(layout: Layout) -> Self {
        let total = layout.sensors() as usize + 4 + layout.actors as usize;
        Pool {
            layout,
            local: tokio::task::LocalSet::new(),
            slots: (0..total).map(|_| Slot::new()).collect(),
            spawned: vec![false; total],
        }
    }
}

/// The allocations a run grows (the queue's buckets, a round's mail), handed from one run
/// on a thread to the next, empty, so a small run does not regrow them every time.
#[derive(Default)]
struct Buffers {
    queue: EventQueue<World, Mail>,
    mail: Vec<Mail>,
    first: Vec<bool>,
    passed: Vec<u32>,
    groups: Vec<(NodeId, u32, u32)>,
    out: Vec<(NodeId, Output)>,
    round_mail: Vec<Mail>,
    sort_tmp: Vec<Mail>,
    scratch: Vec<Mail>,
}

thread_local! {
    static POOL: RefCell<Option<Pool>> = const { RefCell::new(None) };
    static BUFFERS: RefCell<Option<Buffers>> = const { RefCell::new(None) };
}

impl<'s> Kernel<'s> {
    fn new(
        scn: &'s Scenario,
        seed: u64,
        opts: RunOptions,
        slots: Vec<Slot>,
        spawned: Vec<bool>,
        bufs: Buffers,
    ) -> Self {
        let g = &scn.grid;
        let layout = Layout {
            rows: g.rows(),
            cols: g.cols(),
            actors: scn.actors.len() as u32,
        };
        let n = layout.sensors() as usize;
        let total = n + 4 + scn.actors.len();
        debug_assert_eq!((slots.len(), spawned.len()), (total, total));
        let streams = Streams::new(seed);
        let mut fire = vec![0u8; n];
        for (f, (i, fuel)) in fire
            .iter_mut()
            .zip(wsan_world::fuel(scn, seed).into_iter().enumerate())
        {
            *f = if g.is_blocked(g.cell(i)) {
                OBSTACLE
            } else if fuel {
                FUEL
            } else {
                0
            };
        }
        let shared = Rc::new(Shared {
            now: StdCell::new(0),
            mail: RefCell::new(bufs.mail),
            first: RefCell::new(bufs.first),
            passed: RefCell::new(bufs.passed),
            groups: RefCell::new(bufs.groups),
            slots: RefCell::new(slots),
            seen_more: RefCell::new(SeenMore::default()),
            pending: StdCell::new(0),
            kernel: RefCell::new(None),
            out: RefCell::new(bufs.out),
            fire: RefCell::new(fire),
            layout,
            grid: g.clone(),
            policy: scn.sensors.alarm,
            actors: scn.actors.clone(),
            assigned: RefCell::default(),
        });
        Self {
            scn,
            shared,
            queue: bufs.queue,
            topo: Topology::new(g, scn.cell_size_m, scn.radio.range_m),
            streams,
            alive: vec![true; n],
            spawned,
            actor_tasks: Vec::new(),
            layout,
            opts,
            rounds: 0,
            tasks: 0,
            wakes: 0,
            round_mail: bufs.round_mail,
            sort_tmp: bufs.sort_tmp,
            scratch: bufs.scratch,
            deaths: 0,
        }
    }

    /// The run's growable allocations, emptied, for the next run on the thread.
    fn buffers(&mut self) -> Buffers {
        fn emptied<T>(v: &mut Vec<T>) -> Vec<T> {
            let mut v = std::mem::take(v);
            v.clear();
            v
        }
        let sh = &self.shared;
        let mut queue = std::mem::take(&mut self.queue);
        queue.clear();
        Buffers {
            queue,
            mail: emptied(&mut sh.mail.borrow_mut()),
            first: emptied(&mut sh.first.borrow_mut()),
            passed: emptied(&mut sh.passed.borrow_mut()),
            groups: emptied(&mut sh.groups.borrow_mut()),
            out: emptied(&mut sh.out.borrow_mut()),
            round_mail: emptied(&mut self.round_mail),
            sort_tmp: emptied(&mut self.sort_tmp),
            scratch: emptied(&mut self.scratch),
        }
    }

    fn schedule_fire(&mut self) {
        let scn = self.scn;
        match &scn.fire.model {
            FireModel::Radial { speed_mps, .. } => {
                let l = scn.cell_size_m;
                let g = &scn.grid;
                for i in 0..g.len() {
                    let c = g.cell(i);
                    if g.is_blocked(c) {
                        continue;
                    }
                    // A front too slow to reach a cell within the clock never ignites it.
                    let t = scn
                        .fire
                        .ignitions
                        .iter()
                        .filter_map(|ig| {
                            let dr = f64::from(c.row) - f64::from(ig.cell.row);
                            let dc = f64::from(c.col) - f64::from(ig.cell.col);
                            let secs = (dr * dr + dc * dc).sqrt() * l / speed_mps;
                            after(ig.at_ns, seconds_to_clock(secs)?)
                        })
                        .min();
                    if let Some(t) = t {
                        self.queue.push_world(t, World::Ignite(i as u32));
                    }
                }
            }
            _ => {
                for ig in &scn.fire.ignitions {
                    let i = self.layout.sensor_id(ig.cell);
                    self.queue.push_world(ig.at_ns, World::Ignite(i));
                }
            }
        }
    }

    async fn main(&mut self, obs: &mut dyn Observer) -> RunStats {
        let obs = &mut Stamped {
            inner: obs,
            last: 0,
        };
        tracing::debug!(
            target: "wsan_kernel",
            rows = self.layout.rows,
            cols = self.layout.cols,
            actors = self.layout.actors,
            "run starts"
        );
        let fuel: Vec<bool> = self
            .shared
            .fire
            .borrow()
            .iter()
            .map(|f| f & FUEL != 0)
            .collect();
        obs.start(&self.layout, &fuel);
        self.schedule_fire();
        let until = self.scn.run.until_ns;
        let mut cut_short = None;
        while let Some(t) = self.queue.next_time() {
            if let Some(u) = until.filter(|u| t > *u) {
                cut_short = Some(u);
                break;
            }
            let Some((t, mut bucket)) = self.queue.pop() else {
                break;
            };
            self.shared.now.set(t);
            for w in bucket.world.drain(..) {
                self.world(t, w, obs);
            }
            if !bucket.mail.is_empty() {
                std::mem::swap(&mut self.round_mail, &mut bucket.mail);
                self.round(t, obs).await;
                std::mem::swap(&mut self.round_mail, &mut bucket.mail);
            }
            self.queue.recycle(bucket);
        }
        let isolated: Vec<Corner> = (0..4u8)
            .filter(|&k| {
                self.topo
                    .corner_cells(k)
                    .iter()
                    .all(|&i| !self.alive[i as usize])
            })
            .collect();
        // The run ends at its last event, or where `until_s` cut it short: not at the last
        // scheduled instant that turned out to change nothing (a death the fire's end
        // cancelled, a burn-out of a cell already put out).
        let end = cut_short.unwrap_or(obs.last);
        obs.event(
            end,
            &Event::Finished {
                isolated_corners: isolated,
                cut_short: cut_short.is_some(),
            },
        );
        RunStats {
            end_ns: end,
            rounds: self.rounds,
            tasks: self.tasks,
            wakes: self.wakes,
        }
    }

    fn world<O: Observer + ?Sized>(&mut self, t: SimTime, w: World, obs: &mut O) {
        match w {
            World::Ignite(i) => self.ignite(t, i, obs),
            World::BurnOut(i) => {
                let mut fire = self.shared.fire.borrow_mut();
                if fire[i as usize] & BURNING != 0 {
                    fire[i as usize] &= !BURNING;
                    drop(fire);
                    obs.event(
                        t,
                        &Event::BurnOut {
                            cell: self.layout.cell(i),
                        },
                    );
                }
            }
            World::Spread { from, dir } => {
                let FireModel::Automaton(a) = &self.scn.fire.model else {
                    return;
                };
                let offs: &[(i32, i32)] = match a.neighbourhood {
                    Neighbourhood::VonNeumann => &VON_NEUMANN,
                    Neighbourhood::Moore => &MOORE,
                };
                let (dr, dc) = offs[dir as usize];
                let Some(to) = self.topo.neighbour(from, (dr, dc)) else {
                    return;
                };
                {
                    let fire = self.shared.fire.borrow();
                    if fire[from as usize] & BURNING == 0
                        || fire[to as usize] & (FUEL | BURNED) != FUEL
                    {
                        return;
                    }
                }
                let p = a.wind.map_or(a.spread_probability, |w| {
                    w.bias(a.spread_probability, dr, dc)
                });
                if self
                    .streams
                    .stream(Purpose::SPREAD, u64::from(from), u32::from(dir))
                    .chance(p)
                {
                    self.ignite(t, to, obs);
                }
            }
            World::Sample(i) => {
                if self.shared.fire.borrow()[i as usize] & BURNING != 0 && self.alive[i as usize] {
                    let Some(at) = after(t, self.scn.sensors.detection_delay_ns) else {
                        return;
                    };
                    self.queue.push_mail(
                        at,
                        Mail {
                            dst: i,
                            from: i,
                            kind: MailKind::Detected,
                        },
                    );
                }
            }
            World::SensorDeath(i) => {
                // Only a sensor whose cell still burns dies: a cell put out (or burned out)
                // before then cancels the death. A cell burns once, so still burning means
                // burning since the ignition that scheduled this.
                let burning = self.shared.fire.borrow()[i as usize] & BURNING != 0;
                if burning && self.alive[i as usize] {
                    self.alive[i as usize] = false;
                    self.deaths += 1;
                    obs.event(
                        t,
                        &Event::SensorDied {
                            cell: self.layout.cell(i),
                        },
                    );
                }
            }
        }
    }

    fn ignite<O: Observer + ?Sized>(&mut self, t: SimTime, i: u32, obs: &mut O) {
        {
            let mut fire = self.shared.fire.borrow_mut();
            let f = &mut fire[i as usize];
            if *f & (FUEL | BURNED | OBSTACLE) != FUEL {
                return;
            }
            *f |= BURNING | BURNED;
        }
        obs.event(
            t,
            &Event::Ignition {
                cell: self.layout.cell(i),
            },
        );
        let s = &self.scn.sensors;
        // Every time below is checked: one past the end of the clock never comes.
        let sample_at = match s.sample_period_ns {
            0 => Some(t),
            p => t.div_ceil(p).checked_mul(p),
        };
        if let Some(at) = sample_at {
            self.queue.push_world(at, World::Sample(i));
        }
        if let Some(at) = s.survive_burning_ns.and_then(|d| after(t, d)) {
            self.queue.push_world(at, World::SensorDeath(i));
        }
        let burn = match &self.scn.fire.model {
            FireModel::None => None,
            FireModel::Radial { burn_ns, .. } => *burn_ns,
            FireModel::Automaton(a) => {
                let n = match a.neighbourhood {
                    Neighbourhood::VonNeumann => 4,
                    Neighbourhood::Moore => 8,
                };
                if let Some(at) = after(t, a.spread_ns) {
                    for dir in 0..n {
                        self.queue.push_world(at, World::Spread { from: i, dir });
                    }
                }
                Some(a.burn_ns)
            }
        };
        if let Some(at) = burn.and_then(|b| after(t, b)) {
            self.queue.push_world(at, World::BurnOut(i));
        }
    }

    /// Delivers one round of mail: to each receiver in id order (each node's mail sorted by
    /// sender), runs the tasks until all are idle, then carries out what they did, node by node.
    async fn round<O: Observer + ?Sized>(&mut self, t: SimTime, obs: &mut O) {
        self.rounds += 1;
        tracing::trace!(target: "wsan_kernel", t_ns = t, mail = self.round_mail.len(), "round");
        let n = self.layout.sensors();
        let mut mail = std::mem::take(&mut *self.shared.mail.borrow_mut());
        mail.clear();
        if self.deaths == 0 {
            std::mem::swap(&mut mail, &mut self.round_mail);
        } else {
            let alive = &self.alive;
            mail.extend(
                self.round_mail
                    .drain(..)
                    .filter(|m| m.dst >= n || alive[m.dst as usize]),
            );
        }
        if mail.is_empty() {
            *self.shared.mail.borrow_mut() = mail;
            return;
        }
        // Each receiver's mail in sender order. The sort is stable, so copies from one sender
        // keep the order it sent them in.
        sort_mail(&mut mail, &mut self.sort_tmp);
        // The inboxes: a copy of an alarm its receiver had seen before this round is a
        // duplicate and stays behind; everything else is passed on, and wakes its receiver.
        let mut groups = std::mem::take(&mut *self.shared.groups.borrow_mut());
        groups.clear();
        let mut passed = std::mem::take(&mut *self.shared.passed.borrow_mut());
        passed.clear();
        {
            let slots = self.shared.slots.borrow();
            let more = self.shared.seen_more.borrow();
            let mut i = 0;
            while i < mail.len() {
                let dst = mail[i].dst;
                let seen = slots[dst as usize].seen;
                let start = passed.len();
                while i < mail.len() && mail[i].dst == dst {
                    if !matches!(mail[i].kind, MailKind::Alarm(a) if more.contains(seen, a)) {
                        passed.push(i as u32);
                    }
                    i += 1;
                }
                if passed.len() > start {
                    groups.push((dst, start as u32, passed.len() as u32));
                }
            }
        }
        *self.shared.passed.borrow_mut() = passed;
        {
            let mut first = self.shared.first.borrow_mut();
            first.clear();
            first.resize(mail.len(), false);
        }
        *self.shared.mail.borrow_mut() = mail;
        let count = groups.len();
        self.wakes += count as u64;
        *self.shared.groups.borrow_mut() = groups;
        self.shared.pending.set(count as u32);

        let order: Vec<usize> = match self.opts.wake_order {
            WakeOrder::Ascending => Vec::new(),
            WakeOrder::Descending => (0..count).rev().collect(),
            WakeOrder::Shuffled(s) => {
                let mut v: Vec<usize> = (0..count).collect();
                let mut d = Streams::new(s).stream(Purpose::WAKE_ORDER, self.rounds, 0);
                for i in (1..v.len()).rev() {
                    v.swap(i, d.up_to(i as u64) as usize);
                }
                v
            }
        };
        if order.is_empty() {
            for g in 0..count {
                self.wake(g);
            }
        } else {
            for g in order {
                self.wake(g);
            }
        }
        poll_fn(|cx| {
            if self.shared.pending.get() == 0 {
                Poll::Ready(())
            } else {
                *self.shared.kernel.borrow_mut() = Some(cx.waker().clone());
                Poll::Pending
            }
        })
        .await;

        // Carry out, node by node in id order: deliveries to it, then its outputs.
        let mut out = std::mem::take(&mut *self.shared.out.borrow_mut());
        if !out.is_sorted_by_key(|(id, _)| *id) {
            out.sort_by_key(|(id, _)| *id);
        }
        let groups = std::mem::take(&mut *self.shared.groups.borrow_mut());
        let mail = std::mem::take(&mut *self.shared.mail.borrow_mut());
        let first = std::mem::take(&mut *self.shared.first.borrow_mut());
        let mut outs = out.drain(..).peekable();
        let mut i = 0;
        while i < mail.len() {
            let node = mail[i].dst;
            let mut end = i + 1;
            while end < mail.len() && mail[end].dst == node {
                end += 1;
            }
            obs.deliveries(
                t,
                &Deliveries::new(&self.layout, node, &mail[i..end], &first[i..end]),
            );
            i = end;
            while let Some((_, o)) = outs.next_if(|(id, _)| *id == node) {
                self.output(t, node, o, obs);
            }
        }
        // Outputs of nodes that had no mail cannot happen (a node only runs on mail),
        // but never lose one.
        for (node, o) in outs {
            self.output(t, node, o, obs);
        }
        *self.shared.groups.borrow_mut() = groups;
        *self.shared.mail.borrow_mut() = mail;
        *self.shared.first.borrow_mut() = first;
        *self.shared.out.borrow_mut() = out;
    }

    fn wake(&mut self, g: usize) {
        let node = self.shared.groups.borrow()[g].0;
        let woken = {
            let mut slots = self.shared.slots.borrow_mut();
            let slot = &mut slots[node as usize];
            slot.state = g as u32;
            // Wake by reference: the slot keeps its waker, so an idle node does not clone a
            // fresh one every round (a reference-count round trip per wake-up).
            slot.waker
                .as_ref()
                .map(std::task::Waker::wake_by_ref)
                .is_some()
        };
        if !woken && !self.spawned[node as usize] {
            self.spawned[node as usize] = true;
            self.tasks += 1;
            let ctx = NodeCtx { id: node };
            let n = self.layout.sensors();
            if node < n {
                tokio::task::spawn_local(nodes::sensor(node));
            } else if node < n + 4 {
                tokio::task::spawn_local(nodes::corner(node));
            } else {
                let task = tokio::task::spawn_local(nodes::actor(ctx, node - n - 4));
                self.actor_tasks.push(task);
            }
        }
    }

    fn output<O: Observer + ?Sized>(&mut self, t: SimTime, node: NodeId, o: Output, obs: &mut O) {
        match o {
            Output::Broadcast { alarm } => self.broadcast(t, node, alarm, obs),
            Output::Forward { alarm } => self.forward(t, node, alarm, obs),
            Output::Timer { at } => {
                // A timer past the end of the clock never fires.
                let Some(at) = at else { return };
                self.queue.push_mail(
                    at,
                    Mail {
                        dst: node,
                        from: node,
                        kind: MailKind::Timer,
                    },
                );
            }
            Output::Extinguish { actor, cell } => {
                let mut fire = self.shared.fire.borrow_mut();
                if fire[cell as usize] & BURNING != 0 {
                    fire[cell as usize] &= !BURNING;
                    drop(fire);
                    obs.event(
                        t,
                        &Event::Extinguished {
                            actor,
                            cell: self.layout.cell(cell),
                        },
                    );
                }
            }
            Output::Event(ev) => obs.event(t, &ev),
            Output::Plan { actor, goal, plan } => obs.event(
                t,
                &Event::Plan {
                    actor,
                    goal,
                    plan: &plan,
                },
            ),
        }
    }

    fn broadcast<O: Observer + ?Sized>(
        &mut self,
        t: SimTime,
        from: NodeId,
        alarm: u32,
        obs: &mut O,
    ) {
        let radio = self.scn.radio;
        if !radio.enabled {
            return;
        }
        let cell = self.layout.cell(alarm);
        obs.event(
            t,
            &Event::Transmit {
                from,
                to: None,
                alarm: cell,
            },
        );
        let mut loss = (radio.loss > 0.0).then(|| {
            self.streams
                .stream(Purpose::RADIO_LOSS, u64::from(from), alarm)
        });
        let mut jitter = (radio.jitter_ns > 0).then(|| {
            self.streams
                .stream(Purpose::RADIO_JITTER, u64::from(from), alarm)
        });
        // Copies that would arrive past the end of the clock are never delivered.
        let Some(at) = after(t, radio.hop_latency_ns) else {
            return;
        };
        let n = self.layout.sensors();
        // The common case, every draw and check a no-op: no loss, no jitter, no sensor dead,
        // and the whole range inside the grid.
        if loss.is_none() && jitter.is_none() && self.deaths == 0 && from < n {
            if let Some(sensors) = self.topo.inner_neighbours(from) {
                let kind = MailKind::Alarm(alarm);
                let layout = self.layout;
                let corners = self.topo.corners_of(from).map(|k| layout.corner_id(k));
                self.queue.extend_mail_from(
                    at,
                    sensors.chain(corners).map(|dst| Mail { dst, from, kind }),
                );
                return;
            }
        }
        let mut batch = std::mem::take(&mut self.scratch);
        batch.clear();
        let sensors = self.topo.neighbours(from);
        let corners = self
            .topo
            .corners_of(from)
            .map(|k| Some(self.layout.corner_id(k)));
        for dst in sensors.chain(corners) {
            // Draw for every potential receiver, so a death elsewhere does not shift the streams.
            let lost = loss.as_mut().is_some_and(|d| d.chance(radio.loss));
            let extra = jitter.as_mut().map_or(0, |d| d.up_to(radio.jitter_ns));
            let Some(dst) = dst else { continue };
            if dst < n && !self.alive[dst as usize] {
                continue;
            }
            if lost {
                obs.event(
                    t,
                    &Event::Loss {
                        from,
                        to: dst,
                        alarm: cell,
                    },
                );
            } else if extra == 0 {
                batch.push(Mail {
                    dst,
                    from,
                    kind: MailKind::Alarm(alarm),
                });
            } else if let Some(late) = after(at, extra) {
                self.queue.push_mail(
                    late,
                    Mail {
                        dst,
                        from,
                        kind: MailKind::Alarm(alarm),
                    },
                );
            }
        }
        self.queue.extend_mail(at, &batch);
        self.scratch = batch;
    }

    fn forward<O: Observer + ?Sized>(&mut self, t: SimTime, from: NodeId, alarm: u32, obs: &mut O) {
        let c = self.scn.corners;
        let cell = self.layout.cell(alarm);
        let corner = (from - self.layout.sensors()) as Corner;
        obs.event(
            t,
            &Event::CornerForward {
                corner,
                alarm: cell,
            },
        );
        let mut loss = (c.link_loss > 0.0).then(|| {
            self.streams
                .stream(Purpose::LINK_LOSS, u64::from(from), alarm)
        });
        for a in 0..self.layout.actors {
            let dst = self.layout.actor_id(a);
            obs.event(
                t,
                &Event::Transmit {
                    from,
                    to: Some(dst),
                    alarm: cell,
                },
            );
            if loss.as_mut().is_some_and(|d| d.chance(c.link_loss)) {
                obs.event(
                    t,
                    &Event::Loss {
                        from,
                        to: dst,
                        alarm: cell,
                    },
                );
            } else if let Some(at) = after(t, c.link_latency_ns) {
                self.queue.push_mail(
                    at,
                    Mail {
                        dst,
                        from,
                        kind: MailKind::Alarm(alarm),
                    },
                );
            }
        }
    }
}

/// Sorts one round's mail by receiver, then sender, stably. The mail usually comes in
/// sender order already (outputs are carried out in node order); then one stable pass on
/// the receiver suffices: a counting sort when the receivers lie close together (a small
/// grid), an LSD radix sort over the receivers' span when there are many, a merge sort
/// when there are few.
fn sort_mail(mail: &mut Vec<Mail>, tmp: &mut Vec<Mail>) {
    if mail.len() < 2 {
        return;
    }
    if !mail.is_sorted_by_key(|m| m.from) {
        if mail.len() < 256 {
            mail.sort_by_key(|m| m.from);
        } else {
            let (lo, hi) = bounds(mail, |m| m.from);
            radix(mail, tmp, lo, hi, |m| m.from);
        }
    }
    if mail.len() <= 32 {
        // A few pieces (a timer, one sender's broadcast): insertion beats counting.
        mail.sort_by_key(|m| m.dst);
        return;
    }
    let (lo, hi) = bounds(mail, |m| m.dst);
    let span = (hi - lo) as usize + 1;
    if span <= 4 * mail.len() + 64 {
        counting(mail, tmp, lo, span);
    } else if mail.len() < 256 {
        mail.sort_by_key(|m| m.dst);
    } else {
        radix(mail, tmp, lo, hi, |m| m.dst);
    }
}

/// The least and greatest key.
fn bounds(v: &[Mail], key: impl Fn(&Mail) -> u32) -> (u32, u32) {
    v.iter().fold((u32::MAX, 0), |(lo, hi), m| {
        (lo.min(key(m)), hi.max(key(m)))
    })
}

/// `tmp` as `len` entries, all to be overwritten by a sort's scatter pass (only entries past
/// its current length are written here).
fn scratch(tmp: &mut Vec<Mail>, len: usize) {
    tmp.resize(
        len,
        Mail {
            dst: 0,
            from: 0,
            kind: MailKind::Timer,
        },
    );
}

/// A stable counting sort on the receiver, for receivers within `lo .. lo + span`.
fn counting(v: &mut Vec<Mail>, tmp: &mut Vec<Mail>, lo: u32, span: usize) {
    thread_local! {
        static COUNTS: std::cell::RefCell<Vec<u32>> = const { std::cell::RefCell::new(Vec::new()) };
    }
    COUNTS.with_borrow_mut(|counts| {
        counts.clear();
        counts.resize(span + 1, 0);
        for m in v.iter() {
            counts[(m.dst - lo) as usize + 1] += 1;
        }
        for i in 1..counts.len() {
            counts[i] += counts[i - 1];
        }
        scratch(tmp, v.len());
        for m in v.iter() {
            let d = (m.dst - lo) as usize;
            tmp[counts[d] as usize] = *m;
            counts[d] += 1;
        }
    });
    std::mem::swap(v, tmp);
}

/// A stable LSD radix sort on `key`, whose values lie in `lo ..= hi`, in as few passes of
/// at most 11 bits as it takes (three at most); one read counts the digits of every pass.
fn radix(v: &mut Vec<Mail>, tmp: &mut Vec<Mail>, lo: u32, hi: u32, key: impl Fn(&Mail) -> u32) {
    const SIZE: usize = 1 << 11;
    let bits = 32 - (hi - lo).leading_zeros();
    let passes = bits.div_ceil(11).max(1);
    let width = bits.div_ceil(passes).max(1);
    let mask = (1u32 << width) - 1;
    let digit = |k: u32, p: u32| ((k >> (p * width)) & mask) as usize & (SIZE - 1);
    let mut counts = vec![[0u32; SIZE]; passes as usize];
    match &mut counts[..] {
        [c0] => v.iter().for_each(|m| c0[digit(key(m) - lo, 0)] += 1),
        [c0, c1] => v.iter().for_each(|m| {
            let k = key(m) - lo;
            c0[digit(k, 0)] += 1;
            c1[digit(k, 1)] += 1;
        }),
        [c0, c1, c2] => v.iter().for_each(|m| {
            let k = key(m) - lo;
            c0[digit(k, 0)] += 1;
            c1[digit(k, 1)] += 1;
            c2[digit(k, 2)] += 1;
        }),
        _ => unreachable!("32-bit keys take at most three passes of 11 bits"),
    }
    for (p, c) in counts.iter_mut().enumerate() {
        let mut sum = 0;
        for c in c[..=mask as usize].iter_mut() {
            let n = *c;
            *c = sum;
            sum += n;
        }
        scratch(tmp, v.len());
        for m in v.iter() {
            let d = digit(key(m) - lo, p as u32);
            tmp[c[d] as usize] = *m;
            c[d] += 1;
        }
        std::mem::swap(v, tmp);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// Every path of the mail sort (counting, merge, radix; sender order given or not)
        /// equals a stable sort by (receiver, sender).
        #[test]
        fn sort_mail_is_a_stable_sort_by_receiver_then_sender(
            raw in proptest::collection::vec((0u32..6000, 0u32..6000, 0u32..4), 0..9000),
            spread in 1u32..3000,
            by_sender in any::<bool>(),
        ) {
            let mut mail: Vec<Mail> = raw
                .iter()
                .map(|&(d, f, a)| Mail { dst: d % spread, from: f, kind: MailKind::Alarm(a) })
                .collect();
            if by_sender {
                mail.sort_by_key(|m| m.from);
            }
            let mut want = mail.clone();
            want.sort_by_key(|m| (m.dst, m.from));
            let mut tmp = Vec::new();
            sort_mail(&mut mail, &mut tmp);
            prop_assert_eq!(mail, want);
        }
    }
}
