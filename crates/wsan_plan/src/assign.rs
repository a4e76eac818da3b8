//! Minimum-cost assignment of actors to fires: `pathfinding`'s Kuhn–Munkres (the Hungarian
//! method) on exact fixed-point costs, with pairs that cannot be served kept apart.
//!
//! ```
//! use wsan_plan::assign::assign;
//! // Two actors, two fires: crossing over costs 2 + 2, keeping straight 1 + 1.
//! let costs = vec![vec![Some(1), Some(2)], vec![Some(2), Some(1)]];
//! assert_eq!(assign(&costs), vec![Some(0), Some(1)]);
//! ```

use pathfinding::kuhn_munkres::kuhn_munkres_min;
use pathfinding::matrix::Matrix;

/// For each row (an actor) of `costs` (`costs[r][c]`: the cost of actor `r` serving fire `c`,
/// `None` when it cannot reach it), the column it serves, or `None`. Each column goes to at
/// most one row. The assignment serves as many pairs as can be served, and among those has
/// the least total cost; with ties, the one Kuhn–Munkres finds first, which depends only on
/// the matrix. Rows must all have the same length.
pub fn assign(costs: &[Vec<Option<u64>>]) -> Vec<Option<usize>> {
    let rows = costs.len();
    let cols = costs.first().map_or(0, Vec::len);
    if rows == 0 || cols == 0 {
        return vec![None; rows];
    }
    debug_assert!(costs.iter().all(|r| r.len() == cols));
    // A pair that cannot be served costs more than any assignment of servable ones, so the
    // solver serves as many as it can first. Costs are u64, so at most min(rows, cols)
    // of them sum below 2^64 · 2^32; i128 holds that with room.
    let big: i128 = 1 << 100;
    let at = |r: usize, c: usize| costs[r][c].map_or(big, i128::from);
    // Kuhn–Munkres wants no more rows than columns: transpose when fires are fewer.
    let mut served = vec![None; rows];
    if rows <= cols {
        let m = Matrix::from_fn(rows, cols, |(r, c)| at(r, c));
        let (_, cols_of) = kuhn_munkres_min(&m);
        for (r, c) in cols_of.into_iter().enumerate() {
            if costs[r][c].is_some() {
                served[r] = Some(c);
            }
        }
    } else {
        let m = Matrix::from_fn(cols, rows, |(c, r)| at(r, c));
        let (_, rows_of) = kuhn_munkres_min(&m);
        for (c, r) in rows_of.into_iter().enumerate() {
            if costs[r][c].is_some() {
                served[r] = Some(c);
            }
        }
    }
    served
}

/// The total cost of an assignment.
pub fn total(costs: &[Vec<Option<u64>>], served: &[Option<usize>]) -> u128 {
    served
        .iter()
        .enumerate()
        .filter_map(|(r, c)| c.and_then(|c| costs[r][c]))
        .map(u128::from)
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Every way of serving: the best (most pairs, then least cost) by trying them all.
    fn brute(costs: &[Vec<Option<u64>>]) -> (usize, u128) {
        fn go(
            costs: &[Vec<Option<u64>>],
            r: usize,
            used: &mut Vec<bool>,
            n: usize,
            sum: u128,
            best: &mut (usize, u128),
        ) {
            if r == costs.len() {
                if n > best.0 || (n == best.0 && sum < best.1) {
                    *best = (n, sum);
                }
                return;
            }
            go(costs, r + 1, used, n, sum, best);
            for c in 0..used.len() {
                if let (false, Some(k)) = (used[c], costs[r][c]) {
                    used[c] = true;
                    go(costs, r + 1, used, n + 1, sum + u128::from(k), best);
                    used[c] = false;
                }
            }
        }
        let mut best = (0, u128::MAX);
        let cols = costs.first().map_or(0, Vec::len);
        go(costs, 0, &mut vec![false; cols], 0, 0, &mut best);
        if best.0 == 0 {
            best.1 = 0;
        }
        best
    }

    proptest! {
        #[test]
        fn equals_brute_force(
            rows in 1usize..6,
            cols in 1usize..6,
            cells in proptest::collection::vec(proptest::option::weighted(0.85, 0u64..5_000_000_000_000), 36),
        ) {
            let costs: Vec<Vec<Option<u64>>> =
                (0..rows).map(|r| (0..cols).map(|c| cells[r * 6 + c]).collect()).collect();
            let served = assign(&costs);
            let mut used = vec![false; cols];
            for c in served.iter().flatten() {
                prop_assert!(!used[*c], "column {c} served twice");
                used[*c] = true;
            }
            let n = served.iter().flatten().count();
            prop_assert_eq!((n, total(&costs, &served)), brute(&costs));
        }
    }

    #[test]
    fn unreachable_pairs_are_never_served() {
        let costs = vec![vec![None, None], vec![Some(5), None]];
        assert_eq!(assign(&costs), vec![None, Some(0)]);
    }
}
