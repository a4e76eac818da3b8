//! A decay whose parts are found by whoever helps: the thread that laid its sensors out
//! and any thread that waits for it. The parts are cut into the same runs as on any number
//! of threads, each run found once, by whichever helper claims it first, and kept in its
//! place: the decay is the same whoever found which run.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, OnceLock};

use wsan_model::Scenario;

use super::{discs_of, runs, Decay, Helper, Parts, Way};

/// A run's parts, and their reach² where they are kept.
type Run = (Vec<f64>, Vec<f64>);

/// A [`Decay`] whose parts are still being found ([`Pending::help`]).
#[derive(Debug)]
pub struct Pending {
    decay: Decay,
    way: Way,
    cuts: Vec<usize>,
    /// The next run no helper has claimed.
    next: AtomicUsize,
    /// Each run's parts and their reach² (none kept found [`Way::Plain`]), once found.
    found: Vec<OnceLock<Run>>,
}

impl Pending {
    /// The decay of every sensor of `scn` at `pts` alive, its sensors laid out in their
    /// buckets and none of its parts found yet.
    pub fn new(scn: &Scenario, pts: impl Into<Arc<Vec<(f64, f64)>>>) -> Self {
        let (r, window) = discs_of(scn);
        Self::within(pts.into(), r, window)
    }

    /// The discs of radius `r` at `pts` within `window`, laid out ([`Decay::within`]).
    fn within(pts: Arc<Vec<(f64, f64)>>, r: f64, window: (f64, f64, f64, f64)) -> Self {
        let (decay, way) = Decay::laid(pts, r, window, None);
        let cuts = runs(decay.at.len());
        Pending {
            found: (1..cuts.len()).map(|_| OnceLock::new()).collect(),
            decay,
            way,
            cuts,
            next: AtomicUsize::new(0),
        }
    }

    /// Finds runs of parts until every run is claimed (by this helper or another).
    pub fn help(&self) {
        let mut me = Helper::default();
        loop {
            let k = self.next.fetch_add(1, Ordering::Relaxed);
            if k >= self.found.len() {
                return;
            }
            self.find(k, &mut me);
        }
    }

    /// Run `k`'s parts, kept in its place.
    fn find(&self, k: usize, me: &mut Helper) {
        // Only the helper that claimed run `k` finds it.
        let run = run_of(&self.decay, self.way, self.cuts[k]..self.cuts[k + 1], me);
        let _ = self.found[k].set(run);
    }

    /// The decay, its parts found: those no helper found (one that stopped part way)
    /// found here. The parts stay in their runs.
    pub fn finish(self) -> Decay {
        let Pending {
            decay,
            way,
            cuts,
            found,
            ..
        } = self;
        let mut me = Helper::default();
        let n = decay.at.len();
        let kept = if way == Way::Plain { 0 } else { n };
        let (mut part, mut reach2) = (Vec::with_capacity(found.len()), Vec::with_capacity(kept));
        for (k, found) in found.into_iter().enumerate() {
            let (p, r) = found
                .into_inner()
                .unwrap_or_else(|| run_of(&decay, way, cuts[k]..cuts[k + 1], &mut me));
            part.push(p);
            reach2.extend_from_slice(&r);
        }
        decay.with_parts(way, Parts::in_runs(part), reach2)
    }
}

/// The parts (and their reach², where kept) of the sensors `ms` in bucket order.
fn run_of(d: &Decay, way: Way, ms: std::ops::Range<usize>, me: &mut Helper) -> Run {
    let both = ms.map(|m| d.part_found(way, m, me));
    if way == Way::Plain {
        (both.map(|b| b.0).collect(), Vec::new())
    } else {
        both.unzip()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Found by one helper or by several at once, whichever claimed which run, a decay is
    /// the one found alone, bit for bit and death after death: over the buckets, over the
    /// crowded buckets' small ones, and ring by ring.
    #[test]
    fn a_decay_helped_by_many_threads_is_the_one_found_alone() {
        let window = (0.0, 0.0, 400.0, 300.0);
        // 6000 drawn at random; then 700 more along a road 3 m wide, then the same 6700
        // with a long range.
        let mut x = 0x9e37_79b9_7f4a_7c15_u64;
        let mut unit = move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut pts: Vec<(f64, f64)> = (0..6000)
            .map(|_| (400.0 * unit(), 300.0 * unit()))
            .collect();
        let sparse = pts.clone();
        for _ in 0..700 {
            pts.push((120.0 + 60.0 * unit(), 80.0 + 3.0 * unit()));
        }
        for (pts, r, way) in [
            (sparse, 5.0, Way::Plain),
            (pts.clone(), 5.0, Way::Crowded),
            (pts, 25.0, Way::Ringed),
        ] {
            let pts = Arc::new(pts);
            let alone = Decay::within(pts.clone(), r, window, 1);
            for helpers in [1, 2, 3] {
                let pending = Pending::within(pts.clone(), r, window);
                assert_eq!(pending.way, way);
                assert!(pending.found.len() > 1, "cut into runs");
                std::thread::scope(|sc| {
                    for _ in 1..helpers {
                        sc.spawn(|| pending.help());
                    }
                    pending.help();
                });
                let (mut one, mut more) = (alone.clone(), pending.finish());
                assert_eq!(one.covered().to_bits(), more.covered().to_bits());
                for i in (0..pts.len()).step_by(61) {
                    assert_eq!(one.die(i).to_bits(), more.die(i).to_bits(), "{way:?}");
                }
            }
            // No helper at all: the parts are found as it finishes.
            let left = Pending::within(pts.clone(), r, window).finish();
            assert_eq!(left.covered().to_bits(), alone.covered().to_bits());
        }
    }
}
