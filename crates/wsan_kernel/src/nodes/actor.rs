//! An actor: takes the fires the dispatch policy gives it, plans a path with its planner,
//! moves cell by cell on timers, puts out the burning cell it reaches, goes on to the nearest
//! fire left in its queue, refills at its start when its water runs out, and finally returns
//! home. One that breaks down stops where it is and hands its fires on.
//!
//! How fires reach its queue depends on `[dispatch] policy`:
//! - `nearest-start`: it takes the alarms whose cell is nearest its start, deciding itself.
//! - `nearest`, `hungarian`: it tells the kernel's dispatcher of each alarm it hears first
//!   ([`Output::Heard`]) and takes what it is given ([`MailKind::Assign`]). Under
//!   `hungarian` it holds one fire at a time, which the dispatcher may change, and an actor
//!   that runs out of work asks for more ([`Output::Free`]) before it heads home.
//! - `auction`: it bids for each alarm it hears ([`Output::Bid`]), collects the others' bids
//!   for one link latency, and takes the fire if its own is the lowest it has.

use std::collections::BTreeMap;

use wsan_model::time::{after, seconds_to_clock};
use wsan_model::{ActorConfig, Cell, DispatchPolicy, PlannerKind, SimTime};
use wsan_plan::dstar::DStarLite;
use wsan_plan::{planner, Direction, Plan, Planner};
use wsan_world::World;

use super::known::{Known, Learned};
use super::{Out, Output, RunCtx};
use crate::fleet::{Bid, Fleet};
use crate::inbox::{Batch, Seen};
use wsan_event::event::{Event, Goal, Reason};
use wsan_event::mail::{ActorMail, MailKind, NO_CELL};

#[derive(Debug)]
enum Doing {
    Idle,
    Moving {
        goal: Goal,
        target: Cell,
        path: Vec<Cell>,
        next: usize,
    },
    Extinguishing {
        cell: Cell,
    },
    Refilling,
    Failed,
    Broken,
}

/// An auction as one actor sees it: the best bid it has, and whether it has closed.
#[derive(Clone, Copy, Debug, Default)]
struct Auction {
    best: Option<(bool, u64, u32)>,
    /// Its own deadline is set: it heard the alarm (or a hand-on) and bid.
    open: bool,
    closed: bool,
}

impl Auction {
    /// Keeps the lower of its best bid and `bid`.
    fn offer(&mut self, bid: (bool, u64, u32)) {
        self.best = Some(self.best.map_or(bid, |b| b.min(bid)));
    }
}

/// One actor's state.
pub(crate) struct ActorState {
    index: u32,
    cfg: ActorConfig,
    planner: Box<dyn Planner>,
    pos: Cell,
    heading: Option<Direction>,
    pending: Vec<Cell>,
    doing: Doing,
    away: bool,
    /// Cells of water left; `None`: unlimited.
    water: Option<u32>,
    /// The number of its latest timer.
    timer: u32,
    /// Its fire changed while it was stepping (central dispatch): decide again on arrival.
    retarget: bool,
    /// `hungarian`: it said it was free and waits for the dispatcher's answer.
    waiting: bool,
    /// `hungarian`: the dispatcher knows it is free (it said so, and had no fire since).
    asked: bool,
    auctions: BTreeMap<u32, Auction>,
    /// Since when it has been busy, if it is.
    busy_since: Option<SimTime>,
    /// Time busy before `busy_since`.
    busy_ns: SimTime,
    /// What it believes of the map, in a run where the map can change (else it plans on
    /// the scenario's grid).
    known: Option<Known>,
    /// `dstar-lite` in a changing world: its search for the current goal, repaired as it
    /// learns.
    dstar: Option<DStarLite>,
    /// Cells whose belief changed since its search last saw the map, and the two cells the
    /// search last held open (where it stood, its goal).
    dirty: Vec<Cell>,
    held_open: [Option<Cell>; 2],
    /// `theta`: the direction of its last segment, for the turn to the next.
    vector: Option<(i64, i64)>,
    /// `theta` in a changing world: the cells its segment under way enters, each with the
    /// time from the segment's start when it does (the last is the segment's end), and how
    /// many it has entered; where the segment began; the segment's turning time.
    legs: Vec<(Cell, SimTime)>,
    leg: usize,
    segment_from: Option<Cell>,
    turn_ns: SimTime,
    /// It stopped a segment short to re-plan (for this reason) from the cell it reached.
    then_replan: Option<Reason>,
}

impl std::fmt::Debug for ActorState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ActorState")
            .field("index", &self.index)
            .field("pos", &self.pos)
            .field("doing", &self.doing)
            .finish()
    }
}

/// What the dispatcher may know of an actor between rounds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Standing {
    /// Whether it can take a fire now (`hungarian`): working, with water, not putting one
    /// out, not refilling.
    pub available: bool,
    /// Whether it has a fire to see to.
    pub busy: bool,
    /// The cell it is in, or is stepping into: where its plans start.
    pub at: Cell,
    /// The fire it is going to (`hungarian` holds one at a time).
    pub task: Option<Cell>,
    /// It waits for the dispatcher's answer.
    pub waiting: bool,
    /// It has broken down, or failed.
    pub out: bool,
}

impl ActorState {
    /// Actor `index` at its start, idle.
    pub fn new(index: u32, cfg: ActorConfig, ctx: &RunCtx) -> Self {
        ActorState {
            known: ctx.dynamic.then(|| Known::new(&cfg, &ctx.grid)),
            dstar: None,
            dirty: Vec::new(),
            held_open: [None; 2],
            vector: None,
            legs: Vec::new(),
            leg: 0,
            segment_from: None,
            turn_ns: 0,
            then_replan: None,
            index,
            planner: planner(cfg.planner, cfg.corner_cutting),
            cfg,
            pos: cfg.start,
            heading: None,
            pending: Vec::new(),
            doing: Doing::Idle,
            away: false,
            water: cfg.water_cells,
            timer: 0,
            retarget: false,
            waiting: false,
            asked: false,
            auctions: BTreeMap::new(),
            busy_since: None,
            busy_ns: 0,
        }
    }

    /// Its planner.
    pub fn planner(&self) -> &dyn Planner {
        self.planner.as_ref()
    }

    /// Its settings.
    pub fn cfg(&self) -> &ActorConfig {
        &self.cfg
    }

    /// The map its plans from `from` to `to` are made on: what it believes, in a changing
    /// world; else the scenario's grid.
    pub fn plan_grid<'g>(
        &'g self,
        grid: &'g wsan_model::Grid,
        from: Cell,
        to: Cell,
    ) -> std::borrow::Cow<'g, wsan_model::Grid> {
        match &self.known {
            Some(k) => k.plan_grid(from, to),
            None => std::borrow::Cow::Borrowed(grid),
        }
    }

    fn is_busy(&self) -> bool {
        match &self.doing {
            Doing::Moving { goal, .. } => *goal != Goal::Home || !self.pending.is_empty(),
            Doing::Extinguishing { .. } | Doing::Refilling => true,
            Doing::Idle => !self.pending.is_empty(),
            Doing::Failed | Doing::Broken => false,
        }
    }

    fn out_of_water(&self) -> bool {
        self.water == Some(0)
    }

    /// Where it stands for the dispatcher.
    pub fn standing(&self) -> Standing {
        let (at, task) = match &self.doing {
            Doing::Moving {
                goal,
                target,
                path,
                next,
            } => (
                path[*next],
                if *goal == Goal::Fire && !self.retarget {
                    Some(*target)
                } else {
                    self.pending.first().copied()
                },
            ),
            _ => (self.pos, self.pending.first().copied()),
        };
        let out = matches!(self.doing, Doing::Failed | Doing::Broken);
        let refilling = matches!(self.doing, Doing::Refilling)
            || matches!(
                self.doing,
                Doing::Moving {
                    goal: Goal::Refill,
                    ..
                }
            );
        Standing {
            available: !out
                && !refilling
                && !self.out_of_water()
                && !matches!(self.doing, Doing::Extinguishing { .. }),
            busy: self.is_busy(),
            at,
            task,
            waiting: self.waiting,
            out,
        }
    }

    /// What it is doing, as [`crate::ActorView::doing`] codes it.
    pub fn doing_code(&self) -> u8 {
        match &self.doing {
            Doing::Idle => 0,
            Doing::Moving {
                goal: Goal::Fire, ..
            } => 1,
            Doing::Extinguishing { .. } => 2,
            Doing::Moving {
                goal: Goal::Refill, ..
            } => 3,
            Doing::Refilling => 4,
            Doing::Moving {
                goal: Goal::Home, ..
            } => 5,
            Doing::Failed => 6,
            Doing::Broken => 7,
        }
    }

    /// The cell it is in (a move under way not yet made).
    pub fn pos(&self) -> Cell {
        self.pos
    }

    /// Cells of water left; `None`: unlimited.
    pub fn water(&self) -> Option<u32> {
        self.water
    }

    /// Time busy up to `t`.
    pub fn busy_ns(&self, t: SimTime) -> SimTime {
        self.busy_ns + self.busy_since.map_or(0, |s| t.saturating_sub(s))
    }

    /// Notes whether it is busy from `t` on.
    fn account(&mut self, t: SimTime) {
        match (self.is_busy(), self.busy_since) {
            (true, None) => self.busy_since = Some(t),
            (false, Some(s)) => {
                self.busy_ns += t.saturating_sub(s);
                self.busy_since = None;
            }
            _ => {}
        }
    }
}

/// What an actor's handler reads and writes besides its state.
pub(crate) struct ActorIo<'a, 'b> {
    pub now: SimTime,
    pub batch: Batch<'a>,
    pub seen: Seen<'a>,
    pub out: Out<'a>,
    pub world: &'b World,
    pub ctx: &'b RunCtx,
    pub assigned: &'a BTreeMap<Cell, u32>,
    pub fleet: &'a Fleet,
}

impl ActorIo<'_, '_> {
    fn burning(&self, c: Cell) -> bool {
        self.world.cells()[self.ctx.layout.sensor_id(c) as usize].is_burning()
    }

    /// Whether `c` burns and nobody but actor `a` is putting it out.
    fn open_fire(&self, c: Cell, a: u32) -> bool {
        self.burning(c) && self.fleet.free_for(self.ctx.layout.sensor_id(c), a)
    }

    /// `nearest-start`: alarms go to the working actor whose start is nearest (octile), ties
    /// to the lowest index. The kernel finds each alarm's actor once, before the round in
    /// which the fleet first hears it, and keeps it.
    /// `None` when every actor has broken down: nobody takes the alarm.
    fn nearest_actor(&self, cell: Cell) -> Option<u32> {
        let actors = &self.ctx.actors;
        let broken = &self.fleet.broken;
        if actors.len() <= 1 {
            return (!broken.first().copied().unwrap_or(true)).then_some(0);
        }
        if let Some(&a) = self.assigned.get(&cell) {
            return Some(a);
        }
        nearest_start(actors, broken, cell, None)
    }

    fn timer(&mut self, a: &mut ActorState, dt: Option<SimTime>) {
        a.timer = a.timer.wrapping_add(1);
        self.out.push(Output::Tick {
            at: dt.and_then(|dt| after(self.now, dt)),
            n: a.timer,
        });
    }
}

/// The working actor (not broken, not `except`) whose start is nearest `cell` (octile),
/// ties to the lowest index.
pub(crate) fn nearest_start(
    actors: &[ActorConfig],
    broken: &[bool],
    cell: Cell,
    except: Option<u32>,
) -> Option<u32> {
    (0..actors.len() as u32)
        .filter(|&i| !broken[i as usize] && Some(i) != except)
        .min_by_key(|&i| {
            (
                wsan_plan::astar::octile_cost(actors[i as usize].start, cell),
                i,
            )
        })
}

/// The time of one step and its heading; `None` when the step with its turn takes longer
/// than the clock holds (it never ends).
fn step_time(
    cfg: &ActorConfig,
    heading: Option<Direction>,
    from: Cell,
    to: Cell,
) -> (Option<SimTime>, Direction) {
    let dir = Direction::of_step(from, to).unwrap_or(Direction::ALL[0]);
    let base = if dir.is_diagonal() {
        cfg.diagonal_ns
    } else {
        cfg.straight_ns
    };
    let turns = heading.map_or(0, |h| h.turns_to(dir));
    let dt = SimTime::from(turns)
        .checked_mul(cfg.rotation_ns_per_45deg)
        .and_then(|turn| base.checked_add(turn));
    (dt, dir)
}

/// One straight segment of an any-angle path: its time, direction and turning time.
struct Segment {
    /// Its time: its length over the speed plus the turn; `None` when longer than the
    /// clock holds.
    total: Option<SimTime>,
    vector: (i64, i64),
    /// The turn from the last segment's direction at `rotation_s_per_45deg` per 45°, pro
    /// rata.
    turn_ns: Option<SimTime>,
}

/// The segment from `from` to `to` after one in direction `last`.
fn segment_time(
    cfg: &ActorConfig,
    cell_size_m: f64,
    last: Option<(i64, i64)>,
    from: Cell,
    to: Cell,
) -> Segment {
    let v = (
        i64::from(to.row) - i64::from(from.row),
        i64::from(to.col) - i64::from(from.col),
    );
    let travel = travel_ns(cfg, cell_size_m, from, to, 1.0);
    let eighths = last.map_or(0.0, |u| turn_in_eighths(u, v));
    let turn = seconds_to_clock(cfg.rotation_ns_per_45deg as f64 * 1e-9 * eighths);
    Segment {
        total: travel.zip(turn).and_then(|(x, y)| x.checked_add(y)),
        vector: v,
        turn_ns: turn,
    }
}

/// The time to walk the fraction `f` of the segment from `from` to `to`.
fn travel_ns(cfg: &ActorConfig, cell_size_m: f64, from: Cell, to: Cell, f: f64) -> Option<SimTime> {
    let d = wsan_plan::theta::euclid(from, to);
    seconds_to_clock(f * d * cell_size_m / cfg.speed_mps)
}

/// The cells a segment enters, each with its time from the segment's start (`turn` first).
fn legs(
    cfg: &ActorConfig,
    cell_size_m: f64,
    turn: SimTime,
    from: Cell,
    to: Cell,
) -> Vec<(Cell, SimTime)> {
    wsan_plan::theta::crossings(from, to)
        .into_iter()
        .map(|(cell, (n, d))| {
            let f = if n == d { 1.0 } else { n as f64 / d as f64 };
            let t = travel_ns(cfg, cell_size_m, from, to, f).unwrap_or(SimTime::MAX);
            (cell, t.saturating_add(turn))
        })
        .collect()
}

/// A `theta` actor in a changing world enters the next cell of its segment: it learns
/// there, and if what it knows now blocks the rest of its way (or could shorten it), it
/// walks on to the centre of this cell and plans again from there; else on to the next.
fn mid_segment(
    a: &mut ActorState,
    io: &mut ActorIo<'_, '_>,
    goal: Goal,
    target: Cell,
    path: Vec<Cell>,
    next: usize,
) -> Doing {
    let (here, at) = a.legs[a.leg];
    a.pos = here;
    let learned = learn(a, io);
    // The rest of the way: the cells this segment still enters, then the segments after.
    let ahead: Vec<Cell> = a.legs[a.leg + 1..].iter().map(|l| l.0).collect();
    let reason = a.known.as_ref().and_then(|known| {
        let grid = known.plan_grid(here, target);
        if ahead.iter().any(|c| grid.is_blocked(*c))
            || !path[next..]
                .windows(2)
                .all(|w| wsan_plan::theta::line_of_sight(&grid, w[0], w[1]))
        {
            return Some(Reason::Blocked);
        }
        let left = wsan_plan::theta::segment_cost(here, path[next])
            .saturating_add(wsan_plan::path_cost(&path[next..]));
        learned
            .iter()
            .any(|l| {
                !(l.blocked || l.burning)
                    && wsan_plan::theta::segment_cost(here, l.cell)
                        .saturating_add(wsan_plan::theta::segment_cost(l.cell, target))
                        < left
            })
            .then_some(Reason::Shorter)
    });
    let Some(reason) = reason else {
        a.leg += 1;
        let dt = a.legs[a.leg].1.saturating_sub(at);
        io.timer(a, Some(dt));
        return Doing::Moving {
            goal,
            target,
            path,
            next,
        };
    };
    // On to the centre of this cell, as if the segment had been aimed there.
    let from = a.segment_from.unwrap_or(here);
    let to_centre = travel_ns(&a.cfg, io.ctx.cell_size_m, from, here, 1.0)
        .map(|t| t.saturating_add(a.turn_ns).saturating_sub(at));
    a.vector = Some((
        i64::from(here.row) - i64::from(from.row),
        i64::from(here.col) - i64::from(from.col),
    ));
    a.legs.clear();
    a.leg = 0;
    a.then_replan = Some(reason);
    a.pos = from;
    io.timer(a, to_centre);
    Doing::Moving {
        goal,
        target,
        path: vec![from, here],
        next: 1,
    }
}

/// The angle between two directions in units of 45° (0 to 4), from `+ − × ÷` and `√` alone,
/// so the same on every machine (libm's `atan2` need not be).
fn turn_in_eighths(u: (i64, i64), v: (i64, i64)) -> f64 {
    let cross = (u.0 * v.1 - u.1 * v.0).unsigned_abs() as f64;
    let dot = (u.0 * v.0 + u.1 * v.1) as f64;
    angle(cross, dot) / std::f64::consts::FRAC_PI_4
}

/// `atan2(y, x)` for `y ≥ 0`, in radians.
fn angle(y: f64, x: f64) -> f64 {
    use std::f64::consts::{FRAC_PI_2, PI};
    if y == 0.0 {
        return if x < 0.0 { PI } else { 0.0 };
    }
    if x < 0.0 {
        return PI - angle(y, -x);
    }
    if y > x {
        FRAC_PI_2 - atan01(x / y)
    } else {
        atan01(y / x)
    }
}

/// `atan(z)` for `0 ≤ z ≤ 1`: halved twice (`atan z = 2 atan(z / (1 + √(1 + z²)))`) to
/// `z ≤ 0.2`, then its series to 10⁻¹⁷.
fn atan01(z: f64) -> f64 {
    let mut z = z;
    let mut scale = 1.0;
    for _ in 0..2 {
        z /= 1.0 + (1.0 + z * z).sqrt();
        scale *= 2.0;
    }
    let z2 = z * z;
    let mut sum = 0.0;
    for k in (0..14).rev() {
        let term = 1.0 / f64::from(2 * k + 1);
        sum = term - z2 * sum;
    }
    scale * z * sum
}

/// One round's mail to the actor: alarms (first copies), the dispatcher's and the other
/// actors' messages, and its timers.
pub(crate) fn handle(a: &mut ActorState, io: &mut ActorIo<'_, '_>) {
    let policy = io.fleet.policy;
    let mut tick = false;
    let mut breakdown = false;
    let mut deadlines: Vec<u32> = Vec::new();
    let mut handed: Vec<u32> = Vec::new();
    let mut assigned: Vec<u32> = Vec::new();
    let mut taken: Option<u32> = None;
    let mut recall = false;
    for k in 0..io.batch.passed.len() {
        let i = io.batch.passed[k] as usize;
        match io.batch.mail[i].kind {
            MailKind::Alarm(alarm) => {
                if io.seen.insert(alarm) {
                    io.batch.first_copy(i);
                    alarm_heard(a, io, policy, alarm);
                }
            }
            MailKind::Actor {
                what: ActorMail::Tick,
                arg: n,
            } => tick |= n == a.timer,
            MailKind::Actor {
                what: ActorMail::Assign,
                arg: c,
            } => assigned.push(c),
            MailKind::Actor {
                what: ActorMail::Bid,
                arg: b,
            } => {
                let bid = io.fleet.bids[b as usize];
                let auction = a.auctions.entry(bid.cell).or_default();
                // A bid that comes after the auction closed here is too late.
                if !auction.closed {
                    auction.offer(bid.key());
                }
            }
            MailKind::Actor {
                what: ActorMail::Handed,
                arg: c,
            } => handed.push(c),
            MailKind::Actor {
                what: ActorMail::Deadline,
                arg: c,
            } => deadlines.push(c),
            MailKind::Actor {
                what: ActorMail::BreakDown,
                ..
            } => breakdown = true,
            MailKind::Actor {
                what: ActorMail::Taken,
                arg: c,
            } => taken = Some(c),
            MailKind::Actor {
                what: ActorMail::Recall,
                ..
            } => recall = true,
            MailKind::Detected | MailKind::Timer | MailKind::Report { .. } => {}
        }
    }
    if matches!(a.doing, Doing::Broken) {
        return;
    }
    if breakdown {
        break_down(a, io);
        return;
    }
    for c in handed {
        // A fire handed on is auctioned again, from scratch.
        a.auctions.remove(&c);
        open_auction(a, io, c);
    }
    for c in deadlines {
        close_auction(a, io, c);
    }
    if recall {
        go_home(a);
    }
    for c in assigned {
        take_assignment(a, io, policy, c);
    }
    if let Some(c) = taken {
        if matches!(a.doing, Doing::Extinguishing { cell } if io.ctx.layout.sensor_id(cell) == c) {
            // Another actor began first, in the same instant: leave it the cell.
            a.timer = a.timer.wrapping_add(1);
            let cell = io.ctx.layout.cell(c);
            a.pending.retain(|p| *p != cell);
            a.doing = Doing::Idle;
        }
    }
    if tick {
        a.doing = match std::mem::replace(&mut a.doing, Doing::Idle) {
            Doing::Moving {
                goal,
                target,
                path,
                next,
            } if a.leg + 1 < a.legs.len() => mid_segment(a, io, goal, target, path, next),
            Doing::Moving {
                goal,
                target,
                path,
                next,
            } => {
                let to = path[next];
                io.out.push(Output::Event(Event::Move {
                    actor: a.index,
                    from: a.segment_from.take().unwrap_or(a.pos),
                    to,
                }));
                a.legs.clear();
                a.leg = 0;
                a.pos = to;
                let learned = learn(a, io);
                if let Some(reason) = a.then_replan.take() {
                    follow(a, io, goal, target, reason)
                } else if next + 1 < path.len() {
                    if goal == Goal::Home && a.pending.iter().any(|c| io.burning(*c)) {
                        // A new alarm came in on the way home: go there from here.
                        Doing::Idle
                    } else if a.retarget {
                        Doing::Idle
                    } else if let Some(reason) = replan_reason(a, &path, next + 1, target, &learned)
                    {
                        follow(a, io, goal, target, reason)
                    } else {
                        step_towards(a, io, goal, target, path, next + 1)
                    }
                } else {
                    arrive(a, io, goal, target)
                }
            }
            Doing::Extinguishing { cell } => {
                io.out.push(Output::Extinguish {
                    actor: a.index,
                    cell: io.ctx.layout.sensor_id(cell),
                });
                a.pending.retain(|c| *c != cell);
                if let Some(w) = a.water.as_mut() {
                    *w = w.saturating_sub(1);
                }
                Doing::Idle
            }
            Doing::Refilling => {
                a.water = a.cfg.water_cells;
                io.out.push(Output::Event(Event::Refill {
                    actor: a.index,
                    cell: a.pos,
                    done: true,
                }));
                Doing::Idle
            }
            other => other,
        };
    }
    if matches!(a.doing, Doing::Idle) && !a.waiting {
        a.retarget = false;
        a.doing = decide(a, io);
    }
    a.account(io.now);
}

/// The first copy of an alarm.
fn alarm_heard(a: &mut ActorState, io: &mut ActorIo<'_, '_>, policy: DispatchPolicy, alarm: u32) {
    let cell = io.ctx.layout.cell(alarm);
    let accepted =
        policy == DispatchPolicy::NearestStart && io.nearest_actor(cell) == Some(a.index);
    io.out.push(Output::Event(Event::ActorAlarm {
        actor: a.index,
        alarm: cell,
        accepted,
    }));
    match policy {
        DispatchPolicy::NearestStart => {
            if !accepted {
                return;
            }
            io.out.push(Output::Event(Event::Assign {
                actor: a.index,
                cell,
                cost: wsan_plan::astar::octile_cost(a.cfg.start, cell),
                policy,
                reassigned: false,
            }));
            if matches!(a.doing, Doing::Broken) {
                // It broke down before its alarm came: hand it on at once.
                io.out.push(Output::HandBack { cell: alarm });
            } else if !matches!(a.doing, Doing::Failed) && !a.pending.contains(&cell) {
                a.pending.push(cell);
            }
        }
        DispatchPolicy::Nearest | DispatchPolicy::Hungarian | DispatchPolicy::External => {
            if !matches!(a.doing, Doing::Broken) {
                io.out.push(Output::Heard { cell: alarm });
            }
        }
        DispatchPolicy::Auction => open_auction(a, io, alarm),
    }
}

/// Bids for `alarm` and sets the deadline of its auction here.
fn open_auction(a: &mut ActorState, io: &mut ActorIo<'_, '_>, alarm: u32) {
    if matches!(a.doing, Doing::Broken | Doing::Failed) {
        return;
    }
    let cell = io.ctx.layout.cell(alarm);
    let from = a.standing().at;
    let busy = a.is_busy();
    let cost_of = |x: Cell, y: Cell| {
        let grid = a.plan_grid(&io.ctx.grid, x, y);
        io.fleet.cost(&a.cfg, a.planner.as_ref(), &grid, x, y)
    };
    let cost = if a.out_of_water() {
        // Its way to the fire passes its start, where it refills.
        let home = cost_of(from, a.cfg.start);
        let on = cost_of(a.cfg.start, cell);
        home.zip(on).map(|(x, y)| x.saturating_add(y))
    } else {
        cost_of(from, cell)
    };
    let auction = a.auctions.entry(alarm).or_default();
    if auction.open || auction.closed {
        return;
    }
    auction.open = true;
    if let Some(cost) = cost {
        let bid = Bid {
            actor: a.index,
            cell: alarm,
            busy,
            cost,
        };
        auction.offer(bid.key());
        io.out.push(Output::Bid(bid));
    }
    io.out.push(Output::Deadline { cell: alarm });
}

/// Closes the auction for `alarm` here: the fire is this actor's if its bid is the lowest
/// it has (bids that did not come by now are not counted).
fn close_auction(a: &mut ActorState, io: &mut ActorIo<'_, '_>, alarm: u32) {
    let Some(auction) = a.auctions.get_mut(&alarm) else {
        return;
    };
    if auction.closed {
        return;
    }
    auction.closed = true;
    let Some((_, cost, winner)) = auction.best else {
        return;
    };
    if winner != a.index {
        return;
    }
    let cell = io.ctx.layout.cell(alarm);
    io.out.push(Output::Event(Event::Assign {
        actor: a.index,
        cell,
        cost,
        policy: DispatchPolicy::Auction,
        reassigned: false,
    }));
    if io.burning(cell) && !a.pending.contains(&cell) {
        a.pending.push(cell);
    }
}

/// The dispatcher's word: a fire to add (`nearest`, a hand-on under `nearest-start`), the
/// one fire to go to (`hungarian`), or none.
fn take_assignment(a: &mut ActorState, io: &mut ActorIo<'_, '_>, policy: DispatchPolicy, c: u32) {
    a.waiting = false;
    if matches!(a.doing, Doing::Failed) {
        return;
    }
    if c == NO_CELL {
        // Nothing for it: it goes home (or keeps on to the fire it must now give up).
        a.asked = true;
        if policy == DispatchPolicy::Hungarian {
            a.pending.clear();
            if matches!(
                a.doing,
                Doing::Moving {
                    goal: Goal::Fire,
                    ..
                }
            ) {
                a.retarget = true;
            }
        }
        return;
    }
    let cell = io.ctx.layout.cell(c);
    a.asked = false;
    if policy == DispatchPolicy::Hungarian {
        a.pending.clear();
        a.pending.push(cell);
        match &a.doing {
            Doing::Moving {
                goal: Goal::Fire,
                target,
                ..
            } if *target == cell => a.retarget = false,
            Doing::Moving { .. } => a.retarget = true,
            _ => {}
        }
    } else if !a.pending.contains(&cell) {
        a.pending.push(cell);
    }
}

/// The external dispatcher sends it home: it drops its queue, and turns back from a fire
/// it is walking to at its next cell (one it is putting out it finishes).
fn go_home(a: &mut ActorState) {
    a.pending.clear();
    a.asked = true;
    if matches!(
        a.doing,
        Doing::Moving {
            goal: Goal::Fire,
            ..
        }
    ) {
        a.retarget = true;
    }
}

/// The actor stops where it is: its fires go back to the dispatcher.
fn break_down(a: &mut ActorState, io: &mut ActorIo<'_, '_>) {
    let mut cells: Vec<Cell> = Vec::new();
    match &a.doing {
        Doing::Moving {
            goal: Goal::Fire,
            target,
            ..
        } => cells.push(*target),
        Doing::Extinguishing { cell } => cells.push(*cell),
        _ => {}
    }
    for c in &a.pending {
        if !cells.contains(c) {
            cells.push(*c);
        }
    }
    a.timer = a.timer.wrapping_add(1);
    // A segment under way is not finished: it stops where its last move ended.
    if let Some(from) = a.segment_from.take() {
        a.pos = from;
    }
    a.legs.clear();
    a.then_replan = None;
    a.doing = Doing::Broken;
    a.pending.clear();
    a.waiting = false;
    io.out.push(Output::Event(Event::BrokeDown {
        actor: a.index,
        cell: a.pos,
    }));
    for c in cells {
        io.out.push(Output::HandBack {
            cell: io.ctx.layout.sensor_id(c),
        });
    }
    a.account(io.now);
}

fn arrive(a: &mut ActorState, io: &mut ActorIo<'_, '_>, goal: Goal, target: Cell) -> Doing {
    match goal {
        Goal::Fire if io.open_fire(target, a.index) => {
            io.out.push(Output::Claim {
                actor: a.index,
                cell: io.ctx.layout.sensor_id(target),
            });
            let dt = Some(a.cfg.extinguish_ns_per_cell);
            io.timer(a, dt);
            Doing::Extinguishing { cell: target }
        }
        Goal::Fire => {
            a.pending.retain(|c| *c != target);
            Doing::Idle
        }
        Goal::Refill => refill(a, io),
        Goal::Home => {
            a.away = false;
            io.out.push(Output::Event(Event::Returned {
                actor: a.index,
                cell: target,
            }));
            Doing::Idle
        }
    }
}

/// Begins to refill where it stands (its start).
fn refill(a: &mut ActorState, io: &mut ActorIo<'_, '_>) -> Doing {
    io.out.push(Output::Event(Event::Refill {
        actor: a.index,
        cell: a.pos,
        done: false,
    }));
    let dt = Some(a.cfg.refill_ns);
    io.timer(a, dt);
    Doing::Refilling
}

/// The next task of an idle actor: refilling if its water is out, else the nearest fire in
/// its queue that still burns (and nobody else is putting out), else home.
fn decide(a: &mut ActorState, io: &mut ActorIo<'_, '_>) -> Doing {
    let me = a.index;
    if a.known.is_some() {
        learn(a, io);
    }
    a.pending.retain(|c| io.open_fire(*c, me));
    let pos = a.pos;
    let (goal, target) = if a.out_of_water() {
        if pos == a.cfg.start {
            return refill(a, io);
        }
        (Goal::Refill, a.cfg.start)
    } else if let Some(k) = (0..a.pending.len()).min_by_key(|&k| {
        let c = a.pending[k];
        (wsan_plan::astar::octile_cost(pos, c), c.row, c.col)
    }) {
        (Goal::Fire, a.pending.swap_remove(k))
    } else if io.fleet.policy == DispatchPolicy::Hungarian && !a.asked {
        // Free: the dispatcher answers in this instant, with a fire or with nothing.
        a.waiting = true;
        io.out.push(Output::Free);
        return Doing::Idle;
    } else {
        if io.fleet.policy == DispatchPolicy::External && !a.asked {
            // Free, once: the caller may send it to a fire; meanwhile it does what it would.
            a.asked = true;
            io.out.push(Output::Free);
        }
        if !(a.cfg.return_home && a.away && pos != a.cfg.start) {
            if pos == a.cfg.start && a.away {
                a.away = false;
                io.out.push(Output::Event(Event::Returned {
                    actor: a.index,
                    cell: pos,
                }));
            }
            return Doing::Idle;
        }
        (Goal::Home, a.cfg.start)
    };
    follow(a, io, goal, target, Reason::Task)
}

/// Plans from where the actor stands to `target` (for `reason`), says so, and sets off; a
/// plan that does not reach its goal stops the actor where it stands, its fires handed on.
fn follow(
    a: &mut ActorState,
    io: &mut ActorIo<'_, '_>,
    goal: Goal,
    target: Cell,
    reason: Reason,
) -> Doing {
    let pos = a.pos;
    let plan = make_plan(a, io, target, reason);
    let reached = plan.reached;
    tracing::debug!(
        target: "wsan_kernel",
        actor = a.index,
        t_ns = io.now,
        from = %pos,
        to = %target,
        moves = plan.moves(),
        reached,
        reason = reason.name(),
        "actor plans"
    );
    let path = plan.path.clone();
    io.out.push(Output::Plan {
        actor: a.index,
        goal,
        plan: Box::new(plan),
        reason,
    });
    if !reached {
        // Its fires go back to the dispatcher, which gives them to others if it can.
        // (Under `nearest-start` a failed actor keeps its fires, as it always has.)
        if io.fleet.policy != DispatchPolicy::NearestStart {
            for c in std::mem::take(&mut a.pending) {
                io.out.push(Output::HandBack {
                    cell: io.ctx.layout.sensor_id(c),
                });
            }
            if goal == Goal::Fire {
                io.out.push(Output::HandBack {
                    cell: io.ctx.layout.sensor_id(target),
                });
            }
        }
        a.pending.clear();
        a.dstar = None;
        return Doing::Failed;
    }
    a.away = true;
    if path.len() == 1 {
        return arrive(a, io, goal, target);
    }
    step_towards(a, io, goal, target, path, 1)
}

/// The actor's plan from where it stands to `target`: on the scenario's grid, or on what it
/// believes of the map; `dstar-lite` in a changing world repairs the search it keeps for
/// its goal (a new one for a new task).
fn make_plan(a: &mut ActorState, io: &ActorIo<'_, '_>, target: Cell, reason: Reason) -> Plan {
    let pos = a.pos;
    let failed = |a: &ActorState| Plan::unreachable(a.planner.name(), pos, target, 0);
    let Some(known) = &a.known else {
        // Alarms name sensor cells and actors stand on free cells, so an error cannot
        // happen with a valid scenario; treat it as the planner's failure all the same.
        return a
            .planner
            .plan(&io.ctx.grid, pos, target)
            .unwrap_or_else(|_| failed(a));
    };
    if a.cfg.planner != PlannerKind::DstarLite {
        let grid = known.plan_grid(pos, target);
        return a
            .planner
            .plan(&grid, pos, target)
            .unwrap_or_else(|_| failed(a));
    }
    let mut d = match a.dstar.take() {
        Some(d) if reason != Reason::Task && d.goal() == target => d,
        _ => {
            a.dirty.clear();
            a.held_open = [None; 2];
            DStarLite::new(
                &known.plan_grid(pos, target),
                a.cfg.corner_cutting,
                pos,
                target,
            )
        }
    };
    // Bring its map to what the actor believes, the cell it stands in and its goal open.
    let mut touched = std::mem::take(&mut a.dirty);
    touched.extend(a.held_open.iter().flatten());
    touched.extend([pos, target]);
    for c in touched {
        d.set_blocked(c, known.closed(c, pos, target));
    }
    a.held_open = [Some(pos), Some(target)];
    d.move_to(pos);
    let plan = d.make_plan();
    a.dstar = Some(d);
    plan
}

/// What the actor learns where it stands: by sensing (and then says what it learned), or
/// from the world's news. The cells whose passability it now believes changed.
fn learn(a: &mut ActorState, io: &mut ActorIo<'_, '_>) -> Vec<Learned> {
    let Some(known) = a.known.as_mut() else {
        return Vec::new();
    };
    let changed: Vec<Learned> = if known.senses() {
        let sensed = known.sense(io.world, a.pos);
        if !sensed.is_empty() {
            io.out.push(Output::Event(Event::Sensed {
                actor: a.index,
                at: a.pos,
                cells: Box::new(sensed.iter().map(|(l, _)| *l).collect()),
            }));
        }
        sensed
            .into_iter()
            .filter(|(_, v)| *v)
            .map(|(l, _)| l)
            .collect()
    } else {
        known.read_news(io.world)
    };
    if a.dstar.is_some() {
        a.dirty.extend(changed.iter().map(|l| l.cell));
    }
    changed
}

/// Whether the actor, standing in `path[next - 1]` on its way to `target`, makes a new
/// plan, and why: its remaining path is blocked in what it believes now, or a cell it
/// learned is free could make it shorter (never for `paper`, whose rule decides each step
/// afresh: it re-plans when the rule now takes another cell than its plan did).
fn replan_reason(
    a: &ActorState,
    path: &[Cell],
    next: usize,
    target: Cell,
    learned: &[Learned],
) -> Option<Reason> {
    let known = a.known.as_ref()?;
    let pos = a.pos;
    let grid = known.plan_grid(pos, target);
    if a.cfg.planner == PlannerKind::Paper {
        let rule = wsan_plan::paper::step(&grid, pos, target);
        return (rule != Some(path[next])).then(|| {
            if grid.is_blocked(path[next]) || rule.is_none() {
                Reason::Blocked
            } else {
                Reason::Shorter
            }
        });
    }
    let rest = &path[next - 1..];
    let open = if a.cfg.planner == PlannerKind::Theta {
        rest.windows(2)
            .all(|w| wsan_plan::theta::line_of_sight(&grid, w[0], w[1]))
    } else {
        let moves = wsan_plan::AStar {
            corner_cutting: a.cfg.corner_cutting,
        };
        rest.windows(2)
            .all(|w| moves.successors(&grid, w[0]).any(|(n, _)| n == w[1]))
    };
    if !open {
        return Some(Reason::Blocked);
    }
    let left = wsan_plan::path_cost(rest);
    let bound = |x: Cell, y: Cell| {
        if a.cfg.planner == PlannerKind::Theta {
            // Rounded once per segment, as the path's cost is.
            wsan_plan::theta::segment_cost(x, y)
        } else {
            wsan_plan::astar::octile_cost(x, y)
        }
    };
    learned
        .iter()
        .any(|l| {
            !(l.blocked || l.burning)
                && bound(pos, l.cell).saturating_add(bound(l.cell, target)) < left
        })
        .then_some(Reason::Shorter)
}

/// Starts the step from where the actor stands to `path[next]`: turns it, sets the timer
/// for the step's time, and says it is moving.
fn step_towards(
    a: &mut ActorState,
    io: &mut ActorIo<'_, '_>,
    goal: Goal,
    target: Cell,
    path: Vec<Cell>,
    next: usize,
) -> Doing {
    let dt = if a.cfg.planner == PlannerKind::Theta {
        let seg = segment_time(&a.cfg, io.ctx.cell_size_m, a.vector, a.pos, path[next]);
        a.vector = Some(seg.vector);
        a.segment_from = Some(a.pos);
        match (seg.turn_ns, a.known.is_some()) {
            (Some(turn), true) if seg.total.is_some() => {
                // In a changing world it learns in every cell the segment enters: a timer
                // for each entry, the times rounded from the segment's start so they add up.
                a.turn_ns = turn;
                a.legs = legs(&a.cfg, io.ctx.cell_size_m, turn, a.pos, path[next]);
                a.leg = 0;
                a.legs.first().map(|l| l.1)
            }
            _ => seg.total,
        }
    } else {
        let (dt, dir) = step_time(&a.cfg, a.heading, a.pos, path[next]);
        a.heading = Some(dir);
        dt
    };
    io.timer(a, dt);
    Doing::Moving {
        goal,
        target,
        path,
        next,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn turns_are_measured_in_eighths_of_a_turn_exactly_enough() {
        let e = |u, v| turn_in_eighths(u, v);
        assert_eq!(e((0, 1), (0, 5)), 0.0);
        assert!((e((0, 1), (1, 1)) - 1.0).abs() < 1e-15);
        assert!((e((0, 1), (1, 0)) - 2.0).abs() < 1e-15);
        assert!((e((1, 1), (-1, -1)) - 4.0).abs() < 1e-15);
        assert!((e((0, 1), (-3, -3)) - 3.0).abs() < 1e-15);
        // Against the platform's atan2 where it is exact enough: every angle a grid allows.
        for (a, b) in [((1, 2), (2, -1)), ((3, 1), (1, 3)), ((5, -2), (-1, 7))] {
            let want = {
                let (ua, va) = (
                    f64::atan2(a.0 as f64, a.1 as f64),
                    f64::atan2(b.0 as f64, b.1 as f64),
                );
                let mut d = (ua - va).abs();
                if d > std::f64::consts::PI {
                    d = 2.0 * std::f64::consts::PI - d;
                }
                d / std::f64::consts::FRAC_PI_4
            };
            assert!(
                (e(a, b) - want).abs() < 1e-12,
                "{a:?} {b:?}: {} vs {want}",
                e(a, b)
            );
        }
    }

    #[test]
    fn a_segment_takes_its_length_over_the_speed_and_its_turn_pro_rata() {
        let scn = wsan_model::Scenario::from_toml_str(
            "[grid]\nrows = 9\ncols = 9\ncell_size_m = 10.0\n[[actors]]\nspeed_mps = 2.0\nplanner = \"theta\"\nrotation_s_per_45deg = 4.0\n",
            "t.toml",
        )
        .expect("valid");
        let cfg = &scn.actors[0];
        // 3-4-5: 50 m at 2 m/s, no turn from rest.
        let s = segment_time(cfg, 10.0, None, Cell::new(1, 1), Cell::new(4, 5));
        assert_eq!(s.total, Some(25_000_000_000));
        // After a segment along the row, a right angle: two eighths, 8 s.
        let s = segment_time(cfg, 10.0, Some((0, 1)), Cell::new(1, 1), Cell::new(3, 1));
        assert_eq!(s.turn_ns, Some(8_000_000_000));
        assert_eq!(s.total, Some(18_000_000_000));
        // The cells it enters add up to the segment's time.
        let l = legs(cfg, 10.0, 8_000_000_000, Cell::new(1, 1), Cell::new(3, 1));
        assert_eq!(l.last().map(|x| x.1), s.total);
        assert!(l.windows(2).all(|w| w[0].1 <= w[1].1));
    }
}
