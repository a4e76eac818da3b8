//! The legend under a picture: which entries each layer shows, the arrival layer's bands,
//! and how the entries are drawn.

use std::fmt::Write as _;

use wsan_trace::view::colour;

use super::{
    actor_oval, corner_square, coverage, cross, escape, hex, num, path_line, square, Geometry,
    Layer, Line,
};
use crate::font;

/// What a legend entry shows.
#[derive(Clone, Copy, Debug)]
pub(super) enum Key {
    Fill([u8; 4]),
    Actor,
    Path,
    Planned,
    Dead,
    Corner,
    /// Actor `i`'s path colour, when there are several.
    ActorPath(usize),
    /// Text only: how many actors the legend leaves out.
    More,
    /// A battery level's colour on the energy layer.
    Level(u8),
    /// An arrival band's colour on the arrival layer.
    Band(u8),
    /// Ground no live sensor senses, on the coverage layer.
    Uncovered,
    /// A sensing disc's outline.
    Disc,
    /// A live sensor where it stands.
    Sensor,
}

/// With several actors the legend names this many paths' colours, then how many more.
const LEGEND_ACTORS: usize = 8;

const LEGEND: [(Key, &str); 11] = [
    (Key::Fill(colour::FUEL), "fuel"),
    (Key::Fill(colour::BARE), "no fuel"),
    (Key::Fill(colour::BURNING), "burning"),
    (Key::Fill(colour::BURNED), "burned out"),
    (Key::Fill(colour::EXTINGUISHED), "put out"),
    (Key::Fill(colour::OBSTACLE), "obstacle"),
    (Key::Actor, "actor"),
    (Key::Path, "path so far"),
    (Key::Planned, "planned"),
    (Key::Dead, "dead sensor"),
    (Key::Corner, "corner node"),
];

const ENERGY_LEGEND: [(Key, &str); 9] = [
    (Key::Fill(colour::OBSTACLE), "battery:"),
    (Key::Level(0), "empty"),
    (Key::Level(128), "half"),
    (Key::Level(255), "full"),
    (Key::Fill(colour::ENERGY_DEAD), "dead sensor"),
    (Key::Actor, "actor"),
    (Key::Path, "path so far"),
    (Key::Planned, "planned"),
    (Key::Corner, "corner node"),
];

/// The coverage layer's entries after the fire layer's fills (its other entries follow).
const COVERAGE_LEGEND: [(Key, &str); 3] = [
    (Key::Uncovered, "not sensed"),
    (Key::Sensor, "sensor"),
    (Key::Disc, "sensing range"),
];

/// How many of [`LEGEND`]'s entries are the cells' fills.
const FILLS: usize = 6;

/// The arrival layer's bands, early to late (viridis).
pub const BANDS: [[u8; 4]; 10] = [
    [0x44, 0x01, 0x54, 255],
    [0x48, 0x28, 0x78, 255],
    [0x3e, 0x49, 0x89, 255],
    [0x31, 0x68, 0x8e, 255],
    [0x26, 0x82, 0x8e, 255],
    [0x1f, 0x9e, 0x89, 255],
    [0x35, 0xb7, 0x79, 255],
    [0x6e, 0xce, 0x58, 255],
    [0xb5, 0xde, 0x2b, 255],
    [0xfd, 0xe7, 0x25, 255],
];

/// Fuel the fire has not reached, on the arrival layer.
pub(super) const UNREACHED: [u8; 4] = [0xee, 0xee, 0xee, 255];

/// The width of an arrival band for a run that ends at `end_ns`: the least of 1, 2, 5, 10,
/// 15 and 30 s, 1, 2, 5, 10, 15 and 30 min, 1, 2, 3, 6 and 12 h, then whole days, that
/// fits the run in [`BANDS`]`.len()` bands.
pub fn band_ns(end_ns: u64) -> u64 {
    const S: u64 = 1_000_000_000;
    let steps = [
        1, 2, 5, 10, 15, 30, 60, 120, 300, 600, 900, 1800, 3600, 7200, 10800, 21600, 43200,
    ];
    let n = BANDS.len() as u64;
    for s in steps {
        if (s * S).saturating_mul(n) > end_ns {
            return s * S;
        }
    }
    let day = 86_400 * S;
    (end_ns / n / day + 1).saturating_mul(day)
}

/// A band's start as a legend writes it: `0`, `30 s`, `15 min`, `2 h`.
fn band_label(ns: u64) -> String {
    let s = ns / 1_000_000_000;
    match s {
        0 => "0".to_string(),
        s if s % 3600 == 0 => format!("{} h", s / 3600),
        s if s % 60 == 0 => format!("{} min", s / 60),
        s => format!("{s} s"),
    }
}

/// The legend's entries for `layer`, a run of `actors` actors (`changes`: the grid changed
/// during it) that ends at `end_ns`, its arrival bands `band_ns` wide.
pub(super) fn entries(
    layer: Layer,
    actors: usize,
    changes: bool,
    end_ns: u64,
    band_ns: u64,
) -> Vec<(Key, String)> {
    let keys: &[(Key, &str)] = match layer {
        Layer::Fire => &LEGEND,
        Layer::Coverage => &LEGEND,
        // The first entry is a heading, drawn as text only.
        Layer::Energy => &ENERGY_LEGEND,
        Layer::Arrival => &[],
    };
    let mut entries: Vec<(Key, String)> =
        keys.iter().map(|(k, l)| (*k, (*l).to_string())).collect();
    if layer == Layer::Energy {
        entries[0].0 = Key::More;
    }
    if layer == Layer::Coverage {
        let extra = COVERAGE_LEGEND.iter().map(|(k, l)| (*k, (*l).to_string()));
        entries.splice(FILLS..FILLS, extra);
        if actors == 0 {
            // No actor walks here (a deployment drawn without a run, or a run without
            // actors): nothing to say of actors and their paths.
            entries.retain(|(k, _)| !matches!(k, Key::Actor | Key::Path | Key::Planned));
        }
    }
    if layer == Layer::Arrival {
        entries.push((Key::More, "fire arrived from:".to_string()));
        let bands = end_ns / band_ns + 1;
        for b in 0..bands.min(BANDS.len() as u64) {
            entries.push((Key::Band(b as u8), band_label(b * band_ns)));
        }
        for (k, l) in [
            (Key::Fill(UNREACHED), "not reached"),
            (Key::Fill(colour::BARE), "no fuel"),
            (Key::Fill(colour::OBSTACLE), "obstacle"),
            (Key::Actor, "actor"),
            (Key::Corner, "corner node"),
        ] {
            if matches!(k, Key::Actor) && actors == 0 {
                continue;
            }
            entries.push((k, l.to_string()));
        }
    }
    if changes && matches!(layer, Layer::Fire | Layer::Coverage) {
        let at = entries.len().min(6);
        entries.insert(at, (Key::Fill(colour::FALLEN), "fallen tree".to_string()));
        entries.insert(at + 1, (Key::Fill(colour::CLEARED), "cleared".to_string()));
    }
    if actors > 1 {
        // A fleet's actors each wear their own colour: each is shown as drawn, and the
        // paper's one green actor is not.
        entries.retain(|(k, _)| !matches!(k, Key::Actor));
        entries.extend(
            (0..actors.min(LEGEND_ACTORS)).map(|a| (Key::ActorPath(a), format!("actor {a}"))),
        );
        if actors > LEGEND_ACTORS {
            entries.push((
                Key::More,
                format!("+{} more actors", actors - LEGEND_ACTORS),
            ));
        }
    }
    entries
}

/// The SVG path of a legend swatch's line: across the swatch at `(sx, sy)` of side `s`,
/// through its middle.
fn legend_stroke(sx: f64, sy: f64, s: f64) -> String {
    format!(
        "M{} {}L{} {}",
        num(sx),
        num(sy + s / 2.0),
        num(sx + s),
        num(sy + s / 2.0)
    )
}

/// The legend under the grid: the time and caption, then each entry's swatch and label.
pub(super) fn draw(out: &mut String, geo: &Geometry, time_ns: u64, caption: &str) {
    let f = geo.font;
    let family = font::SVG_FAMILY;
    // The time and caption on one line: a smaller font if they do not fit, and the caption
    // cut short (with an ellipsis) if even that is not enough.
    let time = format!("t = {:.3} s", time_ns as f64 / 1e9);
    let room = f64::from(geo.width) - 2.0 * geo.margin;
    let chars = |c: &str| time.chars().count() + 3 + c.chars().count();
    let size = (room / (chars(caption) as f64 * 0.62)).clamp(7.0, f);
    let fits = ((room / (size * 0.62)) as usize).saturating_sub(time.chars().count() + 3);
    let caption: String = if caption.chars().count() > fits {
        let mut c: String = caption.chars().take(fits.saturating_sub(1)).collect();
        c.push('…');
        c
    } else {
        caption.to_string()
    };
    let _ = write!(
        out,
        "<text x=\"{}\" y=\"{}\" font-family=\"{family}\" font-size=\"{}\" fill=\"#111111\"><tspan font-weight=\"bold\">{time}</tspan> · {}</text>",
        num(geo.margin),
        num(geo.legend_y + f),
        num(size),
        escape(&caption)
    );
    for (key, label, x, y) in &geo.legend {
        let (sx, sy, s) = (*x, *y + 0.15 * f, f);
        match key {
            // A filled square of the entry's colour (a fill, a battery level, a band).
            Key::Fill(c) => square_of(out, sx, sy, s, *c),
            Key::Level(l) => square_of(out, sx, sy, s, colour::energy(*l)),
            Key::Band(b) => square_of(out, sx, sy, s, BANDS[usize::from(*b)]),
            Key::Actor => actor_oval(
                out,
                sx + s / 2.0,
                sy + s / 2.0,
                s * 0.5,
                s * 0.36,
                colour::ACTOR,
            ),
            Key::Path | Key::Planned => {
                let d = Line {
                    d: legend_stroke(sx, sy, s),
                    length: s,
                };
                let w = (s * 0.22).max(2.0);
                match key {
                    Key::Path => path_line(out, &d, w, false, colour::PATH),
                    _ => path_line(out, &d, w * 0.75, true, colour::PATH),
                }
            }
            Key::ActorPath(a) => {
                // The actor as the grid draws it: an oval of its colour on its path's line.
                let d = Line {
                    d: legend_stroke(sx, sy, s),
                    length: s,
                };
                path_line(out, &d, (s * 0.22).max(2.0), false, colour::path(*a));
                actor_oval(
                    out,
                    sx + s / 2.0,
                    sy + s / 2.0,
                    s * 0.42,
                    s * 0.3,
                    colour::path(*a),
                );
            }
            Key::Dead => {
                let mut d = String::new();
                cross(&mut d, sx + s / 2.0, sy + s / 2.0, s * 0.35);
                let _ = write!(
                    out,
                    "<path d=\"{d}\" stroke=\"#111111\" stroke-width=\"{}\" stroke-linecap=\"round\"/>",
                    num((s * 0.12).max(1.0))
                );
            }
            Key::Corner => corner_square(out, sx + s / 2.0, sy + s / 2.0, s * 0.8),
            Key::Uncovered => square_of(out, sx, sy, s, coverage::shade(colour::FUEL)),
            Key::Disc => {
                let _ = write!(
                    out,
                    "<circle cx=\"{}\" cy=\"{}\" r=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"{}\"/>",
                    num(sx + s / 2.0),
                    num(sy + s / 2.0),
                    num(s * 0.45),
                    coverage::DISC,
                    num((s * 0.08).max(1.0))
                );
            }
            Key::Sensor => {
                let _ = write!(
                    out,
                    "<circle cx=\"{}\" cy=\"{}\" r=\"{}\" fill=\"{}\"/>",
                    num(sx + s / 2.0),
                    num(sy + s / 2.0),
                    num(s * 0.18),
                    coverage::SENSOR
                );
            }
            Key::More => {}
        }
        let _ = write!(
            out,
            "<text x=\"{}\" y=\"{}\" font-family=\"{family}\" font-size=\"{}\" fill=\"#222222\">{}</text>",
            num(sx + 1.4 * f),
            num(*y + f),
            num(f * 0.9),
            escape(label)
        );
    }
}

/// A swatch: a bordered square of side `s` and colour `c`, its top-left corner at `(sx, sy)`.
fn square_of(out: &mut String, sx: f64, sy: f64, s: f64, c: [u8; 4]) {
    square(
        out,
        sx + s / 2.0,
        sy + s / 2.0,
        s,
        &hex(c),
        " stroke=\"#444444\" stroke-width=\"0.8\"",
    );
}
