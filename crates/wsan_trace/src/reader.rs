//! Reading a trace back, as a stream: memory stays bounded by one chunk (at most
//! [`MAX_RECORD`]) however long the trace is, and every check is made on the way — the
//! footer and the summary section's CRC when the file is opened, each chunk's CRC when it is
//! decompressed, the data section's CRC and the statistics at its end, the order of time, and
//! that the run's `wsan.run` record comes before any message.
//!
//! [`TraceFile::open`] reads a file's footer, summary section and run metadata; the file's
//! messages then come one by one from [`TraceFile::messages`], or only the last (the run
//! summary) from [`TraceFile::last_message`], which reads the last chunk alone. [`read`] and
//! [`read_topics`] keep (some of) the messages of a trace in memory, for small traces and
//! tools that need them all.

use std::collections::BTreeMap;
use std::io::{BufReader, Read, Seek, SeekFrom};
use std::path::Path;

use mcap::records::Record;
use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader, LinearReaderOptions};

use crate::format::{
    RunMeta, Topic, TraceMessage, FORMAT_VERSION, LOG_TIME_OFFSET_NS, PROFILE, RUN_METADATA,
};
use crate::TraceError;

/// Largest record (or decompressed chunk) the reader accepts: 256 MiB, room for the view
/// frame of the largest grid.
pub const MAX_RECORD: usize = 256 << 20;

/// The most message bytes [`read_file_topics`] keeps in memory.
pub const MAX_KEPT: usize = 1 << 30;

/// The largest summary section read (chunk indexes, schemas, statistics).
const MAX_SUMMARY: u64 = 64 << 20;

/// A whole trace (or the messages of it a tool keeps), validated.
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

fn corrupt(offset: u64, reason: impl Into<String>) -> TraceError {
    TraceError::Corrupt {
        offset: offset as usize,
        reason: reason.into(),
    }
}

fn u32_at(b: &[u8], at: usize) -> Option<u32> {
    Some(u32::from_le_bytes(b.get(at..at + 4)?.try_into().ok()?))
}

fn u64_at(b: &[u8], at: usize) -> Option<u64> {
    Some(u64::from_le_bytes(b.get(at..at + 8)?.try_into().ok()?))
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
        0x0D => skip(d, &mut p, 16) && string(d, &mut p),
        _ => true,
    }
}

fn parse(opcode: u8, data: &[u8], at: u64) -> Result<Record<'_>, TraceError> {
    if !strings_fit(opcode, data) {
        return Err(corrupt(
            at,
            format!("record {opcode:#04x} holds a string longer than itself"),
        ));
    }
    mcap::parse_record(opcode, data).map_err(|e| corrupt(at, e.to_string()))
}

/// The bytes of a trace file, once it is known to be a regular, complete-looking file.
pub fn file_bytes(path: &Path) -> Result<Vec<u8>, TraceError> {
    let mut f = open_file(path)?;
    let mut bytes = Vec::new();
    f.read_to_end(&mut bytes).map_err(|e| TraceError::File {
        reason: wsan_model::text::io_reason(&e),
    })?;
    Ok(bytes)
}

/// Opens a trace file for reading: only a regular file (never a device or a pipe), and never
/// a `.partial` file, which an interrupted run leaves.
fn open_file(path: &Path) -> Result<std::fs::File, TraceError> {
    use wsan_model::text::io_reason;
    let fail = |reason: String| TraceError::File { reason };
    if path.extension().is_some_and(|e| e == "partial") {
        return Err(fail(
            "a .partial file is an interrupted recording, never a complete trace".into(),
        ));
    }
    let meta = std::fs::metadata(path).map_err(|e| fail(io_reason(&e)))?;
    if !meta.is_file() {
        return Err(fail("not a regular file".into()));
    }
    std::fs::File::open(path).map_err(|e| fail(io_reason(&e)))
}

/// A source a trace is read from.
pub trait Source: Read + Seek {}
impl<T: Read + Seek> Source for T {}

/// What the footer and the summary section say about a trace.
#[derive(Clone, Debug, Default)]
struct Index {
    /// Where the data section ends (the data end record starts).
    data_end: u64,
    /// Channel id → topic.
    channels: BTreeMap<u16, Topic>,
    /// `(start, length)` of every chunk, in file order.
    chunks: Vec<(u64, u64)>,
    /// Messages, per the statistics.
    message_count: Option<u64>,
    /// `(offset, length)` of the `wsan.run` metadata record.
    run_record: Option<(u64, u64)>,
}

/// A trace opened for reading.
pub struct TraceFile {
    src: Box<dyn Source + Send>,
    len: u64,
    index: Index,
    meta: RunMeta,
}

impl std::fmt::Debug for TraceFile {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TraceFile").field("len", &self.len).finish()
    }
}

impl TraceFile {
    /// Opens a trace file: its footer, summary section and run metadata are read and checked.
    pub fn open(path: &Path) -> Result<TraceFile, TraceError> {
        TraceFile::from_source(Box::new(open_file(path)?))
    }

    /// A trace held in memory.
    pub fn from_bytes(bytes: Vec<u8>) -> Result<TraceFile, TraceError> {
        TraceFile::from_source(Box::new(std::io::Cursor::new(bytes)))
    }

    fn from_source(mut src: Box<dyn Source + Send>) -> Result<TraceFile, TraceError> {
        let io = |e: std::io::Error| TraceError::File {
            reason: wsan_model::text::io_reason(&e),
        };
        let len = src.seek(SeekFrom::End(0)).map_err(io)?;
        let mut magic = [0u8; 8];
        src.seek(SeekFrom::Start(0)).map_err(io)?;
        if len < 8 || src.read_exact(&mut magic).is_err() || magic != *mcap::MAGIC {
            return Err(TraceError::NotMcap);
        }
        // A foreign MCAP file says so in its header, the record right after the magic.
        let mut head = [0u8; 9];
        if src.read_exact(&mut head).is_ok() && head[0] == 0x01 {
            let n = u64::from_le_bytes(head[1..9].try_into().unwrap_or_default());
            if n <= 1 << 20 {
                let mut body = vec![0u8; n as usize];
                if src.read_exact(&mut body).is_ok() {
                    if let Ok(Record::Header(h)) = parse(0x01, &body, 8) {
                        if h.profile != PROFILE {
                            return Err(TraceError::NotWsan);
                        }
                    }
                }
            }
        }
        let index = read_index(&mut *src, len)?;
        let meta = match index.run_record {
            Some((offset, length)) => {
                let rec = read_at(&mut *src, offset, length)?;
                match rec
                    .first()
                    .map(|op| parse(*op, &rec[9..], offset))
                    .transpose()?
                {
                    Some(Record::Metadata(m)) if m.name == RUN_METADATA => parse_meta(m.metadata)?,
                    _ => {
                        return Err(corrupt(
                            offset,
                            "the metadata index points at no wsan.run record",
                        ))
                    }
                }
            }
            // No index of it: the record must come before any message, so look there.
            None => find_meta(&mut *src, len)?,
        };
        Ok(TraceFile {
            src,
            len,
            index,
            meta,
        })
    }

    /// What the run was.
    pub fn meta(&self) -> &RunMeta {
        &self.meta
    }

    /// The number of messages, per the file's statistics.
    pub fn message_count(&self) -> Option<u64> {
        self.index.message_count
    }

    /// Every message, in file order, read chunk by chunk; the last item is an error if the
    /// file turns out to be corrupt or inconsistent anywhere.
    pub fn messages(&mut self) -> Messages<'_> {
        let opts = LinearReaderOptions::default()
            .with_validate_chunk_crcs(true)
            .with_validate_data_section_crc(true)
            .with_validate_summary_section_crc(true)
            .with_record_length_limit(MAX_RECORD)
            .with_check_finishes_after_end_magic(true);
        let _ = self.src.seek(SeekFrom::Start(0));
        Messages {
            src: BufReader::with_capacity(1 << 20, &mut *self.src),
            len: self.len,
            reader: LinearReader::new_with_options(opts),
            pos: 0,
            prev_end: 0,
            index: &self.index,
            schemas: BTreeMap::new(),
            channels: BTreeMap::new(),
            seen_meta: false,
            count: 0,
            last_time: None,
            last_topic: None,
            done: false,
            eof_polls: 0,
            footer_seen: false,
        }
    }

    /// Reads every message once, keeping none: every CRC, the order and the counts checked.
    pub fn check(&mut self) -> Result<u64, TraceError> {
        let mut n = 0;
        for m in self.messages() {
            m?;
            n += 1;
        }
        Ok(n)
    }

    /// The last message of the trace (its run summary), from its last chunk alone, which is
    /// read and checked; without chunk indexes, the whole file is read.
    pub fn last_message(&mut self) -> Result<TraceMessage, TraceError> {
        let Some(&(start, length)) = self.index.chunks.last() else {
            let mut last = None;
            for m in self.messages() {
                last = Some(m?);
            }
            return last.ok_or_else(|| corrupt(self.len, "the trace holds no message"));
        };
        let chunk = read_at(&mut *self.src, start, length)?;
        let mut last = None;
        for_each_in_chunk(&chunk, start, &self.index.channels, |m| {
            last = Some(m);
            Ok(())
        })?;
        let last = last.ok_or_else(|| corrupt(start, "the last chunk holds no message"))?;
        if last.topic != Topic::Summary {
            return Err(corrupt(start, "the last message is not /run/summary"));
        }
        Ok(last)
    }
}

/// Reads `length` bytes at `offset` (a record), bounded by [`MAX_RECORD`].
fn read_at(src: &mut dyn Source, offset: u64, length: u64) -> Result<Vec<u8>, TraceError> {
    if length > MAX_RECORD as u64 || length < 9 {
        return Err(corrupt(offset, format!("a record of {length} bytes")));
    }
    let mut buf = vec![0u8; length as usize];
    src.seek(SeekFrom::Start(offset))
        .and_then(|_| src.read_exact(&mut buf))
        .map_err(|_| corrupt(offset, "an index points past the end of the file"))?;
    Ok(buf)
}

/// The footer, the data end record and the summary section.
fn read_index(src: &mut dyn Source, len: u64) -> Result<Index, TraceError> {
    const MAGIC: u64 = 8;
    const FOOTER: u64 = 1 + 8 + 20;
    const DATA_END: u64 = 1 + 8 + 4;
    if len < 2 * MAGIC + FOOTER + DATA_END {
        return Err(TraceError::Truncated { len: len as usize });
    }
    let tail_at = len - MAGIC - FOOTER;
    let tail = read_exact_at(src, tail_at, FOOTER + MAGIC)?;
    if tail[FOOTER as usize..] != *mcap::MAGIC {
        return Err(TraceError::Truncated { len: len as usize });
    }
    if tail[0] != 0x02 || u64_at(&tail, 1) != Some(20) {
        return Err(corrupt(tail_at, "no MCAP footer before the end magic"));
    }
    let summary_start = u64_at(&tail, 9).unwrap_or(0);
    let summary_crc = u32_at(&tail, 25).unwrap_or(0);
    if summary_start > tail_at || (summary_start != 0 && summary_start < MAGIC + DATA_END) {
        return Err(corrupt(
            tail_at + 9,
            format!("footer puts the summary at byte {summary_start}, outside the file"),
        ));
    }
    let data_end = if summary_start != 0 {
        summary_start
    } else {
        tail_at
    } - DATA_END;
    let de = read_exact_at(src, data_end, DATA_END)?;
    if de[0] != 0x0F || u64_at(&de, 1) != Some(4) {
        return Err(corrupt(
            data_end,
            "no data end record where the footer says the summary starts",
        ));
    }
    let mut index = Index {
        data_end,
        ..Index::default()
    };
    if summary_start == 0 {
        return Ok(index);
    }
    let size = tail_at - summary_start;
    if size > MAX_SUMMARY {
        return Err(corrupt(
            summary_start,
            format!("a summary section of {size} bytes"),
        ));
    }
    let summary = read_exact_at(src, summary_start, size)?;
    if summary_crc != 0 {
        let mut h = crc32fast::Hasher::new();
        h.update(&summary);
        h.update(&tail[..25]);
        let computed = h.finalize();
        if computed != summary_crc {
            return Err(corrupt(
                tail_at + 25,
                format!("summary section CRC mismatch (stored {summary_crc:#010x}, computed {computed:#010x})"),
            ));
        }
    }
    let mut schemas: BTreeMap<u16, String> = BTreeMap::new();
    let mut p = 0usize;
    while p < summary.len() {
        let at = summary_start + p as u64;
        let (Some(&op), Some(n)) = (summary.get(p), u64_at(&summary, p + 1)) else {
            return Err(corrupt(at, "a record cut short in the summary section"));
        };
        let end = (p + 9)
            .checked_add(n as usize)
            .filter(|e| *e <= summary.len());
        let Some(end) = end else {
            return Err(corrupt(at, "a record longer than the summary section"));
        };
        match parse(op, &summary[p + 9..end], at)? {
            Record::Schema { header, .. } => {
                schemas.insert(header.id, header.name);
            }
            Record::Channel(c) => {
                let topic =
                    channel_topic(&c.topic, schemas.get(&c.schema_id), &c.message_encoding, at)?;
                index.channels.insert(c.id, topic);
            }
            Record::ChunkIndex(c) => index.chunks.push((c.chunk_start_offset, c.chunk_length)),
            Record::Statistics(s) => index.message_count = Some(s.message_count),
            Record::MetadataIndex(m) if m.name == RUN_METADATA => {
                index.run_record = Some((m.offset, m.length))
            }
            _ => {}
        }
        p = end;
    }
    index.chunks.sort_unstable();
    Ok(index)
}

fn read_exact_at(src: &mut dyn Source, at: u64, n: u64) -> Result<Vec<u8>, TraceError> {
    let mut buf = vec![0u8; n as usize];
    src.seek(SeekFrom::Start(at))
        .and_then(|_| src.read_exact(&mut buf))
        .map_err(|_| corrupt(at, "the file ends early"))?;
    Ok(buf)
}

/// The topic of a channel, once its schema and encoding are the topic's.
fn channel_topic(
    name: &str,
    schema: Option<&String>,
    encoding: &str,
    at: u64,
) -> Result<Topic, TraceError> {
    let topic = Topic::from_name(name).ok_or_else(|| {
        corrupt(
            at,
            format!("unknown topic '{}'", wsan_model::text::excerpt(name, 60)),
        )
    })?;
    let Some(schema) = schema else {
        return Err(corrupt(
            at,
            format!("channel '{name}' names a missing schema"),
        ));
    };
    if schema != topic.schema_name() || encoding != "json" {
        return Err(corrupt(
            at,
            format!(
                "channel '{name}' has schema '{}'",
                wsan_model::text::excerpt(schema, 60)
            ),
        ));
    }
    Ok(topic)
}

/// Finds the `wsan.run` record by reading from the start, up to the first message.
fn find_meta(src: &mut dyn Source, len: u64) -> Result<RunMeta, TraceError> {
    let _ = src.seek(SeekFrom::Start(0));
    let opts = LinearReaderOptions::default()
        .with_record_length_limit(MAX_RECORD)
        .with_validate_chunk_crcs(true);
    let mut reader = LinearReader::new_with_options(opts);
    let mut src = BufReader::new(src);
    let mut pos = 0u64;
    while let Some(event) = reader.next_event() {
        match event.map_err(|e| corrupt(pos, e.to_string()))? {
            LinearReadEvent::ReadRequest(n) => {
                let got = src
                    .read(reader.insert(n))
                    .map_err(|e| corrupt(pos, e.to_string()))?;
                if got == 0 {
                    return Err(TraceError::Truncated { len: len as usize });
                }
                reader.notify_read(got);
                pos += got as u64;
            }
            LinearReadEvent::Record { opcode, data } => match parse(opcode, data, pos)? {
                Record::Header(h) if h.profile != PROFILE => return Err(TraceError::NotWsan),
                Record::Metadata(m) if m.name == RUN_METADATA => return parse_meta(m.metadata),
                Record::Message { .. } => return Err(TraceError::NotWsan),
                _ => {}
            },
        }
    }
    Err(TraceError::NotWsan)
}

/// Calls `f` with every message of one chunk record (`record` with its opcode and length),
/// which is decompressed and checked against its CRC.
fn for_each_in_chunk(
    record: &[u8],
    at: u64,
    channels: &BTreeMap<u16, Topic>,
    mut f: impl FnMut(TraceMessage) -> Result<(), TraceError>,
) -> Result<(), TraceError> {
    let opts = LinearReaderOptions::default()
        .with_skip_start_magic(true)
        .with_skip_end_magic(true)
        .with_validate_chunk_crcs(true)
        .with_record_length_limit(MAX_RECORD);
    let mut reader = LinearReader::new_with_options(opts);
    let mut pos = 0usize;
    while let Some(event) = reader.next_event() {
        match event.map_err(|e| corrupt(at, e.to_string()))? {
            LinearReadEvent::ReadRequest(n) => {
                let take = n.min(record.len() - pos);
                if take == 0 {
                    break;
                }
                reader
                    .insert(take)
                    .copy_from_slice(&record[pos..pos + take]);
                reader.notify_read(take);
                pos += take;
            }
            LinearReadEvent::Record { opcode, data } => {
                if let Record::Message { header, data } = parse(opcode, data, at)? {
                    let topic = *channels.get(&header.channel_id).ok_or_else(|| {
                        corrupt(
                            at,
                            format!("message on unknown channel {}", header.channel_id),
                        )
                    })?;
                    let time_ns = header
                        .log_time
                        .checked_sub(LOG_TIME_OFFSET_NS)
                        .ok_or_else(|| corrupt(at, "message log_time before the run's start"))?;
                    f(TraceMessage {
                        topic,
                        time_ns,
                        data: data.into_owned(),
                    })?;
                }
            }
        }
    }
    Ok(())
}

/// The messages of a trace, one by one (see [`TraceFile::messages`]).
pub struct Messages<'f> {
    src: BufReader<&'f mut (dyn Source + Send)>,
    len: u64,
    reader: LinearReader,
    pos: u64,
    prev_end: u64,
    index: &'f Index,
    schemas: BTreeMap<u16, String>,
    channels: BTreeMap<u16, Topic>,
    seen_meta: bool,
    count: u64,
    last_time: Option<u64>,
    last_topic: Option<Topic>,
    done: bool,
    eof_polls: u32,
    footer_seen: bool,
}

impl Messages<'_> {
    fn step(&mut self) -> Result<Option<TraceMessage>, TraceError> {
        while let Some(event) = self.reader.next_event() {
            let event = event.map_err(|e| corrupt(self.pos, e.to_string()))?;
            match event {
                LinearReadEvent::ReadRequest(n) => {
                    let got = self
                        .src
                        .read(self.reader.insert(n))
                        .map_err(|e| corrupt(self.pos, e.to_string()))?;
                    if got == 0 {
                        if !self.footer_seen {
                            return Err(TraceError::Truncated {
                                len: self.len as usize,
                            });
                        }
                        self.eof_polls += 1;
                        if self.eof_polls > 2 {
                            return Err(corrupt(
                                self.pos,
                                "reader did not finish at the end of the file",
                            ));
                        }
                    }
                    self.reader.notify_read(got);
                    self.pos += got as u64;
                }
                LinearReadEvent::Record { opcode, data } => {
                    let start = self.prev_end;
                    self.prev_end = self.pos;
                    // Indexes, attachments and the like are skipped unparsed.
                    if ![0x01, 0x02, 0x03, 0x04, 0x05, 0x0C, 0x0F].contains(&opcode) {
                        continue;
                    }
                    match parse(opcode, data, start)? {
                        Record::Header(h) if h.profile != PROFILE => {
                            return Err(TraceError::NotWsan)
                        }
                        Record::Metadata(m) if m.name == RUN_METADATA => {
                            if self.count > 0 || self.seen_meta {
                                return Err(corrupt(
                                    start,
                                    "the 'wsan.run' metadata must come once, before every message",
                                ));
                            }
                            self.seen_meta = true;
                        }
                        Record::Schema { header, .. } => {
                            self.schemas.insert(header.id, header.name);
                        }
                        Record::Channel(c) => {
                            let topic = channel_topic(
                                &c.topic,
                                self.schemas.get(&c.schema_id),
                                &c.message_encoding,
                                start,
                            )?;
                            self.channels.insert(c.id, topic);
                        }
                        Record::Message { header, data } => {
                            if !self.seen_meta {
                                return Err(TraceError::NotWsan);
                            }
                            let topic =
                                *self.channels.get(&header.channel_id).ok_or_else(|| {
                                    corrupt(
                                        start,
                                        format!("message on unknown channel {}", header.channel_id),
                                    )
                                })?;
                            let time_ns =
                                header.log_time.checked_sub(LOG_TIME_OFFSET_NS).ok_or_else(
                                    || corrupt(start, "message log_time before the run's start"),
                                )?;
                            if self.last_time.is_some_and(|t| t > time_ns) {
                                return Err(corrupt(
                                    start,
                                    format!("message on {} goes back in time", topic.name()),
                                ));
                            }
                            if self.count == 0 && topic != Topic::Start {
                                return Err(corrupt(start, "the first message is not /run/start"));
                            }
                            self.count += 1;
                            self.last_time = Some(time_ns);
                            self.last_topic = Some(topic);
                            return Ok(Some(TraceMessage {
                                topic,
                                time_ns,
                                data: data.into_owned(),
                            }));
                        }
                        Record::DataEnd(_) if self.pos != self.index.data_end + 13 => {
                            return Err(corrupt(
                                start,
                                "the data section ends where the footer does not say",
                            ));
                        }
                        Record::Footer(_) => self.footer_seen = true,
                        _ => {}
                    }
                }
            }
        }
        // The end of the file: everything the index and the stream said must agree.
        if !self.footer_seen {
            return Err(TraceError::Truncated {
                len: self.len as usize,
            });
        }
        if !self.seen_meta {
            return Err(TraceError::NotWsan);
        }
        if self.index.message_count.is_some_and(|c| c != self.count) {
            return Err(corrupt(
                self.index.data_end,
                "statistics disagree with the messages in the file",
            ));
        }
        if self.last_topic != Some(Topic::Summary) {
            return Err(corrupt(
                self.index.data_end,
                "the last message is not /run/summary",
            ));
        }
        Ok(None)
    }
}

impl Iterator for Messages<'_> {
    type Item = Result<TraceMessage, TraceError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        match self.step() {
            Ok(Some(m)) => Some(Ok(m)),
            Ok(None) => {
                self.done = true;
                None
            }
            Err(e) => {
                self.done = true;
                Some(Err(e))
            }
        }
    }
}

/// Reads and validates a trace held in memory, keeping every message.
pub fn read(bytes: &[u8]) -> Result<Trace, TraceError> {
    read_topics(bytes, |_| true)
}

/// Reads and validates a trace as [`read`] does, every message checked, but keeps only the
/// messages on topics `keep` accepts (and always the first and the last).
pub fn read_topics(bytes: &[u8], keep: impl Fn(Topic) -> bool) -> Result<Trace, TraceError> {
    keep_topics(TraceFile::from_bytes(bytes.to_vec())?, keep, usize::MAX)
}

/// Reads and validates a trace file, keeping the messages on topics `keep` accepts (and the
/// first and the last); memory holds only those, at most [`MAX_KEPT`] bytes of them.
pub fn read_file_topics(path: &Path, keep: impl Fn(Topic) -> bool) -> Result<Trace, TraceError> {
    keep_topics(TraceFile::open(path)?, keep, MAX_KEPT)
}

/// Reads and validates a trace file, keeping every message.
pub fn read_file(path: &Path) -> Result<Trace, TraceError> {
    read_file_topics(path, |_| true)
}

fn keep_topics(
    mut file: TraceFile,
    keep: impl Fn(Topic) -> bool,
    max_bytes: usize,
) -> Result<Trace, TraceError> {
    let mut messages: Vec<TraceMessage> = Vec::new();
    let mut tail: Option<TraceMessage> = None;
    let mut kept = 0usize;
    for m in file.messages() {
        let m = m?;
        if keep(m.topic) || messages.is_empty() {
            kept = kept.saturating_add(m.data.len());
            if kept > max_bytes {
                return Err(corrupt(
                    0,
                    format!(
                        "its messages on the topics asked for take more than {} MiB, more than is held in memory",
                        max_bytes >> 20
                    ),
                ));
            }
            messages.push(m);
            tail = None;
        } else {
            tail = Some(m);
        }
    }
    messages.extend(tail);
    Ok(Trace {
        meta: file.meta,
        messages,
    })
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
        reason: format!(
            "'{}' is not a number",
            wsan_model::text::excerpt(&version, 20)
        ),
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
        reason: format!(
            "'{}' is not a seed",
            wsan_model::text::excerpt(&seed_text, 20)
        ),
    })?;
    let wsan_version = take("wsan_version")?;
    let scenario = take("scenario")?;
    let scenario_path = take("scenario_path")?;
    let offset = take("log_time_offset_ns")?;
    if offset != LOG_TIME_OFFSET_NS.to_string() {
        return Err(TraceError::BadMeta {
            key: "log_time_offset_ns".into(),
            reason: format!(
                "'{}', expected {LOG_TIME_OFFSET_NS}",
                wsan_model::text::excerpt(&offset, 20)
            ),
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
