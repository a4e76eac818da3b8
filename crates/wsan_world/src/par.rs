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
