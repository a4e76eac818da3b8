//! A fleet: the dispatch policies assign what they say they do, the auction never puts a
//! cell out twice, breakdowns hand every fire on, water runs out and is refilled, and all of
//! it is the same under every wake order.

use std::collections::{BTreeMap, BTreeSet};

use wsan_kernel::{Event, Observer, SimTime, Summary, SummaryObserver, WakeOrder};
use wsan_model::{Cell, Grid, Scenario};
use wsan_plan::Planner;
use wsan_tests::{load, root, same_under_wake_orders};

fn scenario(text: &str) -> Scenario {
    Scenario::from_toml_str(text, "fleet.toml").unwrap_or_else(|e| panic!("{e}"))
}

/// What the fleet's events say.
#[derive(Default)]
struct Fleet {
    /// (time, actor, cell, cost, reassigned).
    assigns: Vec<(SimTime, u32, Cell, u64, bool)>,
    starts: Vec<(SimTime, u32, Cell)>,
    put_out: Vec<(SimTime, u32, Cell)>,
    heard: BTreeSet<Cell>,
    refills: Vec<(SimTime, u32, bool)>,
    refill_plans: u32,
    broke: Vec<(SimTime, u32)>,
}

impl Observer for Fleet {
    fn event(&mut self, t: SimTime, ev: &Event<'_>) {
        match ev {
            Event::Assign {
                actor,
                cell,
                cost,
                reassigned,
                ..
            } => self.assigns.push((t, *actor, *cell, *cost, *reassigned)),
            Event::ExtinguishStart { actor, cell } => self.starts.push((t, *actor, *cell)),
            Event::Extinguished { actor, cell } => self.put_out.push((t, *actor, *cell)),
            Event::ActorAlarm { alarm, .. } => {
                self.heard.insert(*alarm);
            }
            Event::Refill { actor, done, .. } => self.refills.push((t, *actor, *done)),
            Event::Plan { goal, .. } => {
                self.refill_plans += u32::from(*goal == wsan_kernel::Goal::Refill);
            }
            Event::BrokeDown { actor, .. } => self.broke.push((t, *actor)),
            _ => {}
        }
    }
}

fn run(scn: &Scenario) -> (Summary, Fleet) {
    let mut sum = SummaryObserver::new(scn);
    let mut f = Fleet::default();
    wsan_kernel::run(scn, &mut wsan_kernel::Tee(&mut sum, &mut f)).expect("runs");
    (sum.finish(), f)
}

/// A small seeded generator for the tests' random cases (the simulator's own streams are
/// not for tests to draw from).
struct Draw(u64);

impl Draw {
    fn next(&mut self, n: u64) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 33) % n
    }
}

fn cells_toml(cells: &[Cell]) -> String {
    let v: Vec<String> = cells
        .iter()
        .map(|c| format!("[{}, {}]", c.row, c.col))
        .collect();
    format!("[{}]", v.join(", "))
}

/// A 12 x 12 forest whose radio reaches every corner in one hop, so every fire lit at 0 is
/// known to the fleet in the same instant; `n` actors and `n` fires on free cells, random
/// obstacles.
fn simultaneous(seed: u64, n: usize, policy: &str) -> (Scenario, Vec<Cell>, Vec<Cell>) {
    let mut d = Draw(seed);
    let mut taken = BTreeSet::new();
    let mut pick = |d: &mut Draw| loop {
        let c = Cell::new(d.next(12) as u32 + 1, d.next(12) as u32 + 1);
        if taken.insert(c) {
            return c;
        }
    };
    let obstacles: Vec<Cell> = (0..d.next(25)).map(|_| pick(&mut d)).collect();
    let starts: Vec<Cell> = (0..n).map(|_| pick(&mut d)).collect();
    let fires: Vec<Cell> = (0..n).map(|_| pick(&mut d)).collect();
    let ignitions: Vec<String> = fires
        .iter()
        .map(|c| format!("{{ cell = [{}, {}] }}", c.row, c.col))
        .collect();
    let mut text = format!(
        "[grid]\nrows = 12\ncols = 12\nobstacles = {}\n[fire]\nignitions = [{}]\n[sensors]\nalarm = \"every-cell\"\n[radio]\nrange_m = 1000.0\n[dispatch]\npolicy = \"{policy}\"\n",
        cells_toml(&obstacles),
        ignitions.join(", ")
    );
    for s in &starts {
        text.push_str(&format!(
            "[[actors]]\nstart = [{}, {}]\nplanner = \"astar\"\n",
            s.row, s.col
        ));
    }
    (scenario(&text), starts, fires)
}

/// Every way of giving the fires to the actors: the most fires served, then the least cost.
fn brute_force(costs: &[Vec<Option<u64>>]) -> (usize, u128) {
    fn go(
        costs: &[Vec<Option<u64>>],
        r: usize,
        used: &mut [bool],
        got: (usize, u128),
        best: &mut (usize, u128),
    ) {
        if r == costs.len() {
            if got.0 > best.0 || (got.0 == best.0 && got.1 < best.1) {
                *best = got;
            }
            return;
        }
        go(costs, r + 1, used, got, best);
        for c in 0..used.len() {
            if let (false, Some(k)) = (used[c], costs[r][c]) {
                used[c] = true;
                go(costs, r + 1, used, (got.0 + 1, got.1 + u128::from(k)), best);
                used[c] = false;
            }
        }
    }
    let mut best = (0, u128::MAX);
    let mut used = vec![false; costs.first().map_or(0, Vec::len)];
    go(costs, 0, &mut used, (0, 0), &mut best);
    best
}

#[test]
fn hungarian_makes_the_minimum_cost_assignment_brute_force_finds() {
    let mut checked = 0;
    for seed in 0..60u64 {
        let n = 2 + (seed % 4) as usize;
        let (scn, starts, fires) = simultaneous(seed, n, "hungarian");
        let (_, f) = run(&scn);
        let Some(&(first, ..)) = f.assigns.first() else {
            continue;
        };
        // The first dispatch: every actor idle at its start, every fire pending.
        let made: Vec<_> = f.assigns.iter().filter(|a| a.0 == first).collect();
        let grid: &Grid = &scn.grid;
        let astar = wsan_plan::AStar::default();
        let costs: Vec<Vec<Option<u64>>> = starts
            .iter()
            .map(|s| fires.iter().map(|c| astar.cost(grid, *s, *c)).collect())
            .collect();
        let (most, least) = brute_force(&costs);
        assert_eq!(made.len(), most, "seed {seed}: fires served");
        let mut used = BTreeSet::new();
        let mut total = 0u128;
        for &&(_, actor, cell, cost, _) in &made {
            assert!(used.insert(cell), "seed {seed}: {cell} given twice");
            let k = fires.iter().position(|c| *c == cell).expect("a fire");
            assert_eq!(
                Some(cost),
                costs[actor as usize][k],
                "seed {seed}: the cost it says"
            );
            total += u128::from(cost);
        }
        assert_eq!(total, least, "seed {seed}: {made:?}");
        checked += 1;
    }
    assert!(checked >= 50, "only {checked} cases had a dispatch");
}

/// `n` fires that ignite one after another, far enough apart in time that each is put out
/// before the next: for comparing policies fire by fire.
fn one_at_a_time(policy: &str, extra: &str) -> Scenario {
    scenario(&format!(
        "[grid]\nrows = 24\ncols = 24\nobstacles = [[10, 10], [10, 11], [10, 12], [11, 12], [16, 5], [17, 5]]\n\
         [fire]\nignitions = [{{ cell = [3, 4] }}, {{ cell = [20, 20], at_s = 3000 }}, {{ cell = [12, 22], at_s = 6000 }}, {{ cell = [22, 3], at_s = 9000 }}, {{ cell = [11, 11], at_s = 12000 }}]\n\
         [sensors]\nalarm = \"every-cell\"\n[dispatch]\npolicy = \"{policy}\"\n{extra}\n\
         [[actors]]\nstart = [2, 22]\nplanner = \"astar\"\n\
         [[actors]]\nstart = [12, 12]\nplanner = \"paper\"\n\
         [[actors]]\nstart = [23, 2]\nplanner = \"astar\"\nspeed_mps = 2.0\n"
    ))
}

#[test]
fn a_lossless_instant_auction_equals_nearest_for_one_fire_at_a_time() {
    let (ns, nf) = run(&one_at_a_time("nearest", ""));
    let (as_, af) = run(&one_at_a_time(
        "auction",
        "link_latency_ms = 0.0\nlink_loss = 0.0",
    ));
    let who = |f: &Fleet| -> Vec<(u32, Cell, u64)> {
        f.assigns.iter().map(|a| (a.1, a.2, a.3)).collect()
    };
    assert_eq!(who(&af), who(&nf));
    assert_eq!(nf.assigns.len(), 5);
    assert_eq!(as_.fire.extinguished_cells, 5);
    for (a, b) in as_.actors.iter().zip(&ns.actors) {
        assert_eq!(a.extinguished, b.extinguished);
        assert_eq!(a.path, b.path);
    }
    // Not all to one actor: the test compares real choices.
    let actors: BTreeSet<u32> = nf.assigns.iter().map(|a| a.1).collect();
    assert!(actors.len() >= 2, "{:?}", nf.assigns);
}

#[test]
fn an_auction_with_loss_never_puts_a_cell_out_twice_and_assigns_every_fire() {
    let mut lost = 0;
    for seed in 0..30u64 {
        let (mut scn, ..) = simultaneous(seed, 4, "auction");
        scn.dispatch.link_loss = 0.4;
        scn.dispatch.link_latency_ns = 5_000_000;
        scn.seed = seed;
        let (s, f) = run(&scn);
        let mut started = BTreeSet::new();
        for (_, _, c) in &f.starts {
            assert!(
                started.insert(*c),
                "seed {seed}: two actors began to put out {c}"
            );
        }
        let mut out = BTreeSet::new();
        for (_, _, c) in &f.put_out {
            assert!(out.insert(*c), "seed {seed}: {c} put out twice");
        }
        let given: BTreeSet<Cell> = f.assigns.iter().map(|a| a.2).collect();
        for c in &f.heard {
            assert!(
                given.contains(c),
                "seed {seed}: fire {c} heard but never assigned"
            );
        }
        assert_eq!(
            s.fire.burning_at_end, 0,
            "seed {seed}: every fire is put out"
        );
        lost += s.fleet.dispatch.bids_lost;
        assert!(s.fleet.dispatch.bids_lost <= s.fleet.dispatch.bids_sent);
    }
    assert!(
        lost > 0,
        "the links lost no bid: the test would prove nothing"
    );
}

#[test]
fn a_breakdown_hands_every_fire_on_under_every_policy() {
    for policy in ["nearest-start", "nearest", "hungarian", "auction"] {
        // Actor 0 is nearest to both fires and breaks down on its way to the first.
        let scn = scenario(&format!(
            "[grid]\nrows = 20\ncols = 20\n[fire]\nignitions = [{{ cell = [3, 3] }}, {{ cell = [4, 6] }}]\n\
             [sensors]\nalarm = \"every-cell\"\n[dispatch]\npolicy = \"{policy}\"\n\
             [[actors]]\nstart = [8, 8]\nplanner = \"astar\"\nbreaks_down_at_s = 40.0\n\
             [[actors]]\nstart = [18, 18]\nplanner = \"astar\"\n"
        ));
        let (s, f) = run(&scn);
        assert_eq!(f.broke, vec![(40_000_000_000, 0)], "{policy}");
        assert_eq!(s.actors[0].broke_down_ns, Some(40_000_000_000), "{policy}");
        assert!(s.actors[0].extinguished.is_empty(), "{policy}");
        assert_eq!(
            s.actors[1].cells_put_out, 2,
            "{policy}: the other actor put out both"
        );
        assert_eq!(s.fire.burning_at_end, 0, "{policy}");
        let handed: Vec<_> = f.assigns.iter().filter(|a| a.4 && a.1 == 1).collect();
        if policy != "auction" {
            assert!(!handed.is_empty(), "{policy}: {:?}", f.assigns);
            // (`hungarian` may move a fire between working actors before, too.)
            assert!(handed.iter().any(|a| a.0 >= 40_000_000_000), "{policy}");
        }
        // It stopped where it was: no step after the breakdown.
        let path = &s.actors[0].path;
        assert!(path.len() > 1 && path.len() < 9, "{policy}: {path:?}");
    }
}

#[test]
fn water_runs_out_and_the_actor_refills_at_its_start_and_comes_back() {
    for policy in ["nearest-start", "nearest", "hungarian", "auction"] {
        let scn = scenario(&format!(
            "[grid]\nrows = 16\ncols = 16\n[fire]\nignitions = [{{ cell = [2, 2] }}, {{ cell = [2, 4] }}, {{ cell = [4, 2] }}, {{ cell = [14, 14] }}]\n\
             [sensors]\nalarm = \"every-cell\"\n[dispatch]\npolicy = \"{policy}\"\n\
             [[actors]]\nstart = [8, 8]\nplanner = \"astar\"\nwater_cells = 2\nrefill_s = 100.0\n"
        ));
        let (s, f) = run(&scn);
        assert_eq!(s.fire.extinguished_cells, 4, "{policy}");
        let a = &s.actors[0];
        // Two cells, refill, two cells, refill (it comes back empty).
        assert_eq!(a.refills, 2, "{policy}");
        assert_eq!(f.refill_plans, 2, "{policy}");
        let done: Vec<SimTime> = f.refills.iter().filter(|r| r.2).map(|r| r.0).collect();
        let begun: Vec<SimTime> = f.refills.iter().filter(|r| !r.2).map(|r| r.0).collect();
        assert_eq!(done.len(), 2);
        for (b, d) in begun.iter().zip(&done) {
            assert_eq!(d - b, 100_000_000_000, "{policy}: refilling takes refill_s");
        }
        // The third cell is put out after the first refill, at no time with an empty tank.
        assert!(a.extinguished[2].time_ns > done[0], "{policy}");
        assert!(a.extinguished[1].time_ns < begun[0], "{policy}");
        assert!(a.busy_ns > 0 && a.busy_ns <= s.end_ns, "{policy}");
    }
}

#[test]
fn every_policy_is_the_same_under_every_wake_order() {
    let base = load(&root().join("configs/fleet.toml"));
    // `external` waits for a caller: the tests of `Sim` step it (tests/integration/sim.rs).
    for policy in wsan_model::DispatchPolicy::ALL
        .into_iter()
        .filter(|p| *p != wsan_model::DispatchPolicy::External)
    {
        let mut scn = base.clone();
        scn.dispatch.policy = policy;
        if policy == wsan_model::DispatchPolicy::Auction {
            scn.dispatch.link_loss = 0.2;
        }
        let (s0, _) = same_under_wake_orders(
            &scn,
            &[WakeOrder::Descending, WakeOrder::Shuffled(7)],
            policy.name(),
        );
        assert!(s0.fleet.dispatch.assignments > 0, "{}", policy.name());
    }
}

#[test]
fn hungarian_puts_out_the_shipped_fleet_fire_sooner_than_nearest_start() {
    // The shipped scenario's point: a dispatcher that sees the whole fleet does better than
    // the paper's fixed rule on the same seeded fire.
    let base = load(&root().join("configs/fleet.toml"));
    let mut fixed = base.clone();
    fixed.dispatch.policy = wsan_model::DispatchPolicy::NearestStart;
    let (h, _) = run(&base);
    let (n, _) = run(&fixed);
    assert!(h.fire.extinguished_cells > n.fire.extinguished_cells);
    assert!(h.fleet.all_out_ns.is_some() && n.fleet.all_out_ns.is_some());
    let per: BTreeMap<u32, u64> = h.actors.iter().map(|a| (a.id, a.refills)).collect();
    assert!(
        per.values().any(|&r| r > 0),
        "water runs out in the shipped fleet"
    );
    assert!(h.actors[1].broke_down_ns.is_some());
}

#[test]
fn dispatch_keys_outside_their_policy_are_refused_with_their_line() {
    for (text, needle) in [
        (
            "[dispatch]\npolicy = \"nearest\"\nlink_latency_ms = 5.0\n",
            "dispatch.link_latency_ms",
        ),
        ("[dispatch]\nlink_loss = 0.1\n", "dispatch.link_loss"),
        ("[dispatch]\npolicy = \"fastest\"\n", "dispatch.policy"),
        ("[[actors]]\nrefill_s = 10.0\n", "actors.0.refill_s"),
        ("[[actors]]\nwater_cells = 0\n", "actors.0.water_cells"),
        (
            "[[actors]]\nbreaks_down_at_s = -1.0\n",
            "actors.0.breaks_down_at_s",
        ),
        (
            "[dispatch]\npolicy = \"auction\"\nlink_loss = 1.5\n",
            "dispatch.link_loss",
        ),
    ] {
        let e = Scenario::from_toml_str(text, "bad.toml")
            .expect_err(text)
            .to_string();
        assert!(e.contains(needle), "{text}: {e}");
        assert!(
            e.contains("bad.toml:"),
            "{text}: names the file and line: {e}"
        );
        assert_eq!(e.lines().count(), 1, "{e}");
    }
}
