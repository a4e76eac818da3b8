//! Pictures of wsan runs and sweeps, drawn from files alone: a trace becomes the paper's
//! figure (PNG or SVG) at any instant or an animated GIF of the whole run; a batch's
//! `runs.csv` becomes a plot with 95% confidence intervals.
//!
//! - [`story`]: a run rebuilt from its trace, snapshot by snapshot.
//! - [`picture`]: one snapshot as SVG or pixels; [`anim`]: the whole run as a GIF.
//! - [`plot`]: a metric against an axis, one line per value of another axis.
//! - [`font`]: the embedded font, so PNGs and GIFs are the same on every machine.
//!
//! ```
//! use wsan_model::Scenario;
//! use wsan_trace::{read, record_run, RunMeta};
//! use wsan_view::{render, Format, RenderOptions};
//! let text = "[grid]\nrows = 6\ncols = 6\nobstacles = [[2, 3]]\n[fire]\nignitions = [{ cell = [1, 5] }]\n";
//! let scn = Scenario::from_toml_str(text, "demo.toml")?;
//! let meta = RunMeta::new(text, "demo.toml", &scn);
//! let (_, out, _) = record_run(&scn, &meta, std::io::Cursor::new(Vec::new()))?;
//! let trace = read(&out.into_inner())?;
//! let png = render(&trace, Format::Png, &RenderOptions { size: Some(200), ..RenderOptions::default() })?;
//! assert_eq!(png.width, 200);
//! assert!(png.bytes.starts_with(b"\x89PNG"));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![warn(missing_docs)]

pub mod anim;
pub mod font;
pub mod picture;
pub mod plot;
pub mod story;

use std::path::Path;

use wsan_trace::{Trace, TraceError};

/// Why a picture could not be made.
#[derive(Debug, thiserror::Error)]
pub enum ViewError {
    /// The trace is malformed.
    #[error(transparent)]
    Trace(#[from] TraceError),
    /// An option is out of range or contradicts the input.
    #[error("{0}")]
    Option(String),
    /// A `runs.csv` is malformed or lacks what was asked for.
    #[error("{0}")]
    Table(String),
    /// Drawing or encoding failed.
    #[error("{0}")]
    Render(String),
}

/// The kinds of picture, chosen by the output file's extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// A PNG image.
    Png,
    /// An SVG document.
    Svg,
    /// An animated GIF.
    Gif,
}

impl Format {
    /// The format an output path asks for by its extension, among `allowed`.
    pub fn from_path(path: &Path, allowed: &[Format]) -> Result<Format, ViewError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        let found = match ext.as_deref() {
            Some("png") => Some(Format::Png),
            Some("svg") => Some(Format::Svg),
            Some("gif") => Some(Format::Gif),
            _ => None,
        };
        let names: Vec<String> = allowed.iter().map(|f| format!(".{}", f.ext())).collect();
        match found {
            Some(f) if allowed.contains(&f) => Ok(f),
            _ => Err(ViewError::Option(format!(
                "--out '{}' has no picture extension this command writes (expected {})",
                path.display(),
                names.join(", ")
            ))),
        }
    }

    /// The file extension, without its dot.
    pub fn ext(self) -> &'static str {
        match self {
            Format::Png => "png",
            Format::Svg => "svg",
            Format::Gif => "gif",
        }
    }
}

/// What `wsan render` draws.
#[derive(Clone, Debug, Default)]
pub struct RenderOptions {
    /// The instant drawn, ns (`None`: the end of the run). Not used by GIFs.
    pub at_ns: Option<u64>,
    /// Width in pixels (`None`: 800 for PNG and SVG, 480 for GIF).
    pub size: Option<u32>,
    /// GIF: virtual time between frames, ns.
    pub every_ns: Option<u64>,
    /// GIF: virtual seconds per real second.
    pub speedup: Option<f64>,
    /// GIF: refuse to write more frames than this (`None`: 600).
    pub max_frames: Option<u64>,
}

/// A finished picture.
#[derive(Clone, Debug)]
pub struct Rendered {
    /// The file's bytes.
    pub bytes: Vec<u8>,
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// Frames (1 but for a GIF).
    pub frames: u64,
    /// The instant drawn (a GIF: its last frame), ns.
    pub time_ns: u64,
}

/// The legend's caption: the scenario's file name, the seed and the grid.
fn caption(trace: &Trace, rows: u32, cols: u32) -> String {
    let name = Path::new(&trace.meta.scenario_path)
        .file_name()
        .map_or_else(
            || trace.meta.scenario_path.clone(),
            |n| n.to_string_lossy().into_owned(),
        );
    format!("{name}, seed {}, {rows} × {cols} cells", trace.meta.seed)
}

fn size(opts: &RenderOptions, default: u32, max: u32) -> Result<u32, ViewError> {
    let s = opts.size.unwrap_or(default);
    if !(picture::MIN_SIZE..=max).contains(&s) {
        return Err(ViewError::Option(format!(
            "--size {s} (expected {} to {max} pixels)",
            picture::MIN_SIZE
        )));
    }
    Ok(s)
}

/// Draws `trace` as `format`.
pub fn render(trace: &Trace, format: Format, opts: &RenderOptions) -> Result<Rendered, ViewError> {
    let mut story = story::Story::new(trace)?;
    let (rows, cols) = (story.layout().rows, story.layout().cols);
    let actors = story.layout().actors.len();
    let caption = caption(trace, rows, cols);
    let end = story.end_ns();
    if format == Format::Gif {
        let anim = anim::Animation {
            every_ns: opts.every_ns,
            speedup: opts.speedup,
            max_frames: opts.max_frames.unwrap_or(anim::DEFAULT_MAX_FRAMES),
            size: size(opts, anim::DEFAULT_SIZE, anim::MAX_SIZE)?,
        };
        let geo = picture::Geometry::for_run(rows, cols, anim.size, actors);
        let (bytes, plan) = anim::gif(story, &caption, &anim)?;
        return Ok(Rendered {
            bytes,
            width: geo.width,
            height: geo.height,
            frames: plan.frames,
            time_ns: end,
        });
    }
    let at = opts.at_ns.unwrap_or(end);
    if at > end {
        return Err(ViewError::Option(format!(
            "--at {} s is after the end of the run ({:.3} s)",
            at as f64 / 1e9,
            end as f64 / 1e9
        )));
    }
    let geo = picture::Geometry::for_run(
        rows,
        cols,
        size(opts, picture::DEFAULT_SIZE, picture::MAX_SIZE)?,
        actors,
    );
    let snap = story.advance_to(at)?;
    let bytes = match format {
        Format::Svg => picture::svg(snap, &geo, &caption).into_bytes(),
        _ => picture::raster(snap, &geo, &caption)?
            .encode_png()
            .map_err(|e| ViewError::Render(format!("png encoder: {e}")))?,
    };
    Ok(Rendered {
        bytes,
        width: geo.width,
        height: geo.height,
        frames: 1,
        time_ns: at,
    })
}
