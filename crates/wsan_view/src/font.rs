//! The one font every picture is drawn with, embedded so that a PNG or GIF comes out the
//! same on every machine, whatever fonts it has installed.
//!
//! Rasters are drawn without a text engine: before an SVG is handed to `resvg`, every
//! `<text>` element in it is replaced by the outlines of its glyphs in the embedded font
//! (advances and kerning from the font, `text-anchor`, `dy` and `transform` honoured). SVG
//! files keep their text as text.

use std::fmt::Write as _;
use std::sync::OnceLock;

use ab_glyph::{Font, FontRef, OutlineCurve};
use resvg::usvg;

/// DejaVu Sans, cut down to the characters pictures use (see `fonts/SOURCES.md`).
pub const FONT: &[u8] = include_bytes!("../fonts/DejaVuSans-subset.ttf");

/// The family name SVG text asks for; `sans-serif` falls back to it as well.
pub const FAMILY: &str = "DejaVu Sans";

/// The `font-family` written into SVG files: ours first, then what any viewer has.
pub const SVG_FAMILY: &str = "DejaVu Sans, Verdana, sans-serif";

fn font() -> Option<&'static FontRef<'static>> {
    static FONT_REF: OnceLock<Option<FontRef<'static>>> = OnceLock::new();
    FONT_REF
        .get_or_init(|| FontRef::try_from_slice(FONT).ok())
        .as_ref()
}

/// Parses SVG text for a raster: its text drawn as glyph outlines of the embedded font.
pub fn parse_svg(svg: &str) -> Result<usvg::Tree, usvg::Error> {
    usvg::Tree::from_str(&outline_text(svg), &usvg::Options::default())
}

/// Registers the embedded font with plotters (for its text measurements) once.
pub fn register_for_plots() {
    static DONE: OnceLock<()> = OnceLock::new();
    DONE.get_or_init(|| {
        // The font is ours and known to parse; a failure would only leave plotters without
        // text, which the plot tests would catch.
        let _ =
            plotters::style::register_font("sans-serif", plotters::style::FontStyle::Normal, FONT);
    });
}

/// The advance width of `text` at `size` pixels, kerning included.
pub fn text_width(text: &str, size: f64) -> f64 {
    let Some(f) = font() else {
        return text.chars().count() as f64 * 0.62 * size;
    };
    let scale = size / f64::from(f.units_per_em().unwrap_or(2048.0));
    let mut w = 0.0;
    let mut prev = None;
    for c in text.chars() {
        let id = f.glyph_id(c);
        if let Some(p) = prev {
            w += f64::from(f.kern_unscaled(p, id));
        }
        w += f64::from(f.h_advance_unscaled(id));
        prev = Some(id);
    }
    w * scale
}

/// Appends the outline of `text` with its baseline starting at `(x, y)`, `size` pixels
/// tall, as path data; returns the pen's x at the end.
fn outline(d: &mut String, text: &str, x: f64, y: f64, size: f64) -> f64 {
    let Some(f) = font() else { return x };
    let s = size / f64::from(f.units_per_em().unwrap_or(2048.0));
    let mut pen = x;
    let mut prev = None;
    for c in text.chars() {
        let id = f.glyph_id(c);
        if let Some(p) = prev {
            pen += f64::from(f.kern_unscaled(p, id)) * s;
        }
        prev = Some(id);
        if let Some(o) = f.outline(id) {
            let pt = |p: ab_glyph::Point| (pen + f64::from(p.x) * s, y - f64::from(p.y) * s);
            let mut at: Option<(f64, f64)> = None;
            for curve in &o.curves {
                let (start, end) = match curve {
                    OutlineCurve::Line(a, b) => (pt(*a), pt(*b)),
                    OutlineCurve::Quad(a, _, b) => (pt(*a), pt(*b)),
                    OutlineCurve::Cubic(a, _, _, b) => (pt(*a), pt(*b)),
                };
                if at != Some(start) {
                    if at.is_some() {
                        d.push('Z');
                    }
                    let _ = write!(d, "M{:.2} {:.2}", start.0, start.1);
                }
                match curve {
                    OutlineCurve::Line(..) => {
                        let _ = write!(d, "L{:.2} {:.2}", end.0, end.1);
                    }
                    OutlineCurve::Quad(_, c1, _) => {
                        let c1 = pt(*c1);
                        let _ = write!(d, "Q{:.2} {:.2} {:.2} {:.2}", c1.0, c1.1, end.0, end.1);
                    }
                    OutlineCurve::Cubic(_, c1, c2, _) => {
                        let (c1, c2) = (pt(*c1), pt(*c2));
                        let _ = write!(
                            d,
                            "C{:.2} {:.2} {:.2} {:.2} {:.2} {:.2}",
                            c1.0, c1.1, c2.0, c2.1, end.0, end.1
                        );
                    }
                }
                at = Some(end);
            }
            if at.is_some() {
                d.push('Z');
            }
        }
        pen += f64::from(f.h_advance_unscaled(id)) * s;
    }
    pen
}

/// The attributes of a start tag's inside (`x="1" fill="#000"`), in order.
fn attributes(tag: &str) -> Vec<(&str, &str)> {
    let mut out = Vec::new();
    let mut rest = tag;
    while let Some(eq) = rest.find("=\"") {
        let name = rest[..eq].trim();
        let after = &rest[eq + 2..];
        let Some(close) = after.find('"') else { break };
        out.push((name.rsplit(' ').next().unwrap_or(name), &after[..close]));
        rest = &after[close + 1..];
    }
    out
}

/// XML character data with its entities decoded.
fn unescape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    let mut rest = s;
    while let Some(amp) = rest.find('&') {
        out.push_str(&rest[..amp]);
        let tail = &rest[amp..];
        let Some(semi) = tail.find(';') else {
            out.push_str(tail);
            return out;
        };
        let entity = &tail[1..semi];
        let ch = match entity {
            "amp" => Some('&'),
            "lt" => Some('<'),
            "gt" => Some('>'),
            "quot" => Some('"'),
            "apos" => Some('\''),
            e => e
                .strip_prefix("#x")
                .and_then(|h| u32::from_str_radix(h, 16).ok())
                .or_else(|| e.strip_prefix('#').and_then(|n| n.parse().ok()))
                .and_then(char::from_u32),
        };
        match ch {
            Some(c) => out.push(c),
            None => out.push_str(&tail[..=semi]),
        }
        rest = &tail[semi + 1..];
    }
    out.push_str(rest);
    out
}

/// A length in an SVG attribute (`12`, `0.76em`, `0.5ex`) in pixels at font `size`.
fn length(v: &str, size: f64) -> f64 {
    let v = v.trim();
    if let Some(n) = v.strip_suffix("em") {
        n.parse::<f64>().unwrap_or(0.0) * size
    } else if let Some(n) = v.strip_suffix("ex") {
        n.parse::<f64>().unwrap_or(0.0) * size * 0.5
    } else {
        v.trim_end_matches("px").parse().unwrap_or(0.0)
    }
}

/// The runs of a `<text>` element's content: plain text and `<tspan>`s, each with whether
/// it is bold.
fn runs(content: &str, bold: bool) -> Vec<(String, bool)> {
    let mut out = Vec::new();
    let mut rest = content;
    while let Some(open) = rest.find("<tspan") {
        if open > 0 {
            out.push((unescape(&rest[..open]), bold));
        }
        let Some(end_tag) = rest[open..].find('>') else {
            break;
        };
        let tag = &rest[open + 6..open + end_tag];
        let inner_bold = attributes(tag)
            .iter()
            .any(|(k, v)| *k == "font-weight" && *v == "bold")
            || bold;
        let body_start = open + end_tag + 1;
        let Some(close) = rest[body_start..].find("</tspan>") else {
            break;
        };
        out.push((unescape(&rest[body_start..body_start + close]), inner_bold));
        rest = &rest[body_start + close + 8..];
    }
    if !rest.is_empty() {
        out.push((unescape(rest), bold));
    }
    // Text content is read as SVG does by default: newlines and runs of space as one space.
    out.into_iter()
        .map(|(t, b)| (t.split_whitespace().collect::<Vec<_>>().join(" "), b))
        .filter(|(t, _)| !t.is_empty())
        .collect()
}

/// `svg` with each `<text>…</text>` replaced by a `<path>` of its glyph outlines.
pub fn outline_text(svg: &str) -> String {
    let mut out = String::with_capacity(svg.len());
    let mut rest = svg;
    while let Some(open) = rest.find("<text") {
        out.push_str(&rest[..open]);
        let tail = &rest[open..];
        let (Some(tag_end), Some(close)) = (tail.find('>'), tail.find("</text>")) else {
            out.push_str(tail);
            return out;
        };
        let attrs = attributes(&tail[5..tag_end]);
        let get = |k: &str| attrs.iter().find(|(n, _)| *n == k).map(|(_, v)| *v);
        let size = get("font-size").map_or(16.0, |v| length(v, 16.0));
        let x = get("x").map_or(0.0, |v| length(v, size));
        let y =
            get("y").map_or(0.0, |v| length(v, size)) + get("dy").map_or(0.0, |v| length(v, size));
        let bold = get("font-weight") == Some("bold");
        let parts = runs(&tail[tag_end + 1..close], bold);
        // A space between runs, as the whitespace of the content gives.
        let joined: Vec<(String, bool)> = parts
            .iter()
            .enumerate()
            .map(|(i, (t, b))| {
                let spaced = if i + 1 < parts.len() {
                    format!("{t} ")
                } else {
                    t.clone()
                };
                (spaced, *b)
            })
            .collect();
        let width: f64 = joined.iter().map(|(t, _)| text_width(t, size)).sum();
        let mut pen = match get("text-anchor") {
            Some("middle") => x - width / 2.0,
            Some("end") => x - width,
            _ => x,
        };
        let fill = get("fill").unwrap_or("#000000");
        let mut extra = String::new();
        for k in ["opacity", "transform", "fill-opacity"] {
            if let Some(v) = get(k) {
                let _ = write!(extra, " {k}=\"{v}\"");
            }
        }
        for (t, b) in &joined {
            let mut d = String::new();
            let next = outline(&mut d, t, pen, y, size);
            if !d.is_empty() {
                let stroke = if *b {
                    format!(
                        " stroke=\"{fill}\" stroke-width=\"{:.2}\" stroke-linejoin=\"round\"",
                        size * 0.06
                    )
                } else {
                    String::new()
                };
                let _ = write!(out, "<path d=\"{d}\" fill=\"{fill}\"{stroke}{extra}/>");
            }
            pen = next;
        }
        rest = &tail[close + 7..];
    }
    out.push_str(rest);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_becomes_outlines_in_place() {
        let svg = "<svg xmlns=\"http://www.w3.org/2000/svg\"><text x=\"10\" y=\"20\" font-size=\"12\" fill=\"#111111\"><tspan font-weight=\"bold\">t = 1 s</tspan> · a &amp; b</text><rect/></svg>";
        let out = outline_text(svg);
        assert!(!out.contains("<text") && !out.contains("tspan"), "{out}");
        assert_eq!(
            out.matches("<path").count(),
            2,
            "a bold run and a plain one: {out}"
        );
        assert!(out.ends_with("<rect/></svg>"));
        assert!(out.contains("stroke=\"#111111\""), "bold is thickened");
        usvg::Tree::from_str(&out, &usvg::Options::default()).expect("still SVG");
    }

    #[test]
    fn anchors_move_the_text_by_its_width() {
        let w = text_width("Hello", 20.0);
        assert!(w > 40.0 && w < 70.0, "{w}");
        let start = outline_text("<text x=\"100\" y=\"50\" font-size=\"20\">Hello</text>");
        let end = outline_text(
            "<text x=\"100\" y=\"50\" font-size=\"20\" text-anchor=\"end\">Hello</text>",
        );
        let first_x = |s: &str| -> f64 {
            s.split('M')
                .nth(1)
                .and_then(|p| p.split(' ').next())
                .and_then(|x| x.parse().ok())
                .expect("a move")
        };
        assert!((first_x(&start) - first_x(&end) - w).abs() < 0.05);
        assert_eq!(unescape("a&lt;b&#x41;&#66;&amp;"), "a<bAB&");
    }
}
