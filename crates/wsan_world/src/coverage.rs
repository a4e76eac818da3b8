//! Where a scenario's sensors stand ([`positions`]) and how well their sensing discs cover
//! the domain ([`coverage`]): the paper's section 3.1.
//!
//! Coverage is measured by scan lines: the domain is cut into horizontal strips `h = r / 64`
//! high (r the sensing range) and, on each strip's middle line, every disc that crosses it
//! covers an exact interval; a sweep over the intervals' ends gives the length covered by at
//! least 1, 2 and 3 discs and the uncovered stretches. Areas are those lengths times `h`
//! (the midpoint rule across the strips): a disc's area comes out within 0.03% (a test),
//! so the covered fraction is within 0.03% of the domain. Holes are the uncovered stretches
//! wider than `h`, joined from one line to the next where they overlap: a passage narrower
//! than a strip does not join two holes, so two that touch only where two discs are
//! tangent count apart (their hair-thin tips, under `h` wide, count in the uncovered area
//! but in no hole, so a hole's area may come out up to 0.5% short).

use wsan_model::{Deployment, Scenario};

use crate::rng::{Purpose, Streams};

/// Sensor positions drawn per seed (`uniform`, `poisson`).
pub const DEPLOY: Purpose = Purpose::numbered(13);

/// Strips per sensing radius.
pub const STRIPS_PER_R: f64 = 64.0;

/// The domain's width and height, metres.
pub fn domain(scn: &Scenario) -> (f64, f64) {
    (
        f64::from(scn.grid.cols()) * scn.cell_size_m,
        f64::from(scn.grid.rows()) * scn.cell_size_m,
    )
}

/// Where the sensors of `scn` stand (metres from the top-left corner, x along the columns),
/// drawn from its seed where the deployment is random.
pub fn positions(scn: &Scenario) -> Vec<(f64, f64)> {
    let (w, h) = domain(scn);
    let l = scn.cell_size_m;
    let (rows, cols) = (scn.grid.rows(), scn.grid.cols());
    match &scn.deployment.deployment {
        Deployment::GridCentre => (0..rows)
            .flat_map(|r| {
                (0..cols).map(move |c| ((f64::from(c) + 0.5) * l, (f64::from(r) + 0.5) * l))
            })
            .collect(),
        Deployment::GridCorners => (0..=rows)
            .flat_map(|r| (0..=cols).map(move |c| (f64::from(c) * l, f64::from(r) * l)))
            .collect(),
        Deployment::Triangular { spacing_m: s } => {
            // Rows s·√3/2 apart, every other one shifted by s/2, the first half a row in.
            let dy = s * 0.75f64.sqrt();
            let mut out = Vec::new();
            let mut j = 0u64;
            loop {
                let y = dy / 2.0 + j as f64 * dy;
                if y > h {
                    break;
                }
                let shift = if j.is_multiple_of(2) { s / 2.0 } else { 0.0 };
                let mut i = 0u64;
                loop {
                    let x = shift + i as f64 * s;
                    if x > w {
                        break;
                    }
                    out.push((x, y));
                    i += 1;
                }
                j += 1;
            }
            out
        }
        Deployment::Uniform { count } => {
            let mut d = Streams::new(scn.seed).stream(DEPLOY, 0, 0);
            (0..*count).map(|_| (d.unit() * w, d.unit() * h)).collect()
        }
        Deployment::Poisson { density_per_km2 } => {
            // The count of a Poisson process: rate-1 exponential gaps until they pass the
            // mean (exact, in as many draws as sensors).
            let mean = density_per_km2 * w * h / 1e6;
            let mut d = Streams::new(scn.seed).stream(DEPLOY, 1, 0);
            let mut n = 0u64;
            let mut t = -(1.0 - d.unit()).ln();
            while t < mean {
                n += 1;
                t -= (1.0 - d.unit()).ln();
            }
            let mut p = Streams::new(scn.seed).stream(DEPLOY, 2, 0);
            (0..n).map(|_| (p.unit() * w, p.unit() * h)).collect()
        }
        Deployment::File { positions, .. } => positions.clone(),
    }
}

/// How well a deployment covers the domain.
#[derive(Clone, Debug, PartialEq)]
pub struct Coverage {
    /// Sensors.
    pub sensors: u64,
    /// The share of the domain within range of at least 1, 2 and 3 sensors.
    pub covered_k: [f64; 3],
    /// The uncovered area per cell, m².
    pub uncovered_per_cell_m2: f64,
    /// The same in units of r².
    pub uncovered_per_cell_r2: f64,
    /// Connected uncovered regions.
    pub holes: u64,
    /// The largest one's area, m² (0 without holes).
    pub largest_hole_m2: f64,
    /// Sensors with no radio path to a corner node.
    pub disconnected_sensors: u64,
}

/// Within `[x0, x1] × [y0, y1]`: the area covered by at least 1, 2, 3 of the discs of radius
/// `r` at `pts`, by scan lines; `on_line` gets each line's uncovered stretches wider than
/// the strip (for holes) and the strip's height.
struct Scan {
    covered: [f64; 3],
    area: f64,
}

fn scan(
    pts: &[(f64, f64)],
    r: f64,
    (x0, y0, x1, y1): (f64, f64, f64, f64),
    mut on_line: impl FnMut(&[(f64, f64)], f64),
) -> Scan {
    let h0 = r / STRIPS_PER_R;
    let lines = ((y1 - y0) / h0).ceil().max(1.0) as usize;
    let h = (y1 - y0) / lines as f64;
    let mut by_y: Vec<(f64, f64)> = pts.to_vec();
    by_y.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.total_cmp(&b.0)));
    let mut first = 0;
    let mut ends: Vec<(f64, i32)> = Vec::new();
    let mut count = vec![0usize; (((x1 - x0) / r).ceil() as usize).max(1) + 1];
    let mut sorted: Vec<(f64, i32)> = Vec::new();
    let mut covered = [0.0; 3];
    let mut gaps = Vec::new();
    for j in 0..lines {
        let y = y0 + (j as f64 + 0.5) * h;
        while first < by_y.len() && by_y[first].1 <= y - r {
            first += 1;
        }
        ends.clear();
        for &(px, py) in by_y[first..].iter().take_while(|p| p.1 < y + r) {
            let dy = y - py;
            let half = (r * r - dy * dy).max(0.0).sqrt();
            let (a, b) = ((px - half).max(x0), (px + half).min(x1));
            if a < b {
                ends.push((a, 1));
                ends.push((b, -1));
            }
        }
        // By x; a lattice's lines often come sorted already (the order of ends at one x
        // changes nothing: no length lies between them).
        if !ends.windows(2).all(|w| w[0].0 <= w[1].0) {
            sort_ends(&mut ends, &mut sorted, &mut count, x0, r);
        }
        let mut depth = 0i32;
        let mut at = x0;
        gaps.clear();
        for &(x, d) in &ends {
            let len = x - at;
            if len > 0.0 {
                for (k, c) in covered.iter_mut().enumerate() {
                    if depth > k as i32 {
                        *c += len * h;
                    }
                }
                if depth == 0 && len > h {
                    gaps.push((at, x));
                }
            }
            depth += d;
            at = x;
        }
        if x1 - at > h {
            gaps.push((at, x1));
        }
        on_line(&gaps, h);
    }
    Scan {
        covered,
        area: (x1 - x0) * (y1 - y0),
    }
}

/// Sorts a line's `ends` by x: a counting sort into
/// buckets `r` wide from `x0` (`count` has one more slot than buckets), then each bucket
/// alone (a few ends each): linear in the ends.
fn sort_ends(
    ends: &mut Vec<(f64, i32)>,
    sorted: &mut Vec<(f64, i32)>,
    count: &mut [usize],
    x0: f64,
    r: f64,
) {
    let buckets = count.len() - 1;
    let bucket_of = |x: f64| (((x - x0) / r) as usize).min(buckets - 1);
    count.iter_mut().for_each(|c| *c = 0);
    for e in ends.iter() {
        count[bucket_of(e.0) + 1] += 1;
    }
    for k in 0..buckets {
        count[k + 1] += count[k];
    }
    sorted.clear();
    sorted.resize(ends.len(), (0.0, 0));
    for e in ends.iter() {
        let k = bucket_of(e.0);
        sorted[count[k]] = *e;
        count[k] += 1;
    }
    // `count[k]` now ends bucket k.
    let mut from = 0;
    for &to in &count[..buckets] {
        if to - from > 1 {
            sorted[from..to].sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
        }
        from = to;
    }
    std::mem::swap(ends, sorted);
}

/// The share of the window `[x0, x1] × [y0, y1]` within `r` of at least 1, 2 and 3 of `pts`.
pub fn covered_in(pts: &[(f64, f64)], r: f64, window: (f64, f64, f64, f64)) -> [f64; 3] {
    let s = scan(pts, r, window, |_, _| {});
    s.covered.map(|c| c / s.area)
}

fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

/// Holes as the scan lines meet them: each line's stretches take the label of a stretch
/// they overlap on the line before (labels that meet are joined), or a new one.
#[derive(Default)]
struct Holes {
    prev: Vec<(f64, f64, usize)>,
    cur: Vec<(f64, f64, usize)>,
    parent: Vec<usize>,
    area: Vec<f64>,
}

impl Holes {
    fn line(&mut self, gaps: &[(f64, f64)], h: f64) {
        self.cur.clear();
        let mut a = 0;
        for &(lo, hi) in gaps {
            while a < self.prev.len() && self.prev[a].1 <= lo {
                a += 1;
            }
            let mut label = None;
            let mut b = a;
            while b < self.prev.len() && self.prev[b].0 < hi {
                let other = find(&mut self.parent, self.prev[b].2);
                match label {
                    None => label = Some(other),
                    Some(l) if l != other => {
                        self.parent[other] = l;
                        self.area[l] += self.area[other];
                        self.area[other] = 0.0;
                    }
                    _ => {}
                }
                b += 1;
            }
            let l = label.unwrap_or_else(|| {
                self.parent.push(self.parent.len());
                self.area.push(0.0);
                self.parent.len() - 1
            });
            self.area[l] += (hi - lo) * h;
            self.cur.push((lo, hi, l));
        }
        std::mem::swap(&mut self.prev, &mut self.cur);
    }
}

/// Coverage of the domain by the sensors of `scn` at `pts`, with their radio graph
/// (`radio.range_m`) for the sensors that reach no corner node.
pub fn coverage(scn: &Scenario, pts: &[(f64, f64)]) -> Coverage {
    let (w, h) = domain(scn);
    let r = scn.deployment.sensing_range_m;
    let mut holes = Holes::default();
    let s = scan(pts, r, (0.0, 0.0, w, h), |g, h| holes.line(g, h));
    let roots: Vec<f64> = (0..holes.parent.len())
        .filter(|&i| holes.parent[i] == i)
        .map(|i| holes.area[i])
        .collect();
    let cells = f64::from(scn.grid.rows()) * f64::from(scn.grid.cols());
    let uncovered = s.area - s.covered[0];
    Coverage {
        sensors: pts.len() as u64,
        covered_k: s.covered.map(|c| c / s.area),
        uncovered_per_cell_m2: uncovered / cells,
        uncovered_per_cell_r2: uncovered / cells / (r * r),
        holes: roots.len() as u64,
        largest_hole_m2: roots.iter().copied().fold(0.0, f64::max),
        disconnected_sensors: disconnected(scn, pts, w, h),
    }
}

/// Sensors with no radio path (hops of at most `radio.range_m`) to a corner node at the
/// domain's corners: a breadth-first search over a spatial hash of `range_m` buckets.
fn disconnected(scn: &Scenario, pts: &[(f64, f64)], w: f64, h: f64) -> u64 {
    if !scn.radio.enabled {
        return pts.len() as u64;
    }
    let range = scn.radio.range_m;
    let (bw, bh) = (
        ((w / range).ceil() as usize).max(1) + 1,
        ((h / range).ceil() as usize).max(1) + 1,
    );
    let bucket = |(x, y): (f64, f64)| {
        (
            ((x / range) as usize).min(bw - 1),
            ((y / range) as usize).min(bh - 1),
        )
    };
    // Sensors sorted by bucket, with each bucket's start.
    let mut order: Vec<usize> = (0..pts.len()).collect();
    let key = |i: usize| {
        let (bx, by) = bucket(pts[i]);
        by * bw + bx
    };
    order.sort_by_key(|&i| key(i));
    let mut start = vec![0usize; bw * bh + 1];
    for &i in &order {
        start[key(i) + 1] += 1;
    }
    for k in 0..bw * bh {
        start[k + 1] += start[k];
    }
    let near = |p: (f64, f64), out: &mut Vec<usize>| {
        let (bx, by) = bucket(p);
        for yy in by.saturating_sub(1)..=(by + 1).min(bh - 1) {
            for xx in bx.saturating_sub(1)..=(bx + 1).min(bw - 1) {
                let k = yy * bw + xx;
                for &j in &order[start[k]..start[k + 1]] {
                    let q = pts[j];
                    if (q.0 - p.0).powi(2) + (q.1 - p.1).powi(2) <= range * range {
                        out.push(j);
                    }
                }
            }
        }
    };
    let mut seen = vec![false; pts.len()];
    let mut queue = std::collections::VecDeque::new();
    let mut found = Vec::new();
    for corner in [(0.0, 0.0), (w, 0.0), (0.0, h), (w, h)] {
        found.clear();
        near(corner, &mut found);
        for &j in &found {
            if !seen[j] {
                seen[j] = true;
                queue.push_back(j);
            }
        }
    }
    while let Some(i) = queue.pop_front() {
        found.clear();
        near(pts[i], &mut found);
        for &j in &found {
            if !seen[j] {
                seen[j] = true;
                queue.push_back(j);
            }
        }
    }
    seen.iter().filter(|s| !**s).count() as u64
}

#[cfg(test)]
mod tests;
