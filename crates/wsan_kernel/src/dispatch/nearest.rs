//! `nearest`: each new alarm, and each fire handed back, goes to the working actor with the
//! lowest `(busy, planned cost, index)`: idle actors before busy ones, then the cheapest
//! plan from where the actor stands (an actor without water goes by its start, where it
//! refills). An actor given a fire earlier in the same round counts as busy; the actor that
//! handed a fire back is not asked again.

use wsan_event::mail::ActorMail;

use super::{Cx, News, Orders, Policy};
use crate::nodes::actor::Standing;

pub(crate) struct Nearest;

impl Policy for Nearest {
    fn decide(&mut self, cx: &mut Cx<'_>, news: News) -> Orders {
        let mut orders = Orders::default();
        let mut busy: Vec<bool> = cx.standings.iter().map(|s| s.busy).collect();
        let fires = news
            .new
            .iter()
            .map(|&c| (u32::MAX, c))
            .chain(news.handed.iter().copied());
        for (from, cell) in fires {
            if !cx.burning(cell) || cx.fleet.claimed.contains_key(&cell) {
                continue;
            }
            let working: Vec<Standing> = cx
                .standings
                .iter()
                .enumerate()
                .map(|(j, s)| Standing {
                    out: s.out || cx.fleet.broken[j] || j as u32 == from,
                    ..*s
                })
                .collect();
            if let Some((b, cost)) = nearest(&working, &busy, |j| cx.trip(j, cell)) {
                busy[b] = true;
                orders.given.push((b as u32, cell, cost, from != u32::MAX));
                orders.mail.push((b as u32, ActorMail::Assign.with(cell)));
            }
        }
        orders
    }
}

/// Of the actors in `standings` that are working, the one with the lowest
/// `(busy, cost, index)`, with its cost; `cost(j)` is actor `j`'s planned path cost, `None`
/// when it cannot get there. `busy` overrides each actor's own flag (an actor given a fire
/// earlier in the same round is busy).
pub(crate) fn nearest(
    standings: &[Standing],
    busy: &[bool],
    mut cost: impl FnMut(usize) -> Option<u64>,
) -> Option<(usize, u64)> {
    let mut best: Option<(bool, u64, usize)> = None;
    for (j, s) in standings.iter().enumerate() {
        if s.out {
            continue;
        }
        let Some(c) = cost(j) else { continue };
        let key = (busy[j], c, j);
        if best.is_none_or(|b| key < b) {
            best = Some(key);
        }
    }
    best.map(|(_, c, j)| (j, c))
}

#[cfg(test)]
mod tests {
    use super::*;
    use wsan_model::Cell;

    fn standing(busy: bool, out: bool) -> Standing {
        Standing {
            available: !out,
            busy,
            at: Cell::new(1, 1),
            task: None,
            waiting: false,
            out,
        }
    }

    #[test]
    fn idle_before_busy_then_cost_then_index() {
        let s = [
            standing(true, false),
            standing(false, false),
            standing(false, false),
        ];
        let busy: Vec<bool> = s.iter().map(|s| s.busy).collect();
        // The busy actor is nearest, but an idle one goes; of the idle, the cheaper.
        let costs = [Some(1), Some(9), Some(5)];
        assert_eq!(nearest(&s, &busy, |j| costs[j]), Some((2, 5)));
        // Equal costs: the lower index.
        assert_eq!(nearest(&s, &busy, |_| Some(3)), Some((1, 3)));
        // Nobody can get there.
        assert_eq!(nearest(&s, &busy, |_| None), None);
    }

    #[test]
    fn broken_actors_are_never_chosen() {
        let s = [standing(false, true), standing(true, false)];
        let busy = [false, true];
        assert_eq!(nearest(&s, &busy, |_| Some(1)), Some((1, 1)));
    }
}
