//! `wsan run`: one scenario, one seed, a summary.

use std::path::PathBuf;

use wsan_kernel::SummaryObserver;

use crate::input::{input, load_scenario, shown, within_budget, CliError};
use crate::{report, Ctx};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The scenario file (`-` reads it from standard input).
    scenario: PathBuf,
    /// Override the scenario's seed.
    #[arg(long, allow_hyphen_values = true)]
    seed: Option<u64>,
    /// Print the summary as one JSON object.
    #[arg(long)]
    json: bool,
    /// Record the run to this MCAP file (written to FILE.partial, renamed when complete).
    #[arg(long, value_name = "OUT.mcap")]
    trace: Option<PathBuf>,
}

pub fn run(a: Args, ctx: &mut Ctx<'_>) -> Result<u8, CliError> {
    if let Some(out) = &a.trace {
        if out.extension().is_none_or(|e| e != "mcap") {
            return Err(input(format_args!(
                "--trace '{}' does not end in .mcap (expected the trace file to write, such as run.mcap)",
                shown(out)
            )));
        }
    }
    let (mut scn, text) = load_scenario(&a.scenario)?;
    if let Some(seed) = a.seed {
        scn.seed = seed;
    }
    within_budget(
        &ctx.budget,
        &scn,
        &format!("scenario '{}'", shown(&a.scenario)),
    )?;
    let summary = match &a.trace {
        Some(out) => {
            let meta = wsan_trace::RunMeta::new(&text, &a.scenario.display().to_string(), &scn);
            let (summary, messages) = wsan_trace::record_to_file(&scn, &meta, out)
                .map_err(|e| input(format_args!("{e} ('{}')", shown(out))))?;
            tracing::info!(target: "wsan_cli", messages, trace = %out.display(), "trace written");
            summary
        }
        None => {
            let mut obs = SummaryObserver::new(&scn);
            // The process's only run: its exit reclaims the tasks faster than a teardown.
            let opts = wsan_kernel::RunOptions {
                skip_teardown: true,
                ..Default::default()
            };
            let stats = wsan_kernel::run_with(&scn, &mut obs, opts).map_err(input)?;
            tracing::info!(target: "wsan_cli", rounds = stats.rounds, tasks = stats.tasks, wakes = stats.wakes, end_ns = stats.end_ns, "run finished");
            obs.finish()
        }
    };
    let text = if a.json {
        report::summary_json(&summary) + "\n"
    } else {
        report::summary_text(&scn, &summary)
    };
    ctx.out
        .write_all(text.as_bytes())
        .map_err(|e| input(format_args!("cannot print the summary: {e}")))?;
    Ok(0)
}
