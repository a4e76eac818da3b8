//! Whole traces in memory: every message read and checked, the ones asked for kept, from
//! bytes or from a file (a file wsan wrote decompressed on several threads at once).

use std::path::Path;

use super::*;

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
                                    crate::check::check(topic, time_ns, data)?;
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
            crate::check::check(m.topic, m.time_ns, &m.data)?;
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
