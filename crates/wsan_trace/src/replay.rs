//! Replaying a trace: a readable timeline from the messages alone.

use wsan_event::Layout;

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
    Ok(parse(first)?)
}

pub use crate::check::check;
use crate::check::{Grid, Scene};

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
        placed: s.sensors,
    })
}

/// The stored summary, parsed.
pub fn summary(trace: &Trace) -> Result<wsan_event::Summary, TraceError> {
    let m = trace
        .messages
        .last()
        .ok_or(TraceError::Truncated { len: 0 })?;
    Ok(parse(m)?)
}
#[cfg(test)]
mod check_tests {
    use super::*;
    use crate::check::canonical_copy;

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
