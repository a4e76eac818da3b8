//! Each message in words, as `wsan replay` prints the timeline: nodes named by the layout.

use wsan_model::text::count;

use crate::event::{Layout, Node};
use crate::message::Msg;

/// The corners, by index.
pub const CORNERS: [&str; 4] = ["top-left", "top-right", "bottom-left", "bottom-right"];

fn node(layout: &Layout, id: u32) -> String {
    match layout.node(id) {
        Some(Node::Sensor(c)) => format!("sensor {c}"),
        Some(Node::Placed(i)) => format!("sensor #{i}"),
        Some(Node::Corner(k)) => format!("corner {}", CORNERS[k as usize]),
        Some(Node::Actor(a)) => format!("actor {a}"),
        None => format!("node {id}"),
    }
}

impl Msg {
    /// The message in words, nodes named by `layout`.
    pub fn describe(&self, layout: &Layout) -> String {
        match self {
            Msg::Start(s) => format!(
                "run starts: {} x {} grid, {}, {} (detail {}, frames every {:.3} s)",
                s.rows,
                s.cols,
                count(s.obstacles.len() as u64, "obstacle", "obstacles"),
                count(s.actors.len() as u64, "actor", "actors"),
                s.detail,
                s.frame_interval_ns as f64 / 1e9
            ),
            Msg::Ignition(e) => format!("{} ignites", e.cell),
            Msg::BurnOut(e) => format!("{} burns out", e.cell),
            Msg::SensorDied(e) => match e.cause.as_str() {
                "battery" => format!("sensor {} dies: its battery is empty", e.cell),
                _ => format!("sensor {} dies in the fire", e.cell),
            },
            Msg::Coverage(c) => format!(
                "coverage {:.2}% ({} sensors alive)",
                100.0 * c.covered,
                c.sensors_alive
            ),
            Msg::CornerDied(c) => format!(
                "corner {} dies: its battery is empty",
                CORNERS.get(c.corner as usize).unwrap_or(&"?")
            ),
            Msg::EnergyFrame(f) => {
                let levels = f.decode().unwrap_or_default();
                let n = levels.len().max(1) as f64;
                let mean = levels.iter().map(|&l| f64::from(l)).sum::<f64>() / n / 255.0;
                let empty = levels.iter().filter(|&&l| l == 0).count() as u64;
                format!(
                    "batteries: {:.1}% left on average, {} empty",
                    mean * 100.0,
                    count(empty, "sensor", "sensors")
                )
            }
            Msg::Detection(d) => format!(
                "{}{}",
                match d.sensor {
                    None => format!("sensor {} detects fire", d.cell),
                    Some(s) => format!("{} detects fire in {}", node(layout, s), d.cell),
                },
                if d.raised {
                    " and raises an alarm"
                } else {
                    " (no new alarm: policy)"
                }
            ),
            Msg::Transmit(t) => match t.to {
                None => format!("{} broadcasts alarm {}", node(layout, t.from), t.alarm),
                Some(to) => format!(
                    "{} sends alarm {} to {}",
                    node(layout, t.from),
                    t.alarm,
                    node(layout, to)
                ),
            },
            Msg::Delivery(c) => format!(
                "{} gets alarm {} from {}",
                node(layout, c.to),
                c.alarm,
                node(layout, c.from)
            ),
            Msg::Duplicate(c) => format!(
                "{} gets a duplicate of alarm {} from {}",
                node(layout, c.to),
                c.alarm,
                node(layout, c.from)
            ),
            Msg::Loss(c) => format!(
                "copy of alarm {} from {} to {} is lost",
                c.alarm,
                node(layout, c.from),
                node(layout, c.to)
            ),
            Msg::CornerForward(c) => format!(
                "corner {} forwards alarm {}",
                CORNERS.get(c.corner as usize).unwrap_or(&"?"),
                c.alarm
            ),
            Msg::ActorAlarm(a) => format!(
                "actor {} receives alarm {}{}",
                a.actor,
                a.alarm,
                if a.accepted {
                    ""
                } else {
                    " (not its own: /dispatch/assign says whose)"
                }
            ),
            Msg::Plan(p) => {
                let goal = match p.goal.as_str() {
                    "home" => "home",
                    "refill" => "its start to refill",
                    _ => "the fire",
                };
                let why = match p.reason.as_str() {
                    "blocked" => "re-plans (its path is blocked)",
                    "shorter" => "re-plans (a cell it knows of is free)",
                    _ => "plans",
                };
                format!(
                    "actor {} {why} from {} to {goal} at {} with {}: {} moves, length {:.6}{}",
                    p.actor,
                    p.from,
                    p.to,
                    p.planner,
                    p.moves,
                    p.length,
                    match &p.detail {
                        None => String::new(),
                        Some(d) => format!(" — fails: {d}"),
                    }
                )
            }
            Msg::Move(v) => format!("actor {} moves {} -> {}", v.actor, v.from, v.to),
            Msg::ExtinguishStart(a) => format!("actor {} starts putting out {}", a.actor, a.cell),
            Msg::Extinguished(a) => format!("actor {} has put out {}", a.actor, a.cell),
            Msg::Returned(a) => format!("actor {} is back at {}", a.actor, a.cell),
            Msg::Assign(a) => format!(
                "{} gives fire {} to actor {} (cost {:.6} cells){}",
                a.policy,
                a.cell,
                a.actor,
                a.cost,
                if a.reassigned {
                    ", taken from another actor"
                } else {
                    ""
                }
            ),
            Msg::Bid(b) => format!(
                "actor {} bids {:.6} cells{} for fire {} to actor {}{}",
                b.from,
                b.cost,
                if b.busy { " (busy)" } else { "" },
                b.cell,
                b.to,
                if b.lost { ": lost" } else { "" }
            ),
            Msg::Refill(r) => {
                if r.done {
                    format!("actor {} is full of water again at {}", r.actor, r.cell)
                } else {
                    format!("actor {} starts refilling at {}", r.actor, r.cell)
                }
            }
            Msg::BrokeDown(a) => format!("actor {} breaks down at {}", a.actor, a.cell),
            Msg::WorldChange(w) => format!(
                "{} becomes {}",
                w.cell,
                if w.blocked {
                    "blocked (a fallen tree)"
                } else {
                    "free"
                }
            ),
            Msg::Sensed(m) => {
                let cells: Vec<String> = m
                    .cells
                    .iter()
                    .map(|c| {
                        format!(
                            "{} {}",
                            c.cell,
                            match (c.blocked, c.burning) {
                                (true, true) => "blocked, burning",
                                (true, false) => "blocked",
                                (false, true) => "burning",
                                (false, false) => "free",
                            }
                        )
                    })
                    .collect();
                format!("actor {} at {} learns: {}", m.actor, m.at, cells.join(", "))
            }
            Msg::Finished(f) => {
                let mut s = "run ends".to_string();
                if f.cut_short {
                    s.push_str(", stopped by run.until_s");
                }
                if let Some(w) = &f.stopped_by {
                    s.push_str(&format!(", stopped by run.stop_when = \"{w}\""));
                }
                if !f.isolated_corners.is_empty() {
                    let names: Vec<&str> = f
                        .isolated_corners
                        .iter()
                        .filter_map(|k| CORNERS.get(*k as usize).copied())
                        .collect();
                    s.push_str(&format!("; isolated corners: {}", names.join(", ")));
                }
                if !f.unserved.is_empty() {
                    let fires: Vec<String> = f
                        .unserved
                        .iter()
                        .map(|u| format!("{} ({})", u.cell, u.reason))
                        .collect();
                    s.push_str(&format!("; never given to an actor: {}", fires.join(", ")));
                }
                s
            }
            Msg::Summary(_) => "summary".to_string(),
        }
    }
}
