//! The one font every picture is drawn with, embedded so that a PNG or GIF comes out the
//! same on every machine, whatever fonts it has installed.

use std::sync::{Arc, OnceLock};

use resvg::usvg;

/// DejaVu Sans, cut down to the characters pictures use (see `fonts/SOURCES.md`).
pub const FONT: &[u8] = include_bytes!("../fonts/DejaVuSans-subset.ttf");

/// The family name SVG text asks for; `sans-serif` falls back to it as well.
pub const FAMILY: &str = "DejaVu Sans";

/// The `font-family` written into SVG files: ours first, then what any viewer has.
pub const SVG_FAMILY: &str = "DejaVu Sans, Verdana, sans-serif";

fn database() -> Arc<usvg::fontdb::Database> {
    static DB: OnceLock<Arc<usvg::fontdb::Database>> = OnceLock::new();
    DB.get_or_init(|| {
        let mut db = usvg::fontdb::Database::new();
        db.load_font_data(FONT.to_vec());
        db.set_sans_serif_family(FAMILY);
        db.set_serif_family(FAMILY);
        db.set_monospace_family(FAMILY);
        Arc::new(db)
    })
    .clone()
}

/// Parses SVG text with the embedded font as the only one there is.
pub fn parse_svg(svg: &str) -> Result<usvg::Tree, usvg::Error> {
    let opt = usvg::Options {
        font_family: FAMILY.to_string(),
        fontdb: database(),
        ..usvg::Options::default()
    };
    usvg::Tree::from_str(svg, &opt)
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
