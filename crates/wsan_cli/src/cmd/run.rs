//! `wsan run`: one scenario, one seed, a summary.

use std::path::{Path, PathBuf};

use wsan_kernel::{Summary, SummaryObserver};
use wsan_model::Scenario;

use crate::input::{input, load_scenario, parse_scenario_named, shown, within_budget, CliError};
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
    let (scn, text) = load_scenario(&a.scenario, &ctx.budget)?;
    let name = format!("scenario '{}'", shown(&a.scenario));
    let origin = a.scenario.display().to_string();
    let summary = execute(scn, &text, &origin, &name, a.seed, a.trace.as_deref(), ctx)?;
    let text = if a.json {
        report::summary_json(&summary.1) + "\n"
    } else {
        report::summary_text(&summary.0, &summary.1, ctx.verbose)
    };
    ctx.out
        .write_all(text.as_bytes())
        .map_err(|e| input(format_args!("cannot print the summary: {e}")))?;
    Ok(0)
}

/// A scenario given as text (`name` says where it came from in messages; the files it
/// names are read relative to `dir`) run as `wsan run --json` runs a file: the summary JSON.
pub fn json_from_text(
    text: &str,
    name: &str,
    dir: &Path,
    seed: Option<u64>,
    trace: Option<&Path>,
    ctx: &mut Ctx<'_>,
) -> Result<String, CliError> {
    let scn = parse_scenario_named(text, name, dir, &ctx.budget)?;
    let what = format!("scenario {name}");
    let (_, summary) = execute(scn, text, name, &what, seed, trace, ctx)?;
    Ok(report::summary_json(&summary))
}

/// Runs a validated scenario (seed overridden, held to the budget), traced or not.
fn execute(
    mut scn: Scenario,
    text: &str,
    origin: &str,
    what: &str,
    seed: Option<u64>,
    trace: Option<&Path>,
    ctx: &mut Ctx<'_>,
) -> Result<(Scenario, Summary), CliError> {
    if let Some(out) = trace {
        if out.extension().is_none_or(|e| e != "mcap") {
            return Err(input(format_args!(
                "--trace '{}' does not end in .mcap (expected the trace file to write, such as run.mcap)",
                shown(out)
            )));
        }
    }
    if let Some(seed) = seed {
        scn.seed = seed;
    }
    within_budget(&ctx.budget, &scn, what)?;
    let summary = match trace {
        Some(out) => {
            let meta = wsan_trace::RunMeta::new(text, origin, &scn);
            let est = wsan_model::budget::trace_estimate(&scn);
            if est.bytes > WARN_TRACE_BYTES {
                warn_big_trace(&scn, &est, out);
            }
            let progress =
                (est.messages >= PROGRESS_FROM).then(|| trace_progress(&scn, est.messages));
            let (summary, messages) = wsan_record::record_to_file_with(&scn, &meta, out, progress)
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
    Ok((scn, summary))
}

/// A trace estimated above this many bytes is warned of before the run (512 MiB).
pub const WARN_TRACE_BYTES: u64 = 512 << 20;
/// A recording estimated at this many messages or more shows its progress.
const PROGRESS_FROM: u64 = 2_000_000;

/// Says, before the run, that its trace will be big and what makes it smaller.
fn warn_big_trace(scn: &Scenario, est: &wsan_model::budget::TraceEstimate, out: &Path) {
    use wsan_model::budget::{bytes, sci};
    use wsan_model::TraceDetail;
    let advice = match scn.trace.detail {
        TraceDetail::Full => format!(
            "[trace] detail = \"first-copies\" records the first copies alone (about {}), \"off\" no radio messages",
            bytes(est.first_copies_bytes)
        ),
        _ => "[trace] detail = \"off\" records no radio messages".to_string(),
    };
    let alarms = if matches!(scn.sensors.alarm, wsan_model::AlarmPolicy::EveryCell) {
        "; sensors.alarm = \"new-area\" raises fewer floods"
    } else {
        ""
    };
    eprintln!(
        "wsan: warning: the trace '{}' may take about {} ({} radio messages); {advice}{alarms}",
        shown(out),
        bytes(est.bytes),
        sci(est.messages)
    );
}

/// Progress of a long recording on stderr: a bar on a terminal (messages written against the
/// estimate, which is an upper bound, and the virtual time reached), else a plain line about
/// every 10 s.
fn trace_progress(scn: &Scenario, estimate: u64) -> wsan_trace::Progress {
    use std::io::IsTerminal;
    let until = scn.run.until_ns;
    let clock = move |t: u64| match until {
        Some(u) => format!("t = {:.1} s of {:.1} s", t as f64 / 1e9, u as f64 / 1e9),
        None => format!("t = {:.1} s", t as f64 / 1e9),
    };
    if std::io::stderr().is_terminal() {
        let bar = indicatif::ProgressBar::new(estimate);
        let style = indicatif::ProgressStyle::with_template(
            "trace {bar:40} {pos} messages of at most {len}, {per_sec}, {msg}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar());
        bar.set_style(style);
        /// Clears the bar when the recording is done with it.
        struct Clear(indicatif::ProgressBar);
        impl Drop for Clear {
            fn drop(&mut self) {
                self.0.finish_and_clear();
            }
        }
        let bar = Clear(bar);
        Box::new(move |n, t| {
            bar.0.set_position(n.min(estimate));
            bar.0.set_message(clock(t));
        })
    } else {
        let mut last = std::time::Instant::now();
        Box::new(move |n, t| {
            if last.elapsed().as_secs() >= 10 {
                eprintln!("trace: {n} messages written, {}", clock(t));
                last = std::time::Instant::now();
            }
        })
    }
}
