//! `wsan coverage`: where a scenario's sensors stand and how well they cover the domain,
//! without running it (the paper's section 3.1).

use std::fmt::Write as _;
use std::path::PathBuf;

use serde_json::json;
use wsan_model::text::count;
use wsan_world::coverage::{coverage, positions, STRIPS_PER_R};

use std::sync::Arc;

use wsan_view::picture::Sensing;
use wsan_view::Format;

use crate::input::{input, load_scenario, shown, write_file, CliError};
use crate::report::view_error;
use crate::Ctx;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The scenario: its grid, `[sensors] deployment` and `sensing_range_m`, and
    /// `radio.range_m`.
    scenario: PathBuf,
    /// Override the scenario's seed (what a random deployment is drawn from).
    #[arg(long)]
    seed: Option<u64>,
    /// Print one JSON object instead of lines.
    #[arg(long)]
    json: bool,
    /// Write the deployed positions to this CSV (`x_m,y_m`, metres from the top-left
    /// corner), one line a sensor.
    #[arg(long, value_name = "FILE")]
    positions: Option<PathBuf>,
    /// Draw the deployment: .png or .svg, as `wsan render --layer coverage` draws a run's
    /// start (the ground no sensor senses shaded, each sensor with its disc).
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// The picture's width in pixels (default 800).
    #[arg(long, value_name = "PX", requires = "out")]
    size: Option<u32>,
}

pub fn run(a: Args, ctx: &mut Ctx<'_>) -> Result<u8, CliError> {
    let format = a
        .out
        .as_ref()
        .map(|out| {
            Format::from_path(out, &[Format::Png, Format::Svg]).map_err(|_| {
                input(format_args!(
                    "--out '{}' has no picture extension coverage writes (expected .png or .svg)",
                    shown(out)
                ))
            })
        })
        .transpose()?;
    let (mut scn, _) = load_scenario(&a.scenario, &ctx.budget)?;
    if let Some(seed) = a.seed {
        scn.seed = seed;
    }
    let pts = positions(&scn);
    let c = coverage(&scn, &pts);
    // The picture is drawn before anything is written: a size it cannot draw leaves no file.
    let picture = match (&a.out, format) {
        (Some(out), Some(format)) => Some((out, draw(&a, &scn, &pts, format, out)?)),
        _ => None,
    };
    if let Some(p) = &a.positions {
        let mut csv = String::with_capacity(pts.len() * 24 + 8);
        csv.push_str("x_m,y_m\n");
        for (x, y) in &pts {
            let _ = writeln!(csv, "{x},{y}");
        }
        write_file(p, csv.as_bytes())?;
    }
    if let Some((out, bytes)) = picture {
        write_file(out, &bytes)?;
    }
    print(&a, &scn, &c, ctx)
}

/// Where `pts` stand and how far each senses, as the coverage layer draws them.
pub(crate) fn sensing(scn: &wsan_model::Scenario, pts: Vec<(f64, f64)>) -> Arc<Sensing> {
    Arc::new(Sensing {
        positions: pts,
        range_m: scn.deployment.sensing_range_m,
        cell_m: scn.cell_size_m,
    })
}

/// The deployment's picture, `--out`'s bytes.
fn draw(
    a: &Args,
    scn: &wsan_model::Scenario,
    pts: &[(f64, f64)],
    format: Format,
    out: &std::path::Path,
) -> Result<Vec<u8>, CliError> {
    let g = &scn.grid;
    let obstacles: Vec<bool> = (0..g.len()).map(|i| g.is_blocked(g.cell(i))).collect();
    let name = a
        .scenario
        .file_name()
        .map_or_else(|| shown(&a.scenario), |n| n.to_string_lossy().into_owned());
    let caption = format!(
        "{name}, seed {}, {} sensors, r = {} m",
        scn.seed,
        pts.len(),
        scn.deployment.sensing_range_m
    );
    let sensing = sensing(scn, pts.to_vec());
    let pic = wsan_view::deployment(
        g.rows(),
        g.cols(),
        &obstacles,
        sensing,
        format,
        a.size,
        &caption,
    )
    .map_err(|e| {
        input(format_args!(
            "{} (drawing '{}')",
            view_error(&e),
            shown(out)
        ))
    })?;
    Ok(pic.bytes)
}

/// The coverage as the one JSON object `--json` prints (without its line's end).
pub(crate) fn json_text(scn: &wsan_model::Scenario, c: &wsan_world::coverage::Coverage) -> String {
    let d = &scn.deployment;
    json!({
        "deployment": d.deployment.name(),
        "sensors": c.sensors,
        "sensing_range_m": d.sensing_range_m,
        "covered": c.covered_k[0],
        "covered_k": c.covered_k,
        "uncovered_per_cell_m2": c.uncovered_per_cell_m2,
        "uncovered_per_cell_r2": c.uncovered_per_cell_r2,
        "holes": c.holes,
        "largest_hole_m2": c.largest_hole_m2,
        "disconnected_sensors": c.disconnected_sensors,
    })
    .to_string()
}

/// A length as written, or in scientific notation where that would run to many digits
/// (a range of 10³⁰⁰ m, which covers any domain, is 301 of them).
fn metres(v: f64) -> String {
    if v != 0.0 && !(1e-3..1e9).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// The coverage as lines or one JSON object.
fn print(
    a: &Args,
    scn: &wsan_model::Scenario,
    c: &wsan_world::coverage::Coverage,
    ctx: &mut Ctx<'_>,
) -> Result<u8, CliError> {
    let d = &scn.deployment;
    let text = if a.json {
        json_text(scn, c) + "\n"
    } else {
        let pct = |f: f64| format!("{:.3}%", 100.0 * f);
        format!(
            "{} ({}), sensing range {} m, radio range {} m, on {} x {} cells of {} m\n\
             covered by >= 1, 2, 3  {}, {}, {}\n\
             uncovered per cell     {:.4} m² ({:.4} r²)\n\
             holes                  {} (the largest {:.4} m²)\n\
             no radio path          {} no corner node\n\
             (covered once: exact; twice and three times: scan lines r/{} apart, within 0.1% of the domain; holes: on those lines, one smaller than their spacing missed)\n",
            count(c.sensors, "sensor", "sensors"),
            d.deployment.name(),
            metres(d.sensing_range_m),
            metres(scn.radio.range_m),
            scn.grid.rows(),
            scn.grid.cols(),
            metres(scn.cell_size_m),
            pct(c.covered_k[0]),
            pct(c.covered_k[1]),
            pct(c.covered_k[2]),
            c.uncovered_per_cell_m2,
            c.uncovered_per_cell_r2,
            c.holes,
            c.largest_hole_m2,
            count(c.disconnected_sensors, "sensor reaches", "sensors reach"),
            STRIPS_PER_R,
        )
    };
    ctx.out
        .write_all(text.as_bytes())
        .map_err(|e| input(format_args!("cannot print the coverage: {e}")))?;
    Ok(0)
}
