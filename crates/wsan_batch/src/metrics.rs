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
    /// Optimal length from actor 0's start to that fire (A* with corner cutting: a lower
    /// bound for every planner), cells.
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
pub const NUMERIC: [(&str, Kind, Option<&str>, &str); 14] = [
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
];

/// A run's numeric metrics, in [`NUMERIC`] order (`None`: not defined for that run).
pub fn values(m: &Metrics) -> [Option<f64>; 14] {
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
        success: failure.is_none(),
        failure,
        failure_goal,
    }
}
