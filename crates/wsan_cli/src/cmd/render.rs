//! `wsan render`: a trace as the paper's figure (PNG, SVG) or an animated GIF.

use std::path::PathBuf;

use wsan_view::{render, Format, RenderOptions};

use crate::input::{input, load_trace_topics_parallel, seconds, shown, write_file, CliError};
use crate::report::view_error;
use crate::Ctx;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The trace.
    trace: PathBuf,
    /// The picture: .png or .svg (one instant) or .gif (the whole run).
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
    /// The instant drawn, seconds (default: the end of the run). PNG and SVG only.
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    at: Option<f64>,
    /// Width in pixels; the grid fits a square this wide, the legend goes under it
    /// (default 800, GIF 480).
    #[arg(long, value_name = "PX")]
    size: Option<u32>,
    /// GIF: virtual seconds between frames (default: the run's length / 120).
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    every: Option<f64>,
    /// GIF: virtual seconds per real second (default: the run plays in about 12 s).
    #[arg(long, value_name = "X", allow_hyphen_values = true)]
    speedup: Option<f64>,
    /// What the cells show: `fire` (the forest, the paper's figure), `energy` (each
    /// sensor's remaining battery, for traces of runs with an energy model), `arrival`
    /// (when the fire reached each cell, in bands of equal time: its isochrones) or
    /// `coverage` (the forest with the ground no live sensor senses shaded, each sensor
    /// where it stands with its sensing disc).
    #[arg(long, value_enum, default_value_t = LayerArg::Fire)]
    layer: LayerArg,
    /// GIF: refuse to write more frames than this.
    #[arg(long, value_name = "N", default_value_t = wsan_view::anim::DEFAULT_MAX_FRAMES)]
    max_frames: u64,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug)]
enum LayerArg {
    Fire,
    Energy,
    Arrival,
    Coverage,
}

pub fn run(a: Args, _ctx: &mut Ctx<'_>) -> Result<u8, CliError> {
    let format =
        Format::from_path(&a.out, &[Format::Png, Format::Svg, Format::Gif]).map_err(|_| {
            input(format_args!(
                "--out '{}' has no picture extension render writes (expected .png, .svg or .gif)",
                shown(&a.out)
            ))
        })?;
    if format == Format::Gif && a.at.is_some() {
        return Err(input(
            "--at draws one instant (expected a .png or .svg --out; a .gif animates the whole run)",
        ));
    }
    if format != Format::Gif && (a.every.is_some() || a.speedup.is_some()) {
        return Err(input(
            "--every and --speedup animate a run (expected a .gif --out)",
        ));
    }
    if let Some(e) = a.every {
        if e.is_finite() && e > 0.0 && wsan_model::time::seconds_to_ns(e) == Some(0) {
            return Err(input(format_args!(
                "--every {e:?} s is shorter than the clock's nanosecond (expected a frame interval of at least 1e-9 seconds)"
            )));
        }
    }
    let mut opts = RenderOptions {
        at_ns: seconds("--at", a.at)?,
        size: a.size,
        every_ns: seconds("--every", a.every)?,
        speedup: a.speedup,
        max_frames: Some(a.max_frames),
        layer: match a.layer {
            LayerArg::Fire => wsan_view::picture::Layer::Fire,
            LayerArg::Energy => wsan_view::picture::Layer::Energy,
            LayerArg::Arrival => wsan_view::picture::Layer::Arrival,
            LayerArg::Coverage => wsan_view::picture::Layer::Coverage,
        },
        sensing: None,
    };
    // The radio copies and view frames are most of a big trace and no part of a picture.
    let trace = load_trace_topics_parallel(&a.trace, wsan_view::story::needs)?;
    // Where the sensors stood and how far they sensed, from the run's own scenario: the
    // coverage layer draws every deployment's, the energy layer those that stand anywhere
    // (one a cell colours its cell, and needs no scenario).
    let scenario = || {
        trace
            .meta
            .scenario()
            .map_err(|e| input(format_args!("{e} (stored in trace '{}')", shown(&a.trace))))
    };
    let scn = match a.layer {
        LayerArg::Coverage => Some(scenario()?),
        LayerArg::Energy if trace_is_placed(&trace) => Some(scenario()?),
        _ => None,
    };
    if let Some(scn) = scn {
        let pts = wsan_world::coverage::positions(&scn);
        opts.sensing = Some(super::coverage::sensing(&scn, pts));
    }
    let pic = render(&trace, format, &opts).map_err(|e| {
        input(format_args!(
            "{} (rendering trace '{}')",
            view_error(&e),
            shown(&a.trace)
        ))
    })?;
    write_file(&a.out, &pic.bytes)?;
    tracing::info!(target: "wsan_cli", width = pic.width, height = pic.height, frames = pic.frames, out = %a.out.display(), "picture written");
    Ok(0)
}

/// Whether the trace's run had sensors that stand anywhere (its `/run/start` says how many).
fn trace_is_placed(trace: &wsan_trace::Trace) -> bool {
    trace
        .messages
        .iter()
        .find(|m| m.topic == wsan_trace::Topic::Start)
        .and_then(|m| match wsan_trace::Msg::parse(m) {
            Ok(Some(wsan_trace::Msg::Start(s))) => s.sensors,
            _ => None,
        })
        .is_some()
}
