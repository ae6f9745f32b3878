#!/usr/bin/env python3
"""CI check of planscope_log: the example PRM's log is analyzed by `planscope analyze` with the
counts the planner wrote, and the writer refuses messages that would break the log.

Usage: python3 python/tests/check_writer.py PLANSCOPE OUT_DIR
"""
import json
import signal
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
from planscope_log import LogError, Space, Writer  # noqa: E402

PROBLEM = HERE.parents[1] / "problems" / "planar-point.toml"


def analyze(planscope, log, *args):
    out = subprocess.run([planscope, "analyze", str(log), "--format", "json", *args],
                         check=True, capture_output=True)
    return json.loads(out.stdout)


def example_is_analyzed(planscope, out):
    log = out / "python-prm.mcap"
    subprocess.run([sys.executable, str(HERE.parent / "examples" / "prm.py"), str(log),
                    "--nodes", "150", "--seed", "3"], check=True)
    s = analyze(planscope, log)
    end = s["run_end"]["counts"]
    assert s["planner"] == "python-prm" and s["problem"] == "planar-point", s["planner"]
    assert s["nodes"] == 150 == end["nodes"], (s["nodes"], end)
    assert s["edges"] == end["edges_added"] and end["edges"] > end["edges_added"], end
    assert not s["truncated"]
    # Failed local-planner calls are in the log, so some node has V_g below 1.
    v = s["visibility"]
    assert v["low"] + v["mid"] > 0, v
    assert s["first_solution"] is not None, "the witness query is never solved"
    # p = 1 rebuilds the embedded problem and replays the offline tests on it.
    s1 = analyze(planscope, log, "--set", "node.expansion_probability=1")
    assert s1["offline_tests"] and s1["offline_tests"][0] > 0, s1["offline_tests"]
    # Same seed, same log content.
    log2 = out / "again.mcap"
    subprocess.run([sys.executable, str(HERE.parent / "examples" / "prm.py"), str(log2),
                    "--nodes", "150", "--seed", "3"], check=True, stdout=subprocess.DEVNULL)
    assert analyze(planscope, log2)["classes"] == s["classes"]
    return log


def refuses(fn, want):
    try:
        fn()
    except LogError as e:
        assert want in str(e), (want, str(e))
        return
    raise AssertionError(f"no LogError ({want})")


def writer_refuses_bad_messages(planscope, out):
    space = Space.from_toml(PROBLEM)
    log = out / "bad.mcap"
    with Writer(log, PROBLEM, space, "t", seed=1) as w:
        refuses(lambda: w.node([1.0]), "1 values for 2 coordinates")
        n = w.node([1.0, 1.0], sample=w.sample([1.0, 1.0], True))
        refuses(lambda: w.edge(n, 5, True, True, length=1.0), "names node 5")
        refuses(lambda: w.edge(n, n, False, True, length=0.0), "motion failed")
        refuses(lambda: w.node([1.0, 2.0], tree=0), "names a tree")
        refuses(lambda: w.growth(n, [1.0, 1.0], "bounced", 0.1), "/growth")
        w.edge(n, None, False, False, length=0.5, target=[1.5, 1.0])
    s = analyze(planscope, log)
    assert s["nodes"] == 1 and s["run_end"]["counts"]["edges"] == 1, s["run_end"]
    # A planner that raises still leaves a readable log, marked interrupted.
    log = out / "raised.mcap"
    try:
        with Writer(log, PROBLEM, space, "t") as w:
            w.node([2.0, 2.0])
            raise RuntimeError("planner bug")
    except RuntimeError:
        pass
    assert analyze(planscope, log)["run_end"]["stop_reason"] == "interrupted"


def writer_checks_values_before_writing(planscope, out):
    """Issue 29 case 15: values planscope would refuse are refused by the writer, at the call."""
    space = Space.from_toml(PROBLEM)
    log = out / "values.mcap"
    with Writer(log, PROBLEM, space, "t") as w:
        refuses(lambda: w.node([1.0, float("nan")]), "non-finite")
        refuses(lambda: w.sample([float("inf"), 1.0], True), "non-finite")
        n = w.node([1.0, 1.0])
        refuses(lambda: w.edge(n, None, False, False, length=float("nan")), "/edges")
        refuses(lambda: w.edge(n, None, False, False, checks=2**70, length=1.0), "/edges")
        refuses(lambda: w.node([2.0, 2.0], parent=-1), "names node -1")
        refuses(lambda: w.query("q", [1.0, 1.0], [9.0, 9.0], [n], length=float("inf")),
                "/queries")
    assert analyze(planscope, log)["nodes"] == 1
    # numpy's numbers are numbers (issue 30: a numpy int64 node id read as "not added").
    import numpy as np
    log = out / "numpy.mcap"
    with Writer(log, PROBLEM, space, "t") as w:
        a = w.node(np.array([1.0, 1.0], dtype=np.float32))
        b = w.node([np.float64(2.0), np.int64(2)], parent=None)
        w.edge(np.int64(a), np.int32(b), True, True, checks=np.int64(3), length=np.float32(1.5))
        w.query("q", [1.0, 1.0], [2.0, 2.0], [np.int64(a), np.int64(b)], length=np.float64(1.5))
        refuses(lambda: w.edge(True, b, False, False, length=1.0), "names node True")
    s = analyze(planscope, log)
    assert s["nodes"] == 2 and s["edges"] == 1, s
    big = Space([(0.0, 1.0), (0.0, 1.0)], joints=[(-1.0, 1.0)] * 5000)
    refuses(lambda: Writer(out / "big.mcap", PROBLEM, big, "t"), "DOF")
    # An error inside close() still leaves a finished log, marked interrupted.
    log = out / "close.mcap"
    w = Writer(log, PROBLEM, space, "t")
    w.node([1.0, 1.0])
    refuses(lambda: w.close("bogus"), "/run/end")
    s = analyze(planscope, log)
    assert s["run_end"]["stop_reason"] == "interrupted" and not s["truncated"], s["run_end"]


PLANNER = """
import sys, time
sys.path.insert(0, {root!r})
from planscope_log import Space, Writer
space = Space.from_toml({problem!r})
with Writer({log!r}, {problem!r}, space, "slow") as w:
    for i in range(10**9):
        w.node([1.0 + (i % 7), 1.0])
        if i % 100 == 0:
            print(i, flush=True)
        time.sleep(0.001)
print("after the run", flush=True)
"""


def events_carry_the_planners_time(planscope, out):
    """Issue 30 item 1: a bridge that writes after planning gives each event the time the
    planner made it (`at_ns`), and the run its own time (`total_ns`)."""
    space = Space.from_toml(PROBLEM)
    log = out / "times.mcap"
    with Writer(log, PROBLEM, space, "t") as w:
        a = w.node([1.0, 1.0], at_ns=1_000)
        b = w.node([2.0, 2.0], at_ns=2_000_000)
        w.edge(a, b, True, True, length=1.5, at_ns=3_000_000)
        w.query("q", [1.0, 1.0], [2.0, 2.0], [a, b], length=1.5, at_ns=250_000_000)
        refuses(lambda: w.node([3.0, 3.0], at_ns=10), "before the previous event's")
        refuses(lambda: w.node([3.0, 3.0], at_ns=-1), "nanoseconds")
        refuses(lambda: w.node([3.0, 3.0], at_ns=1.5), "nanoseconds")
        w.total_ns = 400_000_000
    s = analyze(planscope, log)
    assert abs(s["first_solution"]["seconds"] - 0.25) < 1e-9, s["first_solution"]
    assert s["run_end"]["time"]["total_ns"] == 400_000_000, s["run_end"]
    # A run time before the last event is refused, and the log is still finished.
    log = out / "times-bad.mcap"
    w = Writer(log, PROBLEM, space, "t")
    w.node([1.0, 1.0], at_ns=5_000_000_000)
    refuses(lambda: w.close("nodes", total_ns=7), "total_ns")
    s = analyze(planscope, log)
    assert s["nodes"] == 1 and s["run_end"]["time"]["total_ns"] >= 5_000_000_000, s["run_end"]


def lazy_planners_take_edges_and_nodes_out(planscope, out):
    """Contract 2.4: edges placed unchecked, checked later (an invalid one leaves the graph),
    and a node taken out with its edges; the analysis is of the graph as it stands."""
    space = Space.from_toml(PROBLEM)
    log = out / "lazy.mcap"
    with Writer(log, PROBLEM, space, "lazy") as w:
        n = [w.node([1.0 + i, 1.0]) for i in range(4)]
        for a, b in [(0, 1), (1, 2), (2, 3), (0, 3)]:
            w.edge(n[a], n[b], length=1.0, checks=0, unchecked=True)
        refuses(lambda: w.edge(n[0], n[2], length=1.0, checks=2, unchecked=True), "no checks")
        refuses(lambda: w.edge_checked(n[0], n[2], True, 3), "no unchecked edge")
        w.edge_checked(n[1], n[2], False, 4)
        w.edge_checked(n[0], n[1], True, 5)
        w.node_removed(n[3], checks=1)
        refuses(lambda: w.edge(n[3], n[0], True, True, length=1.0), "removed")
        counts = dict(w.counts)
    s = analyze(planscope, log)
    # {0, 1} joined, {2} alone; node 3 and its two edges gone.
    assert s["components"] == 2 and s["edges"] == 1 == counts["edges_added"], (s, counts)
    assert s["run_end"]["counts"]["checks"] == 10, s["run_end"]


def start_planner(out, name):
    log = out / name
    code = PLANNER.format(root=str(HERE.parent), problem=str(PROBLEM), log=str(log))
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    # Wait until it has written a few hundred nodes and a flush has passed.
    for line in proc.stdout:
        if int(line) >= 300:
            break
    time.sleep(1.5)
    return proc, log


def info(planscope, log):
    out = subprocess.run([planscope, "info", str(log)], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    return out.stdout


def killed_planners_leave_readable_logs(planscope, out):
    """Issue 29 case 16: a killed Python planner's log reads up to its last flush; SIGTERM
    finishes it as interrupted and the script goes on."""
    proc, log = start_planner(out, "killed.mcap")
    proc.kill()
    proc.wait()
    text = info(planscope, log)
    nodes = int(text.split("nodes:")[1].split()[0])
    assert "truncated:  yes" in text and nodes >= 300, text
    proc, log = start_planner(out, "termed.mcap")
    proc.send_signal(signal.SIGTERM)
    rest = proc.stdout.read()
    assert proc.wait() == 0 and "after the run" in rest, rest
    s = analyze(planscope, log)
    assert s["run_end"]["stop_reason"] == "interrupted" and not s["truncated"], s["run_end"]
    assert s["nodes"] >= 300


def a_signal_inside_a_record_waits_for_it(planscope, out):
    """SIGTERM delivered while the mcap library is in the middle of a record (its length not
    yet written: a CI run's terminated planner once left such a record, and the log corrupt
    where /run/end followed it): the record is finished first, then the run ends as
    interrupted and the script goes on."""
    import os
    from mcap.data_stream import RecordBuilder
    finish = RecordBuilder.finish_record
    calls = {"n": 0}

    def signalled(builder):
        calls["n"] += 1
        if calls["n"] == 400:
            os.kill(os.getpid(), signal.SIGTERM)
        return finish(builder)

    space = Space.from_toml(PROBLEM)
    log = out / "mid-record.mcap"
    RecordBuilder.finish_record = signalled
    try:
        with Writer(log, PROBLEM, space, "t") as w:
            for i in range(2000):
                w.node([1.0 + (i % 7), 1.0])
        after = True
    finally:
        RecordBuilder.finish_record = finish
    assert after and calls["n"] >= 400, calls
    s = analyze(planscope, log)
    assert s["run_end"]["stop_reason"] == "interrupted" and not s["truncated"], s["run_end"]
    assert 0 < s["nodes"] < 2000, s["nodes"]
    # The counts /run/end gives are those of the events the log holds.
    assert s["run_end"]["counts"]["nodes"] == s["nodes"], (s["run_end"], s["nodes"])


def compiled_schemas_agree_with_jsonschema():
    """The writer's compiled validators (fastjsonschema, integer formats as bounds) accept and
    refuse what jsonschema's Draft 2020-12 validator with the formats' ranges does, on every
    topic's good and broken messages."""
    import math
    import jsonschema
    from planscope_log.writer import _INT_RANGES, compile_schema, load_contract
    checker = jsonschema.FormatChecker()
    for name, (lo, hi) in _INT_RANGES.items():
        checker.checks(name)(lambda x, lo=lo, hi=hi: not isinstance(x, int)
                             or isinstance(x, bool) or lo <= x <= hi)
    checker.checks("double")(lambda x: not isinstance(x, float) or math.isfinite(x))
    _, schemas = load_contract()
    # Every topic's messages of a log the Rust recorder wrote, and each with one field broken.
    from mcap.reader import make_reader
    cases = {}
    from planscope_log.messages import read_messages
    with open(HERE.parents[1] / "samples" / "rigid-windows-basic-prm.mcap", "rb") as f:
        for channel, _, m in read_messages(make_reader(f)):
            got = cases.setdefault(channel.topic, [])
            if len(got) < 40:
                got.append(m)
    for topic, msgs in cases.items():
        for m in list(msgs[:3]):
            for key in m:
                for bad in (-1, 2**64, 2**64 - 1, 1.5, "x", None, [], True):
                    msgs.append(dict(m, **{key: bad}))
            msgs.append(dict(m, unknown_field=1))
    checked = 0
    for topic, msgs in cases.items():
        doc = json.loads(schemas[topic][1])
        theirs = jsonschema.Draft202012Validator(doc, format_checker=checker)
        ours = compile_schema(doc)
        for m in msgs:
            try:
                ours(m)
                accepted = True
            except LogError:
                accepted = False
            assert accepted == theirs.is_valid(m), (topic, m, accepted)
            checked += 1
    assert len(cases) >= 6 and checked >= 500, (sorted(cases), checked)


def damaged_protobuf_messages_are_one_line(out):
    """`planscope-log` on a 3.0 log whose one edge attempt is cut short: one line naming the
    message, exit status 2 (protobuf's own error, not a traceback)."""
    from mcap.reader import make_reader
    from mcap.writer import Writer as McapWriter
    src = HERE.parents[1] / "samples" / "rigid-windows-basic-prm.mcap"
    bad = out / "damaged-protobuf.mcap"
    cut = None
    with open(src, "rb") as f, open(bad, "wb") as g:
        reader = make_reader(f)
        w = McapWriter(g)
        w.start(profile=reader.get_header().profile, library="check_writer")
        schemas, channels = {}, {}
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            if schema.id not in schemas:
                schemas[schema.id] = w.register_schema(schema.name, schema.encoding, schema.data)
            if channel.id not in channels:
                channels[channel.id] = w.register_channel(
                    channel.topic, channel.message_encoding, schemas[schema.id])
            data = message.data
            if cut is None and channel.topic == "/edges" and len(data) > 12:
                # Inside the packed target or a double: the length says more than is left.
                data, cut = data[:-3], message.sequence
            w.add_message(channels[channel.id], message.log_time, data, message.publish_time,
                          message.sequence)
        w.finish()
    assert cut is not None
    done = subprocess.run([sys.executable, "-m", "planscope_log.cli", str(bad)],
                          cwd=HERE.parent, capture_output=True, text=True)
    lines = (done.stdout + done.stderr).strip().splitlines()
    assert done.returncode == 2, (done.returncode, done.stdout, done.stderr)
    assert len(lines) == 1 and f"message {cut} on /edges" in lines[0], lines
    assert "EdgeAttempt" in lines[0], lines


def main(planscope, out):
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    compiled_schemas_agree_with_jsonschema()
    example_is_analyzed(planscope, out)
    writer_refuses_bad_messages(planscope, out)
    writer_checks_values_before_writing(planscope, out)
    events_carry_the_planners_time(planscope, out)
    lazy_planners_take_edges_and_nodes_out(planscope, out)
    killed_planners_leave_readable_logs(planscope, out)
    a_signal_inside_a_record_waits_for_it(planscope, out)
    damaged_protobuf_messages_are_one_line(out)
    print("planscope_log: example analyzed, bad messages and values refused, "
          "killed and terminated planners' logs read, a signal mid-record waited for")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
