//! `wsan plot`: a metric of a batch's `runs.csv` against an axis, with 95% error bars.

use std::path::PathBuf;

use wsan_view::plot::{data, png, svg, PlotSpec, Table};
use wsan_view::Format;

use crate::input::{input, read_bytes, shown, write_file, CliError};
use crate::report::view_error;
use crate::Ctx;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// A batch's runs.csv.
    csv: PathBuf,
    /// The column along x: an axis (obstacles.density) or a metric.
    #[arg(long)]
    x: String,
    /// The metric along y (stretch, burned_cells, …; success for the success rate).
    #[arg(long)]
    y: String,
    /// One series per value of this column (actors.0.planner).
    #[arg(long)]
    by: Option<String>,
    /// Plot only the runs whose column COL holds VALUE (repeat for several).
    #[arg(long = "where", value_name = "COL=VALUE")]
    filters: Vec<String>,
    /// The plot: .svg or .png.
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
    /// Title (default: "Y against X").
    #[arg(long)]
    title: Option<String>,
    /// Size in pixels, WIDTHxHEIGHT.
    #[arg(long, value_name = "WxH", default_value = "900x560")]
    size: String,
}

fn parse_size(s: &str) -> Result<(u32, u32), CliError> {
    let bad = || {
        input(format_args!("invalid --size '{}' (expected WIDTHxHEIGHT in pixels, each 200 to 8192, such as 900x560)", wsan_model::text::excerpt(s, 40)))
    };
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let (w, h): (u32, u32) = (
        w.trim().parse().map_err(|_| bad())?,
        h.trim().parse().map_err(|_| bad())?,
    );
    if !(200..=8192).contains(&w) || !(200..=8192).contains(&h) {
        return Err(bad());
    }
    Ok((w, h))
}

pub fn run(a: Args, _ctx: &mut Ctx<'_>) -> Result<u8, CliError> {
    let format = Format::from_path(&a.out, &[Format::Svg, Format::Png]).map_err(|_| {
        input(format_args!(
            "--out '{}' has no extension plot writes (expected .svg or .png)",
            shown(&a.out)
        ))
    })?;
    let spec = PlotSpec {
        x: a.x,
        y: a.y,
        by: a.by,
        title: a.title,
        size: parse_size(&a.size)?,
    };
    let bytes = read_bytes(&a.csv, "table")?;
    let words = |e: wsan_view::ViewError| input(view_error(&e));
    let mut table = Table::parse(&shown(&a.csv), &bytes).map_err(words)?;
    for f in &a.filters {
        let (col, value) = f.split_once('=').ok_or_else(|| {
            input(format_args!(
                "invalid --where '{}' (expected COL=VALUE, such as grid.cell_size_m=10)",
                wsan_model::text::excerpt(f, 40)
            ))
        })?;
        table.keep(col.trim(), value.trim()).map_err(words)?;
    }
    let d = data(&table, &spec).map_err(words)?;
    let doc = svg(&d, &spec).map_err(words)?;
    let out = match format {
        Format::Png => png(&doc).map_err(words)?,
        _ => doc.into_bytes(),
    };
    write_file(&a.out, &out)?;
    tracing::info!(target: "wsan_cli", series = d.series.len(), skipped = d.skipped, out = %a.out.display(), "plot written");
    Ok(0)
}
