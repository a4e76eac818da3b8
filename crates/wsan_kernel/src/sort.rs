//! Sorting a round's mail by receiver, then sender, stably: counting, radix or comparison
//! sort, whichever the round's size and spread of receivers make cheapest.

use wsan_event::mail::{Mail, MailKind};

/// The room a sort needs besides the mail itself, kept between rounds (and runs).
#[derive(Debug, Default)]
pub(crate) struct SortRoom {
    tmp: Vec<Mail>,
    counts: Vec<u32>,
}

impl SortRoom {
    /// The same room, emptied for the next run.
    pub fn emptied(&mut self) -> SortRoom {
        let mut r = std::mem::take(self);
        r.tmp.clear();
        r.counts.clear();
        r
    }
}

/// Sorts one round's mail by receiver, then sender, stably. The mail usually comes in
/// sender order already (outputs are carried out in node order); then one stable pass on
/// the receiver suffices: a counting sort when the receivers lie close together (a small
/// grid), an LSD radix sort over the receivers' span when there are many, a merge sort
/// when there are few.
pub(crate) fn sort_mail(mail: &mut Vec<Mail>, room: &mut SortRoom) {
    let tmp = &mut room.tmp;
    if mail.len() < 2 {
        return;
    }
    if !mail.is_sorted_by_key(|m| m.from) {
        if mail.len() < 256 {
            mail.sort_by_key(|m| m.from);
        } else {
            let (lo, hi) = bounds(mail, |m| m.from);
            radix(mail, tmp, lo, hi, |m| m.from);
        }
    }
    if mail.len() <= 32 {
        // A few pieces (a timer, one sender's broadcast): insertion beats counting.
        mail.sort_by_key(|m| m.dst);
        return;
    }
    let (lo, hi) = bounds(mail, |m| m.dst);
    let span = (hi - lo) as usize + 1;
    if span <= 4 * mail.len() + 64 {
        counting(mail, tmp, &mut room.counts, lo, span);
    } else if mail.len() < 256 {
        mail.sort_by_key(|m| m.dst);
    } else {
        radix(mail, tmp, lo, hi, |m| m.dst);
    }
}

/// The least and greatest key.
fn bounds(v: &[Mail], key: impl Fn(&Mail) -> u32) -> (u32, u32) {
    v.iter().fold((u32::MAX, 0), |(lo, hi), m| {
        (lo.min(key(m)), hi.max(key(m)))
    })
}

/// `tmp` as `len` entries, all to be overwritten by a sort's scatter pass (only entries past
/// its current length are written here).
fn scratch(tmp: &mut Vec<Mail>, len: usize) {
    tmp.resize(
        len,
        Mail {
            dst: 0,
            from: 0,
            kind: MailKind::Timer,
        },
    );
}

/// A stable counting sort on the receiver, for receivers within `lo .. lo + span`.
fn counting(v: &mut Vec<Mail>, tmp: &mut Vec<Mail>, counts: &mut Vec<u32>, lo: u32, span: usize) {
    counts.clear();
    counts.resize(span + 1, 0);
    for m in v.iter() {
        counts[(m.dst - lo) as usize + 1] += 1;
    }
    for i in 1..counts.len() {
        counts[i] += counts[i - 1];
    }
    scratch(tmp, v.len());
    for m in v.iter() {
        let d = (m.dst - lo) as usize;
        tmp[counts[d] as usize] = *m;
        counts[d] += 1;
    }
    std::mem::swap(v, tmp);
}

/// A stable LSD radix sort on `key`, whose values lie in `lo ..= hi`, in as few passes of
/// at most 11 bits as it takes (three at most); one read counts the digits of every pass.
fn radix(v: &mut Vec<Mail>, tmp: &mut Vec<Mail>, lo: u32, hi: u32, key: impl Fn(&Mail) -> u32) {
    const SIZE: usize = 1 << 11;
    let bits = 32 - (hi - lo).leading_zeros();
    let passes = bits.div_ceil(11).max(1);
    let width = bits.div_ceil(passes).max(1);
    let mask = (1u32 << width) - 1;
    let digit = |k: u32, p: u32| ((k >> (p * width)) & mask) as usize & (SIZE - 1);
    let mut counts = vec![[0u32; SIZE]; passes as usize];
    match &mut counts[..] {
        [c0] => v.iter().for_each(|m| c0[digit(key(m) - lo, 0)] += 1),
        [c0, c1] => v.iter().for_each(|m| {
            let k = key(m) - lo;
            c0[digit(k, 0)] += 1;
            c1[digit(k, 1)] += 1;
        }),
        [c0, c1, c2] => v.iter().for_each(|m| {
            let k = key(m) - lo;
            c0[digit(k, 0)] += 1;
            c1[digit(k, 1)] += 1;
            c2[digit(k, 2)] += 1;
        }),
        _ => unreachable!("32-bit keys take at most three passes of 11 bits"),
    }
    for (p, c) in counts.iter_mut().enumerate() {
        let mut sum = 0;
        for c in c[..=mask as usize].iter_mut() {
            let n = *c;
            *c = sum;
            sum += n;
        }
        scratch(tmp, v.len());
        for m in v.iter() {
            let d = digit(key(m) - lo, p as u32);
            tmp[c[d] as usize] = *m;
            c[d] += 1;
        }
        std::mem::swap(v, tmp);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// Every path of the mail sort (counting, merge, radix; sender order given or not)
        /// equals a stable sort by (receiver, sender).
        #[test]
        fn sort_mail_is_a_stable_sort_by_receiver_then_sender(
            raw in proptest::collection::vec((0u32..6000, 0u32..6000, 0u32..4), 0..9000),
            spread in 1u32..3000,
            by_sender in any::<bool>(),
        ) {
            let mut mail: Vec<Mail> = raw
                .iter()
                .map(|&(d, f, a)| Mail { dst: d % spread, from: f, kind: MailKind::Alarm(a) })
                .collect();
            if by_sender {
                mail.sort_by_key(|m| m.from);
            }
            let mut want = mail.clone();
            want.sort_by_key(|m| (m.dst, m.from));
            let mut room = SortRoom::default();
            sort_mail(&mut mail, &mut room);
            prop_assert_eq!(mail, want);
        }
    }
}
