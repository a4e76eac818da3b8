//! What the actors of a run share: the cells being put out, who has broken down, the bids in
//! flight, and a memo of planned path costs. The kernel changes the first three between
//! rounds only; during a round handlers only read them (a handler asks the kernel for a
//! change with an [`crate::nodes::Output`]). The memo is a cache behind a shared reference:
//! its entries are a pure function of their key, so the order the handlers fill it in never
//! shows.

use std::cell::RefCell;
use std::collections::BTreeMap;

use wsan_model::{ActorConfig, Cell, DispatchPolicy, Grid, PlannerKind};
use wsan_plan::Planner;

/// One auction bid: an actor's cost for a cell, and whether it is busy (idle actors win
/// over busy ones).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Bid {
    /// The bidder.
    pub actor: u32,
    /// Row-major cell index.
    pub cell: u32,
    /// Whether the bidder has a fire to put out already.
    pub busy: bool,
    /// Its planned path cost (fixed point, [`wsan_plan::path_cost`]).
    pub cost: u64,
}

impl Bid {
    /// The order bids are compared in: idle first, then cost, then actor index.
    pub fn key(&self) -> (bool, u64, u32) {
        (self.busy, self.cost, self.actor)
    }
}

/// A memo entry's key: (planner, corner cutting, from, to).
type CostKey = (PlannerKind, bool, Cell, Cell);

/// The fleet's shared state.
#[derive(Debug)]
pub(crate) struct Fleet {
    /// The dispatch policy.
    pub policy: DispatchPolicy,
    /// Cells being put out (row-major index), and by which actor.
    pub claimed: BTreeMap<u32, u32>,
    /// Which actors have broken down.
    pub broken: Vec<bool>,
    /// Every bid sent in the run; auction mail names one by its index.
    pub bids: Vec<Bid>,
    /// Planned path costs by (planner, corner cutting, from, to).
    costs: RefCell<BTreeMap<CostKey, Option<u64>>>,
    /// Whether costs are kept: not where the map changes, or each actor plans on what it
    /// believes of it.
    memo: bool,
}

impl Fleet {
    /// A fleet of `actors` actors dispatched by `policy`, before anything happens.
    /// `memo`: whether a cost, once found, holds for the rest of the run.
    pub fn new(policy: DispatchPolicy, actors: usize, memo: bool) -> Self {
        Fleet {
            policy,
            claimed: BTreeMap::new(),
            broken: vec![false; actors],
            bids: Vec::new(),
            costs: RefCell::new(BTreeMap::new()),
            memo,
        }
    }

    /// Whether actor `a` is putting out `cell`'s fire, or nobody is.
    pub fn free_for(&self, cell: u32, a: u32) -> bool {
        self.claimed.get(&cell).is_none_or(|&b| b == a)
    }

    /// The cost of the plan an actor with `cfg`'s planner would make from `from` to `to` on
    /// `grid`; `None` if it would not get there.
    pub fn cost(
        &self,
        cfg: &ActorConfig,
        planner: &dyn Planner,
        grid: &Grid,
        from: Cell,
        to: Cell,
    ) -> Option<u64> {
        if !self.memo {
            return planner.cost(grid, from, to);
        }
        let key = (cfg.planner, cfg.corner_cutting, from, to);
        if let Some(&c) = self.costs.borrow().get(&key) {
            return c;
        }
        let c = planner.cost(grid, from, to);
        self.remember(key, c);
        c
    }

    /// [`Fleet::cost`] to each of `targets` from one cell. For `astar`, the targets no open
    /// octile line reaches are found in one Dijkstra search when there are more than a few
    /// (the same optimal costs, one search instead of one each).
    pub fn costs(
        &self,
        cfg: &ActorConfig,
        planner: &dyn Planner,
        grid: &Grid,
        from: Cell,
        targets: &[Cell],
    ) -> Vec<Option<u64>> {
        /// Below this many searches, one A* each is cheaper than a Dijkstra over the map.
        const ONE_SEARCH_FROM: usize = 8;
        let key = |to: Cell| (cfg.planner, cfg.corner_cutting, from, to);
        let mut out = vec![None; targets.len()];
        let mut missing = Vec::new();
        for (k, &t) in targets.iter().enumerate() {
            match self.costs.borrow().get(&key(t)) {
                Some(&c) => out[k] = c,
                None => missing.push(k),
            }
        }
        // D* Lite's costs are A*'s.
        let astar_costs = matches!(cfg.planner, PlannerKind::Astar | PlannerKind::DstarLite);
        if astar_costs && grid.contains(from) && grid.is_free(from) {
            let a = wsan_plan::AStar {
                corner_cutting: cfg.corner_cutting,
            };
            missing.retain(|&k| match a.line_cost(grid, from, targets[k]) {
                Some(c) => {
                    out[k] = Some(c);
                    false
                }
                None => true,
            });
            if missing.len() > ONE_SEARCH_FROM {
                let far: Vec<Cell> = missing.iter().map(|&k| targets[k]).collect();
                for (&k, c) in missing.iter().zip(a.costs_to(grid, from, &far)) {
                    out[k] = c;
                }
                missing.clear();
            }
        }
        for &k in &missing {
            out[k] = planner.cost(grid, from, targets[k]);
        }
        for (k, &t) in targets.iter().enumerate() {
            self.remember(key(t), out[k]);
        }
        out
    }

    /// Keeps a cost. A pure cache: starting afresh when it is full changes no result, and
    /// keeps the memory the budget counts (`wsan_model::budget::COST_MEMO_ENTRIES`).
    fn remember(&self, key: CostKey, c: Option<u64>) {
        if !self.memo {
            return;
        }
        let mut costs = self.costs.borrow_mut();
        if costs.len() as u64 >= wsan_model::budget::COST_MEMO_ENTRIES {
            costs.clear();
        }
        costs.insert(key, c);
    }
}
