//! Where a deployment puts its sensors: drawn from the seed where it is random, and
//! shared between those who ask for the same one.

use std::sync::{Arc, Mutex, Weak};

use wsan_model::{Deployment, Scenario};

use super::{domain, DEPLOY};
use crate::rng::Streams;

/// Where the sensors of `scn` stand (metres from the top-left corner, x along the columns),
/// drawn from its seed where the deployment is random.
pub fn positions(scn: &Scenario) -> Vec<(f64, f64)> {
    let (w, h) = domain(scn);
    let l = scn.cell_size_m;
    let (rows, cols) = (scn.grid.rows(), scn.grid.cols());
    match &scn.deployment.deployment {
        Deployment::GridCentre => (0..rows)
            .flat_map(|r| {
                (0..cols).map(move |c| ((f64::from(c) + 0.5) * l, (f64::from(r) + 0.5) * l))
            })
            .collect(),
        Deployment::GridCorners => (0..=rows)
            .flat_map(|r| (0..=cols).map(move |c| (f64::from(c) * l, f64::from(r) * l)))
            .collect(),
        Deployment::Triangular { spacing_m: s } => {
            // Rows s·√3/2 apart, every other one shifted by s/2, the first half a row in.
            let dy = s * 0.75f64.sqrt();
            let mut out = Vec::new();
            let mut j = 0u64;
            loop {
                let y = dy / 2.0 + j as f64 * dy;
                if y > h {
                    break;
                }
                let shift = if j.is_multiple_of(2) { s / 2.0 } else { 0.0 };
                let mut i = 0u64;
                loop {
                    let x = shift + i as f64 * s;
                    if x > w {
                        break;
                    }
                    out.push((x, y));
                    i += 1;
                }
                j += 1;
            }
            out
        }
        Deployment::Uniform { count } => {
            let mut d = Streams::new(scn.seed).stream(DEPLOY, 0, 0);
            by_cell(
                scn,
                (0..*count).map(|_| (d.unit() * w, d.unit() * h)).collect(),
            )
        }
        Deployment::Poisson { density_per_km2 } => {
            // The count of a Poisson process: rate-1 exponential gaps until they pass the
            // mean (exact, in as many draws as sensors).
            let mean = density_per_km2 * w * h / 1e6;
            let mut d = Streams::new(scn.seed).stream(DEPLOY, 1, 0);
            let mut n = 0u64;
            let mut t = -(1.0 - d.unit()).ln();
            while t < mean {
                n += 1;
                t -= (1.0 - d.unit()).ln();
            }
            let mut p = Streams::new(scn.seed).stream(DEPLOY, 2, 0);
            by_cell(scn, (0..n).map(|_| (p.unit() * w, p.unit() * h)).collect())
        }
        Deployment::File { positions, .. } => positions.clone(),
    }
}

/// Sensors dropped at random, numbered by the cell they stand in (row-major) and in the
/// order they were drawn within a cell: neighbours get nearby numbers, so what a run keeps
/// a sensor is near its neighbours' in memory.
fn by_cell(scn: &Scenario, drawn: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    let (l, rows, cols) = (scn.cell_size_m, scn.grid.rows(), scn.grid.cols());
    let cell = |p| crate::stands_in(p, l, rows, cols) as usize;
    // A counting sort: each cell's first place, then each sensor to its cell's next.
    let mut next = crate::lists::starts(scn.grid.len(), drawn.iter().map(|&p| cell(p)));
    let mut out = vec![(0.0, 0.0); drawn.len()];
    for &p in &drawn {
        let at = &mut next[cell(p)];
        out[*at as usize] = p;
        *at += 1;
    }
    out
}

/// [`positions`], shared: a deployment drawn once is handed again to whoever asks for the
/// same one while someone holds it (a run's summary and its world), instead of drawn and
/// kept twice. What is handed out depends on the scenario alone.
pub fn shared_positions(scn: &Scenario) -> Arc<Vec<(f64, f64)>> {
    type Drawn = (u64, u32, u32, u64, Deployment, Weak<Vec<(f64, f64)>>);
    // A few recent deployments (runs of a batch draw theirs side by side).
    static DRAWN: Mutex<Vec<Drawn>> = Mutex::new(Vec::new());
    if matches!(scn.deployment.deployment, Deployment::File { .. }) {
        // Already in the scenario: not kept a third time.
        return Arc::new(positions(scn));
    }
    let key = (
        scn.seed,
        scn.grid.rows(),
        scn.grid.cols(),
        scn.cell_size_m.to_bits(),
    );
    let same = |d: &Drawn| (d.0, d.1, d.2, d.3) == key && d.4 == scn.deployment.deployment;
    if let Ok(drawn) = DRAWN.lock() {
        if let Some(p) = drawn.iter().find(|d| same(d)).and_then(|d| d.5.upgrade()) {
            return p;
        }
    }
    let p = Arc::new(positions(scn));
    if let Ok(mut drawn) = DRAWN.lock() {
        drawn.retain(|d| d.5.strong_count() > 0 && !same(d));
        if drawn.len() >= 8 {
            drawn.remove(0);
        }
        let d = scn.deployment.deployment.clone();
        drawn.push((key.0, key.1, key.2, key.3, d, Arc::downgrade(&p)));
    }
    p
}
