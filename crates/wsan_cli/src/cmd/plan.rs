//! `wsan plan`: one path on a scenario's grid or a Moving AI map.

use std::path::PathBuf;

use wsan_model::{movingai, Grid, PlannerKind};

use crate::input::{input, load_scenario, parse_cell, read_text, shown, CliError};
use crate::{report, Ctx};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// A scenario `.toml` or a Moving AI `.map` file.
    #[arg(long)]
    map: PathBuf,
    /// Start cell, ROW,COL (1-based).
    #[arg(long)]
    from: String,
    /// Goal cell, ROW,COL (1-based).
    #[arg(long)]
    to: String,
    /// Planner: paper, astar, dstar-lite or theta.
    #[arg(long, default_value = "paper")]
    planner: String,
    /// Let diagonal steps cut obstacle corners (planners that honour it).
    #[arg(long)]
    corner_cutting: bool,
    /// Print the plan as one JSON object (planner, from, to, path, moves, length, reached,
    /// failure) instead of a picture.
    #[arg(long)]
    json: bool,
}

pub fn run(a: Args, ctx: &mut Ctx<'_>) -> Result<u8, CliError> {
    let kind = PlannerKind::from_name(&a.planner).ok_or_else(|| {
        input(format_args!(
            "unknown planner '{}' for --planner (expected one of: {})",
            wsan_model::text::excerpt(&a.planner, 40),
            wsan_model::Scenario::planner_names().join(", ")
        ))
    })?;
    let grid: Grid = if a.map.extension().is_some_and(|e| e == "toml") {
        load_scenario(&a.map, &ctx.budget)?.0.grid
    } else {
        let text = read_text(&a.map, "map")?;
        movingai::parse_map(&text)
            .map_err(|e| {
                let at = e
                    .col
                    .map_or(format!("{}", e.line), |c| format!("{}:{c}", e.line));
                input(format_args!(
                    "malformed map at {}:{at}: {}",
                    shown(&a.map),
                    e.message
                ))
            })?
            .grid
    };
    let from = parse_cell("--from", &a.from)?;
    let to = parse_cell("--to", &a.to)?;
    let planner = wsan_plan::planner(kind, a.corner_cutting);
    let plan = planner
        .plan(&grid, from, to)
        .map_err(|e| input(format_args!("{e} in '{}'", shown(&a.map))))?;
    let text = if a.json {
        report::plan_json(&plan) + "\n"
    } else {
        report::plan_text(&grid, &plan)
    };
    ctx.out
        .write_all(text.as_bytes())
        .map_err(|e| input(format_args!("cannot print the plan: {e}")))?;
    Ok(0)
}
