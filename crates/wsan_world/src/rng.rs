//! Seeded randomness: one ChaCha key per purpose, derived from the run's seed, and
//! counter-addressed streams, so every draw is a function of *what* it decides, never of
//! the order in which the kernel happens to reach it.
//!
//! `stream(purpose, id, counter)` is ChaCha8 keyed by the purpose's key, on stream `id`,
//! starting at word `counter · 2³²`. Each `(purpose, id, counter)` names a decision
//! (a sensor's transmission of one alarm, one cell's spread attempts, …).

use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::{ChaCha20Rng, ChaCha8Rng};

/// What a random stream decides: a number below [`Purpose::LIMIT`]. The numbers are part of
/// every seeded result: never reuse or renumber one. The register:
///
/// | n | purpose | drawn by |
/// |---|---|---|
/// | 1 | fuel present per cell (automaton) | [`crate::fuel`] |
/// | 2 | spread attempts (automaton) | the kernel's world |
/// | 3 | sensor radio losses | the kernel's radio |
/// | 4 | sensor radio jitter | the kernel's radio |
/// | 5 | corner → actor link losses | the kernel's radio |
/// | 6 | wake order of node tasks (tests only) | the kernel's executor |
/// | 7 | generated obstacle fields | sweeps (`wsan_batch`) |
/// | 8 | generated ignition cells | sweeps (`wsan_batch`) |
/// | 9 | status report losses, per hop | the kernel's radio |
/// | 10 | status report jitter, per hop | the kernel's radio |
/// | 11 | actor → actor link losses (auction bids, hand-ons) | the kernel's dispatch |
/// | 12 | generated grid changes: cells and times | sweeps (`wsan_batch`) |
/// | 13 | sensor positions (`uniform`, `poisson` deployments) | [`crate::coverage::positions`] |
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Purpose(u8);

impl Purpose {
    /// Fuel present per cell (automaton).
    pub const FUEL: Purpose = Purpose(1);
    /// Spread attempts (automaton).
    pub const SPREAD: Purpose = Purpose(2);
    /// Sensor radio losses.
    pub const RADIO_LOSS: Purpose = Purpose(3);
    /// Sensor radio jitter.
    pub const RADIO_JITTER: Purpose = Purpose(4);
    /// Corner → actor link losses.
    pub const LINK_LOSS: Purpose = Purpose(5);
    /// Test-only: permutation of wake order.
    pub const WAKE_ORDER: Purpose = Purpose(6);
    /// Status report losses, per hop.
    pub const REPORT_LOSS: Purpose = Purpose(9);
    /// Status report jitter, per hop.
    pub const REPORT_JITTER: Purpose = Purpose(10);
    /// Actor → actor link losses (auction bids and hand-ons).
    pub const ACTOR_LINK_LOSS: Purpose = Purpose(11);
    /// Purposes are numbered below this.
    pub const LIMIT: u8 = 16;

    /// A purpose of another crate, by its number in the register above.
    pub const fn numbered(n: u8) -> Purpose {
        assert!(n >= 1 && n < Purpose::LIMIT, "purpose numbers lie in 1..16");
        Purpose(n)
    }
}

/// The per-purpose keys of one run, each derived when first needed (a run without loss,
/// jitter or a random fire needs none).
#[derive(Clone, Debug)]
pub struct Streams {
    seed: u64,
    keys: [std::cell::OnceCell<[u8; 32]>; Purpose::LIMIT as usize],
}

impl Streams {
    /// The keys of `seed`: purpose `p`'s is ChaCha20 seeded by `seed` on stream `p`.
    pub fn new(seed: u64) -> Self {
        Self {
            seed,
            keys: Default::default(),
        }
    }

    fn key(&self, purpose: Purpose) -> [u8; 32] {
        let p = usize::from(purpose.0);
        *self.keys[p].get_or_init(|| {
            let mut key = [0u8; 32];
            let mut master = ChaCha20Rng::seed_from_u64(self.seed);
            master.set_stream(p as u64);
            master.fill_bytes(&mut key);
            key
        })
    }

    /// The stream for one decision.
    pub fn stream(&self, purpose: Purpose, id: u64, counter: u32) -> Draws {
        let mut rng = ChaCha8Rng::from_seed(self.key(purpose));
        rng.set_stream(id);
        rng.set_word_pos(u128::from(counter) << 32);
        Draws(rng)
    }
}

/// Draws from one stream, with portable conversions (independent of `rand`'s algorithms).
#[derive(Clone)]
pub struct Draws(ChaCha8Rng);

impl Draws {
    /// A uniform `f64` in `[0, 1)` from 53 random bits.
    pub fn unit(&mut self) -> f64 {
        (self.0.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Passes over the next `k` draws of 64 bits (`k` calls of [`Draws::unit`]), as if
    /// they had been drawn.
    pub fn skip(&mut self, k: u64) {
        let at = self.0.get_word_pos();
        self.0.set_word_pos(at + 2 * u128::from(k));
    }

    /// `true` with probability `p`.
    pub fn chance(&mut self, p: f64) -> bool {
        p >= 1.0 || (p > 0.0 && self.unit() < p)
    }

    /// A uniform integer in `0..=max` (Lemire's method with rejection: unbiased).
    pub fn up_to(&mut self, max: u64) -> u64 {
        if max == u64::MAX {
            return self.0.next_u64();
        }
        let range = max + 1;
        let zone = range.wrapping_neg() % range;
        loop {
            let m = u128::from(self.0.next_u64()) * u128::from(range);
            if (m as u64) >= zone {
                return (m >> 64) as u64;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_skip_passes_over_exactly_the_draws_it_names() {
        let s = Streams::new(9);
        let mut all = s.stream(Purpose::RADIO_LOSS, 2, 1);
        let whole: Vec<f64> = (0..400).map(|_| all.unit()).collect();
        for k in [0u64, 1, 7, 31, 32, 33, 129, 299] {
            let mut d = s.stream(Purpose::RADIO_LOSS, 2, 1);
            d.skip(k);
            assert_eq!(d.unit(), whole[k as usize], "after skipping {k}");
            let mut e = s.stream(Purpose::RADIO_LOSS, 2, 1);
            e.unit();
            e.skip(k);
            assert_eq!(
                e.unit(),
                whole[k as usize + 1],
                "after one and skipping {k}"
            );
        }
    }

    #[test]
    fn streams_are_reproducible_and_separate() {
        let s = Streams::new(42);
        let a: Vec<u64> = (0..4)
            .map(|_| s.stream(Purpose::RADIO_LOSS, 7, 3).up_to(1000))
            .collect();
        assert!(a.windows(2).all(|w| w[0] == w[1]));
        let mut x = s.stream(Purpose::RADIO_LOSS, 7, 3);
        let mut y = s.stream(Purpose::RADIO_JITTER, 7, 3);
        let mut z = s.stream(Purpose::RADIO_LOSS, 8, 3);
        let mut w = s.stream(Purpose::RADIO_LOSS, 7, 4);
        let v = x.unit();
        assert_ne!(v, y.unit());
        assert_ne!(v, z.unit());
        assert_ne!(v, w.unit());
        assert_ne!(Streams::new(43).stream(Purpose::RADIO_LOSS, 7, 3).unit(), v);
    }

    #[test]
    fn chance_respects_its_bounds() {
        let s = Streams::new(1);
        let mut d = s.stream(Purpose::SPREAD, 0, 0);
        assert!((0..1000).all(|_| d.chance(1.0)));
        assert!((0..1000).all(|_| !d.chance(0.0)));
        let hits = (0..10_000).filter(|_| d.chance(0.25)).count();
        assert!((2200..2800).contains(&hits), "{hits}");
        assert!((0..1000).all(|_| d.up_to(6) <= 6));
    }
}
