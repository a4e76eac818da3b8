//! The actor's way: deciding its next task, planning, stepping cell by cell (or segment by
//! segment), learning a changing map on the way, putting out, refilling and coming home.

use wsan_model::{Cell, DispatchPolicy, PlannerKind};
use wsan_plan::dstar::DStarLite;
use wsan_plan::motion::{legs, segment_time, step_time, travel_ns};
use wsan_plan::Plan;

use super::{ActorIo, ActorState, Doing};
use crate::nodes::known::Learned;
use crate::nodes::Output;
use wsan_event::event::{Event, Goal, Reason};

/// Its latest timer rang while it was doing `doing`: the step, the putting out or the
/// refill is over.
pub(super) fn on_timer(a: &mut ActorState, io: &mut ActorIo<'_, '_>, doing: Doing) -> Doing {
    match doing {
        Doing::Moving {
            goal,
            target,
            path,
            next,
        } if a.walk.leg + 1 < a.walk.legs.len() => mid_segment(a, io, goal, target, path, next),
        Doing::Moving {
            goal,
            target,
            path,
            next,
        } => stepped(a, io, goal, target, path, next),
        Doing::Extinguishing { cell } => {
            io.out.push(Output::Extinguish {
                actor: a.index,
                cell: io.ctx.layout.sensor_id(cell),
            });
            a.pending.retain(|c| *c != cell);
            if let Some(w) = a.water.as_mut() {
                *w = w.saturating_sub(1);
            }
            Doing::Idle
        }
        Doing::Refilling => {
            a.water = a.cfg.water_cells;
            io.out.push(Output::Event(Event::Refill {
                actor: a.index,
                cell: a.pos,
                done: true,
            }));
            Doing::Idle
        }
        other => other,
    }
}

/// It has made the move to `path[next]`: it learns there, then goes on, plans again, or
/// has arrived.
fn stepped(
    a: &mut ActorState,
    io: &mut ActorIo<'_, '_>,
    goal: Goal,
    target: Cell,
    path: Vec<Cell>,
    next: usize,
) -> Doing {
    let to = path[next];
    io.out.push(Output::Event(Event::Move {
        actor: a.index,
        from: a.walk.segment_from.take().unwrap_or(a.pos),
        to,
    }));
    a.walk.legs.clear();
    a.walk.leg = 0;
    a.pos = to;
    let learned = learn(a, io);
    if let Some(reason) = a.walk.then_replan.take() {
        return follow(a, io, goal, target, reason);
    }
    if next + 1 == path.len() {
        return arrive(a, io, goal, target);
    }
    if goal == Goal::Home && a.pending.iter().any(|c| io.burning(*c)) {
        // A new alarm came in on the way home: go there from here.
        Doing::Idle
    } else if a.dispatch.retarget {
        Doing::Idle
    } else if let Some(reason) = replan_reason(a, &path, next + 1, target, &learned) {
        follow(a, io, goal, target, reason)
    } else {
        step_towards(a, io, goal, target, path, next + 1)
    }
}

fn arrive(a: &mut ActorState, io: &mut ActorIo<'_, '_>, goal: Goal, target: Cell) -> Doing {
    match goal {
        Goal::Fire if io.open_fire(target, a.index) => {
            io.out.push(Output::Claim {
                actor: a.index,
                cell: io.ctx.layout.sensor_id(target),
            });
            let dt = Some(a.cfg.extinguish_ns_per_cell);
            io.timer(a, dt);
            Doing::Extinguishing { cell: target }
        }
        Goal::Fire => {
            a.pending.retain(|c| *c != target);
            Doing::Idle
        }
        Goal::Refill => refill(a, io),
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

/// Begins to refill where it stands (its start).
fn refill(a: &mut ActorState, io: &mut ActorIo<'_, '_>) -> Doing {
    io.out.push(Output::Event(Event::Refill {
        actor: a.index,
        cell: a.pos,
        done: false,
    }));
    let dt = Some(a.cfg.refill_ns);
    io.timer(a, dt);
    Doing::Refilling
}

/// The next task of an idle actor: refilling if its water is out, else the nearest fire in
/// its queue that still burns (and nobody else is putting out), else home.
pub(super) fn decide(a: &mut ActorState, io: &mut ActorIo<'_, '_>) -> Doing {
    let me = a.index;
    if a.known.is_some() {
        learn(a, io);
    }
    a.pending.retain(|c| io.open_fire(*c, me));
    let pos = a.pos;
    let (goal, target) = if a.out_of_water() {
        if pos == a.cfg.start {
            return refill(a, io);
        }
        (Goal::Refill, a.cfg.start)
    } else if let Some(k) = (0..a.pending.len()).min_by_key(|&k| {
        let c = a.pending[k];
        (wsan_plan::astar::octile_cost(pos, c), c.row, c.col)
    }) {
        (Goal::Fire, a.pending.swap_remove(k))
    } else if io.fleet.policy == DispatchPolicy::Hungarian && !a.dispatch.asked {
        // Free: the dispatcher answers in this instant, with a fire or with nothing.
        a.dispatch.waiting = true;
        io.out.push(Output::Free);
        return Doing::Idle;
    } else {
        if io.fleet.policy == DispatchPolicy::External && !a.dispatch.asked {
            // Free, once: the caller may send it to a fire; meanwhile it does what it would.
            a.dispatch.asked = true;
            io.out.push(Output::Free);
        }
        if !(a.cfg.return_home && a.away && pos != a.cfg.start) {
            if pos == a.cfg.start && a.away {
                a.away = false;
                io.out.push(Output::Event(Event::Returned {
                    actor: a.index,
                    cell: pos,
                }));
            }
            return Doing::Idle;
        }
        (Goal::Home, a.cfg.start)
    };
    follow(a, io, goal, target, Reason::Task)
}

/// Plans from where the actor stands to `target` (for `reason`), says so, and sets off; a
/// plan that does not reach its goal stops the actor where it stands, its fires handed on.
fn follow(
    a: &mut ActorState,
    io: &mut ActorIo<'_, '_>,
    goal: Goal,
    target: Cell,
    reason: Reason,
) -> Doing {
    let pos = a.pos;
    let plan = make_plan(a, io, target, reason);
    let reached = plan.reached;
    tracing::debug!(
        target: "wsan_kernel",
        actor = a.index,
        t_ns = io.now,
        from = %pos,
        to = %target,
        moves = plan.moves(),
        reached,
        reason = reason.name(),
        "actor plans"
    );
    let path = plan.path.clone();
    io.out.push(Output::Plan {
        actor: a.index,
        goal,
        plan: Box::new(plan),
        reason,
    });
    if !reached {
        // Its fires go back to the dispatcher, which gives them to others if it can.
        // (Under `nearest-start` a failed actor keeps its fires, as it always has.)
        if io.fleet.policy != DispatchPolicy::NearestStart {
            for c in std::mem::take(&mut a.pending) {
                io.out.push(Output::HandBack {
                    cell: io.ctx.layout.sensor_id(c),
                });
            }
            if goal == Goal::Fire {
                io.out.push(Output::HandBack {
                    cell: io.ctx.layout.sensor_id(target),
                });
            }
        }
        a.pending.clear();
        a.repair.search = None;
        return Doing::Failed;
    }
    a.away = true;
    if path.len() == 1 {
        return arrive(a, io, goal, target);
    }
    step_towards(a, io, goal, target, path, 1)
}

/// The actor's plan from where it stands to `target`: on the scenario's grid, or on what it
/// believes of the map; `dstar-lite` in a changing world repairs the search it keeps for
/// its goal (a new one for a new task).
fn make_plan(a: &mut ActorState, io: &ActorIo<'_, '_>, target: Cell, reason: Reason) -> Plan {
    let pos = a.pos;
    let failed = |a: &ActorState| Plan::unreachable(a.planner.name(), pos, target, 0);
    let Some(known) = &a.known else {
        // Alarms name sensor cells and actors stand on free cells, so an error cannot
        // happen with a valid scenario; treat it as the planner's failure all the same.
        return a
            .planner
            .plan(&io.ctx.grid, pos, target)
            .unwrap_or_else(|_| failed(a));
    };
    if a.cfg.planner != PlannerKind::DstarLite {
        let grid = known.plan_grid(pos, target);
        return a
            .planner
            .plan(&grid, pos, target)
            .unwrap_or_else(|_| failed(a));
    }
    let mut d = match a.repair.search.take() {
        Some(d) if reason != Reason::Task && d.goal() == target => d,
        _ => {
            a.repair.dirty.clear();
            a.repair.held_open = [None; 2];
            DStarLite::new(
                &known.plan_grid(pos, target),
                a.cfg.corner_cutting,
                pos,
                target,
            )
        }
    };
    // Bring its map to what the actor believes, the cell it stands in and its goal open.
    let mut touched = std::mem::take(&mut a.repair.dirty);
    touched.extend(a.repair.held_open.iter().flatten());
    touched.extend([pos, target]);
    for c in touched {
        d.set_blocked(c, known.closed(c, pos, target));
    }
    a.repair.held_open = [Some(pos), Some(target)];
    d.move_to(pos);
    let plan = d.make_plan();
    a.repair.search = Some(d);
    plan
}

/// What the actor learns where it stands: by sensing (and then says what it learned), or
/// from the world's news. The cells whose passability it now believes changed.
fn learn(a: &mut ActorState, io: &mut ActorIo<'_, '_>) -> Vec<Learned> {
    let Some(known) = a.known.as_mut() else {
        return Vec::new();
    };
    let changed: Vec<Learned> = if known.senses() {
        let sensed = known.sense(io.world, a.pos);
        if !sensed.is_empty() {
            io.out.push(Output::Event(Event::Sensed {
                actor: a.index,
                at: a.pos,
                cells: Box::new(sensed.iter().map(|(l, _)| *l).collect()),
            }));
        }
        sensed
            .into_iter()
            .filter(|(_, v)| *v)
            .map(|(l, _)| l)
            .collect()
    } else {
        known.read_news(io.world)
    };
    if a.repair.search.is_some() {
        a.repair.dirty.extend(changed.iter().map(|l| l.cell));
    }
    changed
}

/// Whether the actor, standing in `path[next - 1]` on its way to `target`, makes a new
/// plan, and why: its remaining path is blocked in what it believes now, or a cell it
/// learned is free could make it shorter (never for `paper`, whose rule decides each step
/// afresh: it re-plans when the rule now takes another cell than its plan did).
fn replan_reason(
    a: &ActorState,
    path: &[Cell],
    next: usize,
    target: Cell,
    learned: &[Learned],
) -> Option<Reason> {
    let known = a.known.as_ref()?;
    let pos = a.pos;
    let grid = known.plan_grid(pos, target);
    if a.cfg.planner == PlannerKind::Paper {
        let rule = wsan_plan::paper::step(&grid, pos, target);
        return (rule != Some(path[next])).then(|| {
            if grid.is_blocked(path[next]) || rule.is_none() {
                Reason::Blocked
            } else {
                Reason::Shorter
            }
        });
    }
    let rest = &path[next - 1..];
    let open = if a.cfg.planner == PlannerKind::Theta {
        rest.windows(2)
            .all(|w| wsan_plan::theta::line_of_sight(&grid, w[0], w[1]))
    } else {
        let moves = wsan_plan::AStar {
            corner_cutting: a.cfg.corner_cutting,
        };
        rest.windows(2)
            .all(|w| moves.successors(&grid, w[0]).any(|(n, _)| n == w[1]))
    };
    if !open {
        return Some(Reason::Blocked);
    }
    let left = wsan_plan::path_cost(rest);
    let bound = |x: Cell, y: Cell| {
        if a.cfg.planner == PlannerKind::Theta {
            // Rounded once per segment, as the path's cost is.
            wsan_plan::theta::segment_cost(x, y)
        } else {
            wsan_plan::astar::octile_cost(x, y)
        }
    };
    learned
        .iter()
        .any(|l| {
            !(l.blocked || l.burning)
                && bound(pos, l.cell).saturating_add(bound(l.cell, target)) < left
        })
        .then_some(Reason::Shorter)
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
    let dt = if a.cfg.planner == PlannerKind::Theta {
        let seg = segment_time(&a.cfg, io.ctx.cell_size_m, a.walk.vector, a.pos, path[next]);
        a.walk.vector = Some(seg.vector);
        a.walk.segment_from = Some(a.pos);
        match (seg.turn_ns, a.known.is_some()) {
            (Some(turn), true) if seg.total.is_some() => {
                // In a changing world it learns in every cell the segment enters: a timer
                // for each entry, the times rounded from the segment's start so they add up.
                a.walk.turn_ns = turn;
                a.walk.legs = legs(&a.cfg, io.ctx.cell_size_m, turn, a.pos, path[next]);
                a.walk.leg = 0;
                a.walk.legs.first().map(|l| l.1)
            }
            _ => seg.total,
        }
    } else {
        let (dt, dir) = step_time(&a.cfg, a.heading, a.pos, path[next]);
        a.heading = Some(dir);
        dt
    };
    io.timer(a, dt);
    Doing::Moving {
        goal,
        target,
        path,
        next,
    }
}

/// A `theta` actor in a changing world enters the next cell of its segment: it learns
/// there, and if what it knows now blocks the rest of its way (or could shorten it), it
/// walks on to the centre of this cell and plans again from there; else on to the next.
fn mid_segment(
    a: &mut ActorState,
    io: &mut ActorIo<'_, '_>,
    goal: Goal,
    target: Cell,
    path: Vec<Cell>,
    next: usize,
) -> Doing {
    let (here, at) = a.walk.legs[a.walk.leg];
    a.pos = here;
    let learned = learn(a, io);
    // The rest of the way: the cells this segment still enters, then the segments after.
    let ahead: Vec<Cell> = a.walk.legs[a.walk.leg + 1..].iter().map(|l| l.0).collect();
    let reason = a.known.as_ref().and_then(|known| {
        let grid = known.plan_grid(here, target);
        if ahead.iter().any(|c| grid.is_blocked(*c))
            || !path[next..]
                .windows(2)
                .all(|w| wsan_plan::theta::line_of_sight(&grid, w[0], w[1]))
        {
            return Some(Reason::Blocked);
        }
        let left = wsan_plan::theta::segment_cost(here, path[next])
            .saturating_add(wsan_plan::path_cost(&path[next..]));
        learned
            .iter()
            .any(|l| {
                !(l.blocked || l.burning)
                    && wsan_plan::theta::segment_cost(here, l.cell)
                        .saturating_add(wsan_plan::theta::segment_cost(l.cell, target))
                        < left
            })
            .then_some(Reason::Shorter)
    });
    let Some(reason) = reason else {
        a.walk.leg += 1;
        let dt = a.walk.legs[a.walk.leg].1.saturating_sub(at);
        io.timer(a, Some(dt));
        return Doing::Moving {
            goal,
            target,
            path,
            next,
        };
    };
    // On to the centre of this cell, as if the segment had been aimed there.
    let from = a.walk.segment_from.unwrap_or(here);
    let to_centre = travel_ns(&a.cfg, io.ctx.cell_size_m, from, here, 1.0)
        .map(|t| t.saturating_add(a.walk.turn_ns).saturating_sub(at));
    a.walk.vector = Some((
        i64::from(here.row) - i64::from(from.row),
        i64::from(here.col) - i64::from(from.col),
    ));
    a.walk.legs.clear();
    a.walk.leg = 0;
    a.walk.then_replan = Some(reason);
    a.pos = from;
    io.timer(a, to_centre);
    Doing::Moving {
        goal,
        target,
        path: vec![from, here],
        next: 1,
    }
}
