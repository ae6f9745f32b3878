"""`planscope-log LOG...`: checks logs against the contract this package carries: every message
of a known topic validated against its schema (what the writer checks before writing), the
first message `/run/start`, the profile planscope's. JSON and (on the four hot topics, from
contract 3.0) protobuf messages are read; protobuf needs the `protobuf` package. One line per log; exit status 2 when one
is not a valid planscope log."""
import json
import sys

from .messages import Decoders
from .writer import LogError, compile_schema, load_contract


def check(path, contract, validators):
    """(messages per topic, None) for a valid log, or (None, why) for one that is not."""
    from mcap.reader import make_reader
    counts = {}
    try:
        with open(path, "rb") as f:
            reader = make_reader(f)
            header = reader.get_header()
            if header.profile != contract["profile"]:
                return None, f"profile {header.profile!r}, not {contract['profile']!r}"
            decoders = Decoders()
            for schema, channel, message in reader.iter_messages(log_time_order=False):
                topic = channel.topic
                if not counts and topic != "/run/start":
                    return None, f"the first message is on {topic}, not /run/start"
                counts[topic] = counts.get(topic, 0) + 1
                check = validators.get(topic)
                if check is None:
                    continue  # a topic of a newer minor version: readers skip it
                try:
                    check(decoders.decode(schema, channel, message.data))
                except (LogError, ValueError) as e:
                    return None, f"message {message.sequence} on {topic}: {e}"
    except OSError as e:
        return None, str(e)
    except Exception as e:  # noqa: BLE001 (mcap's reader raises its own types on bad files)
        return None, f"not a readable MCAP file ({type(e).__name__}: {e})"
    if not counts:
        return None, "no messages"
    return counts, None


def main(argv=None):
    args = sys.argv[1:] if argv is None else argv
    if not args or args[0] in ("-h", "--help"):
        print(__doc__.strip())
        return 0 if args else 2
    try:
        contract, schemas = load_contract()
    except LogError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    validators = {t: compile_schema(json.loads(text)) for t, (_, text) in schemas.items()}
    status = 0
    for path in args:
        counts, why = check(path, contract, validators)
        if why:
            print(f"error: {path}: {why}", file=sys.stderr)
            status = 2
        else:
            total = sum(counts.values())
            print(f"{path}: a valid planscope log (contract {contract['schema_version']}), {total} "
                  f"messages on {len(counts)} topics")
    return status


if __name__ == "__main__":
    sys.exit(main())
