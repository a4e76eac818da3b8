//! `wsan._native`: the Rust half of the Python package. The Python half (`python/wsan/`)
//! builds the calls; this half runs them on a thread of their own, the interpreter released,
//! answering Ctrl-C while they run:
//!
//! - [`cli`] runs a `wsan` command line in-process (output and errors captured), so
//!   `wsan.run`, `wsan.batch` and `wsan.plan` print exactly what the command line prints;
//! - [`run_text`] runs scenario text as `wsan run --json` runs a file;
//! - [`TraceReader`] streams a trace's messages, chunk by chunk, in bounded memory;
//! - [`Sim`] holds one run on a thread of its own, stepped, looked at and answered between
//!   steps.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use pyo3::exceptions::{PyKeyboardInterrupt, PyValueError};
use pyo3::prelude::*;
use wsan_cli::held::{Answer, Held, Observation, Turn};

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

/// What a held run's thread is asked to do.
enum Cmd {
    Step,
    RunUntil(u64),
    RunToEnd,
    Observe,
    Pending,
    Decide(Vec<Answer>),
    Cost(u32, u32, u32),
    Summary,
    Frame(Option<u32>),
    Turn(Option<Vec<Answer>>, usize),
}

/// Its answer; every answer says where the run stands after it.
enum Reply {
    Bool(bool),
    Unit,
    Observation(Observation),
    Text(String),
    Cost(Option<u64>),
    Frame(u32, u32, Vec<u8>),
    Turn(Box<Turn>),
    /// Ctrl-C came while it ran: it stopped between two instants.
    Interrupted,
}

/// A reply, the command it answers, and the clock and whether the run is over after it.
type Answered = (u64, Result<Reply, String>, u64, bool);

/// One run, held on a thread of its own (the run's tasks cannot leave the thread that made
/// them); each call sends the thread a command and waits for its answer with the
/// interpreter released.
#[pyclass(module = "wsan._native")]
struct Sim {
    tx: Mutex<mpsc::Sender<(u64, Cmd)>>,
    rx: Mutex<Option<Receiver<Answered>>>,
    stop: Arc<AtomicBool>,
    /// The number of the last command sent, the clock and whether the run is over.
    state: Mutex<(u64, u64, bool)>,
    /// Its dispatcher is the caller.
    external: bool,
}

fn carry_out(held: &mut Held, cmd: Cmd, stop: &AtomicBool) -> Result<Reply, String> {
    Ok(match cmd {
        Cmd::Step => Reply::Bool(held.step()?),
        Cmd::RunUntil(t) => match held.run_until(t, stop)? {
            Some(on) => Reply::Bool(on),
            None => Reply::Interrupted,
        },
        Cmd::RunToEnd => match held.run_to_end(stop)? {
            true => Reply::Unit,
            false => Reply::Interrupted,
        },
        Cmd::Observe => Reply::Observation(held.observe()),
        Cmd::Pending => Reply::Text(held.pending_decision_json()),
        Cmd::Decide(a) => {
            held.decide(&a)?;
            Reply::Unit
        }
        Cmd::Cost(a, r, c) => Reply::Cost(held.cost(a, r, c)?),
        Cmd::Summary => Reply::Text(held.summary_json()?),
        Cmd::Turn(answers, fires) => match held.turn(answers.as_deref(), fires, stop)? {
            Some(t) => Reply::Turn(Box::new(t)),
            None => Reply::Interrupted,
        },
        Cmd::Frame(size) => {
            let (w, h, px) = held.frame(size)?;
            Reply::Frame(w, h, px)
        }
    })
}

impl Sim {
    /// Sends `cmd` and waits for its answer, looking for Ctrl-C: on one `KeyboardInterrupt`
    /// is raised at once and the run stops at its next instant (the Sim stays usable; the
    /// next call waits for it).
    fn call(&self, py: Python<'_>, cmd: Cmd) -> PyResult<Reply> {
        let (seq, rx) = self.send(cmd)?;
        self.finish(py, seq, rx)
    }

    /// Sends `cmd` to the run's thread: its number, and the receiver of the answers, taken
    /// out while waiting (a receiver cannot be shared with the waiting thread; a second
    /// Python thread calling meanwhile is told the Sim is busy).
    fn send(&self, cmd: Cmd) -> PyResult<(u64, Receiver<Answered>)> {
        let taken = self
            .rx
            .lock()
            .map_err(|_| PyValueError::new_err("the Sim failed"))?
            .take();
        let Some(rx) = taken else {
            return Err(PyValueError::new_err(
                "the Sim is busy with a call from another thread",
            ));
        };
        let seq = {
            let mut st = self.lock_state()?;
            st.0 += 1;
            st.0
        };
        let sent = self
            .tx
            .lock()
            .map_err(|_| PyValueError::new_err("the Sim failed"))
            .and_then(|tx| {
                tx.send((seq, cmd))
                    .map_err(|_| PyValueError::new_err("the Sim's thread has ended"))
            });
        if let Err(e) = sent {
            self.put_back(rx);
            return Err(e);
        }
        Ok((seq, rx))
    }

    /// Waits for the answer to `seq` and puts the receiver back.
    fn finish(&self, py: Python<'_>, seq: u64, rx: Receiver<Answered>) -> PyResult<Reply> {
        let (answer, rx) = self.wait(py, seq, rx);
        self.put_back(rx);
        answer
    }

    fn put_back(&self, rx: Receiver<Answered>) {
        if let Ok(mut slot) = self.rx.lock() {
            *slot = Some(rx);
        }
    }

    /// Waits for the answer to command `seq` (answers to calls Ctrl-C cut short are
    /// dropped).
    fn wait(
        &self,
        py: Python<'_>,
        seq: u64,
        mut rx: Receiver<Answered>,
    ) -> (PyResult<Reply>, Receiver<Answered>) {
        loop {
            let (got, back) = py.detach(move || (rx.recv_timeout(POLL), rx));
            rx = back;
            match got {
                Ok((n, result, now, done)) if n == seq => {
                    if let Ok(mut st) = self.state.lock() {
                        st.1 = now;
                        st.2 = done;
                    }
                    let reply = match result {
                        Ok(Reply::Interrupted) => Err(PyKeyboardInterrupt::new_err("interrupted")),
                        Ok(r) => Ok(r),
                        Err(e) => Err(ScenarioError::new_err(e)),
                    };
                    return (reply, rx);
                }
                // The answer to a call that Ctrl-C cut short: nobody waits for it.
                Ok(_) => {}
                Err(RecvTimeoutError::Disconnected) => {
                    let e = PyValueError::new_err("the Sim's thread has ended");
                    return (Err(e), rx);
                }
                Err(RecvTimeoutError::Timeout) => {}
            }
            if let Err(interrupt) = py.check_signals() {
                // The run stops at its next instant; its answer, when it comes, is dropped.
                self.stop.store(true, Ordering::Relaxed);
                return (Err(interrupt), rx);
            }
        }
    }

    fn lock_state(&self) -> PyResult<std::sync::MutexGuard<'_, (u64, u64, bool)>> {
        self.state
            .lock()
            .map_err(|_| PyValueError::new_err("the Sim failed"))
    }
}

#[pymethods]
impl Sim {
    /// Opens a run of the scenario file `path`, or of scenario `text` (`name` in messages,
    /// its files read relative to `dir`). `frames` keeps what pictures need; `caller`
    /// says someone will answer an external dispatcher.
    #[new]
    #[pyo3(signature = (path=None, text=None, name=String::new(), dir=PathBuf::new(), seed=None, frames=true, caller=true))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        path: Option<PathBuf>,
        text: Option<String>,
        name: String,
        dir: PathBuf,
        seed: Option<u64>,
        frames: bool,
        caller: bool,
    ) -> PyResult<Sim> {
        let (tx, cmds) = mpsc::channel::<(u64, Cmd)>();
        let (answers, rx) = mpsc::channel::<Answered>();
        let (ready_tx, ready) = mpsc::sync_channel::<Result<bool, String>>(1);
        let stop = Arc::new(AtomicBool::new(false));
        let flag = stop.clone();
        std::thread::Builder::new()
            .name("wsan-sim".into())
            .spawn(move || {
                let opened = match (&path, &text) {
                    (Some(p), _) => Held::open_file(p, seed, frames, caller),
                    (None, Some(t)) => Held::open_text(t, &name, &dir, seed, frames, caller),
                    (None, None) => Err("a Sim needs a scenario".to_string()),
                };
                let mut held = match opened {
                    Ok(h) => {
                        let _ = ready_tx.send(Ok(h.external()));
                        h
                    }
                    Err(e) => {
                        let _ = ready_tx.send(Err(e));
                        return;
                    }
                };
                // Ends when the Sim is dropped; the run is dropped here, on its thread.
                while let Ok((seq, cmd)) = cmds.recv() {
                    flag.store(false, Ordering::Relaxed);
                    let result = carry_out(&mut held, cmd, &flag);
                    if answers
                        .send((seq, result, held.now_ns(), held.done()))
                        .is_err()
                    {
                        return;
                    }
                }
            })
            .map_err(|e| PyValueError::new_err(format!("cannot start a thread: {e}")))?;
        let mut ready = ready;
        let external = loop {
            let (got, back) = py.detach(move || (ready.recv_timeout(POLL), ready));
            ready = back;
            match got {
                Ok(Ok(external)) => break external,
                Ok(Err(e)) => return Err(ScenarioError::new_err(e)),
                Err(RecvTimeoutError::Disconnected) => {
                    return Err(PyValueError::new_err("the Sim's thread ended at its start"))
                }
                // Ctrl-C: the thread drops the run once it is made, nobody waiting for it.
                Err(RecvTimeoutError::Timeout) => py.check_signals()?,
            }
        };
        Ok(Sim {
            tx: Mutex::new(tx),
            rx: Mutex::new(Some(rx)),
            stop,
            external,
            state: Mutex::new((0, 0, false)),
        })
    }

    /// Carries out the next instant; false once the run is over.
    fn step(&self, py: Python<'_>) -> PyResult<bool> {
        match self.call(py, Cmd::Step)? {
            Reply::Bool(b) => Ok(b),
            _ => Err(unexpected()),
        }
    }

    /// Carries out every instant up to `t_ns`; false once the run is over.
    fn run_until(&self, py: Python<'_>, t_ns: u64) -> PyResult<bool> {
        match self.call(py, Cmd::RunUntil(t_ns))? {
            Reply::Bool(b) => Ok(b),
            _ => Err(unexpected()),
        }
    }

    /// Runs to the end.
    fn run_to_end(&self, py: Python<'_>) -> PyResult<()> {
        self.call(py, Cmd::RunToEnd).map(|_| ())
    }

    /// The virtual time, ns.
    #[getter]
    fn now_ns(&self) -> PyResult<u64> {
        Ok(self.lock_state()?.1)
    }

    /// Whether its dispatcher is the caller (`[dispatch] policy = "external"`).
    #[getter]
    fn external(&self) -> bool {
        self.external
    }

    /// Whether the run is over.
    #[getter]
    fn done(&self) -> PyResult<bool> {
        Ok(self.lock_state()?.2)
    }

    /// `(rows, cols, cells, sensors_alive, actors, fires)`: the two grids as bytes
    /// (row-major), actors as (row, col, doing, water, broken) and fires as
    /// (row, col, heard_at_ns).
    #[allow(clippy::type_complexity)]
    fn observe<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(
        u32,
        u32,
        Bound<'py, pyo3::types::PyBytes>,
        Bound<'py, pyo3::types::PyBytes>,
        Vec<[i64; 5]>,
        Vec<[i64; 3]>,
    )> {
        match self.call(py, Cmd::Observe)? {
            Reply::Observation(o) => {
                let alive: Vec<u8> = o.sensors_alive.iter().map(|&b| u8::from(b)).collect();
                Ok((
                    o.rows,
                    o.cols,
                    pyo3::types::PyBytes::new(py, &o.cells),
                    pyo3::types::PyBytes::new(py, &alive),
                    o.actors,
                    o.fires,
                ))
            }
            _ => Err(unexpected()),
        }
    }

    /// The pending decision as JSON text (`null`: none).
    fn pending_decision(&self, py: Python<'_>) -> PyResult<String> {
        match self.call(py, Cmd::Pending)? {
            Reply::Text(t) => Ok(t),
            _ => Err(unexpected()),
        }
    }

    /// Answers the pending decision: `(actor, kind, row, col)` per order, `kind` one of
    /// `fire`, `carry-on`, `home`.
    fn decide(&self, py: Python<'_>, orders: PyOrders) -> PyResult<()> {
        let a = answers(orders)?;
        self.call(py, Cmd::Decide(a)).map(|_| ())
    }

    /// One turn: answers the pending decision with `orders` (if given), dropping what
    /// cannot be carried out, then runs on to the next decision or the end, weighing each
    /// actor's way to the first `cost_fires` pending fires.
    #[pyo3(signature = (orders=None, cost_fires=usize::MAX))]
    fn turn<'py>(
        &self,
        py: Python<'py>,
        orders: Option<PyOrders>,
        cost_fires: usize,
    ) -> PyResult<PyTurn<'py>> {
        let a = orders.map(answers).transpose()?;
        match self.call(py, Cmd::Turn(a, cost_fires))? {
            Reply::Turn(t) => Ok(py_turn(py, *t)),
            _ => Err(unexpected()),
        }
    }

    /// The cost of `actor`'s plan from where it stands to (row, col); `None`: no way.
    fn cost(&self, py: Python<'_>, actor: u32, row: u32, col: u32) -> PyResult<Option<u64>> {
        match self.call(py, Cmd::Cost(actor, row, col))? {
            Reply::Cost(c) => Ok(c),
            _ => Err(unexpected()),
        }
    }

    /// The summary as JSON text, once the run is over.
    fn summary(&self, py: Python<'_>) -> PyResult<String> {
        match self.call(py, Cmd::Summary)? {
            Reply::Text(t) => Ok(t),
            _ => Err(unexpected()),
        }
    }

    /// The picture at this instant: `(width, height, rgb bytes)`.
    #[pyo3(signature = (size=None))]
    fn frame<'py>(
        &self,
        py: Python<'py>,
        size: Option<u32>,
    ) -> PyResult<(u32, u32, Bound<'py, pyo3::types::PyBytes>)> {
        match self.call(py, Cmd::Frame(size))? {
            Reply::Frame(w, h, px) => Ok((w, h, pyo3::types::PyBytes::new(py, &px))),
            _ => Err(unexpected()),
        }
    }
}

/// A turn as Python takes it: `(invalid, rows, cols, cells, sensors_alive, actors, fires,
/// decision_json, costs, ignited, burning, burning_cell_s)`.
type PyTurn<'py> = (
    u32,
    u32,
    u32,
    Bound<'py, pyo3::types::PyBytes>,
    Bound<'py, pyo3::types::PyBytes>,
    Vec<[i64; 5]>,
    Vec<[i64; 3]>,
    Option<String>,
    Vec<Option<u64>>,
    u64,
    u64,
    f64,
);

fn py_turn<'py>(py: Python<'py>, t: Turn) -> PyTurn<'py> {
    let o = t.observation;
    let alive: Vec<u8> = o.sensors_alive.iter().map(|&b| u8::from(b)).collect();
    (
        t.invalid,
        o.rows,
        o.cols,
        pyo3::types::PyBytes::new(py, &o.cells),
        pyo3::types::PyBytes::new(py, &alive),
        o.actors,
        o.fires,
        t.decision,
        t.costs,
        t.fire.ignited,
        t.fire.burning,
        t.fire.burning_cell_s(),
    )
}

/// Orders as Python gives them: `(actor, kind, row, col)`, `kind` one of `fire`,
/// `carry-on`, `home`.
type PyOrders = Vec<(u32, String, u32, u32)>;

/// Parses orders.
fn answers(orders: PyOrders) -> PyResult<Vec<Answer>> {
    orders
        .into_iter()
        .map(|(a, kind, r, c)| match kind.as_str() {
            "fire" => Ok(Answer::Fire(a, r, c)),
            "carry-on" => Ok(Answer::CarryOn(a)),
            "home" => Ok(Answer::GoHome(a)),
            other => Err(PyValueError::new_err(format!(
                "unknown order '{}' (expected fire, carry-on or home)",
                other.escape_debug()
            ))),
        })
        .collect()
}

/// One turn of every Sim in `sims` at once, each on its own thread: `orders[i]` answers
/// Sim `i`'s pending decision (`None`: none to answer), then each runs on to its next
/// decision or its end, weighing the first `cost_fires` pending fires. The turns, in order.
#[pyfunction]
fn turn_many<'py>(
    py: Python<'py>,
    sims: Vec<PyRef<'py, Sim>>,
    orders: Vec<Option<PyOrders>>,
    cost_fires: usize,
) -> PyResult<Vec<PyTurn<'py>>> {
    if sims.len() != orders.len() {
        return Err(PyValueError::new_err(format!(
            "{} Sims but {} answers",
            sims.len(),
            orders.len()
        )));
    }
    let mut sent = Vec::with_capacity(sims.len());
    for (sim, o) in sims.iter().zip(orders) {
        let a = o.map(answers).transpose()?;
        sent.push(sim.send(Cmd::Turn(a, cost_fires))?);
    }
    let mut out = Vec::with_capacity(sims.len());
    for (sim, (seq, rx)) in sims.iter().zip(sent) {
        match sim.finish(py, seq, rx)? {
            Reply::Turn(t) => out.push(py_turn(py, *t)),
            _ => return Err(unexpected()),
        }
    }
    Ok(out)
}

fn unexpected() -> PyErr {
    PyValueError::new_err("the Sim's thread gave an answer to another question")
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(topic_schema, m)?)?;
    m.add_function(wrap_pyfunction!(cli, m)?)?;
    m.add_function(wrap_pyfunction!(run_text, m)?)?;
    m.add_function(wrap_pyfunction!(toml_from_json, m)?)?;
    m.add_class::<TraceReader>()?;
    m.add_class::<Sim>()?;
    m.add_function(wrap_pyfunction!(turn_many, m)?)?;
    m.add("ScenarioError", m.py().get_type::<ScenarioError>())?;
    m.add("TraceError", m.py().get_type::<TraceError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
