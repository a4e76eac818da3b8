//! The summary's `coverage`: the share of the domain live sensors cover, as they die, and
//! the cells no sensor detected.

use std::sync::{Arc, OnceLock};

use serde::{Deserialize, Serialize};
use wsan_model::{Scenario, SimTime};
use wsan_world::coverage::{Decay, Pending};
use wsan_world::CellFire;

/// How much of the domain live sensors covered over the run (`coverage` in the summary).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct CoverageSummary {
    /// `sensors.deployment`.
    pub deployment: String,
    /// `sensors.sensing_range_m`.
    pub sensing_range_m: f64,
    /// The share of the domain within range of a sensor at the start.
    pub start: f64,
    /// The same, of the sensors still alive at the end.
    pub end: f64,
    /// When the share first fell below 90% (0: it started below), or null.
    pub below_90_ns: Option<SimTime>,
    /// When it first fell below 50% (0: it started below), or null.
    pub below_50_ns: Option<SimTime>,
    /// Cells that caught fire and that no sensor detected (none in range was alive to
    /// sample it while it burned, or it was put out first).
    pub undetected_cells: u64,
}

/// Coverage over a run: the share now, and the summary's record of it.
#[derive(Debug)]
pub(super) struct Coverage {
    decay: Later,
    /// The positions drawn, held for the run: its world is handed the same table
    /// ([`wsan_world::coverage::shared_positions`]).
    _drawn: std::sync::Arc<Vec<(f64, f64)>>,
    summary: CoverageSummary,
    /// Which cells some sensor detected, row-major.
    detected: Vec<bool>,
}

/// The coverage at the start, found on a thread of its own while the run sets up its world
/// and kernel and runs (it needs nothing of them), and waited for when first asked — the
/// asking thread then finds what is left of it alongside: what it finds does not depend on
/// when, nor on who found which part.
#[derive(Debug)]
enum Later {
    Finding {
        /// The decay being found, once its sensors are laid out.
        pending: Arc<OnceLock<Arc<Pending>>>,
        thread: Option<std::thread::JoinHandle<()>>,
    },
    Found(Box<Decay>),
}

impl Later {
    /// On a thread of its own: the decay of `scenario`'s sensors at `pts`, or, with no
    /// thread to be had, found here and now.
    fn start(scenario: &Scenario, pts: &Arc<Vec<(f64, f64)>>) -> Self {
        let (scn, mine) = (scenario.clone(), pts.clone());
        let pending = Arc::new(OnceLock::new());
        let theirs = pending.clone();
        let thread = std::thread::Builder::new()
            .name("wsan-coverage".into())
            .spawn(move || {
                let laid = theirs.get_or_init(|| Arc::new(Pending::new(&scn, mine)));
                // On every core but the one the run sets up and runs on.
                let helpers = wsan_world::par::threads().saturating_sub(1).max(1);
                std::thread::scope(|sc| {
                    for _ in 1..helpers {
                        sc.spawn(|| laid.help());
                    }
                    laid.help();
                });
            });
        match thread {
            Ok(h) => Later::Finding {
                pending,
                thread: Some(h),
            },
            Err(_) => Later::Found(Box::new(Decay::new(scenario, pts.clone()))),
        }
    }

    fn get(&mut self) -> &mut Decay {
        if let Later::Finding { pending, thread } = self {
            // Help with what is left, if the sensors are laid out (else the thread finds
            // it all), then wait for the run the thread is on.
            if let Some(p) = pending.get() {
                p.help();
            }
            match thread.take().map(|h| h.join()) {
                Some(Ok(())) => {}
                Some(Err(e)) => std::panic::resume_unwind(e),
                None => unreachable!("a coverage being found has its thread"),
            }
            let laid = Arc::get_mut(pending)
                .and_then(OnceLock::take)
                .and_then(|p| Arc::try_unwrap(p).ok());
            let Some(laid) = laid else {
                unreachable!("the thread that laid the sensors out has ended")
            };
            *self = Later::Found(Box::new(laid.finish()));
        }
        match self {
            Later::Found(d) => d,
            Later::Finding { .. } => unreachable!("found above"),
        }
    }
}

impl Coverage {
    /// Coverage of `scenario`'s deployment at the start (found while the run sets up), or
    /// `found` already, where it is the fresh decay of the deployment's sensors.
    pub fn new(scenario: &Scenario, found: Option<&Decay>) -> Self {
        // Drawn here, so that the run's world, drawing the same, is handed these.
        let pts = wsan_world::coverage::shared_positions(scenario);
        let decay = match found.filter(|d| d.is_fresh_for(scenario, &pts)) {
            Some(d) => Later::Found(Box::new(d.clone())),
            None => Later::start(scenario, &pts),
        };
        let mut c = Self {
            summary: CoverageSummary {
                deployment: scenario.deployment.deployment.name().to_string(),
                sensing_range_m: scenario.deployment.sensing_range_m,
                start: f64::NAN,
                end: f64::NAN,
                below_90_ns: None,
                below_50_ns: None,
                undetected_cells: 0,
            },
            decay,
            _drawn: pts,
            detected: vec![false; scenario.grid.len()],
        };
        if let Later::Found(d) = &c.decay {
            let start = d.covered();
            c.summary.began(start);
        }
        c
    }

    /// The decay, the record's start filled in once it is found.
    fn decay(&mut self) -> &mut Decay {
        let fresh = matches!(self.decay, Later::Finding { .. });
        let d = self.decay.get();
        if fresh {
            self.summary.began(d.covered());
        }
        d
    }

    /// Some sensor detected cell `i` (row-major).
    pub fn detected(&mut self, i: usize) {
        self.detected[i] = true;
    }

    /// The summary's record, `cells` the fire at the end.
    pub fn finish(mut self, cells: &[CellFire]) -> CoverageSummary {
        self.decay();
        self.summary.undetected_cells = cells
            .iter()
            .zip(&self.detected)
            .filter(|(f, seen)| f.has_burned() && !**seen)
            .count() as u64;
        self.summary
    }

    /// The share of the domain the live sensors cover now (waits for the start's to be
    /// found, the first time).
    pub fn now(&mut self) -> f64 {
        self.decay().covered()
    }

    /// Sensor `i` died at `t`.
    pub fn die(&mut self, t: SimTime, i: usize) {
        let now = self.decay().die(i);
        let s = &mut self.summary;
        s.end = now;
        if now < 0.9 && s.below_90_ns.is_none() {
            s.below_90_ns = Some(t);
        }
        if now < 0.5 && s.below_50_ns.is_none() {
            s.below_50_ns = Some(t);
        }
    }
}

impl CoverageSummary {
    /// The share covered at the start, `start`, filled in.
    fn began(&mut self, start: f64) {
        (self.start, self.end) = (start, start);
        self.below_90_ns = (start < 0.9).then_some(0);
        self.below_50_ns = (start < 0.5).then_some(0);
    }
}

impl super::SummaryObserver {
    /// [`super::SummaryObserver::new`], the coverage at the start taken from `found` (the
    /// decay of the deployment's sensors as [`Decay::new`] found it, none dead: a trace's
    /// of the same run, [`wsan_world::coverage::Decay::is_fresh_for`]) instead of found a
    /// second time; found as `new` finds it where `found` is not that.
    pub fn with_start(scenario: &Scenario, found: Option<&Decay>) -> Self {
        let coverage = scenario
            .deployment
            .named
            .then(|| Coverage::new(scenario, found));
        Self::built(scenario, coverage)
    }
}
