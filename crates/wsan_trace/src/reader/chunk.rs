//! One chunk record's messages: decompressed, checked against its CRC, each message's
//! channel and time read.

use super::*;

/// Calls `f` with every message of one chunk record (`record` with its opcode and length),
/// which is decompressed and checked against its CRC.
pub(super) fn for_each_in_chunk(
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
pub(super) fn each_in_chunk(
    record: &[u8],
    at: u64,
    channels: &BTreeMap<u16, Topic>,
    f: impl FnMut(Topic, u64, &[u8]) -> Result<(), TraceError>,
) -> Result<(), TraceError> {
    each_in_chunk_with(record, at, channels, &mut Vec::new(), f)
}

/// [`each_in_chunk`], decompressing into `scratch`, a buffer a reader reuses from chunk to
/// chunk (so a thread holds one decompressed chunk, however many it reads).
pub(super) fn each_in_chunk_with(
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
pub(super) fn each_in_chunk_linear(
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
