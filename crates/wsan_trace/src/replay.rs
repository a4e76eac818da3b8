//! Replaying a trace: a readable timeline from the messages alone.

use wsan_kernel::{Layout, Node};

use crate::format::{Topic, TraceMessage};
use crate::reader::Trace;
use crate::topics::{parse, Msg, RunStart};
use crate::TraceError;
use wsan_model::text::count;

/// Which messages a timeline shows.
#[derive(Clone, Debug, Default)]
pub struct Filter {
    /// Topic names or prefixes (`/actors`, `/radio/loss`) or last segments (`move`); empty: all
    /// but the view topics.
    pub topics: Vec<String>,
    /// Earliest time shown, ns.
    pub from_ns: Option<u64>,
    /// Latest time shown, ns.
    pub to_ns: Option<u64>,
}

/// Whether topic `name` is selected by `pattern`: the name itself, a group (`/actors` or
/// `actors`) or its last segment (`move`).
fn selects(pattern: &str, name: &str) -> bool {
    let p = pattern.trim_end_matches('/');
    let p = if p.starts_with('/') {
        p.to_string()
    } else {
        format!("/{p}")
    };
    name == p || name.starts_with(&format!("{p}/")) || name.rsplit('/').next() == Some(pattern)
}

impl Filter {
    fn shows(&self, m: &TraceMessage) -> bool {
        let name = m.topic.name();
        let topic_ok = if self.topics.is_empty() {
            !matches!(
                m.topic,
                Topic::ViewGrid | Topic::ViewScene | Topic::ViewEnergy
            )
        } else {
            self.topics.iter().any(|t| selects(t, name))
        };
        topic_ok
            && self.from_ns.is_none_or(|f| m.time_ns >= f)
            && self.to_ns.is_none_or(|t| m.time_ns <= t)
    }
}

/// Whether `s` names a topic or a group of topics.
pub fn known_topic_filter(s: &str) -> bool {
    Topic::ALL.iter().any(|t| selects(s, t.name()))
}

pub use crate::topics::parse as parse_message;

/// The layout recorded in the trace's `/run/start` message.
pub fn start(trace: &Trace) -> Result<RunStart, TraceError> {
    let first = trace
        .messages
        .first()
        .ok_or(TraceError::Truncated { len: 0 })?;
    parse(first)
}

const CORNERS: [&str; 4] = ["top-left", "top-right", "bottom-left", "bottom-right"];

fn node(layout: &Layout, id: u32) -> String {
    match layout.node(id) {
        Some(Node::Sensor(c)) => format!("sensor {c}"),
        Some(Node::Corner(k)) => format!("corner {}", CORNERS[k as usize]),
        Some(Node::Actor(a)) => format!("actor {a}"),
        None => format!("node {id}"),
    }
}

/// What a reader checks of a view frame (a picture: only its size is worth a line).
#[derive(serde::Deserialize)]
struct Grid {
    column_count: u64,
}

/// What a reader checks of a scene update.
#[derive(serde::Deserialize)]
struct Scene {
    entities: Vec<serde::de::IgnoredAny>,
}

/// Checks one message as every reader does (`replay` describing it, `render` passing over
/// the topics it does not draw): a run message must be its topic's type, a view frame or
/// scene must say its size.
pub fn check(topic: Topic, time_ns: u64, data: &[u8]) -> Result<(), TraceError> {
    let bad = |e: serde_json::Error| TraceError::BadMessage {
        topic: topic.name(),
        time_ns,
        reason: e.to_string(),
    };
    match topic {
        Topic::ViewGrid | Topic::ViewEnergy => serde_json::from_slice::<Grid>(data)
            .map(|_| ())
            .map_err(bad),
        Topic::ViewScene => serde_json::from_slice::<Scene>(data)
            .map(|_| ())
            .map_err(bad),
        // Most of a big trace is radio copies in the form wsan writes them: one that is
        // exactly that form is one serde takes; any other is left to serde to judge.
        Topic::Transmit if canonical_copy(data, true) => Ok(()),
        Topic::Delivery | Topic::Duplicate | Topic::Loss if canonical_copy(data, false) => Ok(()),
        _ => Msg::parse_parts(topic, time_ns, data).map(|_| ()),
    }
}

/// Whether `data` is exactly `{"from":N,"to":N,"alarm":[N,N]}` (`"to":null` too when
/// `null_to`) with each N a `u32` in JSON's own form: what wsan writes for a radio copy, and
/// what the message types read without a doubt.
fn canonical_copy(data: &[u8], null_to: bool) -> bool {
    fn number(b: &[u8], at: &mut usize) -> bool {
        let start = *at;
        let mut n: u64 = 0;
        while let Some(d) = b.get(*at).filter(|c| c.is_ascii_digit()) {
            n = n * 10 + u64::from(d - b'0');
            *at += 1;
            if *at - start > 10 {
                return false;
            }
        }
        let len = *at - start;
        len > 0 && (len == 1 || b[start] != b'0') && n <= u64::from(u32::MAX)
    }
    fn lit(b: &[u8], at: &mut usize, s: &[u8]) -> bool {
        if b[*at..].starts_with(s) {
            *at += s.len();
            true
        } else {
            false
        }
    }
    let b = data;
    let mut at = 0;
    lit(b, &mut at, b"{\"from\":")
        && number(b, &mut at)
        && lit(b, &mut at, b",\"to\":")
        && ((null_to && lit(b, &mut at, b"null")) || number(b, &mut at))
        && lit(b, &mut at, b",\"alarm\":[")
        && number(b, &mut at)
        && lit(b, &mut at, b",")
        && number(b, &mut at)
        && lit(b, &mut at, b"]}")
        && at == b.len()
}

/// One readable line for a message: its run message in words, or a view frame's size.
pub fn describe(layout: &Layout, m: &TraceMessage) -> Result<String, TraceError> {
    if let Some(msg) = Msg::parse(m)? {
        return Ok(msg.describe(layout));
    }
    Ok(match m.topic {
        Topic::ViewGrid => format!("view frame ({} columns)", parse::<Grid>(m)?.column_count),
        Topic::ViewEnergy => format!(
            "energy layer frame ({} columns)",
            parse::<Grid>(m)?.column_count
        ),
        _ => format!(
            "scene update ({})",
            count(
                parse::<Scene>(m)?.entities.len() as u64,
                "entity",
                "entities"
            )
        ),
    })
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
                "sensor {} detects fire{}",
                d.cell,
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

/// The timeline lines the filter shows, after checking that every message parses.
pub fn timeline(trace: &Trace, filter: &Filter) -> Result<Vec<String>, TraceError> {
    let mut out = Vec::new();
    each_line(trace.messages.iter().cloned().map(Ok), filter, |l| {
        out.push(l)
    })?;
    Ok(out)
}

/// Calls `f` with each timeline line the filter shows, as the messages stream by; every
/// message is parsed, shown or not.
pub fn each_line(
    messages: impl Iterator<Item = Result<TraceMessage, TraceError>>,
    filter: &Filter,
    f: impl FnMut(String),
) -> Result<(), TraceError> {
    each_line_from(None, messages, filter, f)
}

/// [`each_line`] over messages that need not start at `/run/start` (a time window), the
/// nodes named by `layout` (from the trace's first message).
pub fn each_line_from(
    mut layout: Option<Layout>,
    messages: impl Iterator<Item = Result<TraceMessage, TraceError>>,
    filter: &Filter,
    mut f: impl FnMut(String),
) -> Result<(), TraceError> {
    for m in messages {
        let m = m?;
        let l = match layout {
            Some(l) => l,
            None => {
                let l = layout_of(&m)?;
                layout = Some(l);
                l
            }
        };
        let line = describe(&l, &m)?;
        if filter.shows(&m) {
            f(format!(
                "{:>14.6} s  {:<24}  {line}",
                m.time_ns as f64 / 1e9,
                m.topic.name()
            ));
        }
    }
    Ok(())
}

/// The node layout a `/run/start` message gives.
pub fn layout_of(start: &TraceMessage) -> Result<Layout, TraceError> {
    let s: RunStart = parse(start)?;
    Ok(Layout {
        rows: s.rows,
        cols: s.cols,
        actors: s.actors.len() as u32,
    })
}

/// The stored summary, parsed.
pub fn summary(trace: &Trace) -> Result<wsan_kernel::Summary, TraceError> {
    let m = trace
        .messages
        .last()
        .ok_or(TraceError::Truncated { len: 0 })?;
    parse(m)
}
#[cfg(test)]
mod check_tests {
    use super::*;

    #[test]
    fn a_radio_copy_in_wsans_form_is_what_serde_reads_and_anything_else_is_left_to_it() {
        let serde_ok = |t: Topic, d: &[u8]| Msg::parse_parts(t, 0, d).is_ok();
        let cases: [&[u8]; 14] = [
            b"{\"from\":0,\"to\":12,\"alarm\":[3,17]}",
            b"{\"from\":4294967295,\"to\":1,\"alarm\":[1,1]}",
            b"{\"from\":4294967296,\"to\":1,\"alarm\":[1,1]}",
            b"{\"from\":01,\"to\":1,\"alarm\":[1,1]}",
            b"{\"from\":1,\"to\":null,\"alarm\":[1,1]}",
            b"{\"from\":1,\"to\":\"x\",\"alarm\":[1,1]}",
            b"{\"from\":1,\"to\":2,\"alarm\":[1,1,1]}",
            b"{\"from\":1,\"to\":2,\"alarm\":[1,1]} ",
            b"{ \"from\":1,\"to\":2,\"alarm\":[1,1]}",
            b"{\"to\":2,\"from\":1,\"alarm\":[1,1]}",
            b"{\"from\":1,\"to\":2,\"alarm\":[1,1],\"x\":1}",
            b"{\"from\":-1,\"to\":2,\"alarm\":[1,1]}",
            b"{\"from\":1,\"to\":2}",
            b"",
        ];
        for t in [
            Topic::Transmit,
            Topic::Delivery,
            Topic::Duplicate,
            Topic::Loss,
        ] {
            for d in cases {
                let fast = canonical_copy(d, t == Topic::Transmit);
                // The fast path only ever accepts what serde accepts, and check says what
                // serde says.
                assert!(
                    !fast || serde_ok(t, d),
                    "{t:?} {}",
                    String::from_utf8_lossy(d)
                );
                assert_eq!(
                    check(t, 0, d).is_ok(),
                    serde_ok(t, d),
                    "{t:?} {}",
                    String::from_utf8_lossy(d)
                );
            }
        }
        assert!(canonical_copy(
            b"{\"from\":0,\"to\":12,\"alarm\":[3,17]}",
            false
        ));
        assert!(!canonical_copy(
            b"{\"from\":1,\"to\":null,\"alarm\":[1,1]}",
            false
        ));
    }
}
