//! `wsan batch` and `wsan merge`: sweeps over worker threads, resumable and sharded.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use wsan_batch::{BatchOptions, Progress, Sweep, MAX_JOBS};

use wsan_model::budget::Budget;
use wsan_model::text::oneline;

use crate::input::{file_text, input, read_text, shown, text_within_budget, CliError};
use crate::Ctx;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The sweep file.
    sweep: PathBuf,
    /// Output folder (created; rerunning the same command resumes).
    #[arg(long)]
    out: PathBuf,
    /// Worker threads (default: the cores; at most 256).
    #[arg(long)]
    jobs: Option<usize>,
    /// Run only share I of N of the run list, e.g. 2/8.
    #[arg(long, value_name = "I/N")]
    shard: Option<String>,
    /// Also write one MCAP trace per run into OUT/traces/.
    #[arg(long)]
    traces: bool,
}

#[derive(clap::Args, Debug)]
pub struct MergeArgs {
    /// Output folder for the merged results.
    #[arg(long)]
    out: PathBuf,
    /// Shard output folders.
    #[arg(required = true)]
    shards: Vec<PathBuf>,
}

/// Loads and validates a sweep (every point's scenario included): its scenario is read
/// relative to the sweep, the scenario's own files relative to the scenario.
fn load_sweep(path: &Path, budget: &Budget) -> Result<Sweep, CliError> {
    let text = read_text(path, "sweep")?;
    text_within_budget(budget, &text, &format!("sweep '{}'", shown(path)))?;
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let scenario = toml::from_str::<toml::Table>(&text)
        .ok()
        .and_then(|t| {
            t.get("scenario")
                .and_then(|v| v.as_str())
                .map(str::to_string)
        })
        .unwrap_or_default();
    let scenario_dir = dir
        .join(&scenario)
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_default();
    let mut load = |p: &str| {
        if p == scenario {
            let text = file_text(&dir.join(p))?;
            // The base scenario is parsed again for every axis point: held to the budget once.
            budget
                .check_text(&text)
                .map_err(|e| format!("scenario '{}': {e}", oneline(p)))?;
            Ok(text)
        } else {
            file_text(&scenario_dir.join(p))
        }
    };
    Sweep::parse(&text, &path.display().to_string(), &mut load).map_err(input)
}

struct Bar<'a> {
    bar: Option<indicatif::ProgressBar>,
    stop: &'a std::sync::atomic::AtomicBool,
    /// The last count printed, when, and whether anything was.
    last: Mutex<(usize, std::time::Instant, bool)>,
}

impl Progress for Bar<'_> {
    fn stop(&self) -> bool {
        self.stop.load(std::sync::atomic::Ordering::Relaxed)
    }

    fn update(&self, done: usize, total: usize, skipped: usize) {
        match &self.bar {
            Some(b) => {
                b.set_length(total as u64);
                b.set_position(done as u64);
                if skipped > 0 {
                    b.set_message(format!("({skipped} already done)"));
                }
            }
            None => {
                // Plain lines when stderr is not a terminal: about every 10% or 10 s.
                let Ok(mut last) = self.last.lock() else {
                    return;
                };
                // Updates come several times a second, the last one more than once.
                let step = (total / 10).max(1);
                let quiet = last.1.elapsed().as_secs() >= 10;
                let due = done == total || done >= last.0 + step || quiet;
                let news = done != last.0 || !last.2;
                if due && (news || quiet) {
                    eprintln!(
                        "batch: {done}/{total} runs{}",
                        if skipped > 0 {
                            format!(" ({skipped} already done)")
                        } else {
                            String::new()
                        }
                    );
                    *last = (done, std::time::Instant::now(), true);
                }
            }
        }
    }
}

fn parse_shard(s: &str) -> Result<(usize, usize), CliError> {
    let bad = || {
        input(format_args!(
            "invalid --shard '{}' (expected I/N with 1 <= I <= N, such as 2/8)",
            wsan_model::text::excerpt(s, 40)
        ))
    };
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    let (i, n): (usize, usize) = (
        i.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if i == 0 || n == 0 || i > n {
        return Err(bad());
    }
    Ok((i, n))
}

fn bar() -> Option<indicatif::ProgressBar> {
    if !std::io::stderr().is_terminal() {
        return None;
    }
    let b = indicatif::ProgressBar::new(0);
    let style = indicatif::ProgressStyle::with_template(
        "{bar:40} {pos}/{len} runs, {rate} runs/s, ETA {eta} {msg}",
    )
    .map(|s| {
        s.with_key(
            "rate",
            |st: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
                let _ = write!(w, "{:.0}", st.per_sec());
            },
        )
    })
    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar());
    b.set_style(style);
    Some(b)
}

pub fn run(a: Args, ctx: &mut Ctx<'_>) -> Result<u8, CliError> {
    let shard = a.shard.as_deref().map(parse_shard).transpose()?;
    let jobs = match a.jobs {
        Some(j) if !(1..=MAX_JOBS).contains(&j) => {
            return Err(input(format_args!(
                "invalid --jobs {j} (expected 1 to {MAX_JOBS} worker threads)"
            )))
        }
        Some(j) => j,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let sweep = load_sweep(&a.sweep, &ctx.budget)?;
    // Every point held to the budget before any run starts: `jobs` runs share the memory.
    let per_run = wsan_model::budget::Budget {
        memory_bytes: ctx.budget.memory_bytes / jobs.min(sweep.len()).max(1) as u64,
        ..ctx.budget
    };
    for p in 0..sweep.len() / sweep.seeds.len() {
        let scn = sweep
            .point_scenario(p, &mut sweep.loader())
            .map_err(input)?;
        let checked = if scn.needs_caller() {
            Err(wsan_model::Scenario::NEEDS_CALLER.to_string())
        } else if let Some(why) = scn.deployment_blocker() {
            Err(why)
        } else {
            per_run.check(&scn).map(|_| ()).map_err(|e| e.to_string())
        };
        if let Err(e) = checked {
            let point: Vec<String> = sweep
                .point(p)
                .iter()
                .map(|(k, v)| format!("{k} = {v}"))
                .collect();
            return Err(input(format_args!(
                "sweep '{}', point {}: {e}{}",
                shown(&a.sweep),
                if point.is_empty() {
                    "(no axes)".into()
                } else {
                    point.join(", ")
                },
                if jobs > 1 {
                    " (the budget is shared by --jobs runs at once)"
                } else {
                    ""
                }
            )));
        }
    }
    let progress = Bar {
        bar: bar(),
        stop: ctx.stop,
        last: Mutex::new((0, std::time::Instant::now(), false)),
    };
    let opts = BatchOptions {
        jobs,
        shard,
        traces: a.traces,
    };
    let started = std::time::Instant::now();
    let result = wsan_batch::run_batch(&sweep, &a.out, &opts, &progress);
    if let Some(b) = &progress.bar {
        b.finish_and_clear();
    }
    let (done, skipped) = result.map_err(input)?;
    let secs = started.elapsed().as_secs_f64();
    let _ = writeln!(
        ctx.out,
        "{done} runs in {secs:.2} s ({:.0} runs/s), {skipped} already done: {} and {}",
        done as f64 / secs.max(1e-9),
        shown(&a.out.join("runs.csv")),
        shown(&a.out.join("summary.json"))
    );
    Ok(0)
}

pub fn merge(a: MergeArgs, ctx: &mut Ctx<'_>) -> Result<u8, CliError> {
    let (_, n) = wsan_batch::merge(&a.shards, &a.out).map_err(input)?;
    let _ = writeln!(
        ctx.out,
        "merged {n} runs into {} and {}",
        shown(&a.out.join("runs.csv")),
        shown(&a.out.join("summary.json"))
    );
    Ok(0)
}
