//! The node side of the kernel: per-node inbox slots with a waker, the mail of the current
//! round, and the context a node task uses to read its mail and act.
//!
//! A node task is an ordinary async loop: `let batch = ctx.recv().await; for i in batch { … }`.
//! `recv` is ready once per round in which the kernel delivered mail to the node; when the
//! node comes back to `recv` having handled it, the node is idle, and when every woken node
//! is idle the kernel continues. Nothing here reads tokio time or the wall clock.
//!
//! The inbox deduplicates: it keeps the alarms its node has seen (the node records each first
//! copy with [`NodeCtx::see`]), and a copy of an alarm the node had already seen before the
//! round is counted and traced as a duplicate but never wakes the node — handing it over
//! would change nothing, since a node ignores such copies. Copies of an alarm new to the node
//! are all handed over, in sender order, and the node keeps the first.

use std::cell::{Cell as StdCell, RefCell};
use std::future::Future;
use std::ops::Range;
use std::pin::Pin;
use std::rc::Rc;
use std::task::{Context, Poll, Waker};

use wsan_model::{ActorConfig, AlarmPolicy, Grid, SimTime};
use wsan_plan::Plan;

use crate::event::{Event, Goal, Layout, NodeId};

/// What a piece of mail carries.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum MailKind {
    /// An alarm copy; the payload is the row-major index of the cell it reports.
    Alarm(u32),
    /// The node's own sensor detected fire in its cell.
    Detected,
    /// A timer the node set has expired.
    Timer,
}

/// One piece of mail for one node.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Mail {
    /// Receiver.
    pub dst: NodeId,
    /// Sender (the node itself for `Detected` and `Timer`).
    pub from: NodeId,
    /// Content.
    pub kind: MailKind,
}

/// Something a node did, for the kernel to carry out after the round.
#[derive(Debug)]
pub enum Output {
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
    /// Wake the node at `at` (`None`: past the end of the clock, never).
    Timer {
        /// When.
        at: Option<SimTime>,
    },
    /// An actor puts out the cell (row-major index) it stands on.
    Extinguish {
        /// Actor index.
        actor: u32,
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
    },
}

pub(crate) const IDLE: u32 = u32::MAX;
pub(crate) const TAKEN: u32 = u32::MAX - 1;

/// A node's slot: its waker, where its mail is this round, and the alarms it has seen.
#[derive(Debug)]
pub(crate) struct Slot {
    pub waker: Option<Waker>,
    /// `IDLE`, `TAKEN` (handling its mail) or the index of its group in `groups`.
    pub state: u32,
    /// The alarms the node has seen, a word of [`SeenMore`] (it fills the slot's padding).
    pub seen: u32,
}

impl Slot {
    pub(crate) fn new() -> Self {
        Slot {
            waker: None,
            state: IDLE,
            seen: NO_ALARM,
        }
    }
}

/// A seen word that holds no alarm.
pub(crate) const NO_ALARM: u32 = u32::MAX;
/// The tag of a seen word that indexes a list of [`SeenMore`]. Alarms are cell indices,
/// below `MAX_CELLS` = 2²⁴, so they never carry it.
const MANY: u32 = 1 << 31;

/// The alarms each node has seen (first-message deduplication), kept with its inbox. A node's
/// word in its slot is `NO_ALARM`, the one alarm it has seen, or `MANY | k` for the sorted
/// list `k` here: one word per node however large the grid, a list only for nodes that have
/// seen several alarms.
#[derive(Debug, Default)]
pub(crate) struct SeenMore(Vec<Vec<u32>>);

impl SeenMore {
    /// Whether the node with seen word `word` has seen alarm `a`.
    #[inline]
    pub fn contains(&self, word: u32, a: u32) -> bool {
        if word == NO_ALARM {
            false
        } else if word & MANY == 0 {
            word == a
        } else {
            self.0[(word & !MANY) as usize].binary_search(&a).is_ok()
        }
    }

    /// Records alarm `a` in `word`; true when it was new (a first copy).
    #[inline]
    pub fn insert(&mut self, word: &mut u32, a: u32) -> bool {
        debug_assert!(a & MANY == 0);
        if *word == NO_ALARM {
            *word = a;
            true
        } else if *word & MANY == 0 {
            if *word == a {
                return false;
            }
            let one = *word;
            let pair = if a < one { vec![a, one] } else { vec![one, a] };
            *word = MANY | self.0.len() as u32;
            self.0.push(pair);
            true
        } else {
            let v = &mut self.0[(*word & !MANY) as usize];
            match v.binary_search(&a) {
                Ok(_) => false,
                Err(i) => {
                    v.insert(i, a);
                    true
                }
            }
        }
    }

    /// Whether the node has seen no alarm.
    pub fn is_empty(word: u32) -> bool {
        word == NO_ALARM
    }

    /// Whether `f` holds for any alarm the node has seen.
    pub fn any(&self, word: u32, mut f: impl FnMut(u32) -> bool) -> bool {
        if word == NO_ALARM {
            false
        } else if word & MANY == 0 {
            f(word)
        } else {
            self.0[(word & !MANY) as usize].iter().any(|a| f(*a))
        }
    }
}

/// Fire state bits of a cell, shared read-only with node tasks during a round.
pub mod fire_bits {
    /// The cell holds fuel.
    pub const FUEL: u8 = 1;
    /// It is burning now.
    pub const BURNING: u8 = 2;
    /// It has ever burned.
    pub const BURNED: u8 = 4;
    /// It is an obstacle.
    pub const OBSTACLE: u8 = 8;
}

/// State shared by the kernel and every node task of one run.
pub(crate) struct Shared {
    pub now: StdCell<SimTime>,
    /// This round's mail, sorted by receiver, then sender.
    pub mail: RefCell<Vec<Mail>>,
    /// Which of this round's mail was a first copy.
    pub first: RefCell<Vec<bool>>,
    /// The indices into `mail` of what the inboxes pass on to their nodes: everything but
    /// copies of alarms a node had already seen before the round, grouped by receiver.
    pub passed: RefCell<Vec<u32>>,
    /// This round's woken receivers: `(node, range in passed)`, in id order.
    pub groups: RefCell<Vec<(NodeId, u32, u32)>>,
    pub slots: RefCell<Vec<Slot>>,
    pub seen_more: RefCell<SeenMore>,
    pub pending: StdCell<u32>,
    pub kernel: RefCell<Option<Waker>>,
    pub out: RefCell<Vec<(NodeId, Output)>>,
    pub fire: RefCell<Vec<u8>>,
    pub layout: Layout,
    pub grid: Grid,
    pub policy: AlarmPolicy,
    pub actors: Vec<ActorConfig>,
    /// Which actor each alarmed cell goes to, found once.
    pub assigned: RefCell<std::collections::BTreeMap<wsan_model::Cell, u32>>,
}

impl Shared {
    /// Called by a node when it is back at `recv` with its mail handled.
    fn went_idle(&self) {
        let p = self.pending.get() - 1;
        self.pending.set(p);
        if p == 0 {
            if let Some(w) = self.kernel.borrow_mut().take() {
                w.wake();
            }
        }
    }
}

thread_local! {
    /// The state of the run in progress on this thread. Node tasks reach it through here
    /// rather than holding a pointer, which keeps a sensor's future small enough that tokio
    /// allocates each task in one 128-byte cell.
    static SHARED: RefCell<Option<Rc<Shared>>> = const { RefCell::new(None) };
}

/// Installs `shared` as this thread's run until the guard drops.
pub(crate) fn install(shared: Rc<Shared>) -> RunGuard {
    SHARED.with(|s| *s.borrow_mut() = Some(shared));
    RunGuard
}

/// Clears the thread's run when dropped (also on unwinding).
pub(crate) struct RunGuard;

impl Drop for RunGuard {
    fn drop(&mut self) {
        SHARED.with(|s| *s.borrow_mut() = None);
    }
}

/// Calls `f` with the run in progress.
#[inline]
pub(crate) fn with<R>(f: impl FnOnce(&Shared) -> R) -> R {
    SHARED.with(|s| match s.borrow().as_deref() {
        Some(shared) => f(shared),
        None => unreachable!("a node task runs only inside a run"),
    })
}

/// The mail a node got this round: indices into the round's passed mail.
#[derive(Clone, Copy, Debug)]
pub struct Batch {
    start: u32,
    end: u32,
}

impl Batch {
    /// The mail indices.
    pub fn range(self) -> Range<u32> {
        self.start..self.end
    }
}

/// A node's handle on the kernel: just its id (the run is reached through a thread-local).
#[derive(Clone, Copy, Debug)]
pub struct NodeCtx {
    pub(crate) id: NodeId,
}

impl NodeCtx {
    /// This node's id.
    pub fn id(self) -> NodeId {
        self.id
    }

    /// Waits for this round's mail.
    pub fn recv(self) -> Recv {
        Recv { id: self.id }
    }

    /// The current virtual time.
    pub fn now(self) -> SimTime {
        with(|s| s.now.get())
    }

    /// Mail number `k` of this node's batch.
    #[inline]
    pub fn mail(self, k: u32) -> Mail {
        with(|s| s.mail.borrow()[s.passed.borrow()[k as usize] as usize])
    }

    /// Marks mail `k` of the batch as a first copy (anything not marked is a duplicate).
    #[inline]
    pub fn first_copy(self, k: u32) {
        with(|s| s.first.borrow_mut()[s.passed.borrow()[k as usize] as usize] = true);
    }

    /// Records that this node has seen alarm `a`; true when it had not before.
    #[inline]
    pub fn see(self, a: u32) -> bool {
        with(|s| {
            s.seen_more
                .borrow_mut()
                .insert(&mut s.slots.borrow_mut()[self.id as usize].seen, a)
        })
    }

    /// Hands an output to the kernel.
    #[inline]
    pub fn out(self, o: Output) {
        let id = self.id;
        with(|s| s.out.borrow_mut().push((id, o)));
    }
}

/// The future of [`NodeCtx::recv`].
pub struct Recv {
    id: NodeId,
}

impl Future for Recv {
    type Output = Batch;

    fn poll(self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<Batch> {
        let id = self.id as usize;
        with(|shared| {
            let mut slots = shared.slots.borrow_mut();
            let slot = &mut slots[id];
            match slot.state {
                IDLE => {
                    store_waker(slot, cx);
                    Poll::Pending
                }
                TAKEN => {
                    slot.state = IDLE;
                    store_waker(slot, cx);
                    drop(slots);
                    shared.went_idle();
                    Poll::Pending
                }
                g => {
                    slot.state = TAKEN;
                    let (_, start, end) = shared.groups.borrow()[g as usize];
                    Poll::Ready(Batch { start, end })
                }
            }
        })
    }
}

fn store_waker(slot: &mut Slot, cx: &Context<'_>) {
    match &slot.waker {
        Some(w) if w.will_wake(cx.waker()) => {}
        _ => slot.waker = Some(cx.waker().clone()),
    }
}
