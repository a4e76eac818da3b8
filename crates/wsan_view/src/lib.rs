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
//! use wsan_view::{render, Format, RenderOptions};
//! // A golden trace of the paper's run (traces/paper-20x20__seed42.mcap).
//! let trace = wsan_trace::read_file("../../traces/paper-20x20__seed42.mcap".as_ref())?;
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

/// Which setting of [`RenderOptions`] or [`plot::PlotSpec`] an error is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Setting {
    /// The output file (its extension chooses the format).
    Out,
    /// [`RenderOptions::size`].
    Size,
    /// [`RenderOptions::at_ns`].
    At,
    /// [`RenderOptions::every_ns`].
    Every,
    /// [`RenderOptions::speedup`].
    Speedup,
    /// [`RenderOptions::max_frames`].
    MaxFrames,
    /// [`plot::PlotSpec::x`].
    X,
    /// [`plot::PlotSpec::y`].
    Y,
    /// [`plot::PlotSpec::by`].
    By,
    /// [`plot::Table::keep`]: the rows plotted.
    Where,
}

impl Setting {
    /// Its name as the option structs spell it.
    pub fn name(self) -> &'static str {
        match self {
            Setting::Out => "out",
            Setting::Size => "size",
            Setting::At => "at",
            Setting::Every => "every",
            Setting::Speedup => "speedup",
            Setting::MaxFrames => "max_frames",
            Setting::X => "x",
            Setting::Y => "y",
            Setting::By => "by",
            Setting::Where => "where",
        }
    }
}

/// Why a picture could not be made: the values and the cause, for the caller to word (the
/// messages here name the settings as [`Setting::name`] spells them).
#[derive(Debug, thiserror::Error)]
pub enum ViewError {
    /// The trace is malformed.
    #[error(transparent)]
    Trace(#[from] TraceError),
    /// The output's extension is none this picture is written as.
    #[error("'{}' has no picture extension (expected {})", path.display(), Format::names(allowed))]
    Extension {
        /// The output path.
        path: std::path::PathBuf,
        /// The formats that would do.
        allowed: Vec<Format>,
    },
    /// A picture size out of range.
    #[error("size {size} (expected {min} to {max} pixels)")]
    Size {
        /// The size asked for.
        size: u32,
        /// The smallest drawn.
        min: u32,
        /// The largest drawn in this format.
        max: u32,
    },
    /// An instant after the run's end.
    #[error("at {} s is after the end of the run ({:.3} s)", *at_ns as f64 / 1e9, *end_ns as f64 / 1e9)]
    AfterEnd {
        /// The instant asked for, ns.
        at_ns: u64,
        /// The run's end, ns.
        end_ns: u64,
    },
    /// The energy layer asked of a trace without energy frames.
    #[error("the trace has no energy frames (expected a trace of a run with an [energy] model)")]
    NoEnergy {
        /// The run's end, ns.
        at_ns: u64,
    },
    /// The coverage layer asked without the sensors' positions.
    #[error("the coverage layer needs where the sensors stand (expected the trace's scenario to give them)")]
    NoSensing,
    /// The coverage layer's sensors are not the trace's.
    #[error("the coverage layer's {sensors} sensors are not the trace's {cells} (expected the trace's own scenario)")]
    SensorsNotCells {
        /// Sensors given.
        sensors: usize,
        /// Sensors of the trace's run.
        cells: usize,
    },
    /// A frame interval of zero.
    #[error("every 0 (expected a frame interval above 0 seconds)")]
    NoInterval,
    /// More frames than allowed.
    #[error("every {} s needs {frames} frames for this {:.3} s run (expected at most max_frames {max_frames})", *every_ns as f64 / 1e9, *end_ns as f64 / 1e9)]
    TooManyFrames {
        /// The frame interval, ns.
        every_ns: u64,
        /// Frames it needs.
        frames: u64,
        /// The run's end, ns.
        end_ns: u64,
        /// The limit.
        max_frames: u64,
    },
    /// More actor drawings than a GIF may make (every actor in every frame).
    #[error("{frames} frames of {actors} actors would draw {} actors (expected at most {max}); ask for fewer frames with max_frames {} or a longer every, or draw one instant as a PNG", *frames * *actors, max / actors.max(&1))]
    TooManyActors {
        /// Frames of the plan.
        frames: u64,
        /// Actors each frame draws.
        actors: u64,
        /// The most actor drawings allowed.
        max: u64,
    },
    /// A speed-up that is not a positive number.
    #[error("speedup {0} (expected a number above 0)")]
    Speedup(f64),
    /// Frames shown too briefly for GIF viewers (under 20 ms).
    #[error("each frame would show for {:.1} ms at speedup {speedup} (expected at least 20 ms, the shortest delay GIF viewers honour)", *delay_ms)]
    FrameTooShort {
        /// The delay it would need, ms.
        delay_ms: f64,
        /// The speed-up asked for.
        speedup: f64,
    },
    /// Frames shown longer than a GIF can say (655 s).
    #[error("each frame would show for {:.0} s at speedup {speedup} (expected at most 655 s)", *delay_s)]
    FrameTooLong {
        /// The delay it would need, s.
        delay_s: f64,
        /// The speed-up asked for.
        speedup: f64,
    },
    /// A plot names a column the table lacks.
    #[error("{} '{name}' is not a column of {table}{} (expected one of: {})", setting.name(), near.as_ref().map_or(String::new(), |n| format!("; did you mean '{n}'?")), columns.join(", "))]
    NoColumn {
        /// Which of x, y, by.
        setting: Setting,
        /// The name given.
        name: String,
        /// The table.
        table: String,
        /// The nearest column name, if one is near.
        near: Option<String>,
        /// Every column.
        columns: Vec<String>,
    },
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
        match found {
            Some(f) if allowed.contains(&f) => Ok(f),
            _ => Err(ViewError::Extension {
                path: path.to_path_buf(),
                allowed: allowed.to_vec(),
            }),
        }
    }

    /// `.png, .svg or .gif`.
    pub fn names(formats: &[Format]) -> String {
        let names: Vec<String> = formats.iter().map(|f| format!(".{}", f.ext())).collect();
        match names.split_last() {
            None => String::new(),
            Some((last, [])) => last.clone(),
            Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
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
    /// What the cells show.
    pub layer: picture::Layer,
    /// Where the sensors stand: what the coverage layer needs.
    pub sensing: Option<std::sync::Arc<picture::Sensing>>,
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
        return Err(ViewError::Size {
            size: s,
            min: picture::MIN_SIZE,
            max,
        });
    }
    Ok(s)
}

/// The picture `wsan render` draws as a PNG, as RGB pixels (row-major, 3 bytes a pixel):
/// the state at `at_ns`, which may lie after the trace's last message (a run still going,
/// nothing new since). Returns the width, the height and the pixels.
pub fn pixels(
    trace: &Trace,
    at_ns: u64,
    size: Option<u32>,
) -> Result<(u32, u32, Vec<u8>), ViewError> {
    let mut story = story::Story::new(trace)?;
    let (rows, cols) = (story.layout().rows, story.layout().cols);
    let actors = story.layout().actors.len();
    let caption = caption(trace, rows, cols);
    let changes = trace
        .messages
        .iter()
        .any(|m| m.topic == wsan_trace::Topic::WorldChange);
    let opts = RenderOptions {
        size,
        ..RenderOptions::default()
    };
    let geo = picture::Geometry::for_layer(
        rows,
        cols,
        self::size(&opts, picture::DEFAULT_SIZE, picture::MAX_SIZE)?,
        actors,
        picture::Layer::Fire,
        changes,
    );
    let snap = story.advance_to(at_ns)?;
    let pixmap = picture::raster(snap, &geo, &caption)?;
    // The picture is painted on opaque white, so every pixel is opaque and its
    // premultiplied colour is its colour.
    let rgb = pixmap
        .data()
        .chunks_exact(4)
        .flat_map(|p| [p[0], p[1], p[2]])
        .collect();
    Ok((geo.width, geo.height, rgb))
}

/// A deployment drawn without a run, as the coverage layer draws it at a run's start: the
/// `rows` x `cols` forest (fuel but where `obstacles`, row-major), the ground no sensor
/// senses shaded, each sensor where it stands with its disc. PNG or SVG, `size` pixels
/// wide (default 800).
pub fn deployment(
    rows: u32,
    cols: u32,
    obstacles: &[bool],
    sensing: std::sync::Arc<picture::Sensing>,
    format: Format,
    size: Option<u32>,
    caption: &str,
) -> Result<Rendered, ViewError> {
    let opts = RenderOptions {
        size,
        ..RenderOptions::default()
    };
    let width = self::size(&opts, picture::DEFAULT_SIZE, picture::MAX_SIZE)?;
    let view = wsan_trace::view::ViewState::bare(rows, cols, sensing.cell_m, obstacles);
    let snap = story::Snapshot {
        time_ns: 0,
        view,
        trails: Vec::new(),
        progress: Vec::new(),
        arrival_ns: vec![u64::MAX; obstacles.len()],
    };
    let geo = picture::Geometry::for_layer(rows, cols, width, 0, picture::Layer::Coverage, false)
        .with_sensing(Some(sensing));
    still(&snap, &geo, caption, format)
}

/// Draws `trace` as `format`.
pub fn render(trace: &Trace, format: Format, opts: &RenderOptions) -> Result<Rendered, ViewError> {
    let mut story = story::Story::new(trace)?;
    let (rows, cols) = (story.layout().rows, story.layout().cols);
    let actors = story.layout().actors.len();
    let caption = caption(trace, rows, cols);
    let end = story.end_ns();
    if opts.layer == picture::Layer::Energy
        && !trace
            .messages
            .iter()
            .any(|m| m.topic == wsan_trace::Topic::EnergyFrame)
    {
        return Err(ViewError::NoEnergy { at_ns: end });
    }
    let placed = story.layout().sensors;
    // The coverage layer draws every sensor where it stands; the energy layer those that
    // stand anywhere (one a cell colours its cell).
    let mut opts = std::borrow::Cow::Borrowed(opts);
    if opts.layer == picture::Layer::Energy && placed.is_none() {
        opts.to_mut().sensing = None;
    }
    if opts.layer == picture::Layer::Coverage
        || opts.layer == picture::Layer::Energy && placed.is_some()
    {
        // One sensor a cell, unless they stand anywhere.
        let cells = placed.map_or(rows as usize * cols as usize, |n| n as usize);
        match &opts.sensing {
            None => return Err(ViewError::NoSensing),
            Some(s) if s.positions.len() != cells => {
                return Err(ViewError::SensorsNotCells {
                    sensors: s.positions.len(),
                    cells,
                })
            }
            Some(s) => {
                if placed.is_some() {
                    story.place_sensors(&s.positions);
                }
            }
        }
    }
    let opts = &*opts;
    let changes = trace
        .messages
        .iter()
        .any(|m| m.topic == wsan_trace::Topic::WorldChange);
    if format == Format::Gif {
        let anim = anim::Animation {
            changes,
            every_ns: opts.every_ns,
            speedup: opts.speedup,
            max_frames: opts.max_frames.unwrap_or(anim::DEFAULT_MAX_FRAMES),
            size: size(opts, anim::DEFAULT_SIZE, anim::MAX_SIZE)?,
            layer: opts.layer,
            sensing: opts.sensing.clone(),
        };
        let geo =
            picture::Geometry::for_run_to(rows, cols, anim.size, actors, opts.layer, changes, end);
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
        return Err(ViewError::AfterEnd {
            at_ns: at,
            end_ns: end,
        });
    }
    let geo = picture::Geometry::for_run_to(
        rows,
        cols,
        size(opts, picture::DEFAULT_SIZE, picture::MAX_SIZE)?,
        actors,
        opts.layer,
        changes,
        at,
    )
    .with_sensing(opts.sensing.clone());
    let snap = story.advance_to(at)?;
    still(snap, &geo, &caption, format)
}

/// One instant as an SVG document or a PNG.
fn still(
    snap: &story::Snapshot,
    geo: &picture::Geometry,
    caption: &str,
    format: Format,
) -> Result<Rendered, ViewError> {
    let bytes = match format {
        Format::Svg => picture::svg(snap, geo, caption).into_bytes(),
        _ => picture::raster(snap, geo, caption)?
            .encode_png()
            .map_err(|e| ViewError::Render(format!("png encoder: {e}")))?,
    };
    Ok(Rendered {
        bytes,
        width: geo.width,
        height: geo.height,
        frames: 1,
        time_ns: snap.time_ns,
    })
}
