"""Decodes every message of protobuf MCAP files with Foxglove's Python reader and the
schemas the files carry (not our code): prints one JSON line per file with the message
count, the summary's count, the messages whose `timestamp` differs from their log time,
and per topic and field the number of values and their sum (issue 16's done-when check,
run by crates/telemetry/tests/files.rs)."""
import json
import sys

from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

for path in sys.argv[1:]:
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        n = 0
        mismatches = 0
        sums = {}
        for _schema, channel, message, decoded in reader.iter_decoded_messages():
            n += 1
            ts = decoded.timestamp.seconds * 10**9 + decoded.timestamp.nanos
            if ts != message.log_time:
                mismatches += 1
            for field in decoded.DESCRIPTOR.fields:
                if field.name == "timestamp":
                    continue
                key = f"{channel.topic}.{field.name}"
                count, total = sums.get(key, (0, 0.0))
                sums[key] = (count + 1, total + getattr(decoded, field.name))
        print(json.dumps({
            "file": path,
            "messages": n,
            "statistics": summary.statistics.message_count,
            "chunks": len(summary.chunk_indexes),
            "timestamp_mismatches": mismatches,
            "fields": {k: {"count": c, "sum": s} for k, (c, s) in sums.items()},
        }))
