//! What one run measured: the metric columns of `runs.csv`, each with its unit, type and
//! meaning (written out as `columns.json`).

use serde::{Deserialize, Serialize};
use wsan_kernel::Summary;
use wsan_model::Scenario;
use wsan_plan::Planner;

/// The metrics of one run (the columns of `runs.csv` after the axes and the seed).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Metrics {
    /// First detection − first ignition, seconds.
    pub detection_latency_s: Option<f64>,
    /// First alarm at an actor − first detection, seconds.
    pub alarm_latency_s: Option<f64>,
    /// Transmissions.
    pub sent: u64,
    /// Arrivals, duplicates included.
    pub delivered: u64,
    /// Duplicate arrivals.
    pub duplicates: u64,
    /// Lost copies.
    pub lost: u64,
    /// Actor 0's steps to the first fire it reached.
    pub path_moves: Option<u64>,
    /// Actor 0's length to that fire, cells.
    pub path_length: Option<f64>,
    /// Optimal length from actor 0's start to that fire on the scenario's initial map (A*
    /// with corner cutting: a lower bound for every 8-connected planner; `theta`'s
    /// any-angle paths can be shorter), cells.
    pub optimal_length: Option<f64>,
    /// `path_length / optimal_length`.
    pub stretch: Option<f64>,
    /// First cell put out − first ignition, seconds.
    pub extinguish_s: Option<f64>,
    /// Actor 0 back home for good − first ignition, seconds.
    pub return_s: Option<f64>,
    /// Cells that ever burned.
    pub burned_cells: u64,
    /// Area of the burned bounding box, cells.
    pub burned_extent_cells: u64,
    /// When the first sensor died, seconds from the start (energy account only).
    pub first_death_s: Option<f64>,
    /// When half the sensors were dead, seconds (energy account only).
    pub half_dead_s: Option<f64>,
    /// When the network was first partitioned, seconds (energy account only).
    pub partitioned_s: Option<f64>,
    /// Joules spent by every battery-powered node.
    pub energy_spent_j: Option<f64>,
    /// Least remaining battery of a sensor at the end, joules.
    pub remaining_min_j: Option<f64>,
    /// Mean remaining battery of the sensors at the end, joules.
    pub remaining_mean_j: Option<f64>,
    /// Sensors dead of their battery.
    pub dead_battery: Option<u64>,
    /// Status reports made.
    pub reports_sent: Option<u64>,
    /// Status reports that reached a corner node.
    pub reports_delivered: Option<u64>,
    /// Status reports lost on a hop or unreachable.
    pub reports_lost: Option<u64>,
    /// Joules spent sending.
    pub energy_transmit_j: Option<f64>,
    /// Joules spent receiving.
    pub energy_receive_j: Option<f64>,
    /// Joules spent on samples.
    pub energy_sample_j: Option<f64>,
    /// Joules of idle drain.
    pub energy_idle_j: Option<f64>,
    /// Greatest remaining battery of a sensor at the end, joules.
    pub remaining_max_j: Option<f64>,
    /// Sensors dead of the fire (with an energy account).
    pub dead_fire: Option<u64>,
    /// Corner nodes whose battery ran out.
    pub corners_dead: Option<u64>,
    /// Status reports that could get no nearer their corner.
    pub reports_unreachable: Option<u64>,
    /// When the last burning cell stopped burning − first ignition, seconds (`None` if a
    /// cell still burned at the end).
    pub all_out_s: Option<f64>,
    /// Actors in the run.
    pub fleet_size: u64,
    /// Cells the actors put out.
    pub extinguished_cells: u64,
    /// Refills, all actors.
    pub refills: u64,
    /// Metres walked, all actors.
    pub distance_m: f64,
    /// Time busy, all actors, seconds.
    pub busy_s: f64,
    /// Actors that broke down.
    pub broken_down: u64,
    /// Fires given to actors.
    pub assignments: u64,
    /// Fires taken from one actor and given to another.
    pub reassignments: u64,
    /// Auction bids sent.
    pub bids_sent: u64,
    /// Auction bids lost.
    pub bids_lost: u64,
    /// Grid changes that happened.
    #[serde(default)]
    pub grid_changes: u64,
    /// Plans re-made (blocked or shorter), all actors.
    #[serde(default)]
    pub replans: u64,
    /// Search nodes expanded by every plan, all actors.
    #[serde(default)]
    pub expanded: u64,
    /// Steps the paper planner found blocked, all actors.
    #[serde(default)]
    pub blocked_steps: u64,
    /// Fires an actor heard of that no actor was ever given (`fleet.unserved`).
    #[serde(default)]
    pub unserved: u64,
    /// Cells that caught fire whose alarm no actor heard (`fleet.unheard_cells`).
    #[serde(default)]
    pub unheard_cells: u64,
    /// The share of the domain within range of a sensor at the start (`coverage.start`).
    #[serde(default)]
    pub coverage_start: Option<f64>,
    /// The same at the end (`coverage.end`).
    #[serde(default)]
    pub coverage_end: Option<f64>,
    /// When coverage first fell below 90%, seconds (`coverage.below_90_ns`).
    #[serde(default)]
    pub coverage_below_90_s: Option<f64>,
    /// When coverage first fell below 50%, seconds (`coverage.below_50_ns`).
    #[serde(default)]
    pub coverage_below_50_s: Option<f64>,
    /// Cells that caught fire that no sensor detected (`coverage.undetected_cells`).
    #[serde(default)]
    pub undetected_cells: Option<u64>,
    /// Every fire out and every plan reached its goal.
    pub success: bool,
    /// Why not: a planner failure (`livelock`, `no-free-neighbour`, `unreachable`),
    /// `no-alarm`, or `still-burning`.
    pub failure: Option<String>,
    /// For a planner failure, what the failed plan was for: `fire` or `home` (a run that
    /// put the fire out and then could not get home).
    pub failure_goal: Option<String>,
}

/// The kind of a column's values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    /// Whole numbers.
    Int,
    /// Numbers, always written with a decimal point or an exponent.
    Float,
    /// `true` or `false`.
    Bool,
    /// Text.
    String,
}

/// One column of `runs.csv`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Column {
    /// Its header.
    pub name: String,
    /// Its values' kind; an empty cell means the value is undefined for that run.
    #[serde(rename = "type")]
    pub kind: Kind,
    /// Its unit, if it has one.
    pub unit: Option<&'static str>,
    /// What it means.
    pub meaning: String,
}

/// The numeric metric columns, in order: name, kind, unit, meaning.
pub const NUMERIC: [(&str, Kind, Option<&str>, &str); 54] = [
    (
        "detection_latency_s",
        Kind::Float,
        Some("s"),
        "first detection − first ignition",
    ),
    (
        "alarm_latency_s",
        Kind::Float,
        Some("s"),
        "first alarm at an actor − first detection",
    ),
    (
        "sent",
        Kind::Int,
        Some("messages"),
        "transmissions: a broadcast is one, a corner's forward one per actor",
    ),
    (
        "delivered",
        Kind::Int,
        Some("messages"),
        "arrivals at any node, duplicates included",
    ),
    (
        "duplicates",
        Kind::Int,
        Some("messages"),
        "arrivals that were not a first copy",
    ),
    (
        "lost",
        Kind::Int,
        Some("messages"),
        "copies dropped by link loss",
    ),
    (
        "path_moves",
        Kind::Int,
        Some("steps"),
        "actor 0's steps up to the first cell it put out",
    ),
    (
        "path_length",
        Kind::Float,
        Some("cells"),
        "actor 0's path length up to that cell: 1 per straight step, √2 per diagonal",
    ),
    (
        "optimal_length",
        Kind::Float,
        Some("cells"),
        "the shortest length from actor 0's start to that cell (A* with corner cutting)",
    ),
    ("stretch", Kind::Float, None, "path_length / optimal_length"),
    (
        "extinguish_s",
        Kind::Float,
        Some("s"),
        "first cell put out − first ignition",
    ),
    (
        "return_s",
        Kind::Float,
        Some("s"),
        "actor 0 home after its last task − first ignition",
    ),
    (
        "burned_cells",
        Kind::Int,
        Some("cells"),
        "cells that ever burned",
    ),
    (
        "burned_extent_cells",
        Kind::Int,
        Some("cells"),
        "area of the bounding box of the burned cells",
    ),
    (
        "first_death_s",
        Kind::Float,
        Some("s"),
        "when the first sensor died, of any cause (runs with an energy account)",
    ),
    (
        "half_dead_s",
        Kind::Float,
        Some("s"),
        "when half the sensors were dead (runs with an energy account)",
    ),
    (
        "partitioned_s",
        Kind::Float,
        Some("s"),
        "when some live sensor could first reach no live corner node (runs with an energy account)",
    ),
    (
        "energy_spent_j",
        Kind::Float,
        Some("J"),
        "joules spent by every battery-powered node",
    ),
    (
        "remaining_min_j",
        Kind::Float,
        Some("J"),
        "least remaining battery of a sensor at the end",
    ),
    (
        "remaining_mean_j",
        Kind::Float,
        Some("J"),
        "mean remaining battery of the sensors at the end",
    ),
    (
        "dead_battery",
        Kind::Int,
        Some("sensors"),
        "sensors dead of their battery",
    ),
    (
        "reports_sent",
        Kind::Int,
        Some("reports"),
        "status reports made",
    ),
    (
        "reports_delivered",
        Kind::Int,
        Some("reports"),
        "status reports that reached a corner node",
    ),
    (
        "reports_lost",
        Kind::Int,
        Some("reports"),
        "status reports lost on a hop or that could get no nearer their corner",
    ),
    (
        "energy_transmit_j",
        Kind::Float,
        Some("J"),
        "joules spent sending packets",
    ),
    (
        "energy_receive_j",
        Kind::Float,
        Some("J"),
        "joules spent receiving packets",
    ),
    (
        "energy_sample_j",
        Kind::Float,
        Some("J"),
        "joules spent on temperature samples",
    ),
    (
        "energy_idle_j",
        Kind::Float,
        Some("J"),
        "joules of idle drain",
    ),
    (
        "remaining_max_j",
        Kind::Float,
        Some("J"),
        "greatest remaining battery of a sensor at the end",
    ),
    (
        "dead_fire",
        Kind::Int,
        Some("sensors"),
        "sensors dead of the fire",
    ),
    (
        "corners_dead",
        Kind::Int,
        Some("corners"),
        "corner nodes whose battery ran out",
    ),
    (
        "reports_unreachable",
        Kind::Int,
        Some("reports"),
        "status reports that could get no nearer their corner",
    ),
    (
        "all_out_s",
        Kind::Float,
        Some("s"),
        "the last burning cell stopped burning (put out or burned out) − first ignition; empty if fire remained",
    ),
    ("fleet_size", Kind::Int, Some("actors"), "actors in the run"),
    (
        "extinguished_cells",
        Kind::Int,
        Some("cells"),
        "cells the actors put out",
    ),
    ("refills", Kind::Int, None, "refills of water, all actors"),
    (
        "distance_m",
        Kind::Float,
        Some("m"),
        "distance walked, all actors",
    ),
    (
        "busy_s",
        Kind::Float,
        Some("s"),
        "time busy (seeing to fires, refilling), all actors",
    ),
    (
        "broken_down",
        Kind::Int,
        Some("actors"),
        "actors that broke down",
    ),
    (
        "assignments",
        Kind::Int,
        Some("fires"),
        "fires given to an actor (/dispatch/assign messages)",
    ),
    (
        "reassignments",
        Kind::Int,
        Some("fires"),
        "fires taken from one actor and given to another",
    ),
    ("bids_sent", Kind::Int, Some("bids"), "auction bids sent"),
    (
        "bids_lost",
        Kind::Int,
        Some("bids"),
        "auction bids lost on the actors' link",
    ),
    (
        "grid_changes",
        Kind::Int,
        Some("cells"),
        "grid changes that happened ([[grid.changes]] and generated ones)",
    ),
    (
        "replans",
        Kind::Int,
        Some("plans"),
        "plans re-made because what an actor knew blocked its path or could shorten it, all actors",
    ),
    (
        "expanded",
        Kind::Int,
        Some("nodes"),
        "search nodes expanded by every plan, all actors",
    ),
    (
        "blocked_steps",
        Kind::Int,
        Some("steps"),
        "steps the paper planner found blocked, all actors",
    ),
    (
        "unserved",
        Kind::Int,
        Some("fires"),
        "fires an actor heard of that no actor was ever given (fleet.unserved)",
    ),
    (
        "unheard_cells",
        Kind::Int,
        Some("cells"),
        "cells that caught fire whose alarm no actor heard (fleet.unheard_cells)",
    ),
    (
        "coverage_start",
        Kind::Float,
        None,
        "share of the domain within range of a sensor at the start (runs that name sensors.deployment or sensing_range_m)",
    ),
    (
        "coverage_end",
        Kind::Float,
        None,
        "share of the domain within range of a live sensor at the end (the same runs)",
    ),
    (
        "coverage_below_90_s",
        Kind::Float,
        Some("s"),
        "when coverage first fell below 90%, 0 if it started below (the same runs)",
    ),
    (
        "coverage_below_50_s",
        Kind::Float,
        Some("s"),
        "when coverage first fell below 50%, 0 if it started below (the same runs)",
    ),
    (
        "undetected_cells",
        Kind::Int,
        Some("cells"),
        "cells that caught fire that no sensor detected (the same runs)",
    ),
];

/// A run's numeric metrics, in [`NUMERIC`] order (`None`: not defined for that run).
pub fn values(m: &Metrics) -> [Option<f64>; 54] {
    let u = |x: u64| Some(x as f64);
    [
        m.detection_latency_s,
        m.alarm_latency_s,
        u(m.sent),
        u(m.delivered),
        u(m.duplicates),
        u(m.lost),
        m.path_moves.map(|x| x as f64),
        m.path_length,
        m.optimal_length,
        m.stretch,
        m.extinguish_s,
        m.return_s,
        u(m.burned_cells),
        u(m.burned_extent_cells),
        m.first_death_s,
        m.half_dead_s,
        m.partitioned_s,
        m.energy_spent_j,
        m.remaining_min_j,
        m.remaining_mean_j,
        m.dead_battery.map(|x| x as f64),
        m.reports_sent.map(|x| x as f64),
        m.reports_delivered.map(|x| x as f64),
        m.reports_lost.map(|x| x as f64),
        m.energy_transmit_j,
        m.energy_receive_j,
        m.energy_sample_j,
        m.energy_idle_j,
        m.remaining_max_j,
        m.dead_fire.map(|x| x as f64),
        m.corners_dead.map(|x| x as f64),
        m.reports_unreachable.map(|x| x as f64),
        m.all_out_s,
        u(m.fleet_size),
        u(m.extinguished_cells),
        u(m.refills),
        Some(m.distance_m),
        Some(m.busy_s),
        u(m.broken_down),
        u(m.assignments),
        u(m.reassignments),
        u(m.bids_sent),
        u(m.bids_lost),
        u(m.grid_changes),
        u(m.replans),
        u(m.expanded),
        u(m.blocked_steps),
        u(m.unserved),
        u(m.unheard_cells),
        m.coverage_start,
        m.coverage_end,
        m.coverage_below_90_s,
        m.coverage_below_50_s,
        m.undetected_cells.map(|x| x as f64),
    ]
}

fn secs(ns: u64) -> f64 {
    ns as f64 / 1e9
}

/// The metrics of a finished run.
pub fn metrics(scn: &Scenario, s: &Summary) -> Metrics {
    let t0 = scn.fire.ignitions.iter().map(|i| i.at_ns).min();
    let detect = s.first_detection.map(|d| d.time_ns);
    let a = s.actors.first();
    // Actor 0's walk up to the first cell it put out.
    let first_fire = a.and_then(|a| a.extinguished.first()).map(|e| e.cell);
    let (moves, length, optimal) = match (a, first_fire) {
        (Some(a), Some(fire)) => {
            let upto = a
                .path
                .iter()
                .position(|c| *c == fire)
                .map(|i| &a.path[..=i]);
            let optimal = wsan_plan::AStar {
                corner_cutting: true,
            }
            .plan(&scn.grid, a.start, fire)
            .ok()
            .filter(|p| p.reached)
            .map(|p| p.length());
            match upto {
                Some(p) => (
                    Some(p.len() as u64 - 1),
                    Some(wsan_plan::path_length(p)),
                    optimal,
                ),
                None => (None, None, optimal),
            }
        }
        _ => (None, None, None),
    };
    let planner_failure = a.and_then(|a| a.failure.clone().map(|f| (f, a.failure_goal.clone())));
    let (failure, failure_goal) = match planner_failure {
        Some((f, goal)) => (Some(f), goal),
        None => (
            (s.alarm_at_actor_ns.is_none() && !s.actors.is_empty() && s.fire.burned_cells > 0)
                .then(|| "no-alarm".to_string())
                .or_else(|| (s.fire.burning_at_end > 0).then(|| "still-burning".into())),
            None,
        ),
    };
    let round = |x: f64| (x * 1e6).round() / 1e6;
    // The energy account, when the run had one (every energy column is empty otherwise).
    let e = s.energy.as_ref();
    let left = e.and_then(|e| e.remaining_j);
    Metrics {
        detection_latency_s: detect.zip(t0).map(|(d, t)| secs(d.saturating_sub(t))),
        alarm_latency_s: s
            .alarm_at_actor_ns
            .zip(detect)
            .map(|(a, d)| secs(a.saturating_sub(d))),
        sent: s.messages.sent,
        delivered: s.messages.delivered,
        duplicates: s.messages.duplicates,
        lost: s.messages.lost,
        path_moves: moves,
        path_length: length.map(round),
        optimal_length: optimal.map(round),
        stretch: length
            .zip(optimal)
            .filter(|(_, o)| *o > 0.0)
            .map(|(l, o)| round(l / o)),
        extinguish_s: a
            .and_then(|a| a.extinguished.first())
            .zip(t0)
            .map(|(e, t)| secs(e.time_ns.saturating_sub(t))),
        return_s: a
            .and_then(|a| a.returned_ns)
            .zip(t0)
            .map(|(r, t)| secs(r.saturating_sub(t))),
        burned_cells: s.fire.burned_cells,
        burned_extent_cells: s.fire.extent.map_or(0, |e| {
            u64::from(e.max_row - e.min_row + 1) * u64::from(e.max_col - e.min_col + 1)
        }),
        first_death_s: e.and_then(|e| e.first_death_ns).map(secs),
        half_dead_s: e.and_then(|e| e.half_dead_ns).map(secs),
        partitioned_s: e.and_then(|e| e.partitioned_ns).map(secs),
        energy_spent_j: e.map(|e| e.spent_j.total),
        remaining_min_j: left.map(|r| r.min),
        remaining_mean_j: left.map(|r| r.mean),
        dead_battery: e.map(|e| e.dead.battery),
        reports_sent: e.map(|e| e.reports.sent),
        reports_delivered: e.map(|e| e.reports.delivered),
        reports_lost: e.map(|e| e.reports.lost + e.reports.unreachable),
        energy_transmit_j: e.map(|e| e.spent_j.transmit),
        energy_receive_j: e.map(|e| e.spent_j.receive),
        energy_sample_j: e.map(|e| e.spent_j.sample),
        energy_idle_j: e.map(|e| e.spent_j.idle),
        remaining_max_j: left.map(|r| r.max),
        dead_fire: e.map(|e| e.dead.fire),
        corners_dead: e.map(|e| e.corners_dead),
        reports_unreachable: e.map(|e| e.reports.unreachable),
        all_out_s: s
            .fleet
            .all_out_ns
            .map(|o| secs(o.saturating_sub(t0.unwrap_or(0)))),
        fleet_size: s.actors.len() as u64,
        extinguished_cells: s.fire.extinguished_cells,
        refills: s.actors.iter().map(|a| a.refills).sum(),
        distance_m: round(s.actors.iter().map(|a| a.distance_m).sum()),
        busy_s: s.actors.iter().map(|a| secs(a.busy_ns)).sum(),
        broken_down: s
            .actors
            .iter()
            .filter(|a| a.broke_down_ns.is_some())
            .count() as u64,
        assignments: s.fleet.dispatch.assignments,
        reassignments: s.fleet.dispatch.reassignments,
        bids_sent: s.fleet.dispatch.bids_sent,
        bids_lost: s.fleet.dispatch.bids_lost,
        grid_changes: s.grid.changes,
        replans: s.actors.iter().map(|a| a.replans).sum(),
        expanded: s.actors.iter().map(|a| a.expanded).sum(),
        blocked_steps: s.actors.iter().map(|a| a.blocked_steps).sum(),
        unserved: s.fleet.unserved.len() as u64,
        unheard_cells: s.fleet.unheard_cells,
        coverage_start: s.coverage.as_ref().map(|c| c.start),
        coverage_end: s.coverage.as_ref().map(|c| c.end),
        coverage_below_90_s: s.coverage.as_ref().and_then(|c| c.below_90_ns).map(secs),
        coverage_below_50_s: s.coverage.as_ref().and_then(|c| c.below_50_ns).map(secs),
        undetected_cells: s.coverage.as_ref().map(|c| c.undetected_cells),
        success: failure.is_none(),
        failure,
        failure_goal,
    }
}
