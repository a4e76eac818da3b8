//! What the CLI prints: JSON objects and readable text.

use std::fmt::Write;

use serde_json::json;
use wsan_kernel::Summary;
use wsan_model::text::{count, oneline};
use wsan_model::{time::ns_to_seconds, Cell, Grid, Scenario};
use wsan_plan::{Failure, Plan};

fn round6(x: f64) -> f64 {
    (x * 1e6).round() / 1e6
}

/// The `plan --json` object (plus `detail`, a readable failure).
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

/// The widest picture `plan` draws, in characters.
const PICTURE: u32 = 100;

/// An ASCII picture of the grid around the path, then the figures. It always shows the
/// start, the goal and the whole path: the path's bounding box with a margin, and when that
/// is wider than [`PICTURE`] characters, one character per square block of cells.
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
    let pad = 2;
    let (r0, r1) = (r0.saturating_sub(pad).max(1), (r1 + pad).min(grid.rows()));
    let (c0, c1) = (c0.saturating_sub(pad).max(1), (c1 + pad).min(grid.cols()));
    let block = (r1 - r0 + 1).max(c1 - c0 + 1).div_ceil(PICTURE).max(1);
    let full = (r0, r1, c0, c1) == (1, grid.rows(), 1, grid.cols());
    if !full || block > 1 {
        let _ = write!(
            s,
            "rows {r0}..{r1}, cols {c0}..{c1} of {} x {}",
            grid.rows(),
            grid.cols()
        );
        if block > 1 {
            let _ = write!(s, "; one character is {block} x {block} cells");
        }
        s.push('\n');
    }
    // Every cell the path passes: its cells, and along a longer (any-angle) segment every
    // cell the segment enters.
    let mut on_path: std::collections::BTreeSet<Cell> = p.path.iter().copied().collect();
    for w in p.path.windows(2) {
        if !wsan_plan::is_step(w[0], w[1]) {
            on_path.extend(
                wsan_plan::theta::crossings(w[0], w[1])
                    .into_iter()
                    .map(|x| x.0),
            );
        }
    }
    let mut r = r0;
    while r <= r1 {
        let mut c = c0;
        while c <= c1 {
            // What a block shows, most telling first: the start, the goal, the path, then
            // obstacles (when most of the block is blocked).
            let cells = (r..(r + block).min(r1 + 1))
                .flat_map(|rr| (c..(c + block).min(c1 + 1)).map(move |cc| Cell::new(rr, cc)));
            let (mut start, mut goal, mut path, mut blocked, mut n) = (false, false, false, 0, 0);
            for cell in cells {
                start |= cell == p.from;
                goal |= cell == p.to;
                path |= on_path.contains(&cell);
                blocked += u32::from(grid.is_blocked(cell));
                n += 1;
            }
            s.push(if start {
                'A'
            } else if goal {
                'F'
            } else if path {
                '*'
            } else if 2 * blocked > n || (block == 1 && blocked > 0) {
                '#'
            } else {
                '.'
            });
            c += block;
        }
        s.push('\n');
        r += block;
    }
    let _ = writeln!(s, "A start {}  F goal {}  # obstacle  * path", p.from, p.to);
    let _ = writeln!(
        s,
        "planner {}: {}, length {:.6}, {}",
        p.planner,
        count(p.moves() as u64, "move", "moves"),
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
/// The run summary in words; `detail` (`-v`) lists every cell put out however many.
pub fn summary_text(scn: &Scenario, s: &Summary, detail: bool) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "wsan run: {} x {} grid, {}{}, seed {}",
        s.grid.rows,
        s.grid.cols,
        count(scn.grid.obstacle_count() as u64, "obstacle", "obstacles"),
        if s.grid.changes > 0 {
            format!(
                ", {}",
                count(s.grid.changes, "cell changed", "cells changed")
            )
        } else {
            String::new()
        },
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
        "           {} burned ({} burned out, {} extinguished, {} still burning)",
        count(f.burned_cells, "cell", "cells"),
        f.burned_out_cells,
        f.extinguished_cells,
        f.burning_at_end
    );
    if let Some(e) = f.extent {
        let _ = writeln!(
            o,
            "           extent rows {}..{}, cols {}..{}",
            e.min_row, e.max_row, e.min_col, e.max_col
        );
    }
    match s.first_detection {
        // The cell's own sensor, unless the scenario names its deployment or range (then
        // the first may be another's, or one that stands anywhere).
        Some(d) if s.coverage.is_none() => {
            let _ = writeln!(
                o,
                "detection: first by the sensor of {} at {}",
                d.cell,
                secs(d.time_ns)
            );
        }
        Some(d) => {
            let _ = writeln!(
                o,
                "detection: first of {} burning, at {}",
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
        "alarms:    {}, {} raised, {} reached a corner, {} reached an actor",
        count(a.detections, "detection", "detections"),
        count(a.raised, "alarm", "alarms"),
        a.reached_corner,
        a.reached_actor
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
            "           isolated corners (no live sensor in range): {}",
            v.join(", ")
        );
    }
    if let Some(t) = s.alarm_at_actor_ns {
        let _ = writeln!(o, "           first alarm at an actor at {}", secs(t));
    }
    let m = &s.messages;
    let _ = writeln!(
        o,
        "radio:     {} sent, {} delivered ({} duplicates), {} lost; {} died{}",
        m.sent,
        m.delivered,
        m.duplicates,
        m.lost,
        count(s.sensors_dead, "sensor", "sensors"),
        if s.energy.is_some() {
            " in the fire"
        } else {
            ""
        }
    );
    if let Some(e) = &s.energy {
        energy_text(&mut o, e);
    }
    if let Some(c) = &s.coverage {
        coverage_text(&mut o, c);
    }
    // A fleet (or one actor with water or a breakdown) gets its dispatch in words too.
    let fleet = s.actors.len() > 1
        || s.fleet.policy != "nearest-start"
        || scn
            .actors
            .iter()
            .any(|a| a.water_cells.is_some() || a.breaks_down_at_ns.is_some());
    if fleet {
        let d = &s.fleet.dispatch;
        let _ = writeln!(
            o,
            "fleet:     {} dispatch: {} ({} taken from another actor){}; {}",
            s.fleet.policy,
            count(d.assignments, "assignment", "assignments"),
            d.reassignments,
            if d.bids_sent > 0 {
                format!(
                    ", {} ({} lost)",
                    count(d.bids_sent, "bid", "bids"),
                    d.bids_lost
                )
            } else {
                String::new()
            },
            match s.fleet.all_out_ns {
                Some(t) => format!("every fire out at {}", secs(t)),
                None if s.fire.burned_cells == 0 => "no fire".to_string(),
                None => "fire still burning at the end".to_string(),
            }
        );
    }
    if !s.fleet.unserved.is_empty() {
        let shown: Vec<String> = s
            .fleet
            .unserved
            .iter()
            .take(LISTED)
            .map(|u| format!("{} ({})", u.cell, u.reason))
            .collect();
        let more = s.fleet.unserved.len().saturating_sub(LISTED);
        let _ = writeln!(
            o,
            "unserved:  {} heard but never given to an actor: {}{}",
            count(s.fleet.unserved.len() as u64, "fire", "fires"),
            shown.join(", "),
            if more > 0 {
                format!(" and {more} more")
            } else {
                String::new()
            }
        );
    }
    if s.fleet.unheard_cells > 0 {
        let _ = writeln!(
            o,
            "unheard:   {} of the {} that burned raised no alarm an actor heard ({}), so no actor learned of {}",
            count(s.fleet.unheard_cells, "cell", "cells"),
            count(s.fire.burned_cells, "cell", "cells"),
            unheard_because(scn, s),
            if s.fleet.unheard_cells == 1 { "it" } else { "them" }
        );
    }
    for act in &s.actors {
        let plans = match (&act.failure, act.plans) {
            (Some(f), _) => format!(
                "a plan {} failed: {f}{}",
                match act.failure_goal.as_deref() {
                    Some("home") => "home",
                    Some("refill") => "to refill",
                    _ => "to a fire",
                },
                match act.failure_reason.as_deref() {
                    Some("blocked") => " (re-made when its path was blocked)",
                    Some("shorter") => " (re-made when a cell came free)",
                    _ => "",
                }
            ),
            (None, 0) => "no plan made".to_string(),
            (None, 1) => "its plan reached its goal".to_string(),
            (None, _) => format!("all {} plans reached their goals", act.plans),
        };
        let _ = writeln!(
            o,
            "actor {}:   {} from {}: {}, length {:.6} cells, {}",
            act.id,
            act.planner,
            act.start,
            count(act.moves, "move", "moves"),
            act.length,
            plans
        );
        if s.grid.changes > 0 || act.replans > 0 {
            let _ = writeln!(
                o,
                "           {}, {} expanded{}",
                count(act.replans, "re-plan", "re-plans"),
                count(act.expanded, "search node", "search nodes"),
                if act.blocked_steps > 0 {
                    format!(
                        ", {}",
                        count(act.blocked_steps, "blocked step", "blocked steps")
                    )
                } else {
                    String::new()
                }
            );
        }
        if fleet {
            let _ = writeln!(
                o,
                "           {}, {} put out, {}, {:.1} m walked, busy {}{}",
                count(act.tasks, "fire given", "fires given"),
                count(act.cells_put_out, "cell", "cells"),
                count(act.refills, "refill", "refills"),
                act.distance_m,
                secs(act.busy_ns),
                act.broke_down_ns
                    .map(|t| format!("; broke down at {}", secs(t)))
                    .unwrap_or_default()
            );
        }
        // Totals first: each cell put out has its own line only when they are few, or
        // with -v.
        match act.extinguished.as_slice() {
            [] => {}
            list if detail || list.len() <= LISTED => {
                for e in list {
                    let _ = writeln!(
                        o,
                        "           extinguished {} at {}",
                        e.cell,
                        secs(e.time_ns)
                    );
                }
            }
            [first, .., last] => {
                let _ = writeln!(
                    o,
                    "           extinguished {}, the first at {} ({}), the last at {} ({}); -v lists them",
                    count(act.extinguished.len() as u64, "cell", "cells"),
                    secs(first.time_ns),
                    first.cell,
                    secs(last.time_ns),
                    last.cell
                );
            }
            [_] => {}
        }
        match act.returned_ns {
            Some(t) => {
                let _ = writeln!(o, "           back at {} at {}", act.start, secs(t));
            }
            None => {
                if let Some(at) = act.path.last().filter(|c| **c != act.start) {
                    let _ = writeln!(o, "           away from home at the end, at {at}");
                }
            }
        }
    }
    let _ = writeln!(
        o,
        "end:       {}{}",
        secs(s.end_ns),
        match (&s.stopped_by, s.cut_short) {
            (Some(w), _) => format!(" (stopped by run.stop_when = \"{w}\")"),
            (None, true) => " (stopped by run.until_s)".to_string(),
            (None, false) => String::new(),
        }
    );
    oneline_lines(&o)
}

/// Coverage over the run in words.
fn coverage_text(o: &mut String, c: &wsan_kernel::CoverageSummary) {
    let when = |t: Option<u64>| match t {
        Some(0) => "from the start".to_string(),
        Some(t) => format!("at {}", secs(t)),
        None => "never".to_string(),
    };
    let _ = writeln!(
        o,
        "coverage:  {} with r = {} m: {:.2}% of the domain at the start, {:.2}% at the end; below 90% {}, below 50% {}",
        c.deployment,
        c.sensing_range_m,
        100.0 * c.start,
        100.0 * c.end,
        when(c.below_90_ns),
        when(c.below_50_ns)
    );
}

/// The energy account in words: what was spent, what is left, the milestones, the reports.
fn energy_text(o: &mut String, e: &wsan_kernel::EnergySummary) {
    let j = |x: f64| format!("{x:.6} J");
    let sp = &e.spent_j;
    let _ = writeln!(
        o,
        "energy:    {}: {} spent (transmit {}, receive {}, samples {}, idle {})",
        e.model,
        j(sp.total),
        j(sp.transmit),
        j(sp.receive),
        j(sp.sample),
        j(sp.idle)
    );
    if let Some(r) = e.remaining_j {
        let _ = writeln!(
            o,
            "           battery left {} to {}, mean {}; {} died of their battery{}",
            j(r.min),
            j(r.max),
            j(r.mean),
            count(e.dead.battery, "sensor", "sensors"),
            match e.corners_dead {
                0 => String::new(),
                n => format!(
                    ", and {} of theirs",
                    count(n, "corner node", "corner nodes")
                ),
            }
        );
    }
    let when = |t: Option<u64>| t.map_or("never".to_string(), |t| format!("at {}", secs(t)));
    let where_ = match e.first_dead.as_slice() {
        [] => String::new(),
        cells => {
            let shown: Vec<String> = cells.iter().take(LISTED).map(Cell::to_string).collect();
            let more = cells.len().saturating_sub(LISTED);
            format!(
                " ({}{})",
                shown.join(", "),
                if more > 0 {
                    format!(" and {more} more")
                } else {
                    String::new()
                }
            )
        }
    };
    let _ = writeln!(
        o,
        "           first death {}{where_}, half dead {}, partitioned {}",
        when(e.first_death_ns),
        when(e.half_dead_ns),
        when(e.partitioned_ns)
    );
    let r = &e.reports;
    if r.sent > 0 {
        let _ = writeln!(
            o,
            "           reports: {} sent, {} delivered, {} lost, {} unreachable, {} in flight",
            r.sent, r.delivered, r.lost, r.unreachable, r.in_flight
        );
    }
}

/// Every line of `text` with its control characters escaped (the newlines kept).
fn oneline_lines(text: &str) -> String {
    text.lines().map(|l| oneline(l) + "\n").collect()
}

/// How many cells a line of the readable summary names before it says how many more.
const LISTED: usize = 5;

/// A picture error in the words of the command line: settings as its flags.
pub fn view_error(e: &wsan_view::ViewError) -> String {
    use wsan_view::{Format, Setting, ViewError as E};
    let flag = |s: Setting| match s {
        Setting::MaxFrames => "--max-frames".to_string(),
        s => format!("--{}", s.name()),
    };
    let secs = |ns: u64| ns as f64 / 1e9;
    match e {
        E::Extension { path, allowed } => format!(
            "--out '{}' has no picture extension this command writes (expected {})",
            oneline(&path.display().to_string()),
            Format::names(allowed)
        ),
        E::Size { size, min, max } => format!("--size {size} (expected {min} to {max} pixels)"),
        E::AfterEnd { at_ns, end_ns } => format!(
            "--at {} s is after the end of the run ({:.3} s)",
            secs(*at_ns),
            secs(*end_ns)
        ),
        E::NoInterval => "--every 0 (expected a frame interval above 0 seconds)".into(),
        E::TooManyFrames {
            every_ns,
            frames,
            end_ns,
            max_frames,
        } => format!(
            "--every {} s needs {frames} frames for this {:.3} s run (expected at most --max-frames {max_frames}); raise --every or --max-frames",
            secs(*every_ns),
            secs(*end_ns)
        ),
        E::TooManyActors { frames, actors, max } => format!(
            "{frames} frames of {actors} actors would draw {} actors (expected at most {max}, about a minute); draw fewer frames with --max-frames {} or a longer --every, or one instant as a PNG with --at",
            frames * actors,
            max / (*actors).max(1)
        ),
        E::NoEnergy { .. } => "--layer energy: the trace has no energy frames (expected a trace of a run with an [energy] model)".into(),
        E::NoSensing => "--layer: the trace's scenario gives no sensors to draw where they stand (expected a trace of a wsan run)".into(),
        E::SensorsNotCells { sensors, cells } => format!(
            "--layer: the scenario deploys {sensors} sensors, not the trace's {cells} (expected the trace's own scenario)"
        ),
        E::Speedup(x) => format!("--speedup {x} (expected a number above 0)"),
        E::FrameTooShort { delay_ms, speedup } => format!(
            "each frame would show for {delay_ms:.1} ms at --speedup {speedup} (expected at least 20 ms, the shortest delay GIF viewers honour); lower --speedup or raise --every"
        ),
        E::FrameTooLong { delay_s, speedup } => format!(
            "each frame would show for {delay_s:.0} s at --speedup {speedup} (expected at most 655 s); raise --speedup"
        ),
        E::NoColumn {
            setting,
            name,
            table,
            near,
            columns,
        } => format!(
            "{} '{}' is not a column of {table}{} (expected one of: {})",
            flag(*setting),
            oneline(name),
            near.as_ref()
                .map_or(String::new(), |n| format!("; did you mean '{n}'?")),
            columns.join(", ")
        ),
        E::Trace(_) | E::Table(_) | E::Render(_) => e.to_string(),
    }
}

/// Why burning cells raised no alarm an actor heard: no live sensor sensed them (as many as
/// the deployment's coverage counts), and for the rest what the alarm policy holds back.
fn unheard_because(scn: &Scenario, s: &Summary) -> String {
    let policy = match scn.sensors.alarm {
        wsan_model::AlarmPolicy::NewArea { radius_cells } => format!(
            "sensors.alarm = \"new-area\": a sensor that heard an alarm from within {radius_cells} cells raises none"
        ),
        wsan_model::AlarmPolicy::FirstOnly => {
            "sensors.alarm = \"first-only\": a sensor that heard any alarm raises none".to_string()
        }
        wsan_model::AlarmPolicy::EveryCell => "their alarms were lost or cut off".to_string(),
    };
    let unsensed = s.coverage.as_ref().map_or(0, |c| c.undetected_cells);
    let them = if s.fleet.unheard_cells == 1 {
        "it"
    } else {
        "them"
    };
    match unsensed {
        0 => policy,
        n if n >= s.fleet.unheard_cells => format!("no live sensor sensed {them}"),
        n => format!(
            "{} no live sensor sensed; for the rest, {policy}",
            count(n, "cell", "cells")
        ),
    }
}
