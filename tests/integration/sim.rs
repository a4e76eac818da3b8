//! A run held as a value: `Sim` steps, is looked at, and takes decisions from outside.

use std::collections::BTreeSet;

use wsan_kernel::{
    cell_code, DecideError, Decision, DecisionReason, Order, RunOptions, Sim, StepError, Summary,
    SummaryObserver, Tee,
};
use wsan_model::{Cell, DispatchPolicy, Scenario, SimTime, TraceDetail};
use wsan_tests::{load, root, scenario};
use wsan_trace::{Recorder, Sink, Topic};

/// Every trace message, in order.
#[derive(Default)]
struct Msgs(Vec<(Topic, SimTime, Vec<u8>)>);

impl Sink for Msgs {
    fn push(&mut self, topic: Topic, time_ns: SimTime, data: &[u8]) -> bool {
        self.0.push((topic, time_ns, data.to_vec()));
        true
    }
}

/// The observer a test run reports to: the summary and the trace's messages.
struct Both {
    sum: SummaryObserver,
    rec: Recorder<Msgs>,
}

impl Both {
    fn new(scn: &Scenario) -> Self {
        Both {
            sum: SummaryObserver::new(scn),
            rec: Recorder::new(Msgs::default(), scn),
        }
    }

    fn finish(self) -> (Summary, Vec<(Topic, SimTime, Vec<u8>)>) {
        let s = self.sum.finish();
        let (msgs, _) = self.rec.finish(&s).expect("the trace finishes");
        (s, msgs.0)
    }
}

impl wsan_kernel::Observer for Both {
    fn start(&mut self, layout: &wsan_kernel::Layout, fuel: &[bool]) {
        Tee(&mut self.sum, &mut self.rec).start(layout, fuel);
    }
    fn energy_frames(&self) -> Option<SimTime> {
        wsan_kernel::Observer::energy_frames(&self.rec)
    }
    fn event(&mut self, t: SimTime, ev: &wsan_kernel::Event<'_>) {
        Tee(&mut self.sum, &mut self.rec).event(t, ev);
    }
    fn deliveries(&mut self, t: SimTime, d: &wsan_kernel::Deliveries<'_>) {
        Tee(&mut self.sum, &mut self.rec).deliveries(t, d);
    }
}

/// The summary and trace messages of `scn` run by `wsan_kernel::run`.
fn alone(scn: &Scenario) -> (Summary, Vec<(Topic, SimTime, Vec<u8>)>) {
    let mut both = Both::new(scn);
    wsan_kernel::run(scn, &mut both).expect("runs");
    both.finish()
}

/// A summary behind a wrapper that passes on receivers' copies but not whole rounds.
struct Receivers(SummaryObserver);

impl wsan_kernel::Observer for Receivers {
    fn start(&mut self, layout: &wsan_kernel::Layout, fuel: &[bool]) {
        self.0.start(layout, fuel);
    }
    fn event(&mut self, t: SimTime, ev: &wsan_kernel::Event<'_>) {
        self.0.event(t, ev);
    }
    fn deliveries(&mut self, t: SimTime, d: &wsan_kernel::Deliveries<'_>) {
        self.0.deliveries(t, d);
    }
}

#[test]
fn a_summary_totals_the_same_whether_rounds_reach_it_whole_or_not() {
    for name in [
        "configs/paper-20x20.toml",
        "configs/fleet.toml",
        "configs/falling-trees.toml",
        "configs/random-drop.toml",
        "configs/bench/flood-100.toml",
    ] {
        let scn = load(&root().join(name));
        let mut whole = SummaryObserver::new(&scn);
        wsan_kernel::run(&scn, &mut whole).expect("runs");
        let mut apart = Receivers(SummaryObserver::new(&scn));
        wsan_kernel::run(&scn, &mut apart).expect("runs");
        let (whole, apart) = (whole.finish(), apart.0.finish());
        assert!(whole.messages.delivered > 0, "{name}: copies delivered");
        assert!(whole == apart, "{name}: the summaries differ");
    }
}

fn full(mut scn: Scenario) -> Scenario {
    scn.trace.detail = TraceDetail::Full;
    scn
}

#[test]
fn stepping_gives_what_a_run_gives() {
    let scn = full(load(&root().join("configs/paper-20x20.toml")));
    let want = alone(&scn);
    let mut sim = Sim::new(&scn, Both::new(&scn), RunOptions::default()).expect("starts");
    let mut steps = 0;
    let mut last = 0;
    while sim.step().expect("no decision") {
        assert!(sim.now() >= last, "time goes forward");
        last = sim.now();
        steps += 1;
    }
    assert!(steps > 10, "{steps} steps");
    assert!(sim.is_done());
    assert!(!sim.step().expect("over"), "a run over stays over");
    let got = sim.into_observer().finish();
    assert!(got.0 == want.0, "the summary differs");
    assert!(got.1 == want.1, "the trace differs");
}

#[test]
fn two_sims_stepped_in_turn_each_give_what_they_give_alone() {
    let a = full(load(&root().join("configs/paper-20x20.toml")));
    let mut b = full(load(&root().join("configs/fleet.toml")));
    b.dispatch.policy = DispatchPolicy::Nearest;
    // The same layout twice as well: two runs of one layout on one thread at once.
    let c = Scenario {
        seed: 99,
        ..b.clone()
    };
    let want: Vec<_> = [&a, &b, &c].iter().map(|s| alone(s)).collect();
    let mut sims: Vec<_> = [&a, &b, &c]
        .iter()
        .map(|s| Sim::new(s, Both::new(s), RunOptions::default()).expect("starts"))
        .collect();
    let mut going = vec![true; sims.len()];
    while going.iter().any(|g| *g) {
        for (i, sim) in sims.iter_mut().enumerate() {
            if going[i] {
                going[i] = sim.step().expect("no decision");
            }
        }
    }
    for (i, (sim, want)) in sims.into_iter().zip(want).enumerate() {
        let got = sim.into_observer().finish();
        assert!(got.0 == want.0, "run {i}: the summary differs");
        assert!(got.1 == want.1, "run {i}: the trace differs");
    }
}

#[test]
fn run_until_stops_at_the_time_and_goes_on_from_there() {
    let scn = load(&root().join("configs/fleet.toml"));
    let mut want = SummaryObserver::new(&scn);
    wsan_kernel::run(&scn, &mut want).expect("runs");
    let mut sim =
        Sim::new(&scn, SummaryObserver::new(&scn), RunOptions::default()).expect("as documented");
    assert!(sim.run_until(600_000_000_000).expect("as documented"));
    assert!(sim.now() <= 600_000_000_000 && sim.now() > 0);
    let cells = sim.cells();
    assert_eq!(cells.len(), 900);
    assert!(
        cells.contains(&cell_code::BURNING),
        "the fire burns at 600 s"
    );
    assert_eq!(cells[14 * 30 + 5], cell_code::OBSTACLE);
    assert_eq!(sim.actors().len(), 3);
    assert_eq!(sim.sensors_alive().len(), 900);
    let stats = sim.run_to_end().expect("as documented");
    assert_eq!(stats.end_ns, sim.now());
    assert_eq!(sim.into_observer().finish(), want.finish());
}

#[test]
fn run_until_past_the_last_instant_ends_the_run() {
    let scn = load(&root().join("configs/paper-20x20.toml"));
    let mut want = SummaryObserver::new(&scn);
    wsan_kernel::run(&scn, &mut want).expect("runs");
    let mut sim =
        Sim::new(&scn, SummaryObserver::new(&scn), RunOptions::default()).expect("as documented");
    assert!(!sim.run_until(SimTime::MAX).expect("as documented"));
    assert!(sim.is_done() && sim.next_at().is_none());
    assert!(!sim.step().expect("over"));
    assert_eq!(sim.into_observer().finish(), want.finish());
}

#[test]
fn the_command_line_path_refuses_an_external_run() {
    let mut scn = load(&root().join("configs/fleet.toml"));
    scn.dispatch.policy = DispatchPolicy::External;
    let e = wsan_kernel::run(&scn, &mut wsan_kernel::NullObserver).expect_err("refused");
    assert!(e.to_string().contains("wsan.Sim"), "{e}");
}

/// The documented `nearest` rule, applied from outside: each new alarm, then each fire
/// handed back, that is still pending, to the working actor with the lowest
/// `(busy, cost, index)`, not the one that handed it back; an actor given one is busy.
fn nearest_rule<O: wsan_kernel::Observer>(sim: &mut Sim<'_, O>, d: &Decision) -> Vec<Order> {
    let mut busy: Vec<bool> = d.actors.iter().map(|a| a.busy).collect();
    let pending: BTreeSet<Cell> = d.fires.iter().map(|f| f.cell).collect();
    let mut orders = Vec::new();
    for r in &d.reasons {
        let (from, cell) = match *r {
            DecisionReason::Alarm { cell } => (None, cell),
            DecisionReason::HandedBack { actor, cell } => (Some(actor), cell),
            DecisionReason::Free { .. } => continue,
        };
        if !pending.contains(&cell) {
            continue;
        }
        let mut best: Option<(bool, u64, u32)> = None;
        for a in &d.actors {
            if a.out || Some(a.index) == from {
                continue;
            }
            let Some(c) = sim.cost(a.index, cell).expect("a valid actor and cell") else {
                continue;
            };
            let key = (busy[a.index as usize], c, a.index);
            if best.is_none_or(|b| key < b) {
                best = Some(key);
            }
        }
        if let Some((_, _, j)) = best {
            busy[j as usize] = true;
            orders.push(Order::Fire { actor: j, cell });
        }
    }
    orders
}

/// Drops the policy's name wherever a message gives it.
fn without_policy(msgs: Vec<(Topic, SimTime, Vec<u8>)>) -> Vec<(Topic, SimTime, String)> {
    fn strip(v: &mut serde_json::Value) {
        match v {
            serde_json::Value::Object(m) => {
                m.remove("policy");
                m.values_mut().for_each(strip);
            }
            serde_json::Value::Array(a) => a.iter_mut().for_each(strip),
            _ => {}
        }
    }
    msgs.into_iter()
        .map(|(t, at, data)| {
            let text = match serde_json::from_slice::<serde_json::Value>(&data) {
                Ok(mut v) => {
                    strip(&mut v);
                    v.to_string()
                }
                Err(_) => format!("{data:?}"),
            };
            (t, at, text)
        })
        .collect()
}

/// Each actor's costs to every pending fire weighed together (`Sim::costs`, one search
/// where it can) are its costs weighed one by one (`Sim::cost`).
fn costs_together_are_costs_each<O: wsan_kernel::Observer>(
    sim: &mut Sim<'_, O>,
    d: &Decision,
    label: &str,
) {
    let cells: Vec<Cell> = d.fires.iter().map(|f| f.cell).collect();
    for a in &d.actors {
        let together = sim.costs(a.index, &cells).expect("a valid actor and cells");
        let each: Vec<_> = cells
            .iter()
            .map(|&c| sim.cost(a.index, c).expect("a valid actor and cell"))
            .collect();
        assert_eq!(together, each, "{label}: actor {}'s costs", a.index);
    }
}

/// `scn` under `nearest`, and under `external` decided by the nearest rule: the same.
fn external_nearest_is_nearest(scn: &Scenario, label: &str) -> usize {
    let nearest = Scenario {
        dispatch: wsan_model::DispatchConfig {
            policy: DispatchPolicy::Nearest,
            ..scn.dispatch
        },
        ..scn.clone()
    };
    let external = Scenario {
        dispatch: wsan_model::DispatchConfig {
            policy: DispatchPolicy::External,
            ..scn.dispatch
        },
        ..scn.clone()
    };
    let (mut want_s, want_m) = alone(&nearest);
    let mut sim =
        Sim::new(&external, Both::new(&external), RunOptions::default()).expect("as documented");
    let mut decisions = 0;
    loop {
        if let Some(d) = sim.pending_decision().cloned() {
            decisions += 1;
            costs_together_are_costs_each(&mut sim, &d, label);
            let orders = nearest_rule(&mut sim, &d);
            sim.decide(&orders)
                .unwrap_or_else(|e| panic!("{label}: {e}"));
            continue;
        }
        if !sim.step().expect("decided") {
            break;
        }
    }
    let (got_s, got_m) = sim.into_observer().finish();
    assert_eq!(got_s.fleet.policy, "external");
    want_s.fleet.policy = "external".into();
    assert_eq!(got_s, want_s, "{label}: the summaries differ");
    let (got_m, want_m) = (without_policy(got_m), without_policy(want_m));
    if let Some(i) = (0..got_m.len().min(want_m.len())).find(|&i| got_m[i] != want_m[i]) {
        panic!(
            "{label}: message {i} differs:\n  {:?}\n  {:?}",
            want_m[i], got_m[i]
        );
    }
    assert_eq!(got_m.len(), want_m.len(), "{label}");
    decisions
}

#[test]
fn the_nearest_rule_from_outside_is_nearest_on_the_shipped_fleet() {
    let scn = full(load(&root().join("configs/fleet.toml")));
    let decisions = external_nearest_is_nearest(&scn, "configs/fleet.toml");
    assert!(decisions > 5, "{decisions} decisions");
}

/// A small generator of its own, so the 50 fleets are the same on every machine.
struct Lcg(u64);

impl Lcg {
    fn below(&mut self, n: u64) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 33) % n
    }
}

fn random_fleet(k: u64) -> Scenario {
    let mut r = Lcg(k.wrapping_mul(0x9E37_79B9_7F4A_7C15) + 1);
    let rows = 10 + r.below(16);
    let cols = 10 + r.below(16);
    let cell = |r: &mut Lcg| format!("[{}, {}]", 1 + r.below(rows), 1 + r.below(cols));
    let mut text = format!(
        "seed = {k}\n[grid]\nrows = {rows}\ncols = {cols}\n\
         [fire]\nmodel = \"automaton\"\nfuel_density = 0.9\nspread_s = 40.0\n\
         spread_probability = 0.{}\nburn_s = {}\nignitions = [",
        3 + r.below(5),
        300 + 100 * r.below(8),
    );
    let fires = 1 + r.below(3);
    for f in 0..fires {
        text += &format!("{{ cell = {}, at_s = {}.0 }}, ", cell(&mut r), f * 90);
    }
    text += "]\n[sensors]\nsample_period_s = 5.0\n";
    text += if r.below(2) == 0 {
        "alarm = \"every-cell\"\n"
    } else {
        "alarm = \"new-area\"\n"
    };
    text += "[run]\nuntil_s = 5400.0\n";
    let planners = ["astar", "paper", "dstar-lite", "theta"];
    for a in 0..2 + r.below(3) {
        text += &format!(
            "[[actors]]\nstart = {}\nspeed_mps = {}.0\nplanner = \"{}\"\n\
             extinguish_s_per_cell = 20.0\n",
            cell(&mut r),
            1 + r.below(3),
            planners[r.below(4) as usize],
        );
        if r.below(2) == 0 {
            text += &format!("water_cells = {}\nrefill_s = 60.0\n", 2 + r.below(5));
        }
        if a > 0 && r.below(3) == 0 {
            text += &format!("breaks_down_at_s = {}.0\n", 200 + 100 * r.below(10));
        }
    }
    let mut scn = scenario(&text);
    // A few obstacles, never on a start.
    let starts: Vec<Cell> = scn.actors.iter().map(|a| a.start).collect();
    let mut grid = scn.grid.clone();
    for _ in 0..(rows * cols) / 12 {
        let c = Cell::new(1 + r.below(rows) as u32, 1 + r.below(cols) as u32);
        if !starts.contains(&c) {
            grid.set_blocked(c, true);
        }
    }
    scn.grid = grid;
    full(scn)
}

#[test]
fn the_nearest_rule_from_outside_is_nearest_on_50_random_fleets() {
    let mut decisions = 0;
    for k in 0..50 {
        decisions += external_nearest_is_nearest(&random_fleet(k), &format!("fleet {k}"));
    }
    assert!(decisions > 200, "{decisions} decisions");
}

/// In a world that changes, with actors that learn their map, costs weighed together are
/// still the costs weighed one by one.
#[test]
fn costs_together_are_costs_each_in_a_changing_world() {
    let mut scn = load(&root().join("configs/falling-trees.toml"));
    scn.dispatch.policy = DispatchPolicy::External;
    let mut sim = Sim::new(&scn, Both::new(&scn), RunOptions::default()).expect("as documented");
    let mut decisions = 0;
    loop {
        if let Some(d) = sim.pending_decision().cloned() {
            decisions += 1;
            costs_together_are_costs_each(&mut sim, &d, "falling-trees");
            let orders = nearest_rule(&mut sim, &d);
            sim.decide(&orders).expect("the nearest rule's orders");
            continue;
        }
        if !sim.step().expect("decided") {
            break;
        }
    }
    assert!(decisions > 0, "{decisions} decisions");
}

#[test]
fn a_pending_decision_must_be_answered_and_bad_answers_are_refused() {
    let mut scn = load(&root().join("configs/fleet.toml"));
    scn.dispatch.policy = DispatchPolicy::External;
    let mut sim =
        Sim::new(&scn, SummaryObserver::new(&scn), RunOptions::default()).expect("as documented");
    assert_eq!(sim.decide(&[]), Err(DecideError::NothingPending));
    while sim.pending_decision().is_none() {
        assert!(sim.step().expect("nothing pending yet"));
    }
    let d = sim.pending_decision().cloned().expect("pending");
    assert!(d
        .reasons
        .iter()
        .any(|r| matches!(r, DecisionReason::Alarm { .. })));
    assert_eq!(d.actors.len(), 3);
    assert!(!d.fires.is_empty());
    let fire = d.fires[0].cell;
    // Stepping past it is an error that names it.
    match sim.step() {
        Err(StepError::Undecided { at_ns, reasons }) => {
            assert_eq!(at_ns, d.at_ns);
            assert!(reasons.contains("new alarm"), "{reasons}");
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(sim.run_to_end(), Err(StepError::Undecided { .. })));
    assert_eq!(
        sim.decide(&[Order::Fire {
            actor: 7,
            cell: fire
        }]),
        Err(DecideError::NoSuchActor {
            actor: 7,
            actors: 3
        })
    );
    let nowhere = Cell::new(1, 30);
    assert_eq!(
        sim.decide(&[Order::Fire {
            actor: 0,
            cell: nowhere
        }]),
        Err(DecideError::NotAFire { cell: nowhere })
    );
    assert!(
        sim.pending_decision().is_some(),
        "a refused answer leaves it pending"
    );
    assert!(sim.cost(0, fire).expect("as documented").is_some());
    sim.decide(&[Order::Fire {
        actor: 0,
        cell: fire,
    }])
    .expect("as documented");
    assert!(sim.pending_decision().is_none());
    // Carry on with every decision after: the actors still put out what they are given.
    let mut going = true;
    while going {
        if let Some(d) = sim.pending_decision().cloned() {
            let orders: Vec<Order> = d
                .reasons
                .iter()
                .filter_map(|r| match *r {
                    DecisionReason::Free { actor } => Some(Order::GoHome { actor }),
                    _ => None,
                })
                .collect();
            sim.decide(&orders).expect("as documented");
        }
        going = sim.step().expect("as documented");
    }
    let s = sim.into_observer().finish();
    assert!(s.fleet.dispatch.assignments >= 1);
    assert!(s.fire.extinguished_cells >= 1);
}
