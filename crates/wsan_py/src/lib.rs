//! `wsan._native`: the Rust half of the Python package. The Python half (`python/wsan/`)
//! builds the calls; this half runs them on a thread of their own, the interpreter released,
//! answering Ctrl-C while they run:
//!
//! - [`cli`] runs a `wsan` command line in-process (output and errors captured), so
//!   `wsan.run`, `wsan.batch` and `wsan.plan` print exactly what the command line prints;
//! - [`run_text`] runs scenario text as `wsan run --json` runs a file;
//! - [`coverage`] and [`positions`] measure a scenario's deployment as `wsan coverage`
//!   does, without running it;
//! - [`TraceReader`] streams a trace's messages, chunk by chunk, in bounded memory;
//! - [`Sim`] holds one run on a host thread (its own, or a [`host::Host`] it shares with
//!   other Sims), stepped, looked at and answered between steps.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use pyo3::exceptions::{PyKeyboardInterrupt, PyValueError};
use pyo3::prelude::*;

pyo3::create_exception!(
    _native,
    ScenarioError,
    PyValueError,
    "A scenario, sweep, map or argument wsan refuses; the message is the command line's line."
);
pyo3::create_exception!(
    _native,
    TraceError,
    PyValueError,
    "A trace wsan cannot read (not MCAP, truncated, corrupt, another program's)."
);

/// How often a waiting call looks for Ctrl-C.
const POLL: Duration = Duration::from_millis(50);

/// Runs `work` on a thread of its own and waits for it with the interpreter released,
/// looking for signals every [`POLL`]. On Ctrl-C `stop` is set; with `wait_on_stop` the call
/// still waits for the work to end (a batch finishes the runs under way and keeps them),
/// otherwise it returns at once and the work's result is dropped when it ends.
fn on_thread<T: Send + 'static>(
    py: Python<'_>,
    stop: Arc<AtomicBool>,
    wait_on_stop: bool,
    work: impl FnOnce() -> T + Send + 'static,
) -> PyResult<T> {
    let (tx, rx) = mpsc::sync_channel(1);
    std::thread::Builder::new()
        .name("wsan".into())
        .spawn(move || {
            let _ = tx.send(work());
        })
        .map_err(|e| PyValueError::new_err(format!("cannot start a thread: {e}")))?;
    let mut rx = rx;
    loop {
        let (got, back) = py.detach(move || (rx.recv_timeout(POLL), rx));
        rx = back;
        match got {
            Ok(v) => return Ok(v),
            Err(RecvTimeoutError::Disconnected) => {
                return Err(PyValueError::new_err(
                    "wsan's thread ended without a result",
                ))
            }
            Err(RecvTimeoutError::Timeout) => {}
        }
        if let Err(interrupt) = py.check_signals() {
            stop.store(true, Ordering::Relaxed);
            if wait_on_stop {
                let _ = py.detach(move || rx.recv());
            }
            return Err(interrupt);
        }
    }
}

/// Runs the command line `wsan ARGS...` in-process: `(exit code, stdout, stderr)`. Ctrl-C
/// stops a batch after the runs under way (they are kept; the same call resumes it) and
/// raises `KeyboardInterrupt`.
#[pyfunction]
fn cli(py: Python<'_>, args: Vec<String>) -> PyResult<(u8, String, String)> {
    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    let is_batch = args.first().is_some_and(|a| a == "batch");
    let (code, out, err) = on_thread(py, stop.clone(), is_batch, move || {
        let mut out = Vec::new();
        let mut err = Vec::new();
        let argv = std::iter::once("wsan".to_string()).chain(args);
        let code = wsan_cli::main_with_stop(argv, &mut out, &mut err, &flag);
        (code, out, err)
    })?;
    if stop.load(Ordering::Relaxed) {
        return Err(PyKeyboardInterrupt::new_err("interrupted"));
    }
    Ok((
        code,
        String::from_utf8_lossy(&out).into_owned(),
        String::from_utf8_lossy(&err).into_owned(),
    ))
}

/// Runs scenario text as `wsan run --json` runs a file and returns that JSON text; `name`
/// is what messages call the text, the files it names are read relative to `dir`.
#[pyfunction]
#[pyo3(signature = (text, name, dir, seed=None, trace=None))]
fn run_text(
    py: Python<'_>,
    text: String,
    name: String,
    dir: PathBuf,
    seed: Option<u64>,
    trace: Option<PathBuf>,
) -> PyResult<String> {
    let stop = Arc::new(AtomicBool::new(false));
    let result = on_thread(py, stop, false, move || {
        wsan_cli::api::run_json(&text, &name, &dir, seed, trace.as_deref())
    })?;
    result.map_err(ScenarioError::new_err)
}

/// The scenario file `path`, or scenario `text` (`name` in messages, its files read
/// relative to `dir`), owned, for a call on a thread of its own.
pub(crate) struct Scenario {
    path: Option<PathBuf>,
    text: Option<String>,
    name: String,
    dir: PathBuf,
}

impl Scenario {
    fn source(&self) -> Result<wsan_cli::api::Source<'_>, String> {
        use wsan_cli::api::Source;
        match (&self.path, &self.text) {
            (Some(p), _) => Ok(Source::File(p)),
            (None, Some(text)) => Ok(Source::Text {
                text,
                name: &self.name,
                dir: &self.dir,
            }),
            (None, None) => Err("a scenario is needed: a path or text".to_string()),
        }
    }

    /// `measure` of the scenario, on a thread of its own with the interpreter released; its
    /// error a `ScenarioError`.
    fn measured<T: Send + 'static>(
        self,
        py: Python<'_>,
        measure: impl FnOnce(wsan_cli::api::Source<'_>) -> Result<T, String> + Send + 'static,
    ) -> PyResult<T> {
        let stop = Arc::new(AtomicBool::new(false));
        on_thread(py, stop, false, move || measure(self.source()?))?.map_err(ScenarioError::new_err)
    }
}

/// What `wsan coverage --json` prints for the scenario (a file at `path`, or `text`), its
/// seed overridden by `seed`: the JSON text.
#[pyfunction]
#[pyo3(signature = (path=None, text=None, name=String::new(), dir=PathBuf::new(), seed=None))]
fn coverage(
    py: Python<'_>,
    path: Option<PathBuf>,
    text: Option<String>,
    name: String,
    dir: PathBuf,
    seed: Option<u64>,
) -> PyResult<String> {
    let scn = Scenario {
        path,
        text,
        name,
        dir,
    };
    scn.measured(py, move |s| wsan_cli::api::coverage_json(s, seed))
}

/// Where the scenario's sensors stand (as [`coverage`] takes it): each sensor's x then y
/// in metres, as little-endian 64-bit floats, in sensor order.
#[pyfunction]
#[pyo3(signature = (path=None, text=None, name=String::new(), dir=PathBuf::new(), seed=None))]
fn positions<'py>(
    py: Python<'py>,
    path: Option<PathBuf>,
    text: Option<String>,
    name: String,
    dir: PathBuf,
    seed: Option<u64>,
) -> PyResult<Bound<'py, pyo3::types::PyBytes>> {
    let scn = Scenario {
        path,
        text,
        name,
        dir,
    };
    let bytes = scn.measured(py, move |s| {
        let pts = wsan_cli::api::positions(s, seed)?;
        Ok(pts
            .iter()
            .flat_map(|&(x, y)| [x.to_le_bytes(), y.to_le_bytes()])
            .flatten()
            .collect::<Vec<u8>>())
    })?;
    Ok(pyo3::types::PyBytes::new(py, &bytes))
}

/// Converts a JSON object (a scenario given as a Python dict) to TOML text.
#[pyfunction]
fn toml_from_json(json: &str) -> PyResult<String> {
    wsan_cli::api::toml_from_json(json).map_err(ScenarioError::new_err)
}

/// What a reading thread sends: a message, or why the trace cannot be read further.
type Item = Result<(String, u64, String), String>;

/// The messages of a trace, one at a time, read on a thread of their own and handed over
/// through a small queue: memory stays bounded however long the trace is.
#[pyclass(module = "wsan._native")]
struct TraceReader {
    rx: Mutex<Option<Receiver<Item>>>,
    stop: Arc<AtomicBool>,
}

#[pymethods]
impl TraceReader {
    /// Opens `path` (footer, summary and run metadata checked now) and starts reading the
    /// messages on `topics` (every topic when `None`).
    #[new]
    #[pyo3(signature = (path, topics=None))]
    fn new(py: Python<'_>, path: PathBuf, topics: Option<Vec<String>>) -> PyResult<TraceReader> {
        let keep = match topics {
            None => None,
            Some(names) => Some(
                names
                    .iter()
                    .map(|n| topic(n))
                    .collect::<PyResult<Vec<_>>>()?,
            ),
        };
        let opened = {
            let path = path.clone();
            py.detach(move || wsan_trace::TraceFile::open(&path))
        };
        let mut file =
            opened.map_err(|e| TraceError::new_err(wsan_cli::api::trace_error(&path, e)))?;
        let (tx, rx) = mpsc::sync_channel::<Item>(256);
        let stop = Arc::new(AtomicBool::new(false));
        let flag = stop.clone();
        std::thread::Builder::new()
            .name("wsan-trace".into())
            .spawn(move || {
                for m in file.messages() {
                    if flag.load(Ordering::Relaxed) {
                        return;
                    }
                    let item = match m {
                        Ok(m) if keep.as_ref().is_none_or(|k| k.contains(&m.topic)) => Ok((
                            m.topic.name().to_string(),
                            m.time_ns,
                            String::from_utf8_lossy(&m.data).into_owned(),
                        )),
                        Ok(_) => continue,
                        Err(e) => Err(wsan_cli::api::trace_error(&path, e)),
                    };
                    let last = item.is_err();
                    // The reader was dropped: nobody wants the rest.
                    if tx.send(item).is_err() || last {
                        return;
                    }
                }
            })
            .map_err(|e| PyValueError::new_err(format!("cannot start a thread: {e}")))?;
        Ok(TraceReader {
            rx: Mutex::new(Some(rx)),
            stop,
        })
    }

    fn __iter__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
        slf
    }

    /// The next `(topic, time_ns, json_text)`.
    fn __next__(&self, py: Python<'_>) -> PyResult<Option<(String, u64, String)>> {
        let mut guard = self
            .rx
            .lock()
            .map_err(|_| PyValueError::new_err("the trace reader failed"))?;
        loop {
            // Taken out while waiting (a receiver cannot be shared with the waiting thread);
            // put back unless the stream has ended.
            let Some(rx) = guard.take() else {
                return Ok(None);
            };
            let (got, rx) = py.detach(move || (rx.recv_timeout(POLL), rx));
            match got {
                Ok(Ok(m)) => {
                    *guard = Some(rx);
                    return Ok(Some(m));
                }
                Ok(Err(e)) => return Err(TraceError::new_err(e)),
                Err(RecvTimeoutError::Disconnected) => return Ok(None),
                Err(RecvTimeoutError::Timeout) => {
                    *guard = Some(rx);
                    py.check_signals()?;
                }
            }
        }
    }

    /// Stops reading (the thread ends at its next message).
    fn close(&self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Ok(mut g) = self.rx.lock() {
            *g = None;
        }
    }
}

impl Drop for TraceReader {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
    }
}

/// The topic named `name`, or a `TraceError` listing the topics there are.
fn topic(name: &str) -> PyResult<wsan_trace::Topic> {
    wsan_trace::Topic::from_name(name).ok_or_else(|| {
        TraceError::new_err(format!(
            "unknown topic '{}' (expected one of: {})",
            name.escape_debug(),
            wsan_trace::Topic::ALL
                .iter()
                .map(|t| t.name())
                .collect::<Vec<_>>()
                .join(", ")
        ))
    })
}

/// The JSON Schema of a topic's messages, as the trace's channel carries it.
#[pyfunction]
fn topic_schema(name: &str) -> PyResult<String> {
    Ok(String::from_utf8_lossy(&topic(name)?.schema()).into_owned())
}

mod host;
mod sim;

use sim::Sim;

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(topic_schema, m)?)?;
    m.add_function(wrap_pyfunction!(cli, m)?)?;
    m.add_function(wrap_pyfunction!(run_text, m)?)?;
    m.add_function(wrap_pyfunction!(toml_from_json, m)?)?;
    m.add_function(wrap_pyfunction!(coverage, m)?)?;
    m.add_function(wrap_pyfunction!(positions, m)?)?;
    m.add_class::<TraceReader>()?;
    m.add_class::<Sim>()?;
    m.add_class::<host::Host>()?;
    m.add("ScenarioError", m.py().get_type::<ScenarioError>())?;
    m.add("TraceError", m.py().get_type::<TraceError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
