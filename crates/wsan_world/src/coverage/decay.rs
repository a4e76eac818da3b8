//! Coverage as sensors die, one death at a time, on the scan's own lines.

use super::*;

/// Coverage as sensors die: the share of the domain within range of a live sensor, kept up
/// to date one death at a time. It starts from the scan of every sensor ([`coverage`]'s
/// `covered`); a death takes away the ground only the dying sensor covered, measured on the
/// same scan lines across its disc against its live neighbours' discs (a spatial hash of
/// `2r` buckets finds them), so the share stays what a scan of the survivors would give, up
/// to rounding.
#[derive(Clone, Debug)]
pub struct Decay {
    pts: Vec<(f64, f64)>,
    live: Vec<bool>,
    alive: usize,
    r: f64,
    window: (f64, f64, f64, f64),
    /// The scan lines' spacing and count.
    h: f64,
    lines: usize,
    /// Sensors by bucket (`2r` square buckets, row-major), with each bucket's start.
    order: Vec<u32>,
    start: Vec<u32>,
    columns: usize,
    rows: usize,
    covered: f64,
    area: f64,
    /// Neighbours' chords on a line, and a dying sensor's live neighbours, reused.
    chords: Vec<(f64, f64)>,
    near: Vec<(f64, f64)>,
}

impl Decay {
    /// Every sensor of `scn` at `pts` alive.
    pub fn new(scn: &Scenario, pts: Vec<(f64, f64)>) -> Self {
        let (w, h) = domain(scn);
        let r = scn.deployment.sensing_range_m;
        let window = (0.0, 0.0, w, h);
        let s = scan(&pts, r, window);
        let (lines, spacing) = scan_lines(h, r);
        let side = 2.0 * r;
        let columns = ((w / side).ceil() as usize).max(1);
        let rows = ((h / side).ceil() as usize).max(1);
        let bucket = |(x, y): (f64, f64)| {
            let c = ((x / side).max(0.0) as usize).min(columns - 1);
            let r = ((y / side).max(0.0) as usize).min(rows - 1);
            r * columns + c
        };
        let mut start = vec![0u32; columns * rows + 1];
        for &p in &pts {
            start[bucket(p) + 1] += 1;
        }
        for b in 0..columns * rows {
            start[b + 1] += start[b];
        }
        let mut fill = start.clone();
        let mut order = vec![0u32; pts.len()];
        for (i, &p) in pts.iter().enumerate() {
            let b = bucket(p);
            order[fill[b] as usize] = i as u32;
            fill[b] += 1;
        }
        Self {
            live: vec![true; pts.len()],
            alive: pts.len(),
            pts,
            r,
            window,
            h: spacing,
            lines,
            order,
            start,
            columns,
            rows,
            covered: s.covered[0],
            area: s.area,
            chords: Vec::new(),
            near: Vec::new(),
        }
    }

    /// Where the sensors stand (metres from the domain's top-left corner).
    pub fn positions(&self) -> &[(f64, f64)] {
        &self.pts
    }

    /// Whether sensor `i` is alive.
    pub fn is_alive(&self, i: usize) -> bool {
        self.live.get(i).copied().unwrap_or(false)
    }

    /// The share of the domain within range of a live sensor.
    pub fn covered(&self) -> f64 {
        self.covered / self.area
    }

    /// The sensors alive.
    pub fn alive(&self) -> usize {
        self.alive
    }

    /// Sensor `i` dies (a dead one stays dead): the share covered after it.
    pub fn die(&mut self, i: usize) -> f64 {
        if !self.live.get(i).copied().unwrap_or(false) {
            return self.covered();
        }
        self.live[i] = false;
        self.alive -= 1;
        let (px, py) = self.pts[i];
        let (r, (x0, y0, x1, _)) = (self.r, self.window);
        let side = 2.0 * r;
        let (bc, br) = (
            ((px / side).max(0.0) as usize).min(self.columns - 1),
            ((py / side).max(0.0) as usize).min(self.rows - 1),
        );
        // Live sensors within 2r: the only discs that can cover any of this one's.
        self.near.clear();
        for yy in br.saturating_sub(1)..=(br + 1).min(self.rows - 1) {
            for xx in bc.saturating_sub(1)..=(bc + 1).min(self.columns - 1) {
                let b = yy * self.columns + xx;
                for &j in &self.order[self.start[b] as usize..self.start[b + 1] as usize] {
                    let q = self.pts[j as usize];
                    if self.live[j as usize]
                        && (q.0 - px).powi(2) + (q.1 - py).powi(2) < side * side
                    {
                        self.near.push(q);
                    }
                }
            }
        }
        // The lines whose y is within r of the disc's centre, as the scan takes them.
        let first = (((py - r - y0) / self.h - 0.5).floor().max(0.0)) as usize;
        let mut lost = 0.0;
        for j in first..self.lines {
            let y = y0 + (j as f64 + 0.5) * self.h;
            if py >= y + r {
                continue;
            }
            if py <= y - r {
                break;
            }
            let [a, b] = chord(y, (px, py), r, x0, x1);
            self.chords.clear();
            for &q in &self.near {
                if (q.1 - y).abs() < r {
                    let [c, d] = chord(y, q, r, x0, x1);
                    if c < b && d > a {
                        self.chords.push((c.max(a), d.min(b)));
                    }
                }
            }
            self.chords.sort_unstable_by(|p, q| p.0.total_cmp(&q.0));
            // What of [a, b] no other chord covers.
            let mut alone = 0.0;
            let mut at = a;
            for &(c, d) in &self.chords {
                if c > at {
                    alone += c - at;
                }
                at = at.max(d);
            }
            alone += (b - at).max(0.0);
            lost += alone;
        }
        self.covered = (self.covered - lost * self.h).max(0.0);
        self.covered()
    }
}
