//! A sensor's share of the ground covered, found from the rim of that ground instead of
//! from the sensor's own piece of it. By Green's theorem a region's area is ½∮(x dy − y dx)
//! along its rim, and the rim of the ground the discs cover within the window is made of
//! the arcs of each circle that no other disc covers and the stretches of the window's
//! sides that some disc covers. A sensor's share is the terms of its arcs and of the
//! stretches of the sides it is the nearest sensor to. It depends on its live neighbours
//! within 2r alone, as its part does, and the shares sum to the ground covered; but a share
//! is no one piece's area (it may be negative), so the shares are only ever summed.
//!
//! Each neighbour covers an arc of the circle less than a half-turn wide, centred on it,
//! whose ends take one square root; a side of the window covers the arc beyond it (as the
//! sensor's mirror image across it would). The arcs are ordered by a pseudo-angle that
//! grows with the angle (no trigonometry) and merged, and each arc left uncovered takes
//! one `atan2`: a few sums a neighbour instead of a polygon cut by each and walked.

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use super::super::clip::Near;

/// A covered arc, counter-clockwise from `s` to `e` (unit vectors from the centre), with
/// their pseudo-angles `a <= b` in [0, 4]. An arc across the +x axis is kept as two.
#[derive(Clone, Copy, Debug)]
pub(super) struct Span {
    a: f64,
    b: f64,
    s: (f64, f64),
    e: (f64, f64),
}

/// Where the pseudo-angle starts and ends its turn: the +x axis.
const CUT: (f64, f64) = (1.0, 0.0);

/// A number that grows with the angle of `v` (not zero) counter-clockwise from the +x axis,
/// from 0 up to 4 a turn, and is exact at each quarter-turn: 1 − x/(|x|+|y|) above the
/// x axis, 3 + x/(|x|+|y|) below it. Half a turn on adds exactly 2.
#[inline]
fn pseudo((x, y): (f64, f64)) -> f64 {
    let p = x / (x.abs() + y.abs());
    if y >= 0.0 {
        1.0 - p
    } else {
        3.0 + p
    }
}

/// The share of the sensor `k`-th in bucket order, at `c`, of the ground covered within
/// `window` by discs of radius `r`: `near` its live neighbours within 2r (no other can
/// cover any of its circle, nor be nearer to any point of the sides within its disc), every
/// sensor within the window. Of two sensors at one point the one first in bucket order has
/// it all. `spans` is room, kept from call to call.
pub(super) fn share(
    k: u32,
    c: (f64, f64),
    near: &[Near],
    r: f64,
    (x0, y0, x1, y1): (f64, f64, f64, f64),
    spans: &mut Vec<Span>,
) -> f64 {
    spans.clear();
    let (r2, two_r) = (r * r, 2.0 * r);
    for n in near {
        let v = (n.at.0 - c.0, n.at.1 - c.1);
        let d2 = v.0 * v.0 + v.1 * v.1;
        if d2 == 0.0 {
            if n.k < k {
                return 0.0;
            }
            continue;
        }
        if d2 >= 4.0 * r2 {
            continue;
        }
        // The arc within α of v's way, cos α = d / 2r: its ends (v ∓ v⊥ tan α) / 2r.
        let t = ((4.0 * r2 - d2) / d2).sqrt();
        let s = ((v.0 + v.1 * t) / two_r, (v.1 - v.0 * t) / two_r);
        let e = ((v.0 - v.1 * t) / two_r, (v.1 + v.0 * t) / two_r);
        cover(spans, s, e);
    }
    // The sides the disc reaches: outward, how far off, and where along them the disc's
    // stretch may lie (τ along the side, from the foot of the centre, a quarter-turn on).
    let sides = [
        ((1.0, 0.0), x1 - c.0, (y0 - c.1, y1 - c.1)),
        ((0.0, 1.0), y1 - c.1, (c.0 - x1, c.0 - x0)),
        ((-1.0, 0.0), c.0 - x0, (c.1 - y1, c.1 - y0)),
        ((0.0, -1.0), c.1 - y0, (x0 - c.0, x1 - c.0)),
    ];
    let mut rim = 0.0;
    for (u, delta, (lo, hi)) in sides {
        if delta >= r {
            continue;
        }
        let w = (-u.1, u.0);
        let h = (r2 - delta * delta).max(0.0).sqrt();
        let (cos, sin) = (delta / r, h / r);
        let s = (cos * u.0 - sin * w.0, cos * u.1 - sin * w.1);
        let e = (cos * u.0 + sin * w.0, cos * u.1 + sin * w.1);
        cover(spans, s, e);
        // The stretch of the side within the disc and the window that is nearer to this
        // sensor than to any neighbour: c + δu + τw for τ in [from, to].
        let (mut from, mut to) = ((-h).max(lo), h.min(hi));
        for n in near {
            let v = (n.at.0 - c.0, n.at.1 - c.1);
            // (δu + τw) · v <= |v|² / 2.
            let (along, q) = (w.0 * v.0 + w.1 * v.1, 0.5 * (v.0 * v.0 + v.1 * v.1));
            let q = q - delta * (u.0 * v.0 + u.1 * v.1);
            if along > 0.0 {
                to = to.min(q / along);
            } else if along < 0.0 {
                from = from.max(q / along);
            } else if q < 0.0 {
                to = from;
            }
        }
        if to > from {
            // ½ (x dy − y dx) along the side, outward u on the left of the walk: its
            // distance from the corner the terms are taken about, times the length.
            let off = c.0 * u.0 + c.1 * u.1 + delta;
            rim += 0.5 * off * (to - from);
        }
    }
    if spans.is_empty() {
        return PI * r2 + rim;
    }
    spans.sort_unstable_by(|p, q| p.a.total_cmp(&q.a));
    let (first_a, first_s) = (spans[0].a, spans[0].s);
    let (mut b, mut end) = (spans[0].b, spans[0].e);
    for sp in &spans[1..] {
        if sp.a > b {
            rim += arc(c, r, end, sp.s, sp.a - b);
            (b, end) = (sp.b, sp.e);
        } else if sp.b > b {
            (b, end) = (sp.b, sp.e);
        }
    }
    let across = (4.0 - b) + first_a;
    if across > 0.0 {
        rim += arc(c, r, end, first_s, across);
    }
    rim
}

/// Adds the arc from `s` counter-clockwise to `e` (at most a half-turn): as two where it
/// runs across the +x axis, none where rounding put its ends the wrong way about (an arc
/// of next to nothing).
#[inline]
fn cover(spans: &mut Vec<Span>, s: (f64, f64), e: (f64, f64)) {
    let (a, b) = (pseudo(s), pseudo(e));
    if a <= b {
        spans.push(Span { a, b, s, e });
    } else if a - b > 1.0 {
        // Across the axis: a half-turn or less, so from past 2 to short of 2 on.
        spans.push(Span {
            a,
            b: 4.0,
            s,
            e: CUT,
        });
        spans.push(Span {
            a: 0.0,
            b,
            s: CUT,
            e,
        });
    }
}

/// The terms of the uncovered arc of the circle of radius `r` about `c` from `e` to `s`
/// (unit vectors), `g` its pseudo-angle: ½ (r² θ + r (cx Δsin − cy Δcos)). `atan2` gives θ
/// up to a turn; the pseudo-angle, within a quarter-turn of θ's quarter, says which.
#[inline]
fn arc(c: (f64, f64), r: f64, e: (f64, f64), s: (f64, f64), g: f64) -> f64 {
    let theta = (e.0 * s.1 - e.1 * s.0).atan2(e.0 * s.0 + e.1 * s.1);
    let rough = g * FRAC_PI_2;
    let theta = if (theta + TAU - rough).abs() < (theta - rough).abs() {
        theta + TAU
    } else {
        theta
    };
    let theta = theta.clamp(0.0, TAU);
    0.5 * r * (r * theta + c.0 * (s.1 - e.1) - c.1 * (s.0 - e.0))
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::super::super::clip::Clip;
    use super::super::Decay;
    use super::*;

    /// The live sensors other than `k` within 2r of it, as the decay finds them.
    fn around(pts: &[(f64, f64)], alive: &[bool], k: usize, r: f64) -> Vec<Near> {
        (0..pts.len())
            .filter(|&m| m != k && alive[m])
            .filter(|&m| {
                (pts[m].0 - pts[k].0).powi(2) + (pts[m].1 - pts[k].1).powi(2) < 4.0 * r * r
            })
            .map(|m| Near {
                k: m as u32,
                at: pts[m],
            })
            .collect()
    }

    /// The live sensors' shares and their parts (each disc within its own cell of the
    /// nearest, cut polygon by polygon), each summed.
    fn both(
        pts: &[(f64, f64)],
        alive: &[bool],
        r: f64,
        window: (f64, f64, f64, f64),
    ) -> (f64, f64) {
        let (mut cut, mut spans) = (Clip::default(), Vec::new());
        let (mut shares, mut parts) = (0.0, 0.0);
        for k in (0..pts.len()).filter(|&k| alive[k]) {
            let near = around(pts, alive, k, r);
            shares += share(k as u32, pts[k], &near, r, window, &mut spans);
            parts += cut.part(k as u32, pts[k], &near, r, window);
        }
        (shares, parts)
    }

    fn unit(x: &mut u64) -> f64 {
        *x ^= *x << 13;
        *x ^= *x >> 7;
        *x ^= *x << 17;
        (*x >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Deployments where arcs and sides meet every way they can: at random (discs deep in
    /// each other, clipped at the sides), on the sides and at the corners, two at one point,
    /// pairs exactly and nearly 2r apart, lattices whose discs meet at points, a crowd
    /// whose circles are covered all but slivers.
    fn cases(r: f64, (w, h): (f64, f64)) -> Vec<Vec<(f64, f64)>> {
        let mut x = 0x2545_f491_4f6c_dd1d_u64;
        let random: Vec<(f64, f64)> = (0..500)
            .map(|_| (w * unit(&mut x), h * unit(&mut x)))
            .collect();
        let mut edges = vec![
            (0.0, 0.0),
            (w, 0.0),
            (0.0, h),
            (w, h),
            (0.0, 7.0),
            (w, 13.0),
        ];
        edges.extend([
            (3.0, 0.0),
            (40.0, h),
            (0.5, 0.5),
            (w - 0.2, h - 4.0),
            (r, 30.0),
        ]);
        edges.extend([(2.0, 3.0), (4.5, 1.0), (w - 3.0, 2.0), (w, 2.0 * r)]);
        let mut twice = random[..120].to_vec();
        twice.extend_from_slice(&random[..40]);
        twice.push((0.0, 0.0));
        twice.push((0.0, 0.0));
        let mut apart = Vec::new();
        for (k, gap) in [0.0, 1e-12, 1e-9, 1e-6, 1e-3].into_iter().enumerate() {
            let (y, x0) = (10.0 + 12.0 * k as f64, 20.0);
            apart.extend([(x0, y), (x0 + 2.0 * r - gap, y)]);
            // And at an angle, across the +x axis of the pseudo-angle.
            let a = 0.3 + k as f64;
            apart.extend([
                (60.0, y),
                (
                    60.0 + (2.0 * r - gap) * a.cos(),
                    y - (2.0 * r - gap) * a.sin(),
                ),
            ]);
        }
        let tri = 3f64.sqrt() * r;
        let lattice: Vec<(f64, f64)> = (0..12)
            .flat_map(|i| (0..12).map(move |j| (i, j)))
            .map(|(i, j)| {
                let x = f64::from(i) * tri + if j % 2 == 1 { tri / 2.0 } else { 0.0 };
                (x, f64::from(j) * 1.5 * r)
            })
            .filter(|&(x, y)| x <= w && y <= h)
            .collect();
        let square: Vec<(f64, f64)> = (0..15)
            .flat_map(|i| (0..12).map(move |j| (i, j)))
            .map(|(i, j)| {
                (
                    f64::from(i) * r * 2f64.sqrt(),
                    f64::from(j) * r * 2f64.sqrt(),
                )
            })
            .filter(|&(x, y)| x <= w && y <= h)
            .collect();
        let crowd: Vec<(f64, f64)> = (0..300)
            .map(|_| (50.0 + 6.0 * unit(&mut x), 40.0 + 6.0 * unit(&mut x)))
            .collect();
        vec![random, edges, twice, apart, lattice, square, crowd]
    }

    #[test]
    fn the_shares_sum_to_the_parts() {
        let (w, h) = (100.0, 80.0);
        let window = (0.0, 0.0, w, h);
        for r in [5.0, 7.3] {
            for (c, pts) in cases(r, (w, h)).into_iter().enumerate() {
                let alive = vec![true; pts.len()];
                let (shares, parts) = both(&pts, &alive, r, window);
                assert!(
                    (shares - parts).abs() <= 1e-9 * w * h,
                    "r {r}, case {c}: shares {shares} against parts {parts}"
                );
            }
        }
        // A window away from the corner the terms are taken about.
        let window = (1000.0, 2000.0, 1100.0, 2080.0);
        for (c, pts) in cases(5.0, (w, h)).into_iter().enumerate() {
            let pts: Vec<(f64, f64)> = pts.iter().map(|p| (p.0 + 1000.0, p.1 + 2000.0)).collect();
            let (shares, parts) = both(&pts, &vec![true; pts.len()], 5.0, window);
            assert!(
                (shares - parts).abs() <= 1e-9 * w * h,
                "case {c}: {shares} against {parts}"
            );
        }
        // A lone disc inside: its whole area; on a side, half; at a corner, a quarter.
        let mut spans = Vec::new();
        for (p, want) in [((50.0, 40.0), 1.0), ((0.0, 40.0), 0.5), ((w, h), 0.25)] {
            let got = share(0, p, &[], 5.0, (0.0, 0.0, w, h), &mut spans);
            assert!((got - want * PI * 25.0).abs() < 1e-9, "{p:?}: {got}");
        }
    }

    /// Found over the buckets as shares, the ground covered is the parts' sum, death after
    /// death, whichever sensors die.
    #[test]
    fn a_decay_of_shares_is_the_parts_of_the_survivors() {
        let (w, h) = (100.0, 80.0);
        let window = (0.0, 0.0, w, h);
        for (c, pts) in cases(5.0, (w, h)).into_iter().enumerate() {
            if c == 6 {
                // The crowd is found over small buckets (parts, not shares).
                continue;
            }
            let mut decay = Decay::within(Arc::new(pts.clone()), 5.0, window, 2);
            assert!(decay.rimmed, "case {c}");
            let mut alive = vec![true; pts.len()];
            for step in 0..pts.len() {
                let i = (step * 37 + 11) % pts.len();
                let got = decay.covered_m2();
                if step % 9 == 0 {
                    let (_, parts) = both(&pts, &alive, 5.0, window);
                    assert!(
                        (got - parts).abs() <= 1e-9 * w * h,
                        "case {c}, step {step}: {got} against {parts}"
                    );
                }
                decay.die(i);
                alive[i] = false;
            }
            assert!(decay.covered_m2().abs() < 1e-6, "case {c}: nobody left");
        }
    }
}
