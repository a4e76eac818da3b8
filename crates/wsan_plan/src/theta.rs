//! Theta* (Nash, Daniel, Koenig & Felner, AAAI 2007): any-angle paths between cell centres.
//! A* on the 8-connected grid, except that a node reached from a cell whose parent sees it
//! takes that parent as its own, so a path is a few straight segments instead of many
//! 45° steps. A segment has line of sight when it touches no blocked cell — so it never
//! passes between two diagonally touching blocked cells — which [`line_of_sight`] decides in
//! exact integer arithmetic.
//!
//! Costs are Euclidean lengths in the fixed point of [`crate::astar`] (10⁹ per cell), each
//! segment rounded once.
//!
//! ```
//! use wsan_model::{Cell, Grid};
//! use wsan_plan::theta::theta_star;
//! // Open ground: one straight segment, √(3² + 4²) = 5 cells.
//! let p = theta_star(&Grid::new(10, 10), Cell::new(1, 1), Cell::new(4, 5)).expect("a path");
//! assert_eq!(p.waypoints, vec![Cell::new(1, 1), Cell::new(4, 5)]);
//! assert_eq!(p.cost, 5_000_000_000);
//! ```

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use wsan_model::{Cell, Grid};

use crate::astar::AStar;
use crate::{check_endpoints, Plan, PlanError, Planner};

/// Theta* as a [`Planner`]: a plan's path is its waypoints, joined by straight segments.
#[derive(Clone, Copy, Debug, Default)]
pub struct ThetaStar;

impl Planner for ThetaStar {
    fn name(&self) -> &'static str {
        "theta"
    }

    fn plan(&self, grid: &Grid, from: Cell, to: Cell) -> Result<Plan, PlanError> {
        check_endpoints(grid, from, to)?;
        let (found, expanded) = search(grid, from, to);
        Ok(match found {
            Some((waypoints, _)) => Plan::found("theta", waypoints, expanded),
            None => Plan::unreachable("theta", from, to, expanded),
        })
    }
}

/// An any-angle path: its corners, from start to goal, and its length.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct AnyAnglePath {
    /// Start, every turn, goal.
    pub waypoints: Vec<Cell>,
    /// Length, fixed point (10⁹ per cell): the sum of the segments' rounded lengths.
    pub cost: u64,
    /// Nodes expanded by the search.
    pub expanded: u64,
}

impl AnyAnglePath {
    /// Length in cells.
    pub fn length(&self) -> f64 {
        self.waypoints.windows(2).map(|w| euclid(w[0], w[1])).sum()
    }
}

/// The distance between two cell centres, in cells.
pub fn euclid(a: Cell, b: Cell) -> f64 {
    let dr = f64::from(a.row) - f64::from(b.row);
    let dc = f64::from(a.col) - f64::from(b.col);
    (dr * dr + dc * dc).sqrt()
}

/// [`euclid`] in fixed point, rounded once.
pub fn segment_cost(a: Cell, b: Cell) -> u64 {
    (euclid(a, b) * 1e9).round() as u64
}

/// Whether the segment between the centres of `a` and `b` touches only free cells of
/// `grid` (both ends included). Cell `[r, c]` is the closed square of side 1 around its
/// centre: a segment through a corner touches all four cells there.
pub fn line_of_sight(grid: &Grid, a: Cell, b: Cell) -> bool {
    touched(a, b, |c| grid.contains(c) && grid.is_free(c))
}

/// Calls `ok` on every cell the segment `a`–`b` touches, column by column, until one is not;
/// whether all were.
fn touched(a: Cell, b: Cell, mut ok: impl FnMut(Cell) -> bool) -> bool {
    let (x0, y0, x1, y1) = (a.col, a.row, b.col, b.row);
    bands(x0, y0, x1, y1, |x, first, last| {
        (first..=last).all(|y| y >= 1 && x >= 1 && ok(Cell::new(y as u32, x as u32)))
    })
}

/// Calls `band(x, first, last)` for every column `x` the segment from `(x0, y0)` to
/// `(x1, y1)` (cell centres, x the column and y the row) passes over, with the rows
/// `first..=last` of the cells it touches there, until one returns false; whether none did.
/// The same with rows and columns swapped gives the same cells, row by row.
fn bands(x0: u32, y0: u32, x1: u32, y1: u32, mut band: impl FnMut(i64, i64, i64) -> bool) -> bool {
    // Work in doubled coordinates, where centres are even and cell edges odd: cell (x, y) is
    // [2x − 1, 2x + 1] × [2y − 1, 2y + 1].
    let (mut x0, mut y0) = (i64::from(x0), i64::from(y0));
    let (mut x1, mut y1) = (i64::from(x1), i64::from(y1));
    if x0 > x1 {
        std::mem::swap(&mut x0, &mut x1);
        std::mem::swap(&mut y0, &mut y1);
    }
    let dx = x1 - x0;
    let dy = y1 - y0;
    if dx == 0 {
        return band(x0, y0.min(y1), y0.max(y1));
    }
    for x in x0..=x1 {
        // The part of the segment over column x: doubled x from max(2x − 1, 2x0) to
        // min(2x + 1, 2x1); there doubled y = n / dx with n = 2·y0·dx + (X − 2x0)·dy.
        let lo = (2 * x - 1).max(2 * x0);
        let hi = (2 * x + 1).min(2 * x1);
        let n_at = |xx: i64| 2 * y0 * dx + (xx - 2 * x0) * dy;
        let (n1, n2) = (n_at(lo), n_at(hi));
        let (nmin, nmax) = (n1.min(n2), n1.max(n2));
        // Rows y whose band [2y − 1, 2y + 1] meets [nmin / dx, nmax / dx].
        let first = (nmin - dx).div_euclid(2 * dx) + i64::from((nmin - dx).rem_euclid(2 * dx) != 0);
        let last = (nmax + dx).div_euclid(2 * dx);
        if !band(x, first, last) {
            return false;
        }
    }
    true
}

/// A grid's blocked cells counted over any rectangle at once (a summed-area table), so that
/// line of sight costs one step per row or column along the segment's shorter side, and one
/// in all across open ground — where [`line_of_sight`] visits every cell the segment
/// touches. The answers are [`line_of_sight`]'s.
#[derive(Clone, Debug)]
pub struct Sight {
    cols: usize,
    rows: u32,
    grid_cols: u32,
    /// `sum[(r)·(cols) + c]`: blocked cells in rows `1..=r`, columns `1..=c`.
    sum: Vec<u32>,
}

impl Sight {
    /// The table of `grid` (one pass over it).
    pub fn new(grid: &Grid) -> Sight {
        let (rows, cols) = (grid.rows() as usize, grid.cols() as usize);
        let w = cols + 1;
        let mut sum = vec![0u32; (rows + 1) * w];
        for (r, cells) in grid.blocked_cells().chunks(cols.max(1)).enumerate() {
            let (above, here) = sum.split_at_mut((r + 1) * w);
            let above = &above[r * w + 1..];
            let mut line = 0u32;
            for ((out, up), b) in here[1..w].iter_mut().zip(above).zip(cells) {
                line += u32::from(*b);
                *out = up + line;
            }
        }
        Sight {
            cols: w,
            rows: grid.rows(),
            grid_cols: grid.cols(),
            sum,
        }
    }

    /// Blocked cells in rows `r0..=r1`, columns `c0..=c1` (1-based, inside the grid).
    fn count(&self, r0: i64, r1: i64, c0: i64, c1: i64) -> u32 {
        let w = self.cols;
        let at = |r: i64, c: i64| self.sum[r as usize * w + c as usize];
        at(r1, c1) + at(r0 - 1, c0 - 1) - at(r0 - 1, c1) - at(r1, c0 - 1)
    }

    /// Whether the segment between the centres of `a` and `b` touches only free cells, as
    /// [`line_of_sight`] decides it.
    pub fn clear(&self, a: Cell, b: Cell) -> bool {
        let inside =
            |c: Cell| (1..=self.rows).contains(&c.row) && (1..=self.grid_cols).contains(&c.col);
        if !inside(a) || !inside(b) {
            return false;
        }
        let (r0, r1) = (i64::from(a.row.min(b.row)), i64::from(a.row.max(b.row)));
        let (c0, c1) = (i64::from(a.col.min(b.col)), i64::from(a.col.max(b.col)));
        // Every cell the segment touches lies in its bounding box.
        if self.count(r0, r1, c0, c1) == 0 {
            return true;
        }
        let in_range = |lo: i64, hi: i64, min: i64, max: i64| lo >= min && hi <= max;
        if r1 - r0 <= c1 - c0 {
            // Fewer rows: the columns the segment touches in each row.
            bands(a.row, a.col, b.row, b.col, |row, first, last| {
                in_range(first, last, c0, c1) && self.count(row, row, first, last) == 0
            })
        } else {
            bands(a.col, a.row, b.col, b.row, |col, first, last| {
                in_range(first, last, r0, r1) && self.count(first, last, col, col) == 0
            })
        }
    }
}

/// The cells a walk along the segment from the centre of `a` to the centre of `b` enters,
/// in order, each with the fraction of the segment walked when it enters it (`num / den`,
/// exact): the cell across a side it crosses, or the diagonal cell at a corner it passes
/// through. The last is `b`, at 1.
pub fn crossings(a: Cell, b: Cell) -> Vec<(Cell, (i64, i64))> {
    let (r0, c0) = (i64::from(a.row), i64::from(a.col));
    let (dr, dc) = (i64::from(b.row) - r0, i64::from(b.col) - c0);
    let (sr, sc) = (dr.signum(), dc.signum());
    // In doubled coordinates the k-th side crossed along rows lies at 2·r0 + sr·(2k − 1):
    // fraction (2k − 1) / (2·|dr|); along columns (2m − 1) / (2·|dc|).
    let (nr, nc) = (dr.abs(), dc.abs());
    let (mut k, mut m) = (1i64, 1i64);
    let (mut row, mut col) = (r0, c0);
    let mut out = Vec::with_capacity((nr + nc) as usize);
    while k <= nr || m <= nc {
        // Compare (2k − 1) / 2nr with (2m − 1) / 2nc exactly; a finished axis never comes.
        let order = match (k <= nr, m <= nc) {
            (true, true) => ((2 * k - 1) * nc).cmp(&((2 * m - 1) * nr)),
            (true, false) => std::cmp::Ordering::Less,
            _ => std::cmp::Ordering::Greater,
        };
        let at = match order {
            std::cmp::Ordering::Less => {
                row += sr;
                let f = (2 * k - 1, 2 * nr);
                k += 1;
                f
            }
            std::cmp::Ordering::Greater => {
                col += sc;
                let f = (2 * m - 1, 2 * nc);
                m += 1;
                f
            }
            std::cmp::Ordering::Equal => {
                row += sr;
                col += sc;
                let f = (2 * k - 1, 2 * nr);
                k += 1;
                m += 1;
                f
            }
        };
        out.push((Cell::new(row as u32, col as u32), at));
    }
    if let Some(last) = out.last_mut() {
        last.1 = (1, 1);
    }
    out
}

/// Theta* from `from` to `to` on `grid`: `None` when no path exists (or either end is not a
/// free cell). Successors come in the paper's direction order, and equal priorities are
/// taken first come, first served, so the path is the same on every machine.
pub fn theta_star(grid: &Grid, from: Cell, to: Cell) -> Option<AnyAnglePath> {
    let (found, expanded) = search(grid, from, to);
    found.map(|(waypoints, cost)| AnyAnglePath {
        waypoints,
        cost,
        expanded,
    })
}

/// Theta*'s search: the waypoints and cost if a path exists, and the nodes expanded.
fn search(grid: &Grid, from: Cell, to: Cell) -> (Option<(Vec<Cell>, u64)>, u64) {
    if !grid.contains(from) || !grid.contains(to) || !grid.is_free(from) || !grid.is_free(to) {
        return (None, 0);
    }
    SCRATCH.with_borrow_mut(|scratch| search_in(scratch, grid, from, to))
}

/// A search's per-cell state, kept from one search on a thread to the next so that a small
/// search on a large map pays for the cells it touches, not for the map: a cell's g, parent
/// and closed flag count only when its stamp is the search's.
#[derive(Default)]
struct Scratch {
    epoch: u32,
    stamp: Vec<u32>,
    closed: Vec<u32>,
    g: Vec<u64>,
    parent: Vec<u32>,
}

impl Scratch {
    fn begin(&mut self, n: usize) -> u32 {
        if self.stamp.len() < n {
            self.stamp.resize(n, 0);
            self.closed.resize(n, 0);
            self.g.resize(n, u64::MAX);
            self.parent.resize(n, u32::MAX);
        }
        self.epoch = self.epoch.wrapping_add(1);
        if self.epoch == 0 {
            self.stamp.iter_mut().for_each(|x| *x = 0);
            self.closed.iter_mut().for_each(|x| *x = 0);
            self.epoch = 1;
        }
        self.epoch
    }
}

thread_local! {
    static SCRATCH: std::cell::RefCell<Scratch> = std::cell::RefCell::new(Scratch::default());
}

/// Line of sight for one search: cell by cell while the search is small, then from a
/// [`Sight`] table once walking has cost as much as building one (the answers are the same).
enum Seeing {
    Walk { left: u64 },
    Table(Sight),
}

impl Seeing {
    fn clear(&mut self, grid: &Grid, a: Cell, b: Cell) -> bool {
        match self {
            Seeing::Table(t) => t.clear(a, b),
            Seeing::Walk { left } => {
                let cost = u64::from(a.row.abs_diff(b.row) + a.col.abs_diff(b.col) + 1);
                if cost > *left {
                    let t = Sight::new(grid);
                    let seen = t.clear(a, b);
                    *self = Seeing::Table(t);
                    return seen;
                }
                *left -= cost;
                line_of_sight(grid, a, b)
            }
        }
    }
}

fn search_in(
    scratch: &mut Scratch,
    grid: &Grid,
    from: Cell,
    to: Cell,
) -> (Option<(Vec<Cell>, u64)>, u64) {
    let steps = AStar {
        corner_cutting: false,
    };
    let n = grid.len();
    let e = scratch.begin(n);
    let Scratch {
        stamp,
        closed,
        g,
        parent,
        ..
    } = scratch;
    // Walking costs about three times a cell of the table: walk a sixteenth of the map.
    let mut sight = Seeing::Walk {
        left: n as u64 / 16,
    };
    let g_of = |stamp: &[u32], g: &[u64], i: usize| if stamp[i] == e { g[i] } else { u64::MAX };
    let mut open: BinaryHeap<Reverse<(u64, u64, u32)>> = BinaryHeap::new();
    let (s, t) = (grid.index(from), grid.index(to));
    stamp[s] = e;
    g[s] = 0;
    parent[s] = s as u32;
    let mut seq = 0u64;
    open.push(Reverse((segment_cost(from, to), seq, s as u32)));
    let mut expanded = 0u64;
    while let Some(Reverse((_, _, i))) = open.pop() {
        let i = i as usize;
        if closed[i] == e {
            continue;
        }
        closed[i] = e;
        expanded += 1;
        if i == t {
            let mut waypoints = vec![to];
            let mut at = t;
            while at != s {
                at = parent[at] as usize;
                waypoints.push(grid.cell(at));
            }
            waypoints.reverse();
            return (Some((waypoints, g[t])), expanded);
        }
        let here = grid.cell(i);
        let p = parent[i] as usize;
        let from_parent = grid.cell(p);
        for (next, step) in steps.successors(grid, here) {
            let j = grid.index(next);
            if closed[j] == e {
                continue;
            }
            let (cost, via) = if sight.clear(grid, from_parent, next) {
                (g[p].saturating_add(segment_cost(from_parent, next)), p)
            } else {
                (g[i].saturating_add(step), i)
            };
            if cost < g_of(stamp, g, j) {
                stamp[j] = e;
                g[j] = cost;
                parent[j] = via as u32;
                seq += 1;
                open.push(Reverse((
                    cost.saturating_add(segment_cost(next, to)),
                    seq,
                    j as u32,
                )));
            }
        }
    }
    (None, expanded)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Planner;
    use proptest::prelude::*;

    #[test]
    fn a_walk_along_a_segment_enters_each_cell_it_crosses_in_order() {
        let c = |r, c| Cell::new(r, c);
        // Straight: one cell per side crossed, the last at the end.
        let x = crossings(c(2, 2), c(2, 5));
        assert_eq!(
            x,
            vec![(c(2, 3), (1, 6)), (c(2, 4), (3, 6)), (c(2, 5), (1, 1))]
        );
        // A diagonal passes corners: the diagonal cells, no others.
        let x = crossings(c(3, 3), c(1, 1));
        assert_eq!(x, vec![(c(2, 2), (1, 4)), (c(1, 1), (1, 1))]);
        // A shallow one: every cell it enters is one step from the last, in the order of
        // the fractions, and touched by the segment (line of sight sees them).
        for (a, b) in [(c(1, 1), c(3, 6)), (c(5, 2), c(1, 7)), (c(4, 9), c(7, 1))] {
            let x = crossings(a, b);
            let mut at = a;
            let mut last = 0.0;
            for &(cell, (n, d)) in &x {
                assert!(crate::is_step(at, cell) && at != cell, "{at} -> {cell}");
                let f = n as f64 / d as f64;
                assert!(f > last && f <= 1.0, "{f}");
                last = f;
                at = cell;
                let mut g = Grid::new(10, 10);
                g.set_blocked(cell, true);
                assert!(!line_of_sight(&g, a, b), "{cell} is on {a} -> {b}");
            }
            assert_eq!(at, b);
        }
    }

    #[test]
    fn a_segment_through_a_corner_touches_all_four_cells_there() {
        let mut g = Grid::new(4, 4);
        assert!(line_of_sight(&g, Cell::new(1, 1), Cell::new(2, 2)));
        g.set_blocked(Cell::new(1, 2), true);
        // The diagonal passes the corner of [1, 2]: not between two blocked cells, but
        // touching one.
        assert!(!line_of_sight(&g, Cell::new(1, 1), Cell::new(2, 2)));
        assert!(!line_of_sight(&g, Cell::new(2, 2), Cell::new(1, 1)));
        // A shallow segment from [1, 1] to [2, 4] crosses [1, 2] too.
        assert!(!line_of_sight(&g, Cell::new(1, 1), Cell::new(2, 4)));
        // One that stays in row 2 does not.
        assert!(line_of_sight(&g, Cell::new(2, 1), Cell::new(2, 4)));
    }

    #[test]
    fn the_cells_a_segment_touches_are_those_its_square_test_finds() {
        // Against the definition, by brute force: cell (x, y) touched iff the closed square
        // [x ± ½] × [y ± ½] meets the segment (sampled finely, plus exact corner passes).
        for (a, b) in [
            ((1u32, 1u32), (3u32, 6u32)),
            ((5, 2), (1, 7)),
            ((2, 2), (6, 6)),
            ((4, 1), (4, 9)),
            ((1, 3), (8, 3)),
            ((7, 2), (2, 8)),
        ] {
            let (a, b) = (Cell::new(a.0, a.1), Cell::new(b.0, b.1));
            let mut got = Vec::new();
            touched(a, b, |c| {
                got.push(c);
                true
            });
            got.sort();
            got.dedup();
            let mut want = Vec::new();
            for r in 1..=10u32 {
                for c in 1..=10u32 {
                    let meets = (0..=4000).any(|k| {
                        let t = f64::from(k) / 4000.0;
                        let x = f64::from(a.col) + t * (f64::from(b.col) - f64::from(a.col));
                        let y = f64::from(a.row) + t * (f64::from(b.row) - f64::from(a.row));
                        (x - f64::from(c)).abs() <= 0.5 + 1e-12
                            && (y - f64::from(r)).abs() <= 0.5 + 1e-12
                    });
                    if meets {
                        want.push(Cell::new(r, c));
                    }
                }
            }
            want.sort();
            assert_eq!(got, want, "{a} - {b}");
        }
    }

    proptest! {
        /// Every Theta* path has line of sight on every segment, is no longer than A*'s and
        /// no shorter than the straight line; it exists exactly when A*'s does.
        #[test]
        fn paths_see_along_every_segment_and_lie_between_the_line_and_astar(
            blocked in proptest::collection::vec((1u32..=14, 1u32..=14), 0..60),
            ends in (1u32..=14, 1u32..=14, 1u32..=14, 1u32..=14),
        ) {
            let mut g = Grid::new(14, 14);
            for (r, c) in blocked {
                g.set_blocked(Cell::new(r, c), true);
            }
            let (a, b) = (Cell::new(ends.0, ends.1), Cell::new(ends.2, ends.3));
            g.set_blocked(a, false);
            g.set_blocked(b, false);
            let astar = AStar::default().plan(&g, a, b).expect("free ends");
            let theta = theta_star(&g, a, b);
            prop_assert_eq!(theta.is_some(), astar.reached);
            if let Some(p) = theta {
                prop_assert_eq!(p.waypoints.first().copied(), Some(a));
                prop_assert_eq!(p.waypoints.last().copied(), Some(b));
                for w in p.waypoints.windows(2) {
                    prop_assert!(line_of_sight(&g, w[0], w[1]), "{} - {}", w[0], w[1]);
                }
                let slack = 1e-9 * p.waypoints.len() as f64;
                prop_assert!(p.length() <= astar.length() + slack, "{} > {}", p.length(), astar.length());
                prop_assert!(p.length() + slack >= euclid(a, b));
                let summed: u64 = p.waypoints.windows(2).map(|w| segment_cost(w[0], w[1])).sum();
                prop_assert_eq!(summed, p.cost);
            }
        }

        /// The summed-area table decides line of sight as the cell-by-cell walk does, for
        /// every pair of cells of random grids (sparse and dense, wide and tall).
        #[test]
        fn the_table_sees_what_the_walk_sees(
            rows in 1u32..=24,
            cols in 1u32..=24,
            blocked in proptest::collection::vec((0u32..24, 0u32..24), 0..120),
            pairs in proptest::collection::vec((0u32..24, 0u32..24, 0u32..24, 0u32..24), 1..40),
        ) {
            let mut g = Grid::new(rows, cols);
            for (r, c) in blocked {
                g.set_blocked(Cell::new(1 + r % rows, 1 + c % cols), true);
            }
            let sight = Sight::new(&g);
            for (r0, c0, r1, c1) in pairs {
                let a = Cell::new(1 + r0 % rows, 1 + c0 % cols);
                let b = Cell::new(1 + r1 % rows, 1 + c1 % cols);
                prop_assert_eq!(sight.clear(a, b), line_of_sight(&g, a, b), "{} - {}", a, b);
            }
        }
    }
}
