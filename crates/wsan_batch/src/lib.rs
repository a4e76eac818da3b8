//! Batch runs and parameter sweeps: the run list of a [`Sweep`], executed over worker
//! threads (each run single-threaded and deterministic), each finished run appended to a
//! journal so an interrupted batch resumes, then `runs.csv` and `summary.json` in run-list
//! order — the same bytes for any `--jobs`, and for sharded runs once merged.
//!
//! Layout of an output folder: `sweep.toml` (the sweep's text), `runs.jsonl` (the journal:
//! one JSON line per finished run, in the order they finished, each appended with one
//! write), `runs.csv`, `summary.json`, and with traces `traces/NNNNNNNN.mcap`.
#![warn(missing_docs)]

pub mod stats;
pub mod sweep;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use serde::{Deserialize, Serialize};
use wsan_kernel::{Summary, SummaryObserver};
use wsan_model::Scenario;
use wsan_plan::Planner;

pub use sweep::{RunSpec, Sweep};

/// Why a batch could not run.
#[derive(Debug, thiserror::Error)]
pub enum BatchError {
    /// The sweep or a run's scenario is invalid.
    #[error(transparent)]
    Config(#[from] wsan_model::ConfigError),
    /// A file could not be read or written.
    #[error("{0}")]
    Io(String),
    /// The output folder belongs to another sweep, or shards do not fit together.
    #[error("{0}")]
    Mismatch(String),
}

fn io(path: &Path, e: std::io::Error) -> BatchError {
    BatchError::Io(format!("{}: {e}", path.display()))
}

/// The metrics of one run (the columns of `runs.csv` after the axes and the seed).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// First detection − first ignition, seconds.
    pub detection_latency_s: Option<f64>,
    /// First alarm at an actor − first detection, seconds.
    pub alarm_latency_s: Option<f64>,
    /// Transmissions.
    pub sent: u64,
    /// Arrivals, duplicates included.
    pub delivered: u64,
    /// Duplicate arrivals.
    pub duplicates: u64,
    /// Lost copies.
    pub lost: u64,
    /// Actor 0's steps to the first fire it reached.
    pub path_moves: Option<u64>,
    /// Actor 0's length to that fire, cells.
    pub path_length: Option<f64>,
    /// Optimal length from actor 0's start to that fire (A* with corner cutting: a lower
    /// bound for every planner), cells.
    pub optimal_length: Option<f64>,
    /// `path_length / optimal_length`.
    pub stretch: Option<f64>,
    /// First cell put out − first ignition, seconds.
    pub extinguish_s: Option<f64>,
    /// Actor 0 back home − first ignition, seconds.
    pub return_s: Option<f64>,
    /// Cells that ever burned.
    pub burned_cells: u64,
    /// Area of the burned bounding box, cells.
    pub burned_extent_cells: u64,
    /// Every fire out and every plan reached its goal.
    pub success: bool,
    /// Why not: a planner failure, `no-alarm`, or `still-burning`.
    pub failure: Option<String>,
}

/// The result file of one run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunResult {
    /// Run-list index.
    pub index: usize,
    /// Axis values.
    pub point: Vec<(String, toml::Value)>,
    /// Seed.
    pub seed: u64,
    /// Metrics.
    pub metrics: Metrics,
}

fn secs(ns: u64) -> f64 {
    ns as f64 / 1e9
}

/// The metrics of a finished run.
pub fn metrics(scn: &Scenario, s: &Summary) -> Metrics {
    let t0 = scn.fire.ignitions.iter().map(|i| i.at_ns).min();
    let detect = s.first_detection.map(|d| d.time_ns);
    let a = s.actors.first();
    // Actor 0's walk up to the first cell it put out.
    let first_fire = a.and_then(|a| a.extinguished.first()).map(|e| e.cell);
    let (moves, length, optimal) = match (a, first_fire) {
        (Some(a), Some(fire)) => {
            let upto = a
                .path
                .iter()
                .position(|c| *c == fire)
                .map(|i| &a.path[..=i]);
            let optimal = wsan_plan::AStar {
                corner_cutting: true,
            }
            .plan(&scn.grid, a.start, fire)
            .ok()
            .filter(|p| p.reached)
            .map(|p| p.length());
            match upto {
                Some(p) => (
                    Some(p.len() as u64 - 1),
                    Some(wsan_plan::path_length(p)),
                    optimal,
                ),
                None => (None, None, optimal),
            }
        }
        _ => (None, None, None),
    };
    let failure = a
        .and_then(|a| a.failure.clone())
        .or_else(|| {
            (s.alarm_at_actor_ns.is_none() && !s.actors.is_empty() && s.fire.burned_cells > 0)
                .then(|| "no-alarm".into())
        })
        .or_else(|| (s.fire.burning_at_end > 0).then(|| "still-burning".into()));
    let round = |x: f64| (x * 1e6).round() / 1e6;
    Metrics {
        detection_latency_s: detect.zip(t0).map(|(d, t)| secs(d.saturating_sub(t))),
        alarm_latency_s: s
            .alarm_at_actor_ns
            .zip(detect)
            .map(|(a, d)| secs(a.saturating_sub(d))),
        sent: s.messages.sent,
        delivered: s.messages.delivered,
        duplicates: s.messages.duplicates,
        lost: s.messages.lost,
        path_moves: moves,
        path_length: length.map(round),
        optimal_length: optimal.map(round),
        stretch: length
            .zip(optimal)
            .filter(|(_, o)| *o > 0.0)
            .map(|(l, o)| round(l / o)),
        extinguish_s: a
            .and_then(|a| a.extinguished.first())
            .zip(t0)
            .map(|(e, t)| secs(e.time_ns.saturating_sub(t))),
        return_s: a
            .and_then(|a| a.returned_ns)
            .zip(t0)
            .map(|(r, t)| secs(r.saturating_sub(t))),
        burned_cells: s.fire.burned_cells,
        burned_extent_cells: s.fire.extent.map_or(0, |e| {
            u64::from(e.max_row - e.min_row + 1) * u64::from(e.max_col - e.min_col + 1)
        }),
        success: failure.is_none(),
        failure,
    }
}

/// How to run a batch.
#[derive(Clone, Debug)]
pub struct BatchOptions {
    /// Worker threads.
    pub jobs: usize,
    /// `(i, n)`: run only the runs whose index is `i − 1` modulo `n`.
    pub shard: Option<(usize, usize)>,
    /// Also write one MCAP trace per run.
    pub traces: bool,
}

/// Progress of a batch, reported as runs finish.
pub trait Progress: Sync {
    /// `done` of `total` runs of this invocation are finished (`skipped` were already done).
    fn update(&self, done: usize, total: usize, skipped: usize);
}

/// The journal of an output folder.
pub const JOURNAL: &str = "runs.jsonl";

/// The finished runs in an output folder's journal, by index, and the length of its
/// whole lines. Only the last line can be cut short (by a kill during its write); it is
/// dropped, to be rerun. Anything else that is not a run of `sweep` is an error.
fn read_journal(
    sweep: &Sweep,
    dir: &Path,
) -> Result<(std::collections::BTreeMap<usize, RunResult>, u64), BatchError> {
    let path = dir.join(JOURNAL);
    let bytes = match std::fs::read(&path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Vec::new(),
        Err(e) => return Err(io(&path, e)),
    };
    let runs = sweep.runs();
    let mut done = std::collections::BTreeMap::new();
    let mut good = 0;
    for (n, line) in bytes.split_inclusive(|b| *b == b'\n').enumerate() {
        if !line.ends_with(b"\n") {
            tracing::warn!(target: "wsan_batch", journal = %path.display(), line = n + 1, "last line cut short; its run is redone");
            break;
        }
        let bad = |why: String| {
            BatchError::Mismatch(format!("{}: line {}: {why}", path.display(), n + 1))
        };
        let r: RunResult =
            serde_json::from_slice(line).map_err(|e| bad(format!("not a run result ({e})")))?;
        match runs.get(r.index) {
            Some(spec) if spec.seed == r.seed && spec.point == r.point => {}
            _ => return Err(bad(format!("run {} is not a run of this sweep", r.index))),
        }
        if done.get(&r.index).is_some_and(|old| *old != r) {
            return Err(bad(format!("run {} is there twice, differently", r.index)));
        }
        done.insert(r.index, r);
        good += line.len() as u64;
    }
    Ok((done, good))
}

/// One journal line.
fn journal_line(r: &RunResult) -> Result<Vec<u8>, BatchError> {
    let mut json = serde_json::to_vec(r).map_err(|e| BatchError::Io(e.to_string()))?;
    json.push(b'\n');
    Ok(json)
}

/// Writes `bytes` to a temporary name, syncs it and renames it into place, so a reader
/// (or a resumed batch) sees the whole file or none of it.
fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), BatchError> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".partial");
    let tmp = PathBuf::from(tmp);
    std::fs::write(&tmp, bytes).map_err(|e| io(&tmp, e))?;
    let f = std::fs::File::open(&tmp).map_err(|e| io(&tmp, e))?;
    f.sync_all().map_err(|e| io(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| io(path, e))
}

/// The runs of `sweep` this invocation owns (its shard), in run-list order.
pub fn owned_runs(sweep: &Sweep, shard: Option<(usize, usize)>) -> Vec<RunSpec> {
    sweep
        .runs()
        .into_iter()
        .filter(|r| shard.is_none_or(|(i, n)| r.index % n == i - 1))
        .collect()
}

fn prepare_dir(sweep: &Sweep, dir: &Path) -> Result<(), BatchError> {
    std::fs::create_dir_all(dir).map_err(|e| io(dir, e))?;
    let stamp = dir.join("sweep.toml");
    match std::fs::read_to_string(&stamp) {
        Ok(old) if old != sweep.text => {
            return Err(BatchError::Mismatch(format!(
                "{} holds the results of another sweep (its sweep.toml differs); use another --out",
                dir.display()
            )))
        }
        Ok(_) => {}
        Err(_) => write_atomic(&stamp, sweep.text.as_bytes())?,
    }
    Ok(())
}

/// Runs (or resumes) a batch into `dir`; then writes `runs.csv` and `summary.json` of the
/// runs it owns. Returns (runs done now, runs already done).
pub fn run_batch(
    sweep: &Sweep,
    dir: &Path,
    opts: &BatchOptions,
    load: &(dyn Fn(&str) -> Result<String, String> + Sync),
    progress: &dyn Progress,
) -> Result<(usize, usize), BatchError> {
    prepare_dir(sweep, dir)?;
    if opts.traces {
        std::fs::create_dir_all(dir.join("traces")).map_err(|e| io(dir, e))?;
    }
    let owned = owned_runs(sweep, opts.shard);
    let (mut done_runs, good) = read_journal(sweep, dir)?;
    let todo: Vec<&RunSpec> = owned
        .iter()
        .filter(|r| !done_runs.contains_key(&r.index))
        .collect();
    let skipped = owned.len() - todo.len();
    tracing::info!(target: "wsan_batch", runs = owned.len(), skipped, jobs = opts.jobs, "batch starts");
    // One scenario per axis point (runs of a point differ only in their seed).
    let per_point = sweep.seeds.len();
    let mut loader = |p: &str| load(p);
    let mut bases: Vec<Option<Scenario>> =
        vec![None; owned.last().map_or(0, |r| r.index / per_point + 1)];
    for r in &todo {
        let slot = &mut bases[r.index / per_point];
        if slot.is_none() {
            *slot = Some(sweep.point_scenario(r, &mut loader)?);
        }
    }
    let path = dir.join(JOURNAL);
    let journal = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&path)
        .map_err(|e| io(&path, e))?;
    // Drop a last line a kill cut short, so the next line starts on its own.
    if journal.metadata().map_err(|e| io(&path, e))?.len() > good {
        journal.set_len(good).map_err(|e| io(&path, e))?;
    }
    // Each worker appends its runs' lines to the journal itself, one write per finished run
    // (so a kill loses nothing a write returned, and no run waits on another thread); the
    // calling thread only reports progress.
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let first_error = std::sync::Mutex::new(None);
    let journal = &journal;
    let finished: Vec<Vec<RunResult>> = std::thread::scope(|s| {
        let workers: Vec<_> = (0..opts.jobs.max(1))
            .map(|_| {
                let (next, done, todo, bases, first_error, path) =
                    (&next, &done, &todo, &bases, &first_error, &path);
                s.spawn(move || {
                    let mut mine = Vec::new();
                    loop {
                        let k = next.fetch_add(1, Ordering::Relaxed);
                        let Some(run) = todo.get(k) else { break };
                        let r = match &bases[run.index / per_point] {
                            Some(base) => one_run(sweep, dir, run, base, opts.traces),
                            None => Err(BatchError::Io(format!(
                                "run {}: no scenario for its point",
                                run.index
                            ))),
                        }
                        .and_then(|r| {
                            let line = journal_line(&r)?;
                            (&*journal).write_all(&line).map_err(|e| io(path, e))?;
                            Ok(r)
                        });
                        match r {
                            Ok(r) => {
                                mine.push(r);
                                done.fetch_add(1, Ordering::Relaxed);
                            }
                            Err(e) => {
                                // Stop handing out work; the others finish what they hold.
                                next.store(todo.len(), Ordering::Relaxed);
                                if let Ok(mut first) = first_error.lock() {
                                    first.get_or_insert(e);
                                }
                                break;
                            }
                        }
                    }
                    mine
                })
            })
            .collect();
        progress.update(0, todo.len(), skipped);
        while !workers.iter().all(|w| w.is_finished()) {
            std::thread::sleep(std::time::Duration::from_millis(20));
            progress.update(done.load(Ordering::Relaxed), todo.len(), skipped);
        }
        workers
            .into_iter()
            .map(|w| w.join().unwrap_or_else(|p| std::panic::resume_unwind(p)))
            .collect()
    });
    progress.update(done.load(Ordering::Relaxed), todo.len(), skipped);
    if let Some(e) = first_error.into_inner().ok().flatten() {
        return Err(e);
    }
    for r in finished.into_iter().flatten() {
        done_runs.insert(r.index, r);
    }
    journal.sync_all().map_err(|e| io(&path, e))?;
    let results: Vec<RunResult> = owned
        .iter()
        .map(|r| {
            done_runs.remove(&r.index).ok_or_else(|| {
                BatchError::Io(format!(
                    "{}: run {} missing after the batch",
                    path.display(),
                    r.index
                ))
            })
        })
        .collect::<Result<_, _>>()?;
    write_outputs(sweep, dir, &results)?;
    Ok((todo.len(), skipped))
}

fn one_run(
    sweep: &Sweep,
    dir: &Path,
    run: &RunSpec,
    base: &Scenario,
    traces: bool,
) -> Result<RunResult, BatchError> {
    let scn = sweep.generate(base.clone(), run)?;
    let summary = if traces {
        let meta =
            wsan_trace::RunMeta::new(&sweep.scenario_text, &sweep.scenario_path, &scn, run.seed);
        let path = dir.join("traces").join(format!("{:08}.mcap", run.index));
        // The trace re-runs from its stored scenario: store the run's own (generated) one.
        let (scenario, extra) = scenario_text(&scn, sweep, run)?;
        let mut files = meta.files.clone();
        files.extend(extra);
        let meta = wsan_trace::RunMeta {
            scenario,
            files,
            ..meta
        };
        wsan_trace::record_to_file(&scn, &meta, &path)
            .map_err(|e| BatchError::Io(format!("{}: {e}", path.display())))?
            .0
    } else {
        let mut obs = SummaryObserver::new(&scn, run.seed);
        wsan_kernel::run(&scn, run.seed, &mut obs).map_err(|e| BatchError::Io(e.to_string()))?;
        obs.finish()
    };
    Ok(RunResult {
        index: run.index,
        point: run.point.clone(),
        seed: run.seed,
        metrics: metrics(&scn, &summary),
    })
}

/// The exact scenario text of one run (axis values applied, generated fields written out),
/// and any file it needs besides the base's: on a map, the run's obstacles become a map of
/// their own.
fn scenario_text(
    scn: &Scenario,
    sweep: &Sweep,
    run: &RunSpec,
) -> Result<(String, Vec<(String, String)>), BatchError> {
    let mut extra = Vec::new();
    let mut t: toml::Table =
        toml::from_str(&sweep.scenario_text).map_err(|e| BatchError::Io(e.to_string()))?;
    for (k, v) in &run.point {
        if !sweep::GENERATED.contains(&k.as_str()) {
            let mut doc = toml::Value::Table(t);
            sweep::set(&mut doc, k, v.clone()).map_err(BatchError::Io)?;
            t = match doc {
                toml::Value::Table(t) => t,
                _ => unreachable!("a document stays a table"),
            };
        }
    }
    t.insert("seed".into(), toml::Value::Integer(run.seed as i64));
    let grid = t
        .entry("grid")
        .or_insert_with(|| toml::Value::Table(Default::default()));
    if let toml::Value::Table(g) = grid {
        if g.get("map").is_some() {
            let name = format!("run-{:08}.map", run.index);
            let mut map = format!(
                "type octile\nheight {}\nwidth {}\nmap\n",
                scn.grid.rows(),
                scn.grid.cols()
            );
            for r in 1..=scn.grid.rows() {
                for c in 1..=scn.grid.cols() {
                    map.push(if scn.grid.is_blocked(wsan_model::Cell::new(r, c)) {
                        '@'
                    } else {
                        '.'
                    });
                }
                map.push('\n');
            }
            g.insert("map".into(), toml::Value::String(name.clone()));
            g.remove("rows");
            g.remove("cols");
            extra.push((name, map));
        } else {
            let obs: Vec<toml::Value> = scn
                .grid
                .obstacles()
                .map(|c| {
                    toml::Value::Array(vec![
                        toml::Value::Integer(c.row.into()),
                        toml::Value::Integer(c.col.into()),
                    ])
                })
                .collect();
            g.insert("obstacles".into(), toml::Value::Array(obs));
        }
    }
    if let toml::Value::Table(f) = t
        .entry("fire")
        .or_insert_with(|| toml::Value::Table(Default::default()))
    {
        let ign: Vec<toml::Value> = scn
            .fire
            .ignitions
            .iter()
            .map(|i| {
                let mut m = toml::Table::new();
                m.insert(
                    "cell".into(),
                    toml::Value::Array(vec![
                        toml::Value::Integer(i.cell.row.into()),
                        toml::Value::Integer(i.cell.col.into()),
                    ]),
                );
                m.insert("at_s".into(), toml::Value::Float(i.at_ns as f64 / 1e9));
                toml::Value::Table(m)
            })
            .collect();
        f.insert("ignitions".into(), toml::Value::Array(ign));
    }
    let text = toml::to_string(&t).map_err(|e| BatchError::Io(e.to_string()))?;
    Ok((text, extra))
}

/// Writes `runs.csv` and `summary.json` for `results` (in run-list order).
pub fn write_outputs(sweep: &Sweep, dir: &Path, results: &[RunResult]) -> Result<(), BatchError> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let axes: Vec<&str> = sweep.axes.iter().map(|a| a.key.as_str()).collect();
    let mut header = vec!["run".to_string()];
    header.extend(axes.iter().map(|a| (*a).to_string()));
    header.push("seed".into());
    header.extend(stats::METRICS.iter().map(|m| m.to_string()));
    header.extend(["success".to_string(), "failure".to_string()]);
    w.write_record(&header)
        .map_err(|e| BatchError::Io(e.to_string()))?;
    for r in results {
        let mut row = vec![r.index.to_string()];
        row.extend(r.point.iter().map(|(_, v)| value_text(v)));
        row.push(r.seed.to_string());
        row.extend(
            stats::values(&r.metrics)
                .iter()
                .map(|v| v.map_or(String::new(), |x| x.to_string())),
        );
        row.push(r.metrics.success.to_string());
        row.push(r.metrics.failure.clone().unwrap_or_default());
        w.write_record(&row)
            .map_err(|e| BatchError::Io(e.to_string()))?;
    }
    let csv = w.into_inner().map_err(|e| BatchError::Io(e.to_string()))?;
    write_atomic(&dir.join("runs.csv"), &csv)?;
    let summary = stats::summarise(results);
    let json = serde_json::to_vec_pretty(&summary).map_err(|e| BatchError::Io(e.to_string()))?;
    write_atomic(&dir.join("summary.json"), &json)
}

/// A TOML value as a CSV cell.
pub fn value_text(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// Merges shard folders into `out`: every run of the sweep must be in exactly one of them.
pub fn merge(sweep: &Sweep, shards: &[PathBuf], out: &Path) -> Result<usize, BatchError> {
    let journals: Vec<_> = shards
        .iter()
        .map(|d| read_journal(sweep, d).map(|(runs, _)| runs))
        .collect::<Result<_, _>>()?;
    let mut results = Vec::new();
    for r in sweep.runs() {
        let found: Vec<&RunResult> = journals.iter().filter_map(|j| j.get(&r.index)).collect();
        let Some(first) = found.first() else {
            return Err(BatchError::Mismatch(format!(
                "run {} is in none of the shard folders",
                r.index
            )));
        };
        if found.iter().any(|f| f != first) {
            return Err(BatchError::Mismatch(format!(
                "run {} differs between shard folders",
                r.index
            )));
        }
        results.push((*first).clone());
    }
    prepare_dir(sweep, out)?;
    let mut all = Vec::new();
    for r in &results {
        all.extend(journal_line(r)?);
    }
    write_atomic(&out.join(JOURNAL), &all)?;
    write_outputs(sweep, out, &results)?;
    Ok(results.len())
}
