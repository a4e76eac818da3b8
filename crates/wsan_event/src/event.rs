//! What happens in a run, reported event by event to an [`Observer`].
//!
//! Order: events reach the observer in non-decreasing time. Within one instant the order is
//! the kernel's documented rule (see the crate docs): world events in the order they were
//! scheduled, then, node by node in id order, the deliveries to that node (sorted by sender)
//! followed by what the node did.

use wsan_model::{Cell, DispatchPolicy, SimTime, StopWhen};
use wsan_plan::Plan;
pub use wsan_world::Cause;

use crate::account::EnergySummary;

pub use crate::mail::NodeId;
use crate::mail::{Mail, MailKind};

/// Which of the four corner nodes: 0 top-left `(0,0)`, 1 top-right, 2 bottom-left, 3 bottom-right.
pub type Corner = u8;

/// What a plan was for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Goal {
    /// Toward an alarmed cell.
    Fire,
    /// Back to the actor's start.
    Home,
    /// To the actor's start, to refill its water.
    Refill,
}

impl Goal {
    /// `fire` or `home`, as traces and summaries write it.
    pub fn name(self) -> &'static str {
        match self {
            Goal::Fire => "fire",
            Goal::Home => "home",
            Goal::Refill => "refill",
        }
    }
}

/// Why a fire the fleet heard of was never given to an actor.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Unserved {
    /// Every actor had broken down.
    NoWorkingActor,
    /// No working actor can reach it from where it stands, on the map it knows.
    Unreachable,
    /// It burned out by itself before any actor was given it.
    BurnedOut,
    /// It still burned, within reach, when the run ended (other work came first).
    Pending,
}

impl Unserved {
    /// `no-working-actor`, `unreachable`, `burned-out` or `pending`, as traces and summaries
    /// write it.
    pub fn name(self) -> &'static str {
        match self {
            Unserved::NoWorkingActor => "no-working-actor",
            Unserved::Unreachable => "unreachable",
            Unserved::BurnedOut => "burned-out",
            Unserved::Pending => "pending",
        }
    }

    /// The reason a name gives, as [`Unserved::name`] writes it.
    pub fn from_name(s: &str) -> Option<Unserved> {
        [
            Unserved::NoWorkingActor,
            Unserved::Unreachable,
            Unserved::BurnedOut,
            Unserved::Pending,
        ]
        .into_iter()
        .find(|u| u.name() == s)
    }
}

/// How the fleet ended a run.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct FleetEnd {
    /// Each actor's time busy (seeing to a fire, putting it out, refilling).
    pub busy_ns: Vec<SimTime>,
    /// The fires the fleet heard of that no actor was ever given, in cell order, and why.
    pub unserved: Vec<(Cell, Unserved)>,
    /// Cells that caught fire whose alarm no actor heard (the alarm policy kept it quiet,
    /// or it never reached an actor); 0 in a run without actors.
    pub unheard: u64,
}

/// Why an actor made a plan.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Reason {
    /// It took a task: a fire, the way home, the way to refill.
    Task,
    /// What it knows now blocks the rest of its path (for `paper`: the cell its rule
    /// chose before is blocked now).
    Blocked,
    /// A cell it knows of became free, and could shorten its path (for `paper`: its rule now
    /// takes a cell other than the one it chose before).
    Shorter,
}

impl Reason {
    /// `task`, `blocked` or `shorter`, as traces and summaries write it.
    pub fn name(self) -> &'static str {
        match self {
            Reason::Task => "task",
            Reason::Blocked => "blocked",
            Reason::Shorter => "shorter",
        }
    }

    /// The reason a name gives.
    pub fn from_name(s: &str) -> Option<Reason> {
        match s {
            "task" => Some(Reason::Task),
            "blocked" => Some(Reason::Blocked),
            "shorter" => Some(Reason::Shorter),
            _ => None,
        }
    }
}

/// A cell an actor learned by sensing: its state as the actor now believes it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SensedCell {
    /// The cell.
    pub cell: Cell,
    /// Whether it is an obstacle.
    pub blocked: bool,
    /// Whether it burns (told only to actors that avoid burning cells; else false).
    pub burning: bool,
}

/// One thing that happened.
#[derive(Clone, Debug, PartialEq)]
pub enum Event<'a> {
    /// A cell caught fire.
    Ignition {
        /// The cell.
        cell: Cell,
    },
    /// A cell burned out by itself.
    BurnOut {
        /// The cell.
        cell: Cell,
    },
    /// A sensor died: its burning cell, or its battery.
    SensorDied {
        /// Its cell (where it stands).
        cell: Cell,
        /// The sensor, by index, when sensors stand anywhere (`None`: the cell's own).
        sensor: Option<u32>,
        /// Why.
        cause: Cause,
    },
    /// A battery-powered corner node's battery ran out.
    CornerDied {
        /// Which corner.
        corner: Corner,
    },
    /// Every sensor's remaining battery, as a fraction of its own at the start in 255ths
    /// (row-major, or in deployment order where sensors stand anywhere), at a view frame's
    /// instant. Sent only to observers that ask for frames
    /// ([`Observer::energy_frames`]); it does not count as an event of the run (the run's end
    /// is its last other event).
    EnergyFrame {
        /// One level per sensor, 0 (empty) to 255 (full).
        levels: &'a [u8],
    },
    /// A sensor detected fire in a cell within its sensing range.
    Detection {
        /// The burning cell (the alarm's, if it raised one).
        cell: Cell,
        /// The sensor (its index), when it is not the cell's own: its range reaches past
        /// its cell.
        sensor: Option<u32>,
        /// Whether the detection raised a new alarm (the alarm policy decides).
        raised: bool,
    },
    /// A node transmitted an alarm: a sensor's broadcast, or a corner's forward to one actor.
    Transmit {
        /// The sender.
        from: NodeId,
        /// The actor, for a corner's long link; `None` for a broadcast.
        to: Option<NodeId>,
        /// The cell the alarm reports.
        alarm: Cell,
    },
    /// A copy of an alarm arrived at a node.
    Delivery {
        /// Sender.
        from: NodeId,
        /// Receiver.
        to: NodeId,
        /// The cell the alarm reports.
        alarm: Cell,
        /// Whether the receiver had seen this alarm already.
        duplicate: bool,
    },
    /// A copy of an alarm was lost on its link.
    Loss {
        /// Sender.
        from: NodeId,
        /// Intended receiver.
        to: NodeId,
        /// The cell the alarm reports.
        alarm: Cell,
    },
    /// A corner node forwarded the first copy of an alarm to the actors.
    CornerForward {
        /// Which corner.
        corner: Corner,
        /// The cell the alarm reports.
        alarm: Cell,
    },
    /// An actor got the first copy of an alarm.
    ActorAlarm {
        /// Actor index.
        actor: u32,
        /// The cell the alarm reports.
        alarm: Cell,
        /// Whether the actor took it (alarms go to the actor whose start is nearest).
        accepted: bool,
    },
    /// An actor planned a path.
    Plan {
        /// Actor index.
        actor: u32,
        /// What for.
        goal: Goal,
        /// The plan.
        plan: &'a Plan,
        /// Why it was made.
        reason: Reason,
    },
    /// A cell of the grid became blocked or free for the actors (`[[grid.changes]]`).
    WorldChange {
        /// The cell.
        cell: Cell,
        /// Whether it is blocked now.
        blocked: bool,
    },
    /// A `sensed` actor learned cells it did not know as they are.
    Sensed {
        /// Actor index.
        actor: u32,
        /// The cell it stood in.
        at: Cell,
        /// What it learned, row-major. (Boxed: the event stays four words.)
        cells: Box<Vec<SensedCell>>,
    },
    /// An actor moved one cell.
    Move {
        /// Actor index.
        actor: u32,
        /// From.
        from: Cell,
        /// To.
        to: Cell,
    },
    /// An actor began extinguishing the cell it stands on.
    ExtinguishStart {
        /// Actor index.
        actor: u32,
        /// The cell.
        cell: Cell,
    },
    /// An actor put out a cell.
    Extinguished {
        /// Actor index.
        actor: u32,
        /// The cell.
        cell: Cell,
    },
    /// A fire was given to an actor: by `nearest-start` when the actor took its alarm, by
    /// the dispatcher, or by an auction the actor won.
    Assign {
        /// Actor index.
        actor: u32,
        /// The fire's cell.
        cell: Cell,
        /// What the policy compared: the octile distance from the actor's start
        /// (`nearest-start`), else the planned path cost; fixed point, 10⁹ per cell.
        cost: u64,
        /// The policy.
        policy: DispatchPolicy,
        /// Whether the fire was another actor's before (handed on, or taken from it).
        reassigned: bool,
    },
    /// An auction bid over the actors' link, to one other actor.
    Bid {
        /// The bidder.
        from: u32,
        /// The receiver.
        to: u32,
        /// The fire's cell.
        cell: Cell,
        /// The bidder's planned path cost, fixed point.
        cost: u64,
        /// Whether the bidder had a fire already.
        busy: bool,
        /// Whether the link lost it.
        lost: bool,
    },
    /// An actor began to refill at its start (`done` false), or finished (`done` true).
    Refill {
        /// Actor index.
        actor: u32,
        /// Its start.
        cell: Cell,
        /// Whether it finished.
        done: bool,
    },
    /// An actor broke down where it stood.
    BrokeDown {
        /// Actor index.
        actor: u32,
        /// The cell it stopped in.
        cell: Cell,
    },
    /// An actor is back at its start with nothing left to do.
    Returned {
        /// Actor index.
        actor: u32,
        /// Its start cell.
        cell: Cell,
    },
    /// The run ended.
    Finished {
        /// Corners whose every sensor in range died: nothing can reach them any more.
        /// (Boxed, one word: the event stays as small as the hot ones.)
        isolated_corners: Box<Vec<Corner>>,
        /// Whether `until_s` cut the run short with events still scheduled.
        cut_short: bool,
        /// The `run.stop_when` state that ended the run, if one did.
        stopped_by: Option<StopWhen>,
        /// The energy account, when an energy model or status reports are on.
        energy: Option<Box<EnergySummary>>,
        /// How the fleet ended (boxed, one word: the event stays as small as the hot ones).
        fleet: Box<FleetEnd>,
    },
}

impl Event<'_> {
    /// A short stable name of the event's kind.
    pub fn kind(&self) -> &'static str {
        match self {
            Event::Ignition { .. } => "ignition",
            Event::BurnOut { .. } => "burn-out",
            Event::SensorDied { .. } => "sensor-died",
            Event::CornerDied { .. } => "corner-died",
            Event::EnergyFrame { .. } => "energy-frame",
            Event::Detection { .. } => "detection",
            Event::Transmit { .. } => "transmit",
            Event::Delivery { .. } => "delivery",
            Event::Loss { .. } => "loss",
            Event::CornerForward { .. } => "corner-forward",
            Event::ActorAlarm { .. } => "actor-alarm",
            Event::Plan { .. } => "plan",
            Event::WorldChange { .. } => "world-change",
            Event::Sensed { .. } => "sensed",
            Event::Move { .. } => "move",
            Event::ExtinguishStart { .. } => "extinguish-start",
            Event::Extinguished { .. } => "extinguished",
            Event::Assign { .. } => "assign",
            Event::Bid { .. } => "bid",
            Event::Refill { .. } => "refill",
            Event::BrokeDown { .. } => "broke-down",
            Event::Returned { .. } => "returned",
            Event::Finished { .. } => "finished",
        }
    }
}

/// Receives every event of a run, in order.
pub trait Observer {
    /// Called once before the first event, with the run's layout and which cells hold fuel
    /// (row-major; obstacles never do).
    fn start(&mut self, _layout: &Layout, _fuel: &[bool]) {}
    /// The interval at which this observer wants [`Event::EnergyFrame`]s when an energy
    /// model is on (`None`, the default: none; building one costs a pass over the sensors).
    fn energy_frames(&self) -> Option<SimTime> {
        None
    }
    /// One event at virtual time `t`.
    fn event(&mut self, t: SimTime, ev: &Event<'_>);
    /// The alarm copies delivered to one node at `t`, in order: one [`Event::Delivery`] each,
    /// which is what the default hands to [`Observer::event`]. An observer that only counts
    /// most of them can take them in one go.
    fn deliveries(&mut self, t: SimTime, d: &Deliveries<'_>) {
        for ev in d.events() {
            self.event(t, &ev);
        }
    }
    /// Every copy delivered in one round at `t`, to every receiver, handed over once before
    /// they go out receiver by receiver to [`Observer::deliveries`] (which still sees them
    /// all). An observer that only totals them can total them here, in one pass over the
    /// round instead of one a receiver; one that wraps others passes it on. By default,
    /// nothing.
    fn round_deliveries(&mut self, _t: SimTime, _r: &RoundDeliveries<'_>) {}
    /// The lowest node whose copies this observer wants receiver by receiver
    /// ([`Observer::deliveries`]), asked after each [`Observer::round_deliveries`]: no lower
    /// node's are handed over. By default 0: every node's.
    fn receivers_from(&self) -> NodeId {
        0
    }
}

/// An observer borrowed is an observer: a run can report to one its caller keeps.
impl<T: Observer + ?Sized> Observer for &mut T {
    fn start(&mut self, layout: &Layout, fuel: &[bool]) {
        (**self).start(layout, fuel);
    }
    fn energy_frames(&self) -> Option<SimTime> {
        (**self).energy_frames()
    }
    fn event(&mut self, t: SimTime, ev: &Event<'_>) {
        (**self).event(t, ev);
    }
    fn deliveries(&mut self, t: SimTime, d: &Deliveries<'_>) {
        (**self).deliveries(t, d);
    }
    fn round_deliveries(&mut self, t: SimTime, r: &RoundDeliveries<'_>) {
        (**self).round_deliveries(t, r);
    }
    fn receivers_from(&self) -> NodeId {
        (**self).receivers_from()
    }
}

/// The alarm copies one node got in one round, in sender order, and which were first copies.
#[derive(Clone, Copy, Debug)]
pub struct Deliveries<'a> {
    layout: &'a Layout,
    to: NodeId,
    mail: &'a [Mail],
    first: &'a [bool],
}

impl<'a> Deliveries<'a> {
    /// The copies among `mail` (all to `to`), with `first` telling first copies.
    pub fn new(layout: &'a Layout, to: NodeId, mail: &'a [Mail], first: &'a [bool]) -> Self {
        debug_assert_eq!(mail.len(), first.len());
        Deliveries {
            layout,
            to,
            mail,
            first,
        }
    }

    /// The receiver.
    pub fn to(&self) -> NodeId {
        self.to
    }

    /// Whether any alarm copy is among them (not just the node's own timers and detections).
    pub fn any_alarm(&self) -> bool {
        any_alarm(self.mail)
    }

    /// How many copies were delivered, and how many of them were duplicates.
    pub fn counts(&self) -> (u64, u64) {
        alarm_counts(self.mail, self.first)
    }

    /// The deliveries as events, in order.
    pub fn events(&self) -> impl Iterator<Item = Event<'static>> + '_ {
        // A node's copies mostly carry one alarm: name its cell once.
        let mut named: Option<(u32, Cell)> = None;
        self.mail
            .iter()
            .zip(self.first)
            .filter_map(move |(m, first)| match m.kind {
                MailKind::Alarm(alarm) => {
                    let cell = match named {
                        Some((id, c)) if id == alarm => c,
                        _ => {
                            let c = self.layout.cell(alarm);
                            named = Some((alarm, c));
                            c
                        }
                    };
                    Some(Event::Delivery {
                        from: m.from,
                        to: m.dst,
                        alarm: cell,
                        duplicate: !*first,
                    })
                }
                _ => None,
            })
    }
}

/// Whether any of `mail` is an alarm copy.
fn any_alarm(mail: &[Mail]) -> bool {
    mail.iter().any(|m| matches!(m.kind, MailKind::Alarm(_)))
}

/// How many of `mail` are alarm copies, and how many of those were duplicates (not marked
/// in `first`): each counted by whether it is one, with no branch to guess.
fn alarm_counts(mail: &[Mail], first: &[bool]) -> (u64, u64) {
    let (mut n, mut dup) = (0, 0);
    for (m, f) in mail.iter().zip(first) {
        let alarm = u64::from(matches!(m.kind, MailKind::Alarm(_)));
        n += alarm;
        dup += alarm & u64::from(!*f);
    }
    (n, dup)
}

/// Every copy one round delivered, to every receiver: sorted by receiver, then sender, with
/// which were first copies.
#[derive(Clone, Copy, Debug)]
pub struct RoundDeliveries<'a> {
    mail: &'a [Mail],
    first: &'a [bool],
}

impl<'a> RoundDeliveries<'a> {
    /// The round's copies `mail`, with `first` telling first copies.
    pub fn new(mail: &'a [Mail], first: &'a [bool]) -> Self {
        debug_assert_eq!(mail.len(), first.len());
        RoundDeliveries { mail, first }
    }

    /// How many alarm copies were delivered, and how many of them were duplicates.
    pub fn counts(&self) -> (u64, u64) {
        alarm_counts(self.mail, self.first)
    }

    /// Whether any alarm copy is among them.
    pub fn any_alarm(&self) -> bool {
        any_alarm(self.mail)
    }
}

/// How node ids map to cells, corners and actors.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layout {
    /// Grid rows.
    pub rows: u32,
    /// Grid columns.
    pub cols: u32,
    /// Number of actors.
    pub actors: u32,
    /// How many sensors stand anywhere (`sensors.deployment` other than `grid-centre`);
    /// `None`: one at every cell centre, sensor `i` cell `i`'s (row-major).
    pub placed: Option<u32>,
}

/// The sensor a death or detection names, by index: its `sensor` where sensors stand
/// anywhere, else the sensor of `cell` on a grid of `cols` columns.
pub fn sensor_named(cols: u32, cell: Cell, sensor: Option<u32>) -> usize {
    sensor.map_or_else(
        || ((cell.row - 1) * cols + (cell.col - 1)) as usize,
        |s| s as usize,
    )
}

/// What a node id names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Node {
    /// The sensor of a cell.
    Sensor(Cell),
    /// A sensor that stands anywhere, by index.
    Placed(u32),
    /// A corner node.
    Corner(Corner),
    /// An actor.
    Actor(u32),
}

impl Layout {
    /// Number of sensors (the cells', unless they stand anywhere).
    #[inline]
    pub fn sensors(&self) -> u32 {
        self.placed.unwrap_or(self.rows * self.cols)
    }

    /// The id of corner `k`.
    pub fn corner_id(&self, k: Corner) -> NodeId {
        self.sensors() + NodeId::from(k)
    }

    /// The id of actor `i`.
    pub fn actor_id(&self, i: u32) -> NodeId {
        self.sensors() + 4 + i
    }

    /// The row-major index of a cell (the id of its sensor, where sensors are the cells').
    pub fn sensor_id(&self, c: Cell) -> NodeId {
        (c.row - 1) * self.cols + (c.col - 1)
    }

    /// The cell of a row-major index (of sensor `i`, where sensors are the cells').
    pub fn cell(&self, i: u32) -> Cell {
        Cell::new(i / self.cols + 1, i % self.cols + 1)
    }

    /// What an id names, if anything.
    pub fn node(&self, id: NodeId) -> Option<Node> {
        Some(match self.kind(id)? {
            Kind::Sensor(i) if self.placed.is_some() => Node::Placed(i),
            Kind::Sensor(i) => Node::Sensor(self.cell(i)),
            Kind::Corner(k) => Node::Corner(k),
            Kind::Actor(a) => Node::Actor(a),
        })
    }

    /// What an id names, by index (the one place ids are decoded).
    #[inline]
    pub fn kind(&self, id: NodeId) -> Option<Kind> {
        let n = self.sensors();
        if id < n {
            Some(Kind::Sensor(id))
        } else if id < n + 4 {
            Some(Kind::Corner((id - n) as Corner))
        } else if id < n + 4 + self.actors {
            Some(Kind::Actor(id - n - 4))
        } else {
            None
        }
    }
}

/// What a node id names, by index: [`Node`] without the cell's coordinates.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// The sensor of row-major cell index `i`.
    Sensor(u32),
    /// A corner node.
    Corner(Corner),
    /// Actor `a`.
    Actor(u32),
}

/// An observer that ignores everything.
#[derive(Clone, Copy, Debug, Default)]
pub struct NullObserver;

impl Observer for NullObserver {
    fn event(&mut self, _t: SimTime, _ev: &Event<'_>) {}
}

/// Fans events out to two observers.
pub struct Tee<'a, A: Observer + ?Sized, B: Observer + ?Sized>(pub &'a mut A, pub &'a mut B);

impl<A: Observer + ?Sized, B: Observer + ?Sized> Observer for Tee<'_, A, B> {
    fn start(&mut self, layout: &Layout, fuel: &[bool]) {
        self.0.start(layout, fuel);
        self.1.start(layout, fuel);
    }
    fn energy_frames(&self) -> Option<SimTime> {
        match (self.0.energy_frames(), self.1.energy_frames()) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    }
    fn event(&mut self, t: SimTime, ev: &Event<'_>) {
        self.0.event(t, ev);
        self.1.event(t, ev);
    }
    fn deliveries(&mut self, t: SimTime, d: &Deliveries<'_>) {
        self.0.deliveries(t, d);
        self.1.deliveries(t, d);
    }
    fn round_deliveries(&mut self, t: SimTime, r: &RoundDeliveries<'_>) {
        self.0.round_deliveries(t, r);
        self.1.round_deliveries(t, r);
    }
    fn receivers_from(&self) -> NodeId {
        self.0.receivers_from().min(self.1.receivers_from())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every output of a round carries an event-sized payload through the hot loops: a
    /// rare event (the run's end) must not make every one of them bigger.
    #[test]
    fn an_event_stays_four_words() {
        assert!(
            std::mem::size_of::<Event<'static>>() <= 32,
            "{}",
            std::mem::size_of::<Event<'static>>()
        );
    }
}
