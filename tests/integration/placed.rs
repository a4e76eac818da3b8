//! Sensors that stand anywhere: a flood over a random deployment reaches every sensor at
//! its breadth-first hop distance from the sensors that raised the alarm, each reached
//! sensor broadcasting once to its neighbours in the geometric graph (brute force here).

use std::collections::VecDeque;

use wsan_kernel::{Event, Layout, Node};
use wsan_tests::{run_events, scenario, Owned};

/// `n` sensors dropped uniformly on 30 x 30 cells of 10 m, radio range 15 m (a mean degree
/// of about 9 at 1200), one fire in the middle sensed within 5 m.
fn random_flood(n: u32, h_ms: f64) -> String {
    format!(
        "actors = []\n[grid]\nrows = 30\ncols = 30\ncell_size_m = 10.0\n\
         [fire]\nignitions = [{{ cell = [15, 15] }}]\n\
         [sensors]\ndeployment = \"uniform\"\ncount = {n}\nsensing_range_m = 5.0\n\
         sample_period_s = 0\nalarm = \"every-cell\"\n\
         [radio]\nrange_m = 15.0\nhop_latency_ms = {h_ms}\n[corners]\nlink_latency_ms = 1.0\n"
    )
}

#[test]
fn a_flood_over_a_random_deployment_reaches_each_sensor_at_its_hop_distance() {
    for (n, h_ms, seed) in [(1200, 2.0, 1), (700, 5.0, 2), (2000, 1.0, 3)] {
        let scn = wsan_model::Scenario {
            seed,
            ..scenario(&random_flood(n, h_ms))
        };
        let pts = wsan_world::coverage::positions(&scn);
        assert_eq!(pts.len(), n as usize);
        let r2 = 15.0f64 * 15.0 * (1.0 + 1e-12);
        let near = |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).powi(2) + (a.1 - b.1).powi(2) <= r2;
        let adj: Vec<Vec<usize>> = (0..pts.len())
            .map(|i| {
                (0..pts.len())
                    .filter(|&j| j != i && near(pts[i], pts[j]))
                    .collect()
            })
            .collect();
        let corners = [(0.0, 0.0), (300.0, 0.0), (0.0, 300.0), (300.0, 300.0)];
        let (s, events) = run_events(&scn, seed);
        let layout = Layout {
            rows: 30,
            cols: 30,
            actors: 0,
            placed: Some(n),
        };
        // The sensors that raised the alarm: those whose disc meets the burning cell.
        let sources: Vec<usize> = events
            .iter()
            .filter_map(|(t, e)| match e {
                Owned::Plain(Event::Detection {
                    sensor: Some(s),
                    raised: true,
                    ..
                }) => {
                    assert_eq!(*t, 0);
                    Some(*s as usize)
                }
                _ => None,
            })
            .collect();
        let what = format!("{n} sensors, seed {seed}");
        assert!(!sources.is_empty(), "{what}: some sensor covers the fire");
        let mut hops = vec![u64::MAX; pts.len()];
        let mut queue = VecDeque::new();
        for &s in &sources {
            hops[s] = 0;
            queue.push_back(s);
        }
        while let Some(i) = queue.pop_front() {
            for &j in &adj[i] {
                if hops[j] == u64::MAX {
                    hops[j] = hops[i] + 1;
                    queue.push_back(j);
                }
            }
        }
        let h_ns = (h_ms * 1e6) as u64;
        let mut first = vec![None; pts.len()];
        let (mut to_sensors, mut to_corners) = (0u64, 0u64);
        for (t, e) in &events {
            if let Owned::Plain(Event::Delivery { to, duplicate, .. }) = e {
                match layout.node(*to) {
                    Some(Node::Placed(i)) => {
                        to_sensors += 1;
                        if !duplicate {
                            assert!(first[i as usize].is_none(), "{what}: sensor {i} twice");
                            first[i as usize] = Some(*t);
                        }
                    }
                    Some(Node::Corner(_)) => to_corners += 1,
                    other => panic!("{what}: a delivery to {other:?}"),
                }
            }
        }
        let reached: Vec<usize> = (0..pts.len()).filter(|&i| hops[i] != u64::MAX).collect();
        for i in 0..pts.len() {
            let want = (hops[i] != u64::MAX && hops[i] > 0).then(|| hops[i] * h_ns);
            assert_eq!(
                first[i], want,
                "{what}: sensor {i}'s first copy ({} hops)",
                hops[i]
            );
        }
        let degree: u64 = reached.iter().map(|&i| adj[i].len() as u64).sum();
        assert_eq!(
            to_sensors, degree,
            "{what}: each reached sensor broadcasts once"
        );
        let heard: u64 = reached
            .iter()
            .map(|&i| corners.iter().filter(|&&q| near(q, pts[i])).count() as u64)
            .sum();
        assert_eq!(to_corners, heard, "{what}: copies to the corners");
        assert_eq!(s.messages.sent, reached.len() as u64, "{what}: broadcasts");
        assert!(
            reached.len() * 10 > pts.len() * 9,
            "{what}: most sensors reached"
        );
    }
}

/// Whether the open disc of radius `r` round `p` meets the square of cell `(row, col)`
/// (0-based) of side `l`.
fn meets(p: (f64, f64), r: f64, row: u32, col: u32, l: f64) -> bool {
    let gap = |v: f64, lo: f64| (lo - v).max(v - (lo + l)).max(0.0);
    let d2 = gap(p.0, f64::from(col) * l).powi(2) + gap(p.1, f64::from(row) * l).powi(2);
    d2 < r * r
}

#[test]
fn a_radial_fire_lit_in_a_hole_is_noticed_when_it_reaches_a_cell_a_disc_meets() {
    // Three sensors far from the fire: it is lit where none senses and noticed by each
    // when the front reaches the centre of the first cell its disc meets (closed form: the
    // nearest such centre's distance over the speed), and the cells no disc meets burn
    // unnoticed.
    let positions = "20,20\n180,40\n95,170\n";
    let text = "actors = []\n[grid]\nrows = 20\ncols = 20\ncell_size_m = 10.0\n\
         [fire]\nmodel = \"radial\"\nspeed_mps = 0.5\nignitions = [{ cell = [10, 10] }]\n\
         [run]\nuntil_s = 400\n\
         [sensors]\ndeployment = \"file\"\npositions = \"sensors.csv\"\nsensing_range_m = 8.0\n\
         sample_period_s = 0\ndetection_delay_s = 0\nalarm = \"every-cell\"\n";
    let mut load = |p: &str| {
        (p == "sensors.csv")
            .then(|| positions.to_string())
            .ok_or_else(|| format!("no file {p}"))
    };
    let scn = wsan_model::Scenario::from_toml_str_with(text, "hole.toml", &mut load)
        .unwrap_or_else(|e| panic!("{e}"));
    let (s, events) = run_events(&scn, 1);
    let pts = [(20.0, 20.0), (180.0, 40.0), (95.0, 170.0)];
    let (l, r, v) = (10.0, 8.0, 0.5);
    let fire = (95.0, 95.0);
    let reach = |row: u32, col: u32| {
        let c = ((f64::from(col) + 0.5) * l, (f64::from(row) + 0.5) * l);
        ((c.0 - fire.0).powi(2) + (c.1 - fire.1).powi(2)).sqrt() / v
    };
    for (i, &p) in pts.iter().enumerate() {
        let want = (0..20)
            .flat_map(|row| (0..20).map(move |col| (row, col)))
            .filter(|&(row, col)| meets(p, r, row, col, l))
            .map(|(row, col)| reach(row, col))
            .fold(f64::INFINITY, f64::min);
        assert!(want > 0.0, "the fire starts in a hole");
        let first = events.iter().find_map(|(t, e)| match e {
            Owned::Plain(Event::Detection {
                sensor: Some(k), ..
            }) if *k as usize == i => Some(*t),
            _ => None,
        });
        let want_ns = (want * 1e9).ceil();
        let got = first.unwrap_or_else(|| panic!("sensor {i} noticed the fire")) as f64;
        assert!(
            (got - want_ns).abs() <= 1.0,
            "sensor {i}: {got} ns, closed form {want_ns}"
        );
    }
    // Every cell that caught fire and that no disc meets went unnoticed.
    let unseen = events
        .iter()
        .filter_map(|(_, e)| match e {
            Owned::Plain(Event::Ignition { cell }) => Some(*cell),
            _ => None,
        })
        .filter(|c| !pts.iter().any(|&p| meets(p, r, c.row - 1, c.col - 1, l)))
        .count() as u64;
    let c = s.coverage.expect("a named deployment");
    assert_eq!(c.undetected_cells, unseen);
    assert!(unseen > 300, "{unseen} cells burned unnoticed");
}
