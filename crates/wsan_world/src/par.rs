//! Work split over threads without changing its result: an output cut into parts at fixed
//! places, each part filled by one worker, whatever the threads.

/// The threads to use: as many as the machine has.
pub fn threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Fills `out` cut at `cuts` (increasing, from 0 to `out.len()`): `f(k, part)` fills part
/// `k`, `out[cuts[k]..cuts[k + 1]]`, on one of up to `threads` threads (each takes every
/// `threads`-th part). What each part holds depends on `f` alone.
pub(crate) fn fill<T: Send>(
    out: &mut [T],
    cuts: &[usize],
    threads: usize,
    f: impl Fn(usize, &mut [T]) + Sync,
) {
    let parts = cuts.len().saturating_sub(1);
    let threads = threads.clamp(1, parts.max(1));
    let mut shares: Vec<Vec<(usize, &mut [T])>> = (0..threads).map(|_| Vec::new()).collect();
    let mut rest = out;
    for k in 0..parts {
        let (part, after) = rest.split_at_mut(cuts[k + 1] - cuts[k]);
        shares[k % threads].push((k, part));
        rest = after;
    }
    let work = |share: Vec<(usize, &mut [T])>| {
        for (k, part) in share {
            f(k, part);
        }
    };
    if threads == 1 {
        shares.into_iter().for_each(work);
        return;
    }
    std::thread::scope(|sc| {
        let workers: Vec<_> = shares
            .into_iter()
            .map(|share| sc.spawn(|| work(share)))
            .collect();
        for w in workers {
            w.join().unwrap_or_else(|e| std::panic::resume_unwind(e));
        }
    });
}

/// Sorts `v` by `order` (total up to items that are interchangeable: equal under it and
/// alike), in parts on up to `threads` threads, merged in turn: the order one sort would
/// give, whatever the threads.
pub(crate) fn sort_by<T: Copy + Send + Sync>(
    v: &mut Vec<T>,
    threads: usize,
    order: impl Fn(&T, &T) -> std::cmp::Ordering + Sync,
) {
    let n = v.len();
    let parts = if n < 1 << 16 { 1 } else { threads.clamp(1, 8) };
    if parts == 1 {
        v.sort_unstable_by(order);
        return;
    }
    let mut cuts: Vec<usize> = (0..=parts).map(|k| k * n / parts).collect();
    fill(v, &cuts, threads, |_, part| part.sort_unstable_by(&order));
    // Neighbouring runs merged two by two until one is left.
    let mut out = v.clone();
    while cuts.len() > 2 {
        let mut next = vec![0];
        for pair in cuts.windows(3).step_by(2) {
            let (a, m, b) = (pair[0], pair[1], pair[2]);
            merge(&v[a..m], &v[m..b], &mut out[a..b], &order);
            next.push(b);
        }
        if cuts.len().is_multiple_of(2) {
            // An odd run out, as it is.
            let (a, b) = (cuts[cuts.len() - 2], cuts[cuts.len() - 1]);
            out[a..b].copy_from_slice(&v[a..b]);
            next.push(b);
        }
        std::mem::swap(v, &mut out);
        cuts = next;
    }
}

/// `a` and `b`, each in order, into `out` in order, `a`'s first where they tie.
fn merge<T: Copy>(a: &[T], b: &[T], out: &mut [T], order: &impl Fn(&T, &T) -> std::cmp::Ordering) {
    let (mut i, mut j) = (0, 0);
    for o in out.iter_mut() {
        let take_b = j < b.len() && (i == a.len() || order(&b[j], &a[i]).is_lt());
        if take_b {
            *o = b[j];
            j += 1;
        } else {
            *o = a[i];
            i += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sort_in_parts_is_the_one_sort() {
        let mut x = 0x9e37_79b9_7f4a_7c15_u64;
        for (n, threads) in [
            (0, 2),
            (5, 2),
            (70_000, 2),
            (100_003, 3),
            (200_000, 8),
            (65_536, 5),
        ] {
            // Points on a coarse lattice, so that many are equal.
            let v: Vec<(f64, f64)> = (0..n)
                .map(|_| {
                    x ^= x << 13;
                    x ^= x >> 7;
                    x ^= x << 17;
                    (
                        f64::from((x % 97) as u32),
                        f64::from((x >> 20) as u32 % 1013) / 7.0,
                    )
                })
                .collect();
            let order =
                |a: &(f64, f64), b: &(f64, f64)| a.1.total_cmp(&b.1).then(a.0.total_cmp(&b.0));
            let mut one = v.clone();
            one.sort_unstable_by(order);
            let mut parts = v.clone();
            sort_by(&mut parts, threads, order);
            assert_eq!(parts, one, "{n} on {threads}");
        }
    }
}
