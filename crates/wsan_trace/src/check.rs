//! What every reader checks of one message, below the reader and the timeline that both
//! check: a run message must be its topic's type, a view frame or scene must say its size.

use crate::format::Topic;
use crate::topics::Msg;
use crate::TraceError;

/// What a reader checks of a view frame (a picture: only its size is worth a line).
#[derive(serde::Deserialize)]
pub(crate) struct Grid {
    pub(crate) column_count: u64,
}

/// What a reader checks of a scene update.
#[derive(serde::Deserialize)]
pub(crate) struct Scene {
    pub(crate) entities: Vec<serde::de::IgnoredAny>,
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
        _ => Ok(Msg::parse_parts(topic, time_ns, data).map(|_| ())?),
    }
}

/// Whether `data` is exactly `{"from":N,"to":N,"alarm":[N,N]}` (`"to":null` too when
/// `null_to`) with each N a `u32` in JSON's own form: what wsan writes for a radio copy, and
/// what the message types read without a doubt.
pub(crate) fn canonical_copy(data: &[u8], null_to: bool) -> bool {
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
