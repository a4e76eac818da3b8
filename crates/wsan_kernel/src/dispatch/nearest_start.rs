//! `nearest-start`: an alarm goes to the working actor whose start is nearest the fire
//! (octile distance, ties to the lowest index), for good; the actor itself accepts it when
//! it hears it. A fire handed back (its actor broke down) goes the same way to the nearest
//! other working actor.

use wsan_event::mail::{ActorMail, Mail, MailKind};

use super::{Cx, News, Orders, Policy};
use crate::nodes::actor::nearest_start;
use crate::nodes::{Nodes, RunCtx};

pub(crate) struct NearestStart;

impl Policy for NearestStart {
    fn decide(&mut self, cx: &mut Cx<'_>, news: News) -> Orders {
        let mut orders = Orders::default();
        for (from, cell) in news.handed {
            if !cx.burning(cell) {
                continue;
            }
            let c = cx.layout.cell(cell);
            if let Some(b) = nearest_start(&cx.ctx.actors, &cx.fleet.broken, c, Some(from)) {
                cx.assigned.insert(c, b);
                let cost = wsan_plan::astar::octile_cost(cx.ctx.actors[b as usize].start, c);
                orders.given.push((b, cell, cost, true));
                orders.mail.push((b, ActorMail::Assign.with(cell)));
            }
        }
        orders
    }

    /// Each alarm that reaches the fleet this round has its actor found once, here, and
    /// kept: every actor asks about every alarm, and searching the fleet each time would
    /// cost the square of its size. Who has broken down changes between rounds only, so
    /// this is the actor the first to hear the alarm would have found.
    fn before_round(&mut self, nodes: &mut Nodes, ctx: &RunCtx, mail: &[Mail]) {
        let layout = ctx.layout;
        if layout.actors <= 1 {
            return;
        }
        let first = layout.actor_id(0);
        let at = mail.partition_point(|m| m.dst < first);
        for m in &mail[at..] {
            let MailKind::Alarm(alarm) = m.kind else {
                continue;
            };
            let cell = layout.cell(alarm);
            if nodes.assigned.contains_key(&cell) {
                continue;
            }
            if let Some(a) = nearest_start(&ctx.actors, &nodes.fleet.broken, cell, None) {
                nodes.assigned.insert(cell, a);
            }
        }
    }
}
