//! The dispatcher: `[dispatch] policy`, one file per policy behind one trait ([`Policy`]).
//! The kernel tells it what a round brought ([`News`]: the alarms the fleet heard first,
//! actors that ran out of work, fires handed back) after the round is carried out, so its
//! choices depend only on the state the round left, never on the order the actors ran in;
//! it answers with [`Orders`] — fires given, mail to actors, messages over the actors' link —
//! which the kernel carries out.
//!
//! - [`nearest_start`]: the actor whose start is nearest takes an alarm, for good.
//! - [`nearest`]: each new alarm to the actor with the lowest planned cost, idle ones first.
//! - [`hungarian`]: every pending fire assigned again by a minimum-cost assignment.
//! - [`auction`]: the actors bid to each other; the dispatcher only passes fires handed on.
//! - [`external`]: the decision waits for the caller of [`crate::Sim`].

pub(crate) mod auction;
pub(crate) mod external;
pub(crate) mod hungarian;
pub(crate) mod nearest;
pub(crate) mod nearest_start;

use std::collections::{BTreeMap, BTreeSet};

use wsan_event::event::Layout;
use wsan_event::mail::{Mail, MailKind};
use wsan_model::{Cell, DispatchConfig, DispatchPolicy, SimTime};
use wsan_world::rng::Streams;
use wsan_world::World;

use crate::fleet::Fleet;
use crate::nodes::actor::{ActorState, Standing};
use crate::nodes::{Nodes, RunCtx};
use crate::state::State;
use crate::tally::Tally;

/// One round's news.
#[derive(Debug, Default, Clone, PartialEq, Eq)]
pub(crate) struct News {
    /// Alarms heard first this round, in cell order (row-major indices).
    pub new: Vec<u32>,
    /// Actors that said they ran out of work this round, in id order.
    pub freed: Vec<u32>,
    /// Fires handed back, in the order they were (actor id order, then the actor's own).
    pub handed: Vec<(u32, u32)>,
}

/// What the dispatcher answers: to be carried out by the kernel at the round's instant.
#[derive(Debug, Default)]
pub(crate) struct Orders {
    /// Fires given: (actor, cell, cost, reassigned), each an [`Event::Assign`].
    pub given: Vec<(u32, u32, u64, bool)>,
    /// Mail from the dispatcher to actors, at once.
    pub mail: Vec<(u32, MailKind)>,
    /// Messages over the actors' link: (when, from actor, to actor, what).
    pub link: Vec<(SimTime, u32, u32, MailKind)>,
}

/// What a policy may read (and the cost memo it may fill) when it decides.
pub(crate) struct Cx<'a> {
    pub t: SimTime,
    pub layout: Layout,
    pub actors: &'a [ActorState],
    pub standings: Vec<Standing>,
    pub fleet: &'a mut Fleet,
    /// `nearest-start`'s memo: each alarm's actor.
    pub assigned: &'a mut BTreeMap<Cell, u32>,
    pub ctx: &'a RunCtx,
    pub world: &'a World,
    /// Every fire the fleet has heard of (row-major), in cell order.
    pub known: &'a BTreeSet<u32>,
    /// When the fleet heard each.
    pub heard_at: &'a BTreeMap<u32, SimTime>,
    pub streams: &'a Streams,
    pub config: DispatchConfig,
}

impl Cx<'_> {
    /// Whether the cell (row-major) still burns.
    pub fn burning(&self, c: u32) -> bool {
        self.world.cells()[c as usize].is_burning()
    }

    /// Actor `j`'s planned path cost to `cell` (row-major) from where it is (the cell it is
    /// in or stepping into), on the map it plans on; an actor without water goes by its
    /// start, where it refills. `None` when it cannot get there.
    pub fn trip(&mut self, j: usize, cell: u32) -> Option<u64> {
        trip(
            self.fleet,
            self.actors,
            &self.standings,
            self.ctx,
            j,
            self.layout.cell(cell),
        )
    }

    /// [`Cx::trip`] to each of `cells`, found together: where the map is fixed and known,
    /// one search for all of them (the same costs as one `trip` each).
    pub fn trips(&mut self, j: usize, cells: &[Cell]) -> Vec<Option<u64>> {
        let a = &self.actors[j];
        let from = self.standings[j].at;
        let own_map = matches!(
            a.plan_grid(&self.ctx.grid, from, from),
            std::borrow::Cow::Owned(_)
        );
        if self.ctx.dynamic || own_map {
            return cells
                .iter()
                .map(|&c| trip(self.fleet, self.actors, &self.standings, self.ctx, j, c))
                .collect();
        }
        let grid = &self.ctx.grid;
        if a.cfg().water_cells.is_some() && !self.standings[j].available && !self.standings[j].out {
            let home = a.cfg().start;
            let Some(x) = self.fleet.cost(a.cfg(), a.planner(), grid, from, home) else {
                return vec![None; cells.len()];
            };
            return self
                .fleet
                .costs(a.cfg(), a.planner(), grid, home, cells)
                .into_iter()
                .map(|y| y.map(|y| x.saturating_add(y)))
                .collect();
        }
        self.fleet.costs(a.cfg(), a.planner(), grid, from, cells)
    }

    /// The fires the fleet knows of that still burn and that nobody is putting out, in cell
    /// order: what `hungarian` assigns and the external dispatcher is shown.
    pub fn pool(&self) -> Vec<u32> {
        self.known
            .iter()
            .copied()
            .filter(|&c| self.burning(c) && !self.fleet.claimed.contains_key(&c))
            .collect()
    }
}

/// Actor `j`'s planned path cost to `to` (see [`Cx::trip`]).
pub(crate) fn trip(
    fleet: &mut Fleet,
    actors: &[ActorState],
    standings: &[Standing],
    ctx: &RunCtx,
    j: usize,
    to: Cell,
) -> Option<u64> {
    let a = &actors[j];
    let from = standings[j].at;
    let cost = |x: Cell, y: Cell| {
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
}

/// A dispatch policy.
pub(crate) trait Policy {
    /// Acts on what a round brought.
    fn decide(&mut self, cx: &mut Cx<'_>, news: News) -> Orders;

    /// Before the nodes run a round: what the policy tells them ahead (`nearest-start`
    /// finds the actor of each alarm that reaches the fleet).
    fn before_round(&mut self, _nodes: &mut Nodes, _ctx: &RunCtx, _mail: &[Mail]) {}

    /// The external dispatcher, which keeps a decision for the caller.
    fn external(&mut self) -> Option<&mut external::External> {
        None
    }
}

/// The policy of `policy`.
fn policy_of(policy: DispatchPolicy) -> Box<dyn Policy> {
    match policy {
        DispatchPolicy::NearestStart => Box::new(nearest_start::NearestStart),
        DispatchPolicy::Nearest => Box::new(nearest::Nearest),
        DispatchPolicy::Hungarian => Box::new(hungarian::Hungarian),
        DispatchPolicy::Auction => Box::new(auction::Auction),
        DispatchPolicy::External => Box::new(external::External::default()),
    }
}

/// What the dispatcher learned in the current round, and the fires the fleet knows of.
pub(crate) struct Dispatch {
    /// Every cell whose alarm some actor heard (central policies), row-major.
    pub known: BTreeSet<u32>,
    /// Those heard first this round.
    new: Vec<u32>,
    /// Actors that said they ran out of work.
    freed: Vec<u32>,
    /// Fires handed back this round: (actor, cell).
    handed: Vec<(u32, u32)>,
    pub policy: Box<dyn Policy>,
}

impl Dispatch {
    /// The dispatcher of `policy`, knowing nothing yet.
    pub fn new(policy: DispatchPolicy) -> Self {
        Dispatch {
            known: BTreeSet::new(),
            new: Vec::new(),
            freed: Vec::new(),
            handed: Vec::new(),
            policy: policy_of(policy),
        }
    }

    /// An actor heard the first copy of the alarm of `cell`.
    pub fn heard(&mut self, cell: u32) {
        if self.known.insert(cell) {
            self.new.push(cell);
        }
    }

    /// Actor `actor` has no fire left.
    pub fn freed(&mut self, actor: u32) {
        self.freed.push(actor);
    }

    /// Actor `actor` handed back its fire in `cell`.
    pub fn handed(&mut self, actor: u32, cell: u32) {
        self.handed.push((actor, cell));
    }

    /// Whether the round brought anything to act on.
    pub fn due(&self) -> bool {
        !self.new.is_empty() || !self.freed.is_empty() || !self.handed.is_empty()
    }

    /// The round's news; the dispatcher starts the next round knowing nothing new.
    pub fn take(&mut self) -> News {
        let mut new = std::mem::take(&mut self.new);
        new.sort_unstable();
        let mut freed = std::mem::take(&mut self.freed);
        freed.sort_unstable();
        freed.dedup();
        News {
            new,
            freed,
            handed: std::mem::take(&mut self.handed),
        }
    }

    /// Whether a decision waits for the caller (the external dispatcher).
    pub fn is_waiting(&mut self) -> bool {
        self.policy
            .external()
            .is_some_and(|e| e.pending().is_some())
    }

    /// Before a round's nodes run.
    pub fn before_round(&mut self, st: &mut State) {
        let State {
            nodes, ctx, round, ..
        } = st;
        self.policy.before_round(nodes, ctx, &round.mail);
    }
}

/// The dispatcher's context over the run's state.
pub(crate) fn context<'a>(
    s: &'a mut State,
    known: &'a BTreeSet<u32>,
    tally: &'a Tally,
    streams: &'a Streams,
    t: SimTime,
    config: &DispatchConfig,
) -> Cx<'a> {
    let State {
        nodes, world, ctx, ..
    } = s;
    let Nodes {
        actors,
        fleet,
        assigned,
        ..
    } = nodes;
    Cx {
        t,
        layout: ctx.layout,
        standings: actors.iter().map(|a| a.standing()).collect(),
        actors,
        fleet,
        assigned,
        ctx,
        world,
        known,
        heard_at: &tally.heard_at,
        streams,
        config: *config,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn news_come_once_in_cell_order() {
        let mut d = Dispatch::new(DispatchPolicy::Nearest);
        d.heard(9);
        d.heard(3);
        d.heard(9);
        assert!(d.due());
        let n = d.take();
        assert_eq!(n.new, vec![3, 9]);
        assert!(!d.due());
        d.heard(3);
        assert!(!d.due(), "a fire is news once");
        assert_eq!(d.known.iter().copied().collect::<Vec<_>>(), vec![3, 9]);
        d.freed(2);
        d.freed(1);
        d.freed(2);
        assert_eq!(d.take().freed, vec![1, 2]);
    }
}
