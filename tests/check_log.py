#!/usr/bin/env python3
"""Interoperability check: read a planscope log with the Python `mcap` reader, validate every
message against its JSON Schema (embedded in the file for JSON channels; for the protobuf
channels of contract 3.0, decoded by protobuf's own library from the FileDescriptorSet in the
file and validated against the repository's schema of the same name), and check sequence order
and attachments.

Usage: python3 tests/check_log.py LOG.mcap
"""
import json
import sys
from pathlib import Path

import jsonschema
from mcap.reader import make_reader

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python"))
from planscope_log.messages import Decoders  # noqa: E402

HOT = {"/samples", "/nodes", "/edges", "/growth"}


def main(path):
    validators = {}
    counts = {}
    last_seq = -1
    first_topic = None
    with open(path, "rb") as f:
        reader = make_reader(f)
        header = reader.get_header()
        assert header.profile == "planscope", f"profile {header.profile!r}"
        decoders = Decoders()
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            assert schema.name.startswith("planscope."), schema.name
            if channel.message_encoding == "protobuf":
                assert channel.topic in HOT, channel.topic
                assert schema.encoding == "protobuf", schema.encoding
            else:
                assert schema.encoding == "jsonschema", schema.encoding
                assert channel.message_encoding == "json", channel.message_encoding
            if schema.id not in validators:
                if schema.encoding == "protobuf":
                    doc = json.loads((ROOT / "schemas" / "schemas" /
                                      f"{schema.name.removeprefix('planscope.')}.json").read_text())
                else:
                    doc = json.loads(schema.data)
                jsonschema.Draft202012Validator.check_schema(doc)
                validators[schema.id] = jsonschema.Draft202012Validator(doc)
            msg = decoders.decode(schema, channel, message.data)
            if schema.encoding == "protobuf":
                counts["protobuf"] = counts.get("protobuf", 0) + 1
            errors = list(validators[schema.id].iter_errors(msg))
            assert not errors, f"{channel.topic} seq {message.sequence}: {errors[0].message}"
            assert message.sequence > last_seq, f"sequence {message.sequence} after {last_seq}"
            last_seq = message.sequence
            if first_topic is None:
                first_topic = channel.topic
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
        f.seek(0)
        summary = make_reader(f).get_summary()
        attachments = [a.name for a in summary.attachment_indexes]
        f.seek(0)
        names = [a.name for a in make_reader(f).iter_attachments()]
    assert first_topic == "/run/start", first_topic
    assert counts.get("/run/end") == 1, counts
    assert any(a.startswith("problem/") for a in attachments), attachments
    assert sorted(names) == sorted(attachments), (names, attachments)
    protobuf = counts.pop("protobuf", 0)
    assert summary.statistics.message_count == sum(counts.values())
    print(f"{path}: {sum(counts.values())} messages valid ({protobuf} protobuf), sequence ordered; "
          f"attachments {attachments}")


if __name__ == "__main__":
    main(sys.argv[1])
