//! The coverage layer: the forest as the fire layer draws it, the ground no live sensor
//! senses shaded, and each sensor drawn where it stands with its sensing disc; and the
//! energy layer's sensors that stand anywhere, each drawn where it stands in its battery's
//! colour.
//!
//! A point is covered when it lies within the sensing range of a live sensor (the paper's
//! §3.1 disc). A raster tests every pixel's centre against the live sensors near it; an SVG
//! cuts the live discs out of a shaded rectangle with a mask, so it stays exact at any zoom.

use std::fmt::Write as _;

use resvg::tiny_skia;

use super::{cross, num, Geometry};
use crate::story::Snapshot;

/// Where the sensors stand and how far each senses: what the coverage layer draws.
#[derive(Clone, Debug, PartialEq)]
pub struct Sensing {
    /// Each sensor's position, metres from the domain's top-left corner (x along the
    /// columns); sensor `i` is the one the trace's deaths name as cell `i` (row-major).
    pub positions: Vec<(f64, f64)>,
    /// The radius of each sensing disc, metres.
    pub range_m: f64,
    /// The side of a cell, metres.
    pub cell_m: f64,
}

/// Uncovered ground is blended with this colour...
pub(super) const UNCOVERED: [u8; 4] = [0x4a, 0x14, 0x8c, 255];
/// ...at this opacity.
pub(super) const UNCOVERED_ALPHA: f64 = 0.55;
/// The outline of a sensing disc.
pub(super) const DISC: &str = "#1f5fbf";
/// A live sensor's dot.
pub(super) const SENSOR: &str = "#0b2545";
/// Sensors drawn one by one (dots and discs) up to this many; beyond, the shading alone
/// shows them.
const MAX_MARKS: usize = 20_000;
/// Discs narrower than this many pixels across are not outlined.
const MIN_DISC_PX: f64 = 3.0;

/// `c` with the uncovered shade over it.
pub(super) fn shade(c: [u8; 4]) -> [u8; 4] {
    let mix = |a: u8, b: u8| {
        (f64::from(a) * (1.0 - UNCOVERED_ALPHA) + f64::from(b) * UNCOVERED_ALPHA).round() as u8
    };
    [
        mix(c[0], UNCOVERED[0]),
        mix(c[1], UNCOVERED[1]),
        mix(c[2], UNCOVERED[2]),
        255,
    ]
}

/// Whether sensor `i` is alive in `snap`.
fn alive(snap: &Snapshot, i: usize) -> bool {
    !snap.view.sensor_dead(i)
}

/// Pixels per metre.
fn scale(geo: &Geometry, s: &Sensing) -> f64 {
    geo.cell / s.cell_m
}

/// The live sensors bucketed in squares of side `side` metres over the domain: the first
/// sensor index of each bucket (row-major, one more at the end) and the sensors in bucket
/// order.
struct Buckets {
    side: f64,
    across: usize,
    down: usize,
    starts: Vec<u32>,
    sensors: Vec<u32>,
}

impl Buckets {
    fn new(snap: &Snapshot, geo: &Geometry, s: &Sensing) -> Self {
        let (w, h) = (
            f64::from(geo.cols) * s.cell_m,
            f64::from(geo.rows) * s.cell_m,
        );
        let n = s.positions.len().max(1) as f64;
        // As wide as the range (so a point's discs lie in the 3 x 3 buckets around it), but
        // never more buckets than sensors.
        let side = s.range_m.max((w * h / n).sqrt()).max(1e-9);
        let across = ((w / side).ceil() as usize).max(1);
        let down = ((h / side).ceil() as usize).max(1);
        let bucket = |p: (f64, f64)| {
            let bx = ((p.0 / side).floor().max(0.0) as usize).min(across - 1);
            let by = ((p.1 / side).floor().max(0.0) as usize).min(down - 1);
            by * across + bx
        };
        let mut starts = vec![0u32; across * down + 1];
        for (i, &p) in s.positions.iter().enumerate() {
            if alive(snap, i) {
                starts[bucket(p) + 1] += 1;
            }
        }
        for b in 1..starts.len() {
            starts[b] += starts[b - 1];
        }
        let mut next = starts.clone();
        let mut sensors = vec![0u32; starts[across * down] as usize];
        for (i, &p) in s.positions.iter().enumerate() {
            if alive(snap, i) {
                let b = bucket(p);
                sensors[next[b] as usize] = i as u32;
                next[b] += 1;
            }
        }
        Self {
            side,
            across,
            down,
            starts,
            sensors,
        }
    }

    /// Whether a live sensor's disc holds the point `(x, y)` (metres).
    fn covered(&self, s: &Sensing, x: f64, y: f64) -> bool {
        let r2 = s.range_m * s.range_m;
        let reach = (s.range_m / self.side).ceil() as i64;
        let bx = (x / self.side).floor() as i64;
        let by = (y / self.side).floor() as i64;
        for yy in (by - reach).max(0)..=(by + reach).min(self.down as i64 - 1) {
            for xx in (bx - reach).max(0)..=(bx + reach).min(self.across as i64 - 1) {
                let b = yy as usize * self.across + xx as usize;
                for &i in &self.sensors[self.starts[b] as usize..self.starts[b + 1] as usize] {
                    let (px, py) = s.positions[i as usize];
                    if (px - x).powi(2) + (py - y).powi(2) <= r2 {
                        return true;
                    }
                }
            }
        }
        false
    }
}

/// Shades the uncovered ground of a raster whose cells are painted: each pixel of the grid
/// whose centre no live disc holds.
pub(super) fn paint(pixmap: &mut tiny_skia::Pixmap, snap: &Snapshot, geo: &Geometry, s: &Sensing) {
    let buckets = Buckets::new(snap, geo, s);
    let per_m = scale(geo, s);
    let width = pixmap.width() as usize;
    let (x0, y0) = (geo.gx.max(0.0), geo.gy.max(0.0));
    let x1 = (geo.gx + geo.cell * f64::from(geo.cols)).min(f64::from(pixmap.width()));
    let y1 = (geo.gy + geo.cell * f64::from(geo.rows)).min(f64::from(pixmap.height()));
    // The pixels whose centres lie inside the grid.
    let cols = (x0 - 0.5).ceil().max(0.0) as usize..(x1 - 0.5).ceil().max(0.0) as usize;
    let rows = (y0 - 0.5).ceil().max(0.0) as usize..(y1 - 0.5).ceil().max(0.0) as usize;
    let data = pixmap.data_mut();
    for py in rows {
        let y = (py as f64 + 0.5 - geo.gy) / per_m;
        for px in cols.clone() {
            let x = (px as f64 + 0.5 - geo.gx) / per_m;
            if !buckets.covered(s, x, y) {
                let at = (py * width + px) * 4;
                let c = shade([data[at], data[at + 1], data[at + 2], 255]);
                data[at..at + 4].copy_from_slice(&c);
            }
        }
    }
}

/// The uncovered shading as SVG: a shaded rectangle over the grid with every live disc cut
/// out of it by a mask.
pub(super) fn svg_shade(out: &mut String, snap: &Snapshot, geo: &Geometry, s: &Sensing) {
    let per_m = scale(geo, s);
    let (gw, gh) = (
        geo.cell * f64::from(geo.cols),
        geo.cell * f64::from(geo.rows),
    );
    let rect = format!(
        "x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"",
        num(geo.gx),
        num(geo.gy),
        num(gw),
        num(gh)
    );
    let _ = write!(
        out,
        "<mask id=\"uncovered\" maskUnits=\"userSpaceOnUse\" {rect}><rect {rect} fill=\"#ffffff\"/>"
    );
    let r = num(s.range_m * per_m);
    for (i, &(x, y)) in s.positions.iter().enumerate() {
        if alive(snap, i) {
            let _ = write!(
                out,
                "<circle cx=\"{}\" cy=\"{}\" r=\"{r}\" fill=\"#000000\"/>",
                num(geo.gx + x * per_m),
                num(geo.gy + y * per_m)
            );
        }
    }
    let _ = write!(
        out,
        "</mask><rect {rect} fill=\"{}\" fill-opacity=\"{UNCOVERED_ALPHA}\" mask=\"url(#uncovered)\"/>",
        super::hex(UNCOVERED)
    );
}

/// The sensors where they stand: a dot for each live one with its disc's outline, a cross
/// for each dead one (when there are few enough to draw one by one).
pub(super) fn marks(out: &mut String, snap: &Snapshot, geo: &Geometry, s: &Sensing) {
    if s.positions.len() > MAX_MARKS {
        return;
    }
    let per_m = scale(geo, s);
    let r_px = s.range_m * per_m;
    let at = |p: (f64, f64)| (geo.gx + p.0 * per_m, geo.gy + p.1 * per_m);
    if 2.0 * r_px >= MIN_DISC_PX {
        let mut d = String::new();
        for (i, &p) in s.positions.iter().enumerate() {
            if alive(snap, i) {
                circle(&mut d, at(p), r_px);
            }
        }
        if !d.is_empty() {
            // Discs that reach past the grid are cut at its edge.
            let (gw, gh) = (
                geo.cell * f64::from(geo.cols),
                geo.cell * f64::from(geo.rows),
            );
            let _ = write!(
                out,
                "<clipPath id=\"grid-edge\"><rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/></clipPath>\
                 <path d=\"{d}\" fill=\"none\" stroke=\"{DISC}\" stroke-opacity=\"0.7\" stroke-width=\"{}\" clip-path=\"url(#grid-edge)\"/>",
                num(geo.gx),
                num(geo.gy),
                num(gw),
                num(gh),
                num((0.03 * geo.cell).clamp(0.5, 1.5))
            );
        }
    }
    let dot = (0.07 * geo.cell).clamp(1.0, 4.0);
    let (mut dots, mut dead) = (String::new(), String::new());
    for (i, &p) in s.positions.iter().enumerate() {
        let (x, y) = at(p);
        if alive(snap, i) {
            circle(&mut dots, (x, y), dot);
        } else {
            cross(&mut dead, x, y, 1.6 * dot);
        }
    }
    if !dots.is_empty() {
        let _ = write!(out, "<path d=\"{dots}\" fill=\"{SENSOR}\"/>");
    }
    if !dead.is_empty() {
        let _ = write!(
            out,
            "<path d=\"{dead}\" stroke=\"#111111\" stroke-width=\"{}\" stroke-linecap=\"round\"/>",
            num((0.6 * dot).max(1.0))
        );
    }
}

/// On the energy layer, sensors that stand anywhere where they stand: a dot in its battery's
/// colour for each live one (outlined, to stand out of the cell it sits on), a cross for
/// each dead one (when there are few enough to draw one by one).
pub(super) fn energy_marks(out: &mut String, snap: &Snapshot, geo: &Geometry, s: &Sensing) {
    if s.positions.len() > MAX_MARKS {
        return;
    }
    let per_m = scale(geo, s);
    let dot = (0.12 * geo.cell).clamp(1.5, 5.0);
    let mut dead = String::new();
    out.push_str("<g id=\"sensors\" stroke=\"#111111\">");
    for (i, &p) in s.positions.iter().enumerate() {
        let (x, y) = (geo.gx + p.0 * per_m, geo.gy + p.1 * per_m);
        if !alive(snap, i) {
            cross(&mut dead, x, y, 1.6 * dot);
            continue;
        }
        let Some(c) = snap.view.sensor_energy_colour(i) else {
            continue;
        };
        let mut d = String::new();
        circle(&mut d, (x, y), dot);
        let _ = write!(
            out,
            "<path d=\"{d}\" fill=\"#{:02x}{:02x}{:02x}\" stroke-width=\"{}\"/>",
            c[0],
            c[1],
            c[2],
            num((0.25 * dot).clamp(0.5, 1.0))
        );
    }
    out.push_str("</g>");
    if !dead.is_empty() {
        let _ = write!(
            out,
            "<path d=\"{dead}\" stroke=\"#111111\" stroke-width=\"{}\" stroke-linecap=\"round\"/>",
            num((0.6 * dot).max(1.0))
        );
    }
}

/// A circle of radius `r` about `(x, y)` as path data: two half-circle arcs.
fn circle(d: &mut String, (x, y): (f64, f64), r: f64) {
    let _ = write!(
        d,
        "M{} {}a{r} {r} 0 1 0 {} 0a{r} {r} 0 1 0 {} 0",
        num(x - r),
        num(y),
        num(2.0 * r),
        num(-2.0 * r),
        r = num(r)
    );
}
