"""Reading a planscope log's messages as the JSON objects the contract's schemas describe,
whatever each channel's encoding: ``json`` on every topic, and since contract 3.0 ``protobuf``
on ``/samples``, ``/nodes``, ``/edges`` and ``/growth`` (decoded by protobuf's own library from
the FileDescriptorSet in the channel's schema record).

>>> from mcap.reader import make_reader
>>> # with open("run.mcap", "rb") as f:
>>> #     for topic, message in read_messages(make_reader(f)): ...
"""
import json


def _protobuf_decoder(schema):
    """bytes -> dict for messages of the protobuf `schema` record, in the JSON shape."""
    # Imported here: logs with JSON only need no protobuf package.
    from google.protobuf import descriptor_pb2, descriptor_pool, message_factory
    from google.protobuf.message import DecodeError

    pool = descriptor_pool.DescriptorPool()
    for f in descriptor_pb2.FileDescriptorSet.FromString(schema.data).file:
        pool.Add(f)
    cls = message_factory.GetMessageClass(pool.FindMessageTypeByName(schema.name))
    # `is_repeated` from protobuf 6 on, `label` before it (gone in 7).
    fields = [(f, f.is_repeated if hasattr(f, "is_repeated") else f.label == f.LABEL_REPEATED)
              for f in cls.DESCRIPTOR.fields]

    def decode(data):
        try:
            m = cls.FromString(data)
        except DecodeError as e:
            raise ValueError(f"does not parse as {schema.name}: {e}") from None
        out = {}
        for f, repeated in fields:
            v = getattr(m, f.name)
            if repeated:
                v = list(v)
            elif f.has_presence and not m.HasField(f.name):
                v = None
            elif f.enum_type is not None:
                v = f.enum_type.values_by_number[v].name.lower()
            out[f.name] = v
        # What the JSON writes that proto3 cannot say: no target is null, and `unchecked`
        # appears only when true.
        if schema.name == "planscope.EdgeAttempt":
            if not out["target"]:
                out["target"] = None
            if not out["unchecked"]:
                del out["unchecked"]
        return out

    return decode


def decoder(schema, channel):
    """A function from a message's bytes to its JSON object, for `channel` (its `schema`);
    bytes that do not decode raise `ValueError`."""
    if channel.message_encoding == "json":
        return json.loads
    if channel.message_encoding == "protobuf" and schema is not None:
        return _protobuf_decoder(schema)
    raise ValueError(f"{channel.topic}: message encoding {channel.message_encoding!r}, "
                     "not json or protobuf")


class Decoders:
    """Each channel's decoder, made when its first message comes."""

    def __init__(self):
        self._by_channel = {}

    def decode(self, schema, channel, data):
        """The JSON object of a message of `channel` (its `schema`) whose bytes are `data`."""
        d = self._by_channel.get(channel.id)
        if d is None:
            d = self._by_channel[channel.id] = decoder(schema, channel)
        return d(data)


def read_messages(reader, topics=None):
    """(channel, message, object) for every message of an mcap `reader`, in file order."""
    decoders = Decoders()
    for schema, channel, message in reader.iter_messages(topics=topics, log_time_order=False):
        yield channel, message, decoders.decode(schema, channel, message.data)
