//! The paper's scenario end to end: the actor follows the paper planner's path, puts the
//! fire out, comes back, and every time is the sum of its step times.

use wsan_kernel::Event;
use wsan_model::{Cell, Scenario};
use wsan_plan::{Direction, PaperPlanner, Planner};
use wsan_tests::{load, run_events, run_summary, scenario, Owned};

fn step_ns(scn: &Scenario, a: Cell, b: Cell) -> u64 {
    let v = scn.actors[0].speed_mps;
    let l = scn.cell_size_m;
    let s = if a.row != b.row && a.col != b.col {
        std::f64::consts::SQRT_2 * l / v
    } else {
        l / v
    };
    (s * 1e9).round() as u64
}

fn turns(path: &[Cell], mut heading: Option<Direction>) -> (u64, Option<Direction>) {
    let mut n = 0;
    for w in path.windows(2) {
        let d = Direction::of_step(w[0], w[1]).expect("one step");
        n += heading.map_or(0, |h| u64::from(h.turns_to(d)));
        heading = Some(d);
    }
    (n, heading)
}

fn check(scn: &Scenario) {
    let (s, events) = run_events(scn, scn.seed);
    let home = scn.actors[0].start;
    let fire = scn.fire.ignitions[0].cell;
    let go = PaperPlanner.plan(&scn.grid, home, fire).expect("valid");
    let back = PaperPlanner.plan(&scn.grid, fire, home).expect("valid");
    assert!(go.reached && back.reached);
    let a = &s.actors[0];
    let mut expect_path = go.path.clone();
    expect_path.extend_from_slice(&back.path[1..]);
    assert_eq!(
        a.path, expect_path,
        "the actor walks the planner's path there and back"
    );

    let plans: Vec<&Vec<Cell>> = events
        .iter()
        .filter_map(|(_, e)| match e {
            Owned::Plan { path, .. } => Some(path),
            _ => None,
        })
        .collect();
    assert_eq!(plans, vec![&go.path, &back.path]);

    let t_alarm = s.alarm_at_actor_ns.expect("an alarm reached the actor");
    let rot = scn.actors[0].rotation_ns_per_45deg;
    let (turns_go, heading) = turns(&go.path, None);
    let (turns_back, _) = turns(&back.path, heading);
    let sum = |p: &[Cell]| p.windows(2).map(|w| step_ns(scn, w[0], w[1])).sum::<u64>();
    let arrive = t_alarm + sum(&go.path) + turns_go * rot;
    let start = events.iter().find_map(|(t, e)| match e {
        Owned::Plain(Event::ExtinguishStart { cell, .. }) if *cell == fire => Some(*t),
        _ => None,
    });
    assert_eq!(start, Some(arrive));
    let out = arrive + scn.actors[0].extinguish_ns_per_cell;
    assert_eq!(a.extinguished_ns, Some(out));
    assert_eq!(
        a.returned_ns,
        Some(out + sum(&back.path) + turns_back * rot)
    );
    assert_eq!(s.end_ns, out + sum(&back.path) + turns_back * rot);
    assert_eq!(s.fire.extinguished_cells, 1);
    assert_eq!(s.fire.burning_at_end, 0);
    assert!(a.reached && a.failure.is_none());
}

#[test]
fn paper_scenario_end_to_end() {
    check(&load(&wsan_tests::root().join("configs/paper-20x20.toml")));
}

#[test]
fn rotation_time_is_added_per_45_degrees() {
    let mut scn = load(&wsan_tests::root().join("configs/paper-20x20.toml"));
    scn.actors[0].rotation_ns_per_45deg = 2_500_000_000;
    check(&scn);
}

#[test]
fn a_planner_failure_ends_the_mission_and_is_reported() {
    // The fire sits in a pocket the paper's rule cannot leave: livelock.
    let scn = scenario(
        "[grid]\nrows = 9\ncols = 9\nobstacles = [[3, 4], [3, 5], [3, 6], [4, 4], [4, 6], [5, 4], [5, 6]]\n\
         [fire]\nignitions = [{ cell = [1, 5] }]\n[sensors]\nsample_period_s = 0\n\
         [[actors]]\nstart = [7, 5]\nplanner = \"paper\"\n",
    );
    let s = run_summary(&scn, 1);
    let a = &s.actors[0];
    assert!(!a.reached);
    assert_eq!(a.failure.as_deref(), Some("livelock"));
    assert_eq!(a.moves, 0);
    assert_eq!(s.fire.burning_at_end, 1);
    // A* gets there.
    let scn = scenario(
        "[grid]\nrows = 9\ncols = 9\nobstacles = [[3, 4], [3, 5], [3, 6], [4, 4], [4, 6], [5, 4], [5, 6]]\n\
         [fire]\nignitions = [{ cell = [1, 5] }]\n[sensors]\nsample_period_s = 0\n\
         [[actors]]\nstart = [7, 5]\nplanner = \"astar\"\n",
    );
    let s = run_summary(&scn, 1);
    assert!(s.actors[0].reached);
    assert_eq!(s.fire.extinguished_cells, 1);
}

#[test]
fn pending_alarms_are_visited_nearest_first() {
    // The actor leaves for [2,2] on the first alarm. While it is away, fires start at [8,8]
    // and [3,5]; from [2,2] the nearer is [3,5], so it goes there before [8,8].
    let scn = scenario(
        "[grid]\nrows = 20\ncols = 20\n\
         [fire]\nignitions = [{ cell = [2, 2] }, { cell = [8, 8], at_s = 1.0 }, { cell = [3, 5], at_s = 1.0 }]\n\
         [sensors]\nsample_period_s = 0\nalarm = \"every-cell\"\n\
         [[actors]]\nstart = [5, 5]\nplanner = \"astar\"\n",
    );
    let s = run_summary(&scn, 1);
    let order: Vec<Cell> = s.actors[0].extinguished.iter().map(|e| e.cell).collect();
    assert_eq!(
        order,
        vec![Cell::new(2, 2), Cell::new(3, 5), Cell::new(8, 8)]
    );
    assert!(s.actors[0].returned_ns.is_some());
}

#[test]
fn alarms_are_split_between_actors_by_nearest_start() {
    let scn = scenario(
        "[grid]\nrows = 20\ncols = 20\n\
         [fire]\nignitions = [{ cell = [2, 2] }, { cell = [19, 19] }]\n\
         [sensors]\nsample_period_s = 0\nalarm = \"every-cell\"\n\
         [[actors]]\nstart = [5, 5]\nplanner = \"astar\"\n[[actors]]\nstart = [16, 16]\nplanner = \"astar\"\n",
    );
    let s = run_summary(&scn, 1);
    let cells = |i: usize| {
        s.actors[i]
            .extinguished
            .iter()
            .map(|e| e.cell)
            .collect::<Vec<_>>()
    };
    assert_eq!(cells(0), vec![Cell::new(2, 2)]);
    assert_eq!(cells(1), vec![Cell::new(19, 19)]);
    assert!(s
        .actors
        .iter()
        .all(|a| a.returned_ns.is_some() && a.alarms_accepted == 1));
    assert_eq!(s.fire.burning_at_end, 0);
}

#[test]
fn no_actor_runs_the_fire_alone() {
    let scn = scenario(
        "actors = []\n[grid]\nrows = 8\ncols = 8\n[fire]\nignitions = [{ cell = [4, 4] }]\n[sensors]\nsample_period_s = 0\n",
    );
    let s = run_summary(&scn, 1);
    assert!(s.actors.is_empty());
    assert_eq!(s.fire.burning_at_end, 1);
    assert_eq!(s.alarms.reached_corner, 1);
    assert_eq!(s.alarm_at_actor_ns, None);
}
