#!/usr/bin/env python3
"""CI check of planscope_log: the example PRM's log is analyzed by `planscope analyze` with the
counts the planner wrote, and the writer refuses messages that would break the log.

Usage: python3 python/tests/check_writer.py PLANSCOPE OUT_DIR
"""
import json
import subprocess
import sys
import tempfile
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


def main(planscope, out):
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    example_is_analyzed(planscope, out)
    writer_refuses_bad_messages(planscope, out)
    print("planscope_log: example analyzed, bad messages refused")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
