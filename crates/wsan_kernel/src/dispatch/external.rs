//! `external`: the dispatcher asks the caller of [`crate::Sim`]. Wherever `nearest` would
//! decide — an alarm the fleet heard first, a fire handed back — and wherever `hungarian`
//! would — an actor out of work — the round ends with a [`Decision`] pending, and the run
//! goes no further until [`crate::Sim::decide`] answers it with [`Order`]s.

use wsan_event::mail::ActorMail;
use wsan_model::{Cell, SimTime};

use super::{Cx, News, Orders, Policy};
use crate::tally::Tally;

/// Why a decision is asked for (several reasons can come in one round).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DecisionReason {
    /// An actor heard the alarm of `cell` first: a new fire for the fleet.
    Alarm {
        /// The fire.
        cell: Cell,
    },
    /// Actor `actor` ran out of work (its queue is empty; it heads home unless told).
    Free {
        /// The actor.
        actor: u32,
    },
    /// Actor `actor` gave back its fire in `cell` (it broke down, or cannot get there).
    HandedBack {
        /// The actor.
        actor: u32,
        /// The fire.
        cell: Cell,
    },
}

/// An actor as the dispatcher sees it when it decides.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DecisionActor {
    /// Its index.
    pub index: u32,
    /// The cell it is in, or is stepping into: where its plans start.
    pub cell: Cell,
    /// It has a fire to see to (going to one, putting one out, or one queued).
    pub busy: bool,
    /// It could set off for a fire now: working, with water, not putting one out, not
    /// refilling.
    pub available: bool,
    /// The fire it is going to, or the first of its queue.
    pub task: Option<Cell>,
    /// It has broken down, or failed (its plan did not reach its goal): it takes no fire.
    pub out: bool,
}

/// A fire the fleet knows of that still burns and that nobody is putting out.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PendingFire {
    /// Its cell.
    pub cell: Cell,
    /// When an actor first heard its alarm.
    pub heard_at_ns: SimTime,
}

/// A decision the external dispatcher waits for.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Decision {
    /// The instant it is asked at.
    pub at_ns: SimTime,
    /// Why, in order: new alarms (cell order), actors out of work (index order), fires
    /// handed back (in the order they were).
    pub reasons: Vec<DecisionReason>,
    /// Every actor, by index.
    pub actors: Vec<DecisionActor>,
    /// The pending fires, in cell order (row-major).
    pub fires: Vec<PendingFire>,
}

/// One answer to a decision.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Order {
    /// Give `actor` the fire in `cell`: it joins the actor's queue (an idle actor sets off
    /// at once; a busy one sees to the nearest fire of its queue when it is done).
    Fire {
        /// The actor.
        actor: u32,
        /// A fire the fleet knows of that still burns.
        cell: Cell,
    },
    /// Nothing changes for `actor` (the same as not naming it).
    CarryOn {
        /// The actor.
        actor: u32,
    },
    /// `actor` drops the fires it was given and goes home (a fire it is putting out it
    /// finishes first; one it is walking to it turns back from at its next cell).
    GoHome {
        /// The actor.
        actor: u32,
    },
}

/// Why an answer is refused (nothing of it is carried out).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum DecideError {
    /// No decision is pending.
    #[error("no decision is pending")]
    NothingPending,
    /// The actor does not exist.
    #[error("there is no actor {actor} (the fleet has {actors})")]
    NoSuchActor {
        /// The index given.
        actor: u32,
        /// How many there are.
        actors: u32,
    },
    /// The actor has broken down or failed.
    #[error("actor {actor} is out of action and takes no fire")]
    ActorOut {
        /// The actor.
        actor: u32,
    },
    /// The cell is not a burning fire the fleet knows of.
    #[error("{cell} is not a fire the fleet knows of that still burns")]
    NotAFire {
        /// The cell.
        cell: Cell,
    },
    /// The actor's planner finds no way there.
    #[error("actor {actor} cannot get to {cell}")]
    Unreachable {
        /// The actor.
        actor: u32,
        /// The fire.
        cell: Cell,
    },
}

/// The external dispatcher: the decision it waits for, if any.
#[derive(Default)]
pub(crate) struct External {
    pending: Option<Decision>,
}

impl External {
    pub fn pending(&self) -> Option<&Decision> {
        self.pending.as_ref()
    }

    /// Carries out `orders` as the answer to the pending decision; on an error nothing is.
    pub fn answer(
        &mut self,
        cx: &mut Cx<'_>,
        tally: &Tally,
        orders: &[Order],
    ) -> Result<Orders, DecideError> {
        if self.pending.is_none() {
            return Err(DecideError::NothingPending);
        }
        let n = cx.actors.len() as u32;
        let mut out = Orders::default();
        for o in orders {
            let (Order::Fire { actor, .. } | Order::CarryOn { actor } | Order::GoHome { actor }) =
                *o;
            if actor >= n {
                return Err(DecideError::NoSuchActor { actor, actors: n });
            }
            match *o {
                Order::Fire { actor, cell } => {
                    if cx.standings[actor as usize].out || cx.fleet.broken[actor as usize] {
                        return Err(DecideError::ActorOut { actor });
                    }
                    let inside = cell.row >= 1
                        && cell.col >= 1
                        && cell.row <= cx.layout.rows
                        && cell.col <= cx.layout.cols;
                    let c = if inside {
                        cx.layout.sensor_id(cell)
                    } else {
                        u32::MAX
                    };
                    if !inside || !cx.known.contains(&c) || !cx.burning(c) {
                        return Err(DecideError::NotAFire { cell });
                    }
                    let cost = cx
                        .trip(actor as usize, c)
                        .ok_or(DecideError::Unreachable { actor, cell })?;
                    let reassigned = tally.given.has(c as usize);
                    out.given.push((actor, c, cost, reassigned));
                    out.mail.push((actor, ActorMail::Assign.with(c)));
                }
                Order::CarryOn { .. } => {}
                Order::GoHome { actor } => out.mail.push((actor, ActorMail::Recall.with(0))),
            }
        }
        self.pending = None;
        Ok(out)
    }
}

impl Policy for External {
    fn decide(&mut self, cx: &mut Cx<'_>, news: News) -> Orders {
        let layout = cx.layout;
        let mut reasons: Vec<DecisionReason> = news
            .new
            .iter()
            .map(|&c| DecisionReason::Alarm {
                cell: layout.cell(c),
            })
            .collect();
        reasons.extend(
            news.freed
                .iter()
                .map(|&actor| DecisionReason::Free { actor }),
        );
        reasons.extend(
            news.handed
                .iter()
                .map(|&(actor, c)| DecisionReason::HandedBack {
                    actor,
                    cell: layout.cell(c),
                }),
        );
        self.pending = Some(Decision {
            at_ns: cx.t,
            reasons,
            actors: view_actors(cx),
            fires: cx
                .pool()
                .into_iter()
                .map(|c| PendingFire {
                    cell: layout.cell(c),
                    heard_at_ns: cx.heard_at.get(&c).copied().unwrap_or(cx.t),
                })
                .collect(),
        });
        Orders::default()
    }

    fn external(&mut self) -> Option<&mut External> {
        Some(self)
    }
}

/// Every actor as a decision shows it.
pub(crate) fn view_actors(cx: &Cx<'_>) -> Vec<DecisionActor> {
    cx.standings
        .iter()
        .enumerate()
        .map(|(j, s)| DecisionActor {
            index: j as u32,
            cell: s.at,
            busy: s.busy,
            available: s.available && !cx.fleet.broken[j],
            task: s.task,
            out: s.out || cx.fleet.broken[j],
        })
        .collect()
}

/// A decision's reasons in words, for an error that names it.
pub(crate) fn describe(reasons: &[DecisionReason]) -> String {
    let words: Vec<String> = reasons
        .iter()
        .map(|r| match r {
            DecisionReason::Alarm { cell } => format!("a new alarm from {cell}"),
            DecisionReason::Free { actor } => format!("actor {actor} out of work"),
            DecisionReason::HandedBack { actor, cell } => {
                format!("actor {actor} handed back {cell}")
            }
        })
        .collect();
    words.join(", ")
}
