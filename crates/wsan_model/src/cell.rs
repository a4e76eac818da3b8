//! Cells and the grid they live on, in the paper's 1-based matrix coordinates.

use std::fmt;

use serde::{Deserialize, Serialize};

/// A cell named by the paper's 1-based matrix coordinates: row 1 is the top, col 1 the left.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(from = "[u32; 2]", into = "[u32; 2]")]
pub struct Cell {
    /// 1-based row, growing downward.
    pub row: u32,
    /// 1-based column, growing rightward.
    pub col: u32,
}

impl Cell {
    /// The cell `[row, col]`.
    pub const fn new(row: u32, col: u32) -> Self {
        Self { row, col }
    }

    /// The neighbour one step away by `(dr, dc)`, if it does not fall off the top or left edge.
    pub fn offset(self, dr: i32, dc: i32) -> Option<Cell> {
        let row = self.row.checked_add_signed(dr)?;
        let col = self.col.checked_add_signed(dc)?;
        (row >= 1 && col >= 1).then_some(Cell { row, col })
    }

    /// Chebyshev distance in cells (the number of 8-connected hops with no obstacles).
    pub fn chebyshev(self, other: Cell) -> u32 {
        self.row
            .abs_diff(other.row)
            .max(self.col.abs_diff(other.col))
    }

    /// Octile distance in cells: 1 per straight step, √2 per diagonal step.
    pub fn octile(self, other: Cell) -> f64 {
        let dr = self.row.abs_diff(other.row);
        let dc = self.col.abs_diff(other.col);
        let (lo, hi) = if dr < dc { (dr, dc) } else { (dc, dr) };
        f64::from(hi - lo) + std::f64::consts::SQRT_2 * f64::from(lo)
    }
}

impl From<[u32; 2]> for Cell {
    fn from([row, col]: [u32; 2]) -> Self {
        Cell { row, col }
    }
}

impl From<Cell> for [u32; 2] {
    fn from(c: Cell) -> Self {
        [c.row, c.col]
    }
}

impl schemars::JsonSchema for Cell {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "Cell".into()
    }

    fn json_schema(generator: &mut schemars::SchemaGenerator) -> schemars::Schema {
        let mut s = <[u32; 2]>::json_schema(generator);
        s.insert("description".into(), "a cell as [row, col], 1-based".into());
        s
    }

    fn inline_schema() -> bool {
        true
    }
}

impl fmt::Display for Cell {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "[{}, {}]", self.row, self.col)
    }
}

/// The largest grid wsan simulates, in cells (every cell holds a sensor task).
pub const MAX_CELLS: u64 = 1 << 24;

/// A `rows × cols` grid of square cells with static obstacles.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Grid {
    rows: u32,
    cols: u32,
    blocked: Vec<bool>,
}

impl Grid {
    /// An obstacle-free grid. `rows * cols` must be at least 1 and at most [`MAX_CELLS`].
    pub fn new(rows: u32, cols: u32) -> Self {
        assert!(rows >= 1 && cols >= 1 && u64::from(rows) * u64::from(cols) <= MAX_CELLS);
        Self {
            rows,
            cols,
            blocked: vec![false; rows as usize * cols as usize],
        }
    }

    /// Number of rows.
    pub fn rows(&self) -> u32 {
        self.rows
    }

    /// Number of columns.
    pub fn cols(&self) -> u32 {
        self.cols
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.blocked.len()
    }

    /// Always false: a grid has at least one cell.
    pub fn is_empty(&self) -> bool {
        self.blocked.is_empty()
    }

    /// The centre cell `[(rows+1) div 2, (cols+1) div 2]`, where the actor starts by default.
    pub fn centre(&self) -> Cell {
        Cell::new(self.rows.div_ceil(2), self.cols.div_ceil(2))
    }

    /// Whether `cell` lies inside the grid.
    pub fn contains(&self, cell: Cell) -> bool {
        (1..=self.rows).contains(&cell.row) && (1..=self.cols).contains(&cell.col)
    }

    /// Row-major index of a cell inside the grid.
    pub fn index(&self, cell: Cell) -> usize {
        debug_assert!(self.contains(cell));
        (cell.row - 1) as usize * self.cols as usize + (cell.col - 1) as usize
    }

    /// The cell at a row-major index.
    pub fn cell(&self, index: usize) -> Cell {
        let cols = self.cols as usize;
        Cell::new((index / cols) as u32 + 1, (index % cols) as u32 + 1)
    }

    /// Whether `cell` is inside the grid and not an obstacle.
    pub fn is_free(&self, cell: Cell) -> bool {
        self.contains(cell) && !self.blocked[self.index(cell)]
    }

    /// Whether each cell is an obstacle, row-major.
    pub fn blocked_cells(&self) -> &[bool] {
        &self.blocked
    }

    /// Whether `cell` (inside the grid) is an obstacle.
    pub fn is_blocked(&self, cell: Cell) -> bool {
        self.contains(cell) && self.blocked[self.index(cell)]
    }

    /// Marks `cell` (inside the grid) as an obstacle or free.
    pub fn set_blocked(&mut self, cell: Cell, blocked: bool) {
        let i = self.index(cell);
        self.blocked[i] = blocked;
    }

    /// The obstacles in row-major order.
    pub fn obstacles(&self) -> impl Iterator<Item = Cell> + '_ {
        self.blocked
            .iter()
            .enumerate()
            .filter(|(_, b)| **b)
            .map(|(i, _)| self.cell(i))
    }

    /// The number of obstacle cells.
    pub fn obstacle_count(&self) -> usize {
        self.blocked.iter().filter(|b| **b).count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn centre_follows_integer_division() {
        assert_eq!(Grid::new(20, 20).centre(), Cell::new(10, 10));
        assert_eq!(Grid::new(21, 5).centre(), Cell::new(11, 3));
        assert_eq!(Grid::new(1, 1).centre(), Cell::new(1, 1));
    }

    #[test]
    fn index_round_trips() {
        let g = Grid::new(7, 13);
        for i in 0..g.len() {
            assert_eq!(g.index(g.cell(i)), i);
        }
        assert_eq!(g.index(Cell::new(1, 1)), 0);
        assert_eq!(g.index(Cell::new(2, 1)), 13);
    }

    #[test]
    fn offsets_stop_at_the_top_left_edge() {
        assert_eq!(Cell::new(1, 1).offset(-1, 0), None);
        assert_eq!(Cell::new(1, 1).offset(0, -1), None);
        assert_eq!(Cell::new(2, 2).offset(-1, -1), Some(Cell::new(1, 1)));
    }

    #[test]
    fn distances() {
        let a = Cell::new(10, 10);
        let b = Cell::new(3, 17);
        assert_eq!(a.chebyshev(b), 7);
        assert!((a.octile(b) - 7.0 * std::f64::consts::SQRT_2).abs() < 1e-12);
        assert!((a.octile(Cell::new(10, 13)) - 3.0).abs() < 1e-12);
    }
}
