//! What the kernel keeps of the events it reports, and the way world events report theirs:
//! every event goes to the observer through [`Stamped`], which notes the time of the last
//! one and, for a run with actors, which fires the fleet heard of (and when), which it gave
//! to an actor and which cells caught fire — what the end of a run and the external
//! dispatcher read.

use std::collections::BTreeMap;

use wsan_event::event::{Deliveries, Event, Layout, Observer, RoundDeliveries};
use wsan_event::mail::{Mail, MailKind, NodeId};
use wsan_model::{Cell, SimTime};
use wsan_world::{Effects, Happened, WorldEvent};

use crate::queue::EventQueue;

/// A bit per cell.
#[derive(Clone, Debug, Default)]
pub(crate) struct Bits(Vec<u64>);

impl Bits {
    /// `n` cells, none set (an empty set, taking no room, when `n` is 0).
    pub fn new(n: usize) -> Self {
        Bits(vec![0; n.div_ceil(64)])
    }

    pub fn set(&mut self, i: usize) {
        if let Some(w) = self.0.get_mut(i / 64) {
            *w |= 1 << (i % 64);
        }
    }

    pub fn has(&self, i: usize) -> bool {
        self.0.get(i / 64).is_some_and(|w| w >> (i % 64) & 1 == 1)
    }

    /// How many cells are set in `self` and not in `other`.
    pub fn count_without(&self, other: &Bits) -> u64 {
        self.0
            .iter()
            .zip(&other.0)
            .map(|(a, b)| u64::from((a & !b).count_ones()))
            .sum()
    }
}

/// What the kernel keeps of the events it has reported.
#[derive(Debug, Default)]
pub(crate) struct Tally {
    /// The time of the last event (an energy frame does not count).
    pub last: SimTime,
    /// An actor heard the cell's alarm.
    pub heard: Bits,
    /// When the fleet first heard each alarm, by row-major cell.
    pub heard_at: BTreeMap<u32, SimTime>,
    /// Some actor was given the cell's fire.
    pub given: Bits,
    /// The cell caught fire.
    pub ignited: Bits,
    pub cols: u32,
}

impl Tally {
    /// The tally of a run of `layout`: the fleet's tables only when it has actors.
    pub fn new(layout: &Layout) -> Self {
        let cells = if layout.actors > 0 {
            (layout.rows * layout.cols) as usize
        } else {
            0
        };
        Tally {
            last: 0,
            heard: Bits::new(cells),
            heard_at: BTreeMap::new(),
            given: Bits::new(cells),
            ignited: Bits::new(cells),
            cols: layout.cols,
        }
    }

    fn index(&self, c: Cell) -> usize {
        ((c.row - 1) * self.cols + (c.col - 1)) as usize
    }
}

/// Passes every event on to the observer and notes it in the tally.
pub(crate) struct Stamped<'o> {
    pub inner: &'o mut dyn Observer,
    pub tally: &'o mut Tally,
}

impl Observer for Stamped<'_> {
    fn start(&mut self, layout: &Layout, fuel: &[bool]) {
        self.inner.start(layout, fuel);
    }
    fn energy_frames(&self) -> Option<SimTime> {
        self.inner.energy_frames()
    }
    fn event(&mut self, t: SimTime, ev: &Event<'_>) {
        let tally = &mut *self.tally;
        match ev {
            Event::EnergyFrame { .. } => {}
            Event::ActorAlarm { alarm, .. } => {
                let i = tally.index(*alarm);
                if !tally.heard.has(i) && !tally.heard.0.is_empty() {
                    tally.heard.set(i);
                    tally.heard_at.insert(i as u32, t);
                }
                tally.last = t;
            }
            Event::Assign { cell, .. } => {
                let i = tally.index(*cell);
                tally.given.set(i);
                tally.last = t;
            }
            Event::Ignition { cell } => {
                let i = tally.index(*cell);
                tally.ignited.set(i);
                tally.last = t;
            }
            _ => tally.last = t,
        }
        self.inner.event(t, ev);
    }
    fn deliveries(&mut self, t: SimTime, d: &Deliveries<'_>) {
        self.inner.deliveries(t, d);
    }
    /// The kernel hands every round over whole before its receivers, so an alarm copy's
    /// time is noted here, once a round.
    fn round_deliveries(&mut self, t: SimTime, r: &RoundDeliveries<'_>) {
        if r.any_alarm() {
            self.tally.last = t;
        }
        self.inner.round_deliveries(t, r);
    }
    fn receivers_from(&self) -> NodeId {
        self.inner.receivers_from()
    }
}

/// The world's consequences: events it schedules go in the queue, what happens goes to the
/// observer, detections become mail for the sensor.
pub(crate) struct Fx<'k, 'o> {
    pub queue: &'k mut EventQueue<WorldEvent, Mail>,
    pub obs: &'k mut Stamped<'o>,
    pub layout: Layout,
    pub now: SimTime,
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
            Happened::SensorDied {
                sensor,
                cell,
                cause,
            } => Event::SensorDied {
                cell: self.layout.cell(cell),
                sensor: self.layout.placed.map(|_| sensor),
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

    fn detected(&mut self, at: SimTime, sensor: u32, cell: u32) {
        self.queue.push_mail(
            at,
            Mail {
                dst: sensor,
                from: sensor,
                kind: MailKind::Detected(cell),
            },
        );
    }
}
