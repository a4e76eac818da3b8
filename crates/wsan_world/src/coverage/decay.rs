//! The ground live sensors cover, exactly, kept up to date one death at a time.
//!
//! The discs are all of radius r, so a point any disc covers is covered by its nearest
//! sensor's: the union of the discs is the union of each disc cut to its sensor's Voronoi
//! cell, and those parts do not overlap. A sensor's part is its disc within the convex
//! polygon its own square, the window and the bisectors with its neighbours within 2r leave
//! (a sensor farther off cannot be nearer than r to any point of the disc), and its area is
//! found by a walk along the polygon: the triangles its stretches inside the circle make
//! with the centre, and the sectors its stretches outside span, each from one `atan2`:
//! exact up to rounding, whatever the deployment. When a sensor dies only the parts of its
//! neighbours within 2r change. Where the range is long beside the spacing, the parts are
//! found nearest neighbour first ([`rings`]), in time that does not grow with the range.
//! Where no bucket is crowded and every sensor stands in the window, each sensor's share of
//! the rim of the ground covered stands in for its part ([`rim`]): it too changes only
//! when a neighbour within 2r dies, and the shares sum to the same ground, found with a
//! square root a neighbour and an `atan2` an arc left uncovered instead of a polygon cut
//! by each neighbour and walked.

use std::sync::Arc;

use super::clip::{Clip, Near, Reach, SLACK};
use super::*;

mod block;
mod parts;
mod pending;
mod rim;
mod rings;
use block::{Block, LOCAL};
use parts::Parts;
pub use pending::Pending;
use rings::{Rings, CROWDED};

/// The sensors of a deployment, alive or not, and the part of the domain each live one is
/// the nearest to within its range: their sum is the ground covered.
#[derive(Clone, Debug)]
pub struct Decay {
    /// Each sensor's place in bucket order; `None` when the sensors came in it (as those
    /// dropped at random, numbered by cell, do when the cells are 2r wide).
    place: Option<Vec<u32>>,
    /// By bucket order from here on: where the sensors stand (a bucket's side by side;
    /// the deployment's own table when they came in it), whether they live, and each
    /// one's part, m² (0 once dead; its share of the rim where [`Decay::rimmed`]).
    at: Arc<Vec<(f64, f64)>>,
    live: Vec<bool>,
    alive: usize,
    r: f64,
    window: (f64, f64, f64, f64),
    /// Where each bucket (square, row-major) starts in bucket order: at least `2r` wide,
    /// or, where that would hold many sensors, of a few each, searched ring by ring.
    start: Vec<u32>,
    side: f64,
    columns: usize,
    rows: usize,
    part: Parts,
    covered: f64,
    area: f64,
    /// Whether the parts are shares of the rim of the ground covered ([`rim`]): where
    /// they are found over the buckets, none crowded, and every sensor stands in the window.
    rimmed: bool,
    /// How far each part reaches, where they are found ring by ring.
    rings: Option<Rings>,
    /// Where some buckets are crowded ([`Block`]), by bucket order: the square of how far
    /// each live sensor's part reaches where it was found over small buckets (as
    /// [`Rings::reach2`]), or infinity where it was cut by every neighbour within 2r; so a
    /// death finds the crowd's parts again only where it cut them. Empty otherwise.
    reach2: Vec<f64>,
    /// Scratch space for finding parts, and the live neighbours of a death, reused.
    me: Helper,
    around: Vec<Near>,
}

/// The parts are found in this many runs of sensors consecutive in bucket order, on as
/// many threads as the machine has, and added in order: the same sum whatever the threads.
const RUNS: usize = 64;

/// A row of buckets with at most this many sensors is searched in this many steps
/// ([`Decay::neighbours`]).
const SHORT: usize = 4;

/// Where the parts of `n` sensors are cut into runs: each run's parts found by one worker.
fn runs(n: usize) -> Vec<usize> {
    let runs = if n < 4096 { 1 } else { RUNS };
    (0..=runs).map(|k| k * n / runs).collect()
}

/// The sensing radius of `scn`'s sensors and the window their discs are cut to: the domain.
fn discs_of(scn: &Scenario) -> (f64, (f64, f64, f64, f64)) {
    let (w, h) = domain(scn);
    (scn.deployment.sensing_range_m, (0.0, 0.0, w, h))
}

/// How a decay's parts are found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Way {
    /// Nearest neighbour first, each part's reach kept ([`rings`]).
    Ringed,
    /// Over the buckets, the crowded ones' parts over small buckets of their own, each
    /// part's reach kept.
    Crowded,
    /// Over the buckets.
    Plain,
}

impl Decay {
    /// Every sensor of `scn` at `pts` alive, the parts found on every core.
    pub fn new(scn: &Scenario, pts: impl Into<Arc<Vec<(f64, f64)>>>) -> Self {
        let (r, window) = discs_of(scn);
        Self::within(pts.into(), r, window, crate::par::threads())
    }

    /// Whether this is the decay of `scn`'s sensors at `pts`, none of them dead: as
    /// [`Decay::new`] found it, to be taken instead of found again.
    pub fn is_fresh_for(&self, scn: &Scenario, pts: &[(f64, f64)]) -> bool {
        let (r, window) = discs_of(scn);
        let (x0, y0, x1, y1) = window;
        // The same table (as a run's summary and trace share), or the same positions.
        let same = || {
            std::ptr::eq(self.at.as_ptr(), pts.as_ptr())
                || pts.iter().enumerate().all(|(i, &p)| self.position(i) == p)
        };
        self.at.len() == pts.len()
            && self.alive == pts.len()
            && self.window == window
            && self.r == r.min((x1 - x0).hypot(y1 - y0))
            && same()
    }

    /// The discs of radius `r` at `pts` within `window`, their parts found on `threads`.
    pub(super) fn within(
        pts: Arc<Vec<(f64, f64)>>,
        r: f64,
        window: (f64, f64, f64, f64),
        threads: usize,
    ) -> Self {
        Self::found(pts, r, window, threads, None)
    }

    /// [`Decay::within`], the parts found ring by ring or not as `crowded` says (by how
    /// many sensors a bucket 2r wide would hold, where it says nothing).
    pub(super) fn found(
        pts: Arc<Vec<(f64, f64)>>,
        r: f64,
        window: (f64, f64, f64, f64),
        threads: usize,
        crowded: Option<bool>,
    ) -> Self {
        let (d, way) = Self::laid(pts, r, window, crowded);
        let cuts = runs(d.at.len());
        if way == Way::Plain {
            let part = d.each(&cuts, threads, |d, m, me| d.part_found(way, m, me).0);
            return d.with_parts(way, Parts::whole(part), Vec::new());
        }
        let both = d.each(&cuts, threads, |d, m, me| d.part_found(way, m, me));
        let (part, reach2) = both.into_iter().unzip();
        d.with_parts(way, Parts::whole(part), reach2)
    }

    /// The sensors laid in their buckets, their parts still to be found, and how to find
    /// them.
    fn laid(
        pts: Arc<Vec<(f64, f64)>>,
        r: f64,
        window: (f64, f64, f64, f64),
        crowded: Option<bool>,
    ) -> (Self, Way) {
        let (x0, y0, x1, y1) = window;
        let area = (x1 - x0) * (y1 - y0);
        // A disc as wide as the window's diagonal holds it all from anywhere in it.
        let r = r.min((x1 - x0).hypot(y1 - y0));
        let n = pts.len();
        let crowded = crowded.unwrap_or(n as f64 * 4.0 * r * r > CROWDED * area) && n > 0;
        // Buckets at least 2r wide, and not so many that the empty ones cost more than the
        // sensors; or, crowded, of about two sensors each.
        let most = (n * 4).max(16) as f64;
        let side = if crowded {
            (2.0 * area / n as f64).sqrt()
        } else {
            (2.0 * r).max((area / most).sqrt())
        }
        .max(f64::MIN_POSITIVE);
        let columns = (((x1 - x0) / side).ceil() as usize).max(1);
        let rows = (((y1 - y0) / side).ceil() as usize).max(1);
        let mut d = Decay {
            place: None,
            at: Arc::new(Vec::new()),
            live: vec![true; pts.len()],
            alive: pts.len(),
            r,
            window,
            start: Vec::new(),
            side,
            columns,
            rows,
            part: Parts::default(),
            covered: 0.0,
            area,
            rimmed: false,
            rings: None,
            reach2: Vec::new(),
            me: Helper::default(),
            around: Vec::new(),
        };
        let keys = || pts.iter().map(|&p| d.bucket(p));
        if let Some(start) = crate::lists::starts_in_order(columns * rows, keys()) {
            // In bucket order already: taken as they came.
            d.start = start;
            d.at = pts;
        } else {
            d.start = crate::lists::starts(columns * rows, keys());
            let mut fill = d.start.clone();
            let mut at = vec![(0.0, 0.0); pts.len()];
            let mut place = vec![0u32; pts.len()];
            for (i, &p) in pts.iter().enumerate() {
                let b = d.bucket(p);
                let k = fill[b] as usize;
                (at[k], place[i]) = (p, k as u32);
                fill[b] += 1;
            }
            (d.at, d.place) = (Arc::new(at), Some(place));
        }
        let way = if crowded {
            Way::Ringed
        } else if (0..columns * rows).any(|b| d.crowded(b)) {
            Way::Crowded
        } else {
            Way::Plain
        };
        let inside = |&(x, y): &(f64, f64)| x >= x0 && x <= x1 && y >= y0 && y <= y1;
        d.rimmed = way == Way::Plain && d.at.iter().all(inside);
        (d, way)
    }

    /// The part of the sensor `m`-th in bucket order, and its reach² (infinity where it is
    /// not kept), found the way the decay's are.
    #[inline]
    fn part_found(&self, way: Way, m: usize, me: &mut Helper) -> (f64, f64) {
        match way {
            Way::Ringed => self.ringed(m, &mut me.cut, &mut me.ring),
            Way::Crowded | Way::Plain => self.bucketed(m, me),
        }
    }

    /// The decay with its parts and their reach² (none kept found [`Way::Plain`]), in
    /// bucket order: the parts' sum, in that order, the ground covered.
    fn with_parts(mut self, way: Way, part: Parts, reach2: Vec<f64>) -> Self {
        match way {
            Way::Ringed => {
                self.rings = Some(Rings {
                    widest2: reach2.iter().copied().fold(0.0, f64::max),
                    reach2,
                });
            }
            Way::Crowded => self.reach2 = reach2,
            Way::Plain => {}
        }
        self.covered = part.sum();
        self.part = part;
        self
    }

    /// `f(self, m, scratch)` for every sensor `m` in bucket order, in the runs `cuts` cuts
    /// them into, on `threads` threads: in order, whatever the threads.
    fn each<T: Clone + Default + Send>(
        &self,
        cuts: &[usize],
        threads: usize,
        f: impl Fn(&Decay, usize, &mut Helper) -> T + Sync,
    ) -> Vec<T> {
        let mut out = vec![T::default(); self.at.len()];
        crate::par::fill(&mut out, cuts, threads, |k, run| {
            let mut me = Helper::default();
            for (o, m) in run.iter_mut().zip(cuts[k]..) {
                *o = f(self, m, &mut me);
            }
        });
        out
    }

    /// How many sensors, alive or not, bucket `b` holds.
    fn held(&self, b: usize) -> usize {
        (self.start[b + 1] - self.start[b]) as usize
    }

    /// Whether bucket `b` holds so many that its parts are found over small buckets of its
    /// own ([`Block`]).
    fn crowded(&self, b: usize) -> bool {
        self.held(b) > LOCAL
    }

    fn bucket(&self, (x, y): (f64, f64)) -> usize {
        let (c, r) = self.cell((x, y));
        r * self.columns + c
    }

    fn cell(&self, (x, y): (f64, f64)) -> (usize, usize) {
        use crate::lists::along;
        let (x0, y0, _, _) = self.window;
        (
            along(x - x0, self.side, self.columns),
            along(y - y0, self.side, self.rows),
        )
    }

    /// The live sensors other than the one `k`-th in bucket order within 2r of it, into
    /// `near`.
    fn neighbours(&self, k: usize, near: &mut Vec<Near>) {
        near.clear();
        let p = self.at[k];
        let (bc, br) = self.cell(p);
        let side2 = 4.0 * self.r * self.r;
        for yy in br.saturating_sub(1)..=(br + 1).min(self.rows - 1) {
            let a = self.start[yy * self.columns + bc.saturating_sub(1)] as usize;
            let b = self.start[yy * self.columns + (bc + 1).min(self.columns - 1) + 1] as usize;
            // Each candidate written in turn and kept by whether it is a live neighbour,
            // with no branch to mispredict.
            let base = near.len();
            near.resize(
                base + (b - a).max(SHORT),
                Near {
                    k: 0,
                    at: (0.0, 0.0),
                },
            );
            let mut kept = base;
            let mut keep = |m: usize, q: (f64, f64), kept: &mut usize| {
                near[*kept] = Near { k: m as u32, at: q };
                let close = (q.0 - p.0).powi(2) + (q.1 - p.1).powi(2) < side2;
                *kept += usize::from((m < b) & (m != k) & self.live[m] & close);
            };
            match self.at.get(a..a + SHORT) {
                // A short row in a fixed number of steps, those past its end kept off by
                // their place: no guess at where it ends. (A row of 2r-wide buckets holds
                // three sensors on average; `kept` stays below `base + SHORT`.)
                Some(win) if b - a <= SHORT => {
                    for (j, &q) in win.iter().enumerate() {
                        keep(a + j, q, &mut kept);
                    }
                }
                _ => {
                    for (m, &q) in (a..b).zip(&self.at[a..b]) {
                        keep(m, q, &mut kept);
                    }
                }
            }
            near.truncate(kept);
        }
    }

    /// Where sensor `i` stands (metres from the domain's top-left corner).
    pub fn position(&self, i: usize) -> (f64, f64) {
        self.at[self.place_of(i)]
    }

    /// Whether the sensors came in bucket order (and were taken as they came).
    #[cfg(test)]
    pub(super) fn taken_as_they_came(&self) -> bool {
        self.place.is_none()
    }

    /// Whether the sensors crowd so that many discs lie deep in ground three others cover,
    /// which is then worth finding before a scan ([`super::deep`]): a sixteenth of them or
    /// more stand where a bucket 2r wide holds more than [`DEEP`] (fewer, and hardly any
    /// disc lies that deep: 10⁶ dropped uniformly at 10 to such a bucket, r = 16 m, leave
    /// out 0.8% of the discs for 0.2 s of looking).
    pub(super) fn crowds(&self) -> bool {
        let n = self.at.len();
        let side2 = 4.0 * self.r * self.r;
        if self.rings.is_some() {
            return n as f64 * side2 > DEEP * self.area;
        }
        let scale = side2 / (self.side * self.side);
        let deep = |&c: &usize| c as f64 * scale > DEEP;
        let buckets = self.columns * self.rows;
        let crowded: usize = (0..buckets).map(|b| self.held(b)).filter(deep).sum();
        crowded > 0 && crowded >= n / 16
    }

    /// How many buckets hold so many sensors that their parts are found over small buckets
    /// of their own ([`Block`]).
    #[cfg(test)]
    pub(super) fn crowded_buckets(&self) -> usize {
        match self.rings {
            Some(_) => 0,
            None => (0..self.columns * self.rows)
                .filter(|&b| self.crowded(b))
                .count(),
        }
    }

    /// Whether the parts are found ring by ring.
    #[cfg(test)]
    pub(super) fn ring_by_ring(&self) -> bool {
        self.rings.is_some()
    }

    /// Sensor `i`'s place in bucket order.
    #[inline]
    fn place_of(&self, i: usize) -> usize {
        match &self.place {
            Some(place) => place[i] as usize,
            None => i,
        }
    }

    /// How many sensors, alive or dead.
    pub fn len(&self) -> usize {
        self.at.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.at.is_empty()
    }

    /// Whether sensor `i` is alive.
    pub fn is_alive(&self, i: usize) -> bool {
        i < self.at.len() && self.live[self.place_of(i)]
    }

    /// The share of the domain within range of a live sensor.
    pub fn covered(&self) -> f64 {
        // Plus zero: no sensor at all covers 0, not the empty sum's −0.
        (self.covered / self.area).clamp(0.0, 1.0) + 0.0
    }

    /// The ground within range of a live sensor, m².
    pub(super) fn covered_m2(&self) -> f64 {
        self.covered
    }

    /// The sensors alive.
    pub fn alive(&self) -> usize {
        self.alive
    }

    /// Sensor `i` dies (a dead one stays dead): the share covered after it.
    pub fn die(&mut self, i: usize) -> f64 {
        if !self.is_alive(i) {
            return self.covered();
        }
        let k = self.place_of(i);
        self.live[k] = false;
        self.alive -= 1;
        self.covered -= std::mem::take(&mut self.part[k]);
        if let Some(mut rings) = self.rings.take() {
            self.die_ringed(k, &mut rings);
            self.rings = Some(rings);
            return self.covered();
        }
        // Its neighbours' cells grow into the ground it was nearest to.
        let mut me = std::mem::take(&mut self.me);
        // The small buckets laid while it lived hold it.
        me.block.forget();
        let mut around = std::mem::take(&mut self.around);
        self.neighbours(k, &mut around);
        let p = self.at[k];
        for n in &around {
            let m = n.k as usize;
            if let Some(&reach2) = self.reach2.get(m) {
                // Too far off to have cut its part (its reach is known where crowded).
                let d2 = (n.at.0 - p.0).powi(2) + (n.at.1 - p.1).powi(2);
                if d2 >= 4.0 * reach2 * (1.0 + SLACK) {
                    continue;
                }
            }
            let (now, reach2) = self.bucketed(m, &mut me);
            self.covered += now - self.part[m];
            self.part[m] = now;
            if let Some(kept) = self.reach2.get_mut(m) {
                *kept = reach2;
            }
        }
        (self.me, self.around) = (me, around);
        self.covered()
    }

    /// The part of the sensor `k`-th in bucket order, cut by its live neighbours within 2r
    /// in bucket order (where there are many, [`Decay::passing`]), or, where its own bucket
    /// is crowded, ring by ring over small buckets laid on the buckets round it
    /// ([`Block`]); with its reach² where found so (infinity where not).
    fn bucketed(&self, k: usize, me: &mut Helper) -> (f64, f64) {
        let b = self.bucket(self.at[k]);
        if self.crowded(b) {
            me.block.lay(self, b);
            return me.block.part(self, k, &mut me.cut);
        }
        self.neighbours(k, &mut me.near);
        let part = if self.rimmed {
            rim::share(
                k as u32,
                self.at[k],
                &me.near,
                self.r,
                self.window,
                &mut me.spans,
            )
        } else if me.near.len() > MANY {
            self.passing(k, &mut me.cut, &me.near)
        } else {
            me.cut
                .part(k as u32, self.at[k], &me.near, self.r, self.window)
        };
        (part, f64::INFINITY)
    }

    /// [`Decay::bucketed`] of a sensor with many neighbours (sensors crowded where they
    /// stand): cut first by those of its own bucket, which stand all round it, then by the
    /// rest, a neighbour too far off to cut what is left (the part's farthest corner nearer
    /// than half way to it) passed over instead of tried — trying it would keep every
    /// corner as it was. The same part up to rounding, found sooner.
    #[inline(never)]
    fn passing(&self, k: usize, cut: &mut Clip, near: &[Near]) -> f64 {
        let (p, r) = (self.at[k], self.r);
        if !cut.begin(p, r, self.window) {
            return 0.0;
        }
        let mut reach2 = cut.farthest2().min(r * r);
        let b = self.bucket(p);
        let own = self.start[b]..self.start[b + 1];
        for pass in [true, false] {
            for n in near.iter().filter(|n| own.contains(&n.k) == pass) {
                let d2 = (n.at.0 - p.0).powi(2) + (n.at.1 - p.1).powi(2);
                if cut.cut_reaching(k as u32, p, (d2, n), r * r, &mut reach2) == Reach::Nothing {
                    return 0.0;
                }
            }
        }
        cut.area(r)
    }
}

/// Sensors to a bucket 2r wide past which a disc lies deep in ground three others cover
/// often enough to look for it before a scan ([`Decay::crowds`]): 10⁶ dropped uniformly
/// at 16 to such a bucket (r = 20 m) leave out 21% of the discs, at 36 (r = 30 m) 98.7%.
const DEEP: f64 = 24.0;

/// A part with more neighbours within 2r than this passes over those too far off to cut
/// what is left of it ([`Decay::passing`]).
const MANY: usize = 48;

/// A worker's scratch space: a polygon being cut, live neighbours, a ring's of them, and
/// the small buckets laid on a crowded bucket's block.
#[derive(Clone, Debug, Default)]
struct Helper {
    cut: Clip,
    near: Vec<Near>,
    ring: Vec<(f64, Near)>,
    block: Block,
    spans: Vec<rim::Span>,
}
