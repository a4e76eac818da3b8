//! The holes as the scan lines meet them: each line's uncovered stretches, joined to the
//! ones on the line before that belong to the same ground (see the scan, and the module
//! above, for what that can and cannot see).

/// What bounds an uncovered stretch on its left and on its right: the disc (its place in y
/// order) whose chord ends there and the one whose chord starts there, or a side of the
/// window ([`LEFT_SIDE`], [`RIGHT_SIDE`]), or a square that three discs cover ([`NO_DISC`]).
pub(super) type Bounds = [u32; 2];

/// The window's left side, bounding a stretch that starts at it.
pub(super) const LEFT_SIDE: u32 = u32::MAX;
/// The window's right side, bounding a stretch that ends at it.
pub(super) const RIGHT_SIDE: u32 = u32::MAX - 1;
/// A side of a square covered three times: no disc of its own.
pub(super) const NO_DISC: u32 = u32::MAX - 2;

/// An uncovered stretch of a line as the sweep finds it: from, to, the area it stands for on
/// its strip, and what bounds it.
pub(super) type Gap = (f64, f64, f64, Bounds);

/// An uncovered stretch with its hole's label: from, to, label, what bounds it.
pub(super) type Stretch = (f64, f64, usize, Bounds);

fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

/// Whether two stretches on consecutive lines, bounded by `was` and `now`, are one passage
/// across the strip between the lines however it slants: both lie just left of the same
/// disc's chord (or just right of it), and that disc's circle meets neither stretch's other
/// bound between the lines (`open`, for a pair of bounds), so the ground along its arc
/// stays uncovered from one line to the other.
fn along([a, b]: Bounds, [c, d]: Bounds, open: &impl Fn(Bounds) -> bool) -> bool {
    let disc = |k: u32| k < NO_DISC;
    ((b == d && disc(b)) || (a == c && disc(a))) && open([a, b]) && open([c, d])
}

/// Holes as the scan lines meet them: each line's stretches take the label of a stretch
/// on the line before that they overlap, or that lies beside them along the same circle
/// with nothing pinching the passage shut between the lines (labels that meet are
/// joined), or a new one.
#[derive(Default)]
pub(super) struct Holes {
    pub(super) prev: Vec<Stretch>,
    pub(super) cur: Vec<Stretch>,
    pub(super) parent: Vec<usize>,
    pub(super) area: Vec<f64>,
}

impl Holes {
    /// Joins the hole labelled `l` to `label` (or makes it the label, if none yet).
    fn join(&mut self, label: &mut Option<usize>, l: usize) {
        let other = find(&mut self.parent, l);
        match *label {
            None => *label = Some(other),
            Some(mine) if mine != other => {
                self.parent[other] = mine;
                self.area[mine] += self.area[other];
                self.area[other] = 0.0;
            }
            _ => {}
        }
    }

    /// Joins to `label` the holes of the stretches on the line before that belong with a
    /// stretch from `lo` to `hi` bounded by `bounds`: those it overlaps, from `a` on (the
    /// first that ends past `lo`, advanced here), and the nearest on either side of them if
    /// the two run along the same circle ([`along`]).
    fn join_before(
        &mut self,
        (lo, hi, bounds): (f64, f64, Bounds),
        a: &mut usize,
        label: &mut Option<usize>,
        open: &impl Fn(Bounds) -> bool,
    ) {
        while *a < self.prev.len() && self.prev[*a].1 <= lo {
            *a += 1;
        }
        let mut b = *a;
        while b < self.prev.len() && self.prev[b].0 < hi {
            // Between the same two, one passage unless they meet between the lines (then
            // the stretches lie either side of where they meet).
            let (l, was) = (self.prev[b].2, self.prev[b].3);
            if was != bounds || open(bounds) {
                self.join(label, l);
            }
            b += 1;
        }
        for beside in [a.checked_sub(1), Some(b)].into_iter().flatten() {
            if let Some(&(_, _, l, was)) = self.prev.get(beside) {
                if along(was, bounds, open) {
                    self.join(label, l);
                }
            }
        }
    }

    /// The next line's uncovered stretches, each with the area it stands for on its strip;
    /// `open` as for [`Holes::join_before`], for the strip between this line and the one
    /// before.
    pub(super) fn line(&mut self, gaps: &[Gap], open: impl Fn(Bounds) -> bool) {
        self.cur.clear();
        let mut a = 0;
        for &(lo, hi, area, bounds) in gaps {
            let mut label = None;
            self.join_before((lo, hi, bounds), &mut a, &mut label, &open);
            let l = label.unwrap_or_else(|| {
                self.parent.push(self.parent.len());
                self.area.push(0.0);
                self.parent.len() - 1
            });
            self.area[l] += area;
            self.cur.push((lo, hi, l, bounds));
        }
        std::mem::swap(&mut self.prev, &mut self.cur);
    }

    /// The last line's one stretch (the window's width) goes on, over `area` more.
    pub(super) fn widen(&mut self, area: f64) {
        let l = find(&mut self.parent, self.prev[0].2);
        self.area[l] += area;
    }

    /// Puts the holes of the band below after these: `first` is its first line's stretches
    /// with its labels, joined to this band's last line as a line is to the one before
    /// (`open` for the strip between the two).
    pub(super) fn append(
        &mut self,
        below: Holes,
        first: &[Stretch],
        open: impl Fn(Bounds) -> bool,
    ) {
        let offset = self.parent.len();
        self.parent.extend(below.parent.iter().map(|&p| p + offset));
        self.area.extend_from_slice(&below.area);
        let mut a = 0;
        for &(lo, hi, l, bounds) in first {
            let mut label = Some(find(&mut self.parent, l + offset));
            self.join_before((lo, hi, bounds), &mut a, &mut label, &open);
        }
        self.prev = below
            .prev
            .iter()
            .map(|&(lo, hi, l, bounds)| (lo, hi, l + offset, bounds))
            .collect();
    }
}

/// Into `gaps`, the stretches of the horizontal line at `y` from `x0` to `x1` that no disc
/// among `discs` (their places in y order from `base`) covers, nor a run of the `squares`
/// three discs left out cover, each with what bounds it and no area (the line has no
/// height).
pub(super) fn side_gaps(
    discs: &[(f64, f64)],
    base: usize,
    squares: &[(f64, f64)],
    r: f64,
    (y, x0, x1): (f64, f64, f64),
    gaps: &mut Vec<Gap>,
) {
    let mut chords: Vec<(f64, f64, u32)> = (base..)
        .zip(discs)
        .filter_map(|(k, &(px, py))| {
            let off = r * r - (py - y) * (py - y);
            let half = off.max(0.0).sqrt();
            (off >= 0.0 && px + half > x0 && px - half < x1).then_some((
                px - half,
                px + half,
                k as u32,
            ))
        })
        .chain(squares.iter().map(|&(a, b)| (a, b, NO_DISC)))
        .collect();
    chords.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.2.cmp(&b.2)));
    gaps.clear();
    let (mut at, mut from) = (x0, LEFT_SIDE);
    for (lo, hi, k) in chords {
        if lo > at {
            gaps.push((at, lo, 0.0, [from, k]));
        }
        if hi >= at {
            (at, from) = (hi, k);
        }
    }
    if at < x1 {
        gaps.push((at, x1, 0.0, [from, RIGHT_SIDE]));
    }
}

/// Whether the passage between what `bounds` an uncovered stretch on two lines, at `ya`
/// and `yb` (the discs at `by_y[p]` and `by_y[q]`, whose chords end and start there, or a
/// side of the window `[x0, x1]` wide), stays open between them: their circles (or a
/// circle and the side) meet nowhere between the lines, so the two stretches, each between
/// the same two, are one passage across the strip however it slants.
pub(super) fn open_between(
    by_y: &[(f64, f64)],
    r: f64,
    (x0, x1): (f64, f64),
    (ya, yb): (f64, f64),
    [p, q]: Bounds,
) -> bool {
    let (lo, hi) = (ya.min(yb), ya.max(yb));
    // A margin past either line, far wider than any rounding of where they meet.
    let slack = 1e-9 * (r + hi.abs());
    let between = |y: f64| y >= lo - slack && y <= hi + slack;
    // Where the circle about `c` meets the vertical line at `x`, if it does.
    let side = |c: (f64, f64), x: f64| {
        let off = r * r - (c.0 - x) * (c.0 - x);
        off >= 0.0 && (between(c.1 - off.sqrt()) || between(c.1 + off.sqrt()))
    };
    let disc = |k: u32| by_y.get(k as usize).copied();
    match (p, q) {
        (LEFT_SIDE, RIGHT_SIDE) => true,
        (LEFT_SIDE, q) => disc(q).is_some_and(|c| !side(c, x0)),
        (p, RIGHT_SIDE) => disc(p).is_some_and(|c| !side(c, x1)),
        (p, q) => match (disc(p), disc(q)) {
            (Some(a), Some(b)) => {
                let (dx, dy) = (b.0 - a.0, b.1 - a.1);
                let d2 = dx * dx + dy * dy;
                if d2 > 4.0 * r * r * (1.0 + 1e-9) {
                    return true;
                }
                if d2 == 0.0 {
                    return false;
                }
                // The two points the circles share, about their centres' midpoint.
                let d = d2.sqrt();
                let off = (r * r - d2 / 4.0).max(0.0).sqrt() * dx / d;
                let mid = 0.5 * (a.1 + b.1);
                !between(mid - off) && !between(mid + off)
            }
            _ => false,
        },
    }
}
