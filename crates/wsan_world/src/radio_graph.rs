//! The radio graph of sensors that stand anywhere: who is within radio range of whom (a
//! geometric graph) and which sensors each corner node hears, built over a spatial hash of
//! range-sized buckets, so in time linear in the sensors for a bounded density.

/// Sensors within `range_m` of each other (and of the four corner nodes at the domain's
/// corners), as adjacency lists in increasing sensor order.
#[derive(Clone, Debug)]
pub struct RadioGraph {
    /// Where sensor `i`'s neighbours start in `adj` (`n + 1` entries).
    start: Vec<u32>,
    adj: Vec<u32>,
    /// The sensors each corner hears, in increasing order: top-left (0, 0), top-right
    /// (w, 0), bottom-left (0, h), bottom-right (w, h).
    corners: [Vec<u32>; 4],
}

/// Within range: at most `range` apart, with a billionth of a billionth of slack so that a
/// neighbour exactly at the range (as on a lattice) is in it.
#[inline]
fn within(a: (f64, f64), b: (f64, f64), r2: f64) -> bool {
    (a.0 - b.0).powi(2) + (a.1 - b.1).powi(2) <= r2
}

/// A spatial hash: the sensors sorted by the bucket of side `side` they stand in.
struct Buckets {
    side: f64,
    cols: usize,
    rows: usize,
    /// Where each bucket's sensors start in `order` (`cols · rows + 1` entries).
    start: Vec<u32>,
    order: Vec<u32>,
    /// Where the sensors of `order` stand, in its order: a bucket's are side by side.
    at: Vec<(f64, f64)>,
}

impl Buckets {
    fn new(pts: &[(f64, f64)], side: f64, (w, h): (f64, f64)) -> Self {
        // A bucket at least as wide as the range, and not so many that the empty ones cost
        // more than the sensors.
        let most = (pts.len() * 4).max(16) as f64;
        let side = side.max((w * h / most).sqrt()).max(f64::MIN_POSITIVE);
        let cols = ((w / side).ceil() as usize).max(1);
        let rows = ((h / side).ceil() as usize).max(1);
        let mut b = Buckets {
            side,
            cols,
            rows,
            start: vec![0; cols * rows + 1],
            order: vec![0; pts.len()],
            at: vec![(0.0, 0.0); pts.len()],
        };
        for &p in pts {
            let k = b.key(p);
            b.start[k + 1] += 1;
        }
        for k in 0..cols * rows {
            b.start[k + 1] += b.start[k];
        }
        let mut at = b.start.clone();
        for (i, &p) in pts.iter().enumerate() {
            let k = b.key(p);
            b.order[at[k] as usize] = i as u32;
            b.at[at[k] as usize] = p;
            at[k] += 1;
        }
        b
    }

    fn cell(&self, (x, y): (f64, f64)) -> (usize, usize) {
        let c = ((x / self.side).max(0.0) as usize).min(self.cols - 1);
        let r = ((y / self.side).max(0.0) as usize).min(self.rows - 1);
        (c, r)
    }

    fn key(&self, p: (f64, f64)) -> usize {
        let (c, r) = self.cell(p);
        r * self.cols + c
    }

    /// Every sensor in the buckets within `reach` of `p`'s (by bucket), bucket by bucket:
    /// its place in bucket order and where it stands.
    #[inline]
    fn near(&self, p: (f64, f64), reach: usize, mut f: impl FnMut(usize, (f64, f64))) {
        let (c, r) = self.cell(p);
        let (c0, c1) = (c.saturating_sub(reach), (c + reach).min(self.cols - 1));
        for rr in r.saturating_sub(reach)..=(r + reach).min(self.rows - 1) {
            let a = self.start[rr * self.cols + c0] as usize;
            let b = self.start[rr * self.cols + c1 + 1] as usize;
            for (m, &q) in self.at[a..b].iter().enumerate() {
                f(a + m, q);
            }
        }
    }
}

/// The sensors within range of a point, found over the spatial hash.
pub(crate) struct Near {
    buckets: Buckets,
    reach: usize,
    r2: f64,
}

impl Near {
    pub(crate) fn new(pts: &[(f64, f64)], range_m: f64, dom: (f64, f64)) -> Self {
        let buckets = Buckets::new(pts, range_m, dom);
        Near {
            reach: (range_m / buckets.side).ceil() as usize,
            buckets,
            r2: range_m * range_m * (1.0 + 1e-12),
        }
    }

    /// Calls `f` with the place in bucket order of every sensor within range of `p` (`p`'s
    /// own among them if it is one), bucket by bucket.
    #[inline]
    pub(crate) fn each(&self, p: (f64, f64), mut f: impl FnMut(usize)) {
        self.buckets.near(p, self.reach, |m, q| {
            if within(p, q, self.r2) {
                f(m);
            }
        });
    }

    /// How many sensors.
    pub(crate) fn len(&self) -> usize {
        self.buckets.order.len()
    }

    /// Where the sensor `m`-th in bucket order stands.
    #[inline]
    pub(crate) fn at(&self, m: usize) -> (f64, f64) {
        self.buckets.at[m]
    }

    /// The sensor `m`-th in bucket order.
    #[inline]
    pub(crate) fn sensor(&self, m: usize) -> u32 {
        self.buckets.order[m]
    }
}

impl RadioGraph {
    /// The graph of sensors at `pts` (metres, from the domain's top-left corner) in a domain
    /// `w` × `h` metres, with radio range `range_m`.
    pub fn new(pts: &[(f64, f64)], range_m: f64, (w, h): (f64, f64)) -> Self {
        assert!(
            pts.len() < u32::MAX as usize,
            "sensors are numbered in 32 bits"
        );
        let near = Near::new(pts, range_m, (w, h));
        // Two passes in bucket order, so that the search reads each bucket's positions side
        // by side: the degrees, then the lists, each sorted where it lands.
        let n = pts.len();
        let mut start = vec![0u32; n + 1];
        for m in 0..n {
            let mut degree = 0u32;
            near.each(near.at(m), |k| degree += u32::from(k != m));
            start[near.sensor(m) as usize + 1] = degree;
        }
        let mut links = 0u64;
        for i in 0..n {
            links += u64::from(start[i + 1]);
            assert!(
                links < u64::from(u32::MAX),
                "radio links are numbered in 32 bits"
            );
            start[i + 1] = links as u32;
        }
        let mut adj = vec![0u32; links as usize];
        for m in 0..n {
            let i = near.sensor(m) as usize;
            let mut at = start[i] as usize;
            near.each(near.at(m), |k| {
                if k != m {
                    adj[at] = near.sensor(k);
                    at += 1;
                }
            });
            adj[start[i] as usize..at].sort_unstable();
        }
        let corners = [(0.0, 0.0), (w, 0.0), (0.0, h), (w, h)].map(|q| {
            let mut heard = Vec::new();
            near.each(q, |m| heard.push(near.sensor(m)));
            heard.sort_unstable();
            heard
        });
        RadioGraph {
            start,
            adj,
            corners,
        }
    }

    /// The sensors sensor `i` hears (and that hear it), in increasing order.
    #[inline]
    pub fn neighbours(&self, i: u32) -> &[u32] {
        let (a, b) = (self.start[i as usize], self.start[i as usize + 1]);
        &self.adj[a as usize..b as usize]
    }

    /// How many links (each pair once).
    pub fn links(&self) -> usize {
        self.adj.len() / 2
    }

    /// The sensors corner `k` hears, in increasing order.
    pub fn corner_sensors(&self, k: u8) -> &[u32] {
        &self.corners[k as usize]
    }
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

    #[test]
    fn the_graph_is_every_pair_within_range() {
        for (n, range, seed) in [(300, 15.0, 1), (500, 4.0, 2), (50, 300.0, 3), (1, 5.0, 4)] {
            let dom = (200.0, 120.0);
            let pts = random(n, dom, seed);
            let g = RadioGraph::new(&pts, range, dom);
            let want = brute(&pts, range);
            for (i, w) in want.iter().enumerate() {
                assert_eq!(g.neighbours(i as u32), w.as_slice(), "sensor {i} of {n}");
            }
            assert_eq!(g.links() * 2, want.iter().map(Vec::len).sum::<usize>());
            for (k, q) in [(0.0, 0.0), (dom.0, 0.0), (0.0, dom.1), dom]
                .into_iter()
                .enumerate()
            {
                let heard: Vec<u32> = (0..n as u32)
                    .filter(|&j| within(q, pts[j as usize], range * range * (1.0 + 1e-12)))
                    .collect();
                assert_eq!(g.corner_sensors(k as u8), heard.as_slice(), "corner {k}");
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
        assert_eq!(g.neighbours(12), &[7, 11, 13, 17]);
        assert_eq!(g.neighbours(0), &[1, 5]);
        assert_eq!(g.links(), 40);
        // The corners stand sqrt(50) = 7.07 m from the corner sensors.
        assert_eq!(g.corner_sensors(3), &[24]);
    }
}
