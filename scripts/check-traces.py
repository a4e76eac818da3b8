#!/usr/bin/env python3
"""Reads wsan traces with the reference Python MCAP reader (PyPI `mcap`), independently of
wsan: both the linear and the indexed reader, every CRC, the summary and its indexes, and
every message decoded as JSON.

usage: scripts/check-traces.py TRACE.mcap...   (pip install mcap zstandard lz4)
Exit 0 when every trace passes; 1 and one line per fault otherwise.
"""
import json
import sys

from mcap.reader import SeekingReader
from mcap.stream_reader import StreamReader
from mcap.records import Message


def check(path):
    faults = []
    with open(path, "rb") as f:
        linear = [r for r in StreamReader(f, validate_crcs=True).records if isinstance(r, Message)]
    with open(path, "rb") as f:
        reader = SeekingReader(f, validate_crcs=True)
        summary = reader.get_summary()
        if summary is None or summary.statistics is None:
            return ["no summary section or statistics"]
        if not summary.chunk_indexes:
            faults.append("no chunk indexes")
        header = reader.get_header()
        if header.profile != "wsan":
            faults.append(f"profile {header.profile!r}, expected 'wsan'")
        metadata = [m.name for m in reader.iter_metadata()]
        if "wsan.run" not in metadata:
            faults.append("no wsan.run metadata")
        indexed = 0
        topics = set()
        last = -1
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            indexed += 1
            topics.add(channel.topic)
            if message.log_time < last:
                faults.append(f"{channel.topic} goes back in time at {message.log_time}")
                break
            last = message.log_time
            try:
                json.loads(message.data)
            except ValueError as e:
                faults.append(f"{channel.topic} at {message.log_time}: not JSON ({e})")
                break
    count = summary.statistics.message_count
    if not (len(linear) == indexed == count):
        faults.append(f"linear {len(linear)}, indexed {indexed}, statistics {count} messages")
    for t in ("/run/start", "/run/summary"):
        if t not in topics:
            faults.append(f"no {t} message")
    return faults


def main():
    if len(sys.argv) < 2:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    bad = 0
    for path in sys.argv[1:]:
        faults = check(path)
        if faults:
            bad += 1
            for f in faults:
                print(f"{path}: {f}")
        else:
            print(f"{path}: ok")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
