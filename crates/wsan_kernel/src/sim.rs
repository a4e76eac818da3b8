//! [`Sim`]: one run as a value. It owns the run's scenario, clock, queue, node state, task
//! pool and observer; the thread's runtime is borrowed only while a step runs, so several
//! `Sim`s can live on one thread and be stepped in turn. [`run`] is [`Sim::new`] then
//! [`Sim::run_to_end`].

use std::borrow::Cow;

use wsan_event::event::{Layout, Observer};
use wsan_model::{Cell, Scenario, SimTime};
use wsan_world::{Phase, World};

use crate::dispatch::external::{DecideError, Decision, Order, PendingFire};
use crate::executor::{self, Tasks};
use crate::kernel::{Buffers, Kernel};
pub use crate::kernel::{RunOptions, RunStats, WakeOrder};
use crate::tally::{Stamped, Tally};

/// Errors that stop a run before it starts.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The tokio runtime could not be built.
    #[error("cannot start the simulation runtime: {0}")]
    Runtime(#[from] std::io::Error),
    /// `[dispatch] policy = "external"` in a run nobody steps.
    #[error("{}", Scenario::NEEDS_CALLER)]
    External,
    /// A deployment runs cannot model yet (`Scenario::deployment_blocker`).
    #[error("{0}")]
    Deployment(String),
}

/// Why a step is refused.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum StepError {
    /// The external dispatcher waits for an answer.
    #[error("a decision at t = {at_ns} ns waits for an answer (decide first): {reasons}")]
    Undecided {
        /// When it was asked.
        at_ns: SimTime,
        /// Its reasons, in words.
        reasons: String,
    },
}

/// What a cell is, as [`Sim::cells`] codes it.
pub mod cell_code {
    /// No fuel (bare ground).
    pub const NO_FUEL: u8 = 0;
    /// Fuel that has not burned.
    pub const FUEL: u8 = 1;
    /// Burning.
    pub const BURNING: u8 = 2;
    /// Burned out by itself.
    pub const BURNED_OUT: u8 = 3;
    /// Put out by an actor.
    pub const PUT_OUT: u8 = 4;
    /// An obstacle of the map (one cleared during the run shows what lies beneath).
    pub const OBSTACLE: u8 = 5;
    /// A cell blocked during the run (a fallen tree) that was not an obstacle.
    pub const FALLEN_TREE: u8 = 6;
}

/// One actor as [`Sim::actors`] shows it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ActorView {
    /// The cell it is in.
    pub cell: Cell,
    /// What it is doing: 0 idle, 1 going to a fire, 2 putting one out, 3 going to refill,
    /// 4 refilling, 5 going home, 6 failed (its plan did not reach its goal), 7 broken down.
    pub doing: u8,
    /// Cells of water left; `None`: unlimited.
    pub water: Option<u32>,
    /// It has broken down.
    pub broken: bool,
}

/// The engine of a run: the kernel and its task set. Dropping it parks the tasks (and the
/// buffers the run grew) on the thread for the next run of the same layout.
struct Engine<'s> {
    kernel: Kernel<'s>,
    local: Option<tokio::task::LocalSet>,
}

impl Drop for Engine<'_> {
    fn drop(&mut self) {
        let bufs = self.kernel.buffers();
        let tasks = std::mem::replace(&mut self.kernel.tasks, Tasks::empty());
        let Some(local) = self.local.take() else {
            return;
        };
        if self.kernel.opts.skip_teardown {
            std::mem::forget(local);
            std::mem::forget(tasks);
        } else {
            executor::keep(bufs);
            executor::park(self.kernel.layout, local, tasks);
        }
    }
}

/// One run, held: it goes on an instant at a time when stepped, and can be looked at
/// between steps.
///
/// ```
/// use wsan_kernel::{Sim, SummaryObserver, RunOptions};
/// use wsan_model::Scenario;
/// let scn = Scenario::from_toml_str(
///     "[grid]\nrows = 5\ncols = 5\n[fire]\nignitions = [{ cell = [1, 1] }]\n",
///     "demo.toml",
/// )?;
/// let obs = SummaryObserver::new(&scn);
/// let mut sim = Sim::new(&scn, obs, RunOptions::default())?;
/// while sim.step()? {
///     let burning = sim.cells().iter().filter(|&&c| c == 2).count();
///     assert!(burning <= 1);
/// }
/// assert_eq!(sim.into_observer().finish().fire.extinguished_cells, 1);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct Sim<'s, O: Observer> {
    engine: Engine<'s>,
    obs: O,
    tally: Tally,
    stats: Option<RunStats>,
}

impl<'s, O: Observer> Sim<'s, O> {
    /// A run of `scn` with its seed, reporting every event to `obs`, before its first
    /// instant (the observer has been told the layout; ignitions are scheduled).
    pub fn new(scn: &'s Scenario, obs: O, opts: RunOptions) -> Result<Self, RunError> {
        Self::from_cow(Cow::Borrowed(scn), obs, opts)
    }

    /// [`Sim::new`] for a run that owns its scenario (and can outlive the caller's).
    pub fn from_cow(scn: Cow<'s, Scenario>, obs: O, opts: RunOptions) -> Result<Self, RunError> {
        if let Some(why) = scn.deployment_blocker() {
            return Err(RunError::Deployment(why));
        }
        let world = World::new(&scn);
        let layout = Layout {
            rows: scn.grid.rows(),
            cols: scn.grid.cols(),
            actors: scn.actors.len() as u32,
            placed: world.positions().map(|p| p.len() as u32),
        };
        executor::runtime()?;
        let bufs: Buffers = executor::take_kept();
        let (local, tasks) = executor::take_pool(layout);
        let kernel = Kernel::new(scn, world, layout, opts, tasks, bufs);
        let mut sim = Sim {
            engine: Engine {
                kernel,
                local: Some(local),
            },
            obs,
            tally: Tally::new(&layout),
            stats: None,
        };
        let Sim {
            engine, obs, tally, ..
        } = &mut sim;
        engine.kernel.begin(&mut Stamped { inner: obs, tally });
        Ok(sim)
    }

    /// Carries out the next instant (its world events and every round of its mail) and
    /// says whether the run goes on. Under `policy = "external"` a round that leaves a
    /// decision ends the step there; the next step, once it is answered, carries out the
    /// rest of that instant.
    pub fn step(&mut self) -> Result<bool, StepError> {
        self.refuse_undecided()?;
        if self.stats.is_some() {
            return Ok(false);
        }
        if self.engine.kernel.over() {
            self.finish();
            return Ok(false);
        }
        let Sim {
            engine, obs, tally, ..
        } = self;
        let Some(local) = engine.local.as_ref() else {
            return Ok(false);
        };
        let kernel = &mut engine.kernel;
        executor::block_on(local, async {
            kernel.instant(&mut Stamped { inner: obs, tally }).await;
        });
        if self.engine.kernel.dispatch.is_waiting() {
            return Ok(true);
        }
        if self.engine.kernel.over() {
            self.finish();
            return Ok(false);
        }
        Ok(true)
    }

    /// The time of the next instant, if there is one.
    pub fn next_at(&self) -> Option<SimTime> {
        if self.stats.is_some() {
            return None;
        }
        self.engine.kernel.next_time()
    }

    /// Steps until the next instant lies past `t_ns`, the run ends, or a decision waits;
    /// says whether the run goes on.
    pub fn run_until(&mut self, t_ns: SimTime) -> Result<bool, StepError> {
        self.refuse_undecided()?;
        while self.stats.is_none() {
            // Nothing left at all: the next step ends the run.
            if self.engine.kernel.next_time().is_some_and(|n| n > t_ns) {
                return Ok(true);
            }
            if !self.step()? {
                return Ok(false);
            }
            if self.engine.kernel.dispatch.is_waiting() {
                return Ok(true);
            }
        }
        Ok(false)
    }

    /// Runs to the end: one pass over the rest of the queue (the fast path [`run`] takes).
    /// A decision left for the caller ends it with [`StepError::Undecided`].
    pub fn run_to_end(&mut self) -> Result<RunStats, StepError> {
        self.refuse_undecided()?;
        if let Some(s) = self.stats {
            return Ok(s);
        }
        let Sim {
            engine, obs, tally, ..
        } = self;
        if let Some(local) = engine.local.as_ref() {
            let kernel = &mut engine.kernel;
            executor::block_on(local, async {
                let obs = &mut Stamped { inner: obs, tally };
                while !kernel.over() {
                    kernel.instant(obs).await;
                    if kernel.dispatch.is_waiting() {
                        break;
                    }
                }
            });
        }
        self.refuse_undecided()?;
        Ok(self.finish())
    }

    fn refuse_undecided(&mut self) -> Result<(), StepError> {
        match self.pending_decision() {
            Some(d) => Err(StepError::Undecided {
                at_ns: d.at_ns,
                reasons: crate::dispatch::external::describe(&d.reasons),
            }),
            None => Ok(()),
        }
    }

    fn finish(&mut self) -> RunStats {
        if let Some(s) = self.stats {
            return s;
        }
        let Sim {
            engine, obs, tally, ..
        } = self;
        let mut stats = engine.kernel.finish(&mut Stamped { inner: obs, tally });
        stats.tasks = engine.kernel.tasks.spawned_now;
        self.stats = Some(stats);
        stats
    }

    /// The virtual time of the last instant carried out (0 before the first; the run's end
    /// once it is over).
    pub fn now(&self) -> SimTime {
        match self.stats {
            Some(s) => s.end_ns,
            None => self.engine.kernel.clock.now,
        }
    }

    /// Whether the run is over.
    pub fn is_done(&self) -> bool {
        self.stats.is_some()
    }

    /// How the run went, once it is over.
    pub fn stats(&self) -> Option<RunStats> {
        self.stats
    }

    /// The run's layout.
    pub fn layout(&self) -> Layout {
        self.engine.kernel.layout
    }

    /// The observer, for a look during the run.
    pub fn observer(&self) -> &O {
        &self.obs
    }

    /// The observer, to take what it built once the run is over (changed during the run,
    /// it changes only what it records).
    pub fn observer_mut(&mut self) -> &mut O {
        &mut self.obs
    }

    /// The observer, once done with the run (a run not over yet is dropped where it is).
    pub fn into_observer(self) -> O {
        self.obs
    }

    /// Every cell's state, row-major, as [`cell_code`] codes it.
    pub fn cells(&self) -> Vec<u8> {
        let st = self.engine.kernel.tasks.shared.state.borrow();
        let Some(s) = st.as_ref() else {
            return Vec::new();
        };
        let track = s.world.track();
        let obstacles = s.ctx.grid.blocked_cells();
        s.world
            .cells()
            .iter()
            .enumerate()
            .map(|(i, c)| {
                let blocked = track.map_or(obstacles[i], |g| g.blocked_cells()[i]);
                if blocked {
                    return if obstacles[i] {
                        cell_code::OBSTACLE
                    } else {
                        cell_code::FALLEN_TREE
                    };
                }
                match c.phase() {
                    Phase::Bare | Phase::Obstacle => cell_code::NO_FUEL,
                    Phase::Fuel => cell_code::FUEL,
                    Phase::Burning => cell_code::BURNING,
                    Phase::Burned => cell_code::BURNED_OUT,
                    Phase::Extinguished => cell_code::PUT_OUT,
                }
            })
            .collect()
    }

    /// Whether each cell's sensor lives, row-major (sensors that stand anywhere: whether a
    /// live one stands in the cell).
    pub fn sensors_alive(&self) -> Vec<bool> {
        let layout = self.engine.kernel.layout;
        if layout.placed.is_none() {
            return self.each_sensor_alive();
        }
        let st = self.engine.kernel.tasks.shared.state.borrow();
        st.as_ref().map_or_else(Vec::new, |s| {
            let w = &s.world;
            let mut out = vec![false; (layout.rows * layout.cols) as usize];
            for i in (0..layout.sensors()).filter(|&i| w.alive(i)) {
                out[w.sensor_cell(i) as usize] = true;
            }
            out
        })
    }

    /// Whether each sensor lives, in sensor order (node ids `0 … n−1`): on the grid the
    /// cells' [`Sim::sensors_alive`], elsewhere one a sensor where it stands.
    pub fn each_sensor_alive(&self) -> Vec<bool> {
        let st = self.engine.kernel.tasks.shared.state.borrow();
        let n = self.engine.kernel.layout.sensors();
        st.as_ref()
            .map_or_else(Vec::new, |s| (0..n).map(|i| s.world.alive(i)).collect())
    }

    /// Every actor, by index.
    pub fn actors(&self) -> Vec<ActorView> {
        let st = self.engine.kernel.tasks.shared.state.borrow();
        st.as_ref().map_or_else(Vec::new, |s| {
            s.nodes
                .actors
                .iter()
                .enumerate()
                .map(|(j, a)| ActorView {
                    cell: a.pos(),
                    doing: a.doing_code(),
                    water: a.water(),
                    broken: s.nodes.fleet.broken[j],
                })
                .collect()
        })
    }

    /// The fires the fleet knows of and nobody is putting out that still burn, in cell
    /// order, with when they were first heard.
    pub fn fires(&mut self) -> Vec<PendingFire> {
        let tally = &self.tally;
        self.engine
            .kernel
            .with_cx(tally, |cx, _| {
                cx.pool()
                    .into_iter()
                    .map(|c| PendingFire {
                        cell: cx.layout.cell(c),
                        heard_at_ns: cx.heard_at.get(&c).copied().unwrap_or(cx.t),
                    })
                    .collect()
            })
            .unwrap_or_default()
    }

    /// The decision the external dispatcher waits for, if any.
    pub fn pending_decision(&mut self) -> Option<&Decision> {
        self.engine
            .kernel
            .dispatch
            .policy
            .external()
            .and_then(|e| e.pending())
    }

    /// Answers the pending decision; the orders are carried out at its instant, in order.
    /// Nothing is carried out if one of them is refused.
    pub fn decide(&mut self, orders: &[Order]) -> Result<(), DecideError> {
        let Some(at) = self.pending_decision().map(|d| d.at_ns) else {
            return Err(DecideError::NothingPending);
        };
        let Sim {
            engine, obs, tally, ..
        } = self;
        let kernel = &mut engine.kernel;
        let answer = kernel
            .with_cx(tally, |cx, policy| match policy.external() {
                Some(e) => e.answer(cx, tally, orders),
                None => Err(DecideError::NothingPending),
            })
            .unwrap_or(Err(DecideError::NothingPending))?;
        kernel.carry_out_orders(at, answer, &mut Stamped { inner: obs, tally });
        Ok(())
    }

    /// Actor `actor`'s planned path cost to `cell` from where it stands now, as the
    /// dispatcher reckons it (its own planner, on the map it knows; an actor without water
    /// by way of its start): `None` when it cannot get there.
    pub fn cost(&mut self, actor: u32, cell: Cell) -> Result<Option<u64>, DecideError> {
        let layout = self.engine.kernel.layout;
        if actor >= layout.actors {
            return Err(DecideError::NoSuchActor {
                actor,
                actors: layout.actors,
            });
        }
        if cell.row < 1 || cell.col < 1 || cell.row > layout.rows || cell.col > layout.cols {
            return Err(DecideError::NotAFire { cell });
        }
        let tally = &self.tally;
        Ok(self
            .engine
            .kernel
            .with_cx(tally, |cx, _| {
                cx.trip(actor as usize, layout.sensor_id(cell))
            })
            .flatten())
    }

    /// [`Sim::cost`] to each of `cells`, weighed together (one search for all of them where
    /// the map is fixed and known): the same costs, in `cells`' order.
    pub fn costs(&mut self, actor: u32, cells: &[Cell]) -> Result<Vec<Option<u64>>, DecideError> {
        let layout = self.engine.kernel.layout;
        if actor >= layout.actors {
            return Err(DecideError::NoSuchActor {
                actor,
                actors: layout.actors,
            });
        }
        if let Some(&cell) = cells
            .iter()
            .find(|c| c.row < 1 || c.col < 1 || c.row > layout.rows || c.col > layout.cols)
        {
            return Err(DecideError::NotAFire { cell });
        }
        let tally = &self.tally;
        Ok(self
            .engine
            .kernel
            .with_cx(tally, |cx, _| cx.trips(actor as usize, cells))
            .unwrap_or_else(|| vec![None; cells.len()]))
    }
}

/// Runs `scn` with its seed, reporting every event to `obs`.
pub fn run(scn: &Scenario, obs: &mut dyn Observer) -> Result<RunStats, RunError> {
    run_with(scn, obs, RunOptions::default())
}

/// [`run`] with options. The observer is called through a trait object: the kernel is
/// compiled once, not once per observer type in every crate that runs it.
pub fn run_with(
    scn: &Scenario,
    obs: &mut dyn Observer,
    opts: RunOptions,
) -> Result<RunStats, RunError> {
    if scn.needs_caller() {
        return Err(RunError::External);
    }
    let mut sim = Sim::new(scn, obs, opts)?;
    sim.run_to_end().map_err(|_| RunError::External)
}
