//! The flood worked example, deduplication at every node kind, loss, dead sensors.

use wsan_kernel::{Event, Layout, Node};
use wsan_model::Cell;
use wsan_tests::{run_events, run_summary, scenario, Owned};

fn flood(n: u32, src: Cell, h_ms: f64, k_ms: f64) -> String {
    format!(
        "[grid]\nrows = {n}\ncols = {n}\n[fire]\nignitions = [{{ cell = [{}, {}] }}]\n\
         [sensors]\nsample_period_s = 0\nalarm = \"every-cell\"\n\
         [radio]\nhop_latency_ms = {h_ms}\n[corners]\nlink_latency_ms = {k_ms}\n",
        src.row, src.col
    )
}

#[test]
fn worked_example_for_several_sizes_sources_and_latencies() {
    let cases = [
        (20, Cell::new(3, 17), 5.0, 10.0),
        (20, Cell::new(1, 1), 5.0, 10.0),
        (7, Cell::new(4, 4), 1.0, 1.0),
        (16, Cell::new(16, 1), 2.5, 0.5),
        (33, Cell::new(9, 9), 1.0, 3.0),
        (2, Cell::new(2, 2), 4.0, 4.0),
        (1, Cell::new(1, 1), 1.0, 1.0),
    ];
    for (n, src, h, k) in cases {
        let scn = scenario(&flood(n, src, h, k));
        let (s, events) = run_events(&scn, 1);
        let layout = Layout {
            rows: n,
            cols: n,
            actors: 1,
            placed: None,
        };
        let n64 = u64::from(n);
        let sensor_deliveries = 2 * (2 * n64 * (n64 - 1) + 2 * (n64 - 1) * (n64 - 1));
        let mut to_sensors = 0;
        let mut to_corners = [0; 4];
        let mut to_actor = Vec::new();
        for (t, e) in &events {
            if let Owned::Plain(Event::Delivery { to, .. }) = e {
                match layout.node(*to) {
                    Some(Node::Sensor(_)) => to_sensors += 1,
                    Some(Node::Corner(c)) => to_corners[c as usize] += 1,
                    Some(Node::Actor(_)) => to_actor.push(*t),
                    Some(Node::Placed(_)) | None => panic!("delivery to unknown node {to}"),
                }
            }
        }
        let what = format!("{n}x{n} from {src}, h = {h} ms, k = {k} ms");
        assert_eq!(
            to_sensors, sensor_deliveries,
            "{what}: sensor-to-sensor deliveries"
        );
        // On a 1 x 1 grid the one sensor is the corner cell of all four corners.
        assert_eq!(
            to_corners,
            [1, 1, 1, 1],
            "{what}: each corner hears one copy"
        );
        assert_eq!(to_actor.len(), 4, "{what}: the actor receives four copies");
        let corners = [
            Cell::new(1, 1),
            Cell::new(1, n),
            Cell::new(n, 1),
            Cell::new(n, n),
        ];
        let hops = corners
            .iter()
            .map(|c| u64::from(src.chebyshev(*c)))
            .min()
            .unwrap_or(0);
        let (h_ns, k_ns) = ((h * 1e6) as u64, (k * 1e6) as u64);
        let expect = h_ns * (1 + hops) + k_ns;
        assert_eq!(
            s.alarm_at_actor_ns,
            Some(expect),
            "{what}: first copy at the actor"
        );
        assert_eq!(to_actor.iter().min(), Some(&expect));
        let cells = n64 * n64;
        assert_eq!(
            s.messages.sent,
            cells + 4,
            "{what}: every sensor broadcasts once, every corner forwards once"
        );
        assert_eq!(s.messages.delivered, sensor_deliveries + 4 + 4);
        assert_eq!(s.messages.duplicates, sensor_deliveries - (cells - 1) + 3);
        assert_eq!(s.messages.lost, 0);
    }
}

#[test]
fn every_node_kind_deduplicates() {
    let scn = scenario(&flood(12, Cell::new(5, 7), 1.0, 1.0));
    let (_, events) = run_events(&scn, 1);
    let layout = Layout {
        rows: 12,
        cols: 12,
        actors: 1,
        placed: None,
    };
    let mut transmits = vec![0u32; 144 + 5];
    let mut forwards = [0; 4];
    let mut actor_firsts = 0;
    for (_, e) in &events {
        match e {
            Owned::Plain(Event::Transmit { from, to: None, .. }) => transmits[*from as usize] += 1,
            Owned::Plain(Event::CornerForward { corner, .. }) => forwards[*corner as usize] += 1,
            Owned::Plain(Event::Delivery {
                to,
                duplicate: false,
                ..
            }) if layout.node(*to) == Some(Node::Actor(0)) => actor_firsts += 1,
            _ => {}
        }
    }
    assert!(
        transmits[..144].iter().all(|&t| t == 1),
        "each sensor rebroadcasts exactly once"
    );
    assert_eq!(
        forwards,
        [1, 1, 1, 1],
        "each corner forwards the first copy only"
    );
    assert_eq!(
        actor_firsts, 1,
        "the actor acts on one copy and counts three duplicates"
    );
}

#[test]
fn lossy_links_reproduce_per_seed_and_differ_across_seeds() {
    let scn = scenario(&format!(
        "{}[radio]\nhop_latency_ms = 1.0\nloss = 0.2\njitter_ms = 3.0\n",
        flood_no_radio(15, Cell::new(8, 8))
    ));
    let a = run_summary(&scn, 11);
    let b = run_summary(&scn, 11);
    let c = run_summary(&scn, 12);
    assert_eq!(a, b);
    assert!(a.messages.lost > 0);
    assert_ne!(a.messages, c.messages, "another seed loses other copies");
    // Every scheduled copy is either delivered or lost, and each is an event.
    let (_, ev) = run_events(&scn, 11);
    let deliveries = ev
        .iter()
        .filter(|(_, e)| matches!(e, Owned::Plain(Event::Delivery { .. })))
        .count() as u64;
    let losses = ev
        .iter()
        .filter(|(_, e)| matches!(e, Owned::Plain(Event::Loss { .. })))
        .count() as u64;
    assert_eq!(
        (deliveries, losses),
        (a.messages.delivered, a.messages.lost)
    );
}

fn flood_no_radio(n: u32, src: Cell) -> String {
    format!(
        "[grid]\nrows = {n}\ncols = {n}\n[fire]\nignitions = [{{ cell = [{}, {}] }}]\n\
         [sensors]\nsample_period_s = 0\nalarm = \"every-cell\"\n[corners]\nlink_latency_ms = 1.0\n",
        src.row, src.col
    )
}

#[test]
fn detour_around_a_dead_wall_takes_the_long_way_to_the_far_corner() {
    // Dead wall down column 5, rows 1..9: those cells ignite at 0 s and their sensors die at
    // 5 s; the source [3,3] ignites at 10 s and detects at once (sample period 0).
    let mut ign: Vec<String> = (1..=9)
        .map(|r| format!("{{ cell = [{r}, 5], at_s = 0.0 }}"))
        .collect();
    ign.push("{ cell = [3, 3], at_s = 10.0 }".to_string());
    let text = format!(
        "[grid]\nrows = 10\ncols = 10\n[fire]\nignitions = [{}]\n\
         [sensors]\nsample_period_s = 0\nalarm = \"every-cell\"\nsurvive_burning_s = 5.0\n\
         [radio]\nhop_latency_ms = 1.0\n[corners]\nlink_latency_ms = 1.0\n",
        ign.join(", ")
    );
    let mut scn = scenario(&text);
    scn.actors.clear();
    let (s, events) = run_events(&scn, 1);
    let layout = Layout {
        rows: 10,
        cols: 10,
        actors: 0,
        placed: None,
    };
    let src = Cell::new(3, 3);
    let t0 = 10_000_000_000u64;
    let h = 1_000_000u64;
    let first_at_corner = |k: u8| {
        events.iter().find_map(|(t, e)| match e {
            Owned::Plain(Event::Delivery {
                to,
                alarm,
                duplicate: false,
                ..
            }) if *alarm == src && layout.node(*to) == Some(Node::Corner(k)) => Some(*t),
            _ => None,
        })
    };
    // Top-left: straight, Chebyshev 2 hops then the corner link: 3 h.
    assert_eq!(first_at_corner(0), Some(t0 + 3 * h));
    // Top-right [1,10]: 7 hops without the wall; around it, [3,3] → [10,5] is 7 hops and
    // [10,5] → [1,10] 9 more: 16 hops, then one to the corner node.
    assert_eq!(first_at_corner(1), Some(t0 + 17 * h));
    assert!(s.alarms.undelivered.iter().all(|c| *c != src));
    // No copy ever reaches a sensor after it died.
    let dead_at = 5_000_000_000u64;
    for (t, e) in &events {
        if let Owned::Plain(Event::Delivery { to, .. }) = e {
            let wall = layout
                .node(*to)
                .is_some_and(|n| matches!(n, Node::Sensor(c) if c.col == 5 && c.row <= 9));
            assert!(
                !(wall && *t >= dead_at),
                "delivery to a dead sensor {to} at {t}"
            );
        }
    }
}

#[test]
fn an_enclosed_alarm_and_an_isolated_corner_are_reported() {
    // Ring of dead sensors around [5,3], and the corner cell [1,1] dead too.
    let mut dead: Vec<(u32, u32)> = Vec::new();
    for r in 4..=6 {
        for c in 2..=4 {
            if (r, c) != (5, 3) {
                dead.push((r, c));
            }
        }
    }
    dead.push((1, 1));
    let mut ign: Vec<String> = dead
        .iter()
        .map(|(r, c)| format!("{{ cell = [{r}, {c}], at_s = 0.0 }}"))
        .collect();
    ign.push("{ cell = [5, 3], at_s = 10.0 }".to_string());
    let scn = scenario(&format!(
        "[grid]\nrows = 10\ncols = 10\n[fire]\nignitions = [{}]\n\
         [sensors]\nsample_period_s = 0\nalarm = \"every-cell\"\nsurvive_burning_s = 5.0\n\
         [radio]\nhop_latency_ms = 1.0\n[corners]\nlink_latency_ms = 1.0\n",
        ign.join(", ")
    ));
    let s = run_summary(&scn, 1);
    assert!(
        s.alarms.undelivered.contains(&Cell::new(5, 3)),
        "{:?}",
        s.alarms
    );
    assert_eq!(s.alarms.isolated_corners, vec![0]);
}

#[test]
fn radio_disabled_means_no_alarm_reaches_an_actor() {
    let scn = scenario(
        "[grid]\nrows = 10\ncols = 10\n[fire]\nignitions = [{ cell = [2, 2] }]\n[sensors]\nsample_period_s = 0\n[radio]\nenabled = false\n",
    );
    let s = run_summary(&scn, 1);
    assert_eq!(s.alarms.detections, 1);
    assert_eq!(s.messages.sent, 0);
    assert_eq!(s.alarm_at_actor_ns, None);
    assert_eq!(s.actors[0].moves, 0);
}

#[test]
fn an_inbox_wakes_its_node_only_for_alarms_new_to_it() {
    // In a flood a sensor hears copies in three rounds, but only the first round's are new
    // to it: every node is woken exactly once, however many duplicates it counts.
    for (n, src) in [
        (12, Cell::new(5, 7)),
        (20, Cell::new(1, 1)),
        (1, Cell::new(1, 1)),
    ] {
        let mut scn = scenario(&flood(n, src, 1.0, 1.0));
        scn.actors.clear();
        let scn = wsan_model::Scenario { seed: 1, ..scn };
        let mut sum = wsan_kernel::SummaryObserver::new(&scn);
        let stats = wsan_kernel::run(&scn, &mut sum).expect("runtime starts");
        let s = sum.finish();
        let nodes = u64::from(n * n) + 4;
        assert!(s.messages.duplicates > 0 || n == 1, "{n}x{n}: duplicates");
        assert_eq!(stats.tasks, nodes, "{n}x{n}: every node is a task");
        assert_eq!(stats.wakes, nodes, "{n}x{n}: one wake-up per node");
    }
}
