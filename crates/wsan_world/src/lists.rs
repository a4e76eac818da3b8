//! Lists of items by key in one table (a counting sort): the sensors standing in each cell,
//! buckets of a spatial hash.

/// Which of `n` strips of width `l` a coordinate `v` (metres) falls in: the one that holds
/// it, one on a shared edge in the later strip, one past either end in the strip there. The
/// rows and columns of [`crate::stands_in`], and the buckets of a spatial hash over cells.
#[inline]
pub(crate) fn along(v: f64, l: f64, n: usize) -> usize {
    ((v / l).max(0.0) as usize).min(n - 1)
}

/// Where each of `lists` lists starts when the items, of the lists `keys` name in turn, are
/// sorted by list: the counts, added up (one more entry than lists, the last the items').
pub(crate) fn starts(lists: usize, keys: impl IntoIterator<Item = usize>) -> Vec<u32> {
    let mut start = vec![0u32; lists + 1];
    for k in keys {
        start[k + 1] += 1;
    }
    for k in 0..lists {
        start[k + 1] += start[k];
    }
    start
}

/// [`starts`] when the keys come in increasing order (the items already sorted by list),
/// in the one pass that checks it; `None` at the first key below the one before.
pub(crate) fn starts_in_order(
    lists: usize,
    keys: impl IntoIterator<Item = usize>,
) -> Option<Vec<u32>> {
    let mut start = vec![0u32; lists + 1];
    let mut last = 0;
    for k in keys {
        if k < last {
            return None;
        }
        start[k + 1] += 1;
        last = k;
    }
    for k in 0..lists {
        start[k + 1] += start[k];
    }
    Some(start)
}

/// Where each cell's sensors start, of sensors numbered by the cell they stand in
/// (row-major): cell `c`'s are `start[c]..start[c + 1]` (`rows · cols + 1` entries), one
/// table shared by whoever looks sensors up by cell.
#[derive(Clone, Debug, PartialEq)]
pub struct CellStarts {
    /// The grid's rows.
    pub rows: u32,
    /// The grid's columns.
    pub cols: u32,
    /// Where each cell's sensors start, and after the last the sensors' count.
    pub start: std::sync::Arc<Vec<u32>>,
}

/// A list of items (sensors) per cell, each in the order given, in one table.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Lists {
    start: Vec<u32>,
    items: Vec<u32>,
}

impl Lists {
    /// The lists of the items 0, 1, … by their cells, `cells[i]` item `i`'s, each list in
    /// increasing order.
    pub fn of(lists: usize, cells: &[u32]) -> Lists {
        let start = starts(lists, cells.iter().map(|&c| c as usize));
        let mut next = start.clone();
        let mut items = vec![0u32; cells.len()];
        for (i, &c) in cells.iter().enumerate() {
            let at = &mut next[c as usize];
            items[*at as usize] = i as u32;
            *at += 1;
        }
        Lists { start, items }
    }

    /// Cell `c`'s list.
    #[inline]
    pub fn of_cell(&self, c: u32) -> &[u32] {
        let (a, b) = (self.start[c as usize], self.start[c as usize + 1]);
        &self.items[a as usize..b as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_in_order_are_counted_in_the_pass_that_checks_them() {
        let keys = [0, 0, 2, 2, 2, 3];
        assert_eq!(starts_in_order(5, keys), Some(starts(5, keys)));
        assert_eq!(starts(5, keys), [0, 2, 2, 5, 6, 6]);
        assert_eq!(starts_in_order(5, [0, 2, 1, 3]), None);
        assert_eq!(starts_in_order(2, []), Some(vec![0, 0, 0]));
    }
}
