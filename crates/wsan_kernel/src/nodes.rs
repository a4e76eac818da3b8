//! The node tasks: sensors, corner nodes and actors, each an async loop over its inbox.

use wsan_model::time::after;
use wsan_model::{AlarmPolicy, Cell, SimTime};
use wsan_plan::{planner, Direction, Plan};

use crate::event::{Event, Goal, NodeId};
use crate::runtime::{fire_bits, with, MailKind, NodeCtx, Output, SeenMore};

/// A sensor: detects fire in its cell, raises alarms per the policy, relays first copies.
/// Its state, the alarms it has seen, lives in its inbox; the future holds only its id.
#[allow(clippy::manual_async_fn)]
pub(crate) fn sensor(me: NodeId) -> impl std::future::Future<Output = ()> {
    async move {
        loop {
            let batch = NodeCtx { id: me }.recv().await;
            // One look-up of the run for the whole batch.
            with(|s| sensor_batch(s, me, batch));
        }
    }
}

/// A sensor's handling of one round's mail.
fn sensor_batch(s: &crate::runtime::Shared, me: NodeId, batch: crate::runtime::Batch) {
    let mail = s.mail.borrow();
    let passed = s.passed.borrow();
    let mut first = s.first.borrow_mut();
    let mut out = s.out.borrow_mut();
    let mut slots = s.slots.borrow_mut();
    let mut more = s.seen_more.borrow_mut();
    let seen = &mut slots[me as usize].seen;
    for k in batch.range() {
        let i = passed[k as usize] as usize;
        match mail[i].kind {
            MailKind::Alarm(a) => {
                if more.insert(seen, a) {
                    first[i] = true;
                    out.push((me, Output::Broadcast { alarm: a }));
                }
            }
            MailKind::Detected => {
                let cols = s.layout.cols;
                let raise = match s.policy {
                    AlarmPolicy::EveryCell => true,
                    AlarmPolicy::FirstOnly => SeenMore::is_empty(*seen),
                    AlarmPolicy::NewArea { radius_cells } => !more.any(*seen, |a| {
                        let (ar, ac) = (a / cols, a % cols);
                        let (mr, mc) = (me / cols, me % cols);
                        ar.abs_diff(mr).max(ac.abs_diff(mc)) <= radius_cells
                    }),
                } && more.insert(seen, me);
                let cell = s.layout.cell(me);
                out.push((
                    me,
                    Output::Event(Event::Detection {
                        cell,
                        raised: raise,
                    }),
                ));
                if raise {
                    out.push((me, Output::Broadcast { alarm: me }));
                }
            }
            MailKind::Timer => {}
        }
    }
}

/// A corner node: forwards the first copy of each alarm to the actors.
#[allow(clippy::manual_async_fn)]
pub(crate) fn corner(me: NodeId) -> impl std::future::Future<Output = ()> {
    async move {
        let ctx = NodeCtx { id: me };
        loop {
            let batch = ctx.recv().await;
            for k in batch.range() {
                if let MailKind::Alarm(a) = ctx.mail(k).kind {
                    if ctx.see(a) {
                        ctx.first_copy(k);
                        ctx.out(Output::Forward { alarm: a });
                    }
                }
            }
        }
    }
}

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

/// Step times of an actor, each rounded to ns once by the rounding rule (in the scenario).
struct Pace {
    straight_ns: SimTime,
    diagonal_ns: SimTime,
    turn_ns: SimTime,
}

/// An actor: takes alarms, plans, moves cell by cell, extinguishes, returns home.
pub(crate) async fn actor(ctx: NodeCtx, index: u32) {
    let cfg = with(|s| s.actors[index as usize]);
    let planner = planner(cfg.planner, cfg.corner_cutting);
    let pace = Pace {
        straight_ns: cfg.straight_ns,
        diagonal_ns: cfg.diagonal_ns,
        turn_ns: cfg.rotation_ns_per_45deg,
    };
    let home = cfg.start;
    let mut pos = home;
    let mut heading: Option<Direction> = None;
    let mut pending: Vec<Cell> = Vec::new();
    let mut doing = Doing::Idle;
    let mut away = false;

    loop {
        let batch = ctx.recv().await;
        let mut timer = false;
        for k in batch.range() {
            match ctx.mail(k).kind {
                MailKind::Alarm(a) => {
                    if ctx.see(a) {
                        ctx.first_copy(k);
                        let cell = with(|s| s.layout.cell(a));
                        let accepted = nearest_actor(cell) == index;
                        ctx.out(Output::Event(Event::ActorAlarm {
                            actor: index,
                            alarm: cell,
                            accepted,
                        }));
                        if accepted && !matches!(doing, Doing::Failed) {
                            pending.push(cell);
                        }
                    }
                }
                MailKind::Timer => timer = true,
                MailKind::Detected => {}
            }
        }
        if timer {
            doing = match std::mem::replace(&mut doing, Doing::Idle) {
                Doing::Moving {
                    goal,
                    target,
                    path,
                    next,
                } => {
                    let to = path[next];
                    ctx.out(Output::Event(Event::Move {
                        actor: index,
                        from: pos,
                        to,
                    }));
                    pos = to;
                    if next + 1 < path.len() {
                        if goal == Goal::Home && pending.iter().any(|c| burning(*c)) {
                            // A new alarm came in on the way home: go there from here.
                            Doing::Idle
                        } else {
                            let (dt, dir) = step_time(&pace, heading, pos, path[next + 1]);
                            heading = Some(dir);
                            ctx.out(Output::Timer {
                                at: dt.and_then(|dt| after(ctx.now(), dt)),
                            });
                            Doing::Moving {
                                goal,
                                target,
                                path,
                                next: next + 1,
                            }
                        }
                    } else {
                        arrive(ctx, index, goal, target, &cfg, &mut away)
                    }
                }
                Doing::Extinguishing { cell } => {
                    ctx.out(Output::Extinguish {
                        actor: index,
                        cell: with(|s| s.layout.sensor_id(cell)),
                    });
                    pending.retain(|c| *c != cell);
                    Doing::Idle
                }
                other => other,
            };
        }
        if matches!(doing, Doing::Idle) {
            doing = decide(
                ctx,
                index,
                &*planner,
                &cfg,
                &pace,
                pos,
                &mut heading,
                &mut pending,
                &mut away,
            );
        }
    }
}

fn burning(c: Cell) -> bool {
    with(|s| s.fire.borrow()[s.layout.sensor_id(c) as usize] & fire_bits::BURNING != 0)
}

/// Alarms go to the actor whose start is nearest (octile), ties to the lowest index. Each
/// alarm's actor is found once per run, by the first actor that hears it, and kept: every
/// actor asks about every alarm, and searching the fleet each time would cost the square of
/// its size.
fn nearest_actor(cell: Cell) -> u32 {
    with(|s| {
        if s.actors.len() <= 1 {
            return 0;
        }
        let mut known = s.assigned.borrow_mut();
        *known.entry(cell).or_insert_with(|| {
            (0..s.actors.len() as u32)
                .min_by_key(|&i| {
                    (
                        wsan_plan::astar::octile_cost(s.actors[i as usize].start, cell),
                        i,
                    )
                })
                .unwrap_or(0)
        })
    })
}

/// The time of one step and its heading; `None` when the step with its turn takes longer
/// than the clock holds (it never ends).
fn step_time(
    pace: &Pace,
    heading: Option<Direction>,
    from: Cell,
    to: Cell,
) -> (Option<SimTime>, Direction) {
    let dir = Direction::of_step(from, to).unwrap_or(Direction::ALL[0]);
    let base = if dir.is_diagonal() {
        pace.diagonal_ns
    } else {
        pace.straight_ns
    };
    let turns = heading.map_or(0, |h| h.turns_to(dir));
    let dt = SimTime::from(turns)
        .checked_mul(pace.turn_ns)
        .and_then(|turn| base.checked_add(turn));
    (dt, dir)
}

fn arrive(
    ctx: NodeCtx,
    index: u32,
    goal: Goal,
    target: Cell,
    cfg: &wsan_model::ActorConfig,
    away: &mut bool,
) -> Doing {
    match goal {
        Goal::Fire if burning(target) => {
            ctx.out(Output::Event(Event::ExtinguishStart {
                actor: index,
                cell: target,
            }));
            ctx.out(Output::Timer {
                at: after(ctx.now(), cfg.extinguish_ns_per_cell),
            });
            Doing::Extinguishing { cell: target }
        }
        Goal::Fire => Doing::Idle,
        Goal::Home => {
            *away = false;
            ctx.out(Output::Event(Event::Returned {
                actor: index,
                cell: target,
            }));
            Doing::Idle
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn decide(
    ctx: NodeCtx,
    index: u32,
    planner: &dyn wsan_plan::Planner,
    cfg: &wsan_model::ActorConfig,
    pace: &Pace,
    pos: Cell,
    heading: &mut Option<Direction>,
    pending: &mut Vec<Cell>,
    away: &mut bool,
) -> Doing {
    pending.retain(|c| burning(*c));
    let (goal, target) = if let Some(k) = (0..pending.len()).min_by_key(|&k| {
        let c = pending[k];
        (wsan_plan::astar::octile_cost(pos, c), c.row, c.col)
    }) {
        (Goal::Fire, pending.swap_remove(k))
    } else if cfg.return_home && *away && pos != cfg.start {
        (Goal::Home, cfg.start)
    } else {
        if pos == cfg.start && *away {
            *away = false;
            ctx.out(Output::Event(Event::Returned {
                actor: index,
                cell: pos,
            }));
        }
        return Doing::Idle;
    };
    let plan: Plan = match with(|s| planner.plan(&s.grid, pos, target)) {
        Ok(p) => p,
        // Alarms name sensor cells and actors stand on free cells, so this cannot happen
        // with a valid scenario; treat it as the planner's failure all the same.
        Err(_) => Plan {
            planner: planner.name(),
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
        actor = index,
        t_ns = ctx.now(),
        from = %pos,
        to = %target,
        moves = plan.moves(),
        reached,
        "actor plans"
    );
    let path = plan.path.clone();
    ctx.out(Output::Plan {
        actor: index,
        goal,
        plan: Box::new(plan),
    });
    if !reached {
        pending.clear();
        return Doing::Failed;
    }
    *away = true;
    if path.len() == 1 {
        return arrive(ctx, index, goal, target, cfg, away);
    }
    let (dt, dir) = step_time(pace, *heading, pos, path[1]);
    *heading = Some(dir);
    ctx.out(Output::Timer {
        at: dt.and_then(|dt| after(ctx.now(), dt)),
    });
    Doing::Moving {
        goal,
        target,
        path,
        next: 1,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sensor_task_fits_one_128_byte_tokio_cell() {
        // tokio aligns each task to 128 bytes; its header, core and trailer take 96, leaving
        // 32 for the future's stage.
        let f = sensor(0);
        assert!(
            std::mem::size_of_val(&f) <= 24,
            "sensor future is {} bytes",
            std::mem::size_of_val(&f)
        );
        let f = corner(0);
        assert!(
            std::mem::size_of_val(&f) <= 24,
            "corner future is {} bytes",
            std::mem::size_of_val(&f)
        );
    }

    #[test]
    fn seen_deduplicates() {
        let mut more = SeenMore::default();
        let (mut s, mut t) = (crate::runtime::NO_ALARM, crate::runtime::NO_ALARM);
        assert!(SeenMore::is_empty(s));
        assert!(more.insert(&mut s, 5));
        assert!(!more.insert(&mut s, 5));
        assert!(more.contains(s, 5) && !more.contains(s, 3));
        assert!(more.insert(&mut s, 3));
        assert!(more.insert(&mut t, 7));
        assert!(more.insert(&mut t, 2));
        assert!(more.insert(&mut s, 9));
        assert!(!more.insert(&mut s, 3));
        assert!(!more.insert(&mut s, 9));
        assert!(!more.insert(&mut t, 7));
        assert!(more.any(s, |a| a == 9));
        assert!(!more.any(s, |a| a == 4));
        assert!(!more.any(s, |a| a == 7) && more.any(t, |a| a == 7));
        for a in [3, 5, 9] {
            assert!(more.contains(s, a) && !more.contains(t, a));
        }
        assert!(!SeenMore::is_empty(t));
    }
}
