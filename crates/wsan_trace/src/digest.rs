//! Canonical digests: one line per message, metadata first, the wsan version redacted, so
//! golden traces compare across releases and a difference prints as the first unequal line.

use crate::reader::Trace;

/// The digest lines of a trace.
pub fn digest(trace: &Trace) -> Vec<String> {
    let m = &trace.meta;
    let mut lines = vec![
        format!("format_version {}", m.format_version),
        "wsan_version <redacted>".to_string(),
        format!("seed {}", m.seed),
        format!("scenario_path {}", m.scenario_path),
        format!("scenario {}", serde_json::Value::String(m.scenario.clone())),
    ];
    for (name, text) in &m.files {
        lines.push(format!(
            "file {name} {} bytes, fnv1a64 {:016x}",
            text.len(),
            fnv1a(text.as_bytes())
        ));
    }
    for msg in &trace.messages {
        lines.push(format!(
            "{} {} {}",
            msg.time_ns,
            msg.topic.name(),
            String::from_utf8_lossy(&msg.data)
        ));
    }
    lines
}

/// The first line where two digests differ: `(index, left, right)`.
pub fn first_difference(a: &[String], b: &[String]) -> Option<(usize, String, String)> {
    let n = a.len().max(b.len());
    (0..n).find(|&i| a.get(i) != b.get(i)).map(|i| {
        let show =
            |s: Option<&String>| s.map_or("<end>".to_string(), |s| s.chars().take(300).collect());
        (i, show(a.get(i)), show(b.get(i)))
    })
}

/// 64-bit FNV-1a, for a short fingerprint of stored files.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(*b)).wrapping_mul(0x0100_0000_01b3)
    })
}
