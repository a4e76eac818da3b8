//! A point-to-point link: a corner node's long link to the actors, the actors' own link
//! (auction bids, fires handed on), a status report's hop. Each has its latency, its seeded
//! loss and jitter, and the purposes its draws come from; a copy's draws are addressed by
//! what it is (a key and an index), so whether one copy is lost never depends on the order
//! the kernel reaches the others in.

use wsan_model::time::after;
use wsan_model::SimTime;
use wsan_world::rng::{Draws, Purpose, Streams};

/// One link's settings.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Link {
    pub latency_ns: SimTime,
    /// The chance a copy is lost.
    pub loss: f64,
    /// Extra latency, uniform in `0..=jitter_ns`.
    pub jitter_ns: SimTime,
    pub loss_purpose: Purpose,
    pub jitter_purpose: Purpose,
}

/// What becomes of one copy.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Verdict {
    /// The link lost it.
    Lost,
    /// It arrives then (`None`: past the end of the clock, never).
    Arrives(Option<SimTime>),
}

/// The draws of the copies one sender sends under one address: each [`Copies::next`] is the
/// next copy's fate (the corner's forwards to each actor in turn draw from one stream).
pub(crate) struct Copies {
    link: Link,
    loss: Option<Draws>,
    jitter: Option<Draws>,
}

impl Link {
    /// The copies addressed by `(key, index)`.
    pub fn copies(&self, streams: &Streams, key: u64, index: u32) -> Copies {
        Copies {
            link: *self,
            loss: (self.loss > 0.0).then(|| streams.stream(self.loss_purpose, key, index)),
            jitter: (self.jitter_ns > 0).then(|| streams.stream(self.jitter_purpose, key, index)),
        }
    }
}

impl Copies {
    /// The next copy sent at `t`: lost, or when it arrives (its jitter drawn only if it is
    /// not lost).
    pub fn next(&mut self, t: SimTime) -> Verdict {
        if self.loss.as_mut().is_some_and(|d| d.chance(self.link.loss)) {
            return Verdict::Lost;
        }
        let extra = self
            .jitter
            .as_mut()
            .map_or(0, |d| d.up_to(self.link.jitter_ns));
        Verdict::Arrives(after(t, self.link.latency_ns).and_then(|a| after(a, extra)))
    }
}
