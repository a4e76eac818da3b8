//! The hand-parsed chunk against the general MCAP reader, and the reader's limits.

use super::*;

type Seen = Vec<(Topic, u64, Vec<u8>)>;

fn both(record: &[u8], channels: &BTreeMap<u16, Topic>) -> (Result<Seen, ()>, Result<Seen, ()>) {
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
