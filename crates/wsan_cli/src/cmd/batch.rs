//! `wsan batch` and `wsan merge`: sweeps over worker threads, resumable and sharded.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Mutex;

use wsan_batch::{BatchOptions, Progress, Sweep};

use crate::input::{input, read_text, CliError};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The sweep file.
    sweep: PathBuf,
    /// Output folder (created; rerunning the same command resumes).
    #[arg(long)]
    out: PathBuf,
    /// Worker threads (default: the cores).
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

/// Where a sweep's files are: its scenario relative to the sweep, the scenario's own files
/// relative to the scenario.
struct SweepFiles {
    dir: PathBuf,
    scenario: String,
    scenario_dir: PathBuf,
}

impl SweepFiles {
    fn read(&self, p: &str) -> Result<String, String> {
        let full = if p == self.scenario {
            self.dir.join(p)
        } else {
            self.scenario_dir.join(p)
        };
        std::fs::read_to_string(&full).map_err(|e| match e.kind() {
            std::io::ErrorKind::NotFound => "no such file".to_string(),
            _ => e.to_string(),
        })
    }
}

/// Loads and validates a sweep (every run's scenario included).
fn load_sweep(path: &Path) -> Result<(Sweep, SweepFiles), CliError> {
    let text = read_text(path, "sweep")?;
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
    let files = SweepFiles {
        dir,
        scenario,
        scenario_dir,
    };
    let mut l = |p: &str| files.read(p);
    let sweep = Sweep::parse(&text, &path.display().to_string(), &mut l).map_err(input)?;
    Ok((sweep, files))
}

struct Bar {
    bar: Option<indicatif::ProgressBar>,
    /// The last count printed, when, and whether anything was.
    last: Mutex<(usize, std::time::Instant, bool)>,
}

impl Progress for Bar {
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
            "invalid --shard '{s}' (expected I/N with 1 <= I <= N, such as 2/8)"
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

pub fn run(a: Args) -> Result<ExitCode, CliError> {
    let shard = a.shard.as_deref().map(parse_shard).transpose()?;
    let jobs = match a.jobs {
        Some(0) => return Err(input("invalid --jobs 0 (expected at least 1)")),
        Some(j) => j,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let (sweep, files) = load_sweep(&a.sweep)?;
    let load = |p: &str| files.read(p);
    let bar = if std::io::stderr().is_terminal() {
        let b = indicatif::ProgressBar::new(0);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} runs, {per_sec}, ETA {eta} {msg}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        Some(b)
    } else {
        None
    };
    let progress = Bar {
        bar,
        last: Mutex::new((0, std::time::Instant::now(), false)),
    };
    let opts = BatchOptions {
        jobs,
        shard,
        traces: a.traces,
    };
    let started = std::time::Instant::now();
    let (done, skipped) =
        wsan_batch::run_batch(&sweep, &a.out, &opts, &load, &progress).map_err(input)?;
    if let Some(b) = &progress.bar {
        b.finish_and_clear();
    }
    let dir = a.out.canonicalize().unwrap_or(a.out.clone());
    std::fs::write(
        dir.join("sweep-path.txt"),
        a.sweep
            .canonicalize()
            .unwrap_or(a.sweep.clone())
            .display()
            .to_string(),
    )
    .map_err(|e| input(format_args!("cannot write {}: {e}", dir.display())))?;
    let secs = started.elapsed().as_secs_f64();
    println!(
        "{done} runs in {secs:.2} s ({:.0} runs/s), {skipped} already done: {} and {}",
        done as f64 / secs.max(1e-9),
        a.out.join("runs.csv").display(),
        a.out.join("summary.json").display()
    );
    Ok(ExitCode::SUCCESS)
}

pub fn merge(a: MergeArgs) -> Result<ExitCode, CliError> {
    let first = &a.shards[0];
    let origin = std::fs::read_to_string(first.join("sweep-path.txt")).map_err(|_| {
        input(format_args!(
            "{} is not a batch output folder (no sweep-path.txt)",
            first.display()
        ))
    })?;
    let (sweep, _) = load_sweep(Path::new(origin.trim()))?;
    for d in &a.shards {
        let stamp = std::fs::read_to_string(d.join("sweep.toml")).map_err(|_| {
            input(format_args!(
                "{} is not a batch output folder (no sweep.toml)",
                d.display()
            ))
        })?;
        if stamp != sweep.text {
            return Err(input(format_args!(
                "{} holds another sweep than {}",
                d.display(),
                origin.trim()
            )));
        }
    }
    let n = wsan_batch::merge(&sweep, &a.shards, &a.out).map_err(input)?;
    std::fs::write(a.out.join("sweep-path.txt"), origin.trim())
        .map_err(|e| input(format_args!("cannot write {}: {e}", a.out.display())))?;
    println!(
        "merged {n} runs into {} and {}",
        a.out.join("runs.csv").display(),
        a.out.join("summary.json").display()
    );
    Ok(ExitCode::SUCCESS)
}
