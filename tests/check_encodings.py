#!/usr/bin/env python3
"""The same run in two encodings reads the same in Python: every message of a contract 3.0 log
(protobuf on the hot topics, decoded by protobuf's own library) equals, field for field and float
for float, the JSON message of the same run recorded under 2.4 (`/run/start` aside from its
`schema_version` and `software`). The golden corpus holds such pairs.

Usage: python3 tests/check_encodings.py JSON_LOG.mcap PROTOBUF_LOG.mcap
"""
import sys
from pathlib import Path

from mcap.reader import make_reader

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "python"))
from planscope_log.messages import read_messages  # noqa: E402


def stream(path):
    with open(path, "rb") as f:
        return [(c.topic, c.message_encoding, m.sequence, o)
                for c, m, o in read_messages(make_reader(f))]


def main(old, new):
    a, b = stream(old), stream(new)
    assert len(a) == len(b), (len(a), len(b))
    protobuf = 0
    for (ta, _, sa, ma), (tb, eb, sb, mb) in zip(a, b):
        assert (ta, sa) == (tb, sb), ((ta, sa), (tb, sb))
        if ta == "/run/start":
            for k in ("schema_version", "software"):
                ma.pop(k), mb.pop(k)
        assert ma == mb, (ta, sa, ma, mb)
        protobuf += eb == "protobuf"
    assert protobuf > len(b) // 2, protobuf
    print(f"{new}: {len(b)} messages ({protobuf} protobuf) equal to {old}'s JSON")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
