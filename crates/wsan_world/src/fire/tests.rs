//! The world's events against what they must do: spread, burn-out, deaths, Rothermel's front.

mod physics;

use super::*;
use wsan_model::time::seconds_to_clock;
use wsan_model::FireModel;

/// The world's effects, recorded, with the events run in time order.
#[derive(Default)]
struct Log {
    queue: std::collections::BTreeMap<SimTime, Vec<WorldEvent>>,
    happened: Vec<(SimTime, Happened)>,
    /// When, which sensor, which cell.
    detected: Vec<(SimTime, u32, u32)>,
    now: SimTime,
}

impl Effects for Log {
    fn schedule(&mut self, at: SimTime, ev: WorldEvent) {
        self.queue.entry(at).or_default().push(ev);
    }
    fn happened(&mut self, what: Happened) {
        self.happened.push((self.now, what));
    }
    fn detected(&mut self, at: SimTime, sensor: u32, cell: u32) {
        self.detected.push((at, sensor, cell));
    }
}

fn run(text: &str, until: SimTime) -> (World, Log) {
    run_with(text, &[], until)
}

/// As [`run`], with `files` (name, text) for the scenario to read.
fn run_with(text: &str, files: &[(&str, String)], until: SimTime) -> (World, Log) {
    let mut load = |p: &str| {
        files
            .iter()
            .find(|(n, _)| *n == p)
            .map(|(_, t)| t.clone())
            .ok_or_else(|| format!("no file {p}"))
    };
    let scn = Scenario::from_toml_str_with(text, "t.toml", &mut load).expect("valid");
    let mut w = World::new(&scn);
    let mut log = Log::default();
    w.start(&scn, &mut log);
    while let Some((t, evs)) = log.queue.pop_first() {
        if t > until {
            break;
        }
        log.now = t;
        for ev in evs {
            w.apply(t, ev, &mut log);
        }
    }
    (w, log)
}

#[test]
fn a_sure_automaton_burns_a_diamond_one_ring_per_spread() {
    let (w, log) = run(
        "actors = []\n[grid]\nrows = 9\ncols = 9\n[fire]\nmodel = \"automaton\"\nspread_s = 10\nburn_s = 1000\nignitions = [{ cell = [5, 5] }]\n",
        30_000_000_000,
    );
    let lit: Vec<u32> = log
        .happened
        .iter()
        .filter_map(|(_, h)| match h {
            Happened::Ignition(i) => Some(*i),
            _ => None,
        })
        .collect();
    // 1 + 4 + 8 + 12 cells after 0, 10 and 20 and 30 s.
    assert_eq!(lit.len(), 25, "{lit:?}");
    assert!(w.cells()[40].is_burning());
    let at_10s = log
        .happened
        .iter()
        .filter(|(t, h)| *t == 10_000_000_000 && matches!(h, Happened::Ignition(_)))
        .count();
    assert_eq!(at_10s, 4);
}

#[test]
fn a_sensor_dies_only_if_its_cell_still_burns() {
    let text = "actors = []\n[grid]\nrows = 3\ncols = 3\n[fire]\nmodel = \"radial\"\nspeed_mps = 1e-3\nburn_s = 20\nignitions = [{ cell = [2, 2] }]\n[sensors]\nsample_period_s = 0\nsurvive_burning_s = 30\n";
    let (w, log) = run(text, 1_000_000_000_000);
    assert!(
        w.alive(4),
        "it burned out at 20 s, before its sensor's 30 s"
    );
    assert!(log
        .happened
        .contains(&(20_000_000_000, Happened::BurnOut(4))));
    assert_eq!(log.detected[0], (0, 4, 4));
    let (w, _) = run(
        &text.replace("survive_burning_s = 30", "survive_burning_s = 10"),
        1_000_000_000_000,
    );
    assert!(!w.alive(4));
}

#[test]
fn a_front_too_slow_for_the_clock_never_arrives() {
    let (_, log) = run(
        "actors = []\n[grid]\nrows = 5\ncols = 5\n[fire]\nmodel = \"radial\"\nspeed_mps = 1e-300\nignitions = [{ cell = [1, 1] }]\n",
        u64::MAX,
    );
    assert_eq!(log.happened, vec![(0, Happened::Ignition(0))]);
}

/// Each cell's ignition time (ns), row-major, `None` if it never caught.
fn arrivals(log: &Log, cells: usize) -> Vec<Option<SimTime>> {
    let mut at = vec![None; cells];
    for (t, h) in &log.happened {
        if let Happened::Ignition(i) = h {
            at[*i as usize].get_or_insert(*t);
        }
    }
    at
}

const ROTHERMEL: &str = "actors = []\n[grid]\nrows = 21\ncols = 21\ncell_size_m = 10.0\n[fire]\nmodel = \"rothermel\"\nfuel_model = \"GR2\"\nmoisture = { d1h = 0.06, d10h = 0.07, d100h = 0.08, live_herb = 0.6, live_woody = 0.9 }\nignitions = [{ cell = [11, 11] }]\n";

/// On flat uniform fuel with the wind along a grid axis, the fire reaches the cell n
/// steps out along each of the eight grid directions after n times the step's length
/// over the ellipse's rate along that ray (within 1%: the clock's rounding).
#[test]
fn rothermel_arrives_along_each_grid_direction_at_distance_over_the_ray_rate() {
    let text = format!("{ROTHERMEL}wind = {{ speed_mps = 2.0, to_deg = 90.0 }}\n");
    let scn = Scenario::from_toml_str(&text, "t.toml").expect("valid");
    let FireModel::Rothermel(r) = &scn.fire.model else {
        panic!("a rothermel fire")
    };
    let fire = r.fire.expect("GR2 burns");
    assert_eq!(r.head_to_deg(), 90.0, "the head runs with the wind");
    let (_, log) = run(&text, u64::MAX);
    let at = arrivals(&log, 21 * 21);
    for (dr, dc) in MOORE {
        let step_deg = f64::from(dc).atan2(-f64::from(dr)).to_degrees();
        let ros = fire.ros_from_ignition_m_per_min(step_deg - 90.0);
        let step_m = 10.0 * f64::from(dr * dr + dc * dc).sqrt();
        for n in 1..=10i32 {
            let i = ((10 + n * dr) * 21 + 10 + n * dc) as usize;
            let want = f64::from(n) * step_m / ros * 60.0;
            let got = at[i].expect("it caught") as f64 * 1e-9;
            assert!(
                (got - want).abs() <= 0.01 * want,
                "({dr}, {dc}) x {n}: {got} s against {want} s"
            );
        }
    }
    // Downwind first, upwind last.
    let east = at[10 * 21 + 20].expect("caught");
    let west = at[10 * 21].expect("caught");
    assert!(east < west, "{east} {west}");
}

/// With neither wind nor slope the fire spreads the same way in every direction: its
/// arrival times are symmetric under the grid's eight symmetries.
#[test]
fn rothermel_without_wind_or_slope_is_symmetric() {
    let (_, log) = run(ROTHERMEL, u64::MAX);
    let at = arrivals(&log, 21 * 21);
    let t = |r: i32, c: i32| at[((10 + r) * 21 + 10 + c) as usize];
    for r in -10..=10 {
        for c in -10..=10 {
            let a = t(r, c);
            for (x, y) in [(-r, c), (r, -c), (c, r), (-c, -r)] {
                assert_eq!(t(x, y), a, "({r}, {c}) against ({x}, {y})");
            }
        }
    }
    assert!(at.iter().all(Option::is_some), "every cell caught");
}

/// Up a slope the head is faster than on the flat, the fire reaches the top of the grid
/// before the bottom, and a cell burns out after the fuel's flame residence time.
#[test]
fn rothermel_runs_uphill_and_cells_burn_out_after_the_residence_time() {
    let flat = Scenario::from_toml_str(ROTHERMEL, "t.toml").expect("valid");
    let hill = Scenario::from_toml_str(
        &format!("{ROTHERMEL}slope_deg = 20.0\nupslope_to_deg = 0.0\n"),
        "t.toml",
    )
    .expect("valid");
    let (FireModel::Rothermel(f), FireModel::Rothermel(h)) = (&flat.fire.model, &hill.fire.model)
    else {
        panic!("rothermel fires")
    };
    let (f, h) = (f.fire.expect("burns"), h.fire.expect("burns"));
    // Up the slope the head runs at R0 · (1 + φs), φs = 5.275 · β^−0.3 · tan² 20°
    // (Rothermel 1972), and so does the front straight up the grid: the arrival n cells
    // up on the flat over that on the slope is 1 + φs, within the clock's rounding.
    let phi_s = 5.275 * f.packing_ratio.powf(-0.3) * 20f64.to_radians().tan().powi(2);
    let ratio = h.head_ros_m_per_min / f.head_ros_m_per_min;
    assert!(
        (ratio - (1.0 + phi_s)).abs() < 1e-9 * ratio,
        "{ratio} against {}",
        1.0 + phi_s
    );
    let (_, flat_log) = run(ROTHERMEL, u64::MAX);
    let (_, hill_log) = run(&format!("{ROTHERMEL}slope_deg = 20.0\n"), u64::MAX);
    let (a, b) = (arrivals(&flat_log, 21 * 21), arrivals(&hill_log, 21 * 21));
    for n in 1..=10usize {
        let i = (10 - n) * 21 + 10;
        let got = a[i].expect("caught") as f64 / b[i].expect("caught") as f64;
        assert!(
            (got - (1.0 + phi_s)).abs() < 0.01 * got,
            "{n} up: {got} against {}",
            1.0 + phi_s
        );
    }
    let (_, log) = run(&format!("{ROTHERMEL}slope_deg = 20.0\n"), u64::MAX);
    let at = arrivals(&log, 21 * 21);
    let up = at[10].expect("caught"); // row 1, upslope (toward row 1)
    let down = at[20 * 21 + 10].expect("caught");
    assert!(up < down, "{up} {down}");
    let burn = seconds_to_clock(f.residence_time_s).expect("fits");
    assert!(log
        .happened
        .contains(&(burn, Happened::BurnOut(10 * 21 + 10))));
}

#[test]
fn a_non_burnable_rothermel_fuel_never_catches() {
    let text = ROTHERMEL.replace("\"GR2\"", "\"NB1\"");
    let (w, log) = run(&text, u64::MAX);
    assert!(log.happened.is_empty(), "{:?}", log.happened);
    assert!(w.cells().iter().all(|c| !c.has_fuel()));
}

/// A cell put out before the front leaves it passes the fire to no neighbour.
#[test]
fn a_rothermel_cell_put_out_in_time_stops_the_front() {
    let scn = Scenario::from_toml_str(ROTHERMEL, "t.toml").expect("valid");
    let mut w = World::new(&scn);
    let mut log = Log::default();
    w.start(&scn, &mut log);
    let centre = 10 * 21 + 10;
    let mut done = false;
    while let Some((t, evs)) = log.queue.pop_first() {
        log.now = t;
        for ev in evs {
            w.apply(t, ev, &mut log);
        }
        if !done {
            assert!(w.put_out(centre), "it burns at 0");
            done = true;
        }
    }
    let lit = log
        .happened
        .iter()
        .filter(|(_, h)| matches!(h, Happened::Ignition(_)))
        .count();
    assert_eq!(lit, 1, "{:?}", log.happened);
}

#[test]
fn a_sensor_senses_the_cells_its_disc_meets() {
    // Half a cell (the default) meets the sensor's own cell only: the disc touches the
    // neighbours' sides and no more.
    assert_eq!(watched(0.5), vec![(0, 0)]);
    assert_eq!(watched(0.2), vec![(0, 0)]);
    // Just over half a cell reaches the four sides' neighbours; one cell, the diagonal ones
    // too (their nearest corner is sqrt(0.5) away); sqrt(0.5) itself does not reach them.
    assert_eq!(watched(0.5001).len(), 5);
    assert_eq!(watched(0.5_f64.sqrt()).len(), 5);
    assert_eq!(watched(1.0).len(), 9);
    assert_eq!(watched(1.5).len(), 9);
    assert_eq!(watched(1.6).len(), 9 + 4 + 8);
    // Every offset is within range, none twice, and none left out (brute force).
    for r in [0.7, 1.3, 2.0, 3.7] {
        let w = watched(r);
        let mut sorted = w.clone();
        sorted.sort_unstable();
        sorted.dedup();
        assert_eq!(sorted.len(), w.len(), "r = {r}");
        let k = 6;
        let near = |dr: i32, dc: i32| {
            // The square's nearest point, sampled finely, against the open disc.
            (0..=40).any(|a| {
                (0..=40).any(|b| {
                    let (y, x) = (
                        f64::from(dr) - 0.5 + f64::from(a) / 40.0,
                        f64::from(dc) - 0.5 + f64::from(b) / 40.0,
                    );
                    x * x + y * y < r * r - 1e-9
                })
            })
        };
        for dr in -k..=k {
            for dc in -k..=k {
                assert_eq!(w.contains(&(dr, dc)), near(dr, dc), "r = {r}, ({dr}, {dc})");
            }
        }
    }
}

#[test]
fn each_sensor_in_range_samples_a_burning_cell_and_detects_it() {
    // One cell on fire in the middle of 5 x 5 cells of 10 m, sensing range 10 m: the nine
    // sensors round it detect it, each at the first sample, none farther.
    let text = "actors = []\n[grid]\nrows = 5\ncols = 5\n[fire]\nignitions = [{ cell = [3, 3], at_s = 3 }]\n[sensors]\nsample_period_s = 2\ndetection_delay_s = 1\nsensing_range_m = 10\n";
    let (_, log) = run(text, 100_000_000_000);
    let mut seen: Vec<u32> = log.detected.iter().map(|&(_, s, _)| s).collect();
    seen.sort_unstable();
    assert_eq!(seen, vec![6, 7, 8, 11, 12, 13, 16, 17, 18]);
    assert!(log
        .detected
        .iter()
        .all(|&(t, _, c)| t == 5_000_000_000 && c == 12));
    // The default range: its own sensor only.
    let (_, log) = run(&text.replace("sensing_range_m = 10\n", ""), 100_000_000_000);
    assert_eq!(log.detected, vec![(5_000_000_000, 12, 12)]);
}
