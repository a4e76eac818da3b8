//! The actor's side of dispatch: the alarms it hears, the auctions it bids in, what the
//! dispatcher tells it, and breaking down.

use wsan_model::{Cell, DispatchPolicy};

use super::{ActorIo, ActorState, Doing};
use crate::fleet::Bid;
use crate::nodes::Output;
use wsan_event::event::{Event, Goal};
use wsan_event::mail::NO_CELL;

/// The first copy of an alarm.
pub(super) fn alarm_heard(
    a: &mut ActorState,
    io: &mut ActorIo<'_, '_>,
    policy: DispatchPolicy,
    alarm: u32,
) {
    let cell = io.ctx.layout.cell(alarm);
    let accepted =
        policy == DispatchPolicy::NearestStart && io.nearest_actor(cell) == Some(a.index);
    io.out.push(Output::Event(Event::ActorAlarm {
        actor: a.index,
        alarm: cell,
        accepted,
    }));
    match policy {
        DispatchPolicy::NearestStart => {
            if !accepted {
                return;
            }
            io.out.push(Output::Event(Event::Assign {
                actor: a.index,
                cell,
                cost: wsan_plan::astar::octile_cost(a.cfg.start, cell),
                policy,
                reassigned: false,
            }));
            if matches!(a.doing, Doing::Broken) {
                // It broke down before its alarm came: hand it on at once.
                io.out.push(Output::HandBack { cell: alarm });
            } else if !matches!(a.doing, Doing::Failed) && !a.pending.contains(&cell) {
                a.pending.push(cell);
            }
        }
        DispatchPolicy::Nearest | DispatchPolicy::Hungarian | DispatchPolicy::External => {
            if !matches!(a.doing, Doing::Broken) {
                io.out.push(Output::Heard { cell: alarm });
            }
        }
        DispatchPolicy::Auction => open_auction(a, io, alarm),
    }
}

/// Bids for `alarm` and sets the deadline of its auction here.
pub(super) fn open_auction(a: &mut ActorState, io: &mut ActorIo<'_, '_>, alarm: u32) {
    if matches!(a.doing, Doing::Broken | Doing::Failed) {
        return;
    }
    let cell = io.ctx.layout.cell(alarm);
    let from = a.standing().at;
    let busy = a.is_busy();
    let cost_of = |x: Cell, y: Cell| {
        let grid = a.plan_grid(&io.ctx.grid, x, y);
        io.fleet.cost(&a.cfg, a.planner.as_ref(), &grid, x, y)
    };
    let cost = if a.out_of_water() {
        // Its way to the fire passes its start, where it refills.
        let home = cost_of(from, a.cfg.start);
        let on = cost_of(a.cfg.start, cell);
        home.zip(on).map(|(x, y)| x.saturating_add(y))
    } else {
        cost_of(from, cell)
    };
    let auction = a.dispatch.auctions.entry(alarm).or_default();
    if auction.open || auction.closed {
        return;
    }
    auction.open = true;
    if let Some(cost) = cost {
        let bid = Bid {
            actor: a.index,
            cell: alarm,
            busy,
            cost,
        };
        auction.offer(bid.key());
        io.out.push(Output::Bid(bid));
    }
    io.out.push(Output::Deadline { cell: alarm });
}

/// Closes the auction for `alarm` here: the fire is this actor's if its bid is the lowest
/// it has (bids that did not come by now are not counted).
pub(super) fn close_auction(a: &mut ActorState, io: &mut ActorIo<'_, '_>, alarm: u32) {
    let Some(auction) = a.dispatch.auctions.get_mut(&alarm) else {
        return;
    };
    if auction.closed {
        return;
    }
    auction.closed = true;
    let Some((_, cost, winner)) = auction.best else {
        return;
    };
    if winner != a.index {
        return;
    }
    let cell = io.ctx.layout.cell(alarm);
    io.out.push(Output::Event(Event::Assign {
        actor: a.index,
        cell,
        cost,
        policy: DispatchPolicy::Auction,
        reassigned: false,
    }));
    if io.burning(cell) && !a.pending.contains(&cell) {
        a.pending.push(cell);
    }
}

/// The dispatcher's word: a fire to add (`nearest`, a hand-on under `nearest-start`), the
/// one fire to go to (`hungarian`), or none.
pub(super) fn take_assignment(
    a: &mut ActorState,
    io: &mut ActorIo<'_, '_>,
    policy: DispatchPolicy,
    c: u32,
) {
    a.dispatch.waiting = false;
    if matches!(a.doing, Doing::Failed) {
        return;
    }
    if c == NO_CELL {
        // Nothing for it: it goes home (or keeps on to the fire it must now give up).
        a.dispatch.asked = true;
        if policy == DispatchPolicy::Hungarian {
            a.pending.clear();
            if matches!(
                a.doing,
                Doing::Moving {
                    goal: Goal::Fire,
                    ..
                }
            ) {
                a.dispatch.retarget = true;
            }
        }
        return;
    }
    let cell = io.ctx.layout.cell(c);
    a.dispatch.asked = false;
    if policy == DispatchPolicy::Hungarian {
        a.pending.clear();
        a.pending.push(cell);
        match &a.doing {
            Doing::Moving {
                goal: Goal::Fire,
                target,
                ..
            } if *target == cell => a.dispatch.retarget = false,
            Doing::Moving { .. } => a.dispatch.retarget = true,
            _ => {}
        }
    } else if !a.pending.contains(&cell) {
        a.pending.push(cell);
    }
}

/// The external dispatcher sends it home: it drops its queue, and turns back from a fire
/// it is walking to at its next cell (one it is putting out it finishes).
pub(super) fn go_home(a: &mut ActorState) {
    a.pending.clear();
    a.dispatch.asked = true;
    if matches!(
        a.doing,
        Doing::Moving {
            goal: Goal::Fire,
            ..
        }
    ) {
        a.dispatch.retarget = true;
    }
}

/// The actor stops where it is: its fires go back to the dispatcher.
pub(super) fn break_down(a: &mut ActorState, io: &mut ActorIo<'_, '_>) {
    let mut cells: Vec<Cell> = Vec::new();
    match &a.doing {
        Doing::Moving {
            goal: Goal::Fire,
            target,
            ..
        } => cells.push(*target),
        Doing::Extinguishing { cell } => cells.push(*cell),
        _ => {}
    }
    for c in &a.pending {
        if !cells.contains(c) {
            cells.push(*c);
        }
    }
    a.timer = a.timer.wrapping_add(1);
    // A segment under way is not finished: it stops where its last move ended.
    if let Some(from) = a.walk.segment_from.take() {
        a.pos = from;
    }
    a.walk.legs.clear();
    a.walk.then_replan = None;
    a.doing = Doing::Broken;
    a.pending.clear();
    a.dispatch.waiting = false;
    io.out.push(Output::Event(Event::BrokeDown {
        actor: a.index,
        cell: a.pos,
    }));
    for c in cells {
        io.out.push(Output::HandBack {
            cell: io.ctx.layout.sensor_id(c),
        });
    }
    a.account(io.now);
}

/// Another actor began to put out `c` in the same instant as this one: it leaves it the
/// cell.
pub(super) fn leave_taken(a: &mut ActorState, io: &mut ActorIo<'_, '_>, c: u32) {
    if matches!(a.doing, Doing::Extinguishing { cell } if io.ctx.layout.sensor_id(cell) == c) {
        a.timer = a.timer.wrapping_add(1);
        let cell = io.ctx.layout.cell(c);
        a.pending.retain(|p| *p != cell);
        a.doing = Doing::Idle;
    }
}
