//! Verifying a trace: re-run its stored scenario and seed, compare message by message.

use std::fmt;

use crate::reader::{read, Trace};
use crate::recorder::{record_run, RunMeta};
use crate::TraceError;

/// The first place a re-run differs from the recording.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Mismatch {
    /// Index of the first differing message.
    pub index: usize,
    /// Its topic (in the recording, or in the re-run if the recording ended).
    pub topic: &'static str,
    /// Its virtual time.
    pub time_ns: u64,
    /// The recorded message, if the recording has one there.
    pub recorded: Option<String>,
    /// The re-run's message, if the re-run has one there.
    pub rerun: Option<String>,
}

fn clip(s: &str) -> String {
    const MAX: usize = 200;
    if s.len() <= MAX {
        s.to_string()
    } else {
        let mut end = MAX;
        while !s.is_char_boundary(end) {
            end -= 1;
        }
        format!("{}… ({} bytes)", &s[..end], s.len())
    }
}

impl fmt::Display for Mismatch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "message {} on {} at {:.9} s differs: ",
            self.index,
            self.topic,
            self.time_ns as f64 / 1e9
        )?;
        match (&self.recorded, &self.rerun) {
            (Some(a), Some(b)) => write!(f, "recorded {}, re-run {}", clip(a), clip(b)),
            (Some(a), None) => write!(f, "recorded {}, the re-run has no more messages", clip(a)),
            (None, Some(b)) => write!(f, "the recording ends, the re-run goes on with {}", clip(b)),
            (None, None) => f.write_str("no difference"),
        }
    }
}

/// Re-runs the trace's scenario and seed and returns the trace it writes now.
pub fn rerun(trace: &Trace) -> Result<Trace, TraceError> {
    let scn = trace.meta.scenario()?;
    let meta = RunMeta {
        wsan_version: env!("CARGO_PKG_VERSION").to_string(),
        ..trace.meta.clone()
    };
    let (_, out, _) = record_run(&scn, &meta, std::io::Cursor::new(Vec::new()))?;
    read(&out.into_inner())
}

/// Compares a trace with a fresh run: `None` when every message matches.
pub fn verify(trace: &Trace) -> Result<Option<Mismatch>, TraceError> {
    let now = rerun(trace)?;
    Ok(first_difference(trace, &now))
}

/// The first message where two traces differ (time, topic or content).
pub fn first_difference(a: &Trace, b: &Trace) -> Option<Mismatch> {
    let text = |d: &[u8]| String::from_utf8_lossy(d).into_owned();
    for i in 0..a.messages.len().max(b.messages.len()) {
        match (a.messages.get(i), b.messages.get(i)) {
            (Some(x), Some(y)) if x == y => {}
            (x, y) => {
                let first = x.or(y)?;
                return Some(Mismatch {
                    index: i,
                    topic: first.topic.name(),
                    time_ns: first.time_ns,
                    recorded: x.map(|m| format!("{} ns {}", m.time_ns, text(&m.data))),
                    rerun: y
                        .map(|m| format!("{} ns {} {}", m.time_ns, m.topic.name(), text(&m.data))),
                });
            }
        }
    }
    None
}
