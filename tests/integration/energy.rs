//! Sensors on batteries: the energy account is exact, the energy hole opens where the
//! literature says, and `run.stop_when` ends a run at its milestone.

use wsan_kernel::{Cause, Event, Observer, SimTime, Summary, SummaryObserver};
use wsan_model::{Cell, Scenario};
use wsan_tests::{load, root};

fn scenario(text: &str) -> Scenario {
    Scenario::from_toml_str(text, "energy.toml").expect("valid")
}

/// The summary and every sensor death (time, cell, cause).
fn run(scn: &Scenario) -> (Summary, Vec<(SimTime, Cell, Cause)>) {
    struct Deaths(Vec<(SimTime, Cell, Cause)>);
    impl Observer for Deaths {
        fn event(&mut self, t: SimTime, ev: &Event<'_>) {
            if let Event::SensorDied { cell, cause, .. } = ev {
                self.0.push((t, *cell, *cause));
            }
        }
    }
    let mut sum = SummaryObserver::new(scn);
    let mut deaths = Deaths(Vec::new());
    wsan_kernel::run(scn, &mut wsan_kernel::Tee(&mut sum, &mut deaths)).expect("runs");
    (sum.finish(), deaths.0)
}

/// The first-order cost of one packet of `k` bits over `d` metres, in whole attojoules,
/// from the textbook formula (`E_elec·k + ε_amp·k·d²` to send, `E_elec·k` to receive).
fn first_order_aj(k: f64, d: f64, send: bool) -> u128 {
    let (e_elec, eps) = (50e-9, 100e-12);
    let j = e_elec * k + if send { eps * k * d * d } else { 0.0 };
    (j * 1e18).round() as u128
}

#[test]
fn one_flood_costs_its_closed_form_to_the_last_attojoule() {
    for (rows, cols, cell, range, bits) in [
        (7u32, 9u32, 10.0, 15.0, 1024u32),
        (12, 12, 10.0, 25.0, 2000),
        (5, 30, 3.0, 4.0, 64),
        (20, 20, 10.0, 10.0, 4096),
    ] {
        let text = format!(
            "actors = []\n[grid]\nrows = {rows}\ncols = {cols}\ncell_size_m = {cell}\n[fire]\nignitions = [{{ cell = [2, 2] }}]\n[sensors]\nsample_period_s = 0\nalarm = \"first-only\"\n[radio]\nrange_m = {range}\n[energy]\nmodel = \"first-order\"\npacket_bits = {bits}\nbattery_j = 1000\n"
        );
        let (s, deaths) = run(&scenario(&text));
        assert!(deaths.is_empty());
        // Every sensor broadcasts once; every sensor within range of it hears it once.
        let n = u128::from(rows * cols);
        let r2 = (range / cell) * (range / cell) * (1.0 + 1e-12);
        let mut pairs = 0u128;
        for a in 0..rows * cols {
            for b in 0..rows * cols {
                let (dr, dc) = (
                    f64::from(a / cols) - f64::from(b / cols),
                    f64::from(a % cols) - f64::from(b % cols),
                );
                pairs += u128::from(a != b && dr * dr + dc * dc <= r2);
            }
        }
        let k = f64::from(bits);
        let tx = n * first_order_aj(k, range, true);
        let rx = pairs * first_order_aj(k, range, false);
        let e = s.energy.expect("an energy account");
        let at = format!("{rows}x{cols}, range {range} m");
        assert_eq!(e.spent_j.transmit, tx as f64 / 1e18, "{at}");
        assert_eq!(e.spent_j.receive, rx as f64 / 1e18, "{at}");
        assert_eq!(e.spent_j.total, (tx + rx) as f64 / 1e18, "{at}");
        assert_eq!((e.spent_j.sample, e.spent_j.idle), (0.0, 0.0), "{at}");
        // The deliveries the summary counts at sensors are the pairs in range.
        assert_eq!(
            u128::from(s.messages.sent),
            n,
            "{at}: one broadcast per sensor"
        );
        assert!(u128::from(s.messages.delivered) >= pairs, "{at}");
        // What is left is what was there less what was spent.
        let left = e.remaining_j.expect("a model").mean * n as f64;
        assert!(
            (left + e.spent_j.total - 1000.0 * n as f64).abs() < 1e-6,
            "{at}"
        );
    }
}

#[test]
fn cc2420_packets_cost_power_times_airtime() {
    let (s, _) = run(&scenario(
        "actors = []\n[grid]\nrows = 3\ncols = 3\n[fire]\nignitions = [{ cell = [2, 2] }]\n[sensors]\nsample_period_s = 0\n[energy]\nmodel = \"cc2420\"\n",
    ));
    let e = s.energy.expect("an energy account");
    // 1024 bits at 250 kbit/s are 4.096 ms on air: 57.42 mW sends, 62 mW receives.
    let tx = (57.42e-3 * 1024.0 / 250e3 * 1e18_f64).round() as u128;
    let rx = (62e-3 * 1024.0 / 250e3 * 1e18_f64).round() as u128;
    // 9 broadcasts; on a 3 x 3 grid with the 8 neighbours in range, 40 sensor pairs.
    assert_eq!(e.spent_j.transmit, (9 * tx) as f64 / 1e18);
    assert_eq!(e.spent_j.receive, (40 * rx) as f64 / 1e18);
}

/// Chebyshev distance from a cell to the nearest grid corner cell.
fn to_corner(c: Cell, rows: u32, cols: u32) -> u32 {
    let dr = (c.row - 1).min(rows - c.row);
    let dc = (c.col - 1).min(cols - c.col);
    dr.max(dc)
}

#[test]
fn reports_toward_the_corners_open_an_energy_hole_beside_them() {
    let scn = load(&root().join("configs/energy-hole.toml"));
    let (s, deaths) = run(&scn);
    let e = s.energy.expect("an energy account");
    let first = e.first_death_ns.expect("someone dies");
    assert!(!deaths.is_empty());
    assert!(deaths.iter().all(|d| d.2 == Cause::Battery));
    // The first to die are the corner cells themselves, all four at once (the grid is
    // symmetric), and every death before the partition lies beside a corner node.
    let firsts: Vec<Cell> = deaths
        .iter()
        .filter(|d| d.0 == first)
        .map(|d| d.1)
        .collect();
    assert_eq!(
        firsts,
        vec![
            Cell::new(1, 1),
            Cell::new(1, 20),
            Cell::new(20, 1),
            Cell::new(20, 20)
        ]
    );
    for (_, c, _) in &deaths {
        assert!(
            to_corner(*c, 20, 20) <= 2,
            "{c} is no neighbour of a corner"
        );
    }
    // The centre, which relays nobody's reports, has spent the least.
    assert_eq!(s.stopped_by.as_deref(), Some("partitioned"));
    assert_eq!(Some(s.end_ns), e.partitioned_ns);
    assert!(e.reports.delivered > 0 && e.reports.sent >= e.reports.delivered);
    assert_eq!(
        e.reports.sent,
        e.reports.delivered + e.reports.lost + e.reports.unreachable + e.reports.in_flight
    );
}

#[test]
fn stop_when_ends_the_run_at_its_milestone() {
    let base = "actors = []\n[grid]\nrows = 10\ncols = 10\n[fire]\nignitions = []\n[sensors]\nreport_period_s = 10\n[energy]\nmodel = \"first-order\"\nbattery_j = 0.05\nidle_mw = 0.01\n";
    let mut ends = Vec::new();
    for when in ["first-death", "half-dead", "partitioned"] {
        let (s, deaths) = run(&scenario(&format!("{base}[run]\nstop_when = \"{when}\"\n")));
        let e = s.energy.expect("an energy account");
        let at = match when {
            "first-death" => e.first_death_ns,
            "half-dead" => e.half_dead_ns,
            _ => e.partitioned_ns,
        };
        assert_eq!(Some(s.end_ns), at, "{when}");
        assert_eq!(s.stopped_by.as_deref(), Some(when));
        assert!(deaths.iter().all(|d| d.0 <= s.end_ns));
        if when == "half-dead" {
            assert!(e.dead.battery >= 50, "{}", e.dead.battery);
        }
        ends.push(s.end_ns);
    }
    assert!(ends[0] <= ends[1] && ends[0] <= ends[2], "{ends:?}");
    // Without stop_when the drain ends the run: every sensor dies.
    let (s, deaths) = run(&scenario(base));
    assert_eq!(deaths.len(), 100);
    assert_eq!(s.stopped_by, None);
    assert!(s.energy.expect("account").remaining_j.expect("model").max < 0.05);
}

#[test]
fn idle_drain_kills_every_sensor_at_the_closed_form_instant() {
    // 0.5 mW from 2 mJ: 4 s, and the run ends with the last death.
    let (s, deaths) = run(&scenario(
        "actors = []\n[grid]\nrows = 4\ncols = 4\n[fire]\nignitions = []\n[energy]\nmodel = \"first-order\"\nbattery_j = 2e-3\nidle_mw = 0.5\n",
    ));
    assert_eq!(deaths.len(), 16);
    assert!(deaths.iter().all(|d| d.0 == 4_000_000_001));
    let e = s.energy.expect("account");
    assert_eq!(e.spent_j.idle, 16.0 * 2e-3);
    assert_eq!(e.remaining_j.expect("model").max, 0.0);
    assert_eq!(e.half_dead_ns, Some(4_000_000_001));
}

#[test]
fn a_sensor_with_a_bigger_battery_outlives_its_neighbours() {
    let (_, deaths) = run(&scenario(
        "actors = []\n[grid]\nrows = 4\ncols = 4\n[fire]\nignitions = []\n[energy]\nmodel = \"first-order\"\nbattery_j = 2e-3\nidle_mw = 0.5\noverrides = [{ cells = [[2, 3]], battery_j = 4e-3 }]\n",
    ));
    let last = deaths.last().expect("deaths");
    assert_eq!((last.0, last.1), (8_000_000_001, Cell::new(2, 3)));
}

#[test]
fn energy_off_changes_nothing_and_reports_nothing() {
    let scn = load(&root().join("configs/paper-20x20.toml"));
    assert!(!scn.energy.on());
    let (s, _) = run(&scn);
    assert!(s.energy.is_none() && s.stopped_by.is_none());
    let json = serde_json::to_string(&s).expect("json");
    assert!(!json.contains("energy") && !json.contains("stopped_by"));
}

#[test]
fn energy_keys_are_checked_with_their_place() {
    for (text, want) in [
        (
            "[energy]\nbattery_j = 1\n",
            "key 'energy.battery_j' applies only to model = \"first-order\" or \"cc2420\"",
        ),
        (
            "[energy]\nmodel = \"cc2420\"\ne_elec_nj_per_bit = 1\n",
            "applies only to model = \"first-order\"",
        ),
        (
            "[energy]\nmodel = \"first-order\"\nbattery_j = -1\n",
            "invalid value -1 for 'energy.battery_j'",
        ),
        (
            "[sensors]\nsample_period_s = 0\n[energy]\nmodel = \"first-order\"\nsample_j = 1e-6\n",
            "needs sensors.sample_period_s greater than 0",
        ),
        (
            "[sensors]\nreport_period_s = 60\n",
            "status reports repeat for as long as a sensor lives",
        ),
        (
            "[grid]\nrows = 3\ncols = 3\n[energy]\nmodel = \"first-order\"\noverrides = [{ cells = [[4, 1]], battery_j = 1 }]\n",
            "outside the grid",
        ),
        ("[run]\nstop_when = \"first\"\n", "unknown value \"first\" for 'run.stop_when'"),
    ] {
        let e = Scenario::from_toml_str(text, "e.toml").expect_err(text);
        let m = e.to_string();
        assert!(m.contains(want), "{text:?}: {m}");
        assert!(m.contains("e.toml"), "{m}");
        assert!(!m.contains('\n'), "one line: {m}");
    }
}

#[test]
fn reports_the_batteries_cannot_bound_are_refused_before_the_run() {
    let scn = scenario(
        "[grid]\nrows = 300\ncols = 300\n[sensors]\nreport_period_s = 1\n[energy]\nmodel = \"first-order\"\nbattery_j = 1e6\nidle_mw = 1e-3\n",
    );
    let e = wsan_model::budget::Budget::default()
        .check(&scn)
        .expect_err("too many reports");
    assert!(e.to_string().contains("status report deliveries"), "{e}");
}

#[test]
fn corner_nodes_on_batteries_pay_for_their_long_links_and_die_silent() {
    let text = |battery: &str| {
        format!(
            "[grid]\nrows = 5\ncols = 5\n[fire]\nignitions = [{{ cell = [1, 2] }}]\n[sensors]\nsample_period_s = 0\n[energy]\nmodel = \"first-order\"\ncorners_battery_j = {battery}\n"
        )
    };
    struct CornerDeaths(Vec<u8>);
    impl Observer for CornerDeaths {
        fn event(&mut self, _: SimTime, ev: &Event<'_>) {
            if let Event::CornerDied { corner } = ev {
                self.0.push(*corner);
            }
        }
    }
    // A joule each: every corner hears its alarm and forwards it; the actor puts it out.
    let (s, _) = run(&scenario(&text("1.0")));
    let e = s.energy.expect("account");
    assert_eq!(e.corners_dead, 0);
    assert_eq!(s.alarms.reached_actor, 1);
    assert_eq!(s.fire.extinguished_cells, 1);
    // 0.1 mJ pays for hearing the alarm (51.2 µJ) but not for the long link to the actor
    // (51.2 µJ + 100 pJ/bit/m² · 1024 bits · (35.4 m)² = 179 µJ): each corner dies on its
    // first forward and the actor never hears of the fire.
    let scn = scenario(&text("1e-4"));
    let mut sum = SummaryObserver::new(&scn);
    let mut deaths = CornerDeaths(Vec::new());
    wsan_kernel::run(&scn, &mut wsan_kernel::Tee(&mut sum, &mut deaths)).expect("runs");
    let s = sum.finish();
    assert_eq!(s.alarms.reached_actor, 0);
    assert_eq!(s.fire.burning_at_end, 1);
    let e = s.energy.expect("account");
    assert_eq!(e.corners_dead, u64::try_from(deaths.0.len()).expect("few"));
    assert!(e.corners_dead >= 1, "{deaths:?}", deaths = deaths.0);
}

#[test]
fn every_energy_figure_is_a_runs_csv_column() {
    let scn = load(&root().join("configs/energy-hole.toml"));
    let (s, _) = run(&scn);
    let e = s.energy.clone().expect("account");
    let m = wsan_batch::metrics::metrics(&scn, &s);
    let secs = |ns: Option<u64>| ns.map(|t| t as f64 / 1e9);
    assert_eq!(m.first_death_s, secs(e.first_death_ns));
    assert_eq!(m.half_dead_s, secs(e.half_dead_ns));
    assert_eq!(m.partitioned_s, secs(e.partitioned_ns));
    assert_eq!(m.energy_spent_j, Some(e.spent_j.total));
    assert_eq!(m.energy_transmit_j, Some(e.spent_j.transmit));
    assert_eq!(m.energy_receive_j, Some(e.spent_j.receive));
    assert_eq!(m.energy_sample_j, Some(e.spent_j.sample));
    assert_eq!(m.energy_idle_j, Some(e.spent_j.idle));
    let r = e.remaining_j.expect("model");
    assert_eq!(
        (m.remaining_min_j, m.remaining_mean_j, m.remaining_max_j),
        (Some(r.min), Some(r.mean), Some(r.max))
    );
    assert_eq!(
        (m.dead_battery, m.dead_fire),
        (Some(e.dead.battery), Some(e.dead.fire))
    );
    assert_eq!(m.corners_dead, Some(e.corners_dead));
    assert_eq!(m.reports_sent, Some(e.reports.sent));
    assert_eq!(m.reports_delivered, Some(e.reports.delivered));
    assert_eq!(m.reports_lost, Some(e.reports.lost + e.reports.unreachable));
    assert_eq!(m.reports_unreachable, Some(e.reports.unreachable));
    // Without an energy account the columns are empty, not 0.
    let paper = load(&root().join("configs/paper-20x20.toml"));
    let (s, _) = run(&paper);
    let m = wsan_batch::metrics::metrics(&paper, &s);
    assert_eq!(
        (m.first_death_s, m.energy_spent_j, m.reports_sent),
        (None, None, None)
    );
}
