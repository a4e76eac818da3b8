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

use wsan_model::time::after;
use wsan_model::{ActorConfig, Cell, DispatchPolicy, SimTime};
use wsan_plan::dstar::DStarLite;
use wsan_plan::{planner, Direction, Planner};
use wsan_world::World;

use super::known::Known;
use super::{Out, Output, RunCtx};
use crate::fleet::Fleet;
use crate::inbox::{Batch, Seen};
use wsan_event::event::{Goal, Reason};
use wsan_event::mail::{ActorMail, MailKind};

mod dispatch;
mod route;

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

/// One actor's state: what every actor has, then what belongs to its dispatch policy and
/// to its planner.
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
    /// Since when it has been busy, if it is.
    busy_since: Option<SimTime>,
    /// Time busy before `busy_since`.
    busy_ns: SimTime,
    /// What it believes of the map, in a run where the map can change (else it plans on
    /// the scenario's grid).
    known: Option<Known>,
    dispatch: Dispatched,
    repair: Repair,
    walk: Walk,
}

/// What an actor holds of its dispatch policy.
#[derive(Debug, Default)]
struct Dispatched {
    /// Its fire changed while it was stepping (central dispatch): decide again on arrival.
    retarget: bool,
    /// `hungarian`: it said it was free and waits for the dispatcher's answer.
    waiting: bool,
    /// `hungarian`, `external`: the dispatcher knows it is free (it said so, and had no
    /// fire since).
    asked: bool,
    /// `auction`: the auctions it takes part in, by alarm.
    auctions: BTreeMap<u32, Auction>,
}

/// `dstar-lite` in a changing world: its search for the current goal, repaired as it
/// learns.
#[derive(Default)]
struct Repair {
    search: Option<DStarLite>,
    /// Cells whose belief changed since its search last saw the map, and the two cells the
    /// search last held open (where it stood, its goal).
    dirty: Vec<Cell>,
    held_open: [Option<Cell>; 2],
}

/// `theta`'s walk along straight segments.
#[derive(Debug, Default)]
struct Walk {
    /// The direction of its last segment, for the turn to the next.
    vector: Option<(i64, i64)>,
    /// In a changing world: the cells its segment under way enters, each with the time
    /// from the segment's start when it does (the last is the segment's end), and how many
    /// it has entered; where the segment began; the segment's turning time.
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
            dispatch: Dispatched::default(),
            repair: Repair::default(),
            walk: Walk::default(),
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
                if *goal == Goal::Fire && !self.dispatch.retarget {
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
            waiting: self.dispatch.waiting,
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

/// The mail of one round, read; what the actor does with it comes after.
#[derive(Default)]
struct Mail {
    /// Its latest timer rang.
    tick: bool,
    breakdown: bool,
    recall: bool,
    /// Auctions whose deadline came, by alarm.
    deadlines: Vec<u32>,
    /// Fires handed on to be auctioned again.
    handed: Vec<u32>,
    /// The dispatcher's assignments.
    assigned: Vec<u32>,
    /// A fire another actor began to put out in this instant.
    taken: Option<u32>,
}

/// One round's mail to the actor: alarms (first copies), the dispatcher's and the other
/// actors' messages, and its timers.
pub(crate) fn handle(a: &mut ActorState, io: &mut ActorIo<'_, '_>) {
    let policy = io.fleet.policy;
    let mail = read_mail(a, io, policy);
    if matches!(a.doing, Doing::Broken) {
        return;
    }
    if mail.breakdown {
        dispatch::break_down(a, io);
        return;
    }
    for c in mail.handed {
        // A fire handed on is auctioned again, from scratch.
        a.dispatch.auctions.remove(&c);
        dispatch::open_auction(a, io, c);
    }
    for c in mail.deadlines {
        dispatch::close_auction(a, io, c);
    }
    if mail.recall {
        dispatch::go_home(a);
    }
    for c in mail.assigned {
        dispatch::take_assignment(a, io, policy, c);
    }
    if let Some(c) = mail.taken {
        dispatch::leave_taken(a, io, c);
    }
    if mail.tick {
        let doing = std::mem::replace(&mut a.doing, Doing::Idle);
        a.doing = route::on_timer(a, io, doing);
    }
    if matches!(a.doing, Doing::Idle) && !a.dispatch.waiting {
        a.dispatch.retarget = false;
        a.doing = route::decide(a, io);
    }
    a.account(io.now);
}

/// Reads the round's mail: an alarm heard first is taken in at once and a bid joins its
/// auction; the rest is noted for [`handle`], which acts on it in a fixed order.
fn read_mail(a: &mut ActorState, io: &mut ActorIo<'_, '_>, policy: DispatchPolicy) -> Mail {
    let mut mail = Mail::default();
    for k in 0..io.batch.passed.len() {
        let i = io.batch.passed[k] as usize;
        let (what, arg) = match io.batch.mail[i].kind {
            MailKind::Alarm(alarm) => {
                if io.seen.insert(alarm) {
                    io.batch.first_copy(i);
                    dispatch::alarm_heard(a, io, policy, alarm);
                }
                continue;
            }
            MailKind::Actor { what, arg } => (what, arg),
            MailKind::Detected(_) | MailKind::Timer | MailKind::Report { .. } => continue,
        };
        match what {
            ActorMail::Tick => mail.tick |= arg == a.timer,
            ActorMail::Assign => mail.assigned.push(arg),
            ActorMail::Bid => {
                let bid = io.fleet.bids[arg as usize];
                let auction = a.dispatch.auctions.entry(bid.cell).or_default();
                // A bid that comes after the auction closed here is too late.
                if !auction.closed {
                    auction.offer(bid.key());
                }
            }
            ActorMail::Handed => mail.handed.push(arg),
            ActorMail::Deadline => mail.deadlines.push(arg),
            ActorMail::BreakDown => mail.breakdown = true,
            ActorMail::Taken => mail.taken = Some(arg),
            ActorMail::Recall => mail.recall = true,
        }
    }
    mail
}
