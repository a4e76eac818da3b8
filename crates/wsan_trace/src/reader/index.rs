//! The parts of a trace a reader needs before its messages: the summary section's index
//! (chunks, channels and their topics, statistics) and the run's `wsan.run` metadata.

use super::*;

/// Reads `length` bytes at `offset` (a record), bounded by [`MAX_RECORD`].
pub(super) fn read_at(
    src: &mut dyn Source,
    offset: u64,
    length: u64,
) -> Result<Vec<u8>, TraceError> {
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
pub(super) fn read_index(src: &mut dyn Source, len: u64) -> Result<Index, TraceError> {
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

pub(super) fn read_exact_at(src: &mut dyn Source, at: u64, n: u64) -> Result<Vec<u8>, TraceError> {
    let mut buf = vec![0u8; n as usize];
    src.seek(SeekFrom::Start(at))
        .and_then(|_| src.read_exact(&mut buf))
        .map_err(|_| corrupt(at, "the file ends early"))?;
    Ok(buf)
}

/// The topic of a channel, once its schema and encoding are the topic's.
pub(super) fn channel_topic(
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
pub(super) fn find_meta(src: &mut dyn Source, len: u64) -> Result<RunMeta, TraceError> {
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

pub(super) fn parse_meta(mut m: BTreeMap<String, String>) -> Result<RunMeta, TraceError> {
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
