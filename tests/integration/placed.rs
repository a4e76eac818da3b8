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
