//! The summary's `coverage`: the share of the domain live sensors cover, as they die, and
//! the cells no sensor detected.

use serde::{Deserialize, Serialize};
use wsan_model::{Scenario, SimTime};
use wsan_world::coverage::Decay;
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
    decay: Decay,
    summary: CoverageSummary,
    /// Which cells some sensor detected, row-major.
    detected: Vec<bool>,
}

impl Coverage {
    /// Coverage of `scenario`'s deployment at the start.
    pub fn new(scenario: &Scenario) -> Self {
        let decay = Decay::new(scenario, wsan_world::coverage::positions(scenario));
        let start = decay.covered();
        let below = |share: f64| (start < share).then_some(0);
        Self {
            summary: CoverageSummary {
                deployment: scenario.deployment.deployment.name().to_string(),
                sensing_range_m: scenario.deployment.sensing_range_m,
                start,
                end: start,
                below_90_ns: below(0.9),
                below_50_ns: below(0.5),
                undetected_cells: 0,
            },
            decay,
            detected: vec![false; scenario.grid.len()],
        }
    }

    /// Some sensor detected cell `i` (row-major).
    pub fn detected(&mut self, i: usize) {
        self.detected[i] = true;
    }

    /// The summary's record, `cells` the fire at the end.
    pub fn finish(mut self, cells: &[CellFire]) -> CoverageSummary {
        self.summary.undetected_cells = cells
            .iter()
            .zip(&self.detected)
            .filter(|(f, seen)| f.has_burned() && !**seen)
            .count() as u64;
        self.summary
    }

    /// Sensor `i` died at `t`.
    pub fn die(&mut self, t: SimTime, i: usize) {
        let now = self.decay.die(i);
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
