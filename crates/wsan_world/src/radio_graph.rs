//! The radio graph of sensors that stand anywhere: who is within radio range of whom (a
//! geometric graph) and which sensors each corner node hears, built over a spatial hash of
//! range-sized buckets, so in time linear in the sensors for a bounded density. Sensors
//! numbered by the grid's cells they stand in (as random drops are) keep no lists: each
//! one's neighbours are found over the cells when asked, the same ones in the same order.

use std::ops::Deref;
use std::sync::Arc;

use crate::CellStarts;

/// Sensors within `range_m` of each other (and of the four corner nodes at the domain's
/// corners), each one's neighbours in increasing sensor order.
#[derive(Clone, Debug)]
pub struct RadioGraph {
    links: Links,
    /// The sensors each corner hears, in increasing order: top-left (0, 0), top-right
    /// (w, 0), bottom-left (0, h), bottom-right (w, h).
    corners: [Vec<u32>; 4],
}

/// How a graph keeps its links.
#[derive(Clone, Debug)]
enum Links {
    /// Adjacency lists, in bucket order: where the neighbours of the sensor `m`-th in it
    /// start in `adj` (`n + 1` entries), and, when that order is not the sensors' own,
    /// where each sensor is in it.
    Listed {
        start: Vec<u32>,
        adj: Vec<u32>,
        places: Option<Vec<u32>>,
    },
    /// Sensors in the cells' order, searched over the cells when asked.
    Cells(Near<'static>),
}

/// Where the sensors stand: lent by the caller, shared, or a table of the search's own.
#[derive(Clone, Debug)]
enum Pts<'a> {
    Lent(&'a [(f64, f64)]),
    Shared(Arc<Vec<(f64, f64)>>),
    Own(Vec<(f64, f64)>),
}

impl Deref for Pts<'_> {
    type Target = [(f64, f64)];

    #[inline]
    fn deref(&self) -> &[(f64, f64)] {
        match self {
            Pts::Lent(p) => p,
            Pts::Shared(p) => p,
            Pts::Own(p) => p,
        }
    }
}

/// A row of buckets with at most this many sensors is searched in this many steps.
const SHORT: usize = 8;

/// For each set of a short row's places (a byte, bit `j` for place `j`), the places in
/// increasing order, and how many there are.
const ORDER: [([u32; SHORT], usize); 1 << SHORT] = {
    let mut table = [([0u32; SHORT], 0usize); 1 << SHORT];
    let mut set = 0;
    while set < 1 << SHORT {
        let mut j = 0;
        while j < SHORT {
            if (set >> j) & 1 == 1 {
                let n = table[set].1;
                table[set].0[n] = j as u32;
                table[set].1 = n + 1;
            }
            j += 1;
        }
        set += 1;
    }
    table
};

/// Within range: at most `range` apart, with a billionth of a billionth of slack so that a
/// neighbour exactly at the range (as on a lattice) is in it.
#[inline]
fn within(a: (f64, f64), b: (f64, f64), r2: f64) -> bool {
    (a.0 - b.0).powi(2) + (a.1 - b.1).powi(2) <= r2
}

/// A spatial hash: the sensors sorted by the bucket of side `side` they stand in.
#[derive(Clone, Debug)]
struct Buckets<'a> {
    side: f64,
    /// Buckets a metre: `1 / side`.
    per: f64,
    cols: usize,
    rows: usize,
    /// Where each bucket's sensors start in `at` (`cols · rows + 1` entries).
    start: Arc<Vec<u32>>,
    /// The sensors in bucket order; `None` when they came in it.
    order: Option<Vec<u32>>,
    /// Where the sensors stand, in bucket order: a bucket's are side by side.
    at: Pts<'a>,
}

impl<'a> Buckets<'a> {
    /// Buckets at least `reach`-wide over a domain `w` × `h`; of side `cells` (the grid's
    /// cell side) when the sensors come in the grid's cell order and a search over them
    /// reads not much more than over the others: then they are taken as they come, and
    /// `known`, where each cell's start, read as it is when it is of these cells.
    fn new(
        pts: Pts<'a>,
        reach: f64,
        (w, h): (f64, f64),
        cells: Option<f64>,
        known: Option<CellStarts>,
    ) -> Self {
        // A bucket at least as wide as the range, and not so many that the empty ones cost
        // more than the sensors.
        let most = (pts.len() * 4).max(16) as f64;
        let side = reach.max((w * h / most).sqrt()).max(f64::MIN_POSITIVE);
        if let Some(l) = cells.filter(|&l| l > 0.0 && l.is_finite()) {
            // The buckets searched meet a square of side 2·reach: on average a square of
            // side 2·reach + `side` of buckets, or 2·reach + `l` of cells.
            let square = |a: f64| a * a;
            let cheap = square(2.0 * reach + l) <= 1.25 * square(2.0 * reach + side);
            let mut b = Buckets::empty(l, (w, h), pts.clone());
            if cheap && b.cols * b.rows <= most as usize {
                // The same cells (a bucket is found by `along`, as `stands_in` finds a
                // cell) and so the same table, if it is of these sensors.
                let same = |k: &CellStarts| {
                    (k.cols as usize, k.rows as usize) == (b.cols, b.rows)
                        && k.start.last().map(|&n| n as usize) == Some(b.at.len())
                };
                if let Some(k) = known.filter(same) {
                    b.start = k.start;
                    return b;
                }
                let keys = b.at.iter().map(|&p| b.key(p));
                if let Some(start) = crate::lists::starts_in_order(b.cols * b.rows, keys) {
                    b.start = Arc::new(start);
                    return b;
                }
            }
        }
        let mut b = Buckets::empty(side, (w, h), pts.clone()).counted();
        let mut at = Vec::clone(&b.start);
        let mut order = vec![0u32; pts.len()];
        let mut placed = vec![(0.0, 0.0); pts.len()];
        for (i, &p) in pts.iter().enumerate() {
            let k = b.key(p);
            order[at[k] as usize] = i as u32;
            placed[at[k] as usize] = p;
            at[k] += 1;
        }
        b.order = Some(order);
        b.at = Pts::Own(placed);
        b
    }

    fn empty(side: f64, (w, h): (f64, f64), at: Pts<'a>) -> Self {
        let cols = ((w / side).ceil() as usize).max(1);
        let rows = ((h / side).ceil() as usize).max(1);
        Buckets {
            side,
            per: 1.0 / side,
            cols,
            rows,
            start: Arc::new(Vec::new()),
            order: None,
            at,
        }
    }

    /// With each bucket's start in `at` once in bucket order.
    fn counted(mut self) -> Self {
        self.start = Arc::new(crate::lists::starts(
            self.cols * self.rows,
            self.at.iter().map(|&p| self.key(p)),
        ));
        self
    }

    fn cell(&self, (x, y): (f64, f64)) -> (usize, usize) {
        use crate::lists::along;
        (
            along(x, self.side, self.cols),
            along(y, self.side, self.rows),
        )
    }

    fn key(&self, p: (f64, f64)) -> usize {
        let (c, r) = self.cell(p);
        r * self.cols + c
    }

    /// The first and last columns and rows of the buckets that meet the square of side
    /// `2 far` about `p`.
    #[inline]
    fn spans(&self, p: (f64, f64), far: f64) -> ((usize, usize), (usize, usize)) {
        let span = |v: f64, last: usize| {
            let lo = ((v - far) * self.per).max(0.0) as usize;
            let hi = ((v + far) * self.per).max(0.0) as usize;
            (lo.min(last), hi.min(last))
        };
        (span(p.0, self.cols - 1), span(p.1, self.rows - 1))
    }

    /// Every sensor in the buckets that meet the square of side `2 far` about `p`, row of
    /// buckets by row: its place in bucket order and where it stands.
    #[inline]
    fn near(&self, p: (f64, f64), far: f64, mut f: impl FnMut(usize, (f64, f64))) {
        let ((c0, c1), (r0, r1)) = self.spans(p, far);
        for rr in r0..=r1 {
            let a = self.start[rr * self.cols + c0] as usize;
            let b = self.start[rr * self.cols + c1 + 1] as usize;
            for (m, &q) in self.at[a..b].iter().enumerate() {
                f(a + m, q);
            }
        }
    }
}

/// The sensors within range of a point, found over the spatial hash.
#[derive(Clone, Debug)]
pub(crate) struct Near<'a> {
    buckets: Buckets<'a>,
    r2: f64,
    /// A distance surely out of range: farther than it by a margin far wider than the
    /// rounding of where a bucket starts.
    far: f64,
}

impl<'a> Near<'a> {
    /// The search over `pts` in a domain `dom` (metres); `cells` the grid's cell side, if
    /// the sensors may come in its cell order.
    pub(crate) fn new(
        pts: &'a [(f64, f64)],
        range_m: f64,
        dom: (f64, f64),
        cells: Option<f64>,
    ) -> Self {
        Self::of(Pts::Lent(pts), range_m, dom, cells, None)
    }

    fn of(
        pts: Pts<'a>,
        range_m: f64,
        dom: (f64, f64),
        cells: Option<f64>,
        known: Option<CellStarts>,
    ) -> Self {
        let buckets = Buckets::new(pts, range_m, dom, cells, known);
        let r2 = range_m * range_m * (1.0 + 1e-12);
        let extent = buckets.side * buckets.cols.max(buckets.rows) as f64;
        Near {
            far: r2.sqrt() * (1.0 + 1e-9) + 1e-9 * extent,
            buckets,
            r2,
        }
    }

    /// Calls `f` with the place in bucket order of every sensor within range of `p` (`p`'s
    /// own among them if it is one), bucket by bucket.
    #[inline]
    pub(crate) fn each(&self, p: (f64, f64), mut f: impl FnMut(usize)) {
        self.buckets.near(p, self.far, |m, q| {
            if within(p, q, self.r2) {
                f(m);
            }
        });
    }

    /// The places in bucket order of the sensors within range of the one `m`-th in it,
    /// but that one, in increasing order: written to `room` (kept between calls, grown when
    /// it must) without a branch to guess, each candidate kept by whether it is in range.
    #[inline]
    pub(crate) fn around<'s>(&self, m: usize, room: &'s mut Vec<u32>) -> &'s [u32] {
        let (b, r2) = (&self.buckets, self.r2);
        let (at, start): (&[(f64, f64)], &[u32]) = (&b.at, &b.start);
        let p = at[m];
        // The buckets that meet the square of side 2 far about `p`: a few more than hold its
        // neighbours, whose distances are tested below.
        let ((c0, c1), (r0, r1)) = b.spans(p, self.far);
        let mut kept = 0;
        for rr in r0..=r1 {
            let row = rr * b.cols;
            let (lo, hi) = (start[row + c0] as usize, start[row + c1 + 1] as usize);
            if lo == hi {
                continue;
            }
            let len = (hi - lo).max(SHORT);
            if room.len() < kept + len {
                room.resize(kept + len, 0);
            }
            let mut n = 0;
            match at.get(lo..lo + SHORT) {
                Some(win) if hi - lo <= SHORT => {
                    // A short row in a fixed number of steps, those past its end masked
                    // off: no branch on where it ends. Which to keep is found first, as
                    // bits (the distances side by side in the vector registers), and the
                    // kept written by a table of where each set bit is.
                    let mut bits = 0u32;
                    for (j, &q) in win.iter().enumerate() {
                        bits |= u32::from(within(p, q, r2)) << j;
                    }
                    let me = m.wrapping_sub(lo);
                    bits &=
                        ((1u32 << (hi - lo)) - 1) & !(u32::from(me < SHORT) << (me & (SHORT - 1)));
                    let (order, count) = &ORDER[bits as usize];
                    let out: &mut [u32] = &mut room[kept..kept + SHORT];
                    for (o, &j) in out.iter_mut().zip(order) {
                        *o = lo as u32 + j;
                    }
                    n = *count;
                }
                _ => {
                    let out = &mut room[kept..kept + len];
                    for (k, &q) in (lo..hi).zip(&at[lo..hi]) {
                        out[n] = k as u32;
                        n += usize::from(within(p, q, r2) & (k != m));
                    }
                }
            }
            kept += n;
        }
        &room[..kept]
    }

    /// How many sensors.
    pub(crate) fn len(&self) -> usize {
        self.buckets.at.len()
    }

    /// Whether bucket order is the sensors' own.
    pub(crate) fn in_order(&self) -> bool {
        self.buckets.order.is_none()
    }

    /// The sensor `m`-th in bucket order.
    #[inline]
    pub(crate) fn sensor(&self, m: usize) -> u32 {
        match &self.buckets.order {
            Some(order) => order[m],
            None => m as u32,
        }
    }
}

impl RadioGraph {
    /// The graph of sensors at `pts` (metres, from the domain's top-left corner) in a domain
    /// `w` × `h` metres, with radio range `range_m`, as adjacency lists.
    pub fn new(pts: &[(f64, f64)], range_m: f64, dom: (f64, f64)) -> Self {
        Self::listed(&Near::new(pts, range_m, dom, None), dom)
    }

    /// [`RadioGraph::new`] of sensors that may come in the order of the cells of side
    /// `cells` they stand in (row-major, as random deployments number them): then the
    /// graph keeps no lists but the positions (shared, not copied) and the cells' starts,
    /// and finds a sensor's neighbours over the cells when asked — the same neighbours in
    /// the same order, for a search of the rows of cells that meet the square of side
    /// 2 · range about it instead of lists of every link built at the start.
    ///
    /// With `lists`, the lists are kept all the same, found by that search once for each
    /// sensor: a run whose sensors each broadcast many times reads a list faster than it
    /// searches. `known` is where each cell's sensors start, if the caller has it (the
    /// world's, [`crate::World::cell_starts`]): shared instead of counted again.
    pub fn shared(
        pts: Arc<Vec<(f64, f64)>>,
        range_m: f64,
        dom: (f64, f64),
        cells: Option<f64>,
        known: Option<CellStarts>,
        lists: bool,
    ) -> Self {
        let near = Near::of(Pts::Shared(pts), range_m, dom, cells, known);
        if !near.in_order() {
            return Self::listed(&near, dom);
        }
        let searched = RadioGraph {
            corners: corners(&near, dom),
            links: Links::Cells(near),
        };
        if !lists {
            return searched;
        }
        // In one pass, each list written once: the sensors' order is the buckets' own.
        let n = searched.sensors();
        let (mut start, mut adj, mut room) = (Vec::with_capacity(n + 1), Vec::new(), Vec::new());
        start.push(0u32);
        for i in 0..n as u32 {
            adj.extend_from_slice(searched.neighbours(i, &mut room));
            assert!(
                adj.len() < u32::MAX as usize,
                "radio links are numbered in 32 bits"
            );
            start.push(adj.len() as u32);
        }
        RadioGraph {
            corners: searched.corners,
            links: Links::Listed {
                start,
                adj,
                places: None,
            },
        }
    }

    /// How many sensors.
    fn sensors(&self) -> usize {
        match &self.links {
            Links::Listed { start, .. } => start.len() - 1,
            Links::Cells(near) => near.len(),
        }
    }

    /// The lists, found by the search.
    fn listed(near: &Near<'_>, dom: (f64, f64)) -> Self {
        RadioGraph {
            corners: corners(near, dom),
            links: Self::found(near),
        }
    }

    /// Every sensor's list, kept in bucket order, so that the search reads each bucket's
    /// positions side by side (and writes each list where the last ended): in two passes
    /// — the degrees, then the lists where the degrees put them, each sorted there — each
    /// in parts at fixed places on every core.
    fn found(near: &Near<'_>) -> Links {
        Self::found_in(near, 1 << 14, crate::par::threads())
    }

    /// [`RadioGraph::found`] in parts of `part` sensors on up to `threads` threads.
    fn found_in(near: &Near<'_>, part: usize, threads: usize) -> Links {
        let n = near.len();
        assert!(n < u32::MAX as usize, "sensors are numbered in 32 bits");
        let cuts: Vec<usize> = (0..n.div_ceil(part)).map(|k| k * part).chain([n]).collect();
        let mut start = vec![0u32; n + 1];
        crate::par::fill(&mut start[1..], &cuts, threads, |k, degrees| {
            let mut room = Vec::new();
            for (d, m) in degrees.iter_mut().zip(cuts[k]..) {
                *d = near.around(m, &mut room).len() as u32;
            }
        });
        let mut links = 0u64;
        for d in &mut start[1..] {
            links += u64::from(*d);
            assert!(
                links < u64::from(u32::MAX),
                "radio links are numbered in 32 bits"
            );
            *d = links as u32;
        }
        let mut adj = vec![0u32; links as usize];
        let at: Vec<usize> = cuts.iter().map(|&m| start[m] as usize).collect();
        crate::par::fill(&mut adj, &at, threads, |k, lists| {
            let (mut room, mut from) = (Vec::new(), 0);
            for m in cuts[k]..cuts[k + 1] {
                let found = near.around(m, &mut room);
                let list = &mut lists[from..from + found.len()];
                for (o, &j) in list.iter_mut().zip(found) {
                    *o = near.sensor(j as usize);
                }
                if !near.in_order() {
                    list.sort_unstable();
                }
                from += found.len();
            }
        });
        let places = (!near.in_order()).then(|| {
            let mut places = vec![0u32; n];
            for m in 0..n {
                places[near.sensor(m) as usize] = m as u32;
            }
            places
        });
        Links::Listed { start, adj, places }
    }

    /// The sensors sensor `i` hears (and that hear it), in increasing order: its list, or,
    /// when they are searched for, written to `room` (kept between calls, grown when it
    /// must) without a branch to guess: each candidate kept by whether it is in range.
    #[inline]
    pub fn neighbours<'s>(&'s self, i: u32, room: &'s mut Vec<u32>) -> &'s [u32] {
        match &self.links {
            Links::Listed { start, adj, places } => {
                let m = places
                    .as_ref()
                    .map_or(i as usize, |p| p[i as usize] as usize);
                &adj[start[m] as usize..start[m + 1] as usize]
            }
            Links::Cells(near) => near.around(i as usize, room),
        }
    }

    /// How many links (each pair once).
    pub fn links(&self) -> usize {
        match &self.links {
            Links::Listed { adj, .. } => adj.len() / 2,
            Links::Cells(_) => {
                let mut room = Vec::new();
                let n = self.sensors() as u32;
                (0..n)
                    .map(|i| self.neighbours(i, &mut room).len())
                    .sum::<usize>()
                    / 2
            }
        }
    }

    /// The sensors corner `k` hears, in increasing order.
    pub fn corner_sensors(&self, k: u8) -> &[u32] {
        &self.corners[k as usize]
    }
}

/// The sensors each corner hears, in increasing order.
fn corners(near: &Near<'_>, (w, h): (f64, f64)) -> [Vec<u32>; 4] {
    [(0.0, 0.0), (w, 0.0), (0.0, h), (w, h)].map(|q| {
        let mut heard = Vec::new();
        near.each(q, |m| heard.push(near.sensor(m)));
        heard.sort_unstable();
        heard
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{Purpose, Streams};

    /// Every pair within range, by brute force.
    fn brute(pts: &[(f64, f64)], range: f64) -> Vec<Vec<u32>> {
        let r2 = range * range * (1.0 + 1e-12);
        (0..pts.len())
            .map(|i| {
                (0..pts.len() as u32)
                    .filter(|&j| j as usize != i && within(pts[i], pts[j as usize], r2))
                    .collect()
            })
            .collect()
    }

    fn random(n: usize, (w, h): (f64, f64), seed: u64) -> Vec<(f64, f64)> {
        let mut d = Streams::new(seed).stream(Purpose::RADIO_LOSS, 0, 0);
        (0..n).map(|_| (d.unit() * w, d.unit() * h)).collect()
    }

    /// `g` is the brute-force graph of `pts`, corners and all.
    fn is_brute(g: &RadioGraph, pts: &[(f64, f64)], range: f64, dom: (f64, f64)) {
        let want = brute(pts, range);
        // Written to a room kept from the sensor before (and not empty at first).
        let mut room = vec![7; 3];
        for (i, w) in want.iter().enumerate() {
            let i = i as u32;
            assert_eq!(g.neighbours(i, &mut room), w.as_slice(), "sensor {i}");
        }
        assert_eq!(g.links() * 2, want.iter().map(Vec::len).sum::<usize>());
        for (k, q) in [(0.0, 0.0), (dom.0, 0.0), (0.0, dom.1), dom]
            .into_iter()
            .enumerate()
        {
            let heard: Vec<u32> = (0..pts.len() as u32)
                .filter(|&j| within(q, pts[j as usize], range * range * (1.0 + 1e-12)))
                .collect();
            assert_eq!(g.corner_sensors(k as u8), heard.as_slice(), "corner {k}");
        }
    }

    #[test]
    fn the_graph_is_every_pair_within_range() {
        for (n, range, seed) in [(300, 15.0, 1), (500, 4.0, 2), (50, 300.0, 3), (1, 5.0, 4)] {
            let dom = (200.0, 120.0);
            let pts = random(n, dom, seed);
            is_brute(&RadioGraph::new(&pts, range, dom), &pts, range, dom);
            // Not in cell order: listed over buckets of their own, the same graph.
            assert!(!Near::new(&pts, range, dom, Some(10.0)).in_order() || n == 1);
            for lists in [false, true] {
                let g =
                    RadioGraph::shared(Arc::new(pts.clone()), range, dom, Some(10.0), None, lists);
                assert!(matches!(g.links, Links::Listed { .. }) || n == 1);
                is_brute(&g, &pts, range, dom);
            }
        }
    }

    #[test]
    fn sensors_in_cell_order_are_searched_over_the_cells_for_the_same_graph() {
        let dom = (200.0, 120.0);
        for (dom, n, range, seed) in [
            (dom, 240, 15.0, 5),
            (dom, 2000, 16.0, 6),
            (dom, 400, 10.0, 7),
            (dom, 900, 45.0, 9),
            // Two cells wide: a short row's window runs on into the next row's sensors,
            // in range, which only the row's end keeps out.
            ((20.0, 120.0), 60, 16.0, 10),
        ] {
            // Numbered by the 10 m cell they stand in, row-major, as random drops are.
            let mut pts = random(n, dom, seed);
            let (rows, cols) = ((dom.1 / 10.0) as u32, (dom.0 / 10.0) as u32);
            pts.sort_by_key(|&p| crate::stands_in(p, 10.0, rows, cols));
            let g = RadioGraph::shared(Arc::new(pts.clone()), range, dom, Some(10.0), None, false);
            assert!(
                matches!(g.links, Links::Cells(_)),
                "{n} sensors, range {range}"
            );
            is_brute(&g, &pts, range, dom);
            // Listed all the same, by the same search: the same graph.
            let g = RadioGraph::shared(Arc::new(pts.clone()), range, dom, Some(10.0), None, true);
            assert!(matches!(g.links, Links::Listed { .. }));
            is_brute(&g, &pts, range, dom);
        }
        // Cells much wider than the range read too many: listed over buckets of their own.
        let mut pts = random(3000, dom, 8);
        pts.sort_by_key(|&p| crate::stands_in(p, 40.0, 3, 5));
        let g = RadioGraph::shared(Arc::new(pts.clone()), 5.0, dom, Some(40.0), None, false);
        assert!(matches!(g.links, Links::Listed { .. }));
        is_brute(&g, &pts, 5.0, dom);
    }

    #[test]
    fn lists_found_in_parts_on_many_threads_are_the_graph() {
        let dom = (200.0, 120.0);
        let (rows, cols) = (12, 20);
        for (n, range, seed) in [(2000, 16.0, 11), (700, 30.0, 12), (5, 16.0, 13)] {
            let drawn = random(n, dom, seed);
            let mut in_cells = drawn.clone();
            in_cells.sort_by_key(|&p| crate::stands_in(p, 10.0, rows, cols));
            // Sensors in cell order (listed in theirs) and in the order drawn (listed in
            // bucket order), cut in parts at and off the rows' ends.
            for (pts, in_order) in [(in_cells, n >= 100), (drawn, false)] {
                let near = Near::new(&pts, range, dom, Some(10.0));
                assert_eq!(near.in_order(), in_order, "{n} sensors");
                for (part, threads) in [(7, 1), (7, 3), (64, 2), (1, 2), (n + 1, 2)] {
                    let g = RadioGraph {
                        links: RadioGraph::found_in(&near, part, threads),
                        corners: corners(&near, dom),
                    };
                    assert!(matches!(g.links, Links::Listed { .. }));
                    is_brute(&g, &pts, range, dom);
                }
            }
        }
    }

    #[test]
    fn a_lattice_at_exactly_the_range_links_its_neighbours() {
        // Sensors 10 m apart with a range of 10 m: four neighbours each inside, none across.
        let pts: Vec<(f64, f64)> = (0..25)
            .map(|i| (f64::from(i % 5) * 10.0 + 5.0, f64::from(i / 5) * 10.0 + 5.0))
            .collect();
        let g = RadioGraph::new(&pts, 10.0, (50.0, 50.0));
        let mut room = Vec::new();
        assert_eq!(g.neighbours(12, &mut room), [7, 11, 13, 17]);
        assert_eq!(g.neighbours(0, &mut room), [1, 5]);
        assert_eq!(g.links(), 40);
        // The corners stand sqrt(50) = 7.07 m from the corner sensors.
        assert_eq!(g.corner_sensors(3), &[24]);
    }
}
