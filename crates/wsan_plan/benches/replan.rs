//! Replanning on a map that changes along the route: D* Lite repairing its search against
//! A* planning again from scratch, on `configs/maps/maze512-32-9.map` (its longest benchmark
//! problem) and on an open 512 x 512 map (corner to corner). An actor walks the path; twenty
//! times along the way a cell a few steps ahead of it on its path becomes blocked, and both
//! planners plan again from where it stands on the same map. Nodes expanded are counted
//! (A*: each node whose successors it asks for; D* Lite: each node it takes off its open
//! list), both planners' costs are checked equal at every step, and the wall time of the
//! twenty replans is the median of five passes.
//!
//! `cargo bench -p wsan_plan --bench replan`

use std::cell::Cell as Counter;
use std::path::Path;
use std::time::{Duration, Instant};

use wsan_model::{Cell, Grid};
use wsan_plan::astar::{octile_cost, AStar};
use wsan_plan::dstar::DStarLite;

const CHANGES: usize = 20;
/// How far ahead of the actor, in steps of its path, each new obstacle falls.
const AHEAD: usize = 6;

/// A* from scratch: its cost and the nodes it expanded.
fn astar(grid: &Grid, from: Cell, to: Cell) -> (Option<u64>, u64) {
    let a = AStar::default();
    let expanded = Counter::new(0u64);
    let found = pathfinding::directed::astar::astar(
        &from,
        |c| {
            expanded.set(expanded.get() + 1);
            a.successors(grid, *c).collect::<Vec<_>>()
        },
        |c| octile_cost(*c, to),
        |c| *c == to,
    );
    (found.map(|(_, c)| c), expanded.get())
}

struct Pass {
    astar_expanded: u64,
    dstar_expanded: u64,
    first_search: u64,
    astar_time: Duration,
    dstar_time: Duration,
}

/// One walk with its twenty changes.
fn pass(grid: &Grid, start: Cell, goal: Cell) -> Pass {
    let mut known = grid.clone();
    let mut d = DStarLite::new(grid, false, start, goal);
    d.plan().expect("the benchmark problem has a path");
    let first_search = d.expanded();
    let mut path = d.path().expect("a path");
    let stride = (path.len() / (CHANGES + 2)).max(1);
    let (mut a_exp, mut a_time, mut d_time) = (0u64, Duration::ZERO, Duration::ZERO);
    let mut at = 0usize;
    for _ in 0..CHANGES {
        // Walk `stride` steps along the current path.
        for _ in 0..stride {
            if at + 1 < path.len() {
                at += 1;
                d.move_to(path[at]);
            }
        }
        let Some(&fallen) = path.get(at + AHEAD).filter(|c| **c != goal) else {
            break;
        };
        known.set_blocked(fallen, true);
        d.set_blocked(fallen, true);
        let here = path[at];
        let t = Instant::now();
        let (a_cost, e) = astar(&known, here, goal);
        a_time += t.elapsed();
        a_exp += e;
        let t = Instant::now();
        let d_cost = d.plan();
        d_time += t.elapsed();
        assert_eq!(d_cost, a_cost, "D* Lite and A* disagree at {here}");
        path = d.path().expect("still a path");
        at = 0;
    }
    Pass {
        astar_expanded: a_exp,
        dstar_expanded: d.expanded() - first_search,
        first_search,
        astar_time: a_time,
        dstar_time: d_time,
    }
}

fn median(mut v: Vec<Duration>) -> Duration {
    v.sort();
    v[v.len() / 2]
}

fn main() {
    // `cargo bench` passes flags such as --bench; there is nothing to choose.
    let maps = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/maps");
    let text = std::fs::read_to_string(maps.join("maze512-32-9.map")).expect("the maze map");
    let maze = wsan_model::movingai::parse_map(&text)
        .expect("a Moving AI map")
        .grid;
    let scen = std::fs::read_to_string(maps.join("maze512-32-9.map.scen")).expect("its scenarios");
    let longest = wsan_model::movingai::parse_scen(&scen)
        .expect("a scenario file")
        .into_iter()
        .max_by(|a, b| a.optimal.total_cmp(&b.optimal))
        .expect("a problem");
    let open = Grid::new(512, 512);
    println!(
        "{:<22} {:>8} {:>14} {:>14} {:>7} {:>12} {:>12}",
        "map", "first", "A* expanded", "D* expanded", "ratio", "A* time", "D* time"
    );
    for (name, grid, start, goal) in [
        ("maze512-32-9", &maze, longest.start, longest.goal),
        (
            "open 512 x 512",
            &open,
            Cell::new(1, 1),
            Cell::new(512, 512),
        ),
    ] {
        let passes: Vec<Pass> = (0..5).map(|_| pass(grid, start, goal)).collect();
        let p = &passes[0];
        assert!(passes
            .iter()
            .all(|q| (q.astar_expanded, q.dstar_expanded) == (p.astar_expanded, p.dstar_expanded)));
        println!(
            "{:<22} {:>8} {:>14} {:>14} {:>6.1}x {:>10.2?} {:>10.2?}",
            name,
            p.first_search,
            p.astar_expanded,
            p.dstar_expanded,
            p.astar_expanded as f64 / p.dstar_expanded.max(1) as f64,
            median(passes.iter().map(|q| q.astar_time).collect()),
            median(passes.iter().map(|q| q.dstar_time).collect()),
        );
    }
}
