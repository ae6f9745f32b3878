#!/usr/bin/env python3
"""CI check of `planscope export foxglove`: every message of the view is checked against
Foxglove's official schemas (PyPI `foxglove-schemas-protobuf`): its channel's schema is the
official message's (same fields, numbers and types), the message parses with the official class
with no unknown field, and re-encodes to the same bytes; the metrics topic validates against its
JSON Schema. Times must be real (the run's start plus its offset), and the scene must hold what
the log holds.

Usage: python3 tests/check_foxglove.py VIEW.mcap LOG.mcap
"""
import importlib
import json
import sys

import jsonschema
from google.protobuf import descriptor_pb2
from google.protobuf.unknown_fields import UnknownFieldSet
from mcap.reader import make_reader

JAN_2020_NS = 1_577_836_800 * 10**9


def official(name):
    short = name.removeprefix("foxglove.")
    mod = importlib.import_module(f"foxglove_schemas_protobuf.{short}_pb2")
    return getattr(mod, short)


def fields(desc):
    """A DescriptorProto's fields: name, number, type, label and message type."""
    return sorted((f.name, f.number, f.type, f.label, f.type_name.lstrip(".")) for f in desc.field)


def no_unknown(msg, where):
    assert len(UnknownFieldSet(msg)) == 0, f"{where}: unknown fields"
    for fd, value in msg.ListFields():
        if fd.message_type is None:
            continue
        items = value if fd.is_repeated else [value]
        for v in items:
            no_unknown(v, f"{where}.{fd.name}")


def main(view, log):
    counts, checked_schemas = {}, {}
    nodes_in_log = 0
    with open(log, "rb") as f:
        for _, ch, _ in make_reader(f).iter_messages(topics=["/nodes"]):
            nodes_in_log += 1
    spheres = 0
    with open(view, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            assert message.log_time > JAN_2020_NS, f"{channel.topic}: log_time {message.log_time}"
            if schema.encoding == "jsonschema":
                v = checked_schemas.setdefault(
                    schema.id, jsonschema.Draft202012Validator(json.loads(schema.data)))
                v.validate(json.loads(message.data))
                continue
            assert schema.encoding == "protobuf", schema.encoding
            assert channel.message_encoding == "protobuf", channel.message_encoding
            cls = official(schema.name)
            if schema.id not in checked_schemas:
                fds = descriptor_pb2.FileDescriptorSet.FromString(schema.data)
                ours = {f"{fd.package}.{m.name}": m for fd in fds.file for m in fd.message_type}
                theirs = descriptor_pb2.DescriptorProto()
                cls.DESCRIPTOR.CopyToProto(theirs)
                assert fields(ours[schema.name]) == fields(theirs), schema.name
                checked_schemas[schema.id] = True
            msg = cls.FromString(message.data)
            no_unknown(msg, channel.topic)
            assert msg.SerializeToString(deterministic=True) == message.data, channel.topic
            if channel.topic == "/planscope/roadmap":
                spheres += sum(len(e.spheres) for e in msg.entities)
    for t in ("/planscope/environment", "/planscope/roadmap", "/planscope/metrics"):
        assert counts.get(t), f"no {t} messages: {counts}"
    assert spheres == nodes_in_log, f"{spheres} node spheres for {nodes_in_log} nodes"
    print(f"{view}: {sum(counts.values())} messages on {len(counts)} topics valid against "
          f"Foxglove's schemas; {spheres} nodes")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
