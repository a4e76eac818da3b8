//! The paper's incremental planner, with the errata of its printed text corrected (see the README).

use std::collections::HashMap;

use wsan_model::{Cell, Grid};

use crate::{check_endpoints, Direction, Failure, Plan, PlanError, Planner};

/// The paper's planner: the direction rule plus an anticlockwise free-space search.
#[derive(Clone, Copy, Debug, Default)]
pub struct PaperPlanner;

/// One step of the rule from `s` toward `g` (`s != g`): the direction of the goal if that
/// neighbour is free, else the first free neighbour anticlockwise (`d+1 … d+7`).
pub fn step(grid: &Grid, s: Cell, g: Cell) -> Option<Cell> {
    let d = Direction::toward(s, g)?;
    (0..8).map(|k| d.turned(k)).find_map(|dir| {
        let (dr, dc) = dir.offset();
        s.offset(dr, dc).filter(|n| grid.is_free(*n))
    })
}

impl Planner for PaperPlanner {
    fn name(&self) -> &'static str {
        "paper"
    }

    fn plan(&self, grid: &Grid, from: Cell, to: Cell) -> Result<Plan, PlanError> {
        check_endpoints(grid, from, to)?;
        let mut path = vec![from];
        // The rule is memoryless: the next cell depends on the current one alone, so a
        // repeated cell is a cycle it can never leave.
        let mut seen: HashMap<Cell, usize> = HashMap::new();
        seen.insert(from, 0);
        let mut s = from;
        let failure = loop {
            if s == to {
                break None;
            }
            let Some(next) = step(grid, s, to) else {
                break Some(Failure::NoFreeNeighbour { at: s });
            };
            if let Some(&i) = seen.get(&next) {
                break Some(Failure::Livelock {
                    cycle: path[i..].to_vec(),
                });
            }
            seen.insert(next, path.len());
            path.push(next);
            s = next;
        };
        Ok(Plan {
            planner: "paper",
            from,
            to,
            reached: failure.is_none(),
            failure,
            expanded: path.len() as u64,
            path,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(rows: u32, cols: u32, obstacles: &[(u32, u32)]) -> Grid {
        let mut g = Grid::new(rows, cols);
        for &(r, c) in obstacles {
            g.set_blocked(Cell::new(r, c), true);
        }
        g
    }

    #[test]
    fn straight_diagonal_then_straight() {
        let p = PaperPlanner
            .plan(&Grid::new(20, 20), Cell::new(10, 10), Cell::new(3, 17))
            .expect("valid");
        assert!(p.reached);
        assert_eq!(p.moves(), 7);
        assert_eq!(p.path.last(), Some(&Cell::new(3, 17)));
        let p = PaperPlanner
            .plan(&Grid::new(20, 20), Cell::new(10, 10), Cell::new(4, 12))
            .expect("valid");
        let expect: Vec<Cell> = [
            (10, 10),
            (9, 11),
            (8, 12),
            (7, 12),
            (6, 12),
            (5, 12),
            (4, 12),
        ]
        .iter()
        .map(|&(r, c)| Cell::new(r, c))
        .collect();
        assert_eq!(p.path, expect);
    }

    #[test]
    fn erratum_loop_runs_until_both_coordinates_match() {
        // The printed loop `while (xs−xg ≠ 0) and (ys−yg ≠ 0)` stops at [10, 12] here, level
        // with the goal; wsan keeps going until both match.
        let p = PaperPlanner
            .plan(&Grid::new(20, 20), Cell::new(8, 10), Cell::new(10, 15))
            .expect("valid");
        assert!(p.path.contains(&Cell::new(10, 12)));
        assert_eq!(p.path.last(), Some(&Cell::new(10, 15)));
        assert!(p.reached);
    }

    #[test]
    fn free_space_search_goes_anticlockwise() {
        // Goal straight up (d = 2) blocked: next anticlockwise is d = 3, up-left.
        let g = grid(10, 10, &[(4, 5)]);
        assert_eq!(
            step(&g, Cell::new(5, 5), Cell::new(1, 5)),
            Some(Cell::new(4, 4))
        );
        // Up and up-left blocked: left (d = 4).
        let g = grid(10, 10, &[(4, 5), (4, 4)]);
        assert_eq!(
            step(&g, Cell::new(5, 5), Cell::new(1, 5)),
            Some(Cell::new(5, 4))
        );
        // At the left edge the search wraps past 8 → 1.
        let g = grid(10, 10, &[(5, 2), (6, 2), (6, 1)]);
        assert_eq!(
            step(&g, Cell::new(5, 1), Cell::new(9, 1)),
            Some(Cell::new(4, 2))
        );
    }

    #[test]
    fn erratum_free_space_search_is_a_loop() {
        // The printed procedure is a single switch: it only retries direction d. wsan searches
        // d+1 … d+7; here six directions are blocked and the seventh is taken.
        let g = grid(10, 10, &[(4, 6), (4, 5), (4, 4), (5, 4), (6, 4), (6, 5)]);
        assert_eq!(
            step(&g, Cell::new(5, 5), Cell::new(1, 9)),
            Some(Cell::new(6, 6))
        );
    }

    #[test]
    fn diagonals_squeeze_between_touching_obstacles() {
        // No corner-cutting rule in the paper: [5,5] → [4,6] although [4,5] and [5,6] are blocked.
        let g = grid(10, 10, &[(4, 5), (5, 6)]);
        let p = PaperPlanner
            .plan(&g, Cell::new(5, 5), Cell::new(1, 9))
            .expect("valid");
        assert_eq!(p.path[1], Cell::new(4, 6));
    }

    #[test]
    fn livelock_names_the_cycle() {
        // A wall across the goal's column: the rule walks into the pocket and oscillates.
        let g = grid(7, 7, &[(3, 3), (3, 4), (3, 5), (4, 3), (4, 5)]);
        let p = PaperPlanner
            .plan(&g, Cell::new(5, 4), Cell::new(1, 4))
            .expect("valid");
        assert!(!p.reached);
        let Some(Failure::Livelock { cycle }) = &p.failure else {
            panic!("expected livelock, got {:?}", p.failure)
        };
        assert!(cycle.len() >= 2, "{cycle:?}");
        assert!(p
            .failure
            .as_ref()
            .map(|f| f.to_string())
            .unwrap_or_default()
            .starts_with("livelock: the rule loops through"));
    }

    #[test]
    fn no_free_neighbour() {
        // [2,2] is walled in on all eight sides; the goal lies beyond the wall.
        let g = grid(
            3,
            5,
            &[
                (1, 1),
                (1, 2),
                (1, 3),
                (2, 1),
                (2, 3),
                (3, 1),
                (3, 2),
                (3, 3),
            ],
        );
        let p = PaperPlanner
            .plan(&g, Cell::new(2, 2), Cell::new(2, 5))
            .expect("valid");
        assert_eq!(
            p.failure,
            Some(Failure::NoFreeNeighbour {
                at: Cell::new(2, 2)
            })
        );
        assert_eq!(p.path, vec![Cell::new(2, 2)]);
        // A goal on an obstacle is not a plan at all.
        assert!(PaperPlanner
            .plan(&g, Cell::new(2, 2), Cell::new(3, 2))
            .is_err());
    }
}
