//! Ground deep inside the discs, found before the scan: squares every point of which at
//! least three discs cover. A disc lying wholly within such squares changes no depth the
//! scan counts (it counts up to 3), so it is left out of the scan, and the squares take its
//! place as stretches of depth 3. Where sensors crowd, most discs go: the scan's sweep, which
//! mends the order of the chords' ends at every crossing of two circles, is left the discs
//! at the crowd's edges.
//!
//! A square of side s is covered three times if three sensors stand within ρ = r − s/√2 of
//! its centre (every point of it is then nearer than r to each). The squares are 16 scan
//! lines high (s ≈ r/2), aligned with the lines, so each line meets whole squares.

use std::f64::consts::FRAC_1_SQRT_2;

use super::scan::band_cuts;

/// Scan lines to a square's side.
pub(super) const SQUARE_LINES: usize = 16;

/// The most squares across the window: past that (discs tiny beside the domain) none are
/// sought.
const MOST_COLUMNS: usize = 1 << 20;

/// The squares covered three times, by row of squares: runs of consecutive ones.
#[derive(Debug, Default)]
pub(super) struct Deep {
    /// The rows that hold a run, in order, and where each one's runs start in `runs`.
    rows: Vec<usize>,
    starts: Vec<u32>,
    /// Each run's first and last column, and the same as x within the window.
    runs: Vec<(u32, u32)>,
    xs: Vec<(f64, f64)>,
    side: f64,
    window: (f64, f64, f64, f64),
    columns: usize,
    /// Rows of squares over the window.
    count: usize,
}

impl Deep {
    /// The squares three of the discs of radius `r` at `by_y` (in y order) cover, over the
    /// `lines` scan lines `h` apart across `window`.
    pub(super) fn find(
        by_y: &[(f64, f64)],
        r: f64,
        window: (f64, f64, f64, f64),
        (h, lines): (f64, usize),
    ) -> Deep {
        let parts = if by_y.len() < 1 << 14 { 1 } else { 16 };
        Self::find_in(by_y, r, window, (h, lines), parts)
    }

    /// [`Deep::find`], the rows counted in `parts` parts of about as many sensors: the same
    /// squares however many.
    fn find_in(
        by_y: &[(f64, f64)],
        r: f64,
        window: (f64, f64, f64, f64),
        (h, lines): (f64, usize),
        parts: usize,
    ) -> Deep {
        let (x0, y0, x1, _) = window;
        let side = SQUARE_LINES as f64 * h;
        let rho = (r - side * FRAC_1_SQRT_2) * (1.0 - 1e-9);
        let columns = ((x1 - x0) / side).ceil();
        let mut deep = Deep {
            side,
            window,
            count: lines.div_ceil(SQUARE_LINES),
            ..Deep::default()
        };
        if rho <= 0.0 || columns < 1.0 || columns > MOST_COLUMNS as f64 {
            return deep;
        }
        deep.columns = columns as usize;
        // The rows in parts of about as many sensors (cut as the scan's bands are), each
        // counted on its own (on as many threads as the machine has) and put together in
        // order.
        let cuts = band_cuts(by_y, (y0, side, deep.count), parts);
        let mut found: Vec<Vec<(usize, Vec<u32>)>> = vec![Vec::new(); cuts.len() - 1];
        let each: Vec<usize> = (0..found.len() + 1).collect();
        let threads = crate::par::threads();
        crate::par::fill(&mut found, &each, threads, |k, out| {
            out[0] = deep.count_rows(by_y, rho, cuts[k]..cuts[k + 1]);
        });
        for (q, three) in found.into_iter().flatten() {
            deep.rows.push(q);
            deep.starts.push(deep.runs.len() as u32);
            let mut run = (three[0], three[0]);
            for &c in &three[1..] {
                if c == run.1 + 1 {
                    run.1 = c;
                } else {
                    deep.push(run);
                    run = (c, c);
                }
            }
            deep.push(run);
        }
        deep.starts.push(deep.runs.len() as u32);
        deep
    }

    /// The rows `rows` of squares that three sensors of `by_y` (in y order) within `rho` of
    /// their centres cover: each such row with its squares' columns, in order.
    fn count_rows(
        &self,
        by_y: &[(f64, f64)],
        rho: f64,
        rows: std::ops::Range<usize>,
    ) -> Vec<(usize, Vec<u32>)> {
        let (x0, y0, _, _) = self.window;
        let side = self.side;
        let mut out = Vec::new();
        // How many sensors stand within ρ of each square's centre on the row being counted
        // (up to 3), where `stamp` says the count is this row's.
        let mut stamp = vec![usize::MAX; self.columns];
        let mut held = vec![0u8; self.columns];
        let last_column = (self.columns - 1) as f64;
        let centre = |q: usize| y0 + (q as f64 + 0.5) * side;
        let mut lo = by_y.partition_point(|p| p.1 < centre(rows.start) - rho);
        let mut hi = lo;
        let mut q = rows.start;
        while q < rows.end {
            let cy = centre(q);
            while lo < by_y.len() && by_y[lo].1 < cy - rho {
                lo += 1;
            }
            hi = hi.max(lo);
            while hi < by_y.len() && by_y[hi].1 <= cy + rho {
                hi += 1;
            }
            if lo == by_y.len() {
                break;
            }
            if lo == hi {
                // No sensor near this row: on to the first row the next one is near.
                let row = ((by_y[lo].1 - rho - y0) / side - 0.5).floor();
                q = if row > q as f64 { row as usize } else { q + 1 };
                continue;
            }
            let mut three = Vec::new();
            for p in &by_y[lo..hi] {
                let dy = p.1 - cy;
                let reach2 = rho * rho - dy * dy;
                if reach2 < 0.0 {
                    continue;
                }
                let half = reach2.sqrt();
                let a = ((p.0 - half - x0) / side - 0.5).ceil().max(0.0);
                let b = ((p.0 + half - x0) / side - 0.5).floor().min(last_column);
                if a > b {
                    continue;
                }
                for c in a as usize..=b as usize {
                    if stamp[c] != q {
                        (stamp[c], held[c]) = (q, 0);
                    }
                    if held[c] < 3 {
                        held[c] += 1;
                        if held[c] == 3 {
                            three.push(c as u32);
                        }
                    }
                }
            }
            if !three.is_empty() {
                three.sort_unstable();
                out.push((q, three));
            }
            q += 1;
        }
        out
    }

    fn push(&mut self, (a, b): (u32, u32)) {
        let (x0, _, x1, _) = self.window;
        self.runs.push((a, b));
        let xa = x0 + f64::from(a) * self.side;
        let xb = (x0 + f64::from(b + 1) * self.side).min(x1);
        self.xs.push((xa, xb));
    }

    /// Whether no square is covered three times.
    pub(super) fn is_empty(&self) -> bool {
        self.runs.is_empty()
    }

    /// The index in `rows` of row `q`, where it holds runs.
    fn row(&self, q: usize) -> Option<usize> {
        self.rows.binary_search(&q).ok()
    }

    /// Row `q`'s runs, as x from the first square's left to the last one's right (cut to
    /// the window), in x order.
    pub(super) fn runs_x(&self, q: usize) -> &[(f64, f64)] {
        match self.row(q) {
            Some(i) => &self.xs[self.starts[i] as usize..self.starts[i + 1] as usize],
            None => &[],
        }
    }

    /// The first row from `q` on that holds a run.
    pub(super) fn next_row(&self, q: usize) -> Option<usize> {
        self.rows
            .get(self.rows.partition_point(|&x| x < q))
            .copied()
    }

    /// Whether the disc of radius `r` at `p` lies within the squares covered three times
    /// (those of the window that its bounding square meets are all such).
    pub(super) fn holds(&self, p: (f64, f64), r: f64) -> bool {
        if self.runs.is_empty() {
            return false;
        }
        let (x0, y0, x1, y1) = self.window;
        let at = |v: f64, n: usize| ((v / self.side).floor().max(0.0) as usize).min(n - 1);
        let (ca, cb) = (
            at((p.0 - r).max(x0) - x0, self.columns),
            at((p.0 + r).min(x1) - x0, self.columns),
        );
        let (qa, qb) = (
            at((p.1 - r).max(y0) - y0, self.count),
            at((p.1 + r).min(y1) - y0, self.count),
        );
        (qa..=qb).all(|q| {
            self.row(q).is_some_and(|i| {
                let runs = &self.runs[self.starts[i] as usize..self.starts[i + 1] as usize];
                let k = runs.partition_point(|run| run.1 < ca as u32);
                runs.get(k)
                    .is_some_and(|run| run.0 <= ca as u32 && cb as u32 <= run.1)
            })
        })
    }
}

#[cfg(test)]
mod tests {
    use super::super::{lines_of, scan_strips, STRIPS_PER_R};
    use super::*;

    /// 1500 sensors crowded in a strip 20 m high across a sparse field of 150, a hole of
    /// 10 m cleared in the strip, on 240 × 120 m.
    fn crowd() -> Vec<(f64, f64)> {
        crowd_of(1500, 150)
    }

    /// `crowded` sensors in the strip (less the hole), `sparse` over the whole window.
    fn crowd_of(crowded: usize, sparse: usize) -> Vec<(f64, f64)> {
        // SplitMix64's draws in [0, 1).
        let mut state = 7u64;
        let mut unit = || {
            state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = state;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            (z ^ (z >> 31)) as f64 / 2f64.powi(64)
        };
        let mut pts = Vec::new();
        for _ in 0..crowded {
            let p = (240.0 * unit(), 46.0 + 20.0 * unit());
            if (p.0 - 120.0).hypot(p.1 - 56.0) > 10.0 {
                pts.push(p);
            }
        }
        for _ in 0..sparse {
            pts.push((240.0 * unit(), 120.0 * unit()));
        }
        pts
    }

    const WINDOW: (f64, f64, f64, f64) = (0.0, 0.0, 240.0, 120.0);
    const R: f64 = 5.0;

    fn found(pts: &[(f64, f64)]) -> Deep {
        let mut by_y = pts.to_vec();
        by_y.sort_by(|a, b| a.1.total_cmp(&b.1));
        let (lines, h) = lines_of(WINDOW.3 - WINDOW.1, R, STRIPS_PER_R);
        Deep::find(&by_y, R, WINDOW, (h, lines))
    }

    /// Whether the point lies in a square said to be covered three times.
    fn in_deep(deep: &Deep, (x, y): (f64, f64)) -> bool {
        let q = (y / deep.side).floor() as usize;
        deep.runs_x(q).iter().any(|&(a, b)| a <= x && x <= b)
    }

    #[test]
    fn squares_said_covered_three_times_are_at_every_point() {
        let pts = crowd();
        let deep = found(&pts);
        let mut squares = 0;
        for (i, &q) in deep.rows.iter().enumerate() {
            for &(a, b) in &deep.runs[deep.starts[i] as usize..deep.starts[i + 1] as usize] {
                for c in a..=b {
                    squares += 1;
                    for (u, v) in (0..25).map(|k| (f64::from(k % 5), f64::from(k / 5))) {
                        let x = (f64::from(c) + u / 4.0) * deep.side;
                        let y = (q as f64 + v / 4.0) * deep.side;
                        let over = pts.iter().filter(|p| (p.0 - x).hypot(p.1 - y) < R).count();
                        assert!(over >= 3, "({x}, {y}) in square ({q}, {c}): {over}");
                    }
                }
            }
        }
        // The strip is 20 m high: some 7 rows of 2.5 m squares along most of it.
        assert!(squares > 400, "{squares} squares");
        // None in the cleared hole.
        assert!(!in_deep(&deep, (120.0, 56.0)));
    }

    #[test]
    fn a_disc_said_held_lies_within_such_squares() {
        let pts = crowd();
        let deep = found(&pts);
        let held: Vec<_> = pts.iter().filter(|&&p| deep.holds(p, R)).collect();
        assert!(held.len() > 300 && held.len() < 1400, "{} held", held.len());
        for &&p in &held {
            for k in 0..64 {
                let t = f64::from(k) * std::f64::consts::TAU / 64.0;
                for f in [0.0, 0.5, 1.0] {
                    let x = (p.0 + f * R * t.cos()).clamp(0.0, 240.0);
                    let y = (p.1 + f * R * t.sin()).clamp(0.0, 120.0);
                    assert!(in_deep(&deep, (x, y)), "{p:?}: ({x}, {y})");
                }
            }
        }
    }

    /// Leaving out the discs deep in ground three cover changes what the scan finds only
    /// within its rounding, and not with the threads: with a sparse field round the crowd,
    /// and with none (lines that meet no disc left, only the squares).
    #[test]
    fn the_scan_with_the_deep_discs_left_out_finds_what_it_finds_with_every_disc() {
        for (crowded, sparse) in [(1500, 150), (3000, 0)] {
            let pts = crowd_of(crowded, sparse);
            let deep = found(&pts);
            let held = pts.iter().filter(|&&p| deep.holds(p, R)).count();
            assert!(held > crowded / 4, "{held} of {crowded} held");
            let every = scan_strips(&pts, R, WINDOW, (1, 16), STRIPS_PER_R, false);
            let left = scan_strips(&pts, R, WINDOW, (1, 16), STRIPS_PER_R, true);
            let area = 240.0 * 120.0;
            for k in 0..3 {
                let (a, b) = (every.covered[k], left.covered[k]);
                assert!(
                    (a - b).abs() < 1e-9 * area,
                    "k = {}: {a} against {b}",
                    k + 1
                );
            }
            let holes = |s: &super::super::Scan| {
                let h = &s.holes;
                let roots = (0..h.parent.len()).filter(|&i| h.parent[i] == i);
                let largest = roots.clone().map(|i| h.area[i]).fold(0.0, f64::max);
                (roots.count(), largest)
            };
            let ((n1, a1), (n2, a2)) = (holes(&every), holes(&left));
            assert!(
                n1 >= 2 && n1 == n2 && (a1 - a2).abs() < 1e-9 * a1,
                "{n1} {a1} / {n2} {a2}"
            );
            for threads in [2, 16] {
                let more = scan_strips(&pts, R, WINDOW, (threads, 16), STRIPS_PER_R, true);
                assert_eq!(
                    more.covered.map(f64::to_bits),
                    left.covered.map(f64::to_bits)
                );
                assert_eq!(more.holes.parent, left.holes.parent);
            }
        }
    }

    /// The coverage looks for deep ground where the sensors crowd (here more than a
    /// sixty-fourth of them a hundred to a bucket), not over a sparse field alone.
    #[test]
    fn deep_ground_is_looked_for_where_sensors_crowd() {
        let decay = |pts: Vec<(f64, f64)>| {
            super::super::Decay::within(std::sync::Arc::new(pts), R, WINDOW, 1)
        };
        assert!(decay(crowd()).crowds());
        assert!(!decay(crowd_of(0, 400)).crowds());
    }

    /// The rows counted in parts give the squares counted in one.
    #[test]
    fn squares_found_in_parts_are_those_found_in_one() {
        let mut by_y = crowd_of(3000, 300);
        by_y.sort_by(|a, b| a.1.total_cmp(&b.1));
        let (lines, h) = lines_of(WINDOW.3 - WINDOW.1, R, STRIPS_PER_R);
        let one = Deep::find_in(&by_y, R, WINDOW, (h, lines), 1);
        assert!(one.runs.len() > 50, "{} runs", one.runs.len());
        for parts in [2, 5, 16, 5000] {
            let more = Deep::find_in(&by_y, R, WINDOW, (h, lines), parts);
            assert_eq!(
                (&one.rows, &one.starts, &one.runs),
                (&more.rows, &more.starts, &more.runs),
                "{parts} parts"
            );
        }
    }
}
