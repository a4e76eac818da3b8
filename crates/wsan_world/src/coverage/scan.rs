//! The scan lines: the shares covered at least twice and three times, and the holes (see
//! the module above for how and within what).

use super::deep::{Deep, SQUARE_LINES};
use super::holes::{open_between, side_gaps, Gap, Holes, Stretch, LEFT_SIDE, NO_DISC, RIGHT_SIDE};
use super::STRIPS_PER_R;

/// How many scan lines cross a window `height` high for discs of radius `r`, `strips` to a
/// radius, and their spacing.
pub(super) fn lines_of(height: f64, r: f64, strips: f64) -> (usize, f64) {
    let lines = (height / (r / strips)).ceil().clamp(1.0, MOST_LINES) as usize;
    (lines, height / lines as f64)
}

/// The most scan lines a window takes: 2⁴⁰, so that a range that is tiny beside the domain
/// still counts lines in 64 bits (lines that meet no disc are passed in one step). Fewer
/// than `strips` to a radius only where the discs are so small that those the lines miss
/// are a few billionths of the domain at most.
const MOST_LINES: f64 = 1_099_511_627_776.0;

/// Within `[x0, x1] × [y0, y1]`: the area covered by at least 1, 2, 3 of the discs of radius
/// `r` at `pts`, by scan lines, and the holes the lines meet.
pub(super) struct Scan {
    pub(super) covered: [f64; 3],
    pub(super) area: f64,
    pub(super) holes: Holes,
}

/// The scan lines go in this many bands of consecutive lines (of about as many discs each),
/// scanned on as many threads as the machine has and put together in order: the same sums
/// whatever the threads.
pub(super) const BANDS: usize = 16;

#[cfg(test)]
pub(super) fn scan(pts: &[(f64, f64)], r: f64, window: (f64, f64, f64, f64)) -> Scan {
    let threads = crate::par::threads();
    scan_on(pts, r, window, threads, BANDS)
}

/// [`scan`], the discs lying wholly within ground three of them cover first left out
/// ([`Deep`]) where the sensors `crowd` somewhere (where none do, looking costs more than
/// it saves).
pub(super) fn scan_crowded(
    pts: &[(f64, f64)],
    r: f64,
    window: (f64, f64, f64, f64),
    crowd: bool,
) -> Scan {
    let threads = crate::par::threads();
    scan_strips(pts, r, window, (threads, BANDS), STRIPS_PER_R, crowd)
}

/// [`scan`] on `threads` threads, the lines in `bands` bands.
#[cfg(test)]
pub(super) fn scan_on(
    pts: &[(f64, f64)],
    r: f64,
    window: (f64, f64, f64, f64),
    threads: usize,
    bands: usize,
) -> Scan {
    scan_strips(pts, r, window, (threads, bands), STRIPS_PER_R, false)
}

/// The scan, `strips` lines to a radius in `bands` bands on `threads`, with the discs deep
/// in ground three of them cover left out where `deep` says to look for it.
pub(super) fn scan_strips(
    pts: &[(f64, f64)],
    r: f64,
    window: (f64, f64, f64, f64),
    (threads, bands): (usize, usize),
    strips: f64,
    deep: bool,
) -> Scan {
    let (x0, y0, x1, y1) = window;
    let (lines, h) = lines_of(y1 - y0, r, strips);
    let mut by_y: Vec<(f64, f64)> = pts.to_vec();
    // Equal points are interchangeable, so a sort in parts gives the same order.
    crate::par::sort_by(&mut by_y, threads, |a, b| {
        a.1.total_cmp(&b.1).then(a.0.total_cmp(&b.0))
    });
    let deep = if deep {
        Deep::find(&by_y, r, window, (h, lines))
    } else {
        Deep::default()
    };
    if !deep.is_empty() {
        // Which discs stay, found in parts on every core.
        let n = by_y.len();
        let parts = n.clamp(1, 16);
        let cuts: Vec<usize> = (0..=parts).map(|k| k * n / parts).collect();
        let mut stays = vec![true; n];
        crate::par::fill(&mut stays, &cuts, threads, |k, part| {
            for (stay, &p) in part.iter_mut().zip(&by_y[cuts[k]..]) {
                *stay = !deep.holds(p, r);
            }
        });
        let mut stays = stays.into_iter();
        by_y.retain(|_| stays.next().unwrap_or(true));
    }
    let deep = &deep;
    let cuts = band_cuts(&by_y, (y0, h, lines), bands);
    let bands = cuts.len() - 1;
    let range = |b: usize| cuts[b]..cuts[b + 1];
    let threads = threads.min(bands);
    let mut done: Vec<Option<Band>> = (0..bands).map(|_| None).collect();
    if threads <= 1 {
        let mut kept = Lines::default();
        for (b, slot) in done.iter_mut().enumerate() {
            *slot = Some(band(
                &by_y,
                r,
                window,
                (h, lines),
                range(b),
                (deep, &mut kept),
            ));
        }
    } else {
        let next = std::sync::atomic::AtomicUsize::new(0);
        let parts: Vec<Vec<(usize, Band)>> = std::thread::scope(|sc| {
            let workers: Vec<_> = (0..threads)
                .map(|_| {
                    sc.spawn(|| {
                        let mut mine = Vec::new();
                        let mut kept = Lines::default();
                        loop {
                            let b = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                            if b >= bands {
                                return mine;
                            }
                            let at = (deep, &mut kept);
                            let got = band(&by_y, r, window, (h, lines), range(b), at);
                            mine.push((b, got));
                        }
                    })
                })
                .collect();
            workers
                .into_iter()
                .map(|w| w.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
                .collect()
        });
        for (b, got) in parts.into_iter().flatten() {
            done[b] = Some(got);
        }
    }
    let mut by_depth = [0.0f64; 4];
    let mut holes = Holes::default();
    for (b, got) in done.into_iter().enumerate() {
        let Some(got) = got else { continue };
        for (sum, part) in by_depth.iter_mut().zip(got.by_depth) {
            *sum += part;
        }
        // The band's first line and the line before it, the last of the band above.
        let at = cuts[b];
        let before = middle(y0, h, at.saturating_sub(1));
        let open = |bounds| open_between(&by_y, r, (x0, x1), (before, middle(y0, h, at)), bounds);
        holes.append(got.holes, &got.first, open);
    }
    let [_, one, two, three] = by_depth;
    Scan {
        covered: [one + two + three, two + three, three],
        area: (x1 - x0) * (y1 - y0),
        holes,
    }
}

/// Where `bands` bands of the `lines` scan lines `h` apart from `y0` are cut (the first line
/// of each, then `lines`): about as many discs to a band, since a line costs the discs it
/// crosses and sensors may crowd a few lines of many — cut where the sensors, `by_y` in y
/// order, fall; the same bands whatever the threads. Fewer where several would start on
/// one line. (Rows of squares `h` high are cut the same way, [`Deep`].)
pub(super) fn band_cuts(
    by_y: &[(f64, f64)],
    (y0, h, lines): (f64, f64, usize),
    bands: usize,
) -> Vec<usize> {
    let n = by_y.len();
    let want = if n == 0 { 1 } else { bands.clamp(1, lines) };
    let mut cuts = vec![0usize];
    for b in 1..want {
        let y = by_y[b * n / want].1;
        let line = (((y - y0) / h).floor().max(0.0) as usize).min(lines);
        if line > *cuts.last().unwrap_or(&0) && line < lines {
            cuts.push(line);
        }
    }
    cuts.push(lines);
    cuts
}

/// What a band of scan lines found: the area covered by exactly 0, 1, 2 and 3 or more
/// discs, its holes, and its first line's stretches with their labels.
struct Band {
    by_depth: [f64; 4],
    holes: Holes,
    first: Vec<Stretch>,
}

/// What a scan line holds, kept from band to band on a thread (a band's lines grow them to
/// the most discs a line crosses: in a crowded strip megabytes, which the allocator would
/// otherwise keep a while after each band).
#[derive(Default)]
struct Lines {
    /// The discs crossing the line, as their chords' ends in x order; those entering it,
    /// and the two merged.
    ends: Vec<End>,
    entering: Vec<End>,
    merged: Vec<End>,
    chords: Vec<[(f64, f64); 2]>,
    tops: Vec<f64>,
    gaps: Vec<Gap>,
}

/// Scans `lines` (`by_y` the discs by y, the lines `h` apart from the window's top, and
/// `deep` the squares three of the discs left out cover), in the space `lines_kept` holds.
fn band(
    by_y: &[(f64, f64)],
    r: f64,
    window: (f64, f64, f64, f64),
    (h, count): (f64, usize),
    lines: std::ops::Range<usize>,
    (deep, lines_kept): (&Deep, &mut Lines),
) -> Band {
    let (x0, y0, x1, _) = window;
    let last = count - 1;
    // The discs crossing the line, as their chords' ends in x order. From one line to the
    // next the ends move a little and keep their order but where two chords' ends cross,
    // so the last line's order, mended by insertion, is the next one's: linear in the ends
    // (a sort of every line would cost its logarithm, and most of the time).
    let Lines {
        ends,
        entering,
        merged,
        chords,
        tops,
        gaps,
    } = lines_kept;
    ends.clear();
    // The discs crossing the line are `by_y[first..next]`; `chords` their ends on it.
    let y = |j: usize| middle(y0, h, j);
    let mut first = by_y.partition_point(|p| p.1 <= y(lines.start) - r);
    let mut next = first;
    // The primitive at the strip's top for `by_y[base..base + tops.len()]`: what the line
    // before left at the boundary they share.
    tops.clear();
    let mut base = first;
    let mut by_depth = [0.0f64; 4];
    let mut holes = Holes::default();
    let mut first_line = Vec::new();
    // Stretches no wider than this are in no hole: none but those rounding leaves where
    // two ends stand at one point (where two discs meet, holes are parted by what bounds
    // the stretches beside it, [`open_between`]).
    let narrow = 1e-12 * (x1 - x0);
    let start = lines.start;
    // Whether the line before met no disc (its one stretch the window's width), and where
    // it lay.
    let mut bare = false;
    let mut before = y(start.saturating_sub(1));
    if start == 0 {
        // The window's top side, a line of no height before the first: what lies between
        // it and the first line (a sliver under a disc that nearly reaches the side, a
        // corner cut off by a disc) is joined through it.
        let (y0, discs) = (window.1, by_y.partition_point(|p| p.1 <= window.1 + r));
        let squares = deep.runs_x(0);
        side_gaps(&by_y[..discs], 0, squares, r, (y0, x0, x1), gaps);
        holes.line(gaps, |_| false);
        before = y0;
    }
    let mut j = start;
    while j < lines.end {
        let here = y(j);
        while first < by_y.len() && by_y[first].1 <= here - r {
            first += 1;
        }
        let was = next.max(first);
        next = was;
        while next < by_y.len() && by_y[next].1 < here + r {
            next += 1;
        }
        let squares = deep.runs_x(j / SQUARE_LINES);
        if bare && first == next && squares.is_empty() && j != last && x1 - x0 > narrow {
            // This line meets no disc either, nor do those after it up to the next disc's
            // (short of the window's last strip): one stretch across them all, which only
            // adds to the hole the line before is in.
            let enters = by_y.get(next).map_or(usize::MAX, |p| {
                // The first line whose middle is below the disc's top.
                (((p.1 - r - y0) / h - 0.5).floor().max(0.0) as usize).max(j)
            });
            // Nor any square covered three times.
            let deep_at = deep
                .next_row(j / SQUARE_LINES)
                .map_or(usize::MAX, |q| q.saturating_mul(SQUARE_LINES));
            let mut to = enters.min(deep_at).min(lines.end).min(last).max(j + 1);
            // Where rounding has the formula a line late, the line loop finds it.
            while to > j + 1 && by_y.get(next).is_some_and(|p| p.1 < y(to - 1) + r) {
                to -= 1;
            }
            let span = (y0 + to as f64 * h) - (y0 + j as f64 * h);
            let area = span * x1 - span * x0;
            by_depth[0] += area;
            holes.widen(area);
            before = y(to - 1);
            j = to;
            continue;
        }
        // Forget the discs gone (in bulk, so each is moved once or twice).
        let gone = first.saturating_sub(base).min(tops.len());
        if gone == tops.len() {
            tops.clear();
            base = was;
        } else if 2 * gone >= tops.len() {
            tops.drain(..gone);
            base += gone;
        }
        let strip = Strip::new(window, h, j, last);
        chords.clear();
        for k in first..next {
            let p = by_y[k];
            let top = if k < was {
                tops[k - base]
            } else {
                strip.top(p.1, r)
            };
            let bottom = strip.bottom(p.1, r);
            if k < was {
                tops[k - base] = bottom;
            } else {
                tops.push(bottom);
            }
            chords.push(strip.ends(p, r, bottom - top, x0, x1));
        }
        // Discs the line has left go; the others' ends move to this line.
        ends.retain_mut(|e| {
            let Some(k) = (e.disc as usize).checked_sub(first) else {
                return false;
            };
            (e.x, e.area) = chords[k][usize::from(!e.start)];
            true
        });
        mend(ends);
        entering.clear();
        for k in was..next {
            let [a, b] = chords[k - first];
            entering.push(End::new(a, k as u32, true));
            entering.push(End::new(b, k as u32, false));
        }
        if !entering.is_empty() {
            entering.sort_unstable_by(|p, q| p.x.total_cmp(&q.x).then(q.start.cmp(&p.start)));
            merge(ends, entering, merged);
            std::mem::swap(ends, merged);
        }
        let tall = strip.hi - strip.lo;
        gaps.clear();
        let mut sweep = Sweep::new(x0, tall * x0);
        if squares.is_empty() {
            for e in ends.iter() {
                sweep.step(
                    (e.x, e.area, e.weight()),
                    e.disc,
                    &mut by_depth,
                    gaps,
                    narrow,
                );
            }
        } else {
            // The squares covered three times stand for three discs each, their sides for
            // ends (vertical: exact across the strip), taken in x order with the chords'
            // ends, a start before an end at the same x.
            let (mut i, mut k) = (0, 0);
            loop {
                let side = squares.get(k / 2).map(|&(a, b)| match k % 2 {
                    0 => (a, 3),
                    _ => (b, -3),
                });
                let (at, by) = match (side, ends.get(i)) {
                    (Some((x, w)), Some(e)) if x < e.x || (x == e.x && (w > 0 || !e.start)) => {
                        k += 1;
                        ((x, tall * x, w), NO_DISC)
                    }
                    (Some((x, w)), None) => {
                        k += 1;
                        ((x, tall * x, w), NO_DISC)
                    }
                    (_, Some(e)) => {
                        i += 1;
                        ((e.x, e.area, e.weight()), e.disc)
                    }
                    (None, None) => break,
                };
                sweep.step(at, by, &mut by_depth, gaps, narrow);
            }
        }
        let Sweep { at, area, from, .. } = sweep;
        // Every chord ends on the line: the depth is back to 0.
        let end = (strip.hi - strip.lo) * x1;
        by_depth[0] += end - area;
        if x1 - at > narrow {
            gaps.push((at, x1, end - area, [from, RIGHT_SIDE]));
        }
        holes.line(gaps, |bounds| {
            open_between(by_y, r, (x0, x1), (before, here), bounds)
        });
        before = here;
        if j == start {
            first_line = holes.prev.clone();
        }
        bare = ends.is_empty() && squares.is_empty();
        j += 1;
    }
    if lines.end == count {
        // And its bottom side, after the last line.
        let (y1, discs) = (window.3, by_y.partition_point(|p| p.1 < window.3 - r));
        let squares = deep.runs_x(last / SQUARE_LINES);
        side_gaps(&by_y[discs..], discs, squares, r, (y1, x0, x1), gaps);
        holes.line(gaps, |bounds| {
            open_between(by_y, r, (x0, x1), (before, y1), bounds)
        });
    }
    Band {
        by_depth,
        holes,
        first: first_line,
    }
}

/// The middle line of strip `j` (the line its chords are taken on).
#[inline]
fn middle(y0: f64, h: f64, j: usize) -> f64 {
    y0 + (j as f64 + 0.5) * h
}

/// Whether the disc of radius `r` centred at height `py` crosses the line at `y`.
#[inline]
fn crosses(py: f64, r: f64, y: f64) -> bool {
    py > y - r && py < y + r
}

/// ∫ √(r² − v²) dv from −r to `u` less π r²/4 (`u` clamped to [−r, r]): half a disc's
/// area above the height `u` from its centre, less a quarter of the disc.
#[inline]
fn prim(u: f64, r: f64) -> f64 {
    let u = u.clamp(-r, r);
    0.5 * (u * (r * r - u * u).max(0.0).sqrt() + r * r * (u / r).asin())
}

/// Strip `j` of a scan: from `lo` to `hi`, its chords taken on the middle line `y`. A disc
/// belongs to the strips whose middle lines it crosses, and its caps above the first and
/// below the last of them go with those: every disc's area is counted whole, on lines its
/// chords cross.
struct Strip {
    lo: f64,
    hi: f64,
    y: f64,
    /// The middle lines above and below (none at the window's edges).
    above: Option<f64>,
    below: Option<f64>,
}

impl Strip {
    fn new((_, y0, _, y1): (f64, f64, f64, f64), h: f64, j: usize, last: usize) -> Self {
        Strip {
            lo: y0 + j as f64 * h,
            hi: if j == last {
                y1
            } else {
                y0 + (j + 1) as f64 * h
            },
            y: middle(y0, h, j),
            above: (j > 0).then(|| middle(y0, h, j - 1)),
            below: (j < last).then(|| middle(y0, h, j + 1)),
        }
    }

    /// [`prim`] where a disc at height `py` that crosses this strip's line starts counting
    /// on it: the strip's top, or the disc's own top where the line above misses it.
    #[inline]
    fn top(&self, py: f64, r: f64) -> f64 {
        match self.above {
            Some(y) if !crosses(py, r, y) => prim(-r, r),
            _ => prim(self.lo - py, r),
        }
    }

    /// Where it stops: the strip's bottom, or its own bottom where the line below misses it.
    #[inline]
    fn bottom(&self, py: f64, r: f64) -> f64 {
        match self.below {
            Some(y) if !crosses(py, r, y) => prim(r, r),
            _ => prim(self.hi - py, r),
        }
    }

    /// The two ends of the chord across the middle line of the disc at `(px, py)` within
    /// `[x0, x1]`, each with the area it bounds: ∫ x over the strip along the disc's circle
    /// (`s` the disc's half-width integrated over its part of the strip), or along the
    /// window's side where the chord is cut by it. A stretch between two ends covers the
    /// difference of their areas: exact while the ends stay on their circles across the
    /// strip.
    #[inline]
    fn ends(&self, (px, py): (f64, f64), r: f64, s: f64, x0: f64, x1: f64) -> [(f64, f64); 2] {
        let dy = self.y - py;
        let half = (r * r - dy * dy).max(0.0).sqrt();
        let h = self.hi - self.lo;
        let (left, right) = (px - half, px + half);
        let a = if left < x0 {
            (x0, h * x0)
        } else if left > x1 {
            (x1, h * x1)
        } else {
            (left, h * px - s)
        };
        let b = if right > x1 {
            (x1, h * x1)
        } else if right < a.0 {
            a
        } else {
            (right, h * px + s)
        };
        [a, b]
    }
}

/// A sweep along a scan line: the depth so far, and where the last end stood and the area
/// it bounds (a stretch between two ends covers the difference of their areas).
struct Sweep {
    depth: i32,
    at: f64,
    area: f64,
    /// What the last end belonged to: a disc (its place in y order), a square's side
    /// ([`NO_DISC`]), or the window's left side before any.
    from: u32,
}

impl Sweep {
    fn new(x: f64, area: f64) -> Self {
        Sweep {
            depth: 0,
            at: x,
            area,
            from: LEFT_SIDE,
        }
    }

    /// Passes an end at `x` bounding `area` that changes the depth by `weight`, of `by`
    /// (as [`Sweep::from`]): the stretch before it goes to its depth's total, and to `gaps`
    /// where it is uncovered and wider than `narrow`, with what bounds it.
    #[inline]
    fn step(
        &mut self,
        (x, area, weight): (f64, f64, i32),
        by: u32,
        by_depth: &mut [f64; 4],
        gaps: &mut Vec<Gap>,
        narrow: f64,
    ) {
        if self.depth == 0 && x - self.at > narrow {
            gaps.push((self.at, x, area - self.area, [self.from, by]));
        }
        by_depth[self.depth.clamp(0, 3) as usize] += area - self.area;
        (self.depth, self.at, self.area, self.from) = (self.depth + weight, x, area, by);
    }
}

/// One end of a disc's chord on a scan line: where it is, the disc (its place in y order),
/// and whether the chord starts there.
#[derive(Clone, Copy, Debug)]
struct End {
    x: f64,
    /// The area the end bounds on its strip ([`Strip::ends`]).
    area: f64,
    disc: u32,
    start: bool,
}

impl End {
    fn new((x, area): (f64, f64), disc: u32, start: bool) -> Self {
        Self {
            x,
            area,
            disc,
            start,
        }
    }

    /// How the end changes the depth: up at a start, down at an end.
    #[inline]
    fn weight(&self) -> i32 {
        if self.start {
            1
        } else {
            -1
        }
    }

    /// The order of the sweep: by x, a chord's start before an end at the same x (a
    /// touching pair then leaves no gap between them).
    fn before(&self, other: &End) -> bool {
        self.x < other.x || (self.x == other.x && self.start && !other.start)
    }
}

/// Puts nearly sorted `ends` in order by insertion: linear in the ends and the pairs out
/// of order.
fn mend(ends: &mut [End]) {
    for i in 1..ends.len() {
        if ends[i].before(&ends[i - 1]) {
            let e = ends[i];
            let mut k = i;
            while k > 0 && e.before(&ends[k - 1]) {
                ends[k] = ends[k - 1];
                k -= 1;
            }
            ends[k] = e;
        }
    }
}

/// `a` and `b`, both in order, merged into `out` in order.
fn merge(a: &[End], b: &[End], out: &mut Vec<End>) {
    out.clear();
    out.reserve(a.len() + b.len());
    let (mut i, mut k) = (0, 0);
    while i < a.len() && k < b.len() {
        if b[k].before(&a[i]) {
            out.push(b[k]);
            k += 1;
        } else {
            out.push(a[i]);
            i += 1;
        }
    }
    out.extend_from_slice(&a[i..]);
    out.extend_from_slice(&b[k..]);
}
