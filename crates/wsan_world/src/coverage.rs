//! Where a scenario's sensors stand ([`positions`]) and how well their sensing discs cover
//! the domain ([`coverage`]): the paper's section 3.1.
//!
//! The share covered at least once is exact ([`Decay`]): each point of the union of the
//! discs is covered by its nearest sensor's disc (they are all of radius r), so the union is
//! the discs each cut to its sensor's Voronoi cell, and a disc's part is found from its
//! neighbours within 2r alone, in closed form.
//!
//! The shares covered at least twice and three times, and the holes, are measured by scan
//! lines: the domain is cut into horizontal strips `h = r / 32` high and, on each strip's
//! middle line, every disc that crosses it covers an exact interval; a sweep over the
//! intervals' ends gives the stretches covered by 0, 1, 2 and 3 or more discs. Each end
//! stands for its disc's circle across the whole strip (a disc's caps above its first line
//! and below its last go with those lines), so a stretch's area is the exact integral of
//! its width while its ends stay on their circles: the scan is exact for discs that do not
//! cross, and where they do the errors stay within 0.1% of the domain (a test: at most
//! 0.06% on lattices, where they line up worst; a few millionths on random deployments).
//! Holes are the lines' uncovered stretches, each joined to the ones on the line before
//! that it overlaps or that run along the same circle beside it, unless what bounds them
//! (two circles, or a circle and the window's side) meets between the lines and so pinches
//! the ground shut there: discs that only touch part holes, a passage however narrow or
//! slanted joins them, and the window's top and bottom sides are lines of their own. What
//! no line sees is ground wholly between two of them: a hole that small is missed, and so
//! is a passage that runs wholly between two lines under the caps of discs that reach
//! neither (the README gives the count against an exact reference). The
//! lines go in a fixed number of bands, scanned on as many threads as there are cores and
//! summed in order, so the result does not depend on the machine. Where the sensors crowd,
//! the discs lying wholly within ground three others are sure to cover are left out of the
//! scan first, that ground standing in for them: they change no depth it counts.

use wsan_model::Scenario;

use crate::rng::Purpose;

/// Sensor positions drawn per seed (`uniform`, `poisson`).
pub const DEPLOY: Purpose = Purpose::numbered(13);

/// Strips per sensing radius.
pub const STRIPS_PER_R: f64 = 32.0;

/// The domain's width and height, metres.
pub fn domain(scn: &Scenario) -> (f64, f64) {
    (
        f64::from(scn.grid.cols()) * scn.cell_size_m,
        f64::from(scn.grid.rows()) * scn.cell_size_m,
    )
}

/// How well a deployment covers the domain.
#[derive(Clone, Debug, PartialEq)]
pub struct Coverage {
    /// Sensors.
    pub sensors: u64,
    /// The share of the domain within range of at least 1, 2 and 3 sensors.
    pub covered_k: [f64; 3],
    /// The uncovered area per cell, m².
    pub uncovered_per_cell_m2: f64,
    /// The same in units of r².
    pub uncovered_per_cell_r2: f64,
    /// Connected uncovered regions.
    pub holes: u64,
    /// The largest one's area, m² (0 without holes).
    pub largest_hole_m2: f64,
    /// Sensors with no radio path to a corner node.
    pub disconnected_sensors: u64,
}

/// The share of the window `[x0, x1] × [y0, y1]` within `r` of at least 1 (exactly, as
/// [`Decay`] has it), 2 and 3 (by the scan) of `pts`.
pub fn covered_in(pts: &[(f64, f64)], r: f64, window: (f64, f64, f64, f64)) -> [f64; 3] {
    let threads = crate::par::threads();
    let (one, crowd) = {
        let exact = Decay::within(std::sync::Arc::new(pts.to_vec()), r, window, threads);
        (exact.covered(), exact.crowds())
    };
    let s = scan_strips(pts, r, window, (threads, BANDS), STRIPS_PER_R, crowd);
    [
        one,
        (s.covered[1] / s.area).min(one),
        (s.covered[2] / s.area).min(one),
    ]
}

/// Coverage of the domain by the sensors of `scn` at `pts`, with their radio graph
/// (`radio.range_m`) for the sensors that reach no corner node.
pub fn coverage(scn: &Scenario, pts: &[(f64, f64)]) -> Coverage {
    let (w, h) = domain(scn);
    let r = scn.deployment.sensing_range_m;
    // The exact share, and whether the sensors crowd, found first and the parts let go
    // before the scan, which needs its own copy of the positions.
    let (one, covered_m2, crowd) = {
        let exact = Decay::new(scn, pts.to_vec());
        (exact.covered(), exact.covered_m2(), exact.crowds())
    };
    let s = scan_crowded(pts, r, (0.0, 0.0, w, h), crowd);
    let holes = &s.holes;
    let roots: Vec<f64> = (0..holes.parent.len())
        .filter(|&i| holes.parent[i] == i)
        .map(|i| holes.area[i])
        .collect();
    let cells = f64::from(scn.grid.rows()) * f64::from(scn.grid.cols());
    let uncovered = (s.area - covered_m2).max(0.0);
    Coverage {
        sensors: pts.len() as u64,
        covered_k: [
            one,
            (s.covered[1] / s.area).min(one),
            (s.covered[2] / s.area).min(one),
        ],
        uncovered_per_cell_m2: uncovered / cells,
        uncovered_per_cell_r2: uncovered / cells / (r * r),
        holes: roots.len() as u64,
        largest_hole_m2: roots.iter().copied().fold(0.0, f64::max),
        disconnected_sensors: disconnected(scn, pts, w, h),
    }
}

/// Sensors with no radio path (hops of at most `radio.range_m`) to a corner node at the
/// domain's corners: a search over the radio graph's spatial hash, each sensor's neighbours
/// found as it is reached (the graph itself, [`crate::RadioGraph`], is not kept).
fn disconnected(scn: &Scenario, pts: &[(f64, f64)], w: f64, h: f64) -> u64 {
    if !scn.radio.enabled {
        return pts.len() as u64;
    }
    let near = crate::radio_graph::Near::new(pts, scn.radio.range_m, (w, h), Some(scn.cell_size_m));
    // By place in the hash's bucket order, so the search reads neighbouring buckets.
    let mut cut = vec![true; near.len()];
    let mut stack: Vec<usize> = Vec::new();
    for q in [(0.0, 0.0), (w, 0.0), (0.0, h), (w, h)] {
        near.each(q, |m| {
            if std::mem::take(&mut cut[m]) {
                stack.push(m);
            }
        });
    }
    let mut room = Vec::new();
    while let Some(m) = stack.pop() {
        for &k in near.around(m, &mut room) {
            if std::mem::take(&mut cut[k as usize]) {
                stack.push(k as usize);
            }
        }
    }
    cut.iter().filter(|c| **c).count() as u64
}

mod clip;
mod decay;
mod deep;
mod deploy;
mod holes;
mod scan;
pub use decay::{Decay, Pending};
pub use deploy::{positions, shared_positions};
#[cfg(test)]
use scan::{band_cuts, lines_of, scan, scan_on, Scan};
use scan::{scan_crowded, scan_strips, BANDS};

#[cfg(test)]
mod tests;
