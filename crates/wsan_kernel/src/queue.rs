//! The event queue: integer virtual time, buckets of simultaneous events.
//!
//! Events are ordered by `(time, seq)`. All events of one instant live in one bucket,
//! kept in the order they were scheduled (their `seq`); a `BTreeMap` over distinct
//! instants keeps the cost per event constant when, as in a radio flood, thousands of
//! events share an instant. An event scheduled *at* the instant being processed lands in
//! a fresh bucket for the same instant, processed after the current one (a later round).

use std::collections::BTreeMap;

use wsan_model::SimTime;

/// One instant's events.
#[derive(Debug)]
pub struct Bucket<W, M> {
    /// World events (fire, sensing), in scheduling order.
    pub world: Vec<W>,
    /// Node mail, in scheduling order.
    pub mail: Vec<M>,
}

impl<W, M> Default for Bucket<W, M> {
    fn default() -> Self {
        Self {
            world: Vec::new(),
            mail: Vec::new(),
        }
    }
}

/// The queue: instants in increasing order, each with its bucket.
#[derive(Debug)]
pub struct EventQueue<W, M> {
    buckets: BTreeMap<SimTime, Bucket<W, M>>,
    spare: Vec<Bucket<W, M>>,
    len: usize,
}

impl<W, M> Default for EventQueue<W, M> {
    fn default() -> Self {
        Self {
            buckets: BTreeMap::new(),
            spare: Vec::new(),
            len: 0,
        }
    }
}

impl<W, M> EventQueue<W, M> {
    fn bucket(&mut self, at: SimTime) -> &mut Bucket<W, M> {
        let spare = &mut self.spare;
        self.buckets
            .entry(at)
            .or_insert_with(|| spare.pop().unwrap_or_default())
    }

    /// Schedules a world event.
    pub fn push_world(&mut self, at: SimTime, w: W) {
        self.len += 1;
        self.bucket(at).world.push(w);
    }

    /// Schedules node mail.
    pub fn push_mail(&mut self, at: SimTime, m: M) {
        self.len += 1;
        self.bucket(at).mail.push(m);
    }

    /// Schedules several pieces of mail for one instant (one lookup and one copy for all).
    pub fn extend_mail(&mut self, at: SimTime, m: &[M])
    where
        M: Copy,
    {
        if m.is_empty() {
            return;
        }
        self.len += m.len();
        self.bucket(at).mail.extend_from_slice(m);
    }

    /// Schedules the mail `f` appends to the instant's mail (only appends), straight into
    /// its bucket.
    #[inline]
    pub fn with_mail(&mut self, at: SimTime, f: impl FnOnce(&mut Vec<M>)) {
        let mail = &mut self.bucket(at).mail;
        let before = mail.len();
        f(mail);
        debug_assert!(mail.len() >= before, "mail is only appended");
        self.len += mail.len() - before;
    }

    /// The earliest instant with events.
    pub fn next_time(&self) -> Option<SimTime> {
        self.buckets.keys().next().copied()
    }

    /// Removes and returns the earliest bucket.
    pub fn pop(&mut self) -> Option<(SimTime, Bucket<W, M>)> {
        let (t, b) = self.buckets.pop_first()?;
        self.len -= b.world.len() + b.mail.len();
        Some((t, b))
    }

    /// Hands a drained bucket back so its allocations are reused.
    pub fn recycle(&mut self, mut b: Bucket<W, M>) {
        b.world.clear();
        b.mail.clear();
        if self.spare.len() < 64 {
            self.spare.push(b);
        }
    }

    /// Drops every scheduled event, keeping the buckets' allocations for reuse.
    pub fn clear(&mut self) {
        while let Some((_, b)) = self.buckets.pop_first() {
            self.recycle(b);
        }
        self.len = 0;
    }

    /// Number of scheduled events.
    #[cfg(test)]
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether nothing is scheduled.
    #[cfg(test)]
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn pops_in_non_decreasing_time_then_seq(times in proptest::collection::vec(0u64..50, 0..200)) {
            let mut q: EventQueue<usize, ()> = EventQueue::default();
            for (seq, t) in times.iter().enumerate() {
                q.push_world(*t, seq);
            }
            prop_assert_eq!(q.len(), times.len());
            let mut last: Option<(u64, usize)> = None;
            let mut n = 0;
            while let Some((t, b)) = q.pop() {
                for seq in &b.world {
                    prop_assert_eq!(times[*seq], t);
                    if let Some(prev) = last {
                        prop_assert!(prev < (t, *seq), "{:?} then {:?}", prev, (t, *seq));
                    }
                    last = Some((t, *seq));
                    n += 1;
                }
                q.recycle(b);
            }
            prop_assert_eq!(n, times.len());
            prop_assert!(q.is_empty());
        }
    }
}
