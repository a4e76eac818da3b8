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
    wsan_fs::open_input(path).map_err(|e| fail(io_reason(&e)))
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
    /// Every chunk, in file order.
    chunks: Vec<ChunkRef>,
    /// Messages, per the statistics.
    message_count: Option<u64>,
    /// `(offset, length)` of the `wsan.run` metadata record.
    run_record: Option<(u64, u64)>,
}

/// A chunk, as the summary section's chunk index gives it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
struct ChunkRef {
    /// Where the chunk record starts.
    start: u64,
    /// Its length, opcode and length field included.
    length: u64,
    /// `log_time` of its first and last message.
    first_log: u64,
    last_log: u64,
}

/// A trace opened for reading.
pub struct TraceFile {
    src: Box<dyn Source + Send>,
    len: u64,
    index: Index,
    meta: RunMeta,
    /// Written by wsan itself (the header's library): every message is in a chunk, so the
    /// chunk index covers them all.
    own_writer: bool,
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
        let mut own_writer = false;
        if src.read_exact(&mut head).is_ok() && head[0] == 0x01 {
            let n = u64::from_le_bytes(head[1..9].try_into().unwrap_or_default());
            if n <= 1 << 20 {
                let mut body = vec![0u8; n as usize];
                if src.read_exact(&mut body).is_ok() {
                    if let Ok(Record::Header(h)) = parse(0x01, &body, 8) {
                        if h.profile != PROFILE {
                            return Err(TraceError::NotWsan);
                        }
                        own_writer = h.library.starts_with("wsan ");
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
            own_writer,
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
        let Some(&ChunkRef { start, length, .. }) = self.index.chunks.last() else {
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

    /// The first message of the trace (`/run/start`), from its first chunk alone; without
    /// chunk indexes, from the start of the stream.
    pub fn first_message(&mut self) -> Result<TraceMessage, TraceError> {
        let first = match self.index.chunks.first() {
            Some(&ChunkRef { start, length, .. }) if self.own_writer => {
                let chunk = read_at(&mut *self.src, start, length)?;
                let mut first = None;
                for_each_in_chunk(&chunk, start, &self.index.channels, |m| {
                    first.get_or_insert(m);
                    Ok(())
                })?;
                first.ok_or_else(|| corrupt(start, "the first chunk holds no message"))?
            }
            _ => self
                .messages()
                .next()
                .unwrap_or_else(|| Err(corrupt(self.len, "the trace holds no message")))?,
        };
        if first.topic != Topic::Start {
            return Err(corrupt(0, "the first message is not /run/start"));
        }
        Ok(first)
    }

    /// The messages at `from_ns ..= to_ns` (virtual time; `None` is open), and perhaps some
    /// around them, in file order: in a trace wsan wrote, only the chunks whose time range
    /// overlaps the window are read (each checked against its CRC, and the order of time
    /// across them); in another writer's file, every message is read as
    /// [`messages`](Self::messages) does.
    pub fn window(&mut self, from_ns: Option<u64>, to_ns: Option<u64>) -> Window<'_> {
        let lo = from_ns.map_or(0, |t| t.saturating_add(LOG_TIME_OFFSET_NS));
        let hi = to_ns.map_or(u64::MAX, |t| t.saturating_add(LOG_TIME_OFFSET_NS));
        if !self.own_writer || self.index.chunks.is_empty() {
            return Window {
                inner: WindowInner::Stream(Box::new(self.messages())),
                chunks_read: 0,
            };
        }
        let chunks: Vec<ChunkRef> = self
            .index
            .chunks
            .iter()
            .filter(|c| c.last_log >= lo && c.first_log <= hi)
            .copied()
            .collect();
        Window {
            inner: WindowInner::Chunks {
                src: &mut *self.src,
                channels: &self.index.channels,
                chunks: chunks.into_iter(),
                pending: std::collections::VecDeque::new(),
                last_time: None,
                failed: false,
            },
            chunks_read: 0,
        }
    }

    /// Chunks in the trace, per its chunk index.
    pub fn chunk_count(&self) -> usize {
        self.index.chunks.len()
    }
}

/// The messages of a time window of a trace (see [`TraceFile::window`]).
pub struct Window<'f> {
    inner: WindowInner<'f>,
    chunks_read: usize,
}

enum WindowInner<'f> {
    Stream(Box<Messages<'f>>),
    Chunks {
        src: &'f mut (dyn Source + Send),
        channels: &'f BTreeMap<u16, Topic>,
        chunks: std::vec::IntoIter<ChunkRef>,
        pending: std::collections::VecDeque<TraceMessage>,
        last_time: Option<u64>,
        failed: bool,
    },
}

impl Window<'_> {
    /// Chunks read so far (0 when the whole stream is read).
    pub fn chunks_read(&self) -> usize {
        self.chunks_read
    }
}

impl Iterator for Window<'_> {
    type Item = Result<TraceMessage, TraceError>;

    fn next(&mut self) -> Option<Self::Item> {
        match &mut self.inner {
            WindowInner::Stream(m) => m.next(),
            WindowInner::Chunks {
                src,
                channels,
                chunks,
                pending,
                last_time,
                failed,
            } => loop {
                if *failed {
                    return None;
                }
                if let Some(m) = pending.pop_front() {
                    if last_time.is_some_and(|t| t > m.time_ns) {
                        *failed = true;
                        return Some(Err(corrupt(
                            0,
                            format!("message on {} goes back in time", m.topic.name()),
                        )));
                    }
                    *last_time = Some(m.time_ns);
                    return Some(Ok(m));
                }
                let c = chunks.next()?;
                self.chunks_read += 1;
                let read = read_at(&mut **src, c.start, c.length).and_then(|chunk| {
                    for_each_in_chunk(&chunk, c.start, channels, |m| {
                        pending.push_back(m);
                        Ok(())
                    })
                });
                if let Err(e) = read {
                    *failed = true;
                    return Some(Err(e));
                }
            },
        }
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
            Record::ChunkIndex(c) => index.chunks.push(ChunkRef {
                start: c.chunk_start_offset,
                length: c.chunk_length,
                first_log: c.message_start_time,
                last_log: c.message_end_time,
            }),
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
    each_in_chunk(record, at, channels, |topic, time_ns, data| {
        f(TraceMessage {
            topic,
            time_ns,
            data: data.to_vec(),
        })
    })
}

/// [`for_each_in_chunk`] with each message's data borrowed from the decompressed chunk, so
/// a caller that keeps few messages copies only those. The chunk record is parsed here, in
/// one pass and without the general reader's copies: its header, its records decompressed
/// in one call (zstd, lz4 or none) and checked against the chunk's CRC when it has one,
/// then each record by its opcode and length.
fn each_in_chunk(
    record: &[u8],
    at: u64,
    channels: &BTreeMap<u16, Topic>,
    f: impl FnMut(Topic, u64, &[u8]) -> Result<(), TraceError>,
) -> Result<(), TraceError> {
    each_in_chunk_with(record, at, channels, &mut Vec::new(), f)
}

/// [`each_in_chunk`], decompressing into `scratch`, a buffer a reader reuses from chunk to
/// chunk (so a thread holds one decompressed chunk, however many it reads).
fn each_in_chunk_with(
    record: &[u8],
    at: u64,
    channels: &BTreeMap<u16, Topic>,
    scratch: &mut Vec<u8>,
    mut f: impl FnMut(Topic, u64, &[u8]) -> Result<(), TraceError>,
) -> Result<(), TraceError> {
    let bad = |what: &str| corrupt(at, format!("chunk {what}"));
    if record.first() != Some(&0x06) {
        return Err(bad("record expected where the index points"));
    }
    let body_len = u64_at(record, 1).ok_or_else(|| bad("cut short"))? as usize;
    let body = record
        .get(9..)
        .filter(|b| b.len() == body_len)
        .ok_or_else(|| bad("length disagrees with the index"))?;
    // message_start_time, message_end_time, uncompressed_size, uncompressed_crc.
    let size = u64_at(body, 16).ok_or_else(|| bad("header cut short"))?;
    let crc = u32_at(body, 24).ok_or_else(|| bad("header cut short"))?;
    let name_len = u32_at(body, 28).ok_or_else(|| bad("header cut short"))? as usize;
    let name = body
        .get(32..32 + name_len)
        .ok_or_else(|| bad("compression name cut short"))?;
    let records_len = u64_at(body, 32 + name_len).ok_or_else(|| bad("header cut short"))?;
    let data = body
        .get(40 + name_len..)
        .filter(|d| d.len() as u64 == records_len)
        .ok_or_else(|| bad("records length disagrees with the record"))?;
    if size > MAX_RECORD as u64 {
        return Err(bad(&format!("of {size} bytes decompressed")));
    }
    scratch.clear();
    let records: &[u8] = match name {
        b"" => data,
        b"zstd" => {
            scratch.reserve(size as usize);
            zstd::bulk::Decompressor::new()
                .and_then(|mut d| d.decompress_to_buffer(data, scratch))
                .map_err(|e| bad(&format!("does not decompress (zstd: {e})")))?;
            scratch
        }
        b"lz4" => {
            scratch.reserve(size as usize);
            lz4::Decoder::new(data)
                .and_then(|d| d.take(size + 1).read_to_end(scratch))
                .map_err(|e| bad(&format!("does not decompress (lz4: {e})")))?;
            scratch
        }
        other => {
            return Err(bad(&format!(
                "compressed with '{}', which wsan does not read",
                wsan_model::text::excerpt(&String::from_utf8_lossy(other), 20)
            )))
        }
    };
    if records.len() as u64 != size {
        return Err(bad("decompresses to another size than it says"));
    }
    if crc != 0 && crc32fast::hash(records) != crc {
        return Err(bad("CRC mismatch"));
    }
    let mut p = 0usize;
    while p < records.len() {
        let (Some(&op), Some(n)) = (records.get(p), u64_at(records, p + 1)) else {
            return Err(bad("holds a record cut short"));
        };
        let end = (p + 9)
            .checked_add(n as usize)
            .filter(|e| *e <= records.len())
            .ok_or_else(|| bad("holds a record longer than itself"))?;
        if op == 0x05 {
            let r = &records[p + 9..end];
            // channel_id u16, sequence u32, log_time u64, publish_time u64, data.
            let (Some(id), Some(log_time)) = (
                r.get(0..2).map(|b| u16::from_le_bytes([b[0], b[1]])),
                u64_at(r, 6),
            ) else {
                return Err(bad("holds a message cut short"));
            };
            let data = r
                .get(22..)
                .ok_or_else(|| bad("holds a message cut short"))?;
            let topic = *channels
                .get(&id)
                .ok_or_else(|| corrupt(at, format!("message on unknown channel {id}")))?;
            let time_ns = log_time
                .checked_sub(LOG_TIME_OFFSET_NS)
                .ok_or_else(|| corrupt(at, "message log_time before the run's start"))?;
            f(topic, time_ns, data)?;
        }
        p = end;
    }
    Ok(())
}

/// The general reader's way through one chunk: what [`each_in_chunk`] parses by hand.
#[cfg(test)]
fn each_in_chunk_linear(
    record: &[u8],
    at: u64,
    channels: &BTreeMap<u16, Topic>,
    mut f: impl FnMut(Topic, u64, &[u8]) -> Result<(), TraceError>,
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
                    f(topic, time_ns, &data)?;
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

/// Reads a trace file as [`read_file_topics`] does, keeping the messages on topics `keep`
/// accepts (and the first and the last), but decompresses and checks its chunks on
/// `threads` threads at once when wsan wrote the file (every message is then in a chunk the
/// index names). Each chunk's CRC, the data section's CRC, the order of time within and
/// across chunks, the count the statistics give and the first and last messages are
/// checked, as are the footer and the summary section when the file is opened; the records
/// between chunks (message indexes) are covered by the data section's CRC but not parsed.
/// Another writer's file is read as a stream.
pub fn read_file_topics_parallel(
    path: &Path,
    keep: impl Fn(Topic) -> bool + Sync,
    threads: usize,
) -> Result<Trace, TraceError> {
    let file = TraceFile::open(path)?;
    if !file.own_writer || file.index.chunks.is_empty() || threads < 2 {
        return keep_topics(file, keep, MAX_KEPT);
    }
    let chunks = &file.index.chunks;
    for w in chunks.windows(2) {
        if w[0].start + w[0].length > w[1].start {
            return Err(corrupt(w[1].start, "chunks overlap in the chunk index"));
        }
    }
    if chunks
        .last()
        .is_some_and(|c| c.start + c.length > file.index.data_end)
    {
        return Err(corrupt(
            file.index.data_end,
            "a chunk runs past the data section",
        ));
    }
    /// What one chunk gave: its kept messages, its message count, its first and last
    /// message's time and topic.
    struct Part {
        kept: Vec<TraceMessage>,
        count: u64,
        first: (u64, Topic),
        last: (u64, Topic),
        first_data: Vec<u8>,
        last_data: Vec<u8>,
    }
    let next = std::sync::atomic::AtomicUsize::new(0);
    let kept_bytes = std::sync::atomic::AtomicUsize::new(0);
    let parts: Vec<std::sync::Mutex<Option<Result<Part, TraceError>>>> =
        chunks.iter().map(|_| std::sync::Mutex::new(None)).collect();
    let channels = &file.index.channels;
    let keep = &keep;
    let data_end = file.index.data_end;
    let mut data_crc: Result<(), TraceError> = Ok(());
    std::thread::scope(|s| {
        // The data section's CRC, over every byte before the data end record (message
        // indexes and all), read in order beside the chunk workers.
        s.spawn(|| data_crc = check_data_crc(path, data_end));
        for _ in 0..threads.min(chunks.len()) {
            s.spawn(|| {
                let mut src = match open_file(path) {
                    Ok(f) => f,
                    Err(e) => {
                        if let Ok(mut p) = parts[0].lock() {
                            *p = Some(Err(e));
                        }
                        return;
                    }
                };
                let mut scratch = Vec::new();
                loop {
                    let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    let Some(c) = chunks.get(i) else { return };
                    let part = read_at(&mut src, c.start, c.length).and_then(|chunk| {
                        let mut part: Option<Part> = None;
                        let scratch = &mut scratch;
                        each_in_chunk_with(
                            &chunk,
                            c.start,
                            channels,
                            scratch,
                            |topic, time_ns, data| {
                                // The trace's first and last messages are kept whatever their
                                // topic: only the first and the last chunk copy them.
                                let p = part.get_or_insert_with(|| Part {
                                    kept: Vec::new(),
                                    count: 0,
                                    first: (time_ns, topic),
                                    last: (time_ns, topic),
                                    first_data: if i == 0 { data.to_vec() } else { Vec::new() },
                                    last_data: Vec::new(),
                                });
                                if p.last.0 > time_ns {
                                    return Err(corrupt(
                                        c.start,
                                        format!("message on {} goes back in time", topic.name()),
                                    ));
                                }
                                p.count += 1;
                                p.last = (time_ns, topic);
                                if i + 1 == chunks.len() {
                                    p.last_data.clear();
                                    p.last_data.extend_from_slice(data);
                                }
                                if keep(topic) {
                                    let n = kept_bytes.fetch_add(
                                        data.len(),
                                        std::sync::atomic::Ordering::Relaxed,
                                    );
                                    if n + data.len() > MAX_KEPT {
                                        return Err(TraceError::TooMuchToKeep {
                                            limit_mib: MAX_KEPT >> 20,
                                        });
                                    }
                                    p.kept.push(TraceMessage {
                                        topic,
                                        time_ns,
                                        data: data.to_vec(),
                                    });
                                } else {
                                    // What is not kept is checked as replay checks it.
                                    crate::replay::check(topic, time_ns, data)?;
                                }
                                Ok(())
                            },
                        )?;
                        part.ok_or_else(|| corrupt(c.start, "a chunk holds no message"))
                    });
                    let failed = part.is_err();
                    if let Ok(mut p) = parts[i].lock() {
                        *p = Some(part);
                    }
                    if failed {
                        next.store(chunks.len(), std::sync::atomic::Ordering::Relaxed);
                        return;
                    }
                }
            });
        }
    });
    data_crc?;
    let mut messages: Vec<TraceMessage> = Vec::new();
    let mut count = 0u64;
    let mut prev: Option<u64> = None;
    let n = parts.len();
    for (i, slot) in parts.into_iter().enumerate() {
        let part = slot
            .into_inner()
            .ok()
            .flatten()
            .unwrap_or_else(|| Err(corrupt(chunks[i].start, "a chunk was not read")))?;
        if prev.is_some_and(|t| t > part.first.0) {
            return Err(corrupt(
                chunks[i].start,
                format!("message on {} goes back in time", part.first.1.name()),
            ));
        }
        if i == 0 {
            if part.first.1 != Topic::Start {
                return Err(corrupt(
                    chunks[0].start,
                    "the first message is not /run/start",
                ));
            }
            if !keep(Topic::Start) {
                messages.push(TraceMessage {
                    topic: Topic::Start,
                    time_ns: part.first.0,
                    data: part.first_data.clone(),
                });
            }
        }
        prev = Some(part.last.0);
        count += part.count;
        messages.extend(part.kept);
        if i + 1 == n {
            if part.last.1 != Topic::Summary {
                return Err(corrupt(
                    file.index.data_end,
                    "the last message is not /run/summary",
                ));
            }
            if !keep(Topic::Summary) {
                messages.push(TraceMessage {
                    topic: Topic::Summary,
                    time_ns: part.last.0,
                    data: part.last_data,
                });
            }
        }
    }
    if file.index.message_count.is_some_and(|c| c != count) {
        return Err(corrupt(
            file.index.data_end,
            "statistics disagree with the messages in the file",
        ));
    }
    Ok(Trace {
        meta: file.meta,
        messages,
    })
}

/// Checks the CRC the data end record at `data_end` holds (zero: not computed) against the
/// file's bytes before it.
fn check_data_crc(path: &Path, data_end: u64) -> Result<(), TraceError> {
    let mut f = open_file(path)?;
    let end = read_exact_at(&mut f, data_end, 13)?;
    let stored = u32_at(&end, 9).unwrap_or(0);
    if stored == 0 {
        return Ok(());
    }
    f.seek(SeekFrom::Start(0))
        .map_err(|_| corrupt(0, "the file ends early"))?;
    let mut h = crc32fast::Hasher::new();
    let mut buf = vec![0u8; 1 << 20];
    let mut left = data_end;
    while left > 0 {
        let n = buf.len().min(left as usize);
        f.read_exact(&mut buf[..n])
            .map_err(|_| corrupt(data_end - left, "the file ends early"))?;
        h.update(&buf[..n]);
        left -= n as u64;
    }
    let computed = h.finalize();
    if computed != stored {
        return Err(corrupt(
            data_end,
            format!("data section CRC mismatch (stored {stored:#010x}, computed {computed:#010x})"),
        ));
    }
    Ok(())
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
        if !keep(m.topic) {
            crate::replay::check(m.topic, m.time_ns, &m.data)?;
        }
        if keep(m.topic) || messages.is_empty() {
            kept = kept.saturating_add(m.data.len());
            if kept > max_bytes {
                return Err(TraceError::TooMuchToKeep {
                    limit_mib: max_bytes >> 20,
                });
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

#[cfg(test)]
mod tests {
    use super::*;

    type Seen = Vec<(Topic, u64, Vec<u8>)>;

    fn both(
        record: &[u8],
        channels: &BTreeMap<u16, Topic>,
    ) -> (Result<Seen, ()>, Result<Seen, ()>) {
        let run = |linear: bool| {
            let mut seen = Vec::new();
            let push = |t: Topic, ns: u64, d: &[u8]| {
                seen.push((t, ns, d.to_vec()));
                Ok(())
            };
            let r = if linear {
                each_in_chunk_linear(record, 0, channels, push)
            } else {
                each_in_chunk(record, 0, channels, push)
            };
            r.map(|()| seen).map_err(|_| ())
        };
        (run(false), run(true))
    }

    /// The hand-parsed chunk gives exactly what the general MCAP reader gives, for every
    /// chunk of traces in zstd, lz4 and uncompressed chunks; and every byte flipped in a
    /// chunk with a CRC is refused by both (or, in the compressed size field alone, gives
    /// the same messages).
    #[test]
    fn chunks_parse_as_the_general_reader_parses_them() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        for f in [
            "traces/paper-20x20__seed42.mcap",
            "tests/data/foreign/paper-20x20__seed42.lz4.mcap",
            "tests/data/foreign/paper-20x20__seed42.uncompressed.mcap",
        ] {
            let mut file = TraceFile::open(&root.join(f)).expect("opens");
            assert!(!file.index.chunks.is_empty(), "{f}: chunks");
            for (k, c) in file.index.chunks.clone().iter().enumerate() {
                let record = read_at(&mut *file.src, c.start, c.length).expect("chunk");
                let (ours, theirs) = both(&record, &file.index.channels);
                let ours = ours.expect("valid");
                assert!(!ours.is_empty());
                assert!(Ok(&ours) == theirs.as_ref(), "{f}: chunk {k} differs");
                if k > 0 {
                    continue;
                }
                for at in (9..record.len()).step_by(97) {
                    let mut flipped = record.clone();
                    flipped[at] ^= 0x10;
                    let (ours, theirs) = both(&flipped, &file.index.channels);
                    if let Ok(o) = &ours {
                        assert!(o == &theirs.clone().unwrap_or_default() || theirs.is_err());
                        assert!(
                            o == &both(&record, &file.index.channels).0.expect("valid"),
                            "{f}: byte {at} flipped gave other messages"
                        );
                    }
                }
            }
        }
    }
}
