//! `wsan run`: one scenario, one seed, a summary.

use std::path::PathBuf;
use std::process::ExitCode;

use wsan_kernel::SummaryObserver;

use crate::input::{input, load_scenario, CliError};
use crate::report;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The scenario file.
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

pub fn run(a: Args) -> Result<ExitCode, CliError> {
    let (scn, text) = load_scenario(&a.scenario)?;
    let seed = a.seed.unwrap_or(scn.seed);
    let summary = match &a.trace {
        Some(out) => {
            let meta =
                wsan_trace::RunMeta::new(&text, &a.scenario.display().to_string(), &scn, seed);
            let (summary, messages) =
                wsan_trace::record_to_file(&scn, &meta, out).map_err(input)?;
            tracing::info!(target: "wsan_cli", messages, trace = %out.display(), "trace written");
            summary
        }
        None => {
            let mut obs = SummaryObserver::new(&scn, seed);
            // The process's only run: its exit reclaims the tasks faster than a teardown.
            let opts = wsan_kernel::RunOptions {
                skip_teardown: true,
                ..Default::default()
            };
            let stats = wsan_kernel::run_with(&scn, seed, &mut obs, opts).map_err(input)?;
            tracing::info!(target: "wsan_cli", rounds = stats.rounds, tasks = stats.tasks, wakes = stats.wakes, end_ns = stats.end_ns, "run finished");
            obs.finish()
        }
    };
    if a.json {
        println!("{}", report::summary_json(&summary));
    } else {
        print!("{}", report::summary_text(&scn, &summary));
    }
    Ok(ExitCode::SUCCESS)
}
