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

mod chunk;
mod index;
use index::{channel_topic, find_meta, parse_meta, read_at, read_exact_at, read_index};
mod whole;
#[cfg(test)]
use chunk::{each_in_chunk, each_in_chunk_linear};
use chunk::{each_in_chunk_with, for_each_in_chunk};
pub use whole::{read, read_file, read_file_topics, read_file_topics_parallel, read_topics};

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

#[cfg(test)]
mod tests;
