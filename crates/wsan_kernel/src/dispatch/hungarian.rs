//! `hungarian`: whenever the round brought a new alarm, an actor out of work or a fire
//! handed back, every pending fire (heard, still burning, nobody putting it out) is assigned
//! again to the available actors by a minimum-total-cost assignment of their planned costs
//! ([`wsan_plan::assign`]). An actor whose task changes is told so; one left without a fire
//! is told to stand down.

use wsan_event::mail::{ActorMail, NO_CELL};

use super::{Cx, News, Orders, Policy};

pub(crate) struct Hungarian;

impl Policy for Hungarian {
    fn decide(&mut self, cx: &mut Cx<'_>, news: News) -> Orders {
        let mut orders = Orders::default();
        let pool = cx.pool();
        let avail: Vec<usize> = (0..cx.actors.len())
            .filter(|&j| cx.standings[j].available && !cx.fleet.broken[j])
            .collect();
        let costs = costs(cx, &avail, &pool);
        let served = wsan_plan::assign::assign(&costs);
        let layout = cx.layout;
        let owner = |cell: u32| {
            cx.standings
                .iter()
                .position(|s| s.task.map(|c| layout.sensor_id(c)) == Some(cell))
        };
        for (r, &j) in avail.iter().enumerate() {
            let new = served[r].map(|k| pool[k]);
            let cur = cx.standings[j].task.map(|c| layout.sensor_id(c));
            if new == cur && !cx.standings[j].waiting {
                continue;
            }
            orders
                .mail
                .push((j as u32, ActorMail::Assign.with(new.unwrap_or(NO_CELL))));
            if let (Some(cell), Some(k)) = (new, served[r]) {
                if new != cur {
                    let before = owner(cell).is_some_and(|o| o != j)
                        || news.handed.iter().any(|&(_, c)| c == cell);
                    let cost = costs[r][k].unwrap_or(0);
                    orders.given.push((j as u32, cell, cost, before));
                }
            }
        }
        orders
    }
}

/// Each available actor's planned cost to each fire of the pool. Available actors have
/// water: their costs are straight to each fire, found for the whole pool at once (where the
/// map is fixed and known), else each on the map the actor believes, its fire open.
fn costs(cx: &Cx<'_>, avail: &[usize], pool: &[u32]) -> Vec<Vec<Option<u64>>> {
    let cells: Vec<_> = pool.iter().map(|&c| cx.layout.cell(c)).collect();
    avail
        .iter()
        .map(|&j| {
            let a = &cx.actors[j];
            let from = cx.standings[j].at;
            if cx.ctx.dynamic {
                return cells
                    .iter()
                    .map(|&c| {
                        let grid = a.plan_grid(&cx.ctx.grid, from, c);
                        cx.fleet.cost(a.cfg(), a.planner(), &grid, from, c)
                    })
                    .collect();
            }
            cx.fleet
                .costs(a.cfg(), a.planner(), &cx.ctx.grid, from, &cells)
        })
        .collect()
}
