//! A sensor's part of the ground: its disc within the convex polygon its square, the window
//! and the bisectors with its neighbours leave, cut one half-plane at a time, and the disc's
//! area within it found by one walk along the polygon.

/// A live neighbour: its place in bucket order and where it stands.
#[derive(Clone, Copy, Debug)]
pub(super) struct Near {
    pub(super) k: u32,
    pub(super) at: (f64, f64),
}

/// Slack on the tests of who can cut whose part: far wider than the rounding of a corner's
/// distance, so that no sensor that can cut a part is passed over.
pub(super) const SLACK: f64 = 1e-9;

/// What [`Clip::cut_reaching`] did with a neighbour.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Reach {
    /// Passed over: too far off to cut the part (trying would keep every corner).
    Passed,
    /// Cut the part, something left.
    Cut,
    /// Left nothing of it.
    Nothing,
}

/// A convex polygon cut by half-planes, in coordinates about a disc's centre.
#[derive(Clone, Debug, Default)]
pub(super) struct Clip {
    /// The polygon's corners: the first `len` (the rest is room, kept from cut to cut).
    poly: Vec<(f64, f64)>,
    len: usize,
    /// Room for the next cut's corners.
    next: Vec<(f64, f64)>,
}

impl Clip {
    /// The part of the disc of radius `r` at `p` (`k`-th in bucket order) nearer to it than
    /// to any of `near` and within `window`. Of two sensors at one point the one first in
    /// bucket order (the lower-numbered: a bucket keeps its sensors in order) has it all.
    pub(super) fn part(
        &mut self,
        k: u32,
        p: (f64, f64),
        near: &[Near],
        r: f64,
        window: (f64, f64, f64, f64),
    ) -> f64 {
        if !self.begin(p, r, window) {
            return 0.0;
        }
        for n in near {
            if !self.cut(k, p, n) {
                return 0.0;
            }
        }
        self.area(r)
    }

    /// Starts the part of the disc of radius `r` at `p`: its square within the window,
    /// about the centre, counter-clockwise (in x right, y down: the order does not matter,
    /// the area's sign is dropped). False when that is nothing.
    pub(super) fn begin(
        &mut self,
        p: (f64, f64),
        r: f64,
        (x0, y0, x1, y1): (f64, f64, f64, f64),
    ) -> bool {
        let (a, b) = ((x0 - p.0).max(-r), (x1 - p.0).min(r));
        let (c, d) = ((y0 - p.1).max(-r), (y1 - p.1).min(r));
        if a >= b || c >= d {
            return false;
        }
        self.start([(a, c), (b, c), (b, d), (a, d)]);
        true
    }

    /// Cuts the part begun at `p` (the sensor `k`-th in bucket order) to where it is nearer
    /// to `p` than to `n`. False when nothing is left.
    #[inline]
    pub(super) fn cut(&mut self, k: u32, p: (f64, f64), n: &Near) -> bool {
        let (dx, dy) = (n.at.0 - p.0, n.at.1 - p.1);
        if dx == 0.0 && dy == 0.0 {
            return n.k > k;
        }
        // Nearer to the centre than to q: v · (dx, dy) <= |(dx, dy)|² / 2.
        self.keep_below(dx, dy, (dx * dx + dy * dy) / 2.0);
        self.len >= 3
    }

    /// Starts the polygon at the four `corners`.
    fn start(&mut self, corners: [(f64, f64); 4]) {
        if self.poly.len() < 4 {
            self.poly.resize(4, (0.0, 0.0));
        }
        self.poly[..4].copy_from_slice(&corners);
        self.len = 4;
    }

    /// The polygon's corners.
    fn corners(&self) -> &[(f64, f64)] {
        &self.poly[..self.len]
    }

    /// Cuts the part begun at `p` (the sensor `k`-th in bucket order) by `n`, `d2` the
    /// square of its distance, unless it is too far off to cut what is left: at least twice
    /// as far as `reach2`'s root, the part's reach (its farthest corner, at most r: `r2` is
    /// r²), which is kept up to date.
    #[inline]
    pub(super) fn cut_reaching(
        &mut self,
        k: u32,
        p: (f64, f64),
        (d2, n): (f64, &Near),
        r2: f64,
        reach2: &mut f64,
    ) -> Reach {
        if d2 >= 4.0 * *reach2 * (1.0 + SLACK) {
            return Reach::Passed;
        }
        if !self.cut(k, p, n) {
            return Reach::Nothing;
        }
        *reach2 = self.farthest2().min(r2);
        Reach::Cut
    }

    /// The square of the distance from the centre to the polygon's farthest corner: a
    /// neighbour at least twice that far off cannot cut it.
    pub(super) fn farthest2(&self) -> f64 {
        self.corners()
            .iter()
            .map(|v| v.0 * v.0 + v.1 * v.1)
            .fold(0.0, f64::max)
    }

    /// The area of the disc of radius `r` within the polygon.
    pub(super) fn area(&self, r: f64) -> f64 {
        disc_within(self.corners(), r)
    }

    /// Keeps the polygon's part where `v · (nx, ny) <= c`.
    ///
    /// Each corner and each crossing is written in turn and kept by whether it is one, with
    /// no branch to guess: whether an edge crosses the line is as likely as not, and a
    /// guess missed costs more than the few sums written in vain.
    fn keep_below(&mut self, nx: f64, ny: f64, c: f64) {
        let n = self.len;
        if n == 0 {
            return;
        }
        // At most one corner more than before, and room for the two written last: grown
        // once, then kept.
        if self.next.len() < n + 2 {
            self.next.resize(n + 2, (0.0, 0.0));
        }
        let (poly, next) = (&self.poly[..n], &mut self.next[..n + 2]);
        let f = |v: (f64, f64)| v.0 * nx + v.1 * ny - c;
        let mut w = 0;
        let mut fp = f(poly[0]);
        for k in 0..n {
            let (p, q) = (poly[k], poly[if k + 1 == n { 0 } else { k + 1 }]);
            let fq = f(q);
            next[w] = p;
            w += usize::from(fp <= 0.0);
            // Where the edge crosses the line, written whether or not it does.
            let t = fp / (fp - fq);
            next[w] = (p.0 + t * (q.0 - p.0), p.1 + t * (q.1 - p.1));
            w += usize::from(((fp < 0.0) & (fq > 0.0)) | ((fp > 0.0) & (fq < 0.0)));
            fp = fq;
        }
        std::mem::swap(&mut self.poly, &mut self.next);
        self.len = w;
    }
}

/// The area of the disc of radius `r` about the origin within the convex polygon `poly`
/// (counter-clockwise about the origin, which it holds): a walk along its boundary, where
/// each stretch inside the circle adds its triangles with the origin and each stretch
/// outside adds the sector it spans — one `atan2` a stretch, however many edges it runs
/// along. The angle `atan2` gives is known up to a turn; the quarter-axes the stretch is
/// seen to cross, edge by edge, say which.
fn disc_within(poly: &[(f64, f64)], r: f64) -> f64 {
    let r2 = r * r;
    let mut walk = Walk {
        triangles: 0.0,
        turned: 0.0,
        left: None,
        at: poly[0],
        quarters: 0,
        first: None,
    };
    let n = poly.len();
    for k in 0..n {
        let (a, b) = (poly[k], poly[if k + 1 == n { 0 } else { k + 1 }]);
        if let Some((p, q)) = inside_of(a, b, r2) {
            walk.outside(p);
            walk.inside(p, q);
        }
        walk.outside(b);
    }
    let Some((head, before)) = walk.first else {
        // Never inside the circle: the polygon holds the whole disc.
        return std::f64::consts::PI * r2;
    };
    // The last stretch runs on through the first vertex to where the walk first went in.
    walk.quarters += before;
    walk.enter(head);
    (walk.triangles + 0.5 * r2 * walk.turned).abs()
}

/// Where the edge from `a` to `b` runs inside the circle of radius² `r2` about the origin:
/// from `p` to `q` (an end of the edge where it is inside), or `None` where it does not
/// (or is a point).
#[inline]
fn inside_of(a: (f64, f64), b: (f64, f64), r2: f64) -> Option<((f64, f64), (f64, f64))> {
    let d = (b.0 - a.0, b.1 - a.1);
    let dd = d.0 * d.0 + d.1 * d.1;
    if dd == 0.0 {
        return None;
    }
    let (aa, bb) = (a.0 * a.0 + a.1 * a.1, b.0 * b.0 + b.1 * b.1);
    if aa <= r2 && bb <= r2 {
        return Some((a, b));
    }
    // Where the edge a + t d meets the circle: t² dd + 2 t (a · d) + aa − r² = 0.
    let half_b = a.0 * d.0 + a.1 * d.1;
    let disc = half_b * half_b - dd * (aa - r2);
    if disc <= 0.0 {
        return None;
    }
    let s = disc.sqrt();
    let (t0, t1) = (((-half_b - s) / dd).max(0.0), ((-half_b + s) / dd).min(1.0));
    if t0 >= t1 {
        return None;
    }
    let at = |t: f64| (a.0 + t * d.0, a.1 + t * d.1);
    Some((at(t0), at(t1)))
}

/// A walk along a polygon's boundary about a circle.
struct Walk {
    /// The triangles the stretches inside make with the centre, and the angle the
    /// stretches outside span.
    triangles: f64,
    turned: f64,
    /// Where the stretch outside being walked left the circle (`None` before the walk
    /// first went in), where it has got to, and the quarter-axes it has crossed.
    left: Option<(f64, f64)>,
    at: (f64, f64),
    quarters: i32,
    /// Where the walk first went in, and the quarter-axes crossed before.
    first: Option<((f64, f64), i32)>,
}

impl Walk {
    /// On outside the circle, to `v`.
    fn outside(&mut self, v: (f64, f64)) {
        self.quarters += crossed(self.at, v);
        self.at = v;
    }

    /// Inside from `p` to `q` (where it had got to, or on the circle).
    fn inside(&mut self, p: (f64, f64), q: (f64, f64)) {
        self.enter(p);
        self.triangles += 0.5 * (p.0 * q.1 - p.1 * q.0);
        (self.left, self.at, self.quarters) = (Some(q), q, 0);
    }

    /// Back inside at `p`: the stretch outside since it left ends here.
    fn enter(&mut self, p: (f64, f64)) {
        match self.left {
            None => {
                if self.first.is_none() {
                    self.first = Some((p, self.quarters));
                }
            }
            Some(q) if q != p => self.turned += span(q, p, self.quarters),
            Some(_) => {}
        }
    }
}

/// Which quarter-plane `v` is in, counted counter-clockwise from the +x axis, each with
/// the half-axis it starts at (no branch: which one is anyone's guess).
#[inline]
fn quarter((x, y): (f64, f64)) -> i32 {
    let lower = (y < 0.0) | ((y == 0.0) & (x < 0.0));
    let second = if lower { x >= 0.0 } else { x <= 0.0 };
    2 * i32::from(lower) + i32::from(second)
}

/// The quarter-axes crossed counter-clockwise from `u` to `v`, less than a half turn on
/// (a step back by rounding: −1).
#[inline]
fn crossed(u: (f64, f64), v: (f64, f64)) -> i32 {
    // The difference taken to −1, 0, 1 or 2 (of −3 to 3).
    ((quarter(v) - quarter(u) + 5) & 3) - 1
}

/// The angle swept counter-clockwise from `u` to `v` by a stretch that crossed `quarters`
/// quarter-axes: `atan2`'s, give or take whole turns — the one within a quarter-turn of
/// a quarter-turn an axis crossed.
#[inline]
fn span(u: (f64, f64), v: (f64, f64), quarters: i32) -> f64 {
    use std::f64::consts::{FRAC_PI_2, PI, TAU};
    let theta = (u.0 * v.1 - u.1 * v.0).atan2(u.0 * v.0 + u.1 * v.1);
    // The stretch spans more than nothing and less than a turn: `theta` or a turn more.
    let near = f64::from(quarters) * FRAC_PI_2;
    if near - theta > PI {
        theta + TAU
    } else {
        theta
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{Purpose, Streams};
    use std::f64::consts::PI;

    /// The sum this walk replaces: each edge's share of the disc on its own, a sector
    /// (one `atan2`) for every piece outside the circle (an edge wholly inside has two of
    /// nothing).
    fn edge_by_edge(poly: &[(f64, f64)], r: f64) -> f64 {
        let cross = |u: (f64, f64), v: (f64, f64)| u.0 * v.1 - u.1 * v.0;
        let sector =
            |u: (f64, f64), v: (f64, f64)| 0.5 * r * r * cross(u, v).atan2(u.0 * v.0 + u.1 * v.1);
        let wedge = |a: (f64, f64), b: (f64, f64)| match inside_of(a, b, r * r) {
            Some((p, q)) => sector(a, p) + 0.5 * cross(p, q) + sector(q, b),
            None => sector(a, b),
        };
        let n = poly.len();
        (0..n)
            .map(|k| wedge(poly[k], poly[(k + 1) % n]))
            .sum::<f64>()
            .abs()
    }

    /// A disc's square cut by the bisectors with `near`, as [`Clip::part`] cuts it.
    fn cut(r: f64, near: &[(f64, f64)]) -> Vec<(f64, f64)> {
        let mut c = Clip::default();
        c.start([(-r, -r), (r, -r), (r, r), (-r, r)]);
        for &(dx, dy) in near {
            c.keep_below(dx, dy, (dx * dx + dy * dy) / 2.0);
        }
        c.corners().to_vec()
    }

    #[test]
    fn the_walk_agrees_with_the_sum_edge_by_edge() {
        let mut d = Streams::new(7).stream(Purpose::FUEL, 0, 0);
        let r = 5.0;
        let mut cases = 0;
        for _ in 0..20_000 {
            // Up to six neighbours within 2r, anywhere about the disc.
            let k = d.up_to(6) as usize;
            let near: Vec<(f64, f64)> = (0..k)
                .map(|_| {
                    let (a, m) = (d.unit() * 2.0 * PI, 2.0 * r * d.unit().max(1e-3));
                    (m * a.cos(), m * a.sin())
                })
                .collect();
            let poly = cut(r, &near);
            if poly.len() < 3 {
                continue;
            }
            cases += 1;
            let (walk, sum) = (disc_within(&poly, r), edge_by_edge(&poly, r));
            assert!(
                (walk - sum).abs() <= 1e-12 * PI * r * r,
                "{near:?}: walked {walk}, summed {sum}"
            );
        }
        assert!(cases > 15_000);
    }

    #[test]
    fn the_walk_holds_where_vertices_touch_the_circle() {
        let r = 5.0;
        // The paper's grid (the square's sides touch the circle): the whole disc.
        assert_eq!(disc_within(&cut(r, &[]), r), PI * r * r);
        // A triangular lattice at spacing √3 r: the hexagon's corners on the circle.
        let s = 3f64.sqrt() * r;
        let six: Vec<(f64, f64)> = (0..6)
            .map(|k| {
                let a = f64::from(k) * PI / 3.0;
                (s * a.cos(), s * a.sin())
            })
            .collect();
        let hexagon = 1.5 * 3f64.sqrt() * r * r;
        let walked = disc_within(&cut(r, &six), r);
        assert!(
            (walked - hexagon).abs() < 1e-12 * hexagon,
            "{walked} against {hexagon}"
        );
        // A neighbour just short of 2r shaves a sliver off: a stretch outside of nearly a
        // whole turn.
        for gap in [1e-3, 1e-7, 1e-11] {
            // The segment r² (θ − sin θ) / 2 of the chord's angle θ, its difference in a
            // series where it is small.
            let half_chord = (gap / 2.0 * (2.0 * r - gap / 2.0)).sqrt();
            let th = 2.0 * (half_chord / r).asin();
            let bare = if th < 1e-2 {
                th.powi(3) / 6.0 - th.powi(5) / 120.0
            } else {
                th - th.sin()
            };
            let sliver = r * r * bare / 2.0;
            let walked = disc_within(&cut(r, &[(2.0 * r - gap, 0.0)]), r);
            assert!(
                (walked - (PI * r * r - sliver)).abs() < 1e-12 * PI * r * r,
                "gap {gap}: {walked} against {} (sliver {sliver})",
                PI * r * r - sliver
            );
        }
        // A sensor on the window's side or at its corner: the polygon's side runs through
        // the centre (half the disc, a quarter), alone and cut by neighbours too.
        let mut c = Clip::default();
        for (p, want) in [((0.0, 50.0), 0.5), ((100.0, 50.0), 0.5), ((0.0, 0.0), 0.25)] {
            for near in [vec![], vec![(3.0, 1.0)], vec![(2.0, -6.0), (-1.0, 7.5)]] {
                let near: Vec<Near> = near
                    .iter()
                    .map(|&(dx, dy)| Near {
                        k: 1,
                        at: (p.0 + dx, p.1 + dy),
                    })
                    .collect();
                let part = c.part(0, p, &near, r, (0.0, 0.0, 100.0, 100.0));
                let summed = edge_by_edge(c.corners(), r);
                assert!((part - summed).abs() < 1e-12 * PI * r * r, "{p:?} {near:?}");
                if near.is_empty() {
                    assert!(
                        (part - want * PI * r * r).abs() < 1e-12 * PI * r * r,
                        "{p:?}"
                    );
                }
            }
        }
        // A polygon wholly inside the circle: its own area.
        let small = [(-1.0, -1.0), (2.0, -1.0), (2.0, 1.5), (-1.0, 1.5)];
        assert!((disc_within(&small, r) - 7.5).abs() < 1e-12);
    }
}
