//! A world that changes: grid changes reach the actors by their knowledge, every planner
//! re-plans when what it knows blocks its path, the replanning planners when a cell comes
//! free that could shorten it, a goal walled off is a failure with its reason, burning cells
//! are kept off by actors that avoid them, and all of it is the same under every wake order.

use std::collections::BTreeSet;

use proptest::prelude::*;
use wsan_kernel::{Event, Observer, Reason, SimTime, Summary, SummaryObserver, WakeOrder};
use wsan_model::{Cell, Grid, Scenario};
use wsan_plan::Planner;
use wsan_tests::{load, root, same_under_wake_orders};

fn scenario(text: &str) -> Scenario {
    Scenario::from_toml_str(text, "changing.toml").unwrap_or_else(|e| panic!("{e}\n{text}"))
}

/// A 20 x 20 forest with one fire at `fire` burning until put out, the paper's radio, and
/// one actor at the centre with `actor` (TOML lines); `grid` adds `[grid]` lines.
fn world(grid: &str, fire: &str, actor: &str) -> Scenario {
    scenario(&format!(
        "seed = 1\n[grid]\nrows = 20\ncols = 20\n{grid}\n[fire]\nmodel = \"none\"\nignitions = [{fire}]\n[sensors]\nalarm = \"every-cell\"\n[[actors]]\n{actor}\n"
    ))
}

/// A wall of `becomes` changes at `at_s` across rows `rows` of column `col`.
fn wall(col: u32, rows: std::ops::RangeInclusive<u32>, at_s: f64, becomes: &str) -> String {
    let items: Vec<String> = rows
        .map(|r| format!("{{ cell = [{r}, {col}], at_s = {at_s}, becomes = \"{becomes}\" }}"))
        .collect();
    format!("changes = [{}]", items.join(", "))
}

/// One plan as the run reported it.
#[derive(Clone, Debug)]
struct PlanSeen {
    t: SimTime,
    from: Cell,
    to: Cell,
    path: Vec<Cell>,
    reached: bool,
    reason: Reason,
    failure: Option<&'static str>,
    planner: &'static str,
}

/// What a changing world's run says.
#[derive(Default)]
struct Seen {
    plans: Vec<PlanSeen>,
    /// (time, from, to) of every move.
    moves: Vec<(SimTime, Cell, Cell)>,
    changes: Vec<(SimTime, Cell, bool)>,
    /// (time, actor's cell, learned cells).
    sensed: Vec<(SimTime, Cell, Vec<wsan_kernel::SensedCell>)>,
    /// Cells burning now.
    burning: BTreeSet<Cell>,
    /// Cells burning when a move entered them: (time, cell).
    entered_burning: Vec<(SimTime, Cell)>,
    put_out: Vec<(SimTime, Cell)>,
}

impl Observer for Seen {
    fn event(&mut self, t: SimTime, ev: &Event<'_>) {
        match ev {
            Event::Plan { plan, reason, .. } => self.plans.push(PlanSeen {
                t,
                from: plan.from,
                to: plan.to,
                path: plan.path.clone(),
                reached: plan.reached,
                reason: *reason,
                failure: plan.failure.as_ref().map(|f| f.name()),
                planner: plan.planner,
            }),
            Event::Move { from, to, .. } => {
                self.moves.push((t, *from, *to));
                if self.burning.contains(to) {
                    self.entered_burning.push((t, *to));
                }
            }
            Event::WorldChange { cell, blocked } => self.changes.push((t, *cell, *blocked)),
            Event::Sensed { at, cells, .. } => self.sensed.push((t, *at, cells.to_vec())),
            Event::Ignition { cell } => {
                self.burning.insert(*cell);
            }
            Event::BurnOut { cell } => {
                self.burning.remove(cell);
            }
            Event::Extinguished { cell, .. } => {
                self.burning.remove(cell);
                self.put_out.push((t, *cell));
            }
            _ => {}
        }
    }
}

fn run(scn: &Scenario) -> (Summary, Seen) {
    let mut sum = SummaryObserver::new(scn);
    let mut seen = Seen::default();
    wsan_kernel::run(scn, &mut wsan_kernel::Tee(&mut sum, &mut seen)).expect("runs");
    (sum.finish(), seen)
}

/// The true map at `t`: the scenario's grid with every change up to `t` (changes at an
/// instant come before its mail, so a plan at `t` may know them).
fn map_at(scn: &Scenario, t: SimTime) -> Grid {
    let mut g = scn.grid.clone();
    for ch in scn.changes.iter().filter(|c| c.at_ns <= t) {
        g.set_blocked(ch.cell, ch.blocked);
    }
    g
}

/// `g` with `cells` passable (where an actor stands, the goal it plans to).
fn open(g: &Grid, cells: &[Cell]) -> Grid {
    let mut g = g.clone();
    for c in cells {
        g.set_blocked(*c, false);
    }
    g
}

const PLANNERS: [&str; 4] = ["paper", "astar", "dstar-lite", "theta"];

#[test]
fn a_tree_across_the_path_mid_walk_makes_every_planner_plan_again() {
    // The actor walks along row 10 to the fire at [10, 18]; 15 s in a wall of trees falls
    // across column 15, rows 7 to 13.
    for planner in PLANNERS {
        let scn = world(
            &wall(15, 7..=13, 15.0, "blocked"),
            "{ cell = [10, 18] }",
            &format!("planner = \"{planner}\""),
        );
        let (s, seen) = run(&scn);
        let a = &s.actors[0];
        assert_eq!(seen.changes.len(), 7, "{planner}");
        assert_eq!(s.grid.changes, 7, "{planner}");
        assert!(a.replans >= 1, "{planner}: {a:?}");
        assert_eq!(seen.plans[0].reason, Reason::Task, "{planner}");
        let again = seen
            .plans
            .iter()
            .find(|p| p.reason == Reason::Blocked)
            .unwrap_or_else(|| panic!("{planner}: no blocked re-plan"));
        assert!(again.t > 15_000_000_000, "{planner}: {again:?}");
        assert!(again.reached, "{planner}: {again:?}");
        assert_eq!(
            s.fire.extinguished_cells, 1,
            "{planner}: the fire is put out"
        );
        assert!(a.returned_ns.is_some(), "{planner}: it comes home");
        // No step it began after the trees fell enters one of them.
        let wall: BTreeSet<Cell> = scn.changes.iter().map(|c| c.cell).collect();
        for &(t, from, to) in &seen.moves {
            let began = t - step_ns(&scn, from, to);
            if began >= 15_000_000_000 {
                assert!(!wall.contains(&to), "{planner}: steps into {to} at {t}");
            }
        }
        if planner == "paper" {
            assert!(a.blocked_steps >= 1, "{planner}: {a:?}");
        } else {
            assert_eq!(a.blocked_steps, 0, "{planner}");
        }
    }
}

/// How long a move from `from` to `to` took, with no turning time (none in these runs).
fn step_ns(scn: &Scenario, from: Cell, to: Cell) -> SimTime {
    let a = &scn.actors[0];
    if wsan_plan::is_step(from, to) {
        if from.row != to.row && from.col != to.col {
            a.diagonal_ns
        } else {
            a.straight_ns
        }
    } else {
        let d = wsan_plan::theta::euclid(from, to) * scn.cell_size_m / a.speed_mps;
        wsan_model::time::seconds_to_clock(d).expect("fits")
    }
}

#[test]
fn a_cleared_cell_opens_a_shortcut_for_the_replanning_planners() {
    // A wall across column 15 from row 2 to row 19 (a gap at rows 1 and 20); the fire is
    // behind it. At 20 s the wall's cell [10, 15] is cleared.
    let obstacles: Vec<String> = (2..=19).map(|r| format!("[{r}, 15]")).collect();
    let grid = format!(
        "obstacles = [{}]\nchanges = [{{ cell = [10, 15], at_s = 20.0, becomes = \"free\" }}]",
        obstacles.join(", ")
    );
    let static_grid = format!("obstacles = [{}]", obstacles.join(", "));
    for planner in ["astar", "dstar-lite", "theta"] {
        let actor = format!("planner = \"{planner}\"");
        let (s, seen) = run(&world(&grid, "{ cell = [10, 18] }", &actor));
        let (fixed, _) = run(&world(&static_grid, "{ cell = [10, 18] }", &actor));
        let shorter = seen
            .plans
            .iter()
            .find(|p| p.reason == Reason::Shorter)
            .unwrap_or_else(|| panic!("{planner}: no shorter re-plan: {:?}", seen.plans));
        assert!(shorter.path.contains(&Cell::new(10, 15)) || planner == "theta");
        assert!(
            s.actors[0].extinguished_ns < fixed.actors[0].extinguished_ns,
            "{planner}: the shortcut is quicker: {:?} vs {:?}",
            s.actors[0].extinguished_ns,
            fixed.actors[0].extinguished_ns
        );
    }
}

#[test]
fn a_goal_walled_off_is_a_failure_with_its_reason_and_the_actor_waits() {
    // Trees fall on every neighbour of the fire at 20 s, while the actor is on its way.
    let ring: Vec<String> = [
        (2, 16),
        (2, 17),
        (2, 18),
        (3, 16),
        (3, 18),
        (4, 16),
        (4, 17),
        (4, 18),
    ]
    .iter()
    .map(|(r, c)| format!("{{ cell = [{r}, {c}], at_s = 20.0, becomes = \"blocked\" }}"))
    .collect();
    let grid = format!("changes = [{}]", ring.join(", "));
    for planner in PLANNERS {
        let (s, seen) = run(&world(
            &grid,
            "{ cell = [3, 17] }",
            &format!("planner = \"{planner}\""),
        ));
        let a = &s.actors[0];
        assert!(!a.reached, "{planner}");
        assert_eq!(a.failure_goal.as_deref(), Some("fire"), "{planner}");
        assert_eq!(
            a.failure_reason.as_deref(),
            Some("blocked"),
            "{planner}: {a:?}"
        );
        let last = seen.plans.last().expect("plans");
        assert!(
            !last.reached && last.reason == Reason::Blocked,
            "{planner}: {last:?}"
        );
        let want = if planner == "paper" {
            // The memoryless rule meets the ring: it loops or is stuck.
            vec!["livelock", "no-free-neighbour"]
        } else {
            vec!["unreachable"]
        };
        assert!(
            want.contains(&last.failure.unwrap_or_default()),
            "{planner}: {last:?}"
        );
        // It waits where it stood: no move after the failed plan, not home, fire burning.
        assert!(seen.moves.iter().all(|m| m.0 <= last.t), "{planner}");
        assert_eq!(a.returned_ns, None, "{planner}");
        assert_eq!(s.fire.burning_at_end, 1, "{planner}");
    }
}

#[test]
fn a_tree_on_the_goal_itself_makes_it_unreachable() {
    let grid = "changes = [{ cell = [3, 17], at_s = 20.0, becomes = \"blocked\" }]";
    for planner in PLANNERS {
        let (s, seen) = run(&world(
            grid,
            "{ cell = [3, 17] }",
            &format!("planner = \"{planner}\""),
        ));
        let a = &s.actors[0];
        assert_eq!(
            a.failure.as_deref(),
            Some("unreachable"),
            "{planner}: {a:?}"
        );
        assert_eq!(a.failure_reason.as_deref(), Some("blocked"), "{planner}");
        // It never stood on the blocked goal.
        assert!(!a.path.contains(&Cell::new(3, 17)), "{planner}");
        assert!(seen.put_out.is_empty(), "{planner}");
    }
}

#[test]
fn full_knowledge_learns_every_change_sensing_only_what_is_within_its_radius() {
    // At 1 s a wall falls across column 16 (rows 5 to 15), far ahead of the actor walking
    // along row 10 to [10, 19].
    let grid = wall(16, 5..=15, 1.0, "blocked");
    let where_replanned =
        |actor: &str| -> (Cell, Vec<(SimTime, Cell, Vec<wsan_kernel::SensedCell>)>) {
            let (_, seen) = run(&world(&grid, "{ cell = [10, 19] }", actor));
            let p = seen
                .plans
                .iter()
                .find(|p| p.reason == Reason::Blocked)
                .unwrap_or_else(|| panic!("{actor}: no re-plan"));
            (p.from, seen.sensed)
        };
    let (full, none) = where_replanned("planner = \"astar\"");
    assert!(none.is_empty(), "full knowledge senses nothing");
    // It knew at its first arrival, ten cells from the wall.
    assert_eq!(full, Cell::new(10, 11));
    for radius in [1u32, 3] {
        let (at, sensed) = where_replanned(&format!(
            "planner = \"astar\"\nknowledge = \"sensed\"\nsense_radius_cells = {radius}"
        ));
        // It re-planned where it first saw the wall: within its radius of it, not before.
        assert_eq!(16 - at.col, radius, "radius {radius}: at {at}");
        for (_, from, cells) in &sensed {
            assert!(!cells.is_empty());
            for c in cells {
                assert!(c.cell.chebyshev(*from) <= radius, "{c:?} from {from}");
            }
        }
    }
}

#[test]
fn an_actor_that_knows_no_map_plans_through_what_it_has_not_seen() {
    let obstacles: Vec<String> = (7..=13).map(|r| format!("[{r}, 14]")).collect();
    let grid = format!("obstacles = [{}]", obstacles.join(", "));
    let wall = Cell::new(10, 14);
    for (known, through) in [("initial", false), ("none", true)] {
        let (s, seen) = run(&world(
            &grid,
            "{ cell = [10, 18] }",
            &format!("planner = \"astar\"\nknowledge = \"sensed\"\nknown_map = \"{known}\""),
        ));
        assert_eq!(seen.plans[0].path.contains(&wall), through, "{known}");
        assert_eq!(s.actors[0].replans > 0, through, "{known}");
        assert_eq!(s.fire.extinguished_cells, 1, "{known}");
        // It never stands on an obstacle.
        assert!(
            s.actors[0].path.iter().all(|c| scn_free(&grid, *c)),
            "{known}"
        );
    }
}

fn scn_free(grid: &str, c: Cell) -> bool {
    world(grid, "{ cell = [10, 18] }", "").grid.is_free(c)
}

#[test]
fn an_actor_that_avoids_burning_cells_goes_round_them() {
    // The actor sets off along row 10 for [10, 18]; at 5 s three cells across its way catch
    // fire. An actor that avoids fire goes round them; one that does not walks through.
    let fire = "{ cell = [10, 18] }, { cell = [9, 14], at_s = 5.0 }, { cell = [10, 14], at_s = 5.0 }, { cell = [11, 14], at_s = 5.0 }";
    for knowledge in ["full", "sensed"] {
        for avoid in [false, true] {
            let (s, seen) = run(&world(
                "",
                fire,
                &format!(
                    "planner = \"astar\"\navoid_burning = {avoid}\nknowledge = \"{knowledge}\""
                ),
            ));
            // Until it put out [10, 18], its goal, it entered no other burning cell.
            let first_out = seen.put_out.first().expect("put out").0;
            let walked_through = seen
                .entered_burning
                .iter()
                .any(|&(t, c)| t < first_out && c != Cell::new(10, 18));
            assert_eq!(
                walked_through, !avoid,
                "{knowledge}, avoid {avoid}: {:?}",
                seen.entered_burning
            );
            assert_eq!(
                seen.put_out[0].1,
                Cell::new(10, 18),
                "{knowledge}, avoid {avoid}"
            );
            // It then puts the three out too: a fire it goes to is never closed to it.
            assert_eq!(s.fire.extinguished_cells, 4, "{knowledge}, avoid {avoid}");
            if avoid {
                assert!(s.actors[0].replans >= 1);
            }
        }
    }
}

#[test]
fn all_of_it_is_the_same_under_every_wake_order() {
    let orders = [
        WakeOrder::Descending,
        WakeOrder::Shuffled(3),
        WakeOrder::Shuffled(11),
    ];
    let scn = load(&root().join("configs").join("falling-trees.toml"));
    same_under_wake_orders(&scn, &orders, "falling-trees");
    // A fleet that learns the map, avoids fire and is dispatched centrally.
    let grid = wall(12, 3..=17, 10.0, "blocked");
    let text = format!(
        "seed = 4\n[grid]\nrows = 20\ncols = 20\n{grid}\n[fire]\nmodel = \"automaton\"\nspread_s = 20.0\nburn_s = 300.0\nignitions = [{{ cell = [5, 16] }}, {{ cell = [15, 5] }}]\n[sensors]\nalarm = \"every-cell\"\n[dispatch]\npolicy = \"hungarian\"\n[[actors]]\nplanner = \"dstar-lite\"\nknowledge = \"sensed\"\navoid_burning = true\n[[actors]]\nstart = [1, 1]\nplanner = \"theta\"\nknowledge = \"sensed\"\nknown_map = \"none\"\n[[actors]]\nstart = [20, 20]\nplanner = \"paper\"\navoid_burning = true\n"
    );
    let (s, _) = same_under_wake_orders(&scenario(&text), &orders, "fleet in a changing world");
    assert!(s.actors.iter().map(|a| a.replans).sum::<u64>() > 0);
}

#[test]
fn changes_and_knowledge_keys_are_refused_in_one_line_with_their_key() {
    let cases = [
        (
            "[grid]\nrows = 5\ncols = 5\nchanges = [{ cell = [6, 1], at_s = 1.0, becomes = \"blocked\" }]\n",
            "grid.changes.0.cell",
        ),
        (
            "[grid]\nrows = 5\ncols = 5\nchanges = [{ cell = [3, 3], at_s = 1.0, becomes = \"blocked\" }]\n",
            "actor 0's start",
        ),
        (
            "[grid]\nrows = 5\ncols = 5\nchanges = [{ cell = [1, 1], at_s = 1.0, becomes = \"blocked\" }, { cell = [1, 1], at_s = 1.0, becomes = \"free\" }]\n",
            "changes twice",
        ),
        (
            "[grid]\nrows = 5\ncols = 5\nchanges = [{ cell = [1, 1], at_s = 1.0, becomes = \"fallen\" }]\n",
            "becomes",
        ),
        (
            "[grid]\nrows = 5\ncols = 5\n[[actors]]\nknown_map = \"none\"\n",
            "needs actors.0.knowledge = \"sensed\"",
        ),
        (
            "[grid]\nrows = 5\ncols = 5\n[[actors]]\nknowledge = \"sensed\"\nsense_radius_cells = -1\n",
            "sense_radius_cells",
        ),
        (
            "[grid]\nrows = 5\ncols = 5\n[[actors]]\nplanner = \"dstar\"\n",
            "planner",
        ),
    ];
    for (text, want) in cases {
        let e = Scenario::from_toml_str(text, "bad.toml").expect_err(text);
        let line = e.to_string();
        assert_eq!(line.lines().count(), 1, "{line}");
        assert!(line.contains("bad.toml"), "{line}");
        assert!(line.contains(want), "{want:?} in {line}");
    }
}

/// A random 16 x 16 map with random obstacles, a fire, and random changes (both ways) over
/// the actor's first minutes, as a scenario for `planner` with full knowledge.
fn arb_world(planner: &'static str) -> impl Strategy<Value = Scenario> {
    (
        proptest::collection::vec((1u32..=16, 1u32..=16), 0..40),
        (1u32..=16, 1u32..=16),
        proptest::collection::vec(((1u32..=16, 1u32..=16), 0u32..200, any::<bool>()), 1..30),
        any::<bool>(),
    )
        .prop_filter_map("fire and start free", move |(obs, fire, changes, cut)| {
            let start = (8u32, 8u32);
            let obs: BTreeSet<(u32, u32)> =
                obs.into_iter().filter(|&o| o != start && o != fire).collect();
            if fire == start {
                return None;
            }
            let obstacles: Vec<String> = obs.iter().map(|(r, c)| format!("[{r}, {c}]")).collect();
            let mut seen = BTreeSet::new();
            let changes: Vec<String> = changes
                .into_iter()
                .filter(|&(c, t, _)| c != start && seen.insert((c, t)))
                .map(|((r, c), t, b)| {
                    format!(
                        "{{ cell = [{r}, {c}], at_s = {t}.0, becomes = \"{}\" }}",
                        if b { "blocked" } else { "free" }
                    )
                })
                .collect();
            let text = format!(
                "seed = 1\n[grid]\nrows = 16\ncols = 16\nobstacles = [{}]\nchanges = [{}]\n[fire]\nignitions = [{{ cell = [{}, {}] }}]\n[sensors]\nalarm = \"every-cell\"\n[[actors]]\nstart = [8, 8]\nspeed_mps = 5.0\nplanner = \"{planner}\"\ncorner_cutting = {cut}\n",
                obstacles.join(", "),
                changes.join(", "),
                fire.0,
                fire.1
            );
            Scenario::from_toml_str(&text, "arb.toml").ok()
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Every plan a `dstar-lite` actor makes, first or repaired, costs what a fresh A*
    /// finds on the map it knows then (the true map: full knowledge) from the same cell. The
    /// cell it stands in is open to it; its goal is not when a tree fell on it (a goal it
    /// knows is blocked stays blocked: the plan fails, as A* does there).
    #[test]
    fn every_dstar_lite_plan_costs_what_a_fresh_astar_finds(scn in arb_world("dstar-lite")) {
        let (_, seen) = run(&scn);
        let astar = wsan_plan::AStar { corner_cutting: scn.actors[0].corner_cutting };
        for p in &seen.plans {
            let g = open(&map_at(&scn, p.t), &[p.from]);
            let fresh = astar.cost(&g, p.from, p.to);
            let got = p.reached.then(|| wsan_plan::path_cost(&p.path));
            prop_assert_eq!(got, fresh, "{:?}", p);
            prop_assert_eq!(p.planner, "dstar-lite");
        }
    }

    /// Every `theta` plan sees along each segment on the map it knows then, is no longer
    /// than A*'s path there (without corner cutting) and no shorter than the straight line.
    #[test]
    fn every_theta_plan_sees_along_its_segments(scn in arb_world("theta")) {
        let (_, seen) = run(&scn);
        let astar = wsan_plan::AStar { corner_cutting: false };
        for p in seen.plans.iter().filter(|p| p.reached) {
            let g = open(&map_at(&scn, p.t), &[p.from, p.to]);
            for w in p.path.windows(2) {
                prop_assert!(wsan_plan::theta::line_of_sight(&g, w[0], w[1]), "{:?}", p);
            }
            let len = wsan_plan::path_length(&p.path);
            let grid_len = astar.plan(&g, p.from, p.to).expect("free ends").length();
            prop_assert!(len <= grid_len + 1e-9, "{} > {}: {:?}", len, grid_len, p);
            prop_assert!(len + 1e-9 >= wsan_plan::theta::euclid(p.from, p.to));
        }
    }
}
