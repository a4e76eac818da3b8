//! Reading a trace back: every CRC, the footer and the `wsan.run` record are checked before
//! anything is handed out, and no length field is trusted beyond the file's own size.

use std::collections::BTreeMap;

use mcap::records::Record;
use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader, LinearReaderOptions};

use crate::recorder::{RunMeta, FORMAT_VERSION, LOG_TIME_OFFSET_NS, RUN_METADATA};
use crate::topics::Topic;
use crate::TraceError;

/// Largest record (or decompressed chunk) the reader accepts.
pub const MAX_RECORD: usize = 256 << 20;

/// One message of a trace.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TraceMessage {
    /// Its topic.
    pub topic: Topic,
    /// Virtual time in ns (`log_time` less the offset).
    pub time_ns: u64,
    /// The JSON message.
    pub data: Vec<u8>,
}

/// A whole trace, validated.
#[derive(Clone, Debug)]
pub struct Trace {
    /// What the run was.
    pub meta: RunMeta,
    /// Every message in file order (non-decreasing time).
    pub messages: Vec<TraceMessage>,
}

impl Trace {
    /// The stored summary JSON (the last message, on `/run/summary`).
    pub fn summary_json(&self) -> &[u8] {
        self.messages
            .iter()
            .rev()
            .find(|m| m.topic == Topic::Summary)
            .map_or(&[], |m| &m.data)
    }
}

fn corrupt(offset: usize, reason: impl Into<String>) -> TraceError {
    TraceError::Corrupt {
        offset,
        reason: reason.into(),
    }
}

fn u32_at(b: &[u8], at: usize) -> Option<u32> {
    Some(u32::from_le_bytes(b.get(at..at + 4)?.try_into().ok()?))
}

fn u64_at(b: &[u8], at: usize) -> Option<u64> {
    Some(u64::from_le_bytes(b.get(at..at + 8)?.try_into().ok()?))
}

/// Checks the footer, the data section CRC and the summary section CRC from the end of the
/// file, before a single record is parsed: a flipped byte anywhere is caught here.
fn precheck(bytes: &[u8]) -> Result<(), TraceError> {
    const MAGIC: usize = 8;
    const FOOTER: usize = 1 + 8 + 20;
    const DATA_END: usize = 1 + 8 + 4;
    let len = bytes.len();
    if len < 2 * MAGIC + FOOTER + DATA_END || bytes[len - MAGIC..] != *mcap::MAGIC {
        return Err(TraceError::Truncated { len });
    }
    let footer = len - MAGIC - FOOTER;
    if bytes[footer] != 0x02 || u64_at(bytes, footer + 1) != Some(20) {
        return Err(corrupt(footer, "no MCAP footer before the end magic"));
    }
    let summary_start = u64_at(bytes, footer + 9).unwrap_or(0) as usize;
    let summary_crc = u32_at(bytes, footer + 25).unwrap_or(0);
    if summary_start > footer || (summary_start != 0 && summary_start < MAGIC + DATA_END) {
        return Err(corrupt(
            footer + 9,
            format!("footer puts the summary at byte {summary_start}, outside the file"),
        ));
    }
    let data_end = if summary_start != 0 {
        summary_start
    } else {
        footer
    } - DATA_END;
    if bytes[data_end] != 0x0F || u64_at(bytes, data_end + 1) != Some(4) {
        return Err(corrupt(
            data_end,
            "no data end record where the footer says the summary starts",
        ));
    }
    let data_crc = u32_at(bytes, data_end + 9).unwrap_or(0);
    if data_crc == 0 {
        return Err(corrupt(data_end, "data section has no CRC"));
    }
    let computed = crc32fast::hash(&bytes[..data_end]);
    if computed != data_crc {
        return Err(corrupt(
            data_end,
            format!(
                "data section CRC mismatch (stored {data_crc:#010x}, computed {computed:#010x})"
            ),
        ));
    }
    if summary_start != 0 {
        if summary_crc == 0 {
            return Err(corrupt(footer + 25, "summary section has no CRC"));
        }
        let computed = crc32fast::hash(&bytes[summary_start..footer + 25]);
        if computed != summary_crc {
            return Err(corrupt(
                footer + 25,
                format!("summary section CRC mismatch (stored {summary_crc:#010x}, computed {computed:#010x})"),
            ));
        }
    }
    Ok(())
}

/// Whether the length-prefixed strings of a record fit inside it (the MCAP parser would
/// otherwise allocate whatever a length field claims).
fn strings_fit(opcode: u8, d: &[u8]) -> bool {
    fn skip(d: &[u8], p: &mut usize, n: usize) -> bool {
        if d.len().saturating_sub(*p) >= n {
            *p += n;
            true
        } else {
            false
        }
    }
    fn string(d: &[u8], p: &mut usize) -> bool {
        let Some(n) = u32_at(d, *p) else { return false };
        *p += 4;
        skip(d, p, n as usize)
    }
    fn map(d: &[u8], p: &mut usize) -> bool {
        let Some(n) = u32_at(d, *p) else { return false };
        *p += 4;
        let end = *p + n as usize;
        if end > d.len() {
            return false;
        }
        while *p < end {
            if !(string(d, p) && string(d, p)) {
                return false;
            }
        }
        *p == end
    }
    let mut p = 0;
    match opcode {
        0x01 => string(d, &mut p) && string(d, &mut p),
        0x03 => skip(d, &mut p, 2) && string(d, &mut p) && string(d, &mut p) && string(d, &mut p),
        0x04 => skip(d, &mut p, 4) && string(d, &mut p) && string(d, &mut p) && map(d, &mut p),
        0x0C => string(d, &mut p) && map(d, &mut p),
        _ => true,
    }
}

/// The records the reader uses; the rest (indexes, attachments) are skipped unparsed.
const USED: [u8; 9] = [0x01, 0x02, 0x03, 0x04, 0x05, 0x0B, 0x0C, 0x0E, 0x0F];

/// Reads and validates a trace.
pub fn read(bytes: &[u8]) -> Result<Trace, TraceError> {
    read_topics(bytes, |_| true)
}

/// Reads and validates a trace as [`read`] does, every message included, but keeps only
/// the messages on topics `keep` accepts (and always the first and the last): for tools
/// that need the story of a run, not its millions of radio copies.
pub fn read_topics(bytes: &[u8], keep: impl Fn(Topic) -> bool) -> Result<Trace, TraceError> {
    if bytes.len() < mcap::MAGIC.len() || bytes[..mcap::MAGIC.len()] != *mcap::MAGIC {
        return Err(TraceError::NotMcap);
    }
    precheck(bytes)?;
    let opts = LinearReaderOptions::default()
        .with_validate_chunk_crcs(true)
        .with_prevalidate_chunk_crcs(true)
        .with_validate_data_section_crc(true)
        .with_validate_summary_section_crc(true)
        .with_record_length_limit(MAX_RECORD.min(bytes.len().saturating_mul(64).max(1 << 20)))
        .with_check_finishes_after_end_magic(true);
    let mut reader = LinearReader::new_with_options(opts);
    let mut pos = 0usize;
    let mut prev_end = 0usize;
    let mut meta: Option<BTreeMap<String, String>> = None;
    let mut schemas: BTreeMap<u16, (String, String)> = BTreeMap::new();
    let mut channels: BTreeMap<u16, Topic> = BTreeMap::new();
    let mut messages: Vec<TraceMessage> = Vec::new();
    // Of every message, kept or not: how many, the last time, the first and last topic.
    let mut count = 0u64;
    let mut last_time: Option<u64> = None;
    let mut first_topic: Option<Topic> = None;
    let mut tail: Option<TraceMessage> = None;
    let mut data_end_at: Option<usize> = None;
    let mut first_summary_offset: Option<usize> = None;
    let mut footer: Option<mcap::records::Footer> = None;
    let mut stats_count: Option<u64> = None;
    let mut eof_polls = 0;
    while let Some(event) = reader.next_event() {
        let event = event.map_err(|e| corrupt(pos, e.to_string()))?;
        match event {
            LinearReadEvent::ReadRequest(n) => {
                let take = n.min(bytes.len() - pos);
                if take == 0 {
                    if footer.is_none() {
                        return Err(TraceError::Truncated { len: bytes.len() });
                    }
                    eof_polls += 1;
                    if eof_polls > 2 {
                        return Err(corrupt(pos, "reader did not finish at the end of the file"));
                    }
                }
                reader.insert(take).copy_from_slice(&bytes[pos..pos + take]);
                reader.notify_read(take);
                pos += take;
            }
            LinearReadEvent::Record { opcode, data } => {
                let start = prev_end;
                prev_end = pos;
                if !USED.contains(&opcode) {
                    continue;
                }
                if !strings_fit(opcode, data) {
                    return Err(corrupt(
                        start,
                        format!("record {opcode:#04x} holds a string longer than itself"),
                    ));
                }
                let record =
                    mcap::parse_record(opcode, data).map_err(|e| corrupt(start, e.to_string()))?;
                match record {
                    Record::Header(h) if h.profile != "wsan" => return Err(TraceError::NotWsan),
                    Record::Metadata(m) if m.name == RUN_METADATA => {
                        if count > 0 || meta.is_some() {
                            return Err(corrupt(
                                start,
                                "the 'wsan.run' metadata must come once, before every message",
                            ));
                        }
                        meta = Some(m.metadata);
                    }
                    Record::Schema { header, data } => {
                        let text = String::from_utf8(data.into_owned())
                            .map_err(|_| corrupt(start, "schema is not UTF-8"))?;
                        schemas.insert(header.id, (header.name, text));
                    }
                    Record::Channel(c) => {
                        let topic = Topic::from_name(&c.topic).ok_or_else(|| {
                            corrupt(start, format!("unknown topic '{}'", c.topic))
                        })?;
                        let Some((schema, _)) = schemas.get(&c.schema_id) else {
                            return Err(corrupt(
                                start,
                                format!("channel '{}' names a missing schema", c.topic),
                            ));
                        };
                        if schema != topic.schema_name() || c.message_encoding != "json" {
                            return Err(corrupt(
                                start,
                                format!("channel '{}' has schema '{schema}'", c.topic),
                            ));
                        }
                        channels.insert(c.id, topic);
                    }
                    Record::Message { header, data } => {
                        if meta.is_none() {
                            return Err(TraceError::NotWsan);
                        }
                        let topic = *channels.get(&header.channel_id).ok_or_else(|| {
                            corrupt(
                                start,
                                format!("message on unknown channel {}", header.channel_id),
                            )
                        })?;
                        let time_ns =
                            header
                                .log_time
                                .checked_sub(LOG_TIME_OFFSET_NS)
                                .ok_or_else(|| {
                                    corrupt(start, "message log_time before the run's start")
                                })?;
                        if last_time.is_some_and(|t| t > time_ns) {
                            return Err(corrupt(
                                start,
                                format!("message on {} goes back in time", topic.name()),
                            ));
                        }
                        count += 1;
                        last_time = Some(time_ns);
                        first_topic.get_or_insert(topic);
                        if keep(topic) || messages.is_empty() {
                            messages.push(TraceMessage {
                                topic,
                                time_ns,
                                data: data.into_owned(),
                            });
                            tail = None;
                        } else {
                            // Not kept, but it may be the last message, which always is.
                            let t = tail.get_or_insert_with(|| TraceMessage {
                                topic,
                                time_ns,
                                data: Vec::new(),
                            });
                            t.topic = topic;
                            t.time_ns = time_ns;
                            t.data.clear();
                            t.data.extend_from_slice(&data);
                        }
                    }
                    Record::DataEnd(d) => {
                        if d.data_section_crc == 0 {
                            return Err(corrupt(start, "data section has no CRC"));
                        }
                        data_end_at = Some(pos);
                    }
                    Record::SummaryOffset(_) => {
                        first_summary_offset.get_or_insert(start);
                    }
                    Record::Statistics(s) => stats_count = Some(s.message_count),
                    Record::Footer(f) => footer = Some(f),
                    _ => {}
                }
            }
        }
    }
    let footer = footer.ok_or(TraceError::Truncated { len: bytes.len() })?;
    let data_end = data_end_at.ok_or(TraceError::Truncated { len: bytes.len() })?;
    if footer.summary_start != 0 && footer.summary_start as usize != data_end {
        return Err(corrupt(
            bytes.len() - 28,
            format!(
                "footer puts the summary at byte {}, it starts at {data_end}",
                footer.summary_start
            ),
        ));
    }
    if footer.summary_crc == 0 {
        return Err(corrupt(bytes.len() - 12, "summary section has no CRC"));
    }
    if let Some(first) = first_summary_offset {
        if footer.summary_offset_start as usize != first {
            return Err(corrupt(
                bytes.len() - 20,
                "footer's summary offset start does not match the file",
            ));
        }
    }
    messages.extend(tail);
    if stats_count.is_some_and(|c| c != count) {
        return Err(corrupt(
            data_end,
            "statistics disagree with the messages in the file",
        ));
    }
    let map = meta.ok_or(TraceError::NotWsan)?;
    let meta = parse_meta(map)?;
    if first_topic != Some(Topic::Start) {
        return Err(corrupt(0, "the first message is not /run/start"));
    }
    if messages.last().map(|m| m.topic) != Some(Topic::Summary) {
        return Err(corrupt(data_end, "the last message is not /run/summary"));
    }
    Ok(Trace { meta, messages })
}

fn parse_meta(mut m: BTreeMap<String, String>) -> Result<RunMeta, TraceError> {
    let mut take = |k: &str| {
        m.remove(k).ok_or_else(|| TraceError::BadMeta {
            key: k.into(),
            reason: "missing".into(),
        })
    };
    let version = take("format_version")?;
    let format_version: u32 = version.parse().map_err(|_| TraceError::BadMeta {
        key: "format_version".into(),
        reason: format!("'{version}' is not a number"),
    })?;
    if format_version > FORMAT_VERSION {
        return Err(TraceError::NewerFormat {
            found: format_version,
            supported: FORMAT_VERSION,
        });
    }
    let seed_text = take("seed")?;
    let seed = seed_text.parse().map_err(|_| TraceError::BadMeta {
        key: "seed".into(),
        reason: format!("'{seed_text}' is not a seed"),
    })?;
    let wsan_version = take("wsan_version")?;
    let scenario = take("scenario")?;
    let scenario_path = take("scenario_path")?;
    let offset = take("log_time_offset_ns")?;
    if offset != LOG_TIME_OFFSET_NS.to_string() {
        return Err(TraceError::BadMeta {
            key: "log_time_offset_ns".into(),
            reason: format!("'{offset}', expected {LOG_TIME_OFFSET_NS}"),
        });
    }
    let files = m
        .into_iter()
        .filter_map(|(k, v)| k.strip_prefix("file:").map(|n| (n.to_string(), v)))
        .collect();
    Ok(RunMeta {
        scenario,
        scenario_path,
        seed,
        files,
        wsan_version,
        format_version,
    })
}
