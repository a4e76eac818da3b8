//! Properties every planned path has, A* against Dijkstra, and the paper's claim.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use proptest::prelude::*;
use wsan_model::{Cell, Grid};
use wsan_plan::{AStar, Failure, PaperPlanner, Planner};

fn grid_from(rows: u32, cols: u32, blocked: &[bool]) -> Grid {
    let mut g = Grid::new(rows, cols);
    for (i, b) in blocked.iter().enumerate().take(g.len()) {
        if *b {
            let c = g.cell(i);
            g.set_blocked(c, true);
        }
    }
    g
}

/// Plain Dijkstra over the same moves, in f64, written independently of the planner.
fn dijkstra(g: &Grid, from: Cell, to: Cell, cut: bool) -> Option<f64> {
    let n = g.len();
    let mut dist = vec![f64::INFINITY; n];
    let mut heap = BinaryHeap::new();
    dist[g.index(from)] = 0.0;
    heap.push(Reverse((0u64, g.index(from))));
    while let Some(Reverse((_, i))) = heap.pop() {
        let c = g.cell(i);
        if c == to {
            return Some(dist[i]);
        }
        for dr in -1i32..=1 {
            for dc in -1i32..=1 {
                if (dr, dc) == (0, 0) {
                    continue;
                }
                let Some(nb) = c.offset(dr, dc).filter(|x| g.is_free(*x)) else {
                    continue;
                };
                let diag = dr != 0 && dc != 0;
                if diag && !cut {
                    let a = c.offset(dr, 0).is_some_and(|x| g.is_free(x));
                    let b = c.offset(0, dc).is_some_and(|x| g.is_free(x));
                    if !(a && b) {
                        continue;
                    }
                }
                let w = if diag { std::f64::consts::SQRT_2 } else { 1.0 };
                let j = g.index(nb);
                if dist[i] + w < dist[j] - 1e-12 {
                    dist[j] = dist[i] + w;
                    heap.push(Reverse(((dist[j] * 1e9) as u64, j)));
                }
            }
        }
    }
    None
}

fn check_path(
    g: &Grid,
    from: Cell,
    to: Cell,
    path: &[Cell],
    reached: bool,
) -> Result<(), TestCaseError> {
    prop_assert_eq!(path.first(), Some(&from));
    if reached {
        prop_assert_eq!(path.last(), Some(&to));
    }
    for c in path {
        prop_assert!(g.contains(*c), "{} outside", c);
        prop_assert!(g.is_free(*c), "{} on an obstacle", c);
    }
    for w in path.windows(2) {
        prop_assert_eq!(
            w[0].chebyshev(w[1]),
            1,
            "{} -> {} is not one 8-connected step",
            w[0],
            w[1]
        );
    }
    Ok(())
}

fn arb_case() -> impl Strategy<Value = (Grid, Cell, Cell)> {
    (2u32..16, 2u32..16, 0.0f64..0.45).prop_flat_map(|(r, c, density)| {
        let n = (r * c) as usize;
        (
            Just((r, c)),
            proptest::collection::vec(proptest::bool::weighted(density), n),
            0..n,
            0..n,
        )
            .prop_map(|((r, c), mut blocked, a, b)| {
                blocked[a] = false;
                blocked[b] = false;
                let g = grid_from(r, c, &blocked);
                let (from, to) = (g.cell(a), g.cell(b));
                (g, from, to)
            })
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn paper_paths_are_valid((g, from, to) in arb_case()) {
        let p = PaperPlanner.plan(&g, from, to).expect("free endpoints");
        check_path(&g, from, to, &p.path, p.reached)?;
        prop_assert_eq!(p.reached, p.failure.is_none());
        if let Some(Failure::Livelock { cycle }) = &p.failure {
            // The cycle is the tail of the path, and the rule maps its last cell to its first.
            prop_assert!(p.path.ends_with(cycle));
            let last = *cycle.last().expect("non-empty");
            prop_assert_eq!(wsan_plan::paper::step(&g, last, to), Some(cycle[0]));
        }
        if let Some(Failure::NoFreeNeighbour { at }) = &p.failure {
            prop_assert_eq!(wsan_plan::paper::step(&g, *at, to), None);
        }
    }

    #[test]
    fn astar_is_optimal_and_valid((g, from, to) in arb_case(), cut in any::<bool>()) {
        let p = AStar { corner_cutting: cut }.plan(&g, from, to).expect("free endpoints");
        check_path(&g, from, to, &p.path, p.reached)?;
        match dijkstra(&g, from, to, cut) {
            Some(d) => {
                prop_assert!(p.reached);
                prop_assert!((p.length() - d).abs() < 1e-9, "astar {} vs dijkstra {}", p.length(), d);
            }
            None => prop_assert_eq!(p.failure, Some(Failure::Unreachable)),
        }
        if !cut {
            for w in p.path.windows(2) {
                let (a, b) = (w[0], w[1]);
                if a.row != b.row && a.col != b.col {
                    prop_assert!(g.is_free(Cell::new(a.row, b.col)) && g.is_free(Cell::new(b.row, a.col)));
                }
            }
        }
    }
}

/// The paper (§4, §5): on 20 × 20 with 9 single-cell obstacles the path always reaches the fire.
#[test]
fn paper_claim_holds_on_random_20x20_grids_with_9_obstacles() {
    use wsan_world::rng::{Purpose, Streams};
    let mut reached = 0;
    let trials = 2000;
    for seed in 0..trials {
        let mut d = Streams::new(seed).stream(Purpose::FUEL, 0, 0);
        let mut g = Grid::new(20, 20);
        let start = g.centre();
        let mut placed = 0;
        while placed < 9 {
            let c = Cell::new(d.up_to(19) as u32 + 1, d.up_to(19) as u32 + 1);
            if c != start && !g.is_blocked(c) {
                g.set_blocked(c, true);
                placed += 1;
            }
        }
        let goal = loop {
            let c = Cell::new(d.up_to(19) as u32 + 1, d.up_to(19) as u32 + 1);
            if g.is_free(c) {
                break c;
            }
        };
        let p = PaperPlanner.plan(&g, start, goal).expect("free endpoints");
        assert!(
            p.reached,
            "seed {seed}: {:?} from {start} to {goal}",
            p.failure
        );
        reached += 1;
    }
    assert_eq!(reached, trials);
}

/// Crafted grids for each failure mode, through the planner trait.
#[test]
fn crafted_failures() {
    // Livelock: a U-shaped pocket facing the start.
    let mut g = Grid::new(9, 9);
    for c in [(3, 4), (3, 5), (3, 6), (4, 4), (4, 6), (5, 4), (5, 6)] {
        g.set_blocked(Cell::new(c.0, c.1), true);
    }
    let p = PaperPlanner
        .plan(&g, Cell::new(7, 5), Cell::new(1, 5))
        .expect("valid");
    assert!(
        matches!(p.failure, Some(Failure::Livelock { .. })),
        "{:?}",
        p.failure
    );
    assert!(
        AStar::default()
            .plan(&g, Cell::new(7, 5), Cell::new(1, 5))
            .expect("valid")
            .reached
    );

    // No free neighbour: the start is walled in.
    let mut g = Grid::new(5, 5);
    for c in [
        (1, 1),
        (1, 2),
        (1, 3),
        (2, 1),
        (2, 3),
        (3, 1),
        (3, 2),
        (3, 3),
    ] {
        g.set_blocked(Cell::new(c.0, c.1), true);
    }
    let p = PaperPlanner
        .plan(&g, Cell::new(2, 2), Cell::new(5, 5))
        .expect("valid");
    assert_eq!(
        p.failure,
        Some(Failure::NoFreeNeighbour {
            at: Cell::new(2, 2)
        })
    );
    let p = AStar::default()
        .plan(&g, Cell::new(2, 2), Cell::new(5, 5))
        .expect("valid");
    assert_eq!(p.failure, Some(Failure::Unreachable));

    // Outside or on an obstacle is not a plan at all.
    assert!(PaperPlanner
        .plan(&g, Cell::new(6, 1), Cell::new(5, 5))
        .is_err());
    assert!(AStar::default()
        .plan(&g, Cell::new(4, 4), Cell::new(1, 1))
        .is_err());
}
