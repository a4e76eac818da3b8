//! The time loop: the kernel owns the clock and the event queue, applies each instant's world
//! events, delivers its mail round by round to the node tasks, and carries out what the nodes
//! did — their broadcasts over the radio, the corners' long links, the actors' timers and
//! extinguishing — reporting every event to the observer.

use wsan_model::time::after;
use wsan_model::{Scenario, SimTime};
use wsan_world::rng::{Purpose, Streams};
use wsan_world::{Effects, Happened, World, WorldEvent};

use crate::event::{Corner, Deliveries, Event, Layout, Observer};
use crate::executor::{self, Tasks};
use crate::inbox::Round;
use crate::mail::{Mail, MailKind, NodeId};
use crate::nodes::{Nodes, Output, RunCtx};
use crate::queue::EventQueue;
use crate::radio::Topology;
use crate::sort::{sort_mail, SortRoom};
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

/// Passes every event on and remembers the time of the last one.
struct Stamped<'o> {
    inner: &'o mut dyn Observer,
    last: SimTime,
}

impl Observer for Stamped<'_> {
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
            Happened::SensorDied(i) => Event::SensorDied {
                cell: self.layout.cell(i),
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
            actors: scn.actors.clone(),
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
        {
            let st = self.tasks.shared.state.borrow();
            let Some(st) = st.as_ref() else {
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
            tasks: 0,
            wakes: self.wakes,
        }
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
            if !st.world.any_dead() {
                std::mem::swap(mail, &mut self.round_mail);
            } else {
                let alive = st.world.alive_table();
                mail.extend(
                    self.round_mail
                        .drain(..)
                        .filter(|m| m.dst >= n || alive[m.dst as usize]),
                );
            }
            if mail.is_empty() {
                return;
            }
            // Each receiver's mail in sender order. The sort is stable, so copies from one
            // sender keep the order it sent them in.
            sort_mail(mail, &mut self.sort_room);
            st.round.group(&self.tasks.shared.inboxes.borrow());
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
        let mut st = self.tasks.shared.state.borrow_mut();
        if let Some(st) = st.as_mut() {
            st.round.mail = mail;
            st.round.first = first;
            st.out = out;
        }
    }

    fn output(&mut self, t: SimTime, node: NodeId, o: Output, obs: &mut Stamped<'_>) {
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
                let put_out = {
                    let mut st = self.tasks.shared.state.borrow_mut();
                    st.as_mut().is_some_and(|s| s.world.put_out(cell))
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

    fn broadcast(&mut self, t: SimTime, from: NodeId, alarm: u32, obs: &mut Stamped<'_>) {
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
