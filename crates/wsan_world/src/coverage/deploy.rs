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
        Deployment::Uniform { count } => by_cell(scn, dropped(scn, 0, *count, (w, h))),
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
            by_cell(scn, dropped(scn, 2, n, (w, h)))
        }
        Deployment::File { positions, .. } => positions.clone(),
    }
}

/// `n` sensors dropped uniformly over `w` × `h` from the deployment's stream `id`: sensor
/// `i` at (the stream's draw 2i · w, draw 2i + 1 · h). Drawn in parts, each from its own
/// place in the stream (on as many threads as there are parts to go round), the same
/// whatever the threads.
fn dropped(scn: &Scenario, id: u64, n: u64, (w, h): (f64, f64)) -> Vec<(f64, f64)> {
    let n = usize::try_from(n).expect("a deployment's count fits in memory");
    let mut out = vec![(0.0, 0.0); n];
    let parts = parts(n);
    let cuts: Vec<usize> = (0..=parts).map(|k| k * n / parts).collect();
    let start = Streams::new(scn.seed).stream(DEPLOY, id, 0);
    crate::par::fill(&mut out, &cuts, crate::par::threads(), |k, part| {
        let mut d = start.clone();
        d.skip(2 * cuts[k] as u64);
        for p in part {
            *p = (d.unit() * w, d.unit() * h);
        }
    });
    out
}

/// How many parts a task over `n` sensors is cut into: one for a few, so that a small
/// deployment starts no thread.
fn parts(n: usize) -> usize {
    if n < 1 << 16 {
        1
    } else {
        8
    }
}

/// Sensors dropped at random, numbered by the cell they stand in (row-major) and in the
/// order they were drawn within a cell: neighbours get nearby numbers, so what a run keeps
/// a sensor is near its neighbours' in memory.
///
/// Two stable counting sorts over small tables rather than one over every cell: by row,
/// then each row by column, the rows shared out over threads.
fn by_cell(scn: &Scenario, mut drawn: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    let (l, rows, cols) = (scn.cell_size_m, scn.grid.rows(), scn.grid.cols());
    // Which row and column a sensor stands in, as `crate::stands_in` has it.
    let at = |v: f64, n: u32| crate::lists::along(v, l, n as usize);
    let row_start = crate::lists::starts(rows as usize, drawn.iter().map(|p| at(p.1, rows)));
    let mut next = row_start.clone();
    let mut by_row = vec![(0.0, 0.0); drawn.len()];
    for &p in &drawn {
        let slot = &mut next[at(p.1, rows)];
        by_row[*slot as usize] = p;
        *slot += 1;
    }
    // Rows in parts of about equal sensors, each part a run of whole rows of the output.
    let n = drawn.len();
    let parts = parts(n);
    let mut first_rows = vec![0usize];
    for k in 1..parts {
        let want = (k * n / parts) as u32;
        let r = row_start.partition_point(|&s| s < want).min(rows as usize);
        first_rows.push(r.max(*first_rows.last().unwrap_or(&0)));
    }
    first_rows.push(rows as usize);
    let cuts: Vec<usize> = first_rows.iter().map(|&r| row_start[r] as usize).collect();
    crate::par::fill(&mut drawn, &cuts, crate::par::threads(), |k, part| {
        let mut count = vec![0u32; cols as usize + 1];
        let base = cuts[k];
        for r in first_rows[k]..first_rows[k + 1] {
            let (a, b) = (row_start[r] as usize, row_start[r + 1] as usize);
            let row = &by_row[a..b];
            count.fill(0);
            for p in row {
                count[at(p.0, cols) + 1] += 1;
            }
            for c in 0..cols as usize {
                count[c + 1] += count[c];
            }
            let out = &mut part[a - base..b - base];
            for &p in row {
                let slot = &mut count[at(p.0, cols)];
                out[*slot as usize] = p;
                *slot += 1;
            }
        }
    });
    drawn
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
