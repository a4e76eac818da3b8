//! A* reproduces the optimal lengths of the Moving AI benchmark scenarios.

use wsan_model::movingai::{parse_map, parse_scen};
use wsan_plan::{AStar, Failure, Planner};

fn check(map: &str, every: usize) -> usize {
    let dir = wsan_tests::movingai();
    let grid = parse_map(&std::fs::read_to_string(dir.join(map)).expect("map"))
        .expect("valid map")
        .grid;
    let scen = parse_scen(&std::fs::read_to_string(dir.join(format!("{map}.scen"))).expect("scen"))
        .expect("valid scen");
    let mut checked = 0;
    for (i, e) in scen.iter().enumerate().filter(|(i, _)| i % every == 0) {
        assert_eq!(e.size, (grid.cols(), grid.rows()), "{map} entry {i}: size");
        let plan = AStar {
            corner_cutting: false,
        }
        .plan(&grid, e.start, e.goal)
        .expect("free endpoints");
        if e.optimal == 0.0 && e.start != e.goal {
            // GPPC-2012 quirk: length 0 for start != goal marks a pair with no path under the
            // benchmark's no-corner-cutting rule.
            assert_eq!(plan.failure, Some(Failure::Unreachable), "{map} entry {i}");
        } else {
            assert!(
                plan.reached,
                "{map} entry {i}: {} -> {} unreachable",
                e.start, e.goal
            );
            let tol = (5e-6 * e.optimal).max(1e-4);
            assert!(
                (plan.length() - e.optimal).abs() <= tol,
                "{map} entry {i}: {} vs optimal {}",
                plan.length(),
                e.optimal
            );
            assert_eq!(plan.path.first(), Some(&e.start));
            assert_eq!(plan.path.last(), Some(&e.goal));
        }
        checked += 1;
    }
    checked
}

#[test]
fn arena() {
    assert_eq!(check("arena.map", 1), 160);
}

#[test]
fn lak507d() {
    assert_eq!(check("lak507d.map", 1), 220);
}

#[test]
fn rmtst01_with_gppc_quirks() {
    assert_eq!(check("rmtst01.map", 1), 470);
}

#[test]
fn maze512_every_fortieth() {
    // 8010 problems on a 512 x 512 maze; every fortieth (one bucket in four, lengths from
    // 0 to 3201) keeps the suite quick. `wsan plan` answers the longest in about 0.15 s.
    assert_eq!(check("maze512-32-9.map", 40), 201);
}
