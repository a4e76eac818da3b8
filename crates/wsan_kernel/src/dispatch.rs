//! The dispatcher's side of `[dispatch]`: what it learned in a round (the alarms the fleet
//! heard first, actors that ran out of work, fires handed back), and the two choices a
//! central dispatcher makes — `nearest` for one fire, `hungarian` for all of them at once.
//! The kernel calls it after a round is carried out, so its choices depend only on the state
//! the round left, never on the order the actors ran in.

use std::collections::BTreeSet;

use crate::nodes::actor::Standing;

/// What the dispatcher learned in one round, and the fires the fleet knows of.
#[derive(Debug, Default)]
pub(crate) struct Dispatch {
    /// Every cell whose alarm some actor heard (central policies), row-major.
    known: BTreeSet<u32>,
    /// Those heard first this round.
    new: Vec<u32>,
    /// Some actor said it is free (`hungarian`).
    pub freed: bool,
    /// Fires handed back this round: (actor, cell).
    handed: Vec<(u32, u32)>,
}

/// One round's news, taken from [`Dispatch`].
#[derive(Debug, Default)]
pub(crate) struct News {
    /// Alarms heard first this round, in cell order.
    pub new: Vec<u32>,
    /// Fires handed back, in the order they were (actor id order, then the actor's own).
    pub handed: Vec<(u32, u32)>,
}

impl Dispatch {
    /// An actor heard the first copy of the alarm of `cell`.
    pub fn heard(&mut self, cell: u32) {
        if self.known.insert(cell) {
            self.new.push(cell);
        }
    }

    /// Actor `actor` handed back its fire in `cell`.
    pub fn handed(&mut self, actor: u32, cell: u32) {
        self.handed.push((actor, cell));
    }

    /// Whether the round brought anything to act on.
    pub fn due(&self) -> bool {
        !self.new.is_empty() || self.freed || !self.handed.is_empty()
    }

    /// The round's news; the dispatcher starts the next round knowing nothing new.
    pub fn take(&mut self) -> News {
        self.freed = false;
        let mut new = std::mem::take(&mut self.new);
        new.sort_unstable();
        News {
            new,
            handed: std::mem::take(&mut self.handed),
        }
    }

    /// Every fire the fleet has heard of, in cell order.
    pub fn known(&self) -> impl Iterator<Item = u32> + '_ {
        self.known.iter().copied()
    }
}

/// `nearest`: of the actors in `standings` that are working, the one with the lowest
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

    #[test]
    fn news_come_once_in_cell_order() {
        let mut d = Dispatch::default();
        d.heard(9);
        d.heard(3);
        d.heard(9);
        assert!(d.due());
        let n = d.take();
        assert_eq!(n.new, vec![3, 9]);
        assert!(!d.due());
        d.heard(3);
        assert!(!d.due(), "a fire is news once");
        assert_eq!(d.known().collect::<Vec<_>>(), vec![3, 9]);
    }
}
