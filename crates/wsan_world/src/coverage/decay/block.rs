//! Parts of sensors crowded where they stand in a deployment sparse on the whole (a road, a
//! river bank, a drop along a line), where buckets sized by the mean hold a hundred each:
//! a part would be cut by every one of some 300 neighbours within 2r though only its few
//! nearest shape it. A crowded bucket's parts are found ring by ring as where the whole
//! deployment is crowded ([`super::rings`]), over small buckets of about two sensors laid
//! on the bucket and the eight round it — every sensor within 2r of one in it — once for
//! all the bucket's sensors, and each part keeps how far it reaches, so that a death finds
//! again only the parts it cut (10⁶ in a 100 m strip: a death among them 38 µs, against
//! 306 µs finding all some 300 within 2r again). Each ring is cut by in the order its
//! sensors lie: the rings near the centre shrink the part to its few nearest, after which
//! the rest are passed over, and sorting each ring's few cost more than the cuts it saved
//! (10⁶ sensors in a 100 m strip: `wsan coverage` 2.1 s against 2.4 s).

use super::super::clip::{Clip, Near, Reach};
use super::rings::{by_rings, ring_runs, Ring};
use super::Decay;
use crate::lists::along;

/// A bucket (2r wide) holding more sensors than this has its parts found over small
/// buckets of its own. 10⁶ sensors crowded in a 100 m strip across 10 km, a hundred to a
/// bucket: `wsan coverage` 3.4 s against 5.0 s by cutting with every neighbour.
pub(super) const LOCAL: usize = 16;

/// The live sensors of a bucket and the eight round it, in small buckets.
#[derive(Clone, Debug, Default)]
pub(super) struct Block {
    /// The bucket it was laid on, while that stands.
    of: Option<usize>,
    /// The top-left corner of its first small bucket, their side, how many across and
    /// down.
    corner: (f64, f64),
    side: f64,
    columns: usize,
    rows: usize,
    /// Where each small bucket (row-major) starts in `near`.
    start: Vec<u32>,
    /// The sensors, small bucket by small bucket, each in bucket order.
    near: Vec<Near>,
    gathered: Vec<Near>,
}

impl Block {
    /// Lays the small buckets on bucket `b` of `d` and the eight round it, unless they are
    /// laid there already.
    pub(super) fn lay(&mut self, d: &Decay, b: usize) {
        if self.of == Some(b) {
            return;
        }
        self.of = Some(b);
        let (bc, br) = (b % d.columns, b / d.columns);
        let (c0, c1) = (bc.saturating_sub(1), (bc + 1).min(d.columns - 1));
        let (r0, r1) = (br.saturating_sub(1), (br + 1).min(d.rows - 1));
        self.gathered.clear();
        for row in r0..=r1 {
            let a = d.start[row * d.columns + c0] as usize;
            let e = d.start[row * d.columns + c1 + 1] as usize;
            let live = (a..e).filter(|&m| d.live[m]);
            self.gathered.extend(live.map(|m| Near {
                k: m as u32,
                at: d.at[m],
            }));
        }
        let (x0, y0) = (
            d.window.0 + c0 as f64 * d.side,
            d.window.1 + r0 as f64 * d.side,
        );
        let (w, h) = ((c1 + 1 - c0) as f64 * d.side, (r1 + 1 - r0) as f64 * d.side);
        let n = self.gathered.len().max(1);
        self.corner = (x0, y0);
        self.side = (2.0 * w * h / n as f64).sqrt().max(f64::MIN_POSITIVE);
        self.columns = ((w / self.side).ceil() as usize).max(1);
        self.rows = ((h / self.side).ceil() as usize).max(1);
        let keys = self.gathered.iter().map(|n| self.small(n.at));
        self.start = crate::lists::starts(self.columns * self.rows, keys);
        // Each small bucket's sensors in the order gathered: bucket order.
        let mut fill = self.start.clone();
        self.near.clear();
        self.near.resize(
            self.gathered.len(),
            Near {
                k: 0,
                at: (0.0, 0.0),
            },
        );
        for n in &self.gathered {
            let s = &mut fill[self.small(n.at)];
            self.near[*s as usize] = *n;
            *s += 1;
        }
    }

    /// Forgets where it was laid (a sensor in it died).
    pub(super) fn forget(&mut self) {
        self.of = None;
    }

    /// The small bucket (column, row) a point of the block falls in.
    fn cell(&self, (x, y): (f64, f64)) -> (usize, usize) {
        (
            along(x - self.corner.0, self.side, self.columns),
            along(y - self.corner.1, self.side, self.rows),
        )
    }

    fn small(&self, p: (f64, f64)) -> usize {
        let (c, r) = self.cell(p);
        r * self.columns + c
    }

    /// The part of `d`'s sensor `k`-th in bucket order, which stands in the bucket the
    /// block is laid on, and its reach² (r² where it is nothing, as the parts found ring by
    /// ring keep it): its live neighbours taken ring of small buckets by ring until none
    /// farther off can cut it (or the block's sensors are all taken: those beyond are
    /// farther than 2r).
    pub(super) fn part(&self, d: &Decay, k: usize, cut: &mut Clip) -> (f64, f64) {
        let (p, r) = (d.at[k], d.r);
        let r2 = r * r;
        let home = self.cell(p);
        by_rings(cut, p, (r, d.window, self.side), |cut, rho, reach2| {
            let mut gone = false;
            let on = ring_runs(home, rho, (self.columns, self.rows), |row, c0, c1| {
                let a = self.start[row * self.columns + c0] as usize;
                let b = self.start[row * self.columns + c1 + 1] as usize;
                for n in &self.near[a..b] {
                    let d2 = (n.at.0 - p.0).powi(2) + (n.at.1 - p.1).powi(2);
                    if !gone && n.k as usize != k && d2 < 4.0 * r2 {
                        gone = cut.cut_reaching(k as u32, p, (d2, n), r2, reach2) == Reach::Nothing;
                    }
                }
            });
            match (gone, on) {
                (true, _) => Ring::Nothing,
                (false, true) => Ring::Cut,
                (false, false) => Ring::Off,
            }
        })
    }
}
