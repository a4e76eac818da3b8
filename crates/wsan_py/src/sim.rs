//! `wsan.Sim`'s native half: a run held on a host thread (`host.rs`), each call a command
//! sent to it and its answer awaited with the interpreter released.

use std::path::PathBuf;
use std::sync::atomic::Ordering;
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, Sender};
use std::sync::{Arc, Mutex, OnceLock};

use pyo3::exceptions::{PyKeyboardInterrupt, PyValueError};
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use wsan_cli::held::{Answer, Decision, DecisionReason, Observation, PendingFire, Turn};

use crate::host::{spawn_host, Answered, Cmd, Host, HostMsg, Opening, Reply, Stop, NEXT_RUN};
use crate::{ScenarioError, POLL};

/// One run, held on a host thread (the run's tasks cannot leave the thread that made them);
/// each call sends the thread a command and waits for its answer with the interpreter
/// released.
#[pyclass(module = "wsan._native")]
pub(crate) struct Sim {
    tx: Mutex<Sender<HostMsg>>,
    /// The run's number on its host.
    id: u64,
    rx: Mutex<Option<Receiver<Answered>>>,
    stop: Arc<Stop>,
    /// The number of the last command sent, the clock and whether the run is over.
    state: Mutex<(u64, u64, bool)>,
    /// Its dispatcher is the caller, once the host has opened it (or why it could not).
    external: OnceLock<Result<bool, String>>,
    /// The host's word on the opening, until it is taken in ([`Sim::settle`]).
    opening: Mutex<Option<Receiver<Result<bool, String>>>>,
    /// A turn sent by `turn_send` that `turn_wait` has not collected.
    in_flight: Mutex<Option<(u64, Receiver<Answered>, usize)>>,
}

impl Sim {
    /// Sends `cmd` and waits for its answer, looking for Ctrl-C: on one `KeyboardInterrupt`
    /// is raised at once and the run stops at its next instant (the Sim stays usable; the
    /// next call waits for it).
    fn call(&self, py: Python<'_>, cmd: Cmd) -> PyResult<Reply> {
        self.settle(py)?;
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
                tx.send(HostMsg::Cmd {
                    id: self.id,
                    seq,
                    cmd,
                })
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
                self.stop.cut(seq);
                return (Err(interrupt), rx);
            }
        }
    }

    /// Waits for the host's word on the opening, once: whether the caller dispatches, or
    /// the scenario's error (every later call gives it again). Commands sent before it is
    /// taken in wait on the host behind the opening; a run that failed to open drops them.
    fn settle(&self, py: Python<'_>) -> PyResult<bool> {
        if let Some(done) = self.external.get() {
            return done.clone().map_err(ScenarioError::new_err);
        }
        let taken = self
            .opening
            .lock()
            .map_err(|_| PyValueError::new_err("the Sim failed"))?
            .take();
        let Some(mut ready) = taken else {
            return Err(PyValueError::new_err(
                "the Sim is busy with a call from another thread",
            ));
        };
        loop {
            let (got, back) = py.detach(move || (ready.recv_timeout(POLL), ready));
            ready = back;
            match got {
                Ok(word) => {
                    let done = self.external.get_or_init(|| word);
                    return done.clone().map_err(ScenarioError::new_err);
                }
                Err(RecvTimeoutError::Disconnected) => {
                    let e = "the Sim's thread ended at its start".to_string();
                    let done = self.external.get_or_init(|| Err(e));
                    return done.clone().map_err(PyValueError::new_err);
                }
                // Ctrl-C: the opening goes on; the next call waits for it again.
                Err(RecvTimeoutError::Timeout) => {
                    if let Err(interrupt) = py.check_signals() {
                        if let Ok(mut slot) = self.opening.lock() {
                            *slot = Some(ready);
                        }
                        return Err(interrupt);
                    }
                }
            }
        }
    }

    fn lock_state(&self) -> PyResult<std::sync::MutexGuard<'_, (u64, u64, bool)>> {
        self.state
            .lock()
            .map_err(|_| PyValueError::new_err("the Sim failed"))
    }
}

impl Drop for Sim {
    /// The run is dropped on its host's thread.
    fn drop(&mut self) {
        if let Ok(tx) = self.tx.lock() {
            let _ = tx.send(HostMsg::Close { id: self.id });
        }
    }
}

#[pymethods]
impl Sim {
    /// Opens a run of the scenario file `path`, or of scenario `text` (`name` in messages,
    /// its files read relative to `dir`). `frames` keeps what pictures need; `caller`
    /// says someone will answer an external dispatcher. `wait = false` returns once the
    /// host is asked, its word (a scenario's error among it) taken in by the first call
    /// that needs the run: commands sent meanwhile queue behind the opening.
    #[new]
    #[pyo3(signature = (path=None, text=None, name=String::new(), dir=PathBuf::new(), seed=None, frames=true, caller=true, host=None, wait=true))]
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
        host: Option<PyRef<'_, Host>>,
        wait: bool,
    ) -> PyResult<Sim> {
        let tx = match host {
            Some(h) => {
                h.tx.lock()
                    .map_err(|_| PyValueError::new_err("the Sim's host failed"))?
                    .clone()
            }
            None => spawn_host()?,
        };
        let (answers, rx) = mpsc::channel::<Answered>();
        let (ready_tx, ready) = mpsc::sync_channel::<Result<bool, String>>(1);
        let stop = Arc::new(Stop::default());
        let id = NEXT_RUN.fetch_add(1, Ordering::Relaxed);
        let how = Box::new(Opening {
            scenario: crate::Scenario {
                path,
                text,
                name,
                dir,
            },
            seed,
            frames,
            caller,
        });
        let ended = || PyValueError::new_err("the Sim's thread has ended");
        tx.send(HostMsg::Open {
            id,
            how,
            ready: ready_tx,
            answers,
            stop: stop.clone(),
        })
        .map_err(|_| ended())?;
        let sim = Sim {
            tx: Mutex::new(tx),
            id,
            rx: Mutex::new(Some(rx)),
            stop,
            external: OnceLock::new(),
            opening: Mutex::new(Some(ready)),
            state: Mutex::new((0, 0, false)),
            in_flight: Mutex::new(None),
        };
        if wait {
            if let Err(e) = sim.settle(py) {
                // Ctrl-C or a failed opening: the host drops the run once it is made.
                drop(sim);
                return Err(e);
            }
        }
        Ok(sim)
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
    fn external(&self, py: Python<'_>) -> PyResult<bool> {
        self.settle(py)
    }

    /// Whether the run is over.
    #[getter]
    fn done(&self) -> PyResult<bool> {
        Ok(self.lock_state()?.2)
    }

    /// `(rows, cols, cells, sensors_alive, actors, fires, sensors, coverage)`: the two
    /// grids as bytes (row-major), actors as (row, col, doing, water, broken), fires as
    /// (row, col, heard_at_ns), each sensor's life as bytes in sensor order, and the share
    /// covered (`None` for a scenario that names no deployment).
    fn observe<'py>(&self, py: Python<'py>) -> PyResult<PyObservation<'py>> {
        match self.call(py, Cmd::Observe)? {
            Reply::Observation(o) => Ok(py_observation(py, o)),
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
    /// actor's way to the first `cost_fires` pending fires; the environment's arrays show
    /// the first `shown` (default `cost_fires`, at most 4096).
    #[pyo3(signature = (orders=None, cost_fires=usize::MAX, shown=None))]
    fn turn<'py>(
        &self,
        py: Python<'py>,
        orders: Option<PyOrders>,
        cost_fires: usize,
        shown: Option<usize>,
    ) -> PyResult<PyTurn<'py>> {
        let a = orders.map(answers).transpose()?;
        match self.call(py, Cmd::Turn(a, cost_fires))? {
            Reply::Turn(t) => py_turn(py, *t, shown_of(cost_fires, shown)),
            _ => Err(unexpected()),
        }
    }

    /// [`turn`] in two halves, so that many Sims can run their turns at once while the
    /// caller goes on: sends the turn and returns at once. Until `turn_wait` collects it,
    /// other calls are told the Sim is busy.
    #[pyo3(signature = (orders=None, cost_fires=usize::MAX, shown=None))]
    fn turn_send(
        &self,
        orders: Option<PyOrders>,
        cost_fires: usize,
        shown: Option<usize>,
    ) -> PyResult<()> {
        let mut slot = self
            .in_flight
            .lock()
            .map_err(|_| PyValueError::new_err("the Sim failed"))?;
        if slot.is_some() {
            return Err(PyValueError::new_err(
                "a turn is already on its way: collect it with turn_wait() first",
            ));
        }
        let a = orders.map(answers).transpose()?;
        let (seq, rx) = self.send(Cmd::Turn(a, cost_fires))?;
        *slot = Some((seq, rx, shown_of(cost_fires, shown)));
        Ok(())
    }

    /// Waits for the turn `turn_send` sent and gives it as `turn` does.
    fn turn_wait<'py>(&self, py: Python<'py>) -> PyResult<PyTurn<'py>> {
        let sent = self
            .in_flight
            .lock()
            .map_err(|_| PyValueError::new_err("the Sim failed"))?
            .take();
        let Some((seq, rx, shown)) = sent else {
            return Err(PyValueError::new_err(
                "no turn was sent (call turn_send first)",
            ));
        };
        if let Err(e) = self.settle(py) {
            // The turn stays on its way (after a Ctrl-C) or is gone with the run.
            if let Ok(mut slot) = self.in_flight.lock() {
                *slot = Some((seq, rx, shown));
            }
            return Err(e);
        }
        match self.finish(py, seq, rx)? {
            Reply::Turn(t) => py_turn(py, *t, shown),
            _ => Err(unexpected()),
        }
    }

    /// `cost` to each of `cells` ((row, col) pairs), weighed together.
    fn costs(
        &self,
        py: Python<'_>,
        actor: u32,
        cells: Vec<(u32, u32)>,
    ) -> PyResult<Vec<Option<u64>>> {
        match self.call(py, Cmd::Costs(actor, cells))? {
            Reply::Costs(c) => Ok(c),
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

/// A turn as Python takes it: `(invalid, rows, cols, cells, decision, costs, ignited,
/// burning, burning_cell_s, env)`: the cells as bytes (row-major), the decision as
/// `pending_decision()`'s JSON reads in Python (cells as `(row, col)` tuples) or None.
type PyTurn<'py> = (
    u32,
    u32,
    u32,
    Bound<'py, pyo3::types::PyBytes>,
    Option<Bound<'py, PyDict>>,
    Bound<'py, pyo3::types::PyBytes>,
    u64,
    u64,
    f64,
    EnvArrays<'py>,
);

/// An observation as Python takes it: `(rows, cols, cells, sensors_alive, actors, fires,
/// sensors, coverage)`, the two grids and each sensor's life as bytes (row-major, and in
/// sensor order).
type PyObservation<'py> = (
    u32,
    u32,
    Bound<'py, pyo3::types::PyBytes>,
    Bound<'py, pyo3::types::PyBytes>,
    Vec<[i64; 5]>,
    Vec<[i64; 3]>,
    Bound<'py, pyo3::types::PyBytes>,
    Option<f64>,
);

fn py_observation<'py>(py: Python<'py>, o: Observation) -> PyObservation<'py> {
    let bytes = |v: &[bool]| {
        let v: Vec<u8> = v.iter().map(|&b| u8::from(b)).collect();
        pyo3::types::PyBytes::new(py, &v)
    };
    let Observation {
        scene,
        sensors_alive,
        sensors,
        coverage,
        fires,
    } = o;
    (
        scene.rows,
        scene.cols,
        pyo3::types::PyBytes::new(py, &scene.cells),
        bytes(&sensors_alive),
        scene.actors,
        fires,
        bytes(&sensors),
        coverage,
    )
}

fn py_turn<'py>(py: Python<'py>, t: Turn, shown: usize) -> PyResult<PyTurn<'py>> {
    let env = env_arrays(py, &t, shown);
    let decision = t
        .decision
        .as_ref()
        .map(|d| py_decision(py, d))
        .transpose()?;
    Ok((
        t.invalid,
        t.scene.rows,
        t.scene.cols,
        pyo3::types::PyBytes::new(py, &t.scene.cells),
        decision,
        cost_bytes(py, &t.costs),
        t.fire.ignited,
        t.fire.burning,
        t.fire.burning_cell_s(),
        env,
    ))
}

fn py_cell<'py>(py: Python<'py>, row: u32, col: u32) -> PyResult<Bound<'py, PyTuple>> {
    PyTuple::new(py, [row, col])
}

/// A decision as Python objects, the same as `pending_decision()`'s JSON read with its
/// cells made tuples (keys in the same order), built here rather than written and parsed.
fn py_decision<'py>(py: Python<'py>, d: &Decision) -> PyResult<Bound<'py, PyDict>> {
    let kind = intern!(py, "kind");
    let cell = intern!(py, "cell");
    let actor = intern!(py, "actor");
    let reasons = PyList::empty(py);
    for r in &d.reasons {
        let x = PyDict::new(py);
        match *r {
            DecisionReason::Alarm { cell: c } => {
                x.set_item(cell, py_cell(py, c.row, c.col)?)?;
                x.set_item(kind, intern!(py, "alarm"))?;
            }
            DecisionReason::Free { actor: a } => {
                x.set_item(actor, a)?;
                x.set_item(kind, intern!(py, "free"))?;
            }
            DecisionReason::HandedBack { actor: a, cell: c } => {
                x.set_item(actor, a)?;
                x.set_item(cell, py_cell(py, c.row, c.col)?)?;
                x.set_item(kind, intern!(py, "handed-back"))?;
            }
        }
        reasons.append(x)?;
    }
    let actors = PyList::empty(py);
    for a in &d.actors {
        let x = PyDict::new(py);
        x.set_item(intern!(py, "available"), a.available)?;
        x.set_item(intern!(py, "busy"), a.busy)?;
        x.set_item(cell, py_cell(py, a.cell.row, a.cell.col)?)?;
        x.set_item(intern!(py, "index"), a.index)?;
        x.set_item(intern!(py, "out"), a.out)?;
        x.set_item(
            intern!(py, "task"),
            a.task.map(|c| py_cell(py, c.row, c.col)).transpose()?,
        )?;
        actors.append(x)?;
    }
    let fires = PyList::empty(py);
    for f in &d.fires {
        let x = PyDict::new(py);
        x.set_item(cell, py_cell(py, f.cell.row, f.cell.col)?)?;
        x.set_item(intern!(py, "heard_at_ns"), f.heard_at_ns)?;
        fires.append(x)?;
    }
    let out = PyDict::new(py);
    out.set_item(intern!(py, "actors"), actors)?;
    out.set_item(intern!(py, "at_ns"), d.at_ns)?;
    out.set_item(intern!(py, "fires"), fires)?;
    out.set_item(intern!(py, "reasons"), reasons)?;
    Ok(out)
}

/// How many fires a turn's environment arrays show: `shown`, else `cost_fires`, up to the
/// environment's largest `max_fires`.
fn shown_of(cost_fires: usize, shown: Option<usize>) -> usize {
    shown.unwrap_or(cost_fires).min(4096)
}

/// A turn as the learning environment shows it (`wsan.env`), built here rather than from
/// small arrays in Python: the actors (float32, actors × 6: row, col, doing, water or −1,
/// broken down, idle), the first `shown` fires of the decision (float32, `shown` × 3: row,
/// col, seconds since heard; zero rows beyond), their mask (int8) and each actor's costs to
/// them (float64, actors × `shown`, cells, inf for none or beyond), and every fire of the
/// decision (int64, fires × 3: row, col, when heard in ns), all as bytes.
type EnvArrays<'py> = (
    Bound<'py, pyo3::types::PyBytes>,
    Bound<'py, pyo3::types::PyBytes>,
    Bound<'py, pyo3::types::PyBytes>,
    Bound<'py, pyo3::types::PyBytes>,
    Bound<'py, pyo3::types::PyBytes>,
);

fn env_arrays<'py>(py: Python<'py>, t: &Turn, shown: usize) -> EnvArrays<'py> {
    let bytes = |b: &[u8]| pyo3::types::PyBytes::new(py, b);
    let mut actors = Vec::with_capacity(t.scene.actors.len() * 24);
    for a in &t.scene.actors {
        let idle = f32::from(u8::from(a[2] == 0));
        for x in [
            a[0] as f32,
            a[1] as f32,
            a[2] as f32,
            a[3] as f32,
            a[4] as f32,
            idle,
        ] {
            actors.extend_from_slice(&x.to_le_bytes());
        }
    }
    let pending: &[PendingFire] = t.decision.as_ref().map_or(&[], |d| &d.fires);
    let k = shown.min(pending.len());
    let mut fires = vec![0u8; shown * 12];
    let mut mask = vec![0u8; shown];
    for (i, f) in pending.iter().take(k).enumerate() {
        let since = t.now_ns.saturating_sub(f.heard_at_ns) as f64 * 1e-9;
        let (r, c) = (f.cell.row, f.cell.col);
        for (j, x) in [r as f32, c as f32, since as f32].into_iter().enumerate() {
            fires[i * 12 + j * 4..i * 12 + j * 4 + 4].copy_from_slice(&x.to_le_bytes());
        }
        mask[i] = 1;
    }
    let n = t.scene.actors.len();
    let weighed = t.costs.len().checked_div(n).unwrap_or(0);
    let mut costs = Vec::with_capacity(n * shown * 8);
    for j in 0..n {
        for i in 0..shown {
            let c = if i < weighed {
                t.costs[j * weighed + i]
            } else {
                None
            };
            let x = c.map_or(f64::INFINITY, |c| c as f64 / 1e9);
            costs.extend_from_slice(&x.to_le_bytes());
        }
    }
    let mut all = Vec::with_capacity(pending.len() * 24);
    for f in pending {
        for x in [
            i64::from(f.cell.row),
            i64::from(f.cell.col),
            i64::try_from(f.heard_at_ns).unwrap_or(i64::MAX),
        ] {
            all.extend_from_slice(&x.to_le_bytes());
        }
    }
    (
        bytes(&actors),
        bytes(&fires),
        bytes(&mask),
        bytes(&costs),
        bytes(&all),
    )
}

/// Plan costs in cells (fixed point, 10⁹ a cell), as little-endian f64 bytes, infinity
/// where there is no way.
fn cost_bytes<'py>(py: Python<'py>, costs: &[Option<u64>]) -> Bound<'py, pyo3::types::PyBytes> {
    let mut out = Vec::with_capacity(costs.len() * 8);
    for c in costs {
        let x = c.map_or(f64::INFINITY, |c| c as f64 / 1e9);
        out.extend_from_slice(&x.to_le_bytes());
    }
    pyo3::types::PyBytes::new(py, &out)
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

fn unexpected() -> PyErr {
    PyValueError::new_err("the Sim's thread gave an answer to another question")
}
