//! Host threads: the threads runs are held on. A run's tasks cannot leave the thread that
//! made them, so a run is made, carried on and dropped on one host thread, which answers its
//! commands; a Sim opened alone has a host of its own, Sims opened on one [`Host`] share its
//! thread and take their commands in turn (a vector env's Sims, as many hosts as cores, so
//! that a step wakes a thread a core rather than one a Sim).

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{self, Receiver, Sender, SyncSender};
use std::sync::{Arc, Mutex};

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use wsan_cli::held::{Answer, Held, Observation, Turn};

/// What a held run is asked to do.
pub(crate) enum Cmd {
    Step,
    RunUntil(u64),
    RunToEnd,
    Observe,
    Pending,
    Decide(Vec<Answer>),
    Cost(u32, u32, u32),
    Costs(u32, Vec<(u32, u32)>),
    Summary,
    Frame(Option<u32>),
    Turn(Option<Vec<Answer>>, usize),
}

/// Its answer; every answer says where the run stands after it.
pub(crate) enum Reply {
    Bool(bool),
    Unit,
    Observation(Observation),
    Text(String),
    Cost(Option<u64>),
    Costs(Vec<Option<u64>>),
    Frame(u32, u32, Vec<u8>),
    Turn(Box<Turn>),
    /// Ctrl-C came while it ran: it stopped between two instants.
    Interrupted,
}

/// A reply, the command it answers, and the clock and whether the run is over after it.
pub(crate) type Answered = (u64, Result<Reply, String>, u64, bool);

/// How a run is opened: its scenario and the Sim's options.
pub(crate) struct Opening {
    pub scenario: crate::Scenario,
    pub seed: Option<u64>,
    pub frames: bool,
    pub caller: bool,
}

impl Opening {
    fn open(&self) -> Result<Held, String> {
        Held::open(self.scenario.source()?, self.seed, self.frames, self.caller)
    }
}

/// What a host thread is asked to do, for the run numbered `id`.
pub(crate) enum HostMsg {
    /// Open a run; say on `ready` whether its dispatcher is the caller, then answer its
    /// commands on `answers`.
    Open {
        id: u64,
        how: Box<Opening>,
        ready: SyncSender<Result<bool, String>>,
        answers: Sender<Answered>,
        stop: Arc<Stop>,
    },
    Cmd {
        id: u64,
        seq: u64,
        cmd: Cmd,
    },
    /// Drop the run (its Sim is gone).
    Close {
        id: u64,
    },
}

/// How Ctrl-C stops a run's command: `flag` stops the one under way at its next instant;
/// `cut` is the number of the last command cut short, so that one still waiting its turn on
/// a shared host is not begun (clearing the flag) once nobody waits for it.
#[derive(Default)]
pub(crate) struct Stop {
    flag: AtomicBool,
    cut: AtomicU64,
}

impl Stop {
    /// Ctrl-C came while the caller waited for command `seq`.
    pub fn cut(&self, seq: u64) {
        self.cut.store(seq, Ordering::SeqCst);
        self.flag.store(true, Ordering::SeqCst);
    }

    /// Command `seq` begins: false if it was cut short before its turn.
    fn begin(&self, seq: u64) -> bool {
        self.flag.store(false, Ordering::SeqCst);
        self.cut.load(Ordering::SeqCst) < seq
    }
}

/// Every run's number, unique in the process (a host tells its runs apart by it).
pub(crate) static NEXT_RUN: AtomicU64 = AtomicU64::new(0);

/// A host thread's loop: its runs, each made, carried on and dropped on this thread (a
/// run's tasks cannot leave the thread that made them). Ends when nobody can send to it.
fn host(msgs: Receiver<HostMsg>) {
    let mut runs: BTreeMap<u64, (Held, Sender<Answered>, Arc<Stop>)> = BTreeMap::new();
    while let Ok(msg) = msgs.recv() {
        match msg {
            HostMsg::Open {
                id,
                how,
                ready,
                answers,
                stop,
            } => match how.open() {
                Ok(h) => {
                    if ready.send(Ok(h.external())).is_ok() {
                        runs.insert(id, (h, answers, stop));
                    }
                }
                Err(e) => {
                    let _ = ready.send(Err(e));
                }
            },
            HostMsg::Cmd { id, seq, cmd } => {
                let Some((held, answers, stop)) = runs.get_mut(&id) else {
                    continue;
                };
                let result = if stop.begin(seq) {
                    carry_out(held, cmd, &stop.flag)
                } else {
                    Ok(Reply::Interrupted)
                };
                if answers
                    .send((seq, result, held.now_ns(), held.done()))
                    .is_err()
                {
                    runs.remove(&id);
                }
            }
            HostMsg::Close { id } => {
                runs.remove(&id);
            }
        }
    }
}

/// Starts a host thread; its sender.
pub(crate) fn spawn_host() -> PyResult<Sender<HostMsg>> {
    let (tx, msgs) = mpsc::channel::<HostMsg>();
    std::thread::Builder::new()
        .name("wsan-sim".into())
        .spawn(move || host(msgs))
        .map_err(|e| PyValueError::new_err(format!("cannot start a thread: {e}")))?;
    Ok(tx)
}

/// A thread that holds runs: Sims opened on it share it, taking their commands in turn. It
/// ends once it and its Sims are gone.
#[pyclass(module = "wsan._native")]
pub(crate) struct Host {
    pub(crate) tx: Mutex<Sender<HostMsg>>,
}

#[pymethods]
impl Host {
    #[new]
    fn new() -> PyResult<Host> {
        Ok(Host {
            tx: Mutex::new(spawn_host()?),
        })
    }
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
        Cmd::Costs(a, cells) => Reply::Costs(held.costs(a, &cells)?),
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
