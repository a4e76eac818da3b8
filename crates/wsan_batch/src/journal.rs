//! The journal of an output folder, `OUT/runs.jsonl`: one JSON line per finished run,
//! appended with a single write, so a batch that is killed loses no run a write returned.
//!
//! Every line is a JSON object whose last member is `"crc32":"xxxxxxxx"`, the CRC-32 of the
//! line's object without that member (its bytes up to the comma before it, then `}`). The
//! first line is a header naming the wsan version and the sweep's digest. Only the last
//! line can be cut short (a kill during its write): it is dropped and its run redone.
//! Anything else that is not a run of the sweep, or fails its checksum, is refused.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::metrics::Metrics;
use crate::{BatchError, RunResult, Sweep};

/// The journal's file name in an output folder.
pub const JOURNAL: &str = "runs.jsonl";

const SUFFIX_LEN: usize = r#","crc32":"00000000"}"#.len();

/// The first line.
#[derive(Serialize, Deserialize, PartialEq, Eq, Debug)]
#[serde(deny_unknown_fields)]
struct Header {
    wsan_journal: u32,
    wsan_version: String,
    sweep_digest: String,
}

/// One run's line.
#[derive(Serialize)]
struct Entry<'a> {
    index: usize,
    point: BTreeMap<&'a str, &'a toml::Value>,
    seed: u64,
    metrics: &'a Metrics,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ReadEntry {
    index: usize,
    point: BTreeMap<String, toml::Value>,
    seed: u64,
    metrics: Metrics,
}

/// `object` (a serialised JSON object) with its checksum member, as one line.
fn seal(object: &[u8]) -> Vec<u8> {
    let crc = crc32fast::hash(object);
    let mut line = object[..object.len() - 1].to_vec();
    line.extend_from_slice(format!(r#","crc32":"{crc:08x}"}}"#).as_bytes());
    line.push(b'\n');
    line
}

/// The object a line holds, once its checksum is verified (the line without its newline).
fn unseal(line: &[u8]) -> Result<Vec<u8>, String> {
    let n = line.len();
    let suffix = n.checked_sub(SUFFIX_LEN).map(|i| &line[i..]);
    let Some(suffix) = suffix.filter(|s| s.starts_with(br#","crc32":""#) && s.ends_with(b"\"}"))
    else {
        return Err("not a journal line (no checksum at its end)".into());
    };
    let stored = std::str::from_utf8(&suffix[10..18])
        .ok()
        .and_then(|h| u32::from_str_radix(h, 16).ok())
        .ok_or("its checksum is not 8 hexadecimal digits")?;
    let mut object = line[..n - SUFFIX_LEN].to_vec();
    object.push(b'}');
    let computed = crc32fast::hash(&object);
    if computed != stored {
        return Err(format!(
            "its checksum does not match (stored {stored:08x}, computed {computed:08x}): the line was edited or damaged"
        ));
    }
    Ok(object)
}

/// The header line for `sweep`.
pub(crate) fn header(sweep: &Sweep) -> Result<Vec<u8>, BatchError> {
    let h = Header {
        wsan_journal: 1,
        wsan_version: env!("CARGO_PKG_VERSION").to_string(),
        sweep_digest: crate::digest(sweep),
    };
    Ok(seal(&serde_json::to_vec(&h).map_err(BatchError::json)?))
}

/// One run's line.
pub(crate) fn line(sweep: &Sweep, r: &RunResult) -> Result<Vec<u8>, BatchError> {
    let e = Entry {
        index: r.index,
        point: sweep
            .point(sweep.run(r.index).point)
            .iter()
            .map(|(k, v)| (k.as_str(), v))
            .collect(),
        seed: r.seed,
        metrics: &r.metrics,
    };
    Ok(seal(&serde_json::to_vec(&e).map_err(BatchError::json)?))
}

/// What a journal holds: the finished runs by index, and the length of its whole lines.
pub(crate) struct Read {
    pub done: BTreeMap<usize, RunResult>,
    pub good_len: u64,
    pub has_header: bool,
}

/// Reads `dir`'s journal of `sweep` (an absent journal is an empty one).
pub(crate) fn read(sweep: &Sweep, dir: &Path) -> Result<Read, BatchError> {
    let path = dir.join(JOURNAL);
    let bytes = match crate::read_own(&path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Vec::new(),
        Err(e) => return Err(BatchError::io(&path, e)),
    };
    let digest = crate::digest(sweep);
    let mut done = BTreeMap::new();
    let mut good = 0u64;
    let mut has_header = false;
    for (n, raw) in bytes.split_inclusive(|b| *b == b'\n').enumerate() {
        let Some(line) = raw.strip_suffix(b"\n") else {
            tracing::warn!(target: "wsan_batch", journal = %path.display(), line = n + 1, "last line cut short; its run is redone");
            break;
        };
        let bad = |reason: String| BatchError::Journal {
            path: path.clone(),
            line: n + 1,
            reason,
        };
        let object = unseal(line).map_err(bad)?;
        if n == 0 {
            let h: Header = serde_json::from_slice(&object)
                .map_err(|e| bad(format!("not a journal header ({e})")))?;
            if h.sweep_digest != digest {
                return Err(bad(format!(
                    "written for another sweep (digest {}, this sweep's is {digest})",
                    h.sweep_digest
                )));
            }
            has_header = true;
            good += raw.len() as u64;
            continue;
        }
        let e: ReadEntry =
            serde_json::from_slice(&object).map_err(|e| bad(format!("not a run result ({e})")))?;
        let fits = e.index < sweep.len() && {
            let spec = sweep.run(e.index);
            let point: BTreeMap<String, toml::Value> =
                sweep.point(spec.point).iter().cloned().collect();
            spec.seed == e.seed && point == e.point
        };
        if !fits {
            return Err(bad(format!("run {} is not a run of this sweep", e.index)));
        }
        let r = RunResult {
            index: e.index,
            seed: e.seed,
            metrics: e.metrics,
        };
        if done.get(&r.index).is_some_and(|old| *old != r) {
            return Err(bad(format!("run {} is there twice, differently", r.index)));
        }
        done.insert(r.index, r);
        good += raw.len() as u64;
    }
    Ok(Read {
        done,
        good_len: good,
        has_header,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sealed_line_unseals_and_any_edit_is_caught() {
        let line = seal(br#"{"index":3,"seed":7}"#);
        assert!(line.ends_with(b"\"}\n"));
        let body = &line[..line.len() - 1];
        assert_eq!(unseal(body).expect("valid"), br#"{"index":3,"seed":7}"#);
        let mut edited = body.to_vec();
        edited[9] = b'4';
        assert!(unseal(&edited)
            .expect_err("edited")
            .contains("checksum does not match"));
        assert!(unseal(br#"{"index":3}"#).is_err());
    }
}
