//! Comparing a trace with a fresh run of its stored scenario and seed (`wsan_record::verify`
//! makes the run): the messages the run makes are checked against the recorded ones as both
//! stream by — neither is ever held whole, so memory is the run's own plus one chunk of the
//! file.

use std::fmt;

use wsan_model::SimTime;

use crate::format::Topic;
use crate::format::TraceMessage;
use crate::reader::Trace;
use crate::recorder::Sink;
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
        wsan_model::text::oneline(s)
    } else {
        let mut end = MAX;
        while !s.is_char_boundary(end) {
            end -= 1;
        }
        format!(
            "{}… ({} bytes)",
            wsan_model::text::oneline(&s[..end]),
            s.len()
        )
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

fn text(d: &[u8]) -> String {
    String::from_utf8_lossy(d).into_owned()
}

fn mismatch(
    index: usize,
    recorded: Option<&TraceMessage>,
    rerun: Option<(Topic, SimTime, &[u8])>,
) -> Mismatch {
    let (topic, time_ns) = match (recorded, rerun) {
        (Some(m), _) => (m.topic, m.time_ns),
        (None, Some((t, ns, _))) => (t, ns),
        (None, None) => (Topic::Summary, 0),
    };
    Mismatch {
        index,
        topic: topic.name(),
        time_ns,
        recorded: recorded.map(|m| format!("{} ns {}", m.time_ns, text(&m.data))),
        rerun: rerun.map(|(t, ns, d)| format!("{ns} ns {} {}", t.name(), text(d))),
    }
}

/// A sink that compares each message of a re-run with the next recorded one: give it to the
/// recorder of the re-run, then ask [`Compare::finish`].
pub struct Compare<I: Iterator<Item = Result<TraceMessage, TraceError>>> {
    recorded: I,
    index: usize,
    found: Option<Mismatch>,
    error: Option<TraceError>,
}

impl<I: Iterator<Item = Result<TraceMessage, TraceError>>> Compare<I> {
    /// A comparison with the `recorded` messages, in order.
    pub fn new(recorded: I) -> Self {
        Compare {
            recorded,
            index: 0,
            found: None,
            error: None,
        }
    }
}

impl<I: Iterator<Item = Result<TraceMessage, TraceError>>> Sink for Compare<I> {
    fn push(&mut self, topic: Topic, time_ns: SimTime, data: &[u8]) -> bool {
        if self.found.is_some() || self.error.is_some() {
            return false;
        }
        let i = self.index;
        self.index += 1;
        match self.recorded.next() {
            Some(Ok(m)) if m.topic == topic && m.time_ns == time_ns && m.data == data => true,
            Some(Ok(m)) => {
                self.found = Some(mismatch(i, Some(&m), Some((topic, time_ns, data))));
                false
            }
            Some(Err(e)) => {
                self.error = Some(e);
                false
            }
            None => {
                self.found = Some(mismatch(i, None, Some((topic, time_ns, data))));
                false
            }
        }
    }
}

impl<I: Iterator<Item = Result<TraceMessage, TraceError>>> Compare<I> {
    /// The outcome once the re-run has ended: the recording must end too. `None` when every
    /// message matched; a corrupt file is an error, wherever the corruption lies.
    pub fn finish(mut self) -> Result<Option<Mismatch>, TraceError> {
        if let Some(e) = self.error {
            return Err(e);
        }
        if let Some(m) = self.found {
            // A corrupt file beyond the first difference still says so.
            for rest in self.recorded.by_ref() {
                rest?;
            }
            return Ok(Some(m));
        }
        match self.recorded.next() {
            None => Ok(None),
            Some(Ok(m)) => Ok(Some(mismatch(self.index, Some(&m), None))),
            Some(Err(e)) => Err(e),
        }
    }
}

/// The first message where two traces differ (time, topic or content).
pub fn first_difference(a: &Trace, b: &Trace) -> Option<Mismatch> {
    for i in 0..a.messages.len().max(b.messages.len()) {
        match (a.messages.get(i), b.messages.get(i)) {
            (Some(x), Some(y)) if x == y => {}
            (x, y) => {
                return Some(mismatch(
                    i,
                    x,
                    y.map(|m| (m.topic, m.time_ns, m.data.as_slice())),
                ));
            }
        }
    }
    None
}
