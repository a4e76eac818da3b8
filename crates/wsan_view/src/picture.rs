//! One picture of a run, drawn the way the paper draws its figures: the grid, obstacles in
//! yellow, fire in red, the actor as a green oval and its path as a cyan line through cell
//! centres, with the corner nodes, dead sensors and a legend with the time.
//!
//! The cells are one layer, everything else (lines, marks, ovals, text) another, written as
//! SVG. An SVG file holds both; a raster paints the cells straight into pixels (so a million
//! cells cost no SVG parsing) and renders the other layer over them with `resvg`.

use std::fmt::Write as _;
use std::sync::Arc;

use resvg::tiny_skia;
use wsan_model::Cell;
use wsan_trace::view::{colour, Phase};

use crate::font;
use crate::story::Snapshot;
use crate::ViewError;

mod coverage;
mod legend;
pub use coverage::Sensing;
pub use legend::{band_ns, BANDS};
use legend::{Key, UNREACHED};

/// Default width of a PNG or SVG, pixels.
pub const DEFAULT_SIZE: u32 = 800;
/// Smallest width a picture may have, pixels.
pub const MIN_SIZE: u32 = 120;
/// Largest width a picture may have, pixels.
pub const MAX_SIZE: u32 = 8192;

/// Cells at least this many pixels wide get grid lines.
const GRID_LINES_FROM: f64 = 8.0;
/// Cells at least this many pixels wide show a dead sensor as a cross; smaller ones darken.
const DEAD_CROSS_FROM: f64 = 5.0;
/// A burning cell is drawn at least this many pixels wide.
const MIN_FIRE_PX: f64 = 2.0;

/// Outline of the actor oval and dark edge of the path line.
const INK: &str = "#0b3d2e";
const PATH_EDGE: &str = "#0b5563";
const CORNER: &str = "#1f3a93";

/// What the cells show.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Layer {
    /// The forest: fuel, fire, obstacles, dead sensors (the paper's figure).
    #[default]
    Fire,
    /// Each sensor's remaining battery, from the trace's energy frames.
    Energy,
    /// When the fire reached each cell, in bands of equal time (isochrones): the cells
    /// lit in the same band share a colour, dark early, light late.
    Arrival,
    /// The forest, with the ground no live sensor senses shaded and each sensor drawn where
    /// it stands with its sensing disc ([`Geometry::with_sensing`] says where they are).
    Coverage,
}

/// Where everything goes in a picture `width` pixels wide.
#[derive(Clone, Debug)]
pub struct Geometry {
    /// Picture width, pixels.
    pub width: u32,
    /// Picture height, pixels.
    pub height: u32,
    /// Grid rows.
    pub rows: u32,
    /// Grid columns.
    pub cols: u32,
    /// Side of a cell, pixels.
    pub cell: f64,
    /// Left edge of the grid.
    pub gx: f64,
    /// Top edge of the grid.
    pub gy: f64,
    margin: f64,
    font: f64,
    legend_y: f64,
    /// Legend entries with their top-left positions.
    legend: Vec<(Key, String, f64, f64)>,
    /// What the cells show.
    pub layer: Layer,
    /// The arrival layer's band width, ns (0 on the other layers).
    pub band_ns: u64,
    /// Where the sensors stand, for the coverage layer (and the energy layer of sensors
    /// that stand anywhere).
    pub sensing: Option<Arc<Sensing>>,
}

/// A rough width of `text` at `font` pixels (DejaVu Sans averages about 0.6 em a letter).
fn text_width(text: &str, font: f64) -> f64 {
    text.chars().count() as f64 * 0.62 * font
}

impl Geometry {
    /// The grid fits a square `width` pixels wide (less margins), centred; the legend goes
    /// under it. `width` must lie in [`MIN_SIZE`]`..=`[`MAX_SIZE`]. One actor.
    pub fn new(rows: u32, cols: u32, width: u32) -> Self {
        Self::for_run(rows, cols, width, 1)
    }

    /// As [`Geometry::new`], for a run of `actors` actors: with several, the legend also
    /// gives each actor's path colour.
    pub fn for_run(rows: u32, cols: u32, width: u32, actors: usize) -> Self {
        Self::for_layer(rows, cols, width, actors, Layer::Fire, false)
    }

    /// As [`Geometry::for_run`], with the cells showing `layer` (and its legend); with
    /// `changes` (the grid changed during the run) the legend names fallen trees and
    /// cleared obstacles.
    pub fn for_layer(
        rows: u32,
        cols: u32,
        width: u32,
        actors: usize,
        layer: Layer,
        changes: bool,
    ) -> Self {
        Self::for_run_to(rows, cols, width, actors, layer, changes, 0)
    }

    /// As [`Geometry::for_layer`], for a run that ends at `end_ns`: the arrival layer's
    /// bands fit it.
    pub fn for_run_to(
        rows: u32,
        cols: u32,
        width: u32,
        actors: usize,
        layer: Layer,
        changes: bool,
        end_ns: u64,
    ) -> Self {
        let w = f64::from(width);
        let margin = (w * 0.03).round().max(8.0);
        let span = w - 2.0 * margin;
        let cell = span / f64::from(rows.max(cols));
        let (gw, gh) = (cell * f64::from(cols), cell * f64::from(rows));
        let gx = margin + (span - gw) / 2.0;
        let gy = margin;
        let font = (w / 50.0).round().clamp(9.0, 20.0);
        let legend_y = gy + gh + margin;
        let band_ns = if layer == Layer::Arrival {
            legend::band_ns(end_ns)
        } else {
            0
        };
        let entries = legend::entries(layer, actors, changes, end_ns, band_ns);
        let mut geo = Self {
            width,
            height: 0,
            rows,
            cols,
            cell,
            gx,
            gy,
            margin,
            font,
            legend_y,
            legend: Vec::new(),
            layer,
            band_ns,
            sensing: None,
        };
        geo.flow(entries);
        geo
    }

    /// Lays the legend's `entries` out in lines under the grid, and the picture's height
    /// after them.
    fn flow(&mut self, entries: Vec<(Key, String)>) {
        let (w, margin, font) = (f64::from(self.width), self.margin, self.font);
        let line = 1.7 * font;
        // The first legend line holds the time; entries flow below it.
        let (mut x, mut y) = (margin, self.legend_y + line);
        self.legend.clear();
        for (key, label) in entries {
            let item = 1.4 * font + text_width(&label, font) + 1.2 * font;
            if x + item > w - margin && x > margin {
                x = margin;
                y += line;
            }
            self.legend.push((key, label, x, y));
            x += item;
        }
        self.height = (y + line + margin * 0.5).ceil() as u32;
    }

    /// The same geometry, with the sensors the coverage layer draws (and, on the energy
    /// layer, those that stand anywhere: the legend then names the cells none stands in).
    pub fn with_sensing(mut self, sensing: Option<Arc<Sensing>>) -> Self {
        if self.layer == Layer::Energy && sensing.is_some() && self.sensing.is_none() {
            let mut entries: Vec<(Key, String)> =
                self.legend.drain(..).map(|(k, l, _, _)| (k, l)).collect();
            let at = entries
                .iter()
                .position(|(k, _)| matches!(k, Key::Fill(c) if *c == colour::ENERGY_DEAD))
                .map_or(entries.len(), |i| i + 1);
            entries.insert(at, (Key::Fill(colour::NO_SENSOR), "no sensor".to_string()));
            self.flow(entries);
        }
        self.sensing = sensing;
        self
    }

    /// Pixel position of the centre of the cell with row-major index `i`.
    fn centre_of(&self, i: usize) -> (f64, f64) {
        let i = i as u32;
        self.centre(Cell::new(i / self.cols + 1, i % self.cols + 1))
    }

    /// Pixel position of a cell's centre.
    pub fn centre(&self, c: Cell) -> (f64, f64) {
        (
            self.gx + (f64::from(c.col) - 0.5) * self.cell,
            self.gy + (f64::from(c.row) - 0.5) * self.cell,
        )
    }

    fn actor_radii(&self) -> (f64, f64) {
        ((0.42 * self.cell).max(7.0), (0.3 * self.cell).max(5.0))
    }

    fn line_width(&self) -> f64 {
        (0.16 * self.cell).clamp(2.0, 12.0)
    }
}

/// A number for SVG: at most two decimals, no trailing zeros.
fn num(x: f64) -> String {
    let s = format!("{x:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

fn hex(c: [u8; 4]) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

fn escape(s: &str) -> String {
    wsan_model::text::xml(s)
}

/// The colour a cell is filled with (dead sensors darken it when too small for a cross).
fn cell_colour(snap: &Snapshot, geo: &Geometry, i: usize) -> [u8; 4] {
    if geo.layer == Layer::Energy {
        // Obstacles have sensors too: every cell shows its sensor's battery, full before
        // the first frame.
        return snap.view.energy_colour(i).unwrap_or(colour::energy(255));
    }
    if geo.layer == Layer::Arrival {
        return match snap.arrival_ns[i] {
            u64::MAX => match snap.view.base(i) {
                colour::FUEL => UNREACHED,
                other => other,
            },
            t => BANDS[((t / geo.band_ns.max(1)) as usize).min(BANDS.len() - 1)],
        };
    }
    let base = snap.view.base(i);
    if geo.cell < DEAD_CROSS_FROM {
        snap.view.shaded(i, base)
    } else {
        base
    }
}

/// Runs of equal colour along each row: (row, first column, last column, colour).
fn cell_runs(snap: &Snapshot, geo: &Geometry) -> Vec<(u32, u32, u32, [u8; 4])> {
    let cols = geo.cols as usize;
    let mut runs = Vec::new();
    for r in 0..geo.rows {
        let row = r as usize * cols;
        let mut first = 0;
        let mut current = cell_colour(snap, geo, row);
        for c in 1..=cols {
            let next = (c < cols).then(|| cell_colour(snap, geo, row + c));
            if next != Some(current) {
                runs.push((r + 1, first as u32 + 1, c as u32, current));
                if let Some(n) = next {
                    current = n;
                    first = c;
                }
            }
        }
    }
    runs
}

fn run_rect(geo: &Geometry, run: &(u32, u32, u32, [u8; 4])) -> (f64, f64, f64, f64) {
    let (r, c0, c1, _) = *run;
    (
        geo.gx + f64::from(c0 - 1) * geo.cell,
        geo.gy + f64::from(r - 1) * geo.cell,
        f64::from(c1 - c0 + 1) * geo.cell,
        geo.cell,
    )
}

/// Cells narrower than this many pixels get their paths simplified to the pixels.
const SIMPLIFY_UNDER: f64 = 4.0;
/// The most points a path is drawn with: a longer one is simplified more coarsely, so a frame
/// costs the same however long the path (a plan of millions of cells in a small picture).
const MAX_PATH_POINTS: usize = 4_000;

/// Path data through the centres of `cells`, broken at burning cells: a line stops at the
/// edge of a cell on fire (half-way to its centre), so the fire stays visible. When cells
/// are narrower than [`SIMPLIFY_UNDER`] pixels, each stretch of the line is simplified: a
/// point within the tolerance of the last one kept is dropped (the ends stay), the tolerance
/// one pixel, doubled until the line has at most [`MAX_PATH_POINTS`] points.
fn polyline(snap: &Snapshot, geo: &Geometry, cells: &[Cell]) -> Line {
    let cols = geo.cols as usize;
    let burning = |c: Cell| {
        snap.view
            .phase((c.row - 1) as usize * cols + (c.col - 1) as usize)
            == Phase::Burning
    };
    // Stretches of the line, each a list of points.
    let mut parts: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut pen: Option<(f64, f64)> = None;
    for w in cells.windows(2) {
        let (a, b) = (geo.centre(w[0]), geo.centre(w[1]));
        let mid = ((a.0 + b.0) / 2.0, (a.1 + b.1) / 2.0);
        let (ba, bb) = (burning(w[0]), burning(w[1]));
        if ba && bb {
            pen = None;
            continue;
        }
        let from = if ba { mid } else { a };
        let to = if bb { mid } else { b };
        if pen != Some(from) {
            parts.push(vec![from]);
        }
        if let Some(part) = parts.last_mut() {
            part.push(to);
        }
        pen = if bb { None } else { Some(to) };
    }
    if geo.cell < SIMPLIFY_UNDER {
        let mut tol = 1.0;
        loop {
            let kept: Vec<Vec<(f64, f64)>> = parts.iter().map(|p| simplify(p, tol)).collect();
            if kept.iter().map(Vec::len).sum::<usize>() <= MAX_PATH_POINTS || tol > 1e6 {
                parts = kept;
                break;
            }
            tol *= 2.0;
        }
    }
    let mut d = String::new();
    let mut length = 0.0;
    for part in &parts {
        for (k, p) in part.iter().enumerate() {
            let op = if k == 0 { 'M' } else { 'L' };
            let _ = write!(d, "{op}{} {}", num(p.0), num(p.1));
            if k > 0 {
                let q = part[k - 1];
                length += ((p.0 - q.0).powi(2) + (p.1 - q.1).powi(2)).sqrt();
            }
        }
    }
    Line { d, length }
}

/// SVG path data and its length in pixels.
struct Line {
    d: String,
    length: f64,
}

/// The most dashes a dashed line is drawn with: a longer line has longer dashes.
const MAX_DASHES: f64 = 2_000.0;

/// `points` without those in the middle of a straight run (which change nothing drawn) and
/// without those within `tol` (in x and in y) of the last point kept; the first and the last
/// always stay.
fn simplify(points: &[(f64, f64)], tol: f64) -> Vec<(f64, f64)> {
    let Some((&last, inner)) = points.split_last() else {
        return Vec::new();
    };
    let mut out: Vec<(f64, f64)> = Vec::new();
    for (k, &p) in inner.iter().enumerate() {
        let next = points[k + 1];
        let Some(&q) = out.last() else {
            out.push(p);
            continue;
        };
        let near = (p.0 - q.0).abs() < tol && (p.1 - q.1).abs() < tol;
        // q → p → next without a turn: p lies on the segment from q to next.
        let (ux, uy, vx, vy) = (p.0 - q.0, p.1 - q.1, next.0 - p.0, next.1 - p.1);
        let scale = (ux.abs() + uy.abs()) * (vx.abs() + vy.abs());
        let straight = (ux * vy - uy * vx).abs() <= 1e-9 * scale && ux * vx + uy * vy > 0.0;
        if !(near || straight) {
            out.push(p);
        }
    }
    out.push(last);
    out
}

fn path_line(out: &mut String, line: &Line, width: f64, dashed: bool, colour: [u8; 4]) {
    let d = &line.d;
    if d.is_empty() {
        return;
    }
    let dash = if dashed {
        let stretch = (line.length / (5.0 * width * MAX_DASHES)).max(1.0);
        format!(
            " stroke-dasharray=\"{} {}\"",
            num(width * 3.0 * stretch),
            num(width * 2.0 * stretch)
        )
    } else {
        String::new()
    };
    let _ = write!(
        out,
        "<path d=\"{d}\" fill=\"none\" stroke=\"{PATH_EDGE}\" stroke-width=\"{}\" stroke-linecap=\"round\" stroke-linejoin=\"round\"{dash}/>\
         <path d=\"{d}\" fill=\"none\" stroke=\"{}\" stroke-width=\"{}\" stroke-linecap=\"round\" stroke-linejoin=\"round\"{dash}/>",
        num(width * 1.6),
        hex(colour),
        num(width)
    );
}

/// A square of side `side` centred on `(x, y)`; `extra` adds attributes (a stroke).
fn square(out: &mut String, x: f64, y: f64, side: f64, fill: &str, extra: &str) {
    let _ = write!(
        out,
        "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{fill}\"{extra}/>",
        num(x - side / 2.0),
        num(y - side / 2.0),
        num(side),
        num(side)
    );
}

fn corner_square(out: &mut String, x: f64, y: f64, side: f64) {
    square(
        out,
        x,
        y,
        side,
        CORNER,
        " stroke=\"#ffffff\" stroke-width=\"1\"",
    );
}

fn actor_oval(out: &mut String, x: f64, y: f64, rx: f64, ry: f64, fill: [u8; 4]) {
    let _ = write!(
        out,
        "<ellipse cx=\"{}\" cy=\"{}\" rx=\"{}\" ry=\"{}\" fill=\"{}\" stroke=\"{INK}\" stroke-width=\"{}\"/>",
        num(x),
        num(y),
        num(rx),
        num(ry),
        hex(fill),
        num((rx * 0.08).clamp(1.0, 3.0))
    );
}

fn cross(d: &mut String, x: f64, y: f64, half: f64) {
    let _ = write!(
        d,
        "M{} {}L{} {}M{} {}L{} {}",
        num(x - half),
        num(y - half),
        num(x + half),
        num(y + half),
        num(x - half),
        num(y + half),
        num(x + half),
        num(y - half)
    );
}

/// Everything but the cells, as SVG elements.
fn overlay(snap: &Snapshot, geo: &Geometry, caption: &str) -> String {
    let mut out = String::new();
    let (cell, gx, gy) = (geo.cell, geo.gx, geo.gy);
    let (gw, gh) = (cell * f64::from(geo.cols), cell * f64::from(geo.rows));
    if cell >= GRID_LINES_FROM {
        let mut d = String::new();
        for c in 1..geo.cols {
            let x = gx + f64::from(c) * cell;
            let _ = write!(d, "M{} {}V{}", num(x), num(gy), num(gy + gh));
        }
        for r in 1..geo.rows {
            let y = gy + f64::from(r) * cell;
            let _ = write!(d, "M{} {}H{}", num(gx), num(y), num(gx + gw));
        }
        let _ = write!(
            out,
            "<path d=\"{d}\" fill=\"none\" stroke=\"#000000\" stroke-opacity=\"0.14\" stroke-width=\"1\"/>"
        );
    }
    let _ = write!(
        out,
        "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#444444\" stroke-width=\"1\"/>",
        num(gx),
        num(gy),
        num(gw),
        num(gh)
    );
    if cell >= DEAD_CROSS_FROM && geo.layer == Layer::Fire {
        // A cross in the cell's upper-left quarter, clear of its centre: white on burned
        // (dark) cells, black elsewhere.
        let (mut dark, mut light) = (String::new(), String::new());
        for i in 0..snap.view.cells.len() {
            if snap.view.dead(i) {
                let (x, y) = geo.centre_of(i);
                let d = if snap.view.phase(i) == Phase::Burned {
                    &mut light
                } else {
                    &mut dark
                };
                cross(d, x - 0.25 * cell, y - 0.25 * cell, 0.14 * cell);
            }
        }
        for (d, ink) in [(dark, "#111111"), (light, "#ffffff")] {
            if !d.is_empty() {
                let _ = write!(
                    out,
                    "<path d=\"{d}\" stroke=\"{ink}\" stroke-width=\"{}\" stroke-linecap=\"round\"/>",
                    num((0.07 * cell).max(1.0))
                );
            }
        }
    }
    if cell < MIN_FIRE_PX && geo.layer != Layer::Arrival {
        // Cells under a pixel or so would let a small fire vanish: burning cells are drawn
        // again, MIN_FIRE_PX wide, over their neighbours.
        let fire = hex(colour::BURNING);
        for (i, state) in snap.view.cells.iter().enumerate() {
            if state.is_burning() {
                let (x, y) = geo.centre_of(i);
                square(&mut out, x, y, MIN_FIRE_PX, &fire, "");
            }
        }
    }
    match (geo.layer, &geo.sensing) {
        (Layer::Coverage, Some(s)) => coverage::marks(&mut out, snap, geo, s),
        (Layer::Energy, Some(s)) => coverage::energy_marks(&mut out, snap, geo, s),
        _ => {}
    }
    let lw = geo.line_width();
    // The arrival layer's isochrones are what it shows: no paths over them.
    let trails = if geo.layer == Layer::Arrival {
        &[][..]
    } else {
        &snap.trails[..]
    };
    for (a, trail) in trails.iter().enumerate() {
        let c = colour::path(a);
        path_line(&mut out, &polyline(snap, geo, trail), lw, false, c);
        path_line(
            &mut out,
            &polyline(snap, geo, snap.ahead(a)),
            lw * 0.75,
            true,
            c,
        );
    }
    let side = (0.6 * cell).clamp(10.0, (geo.margin * 1.2).max(10.0));
    for (x, y) in [(gx, gy), (gx + gw, gy), (gx, gy + gh), (gx + gw, gy + gh)] {
        corner_square(&mut out, x, y, side);
    }
    let (rx, ry) = geo.actor_radii();
    let fleet = snap.view.actors.len() > 1;
    if fleet {
        // Which fires each actor took: a dot of its colour on every cell it put out.
        for &(i, a) in &snap.view.put_out_by {
            let (x, y) = geo.centre_of(i);
            let _ = write!(
                out,
                "<circle cx=\"{}\" cy=\"{}\" r=\"{}\" fill=\"{}\" stroke=\"{INK}\" stroke-width=\"{}\"/>",
                num(x),
                num(y),
                num((0.22 * cell).max(1.0)),
                hex(colour::path(a as usize)),
                num((0.04 * cell).clamp(0.5, 1.5))
            );
        }
    }
    for (a, c) in snap.view.actors.iter().enumerate() {
        let (x, y) = geo.centre(*c);
        // With several actors each wears its own colour (its path's); one is the paper's green.
        let fill = if fleet {
            colour::path(a)
        } else {
            colour::ACTOR
        };
        actor_oval(&mut out, x, y, rx, ry, fill);
        if snap.view.broken.get(a).copied().unwrap_or(false) {
            let mut d = String::new();
            cross(&mut d, x, y, ry * 0.8);
            let _ = write!(
                out,
                "<path d=\"{d}\" stroke=\"{INK}\" stroke-width=\"{}\" stroke-linecap=\"round\"/>",
                num((ry * 0.25).max(1.0))
            );
        }
    }
    legend::draw(&mut out, geo, snap.time_ns, caption);
    out
}

fn document(geo: &Geometry, body: &str) -> String {
    format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\">{body}</svg>\n",
        w = geo.width,
        h = geo.height
    )
}

/// The picture as an SVG document: cells as rectangles (runs of equal colour merged).
pub fn svg(snap: &Snapshot, geo: &Geometry, caption: &str) -> String {
    let mut body = format!(
        "<rect width=\"{}\" height=\"{}\" fill=\"#ffffff\"/><g shape-rendering=\"crispEdges\">",
        geo.width, geo.height
    );
    for run in cell_runs(snap, geo) {
        let (x, y, w, h) = run_rect(geo, &run);
        let _ = write!(
            body,
            "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{}\"/>",
            num(x),
            num(y),
            num(w),
            num(h),
            hex(run.3)
        );
    }
    body.push_str("</g>");
    if let (Layer::Coverage, Some(s)) = (geo.layer, &geo.sensing) {
        coverage::svg_shade(&mut body, snap, geo, s);
    }
    body.push_str(&overlay(snap, geo, caption));
    document(geo, &body)
}

/// The picture as pixels.
pub fn raster(
    snap: &Snapshot,
    geo: &Geometry,
    caption: &str,
) -> Result<tiny_skia::Pixmap, ViewError> {
    let mut pixmap = tiny_skia::Pixmap::new(geo.width, geo.height).ok_or_else(|| {
        ViewError::Render(format!(
            "cannot allocate a {} x {} picture",
            geo.width, geo.height
        ))
    })?;
    pixmap.fill(tiny_skia::Color::WHITE);
    let mut paint = tiny_skia::Paint {
        anti_alias: false,
        ..tiny_skia::Paint::default()
    };
    for run in cell_runs(snap, geo) {
        let (x, y, w, h) = run_rect(geo, &run);
        let c = run.3;
        paint.set_color_rgba8(c[0], c[1], c[2], c[3]);
        if let Some(rect) = tiny_skia::Rect::from_xywh(x as f32, y as f32, w as f32, h as f32) {
            pixmap.fill_rect(rect, &paint, tiny_skia::Transform::identity(), None);
        }
    }
    if let (Layer::Coverage, Some(s)) = (geo.layer, &geo.sensing) {
        coverage::paint(&mut pixmap, snap, geo, s);
    }
    let tree = font::parse_svg(&document(geo, &overlay(snap, geo, caption)))
        .map_err(|e| ViewError::Render(format!("the picture's own SVG does not parse: {e}")))?;
    resvg::render(
        &tree,
        tiny_skia::Transform::identity(),
        &mut pixmap.as_mut(),
    );
    Ok(pixmap)
}

#[cfg(test)]
mod tests;
