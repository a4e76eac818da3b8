//! Parts found nearest first, where the sensing range is long beside the sensors' spacing:
//! a bucket 2r wide would hold many sensors, and a part would be cut by every one within 2r
//! though only the few nearest shape it. The buckets are then of a few sensors each, and a
//! part's neighbours are taken ring of buckets by ring, each ring's nearest first, until
//! no sensor farther off can cut it: one at distance d cuts a polygon only if some corner
//! of it is farther than d / 2 from the centre. Each sensor keeps how far its part reaches,
//! so that a death finds whose part it cut without looking at all within 2r.

use super::super::clip::{Reach, SLACK};
use super::{Clip, Decay, Near};

/// Where a bucket 2r wide would hold more than this many sensors on average, the parts are
/// found ring by ring: from about here on that is the faster (10⁶ sensors dropped uniformly,
/// on one core: 1.42 s ring by ring against 1.34 s at 10.2 a bucket, 1.69 s against 1.88 s
/// at 16; and at 10 240, r = 320 m on 10 m cells, some 1 s against 199 s).
pub(super) const CROWDED: f64 = 12.0;

/// What the parts found ring by ring keep.
#[derive(Clone, Debug)]
pub(super) struct Rings {
    /// By bucket order: the square of how far each live sensor's part reaches — its
    /// polygon's farthest corner, at most r — or r² where its part is nothing (a sensor
    /// standing where one before it in bucket order does), so that any death within 2r
    /// looks at it again.
    pub(super) reach2: Vec<f64>,
    /// The largest reach² any sensor has had.
    pub(super) widest2: f64,
}

impl Decay {
    /// Calls `f` with the place in bucket order of every sensor in the buckets `rho` rings
    /// out from bucket `home` (column, row); false when that ring lies wholly off the window.
    fn ring(&self, home: (usize, usize), rho: usize, mut f: impl FnMut(usize)) -> bool {
        ring_runs(home, rho, (self.columns, self.rows), |row, c0, c1| {
            let a = self.start[row * self.columns + c0] as usize;
            let b = self.start[row * self.columns + c1 + 1] as usize;
            (a..b).for_each(&mut f);
        })
    }

    /// The part of the sensor `k`-th in bucket order and its reach², its live neighbours
    /// within 2r taken ring by ring, each ring's nearest first (the lower-numbered first of
    /// two as near), until none farther off can cut it.
    pub(super) fn ringed(
        &self,
        k: usize,
        cut: &mut Clip,
        near: &mut Vec<(f64, Near)>,
    ) -> (f64, f64) {
        let (p, r) = (self.at[k], self.r);
        let r2 = r * r;
        let home = self.cell(p);
        by_rings(cut, p, (r, self.window, self.side), |cut, rho, reach2| {
            near.clear();
            let on = self.ring(home, rho, |m| {
                let q = self.at[m];
                let d2 = (q.0 - p.0).powi(2) + (q.1 - p.1).powi(2);
                if m != k && self.live[m] && d2 < 4.0 * r2 {
                    near.push((d2, Near { k: m as u32, at: q }));
                }
            });
            match on {
                false => Ring::Off,
                true if nearest_first(cut, (k, p), near, r2, reach2) => Ring::Cut,
                true => Ring::Nothing,
            }
        })
    }

    /// After the death of the sensor `k`-th in bucket order, its part already taken off:
    /// the parts it cut (those of the live sensors nearer to it than twice their reach)
    /// found again.
    pub(super) fn die_ringed(&mut self, k: usize, rings: &mut Rings) {
        rings.reach2[k] = 0.0;
        let p = self.at[k];
        let home = self.cell(p);
        let mut around = std::mem::take(&mut self.around);
        around.clear();
        for rho in 0.. {
            if beyond(rho, self.side, rings.widest2) {
                break;
            }
            let on = self.ring(home, rho, |m| {
                let q = self.at[m];
                let d2 = (q.0 - p.0).powi(2) + (q.1 - p.1).powi(2);
                if self.live[m] && d2 < 4.0 * rings.reach2[m] * (1.0 + SLACK) {
                    around.push(Near { k: m as u32, at: q });
                }
            });
            if !on {
                break;
            }
        }
        let mut me = std::mem::take(&mut self.me);
        for n in &around {
            let m = n.k as usize;
            let (now, reach2) = self.ringed(m, &mut me.cut, &mut me.ring);
            self.covered += now - self.part[m];
            self.part[m] = now;
            rings.reach2[m] = reach2;
            rings.widest2 = rings.widest2.max(reach2);
        }
        (self.me, self.around) = (me, around);
    }
}

/// What cutting a part by the sensors of one ring of buckets did.
pub(super) enum Ring {
    /// The ring lies wholly off the buckets: no sensor is farther off.
    Off,
    /// Cut by those in it that could cut it; something left.
    Cut,
    /// Nothing left.
    Nothing,
}

/// The part of the disc of radius `r` at `p` within `window`, and its reach² (its
/// polygon's farthest corner, at most r; r² where it is nothing): cut by `ring(cut, rho,
/// reach2)`, which cuts it by the sensors in the ring `rho` rings out on buckets `side`
/// wide and keeps `reach2`, ring by ring until no sensor farther off can cut it.
pub(super) fn by_rings(
    cut: &mut Clip,
    p: (f64, f64),
    (r, window, side): (f64, (f64, f64, f64, f64), f64),
    mut ring: impl FnMut(&mut Clip, usize, &mut f64) -> Ring,
) -> (f64, f64) {
    let r2 = r * r;
    let nothing = (0.0, r2);
    if !cut.begin(p, r, window) {
        return nothing;
    }
    let mut reach2 = cut.farthest2().min(r2);
    for rho in 0.. {
        if beyond(rho, side, reach2) {
            break;
        }
        match ring(cut, rho, &mut reach2) {
            Ring::Off => break,
            Ring::Cut => {}
            Ring::Nothing => return nothing,
        }
    }
    (cut.area(r), reach2)
}

/// Calls `run(row, c0, c1)` for each row's run of buckets `c0` to `c1` in the ring `rho`
/// rings out from bucket `home` (column, row) on a grid of `columns` × `rows` buckets, the
/// runs cut to the grid; false when the ring lies wholly off it.
pub(super) fn ring_runs(
    home: (usize, usize),
    rho: usize,
    (columns, rows): (usize, usize),
    mut run: impl FnMut(usize, usize, usize),
) -> bool {
    let (cols, rows) = (columns as isize, rows as isize);
    let (bc, br, rho) = (home.0 as isize, home.1 as isize, rho as isize);
    if bc - rho < 0 && br - rho < 0 && bc + rho >= cols && br + rho >= rows {
        return false;
    }
    let mut on = |yy: isize, c0: isize, c1: isize| {
        let (c0, c1) = (c0.max(0), c1.min(cols - 1));
        if yy >= 0 && yy < rows && c0 <= c1 {
            run(yy as usize, c0 as usize, c1 as usize);
        }
    };
    if rho == 0 {
        on(br, bc, bc);
        return true;
    }
    on(br - rho, bc - rho, bc + rho);
    for yy in br - rho + 1..br + rho {
        on(yy, bc - rho, bc - rho);
        on(yy, bc + rho, bc + rho);
    }
    on(br + rho, bc - rho, bc + rho);
    true
}

/// Whether a ring `rho` out from a sensor's bucket, on buckets `side` wide, is too far off
/// to hold a sensor nearer than twice `reach2`'s root: a sensor in it is at least `rho − 1`
/// buckets away.
pub(super) fn beyond(rho: usize, side: f64, reach2: f64) -> bool {
    let gap = rho.saturating_sub(1) as f64 * side;
    rho > 0 && gap * gap >= 4.0 * reach2 * (1.0 + SLACK)
}

/// Cuts the part of the sensor `k`-th in bucket order at `p` by one ring's live neighbours
/// within 2r (with the squares of their distances), nearest first (the lower-numbered first
/// of two as near), until the rest are too far off to cut it: false when nothing is left.
fn nearest_first(
    cut: &mut Clip,
    (k, p): (usize, (f64, f64)),
    ring: &mut [(f64, Near)],
    r2: f64,
    reach2: &mut f64,
) -> bool {
    ring.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.k.cmp(&b.1.k)));
    for (d2, n) in ring.iter() {
        match cut.cut_reaching(k as u32, p, (*d2, n), r2, reach2) {
            Reach::Cut => {}
            // This one and the rest of the ring are too far off to cut it.
            Reach::Passed => break,
            Reach::Nothing => return false,
        }
    }
    true
}
