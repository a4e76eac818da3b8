//! Same scenario and seed ⇒ the same events and summary, whatever the wake order.

use wsan_kernel::{RunOptions, WakeOrder};
use wsan_tests::{load, run_lines, same_under_wake_orders, shipped_configs};

#[test]
fn same_seed_same_events_for_every_shipped_config() {
    for p in shipped_configs() {
        let scn = load(&p);
        let (s1, e1) = run_lines(&scn, scn.seed, RunOptions::default());
        let (s2, e2) = run_lines(&scn, scn.seed, RunOptions::default());
        assert_eq!(s1, s2, "{}", p.display());
        assert_eq!(e1, e2, "{}", p.display());
        assert!(e1.len() > 10, "{}: a real run", p.display());
    }
}

#[test]
fn wake_and_spawn_order_cannot_reach_the_result() {
    for p in shipped_configs() {
        let scn = load(&p);
        same_under_wake_orders(
            &scn,
            &[
                WakeOrder::Descending,
                WakeOrder::Shuffled(1),
                WakeOrder::Shuffled(99),
            ],
            &p.display().to_string(),
        );
    }
}

#[test]
fn events_come_in_non_decreasing_time() {
    for p in shipped_configs() {
        let scn = load(&p);
        let (_, e) = run_lines(&scn, scn.seed, RunOptions::default());
        assert!(e.windows(2).all(|w| w[0].0 <= w[1].0), "{}", p.display());
    }
}

#[test]
fn a_different_seed_changes_a_random_scenario() {
    let scn = load(&wsan_tests::root().join("configs/dense-forest.toml"));
    let (a, _) = run_lines(&scn, 1, RunOptions::default());
    let (b, _) = run_lines(&scn, 2, RunOptions::default());
    assert_ne!(a, b);
}

/// The summary fed one event at a time: every delivery through `Observer::event`, as the
/// trace recorder and replay feed it, instead of the batches the kernel hands out.
struct OneByOne(wsan_kernel::SummaryObserver);

impl wsan_kernel::Observer for OneByOne {
    fn start(&mut self, layout: &wsan_kernel::Layout, fuel: &[bool]) {
        self.0.start(layout, fuel);
    }
    fn event(&mut self, t: wsan_kernel::SimTime, ev: &wsan_kernel::Event<'_>) {
        self.0.event(t, ev);
    }
}

#[test]
fn the_summary_is_the_same_from_batched_and_single_deliveries() {
    for p in shipped_configs() {
        let scn = load(&p);
        let mut single = OneByOne(wsan_kernel::SummaryObserver::new(&scn));
        wsan_kernel::run(&scn, &mut single).expect("runtime starts");
        let single = single.0.finish();
        assert!(
            single.messages.delivered > 0 || scn.fire.ignitions.is_empty(),
            "{}",
            p.display()
        );
        assert_eq!(
            wsan_tests::run_summary(&scn, scn.seed),
            single,
            "{}",
            p.display()
        );
    }
}

#[test]
fn a_run_that_skips_its_teardown_gives_the_same_result_and_leaves_the_thread_usable() {
    let scn = load(&wsan_tests::root().join("configs/paper-20x20.toml"));
    let base = wsan_tests::run_summary(&scn, scn.seed);
    let mut obs = wsan_kernel::SummaryObserver::new(&scn);
    let opts = RunOptions {
        skip_teardown: true,
        ..RunOptions::default()
    };
    let stats = wsan_kernel::run_with(&scn, &mut obs, opts).expect("runtime starts");
    assert!(stats.wakes > 400, "every sensor took part");
    assert_eq!(obs.finish(), base);
    // The same thread runs on as before.
    assert_eq!(wsan_tests::run_summary(&scn, scn.seed), base);
}

#[test]
fn runs_on_one_thread_reuse_its_parked_tasks_without_changing_a_result() {
    let paper = load(&wsan_tests::root().join("configs/paper-20x20.toml"));
    let forest = load(&wsan_tests::root().join("configs/dense-forest.toml"));
    // Each run as a fresh thread does it, with no task kept from an earlier run.
    let fresh = |scn: &wsan_model::Scenario, seed: u64| {
        let scn = scn.clone();
        std::thread::spawn(move || run_lines(&scn, seed, RunOptions::default()))
            .join()
            .expect("a fresh thread runs")
    };
    let mut spawned = Vec::new();
    for (scn, seed) in [
        (&paper, 1),
        (&paper, 2),
        (&forest, 1),
        (&paper, 1),
        (&paper, 1),
    ] {
        let scn = &wsan_model::Scenario {
            seed,
            ..scn.clone()
        };
        let mut sum = wsan_kernel::SummaryObserver::new(scn);
        let mut lines = wsan_tests::Lines::default();
        let stats = wsan_kernel::run_with(
            scn,
            &mut wsan_kernel::Tee(&mut sum, &mut lines),
            RunOptions::default(),
        )
        .expect("runtime starts");
        let (s, e) = fresh(scn, seed);
        assert_eq!(sum.finish(), s, "seed {seed}");
        assert_eq!(lines.0, e, "seed {seed}");
        spawned.push(stats.tasks);
    }
    // 400 sensors, 4 corners and the actor; then none (every task is parked and woken
    // again: a node's state lives in its kind's table, fresh each run), until the layout
    // changes.
    assert_eq!(spawned[0], 405);
    assert_eq!(spawned[1], 0);
    assert!(spawned[2] > 1);
    assert_eq!(spawned[3], 405);
    assert_eq!(spawned[4], 0);
}
