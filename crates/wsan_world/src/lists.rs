//! Lists of items by key in one table (a counting sort): the sensors standing in each cell,
//! buckets of a spatial hash.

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
