//! What the CLI prints: JSON objects and readable text.

use std::fmt::Write;

use serde_json::json;
use wsan_kernel::Summary;
use wsan_model::{time::ns_to_seconds, Cell, Grid, Scenario};
use wsan_plan::{Failure, Plan};

fn round6(x: f64) -> f64 {
    (x * 1e6).round() / 1e6
}

/// The SPEC §5 `plan --json` object (plus `detail`, a readable failure).
pub fn plan_json(p: &Plan) -> String {
    let cells = |v: &[Cell]| v.iter().map(|c| [c.row, c.col]).collect::<Vec<_>>();
    let mut o = json!({
        "planner": p.planner,
        "from": [p.from.row, p.from.col],
        "to": [p.to.row, p.to.col],
        "path": cells(&p.path),
        "moves": p.moves(),
        "length": round6(p.length()),
        "reached": p.reached,
        "failure": p.failure.as_ref().map(Failure::name),
    });
    if let Some(f) = &p.failure {
        o["detail"] = json!(f.to_string());
        if let Failure::Livelock { cycle } = f {
            o["cycle"] = json!(cells(cycle));
        }
    }
    o.to_string()
}

/// An ASCII picture of the grid around the path, then the figures.
pub fn plan_text(grid: &Grid, p: &Plan) -> String {
    let mut s = String::new();
    let (mut r0, mut r1, mut c0, mut c1) = (
        p.from.row.min(p.to.row),
        p.from.row.max(p.to.row),
        p.from.col.min(p.to.col),
        p.from.col.max(p.to.col),
    );
    for c in &p.path {
        r0 = r0.min(c.row);
        r1 = r1.max(c.row);
        c0 = c0.min(c.col);
        c1 = c1.max(c.col);
    }
    const MAX: u32 = 100;
    let pad = 2;
    let (r0, r1) = (r0.saturating_sub(pad).max(1), (r1 + pad).min(grid.rows()));
    let (c0, c1) = (c0.saturating_sub(pad).max(1), (c1 + pad).min(grid.cols()));
    let (r1, c1) = (r1.min(r0 + MAX - 1), c1.min(c0 + MAX - 1));
    let full = (r0, r1, c0, c1) == (1, grid.rows(), 1, grid.cols());
    if !full {
        let _ = writeln!(
            s,
            "rows {r0}..{r1}, cols {c0}..{c1} of {} x {}",
            grid.rows(),
            grid.cols()
        );
    }
    let on_path: std::collections::BTreeSet<Cell> = p.path.iter().copied().collect();
    for r in r0..=r1 {
        for c in c0..=c1 {
            let cell = Cell::new(r, c);
            let ch = if cell == p.from {
                'A'
            } else if cell == p.to {
                'F'
            } else if grid.is_blocked(cell) {
                '#'
            } else if on_path.contains(&cell) {
                '*'
            } else {
                '.'
            };
            s.push(ch);
        }
        s.push('\n');
    }
    let _ = writeln!(s, "A start {}  F goal {}  # obstacle  * path", p.from, p.to);
    let _ = writeln!(
        s,
        "planner {}: {} moves, length {:.6}, {}",
        p.planner,
        p.moves(),
        p.length(),
        match &p.failure {
            None => "reached".to_string(),
            Some(f) => format!("not reached: {f}"),
        }
    );
    s
}

/// The `run --json` object.
pub fn summary_json(s: &Summary) -> String {
    serde_json::to_string(s).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
}

fn secs(t: u64) -> String {
    format!("{:.3} s", ns_to_seconds(t))
}

/// A readable summary.
pub fn summary_text(scn: &Scenario, s: &Summary) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "wsan run: {} x {} grid, {} obstacles, seed {}",
        s.grid.rows,
        s.grid.cols,
        scn.grid.obstacle_count(),
        s.seed
    );
    let f = &s.fire;
    let ign: Vec<String> = f
        .ignitions
        .iter()
        .map(|i| format!("{} at {}", i.cell, secs(i.time_ns)))
        .collect();
    let _ = writeln!(
        o,
        "fire:      ignitions {}",
        if ign.is_empty() {
            "none".into()
        } else {
            ign.join(", ")
        }
    );
    let _ = writeln!(
        o,
        "           {} cells burned ({} burned out, {} extinguished, {} still burning)",
        f.burned_cells, f.burned_out_cells, f.extinguished_cells, f.burning_at_end
    );
    if let Some(e) = f.extent {
        let _ = writeln!(
            o,
            "           extent rows {}..{}, cols {}..{}",
            e.min_row, e.max_row, e.min_col, e.max_col
        );
    }
    match s.first_detection {
        Some(d) => {
            let _ = writeln!(
                o,
                "detection: first by the sensor of {} at {}",
                d.cell,
                secs(d.time_ns)
            );
        }
        None => {
            let _ = writeln!(o, "detection: none");
        }
    }
    let a = &s.alarms;
    let _ = writeln!(
        o,
        "alarms:    {} detections, {} alarms raised, {} reached a corner, {} reached an actor",
        a.detections, a.raised, a.reached_corner, a.reached_actor
    );
    if !a.undelivered.is_empty() {
        let cells: Vec<String> = a.undelivered.iter().take(10).map(Cell::to_string).collect();
        let more = if a.undelivered.len() > 10 {
            format!(" and {} more", a.undelivered.len() - 10)
        } else {
            String::new()
        };
        let _ = writeln!(
            o,
            "           alarms that never reached a corner: {}{more}",
            cells.join(", ")
        );
    }
    if !a.isolated_corners.is_empty() {
        let names = ["top-left", "top-right", "bottom-left", "bottom-right"];
        let v: Vec<&str> = a
            .isolated_corners
            .iter()
            .map(|k| names[*k as usize])
            .collect();
        let _ = writeln!(
            o,
            "           isolated corners (every sensor in range dead): {}",
            v.join(", ")
        );
    }
    if let Some(t) = s.alarm_at_actor_ns {
        let _ = writeln!(o, "           first alarm at an actor at {}", secs(t));
    }
    let m = &s.messages;
    let _ = writeln!(
        o,
        "radio:     {} sent, {} delivered ({} duplicates), {} lost; {} sensors died",
        m.sent, m.delivered, m.duplicates, m.lost, s.sensors_dead
    );
    for act in &s.actors {
        let _ = writeln!(
            o,
            "actor {}:   {} from {}: {} moves, length {:.6} cells, {}",
            act.id,
            act.planner,
            act.start,
            act.moves,
            act.length,
            match &act.failure {
                None => "every plan reached its goal".to_string(),
                Some(f) => format!("plan failed: {f}"),
            }
        );
        for e in &act.extinguished {
            let _ = writeln!(
                o,
                "           extinguished {} at {}",
                e.cell,
                secs(e.time_ns)
            );
        }
        if let Some(t) = act.returned_ns {
            let _ = writeln!(o, "           back at {} at {}", act.start, secs(t));
        }
    }
    let _ = writeln!(
        o,
        "end:       {}{}",
        secs(s.end_ns),
        if s.cut_short {
            " (stopped by run.until_s)"
        } else {
            ""
        }
    );
    o
}
