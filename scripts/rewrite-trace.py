#!/usr/bin/env python3
"""Re-write a wsan trace message for message with the official Python MCAP writer, in one of
the forms the MCAP specification allows, to test that wsan reads traces from any writer.

    python3 scripts/rewrite-trace.py FORM IN.mcap OUT.mcap

FORM is one of:
  zstd          zstd chunks, no data section CRC (the Python writer's defaults)
  lz4           lz4 chunks
  uncompressed  chunks stored uncompressed
  unchunked     every record in the data section, outside chunks
  no-summary    no summary section at all (no indexes, statistics or repeated channels)
  no-crcs       zstd chunks with every CRC zero ("not computed")
  edited        as zstd, but the stored scenario's actor is twice as fast: a valid file
                whose messages are not what its scenario makes (verify must fail)

`tests/data/foreign/` holds a golden trace re-written in every form by this script; the
Rust tests read those files, and CI re-makes them and checks that they are unchanged.

Needs the `mcap`, `zstandard` and `lz4` packages from PyPI.
"""

import sys

from mcap.reader import make_reader
from mcap.writer import CompressionType, IndexType, Writer

FORMS = {
    "zstd": {},
    "lz4": {"compression": CompressionType.LZ4},
    "uncompressed": {"compression": CompressionType.NONE},
    "unchunked": {"use_chunking": False},
    "no-summary": {
        "use_chunking": False,
        "index_types": IndexType.NONE,
        "repeat_channels": False,
        "repeat_schemas": False,
        "use_statistics": False,
        "use_summary_offsets": False,
    },
    "no-crcs": {"enable_crcs": False, "enable_data_crcs": False},
    "edited": {},
}


def edited(name: str, data: dict[str, str]) -> dict[str, str]:
    """The `wsan.run` record with the actor's speed doubled in its stored scenario."""
    if name != "wsan.run":
        return data
    scenario = data["scenario"]
    faster = scenario.replace("speed_mps = 1.0", "speed_mps = 2.0", 1)
    if faster == scenario:
        raise SystemExit("edited: the stored scenario has no 'speed_mps = 1.0' to edit")
    return {**data, "scenario": faster}


def rewrite(form: str, src: str, dst: str) -> None:
    with open(src, "rb") as f:
        reader = make_reader(f)
        header = reader.get_header()
        metadata = list(reader.iter_metadata())
        with open(dst, "wb") as out:
            # Small chunks, so that even a short trace spans several of them.
            writer = Writer(out, chunk_size=16 * 1024, **FORMS[form])
            writer.start(profile=header.profile)
            for m in metadata:
                data = edited(m.name, m.metadata) if form == "edited" else m.metadata
                writer.add_metadata(m.name, data)
            schemas: dict[int, int] = {}
            channels: dict[int, int] = {}
            for schema, channel, message in reader.iter_messages(log_time_order=False):
                if channel.id not in channels:
                    if schema.id not in schemas:
                        schemas[schema.id] = writer.register_schema(
                            schema.name, schema.encoding, schema.data
                        )
                    channels[channel.id] = writer.register_channel(
                        channel.topic,
                        channel.message_encoding,
                        schemas[schema.id],
                        channel.metadata,
                    )
                writer.add_message(
                    channels[channel.id],
                    message.log_time,
                    message.data,
                    message.publish_time,
                    message.sequence,
                )
            writer.finish()


def main() -> int:
    if len(sys.argv) != 4 or sys.argv[1] not in FORMS:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    rewrite(*sys.argv[1:])
    return 0


if __name__ == "__main__":
    sys.exit(main())
