//! D* Lite (Koenig & Likhachev, AAAI 2002, the optimised version of their figure 4): an
//! incremental search from the goal that repairs itself as cells of its map change and as
//! its start moves, on the same 8-connected graph, costs and corner-cutting rule as
//! [`AStar`]. After every repair the cost it gives is the optimal cost on its
//! map from its start, the cost a fresh A* finds (a property test holds them equal over random
//! maps and random sequences of changes and moves).
//!
//! ```
//! use wsan_model::{Cell, Grid};
//! use wsan_plan::dstar::DStarLite;
//! let mut d = DStarLite::new(&Grid::new(10, 10), false, Cell::new(1, 1), Cell::new(1, 10));
//! assert_eq!(d.plan(), Some(9 * wsan_plan::astar::STRAIGHT));
//! d.set_blocked(Cell::new(1, 5), true);
//! // Round the new obstacle: two diagonals instead of two straight steps.
//! assert_eq!(
//!     d.plan(),
//!     Some(7 * wsan_plan::astar::STRAIGHT + 2 * wsan_plan::astar::DIAGONAL)
//! );
//! ```

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use wsan_model::{Cell, Grid};

use crate::astar::{octile_cost, AStar};
use crate::{check_endpoints, Plan, PlanError, Planner};

/// D* Lite as a [`Planner`] for one-off plans (a fresh search from the goal each time). An
/// actor that replans keeps its [`DStarLite`] and repairs it instead.
#[derive(Clone, Copy, Debug, Default)]
pub struct DStarPlanner {
    /// As [`AStar::corner_cutting`].
    pub corner_cutting: bool,
}

impl Planner for DStarPlanner {
    fn name(&self) -> &'static str {
        "dstar-lite"
    }

    fn plan(&self, grid: &Grid, from: Cell, to: Cell) -> Result<Plan, PlanError> {
        check_endpoints(grid, from, to)?;
        let mut d = DStarLite::new(grid, self.corner_cutting, from, to);
        Ok(d.make_plan())
    }

    fn cost(&self, grid: &Grid, from: Cell, to: Cell) -> Option<u64> {
        check_endpoints(grid, from, to).ok()?;
        AStar {
            corner_cutting: self.corner_cutting,
        }
        .cost(grid, from, to)
    }
}

/// No path (yet).
const INF: u64 = u64::MAX;

/// A priority: the smaller first.
type Key = (u64, u64);

/// D* Lite's state for one goal: its map, its g and rhs values, its open list.
#[derive(Clone, Debug)]
pub struct DStarLite {
    moves: AStar,
    grid: Grid,
    start: Cell,
    goal: Cell,
    last: Cell,
    km: u64,
    g: Vec<u64>,
    rhs: Vec<u64>,
    /// The open list, with stale entries left in it: an entry counts only while its key is
    /// the node's current one in `open_key`.
    open: BinaryHeap<Reverse<(Key, u32)>>,
    open_key: Vec<Option<Key>>,
    expanded: u64,
}

impl DStarLite {
    /// A search for paths from `start` to `goal` on a copy of `grid`, with or without corner
    /// cutting; nothing is searched until [`DStarLite::plan`].
    pub fn new(grid: &Grid, corner_cutting: bool, start: Cell, goal: Cell) -> Self {
        let n = grid.len();
        let mut d = DStarLite {
            moves: AStar { corner_cutting },
            grid: grid.clone(),
            start,
            goal,
            last: start,
            km: 0,
            g: vec![INF; n],
            rhs: vec![INF; n],
            open: BinaryHeap::new(),
            open_key: vec![None; n],
            expanded: 0,
        };
        if d.grid.is_free(goal) {
            let i = d.idx(goal);
            d.rhs[i] = 0;
            let k = d.key(goal);
            d.push(goal, k);
        }
        d
    }

    /// Its map.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// Nodes expanded so far, over every search and repair.
    pub fn expanded(&self) -> u64 {
        self.expanded
    }

    /// Where its paths start.
    pub fn start(&self) -> Cell {
        self.start
    }

    fn idx(&self, c: Cell) -> usize {
        self.grid.index(c)
    }

    fn key(&self, c: Cell) -> Key {
        let i = self.idx(c);
        let m = self.g[i].min(self.rhs[i]);
        (
            m.saturating_add(octile_cost(self.start, c))
                .saturating_add(self.km),
            m,
        )
    }

    fn push(&mut self, c: Cell, k: Key) {
        let i = self.idx(c);
        self.open_key[i] = Some(k);
        self.open.push(Reverse((k, i as u32)));
    }

    /// The node at the top of the open list and its key, stale entries dropped.
    fn top(&mut self) -> Option<(Key, usize)> {
        while let Some(&Reverse((k, i))) = self.open.peek() {
            if self.open_key[i as usize] == Some(k) {
                return Some((k, i as usize));
            }
            self.open.pop();
        }
        None
    }

    /// The free neighbours one step from `c` and the steps' costs; none from a blocked cell.
    /// The graph is undirected, so these are its predecessors too.
    fn neighbours(&self, c: Cell) -> Vec<(Cell, u64)> {
        if !self.grid.is_free(c) {
            return Vec::new();
        }
        self.moves.successors(&self.grid, c).collect()
    }

    /// The best the neighbours of `c` offer: `min c(c, s) + g(s)`.
    fn best_rhs(&self, c: Cell) -> u64 {
        self.neighbours(c)
            .into_iter()
            .map(|(s, k)| k.saturating_add(self.g[self.idx(s)]))
            .min()
            .unwrap_or(INF)
    }

    fn update_vertex(&mut self, c: Cell) {
        let i = self.idx(c);
        if self.g[i] != self.rhs[i] {
            let k = self.key(c);
            self.push(c, k);
        } else {
            self.open_key[i] = None;
        }
    }

    /// Repairs the search and gives the optimal cost from its start to its goal on its map
    /// (fixed point, [`crate::path_cost`]'s units), `None` when there is no path.
    pub fn plan(&mut self) -> Option<u64> {
        if !self.grid.is_free(self.start) || !self.grid.is_free(self.goal) {
            return None;
        }
        let s = self.idx(self.start);
        while let Some((k_old, i)) = self.top() {
            let start_key = self.key(self.start);
            if k_old >= start_key && self.rhs[s] <= self.g[s] {
                break;
            }
            let u = self.grid.cell(i);
            let k_new = self.key(u);
            self.expanded += 1;
            if k_old < k_new {
                self.push(u, k_new);
            } else if self.g[i] > self.rhs[i] {
                self.g[i] = self.rhs[i];
                self.open_key[i] = None;
                for (p, c) in self.neighbours(u) {
                    if p != self.goal {
                        let j = self.idx(p);
                        self.rhs[j] = self.rhs[j].min(c.saturating_add(self.g[i]));
                    }
                    self.update_vertex(p);
                }
            } else {
                let g_old = self.g[i];
                self.g[i] = INF;
                let mut affected = self.neighbours(u);
                affected.push((u, 0));
                for (p, c) in affected {
                    let j = self.idx(p);
                    if p != self.goal && (p == u || self.rhs[j] == c.saturating_add(g_old)) {
                        self.rhs[j] = self.best_rhs(p);
                    }
                    self.update_vertex(p);
                }
            }
        }
        Some(self.rhs[s]).filter(|&c| c != INF)
    }

    /// The path its last [`DStarLite::plan`] found, from its start: each step to the
    /// neighbour with the least step cost plus g, ties in the paper's direction order.
    /// `None` when there is none.
    pub fn path(&self) -> Option<Vec<Cell>> {
        let mut at = self.start;
        let mut path = vec![at];
        let s = self.idx(at);
        if self.rhs[s] == INF {
            return None;
        }
        while at != self.goal {
            let (next, _) = self
                .neighbours(at)
                .into_iter()
                .map(|(n, k)| (n, k.saturating_add(self.g[self.idx(n)])))
                .min_by_key(|&(_, total)| total)?;
            if path.len() > self.grid.len() {
                return None;
            }
            at = next;
            path.push(at);
        }
        Some(path)
    }

    /// Repairs the search and gives its path as a [`Plan`] from its start, with the nodes
    /// this repair expanded.
    pub fn make_plan(&mut self) -> Plan {
        let before = self.expanded;
        let cost = self.plan();
        let expanded = self.expanded - before;
        let (from, to) = (self.start, self.goal);
        match cost.and_then(|_| self.path()) {
            Some(path) => Plan::found("dstar-lite", path, expanded),
            None => Plan::unreachable("dstar-lite", from, to, expanded),
        }
    }

    /// Its goal.
    pub fn goal(&self) -> Cell {
        self.goal
    }

    /// Its start moves to `c` (the actor walked there).
    pub fn move_to(&mut self, c: Cell) {
        self.km = self.km.saturating_add(octile_cost(self.last, c));
        self.last = c;
        self.start = c;
    }

    /// A cell of its map becomes blocked or free. The steps whose cost this changes all
    /// start and end in the 3 × 3 block around it (a diagonal step needs its two orthogonal
    /// cells free), so those cells are the ones to look at again.
    pub fn set_blocked(&mut self, c: Cell, blocked: bool) {
        if self.grid.is_blocked(c) == blocked {
            return;
        }
        self.grid.set_blocked(c, blocked);
        let mut block = vec![c];
        for dr in -1..=1 {
            for dc in -1..=1 {
                if let Some(n) = c.offset(dr, dc).filter(|n| self.grid.contains(*n)) {
                    if n != c {
                        block.push(n);
                    }
                }
            }
        }
        for u in block {
            if u != self.goal {
                let i = self.idx(u);
                self.rhs[i] = self.best_rhs(u);
            }
            self.update_vertex(u);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Planner;
    use proptest::prelude::*;

    proptest! {
        /// After every change and every move, the repaired search's cost is a fresh A*'s on
        /// the same map from the same cell, and its path costs that much.
        #[test]
        fn every_repair_costs_what_a_fresh_astar_finds(
            blocked in proptest::collection::vec((1u32..=14, 1u32..=14), 0..50),
            ends in (1u32..=14, 1u32..=14, 1u32..=14, 1u32..=14),
            changes in proptest::collection::vec((1u32..=14, 1u32..=14, any::<bool>(), 0usize..3), 1..25),
            cut: bool,
        ) {
            let mut g = Grid::new(14, 14);
            let (start, goal) = (Cell::new(ends.0, ends.1), Cell::new(ends.2, ends.3));
            for (r, c) in blocked {
                let x = Cell::new(r, c);
                if x != start && x != goal {
                    g.set_blocked(x, true);
                }
            }
            let astar = AStar { corner_cutting: cut };
            let mut d = DStarLite::new(&g, cut, start, goal);
            let check = |d: &mut DStarLite| -> Result<(), TestCaseError> {
                let fresh = astar.cost(d.grid(), d.start(), goal);
                let got = d.plan();
                prop_assert_eq!(got, fresh);
                if let Some(cost) = got {
                    let p = d.path().expect("a path when there is a cost");
                    prop_assert_eq!(crate::path_cost(&p), cost);
                    prop_assert_eq!(p.first().copied(), Some(d.start()));
                    prop_assert_eq!(p.last().copied(), Some(goal));
                    let fresh_plan = astar.plan(d.grid(), d.start(), goal).expect("free ends");
                    prop_assert_eq!(crate::path_cost(&fresh_plan.path), cost);
                } else {
                    prop_assert!(d.path().is_none());
                }
                Ok(())
            };
            check(&mut d)?;
            for (r, c, block, walk) in changes {
                // Walk up to `walk` steps along the path, as an actor would.
                for _ in 0..walk {
                    if let Some(next) = d.path().and_then(|p| p.get(1).copied()) {
                        d.move_to(next);
                    }
                }
                let x = Cell::new(r, c);
                if x != d.start() && x != goal {
                    d.set_blocked(x, block);
                }
                check(&mut d)?;
            }
        }
    }

    #[test]
    fn a_walled_off_goal_has_no_path_until_the_wall_opens() {
        let mut g = Grid::new(5, 5);
        for c in [
            Cell::new(2, 4),
            Cell::new(3, 4),
            Cell::new(4, 4),
            Cell::new(4, 5),
        ] {
            g.set_blocked(c, true);
        }
        // [3, 5] is reachable only through [2, 5].
        let mut d = DStarLite::new(&g, false, Cell::new(3, 1), Cell::new(3, 5));
        assert!(d.plan().is_some());
        d.set_blocked(Cell::new(2, 5), true);
        assert_eq!(d.plan(), None);
        assert!(d.path().is_none());
        d.set_blocked(Cell::new(3, 4), false);
        assert_eq!(d.plan(), Some(4 * crate::astar::STRAIGHT));
    }

    /// A serpentine maze of two-cell corridors: walls across every third row, open at
    /// alternate ends.
    fn serpentine(n: u32) -> Grid {
        let mut g = Grid::new(n, n);
        for (k, r) in (3..n).step_by(3).enumerate() {
            for c in 1..=n {
                let gap = if k % 2 == 0 { c >= n - 1 } else { c <= 2 };
                if !gap {
                    g.set_blocked(Cell::new(r, c), true);
                }
            }
        }
        g
    }

    #[test]
    fn a_change_near_the_actor_is_repaired_for_less_than_a_fresh_search() {
        let g = serpentine(45);
        let goal = Cell::new(44, 1);
        let mut d = DStarLite::new(&g, false, Cell::new(1, 1), goal);
        d.plan().expect("a path");
        let path = d.path().expect("a path");
        d.move_to(path[2]);
        let before = d.expanded();
        d.set_blocked(path[5], true);
        let cost = d.plan();
        let repair = d.expanded() - before;
        // A fresh A* from the same cell on the same map, its expansions counted.
        let a = AStar::default();
        let expanded = std::cell::Cell::new(0u64);
        let fresh = pathfinding::directed::astar::astar(
            &path[2],
            |c| {
                expanded.set(expanded.get() + 1);
                a.successors(d.grid(), *c).collect::<Vec<_>>()
            },
            |c| octile_cost(*c, goal),
            |c| *c == goal,
        );
        assert_eq!(cost, fresh.map(|(_, c)| c));
        assert!(
            repair * 3 < expanded.get(),
            "repair {repair}, fresh search {}",
            expanded.get()
        );
    }
}
