//! Optimal 8-connected paths with octile costs (1 per straight step, √2 per diagonal).
//!
//! Costs are fixed-point integers (10⁹ per cell) so the search is exact and its ties are
//! broken the same way on every machine: successors are generated in the paper's direction
//! order 1..=8, and `pathfinding`'s A* is deterministic for a given successor order.

use wsan_model::{Cell, Grid};

use crate::{check_endpoints, Direction, Failure, Plan, PlanError, Planner};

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

    fn plan(&self, grid: &Grid, from: Cell, to: Cell) -> Result<Plan, PlanError> {
        check_endpoints(grid, from, to)?;
        let found = pathfinding::directed::astar::astar(
            &from,
            |c| self.successors(grid, *c),
            |c| octile_cost(*c, to),
            |c| *c == to,
        );
        Ok(match found {
            Some((path, _)) => Plan {
                planner: "astar",
                from,
                to,
                path,
                reached: true,
                failure: None,
            },
            None => Plan {
                planner: "astar",
                from,
                to,
                path: vec![from],
                reached: false,
                failure: Some(Failure::Unreachable),
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn octile_length_in_open_grid() {
        let p = AStar::default()
            .plan(&Grid::new(20, 20), Cell::new(10, 10), Cell::new(3, 17))
            .expect("valid");
        assert!(p.reached);
        assert!((p.length() - 7.0 * std::f64::consts::SQRT_2).abs() < 1e-9);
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
