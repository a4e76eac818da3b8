//! Batch runs and parameter sweeps: the run list of a [`Sweep`], executed over worker
//! threads (each run single-threaded and deterministic), each finished run appended to a
//! journal so an interrupted batch resumes, then the results in run-list order — the same
//! bytes for any `--jobs`, and for sharded runs once merged.
//!
//! Layout of an output folder: `.lock` (held while a batch runs), `sweep.json` (the sweep,
//! its base scenario and the files it names: enough to merge or resume anywhere),
//! `runs.jsonl` (the [`journal`]), `runs.csv`, `columns.json`, `summary.json`,
//! `summary.csv`, and with traces `traces/NNNNNNNN.mcap`.
//!
//! - [`sweep`]: sweep files and the run list; [`metrics`]: what a run measured;
//!   [`journal`]: finished runs, checksummed; [`outputs`]: the result files;
//!   [`lock`]: one batch per folder.
#![warn(missing_docs)]

pub mod journal;
pub mod lock;
pub mod metrics;
pub mod outputs;
pub mod sweep;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use wsan_kernel::SummaryObserver;
use wsan_model::text::io_reason;
use wsan_model::Scenario;

pub use metrics::Metrics;
pub use sweep::{RunSpec, Stamp, Sweep};

/// The most worker threads a batch starts.
pub const MAX_JOBS: usize = 256;

/// Why a batch could not run.
#[derive(Debug, thiserror::Error)]
pub enum BatchError {
    /// The sweep or a run's scenario is invalid.
    #[error(transparent)]
    Config(#[from] wsan_model::ConfigError),
    /// A file or folder could not be read or written.
    #[error("cannot use '{}': {}", path.display(), io_reason(source))]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// A journal line that is neither a run of this sweep nor a line cut short by a kill.
    #[error("{}: line {line}: {reason}", path.display())]
    Journal {
        /// The journal.
        path: PathBuf,
        /// Its 1-based line.
        line: usize,
        /// What is wrong with it.
        reason: String,
    },
    /// The output folder holds another sweep's results.
    #[error("{} holds the results of another sweep (its sweep.json differs); write this one to another folder", dir.display())]
    OtherSweep {
        /// The folder.
        dir: PathBuf,
    },
    /// Not an output folder of a batch.
    #[error("{} is not a batch output folder ({reason})", dir.display())]
    NotBatch {
        /// The folder.
        dir: PathBuf,
        /// What is missing or wrong.
        reason: String,
    },
    /// Another batch holds the folder.
    #[error("{} is in use by another wsan batch{}", dir.display(), holder.map_or(String::new(), |p| format!(" (process {p})")))]
    Locked {
        /// The folder.
        dir: PathBuf,
        /// The process holding it, if known.
        holder: Option<u32>,
    },
    /// A run's trace could not be written.
    #[error("{}: {source}", path.display())]
    Trace {
        /// The trace file.
        path: PathBuf,
        /// Why.
        source: wsan_trace::TraceError,
    },
    /// A worker thread could not be started.
    #[error("cannot start worker thread {index} of {jobs}: {}", io_reason(source))]
    Thread {
        /// Which.
        index: usize,
        /// Of how many.
        jobs: usize,
        /// Why.
        source: std::io::Error,
    },
    /// The shard folders do not make up the sweep.
    #[error("{0}")]
    Shards(String),
    /// The caller asked the batch to stop ([`Progress::stop`]): the runs that were under
    /// way finished and are in the journal; running the batch again resumes it.
    #[error("interrupted after {done} of {total} runs; run the same batch again to resume")]
    Interrupted {
        /// Runs this invocation finished.
        done: usize,
        /// Runs it had to do.
        total: usize,
    },
    /// Results could not be serialised (a bug: they are plain data).
    #[error("cannot serialise results: {0}")]
    Json(String),
}

impl BatchError {
    pub(crate) fn io(path: &Path, source: std::io::Error) -> Self {
        BatchError::Io {
            path: path.to_path_buf(),
            source,
        }
    }

    pub(crate) fn json(e: serde_json::Error) -> Self {
        BatchError::Json(e.to_string())
    }
}

/// One finished run.
#[derive(Clone, Debug, PartialEq)]
pub struct RunResult {
    /// Run-list index.
    pub index: usize,
    /// Seed.
    pub seed: u64,
    /// Metrics.
    pub metrics: Metrics,
}

/// A digest of everything a sweep's results depend on: the sweep's text, its base
/// scenario's text and the files it names (64-bit FNV-1a, hexadecimal).
pub fn digest(sweep: &Sweep) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |bytes: &[u8]| {
        for b in (bytes.len() as u64).to_le_bytes().iter().chain(bytes) {
            h = (h ^ u64::from(*b)).wrapping_mul(0x0100_0000_01b3);
        }
    };
    eat(sweep.text.as_bytes());
    eat(sweep.scenario_text.as_bytes());
    for (name, text) in &sweep.files {
        eat(name.as_bytes());
        eat(text.as_bytes());
    }
    format!("{h:016x}")
}

/// How to run a batch.
#[derive(Clone, Debug)]
pub struct BatchOptions {
    /// Worker threads (capped at the runs to do and [`MAX_JOBS`]).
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

    /// Whether the batch should stop (an interrupt): asked between updates; the runs under
    /// way finish, no new one starts, and the batch ends with [`BatchError::Interrupted`].
    fn stop(&self) -> bool {
        false
    }
}

/// Writes `bytes` to a temporary file of its own (created exclusively, never through a
/// link), syncs it and renames it into place, so a reader (or a resumed batch) sees the
/// whole file or none of it; on failure nothing is left.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), BatchError> {
    wsan_fs::write(path, bytes).map_err(|e| BatchError::io(path, e))
}

/// The most bytes a file of an output folder that wsan reads back may have (a journal of a
/// million runs is some hundreds of MB).
const MAX_OWN_FILE: u64 = 16 << 30;

/// Reads a file of an output folder: never through a link, only a regular file.
pub(crate) fn read_own(path: &Path) -> std::io::Result<Vec<u8>> {
    wsan_fs::read_own(path, MAX_OWN_FILE)
}

/// The runs of `sweep` this invocation owns (its shard), in run-list order.
pub fn owned_runs(sweep: &Sweep, shard: Option<(usize, usize)>) -> Vec<RunSpec> {
    sweep
        .runs()
        .filter(|r| shard.is_none_or(|(i, n)| r.index % n == i - 1))
        .collect()
}

/// The sweep an output folder holds (`OUT/sweep.json`), parsed again from it alone.
pub fn folder_sweep(dir: &Path) -> Result<Sweep, BatchError> {
    let path = dir.join("sweep.json");
    let bytes = read_own(&path).map_err(|e| BatchError::NotBatch {
        dir: dir.to_path_buf(),
        reason: format!("sweep.json: {}", io_reason(&e)),
    })?;
    let stamp: Stamp = serde_json::from_slice(&bytes).map_err(|e| BatchError::NotBatch {
        dir: dir.to_path_buf(),
        reason: format!("sweep.json is not a sweep stamp: {e}"),
    })?;
    Ok(Sweep::from_stamp(&stamp)?)
}

/// Creates or checks `dir` for `sweep`: a folder of another sweep is refused.
fn prepare_dir(sweep: &Sweep, dir: &Path) -> Result<(), BatchError> {
    std::fs::create_dir_all(dir).map_err(|e| BatchError::io(dir, e))?;
    let stamp = dir.join("sweep.json");
    let mine = serde_json::to_vec_pretty(&sweep.stamp()).map_err(BatchError::json)?;
    match read_own(&stamp) {
        Ok(old) => {
            let same = serde_json::from_slice::<Stamp>(&old)
                .ok()
                .and_then(|s| Sweep::from_stamp(&s).ok())
                .is_some_and(|s| digest(&s) == digest(sweep));
            if !same {
                return Err(BatchError::OtherSweep {
                    dir: dir.to_path_buf(),
                });
            }
            Ok(())
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => write_atomic(&stamp, &mine),
        Err(e) => Err(BatchError::io(&stamp, e)),
    }
}

fn trace_path(dir: &Path, index: usize) -> PathBuf {
    dir.join("traces").join(format!("{index:08}.mcap"))
}

/// Runs (or resumes) a batch into `dir`; then writes the results of the runs it owns.
/// Returns (runs done now, runs already done).
pub fn run_batch(
    sweep: &Sweep,
    dir: &Path,
    opts: &BatchOptions,
    progress: &dyn Progress,
) -> Result<(usize, usize), BatchError> {
    std::fs::create_dir_all(dir).map_err(|e| BatchError::io(dir, e))?;
    let _lock = lock::lock(dir)?;
    prepare_dir(sweep, dir)?;
    if opts.traces {
        let t = dir.join("traces");
        wsan_fs::own_folder(&t).map_err(|e| BatchError::io(&t, e))?;
    }
    let owned = owned_runs(sweep, opts.shard);
    let journal::Read {
        mut done,
        good_len,
        has_header,
    } = journal::read(sweep, dir)?;
    if opts.traces {
        // A run counts as done only with a whole, valid trace beside it.
        let broken: Vec<usize> = owned
            .iter()
            .filter(|r| done.contains_key(&r.index))
            .filter(|r| wsan_trace::read_file(&trace_path(dir, r.index)).is_err())
            .map(|r| r.index)
            .collect();
        for i in broken {
            tracing::warn!(target: "wsan_batch", run = i, "trace missing or invalid; the run is redone");
            let _ = std::fs::remove_file(trace_path(dir, i));
            done.remove(&i);
        }
    }
    let todo: Vec<&RunSpec> = owned
        .iter()
        .filter(|r| !done.contains_key(&r.index))
        .collect();
    let skipped = owned.len() - todo.len();
    let jobs = opts.jobs.clamp(1, MAX_JOBS).min(todo.len().max(1));
    tracing::info!(target: "wsan_batch", runs = owned.len(), skipped, jobs, "batch starts");
    // One scenario per axis point (runs of a point differ only in their seed).
    let mut bases: std::collections::BTreeMap<usize, Scenario> = Default::default();
    for r in &todo {
        if let std::collections::btree_map::Entry::Vacant(e) = bases.entry(r.point) {
            e.insert(sweep.point_scenario(r.point, &mut sweep.loader())?);
        }
    }
    let path = dir.join(journal::JOURNAL);
    let mut journal = wsan_fs::open_journal(&path).map_err(|e| BatchError::io(&path, e))?;
    // Drop a last line a kill cut short, so the next line starts on its own.
    let len = journal
        .metadata()
        .map_err(|e| BatchError::io(&path, e))?
        .len();
    if len > good_len {
        journal
            .set_len(good_len)
            .map_err(|e| BatchError::io(&path, e))?;
    }
    if !has_header {
        journal
            .write_all(&journal::header(sweep)?)
            .map_err(|e| BatchError::io(&path, e))?;
    }
    // Each worker appends its runs' lines to the journal itself, one write per finished run
    // (so a kill loses nothing a write returned, and no run waits on another thread); the
    // calling thread only reports progress.
    let next = AtomicUsize::new(0);
    let finished_count = AtomicUsize::new(0);
    let first_error = std::sync::Mutex::new(None);
    let mut stopped = false;
    let journal = &journal;
    let finished: Vec<Vec<RunResult>> = std::thread::scope(|s| {
        let mut workers = Vec::with_capacity(jobs);
        for index in 0..jobs {
            let (next, done, todo, bases, first_error, path) =
                (&next, &finished_count, &todo, &bases, &first_error, &path);
            let spawned = std::thread::Builder::new()
                .name(format!("wsan-batch-{index}"))
                .spawn_scoped(s, move || {
                    let mut mine = Vec::new();
                    loop {
                        let k = next.fetch_add(1, Ordering::Relaxed);
                        let Some(run) = todo.get(k) else { break };
                        let r = one_run(sweep, dir, run, &bases[&run.point], opts.traces).and_then(
                            |r| {
                                let line = journal::line(sweep, &r)?;
                                (&*journal)
                                    .write_all(&line)
                                    .map_err(|e| BatchError::io(path, e))?;
                                Ok(r)
                            },
                        );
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
                });
            match spawned {
                Ok(w) => workers.push(w),
                Err(source) => {
                    next.store(todo.len(), Ordering::Relaxed);
                    if let Ok(mut first) = first_error.lock() {
                        first.get_or_insert(BatchError::Thread {
                            index,
                            jobs,
                            source,
                        });
                    }
                    break;
                }
            }
        }
        progress.update(0, todo.len(), skipped);
        while !workers.iter().all(|w| w.is_finished()) {
            std::thread::sleep(std::time::Duration::from_millis(20));
            progress.update(finished_count.load(Ordering::Relaxed), todo.len(), skipped);
            if !stopped && progress.stop() {
                stopped = true;
                next.store(todo.len(), Ordering::Relaxed);
            }
        }
        workers
            .into_iter()
            .map(|w| w.join().unwrap_or_else(|p| std::panic::resume_unwind(p)))
            .collect()
    });
    progress.update(finished_count.load(Ordering::Relaxed), todo.len(), skipped);
    if let Some(e) = first_error.into_inner().ok().flatten() {
        return Err(e);
    }
    let finished_now = finished_count.load(Ordering::Relaxed);
    if stopped && finished_now < todo.len() {
        journal.sync_all().map_err(|e| BatchError::io(&path, e))?;
        return Err(BatchError::Interrupted {
            done: finished_now,
            total: todo.len(),
        });
    }
    for r in finished.into_iter().flatten() {
        done.insert(r.index, r);
    }
    journal.sync_all().map_err(|e| BatchError::io(&path, e))?;
    let results: Vec<RunResult> = owned.iter().filter_map(|r| done.remove(&r.index)).collect();
    if results.len() != owned.len() {
        return Err(BatchError::Shards(format!(
            "{}: {} of {} runs missing after the batch",
            path.display(),
            owned.len() - results.len(),
            owned.len()
        )));
    }
    outputs::write(sweep, dir, &results)?;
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
        let path = trace_path(dir, run.index);
        // The trace re-runs from its stored scenario: store the run's own (generated) one.
        let (scenario, files) = scenario_text(&scn, sweep, run)?;
        let meta = wsan_trace::RunMeta {
            scenario,
            files: files.into_iter().collect(),
            ..wsan_trace::RunMeta::new(&sweep.scenario_text, &sweep.scenario_path, &scn)
        };
        wsan_record::record_to_file(&scn, &meta, &path)
            .map_err(|source| BatchError::Trace { path, source })?
            .0
    } else {
        let mut obs = SummaryObserver::new(&scn);
        wsan_kernel::run(&scn, &mut obs)
            .map_err(|e| BatchError::Shards(format!("run {}: {e}", run.index)))?;
        obs.finish()
    };
    Ok(RunResult {
        index: run.index,
        seed: run.seed,
        metrics: metrics::metrics(&scn, &summary),
    })
}

/// The exact scenario text of one run (axis values applied, generated fields written out),
/// and the files it needs: the base's, and on a map, the run's obstacles as a map of their
/// own.
fn scenario_text(
    scn: &Scenario,
    sweep: &Sweep,
    run: &RunSpec,
) -> Result<(String, Vec<(String, String)>), BatchError> {
    let mut files: Vec<(String, String)> = sweep
        .files
        .iter()
        .map(|(k, v)| (k.clone(), v.clone()))
        .collect();
    let bad = |e: String| BatchError::Shards(format!("run {}: {e}", run.index));
    let mut doc: toml::Value =
        toml::from_str(&sweep.scenario_text).map_err(|e| bad(e.to_string()))?;
    for (k, v) in sweep.point(run.point) {
        if !sweep::GENERATED.contains(&k.as_str()) {
            sweep::apply(&mut doc, k, v.clone()).map_err(bad)?;
        }
    }
    let toml::Value::Table(mut t) = doc else {
        return Err(bad("the scenario is not a table".into()));
    };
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
            files.push((name, map));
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
    let text = toml::to_string(&t).map_err(|e| bad(e.to_string()))?;
    Ok((text, files))
}

/// Merges shard folders into `out`: every run of the sweep must be in exactly one of them,
/// and every shard must hold the same sweep. The sweep comes from the folders themselves.
pub fn merge(shards: &[PathBuf], out: &Path) -> Result<(Sweep, usize), BatchError> {
    let Some(first) = shards.first() else {
        return Err(BatchError::Shards("no shard folders to merge".into()));
    };
    let sweep = folder_sweep(first)?;
    let mut journals = Vec::with_capacity(shards.len());
    for d in shards {
        let other = folder_sweep(d)?;
        if digest(&other) != digest(&sweep) {
            return Err(BatchError::Shards(format!(
                "{} holds another sweep than {}",
                d.display(),
                first.display()
            )));
        }
        journals.push(journal::read(&sweep, d)?.done);
    }
    let mut results = Vec::with_capacity(sweep.len());
    for r in sweep.runs() {
        let found: Vec<&RunResult> = journals.iter().filter_map(|j| j.get(&r.index)).collect();
        let Some(one) = found.first() else {
            return Err(BatchError::Shards(format!(
                "run {} is in none of the shard folders",
                r.index
            )));
        };
        if found.iter().any(|f| f != one) {
            return Err(BatchError::Shards(format!(
                "run {} differs between shard folders",
                r.index
            )));
        }
        results.push((*one).clone());
    }
    std::fs::create_dir_all(out).map_err(|e| BatchError::io(out, e))?;
    let _lock = lock::lock(out)?;
    prepare_dir(&sweep, out)?;
    let mut all = journal::header(&sweep)?;
    for r in &results {
        all.extend(journal::line(&sweep, r)?);
    }
    write_atomic(&out.join(journal::JOURNAL), &all)?;
    outputs::write(&sweep, out, &results)?;
    let n = results.len();
    Ok((sweep, n))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Asks the batch to stop at once.
    struct Stop;

    impl Progress for Stop {
        fn update(&self, _: usize, _: usize, _: usize) {}
        fn stop(&self) -> bool {
            true
        }
    }

    fn sweep(seeds: u32) -> Sweep {
        let scenario =
            "[grid]\nrows = 12\ncols = 12\n[fire]\nignitions = [{ cell = [2, 2] }]\n[[actors]]\n";
        let text = format!(
            "scenario = \"s.toml\"\nseeds = {seeds}\n[axes]\n\"fire.random_ignition\" = [true]\n"
        );
        Sweep::parse(&text, "sweep.toml", &mut |_: &str| Ok(scenario.to_string())).expect("sweep")
    }

    /// An interrupted batch ends with `Interrupted`, keeps what it finished in the journal,
    /// and a second invocation resumes it to the same results as one that never stopped.
    #[test]
    fn a_stopped_batch_resumes_to_the_same_results() {
        // Enough runs that the first request to stop (after 20 ms) finds most still to do.
        let sweep = sweep(5000);
        let opts = BatchOptions {
            jobs: 2,
            shard: None,
            traces: false,
        };
        let dir = tempfile::tempdir().expect("tmp");
        let stopped = run_batch(&sweep, dir.path(), &opts, &Stop);
        let Err(BatchError::Interrupted { done, total }) = stopped else {
            panic!("expected an interruption, got {stopped:?}");
        };
        assert_eq!(total, 5000);
        assert!(done < total, "{done} of {total}");
        assert!(
            !dir.path().join("runs.csv").exists(),
            "no results of a stopped batch"
        );
        struct Never;
        impl Progress for Never {
            fn update(&self, _: usize, _: usize, _: usize) {}
        }
        let (now, before) = run_batch(&sweep, dir.path(), &opts, &Never).expect("resume");
        assert_eq!((now, before), (5000 - done, done));
        let whole = tempfile::tempdir().expect("tmp");
        run_batch(&sweep, whole.path(), &opts, &Never).expect("whole");
        let read = |d: &Path| std::fs::read(d.join("runs.csv")).expect("runs.csv");
        assert_eq!(read(dir.path()), read(whole.path()));
    }
}
