//! The time loop: the kernel owns the clock and the event queue, applies each instant's world
//! events, delivers its mail round by round to the node tasks, and carries out what the nodes
//! did — their broadcasts over the radio, the corners' long links, the actors' timers and
//! extinguishing — reporting every event to the observer.

use wsan_model::time::after;
use wsan_model::{to_j, Attojoules, Cell, Scenario, SimTime, StopWhen};
use wsan_world::rng::{Purpose, Streams};
use wsan_world::{Effects, Happened, Spend, World, WorldEvent};

use crate::dispatch::Dispatch;
use crate::executor::{self, Tasks};
use crate::inbox::Round;
use crate::life::Life;
use crate::nodes::actor::Standing;
use crate::nodes::{Nodes, Output, RunCtx};
use crate::queue::EventQueue;
use crate::radio::Topology;
use crate::sort::{sort_mail, SortRoom};
use crate::state::State;
use wsan_event::event::{Corner, Deliveries, Event, Layout, Observer, Unserved};
use wsan_event::mail::{ActorMail, Mail, MailKind, NodeId};
use wsan_event::{DeadBy, EnergySummary, MinMeanMax, Reports, SpentJ};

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
    /// Leave the run's tasks and state in memory when it ends instead of parking or tearing
    /// them down: for the last run of a process, whose exit hands the memory back anyway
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

/// Errors that stop a run before it starts.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The tokio runtime could not be built.
    #[error("cannot start the simulation runtime: {0}")]
    Runtime(#[from] std::io::Error),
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
    let layout = Layout {
        rows: scn.grid.rows(),
        cols: scn.grid.cols(),
        actors: scn.actors.len() as u32,
    };
    let bufs: Buffers = executor::take_kept();
    let ((mut stats, bufs), tasks) =
        executor::run(layout, opts.skip_teardown, |tasks| async move {
            let mut k = Kernel::new(scn, layout, opts, tasks, bufs);
            let stats = k.main(obs).await;
            let bufs = k.buffers();
            ((stats, bufs), k.tasks)
        })?;
    stats.tasks = tasks;
    if !opts.skip_teardown {
        executor::keep(bufs);
    }
    Ok(stats)
}

/// The allocations a run grows (the queue's buckets, a round's mail), handed from one run
/// on a thread to the next, empty, so a small run does not regrow them every time.
#[derive(Default)]
struct Buffers {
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

/// Passes every event on and remembers the time of the last one, and (for a run with
/// actors) which fires the fleet heard of and which it gave to an actor.
struct Stamped<'o> {
    inner: &'o mut dyn Observer,
    last: SimTime,
    /// A bit per cell: an actor heard its alarm.
    heard: Vec<u64>,
    /// A bit per cell: some actor was given it.
    given: Vec<u64>,
    /// A bit per cell: it caught fire.
    ignited: Vec<u64>,
    cols: u32,
}

impl Stamped<'_> {
    fn mark(bits: &mut [u64], cols: u32, c: Cell) {
        let i = ((c.row - 1) * cols + (c.col - 1)) as usize;
        if let Some(w) = bits.get_mut(i / 64) {
            *w |= 1 << (i % 64);
        }
    }

    fn has(bits: &[u64], i: usize) -> bool {
        bits.get(i / 64).is_some_and(|w| w >> (i % 64) & 1 == 1)
    }
}

impl Observer for Stamped<'_> {
    fn start(&mut self, layout: &Layout, fuel: &[bool]) {
        self.inner.start(layout, fuel);
    }
    fn energy_frames(&self) -> Option<SimTime> {
        self.inner.energy_frames()
    }
    fn event(&mut self, t: SimTime, ev: &Event<'_>) {
        match ev {
            Event::EnergyFrame { .. } => {}
            Event::ActorAlarm { alarm, .. } => {
                Self::mark(&mut self.heard, self.cols, *alarm);
                self.last = t;
            }
            Event::Assign { cell, .. } => {
                Self::mark(&mut self.given, self.cols, *cell);
                self.last = t;
            }
            Event::Ignition { cell } => {
                Self::mark(&mut self.ignited, self.cols, *cell);
                self.last = t;
            }
            _ => self.last = t,
        }
        self.inner.event(t, ev);
    }
    fn deliveries(&mut self, t: SimTime, d: &Deliveries<'_>) {
        if d.any_alarm() {
            self.last = t;
        }
        self.inner.deliveries(t, d);
    }
}

/// The world's consequences: events it schedules go in the queue, what happens goes to the
/// observer, detections become mail for the sensor.
struct Fx<'k, 'o> {
    queue: &'k mut EventQueue<WorldEvent, Mail>,
    obs: &'k mut Stamped<'o>,
    layout: Layout,
    now: SimTime,
}

impl Effects for Fx<'_, '_> {
    fn schedule(&mut self, at: SimTime, ev: WorldEvent) {
        self.queue.push_world(at, ev);
    }

    fn happened(&mut self, what: Happened) {
        let ev = match what {
            Happened::Ignition(i) => Event::Ignition {
                cell: self.layout.cell(i),
            },
            Happened::BurnOut(i) => Event::BurnOut {
                cell: self.layout.cell(i),
            },
            Happened::SensorDied(i, cause) => Event::SensorDied {
                cell: self.layout.cell(i),
                cause,
            },
            Happened::CornerDied(corner) => Event::CornerDied { corner },
            Happened::Changed(i, blocked) => Event::WorldChange {
                cell: self.layout.cell(i),
                blocked,
            },
        };
        self.obs.event(self.now, &ev);
    }

    fn detected(&mut self, at: SimTime, sensor: u32) {
        self.queue.push_mail(
            at,
            Mail {
                dst: sensor,
                from: sensor,
                kind: MailKind::Detected,
            },
        );
    }
}

struct Kernel<'s> {
    scn: &'s Scenario,
    tasks: Tasks,
    queue: EventQueue<WorldEvent, Mail>,
    topo: Topology,
    streams: Streams,
    layout: Layout,
    opts: RunOptions,
    rounds: u64,
    wakes: u64,
    round_mail: Vec<Mail>,
    sort_room: SortRoom,
    scratch: Vec<Mail>,
    /// Packet costs, when an energy model is on.
    costs: Option<Costs>,
    reports: Reports,
    life: Life,
    /// What the dispatcher learned this round.
    dispatch: Dispatch,
}

/// What a packet costs, found once per run.
struct Costs {
    /// A sensor's broadcast (over the radio range).
    broadcast: Attojoules,
    /// Receiving any packet.
    receive: Attojoules,
    /// Corner `k`'s long link to actor `a`, at `k · actors + a` (over the distance to the
    /// actor's start).
    link: Vec<Attojoules>,
}

/// The corner points of `layout`'s grid in cell units.
fn corner_points(layout: &Layout) -> [(f64, f64); 4] {
    crate::radio::corner_points(layout.rows, layout.cols)
}

/// The centre of sensor `i`'s cell in cell units.
fn centre(layout: &Layout, i: u32) -> (f64, f64) {
    (
        f64::from(i % layout.cols) + 0.5,
        f64::from(i / layout.cols) + 0.5,
    )
}

fn dist2((ax, ay): (f64, f64), (bx, by): (f64, f64)) -> f64 {
    (ax - bx).powi(2) + (ay - by).powi(2)
}

impl<'s> Kernel<'s> {
    fn new(
        scn: &'s Scenario,
        layout: Layout,
        opts: RunOptions,
        tasks: Tasks,
        bufs: Buffers,
    ) -> Self {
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
            world: World::new(scn),
            ctx,
        });
        Self {
            scn,
            tasks,
            queue: bufs.queue,
            topo: Topology::new(&scn.grid, scn.cell_size_m, scn.radio.range_m),
            streams: Streams::new(scn.seed),
            layout,
            opts,
            rounds: 0,
            wakes: 0,
            round_mail: bufs.round_mail,
            sort_room: bufs.sort_room,
            scratch: bufs.scratch,
            costs: scn.energy.on().then(|| {
                let e = &scn.energy;
                let l = scn.cell_size_m;
                let mut link = Vec::new();
                for &(cx, cy) in &corner_points(&layout) {
                    for a in &scn.actors {
                        let home = (f64::from(a.start.col) - 0.5, f64::from(a.start.row) - 0.5);
                        link.push(e.tx_aj(dist2((cx, cy), home).sqrt() * l));
                    }
                }
                Costs {
                    broadcast: e.tx_aj(scn.radio.range_m),
                    receive: e.rx_aj(),
                    link,
                }
            }),
            reports: Reports::default(),
            life: Life::new(
                scn.energy.on()
                    || scn.sensors.report_period_ns.is_some()
                    || scn.run.stop_when == Some(StopWhen::Partitioned),
                scn.radio.enabled,
            ),
            dispatch: Dispatch::default(),
        }
    }

    /// Whether the energy account goes in the summary.
    fn accounts(&self) -> bool {
        self.scn.energy.on() || self.scn.sensors.report_period_ns.is_some()
    }

    /// After an instant: the milestones it passed; true if `run.stop_when` ends the run.
    fn milestones(&mut self, t: SimTime) -> bool {
        let st = self.tasks.shared.state.borrow();
        let Some(world) = st.as_ref().map(|s| &s.world) else {
            return false;
        };
        self.life.look(t, world, &self.topo, self.layout.sensors());
        match self.scn.run.stop_when {
            None => false,
            Some(StopWhen::FirstDeath) => self.life.first_death.is_some(),
            Some(StopWhen::HalfDead) => self.life.half_dead.is_some(),
            Some(StopWhen::Partitioned) => self.life.partitioned.is_some(),
        }
    }

    /// Every sensor's remaining battery at `t` in 255ths of its own, for a view frame.
    fn energy_frame(&self, t: SimTime, obs: &mut Stamped<'_>) {
        let st = self.tasks.shared.state.borrow();
        let Some(b) = st.as_ref().and_then(|s| s.world.batteries()) else {
            return;
        };
        let levels: Vec<u8> = (0..b.sensors())
            .map(|i| {
                let cap = b.capacity(i);
                (b.remaining(i, t) * 255 / cap.max(1)).min(255) as u8
            })
            .collect();
        obs.event(t, &Event::EnergyFrame { levels: &levels });
    }

    /// The energy account at the run's end.
    fn energy_summary(&self, end: SimTime) -> EnergySummary {
        let st = self.tasks.shared.state.borrow();
        let world = st.as_ref().map(|s| &s.world);
        let (spent_j, remaining_j) = match world.and_then(|w| w.batteries()) {
            Some(b) => {
                let tot = b.totals(end);
                let spent = SpentJ {
                    transmit: to_j(tot.transmit),
                    receive: to_j(tot.receive),
                    sample: to_j(tot.sample),
                    idle: to_j(tot.idle),
                    total: to_j(tot.transmit + tot.receive + tot.sample + tot.idle),
                };
                let n = b.sensors();
                let (mut lo, mut hi, mut sum) = (Attojoules::MAX, 0, 0);
                for i in 0..n {
                    let r = b.remaining(i, end);
                    lo = lo.min(r);
                    hi = hi.max(r);
                    sum += r;
                }
                let remaining = MinMeanMax {
                    min: to_j(lo),
                    mean: to_j(sum / Attojoules::from(n.max(1))),
                    max: to_j(hi),
                };
                (spent, Some(remaining))
            }
            None => (SpentJ::default(), None),
        };
        let (deaths, battery, corners_dead) = world.map_or((0, 0, 0), |w| {
            (
                w.deaths(),
                w.battery_deaths(),
                (0..4u8).filter(|&k| !w.corner_alive(k)).count() as u64,
            )
        });
        let r = self.reports;
        EnergySummary {
            model: self.scn.energy.model.name().to_string(),
            spent_j,
            remaining_j,
            first_death_ns: self.life.first_death,
            first_dead: world.map_or(Vec::new(), |w| {
                w.dead()[..self.life.first_dead.min(w.dead().len())]
                    .iter()
                    .map(|&i| self.layout.cell(i))
                    .collect()
            }),
            half_dead_ns: self.life.half_dead,
            partitioned_ns: self.life.partitioned,
            dead: DeadBy {
                fire: deaths - battery,
                battery,
            },
            corners_dead,
            reports: Reports {
                in_flight: r.sent - r.delivered - r.lost - r.unreachable,
                ..r
            },
        }
    }

    /// The run's growable allocations, emptied, for the next run on the thread; the run's
    /// state is dropped.
    fn buffers(&mut self) -> Buffers {
        let mut queue = std::mem::take(&mut self.queue);
        queue.clear();
        let state = self.tasks.shared.state.borrow_mut().take();
        let (mut round, out) = match state {
            Some(mut s) => (std::mem::take(&mut s.round), emptied(&mut s.out)),
            None => (Round::default(), Vec::new()),
        };
        round.mail.clear();
        round.first.clear();
        round.passed.clear();
        round.groups.clear();
        round.runs.clear();
        Buffers {
            queue,
            round,
            out,
            round_mail: emptied(&mut self.round_mail),
            sort_room: self.sort_room.emptied(),
            scratch: emptied(&mut self.scratch),
        }
    }

    async fn main(&mut self, obs: &mut dyn Observer) -> RunStats {
        let words = if self.layout.actors > 0 {
            (self.layout.sensors() as usize).div_ceil(64)
        } else {
            0
        };
        let obs = &mut Stamped {
            inner: obs,
            last: 0,
            heard: vec![0; words],
            given: vec![0; words],
            ignited: vec![0; words],
            cols: self.layout.cols,
        };
        tracing::debug!(
            target: "wsan_kernel",
            rows = self.layout.rows,
            cols = self.layout.cols,
            actors = self.layout.actors,
            "run starts"
        );
        {
            let mut st = self.tasks.shared.state.borrow_mut();
            let Some(st) = st.as_mut() else {
                unreachable!("the state is installed by Kernel::new")
            };
            let fuel: Vec<bool> = st.world.cells().iter().map(|c| c.has_fuel()).collect();
            obs.start(&self.layout, &fuel);
            let mut fx = Fx {
                queue: &mut self.queue,
                obs,
                layout: self.layout,
                now: 0,
            };
            st.world.start(self.scn, &mut fx);
        }
        for (a, cfg) in self.scn.actors.iter().enumerate() {
            if let Some(at) = cfg.breaks_down_at_ns {
                let id = self.layout.actor_id(a as u32);
                self.queue.push_mail(
                    at,
                    Mail {
                        dst: id,
                        from: id,
                        kind: ActorMail::BreakDown.with(0),
                    },
                );
            }
        }
        if let Some(p) = self.scn.sensors.report_period_ns {
            for i in 0..self.layout.sensors() {
                self.queue.push_mail(
                    p,
                    Mail {
                        dst: i,
                        from: i,
                        kind: MailKind::Timer,
                    },
                );
            }
        }
        let frames = self
            .costs
            .as_ref()
            .and(obs.energy_frames())
            .filter(|f| *f > 0);
        let mut last_frame: Option<SimTime> = None;
        let mut stopped = None;
        if self.milestones(0) {
            stopped = self.scn.run.stop_when;
        }
        let until = self.scn.run.until_ns;
        let mut cut_short = None;
        while let Some(t) = self.queue.next_time() {
            if stopped.is_some() {
                break;
            }
            if let Some(u) = until.filter(|u| t > *u) {
                cut_short = Some(u);
                break;
            }
            if let Some(f) = frames {
                // The frame instant this one falls in, if not drawn yet: nothing happened
                // between the last instant and it but the drain, which is closed form.
                let at = t / f * f;
                if last_frame.is_none_or(|l| at > l) {
                    self.energy_frame(at, obs);
                    last_frame = Some(at);
                }
            }
            let Some((t, mut bucket)) = self.queue.pop() else {
                break;
            };
            {
                let mut st = self.tasks.shared.state.borrow_mut();
                let Some(st) = st.as_mut() else {
                    unreachable!("the state is installed by Kernel::new")
                };
                st.now = t;
                let mut fx = Fx {
                    queue: &mut self.queue,
                    obs,
                    layout: self.layout,
                    now: t,
                };
                for w in bucket.world.drain(..) {
                    st.world.apply(t, w, &mut fx);
                }
            }
            if !bucket.mail.is_empty() {
                std::mem::swap(&mut self.round_mail, &mut bucket.mail);
                self.round(t, obs).await;
                std::mem::swap(&mut self.round_mail, &mut bucket.mail);
            }
            self.queue.recycle(bucket);
            if self.milestones(t) {
                stopped = self.scn.run.stop_when;
                obs.last = t;
            }
        }
        let isolated: Vec<Corner> = {
            let st = self.tasks.shared.state.borrow();
            (0..4u8)
                .filter(|&k| {
                    self.topo
                        .corner_cells(k)
                        .iter()
                        .all(|&i| st.as_ref().is_some_and(|s| !s.world.alive(i)))
                })
                .collect()
        };
        // The run ends at its last event, or where `until_s` cut it short: not at the last
        // scheduled instant that turned out to change nothing (a death the fire's end
        // cancelled, a burn-out of a cell already put out).
        let end = cut_short.unwrap_or(obs.last);
        if frames.is_some() && last_frame.is_none_or(|l| end > l) {
            self.energy_frame(end, obs);
        }
        let energy = self.accounts().then(|| Box::new(self.energy_summary(end)));
        let busy_ns: Vec<SimTime> = {
            let st = self.tasks.shared.state.borrow();
            st.as_ref()
                .map(|s| s.nodes.actors.iter().map(|a| a.busy_ns(end)).collect())
                .unwrap_or_default()
        };
        let unserved = self.unserved(obs);
        let unheard = obs
            .ignited
            .iter()
            .zip(&obs.heard)
            .map(|(i, h)| u64::from((i & !h).count_ones()))
            .sum();
        obs.event(
            end,
            &Event::Finished {
                isolated_corners: Box::new(isolated),
                cut_short: cut_short.is_some(),
                stopped_by: stopped,
                energy,
                fleet: Box::new(wsan_event::event::FleetEnd {
                    busy_ns,
                    unserved,
                    unheard,
                }),
            },
        );
        RunStats {
            end_ns: end,
            rounds: self.rounds,
            tasks: 0,
            wakes: self.wakes,
        }
    }

    /// The fires an actor heard of that no actor was ever given (nor put out), in cell order,
    /// each with why: every actor broken down, none that works can reach it from where it
    /// stands on the map it knows, it burned out by itself, or it still waited at the end.
    fn unserved(&self, obs: &Stamped<'_>) -> Vec<(Cell, Unserved)> {
        let mut st = self.tasks.shared.state.borrow_mut();
        let Some(s) = st.as_mut() else {
            return Vec::new();
        };
        let State {
            nodes, world, ctx, ..
        } = s;
        let mut out = Vec::new();
        for i in 0..self.layout.sensors() as usize {
            if !Stamped::has(&obs.heard, i) || Stamped::has(&obs.given, i) {
                continue;
            }
            let state = world.cells()[i];
            if state.phase() == wsan_world::Phase::Extinguished {
                continue;
            }
            let cell = self.layout.cell(i as u32);
            let working: Vec<usize> = (0..nodes.actors.len())
                .filter(|&j| !nodes.fleet.broken[j])
                .collect();
            let reason = if working.is_empty() {
                Unserved::NoWorkingActor
            } else if !state.is_burning() {
                Unserved::BurnedOut
            } else {
                let reach = working.iter().any(|&j| {
                    let a = &nodes.actors[j];
                    let from = a.standing().at;
                    let grid = a.plan_grid(&ctx.grid, from, cell);
                    nodes
                        .fleet
                        .cost(a.cfg(), a.planner(), &grid, from, cell)
                        .is_some()
                });
                if reach {
                    Unserved::Pending
                } else {
                    Unserved::Unreachable
                }
            };
            out.push((cell, reason));
        }
        out
    }

    /// Delivers one round of mail: to each receiver in id order (each node's mail sorted by
    /// sender), runs the tasks until all are idle, then carries out what they did, node by node.
    async fn round(&mut self, t: SimTime, obs: &mut Stamped<'_>) {
        self.rounds += 1;
        tracing::trace!(target: "wsan_kernel", t_ns = t, mail = self.round_mail.len(), "round");
        let n = self.layout.sensors();
        let count = {
            let mut st = self.tasks.shared.state.borrow_mut();
            let Some(st) = st.as_mut() else {
                unreachable!("the state is installed by Kernel::new")
            };
            let mail = &mut st.round.mail;
            mail.clear();
            if !st.world.any_dead() && !st.world.any_corner_dead() {
                std::mem::swap(mail, &mut self.round_mail);
            } else {
                let world = &st.world;
                let lost = &mut self.reports.lost;
                mail.extend(self.round_mail.drain(..).filter(|m| {
                    let live = if m.dst < n {
                        world.alive(m.dst)
                    } else {
                        m.dst >= n + 4 || world.corner_alive((m.dst - n) as u8)
                    };
                    if !live && matches!(m.kind, MailKind::Report { .. }) {
                        *lost += 1;
                    }
                    live
                }));
            }
            if mail.is_empty() {
                return;
            }
            // Each receiver's mail in sender order. The sort is stable, so copies from one
            // sender keep the order it sent them in.
            sort_mail(mail, &mut self.sort_room);
            match &self.costs {
                None => st.round.group(&self.tasks.shared.inboxes.borrow()),
                Some(c) => {
                    st.round
                        .group_with::<true>(&self.tasks.shared.inboxes.borrow());
                    // Every packet heard is paid for, in delivery order: a node's packets this
                    // round in one go when it can pay them all (the same as one by one, its
                    // drain being the same at this instant), else one by one up to the one it
                    // cannot pay; it then dies and hears nothing more. Every receiver lives
                    // here: mail to the dead was left out above.
                    let State { round, world, .. } = st;
                    let mut fx = Fx {
                        queue: &mut self.queue,
                        obs,
                        layout: self.layout,
                        now: t,
                    };
                    let mut unheard: Vec<(usize, usize)> = Vec::new();
                    for &(dst, s, e, packets) in &round.runs {
                        if packets == 0 || dst >= n + 4 {
                            continue;
                        }
                        let all = c.receive * Attojoules::from(packets);
                        if world.charge(t, dst, all, Spend::Receive, &mut fx) {
                            continue;
                        }
                        let (mut k, e) = (s as usize, e as usize);
                        while k < e
                            && (round.mail[k].from == dst
                                || world.charge(t, dst, c.receive, Spend::Receive, &mut fx))
                        {
                            k += 1;
                        }
                        unheard.push((k, e));
                    }
                    if !unheard.is_empty() {
                        // Rare: drop what the dead did not hear, and group again.
                        let mut keep = vec![true; round.mail.len()];
                        for (k, e) in unheard {
                            for (j, m) in round.mail[k..e].iter().enumerate() {
                                keep[k + j] = false;
                                if matches!(m.kind, MailKind::Report { .. }) {
                                    self.reports.lost += 1;
                                }
                            }
                        }
                        let mut j = 0;
                        round.mail.retain(|_| {
                            j += 1;
                            keep[j - 1]
                        });
                        if round.mail.is_empty() {
                            return;
                        }
                        round.group(&self.tasks.shared.inboxes.borrow());
                    }
                }
            }
            st.round.groups.len()
        };
        self.wakes += count as u64;
        self.tasks.expect(count as u32);
        {
            // Waking a task only schedules it (nothing is polled until the kernel awaits), so
            // the state can stay borrowed to read the groups.
            let shared = std::rc::Rc::clone(&self.tasks.shared);
            let guard = shared.state.borrow();
            let Some(st) = guard.as_ref() else {
                unreachable!("the state is installed by Kernel::new")
            };
            let groups = &st.round.groups;
            match self.opts.wake_order {
                WakeOrder::Ascending => {
                    for (g, (node, ..)) in groups.iter().enumerate() {
                        self.tasks.wake(*node, g as u32);
                    }
                }
                WakeOrder::Descending => {
                    for (g, (node, ..)) in groups.iter().enumerate().rev() {
                        self.tasks.wake(*node, g as u32);
                    }
                }
                WakeOrder::Shuffled(s) => {
                    let mut v: Vec<usize> = (0..count).collect();
                    let mut d = Streams::new(s).stream(Purpose::WAKE_ORDER, self.rounds, 0);
                    for i in (1..v.len()).rev() {
                        v.swap(i, d.up_to(i as u64) as usize);
                    }
                    for g in v {
                        self.tasks.wake(groups[g].0, g as u32);
                    }
                }
            }
        }
        self.tasks.all_idle().await;
        self.carry_out(t, obs);
    }

    /// Carries out a round, node by node in id order: the deliveries to it, then its outputs.
    fn carry_out(&mut self, t: SimTime, obs: &mut Stamped<'_>) {
        let (mail, first, mut out) = {
            let mut st = self.tasks.shared.state.borrow_mut();
            let Some(st) = st.as_mut() else {
                unreachable!("the state is installed by Kernel::new")
            };
            (
                std::mem::take(&mut st.round.mail),
                std::mem::take(&mut st.round.first),
                std::mem::take(&mut st.out),
            )
        };
        if !out.is_sorted_by_key(|(id, _)| *id) {
            out.sort_by_key(|(id, _)| *id);
        }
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
        // Outputs of nodes that had no mail cannot happen (a node only runs on mail), but
        // never lose one.
        for (node, o) in outs {
            self.output(t, node, o, obs);
        }
        {
            let mut st = self.tasks.shared.state.borrow_mut();
            if let Some(st) = st.as_mut() {
                st.round.mail = mail;
                st.round.first = first;
                st.out = out;
            }
        }
        if self.dispatch.due() {
            self.dispatch_round(t, obs);
        }
    }

    fn output(&mut self, t: SimTime, node: NodeId, o: Output, obs: &mut Stamped<'_>) {
        match o {
            Output::Broadcast { alarm } => self.broadcast(t, node, alarm, obs),
            Output::Report { origin, seq } => self.report(t, node, origin, seq, obs),
            Output::ReportArrived => self.reports.delivered += 1,
            Output::Forward { alarm } => self.forward(t, node, alarm, obs),
            Output::Tick { at, n } => {
                // A timer past the end of the clock never fires.
                let Some(at) = at else { return };
                self.queue.push_mail(
                    at,
                    Mail {
                        dst: node,
                        from: node,
                        kind: ActorMail::Tick.with(n),
                    },
                );
            }
            Output::Claim { actor, cell } => self.claim(t, node, actor, cell, obs),
            Output::Heard { cell } => self.dispatch.heard(cell),
            Output::Free => self.dispatch.freed = true,
            Output::HandBack { cell } => self.hand_back(node, cell),
            Output::Bid(bid) => self.bid(t, node, bid, obs),
            Output::Deadline { cell } => {
                if let Some(at) = after(t, self.scn.dispatch.link_latency_ns) {
                    self.queue.push_mail(
                        at,
                        Mail {
                            dst: node,
                            from: node,
                            kind: ActorMail::Deadline.with(cell),
                        },
                    );
                }
            }
            Output::Extinguish { actor, cell } => {
                let put_out = {
                    let mut st = self.tasks.shared.state.borrow_mut();
                    st.as_mut().is_some_and(|s| {
                        s.nodes.fleet.claimed.remove(&cell);
                        s.world.put_out(cell)
                    })
                };
                if put_out {
                    obs.event(
                        t,
                        &Event::Extinguished {
                            actor,
                            cell: self.layout.cell(cell),
                        },
                    );
                }
            }
            Output::Event(ev) => {
                if let Event::BrokeDown { actor, .. } = ev {
                    let mut st = self.tasks.shared.state.borrow_mut();
                    if let Some(s) = st.as_mut() {
                        s.nodes.fleet.broken[actor as usize] = true;
                    }
                }
                obs.event(t, &ev);
            }
            Output::Plan {
                actor,
                goal,
                plan,
                reason,
            } => obs.event(
                t,
                &Event::Plan {
                    actor,
                    goal,
                    plan: &plan,
                    reason,
                },
            ),
        }
    }

    /// Mail from the kernel (the dispatcher) or over the actors' link to actor `a` at `at`.
    fn mail_actor(&mut self, at: SimTime, from: NodeId, a: u32, m: MailKind) {
        self.queue.push_mail(
            at,
            Mail {
                dst: self.layout.actor_id(a),
                from,
                kind: m,
            },
        );
    }

    /// Actor `actor` begins to put out `cell`, unless another actor began first: then it is
    /// told so at once, and nothing is recorded.
    fn claim(&mut self, t: SimTime, node: NodeId, actor: u32, cell: u32, obs: &mut Stamped<'_>) {
        let taken = {
            let mut st = self.tasks.shared.state.borrow_mut();
            st.as_mut().is_some_and(|s| {
                let claimed = &mut s.nodes.fleet.claimed;
                match claimed.get(&cell) {
                    Some(&b) => b != actor,
                    None => {
                        claimed.insert(cell, actor);
                        false
                    }
                }
            })
        };
        if taken {
            self.mail_actor(t, node, actor, ActorMail::Taken.with(cell));
        } else {
            obs.event(
                t,
                &Event::ExtinguishStart {
                    actor,
                    cell: self.layout.cell(cell),
                },
            );
        }
    }

    /// Actor node `node` gives its fire in `cell` back; a cell it was putting out is free.
    fn hand_back(&mut self, node: NodeId, cell: u32) {
        let actor = node - self.layout.sensors() - 4;
        let mut st = self.tasks.shared.state.borrow_mut();
        if let Some(s) = st.as_mut() {
            if s.nodes.fleet.claimed.get(&cell) == Some(&actor) {
                s.nodes.fleet.claimed.remove(&cell);
            }
        }
        self.dispatch.handed(actor, cell);
    }

    /// An auction bid, sent to every other working actor over the actors' link.
    fn bid(&mut self, t: SimTime, node: NodeId, bid: crate::fleet::Bid, obs: &mut Stamped<'_>) {
        let d = self.scn.dispatch;
        let (k, broken) = {
            let mut st = self.tasks.shared.state.borrow_mut();
            let Some(s) = st.as_mut() else { return };
            let fleet = &mut s.nodes.fleet;
            fleet.bids.push(bid);
            ((fleet.bids.len() - 1) as u32, fleet.broken.clone())
        };
        let at = after(t, d.link_latency_ns);
        let cell = self.layout.cell(bid.cell);
        for j in 0..self.layout.actors {
            if j == bid.actor || broken[j as usize] {
                continue;
            }
            let lost = d.link_loss > 0.0
                && self
                    .streams
                    .stream(Purpose::ACTOR_LINK_LOSS, u64::from(k), j)
                    .chance(d.link_loss);
            obs.event(
                t,
                &Event::Bid {
                    from: bid.actor,
                    to: j,
                    cell,
                    cost: bid.cost,
                    busy: bid.busy,
                    lost,
                },
            );
            if let (false, Some(at)) = (lost, at) {
                self.mail_actor(at, node, j, ActorMail::Bid.with(k));
            }
        }
    }

    /// The dispatcher acts on what the round brought: under `nearest-start` and `nearest`
    /// each new or handed-back fire goes to one actor; under `hungarian` every pending fire
    /// is assigned again; under `auction` a handed-back fire goes to the other actors to be
    /// auctioned anew.
    fn dispatch_round(&mut self, t: SimTime, obs: &mut Stamped<'_>) {
        use wsan_model::DispatchPolicy as P;
        let news = self.dispatch.take();
        let policy = self.scn.dispatch.policy;
        let dispatcher = self.layout.sensors() + 4 + self.layout.actors;
        // (actor, cell, cost, reassigned) to record, and mail to send, after the state is read.
        let mut given: Vec<(u32, u32, u64, bool)> = Vec::new();
        let mut mail: Vec<(u32, MailKind)> = Vec::new();
        {
            let mut st = self.tasks.shared.state.borrow_mut();
            let Some(s) = st.as_mut() else { return };
            let State {
                nodes, world, ctx, ..
            } = s;
            let Nodes {
                actors,
                fleet,
                assigned,
                ..
            } = nodes;
            let burning = |c: u32| world.cells()[c as usize].is_burning();
            let standings: Vec<_> = actors.iter().map(|a| a.standing()).collect();
            let layout = self.layout;
            // An actor's planned path cost to `cell` from where it is; an actor without
            // water goes by its start, where it refills.
            let trip = |fleet: &mut crate::fleet::Fleet, j: usize, cell: u32| {
                let a = &actors[j];
                let to = layout.cell(cell);
                let from = standings[j].at;
                let mut cost = |x: wsan_model::Cell, y: wsan_model::Cell| {
                    let grid = a.plan_grid(&ctx.grid, x, y);
                    fleet.cost(a.cfg(), a.planner(), &grid, x, y)
                };
                if a.cfg().water_cells.is_some() && !standings[j].available && !standings[j].out {
                    let home = a.cfg().start;
                    let x = cost(from, home)?;
                    let y = cost(home, to)?;
                    return Some(x.saturating_add(y));
                }
                cost(from, to)
            };
            match policy {
                P::NearestStart => {
                    for (from, cell) in news.handed {
                        if !burning(cell) {
                            continue;
                        }
                        let c = layout.cell(cell);
                        let to = crate::nodes::actor::nearest_start(
                            &ctx.actors,
                            &fleet.broken,
                            c,
                            Some(from),
                        );
                        if let Some(b) = to {
                            assigned.insert(c, b);
                            let cost =
                                wsan_plan::astar::octile_cost(ctx.actors[b as usize].start, c);
                            given.push((b, cell, cost, true));
                            mail.push((b, ActorMail::Assign.with(cell)));
                        }
                    }
                }
                P::Nearest => {
                    let mut busy: Vec<bool> = standings.iter().map(|s| s.busy).collect();
                    let fires = news
                        .new
                        .iter()
                        .map(|&c| (u32::MAX, c))
                        .chain(news.handed.iter().copied());
                    for (from, cell) in fires {
                        if !burning(cell) || fleet.claimed.contains_key(&cell) {
                            continue;
                        }
                        let working: Vec<_> = standings
                            .iter()
                            .enumerate()
                            .map(|(j, s)| Standing {
                                out: s.out || fleet.broken[j] || j as u32 == from,
                                ..*s
                            })
                            .collect();
                        if let Some((b, cost)) =
                            crate::dispatch::nearest(&working, &busy, |j| trip(fleet, j, cell))
                        {
                            busy[b] = true;
                            given.push((b as u32, cell, cost, from != u32::MAX));
                            mail.push((b as u32, ActorMail::Assign.with(cell)));
                        }
                    }
                }
                P::Hungarian => {
                    let pool: Vec<u32> = self
                        .dispatch
                        .known()
                        .filter(|&c| burning(c) && !fleet.claimed.contains_key(&c))
                        .collect();
                    let avail: Vec<usize> = (0..actors.len())
                        .filter(|&j| standings[j].available && !fleet.broken[j])
                        .collect();
                    // Available actors have water: their costs are straight to each fire,
                    // found for the whole pool at once.
                    let cells: Vec<_> = pool.iter().map(|&c| layout.cell(c)).collect();
                    let costs: Vec<Vec<Option<u64>>> = avail
                        .iter()
                        .map(|&j| {
                            let a = &actors[j];
                            let from = standings[j].at;
                            if ctx.dynamic {
                                // Each on the map the actor believes, its fire open.
                                return cells
                                    .iter()
                                    .map(|&c| {
                                        let grid = a.plan_grid(&ctx.grid, from, c);
                                        fleet.cost(a.cfg(), a.planner(), &grid, from, c)
                                    })
                                    .collect();
                            }
                            fleet.costs(a.cfg(), a.planner(), &ctx.grid, from, &cells)
                        })
                        .collect();
                    let served = wsan_plan::assign::assign(&costs);
                    let owner = |cell: u32| {
                        standings
                            .iter()
                            .position(|s| s.task.map(|c| layout.sensor_id(c)) == Some(cell))
                    };
                    for (r, &j) in avail.iter().enumerate() {
                        let new = served[r].map(|k| pool[k]);
                        let cur = standings[j].task.map(|c| layout.sensor_id(c));
                        if new == cur && !standings[j].waiting {
                            continue;
                        }
                        mail.push((
                            j as u32,
                            ActorMail::Assign.with(new.unwrap_or(wsan_event::mail::NO_CELL)),
                        ));
                        if let (Some(cell), Some(k)) = (new, served[r]) {
                            if new != cur {
                                let before = owner(cell).is_some_and(|o| o != j)
                                    || news.handed.iter().any(|&(_, c)| c == cell);
                                let cost = costs[r][k].unwrap_or(0);
                                given.push((j as u32, cell, cost, before));
                            }
                        }
                    }
                }
                P::Auction => {
                    let d = self.scn.dispatch;
                    let at = after(t, d.link_latency_ns);
                    for (from, cell) in news.handed {
                        for j in 0..layout.actors {
                            if j == from || fleet.broken[j as usize] {
                                continue;
                            }
                            let id = (1u64 << 63) | (u64::from(from) << 32) | u64::from(cell);
                            let lost = d.link_loss > 0.0
                                && self
                                    .streams
                                    .stream(Purpose::ACTOR_LINK_LOSS, id, j)
                                    .chance(d.link_loss);
                            if let (false, Some(at)) = (lost, at) {
                                self.queue.push_mail(
                                    at,
                                    Mail {
                                        dst: layout.actor_id(j),
                                        from: layout.actor_id(from),
                                        kind: ActorMail::Handed.with(cell),
                                    },
                                );
                            }
                        }
                    }
                }
            }
        }
        for (actor, cell, cost, reassigned) in given {
            obs.event(
                t,
                &Event::Assign {
                    actor,
                    cell: self.layout.cell(cell),
                    cost,
                    policy,
                    reassigned,
                },
            );
        }
        for (actor, kind) in mail {
            self.mail_actor(t, dispatcher, actor, kind);
        }
    }

    /// Node `node` pays `cost` to send at `t`: false if its battery could not (it died).
    fn pay_to_send(
        &mut self,
        t: SimTime,
        node: NodeId,
        cost: Attojoules,
        obs: &mut Stamped<'_>,
    ) -> bool {
        let mut st = self.tasks.shared.state.borrow_mut();
        let Some(st) = st.as_mut() else {
            return true;
        };
        let mut fx = Fx {
            queue: &mut self.queue,
            obs,
            layout: self.layout,
            now: t,
        };
        st.world.charge(t, node, cost, Spend::Transmit, &mut fx)
    }

    /// Sends status report `(origin, seq)` one hop on from `holder` toward the live corner
    /// nearest the origin: to that corner if in range, else to the live neighbour nearest
    /// it (ties by id), which must be nearer than the holder.
    fn report(&mut self, t: SimTime, holder: NodeId, origin: u32, seq: u16, obs: &mut Stamped<'_>) {
        let radio = self.scn.radio;
        if holder == origin {
            self.reports.sent += 1;
            if let Some(at) = self.scn.sensors.report_period_ns.and_then(|p| after(t, p)) {
                self.queue.push_mail(
                    at,
                    Mail {
                        dst: holder,
                        from: holder,
                        kind: MailKind::Timer,
                    },
                );
            }
        }
        let points = corner_points(&self.layout);
        let next = {
            let st = self.tasks.shared.state.borrow();
            let Some(world) = st.as_ref().map(|s| &s.world) else {
                return;
            };
            let from = centre(&self.layout, origin);
            let target = (0..4u8)
                .filter(|&k| world.corner_alive(k))
                .min_by(|&a, &b| {
                    dist2(from, points[a as usize])
                        .total_cmp(&dist2(from, points[b as usize]))
                        .then(a.cmp(&b))
                });
            target.and_then(|k| {
                let goal = points[k as usize];
                let here = centre(&self.layout, holder);
                let d_here = dist2(here, goal);
                if self.topo.corners_of(holder).any(|c| c == k) {
                    return Some((self.layout.corner_id(k), d_here));
                }
                let mut best: Option<(f64, u32)> = None;
                for j in self.topo.neighbours(holder).flatten() {
                    if !world.alive(j) {
                        continue;
                    }
                    let d = dist2(centre(&self.layout, j), goal);
                    if d < d_here && best.is_none_or(|(bd, bj)| d < bd || (d == bd && j < bj)) {
                        best = Some((d, j));
                    }
                }
                best.map(|(_, j)| (j, dist2(here, centre(&self.layout, j))))
            })
        };
        let Some((dst, hop2)) = next else {
            self.reports.unreachable += 1;
            return;
        };
        if let Some(c) = self
            .scn
            .energy
            .on()
            .then(|| self.scn.energy.tx_aj(hop2.sqrt() * self.scn.cell_size_m))
        {
            if !self.pay_to_send(t, holder, c, obs) {
                self.reports.lost += 1;
                return;
            }
        }
        let key = (u64::from(holder) << 32) | u64::from(origin);
        if radio.loss > 0.0
            && self
                .streams
                .stream(Purpose::REPORT_LOSS, key, u32::from(seq))
                .chance(radio.loss)
        {
            self.reports.lost += 1;
            return;
        }
        let extra = if radio.jitter_ns > 0 {
            self.streams
                .stream(Purpose::REPORT_JITTER, key, u32::from(seq))
                .up_to(radio.jitter_ns)
        } else {
            0
        };
        // A hop that would arrive past the end of the clock never does (still in flight).
        if let Some(at) = after(t, radio.hop_latency_ns).and_then(|a| after(a, extra)) {
            self.queue.push_mail(
                at,
                Mail {
                    dst,
                    from: holder,
                    kind: MailKind::Report { origin, seq },
                },
            );
        }
    }

    fn broadcast(&mut self, t: SimTime, from: NodeId, alarm: u32, obs: &mut Stamped<'_>) {
        let radio = self.scn.radio;
        if !radio.enabled {
            return;
        }
        if let Some(c) = self.costs.as_ref().map(|c| c.broadcast) {
            if !self.pay_to_send(t, from, c, obs) {
                return;
            }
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
        let st = self.tasks.shared.state.borrow();
        let Some(world) = st.as_ref().map(|s| &s.world) else {
            return;
        };
        // The common case, every draw and check a no-op: no loss, no jitter, no sensor dead,
        // and the whole range inside the grid.
        if loss.is_none() && jitter.is_none() && !world.any_dead() && from < n {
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
            if dst < n && !world.alive(dst) {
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

    fn forward(&mut self, t: SimTime, from: NodeId, alarm: u32, obs: &mut Stamped<'_>) {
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
            if let Some(c) = self
                .costs
                .as_ref()
                .map(|c| c.link[usize::from(corner) * self.layout.actors as usize + a as usize])
            {
                if !self.pay_to_send(t, from, c, obs) {
                    return;
                }
            }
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
