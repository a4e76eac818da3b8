//! The simulated channels' receiving end: one inbox slot per node (its waker, whether it has
//! mail this round, and the alarms it has seen), and a round's mail grouped by receiver.
//!
//! First-message deduplication lives here: a node's inbox keeps the alarms it has seen, and
//! a copy of an alarm the node had seen before the round is counted and traced as a duplicate
//! but never wakes the node — handing it over would change nothing, since a node ignores
//! such copies. Copies of an alarm new to the node are all handed over, in sender order, and
//! the node's handler keeps the first.

use std::ops::Range;
use std::task::{Context, Waker};

use wsan_event::mail::{Mail, MailKind, NodeId};

/// A slot with no mail this round.
pub(crate) const IDLE: u32 = u32::MAX;

/// A node's slot: its waker, its group this round (or [`IDLE`]), and the alarms it has seen.
#[derive(Debug)]
pub(crate) struct Slot {
    pub waker: Option<Waker>,
    /// `IDLE`, or the index of the node's group in [`Round::groups`].
    pub state: u32,
    /// The alarms the node has seen, a word of [`SeenMore`] (it fills the slot's padding).
    pub seen: u32,
}

impl Slot {
    pub(crate) fn new() -> Self {
        Slot {
            waker: None,
            state: IDLE,
            seen: NO_ALARM,
        }
    }

    /// Keeps the task's waker, cloning it only when it changed.
    pub(crate) fn store_waker(&mut self, cx: &Context<'_>) {
        match &self.waker {
            Some(w) if w.will_wake(cx.waker()) => {}
            _ => self.waker = Some(cx.waker().clone()),
        }
    }
}

/// A seen word that holds no alarm.
pub(crate) const NO_ALARM: u32 = u32::MAX;
/// The tag of a seen word that indexes a list of [`SeenMore`]. Alarms are cell indices,
/// below `MAX_CELLS` = 2²⁴, so they never carry it.
const MANY: u32 = 1 << 31;

/// The alarms each node has seen, kept with its inbox. A node's word in its slot is
/// `NO_ALARM`, the one alarm it has seen, or `MANY | k` for the sorted list `k` here: one word
/// per node however large the grid, a list only for nodes that have seen several alarms.
#[derive(Debug, Default)]
pub(crate) struct SeenMore(Vec<Vec<u32>>);

impl SeenMore {
    /// Whether the node with seen word `word` has seen alarm `a`.
    #[inline]
    pub fn contains(&self, word: u32, a: u32) -> bool {
        // Whether the node has seen one alarm or none is anyone's guess, so neither is
        // branched on: `a` is never `NO_ALARM` nor tagged `MANY`, and only a list is looked
        // into.
        let listed = (word != NO_ALARM) & (word & MANY != 0);
        (word == a) | (listed && self.0[(word & !MANY) as usize].binary_search(&a).is_ok())
    }

    /// Records alarm `a` in `word`; true when it was new (a first copy).
    #[inline]
    pub fn insert(&mut self, word: &mut u32, a: u32) -> bool {
        debug_assert!(a & MANY == 0);
        if *word == NO_ALARM {
            *word = a;
            true
        } else if *word & MANY == 0 {
            if *word == a {
                return false;
            }
            let one = *word;
            let pair = if a < one { vec![a, one] } else { vec![one, a] };
            *word = MANY | self.0.len() as u32;
            self.0.push(pair);
            true
        } else {
            let v = &mut self.0[(*word & !MANY) as usize];
            match v.binary_search(&a) {
                Ok(_) => false,
                Err(i) => {
                    v.insert(i, a);
                    true
                }
            }
        }
    }

    /// Whether the node has seen no alarm.
    pub fn is_empty(word: u32) -> bool {
        word == NO_ALARM
    }

    /// Whether `f` holds for any alarm the node has seen.
    pub fn any(&self, word: u32, mut f: impl FnMut(u32) -> bool) -> bool {
        if word == NO_ALARM {
            false
        } else if word & MANY == 0 {
            f(word)
        } else {
            self.0[(word & !MANY) as usize].iter().any(|a| f(*a))
        }
    }

    /// Forgets every list, for the next run.
    pub fn clear(&mut self) {
        self.0.clear();
    }
}

/// Every node's inbox.
#[derive(Debug, Default)]
pub(crate) struct Inboxes {
    pub slots: Vec<Slot>,
    pub more: SeenMore,
}

impl Inboxes {
    /// One node's seen alarms, to read and add to.
    #[inline]
    pub fn seen(&mut self, node: NodeId) -> Seen<'_> {
        Seen {
            word: &mut self.slots[node as usize].seen,
            more: &mut self.more,
        }
    }
}

/// A node's seen alarms.
pub(crate) struct Seen<'a> {
    word: &'a mut u32,
    more: &'a mut SeenMore,
}

impl Seen<'_> {
    /// Records alarm `a`; true when the node had not seen it.
    #[inline]
    pub fn insert(&mut self, a: u32) -> bool {
        self.more.insert(self.word, a)
    }

    /// Whether the node has seen no alarm.
    #[inline]
    pub fn is_empty(&self) -> bool {
        SeenMore::is_empty(*self.word)
    }

    /// Whether `f` holds for any alarm the node has seen.
    #[inline]
    pub fn any(&self, f: impl FnMut(u32) -> bool) -> bool {
        self.more.any(*self.word, f)
    }
}

/// One round's mail: sorted by receiver, then sender; which of it were first copies; what
/// each inbox passes on to its node.
#[derive(Debug, Default)]
pub(crate) struct Round {
    pub mail: Vec<Mail>,
    /// Which of `mail` was a first copy (set by the receivers' handlers).
    pub first: Vec<bool>,
    /// Indices into `mail` of what the inboxes pass on: everything but copies of alarms a
    /// node had already seen before the round, grouped by receiver — read through the
    /// groups' ranges: past the last group's end is room kept from round to round.
    pub passed: Vec<u32>,
    /// The woken receivers: `(node, range in passed)`, in id order: the first `woken`
    /// (the rest is room kept from round to round; [`Round::groups`]).
    groups: Vec<(NodeId, u32, u32)>,
    woken: usize,
    /// Every receiver's mail, woken or not: `(node, range in mail, packets)` where a packet
    /// is mail from another node; filled by [`Round::group_with`] when receptions are paid.
    pub runs: Vec<(NodeId, u32, u32, u32)>,
    /// Room for where each receiver's run of mail ends, kept from round to round.
    pub ends: Vec<u32>,
}

impl Round {
    /// Groups the round's (sorted) mail by receiver; a copy of an alarm its receiver had seen
    /// before this round stays behind, and only a receiver with something left is woken.
    pub fn group(&mut self, inboxes: &Inboxes) {
        self.group_with::<false>(inboxes);
    }

    /// [`Round::group`], and with `RUNS` also every receiver's run of mail and its packet
    /// count in [`Round::runs`], in the same pass (a run whose receptions are paid for).
    pub fn group_with<const RUNS: bool>(&mut self, inboxes: &Inboxes) {
        // Each pass writes every entry in turn and keeps it by whether it is one, with no
        // branch on where a receiver's mail ends or on whether a copy is stale: how many
        // copies a receiver gets, and whether it had seen them, are anyone's guess on a
        // graph less regular than the grid's.
        let mail = &self.mail;
        // Room grown, never cleared: each entry is written before it is read.
        if self.passed.len() < mail.len() {
            self.passed.resize(mail.len(), 0);
        }
        let mut kept = 0;
        for (i, m) in mail.iter().enumerate() {
            let seen = inboxes.slots[m.dst as usize].seen;
            let stale = matches!(m.kind, MailKind::Alarm(a) if inboxes.more.contains(seen, a));
            self.passed[kept] = i as u32;
            kept += usize::from(!stale);
        }
        // The receivers with mail passed on, each with its range in `passed`.
        if self.groups.len() < kept {
            self.groups.resize(kept, (0, 0, 0));
        }
        let (mut groups, mut start, mut prev) = (0, 0, None);
        for (k, &i) in self.passed[..kept].iter().enumerate() {
            let dst = mail[i as usize].dst;
            let new = prev != Some(dst);
            groups += usize::from(new);
            start = if new { k as u32 } else { start };
            self.groups[groups - 1] = (dst, start, k as u32 + 1);
            prev = Some(dst);
        }
        self.woken = groups;
        self.runs.clear();
        if RUNS {
            // Every receiver's run of mail and its packets.
            let (runs, mut first) = (run_ends(mail, &mut self.ends), 0);
            for &end in &self.ends[..runs] {
                let (dst, end) = (mail[first].dst, end as usize);
                let packets = mail[first..end].iter().filter(|m| m.from != dst).count();
                self.runs
                    .push((dst, first as u32, end as u32, packets as u32));
                first = end;
            }
        }
        self.first.clear();
        self.first.resize(mail.len(), false);
    }

    /// Group `g`'s indices into `passed`.
    #[inline]
    pub fn range(&self, g: u32) -> Range<usize> {
        let (_, start, end) = self.groups()[g as usize];
        start as usize..end as usize
    }

    /// The woken receivers: `(node, range in passed)`, in id order.
    #[inline]
    pub fn groups(&self) -> &[(NodeId, u32, u32)] {
        &self.groups[..self.woken]
    }

    /// Forgets the round's mail and groups, for the next run (the room is kept).
    pub fn forget(&mut self) {
        self.mail.clear();
        self.first.clear();
        self.woken = 0;
        self.runs.clear();
    }
}

/// The mail one node has this round, as its handler sees it.
pub(crate) struct Batch<'a> {
    pub mail: &'a [Mail],
    pub passed: &'a [u32],
    pub first: &'a mut [bool],
}

impl Batch<'_> {
    /// Marks mail `i` (an index into the round's mail, as `passed` holds them) a first copy.
    #[inline]
    pub fn first_copy(&mut self, i: usize) {
        self.first[i] = true;
    }
}

/// Where each receiver's run of the round's `mail` (sorted by receiver) ends, into the
/// first entries of `ends` (room kept from round to round); how many runs. Each place is
/// written in turn and kept by whether a run ends there, with no branch on how long a run
/// is: on a graph less regular than the grid's, anyone's guess.
pub(crate) fn run_ends(mail: &[Mail], ends: &mut Vec<u32>) -> usize {
    if mail.is_empty() {
        return 0;
    }
    if ends.len() < mail.len() {
        ends.resize(mail.len(), 0);
    }
    let mut runs = 0;
    for (i, pair) in mail.windows(2).enumerate() {
        ends[runs] = i as u32 + 1;
        runs += usize::from(pair[0].dst != pair[1].dst);
    }
    ends[runs] = mail.len() as u32;
    runs + 1
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seen_deduplicates() {
        let mut more = SeenMore::default();
        let (mut s, mut t) = (NO_ALARM, NO_ALARM);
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

    #[test]
    fn an_inbox_holds_back_what_its_node_has_seen_and_wakes_only_who_has_news() {
        let mut inboxes = Inboxes {
            slots: (0..3).map(|_| Slot::new()).collect(),
            more: SeenMore::default(),
        };
        assert!(inboxes.seen(1).insert(7));
        let alarm = |dst, from, a| Mail {
            dst,
            from,
            kind: MailKind::Alarm(a),
        };
        let mut round = Round {
            mail: vec![
                alarm(0, 1, 7),
                alarm(1, 0, 7),
                alarm(1, 2, 7),
                alarm(2, 1, 9),
            ],
            ..Round::default()
        };
        round.group(&inboxes);
        assert_eq!(
            round.groups(),
            [(0, 0, 1), (2, 1, 2)],
            "node 1 knew alarm 7"
        );
        assert_eq!(round.passed[..2], [0, 3]);
        assert_eq!(round.first, vec![false; 4]);
    }

    /// The grouping written the plain way, a receiver's run at a time.
    #[allow(clippy::type_complexity)]
    fn grouped_plainly(
        mail: &[Mail],
        inboxes: &Inboxes,
    ) -> (
        Vec<u32>,
        Vec<(NodeId, u32, u32)>,
        Vec<(NodeId, u32, u32, u32)>,
    ) {
        let (mut passed, mut groups, mut runs) = (Vec::new(), Vec::new(), Vec::new());
        let mut i = 0;
        while i < mail.len() {
            let dst = mail[i].dst;
            let seen = inboxes.slots[dst as usize].seen;
            let (start, first, mut packets) = (passed.len(), i, 0);
            while i < mail.len() && mail[i].dst == dst {
                packets += u32::from(mail[i].from != dst);
                let stale = match mail[i].kind {
                    MailKind::Alarm(a) => inboxes.more.contains(seen, a),
                    _ => false,
                };
                if !stale {
                    passed.push(i as u32);
                }
                i += 1;
            }
            if passed.len() > start {
                groups.push((dst, start as u32, passed.len() as u32));
            }
            runs.push((dst, first as u32, i as u32, packets));
        }
        (passed, groups, runs)
    }

    proptest::proptest! {
        /// Grouping with no branch on where a run ends or whether a copy is stale groups as
        /// the plain way does: receivers that had seen none, one or several alarms, mail
        /// from themselves (timers) and from others.
        #[test]
        fn grouping_without_guesses_groups_as_the_plain_way(
            seen in proptest::collection::vec(proptest::collection::vec(0u32..6, 0..4), 12),
            raw in proptest::collection::vec((0u32..12, 0u32..12, 0u32..8), 0..200),
        ) {
            let mut inboxes = Inboxes {
                slots: (0..12).map(|_| Slot::new()).collect(),
                more: SeenMore::default(),
            };
            for (node, alarms) in seen.iter().enumerate() {
                for &a in alarms {
                    inboxes.seen(node as NodeId).insert(a);
                }
            }
            let mut mail: Vec<Mail> = raw
                .iter()
                .map(|&(dst, from, k)| Mail {
                    dst,
                    from,
                    kind: if k < 6 { MailKind::Alarm(k) } else { MailKind::Timer },
                })
                .collect();
            mail.sort_by_key(|m| (m.dst, m.from));
            let (passed, groups, runs) = grouped_plainly(&mail, &inboxes);
            let mut round = Round { mail, ..Round::default() };
            // Room left by a longer round before.
            round.passed = vec![u32::MAX; 150];
            round.groups = vec![(u32::MAX, 0, 0); 150];
            round.group_with::<true>(&inboxes);
            // Every index passed on is in a group: the last group's end counts them.
            let kept = |r: &Round| r.groups().last().map_or(0, |g| g.2 as usize);
            proptest::prop_assert_eq!(&round.passed[..kept(&round)], &passed[..]);
            proptest::prop_assert_eq!(round.groups(), &groups[..]);
            proptest::prop_assert_eq!(&round.runs, &runs);
            round.group(&inboxes);
            proptest::prop_assert_eq!(&round.passed[..kept(&round)], &passed[..]);
            proptest::prop_assert_eq!(round.groups(), &groups[..]);
            proptest::prop_assert!(round.runs.is_empty());
            proptest::prop_assert_eq!(round.first.len(), round.mail.len());
        }
    }

    proptest::proptest! {
        /// Each run ends where the next receiver's mail starts, or at the end, with room
        /// kept from a longer round before.
        #[test]
        fn runs_end_where_the_receiver_changes(
            dsts in proptest::collection::vec(0u32..9, 0..300),
            kept in 0usize..400,
        ) {
            let mut dsts = dsts;
            dsts.sort_unstable();
            let mail: Vec<Mail> = dsts
                .iter()
                .map(|&dst| Mail { dst, from: 0, kind: MailKind::Timer })
                .collect();
            let mut want = Vec::new();
            for i in 1..=mail.len() {
                if i == mail.len() || mail[i].dst != mail[i - 1].dst {
                    want.push(i as u32);
                }
            }
            let mut ends = vec![7; kept];
            let runs = run_ends(&mail, &mut ends);
            proptest::prop_assert_eq!(&ends[..runs], &want[..]);
        }
    }
}
