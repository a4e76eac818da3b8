//! Planners for the actor, behind one [`Planner`] trait.
//!
//! - [`paper`]: the paper's incremental rule: move in the [`Direction`] of the
//!   goal, else search anticlockwise for the first free neighbour; fails with a livelock
//!   naming the cycle, or with no free neighbour.
//! - [`astar`]: optimal 8-connected octile paths, with or without corner cutting.
//! - [`dstar`]: D* Lite, A*'s costs repaired as cells change instead of searched afresh.
//! - [`theta`]: Theta*, any-angle paths of straight segments between cell centres.
//! - [`motion`]: how long an actor takes for a step or a segment, its turn included.
//!
//! ```
//! use wsan_model::{Cell, Grid};
//! use wsan_plan::{planner, Planner};
//! use wsan_model::PlannerKind;
//! let grid = Grid::new(20, 20);
//! let plan = planner(PlannerKind::Paper, false).plan(&grid, Cell::new(10, 10), Cell::new(8, 12))?;
//! assert_eq!(plan.path, vec![Cell::new(10, 10), Cell::new(9, 11), Cell::new(8, 12)]);
//! assert!(plan.reached);
//! # Ok::<(), wsan_plan::PlanError>(())
//! ```
#![warn(missing_docs)]

pub mod assign;
pub mod astar;
pub mod direction;
pub mod dstar;
pub mod motion;
pub mod paper;
pub mod theta;

use std::fmt;

pub use astar::AStar;
pub use direction::Direction;
pub use paper::PaperPlanner;
use wsan_model::{Cell, Grid, PlannerKind};

/// Why a plan did not reach its goal. A failed plan is a result, not an error.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Failure {
    /// The memoryless rule came back to a cell: it would loop through `cycle` forever.
    Livelock {
        /// The cells of the loop, in order, starting at the first repeated cell.
        cycle: Vec<Cell>,
    },
    /// Every neighbour of `at` is outside the grid or an obstacle.
    NoFreeNeighbour {
        /// Where the planner was stuck.
        at: Cell,
    },
    /// No path exists.
    Unreachable,
}

impl Failure {
    /// The name in plans and summaries: `livelock`, `no-free-neighbour`, `unreachable`.
    pub fn name(&self) -> &'static str {
        match self {
            Failure::Livelock { .. } => "livelock",
            Failure::NoFreeNeighbour { .. } => "no-free-neighbour",
            Failure::Unreachable => "unreachable",
        }
    }
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Failure::Livelock { cycle } => {
                write!(f, "livelock: the rule loops through ")?;
                for (i, c) in cycle.iter().enumerate() {
                    if i > 0 {
                        f.write_str(" -> ")?;
                    }
                    write!(f, "{c}")?;
                }
                if let Some(first) = cycle.first() {
                    write!(f, " -> {first}")?;
                }
                Ok(())
            }
            Failure::NoFreeNeighbour { at } => write!(f, "no free neighbour at {at}"),
            Failure::Unreachable => f.write_str("unreachable: no path exists"),
        }
    }
}

/// A planned path (or, on failure, the cells visited until the planner stopped).
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// Planner name.
    pub planner: &'static str,
    /// Start cell.
    pub from: Cell,
    /// Goal cell.
    pub to: Cell,
    /// The cells in order, starting at `from`.
    pub path: Vec<Cell>,
    /// Whether the path ends at `to`.
    pub reached: bool,
    /// Why not, when it does not.
    pub failure: Option<Failure>,
    /// Search nodes expanded to make it (`paper`: the cells the rule decided a step from).
    pub expanded: u64,
}

impl Plan {
    /// A plan by `planner` along `path` (from its first cell to its last), found after
    /// expanding `expanded` nodes.
    pub fn found(planner: &'static str, path: Vec<Cell>, expanded: u64) -> Plan {
        Plan {
            planner,
            from: path.first().copied().unwrap_or(Cell::new(1, 1)),
            to: path.last().copied().unwrap_or(Cell::new(1, 1)),
            path,
            reached: true,
            failure: None,
            expanded,
        }
    }

    /// No path from `from` to `to` exists: the plan stays at `from`.
    pub fn unreachable(planner: &'static str, from: Cell, to: Cell, expanded: u64) -> Plan {
        Plan {
            planner,
            from,
            to,
            path: vec![from],
            reached: false,
            failure: Some(Failure::Unreachable),
            expanded,
        }
    }

    /// Number of steps.
    pub fn moves(&self) -> usize {
        self.path.len().saturating_sub(1)
    }

    /// Length in cells: 1 per straight step, √2 per diagonal, the Euclidean length of a
    /// longer segment.
    pub fn length(&self) -> f64 {
        path_length(&self.path)
    }
}

/// Whether `a` and `b` are one 8-connected step apart (or the same cell).
pub fn is_step(a: Cell, b: Cell) -> bool {
    a.row.abs_diff(b.row) <= 1 && a.col.abs_diff(b.col) <= 1
}

/// The fixed-point cost of a path, the measure dispatch compares: [`astar::STRAIGHT`] per
/// straight step, [`astar::DIAGONAL`] per diagonal, [`theta::segment_cost`] for a longer
/// segment (a Theta* path).
pub fn path_cost(path: &[Cell]) -> u64 {
    path.windows(2)
        .map(|w| {
            if !is_step(w[0], w[1]) {
                theta::segment_cost(w[0], w[1])
            } else if w[0].row != w[1].row && w[0].col != w[1].col {
                astar::DIAGONAL
            } else {
                astar::STRAIGHT
            }
        })
        .sum()
}

/// Length in cells of a path: of 8-connected steps, 1 per straight step and √2 per
/// diagonal; with longer segments (a Theta* path), the sum of their Euclidean lengths.
pub fn path_length(path: &[Cell]) -> f64 {
    if path.windows(2).any(|w| !is_step(w[0], w[1])) {
        return path.windows(2).map(|w| theta::euclid(w[0], w[1])).sum();
    }
    let diagonal = path
        .windows(2)
        .filter(|w| w[0].row != w[1].row && w[0].col != w[1].col)
        .count();
    let straight = path.len().saturating_sub(1) - diagonal;
    straight as f64 + diagonal as f64 * std::f64::consts::SQRT_2
}

/// A start or goal that no planner can accept.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum PlanError {
    /// The cell is outside the grid.
    #[error("{what} {cell} is outside the {rows} x {cols} grid")]
    Outside {
        /// "start" or "goal".
        what: &'static str,
        /// The cell.
        cell: Cell,
        /// Grid rows.
        rows: u32,
        /// Grid columns.
        cols: u32,
    },
    /// The cell is an obstacle.
    #[error("{what} {cell} is an obstacle")]
    OnObstacle {
        /// "start" or "goal".
        what: &'static str,
        /// The cell.
        cell: Cell,
    },
}

/// Checks that `from` and `to` are free cells of `grid`.
pub fn check_endpoints(grid: &Grid, from: Cell, to: Cell) -> Result<(), PlanError> {
    for (what, cell) in [("start", from), ("goal", to)] {
        if !grid.contains(cell) {
            return Err(PlanError::Outside {
                what,
                cell,
                rows: grid.rows(),
                cols: grid.cols(),
            });
        }
        if grid.is_blocked(cell) {
            return Err(PlanError::OnObstacle { what, cell });
        }
    }
    Ok(())
}

/// A path planner.
pub trait Planner {
    /// The planner's name as configs spell it.
    fn name(&self) -> &'static str;

    /// Plans from `from` to `to` on `grid`. Both must be free cells of the grid.
    fn plan(&self, grid: &Grid, from: Cell, to: Cell) -> Result<Plan, PlanError>;

    /// The fixed-point cost ([`path_cost`]) of the plan [`Planner::plan`] would make, `None`
    /// when it would not reach `to` (or either cell is not a free cell of the grid). A planner
    /// may find it without building the path, as long as the number is the same.
    fn cost(&self, grid: &Grid, from: Cell, to: Cell) -> Option<u64> {
        let p = self.plan(grid, from, to).ok()?;
        p.reached.then(|| path_cost(&p.path))
    }
}

/// The planner a config names.
/// `theta` ignores `corner_cutting`: a segment never touches a blocked cell.
pub fn planner(kind: PlannerKind, corner_cutting: bool) -> Box<dyn Planner> {
    match kind {
        PlannerKind::Paper => Box::new(PaperPlanner),
        PlannerKind::Astar => Box::new(AStar { corner_cutting }),
        PlannerKind::DstarLite => Box::new(dstar::DStarPlanner { corner_cutting }),
        PlannerKind::Theta => Box::new(theta::ThetaStar),
    }
}
