//! The paper's eight directions, numbered anticlockwise from up-right.

use wsan_model::Cell;

/// One of the eight directions, `1..=8` as the paper's `direction` procedure returns them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Direction(u8);

impl Direction {
    /// All eight, in the paper's order.
    pub const ALL: [Direction; 8] = [
        Direction(1),
        Direction(2),
        Direction(3),
        Direction(4),
        Direction(5),
        Direction(6),
        Direction(7),
        Direction(8),
    ];

    /// The direction numbered `d` (1..=8).
    pub fn new(d: u8) -> Option<Direction> {
        (1..=8).contains(&d).then_some(Direction(d))
    }

    /// Its number, 1..=8.
    pub fn number(self) -> u8 {
        self.0
    }

    /// The change of `[row, col]` of one step.
    pub fn offset(self) -> (i32, i32) {
        match self.0 {
            1 => (-1, 1),
            2 => (-1, 0),
            3 => (-1, -1),
            4 => (0, -1),
            5 => (1, -1),
            6 => (1, 0),
            7 => (1, 1),
            _ => (0, 1),
        }
    }

    /// The paper's name.
    pub fn name(self) -> &'static str {
        [
            "up-right",
            "up",
            "up-left",
            "left",
            "down-left",
            "down",
            "down-right",
            "right",
        ][self.0 as usize - 1]
    }

    /// The direction `k` steps further anticlockwise (wrapping 8 → 1).
    pub fn turned(self, k: u8) -> Direction {
        Direction((self.0 - 1 + k) % 8 + 1)
    }

    /// Whether a step in this direction is diagonal.
    pub fn is_diagonal(self) -> bool {
        self.0 % 2 == 1
    }

    /// The direction of a single 8-connected step from `a` to `b`, if it is one.
    pub fn of_step(a: Cell, b: Cell) -> Option<Direction> {
        let d = (b.row as i64 - a.row as i64, b.col as i64 - a.col as i64);
        Direction::ALL.into_iter().find(|dir| {
            let (dr, dc) = dir.offset();
            (i64::from(dr), i64::from(dc)) == d
        })
    }

    /// Turns of 45° between two headings (0..=4).
    pub fn turns_to(self, other: Direction) -> u8 {
        let d = (i16::from(self.0) - i16::from(other.0)).unsigned_abs() as u8;
        d.min(8 - d)
    }

    /// The paper's `direction(s, g)` with `dx = row_s − row_g`, `dy = col_s − col_g`;
    /// `None` when `s = g`.
    pub fn toward(s: Cell, g: Cell) -> Option<Direction> {
        use std::cmp::Ordering::{Equal, Greater, Less};
        let dx = s.row.cmp(&g.row);
        let dy = s.col.cmp(&g.col);
        let d = match (dx, dy) {
            (Greater, Less) => 1,
            (Greater, Equal) => 2,
            (Greater, Greater) => 3,
            (Equal, Greater) => 4,
            (Less, Greater) => 5,
            (Less, Equal) => 6,
            (Less, Less) => 7,
            (Equal, Less) => 8,
            (Equal, Equal) => return None,
        };
        Some(Direction(d))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_direction_case_of_the_table() {
        let s = Cell::new(10, 10);
        let cases = [
            (Cell::new(5, 15), 1, (-1, 1)),
            (Cell::new(5, 10), 2, (-1, 0)),
            (Cell::new(5, 5), 3, (-1, -1)),
            (Cell::new(10, 5), 4, (0, -1)),
            (Cell::new(15, 5), 5, (1, -1)),
            (Cell::new(15, 10), 6, (1, 0)),
            (Cell::new(15, 15), 7, (1, 1)),
            (Cell::new(10, 15), 8, (0, 1)),
        ];
        for (g, d, off) in cases {
            let dir = Direction::toward(s, g).expect("s != g");
            assert_eq!(dir.number(), d, "toward {g}");
            assert_eq!(dir.offset(), off, "offset of {d}");
            let (dr, dc) = off;
            let next = s.offset(dr, dc).expect("inside");
            assert!(
                next.chebyshev(g) < s.chebyshev(g),
                "direction {d} must move toward the goal"
            );
        }
        assert_eq!(Direction::toward(s, s), None);
    }

    #[test]
    fn erratum_rows_6_and_8_down_left_and_down_right() {
        // The paper's table calls dx<0, dy>0 "Diagonal Down Right"; it must move down-left.
        let d = Direction::toward(Cell::new(1, 5), Cell::new(4, 2)).expect("differs");
        assert_eq!(
            (d.number(), d.name(), d.offset()),
            (5, "down-left", (1, -1))
        );
        let d = Direction::toward(Cell::new(1, 1), Cell::new(4, 4)).expect("differs");
        assert_eq!(
            (d.number(), d.name(), d.offset()),
            (7, "down-right", (1, 1))
        );
    }

    #[test]
    fn erratum_move_left_tests_dy_positive() {
        // The obstacle-free algorithm tests (dx = 0, dy < 0) twice; the second is Left, dy > 0.
        let d = Direction::toward(Cell::new(3, 9), Cell::new(3, 2)).expect("differs");
        assert_eq!((d.number(), d.name()), (4, "left"));
        let d = Direction::toward(Cell::new(3, 2), Cell::new(3, 9)).expect("differs");
        assert_eq!((d.number(), d.name()), (8, "right"));
    }

    #[test]
    fn turning_wraps_anticlockwise() {
        assert_eq!(Direction(8).turned(1), Direction(1));
        assert_eq!(Direction(3).turned(7), Direction(2));
        assert_eq!(Direction(1).turns_to(Direction(5)), 4);
        assert_eq!(Direction(1).turns_to(Direction(8)), 1);
        assert_eq!(Direction(2).turns_to(Direction(2)), 0);
    }
}
