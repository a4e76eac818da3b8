//! An actor: takes the alarms whose cell is nearest its start, plans a path with its planner,
//! moves cell by cell on timers, puts out the burning cell it reaches, goes on to the nearest
//! pending alarm that still burns, and finally returns home.

use std::collections::BTreeMap;

use wsan_model::time::after;
use wsan_model::{ActorConfig, Cell, SimTime};
use wsan_plan::{planner, Direction, Plan, Planner};
use wsan_world::World;

use super::{Out, Output, RunCtx};
use crate::event::{Event, Goal};
use crate::inbox::{Batch, Seen};
use crate::mail::MailKind;

#[derive(Debug)]
enum Doing {
    Idle,
    Moving {
        goal: Goal,
        target: Cell,
        path: Vec<Cell>,
        next: usize,
    },
    Extinguishing {
        cell: Cell,
    },
    Failed,
}

/// One actor's state.
pub(crate) struct ActorState {
    index: u32,
    cfg: ActorConfig,
    planner: Box<dyn Planner>,
    pos: Cell,
    heading: Option<Direction>,
    pending: Vec<Cell>,
    doing: Doing,
    away: bool,
}

impl std::fmt::Debug for ActorState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ActorState")
            .field("index", &self.index)
            .field("pos", &self.pos)
            .field("doing", &self.doing)
            .finish()
    }
}

impl ActorState {
    /// Actor `index` at its start, idle.
    pub fn new(index: u32, cfg: ActorConfig) -> Self {
        ActorState {
            index,
            planner: planner(cfg.planner, cfg.corner_cutting),
            cfg,
            pos: cfg.start,
            heading: None,
            pending: Vec::new(),
            doing: Doing::Idle,
            away: false,
        }
    }
}

/// What an actor's handler reads and writes besides its state.
pub(crate) struct ActorIo<'a, 'b> {
    pub now: SimTime,
    pub batch: Batch<'a>,
    pub seen: Seen<'a>,
    pub out: Out<'a>,
    pub world: &'b World,
    pub ctx: &'b RunCtx,
    pub assigned: &'a mut BTreeMap<Cell, u32>,
}

impl ActorIo<'_, '_> {
    fn burning(&self, c: Cell) -> bool {
        self.world.cells()[self.ctx.layout.sensor_id(c) as usize].is_burning()
    }

    /// Alarms go to the actor whose start is nearest (octile), ties to the lowest index.
    /// Each alarm's actor is found once per run, by the first actor that hears it, and
    /// kept: every actor asks about every alarm, and searching the fleet each time would
    /// cost the square of its size.
    fn nearest_actor(&mut self, cell: Cell) -> u32 {
        let actors = &self.ctx.actors;
        if actors.len() <= 1 {
            return 0;
        }
        *self.assigned.entry(cell).or_insert_with(|| {
            (0..actors.len() as u32)
                .min_by_key(|&i| {
                    (
                        wsan_plan::astar::octile_cost(actors[i as usize].start, cell),
                        i,
                    )
                })
                .unwrap_or(0)
        })
    }

    fn timer(&mut self, dt: Option<SimTime>) {
        self.out.push(Output::Timer {
            at: dt.and_then(|dt| after(self.now, dt)),
        });
    }
}

/// The time of one step and its heading; `None` when the step with its turn takes longer
/// than the clock holds (it never ends).
fn step_time(
    cfg: &ActorConfig,
    heading: Option<Direction>,
    from: Cell,
    to: Cell,
) -> (Option<SimTime>, Direction) {
    let dir = Direction::of_step(from, to).unwrap_or(Direction::ALL[0]);
    let base = if dir.is_diagonal() {
        cfg.diagonal_ns
    } else {
        cfg.straight_ns
    };
    let turns = heading.map_or(0, |h| h.turns_to(dir));
    let dt = SimTime::from(turns)
        .checked_mul(cfg.rotation_ns_per_45deg)
        .and_then(|turn| base.checked_add(turn));
    (dt, dir)
}

/// One round's mail to the actor: alarms (first copies), and its timer.
pub(crate) fn handle(a: &mut ActorState, io: &mut ActorIo<'_, '_>) {
    let mut timer = false;
    for k in 0..io.batch.passed.len() {
        let i = io.batch.passed[k] as usize;
        match io.batch.mail[i].kind {
            MailKind::Alarm(alarm) => {
                if io.seen.insert(alarm) {
                    io.batch.first_copy(i);
                    let cell = io.ctx.layout.cell(alarm);
                    let accepted = io.nearest_actor(cell) == a.index;
                    io.out.push(Output::Event(Event::ActorAlarm {
                        actor: a.index,
                        alarm: cell,
                        accepted,
                    }));
                    if accepted && !matches!(a.doing, Doing::Failed) {
                        a.pending.push(cell);
                    }
                }
            }
            MailKind::Timer => timer = true,
            MailKind::Detected | MailKind::Report { .. } => {}
        }
    }
    if timer {
        a.doing = match std::mem::replace(&mut a.doing, Doing::Idle) {
            Doing::Moving {
                goal,
                target,
                path,
                next,
            } => {
                let to = path[next];
                io.out.push(Output::Event(Event::Move {
                    actor: a.index,
                    from: a.pos,
                    to,
                }));
                a.pos = to;
                if next + 1 < path.len() {
                    if goal == Goal::Home && a.pending.iter().any(|c| io.burning(*c)) {
                        // A new alarm came in on the way home: go there from here.
                        Doing::Idle
                    } else {
                        step_towards(a, io, goal, target, path, next + 1)
                    }
                } else {
                    arrive(a, io, goal, target)
                }
            }
            Doing::Extinguishing { cell } => {
                io.out.push(Output::Extinguish {
                    actor: a.index,
                    cell: io.ctx.layout.sensor_id(cell),
                });
                a.pending.retain(|c| *c != cell);
                Doing::Idle
            }
            other => other,
        };
    }
    if matches!(a.doing, Doing::Idle) {
        a.doing = decide(a, io);
    }
}

fn arrive(a: &mut ActorState, io: &mut ActorIo<'_, '_>, goal: Goal, target: Cell) -> Doing {
    match goal {
        Goal::Fire if io.burning(target) => {
            io.out.push(Output::Event(Event::ExtinguishStart {
                actor: a.index,
                cell: target,
            }));
            io.timer(Some(a.cfg.extinguish_ns_per_cell));
            Doing::Extinguishing { cell: target }
        }
        Goal::Fire => Doing::Idle,
        Goal::Home => {
            a.away = false;
            io.out.push(Output::Event(Event::Returned {
                actor: a.index,
                cell: target,
            }));
            Doing::Idle
        }
    }
}

/// The next task of an idle actor: the nearest pending alarm that still burns, else home.
fn decide(a: &mut ActorState, io: &mut ActorIo<'_, '_>) -> Doing {
    a.pending.retain(|c| io.burning(*c));
    let pos = a.pos;
    let (goal, target) = if let Some(k) = (0..a.pending.len()).min_by_key(|&k| {
        let c = a.pending[k];
        (wsan_plan::astar::octile_cost(pos, c), c.row, c.col)
    }) {
        (Goal::Fire, a.pending.swap_remove(k))
    } else if a.cfg.return_home && a.away && pos != a.cfg.start {
        (Goal::Home, a.cfg.start)
    } else {
        if pos == a.cfg.start && a.away {
            a.away = false;
            io.out.push(Output::Event(Event::Returned {
                actor: a.index,
                cell: pos,
            }));
        }
        return Doing::Idle;
    };
    let plan: Plan = match a.planner.plan(&io.ctx.grid, pos, target) {
        Ok(p) => p,
        // Alarms name sensor cells and actors stand on free cells, so this cannot happen
        // with a valid scenario; treat it as the planner's failure all the same.
        Err(_) => Plan {
            planner: a.planner.name(),
            from: pos,
            to: target,
            path: vec![pos],
            reached: false,
            failure: Some(wsan_plan::Failure::Unreachable),
        },
    };
    let reached = plan.reached;
    tracing::debug!(
        target: "wsan_kernel",
        actor = a.index,
        t_ns = io.now,
        from = %pos,
        to = %target,
        moves = plan.moves(),
        reached,
        "actor plans"
    );
    let path = plan.path.clone();
    io.out.push(Output::Plan {
        actor: a.index,
        goal,
        plan: Box::new(plan),
    });
    if !reached {
        a.pending.clear();
        return Doing::Failed;
    }
    a.away = true;
    if path.len() == 1 {
        return arrive(a, io, goal, target);
    }
    step_towards(a, io, goal, target, path, 1)
}

/// Starts the step from where the actor stands to `path[next]`: turns it, sets the timer
/// for the step's time, and says it is moving.
fn step_towards(
    a: &mut ActorState,
    io: &mut ActorIo<'_, '_>,
    goal: Goal,
    target: Cell,
    path: Vec<Cell>,
    next: usize,
) -> Doing {
    let (dt, dir) = step_time(&a.cfg, a.heading, a.pos, path[next]);
    a.heading = Some(dir);
    io.timer(dt);
    Doing::Moving {
        goal,
        target,
        path,
        next,
    }
}
