//! Optimal 8-connected paths with octile costs (1 per straight step, √2 per diagonal).
//!
//! Costs are fixed-point integers (10⁹ per cell) so the search is exact and its ties are
//! broken the same way on every machine: successors are generated in the paper's direction
//! order 1..=8, and `pathfinding`'s A* is deterministic for a given successor order.

use wsan_model::{Cell, Grid};

use crate::{check_endpoints, Direction, Plan, PlanError, Planner};

/// Fixed-point cost of a straight step.
pub const STRAIGHT: u64 = 1_000_000_000;
/// Fixed-point cost of a diagonal step, round(√2 · 10⁹).
pub const DIAGONAL: u64 = 1_414_213_562;

/// Optimal A* on the 8-connected grid.
#[derive(Clone, Copy, Debug, Default)]
pub struct AStar {
    /// Whether a diagonal step may pass between an obstacle and the corner it touches.
    /// `false` (the Moving AI rule): both orthogonal neighbours of a diagonal step must be free.
    pub corner_cutting: bool,
}

impl AStar {
    /// The free neighbours of `c` reachable in one step, with their costs, in direction order.
    pub fn successors<'g>(
        &self,
        grid: &'g Grid,
        c: Cell,
    ) -> impl Iterator<Item = (Cell, u64)> + 'g {
        let cut = self.corner_cutting;
        Direction::ALL.into_iter().filter_map(move |d| {
            let (dr, dc) = d.offset();
            let n = c.offset(dr, dc).filter(|n| grid.is_free(*n))?;
            if d.is_diagonal() {
                if !cut {
                    let a = c.offset(dr, 0).is_some_and(|x| grid.is_free(x));
                    let b = c.offset(0, dc).is_some_and(|x| grid.is_free(x));
                    if !(a && b) {
                        return None;
                    }
                }
                Some((n, DIAGONAL))
            } else {
                Some((n, STRAIGHT))
            }
        })
    }
}

impl AStar {
    /// The octile distance from `from` to `to` when one of the two octile-shaped paths is
    /// open (then it is the optimal cost); `None` when both are blocked, and a search must
    /// decide.
    pub fn line_cost(&self, grid: &Grid, from: Cell, to: Cell) -> Option<u64> {
        (self.open_line(grid, from, to, true) || self.open_line(grid, from, to, false))
            .then(|| octile_cost(from, to))
    }

    /// The optimal costs from `from` to each of `targets` in one Dijkstra search, stopped
    /// when every target is settled: what [`Planner::cost`] gives for each, found at once
    /// (`None` for a target with no path, or not a free cell).
    pub fn costs_to(&self, grid: &Grid, from: Cell, targets: &[Cell]) -> Vec<Option<u64>> {
        use std::cmp::Reverse;
        let mut out = vec![None; targets.len()];
        if !grid.contains(from) || grid.is_blocked(from) {
            return out;
        }
        let mut wanted: Vec<Vec<usize>> = Vec::new();
        let mut slot = std::collections::BTreeMap::new();
        for (k, t) in targets.iter().enumerate() {
            if grid.contains(*t) && grid.is_free(*t) {
                let e = slot.entry(grid.index(*t)).or_insert_with(|| {
                    wanted.push(Vec::new());
                    wanted.len() - 1
                });
                wanted[*e].push(k);
            }
        }
        let mut left = slot.len();
        let mut dist = vec![u64::MAX; grid.len()];
        let mut heap = std::collections::BinaryHeap::new();
        dist[grid.index(from)] = 0;
        heap.push(Reverse((0u64, grid.index(from))));
        while let Some(Reverse((d, i))) = heap.pop() {
            if d > dist[i] {
                continue;
            }
            if let Some(&w) = slot.get(&i) {
                for &k in &wanted[w] {
                    out[k] = Some(d);
                }
                left -= 1;
                if left == 0 {
                    break;
                }
            }
            for (n, c) in self.successors(grid, grid.cell(i)) {
                let j = grid.index(n);
                let nd = d.saturating_add(c);
                if nd < dist[j] {
                    dist[j] = nd;
                    heap.push(Reverse((nd, j)));
                }
            }
        }
        out
    }

    /// Whether the octile-shaped path from `from` to `to` with its diagonal steps first
    /// (`diagonal_first`) or last is open: every step one [`AStar::successors`] allows.
    fn open_line(&self, grid: &Grid, from: Cell, to: Cell, diagonal_first: bool) -> bool {
        let dr = i64::from(to.row) - i64::from(from.row);
        let dc = i64::from(to.col) - i64::from(from.col);
        let diagonal = dr.abs().min(dc.abs());
        let straight = dr.abs().max(dc.abs()) - diagonal;
        let (sr, sc) = (dr.signum() as i32, dc.signum() as i32);
        let diag = (sr, sc);
        let flat = if dr.abs() > dc.abs() {
            (sr, 0)
        } else {
            (0, sc)
        };
        let (first, n1, second, n2) = if diagonal_first {
            (diag, diagonal, flat, straight)
        } else {
            (flat, straight, diag, diagonal)
        };
        let mut at = from;
        for (step, n) in [(first, n1), (second, n2)] {
            for _ in 0..n {
                let Some(next) = self.step(grid, at, step) else {
                    return false;
                };
                at = next;
            }
        }
        at == to
    }

    /// The cell one step `(dr, dc)` from `c`, if the step is allowed.
    fn step(&self, grid: &Grid, c: Cell, (dr, dc): (i32, i32)) -> Option<Cell> {
        let n = c.offset(dr, dc).filter(|n| grid.is_free(*n))?;
        if dr != 0 && dc != 0 && !self.corner_cutting {
            let a = c.offset(dr, 0).is_some_and(|x| grid.is_free(x));
            let b = c.offset(0, dc).is_some_and(|x| grid.is_free(x));
            if !(a && b) {
                return None;
            }
        }
        Some(n)
    }
}

/// The octile distance in fixed-point cost units (admissible and consistent).
pub fn octile_cost(a: Cell, b: Cell) -> u64 {
    let dr = u64::from(a.row.abs_diff(b.row));
    let dc = u64::from(a.col.abs_diff(b.col));
    let (lo, hi) = if dr < dc { (dr, dc) } else { (dc, dr) };
    (hi - lo) * STRAIGHT + lo * DIAGONAL
}

impl Planner for AStar {
    fn name(&self) -> &'static str {
        "astar"
    }

    /// The optimal cost. The octile distance is a lower bound, so when one of the two
    /// octile-shaped paths (every diagonal step first, or every straight step first) is open,
    /// it is the cost, found in a walk along the line instead of a search.
    fn cost(&self, grid: &Grid, from: Cell, to: Cell) -> Option<u64> {
        check_endpoints(grid, from, to).ok()?;
        if let Some(c) = self.line_cost(grid, from, to) {
            return Some(c);
        }
        pathfinding::directed::astar::astar(
            &from,
            |c| self.successors(grid, *c),
            |c| octile_cost(*c, to),
            |c| *c == to,
        )
        .map(|(_, cost)| cost)
    }

    fn plan(&self, grid: &Grid, from: Cell, to: Cell) -> Result<Plan, PlanError> {
        check_endpoints(grid, from, to)?;
        // `pathfinding` asks for a node's successors once, when it expands the node.
        let expanded = std::cell::Cell::new(0u64);
        let found = pathfinding::directed::astar::astar(
            &from,
            |c| {
                expanded.set(expanded.get() + 1);
                self.successors(grid, *c)
            },
            |c| octile_cost(*c, to),
            |c| *c == to,
        );
        let expanded = expanded.get();
        Ok(match found {
            Some((path, _)) => Plan::found("astar", path, expanded),
            None => Plan::unreachable("astar", from, to, expanded),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Failure;

    #[test]
    fn octile_length_in_open_grid() {
        let p = AStar::default()
            .plan(&Grid::new(20, 20), Cell::new(10, 10), Cell::new(3, 17))
            .expect("valid");
        assert!(p.reached);
        assert!((p.length() - 7.0 * std::f64::consts::SQRT_2).abs() < 1e-9);
    }

    proptest::proptest! {
        /// The cost found by walking the line, where it is open, equals the searched one.
        #[test]
        fn cost_equals_the_plans(
            blocked in proptest::collection::vec((1u32..=12, 1u32..=12), 0..40),
            ends in (1u32..=12, 1u32..=12, 1u32..=12, 1u32..=12),
            cut: bool,
        ) {
            let mut g = Grid::new(12, 12);
            for (r, c) in blocked {
                g.set_blocked(Cell::new(r, c), true);
            }
            let (a, b) = (Cell::new(ends.0, ends.1), Cell::new(ends.2, ends.3));
            proptest::prop_assume!(g.is_free(a) && g.is_free(b));
            let p = AStar { corner_cutting: cut };
            let plan = p.plan(&g, a, b).expect("free ends");
            let searched = plan.reached.then(|| crate::path_cost(&plan.path));
            proptest::prop_assert_eq!(p.cost(&g, a, b), searched);
        }
    }

    proptest::proptest! {
        /// One search to many targets gives each the cost a search to it alone gives.
        #[test]
        fn costs_to_many_equal_costs_to_each(
            blocked in proptest::collection::vec((1u32..=12, 1u32..=12), 0..50),
            from in (1u32..=12, 1u32..=12),
            targets in proptest::collection::vec((1u32..=12, 1u32..=12), 0..12),
            cut: bool,
        ) {
            let mut g = Grid::new(12, 12);
            for (r, c) in blocked {
                g.set_blocked(Cell::new(r, c), true);
            }
            let from = Cell::new(from.0, from.1);
            let targets: Vec<Cell> = targets.into_iter().map(|(r, c)| Cell::new(r, c)).collect();
            let p = AStar { corner_cutting: cut };
            let each: Vec<Option<u64>> = targets.iter().map(|t| p.cost(&g, from, *t)).collect();
            proptest::prop_assert_eq!(p.costs_to(&g, from, &targets), each);
        }
    }

    #[test]
    fn corner_cutting_switch() {
        let mut g = Grid::new(3, 3);
        g.set_blocked(Cell::new(1, 2), true);
        g.set_blocked(Cell::new(2, 1), true);
        // [1,1] is enclosed unless diagonals may squeeze past corners.
        let no_cut = AStar {
            corner_cutting: false,
        }
        .plan(&g, Cell::new(1, 1), Cell::new(3, 3))
        .expect("valid");
        assert_eq!(no_cut.failure, Some(Failure::Unreachable));
        let cut = AStar {
            corner_cutting: true,
        }
        .plan(&g, Cell::new(1, 1), Cell::new(3, 3))
        .expect("valid");
        assert!(cut.reached);
        assert_eq!(cut.moves(), 2);
    }
}
